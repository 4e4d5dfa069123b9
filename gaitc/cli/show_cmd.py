"""``gaitc show NAME``: print a built-in gait or profile file, with the path it is read from.

The built-ins live in the installed package (site-packages in a wheel); ``show`` prints one so it can
be read without finding that folder, ``gaitc init`` copies one out to edit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import click

from gaitc.cli.completion_cmd import builtins

Category = Literal["gait", "profile"]
CATEGORIES: tuple[Category, ...] = ("gait", "profile")


def builtin_names(category: Category | None = None) -> list[str]:
    """The built-in gait and/or profile names, sorted."""
    from gaitc.files import builtin

    kinds = CATEGORIES if category is None else (category,)
    return sorted({n for c in kinds for n in builtin.names(f"{c}s")})


def find_builtin(name: str, category: Category | None = None) -> tuple[Category, Path]:
    """(category, file) of the built-in gait or profile ``name``; an InputError naming the close
    matches otherwise, and when a gait and a profile share the name without ``category``."""
    from gaitc.errors import InputError, did_you_mean
    from gaitc.files import builtin

    kinds = CATEGORIES if category is None else (category,)
    found = [(c, builtin.folder(f"{c}s") / f"{name}.yaml") for c in kinds
             if name in builtin.names(f"{c}s")]
    if len(found) == 1:
        return found[0]
    if found:
        raise InputError(f"{name!r} is both a built-in gait and a built-in profile; say --type gait or "
                         "--type profile")
    what = "gait or profile" if category is None else category
    known = builtin_names(category)
    other = [c for c in CATEGORIES if c != category and name in builtin.names(f"{c}s")] if category else []
    also = f"; {name!r} is a built-in {other[0]} (--type {other[0]})" if other else ""
    raise InputError(f"no built-in {what} {name!r}{did_you_mean(name, known)}{also}; built-in: {', '.join(known)} "
                     "(gaitc list)")


def type_option(func):
    return click.option("--type", "category", type=click.Choice(CATEGORIES),
                        help="Only look among the built-in gaits or the built-in profiles.")(func)


@click.command(name="show")
@click.argument("name", metavar="NAME", shell_complete=builtins)
@type_option
def command(name: str, category: Category | None) -> None:
    """Print the built-in gait or profile NAME (a YAML file) and the path it is read from.

    The first line is a YAML comment naming that path, so the output is itself a valid file:
    `gaitc show serpentine > my.yaml`. `gaitc init NAME` copies it to edit.
    """
    from gaitc.cli.output import printable
    from gaitc.errors import InputError

    kind, path = find_builtin(name, category)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the built-in {kind} {path}: {getattr(exc, 'strerror', None) or exc}") from None
    click.echo(f"# built-in {kind} {name}: {printable(path)}")
    click.echo(printable(text, keep_newlines=True), nl=not text.endswith("\n"))  # built-ins hold no controls

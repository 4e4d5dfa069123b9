"""``gaitc show NAME``: print a built-in gait or profile file, with the path it is read from.

The built-ins live in the installed package (site-packages in a wheel); ``show`` prints one so it can
be read without finding that folder, ``gaitc init`` copies one out to edit.
"""

from __future__ import annotations

import click

from gaitc.cli.completion_cmd import builtins
from gaitc.files.builtin import CATEGORIES, Category, find_builtin


def type_option(func):
    return click.option("--type", "category", type=click.Choice(CATEGORIES),
                        help="Only look among the built-in gaits or the built-in profiles.")(func)


@click.command(name="show")
@click.argument("name", metavar="NAME", shell_complete=builtins)
@type_option
def command(name: str, category: Category | None) -> None:
    """NAME's YAML file, its first line a YAML comment naming the path it is read from, so the output is
    itself a valid file: `gaitc show serpentine > my.yaml`. `gaitc init NAME` copies it to edit.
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

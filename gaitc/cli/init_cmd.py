"""``gaitc init NAME [DIR]``: copy a built-in gait or profile out of the package, to edit.

The copy goes through ``gaitc.files.fileio.write_atomic(overwrite=False)``: written whole or not at all, and
never over a file that is already there (exit 2 naming it).
"""

from __future__ import annotations

from pathlib import Path

import click

from gaitc.cli.completion_cmd import builtins
from gaitc.cli.show_cmd import Category, type_option


def destination(name: str, where: str | None) -> Path:
    """Where ``init NAME [DIR]`` writes: DIR/NAME.yaml, or DIR itself when it names a .yaml/.yml file
    that is not a folder; the current folder without DIR."""
    if where is None:
        return Path(f"{name}.yaml")
    path = Path(where)
    if path.suffix in (".yaml", ".yml") and not _is_dir(path):
        return path
    return path / f"{name}.yaml"


def _is_dir(path: Path) -> bool:
    """A name that cannot be looked up (too long, a NUL) is no folder: the write then says why."""
    try:
        return path.is_dir()
    except (OSError, ValueError):
        return False


@click.command(name="init")
@click.argument("name", metavar="NAME", shell_complete=builtins)
@click.argument("where", metavar="[DIR]", required=False)
@type_option
def command(name: str, where: str | None, category: Category | None) -> None:
    """The copy is DIR/NAME.yaml (default: the current folder); DIR may also be the new file's name
    (ending in .yaml or .yml). An existing file is never overwritten: exit 2, naming it. The copy is
    the built-in's text as `gaitc show NAME` prints it.
    """
    from gaitc.cli.output import printable
    from gaitc.errors import InputError
    from gaitc.files.builtin import find_builtin
    from gaitc.files.fileio import write_atomic

    kind, source = find_builtin(name, category)
    out = destination(name, where)
    try:
        data = source.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read the built-in {kind} {source}: {exc.strerror or exc}") from None
    write_atomic(out, data, overwrite=False)
    use = f"gaitc check {out}" if kind == "gait" else f"gaitc check GAIT --profile {out}"
    click.echo(f"wrote {printable(out)}: a copy of the built-in {kind} {name} ({printable(source)}); "
               f"edit it, then: {printable(use)}")

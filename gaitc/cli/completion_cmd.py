"""``gaitc completion bash|zsh|fish``: the shell script that completes gaitc's command line.

The script asks gaitc itself (``_GAITC_COMPLETE=bash_complete gaitc ...``, click's protocol) what may
follow; the parameters answer with the functions below: gait and profile names (and files), target
and protocol names, serial ports. Each loads only what it lists, so a completion stays quick.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:
    from click.shell_completion import CompletionItem

SHELLS = ("bash", "zsh", "fish")
COMPLETE_VAR = "_GAITC_COMPLETE"
PORT_URLS = ("loop://", "socket://", "spy://", "rfc2217://")  # pyserial URLs that need no device


def _items(names, incomplete: str, files: bool = False, helps: dict[str, str] | None = None) -> list[CompletionItem]:
    """Names starting with ``incomplete``; ``files``: the shell completes file names too (its item first:
    bash's script clears what came before a file item)."""
    from click.shell_completion import CompletionItem

    out = [CompletionItem(incomplete, type="file")] if files else []
    helps = helps or {}
    out += [CompletionItem(n, help=helps.get(n)) for n in sorted(set(names)) if n.startswith(incomplete)]
    return out


def gaits(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """A GAIT|SEQUENCE: the built-in gait names, and files."""
    from gaitc.files import builtin

    return _items(builtin.names("gaits"), incomplete, files=True)


def profiles(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """A profile: the built-in profile names, and files."""
    from gaitc.files import builtin

    return _items(builtin.names("profiles"), incomplete, files=True)


def builtins(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """``show``/``init`` NAME: the built-in gaits and profiles (only those of ``--type`` when given)."""
    from gaitc.files.builtin import builtin_names

    return _items(builtin_names(ctx.params.get("category")), incomplete)


def targets(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """``--target``: every registered target (by name only: no target module is imported)."""
    from gaitc.targets import TARGETS

    return _items(TARGETS.names(), incomplete)


def wire_protocols() -> list[str]:
    """The wire protocols ``stream`` speaks: the registry's wire targets (their names, no import)."""
    from gaitc.registry import TARGETS

    return TARGETS.names(kind="wire")


def protocols(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """``--protocol``: the wire targets (the protocols a controller speaks)."""
    from gaitc.registry import TARGETS

    wire = {n: TARGETS.get(n).description for n in wire_protocols()}
    return _items(wire, incomplete, helps=wire)


def ports(ctx: click.Context, param: click.Parameter, incomplete: str) -> list[CompletionItem]:
    """``--port``: this machine's serial ports (pyserial), the device-free URLs, and paths (a pty)."""
    try:
        from gaitc.cli.ports_cmd import list_ports

        found = {p["device"]: p["description"] for p in list_ports()}
    except Exception:  # no pyserial backend here: still complete the URLs and paths
        found = {}
    return _items([*found, *PORT_URLS], incomplete, files=True, helps=found)


def script(cli: click.Command, shell: str, prog_name: str = "gaitc") -> str:
    """The completion script of the command group ``cli`` for ``shell`` (click's, bound to
    ``_GAITC_COMPLETE``); the group is the running one, so this module does not import the CLI's root."""
    from click.shell_completion import get_completion_class

    cls = get_completion_class(shell)
    if cls is None:  # not reached: SHELLS are click's
        raise click.BadParameter(f"no completion for {shell}")
    return cls(cli, {}, prog_name, COMPLETE_VAR).source()


@click.command(name="completion")
@click.argument("shell", type=click.Choice(SHELLS))
def command(shell: str) -> None:
    """The script completes gaitc's commands, options, gait, profile, target and protocol names and
    serial ports.

    \b
    bash: eval "$(gaitc completion bash)"     (in ~/.bashrc)
    zsh:  eval "$(gaitc completion zsh)"      (in ~/.zshrc)
    fish: gaitc completion fish > ~/.config/fish/completions/gaitc.fish
    """
    click.echo(script(click.get_current_context().find_root().command, shell), nl=False)

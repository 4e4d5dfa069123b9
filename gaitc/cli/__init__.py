"""The command line: a click group whose commands live one per module and load lazily.

The CLI only wires stages. ``main`` is the one place that turns every ``GaitcError`` into a
message and an exit code; a traceback appears only with ``GAITC_DEBUG=1``.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys

import click

from gaitc import __version__

# command name -> module in gaitc.cli defining a click command called ``command``
COMMANDS: dict[str, str] = {
    "compile": "gaitc.cli.compile_cmd",
    "check": "gaitc.cli.check_cmd",
    "list": "gaitc.cli.list_cmd",
    "stream": "gaitc.cli.stream_cmd",
    "emulate": "gaitc.cli.emulate_cmd",
    "ports": "gaitc.cli.ports_cmd",
    "plot": "gaitc.cli.plot_cmd",
    "sweep": "gaitc.cli.sweep_cmd",
    "tune": "gaitc.cli.tune_cmd",
    "simulate": "gaitc.cli.simulate_cmd",
}

_HELP = {
    "compile": "Compile a gait for a robot into a trajectory, a servo script or wire bytes.",
    "check": "Check a gait or sequence against servo limits and the torque estimator.",
    "list": "List the built-in gaits, profiles and targets.",
    "stream": "Stream a gait live to a serial servo controller.",
    "emulate": "Run a virtual servo controller (a protocol decoder) on a pseudo-terminal.",
    "ports": "List the serial ports on this machine.",
    "plot": "Plot joint angles, torques and body shapes (matplotlib extra).",
    "sweep": "Run compile + check over a grid of gait parameters.",
    "tune": "Find the value of one gait parameter that passes every check.",
    "simulate": "Simulate a gait in MuJoCo (sim extra).",
}


def _available(name: str) -> bool:
    return importlib.util.find_spec(COMMANDS[name]) is not None


class LazyGroup(click.Group):
    """A group that imports a command's module only when that command runs."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return [name for name in COMMANDS if _available(name)]

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in COMMANDS or not _available(cmd_name):
            return None
        return importlib.import_module(COMMANDS[cmd_name]).command

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, _HELP.get(name, "")) for name in self.list_commands(ctx)]
        if not rows:
            return
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="gaitc")
def cli() -> None:
    """gaitc: compile snake-robot gaits into checked servo motion.

    GAIT is a gait file or the name of a built-in gait; a profile is a file or a built-in name
    (see `gaitc list`). Exit codes: 0 ok, 1 check violation, 2 bad input, 3 hardware, 130 Ctrl-C.
    """


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI, mapping every gaitc error to its message and exit code."""
    from gaitc._heap import keep_freed_memory
    from gaitc.errors import ExitCode, GaitcError

    keep_freed_memory()  # the checks' large temporaries: reuse the heap instead of faulting pages in
    debug = os.environ.get("GAITC_DEBUG") == "1"
    try:
        rv = cli.main(args=argv, prog_name="gaitc", standalone_mode=False)
    except GaitcError as exc:
        if debug:
            raise
        click.echo(f"gaitc: error: {exc}", err=True)
        sys.exit(int(exc.exit_code))
    except click.exceptions.Abort:
        click.echo("gaitc: interrupted", err=True)
        sys.exit(int(ExitCode.INTERRUPTED))
    except click.ClickException as exc:
        exc.show()
        sys.exit(int(ExitCode.BAD_INPUT))
    except KeyboardInterrupt:
        click.echo("gaitc: interrupted", err=True)
        sys.exit(int(ExitCode.INTERRUPTED))
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except Exception as exc:  # a bug in gaitc, not in the user's input
        if debug:
            raise
        click.echo(f"gaitc: internal error: {type(exc).__name__}: {exc} (rerun with GAITC_DEBUG=1)", err=True)
        sys.exit(70)
    sys.exit(rv if isinstance(rv, int) else 0)

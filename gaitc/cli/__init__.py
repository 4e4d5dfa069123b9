"""The command line: a click group whose commands live one per module and load lazily.

In: the command line, environment defaults and files; out: files, text on stdout/stderr and an exit
code. The top of the import graph: every stage below is imported here, and every rendering for
people (rich tables, progress bars, plain lines off a terminal) lives in this package.

The CLI only wires stages. ``main`` is the one place that turns every ``GaitcError`` into a
message and an exit code; a traceback appears only with ``GAITC_DEBUG=1``.
"""

from __future__ import annotations

import contextlib
import errno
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
    "export-urdf": "gaitc.cli.export_urdf_cmd",
    "show": "gaitc.cli.show_cmd",
    "init": "gaitc.cli.init_cmd",
    "completion": "gaitc.cli.completion_cmd",
}

_HELP = {
    "compile": "Compile a gait for a robot into a trajectory, a servo script or wire bytes.",
    "check": "Check a gait or sequence against servo limits and the torque estimator.",
    "list": "List the gaits, profiles, targets and gait kinds, and where each comes from.",
    "stream": "Stream a gait live to a serial servo controller.",
    "emulate": "Run a virtual servo controller (a protocol decoder) on a pseudo-terminal.",
    "ports": "List the serial ports on this machine.",
    "plot": "Plot joint angles, torques and body shapes (matplotlib extra).",
    "sweep": "Run compile + check over a grid of gait parameters.",
    "tune": "Find the value of one gait parameter that passes every check.",
    "simulate": "Simulate a gait in MuJoCo (sim extra).",
    "export-urdf": "Write a profile's chain as URDF (RViz, ros2_control).",
    "show": "Print a built-in gait or profile, with its path.",
    "init": "Copy a built-in gait or profile into a folder, to edit.",
    "completion": "Print a shell completion script (bash, zsh, fish).",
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
    (see `gaitc list`). Exit codes: 0 ok, 1 check violation, 2 bad input or environment (a path
    that cannot be read or written, a full disk), 3 hardware (a port or device), 130 Ctrl-C,
    141 stdout closed by its reader (as in `gaitc check GAIT | head -1`), 70 a bug in gaitc.
    """


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI and exit with the documented code (docs/exit-codes.md).

    This is the one place that turns failures into messages and exit codes: a ``GaitcError`` is its
    message and code; the user's environment (a closed or full stdout, a path that cannot be read
    or written) is exit 2 (3 for a device) with one line, or 141 quietly when the reader of stdout
    has gone; anything else is a bug in gaitc: exit 70.
    """
    from gaitc._heap import keep_freed_memory
    from gaitc.cli.output import std_streams
    from gaitc.files import fileio

    keep_freed_memory()  # the checks' large temporaries: reuse the heap instead of faulting pages in
    fileio.forget_inputs()
    debug = os.environ.get("GAITC_DEBUG") == "1"
    with std_streams():
        code = _run(argv, debug)
    sys.exit(code)


def _run(argv: list[str] | None, debug: bool) -> int:
    """The exit code of ``gaitc ARGV``, with every message already written."""
    from gaitc.cli.output import StreamError, printable
    from gaitc.errors import ExitCode, GaitcError

    try:
        try:
            rv = cli.main(args=argv, prog_name="gaitc", standalone_mode=False)
            code = rv if isinstance(rv, int) else 0
        except SystemExit as exc:  # a command's own exit (e.g. 1 after a refused compile)
            code = _system_exit_code(exc)
        sys.stdout.flush()  # what is still buffered fails here, not at interpreter exit
        sys.stderr.flush()
        return code
    except GaitcError as exc:
        if debug:
            raise
        _say("gaitc: error: " + printable(str(exc), keep_newlines=True))
        return int(exc.exit_code)
    except (click.exceptions.Abort, KeyboardInterrupt):
        _say("gaitc: interrupted")
        return int(ExitCode.INTERRUPTED)
    except click.ClickException as exc:
        with contextlib.suppress(OSError, StreamError):
            exc.show()
        return int(ExitCode.BAD_INPUT)
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except StreamError as exc:  # stdout or stderr itself failed
        return _stream_failed(exc.stream, exc.error)
    except OSError as exc:
        if debug:
            raise
        return _environment_failed(exc)
    except Exception as exc:  # a bug in gaitc, not in the user's input or environment
        if debug:
            raise
        _say(f"gaitc: internal error: {type(exc).__name__}: {printable(str(exc))} (rerun with GAITC_DEBUG=1)")
        return 70


CLOSED_OUTPUT = 141  # 128 + SIGPIPE, as a shell reports a tool that wrote into a closed pipe


def _stream_failed(stream: str, error: OSError) -> int:
    """stdout/stderr could not be written: 141 quietly when its reader has gone, else exit 2."""
    from gaitc.cli.output import discard_stream

    discard_stream(stream)  # nothing more reaches it, also not the interpreter's flush at exit
    if error.errno == errno.EPIPE:
        return CLOSED_OUTPUT
    if stream == "stdout":
        _say(f"gaitc: error: cannot write to stdout: {error.strerror or error}")
    return 2


def _environment_failed(exc: OSError) -> int:
    """An OSError nobody mapped: a path of the user's machine (exit 2, 3 for a device) or the disk."""
    from gaitc.cli.output import printable
    from gaitc.files.fileio import environment_error

    if exc.errno == errno.EPIPE:  # stdout without the marking wrapper (in-process callers)
        return _stream_failed("stdout", exc)
    if exc.filename is None and exc.errno not in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS):
        _say(f"gaitc: internal error: {type(exc).__name__}: {printable(str(exc))} (rerun with GAITC_DEBUG=1)")
        return 70
    if exc.filename is None:
        _say(f"gaitc: error: cannot write: {exc.strerror}")
        return 2
    error = environment_error(exc, exc.filename, "write" if exc.errno == errno.ENOSPC else "access")
    _say("gaitc: error: " + printable(str(error)))
    return int(error.exit_code)


def _system_exit_code(exc: SystemExit) -> int:
    if exc.code is None:
        return 0
    if isinstance(exc.code, int):
        return exc.code
    _say(str(exc.code))
    return 1


def _say(line: str) -> None:
    """One line on stderr; a stderr that cannot be written is left alone (the exit code remains)."""
    from gaitc.cli.output import StreamError

    with contextlib.suppress(OSError, StreamError):
        click.echo(line, err=True)

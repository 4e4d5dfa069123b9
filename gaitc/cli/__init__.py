"""The command line: a click group whose commands live one per module and load lazily.

In: the command line, environment defaults and files; out: files, text on stdout/stderr and an exit
code. The top of the import graph: every stage below is imported here, and every rendering for
people (rich tables, progress bars, plain lines off a terminal) lives in this package.

The CLI only wires stages. ``main`` is the one place that turns every ``GaitcError`` into a
message and an exit code; a traceback appears only with ``GAITC_DEBUG=1``.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import gc
import importlib
import importlib.util
import inspect
import os
import sys
from typing import NamedTuple

import click

from gaitc import __version__


class Entry(NamedTuple):
    """One command: the module in gaitc.cli defining a click command called ``command``, and the
    one-line summary that ``gaitc --help`` lists and ``gaitc NAME --help`` opens with (the command's
    docstring holds the rest of its help, never the summary again)."""

    module: str
    summary: str


COMMANDS: dict[str, Entry] = {
    "compile": Entry("gaitc.cli.compile_cmd", "Compile GAIT into a trajectory, a servo script or wire bytes."),
    "check": Entry("gaitc.cli.check_cmd", "Check GAIT|SEQUENCE against servo limits and the torques."),
    "list": Entry("gaitc.cli.list_cmd", "List the gaits, profiles, targets and kinds (or just WHAT)."),
    "stream": Entry("gaitc.cli.stream_cmd", "Stream GAIT|SEQUENCE live to the servo controller on PORT."),
    "emulate": Entry("gaitc.cli.emulate_cmd", "Run a virtual PROTOCOL controller on a pseudo-terminal."),
    "ports": Entry("gaitc.cli.ports_cmd", "List this machine's serial ports (for `gaitc stream --port`)."),
    "plot": Entry("gaitc.cli.plot_cmd", "Plot GAIT|SEQUENCE's joint angles, torques and body shapes."),
    "sweep": Entry("gaitc.cli.sweep_cmd", "Compile and check GAIT at every point of a parameter grid."),
    "tune": Entry("gaitc.cli.tune_cmd", "Find the value of one gait key that passes every check."),
    "simulate": Entry("gaitc.cli.simulate_cmd", "Simulate GAIT (or a compiled SEQUENCE) in MuJoCo (sim extra)."),
    "export-urdf": Entry("gaitc.cli.export_urdf_cmd", "Write PROFILE's chain as URDF (RViz, ros2_control)."),
    "show": Entry("gaitc.cli.show_cmd", "Print a built-in gait or profile NAME, with its path."),
    "init": Entry("gaitc.cli.init_cmd", "Copy a built-in gait or profile NAME into a folder, to edit."),
    "completion": Entry("gaitc.cli.completion_cmd", "Print a shell completion script for SHELL (bash, zsh, fish)."),
}


def _available(name: str) -> bool:
    return importlib.util.find_spec(COMMANDS[name].module) is not None


class LazyGroup(click.Group):
    """A group that imports a command's module only when that command runs; ``gaitc --help`` lists
    the summaries of ``COMMANDS`` without importing any."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return [name for name in COMMANDS if _available(name)]

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in COMMANDS or not _available(cmd_name):
            return None
        return _summarised(cmd_name)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, COMMANDS[name].summary) for name in self.list_commands(ctx)]
        if not rows:
            return
        with formatter.section("Commands"):
            formatter.write_dl(rows)


def _summarised(name: str) -> click.Command:
    """The command ``name`` with its help opened by its summary (done once per command)."""
    command: click.Command = importlib.import_module(COMMANDS[name].module).command
    summary = COMMANDS[name].summary
    if command.short_help != summary:
        rest = inspect.cleandoc(command.help or "")
        command.short_help = summary
        command.help = f"{summary}\n\n{rest}" if rest else summary
    return command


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

    _one_blas_thread()
    keep_freed_memory()  # the checks' large temporaries: reuse the heap instead of faulting pages in
    _no_collection_at_exit()
    fileio.forget_inputs()
    debug = os.environ.get("GAITC_DEBUG") == "1"
    with std_streams():
        code = _run(argv, debug)
    sys.exit(code)


#: the BLAS libraries numpy may be built on, and the variable each reads its thread count from
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _one_blas_thread() -> None:
    """One BLAS thread unless the user says otherwise, set before numpy loads its BLAS: gaitc's
    arrays are batches of small products and solves, where a second BLAS thread only spins after
    each threaded call (~40 ms CPU of a ~300 ms check on two cores; the same numbers either way).
    The variables are inherited by the processes gaitc starts (sweep workers: one thread each)."""
    if "numpy" not in sys.modules:
        for name in BLAS_THREADS:
            os.environ.setdefault(name, "1")


def _no_collection_at_exit() -> None:
    """At the interpreter's exit, first collect the young garbage, then freeze what is left
    (``gc.freeze``): the collections of the interpreter's shutdown then skip every object still
    alive (numpy's, the modules', the run's), whose memory goes back to the system with the
    process anyway; they walked them all, ~20 ms of a short check's ~300. Registered once."""
    if _at_exit not in _registered:
        _registered.append(_at_exit)
        atexit.register(_at_exit)


def _at_exit() -> None:
    gc.collect(1)  # recent cyclic garbage (what may still hold a finalizer that matters) is collected
    gc.freeze()


_registered: list = []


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

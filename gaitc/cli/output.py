"""Human output: rich tables on a terminal, plain tab-separated lines otherwise.

Text that came from a file (gait, profile and joint names, messages quoting them) reaches the
terminal only through ``printable`` (control characters shown as escapes, so no escape sequence
reaches the terminal and no name can forge a line) and, where rich parses markup, ``markup``.

``std_streams`` marks a failure of stdout or stderr itself (a closed pipe, a full disk) as a
``StreamError`` so that ``gaitc.cli.main`` can tell it from a bug.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from collections.abc import Iterator
from typing import Any


def _escape(c: str) -> str:
    return {"\t": "\\t", "\n": "\\n", "\r": "\\r"}.get(c) or (
        f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}")


# C0 and C1 controls, DEL, and the Unicode line separators and bidirectional overrides, each to its
# escape (a translation table: a regular expression of these ranges took ~0.6 ms to compile)
_CONTROLS = [*range(0x00, 0x20), *range(0x7F, 0xA0), 0x2028, 0x2029, *range(0x202A, 0x202F), *range(0x2066, 0x206A)]
_ESCAPES = {code: _escape(chr(code)) for code in _CONTROLS}
_ESCAPES_BUT_NEWLINE = {code: text for code, text in _ESCAPES.items() if code != ord("\n")}


def printable(text: object, keep_newlines: bool = False) -> str:
    """``text`` with every control character written as its escape (``\\x1b``, ``\\n``).

    keep_newlines: keep line breaks (a multi-line message), escaping everything else.
    """
    return str(text).translate(_ESCAPES_BUT_NEWLINE if keep_newlines else _ESCAPES)


def markup(text: object) -> str:
    """``text`` for a rich string that is parsed as markup: printable, and ``[`` escaped."""
    from rich.markup import escape

    return escape(printable(text))


def is_terminal() -> bool:
    return sys.stdout.isatty()


def _rich_terminal(stream: Any) -> bool:
    """Whether a rich Console on ``stream`` would call it a terminal (rich's own environment rules)."""
    compatible = os.environ.get("TTY_COMPATIBLE", "")
    if compatible in ("0", "1"):
        return compatible == "1"
    force = os.environ.get("FORCE_COLOR")
    if force is not None:
        return force != ""
    try:
        return bool(stream.isatty())
    except (AttributeError, OSError, ValueError):
        return False


class PlainConsole:
    """The part of a rich ``Console`` the renderers use when the output is not a terminal: each
    ``print`` is one plain line on stdout (or stderr), so rich (~30 ms to import) is not loaded to
    write lines a pipe or a file receives. The renderers pass only ``printable`` text here."""

    is_terminal = False

    def __init__(self, stderr: bool = False) -> None:
        self.stderr = stderr

    def print(self, text: object = "", *, markup: bool | None = None, highlight: bool | None = None,
              soft_wrap: bool | None = None, style: object = None) -> None:
        print(text, file=sys.stderr if self.stderr else sys.stdout)


def console(stderr: bool = False):
    """A rich Console on a terminal, else a ``PlainConsole``: where human output is rendered."""
    if _rich_terminal(sys.stderr if stderr else sys.stdout):
        from rich.console import Console

        return Console(stderr=stderr)
    return PlainConsole(stderr)


def warn(message: str) -> None:
    """A loud warning on stderr (bold red on a terminal)."""
    if sys.stderr.isatty():
        from rich.console import Console

        Console(stderr=True).print(f"[bold red]{markup(message)}[/]")
    else:
        print(printable(message, keep_newlines=True), file=sys.stderr)


class StreamError(Exception):
    """stdout or stderr could not be written (deliberately not an OSError: click maps EPIPE to 1)."""

    def __init__(self, stream: str, error: OSError) -> None:
        super().__init__(f"cannot write to {stream}: {error.strerror or error}")
        self.stream = stream
        self.error = error


class _MarkedFD(io.RawIOBase):
    """fd 1 or 2 as a raw stream whose write errors say which stream failed."""

    def __init__(self, fd: int, stream: str) -> None:
        super().__init__()
        self._fd = fd
        self.stream = stream
        self.discard = False

    def writable(self) -> bool:
        return True

    def fileno(self) -> int:
        return self._fd

    def isatty(self) -> bool:
        return os.isatty(self._fd)

    def write(self, data) -> int:
        if self.discard:
            return len(data)
        try:
            return os.write(self._fd, data)
        except BlockingIOError:
            raise
        except OSError as exc:
            raise StreamError(self.stream, exc) from None

    def close(self) -> None:  # the process's fd stays open for whoever owns it
        super().close()


def _marked(original, stream: str):
    try:
        fd = original.fileno()
    except (AttributeError, OSError, ValueError):
        return None
    buffer = io.BufferedWriter(_MarkedFD(fd, stream))
    return io.TextIOWrapper(buffer, encoding=original.encoding, errors=original.errors,
                            line_buffering=original.line_buffering, write_through=original.write_through)


@contextlib.contextmanager
def std_streams() -> Iterator[None]:
    """Write the process's real stdout and stderr through marking wrappers; restore them after."""
    saved = sys.stdout, sys.stderr
    for name in ("stdout", "stderr"):
        current = getattr(sys, name)
        if current is getattr(sys, f"__{name}__") and current is not None:
            wrapper = _marked(current, name)
            if wrapper is not None:
                with contextlib.suppress(OSError, ValueError):
                    current.flush()
                setattr(sys, name, wrapper)
    try:
        yield
    finally:
        for name, original in zip(("stdout", "stderr"), saved, strict=True):
            current = getattr(sys, name)
            if current is not original:
                with contextlib.suppress(Exception):
                    current.flush()
                setattr(sys, name, original)


def discard_stream(stream: str) -> None:
    """Drop whatever is still buffered for ``stream`` and everything written to it from now on."""
    current = getattr(sys, stream)
    raw = getattr(getattr(current, "buffer", None), "raw", None)
    if isinstance(raw, _MarkedFD):
        raw.discard = True
        with contextlib.suppress(Exception):
            current.flush()
    try:
        fd = current.fileno()
    except (AttributeError, OSError, ValueError):
        return
    with contextlib.suppress(OSError):  # the original stream's buffer, flushed at interpreter exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)

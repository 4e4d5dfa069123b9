"""The error tree and the documented exit codes.

Every failure a user can cause or meet is one of these; the CLI turns each into a message and an
exit code in one place (``gaitc.cli``), so no traceback reaches the user.
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import IntEnum

from gaitc._record import record


class ExitCode(IntEnum):
    """Process exit codes (DESIGN section 2)."""

    OK = 0
    VIOLATION = 1  # the check found a violation
    BAD_INPUT = 2  # bad input or usage
    HARDWARE = 3  # port missing, unplugged, timeout, controller error
    INTERRUPTED = 130  # Ctrl-C


@record
class Location:
    """Where a value came from: file, 1-based line and column, and its key path."""

    file: str
    line: int = 0
    column: int = 0
    key: str = ""

    def __str__(self) -> str:
        where = self.file
        if self.line:
            where += f":{self.line}:{self.column}"
        return f"{where}: {self.key}" if self.key else where


class GaitcError(Exception):
    """Root of every error gaitc reports to a user."""

    exit_code: ExitCode = ExitCode.BAD_INPUT


class InputError(GaitcError):
    """A file or argument is wrong; the message says where and what was expected."""

    exit_code = ExitCode.BAD_INPUT

    def __init__(self, message: str, location: Location | None = None) -> None:
        self.message = message
        self.location = location
        super().__init__(f"{location}: {message}" if location else message)


class InputErrors(InputError):
    """Several input errors found in one pass, reported together."""

    def __init__(self, errors: list[InputError]) -> None:
        self.errors = errors
        shown = [str(e) for e in errors[:5]]
        if len(errors) > 5:
            shown.append(f"... and {len(errors) - 5} more")
        super().__init__("\n".join(shown))
        self.message = str(self)
        self.location = None


class ViolationError(GaitcError):
    """The check found a violation and the command refuses to go on."""

    exit_code = ExitCode.VIOLATION


class HardwareError(GaitcError):
    """The transport or controller failed: port missing, unplugged, timeout, error report."""

    exit_code = ExitCode.HARDWARE


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A ' (did you mean X?)' suffix naming the closest choices, or '' when none is close."""
    import difflib  # here: only an error needs it (~2 ms to import)

    close = difflib.get_close_matches(word, list(choices), n=3, cutoff=0.6)
    if not close:
        return ""
    return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"

"""The stop signals of a stream (and of the virtual controller): one mechanism for all of them.

SIGINT (Ctrl-C), SIGTERM, SIGHUP (the terminal went away) and SIGQUIT (Ctrl-\\) all ask for the same
thing: stop safely. Their exit code is the Unix convention ``128 + signal number``: 130 for SIGINT,
143 for SIGTERM, 129 for SIGHUP, 131 for SIGQUIT (``exit_code``).

``Interrupts`` has three phases:

- before ``arm()`` (nothing has been sent yet, so there is nothing to stop): a signal raises
  ``Abort`` at once, wherever the program is (loading, checking, planning, opening the port);
- armed (the port is open): the first signal records its name, which the stream loop polls between
  frames, and calls the cancel hooks given to ``arm`` (they end a write that is blocked on a line
  the controller no longer drains); a second signal raises ``Abort`` (``second=True``): stop at once;
- after ``settle()`` (the stream is over, the summary is being printed): signals are only recorded,
  so the summary is never cut short.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable
from types import FrameType

STOP_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT") if hasattr(signal, name))


def exit_code(name: str | None) -> int:
    """128 + the signal's number (130 for SIGINT, 143 for SIGTERM); 130 when no signal is named."""
    try:
        return 128 + int(signal.Signals[name]) if name else 130
    except KeyError:
        return 130


class Abort(KeyboardInterrupt):
    """A stop signal that must end the program now: before anything was sent, or a second signal."""

    def __init__(self, signal_name: str, *, second: bool = False) -> None:
        self.signal = signal_name
        self.second = second
        super().__init__(signal_name)


class Interrupts:
    """The stop signals, handled as the module docstring says. Use as a context manager; calling the
    object tells whether a stop was asked for (the stream loop polls it); ``signal`` is the name of
    the first signal."""

    def __init__(self) -> None:
        self.signal: str | None = None
        self.count = 0
        self.phase = "before"
        self._cancel: list[Callable[[], None]] = []
        self._old: dict = {}

    def arm(self, *cancel: Callable[[], None]) -> None:
        """The port is open: from now on the first signal asks for a safe stop (and calls ``cancel``)."""
        self._cancel = list(cancel)
        self.phase = "armed"

    def settle(self) -> None:
        """The stream is over: signals are only recorded from now on."""
        self.phase = "settled"

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        name = signal.Signals(signum).name
        if self.signal is None:
            self.signal = name
        self.count += 1
        if self.phase == "settled":
            return
        if self.phase == "before" or self.count > 1:
            raise Abort(self.signal, second=self.count > 1)
        for cancel in self._cancel:
            cancel()

    def __call__(self) -> bool:
        return self.signal is not None

    def __enter__(self) -> Interrupts:
        for s in STOP_SIGNALS:
            with contextlib.suppress(ValueError):  # not the main thread: keep the default handling
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old.clear()

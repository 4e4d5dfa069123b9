"""The progress display of every long command: a rich bar on stderr while stderr is a terminal,
nothing at all otherwise (a pipe, a log file, a test's captured output).

The work drives it, never a guess of how long the work takes: the stages call back with what they
have done (``tick(done, total)``: the checks, the simulation, a GIF's frames; ``advance(n)``: the
points of a sweep or a tune; ``frame``/``idle``: the streaming loop). The core only ever sees
those callbacks; rich is imported here, in the CLI layer, and only when a bar is drawn.

``console`` and ``clock`` are injectable: a test passes a rich ``Console`` forced to be a terminal
and a fake clock, and reads what was drawn.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from gaitc.stream.progress import Progress as StreamProgress


def on_terminal() -> bool:
    """Whether a bar may be drawn: stderr (where it goes) is a terminal."""
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


def terminal_console() -> Any:
    """The rich console a bar draws on: stderr's while it is a terminal, else None (no bar). Tests
    replace this function with one returning a console forced to be a terminal."""
    if not on_terminal():
        return None
    from rich.console import Console

    return Console(stderr=True)


class ProgressBar:
    """A progress bar labelled ``label``, drawn while the ``with`` block runs (on a terminal only).

    ``tick(done, total)`` sets the position (the callback the stages take); ``advance(n)`` moves it
    on by ``n``; ``note(text)`` prints a line above the bar (or to stderr when there is no bar).
    ``auto_refresh=False`` draws only when ``refresh()`` is called (the streaming loop, which must
    not share the interpreter with a drawing thread).
    """

    def __init__(self, label: str, total: float | None = None, *, console: Any = None,
                 clock: Callable[[], float] | None = None, enabled: bool | None = None,
                 auto_refresh: bool = True, columns: tuple[str, ...] = ()) -> None:
        self.label = label
        self.total = total
        self.console = console if console is not None or enabled is False else terminal_console()
        self.clock = clock
        self.enabled = self.console is not None
        self.auto_refresh = auto_refresh
        self.columns = columns  # extra fields shown after the bar, set with ``show(name=text)``
        self.done = 0.0
        self._bar: Any = None
        self._task: Any = None

    def __enter__(self) -> ProgressBar:
        if not self.enabled:
            return self
        from rich.markup import escape
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        from gaitc.cli.output import printable

        count = MofNCompleteColumn() if self.total is not None and float(self.total).is_integer() \
            else TaskProgressColumn()
        extra = [TextColumn(f"{{task.fields[{name}]}}") for name in self.columns]
        kwargs: dict[str, Any] = {} if self.clock is None else {"get_time": self.clock}
        self._bar = Progress(TextColumn("{task.description}"), BarColumn(), count, *extra, TimeElapsedColumn(),
                             TimeRemainingColumn(), console=self.console, transient=True,
                             auto_refresh=self.auto_refresh, **kwargs)
        self._bar.start()
        self._task = self._bar.add_task(escape(printable(self.label)), total=self.total,
                                        **{name: "" for name in self.columns})
        return self

    def tick(self, done: float, total: float | None = None) -> None:
        """The work has done ``done`` of ``total`` (None: the total given before)."""
        self.done = done
        if total is not None:
            self.total = total
        if self._bar is not None:
            self._bar.update(self._task, completed=done, total=self.total)

    def advance(self, n: float = 1) -> None:
        self.tick(self.done + n)

    def show(self, **fields: str) -> None:
        """Set the extra columns' text (``columns``)."""
        if self._bar is not None:
            self._bar.update(self._task, **fields)

    def refresh(self) -> None:
        if self._bar is not None:
            self._bar.refresh()

    def note(self, message: str) -> None:
        if self._bar is not None:
            self._bar.console.print(message, markup=False, highlight=False)
        else:
            print(message, file=sys.stderr, flush=True)

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None


class StreamBar(StreamProgress):
    """The streaming loop's bar (frames sent, the live rate, elapsed and remaining time), drawn by
    the loop itself in its idle time: a drawing thread would take the interpreter lock at arbitrary
    moments and show up as jitter. Drawing is throttled to ``refresh`` s and skipped when the next
    deadline is closer than ``min_slack`` s."""

    def __init__(self, total: int, rate: float, description: str, *, console: Any = None,
                 clock: Callable[[], float] | None = None, enabled: bool | None = None,
                 refresh: float = 0.25, min_slack: float = 0.004) -> None:
        super().__init__(total, rate)
        self.bar = ProgressBar(description, total, console=console, clock=clock, enabled=enabled, auto_refresh=False,
                       columns=("live",))
        self.refresh = refresh
        self.min_slack = min_slack
        self._last_draw = -float("inf")
        self._window: list[tuple[float, int]] = []

    def __enter__(self) -> StreamBar:
        self.bar.total = self.total  # a bus start may have replanned the approach
        self.bar.__enter__()
        self.bar.refresh()
        return self

    def idle(self, now: float, next_deadline: float) -> None:
        if self.bar._bar is None or next_deadline - now < self.min_slack or now - self._last_draw < self.refresh:
            return
        self._last_draw = now
        self._window = [w for w in self._window if now - w[0] <= 2.0] + [(now, self.sent)]
        t0, n0 = self._window[0]
        self.bar.show(live=f"{(self.sent - n0) / (now - t0):.1f} Hz" if now > t0 else "")
        self.bar.tick(self.sent)
        self.bar.refresh()

    def note(self, message: str) -> None:
        self.bar.note(f"gaitc: {message}")

    def __exit__(self, *exc: object) -> None:
        self.bar.tick(self.sent)
        self.bar.refresh()
        self.bar.__exit__(*exc)

"""Progress while streaming: a rich bar on a terminal, plain lines otherwise, nothing with ``--json``.

The bar (frames, live rate, elapsed and remaining time) is drawn by the streaming loop itself in
its idle time, never by a background thread: a refresh thread would take the interpreter lock at
arbitrary moments and show up as jitter. Drawing is throttled to ``refresh`` s and skipped when
the next deadline is closer than ``min_slack`` s.
"""

from __future__ import annotations

import sys
from typing import TextIO


class Progress:
    """mode: ``bar`` (rich, on a terminal), ``lines`` (a start and an end line), ``quiet``."""

    def __init__(self, mode: str, total: int, rate: float, description: str, *, stream: TextIO | None = None,
                 refresh: float = 0.25, min_slack: float = 0.004) -> None:
        self.mode = mode
        self.total = total
        self.rate = rate
        self.description = description
        self.stream = stream or sys.stderr
        self.refresh = refresh
        self.min_slack = min_slack
        self.sent = 0
        self._bar = None
        self._task = None
        self._last_draw = 0.0
        self._window: list[tuple[float, int]] = []

    @staticmethod
    def choose(as_json: bool) -> str:
        if as_json:
            return "quiet"
        return "bar" if sys.stdout.isatty() else "lines"

    def __enter__(self) -> Progress:
        if self.mode == "bar":
            from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                     TextColumn("{task.fields[live]:>9}"), TimeElapsedColumn(),
                                     TextColumn("left"), TimeRemainingColumn(), auto_refresh=False,
                                     transient=False)
            self._bar.start()
            from rich.markup import escape

            self._task = self._bar.add_task(escape(self.description), total=self.total, live="")
        elif self.mode == "lines":
            print(f"{self.description}: {self.total} frames at {self.rate:g} Hz "
                  f"({self.total / self.rate:.1f} s)", file=self.stream, flush=True)
        return self

    def frame(self, sent: int) -> None:
        """A frame went out (cheap: only counts)."""
        self.sent = sent

    def idle(self, now: float, next_deadline: float) -> None:
        """Maybe redraw the bar, when there is time before the next frame."""
        if self._bar is None or next_deadline - now < self.min_slack or now - self._last_draw < self.refresh:
            return
        self._last_draw = now
        self._window.append((now, self.sent))
        self._window = [w for w in self._window if now - w[0] <= 2.0]
        t0, n0 = self._window[0]
        live = f"{(self.sent - n0) / (now - t0):.1f} Hz" if now > t0 else ""
        self._bar.update(self._task, completed=self.sent, live=live)
        self._bar.refresh()

    def note(self, message: str) -> None:
        if self._bar is not None:
            self._bar.console.print(message)
        elif self.mode == "lines":
            print(message, file=self.stream, flush=True)

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=self.sent)
            self._bar.refresh()
            self._bar.stop()
            self._bar = None

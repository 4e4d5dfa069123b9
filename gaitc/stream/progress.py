"""What the streaming loop tells whoever shows its progress; nothing here draws.

The loop counts the frames sent (``frame``), offers its idle time before each deadline (``idle``:
a display may draw then, never from a thread of its own, which would show up as jitter) and
passes on notes for the user (``note``). This base shows no progress and writes the notes to
``stream`` (stderr); the CLI's bar (``gaitc.cli.progress.StreamBar``) draws on a terminal.
"""

from __future__ import annotations

import sys
from typing import TextIO


class Progress:
    """The streaming loop's progress: ``total`` frames at ``rate`` Hz; shows nothing but notes."""

    def __init__(self, total: int, rate: float, *, stream: TextIO | None = None) -> None:
        self.total = total
        self.rate = rate
        self.stream = stream
        self.sent = 0

    def __enter__(self) -> Progress:
        return self

    def frame(self, sent: int) -> None:
        """A frame went out (cheap: only counts)."""
        self.sent = sent

    def idle(self, now: float, next_deadline: float) -> None:
        """Time before the next frame's deadline (``next_deadline``, on the loop's clock)."""

    def note(self, message: str) -> None:
        """A line for the user (never dropped: also with ``--json``, on stderr)."""
        print(f"gaitc: {message}", file=self.stream or sys.stderr, flush=True)

    def __exit__(self, *exc: object) -> None:
        return None

"""The serial line budget: how many frames per second a baud rate carries for a wire target.

An 8N1 byte takes 10 bit-times, so ``max_frame_rate = baud / 10 / bytes_per_frame`` (back-to-back
bytes, no gaps, no replies). ``check`` (line-rate finding) and ``stream`` (refusing a rate the line
cannot carry) both use these.
"""

from __future__ import annotations

from gaitc._record import record
from gaitc.errors import InputError
from gaitc.targets import get_target
from gaitc.types import Profile, Target

BITS_PER_BYTE = 10  # 8N1: start + 8 data + stop


@record
class LineBudget:
    """bytes_per_frame B; baud; rate (frames/s asked); max_rate = baud/10/B; load = rate/max_rate."""

    target: str
    bytes_per_frame: int
    baud: int
    rate: float
    max_rate: float

    @property
    def load(self) -> float:
        """Fraction of the line's capacity the rate uses (> 1: the line cannot carry it)."""
        return self.rate / self.max_rate

    @property
    def fits(self) -> bool:
        return self.rate <= self.max_rate


def _wire(target: Target | str) -> Target:
    t = get_target(target) if isinstance(target, str) else target
    if t.bytes_per_frame is None:
        raise InputError(f"target {t.name!r} is a {t.kind} target with no serial line; "
                         "name a wire protocol (gaitc list targets)")
    return t


def _frame_bytes(t: Target, profile: Profile) -> int:
    assert t.bytes_per_frame is not None  # a wire target (_wire)
    return t.bytes_per_frame(profile)


def max_frame_rate(target: Target | str, profile: Profile, baud: int | None = None) -> float:
    """Highest frame rate (Hz) ``baud`` (default ``controller.baud``) carries for ``target`` and ``profile``."""
    t = _wire(target)
    baud = profile.controller.baud if baud is None else baud
    if baud <= 0:
        raise InputError(f"baud rate must be positive, got {baud}")
    return baud / BITS_PER_BYTE / _frame_bytes(t, profile)


def line_budget(target: Target | str, profile: Profile, rate: float | None = None,
                baud: int | None = None) -> LineBudget:
    """The budget of streaming at ``rate`` (default ``controller.rate``) Hz over ``baud`` baud."""
    t = _wire(target)
    baud = profile.controller.baud if baud is None else baud
    rate = profile.controller.rate if rate is None else rate
    return LineBudget(t.name, _frame_bytes(t, profile), baud, float(rate),
                      max_frame_rate(t, profile, baud))

"""Serial line budget: can the controller's line carry the sequence at its frame rate?

An 8N1 serial line moves ``baud / 10`` bytes per second (start bit, 8 data bits, stop bit, no
gaps, no replies). A frame of all joints takes ``bytes_per_frame(profile)`` bytes in the wire
protocol, so the sequence needs ``bytes_per_frame x rate`` bytes per second. Streaming or writing
wire bytes (``purpose="wire"``) over budget is an error: frames would queue up and the robot lag
ever further behind. A file (``purpose="file"``) can be replayed at another rate, so there it is a
warning.
"""

from __future__ import annotations

from typing import Literal

from gaitc.errors import InputError
from gaitc.targets import get_target
from gaitc.types import Finding, Profile, Severity, Target

Purpose = Literal["file", "wire"]


def resolve_wire_target(profile: Profile, target: Target | str | None) -> Target | None:
    """The wire target whose frames go on the line: ``target`` when it is a wire target, else the
    profile's controller protocol; None when neither has a frame size."""
    if isinstance(target, str):
        target = get_target(target)  # an unknown name the user typed is bad input
    if target is not None and target.bytes_per_frame is not None:
        return target
    try:
        wire = get_target(profile.controller.protocol)
    except InputError:
        return None
    return wire if wire.bytes_per_frame is not None else None


def check_budget(
    profile: Profile, rate: float, purpose: Purpose = "file", target: Target | str | None = None
) -> list[Finding]:
    """A ``line-budget`` finding (error for wire, warning for file) when ``rate`` Hz frames do not
    fit the controller's baud; an info finding when the protocol has no known frame size."""
    wire = resolve_wire_target(profile, target)
    baud = profile.controller.baud
    if wire is None:
        return [Finding(
            "line-budget-unknown", "info",
            f"line budget not checked: protocol {profile.controller.protocol!r} has no frame size",
        )]
    from gaitc.targets.budget import BITS_PER_BYTE, line_budget

    budget = line_budget(wire, profile, rate)
    size = budget.bytes_per_frame
    need, have = size * rate, baud / BITS_PER_BYTE
    if budget.load <= 1 + 1e-12:
        return []
    severity: Severity = "error" if purpose == "wire" else "warning"
    return [Finding(
        "line-budget", severity,
        f"{wire.name} at {baud} baud carries at most {budget.max_rate:.1f} frames/s of {size} B; "
        f"the sequence runs at {rate:g} Hz (needs {need:.0f} B/s of {have:.0f})",
        value=need, limit=have, unit="B/s",
    )]

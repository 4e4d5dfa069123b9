"""What every wire target shares: channel validation, calibration to units, render = all frames.

A wire target is defined by its unit, the controller's limits in that unit, and two functions:
``encode_frame(units_row (J,), profile) -> bytes`` and ``bytes_per_frame(profile) -> int``. Its
``render`` is the raw byte stream of every frame of a trajectory, in order (what ``stream`` would
send, byte for byte, apart from the start and end moves streaming adds).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.targets import calibration
from gaitc.types import Profile, Target, Trajectory

Limits = Callable[[Profile], "tuple[Any, Any] | None"]


@contextmanager
def for_target(name: str) -> Iterator[None]:
    """Prefix the message of an InputError raised inside with the target's name."""
    try:
        yield
    except InputError as exc:
        raise InputError(f"target {name!r}: {exc.message}", exc.location) from None


def channels(profile: Profile, target: str, lo: int, hi: int, what: str = "channel") -> list[int]:
    """The joints' channels (bus IDs), head first, checked to be in ``lo..hi`` and distinct."""
    found: dict[int, str] = {}
    for joint, ch in zip(profile.joints, profile.controller.channels, strict=True):
        where = Location(profile.source or profile.name, key="controller.channels")
        if not isinstance(ch, (int, np.integer)) or not lo <= ch <= hi:
            raise InputError(f"joint {joint.name!r} is on {what} {ch!r}; target {target!r} takes "
                             f"{what}s {lo}-{hi}", where)
        if ch in found:
            raise InputError(f"joints {found[ch]!r} and {joint.name!r} share {what} {ch}", where)
        found[int(ch)] = joint.name
    return [int(c) for c in profile.controller.channels]


def check_row(units_row: np.ndarray, profile: Profile) -> list[int]:
    """A frame's units as Python ints, checked to have one value per joint."""
    row = np.asarray(units_row)
    if row.shape != (len(profile.joints),):
        raise ValueError(f"a frame needs {len(profile.joints)} values (one per joint), got shape {row.shape}")
    return [int(v) for v in row]


def frame_period_ms(rate: float) -> int:
    """One frame period in whole milliseconds (nearest, ties away from zero)."""
    return int(calibration.round_half_away(np.array(1000.0 / rate)))


def wire_target(
    name: str,
    unit: str,
    description: str,
    encode_frame: Callable[..., bytes],
    bytes_per_frame: Callable[[Profile], int],
    limits: Limits | None = None,
    limit_name: str = "",
    timed: bool = False,
    suffix: str = ".bin",
) -> Target:
    """Build the Target of a wire protocol.

    ``timed``: the frame carries a move time (SSC-32, LX-16A); ``render`` passes the trajectory's
    frame period to ``encode_frame(row, profile, period_ms=...)``, while streaming uses the
    profile's ``controller.rate``.
    """

    def to_units(angles: np.ndarray, profile: Profile, *, time: np.ndarray | None = None,
                 clamp: bool = False) -> np.ndarray:
        """angles: (T, J) joint angles rad -> (T, J) int64 in the target's unit."""
        with for_target(name):
            return calibration.to_units(angles, profile, unit, time=time, clamp=clamp,
                                        limits=limits(profile) if limits else None,
                                        limit_name=limit_name)

    def render(traj: Trajectory, profile: Profile) -> bytes:
        units = to_units(traj.angles, profile, time=traj.time)
        extra = {"period_ms": 1000.0 / traj.rate} if timed else {}
        return b"".join(encode_frame(row, profile, **extra) for row in units)

    return Target(name=name, kind="wire", suffix=suffix, unit=unit, description=description, render=render,
                  encode_frame=encode_frame, bytes_per_frame=bytes_per_frame, to_units=to_units)

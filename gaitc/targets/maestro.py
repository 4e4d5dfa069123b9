# Target `maestro`: one frame in the Pololu Maestro compact protocol.
#
#   frame   := command+                  channels taken in ascending order
#   command := 9F n first (lo hi){n}    a run of n >= 2 consecutive channels, Mini Maestros (model mini*)
#            | 84 ch lo hi               any other channel, and every channel on a Micro or unknown model
#            (+ one CRC-7 byte after each command when controller.crc)
#   targets are quarter-microseconds (servo.pulse x 4), 7 bits per data byte, low first.
#   bytes per frame: Mini, channels contiguous: 3 + 2J; otherwise 4J; + 1 per command with CRC.
"""Pololu Maestro compact protocol frames (also the base of the ``pololu`` target)."""

from __future__ import annotations

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.protocols import maestro as proto
from gaitc.targets._wire import channels, check_row, wire_target
from gaitc.types import Profile

MAX_QUS = 0x3FFF


def model(profile: Profile) -> str | None:
    """``controller.model`` checked against the Maestro models (None: unknown, assume the Micro's commands)."""
    name = profile.controller.model
    if name is None:
        return None
    key = name.lower().replace(" ", "").replace("-", "").replace("_", "")
    if key not in proto.MODELS:
        raise InputError(f"unknown Maestro model {name!r}; known: {', '.join(proto.MODELS)}",
                         Location(profile.source or profile.name, key="controller.model"))
    return key


def maestro_channels(profile: Profile, target: str = "maestro") -> list[int]:
    m = model(profile)
    top = proto.MODELS[m] - 1 if m else 23
    return channels(profile, target, 0, top)


def commands(profile: Profile, target: str = "maestro") -> list[tuple[int, list[int]]]:
    """The frame's commands as (first channel, joint indices): runs of consecutive channels become one
    Set Multiple Targets on a Mini Maestro; every other channel is its own Set Target."""
    chans = maestro_channels(profile, target)
    order = sorted(range(len(chans)), key=lambda j: chans[j])
    if not proto.has_multiple_targets(model(profile)):
        return [(chans[j], [j]) for j in order]
    runs: list[tuple[int, list[int]]] = []
    for j in order:
        if runs and chans[runs[-1][1][-1]] + 1 == chans[j]:
            runs[-1][1].append(j)
        else:
            runs.append((chans[j], [j]))
    return runs


def encode(units_row: np.ndarray, profile: Profile, device: int | None, target: str) -> bytes:
    row = check_row(units_row, profile)
    crc = profile.controller.crc
    out = []
    for first, joints in commands(profile, target):
        if len(joints) == 1:
            out.append(proto.set_target(first, row[joints[0]], device=device, crc=crc))
        else:
            out.append(proto.set_multiple_targets(first, [row[j] for j in joints], device=device, crc=crc))
    return b"".join(out)


def frame_bytes(profile: Profile, pololu: bool, target: str) -> int:
    extra = (2 if pololu else 0) + (1 if profile.controller.crc else 0)
    return sum((4 if len(joints) == 1 else 3 + 2 * len(joints)) + extra
               for _, joints in commands(profile, target))


def encode_frame(units_row: np.ndarray, profile: Profile) -> bytes:
    """units_row: (J,) quarter-microseconds -> the compact-protocol bytes of one frame."""
    return encode(units_row, profile, None, "maestro")


def bytes_per_frame(profile: Profile) -> int:
    return frame_bytes(profile, False, "maestro")


def limits(profile: Profile) -> tuple[int, int]:
    return 1, MAX_QUS  # 0 would switch the pulses off


TARGET = wire_target(
    "maestro", "qus", "Pololu Maestro compact protocol (Set Multiple Targets on Mini Maestros)",
    encode_frame, bytes_per_frame, limits, "the Maestro's 14-bit targets",
)

# Target `dynamixel1`: one frame as a Dynamixel Protocol 1.0 Sync Write of Goal Position (AX-12A).
#
#   frame := FF FF FE len 83 1E 02 (id lo hi){J} chk
#   id = channel (0-253); goal position 0-1023 ticks (512 = centre, 1024 per 300 deg), address 30,
#   2 bytes little-endian; len = 3J + 4; chk = ~(FE + len + 83 + params) & 0xFF.
#   bytes per frame: 8 + 3J.
"""Dynamixel AX-12 style frames (Protocol 1.0 Sync Write, checksum)."""

from __future__ import annotations

import numpy as np

from gaitc.protocols import dynamixel as dxl
from gaitc.targets._wire import channels, check_row, wire_target
from gaitc.types import Profile

MAX_GOAL = 1023


def encode_frame(units_row: np.ndarray, profile: Profile) -> bytes:
    """units_row: (J,) goal positions in ticks -> one Sync Write packet."""
    row = check_row(units_row, profile)
    ids = channels(profile, "dynamixel1", 0, 253, "ID")
    return dxl.sync_write_goal_position1(list(zip(ids, row, strict=True)))


def bytes_per_frame(profile: Profile) -> int:
    return 8 + 3 * len(profile.joints)


def limits(profile: Profile) -> tuple[int, int]:
    return 0, MAX_GOAL


TARGET = wire_target(
    "dynamixel1", "ticks", "ROBOTIS Dynamixel Protocol 1.0 Sync Write of Goal Position (AX-12 style)",
    encode_frame, bytes_per_frame, limits, "the AX-12 goal positions",
)

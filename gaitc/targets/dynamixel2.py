# Target `dynamixel2`: one frame as a Dynamixel Protocol 2.0 Sync Write of Goal Position.
#
#   frame := FF FF FD 00 FE len_lo len_hi 83 74 00 04 00 (id g0 g1 g2 g3){J} crc_lo crc_hi
#   id = channel (0-252), g = goal position in ticks, 4 bytes little-endian (two's complement),
#   X series address 116; stuffed per the specification; CRC-16/UMTS over everything before it.
#   bytes per frame: 14 + 5J (goals 0-65535 can never need stuffing); when servo.ticks.min < 0
#   (extended position mode) at most one stuffed byte per joint: the budget is 14 + 6J.
"""Dynamixel X-series frames (Protocol 2.0 Sync Write, CRC-16, byte stuffing)."""

from __future__ import annotations

import numpy as np

from gaitc.protocols import dynamixel as dxl
from gaitc.targets._wire import channels, check_row, wire_target
from gaitc.types import Profile


def encode_frame(units_row: np.ndarray, profile: Profile) -> bytes:
    """units_row: (J,) goal positions in ticks -> one Sync Write packet."""
    row = check_row(units_row, profile)
    ids = channels(profile, "dynamixel2", 0, 252, "ID")
    return dxl.sync_write_goal_position2(list(zip(ids, row, strict=True)))


def bytes_per_frame(profile: Profile) -> int:
    n = len(profile.joints)
    negative = any(j.servo.ticks is not None and j.servo.ticks.min < 0 for j in profile.joints)
    return 14 + (6 if negative else 5) * n


TARGET = wire_target(
    "dynamixel2", "ticks", "ROBOTIS Dynamixel Protocol 2.0 Sync Write of Goal Position (X series)",
    encode_frame, bytes_per_frame,
)

# Target `lx16a`: one frame as Hiwonder/LewanSoul LX-16A moves, one packet per joint.
#
#   frame := (55 55 id 07 01 pos_lo pos_hi t_lo t_hi chk){J}     MOVE_TIME_WRITE, joints head first
#   id = channel (0-253); pos 0-1000 ticks (500 = centre, 1000 over 240 deg: per_turn 1500);
#   t = the frame period in whole ms (0-30000); chk = ~(id + len + cmd + params) & 0xFF.
#   bytes per frame: 10J (115200 baud).
"""LX-16A frames (MOVE_TIME_WRITE per servo)."""

from __future__ import annotations

import numpy as np

from gaitc.protocols import lx16a as proto
from gaitc.targets import calibration
from gaitc.targets._wire import channels, check_row, frame_period_ms, wire_target
from gaitc.types import Profile


def encode_frame(units_row: np.ndarray, profile: Profile, *, period_ms: float | None = None) -> bytes:
    """units_row: (J,) positions 0-1000 -> one MOVE_TIME_WRITE per joint, move time one frame period."""
    row = check_row(units_row, profile)
    ids = channels(profile, "lx16a", 0, 253, "ID")
    t = (frame_period_ms(profile.controller.rate) if period_ms is None
         else int(calibration.round_half_away(np.array(period_ms))))
    return b"".join(proto.move_time_write(i, pos, t) for i, pos in zip(ids, row, strict=True))


def bytes_per_frame(profile: Profile) -> int:
    return 10 * len(profile.joints)


def limits(profile: Profile) -> tuple[int, int]:
    return 0, proto.MAX_POSITION


TARGET = wire_target(
    "lx16a", "ticks", "Hiwonder LX-16A bus servos, MOVE_TIME_WRITE per servo",
    encode_frame, bytes_per_frame, limits, "the LX-16A positions", timed=True,
)

# Target `ssc32`: Lynxmotion SSC-32 / SSC-32U command lines, one timed group move per frame.
#
#   file  := line{T}
#   line  := ("#" ch "P" pw){J} "T" ms CR     joints head first; ch 0-31; pw whole us 500-2500
#   ms    := the frame period in whole ms (nearest, ties away from zero): every servo of the group
#            arrives together when the next line is due
#   The file is also the wire stream: sent line by line at the frame rate, it plays the gait.
#   bytes per frame: sum over joints of (2 + digits(ch) + digits(pw)) + 2 + digits(ms);
#   with 4-digit pulses and T100: 7J + (channels >= 10) + 5.
"""SSC-32 group moves: the file target and the wire protocol are the same bytes."""

from __future__ import annotations

import numpy as np

from gaitc.protocols import ssc32 as proto
from gaitc.targets import calibration
from gaitc.targets._wire import channels, check_row, frame_period_ms, wire_target
from gaitc.types import Profile


def _time_ms(profile: Profile, period_ms: float | None) -> int:
    if period_ms is None:
        return frame_period_ms(profile.controller.rate)
    return int(calibration.round_half_away(np.array(period_ms)))


def encode_frame(units_row: np.ndarray, profile: Profile, *, period_ms: float | None = None) -> bytes:
    """units_row: (J,) pulse widths us -> one ``#chPpw...T<ms>`` line.

    ``period_ms``: the group move time (default: one period of ``controller.rate``).
    """
    row = check_row(units_row, profile)
    chans = channels(profile, "ssc32", 0, proto.MAX_CHANNEL)
    return proto.group_move([(ch, pw, None) for ch, pw in zip(chans, row, strict=True)], _time_ms(profile, period_ms))


def bytes_per_frame(profile: Profile) -> int:
    """The longest line a frame can take at ``controller.rate`` (pulse widths of the most digits)."""
    chans = channels(profile, "ssc32", 0, proto.MAX_CHANNEL)
    widest = np.minimum(calibration.unit_map(profile, "us").hi_int, proto.MAX_PULSE)
    per_joint = sum(2 + len(str(ch)) + len(str(int(pw))) for ch, pw in zip(chans, widest, strict=True))
    return per_joint + 2 + len(str(_time_ms(profile, None)))


def limits(profile: Profile) -> tuple[int, int]:
    return proto.MIN_PULSE, proto.MAX_PULSE


TARGET = wire_target(
    "ssc32", "us", "Lynxmotion SSC-32 command lines, one timed group move per frame (file and wire)",
    encode_frame, bytes_per_frame, limits, "the SSC-32's pulse range", timed=True, suffix=".txt",
)

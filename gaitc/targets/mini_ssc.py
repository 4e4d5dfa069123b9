# Target `mini-ssc`: one frame for a Scott Edwards Mini SSC II (or a Maestro in Mini SSC mode).
#
#   frame  := (FF servo position){J}     joints head first; servo = channel (0-254), position 0-254
#   position 127 = middle of the servo's range; 0 and 254 = its ends, unless
#   controller.options.ssc_pulse: [P0, P254] gives the pulse widths at positions 0 and 254.
#   bytes per frame: 3J (8 servos at 9600 baud: 24 bytes, at most 40 frames/s).
"""Mini SSC II frames: the chapter robot's 8-servo serial controller."""

from __future__ import annotations

import numpy as np

from gaitc.protocols import minissc
from gaitc.targets._wire import channels, check_row, wire_target
from gaitc.types import Profile


def encode_frame(units_row: np.ndarray, profile: Profile) -> bytes:
    """units_row: (J,) Mini SSC positions 0-254 -> 3 bytes per joint."""
    row = check_row(units_row, profile)
    chans = channels(profile, "mini-ssc", 0, 254, "servo number")
    return b"".join(minissc.packet(ch, pos) for ch, pos in zip(chans, row, strict=True))


def bytes_per_frame(profile: Profile) -> int:
    return minissc.BYTES_PER_SERVO * len(profile.joints)


TARGET = wire_target(
    "mini-ssc", "ssc", "Scott Edwards Mini SSC II (FF servo position), the chapter's 8-servo controller",
    encode_frame, bytes_per_frame,
)

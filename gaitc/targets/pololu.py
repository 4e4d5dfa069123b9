# Target `pololu`: one frame in the Pololu protocol (Maestro with a device number; daisy-chain safe).
#
#   frame   := command+                          channels in ascending order
#   command := AA dev 1F n first (lo hi){n}      Set Multiple Targets, runs of >= 2 channels (Mini only)
#            | AA dev 04 ch lo hi                Set Target otherwise
#            (+ one CRC-7 byte after each command when controller.crc)
#   dev = controller.device (default 12); targets in quarter-microseconds.
#   bytes per frame: Mini, channels contiguous: 5 + 2J; otherwise 6J; + 1 per command with CRC.
"""Pololu-protocol Maestro frames: the compact frames with ``AA device`` before each command."""

from __future__ import annotations

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.targets._wire import wire_target
from gaitc.targets.maestro import encode, frame_bytes, limits
from gaitc.types import Profile


def device(profile: Profile) -> int:
    dev = profile.controller.device
    if not 0 <= dev <= 127:
        raise InputError(f"Pololu device number {dev} must be 0-127",
                         Location(profile.source or profile.name, key="controller.device"))
    return dev


def encode_frame(units_row: np.ndarray, profile: Profile) -> bytes:
    """units_row: (J,) quarter-microseconds -> the Pololu-protocol bytes of one frame."""
    return encode(units_row, profile, device(profile), "pololu")


def bytes_per_frame(profile: Profile) -> int:
    return frame_bytes(profile, True, "pololu")


TARGET = wire_target(
    "pololu", "qus", "Pololu Maestro, Pololu protocol with device number (daisy-chain safe)",
    encode_frame, bytes_per_frame, limits, "the Maestro's 14-bit targets",
)

"""Traveling wave in the vertical (pitch) plane, eq. 33 (chapter section 3)."""

from __future__ import annotations

import numpy as np

from gaitc.kinds.serpenoid import serpenoid_angles
from gaitc.types import Kind, Profile, Segment


def angles(segment: Segment, profile: Profile, s: np.ndarray) -> np.ndarray:
    """(T, J) rad: eq. 33 on the pitch joints; other joints hold their offset."""
    return serpenoid_angles(segment, profile, s, ("pitch",), traveling=True)


KIND = Kind(
    name="traveling-wave",
    description="Traveling wave in the vertical (pitch) plane, eq. 33 (chapter section 3)",
    planes=("pitch",),
    angles=angles,
)

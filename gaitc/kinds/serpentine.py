"""Serpentine: serpenoid wave in the ground (yaw) plane, eq. 33; needs wheels or anisotropic friction."""

from __future__ import annotations

import numpy as np

from gaitc.kinds.serpenoid import serpenoid_angles
from gaitc.types import Kind, Profile, Segment


def angles(segment: Segment, profile: Profile, s: np.ndarray) -> np.ndarray:
    """(T, J) rad: eq. 33 on the yaw joints; other joints hold their offset."""
    return serpenoid_angles(segment, profile, s, ("yaw",), traveling=True)


KIND = Kind(
    name="serpentine",
    description="Serpentine: the serpenoid wave in the ground (yaw) plane, eq. 33 (needs wheels)",
    planes=("yaw",),
    angles=angles,
)

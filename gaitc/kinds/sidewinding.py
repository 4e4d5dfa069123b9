"""Sidewinding: eq. 33 on both planes, the yaw wave shifted by ``phase`` (chapter section 4.1)."""

from __future__ import annotations

import numpy as np

from gaitc.kinds.serpenoid import serpenoid_angles
from gaitc.types import Kind, Profile, Segment


def angles(segment: Segment, profile: Profile, s: np.ndarray) -> np.ndarray:
    """(T, J) rad: traveling serpenoid waves in pitch and yaw, yaw shifted by ``phase``."""
    return serpenoid_angles(segment, profile, s, ("pitch", "yaw"), traveling=True)


KIND = Kind(
    name="sidewinding",
    description="Sidewinding: traveling waves in pitch and yaw shifted by phase, eq. 33",
    planes=("pitch", "yaw"),
    angles=angles,
    phase=True,
)

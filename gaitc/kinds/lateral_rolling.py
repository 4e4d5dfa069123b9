"""Lateral rolling (flapping, linear rolling, curved rolling): eq. 34, chapter section 4.

No phase between joints: every joint of a plane bends alike, the yaw wave shifted by ``phase``
(the chapter uses +-90 deg). The presets are section 4.2's values for its robot (L = 0.7 m,
n_theta = n_phi = 4).
"""

from __future__ import annotations

import numpy as np

from gaitc.kinds.serpenoid import serpenoid_angles
from gaitc.types import Kind, Profile, Segment

PRESETS = {
    "flapping": {"amplitude": "pi/18", "waves": 1, "phase": "90deg"},
    "linear-rolling": {"amplitude": "pi/6", "waves": 0.5, "phase": "90deg"},
    "curved-rolling": {"amplitude": "pi/3", "waves": 1, "phase": "90deg"},
}


def angles(segment: Segment, profile: Profile, s: np.ndarray) -> np.ndarray:
    """(T, J) rad: eq. 34 in pitch and yaw."""
    return serpenoid_angles(segment, profile, s, ("pitch", "yaw"), traveling=False)


KIND = Kind(
    name="lateral-rolling",
    description="Lateral rolling, eq. 34: presets flapping, linear-rolling, curved-rolling",
    planes=("pitch", "yaw"),
    angles=angles,
    phase=True,
    presets=PRESETS,
)

"""Lateral rolling (flapping, linear rolling, curved rolling): eq. 34, chapter section 4.

No phase between joints: every joint of a plane bends alike, the yaw wave shifted by ``phase``
(the chapter uses +-90 deg). The presets are section 4.2's values for its robot (L = 0.7 m,
n_theta = n_phi = 4).
"""

from __future__ import annotations

from gaitc.kinds.serpenoid import serpenoid_kind

PRESETS = {
    "flapping": {"amplitude": "pi/18", "waves": 1, "phase": "90deg"},
    "linear-rolling": {"amplitude": "pi/6", "waves": 0.5, "phase": "90deg"},
    "curved-rolling": {"amplitude": "pi/3", "waves": 1, "phase": "90deg"},
}

KIND = serpenoid_kind(
    "lateral-rolling", "Lateral rolling, eq. 34: presets flapping, linear-rolling, curved-rolling",
    ("pitch", "yaw"), traveling=False, phase=True, presets=PRESETS)

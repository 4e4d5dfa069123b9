"""Serpentine: serpenoid wave in the ground (yaw) plane, eq. 33; needs wheels or anisotropic friction."""

from __future__ import annotations

from gaitc.kinds.serpenoid import serpenoid_kind

KIND = serpenoid_kind(
    "serpentine", "Serpentine: the serpenoid wave in the ground (yaw) plane, eq. 33 (needs wheels)",
    ("yaw",), traveling=True)

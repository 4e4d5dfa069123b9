"""Sidewinding: eq. 33 on both planes, the yaw wave shifted by ``phase`` (chapter section 4.1)."""

from __future__ import annotations

from gaitc.kinds.serpenoid import serpenoid_kind

KIND = serpenoid_kind(
    "sidewinding", "Sidewinding: traveling waves in pitch and yaw shifted by phase, eq. 33",
    ("pitch", "yaw"), traveling=True, phase=True)

"""Traveling wave in the vertical (pitch) plane, eq. 33 (chapter section 3)."""

from __future__ import annotations

from gaitc.kinds.serpenoid import serpenoid_kind

KIND = serpenoid_kind(
    "traveling-wave", "Traveling wave in the vertical (pitch) plane, eq. 33 (chapter section 3)",
    ("pitch",), traveling=True)

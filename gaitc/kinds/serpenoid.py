"""The serpenoid joint-angle formulas shared by the kinds (chapter eqs. 33 and 34).

For joint ``i`` (1, 2, ... from the head within its plane) of a plane with ``n`` (the chapter's n
for that plane), body length L, K waves and winding angle alpha:

    eq. 33 (traveling):  q_i(s) = -2 alpha sin(K pi / n) sin(2 K pi s / L + 2 K pi i / n + shift)
    eq. 34 (rolling):    q_i(s) = -2 alpha sin(K pi / n) sin(2 K pi s / L + shift)

``shift`` is the phase ``delta phi`` on the yaw plane and 0 on the pitch plane.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

import numpy as np

from gaitc.types import Axis, Kind, Profile, Segment


def plane_wave(s: np.ndarray, segment: Segment, axis: Axis, index: np.ndarray, traveling: bool) -> np.ndarray:
    """(T, P) rad for the P joints of one plane with 1-based in-plane ``index`` (P,)."""
    alpha = segment.amplitude[axis]
    n = segment.n[axis]
    k = segment.waves
    amp = -2.0 * alpha * np.sin(k * np.pi / n)
    shift = segment.phase if axis == "yaw" else 0.0
    spatial = (2.0 * k * np.pi / n) * index if traveling else np.zeros(index.shape)
    out = np.add.outer((2.0 * k * np.pi / segment.length) * s, spatial + shift)
    np.sin(out, out=out)
    out *= amp
    return out


def serpenoid_angles(segment: Segment, profile: Profile, s: np.ndarray, planes: tuple[Axis, ...],
                     traveling: bool) -> np.ndarray:
    """(T, J) rad: the serpenoid wave on ``planes``, each joint's plane ``offset`` added, others held."""
    angles = np.empty((s.shape[0], len(profile.joints)))
    for axis in ("pitch", "yaw"):
        cols = profile.joints_in(axis)
        if not cols:
            continue
        if axis in planes:
            wave = plane_wave(s, segment, axis, np.arange(1, len(cols) + 1, dtype=float), traveling)
            if len(cols) == angles.shape[1]:
                angles = wave
            else:
                angles[:, cols] = wave
        else:
            angles[:, cols] = 0.0
        if segment.offset[axis]:
            angles[:, cols] += segment.offset[axis]
    return angles


def serpenoid_kind(name: str, description: str, planes: tuple[Axis, ...], *, traveling: bool,
                   phase: bool = False, presets: Mapping[str, Mapping[str, object]] | None = None) -> Kind:
    """A kind whose angles are the serpenoid wave on ``planes``: eq. 33 when ``traveling``, else eq. 34.

    The four built-in kinds differ only in these constants, so each is one call of this (the angles are a
    partial of ``serpenoid_angles``: picklable for the sweep's workers, unlike a closure)."""
    return Kind(name=name, description=description, planes=planes,
                angles=partial(serpenoid_angles, planes=planes, traveling=traveling),
                phase=phase, presets=presets or {})

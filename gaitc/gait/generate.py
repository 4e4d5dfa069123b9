"""Generate: a Plan and its Profile -> a Trajectory (one kind per segment, blends between them).

Consecutive segments are joined by a cubic Hermite blend of length ``plan.blend`` that matches the
angle and the angular velocity at both ends, so there is no jump in either.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gaitc.gait.motion import curve_parameter, sample_times
from gaitc.kinds import KINDS
from gaitc.types import JointInfo, Plan, Profile, Provenance, Segment, Trajectory


def segment_angles(segment: Segment, profile: Profile, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """(s (T,) m, angles (T, J) rad) of one segment sampled at ``rate`` from t = 0 to its duration."""
    t = sample_times(segment.motion.duration, rate)
    s = curve_parameter(t, segment.motion)
    return s, KINDS.get(segment.kind).angles(segment, profile, s)


def hermite_blend(q0: np.ndarray, v0: np.ndarray, q1: np.ndarray, v1: np.ndarray, duration: float,
                  count: int) -> np.ndarray:
    """(count, J) rad: interior samples of the cubic from (q0, v0) at 0 to (q1, v1) at ``duration``.

    q0, q1: (J,) rad; v0, v1: (J,) rad/s. Samples are at duration * k / (count + 1), k = 1..count.
    """
    u = (np.arange(1, count + 1) / (count + 1))[:, None]
    h00 = 2 * u**3 - 3 * u**2 + 1
    h10 = u**3 - 2 * u**2 + u
    h01 = -2 * u**3 + 3 * u**2
    h11 = u**3 - u**2
    return h00 * q0 + h10 * duration * v0 + h01 * q1 + h11 * duration * v1


def generate(plan: Plan, profile: Profile) -> Trajectory:
    """The trajectory of a resolved plan: (T, J) rad at ``plan.rate``, head first."""
    rate = plan.rate
    pieces: list[np.ndarray] = []
    curve: list[np.ndarray] = []
    bounds = []
    start = 0
    for i, segment in enumerate(plan.segments):
        s, angles = segment_angles(segment, profile, rate)
        if i > 0:
            prev = pieces[-1]
            count = max(int(round(plan.blend * rate)) - 1, 0)
            if count:
                v0 = (prev[-1] - prev[-2]) * rate if len(prev) > 1 else np.zeros(prev.shape[1])
                v1 = (angles[1] - angles[0]) * rate if len(angles) > 1 else np.zeros(angles.shape[1])
                blend = hermite_blend(prev[-1], v0, angles[0], v1, (count + 1) / rate, count)
                pieces.append(blend)
                curve.append(np.full(count, np.nan))
                start += count
        bounds.append({"label": segment.label, "kind": segment.kind, "start": start / rate,
                       "end": (start + len(angles) - 1) / rate})
        pieces.append(angles)
        curve.append(s)
        start += len(angles)
    angles = pieces[0] if len(pieces) == 1 else np.concatenate(pieces)
    time = np.arange(angles.shape[0], dtype=float) / rate
    joints = tuple(JointInfo(j.name, j.axis) for j in profile.joints)
    provenance = Provenance(plan.gait, plan.digest, profile.name, profile.digest, plan.source)
    meta: dict[str, Any] = {"environment": dict(plan.environment), "segments": bounds,
                            "description": plan.description}
    if plan.counter_example:
        meta["counter_example"] = plan.counter_example
    if plan.notes:
        meta["notes"] = list(plan.notes)
    if not plan.is_sequence:
        meta["kind"] = plan.segments[0].kind
        meta["speed"] = plan.segments[0].motion.cruise
    parameter = None if plan.is_sequence else curve[0]
    return Trajectory(time, angles, joints, rate, provenance, parameter, meta)

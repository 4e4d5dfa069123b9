"""Servo limits: angle range (after calibration), angular speed and angular acceleration.

Everything is vectorised over time and joints. Rates are those of the commanded sequence itself:
a servo told to go from ``q[k]`` to ``q[k+1]`` in one frame must move at ``(q[k+1] - q[k]) / dt``
(forward differences, attributed to the frame where the move starts); accelerations are the
second differences of the frames (attributed to the middle frame). Both are exact for the
piecewise motion a controller is sent, and do not smooth away a step a servo could not follow.
"""

from __future__ import annotations

import math

import numpy as np

from gaitc._record import record
from gaitc.check.findings import joint_finding
from gaitc.types import Finding, Profile, Trajectory

NEAR_RANGE = math.radians(10.0)  # rad: closer than this to a range end draws a warning
_REL_TOL = 1e-9


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Motion:
    """What the servos are asked to do.

    servo_angle: (T, J) rad, ``sign * joint_angle + offset``
    speed:       (T-1, J) rad/s, signed frame-to-frame rate, at ``speed_time`` (T-1,) s
    accel:       (T-2, J) rad/s^2, signed second difference, at ``accel_time`` (T-2,) s
    """

    servo_angle: np.ndarray
    speed: np.ndarray
    speed_time: np.ndarray
    accel: np.ndarray
    accel_time: np.ndarray

    def peak_speed(self) -> np.ndarray:
        """(J,) rad/s, largest |speed| per joint (0 for a single frame)."""
        return _peak_abs(self.speed, self.servo_angle.shape[1])

    def peak_accel(self) -> np.ndarray:
        """(J,) rad/s^2, largest |accel| per joint (0 for fewer than three frames)."""
        return _peak_abs(self.accel, self.servo_angle.shape[1])


def _peak_abs(x: np.ndarray, joints: int) -> np.ndarray:
    return np.abs(x).max(axis=0) if x.shape[0] else np.zeros(joints)


def servo_angles(angles: np.ndarray, profile: Profile) -> np.ndarray:
    """(T, J) rad servo angles from joint angles (T, J) rad through the profile's calibration."""
    sign = np.array([j.sign for j in profile.joints], dtype=float)
    offset = np.array([j.offset for j in profile.joints], dtype=float)
    return angles * sign + offset


def motion(traj: Trajectory, profile: Profile) -> Motion:
    """Servo angles, frame-to-frame speeds and accelerations of ``traj`` on ``profile``."""
    servo = servo_angles(traj.angles, profile)
    t = traj.time
    h = np.diff(t)
    speed = np.diff(servo, axis=0) / h[:, None]
    if len(t) >= 3:
        accel = 2.0 * np.diff(speed, axis=0) / (h[1:] + h[:-1])[:, None]
    else:
        accel = np.zeros((0, servo.shape[1]))
    return Motion(servo, speed, t[:-1], accel, t[1:-1])


def _over(x: np.ndarray, hi: np.ndarray, lo: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per joint for x (T, J) against bounds lo/hi (J,): (any violation, first index, worst index)."""
    scale = np.maximum(np.abs(hi), np.where(np.isfinite(lo), np.abs(lo), 0.0))
    tol = _REL_TOL * np.maximum(1.0, np.where(np.isfinite(scale), scale, 0.0))
    excess = np.maximum(x - hi, lo - x)
    mask = excess > tol
    return mask.any(axis=0), mask.argmax(axis=0), excess.argmax(axis=0)


def check_angles(m: Motion, traj: Trajectory, profile: Profile, near: float = NEAR_RANGE) -> list[Finding]:
    """``angle-range`` errors where a servo angle leaves its range; ``angle-near-range`` warnings
    where it comes within ``near`` rad of an end (how close the gait comes to the servo's stops)."""
    lo = np.array([j.servo.range[0] for j in profile.joints])
    hi = np.array([j.servo.range[1] for j in profile.joints])
    bad, first, worst = _over(m.servo_angle, hi, lo)
    top, bottom = m.servo_angle.max(axis=0), m.servo_angle.min(axis=0)
    margin = np.minimum(hi - top, bottom - lo)
    out: list[Finding] = []
    for j, joint in enumerate(profile.joints):
        v = float(m.servo_angle[worst[j], j])
        end = float(hi[j] if v > hi[j] else lo[j])
        rng = f"[{math.degrees(lo[j]):.1f}°, {math.degrees(hi[j]):.1f}°]"
        if bad[j]:
            t0 = float(traj.time[first[j]])
            out.append(joint_finding(
                "angle-range", "error",
                f"servo angle {math.degrees(v):.1f}° outside range {rng} (first at t={t0:.3f} s, "
                f"worst at t={traj.time[worst[j]]:.3f} s)",
                j, joint.name, time=t0, value=v, limit=end, unit="rad",
            ))
        elif margin[j] < near:
            near_val = float(top[j] if hi[j] - top[j] <= bottom[j] - lo[j] else bottom[j])
            k = int(np.argmax(m.servo_angle[:, j] == near_val))
            end = float(hi[j] if near_val == top[j] else lo[j])
            out.append(joint_finding(
                "angle-near-range", "warning",
                f"servo angle reaches {math.degrees(near_val):.1f}°, {math.degrees(margin[j]):.1f}° from "
                f"the end of range {rng} (t={traj.time[k]:.3f} s)",
                j, joint.name, time=float(traj.time[k]), value=near_val, limit=end, unit="rad",
            ))
    return out


def _check_rate(
    x: np.ndarray, times: np.ndarray, limit: np.ndarray, profile: Profile, code: str, unit: str, what: str
) -> list[Finding]:
    if x.shape[0] == 0:
        return []
    bad, first, worst = _over(np.abs(x), limit, np.full_like(limit, -np.inf))
    out = []
    for j in np.flatnonzero(bad):
        joint = profile.joints[j]
        v, t0 = float(abs(x[worst[j], j])), float(times[first[j]])
        out.append(joint_finding(
            code, "error",
            f"{what} {math.degrees(v):.0f}°/{unit} exceeds the servo's {math.degrees(limit[j]):.0f}°/{unit} "
            f"(first at t={t0:.3f} s, worst at t={times[worst[j]]:.3f} s)",
            int(j), joint.name, time=t0, value=v, limit=float(limit[j]), unit=f"rad/{unit}",
        ))
    return out


def check_speed(m: Motion, profile: Profile) -> list[Finding]:
    """``speed`` errors where |frame-to-frame rate| exceeds the servo's ``max_speed``."""
    limit = np.array([j.servo.max_speed for j in profile.joints], dtype=float)
    return _check_rate(m.speed, m.speed_time, limit, profile, "speed", "s", "speed")


def check_accel(m: Motion, profile: Profile) -> list[Finding]:
    """``accel`` errors where |acceleration| exceeds ``max_accel`` (joints without one are skipped)."""
    limit = np.array(
        [np.inf if j.servo.max_accel is None else j.servo.max_accel for j in profile.joints], dtype=float
    )
    return _check_rate(m.accel, m.accel_time, limit, profile, "accel", "s^2", "acceleration")


def check_limits(traj: Trajectory, profile: Profile) -> tuple[Motion, list[Finding]]:
    """All servo-limit findings of ``traj`` on ``profile``, with the motion they were computed from."""
    m = motion(traj, profile)
    return m, check_angles(m, traj, profile) + check_speed(m, profile) + check_accel(m, profile)

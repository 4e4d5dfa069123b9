"""The servos as the torque engines see them: a spring and a damper about each joint's command.

A position servo gives ``kp (q_ref - q) + kv (qdot_ref - qdot)`` up to its stall torque:

* ``kp = stall_torque / stall_deflection`` (the profile's ``servo.stall_deflection``: how far it
  yields off its target at stall);
* ``kv`` = the profile's ``servo.damping`` where it gives one; else critical damping of the lighter
  side of the straight body about the joint, ``2 sqrt(kp (I_side + armature))`` -- a servo tuned to
  settle the largest load it swings on its own side without overshoot, the controller designer's
  rule (docs/dynamics.md, "The servos' damping").

``gaitc.sim`` builds its MuJoCo position servos from ``stiffness`` and ``damping``; ``check``
reports both. (The built-in estimator models the stiffness, not the damping: docs/dynamics.md.)
"""

from __future__ import annotations

import numpy as np

from gaitc.types import Profile

#: kg m^2, a servo's reflected rotor inertia at the output when nothing says otherwise (MuJoCo's
#: joint armature in ``gaitc.sim``; part of the default damping's inertia)
ARMATURE = 1e-4


def side_inertia(profile: Profile) -> np.ndarray:
    """(J,) kg m^2: inertia of the lighter side of the straight body about each joint's axis."""
    links = profile.links
    n = len(links)
    out = np.zeros(len(profile.joints))
    for j, joint in enumerate(profile.joints):
        axis = 1 if joint.axis == "pitch" else 2

        def about(indices: range, start: float, sign: float, axis: int = axis) -> float:
            total, pos = 0.0, start
            for k in indices:
                length = links[k].length
                centre = pos + sign * length / 2
                total += links[k].mass * centre**2 + links[k].inertia[axis]
                pos += sign * length
            return total

        head_side = about(range(j, -1, -1), 0.0, 1.0)
        tail_side = about(range(j + 1, n), 0.0, 1.0)
        out[j] = min(head_side, tail_side)
    return out


def stiffness(profile: Profile) -> np.ndarray:
    """(J,) N m/rad: each servo's ``stall_torque / stall_deflection``."""
    return np.array([j.servo.stall_torque / j.servo.stall_deflection for j in profile.joints], dtype=float)


def damping(profile: Profile, kp: np.ndarray | None = None, armature: float = ARMATURE) -> np.ndarray:
    """(J,) N m s/rad: each servo's ``servo.damping``, or where the profile gives none critical
    damping of the lighter side about the joint on the stiffness ``kp`` (J,) (default: ``stiffness``)."""
    k = stiffness(profile) if kp is None else np.asarray(kp, dtype=float)
    rule = 2.0 * np.sqrt(k * (side_inertia(profile) + armature))
    given = np.array([np.nan if j.servo.damping is None else j.servo.damping for j in profile.joints], dtype=float)
    return np.where(np.isnan(given), rule, given)

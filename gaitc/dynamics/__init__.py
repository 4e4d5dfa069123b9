"""The built-in torque estimator (the chapter's section 3, generalised to spatial bodies).

In: a ``Trajectory``, its ``Profile`` and an ``Environment`` (the floor); out: a ``TorqueEstimate``
(joint torques, contact and normal forces, power, energy per distance, the friction the gait
needs) and, from ``kinematics``, the link frames of every time step that the check, the MuJoCo
model and the plots share.

    estimate(traj, profile, env, friction_model="stick", window=0.02) -> TorqueEstimate

Modules by what they do: ``environment`` (the floor), ``contact`` (rest on the floor, compliant
normal-force split), ``friction`` (the ``stick`` and ``chapter`` models and the body's travel),
``newton_euler`` (world motion by finite differences, the O(n) joint sweep), ``estimator`` (the
entry point and the derived figures). Derivation and comparison with the chapter: docs/dynamics.md.
"""

from gaitc.dynamics.environment import DEFAULT_FRICTION, Environment
from gaitc.dynamics.estimator import FRICTION_MODELS, TorqueEstimate, estimate, windowed

__all__ = ["DEFAULT_FRICTION", "FRICTION_MODELS", "Environment", "TorqueEstimate", "estimate", "windowed"]

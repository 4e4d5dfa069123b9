"""Physics check of a gait in MuJoCo (the optional ``sim`` extra: ``pip install 'gaitc[sim]'``).

In: a ``Profile``, a ``Trajectory`` and the simulation settings; out: MJCF and URDF text and a
``SimResult`` (what the body did: travel, heading, obstacles crossed, joint torques). With the
estimator it is the physics stage; the check's ``mujoco`` engine calls it.

``mjcf`` writes an MJCF model of a profile (one box body per link, hinge joints on the profile's
axes with the conventions of ``gaitc.dynamics.kinematics``, position servos limited to their stall torque,
a floor, bars and a slope); ``run`` drives that model along a compiled trajectory and measures
what the robot actually did (``gaitc.cli.sim_render`` shows the result as tables or JSON).

MuJoCo is imported lazily, only by the functions that need it, so that the rest of gaitc (and
``gaitc --help``) works without it.
"""

from __future__ import annotations

from types import ModuleType

from gaitc.errors import GaitcError

INSTALL_HINT = "pip install 'gaitc[sim]'"


class MissingExtraError(GaitcError):
    """An optional dependency is not installed; the message says which extra brings it."""


def require_mujoco(purpose: str = "gaitc simulate") -> ModuleType:
    """The ``mujoco`` module, or a clear error (exit 2) saying how to install it.

    purpose: what needs it, for the message (``gaitc simulate``, ``gaitc check --engine mujoco``).
    """
    try:
        import mujoco
    except ImportError as exc:
        raise MissingExtraError(
            f"{purpose} needs the MuJoCo physics engine, which is not installed "
            f"({exc}); install it with: {INSTALL_HINT}"
        ) from None
    return mujoco

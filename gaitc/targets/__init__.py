"""Targets: what a Trajectory becomes for a controller (a file, or the bytes of a wire protocol).

In: a ``Trajectory`` (joint angles, rad) and its ``Profile``; out: bytes, a script or data file or
the frames of a wire protocol, through the one calibration (``calibration``: angles -> servo units)
and the encoders of ``gaitc.protocols``. A built-in target is one module here that defines
``TARGET = Target(...)`` and has its line in the name table of ``gaitc.registry`` (a lookup imports
that module alone); it imports neither this package's face nor the registry. Another package adds a
target through the ``gaitc.targets`` entry-point group: its module calls ``register``. File targets
implement ``render``; wire targets also implement ``encode_frame`` and ``bytes_per_frame`` so that
``check`` and ``stream`` can compute the line budget, and their ``render`` is the raw byte stream of
all frames. A target never imports the check, the estimator or the streaming stage.
"""

from __future__ import annotations

from gaitc.registry import TARGET_MODULES as BUILTIN
from gaitc.registry import TARGETS
from gaitc.types import Target

__all__ = ["BUILTIN", "TARGETS", "Target", "get_target", "register"]  # Target, register: for outside plug-ins

BUILTIN_MODULES: tuple[str, ...] = tuple(BUILTIN.values())


def register(target: Target) -> Target:
    """Add an outside plug-in's target to the registry (its module calls this when its entry point loads it)."""
    return TARGETS.register(target.name, target)


def get_target(name: str) -> Target:
    return TARGETS.get(name)

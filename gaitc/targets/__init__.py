"""Targets: what a Trajectory becomes for a controller (a file, or the bytes of a wire protocol).

A target is one module in this package (or in another package, through the ``gaitc.targets``
entry-point group) that builds a ``Target`` and calls ``register``; a built-in one also has its line
in ``BUILTIN`` (name -> module), so that looking a name up imports that module alone (a test holds the
table to the modules). File targets implement
``render``; wire targets also implement ``encode_frame`` and ``bytes_per_frame`` so that
``check`` and ``stream`` can compute the line budget, and their ``render`` is the raw byte
stream of all frames.
"""

from __future__ import annotations

from gaitc.registry import Registry
from gaitc.types import Target

__all__ = ["BUILTIN", "TARGETS", "Target", "get_target", "register"]  # Target, register: for outside plug-ins


#: built-in target name -> the module that registers it (imported only when that name is used)
BUILTIN: dict[str, str] = {
    "csv": "gaitc.targets.csv_file",
    "json": "gaitc.targets.json_file",
    "maestro-script": "gaitc.targets.maestro_script",
    "ssc32": "gaitc.targets.ssc32",
    "maestro": "gaitc.targets.maestro",
    "pololu": "gaitc.targets.pololu",
    "mini-ssc": "gaitc.targets.mini_ssc",
    "dynamixel2": "gaitc.targets.dynamixel2",
    "dynamixel1": "gaitc.targets.dynamixel1",
    "lx16a": "gaitc.targets.lx16a",
    "arduino": "gaitc.targets.arduino",
    "ros2-trajectory": "gaitc.targets.ros2_trajectory",
}
BUILTIN_MODULES: tuple[str, ...] = tuple(BUILTIN.values())

TARGETS: Registry[Target] = Registry("target", BUILTIN, "gaitc.targets")


def register(target: Target) -> Target:
    """Add a target to the registry; called by each target module on import."""
    return TARGETS.register(target.name, target)


def get_target(name: str) -> Target:
    return TARGETS.get(name)

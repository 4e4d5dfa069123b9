"""Targets: what a Trajectory becomes for a controller (a file, or the bytes of a wire protocol).

A target is one module in this package (or in another package, through the ``gaitc.targets``
entry-point group) that builds a ``Target`` and calls ``register``. File targets implement
``render``; wire targets also implement ``encode_frame`` and ``bytes_per_frame`` so that
``check`` and ``stream`` can compute the line budget, and their ``render`` is the raw byte
stream of all frames.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from gaitc.registry import Registry

if TYPE_CHECKING:
    import numpy as np

    from gaitc.model import Profile
    from gaitc.trajectory import Trajectory


@dataclass(frozen=True)
class Target:
    """One output format.

    name:        registry name (``--target``, ``--protocol``)
    kind:        ``file`` (a script or data file) or ``wire`` (bytes for a serial controller)
    suffix:      default file suffix
    unit:        the unit it speaks: rad, us, qus (quarter-us), ssc (0-254), ticks
    description: one line for ``gaitc list targets``
    render:      (trajectory, profile) -> the whole file or byte stream
    encode_frame: wire only: (units row (J,) ints in ``unit``, profile) -> bytes of one frame
    bytes_per_frame: wire only: (profile) -> bytes one frame of all joints takes on the line
    to_units:    wire only: (angles (T, J) rad, profile) -> (T, J) ints in ``unit``
    """

    name: str
    kind: Literal["file", "wire"]
    suffix: str
    unit: str
    description: str
    render: Callable[[Trajectory, Profile], bytes]
    encode_frame: Callable[[np.ndarray, Profile], bytes] | None = None
    bytes_per_frame: Callable[[Profile], int] | None = None
    to_units: Callable[[np.ndarray, Profile], np.ndarray] | None = None


BUILTIN_MODULES: tuple[str, ...] = (
    "gaitc.targets.csv_file",
    "gaitc.targets.json_file",
    "gaitc.targets.maestro_script",
    "gaitc.targets.ssc32",
    "gaitc.targets.maestro",
    "gaitc.targets.pololu",
    "gaitc.targets.mini_ssc",
    "gaitc.targets.dynamixel2",
    "gaitc.targets.dynamixel1",
    "gaitc.targets.lx16a",
    "gaitc.targets.arduino",
    "gaitc.targets.ros2_trajectory",
)

TARGETS: Registry[Target] = Registry("target", BUILTIN_MODULES, "gaitc.targets")


def register(target: Target) -> Target:
    """Add a target to the registry; called by each target module on import."""
    return TARGETS.register(target.name, target)


def get_target(name: str) -> Target:
    return TARGETS.get(name)

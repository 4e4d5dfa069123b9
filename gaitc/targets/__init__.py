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

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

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
    stream:      optional (trajectory, profile) -> the same bytes as an iterator of chunks, produced
                 block by block (written to the file as they come, without the whole text in memory)
    encode_frame: wire only: (units row (J,) ints in ``unit``, profile) -> bytes of one frame
    bytes_per_frame: wire only: (profile) -> bytes one frame of all joints takes on the line
    to_units:    wire only: (angles (T, J) rad, profile) -> (T, J) ints in ``unit``
    stream_checked: a target that records the check (json): (trajectory, profile, the check's summary
                 or None for not checked) -> its chunks (``output`` passes the summary)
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
    stream: Callable[[Trajectory, Profile], Iterator[bytes]] | None = None
    stream_checked: Callable[[Trajectory, Profile, Mapping[str, Any] | None], Iterator[bytes]] | None = None

    def output(self, traj: Trajectory, profile: Profile,
               check: Mapping[str, Any] | None = None) -> bytes | Iterator[bytes]:
        """What the target writes: its chunks where it streams, else the whole bytes. ``check``
        (``Report.summary()``, None: not checked) goes into the targets that record it."""
        if self.stream_checked is not None:
            return self.stream_checked(traj, profile, check)
        if self.stream is not None:
            return self.stream(traj, profile)
        return self.render(traj, profile)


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

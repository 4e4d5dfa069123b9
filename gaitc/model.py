"""The robot as gaitc sees it: links, joints with their servos and calibration, the controller.

All values are SI (m, kg, rad, s, N m); pulse widths are microseconds. Profiles are loaded from
YAML by ``gaitc.profile.load_profile``; these frozen types are what every stage receives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from gaitc.trajectory import Axis


@dataclass(frozen=True)
class Link:
    """A rigid body of the chain, head first. Its centre of mass is at its midpoint.

    length:  m, joint to joint along the body axis
    mass:    kg
    size:    (along, across, height) m, the box used for self-collision and simulation
    inertia: (Ixx, Iyy, Izz) kg m^2 about the centre of mass, x along the link, z up when lying flat
    """

    name: str
    length: float
    mass: float
    size: tuple[float, float, float]
    inertia: tuple[float, float, float]


@dataclass(frozen=True)
class Ticks:
    """Bus-servo position units: ``centre`` tick at servo angle 0, ``per_turn`` ticks per 2 pi."""

    centre: int
    per_turn: float
    min: int
    max: int


@dataclass(frozen=True)
class Servo:
    """One servo's limits and units. Angles are servo angles (after calibration)."""

    range: tuple[float, float]  # rad
    max_speed: float  # rad/s
    stall_torque: float  # N m
    torque_margin: float  # allowed fraction of stall torque
    max_accel: float | None = None  # rad/s^2, None = not limited
    pulse: tuple[float, float] | None = None  # us at the two ends of range (R/C servos)
    ticks: Ticks | None = None  # position units (bus servos)
    #: rad, how far the servo is pushed off its target when it gives its stall torque (its stiffness:
    #: stall_torque / stall_deflection N m/rad); the estimator's compliance and the simulation's kp
    stall_deflection: float = math.radians(3.0)

    @property
    def torque_limit(self) -> float:
        return self.torque_margin * self.stall_torque


@dataclass(frozen=True)
class Joint:
    """A joint between link j (head side) and link j+1 (tail side).

    Calibration: ``servo_angle = sign * joint_angle + offset``; ``home`` is a joint angle.
    """

    name: str
    axis: Axis
    servo: Servo
    offset: float = 0.0
    sign: int = 1
    home: float = 0.0


@dataclass(frozen=True)
class Controller:
    """The serial servo controller the robot is wired to.

    protocol: default wire target name (``gaitc list targets``)
    model:    controller model where it matters (Maestro: micro6, mini12, mini18, mini24)
    device:   Pololu-protocol device number (default 12)
    crc:      append the Maestro CRC-7 to each command
    end:      what streaming does when it stops: ``hold`` the last pose or go ``home`` slowly
    torque_after: after streaming, leave the servos holding (``on``) or let go (``off``: bus servos
                  torque off, Maestro and SSC-32 pulses off; a Mini SSC II cannot, it keeps holding)
    options:  target-specific settings (validated by the target)
    channels: the channel (bus ID, servo number) each joint is wired to, head first
    """

    protocol: str
    baud: int
    rate: float  # Hz
    model: str | None = None
    device: int = 12
    crc: bool = False
    end: str = "hold"
    torque_after: str = "on"
    options: dict = field(default_factory=dict, compare=False)
    channels: tuple[int, ...] = ()


@dataclass(frozen=True)
class Profile:
    """A robot: links head first (len = joints + 1), joints head first, its controller."""

    name: str
    description: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    controller: Controller
    source: str = ""
    digest: str = ""
    notes: str = ""

    def __post_init__(self) -> None:
        if len(self.controller.channels) != len(self.joints):
            raise ValueError(f"profile {self.name}: {len(self.controller.channels)} controller channels for "
                             f"{len(self.joints)} joints")

    @property
    def length(self) -> float:
        """Body length L, m (sum of link lengths)."""
        return float(sum(link.length for link in self.links))

    @property
    def mass(self) -> float:
        return float(sum(link.mass for link in self.links))

    def joints_in(self, axis: Axis) -> list[int]:
        """Indices (0-based, head first) of the joints bending in ``axis``."""
        return [j for j, joint in enumerate(self.joints) if joint.axis == axis]

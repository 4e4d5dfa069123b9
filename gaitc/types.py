"""The types that flow between the stages, and the two plug-in interfaces; nothing of gaitc imported.

files -> ``Profile`` (links, joints with their servos and calibration, the controller); gait ->
``Plan`` (``Segment``s, each with its ``Motion``) -> ``Trajectory`` (joint angles over time);
check -> ``Report`` (``Finding``s, a ``JointSummary`` per joint, the closest ``Clearance``); a gait
kind is a ``Kind`` and an output format a ``Target``. All values SI (m, kg, rad, s, N m); pulse
widths are microseconds. Frozen: every stage receives them, none changes them. This module is the
bottom of the import graph (tests/test_layering.py), so any module may import it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import asdict, field
from typing import Any, Literal, Protocol

import numpy as np

from gaitc._record import record

# ---------------------------------------------------------------------------------- the trajectory

Axis = Literal["pitch", "yaw"]


@record
class JointInfo:
    """A joint as the trajectory knows it: its name and the plane it bends in."""

    name: str
    axis: Axis


@record
class Provenance:
    """Where a trajectory came from: gait and profile names with content hashes."""

    gait: str
    gait_hash: str
    profile: str
    profile_hash: str
    source: str = ""  # the gait file path, or a description for hand-made sequences


@record
class Trajectory:
    """Joint angles over time.

    time:   (T,) s, strictly increasing, uniform at ``rate``
    angles: (T, J) rad, joint angles (before calibration), joints head first
    joints: J joint descriptions, head first
    s:      (T,) m, the serpenoid curve parameter (tail displacement along the curve) where the
            gait has one; None for sequences loaded from CSV/JSON. The chapter's friction model
            needs it (the body slides along its own curve at ds/dt).
    meta:   free-form facts a later stage may need (friction from the gait file, segment bounds).
    """

    time: np.ndarray
    angles: np.ndarray
    joints: tuple[JointInfo, ...]
    rate: float
    provenance: Provenance
    s: np.ndarray | None = None
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        # read-only views: no copy of a large angle table (the trajectory takes ownership of it)
        time = np.asarray(self.time, dtype=float).view()
        angles = np.asarray(self.angles, dtype=float).view()
        if angles.ndim != 2 or time.shape != (angles.shape[0],) or angles.shape[1] != len(self.joints):
            raise ValueError(
                f"trajectory shapes disagree: time {time.shape}, angles {angles.shape}, "
                f"{len(self.joints)} joints"
            )
        time.flags.writeable = False
        angles.flags.writeable = False
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "angles", angles)
        if self.s is not None:
            s = np.asarray(self.s, dtype=float).view()
            s.flags.writeable = False
            object.__setattr__(self, "s", s)

    @property
    def samples(self) -> int:
        return int(self.time.shape[0])

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0]) if self.samples > 1 else 0.0

    @property
    def dt(self) -> float:
        return 1.0 / self.rate

    def with_angles(self, angles: np.ndarray) -> Trajectory:
        """The same trajectory with other angles (e.g. clamped); shape must match."""
        return Trajectory(self.time, angles, self.joints, self.rate, self.provenance, self.s, dict(self.meta))


# --------------------------------------------------------------------------------------- the robot

@record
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


@record
class Ticks:
    """Bus-servo position units: ``centre`` tick at servo angle 0, ``per_turn`` ticks per 2 pi."""

    centre: int
    per_turn: float
    min: int
    max: int


@record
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
    #: N m s/rad at the output shaft, the servo's damping: the torque it gives against a speed off its
    #: command (kv); None: critical damping of the lighter side of the body about the joint
    #: (``gaitc.dynamics.servo.damping``); the simulation's kv
    damping: float | None = None

    @property
    def torque_limit(self) -> float:
        return self.torque_margin * self.stall_torque


@record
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


@record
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


@record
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


# ---------------------------------------------------------------------------------------- the plan

@record
class Motion:
    """cruise: |ds/dt| at cruise, m/s; duration, ramp: s; sign: +1 forward (s increases), -1 backward."""

    cruise: float
    duration: float
    ramp: float
    sign: int = 1

    @property
    def accel(self) -> float:
        return self.cruise / self.ramp if self.ramp > 0 else float("inf")

    @property
    def travel(self) -> float:
        """Total |s| covered, m."""
        return self.cruise * (self.duration - self.ramp)


@record
class Segment:
    """One gait segment in SI units. Per-plane values are dicts keyed 'pitch'/'yaw'."""

    kind: str
    amplitude: dict
    waves: float
    phase: float
    n: dict
    offset: dict
    motion: Motion
    length: float  # body length L, m
    label: str = ""


@record
class Plan:
    """A resolved gait: its segments in order, for one profile, at one sample rate."""

    gait: str
    description: str
    segments: tuple[Segment, ...]
    rate: float
    blend: float
    environment: dict
    counter_example: str | None
    source: str
    digest: str
    is_sequence: bool = False
    meta: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()  # what reading changed for the user to know (ramps shrunk to fit)

    @property
    def duration(self) -> float:
        """Seconds from the first sample to the last: the segments and the blends between them."""
        return sum(s.motion.duration for s in self.segments) + self.blend * max(len(self.segments) - 1, 0)


# --------------------------------------------------------------------------------------- the check

Severity = Literal["error", "warning", "info"]


SEVERITIES: tuple[Severity, ...] = ("error", "warning", "info")


@record
class Finding:
    """One result of a check.

    code:     stable identifier (``angle-range``, ``speed``, ``accel``, ``torque``, ``collision``, ...)
    severity: ``error`` fails the check; ``warning`` and ``info`` do not
    joint:    0-based joint index (head first) or None when the finding is not about one joint
    joint_name, chapter_joint: the joint's name and its number in the chapter's counting
    links:    the two link indices of a collision finding, head first, else None
    link_names: their names
    time:     s, the first time the condition holds (None when it does not depend on time)
    value:    the worst value found, in ``unit``
    limit:    the limit it is compared with, in ``unit``
    """

    code: str
    severity: Severity
    message: str
    joint: int | None = None
    joint_name: str | None = None
    chapter_joint: int | None = None
    links: tuple[int, int] | None = None
    link_names: tuple[str, str] | None = None
    time: float | None = None
    value: float | None = None
    limit: float | None = None
    unit: str = ""

    def __post_init__(self) -> None:
        if self.severity not in SEVERITIES:
            raise ValueError(f"severity must be one of {SEVERITIES}, not {self.severity!r}")

    @property
    def where(self) -> str:
        """Short human label: the joint with both numberings, or the two links."""
        if self.joint is not None:
            return f"joint {self.joint} {self.joint_name} (chapter {self.chapter_joint})"
        if self.link_names is not None:
            a, b = self.links or (None, None)
            return f"links {a} {self.link_names[0]} & {b} {self.link_names[1]}"
        return ""

    @property
    def text(self) -> str:
        """One line for people: where, then the message."""
        return f"{self.where}: {self.message}" if self.where else self.message

    def to_dict(self) -> dict:
        """JSON-ready dict with every field (tuples become lists, NaN/inf become None)."""
        out = asdict(self)
        for key in ("links", "link_names"):
            if out[key] is not None:
                out[key] = list(out[key])
        for key in ("time", "value", "limit"):
            out[key] = _finite(out[key])
        return out


def _finite(x: float | None) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if x == x and abs(x) != float("inf") else None


@record
class Clearance:
    """The closest non-adjacent pair over the whole trajectory (links, separation m, time s)."""

    links: tuple[int, int]
    separation: float
    time: float


@record
class JointSummary:
    """One joint's figures over the whole trajectory (SI units).

    peak_torque: sustained peak |torque| (window average), N m; raw_peak_torque unsmoothed;
    peak_time: s, when the sustained peak happens; peak_source: ``impact`` (a blow: at least
    ``engines.IMPACT_SHARE`` of the peak is gone in a 0.1 s average), ``sustained`` (a load held) or
    ``none`` (under 1 % of the stall torque);
    impact_share: that share; torque_limit = torque_margin x stall_torque, N m; stall_deflection:
    rad the servo yields off its target at stall torque (its stiffness, profile data); damping:
    N m s/rad, the servo's damping, MuJoCo's kv (the profile's ``servo.damping``, else the default rule).
    peak_angle: largest |joint angle|, rad; servo_min/servo_max: the servo angle's extremes, rad;
    range_margin: rad from the nearest range end (negative: outside the range).
    peak_speed/peak_accel: largest |servo rate| (frame to frame), rad/s and rad/s^2.
    peak_power: largest |mechanical power| tau x omega, W.
    """

    index: int
    name: str
    chapter_joint: int
    axis: str
    peak_torque: float
    raw_peak_torque: float
    rms_torque: float
    peak_time: float
    peak_source: str
    impact_share: float
    torque_limit: float
    stall_torque: float
    stall_deflection: float
    damping: float
    peak_speed: float
    max_speed: float
    peak_accel: float
    max_accel: float | None
    peak_angle: float
    servo_min: float
    servo_max: float
    range: tuple[float, float]
    range_margin: float
    peak_power: float


@record
class Report:
    """Findings (errors first, then by time), per-joint summaries and the gait's totals.

    energy_per_distance: J/m (eq. 32); distance: m moved; required_friction: the largest friction
    coefficient the gait needs (stick model) over time; settings: what the check assumed.
    """

    findings: tuple[Finding, ...]
    joints: tuple[JointSummary, ...]
    energy_per_distance: float
    distance: float
    required_friction: float
    settings: dict = field(default_factory=dict)
    clearance: Clearance | None = None

    @property
    def ok(self) -> bool:
        """True when no finding is an error."""
        return not self.errors

    @property
    def errors(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "error")

    @property
    def warnings(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "warning")

    def summary(self) -> dict:
        """A short form for embedding (e.g. the ``check`` key of a compiled sequence)."""
        return {
            "ok": self.ok,
            "errors": len(self.errors),
            "warnings": len(self.warnings),
            "codes": sorted({f.code for f in self.findings if f.severity != "info"}),
            "settings": _clean(self.settings),
        }

    def to_dict(self) -> dict:
        joints = []
        for j in self.joints:
            d = asdict(j)
            d["range"] = list(j.range)
            joints.append(d)
        clearance = None
        if self.clearance is not None:
            clearance = {"links": list(self.clearance.links), "separation": self.clearance.separation,
                         "time": self.clearance.time}
        out = _clean({
            "ok": self.ok,
            "findings": [f.to_dict() for f in self.findings],
            "joints": joints,
            "energy_per_distance": self.energy_per_distance,
            "distance": self.distance,
            "required_friction": self.required_friction,
            "clearance": clearance,
            "settings": self.settings,
        })
        assert isinstance(out, dict)
        return out

    def to_json(self, indent: int | None = 2) -> str:
        """The report as one JSON object (the output of ``gaitc check --json``)."""
        import json  # only --json needs it

        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


def _clean(x: object) -> object:
    """JSON-ready: floats that are not finite become None, numpy scalars plain Python, tuples lists."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if hasattr(x, "item"):  # numpy scalar
        x = x.item()
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    return x


# ------------------------------------------------------------------------------------ the plug-ins

@record
class Kind:
    """A gait kind.

    planes:  the joint planes it drives (joints in other planes hold their offset)
    phase:   whether ``phase`` (the yaw wave's shift) means anything for it
    presets: named parameter sets (raw YAML values, e.g. {"amplitude": "pi/18", "waves": 1})
    """

    name: str
    description: str
    planes: tuple[Axis, ...]
    angles: Callable[[Segment, Profile, np.ndarray], np.ndarray]
    phase: bool = False
    presets: Mapping[str, Mapping[str, object]] = field(default_factory=dict)


class ToUnits(Protocol):
    """A wire target's ``to_units``: angles (T, J) rad -> (T, J) ints in its unit; ``time`` (T,) s
    names the first sample out of range, ``clamp`` clips to the range instead of refusing."""

    def __call__(self, angles: np.ndarray, profile: Profile, *, time: np.ndarray | None = None,
                 clamp: bool = False) -> np.ndarray: ...


@record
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
    to_units: ToUnits | None = None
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

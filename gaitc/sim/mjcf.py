"""An MJCF model of a profile: the robot as MuJoCo sees it, plus floor, bars and slope.

Kinematic conventions are those of ``gaitc.dynamics.kinematics``: link ``k`` (head first) has its frame at
its head end ``p[k]``, x toward the head, y to the robot's left, z up when the body lies flat; it
spans ``p[k] .. p[k+1] = p[k] - length * x``. Joint ``j`` sits at ``p[j+1]`` between link ``j``
(parent) and link ``j+1`` (child); a pitch joint turns about the link y axis, a yaw joint about
the link z axis, by the right-hand rule, so ``R[j+1] = R[j] @ rot(axis, q[j])``. In MJCF that is
a chain of nested bodies, each child body at ``(-length, 0, 0)`` in its parent with the parent's
orientation at q = 0 and a hinge at its origin; the head link is the free root body.

Each link is one box (the profile's ``size``: along, across, height) centred at the link midpoint,
with the profile's mass and principal inertia about that midpoint. Adjacent links do not collide
(MuJoCo filters parent-child contacts: they share a joint); every other pair does, so self-contact
of non-adjacent modules is simulated, not only detected.

Servos are position actuators: ``force = kp (q_cmd - q) - kv qdot``, clamped to the servo's stall
torque. The driver sets ``q_cmd = q_ref + (kv / kp) qdot_ref``, which makes the force exactly
``kp (q_ref - q) + kv (qdot_ref - qdot)`` (a PD servo with velocity feed-forward) while keeping the
damping term implicit in MuJoCo's integrator. The default stiffness reaches stall torque at each
servo's ``stall_deflection`` of error (profile data, 3 degrees unless the profile says); the damping
is the profile's ``servo.damping``, by default critical for the lighter side of the body about the
joint, taken rigid and straight (``gaitc.dynamics.servo``, which the estimator shares).

A slope is modelled by tilting gravity (the floor stays the model's z = 0 plane), so bars placed
on the floor stay on it; the XML says so in a comment.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from gaitc.dynamics.servo import ARMATURE, damping
from gaitc.errors import InputError
from gaitc.types import Profile

DEFAULT_FRICTION = 0.3  # floor mu when neither the gait file nor --friction gives one (as gaitc check)
INTEGRATORS = ("implicitfast", "implicit", "Euler", "RK4")
SOLVERS = ("Newton", "CG", "PGS")
CONES = ("elliptic", "pyramidal")
INTERPOLATIONS = ("linear", "hold")


@dataclass(frozen=True)
class SimSettings:
    """Every setting of a simulation run; all are reported with the result.

    timestep: s; integrator, solver, iterations, tolerance, cone, impratio: MuJoCo's <option>
    friction: floor Coulomb mu (None: the gait's ``environment.friction``, else DEFAULT_FRICTION);
              torsional and rolling friction are MuJoCo's extra coefficients (used with condim 4/6)
    solref, solimp: MuJoCo contact softness (time constant s, damping ratio; impedance)
    kp: N m/rad servo stiffness, one value for every joint (None: stall_torque / stall_deflection)
    stall_deflection: rad, one yield at stall for every joint instead of the profile's (None: the profile's)
    kv: N m s/rad servo damping, one value for every joint (None: the profile's ``servo.damping``, else
        critical damping of the lighter side of the body about the joint: ``gaitc.dynamics.servo``)
    armature: kg m^2 reflected rotor inertia added to every joint; joint_damping: N m s/rad passive
    settle: s holding the first pose before the trajectory starts (the body comes to rest)
    interpolation: how the servo target moves between trajectory samples: ``linear`` or ``hold``
    slope: rad floor incline (None: the gait's ``environment.slope``, else 0)
    """

    timestep: float = 0.001
    integrator: str = "implicitfast"
    solver: str = "Newton"
    iterations: int = 100
    tolerance: float = 1e-8
    cone: str = "elliptic"
    impratio: float = 1.0
    friction: float | None = None
    torsional_friction: float = 0.005
    rolling_friction: float = 0.0001
    condim: int = 3
    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float] = (0.9, 0.95, 0.001)
    kp: float | None = None
    kv: float | None = None
    stall_deflection: float | None = None
    armature: float = ARMATURE
    joint_damping: float = 0.0
    settle: float = 1.0
    interpolation: str = "linear"
    gravity: float = 9.81
    slope: float | None = None

    def __post_init__(self) -> None:
        problems = []
        if not 1e-5 <= self.timestep <= 0.02:
            problems.append(f"timestep {self.timestep} s is outside 1e-5 .. 0.02 s")
        for name, value, choices in (("integrator", self.integrator, INTEGRATORS),
                                     ("solver", self.solver, SOLVERS), ("cone", self.cone, CONES),
                                     ("interpolation", self.interpolation, INTERPOLATIONS)):
            if value not in choices:
                problems.append(f"{name} {value!r} is not one of {', '.join(choices)}")
        if self.condim not in (1, 3, 4, 6):
            problems.append(f"condim {self.condim} is not one of 1, 3, 4, 6")
        if self.friction is not None and not 0.0 <= self.friction <= 10.0:
            problems.append(f"friction {self.friction} is outside 0 .. 10")
        for name in ("kp", "kv"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                problems.append(f"{name} must be positive, got {value}")
        if self.kp is not None and self.stall_deflection is not None:
            problems.append("give kp or stall deflection, not both (kp = stall torque / stall deflection)")
        if self.stall_deflection is not None and not 0 < self.stall_deflection <= math.radians(45):
            problems.append(f"stall deflection {math.degrees(self.stall_deflection):g} deg is outside 0 .. 45 deg")
        if self.settle < 0 or self.armature < 0 or self.joint_damping < 0 or self.iterations < 1:
            problems.append("settle, armature and joint damping must be >= 0 and iterations >= 1")
        if self.slope is not None and abs(self.slope) >= math.pi / 2:
            problems.append(f"slope {math.degrees(self.slope):.1f} deg is not within +-90 deg")
        if problems:
            raise InputError("bad simulation settings: " + "; ".join(problems))


@dataclass(frozen=True)
class Bar:
    """A bar lying on the floor across the robot's path (the chapter's Fig. 13: 8 cm high).

    height: m; distance: m from the body's initial footprint (its extreme point toward the bar)
    to the bar's near face; width: m along the path (None: equal to height, a square bar);
    length: m across the path (None: long enough for the whole body: 2 L + 1 m).
    """

    height: float
    distance: float
    width: float | None = None
    length: float | None = None

    def __post_init__(self) -> None:
        if not 0 < self.height <= 2.0:
            raise InputError(f"obstacle height {self.height} m is outside 0 .. 2 m")
        if not 0 <= self.distance <= 100.0:
            raise InputError(f"obstacle distance {self.distance} m is outside 0 .. 100 m")
        if self.width is not None and self.width <= 0:
            raise InputError(f"obstacle width {self.width} m must be positive")


@dataclass(frozen=True)
class PlacedBar:
    """A bar with its place in the floor frame: ``direction`` (unit, floor plane) points along the
    path, ``near`` is the coordinate of its near face along that direction (m)."""

    bar: Bar
    direction: tuple[float, float]
    near: float
    width: float
    length: float
    side: str

    @property
    def far(self) -> float:
        return self.near + self.width

    @property
    def centre(self) -> tuple[float, float, float]:
        c = self.near + self.width / 2
        return (c * self.direction[0], c * self.direction[1], self.bar.height / 2)


@dataclass(frozen=True)
class Scene:
    """Where the robot starts and what surrounds it.

    root_pos (3,) m and root_quat (4,) (w, x, y, z): the head link's frame at the start;
    qpos0 (J,) rad: joint angles at the start; bars placed in the floor frame;
    uphill (2,) unit vector in the floor plane (used when the slope is not zero).
    """

    root_pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    root_quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    qpos0: tuple[float, ...] = ()
    bars: tuple[PlacedBar, ...] = ()
    uphill: tuple[float, float] = (1.0, 0.0)


def safe_name(name: str, used: set[str]) -> str:
    """An MJCF-safe, unique version of ``name`` (recorded in ``used``)."""
    base = re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "x"
    out, k = base, 1
    while out in used:
        k += 1
        out = f"{base}_{k}"
    used.add(out)
    return out


def joint_ranges(profile: Profile) -> np.ndarray:
    """(J, 2) rad joint-angle limits from each servo's range through its calibration."""
    rows = []
    for joint in profile.joints:
        lo, hi = ((r - joint.offset) / joint.sign for r in joint.servo.range)
        rows.append(sorted((lo, hi)))
    return np.array(rows, dtype=float).reshape(-1, 2)


def joint_gains(profile: Profile, settings: SimSettings) -> tuple[np.ndarray, np.ndarray]:
    """(kp (J,) N m/rad, kv (J,) N m s/rad) of every joint's servo."""
    stall = np.array([joint.servo.stall_torque for joint in profile.joints], dtype=float)
    if settings.kp is not None:
        kp = np.full(stall.shape, settings.kp)
    elif settings.stall_deflection is not None:
        kp = stall / settings.stall_deflection
    else:
        kp = stall / np.array([joint.servo.stall_deflection for joint in profile.joints], dtype=float)
    if settings.kv is not None:
        kv = np.full(stall.shape, settings.kv)
    else:  # the profile's servo.damping, else critical damping of the lighter side (gaitc.dynamics.servo)
        kv = damping(profile, kp, settings.armature)
    return kp, kv


def gravity_vector(settings: SimSettings, slope: float, uphill: tuple[float, float]) -> np.ndarray:
    """(3,) m/s^2 gravity in the floor frame: tilted downhill (against ``uphill``) by ``slope``."""
    g = settings.gravity
    ux, uy = uphill
    return np.array([-g * math.sin(slope) * ux, -g * math.sin(slope) * uy, -g * math.cos(slope)])


def _fmt(values) -> str:
    return " ".join(f"{float(v):.12g}" for v in np.atleast_1d(values))


def build_mjcf(profile: Profile, settings: SimSettings, scene: Scene | None = None, *,
               friction: float = DEFAULT_FRICTION, slope: float = 0.0) -> str:
    """The MJCF XML text of ``profile`` in ``scene``, with ``settings``' physics options.

    Names: bodies and geoms after the profile's links, hinges after its joints, actuators
    ``servo_<joint>``; the free root joint is ``root``; keyframe ``start`` holds the initial pose.
    """
    scene = scene or Scene(qpos0=tuple(0.0 for _ in profile.joints))
    if len(scene.qpos0) != len(profile.joints):
        raise InputError(f"initial pose has {len(scene.qpos0)} angles, the profile "
                         f"{len(profile.joints)} joints")
    root = ET.Element("mujoco", model=safe_name(profile.name or "robot", set()))
    root.append(ET.Comment(
        f" gaitc simulate: profile {profile.name} ({profile.digest or 'no digest'}); floor mu {friction:g}; "
        f"slope {math.degrees(slope):.2f} deg modelled by tilting gravity; link frames: x toward the head, "
        "y left, z up when flat; joint j at the head end of link j+1 "))
    _add_options(root, settings, gravity_vector(settings, slope, scene.uphill), friction)
    world = _add_world(root, scene)
    used: set[str] = {"floor", "root", *(f"bar{i}" for i in range(len(scene.bars)))}
    body_names = [safe_name(link.name or f"link{k}", used) for k, link in enumerate(profile.links)]
    joint_names = [safe_name(joint.name or f"joint{j}", used) for j, joint in enumerate(profile.joints)]
    _add_chain(world, profile, scene, body_names, joint_names)
    _add_actuators(root, profile, settings, joint_names)
    keyframe = ET.SubElement(root, "keyframe")
    qpos = [*scene.root_pos, *scene.root_quat, *scene.qpos0]
    ET.SubElement(keyframe, "key", name="start", qpos=_fmt(qpos), ctrl=_fmt(scene.qpos0))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _add_options(root: ET.Element, settings: SimSettings, gravity: np.ndarray, friction: float) -> None:
    """The compiler and solver options and the geoms' and joints' defaults (floor friction, contact softness)."""
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=f"{settings.timestep:.12g}", integrator=settings.integrator,
                  solver=settings.solver, iterations=str(settings.iterations),
                  tolerance=f"{settings.tolerance:.12g}", cone=settings.cone,
                  impratio=f"{settings.impratio:.12g}", gravity=_fmt(gravity))
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", condim=str(settings.condim),
                  friction=_fmt([friction, settings.torsional_friction, settings.rolling_friction]),
                  solref=_fmt(settings.solref), solimp=_fmt(settings.solimp))
    ET.SubElement(default, "joint", armature=f"{settings.armature:.12g}",
                  damping=f"{settings.joint_damping:.12g}")


def _add_world(root: ET.Element, scene: Scene) -> ET.Element:
    """The floor's texture, the light, the floor and the scene's bars; returns the worldbody."""
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", width="256", height="256",
                  rgb1=".85 .85 .85", rgb2=".7 .7 .7")
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="10 10")

    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 3", dir="0 0 -1", directional="true")
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 0.05", material="grid")
    for i, placed in enumerate(scene.bars):
        yaw = math.atan2(placed.direction[1], placed.direction[0]) + math.pi / 2
        ET.SubElement(world, "geom", name=f"bar{i}", type="box", pos=_fmt(placed.centre),
                      size=_fmt([placed.length / 2, placed.width / 2, placed.bar.height / 2]),
                      euler=_fmt([0.0, 0.0, yaw]), rgba=".6 .4 .2 1")
    return world


def _add_chain(world: ET.Element, profile: Profile, scene: Scene, body_names: list[str],
               joint_names: list[str]) -> None:
    """The links as nested bodies, head first (free root joint, then a hinge per joint), with their
    inertia and box geoms."""
    ranges = joint_ranges(profile)
    parent = world
    for k, link in enumerate(profile.links):
        attrs = {"name": body_names[k]}
        if k == 0:
            attrs.update(pos=_fmt(scene.root_pos), quat=_fmt(scene.root_quat))
        else:
            attrs["pos"] = _fmt([-profile.links[k - 1].length, 0.0, 0.0])
        body = ET.SubElement(parent, "body", attrs)
        if k == 0:
            ET.SubElement(body, "freejoint", name="root")
        else:
            joint = profile.joints[k - 1]
            axis = "0 1 0" if joint.axis == "pitch" else "0 0 1"
            ET.SubElement(body, "joint", name=joint_names[k - 1], type="hinge", axis=axis,
                          range=_fmt(ranges[k - 1]))
        half = np.asarray(link.size, dtype=float) / 2
        centre = [-link.length / 2, 0.0, 0.0]
        ET.SubElement(body, "inertial", pos=_fmt(centre), mass=f"{link.mass:.12g}",
                      diaginertia=_fmt(link.inertia))
        ET.SubElement(body, "geom", name=f"{body_names[k]}_box", type="box", size=_fmt(half),
                      pos=_fmt(centre), mass="0", rgba=".2 .45 .8 1" if k else ".8 .3 .2 1")
        parent = body


def _add_actuators(root: ET.Element, profile: Profile, settings: SimSettings, joint_names: list[str]) -> None:
    """One position servo per joint: kp, kv from ``joint_gains``, force limited to its stall torque."""
    kp, kv = joint_gains(profile, settings)
    actuators = ET.SubElement(root, "actuator")
    for j, joint in enumerate(profile.joints):
        stall = joint.servo.stall_torque
        ET.SubElement(actuators, "general", name=f"servo_{joint_names[j]}", joint=joint_names[j],
                      gaintype="fixed", gainprm=f"{kp[j]:.12g}", biastype="affine",
                      biasprm=_fmt([0.0, -kp[j], -kv[j]]), forcelimited="true",
                      forcerange=_fmt([-stall, stall]))

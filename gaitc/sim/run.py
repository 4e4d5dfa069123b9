"""Drive the MJCF model of a profile along a trajectory in MuJoCo and measure what happened.

Sequence of a run (every step is stated in the result's ``settings`` and ``frame``):

1. Place the body in the first pose of the trajectory with the head link upright, turned so that
   its axis (the tail-to-head chord) lies along +x, lowered onto the floor.
2. Settle: hold that pose for ``settings.settle`` seconds on a flat floor, so the body comes to
   rest on whatever faces it lies on. Then turn and shift the resting body so its chord points
   along +x and its centre of mass is above the origin. This rest state is the *start* (the
   MJCF keyframe ``start``): forward is +x (the head direction of the initial pose), left +y.
3. Bars and the uphill direction face ``toward`` (forward, backward, left, right). ``auto``
   runs the gait on a flat floor for a short while first and takes the side the body moves to.
4. Run: the servo targets follow the trajectory (linear interpolation between samples, or
   sample-and-hold as a real controller does), one physics step at a time; record actuator
   torques, joint angles and speeds, contacts, and the body's place.

Measured: the centre of mass displacement (forward, lateral to the left), speed, heading change
of the chord, per-joint torques (window-averaged peak like the estimator, raw peak, RMS),
tracking error and saturation, mechanical energy per distance (eq. 32), floor contact per link,
self-contacts of non-adjacent links, and for each bar whether the whole body got past it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from gaitc.dynamics.kinematics import link_frames
from gaitc.errors import InputError
from gaitc.sim import require_mujoco
from gaitc.sim.mjcf import (
    DEFAULT_FRICTION,
    Bar,
    PlacedBar,
    Scene,
    SimSettings,
    build_mjcf,
    joint_gains,
    joint_ranges,
)
from gaitc.types import Profile, Trajectory

SIDES = ("auto", "forward", "backward", "left", "right")
_SIDE_VECTORS = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}
MAX_VALUES = 12_000_000  # physics steps x joints recorded in one run (8 joints at 1 ms: 25 minutes)
CLEARANCE = 1e-3  # m above the floor when the body is first placed
TRACKING_TOLERANCE = math.radians(10.0)
SUSTAIN = 0.1  # s: a saturation or tracking loss shorter than this is a spike, not a finding
WINDOW = 0.02  # s: torque averaging window for the sustained peak (the estimator's default)
#: a servo whose torque flips between +-(90 % of) its stall torque from one step to the next on more
#: than this share of the steps is not resolved by the time step: at its force limit it loses the
#: implicit damping and chatters (sim16-wave at 1 ms: 23-41 % of the steps, peaks twice the
#: converged ones; at 0.5 ms none, within 1 % of 0.25 ms)
CHATTER = 0.01

Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class JointOutcome:
    """One joint's simulated torque and tracking; torques N m, angles rad, times s (trajectory time)."""

    name: str
    axis: str
    peak_torque: float  # peak |torque| averaged over ``window``, as the estimator reports it
    raw_peak_torque: float  # peak |torque| of single physics steps
    rms_torque: float
    peak_time: float
    stall_torque: float
    saturated_fraction: float  # of the trajectory's time at +-stall torque
    saturated: bool  # at stall torque for SUSTAIN or longer at a stretch
    saturated_time: float | None  # when the first such stretch starts
    max_tracking_error: float
    lost_tracking: bool  # tracking error above the tolerance for SUSTAIN or longer
    lost_tracking_time: float | None
    estimated_peak_torque: float | None = None
    ratio: float | None = None  # simulated / estimated sustained peak


@dataclass(frozen=True)
class BarOutcome:
    """A bar and what the robot made of it; distances m along the bar's path direction."""

    height: float
    distance: float
    width: float
    side: str
    touched: bool  # the body touched the bar at some time
    crossed: bool  # at the end, every link's centre is beyond the bar's far face
    crossed_time: float | None  # when that first held (trajectory time, s)
    progress: float  # the body's rearmost link centre relative to the far face at the end (m, > 0: past)


@dataclass(frozen=True)
class SelfContact:
    """Contact between two non-adjacent links (indices head first); times s (trajectory time)."""

    link_a: int
    link_b: int
    name_a: str
    name_b: str
    first_time: float
    duration: float
    max_depth: float  # m, deepest penetration MuJoCo reported


@dataclass
class SimResult:
    """Everything a run measured. Positions in the start frame (forward +x, left +y, origin the
    starting centre of mass); arrays at the physics step unless said otherwise."""

    forward: float
    lateral: float
    distance: float
    speed: float
    duration: float
    body_length: float
    heading_change: float
    energy: float  # J: sum over joints of the integral of |tau * omega|
    energy_per_distance: float | None  # J/m (eq. 32), None when the body did not move
    joints: list[JointOutcome]
    bars: list[BarOutcome]
    self_contacts: list[SelfContact]
    floor_contact: list[float]  # per link: fraction of time touching the floor (or a bar)
    mean_links_touching: float
    settings: dict
    frame: dict
    warnings: list[str] = field(default_factory=list)
    chatter: float = 0.0  # the largest share of steps a joint's servo flipped between +-stall (CHATTER)
    # time series (not in the JSON summary)
    time: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # (S,) s trajectory time
    torque: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)  # (S, J) N m
    angles: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)  # (S, J) rad
    joint_speed: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)  # (S, J) rad/s
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)  # (S, J) rad
    path_time: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # (P,) s
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)), repr=False)  # (P, 3) m CoM
    links_path: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)), repr=False)  # (P, N, 3)
    mjcf: str = field(default="", repr=False)

    def summary(self) -> dict:
        """The JSON-ready summary (no time series)."""
        L = self.body_length
        return {
            "forward": self.forward,
            "lateral": self.lateral,
            "distance": self.distance,
            "forward_body_lengths": self.forward / L,
            "lateral_body_lengths": self.lateral / L,
            "speed": self.speed,
            "forward_speed": self.forward / self.duration if self.duration else 0.0,
            "lateral_speed": self.lateral / self.duration if self.duration else 0.0,
            "duration": self.duration,
            "body_length": L,
            "heading_change": self.heading_change,
            "energy": self.energy,
            "energy_per_distance": self.energy_per_distance,
            "obstacles": [asdict(b) for b in self.bars],
            "joints": [asdict(j) for j in self.joints],
            "self_contacts": [asdict(c) for c in self.self_contacts],
            "floor_contact": self.floor_contact,
            "mean_links_touching": self.mean_links_touching,
            "chatter": self.chatter,
            "warnings": self.warnings,
            "frame": self.frame,
            "settings": self.settings,
        }


# --------------------------------------------------------------------------------------------
# helpers on poses


def _quat_z(angle: float) -> np.ndarray:
    return np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def chord_angle(points: np.ndarray, head_x: np.ndarray, length: float) -> float:
    """Heading (rad, about z) of a pose: the tail-to-head chord seen from above, or the head link's
    x axis when the chord is shorter than a quarter of the body (a curled body has no chord).

    points: (N+1, 3) chain points head tip first; head_x: (3,) the head link's x axis.
    """
    chord = points[0, :2] - points[-1, :2]
    if np.hypot(*chord) >= 0.25 * length:
        return math.atan2(chord[1], chord[0])
    return math.atan2(head_x[1], head_x[0])


def initial_scene(profile: Profile, q0: np.ndarray) -> Scene:
    """The first pose, head link upright, chord along +x, centre of mass above the origin, resting
    CLEARANCE above the floor."""
    frames = link_frames(profile, q0)
    psi = chord_angle(frames.p[0], frames.R[0, 0, :, 0], profile.length)
    c, s = math.cos(-psi), math.sin(-psi)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    corners = frames.box_corners()[0].reshape(-1, 3) @ rot.T
    com = frames.cog[0] @ rot.T
    origin = np.array([-com[0], -com[1], CLEARANCE - corners[:, 2].min()])
    return Scene(root_pos=tuple(origin), root_quat=tuple(_quat_z(-psi)), qpos0=tuple(float(v) for v in q0))


# --------------------------------------------------------------------------------------------
# the model and its stepping


class _Model:
    """A compiled MuJoCo model with the lookups a run needs."""

    def __init__(self, profile: Profile, settings: SimSettings, scene: Scene, friction: float, slope: float):
        mj = require_mujoco()
        self.mj = mj
        self.xml = build_mjcf(profile, settings, scene, friction=friction, slope=slope)
        try:
            self.m = mj.MjModel.from_xml_string(self.xml)
        except ValueError as exc:  # MuJoCo's compiler rejects the model (e.g. bad inertia)
            raise InputError(f"MuJoCo could not build a model of profile {profile.name}: {exc}") from None
        self.d = mj.MjData(self.m)
        self.n = len(profile.links)
        self.J = len(profile.joints)
        self.bodies = np.arange(1, self.n + 1)  # body ids of the links, head first (world is 0)
        self.lengths = np.array([link.length for link in profile.links])
        # geom -> role: link index >= 0, -1 floor, -2 - i bar i
        role = np.full(self.m.ngeom, -1, dtype=int)
        for g in range(self.m.ngeom):
            body = int(self.m.geom_bodyid[g])
            if body > 0:
                role[g] = body - 1
            else:
                name = mj.mj_id2name(self.m, mj.mjtObj.mjOBJ_GEOM, g) or ""
                role[g] = -2 - int(name[3:]) if name.startswith("bar") else -1
        self.role = role
        mj.mj_resetDataKeyframe(self.m, self.d, 0)
        mj.mj_forward(self.m, self.d)

    def set_state(self, qpos: np.ndarray, qvel: np.ndarray | None = None) -> None:
        self.d.qpos[:] = qpos
        self.d.qvel[:] = 0.0 if qvel is None else qvel
        self.d.time = 0.0
        self.mj.mj_forward(self.m, self.d)

    def points(self) -> np.ndarray:
        """(N+1, 3) chain points now: head tip, joints, tail tip."""
        xpos = self.d.xpos[self.bodies]
        tail = xpos[-1] - self.lengths[-1] * self.d.xmat[self.bodies[-1]].reshape(3, 3)[:, 0]
        return np.vstack([xpos, tail])

    def link_centres(self) -> np.ndarray:
        """(N, 3) link midpoints now."""
        xpos = self.d.xpos[self.bodies]
        xaxis = self.d.xmat[self.bodies].reshape(-1, 3, 3)[:, :, 0]
        return xpos - 0.5 * self.lengths[:, None] * xaxis

    def com(self) -> np.ndarray:
        return np.array(self.d.subtree_com[1])

    def corners(self) -> np.ndarray:
        """(8 N, 3) corners of every link box now."""
        out = []
        for g in range(self.m.ngeom):
            if self.role[g] < 0:
                continue
            half = self.m.geom_size[g]
            signs = np.array([[(c >> 2) & 1, (c >> 1) & 1, c & 1] for c in range(8)]) * 2 - 1
            out.append(self.d.geom_xpos[g] + (signs * half) @ self.d.geom_xmat[g].reshape(3, 3).T)
        return np.vstack(out)

    def heading(self) -> float:
        return chord_angle(self.points(), self.d.xmat[1].reshape(3, 3)[:, 0], float(self.lengths.sum()))

    def check(self) -> None:
        """Raise when MuJoCo's state blew up (the step or the contact softness is too coarse)."""
        if not np.all(np.isfinite(self.d.qpos)):
            raise InputError("the simulation became unstable (non-finite state); try a smaller --timestep")
        bad = self.d.warning[self.mj.mjtWarning.mjWARN_BADQACC].number
        if bad:
            raise InputError("MuJoCo reported unstable accelerations (the simulation diverged); "
                             "try a smaller --timestep or a softer --solref")


def _reference(traj: Trajectory, t: np.ndarray, interpolation: str,
               q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Servo targets at times t (relative to the trajectory start): (angle (S, J) rad, speed (S, J) rad/s).

    ``linear`` interpolates the samples (speed: the slope of the segment); ``hold`` keeps each
    sample until the next (speed 0, the way a controller receiving frames behaves).
    """
    tt = traj.time - traj.time[0]
    q = traj.angles
    if traj.samples < 2:
        return np.broadcast_to(q0, (t.size, q0.size)).copy(), np.zeros((t.size, q0.size))
    idx = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, traj.samples - 2)
    if interpolation == "hold":
        ref = q[np.clip(np.searchsorted(tt, t + 1e-12, side="right") - 1, 0, traj.samples - 1)]
        return ref, np.zeros_like(ref)
    dt = (tt[idx + 1] - tt[idx])[:, None]
    frac = np.clip((t - tt[idx])[:, None] / dt, 0.0, 1.0)
    slope = (q[idx + 1] - q[idx]) / dt
    ref = q[idx] + frac * (q[idx + 1] - q[idx])
    slope[t > tt[-1]] = 0.0
    return ref, slope


class _Recorder:
    """Per-step records of a run (torque, angles, contacts) and a slower path record."""

    def __init__(self, model: _Model, steps: int, stride: int, bars: int):
        J, n = model.J, model.n
        self.torque = np.zeros((steps, J))
        self.q = np.zeros((steps, J))
        self.qd = np.zeros((steps, J))
        self.floor = np.zeros(n)  # steps each link touched the floor or a bar
        self.touching = 0.0  # sum over steps of the number of links touching
        self.bar_touch = np.zeros(bars, dtype=bool)
        # (a, b) -> [first step, steps in contact, deepest penetration m, last step counted]
        self.pairs: dict[tuple[int, int], list[float]] = {}
        self.stride = stride
        rows = (steps + stride - 1) // stride + 1
        self.path_step = np.zeros(rows, dtype=int)
        self.path = np.zeros((rows, 3))
        self.links = np.zeros((rows, n, 3))
        self.heading = np.zeros(rows)
        self.rows = 0

    def sample_path(self, model: _Model, step: int) -> None:
        r = self.rows
        self.path_step[r] = step
        self.path[r] = model.com()
        self.links[r] = model.link_centres()
        self.heading[r] = model.heading()
        self.rows += 1

    def contacts(self, model: _Model, step: int) -> None:
        d = model.d
        ncon = int(d.ncon)
        if not ncon:
            return
        geom1 = np.asarray(d.contact.geom1[:ncon])
        geom2 = np.asarray(d.contact.geom2[:ncon])
        depth = -np.asarray(d.contact.dist[:ncon])
        a, b = model.role[geom1], model.role[geom2]
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        env = lo < 0
        if env.any():
            touching = np.unique(hi[env & (hi >= 0)])
            self.floor[touching] += 1
            self.touching += touching.size
            bars = np.unique(np.concatenate([lo[lo <= -2], hi[hi <= -2]]))
            self.bar_touch[-2 - bars] = True
        for i in np.flatnonzero((lo >= 0) & (hi - lo >= 2)):
            key = (int(lo[i]), int(hi[i]))
            rec = self.pairs.setdefault(key, [step, 0, 0.0, -1])
            if rec[3] != step:
                rec[1] += 1
                rec[3] = step
            rec[2] = max(rec[2], float(depth[i]))


def _run(model: _Model, ctrl: np.ndarray, *, record: _Recorder | None = None,
         progress: Progress | None = None, offset: int = 0, total: int = 0) -> None:
    """Step ``model`` once per row of ``ctrl`` (S, J), recording into ``record``."""
    mj, m, d = model.mj, model.m, model.d
    steps = ctrl.shape[0]
    every = max(1, steps // 200)
    if record is not None:
        record.sample_path(model, 0)
    for i in range(steps):
        d.ctrl[:] = ctrl[i]
        if record is not None:
            record.q[i] = d.qpos[7:]
            record.qd[i] = d.qvel[6:]
        mj.mj_step(m, d)
        if record is not None:
            record.torque[i] = d.actuator_force
            record.contacts(model, i)
            if (i + 1) % record.stride == 0 or i + 1 == steps:
                record.sample_path(model, i + 1)
        if i % every == 0:
            model.check()
            if progress is not None:
                progress(offset + i + 1, total)
    model.check()
    if progress is not None:
        progress(offset + steps, total)


def _hold(model: _Model, q0: np.ndarray, seconds: float, dt: float) -> None:
    steps = round(seconds / dt)
    if steps:
        _run(model, np.broadcast_to(q0, (steps, q0.size)))


# --------------------------------------------------------------------------------------------
# figures


def sustained(torque: np.ndarray, rate: float, window: float) -> np.ndarray:
    """(S, J) N m: ``torque`` (S, J) averaged over a centred window of ``window`` s at ``rate`` Hz,
    shrinking at the ends: the estimator's own moving average (``gaitc.dynamics.estimator.windowed``)
    over the same ``max(1, round(window * rate))`` samples as ``gaitc.check.torque.sustained``."""
    from gaitc.dynamics.estimator import windowed

    return windowed(torque, max(1, round(window * rate)))


def effective_window(window: float, rate: float) -> float:
    """The span (s) the estimator really averages over at a trajectory ``rate``: it averages
    ``max(1, round(window * rate))`` samples (``gaitc.check.torque.sustained``), so at 30 Hz a
    20 ms window is one 33 ms sample. The simulated torque is averaged over the same span."""
    return max(1, round(window * rate)) / rate


def _first_run(mask: np.ndarray, length: int) -> int | None:
    """Index where the first run of at least ``length`` True values starts, or None."""
    padded = np.concatenate([[0], mask.astype(int), [0]])
    edges = np.flatnonzero(np.diff(padded))
    for start, stop in zip(edges[0::2], edges[1::2], strict=True):
        if stop - start >= length:
            return int(start)
    return None


def _joint_outcomes(profile: Profile, rec: _Recorder, ref: np.ndarray, dt: float, window: float,
                    tolerance: float) -> list[JointOutcome]:
    sustain = max(1, round(SUSTAIN / dt))
    smooth = np.abs(sustained(rec.torque, 1.0 / dt, window))
    err = np.abs(rec.q - ref)
    out = []
    for j, joint in enumerate(profile.joints):
        stall = joint.servo.stall_torque
        sat = np.abs(rec.torque[:, j]) >= stall * (1 - 1e-6)
        lost = _first_run(err[:, j] > tolerance, sustain)
        held = _first_run(sat, sustain)
        k = int(np.argmax(smooth[:, j]))
        out.append(JointOutcome(
            name=joint.name, axis=joint.axis, peak_torque=float(smooth[k, j]),
            raw_peak_torque=float(np.abs(rec.torque[:, j]).max()),
            rms_torque=float(np.sqrt(np.mean(rec.torque[:, j] ** 2))), peak_time=k * dt,
            stall_torque=stall, saturated_fraction=float(sat.mean()),
            saturated=held is not None, saturated_time=None if held is None else held * dt,
            max_tracking_error=float(err[:, j].max()),
            lost_tracking=lost is not None, lost_tracking_time=None if lost is None else lost * dt))
    return out


def chatter(torque: np.ndarray, stall: np.ndarray) -> float:
    """The largest share, over joints, of the steps at which a servo's torque (S, J) N m changes
    sign while above 90 % of its ``stall`` (J,) N m: a step too coarse for the servo (CHATTER)."""
    torque = np.asarray(torque, dtype=float)
    if torque.shape[0] < 2:
        return 0.0
    flips = (np.sign(torque[1:]) * np.sign(torque[:-1]) < 0) & (np.abs(torque[1:]) > 0.9 * stall)
    return float(flips.mean(axis=0).max()) if flips.size else 0.0


def _bar_outcomes(bars: tuple[PlacedBar, ...], rec: _Recorder, dt: float) -> list[BarOutcome]:
    out = []
    links = rec.links[: rec.rows, :, :2]
    times = rec.path_step[: rec.rows] * dt
    for i, placed in enumerate(bars):
        u = np.array(placed.direction)
        along = links @ u  # (P, N)
        rear = along.min(axis=1) - placed.far
        past = rear > 0
        crossed = bool(past[-1])
        first = None
        if crossed:
            before = np.flatnonzero(~past)
            first = float(times[before[-1] + 1]) if before.size else float(times[0])
        out.append(BarOutcome(height=placed.bar.height, distance=placed.bar.distance, width=placed.width,
                              side=placed.side, touched=bool(rec.bar_touch[i]), crossed=crossed,
                              crossed_time=first, progress=float(rear[-1])))
    return out


# --------------------------------------------------------------------------------------------
# the run


def environment_of(traj: Trajectory, settings: SimSettings) -> tuple[float, float]:
    """(friction mu, slope rad): the settings' where given, else the gait's, else mu 0.3 and flat."""
    env = traj.meta.get("environment") or {}
    mu = settings.friction if settings.friction is not None else env.get("friction", DEFAULT_FRICTION)
    slope = settings.slope if settings.slope is not None else env.get("slope", 0.0)
    return float(mu), float(slope or 0.0)


def _settled_start(profile: Profile, settings: SimSettings, q0: np.ndarray,
                   friction: float) -> tuple[np.ndarray, list[str]]:
    """The full qpos of the body at rest in pose q0 on a flat floor, chord along +x, CoM at origin."""
    model = _Model(profile, settings, initial_scene(profile, q0), friction, 0.0)
    _hold(model, q0, settings.settle, settings.timestep)
    notes = []
    speed = float(np.abs(model.d.qvel[:6]).max())
    if speed > 0.05:
        notes.append(f"the body was still moving after settling {settings.settle:g} s (|v| {speed:.3f})")
    psi = model.heading()
    com = model.com()
    qpos = np.array(model.d.qpos)
    c, s = math.cos(-psi), math.sin(-psi)
    rot = np.array([[c, -s], [s, c]])
    qpos[:2] = rot @ (qpos[:2] - com[:2])
    qpos[3:7] = _quat_mul(_quat_z(-psi), qpos[3:7])
    qpos[3:7] /= np.linalg.norm(qpos[3:7])
    return qpos, notes


def side_label(u: np.ndarray) -> str:
    """A name for a floor direction (2,) in the start frame: the nearest side and its bearing."""
    bearing = math.degrees(math.atan2(u[1], u[0]))
    near = min(_SIDE_VECTORS, key=lambda k: -float(np.dot(_SIDE_VECTORS[k], u)))
    return near if abs(float(np.dot(_SIDE_VECTORS[near], u)) - 1) < 1e-9 else f"{near} (bearing {bearing:.0f} deg)"


def _guess_direction(profile: Profile, settings: SimSettings, start: np.ndarray, ctrl: np.ndarray,
                     friction: float) -> tuple[np.ndarray, np.ndarray]:
    """Run the first part of the gait on a flat floor: the unit direction (2,) the centre of mass
    moved along (forward when it hardly moved), and the displacement (2,) m."""
    scene = Scene(root_pos=tuple(start[:3]), root_quat=tuple(start[3:7]), qpos0=tuple(start[7:]))
    model = _Model(profile, settings, scene, friction, 0.0)
    model.set_state(start)
    before = model.com()[:2]
    _run(model, ctrl)
    move = model.com()[:2] - before
    size = float(np.hypot(*move))
    if size < 1e-3:
        return np.array([1.0, 0.0]), move
    return move / size, move


def place_bars(bars: tuple[Bar, ...], u: np.ndarray, corners: np.ndarray,
               body_length: float) -> tuple[PlacedBar, ...]:
    """Bars across the path along unit ``u`` (2,); distances from the body's extreme corner
    (corners (M, 3) of the start pose)."""
    side = side_label(u)
    edge = float((corners[:, :2] @ u).max())
    out = []
    for bar in bars:
        width = bar.width if bar.width is not None else bar.height
        length = bar.length if bar.length is not None else 2 * body_length + 1.0
        out.append(PlacedBar(bar, (float(u[0]), float(u[1])), edge + bar.distance, width, length, side))
    return tuple(out)


@dataclass
class Prepared:
    """A run made ready: the start state, the scene around it and the servo commands.

    start: full MuJoCo qpos at rest (root pos, quat, joints); ctrl: (S, J) servo commands per
    physics step; reference: (S, J) rad target angles; time: (S,) s trajectory time.
    """

    traj: Trajectory
    profile: Profile
    settings: SimSettings
    friction: float
    slope: float
    start: np.ndarray
    scene: Scene
    side: str
    frame: dict
    time: np.ndarray
    reference: np.ndarray
    ctrl: np.ndarray
    kp: np.ndarray
    kv: np.ndarray
    warnings: list[str]
    done_steps: int
    total_steps: int

    @property
    def mjcf(self) -> str:
        """The MJCF text of the scene (keyframe ``start``: the rest state the run begins from)."""
        return build_mjcf(self.profile, self.settings, self.scene, friction=self.friction, slope=self.slope)


def prepare(traj: Trajectory, profile: Profile, settings: SimSettings | None = None, *,
            bars: tuple[Bar, ...] = (), toward: str = "auto", progress: Progress | None = None) -> Prepared:
    """Settle the body in the first pose, choose the path side, place the bars (see the module doc)."""
    settings = settings or SimSettings()
    if toward not in SIDES:
        raise InputError(f"toward {toward!r} is not one of {', '.join(SIDES)}")
    if traj.angles.shape[1] != len(profile.joints):
        raise InputError(f"the trajectory has {traj.angles.shape[1]} joints, profile {profile.name} has "
                         f"{len(profile.joints)}")
    for info, joint in zip(traj.joints, profile.joints, strict=True):
        if info.axis != joint.axis:
            raise InputError(f"joint {info.name} is {info.axis} in the trajectory but {joint.axis} in "
                             f"profile {profile.name}")
    friction, slope = environment_of(traj, settings)
    dt = settings.timestep
    steps = round(traj.duration / dt)
    settle_steps = round(settings.settle / dt)
    if (steps + settle_steps) * max(1, len(profile.joints)) > MAX_VALUES:
        raise InputError(f"{traj.duration:g} s at a {dt:g} s time step is {steps} steps of "
                         f"{len(profile.joints)} joints; at most {MAX_VALUES} step-joints per run "
                         "(shorten --duration or lengthen --timestep)")
    ranges = joint_ranges(profile)
    q0 = np.clip(traj.angles[0], ranges[:, 0], ranges[:, 1])
    kp, kv = joint_gains(profile, settings)
    t = np.arange(steps) * dt
    ref, ref_speed = _reference(traj, t, settings.interpolation, q0)
    ctrl = ref + (kv / kp) * ref_speed

    need_side = bool(bars) or slope != 0.0
    pre_steps = min(steps, round(max(4.0, traj.duration / 3) / dt)) if need_side and toward == "auto" else 0
    total = settle_steps + pre_steps + steps
    start, warnings = _settled_start(profile, settings, q0, friction)
    if progress is not None:
        progress(settle_steps, total)
    frame: dict = {"forward": [1.0, 0.0], "left": [0.0, 1.0], "origin": "centre of mass at the start",
                   "heading": "tail-to-head chord (head link x axis when the body is curled)"}
    u = np.array(_SIDE_VECTORS.get(toward, (1.0, 0.0)))
    if need_side and toward == "auto":
        u, move = _guess_direction(profile, settings, start, ctrl[:pre_steps], friction)
        frame["toward_from_prerun"] = {"seconds": pre_steps * dt, "moved": [float(v) for v in move]}
        if progress is not None:
            progress(settle_steps + pre_steps, total)
    side = side_label(u)
    frame["toward"] = side
    frame["toward_vector"] = [float(v) for v in u]
    scene0 = Scene(root_pos=tuple(start[:3]), root_quat=tuple(start[3:7]), qpos0=tuple(start[7:]))
    probe = _Model(profile, settings, scene0, friction, 0.0)
    placed = place_bars(tuple(bars), u, probe.corners(), profile.length)
    scene = replace(scene0, bars=placed, uphill=(float(u[0]), float(u[1])))
    return Prepared(traj, profile, settings, friction, slope, start, scene, side, frame, t, ref, ctrl, kp, kv,
                    warnings, settle_steps + pre_steps, total)


def simulate(traj: Trajectory, profile: Profile, settings: SimSettings | None = None, *,
             bars: tuple[Bar, ...] = (), toward: str = "auto", window: float = WINDOW,
             tracking_tolerance: float = TRACKING_TOLERANCE, estimate: bool = True,
             progress: Progress | None = None) -> SimResult:
    """Simulate ``traj`` (angles (T, J) rad) on ``profile`` in MuJoCo and measure the motion.

    bars: obstacles across the path toward ``toward`` (one of SIDES; ``auto``: the side the gait
    moves to in a short flat pre-run); window: s, torque averaging for the sustained peak;
    estimate: also run ``gaitc.dynamics.estimate`` (stick friction) for the ratio column.
    """
    prep = prepare(traj, profile, settings, bars=bars, toward=toward, progress=progress)
    return run(prep, window=window, tracking_tolerance=tracking_tolerance, estimate=estimate,
               progress=progress)


def run(prep: Prepared, *, window: float = WINDOW, tracking_tolerance: float = TRACKING_TOLERANCE,
        estimate: bool = True, progress: Progress | None = None) -> SimResult:
    """Run a prepared simulation and measure it."""
    traj, profile, settings = prep.traj, prep.profile, prep.settings
    dt = settings.timestep
    steps = prep.ctrl.shape[0]
    done = prep.done_steps

    def tick(k: int, total: int) -> None:
        if progress is not None:
            progress(done + k, total)

    model = _Model(profile, settings, prep.scene, prep.friction, prep.slope)
    model.set_state(prep.start)
    origin = model.com()
    heading0 = model.heading()
    stride = max(1, round(0.01 / dt))
    rec = _Recorder(model, steps, stride, len(prep.scene.bars))
    _run(model, prep.ctrl, record=rec, progress=tick, total=prep.total_steps)

    disp = model.com() - origin
    forward, lateral = float(disp[0]), float(disp[1])
    distance = float(np.hypot(forward, lateral))
    duration = steps * dt
    headings = np.unwrap(rec.heading[: rec.rows])
    warnings = list(prep.warnings)
    span = effective_window(window, traj.rate)
    joints = _joint_outcomes(profile, rec, prep.reference, dt, span, tracking_tolerance)
    if estimate:
        joints = _with_estimates(joints, traj, profile, prep.friction, prep.slope, window)
    power = np.abs(rec.torque * rec.qd).sum(axis=1)
    energy = float(power.sum() * dt)
    names = [link.name for link in profile.links]
    contacts = [SelfContact(a, b, names[a], names[b], r[0] * dt, r[1] * dt, r[2])
                for (a, b), r in sorted(rec.pairs.items())]
    for j in joints:
        if j.saturated:
            warnings.append(f"joint {j.name} held its stall torque {j.stall_torque:g} N m for "
                            f"{SUSTAIN:g} s or more ({100 * j.saturated_fraction:.1f} % of the time)")
        if j.lost_tracking:
            warnings.append(f"joint {j.name} lost tracking at {j.lost_tracking_time:.2f} s (error up to "
                            f"{math.degrees(j.max_tracking_error):.1f} deg)")
    shaking = chatter(rec.torque, np.array([j.servo.stall_torque for j in profile.joints], dtype=float))
    if shaking > CHATTER:
        warnings.append(f"servos chatter between +-stall torque on {100 * shaking:.0f} % of the steps: the "
                        f"{1000 * dt:g} ms time step does not resolve them at their force limit, so the torques "
                        f"and the motion are not to be trusted (try --timestep {500 * dt:g}ms)")
    if contacts:
        worst = max(contacts, key=lambda c: c.duration)
        warnings.append(f"self-contact of non-adjacent links: {len(contacts)} pairs, e.g. {worst.name_a} and "
                        f"{worst.name_b} from {worst.first_time:.2f} s for {worst.duration:.2f} s")

    info = asdict(settings)
    info.update(friction=prep.friction, slope=prep.slope, window=window, averaged_over=span,
                tracking_tolerance=tracking_tolerance,
                kp=[float(v) for v in prep.kp], kv=[float(v) for v in prep.kv], mujoco=model.mj.__version__,
                sustain=SUSTAIN, steps=steps, toward=prep.side,
                obstacles=[{"height": p.bar.height, "distance": p.bar.distance, "width": p.width,
                            "length": p.length, "near_face": p.near, "side": p.side,
                            "direction": list(p.direction)}
                           for p in prep.scene.bars])
    return SimResult(
        forward=forward, lateral=lateral, distance=distance, speed=distance / duration if duration else 0.0,
        duration=duration, body_length=profile.length,
        heading_change=float(headings[-1] - headings[0]) if headings.size else 0.0, energy=energy,
        energy_per_distance=energy / distance if distance > 1e-3 else None, joints=joints,
        bars=_bar_outcomes(prep.scene.bars, rec, dt), self_contacts=contacts,
        floor_contact=[float(v) for v in rec.floor / max(steps, 1)],
        mean_links_touching=rec.touching / max(steps, 1), settings=info,
        frame=prep.frame | {"heading0": heading0}, warnings=warnings, chatter=shaking,
        time=prep.time, torque=rec.torque, angles=rec.q, joint_speed=rec.qd, reference=prep.reference,
        path_time=rec.path_step[: rec.rows] * dt, path=rec.path[: rec.rows] - origin,
        links_path=rec.links[: rec.rows] - origin, mjcf=model.xml,
    )


def _with_estimates(joints: list[JointOutcome], traj: Trajectory, profile: Profile, friction: float,
                    slope: float, window: float) -> list[JointOutcome]:
    """Add the built-in estimator's sustained peak torque (stick friction) and the ratio."""
    from gaitc.dynamics import Environment, estimate

    est = estimate(traj, profile, Environment(friction=friction, slope=slope), friction_model="stick",
                   window=window)
    peaks = np.asarray(est.peak_torque, dtype=float)
    out = []
    for j, joint in enumerate(joints):
        e = float(peaks[j])
        out.append(replace(joint, estimated_peak_torque=e, ratio=joint.peak_torque / e if e > 1e-9 else None))
    return out

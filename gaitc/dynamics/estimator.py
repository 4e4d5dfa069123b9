"""The torque estimator: joint torques, power, energy per distance and friction need of a gait.

    estimate(traj, profile, env, friction_model="stick", window=0.02) -> TorqueEstimate

Stages (each in its own module): forward kinematics in the body frame (``gaitc.dynamics.kinematics``); the
rigid rest on the floor (``contact``) with every tip replaced by the fall it stands for
(``tipping``); world motion by finite differences with landing impulses delivered on the new
supports, and the O(n) Newton-Euler sweeps (``newton_euler``); the normal forces by the servos'
yield and a compliant floor (``normals``); the friction model and the body's travel
(``friction``). The derivation and how it compares with the chapter and MuJoCo: docs/dynamics.md.

Passes: (A) the rest motion alone gives the loads, the normal forces and from them the body's
travel over the floor (stick: the supports grip; chapter: the body slides along its curve);
(B) with the travel's accelerations added, the normal forces are solved again (warm-started) and
the friction forces with them, so that gravity + inertia + contact forces balance at every step;
the joint torques follow by cumulative sweeps from the head and from the tail. Each path in code:
the rest (``_planar_rest`` / ``_spatial_rest``), pass A (``_planar_pass_a`` / ``_spatial_pass_a``),
the kinks' impulse windows (``_windows``), pass B (``_planar_pass_b`` / ``_spatial_pass_b``) and
the links' floor forces and torques (``_planar_outcome`` / ``_spatial_outcome``).

A body bent only in its vertical plane (every joint pitch, or the yaw joints held straight) is
computed in that plane (2-D arrays, angles instead of rotation matrices): the chapter's case.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import field
from functools import cached_property
from typing import Literal

import numpy as np

from gaitc._record import record
from gaitc.dynamics import bending as bd
from gaitc.dynamics import friction as fr
from gaitc.dynamics import servo
from gaitc.dynamics._vec import cross, mv
from gaitc.dynamics.contact import (
    FLOOR_SINK,
    PlanarBody,
    boxed,
    first_lies,
    rest_frame,
    rest_planar,
    rest_spatial,
    spatial_low_corners,
    spatial_points,
)
from gaitc.dynamics.environment import Environment
from gaitc.dynamics.kinematics import Frames, link_frames, pitch_frames
from gaitc.dynamics.newton_euler import (
    Window,
    angular_velocity,
    deliver,
    derivative,
    impulse,
    kinks,
    link_loads,
    momentum_rate,
    planar_sweep,
    second_derivative,
    spikes,
    sweep,
)
from gaitc.dynamics.normals import Chain, LineChain, Split, _pack, split_normals, split_planar
from gaitc.dynamics.tipping import Rocking, SpatialRocking, rock_spatial, settle_planar
from gaitc.errors import InputError, did_you_mean
from gaitc.types import Profile, Trajectory

FRICTION_MODELS = ("stick", "chapter")
#: m, below this net displacement the body is taken not to move (energy per distance is infinite)
STILL = 1e-6
#: J, below this the gait costs nothing
NO_ENERGY = 1e-9
#: points up to this share of the body length above the floor may be reached by the servos' yield
SAG_REACH = 0.025
#: how much of its impact a cantilever struck at its root (the free end beyond the outermost
#: support) springs back with on its servos' springs: 1 for undamped servos, the upper bound
REBOUND = 1.0
#: replace the rigid rest's delivery of each planar strike by the chain's bending on its servos
#: (``_planar_bending``, ``gaitc.dynamics.bending``). Measured (docs/dynamics.md, "The chain's
#: bending at a strike"), not used by default: ``benchmarks/estimator_vs_mujoco.py --bending``
BENDING = False


@record
class TorqueEstimate:
    """What a gait demands of its joints and its floor (J joints head first, T samples).

    torque:        (T, J) N m, signed, about each joint's axis (positive drives the angle up)
    sustained_torque: (T, J) N m, torque averaged over a centred ``window`` (what a servo stalls on)
    peak_torque:   (J,) N m, peak of |sustained_torque| (sustained peak)
    raw_peak:      (J,) N m, peak of |torque| (unsmoothed)
    rms_torque:    (J,) N m
    peak_time:     (J,) s, when the sustained peak happens
    peak_impact:   (J,) bool, the sustained peak comes from an impact (within a window of a landing's
                   transient: a link rocking onto a new corner, a fall's landing, a struck free end
                   springing back) rather than from the sustained load
    speed:         (T, J) rad/s joint angular velocity
    power:         (T, J) W, torque x angular velocity (positive: the servo does work)
    energy:        J, sum over joints of the integral of |power| (eq. 32's numerator)
    distance:      m, net displacement of the CoG over the run in the floor plane (eq. 32's L_dist)
    advance:       m, that displacement along the initial heading (positive head first)
    energy_per_distance: J/m (the chapter's "N m" per metre), eq. 32; 0 when the gait costs
                   nothing, inf when it costs energy but the body does not move (see ``note``)
    required_friction: (T,) the friction coefficient the supports need at each instant (the load-
                   proportional split of the force and yaw moment they must transmit; nan if unloaded)
    slipping:      (T,) bool, the floor's mu is below ``required_friction``: the supports slide
    slip_fraction: (T,) share of the normal load on supports that slide faster than a creep
    contact:       (T, N) bool, links touching the floor
    normal_force:  (T, N) N, floor normal force on each link
    pull:          (T, 3) N, floor frame: the outside force the chapter model needs at the head tip
                   (zero for ``stick``)
    residual:      (T, 6) force (N) and moment about the CoG (N m) the contact could not balance
                   (stick: where the floor cannot hold the body, or tips dynamically)
    torque_tail:   (T, J) N m, the same torques summed from the tail end (a consistency check)
    link_force:    (T, N, 3) N, floor frame: the external force on each link (floor contact, pull)
    link_moment:   (T, N, 3) N m, floor frame: its moment about the floor-frame origin
    world:         the link poses in the floor frame (X uphill along the initial heading, Z up)
    friction_model, window (s), environment, note

    ``link_force``, ``link_moment`` and ``world`` are built when first read (``check`` needs none
    of them); ``deferred`` builds them.
    """

    torque: np.ndarray
    sustained_torque: np.ndarray
    peak_torque: np.ndarray
    raw_peak: np.ndarray
    rms_torque: np.ndarray
    peak_time: np.ndarray
    peak_impact: np.ndarray
    speed: np.ndarray
    power: np.ndarray
    energy: float
    distance: float
    advance: float
    energy_per_distance: float
    required_friction: np.ndarray
    slipping: np.ndarray
    slip_fraction: np.ndarray
    contact: np.ndarray
    normal_force: np.ndarray
    pull: np.ndarray
    residual: np.ndarray
    torque_tail: np.ndarray
    deferred: Callable[[], tuple[np.ndarray, np.ndarray, Frames]] = field(repr=False, compare=False)
    friction_model: str = "stick"
    window: float = 0.02
    environment: Environment | None = None
    note: str = ""

    @cached_property
    def _built(self) -> tuple[np.ndarray, np.ndarray, Frames]:
        force, moment, world = self.deferred()
        for arr in (force, moment):
            arr.flags.writeable = False
        return force, moment, world

    @property
    def link_force(self) -> np.ndarray:
        return self._built[0]

    @property
    def link_moment(self) -> np.ndarray:
        return self._built[1]

    @property
    def world(self) -> Frames:
        return self._built[2]


def windowed(x: np.ndarray, samples: int) -> np.ndarray:
    """(T, ...) average over a centred window of ``samples`` samples, shrinking at the ends."""
    T = x.shape[0]
    w = max(1, int(samples))
    if w == 1 or T == 0:
        return np.array(x, dtype=float)
    c = np.concatenate([np.zeros((1, *x.shape[1:])), np.cumsum(x, axis=0)])
    k = np.arange(T)
    lo = np.clip(k - (w - 1) // 2, 0, T)
    hi = np.clip(k + w // 2 + 1, 0, T)
    return (c[hi] - c[lo]) / (hi - lo).reshape((T,) + (1,) * (x.ndim - 1))


def _validate(traj: Trajectory, profile: Profile, friction_model: str, window: float) -> None:
    if friction_model not in FRICTION_MODELS:
        raise InputError(f"unknown friction model {friction_model!r}; expected one of "
                         f"{', '.join(FRICTION_MODELS)}{did_you_mean(str(friction_model), FRICTION_MODELS)}")
    if isinstance(window, bool) or not isinstance(window, (int, float, np.floating, np.integer)) \
            or not np.isfinite(window) or window < 0:
        raise InputError(f"the torque window must be a duration >= 0 s, not {window!r}")
    if len(traj.joints) != len(profile.joints):
        raise InputError(f"the sequence has {len(traj.joints)} joints, profile {profile.name} "
                         f"has {len(profile.joints)}")
    if not np.all(np.isfinite(traj.angles)):
        raise InputError("the sequence has angles that are not finite numbers")
    if traj.samples > 1 and not (np.isfinite(traj.rate) and traj.rate > 0):
        raise InputError(f"the sequence rate must be > 0 Hz, not {traj.rate!r}")


# ============================================================================ shared pieces


@record
class _Robot:
    """What the passes need of the robot and the run."""

    frames: Frames
    inertia: np.ndarray  # (N, 3) kg m^2
    compliance: np.ndarray  # (J,) rad / N m
    mass: float
    dt: float
    spread: int  # samples over which a landing impulse is delivered
    handover: int  # samples: a support taking load for longer than this before a kink hands over
    reach: float  # m
    k0: float  # N/m per m of body: the floor's stiffness
    profile: Profile  # (its servos' damping, read where the bending at strikes needs it)


def _robot(profile: Profile, frames: Frames, dt: float) -> _Robot:
    N = frames.links
    inertia = np.array([link.inertia for link in profile.links], dtype=float).reshape(N, 3)
    stall = np.array([j.servo.stall_torque for j in profile.joints], dtype=float)
    deflection = np.array([j.servo.stall_deflection for j in profile.joints], dtype=float)
    compliance = np.where(stall > 0, deflection / np.where(stall > 0, stall, 1.0), 0.0)  # rad / N m
    mass = float(frames.masses.sum())
    handover = max(2, int(math.ceil(elastic_time(frames, inertia, compliance) / dt)))
    length = float(frames.lengths.sum())
    return _Robot(frames, inertia, compliance, mass, dt, _impact_samples(frames, inertia, compliance, dt),
                  handover, SAG_REACH * length,
                  mass * 9.81 / (FLOOR_SINK * float(np.mean(frames.lengths))), profile)


def impact_time(frames: Frames, inertia: np.ndarray, compliance: np.ndarray) -> float:
    """s, how long a landing impact lasts: half the period of a link swinging on its servo's
    compliance, ``pi sqrt(I c)`` with I the link's inertia about its joint (median over joints).

    A box landing on the floor is stopped by the nearest servo giving way (the floor is far
    stiffer); that local mode sets the contact time, a few milliseconds for the chapter's bodies
    (shorter than the 20 ms torque window, so it only shapes the unsmoothed peak).
    """
    if frames.links < 2 or not np.any(compliance > 0):
        return 0.0
    m, l = frames.masses[1:], frames.lengths[1:]
    I = m * l * l / 3.0 + inertia[1:, 1]
    # the median by sorting: np.median's NaN check imports numpy.ma (~15 ms on the first call) and
    # statistics costs ~7 ms to import; the middle value, or the mean of the middle two
    periods = np.sort(math.pi * np.sqrt(I * compliance), axis=None)
    return float(0.5 * (periods[(periods.size - 1) // 2] + periods[periods.size // 2]))


def elastic_time(frames: Frames, inertia: np.ndarray, compliance: np.ndarray) -> float:
    """s, half the period of the body's slowest bending mode on its servos: ``pi sqrt(I c)`` with I
    the inertia of the lighter side of the straight body about a joint (the largest over joints).

    A load that moves from one support to another more slowly than this meets a body that follows
    quasi-statically (a hand-over); faster, the body is struck (an impact).
    """
    n = frames.links
    if n < 2 or not np.any(compliance > 0):
        return 0.0
    l, m = frames.lengths, frames.masses
    ends = np.concatenate([[0.0], np.cumsum(l)])
    centres = 0.5 * (ends[:-1] + ends[1:])
    best = 0.0
    for j in range(n - 1):
        x = ends[j + 1]
        head = float(m[: j + 1] @ (x - centres[: j + 1]) ** 2 + inertia[: j + 1, 1].sum())
        tail = float(m[j + 1:] @ (centres[j + 1:] - x) ** 2 + inertia[j + 1:, 1].sum())
        best = max(best, math.pi * math.sqrt(min(head, tail) * compliance[j]))
    return best


def _impact_samples(frames: Frames, inertia: np.ndarray, compliance: np.ndarray, dt: float) -> int:
    return max(1, int(round(impact_time(frames, inertia, compliance) / dt)))


def grip_limited(v: np.ndarray, amax: np.ndarray, dt: float) -> np.ndarray:
    """(T, d) velocities ``v`` with every change held to ``amax`` (T,) per second (norm of the
    change over d components): a body cannot change speed faster than its floor's friction
    accelerates it. Where the supports' kinematics ask for a jump (the grip passes to a support
    moving otherwise), the body slides at that support until it has caught up."""
    T = v.shape[0]
    if T < 2:
        return v
    cap = np.maximum(amax, 0.0) * dt
    step = np.linalg.norm(np.diff(v, axis=0), axis=1)
    jumps = np.flatnonzero(step > cap[1:] * (1 + 1e-9) + 1e-15) + 1
    if jumps.size == 0:
        return v
    out = v.copy()
    t = int(jumps[0])
    while t < T:
        d = v[t] - out[t - 1]
        n = float(np.linalg.norm(d))
        if n <= cap[t] * (1 + 1e-12):
            out[t] = v[t]  # caught up: follow the kinematics to the next jump
            later = jumps[jumps > t]
            if later.size == 0:
                break
            t = int(later[0])
            continue
        out[t] = out[t - 1] + d * (cap[t] / n)
        t += 1
    return out


def _cumtrapz(x: np.ndarray, dt: float) -> np.ndarray:
    out = np.zeros_like(x)
    if x.shape[0] > 1:
        out[1:] = np.cumsum(0.5 * (x[1:] + x[:-1]) * dt, axis=0)
    return out


def _rz(psi: np.ndarray) -> np.ndarray:
    c, s = np.cos(psi), np.sin(psi)
    R = np.zeros((*psi.shape, 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


@record
class _Supports:
    """Loaded points as dense per-instant lists (K entries, padding has no load)."""

    index: np.ndarray  # (T, K) into the P candidate points
    valid: np.ndarray  # (T, K)
    X: np.ndarray  # (T, K) rest frame
    Y: np.ndarray
    normal: np.ndarray  # (T, K) N


def _supports(N: np.ndarray, X: np.ndarray, Y: np.ndarray) -> _Supports:
    index, valid = (np.ascontiguousarray(a.T) for a in _pack((N > 0).T))  # (T, K)
    rows = np.arange(N.shape[0])[:, None]
    return _Supports(index, valid, X[rows, index] * valid, Y[rows, index] * valid, N[rows, index] * valid)


def _scatter(values: np.ndarray, sup: _Supports, shape: tuple[int, int]) -> np.ndarray:
    """(T, P) per-point array from per-support values (T, K)."""
    out = np.zeros(shape)
    t, k = np.nonzero(sup.valid)
    out[t, sup.index[t, k]] = values[t, k]
    return out


def _friction(model: str, sup: _Supports, u: np.ndarray, need: np.ndarray, mu: float,
              twist: np.ndarray | None) -> fr.FrictionSolution:
    if model == "stick":
        return fr.stick(sup.normal, sup.X, sup.Y, u, need, mu)
    assert twist is not None, "the chapter model needs the body's twist along its curve"
    return fr.chapter(sup.normal, sup.X, sup.Y, u, twist, need, mu)


def _owner_split(owner: np.ndarray, partner: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    partner = owner if partner is None else partner
    return owner, partner, np.where(partner == owner, 1.0, 0.5)


def _to_links(values: np.ndarray, owner: np.ndarray, partner: np.ndarray | None, N: int) -> np.ndarray:
    """(T, N, ...) sums of per-point values (T, P, ...) onto the links (a chain point: half to each
    of its two links -- it has no moment about their joint, so either would do)."""
    own, par, frac = _owner_split(owner, partner)
    T, P = values.shape[:2]
    rest = values.shape[2:]
    v = values.reshape(T, P, -1)
    if partner is None and P % N == 0 and np.array_equal(owner, np.repeat(np.arange(N), P // N)):
        per = P // N  # points grouped evenly by link: add the groups' columns
        g = v.reshape(T, N, per, -1)
        out = g[:, :, 0].copy()
        for i in range(1, per):
            out += g[:, :, i]
        return out.reshape((T, N, *rest))
    out = np.zeros((T, N, v.shape[2]))
    by_point = np.swapaxes(out, 0, 1)  # a view: add along the points axis
    np.add.at(by_point, own, np.swapaxes(v * frac[None, :, None], 0, 1))
    np.add.at(by_point, par, np.swapaxes(v * (1.0 - frac)[None, :, None], 0, 1))
    return out.reshape((T, N, *rest))


def _chain_partner(frames: Frames) -> np.ndarray | None:
    if boxed(frames):
        return None
    return np.minimum(np.arange(frames.links + 1), frames.links - 1)


# ============================================================================ planar bodies


def _links_first(a: np.ndarray) -> np.ndarray:
    """A (T, n) array as (n, T), contiguous: the planar path's layout."""
    return np.ascontiguousarray(a.T)


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class _LineFrame:
    """The rest frame of a planar body: origin at the CoG's foot, X along the floor, per sample."""

    gx: np.ndarray  # (T,) m, the CoG in the body frame
    gz: np.ndarray
    c: np.ndarray  # (T,) cos and sin of the floor angle gamma
    s: np.ndarray
    h: np.ndarray  # (T,) m, the CoG's height

    def to_rest(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n, T) body-frame coordinates to the rest frame (origin at the CoG's foot)."""
        dx, dz = x - self.gx, z - self.gz
        X = dx * self.c
        X += dz * self.s
        dz *= self.c
        dz -= dx * self.s  # -dx s + dz c
        dz += self.h
        return X, dz


@record(eq=False, repr=False)
class _PlanarRest:
    """A planar body at rest on the floor (every tip a fall), in its rest frame, links (points,
    joints) first and time last: what both passes read."""

    body: PlanarBody
    rock: Rocking
    frame: _LineFrame
    gX: float  # m/s^2, gravity along the rest frame's X and Z
    gZ: float
    com_x: np.ndarray  # (N, T) m, link centres
    com_z: np.ndarray
    jx: np.ndarray  # (J, T) m, joints
    jz: np.ndarray
    X: np.ndarray  # (P, T) m, the candidate contact points
    Z: np.ndarray
    ident: np.ndarray  # (P, T) their material identities
    owner: np.ndarray  # (P,) their links
    partner: np.ndarray | None  # (P,) a chain point's other link (None: boxes)
    stiffness: np.ndarray  # (P,) N/m, the floor's springs
    phi: np.ndarray  # (N, T) rad, world pitch of every link (the travel does not turn it)
    events: list[tuple[int, int]]  # the velocity kinks at landings (``kinks``)
    pitch_joint: np.ndarray  # (J,) bool
    m: np.ndarray  # (N, 1) kg
    Iy: np.ndarray  # (N, 1) kg m^2

    @property
    def gamma(self) -> np.ndarray:
        return self.rock.gamma

    @property
    def h(self) -> np.ndarray:
        return self.rock.height

    @property
    def rx(self) -> np.ndarray:
        """(N, T) link centres relative to the CoG."""
        return self.com_x

    @cached_property
    def rz(self) -> np.ndarray:
        return self.com_z - self.h

    @property
    def ox(self) -> np.ndarray:
        """(J, T) joints relative to the CoG."""
        return self.jx

    @cached_property
    def oz(self) -> np.ndarray:
        return self.jz - self.h


def _planar_rest(env: Environment, robot: _Robot, pitch: np.ndarray) -> _PlanarRest:
    """The rest a planar body follows on the floor (``settle_planar``: falls instead of jumps) and
    its links, joints and candidate contact points in that rest's frame."""
    frames = robot.frames
    T, N = frames.samples, frames.links
    gX, gZ = -env.g * math.sin(env.slope), -env.g * math.cos(env.slope)
    body = PlanarBody(frames)
    rest = rest_planar(body, env.slope)
    # a landing rocks the body over the point it strikes where that outlasts the body's elastic time
    rock = settle_planar(body, rest, np.array([gX, gZ]), robot.inertia[:, 1], robot.dt, env.slope,
                         elastic=robot.handover * robot.dt)
    gamma = rock.gamma
    frame = _LineFrame(body.gx, body.gz, np.cos(gamma), np.sin(gamma), rock.height)
    com_x, com_z = frame.to_rest(body.cxT, body.czT)  # (N, T)
    jx, jz = frame.to_rest(_links_first(body.px[:, 1:-1]), _links_first(body.pz[:, 1:-1]))  # (J, T)
    x, z, ident = body.low_corners(gamma)
    if ident is None:
        ident = np.broadcast_to(np.arange(N + 1)[:, None], (N + 1, T))
    X, Z = frame.to_rest(x, z)  # (P, T)
    return _PlanarRest(body, rock, frame, gX, gZ, com_x, com_z, jx, jz, X, Z, ident, body.owner,
                       _chain_partner(frames), robot.k0 * body.share, _links_first(pitch) + gamma,
                       kinks(rock.boundary, robot.spread), frames.axes == 1, frames.masses[:, None],
                       robot.inertia[:, 1, None])


@record(eq=False, repr=False)
class _PlanarLoads:
    """What a planar motion asks of each link's neighbours and the floor (N, T), and in total (T,)."""

    fx: np.ndarray  # N, m (a - g) of each link
    fz: np.ndarray
    mom: np.ndarray  # N m, its moment about the CoG (y component)
    Fx: np.ndarray  # (T,) the sums: what the floor must give
    Fz: np.ndarray
    dL: np.ndarray


def _planar_loads(rest: _PlanarRest, a_x: np.ndarray, a_z: np.ndarray, alpha: np.ndarray) -> _PlanarLoads:
    """The loads of the links' accelerations ``a_x``, ``a_z``, ``alpha`` (N, T) against gravity."""
    fx, fz = a_x - rest.gX, a_z - rest.gZ
    fx *= rest.m
    fz *= rest.m
    mom = rest.rz * fx
    mom -= rest.rx * fz
    mom += rest.Iy * alpha
    return _PlanarLoads(fx, fz, mom, fx.sum(axis=0), fz.sum(axis=0), mom.sum(axis=0))


def _planar_split(rest: _PlanarRest, robot: _Robot, loads: _PlanarLoads, before: Split | None = None) -> Split:
    """The normal forces (P, T) that carry ``loads``: the floor's springs and the servos' yield
    (``split_planar``), warm-started from the split ``before`` of the same poses when given."""
    tau0 = planar_sweep(loads.fx, loads.fz, loads.mom, rest.ox, rest.oz, rest.pitch_joint)
    chain = LineChain(rest.jx, rest.pitch_joint.astype(float), robot.compliance, tau0)
    return split_planar(rest.X, rest.Z, rest.owner, rest.stiffness, loads.Fz, -rest.h * loads.Fx - loads.dL, chain,
                        robot.frames.links, robot.reach, None if before is None else before.active, like=before)


def _planar_split_at(rest: _PlanarRest, robot: _Robot, loads: _PlanarLoads, before: Split,
                     cols: np.ndarray) -> Split:
    """``_planar_split`` at the instants ``cols`` only, started from ``before``'s loaded sets."""
    tau0 = planar_sweep(loads.fx, loads.fz, loads.mom, rest.ox, rest.oz, rest.pitch_joint)
    chain = LineChain(rest.jx[:, cols], rest.pitch_joint.astype(float), robot.compliance, tau0[:, cols])
    return split_planar(rest.X[:, cols], rest.Z[:, cols], rest.owner, rest.stiffness, loads.Fz[cols],
                        (-rest.h * loads.Fx - loads.dL)[cols], chain, robot.frames.links, robot.reach,
                        before.active[:, cols])


def _planar_friction(rest: _PlanarRest, robot: _Robot, model: str, mu: float, split: Split, Fx: np.ndarray,
                     V: np.ndarray | None) -> tuple[_LineSupports, fr.LineFriction]:
    """The supports of ``split`` and the friction they give against the floor force ``Fx`` (T,)
    (stick: V a start for the travel speed; chapter: the speed along the curve)."""
    sup = _line_supports(split.normal, rest.X)
    u = _line_point_velocity(rest.body, rest.ident, sup, rest.gamma, robot.dt, (rest.frame.c, rest.frame.s))
    if model == "stick":
        return sup, fr.stick_line(sup.normal, u, Fx, mu, guess=V)
    assert V is not None, "the chapter model needs the speed along the curve"
    return sup, fr.chapter_line(sup.normal, u, V, Fx, mu)


@record(eq=False, repr=False)
class _PlanarPassA:
    """Pass A's results: the rest motion without its kinks' spikes, its normal forces, the travel."""

    smooth_t: np.ndarray  # (T, 3N) a_x, a_z, alpha of every link, the kinks' spikes removed
    excess: np.ndarray  # (E, 3N) each kink's impulse rate (``spikes``)
    split: Split
    start: np.ndarray | None  # (T,) where pass B's friction solve starts (stick: the travel speed)
    travel: np.ndarray  # (T,) m, the body's travel along the floor's X


def _planar_pass_a(rest: _PlanarRest, robot: _Robot, env: Environment, model: str) -> _PlanarPassA:
    """Pass A: the smooth part of the rest motion, its normal forces and the travel they allow."""
    N, dt = robot.frames.links, robot.dt
    raw = _second_difference(np.concatenate([rest.com_x, rest.com_z, rest.phi]), dt)  # (3N, T): a_x, a_z, alpha
    smooth_t, excess = spikes(raw.T, rest.events)
    smooth = smooth_t.T
    loads = _planar_loads(rest, smooth[:N], smooth[N:2 * N], smooth[2 * N:])
    split = _planar_split(rest, robot, loads)
    along = _planar_along_curve(robot.frames, rest.phi, rest.com_x, rest.com_z, dt) if model == "chapter" else None
    _, sol = _planar_friction(rest, robot, model, env.friction, split, loads.Fx, along)
    V = sol.V
    start = V if model == "stick" else along  # pass B's travel starts from pass A's
    if model == "stick":  # the friction the supports can give bounds how fast the body's speed changes
        V = grip_limited(V[:, None], env.friction * np.maximum(loads.Fz, 0.0) / robot.mass, dt)[:, 0]
    return _PlanarPassA(smooth_t, excess, split, start, _cumtrapz(V, dt))


@record(eq=False, repr=False)
class _PlanarImpulses:
    """The kinks' impulses placed: their windows, and the motion (3N + 1, T: a_x, a_z, alpha per
    link, the travel's a_x) with all of them (``full``) or only their calm shares (``calm``)."""

    windows: list[list[Window]]
    full: np.ndarray
    calm: np.ndarray


def _planar_impulses(rest: _PlanarRest, robot: _Robot, a: _PlanarPassA) -> _PlanarImpulses:
    """Where each kink's impulse goes -- on the new supports, at once (an impact) or over a
    hand-over -- and the motion with it delivered, the travel's own kinks included."""
    rock = rest.rock
    assert rock.a is not None and rock.b is not None, "settle_planar follows a support pair"
    pairs = np.stack([rock.a, rock.b], axis=1)
    released = _releases(rest.events, a.excess, rest.X, rest.Z, robot.reach, rest.rx, rest.rz, rest.h,
                         rest.m[:, 0], robot.inertia[:, 1])
    windows = _windows(rest.events, pairs, rest.ident, a.split.normal, robot, points_first=True,
                       corners=4 if rest.body.boxed else 0, owner=rest.owner, released=released)
    # the travel's own kinks in the last column: it moves every link alike (no share in a
    # cantilever's windows)
    zero = np.zeros(1)
    per_column = [[w if w.weight is None else dataclasses.replace(w, weight=np.concatenate(
                       (w.weight, w.weight, w.weight, zero))) for w in parts] for parts in windows]
    travel_t, travel_excess = spikes(second_derivative(a.travel[:, None], robot.dt), rest.events)
    both_t = np.concatenate([a.smooth_t, travel_t], axis=1)
    both_excess = np.concatenate([a.excess, travel_excess], axis=1)
    full = deliver(both_t, both_excess, per_column).T
    calm = deliver(both_t, both_excess, [[w for w in parts if w.start < k2] for parts, (_, k2)
                                         in zip(per_column, rest.events, strict=True)]).T
    return _PlanarImpulses(windows, full, calm)


def _planar_motion_loads(rest: _PlanarRest, motion: np.ndarray) -> _PlanarLoads:
    """The loads of a motion (3N + 1, T) laid out as ``_PlanarImpulses``' (the travel moves every link)."""
    N = rest.m.shape[0]
    return _planar_loads(rest, motion[:N] + motion[3 * N], motion[N:2 * N], motion[2 * N:3 * N])


@record(eq=False, repr=False)
class _PlanarPassB:
    """Pass B's results: the normal forces with the impacts (``split``) and without (``calm``),
    and the loads of the motion with them (``loads``) and without (``calm_loads``)."""

    split: Split
    loads: _PlanarLoads
    calm: np.ndarray  # (P, T) N
    calm_loads: _PlanarLoads


def _planar_pass_b(rest: _PlanarRest, robot: _Robot, a: _PlanarPassA, imp: _PlanarImpulses) -> _PlanarPassB:
    """Pass B, warm-started: the elastic split takes the sustained load and the hand-overs (slow
    enough for the body to follow); an impact's impulse is taken where the body rests (``_struck``)."""
    loads_c = _planar_motion_loads(rest, imp.calm)
    split = _planar_split(rest, robot, loads_c, a.split)
    loads = _planar_motion_loads(rest, imp.full)
    h = rest.h
    struck, bad = _struck(split.normal.T, rest.X.T, None, loads.Fz - loads_c.Fz,
                          (-h * (loads.Fx - loads_c.Fx) - (loads.dL - loads_c.dL))[:, None],
                          _landed(split.normal.T, rest.events, imp.windows, robot.handover)[0])
    struck = np.ascontiguousarray(struck.T)
    if bad.size:  # the resting supports cannot take it without pulling: the elastic split of it all
        struck[:, bad] = _planar_split_at(rest, robot, loads, split, bad).normal
    return _PlanarPassB(dataclasses.replace(split, normal=struck), loads, split.normal, loads_c)


def _planar_bending(rest: _PlanarRest, robot: _Robot, a: _PlanarPassA, imp: _PlanarImpulses,
                    b: _PlanarPassB) -> np.ndarray:
    """(J, T) N m: what the chain's bending on its servos changes in the joint torques at the
    strikes (``bending``): each impact's torque as the rigid rest delivers it (the loads of the
    impulse and the floor's impulsive forces, its horizontal part where the normal part lands)
    replaced by the supported chain's damped bending response to the same velocity change."""
    N, T, dt = robot.frames.links, robot.frames.samples, robot.dt
    dN = b.split.normal - b.calm
    dFx = b.loads.Fx - b.calm_loads.Fx
    push = np.maximum(dN, 0.0)
    total = push.sum(axis=0)
    dF = push * np.divide(dFx, total, out=np.zeros_like(dFx), where=total > 0)
    h, X, owner, partner = rest.h, rest.X, rest.owner, rest.partner
    ext_x = _line_to_links(dF, owner, partner, N)
    ext_z = _line_to_links(dN, owner, partner, N)
    ext_m = _line_to_links(-h * dF - X * dN, owner, partner, N)
    rigid = planar_sweep(b.loads.fx - b.calm_loads.fx - ext_x, b.loads.fz - b.calm_loads.fz - ext_z,
                         b.loads.mom - b.calm_loads.mom - ext_m, rest.ox, rest.oz, rest.pitch_joint)
    out = -rigid
    flexes = rest.pitch_joint & (robot.compliance > 0)
    joints = np.flatnonzero(flexes)
    if joints.size == 0:
        return out
    kp_all = np.divide(1.0, robot.compliance, out=np.zeros_like(robot.compliance), where=robot.compliance > 0)
    kp, kv = kp_all[joints], servo.damping(robot.profile, kp_all)[joints]  # gaitc.sim's servos
    m, Iy = rest.m[:, 0], rest.Iy[:, 0]
    rock = rest.rock
    assert rock.a is not None and rock.b is not None, "settle_planar follows a support pair"
    for i, ((_, k2), parts) in enumerate(zip(rest.events, imp.windows, strict=True)):
        share = sum(w.share for w in parts if w.start >= k2 and w.weight is None)
        if share <= 0:
            continue
        cx, cz, jx, jz = rest.com_x[:, k2], rest.com_z[:, k2], rest.jx[:, k2], rest.jz[:, k2]
        M, Jv = bd.chain_matrices(cx, cz, m, Iy, jx, jz, flexes)
        # the rigid rest's change of velocity at the kink (its impact share): a rigid motion,
        # fitted to every link's change of a_x, a_z, alpha
        cols = np.concatenate([Jv[:, 0, :3], Jv[:, 1, :3], np.tile([[0.0, 0.0, 1.0]], (N, 1))])
        du = np.zeros(M.shape[0])
        du[:3] = np.linalg.lstsq(cols, a.excess[i, :3 * N] * (dt * share), rcond=None)[0]
        # held: the points the rest stands on after the strike
        on = np.flatnonzero((rest.ident[:, k2] == rock.a[k2]) | (rest.ident[:, k2] == rock.b[k2]))
        G = bd.point_rows(X[on, k2], rest.Z[on, k2], owner[on], cx, cz, jx, jz, flexes)
        resp = bd.strike(M, G, du, kp, kv, joints)
        L = min(T - k2, max(1, int(math.ceil(min(bd.LONGEST, 5.0 * resp.decay) / dt))))
        out[joints, k2:k2 + L] += resp.averaged(0.0, dt, L)
    return out


def _planar_outcome(rest: _PlanarRest, robot: _Robot, model: str, split: Split, loads: _PlanarLoads,
                    sup: _LineSupports, sol: fr.LineFriction, travel: np.ndarray,
                    windows: list[list[Window]], bend: np.ndarray | None = None) -> _Outcome:
    """The floor's forces on the links (rest frame = floor frame here, moments about the CoG), the
    chapter model's pull at the head, what the contact could not balance, and the joint torques."""
    T, N = robot.frames.samples, robot.frames.links
    h, X, owner, partner = rest.h, rest.X, rest.owner, rest.partner
    Fpt = np.zeros_like(X)
    k, t = np.nonzero(sup.valid)
    Fpt[sup.index[k, t], t] = sol.force[k, t]
    Npt = split.normal
    ext_x = _line_to_links(Fpt, owner, partner, N)
    ext_z = _line_to_links(Npt, owner, partner, N)
    ext_m = _line_to_links(-h * Fpt - X * Npt, owner, partner, N)
    pull = np.zeros((T, 3))
    head_x, head_z = rest.frame.to_rest(rest.body.px[:, 0], rest.body.pz[:, 0])
    if model == "chapter":
        px = loads.Fx - ext_x.sum(axis=0)
        couple = loads.dL - ext_m.sum(axis=0) - ((head_z - h) * px)
        ext_x[0] += px
        ext_m[0] += (head_z - h) * px + couple
        pull[:, 0] = px
    res = np.zeros((T, 6))
    res[:, 0] = loads.Fx - ext_x.sum(axis=0)
    res[:, 2] = loads.Fz - ext_z.sum(axis=0)
    res[:, 4] = loads.dL - ext_m.sum(axis=0)
    fxe, fze = loads.fx - ext_x, loads.fz - ext_z
    mome = loads.mom - ext_m
    head, tail = planar_sweep(fxe, fze, mome, rest.ox, rest.oz, rest.pitch_joint, "both")
    if bend is not None:  # the chain's bending at its strikes (``_planar_bending``)
        head += bend
        tail += bend
    # the CoG in the floor frame: over the rest frame's origin, moved along X by the travel
    cog_world = np.zeros((T, 3))
    cog_world[:, 0], cog_world[:, 2] = travel, h
    deferred = _planar_deferred(rest, robot, travel, head_x, head_z, ext_x, ext_z, ext_m)
    return _Outcome(_links_first(0.5 * (head + tail)), _links_first(tail), cog_world, sol.required, sol.slip, pull,
                    res, _links_first(ext_z), deferred, _transients(T, rest.events, windows))


def _planar_deferred(rest: _PlanarRest, robot: _Robot, travel: np.ndarray, head_x: np.ndarray, head_z: np.ndarray,
                     ext_x: np.ndarray, ext_z: np.ndarray,
                     ext_m: np.ndarray) -> Callable[[], tuple[np.ndarray, np.ndarray, Frames]]:
    """What builds the floor-frame link forces, moments and poses when first read (``check`` needs none)."""
    frames = robot.frames
    T, N = frames.samples, frames.links
    h, phi = rest.h, rest.phi

    def deferred() -> tuple[np.ndarray, np.ndarray, Frames]:
        # world poses (floor frame): the rest pose moved along X by the travel
        world = pitch_frames(np.ascontiguousarray(phi.T), frames.lengths, frames.masses, frames.sizes,
                             frames.axes, np.stack([head_x + travel, head_z], axis=1))
        link_force = np.zeros((T, N, 3))
        link_force[..., 0], link_force[..., 2] = ext_x.T, ext_z.T
        link_moment = np.zeros((T, N, 3))
        # about the floor-frame origin: the moment about the CoG plus cog x force (y components)
        link_moment[..., 1] = (ext_m + h * ext_x - travel * ext_z).T
        return link_force, link_moment, world

    return deferred


def _planar(env: Environment, model: str, robot: _Robot, pitch: np.ndarray) -> _Outcome:
    """The estimate of a body bent in its vertical plane (the chapter's case), in 2-D arrays laid
    out links (or points, joints, supports) first, time last: every operation runs along long rows.
    pitch: (T, N) rad, the links' pitch in the body frame (``frames.pitch``)."""
    rest = _planar_rest(env, robot, pitch)
    a = _planar_pass_a(rest, robot, env, model)
    imp = _planar_impulses(rest, robot, a)
    b = _planar_pass_b(rest, robot, a, imp)
    sup, sol = _planar_friction(rest, robot, model, env.friction, b.split, b.loads.Fx, a.start)
    return _planar_outcome(rest, robot, model, b.split, b.loads, sup, sol, a.travel, imp.windows,
                           _planar_bending(rest, robot, a, imp, b) if BENDING else None)


def _second_difference(x: np.ndarray, dt: float) -> np.ndarray:
    """d2/dt2 along the last axis (time): ``newton_euler.second_derivative`` for rows of samples."""
    out = np.empty_like(x) if x.shape[-1] >= 3 else np.zeros_like(x)
    if x.shape[-1] >= 3:
        mid = out[..., 1:-1]
        np.multiply(x[..., 1:-1], 2, out=mid)
        np.subtract(x[..., 2:], mid, out=mid)
        mid += x[..., :-2]
        mid /= dt**2
        out[..., 0], out[..., -1] = out[..., 1], out[..., -2]
    return out


@record
class _LineSupports:
    """Loaded points of a planar body as dense per-instant lists, supports first (K, T)."""

    index: np.ndarray  # into the P candidate points
    valid: np.ndarray
    X: np.ndarray  # m, rest frame
    normal: np.ndarray  # N (0 on padding)


def _line_supports(N: np.ndarray, X: np.ndarray) -> _LineSupports:
    """The loaded points of the normal forces N (P, T) at X (P, T)."""
    index, valid = _pack(N > 0)
    at = index * N.shape[1] + np.arange(N.shape[1])
    return _LineSupports(index, valid, np.take(X, at) * valid, np.take(N, at) * valid)


def _line_to_links(values: np.ndarray, owner: np.ndarray, partner: np.ndarray | None, N: int) -> np.ndarray:
    """(N, T) sums of per-point values (P, T) onto the links: a box's two corners, or a chain
    point's half to each of its two links."""
    if partner is None:
        if values.shape[0] == 2 * N:
            return values[0::2] + values[1::2]
        out = np.zeros((N, values.shape[1]))
        np.add.at(out, owner, values)
        return out
    own, par, frac = _owner_split(owner, partner)
    out = np.zeros((N, values.shape[1]))
    np.add.at(out, own, values * frac[:, None])
    np.add.at(out, par, values * (1.0 - frac)[:, None])
    return out


def _line_point_velocity(body: PlanarBody, ident: np.ndarray, sup: _LineSupports, gamma: np.ndarray,
                         dt: float, cos_sin: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """(K, T) m/s: rest-frame velocity along X of each support's material point (central
    differences of the same corner; one-sided at the ends). cos_sin: of ``gamma``, when known."""
    K, T = sup.index.shape
    if T < 2:
        return np.zeros((K, T))
    t = np.arange(T)
    ids = np.take(ident, sup.index * T + t)
    ahead, behind = np.minimum(t + 1, T - 1), np.maximum(t - 1, 0)
    cg, sg = (np.cos(gamma), np.sin(gamma)) if cos_sin is None else cos_sin

    def along(rows: np.ndarray) -> np.ndarray:
        x, z = body.point(ids, rows)
        return (x - body.gx[rows]) * cg[rows] + (z - body.gz[rows]) * sg[rows]

    return (along(ahead) - along(behind)) / ((ahead - behind) * dt) * sup.valid


def _releases(events: list[tuple[int, int]], excess: np.ndarray, X: np.ndarray, Z: np.ndarray, reach: float,
              rx: np.ndarray, rz: np.ndarray, h: np.ndarray, m: np.ndarray, Iy: np.ndarray) -> list[bool]:
    """Per kink of a planar body: is it a release rather than an impact?

    The floor gives an impulse only by pushing, where the body can touch it: the kink's impulse
    (the normal impulse the floor must give, from ``excess`` (E, 3N) of a_x, a_z, alpha per link,
    and its moment) must have its centre within the points that can reach the floor (those the
    servos' yield can bring down, ``reach`` above the lowest). Where it cannot be given at all
    (its centre beyond every such point, or it would have to pull), no point of the body is
    struck: the kink is the rest's pivot passing on while the old support lets go -- a release,
    which the body's compliance carries smoothly (MuJoCo's contact forces show no spike there).
    X, Z (P, T) the candidate points in the rest frame; rx, rz (N, T) link centres about the
    CoG; h (T,) the CoG's height.
    """
    if not events:
        return []
    N = m.size
    ks = np.array([k2 for _, k2 in events])
    ax, az, al = excess[:, :N] * m, excess[:, N:2 * N] * m, excess[:, 2 * N:3 * N]  # all kinks at once
    Fz = az.sum(axis=1)
    dL = (rz[:, ks].T * ax).sum(axis=1) - (rx[:, ks].T * az).sum(axis=1) + al @ Iy
    pushes = Fz > 0
    centre = np.divide(-h[ks] * ax.sum(axis=1) - dL, Fz, out=np.zeros_like(Fz), where=pushes)
    z, x = Z[:, ks], X[:, ks]  # (P, E)
    near = z <= z.min(axis=0) + reach
    within = (np.where(near, x, np.inf).min(axis=0) <= centre) & (centre <= np.where(near, x, -np.inf).max(axis=0))
    return (~(pushes & within)).tolist()


def _loaded_spans(owner: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per event: the first and last loaded link after it, and whether any is loaded ((E,) each),
    from the candidate points' ``owner`` (P,) and their loads ``normal`` (P, E) after each event."""
    N = int(owner.max()) + 1 if owner.size else 0
    on = normal > 0
    first = np.where(on, owner[:, None], N).min(axis=0, initial=N)
    last = np.where(on, owner[:, None], -1).max(axis=0, initial=-1)
    return first, last, np.asarray(on.any(axis=0))


def _new_points(supports: np.ndarray, k1: np.ndarray, k2: np.ndarray,
                corners: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The points each event lands on: (E, S) the supports after it (``supports[k2]``), which of
    them are new (not among the supports before it, ``supports[k1 - 1]``; each once), and which of
    those are the other corner of a link that already supported the body (``corners`` per link)."""
    after, before = supports[k2], supports[k1 - 1]  # (E, S)
    S = after.shape[1]
    new = (after >= 0) & ~(after[:, :, None] == before[:, None, :]).any(axis=2)
    for s in range(1, S):  # each point once
        new[:, s] &= ~(after[:, s:s + 1] == after[:, :s]).any(axis=1)
    rocked = np.zeros_like(new)
    if corners:
        was = np.where(before >= 0, before // corners, -1)  # the links supporting before
        rocked = ((after // corners)[:, :, None] == was[:, None, :]).any(axis=2)
    return after, new, rocked


def _handover_start(points: np.ndarray, k1: np.ndarray, look: int, boxed: bool, ident: np.ndarray,
                    normal: np.ndarray) -> np.ndarray:
    """(Q,) for each point landed on, ``points`` (Q,), at a kink starting at ``k1`` (Q,): the first
    sample from which it had been taking load without a break up to the kink (looked for over the
    ``look`` samples before it); -1 where it was not loaded just before the kink (an impact).

    ident, normal: (P, T) the candidate points' identities and smooth normal forces; a point
    carries load where its force is over 1e-3 of the instant's total. boxed: the points are the
    links' low corner pairs (identity 4 k + 2 b_x + b_z in rows 2 k, 2 k + 1), else any row."""
    Q, P = points.size, ident.shape[0]
    lo = np.maximum(k1 - look, 0)
    width = k1 - lo  # (Q,) >= 1
    span = np.arange(look)
    inside = span < width[:, None]  # (Q, look)
    cols = np.minimum(lo[:, None] + span, k1[:, None] - 1)
    total = normal.sum(axis=0)
    if boxed:
        rows = (2 * (points // 4))[:, None, None] + np.arange(2)[:, None]  # (Q, 2, 1)
        c = cols[:, None, :]
        at = (ident[rows, c] == points[:, None, None]) & (normal[rows, c] > 1e-3 * total[c])
        loaded = at[:, 0] | at[:, 1]
    else:
        loaded = np.zeros((Q, look), dtype=bool)
        chunk = max(1, (1 << 20) // max(P * look, 1))
        for q0 in range(0, Q, chunk):
            c = cols[q0:q0 + chunk]
            at = (ident[:, c] == points[q0:q0 + chunk, None]) & (normal[:, c] > 1e-3 * total[c])
            loaded[q0:q0 + chunk] = at.any(axis=0)
    loaded &= inside
    gap = (inside & ~loaded)[:, ::-1]
    last_gap = np.where(gap.any(axis=1), look - 1 - gap.argmax(axis=1), -1)
    return np.where(loaded[np.arange(Q), width - 1], lo + last_gap + 1, -1)


def _windows(events: list[tuple[int, int]], supports: np.ndarray, ident: np.ndarray, normal: np.ndarray,
             robot: _Robot, points_first: bool = False, corners: int = 0,
             owner: np.ndarray | None = None, released: list[bool] | None = None) -> list[list[Window]]:
    """Where each kink's impulse goes (sample windows, see ``newton_euler.impulse``).

    supports: (T, S) material identities of the body's supports at every sample (-1: none); ident (T, P) of
    the candidate points whose smooth normal forces are ``normal`` (T, P) ((P, T) each when
    ``points_first``); corners: identities per link (box corners: 4 in the plane, 8 in space; 0
    for chain points). The points the body comes to rest on at a kink that were not supports
    before either land (an impact: the impulse from the kink on, over the impact time) or had been
    taking load through the body's compliance (a hand-over: the impulse over the time they were
    loaded). A hand-over shorter than the body's elastic time is that share dynamic: the rest of
    the impulse lands as an impact. The other corner of a link that already supported the body is
    struck, never handed over: the link rocks over onto it within milliseconds, whatever load the
    elastic split gave that corner before.

    With ``owner`` (P,) (the link of each candidate point; planar bodies), a cantilever struck at
    its root (``_cantilevers``) is a base-excited oscillator on its servos: it springs back, no
    floor contact there to absorb it (``_rebounds``). Momentum is unchanged over the event.
    Every event's rules are taken at once (arrays over the events); only the windows are built one
    by one.
    """
    if not events:
        return []
    impact = robot.handover
    if not points_first:
        ident, normal = ident.T, normal.T
    P = ident.shape[0]
    N = robot.frames.links
    # (a planar box body's low corners are its links' pairs by construction: ``low_corners``)
    boxed = 2 * N == P and ((points_first and corners == 4) or bool(
        np.all((ident >> 2) == np.arange(P)[:, None] // 2)))  # ident >= 0
    ev = np.array(events)
    k1, k2 = ev[:, 0], ev[:, 1]
    E = k1.size
    rel = np.zeros(E, dtype=bool) if released is None else np.asarray(released, dtype=bool)
    after, new, rocked = _new_points(supports, k1, k2, corners)
    new &= ~rel[:, None]
    # the points landed on that can have been handed the load: not the other corner of a rocked link
    e, s = np.nonzero(new & ~rocked)
    start = np.full(E, -1)
    if e.size:
        s0 = _handover_start(after[e, s], k1[e], 8 * impact, boxed, ident, normal)
        ok = s0 >= 0
        first = np.full(E, np.iinfo(np.int64).max)
        np.minimum.at(first, e[ok], s0[ok])
        start = np.where(first < np.iinfo(np.int64).max, first, -1)
    # a support loaded for longer than the body's elastic time before the kink took the load
    # over quasi-statically; for a shorter time, that share of the impulse is an impact
    part = np.where(start >= 0, np.clip((k2 - start) / max(impact, 1), 0.0, 1.0), 0.0)
    out: list[list[Window]] = []
    spread = robot.spread
    for k, s0, p, r in zip(k2.tolist(), start.tolist(), part.tolist(), rel.tolist(), strict=True):
        if r:  # a release: over the elastic time before it
            out.append([Window(max(0, k + 1 - impact), k + 1, 1.0)])
            continue
        parts = [Window(k, k + spread, 1.0 - p)]
        if s0 >= 0 and p > 0:
            parts.append(Window(s0, k + 1, p))
        out.append(parts)
    if owner is not None and REBOUND > 0:
        hit = ~rel & (part < 1.0) & new.any(axis=1)
        if hit.any():
            _rebounds(out, np.flatnonzero(hit), k2, part, after, new, owner, normal, robot, corners > 0)
    return out


def _rebounds(out: list[list[Window]], at: np.ndarray, k2: np.ndarray, part: np.ndarray, after: np.ndarray,
              new: np.ndarray, owner: np.ndarray, normal: np.ndarray, robot: _Robot, boxes: bool) -> None:
    """Append to the windows ``out`` of the events ``at`` that strike a cantilever at its root
    (``_cantilevers``) its rebound: its links take their impact share over a quarter period of its
    swing (``_rebound_samples``) instead of the impact time, and ``REBOUND`` times that share
    again, given back over the elastic time after."""
    N = robot.frames.links
    head, tail = _cantilevers(after[at], new[at], owner, normal[:, k2[at]], N, boxes)
    k = np.arange(N)
    # the struck cantilevers in order: by event, the head end's before the tail end's
    which = np.concatenate([np.flatnonzero(head > 0), np.flatnonzero(tail < N)])
    is_tail = np.arange(which.size) >= np.count_nonzero(head > 0)
    order = np.lexsort((is_tail, which))
    which, is_tail = which[order], is_tail[order]
    if which.size == 0:
        return
    root = np.where(is_tail, tail[which], head[which]) - 1
    links = np.where(is_tail[:, None], k >= tail[which, None], k < head[which, None]).astype(float)
    events = at[which]
    swing = _rebound_samples(robot, links, root, k2[events])
    for i, e, n in zip(range(which.size), events.tolist(), swing, strict=True):
        kk, p, beyond = int(k2[e]), float(part[e]), links[i]
        end = kk + n
        kick = REBOUND * (1.0 - p)
        out[e].extend([Window(kk, kk + robot.spread, p - 1.0, beyond), Window(kk, end, 1.0 - p + kick, beyond),
                       Window(end, end + robot.handover, -kick, beyond)])


def _cantilevers(after: np.ndarray, new: np.ndarray, owner: np.ndarray, normal: np.ndarray, N: int,
                 boxes: bool) -> tuple[np.ndarray, np.ndarray]:
    """The cantilevers landings strike at their root: per event (E,), ``head`` (the links before it
    are struck, root joint head - 1; 0: none) and ``tail`` (the links from it on, root tail - 1;
    N: none).

    after, new: (E, S) the points each event lands on and which are new (material identities;
    planar: box corner 4 k + 2 b_x + b_z, or chain point); owner (P,) and normal (P, E) N: the
    candidate points' links and loads after each kink. A cantilever (the links head-side of the
    head-most loaded link, or tail-side of the tail-most) is struck at its root when the point
    landed on is that link's corner next to the root joint (a chain point: the root joint itself);
    landing at the support link's far end lifts the root smoothly instead (no rebound; MuJoCo's
    tail end does not spring back where its head end does).
    """
    first, last, loaded = _loaded_spans(owner, normal)
    some = loaded & new.any(axis=1)
    if boxes:
        link, ahead = after // 4, (after // 2) % 2 == 1
        head = np.where((new & (link == first[:, None]) & ahead).any(axis=1), first, 0)
        tail = np.where((new & (link == last[:, None]) & ~ahead).any(axis=1), last + 1, N)
    else:  # chain point i: the head end of link i
        lowest = np.where(new, after, np.iinfo(np.int64).max).min(axis=1)
        highest = np.where(new, after, -1).max(axis=1)
        head = np.where(lowest <= first, lowest, 0)
        tail = np.where(highest >= last + 1, highest, N)
    return np.where(some, head, 0), np.where(some, tail, N)


def _rebound_samples(robot: _Robot, links: np.ndarray, root: np.ndarray, t: np.ndarray) -> list[int]:
    """Samples over which struck cantilevers spring back: a quarter period of each swinging on its
    root servo's compliance, ``pi/2 sqrt(I c)`` with I its inertia about the root joint at sample
    t. links (C, N) 1.0 on each cantilever's links, root (C,) its root joints, t (C,) samples."""
    f = robot.frames
    r = f.com[t] - f.p[t, root + 1][:, None, :]  # (C, N, 3)
    r2 = r[..., 0] * r[..., 0] + r[..., 1] * r[..., 1] + r[..., 2] * r[..., 2]
    on = links > 0
    inertia = np.where(on, r2 * f.masses + robot.inertia[:, 1], 0.0).sum(axis=1)
    quarter = 0.5 * np.pi * np.sqrt(inertia * robot.compliance[root]) / robot.dt
    return [max(1, int(round(q))) for q in quarter.tolist()]


def _transients(T: int, events: list[tuple[int, int]], windows: list[list[Window]]) -> np.ndarray:
    """(T,) bool: the samples of every landing's transient -- from its kink to the end of the last
    window its impact (not a hand-over's share) is delivered over, rebounds included."""
    out = np.zeros(T, dtype=bool)
    for (k1, k2), parts in zip(events, windows, strict=True):
        struck = [w for w in parts if w.start >= k2]
        if any(w.share > 0 for w in struck):
            out[max(k1 - 1, 0):min(max(w.stop for w in struck), T)] = True
    return out


def _planar_along_curve(frames: Frames, phi: np.ndarray, com_x: np.ndarray, com_z: np.ndarray,
                        dt: float) -> np.ndarray:
    """(T,) m/s the travel that makes every link move along its own axis (mass-weighted least
    squares; the chapter model's assumption), in the plane: only Vx. phi, com_x, com_z: (N, T).
    With a_k the link's axis (cos phi, -sin phi) and P_k = I - a a^T: V minimises
    sum_k m_k |P_k (v_k + V e_x)|^2."""
    m = frames.masses[:, None]
    axx, axz = np.cos(phi), -np.sin(phi)
    if phi.shape[1] < 2:
        return np.zeros(phi.shape[1])
    order: Literal[1, 2] = 2 if phi.shape[1] >= 3 else 1
    vx = np.gradient(com_x, dt, axis=1, edge_order=order)
    vz = np.gradient(com_z, dt, axis=1, edge_order=order)
    num = (m * (vx - axx * (axx * vx + axz * vz))).sum(axis=0)
    den = np.maximum((m * axz * axz).sum(axis=0), 1e-300)
    return -num / den


@record
class _Outcome:
    torque: np.ndarray
    torque_tail: np.ndarray
    cog: np.ndarray  # (T, 3) m, floor frame
    required: np.ndarray  # (T,) the friction coefficient the supports need
    slip: np.ndarray  # (T,) share of the load on sliding supports
    pull: np.ndarray
    residual: np.ndarray
    normal: np.ndarray
    deferred: Callable[[], tuple[np.ndarray, np.ndarray, Frames]]  # link_force, link_moment, world
    impact: np.ndarray  # (T,) bool: samples within a landing's transient (``_transients``)
    heading: np.ndarray | None = None  # (T,) rad, the floor frame's turn of the rest frame (spatial)
    up: np.ndarray | None = None  # (T, 3) the floor's upward normal in the body frame (spatial)


# ============================================================================ spatial bodies


@record(eq=False, repr=False)
class _SpatialFrame:
    """The rest frame of a body bending in both planes, per sample: origin at the CoG's foot, Z up."""

    Rr: np.ndarray  # (T, 3, 3) rows e1, e2, up in body coordinates
    cog: np.ndarray  # (T, 3) m, the CoG in the body frame
    h: np.ndarray  # (T,) m, its height

    def to_rest(self, x: np.ndarray) -> np.ndarray:
        """(T, ..., 3) body-frame points in the rest frame."""
        T = self.cog.shape[0]
        shape = x.shape
        flat = x.reshape(T, -1, 3) - self.cog[:, None, :]
        out = flat @ np.swapaxes(self.Rr, 1, 2)
        out[..., 2] += self.h[:, None]
        return out.reshape(shape)

    def rotate(self, v: np.ndarray) -> np.ndarray:
        """(T, ..., 3) body-frame directions in the rest frame."""
        T = self.cog.shape[0]
        return (v.reshape(T, -1, 3) @ np.swapaxes(self.Rr, 1, 2)).reshape(v.shape)


@record(eq=False, repr=False)
class _SpatialRest:
    """A body bending in both planes at rest on the floor (every tip a fall), in its rest frame:
    what both passes read."""

    frames: Frames
    rock: SpatialRocking
    frame: _SpatialFrame
    X: np.ndarray  # (T, P) m, the candidate contact points
    Y: np.ndarray
    Z: np.ndarray
    ident: np.ndarray  # (T, P) their material identities
    owner: np.ndarray  # (P,) their links
    partner: np.ndarray | None  # (P,) a chain point's other link (None: boxes)
    stiffness: np.ndarray  # (P,) N/m, the floor's springs
    joints: np.ndarray  # (T, J, 3) m, the joints
    axes: np.ndarray  # (T, J, 3) their axes
    allpos: np.ndarray  # (T, Q, 3) m, every contact point (``spatial_points``)
    events: list[tuple[int, int]]  # the velocity kinks at landings (``kinks``)

    def place(self, psi: np.ndarray, origin_xy: np.ndarray) -> Frames:
        """The link poses in the floor frame: the rest pose turned by ``psi`` (T,) about the
        vertical and moved by ``origin_xy`` (T, 2) over the floor."""
        frame = self.frame
        Rz = _rz(psi)
        Rw = Rz @ frame.Rr
        local = -mv(frame.Rr, frame.cog)
        local[:, 2] += frame.h
        origin = mv(Rz, local)
        origin[:, :2] += origin_xy
        return self.frames.in_world(Rw, origin)


def _spatial_rest(env: Environment, robot: _Robot, up0: np.ndarray | None = None) -> _SpatialRest:
    """The rest a spatial body follows on the floor (``rock_spatial``: falls instead of jumps) and
    its joints and candidate contact points in that rest's frame; up0: the floor normal it lay on
    before the first sample (``outcome``)."""
    frames = robot.frames
    cog = frames.cog
    allpts = spatial_points(frames)
    rest = rest_spatial(allpts, cog, up=up0)
    rock = rock_spatial(frames, allpts, rest, env.gravity, robot.inertia, robot.dt)
    up = rock.up
    chord = frames.p[:, 0] - frames.p[:, -1]
    frame = _SpatialFrame(rest_frame(up, chord), cog, rock.height)
    if boxed(frames):
        low, owner, share = spatial_low_corners(frames, up)
        body_pts = np.stack([np.take_along_axis(a, low, axis=1) for a in (allpts.x, allpts.y, allpts.z)], axis=-1)
        ident = low
    else:
        body_pts = np.stack([allpts.x, allpts.y, allpts.z], axis=-1)
        owner, share = allpts.owner, allpts.share
        ident = np.broadcast_to(np.arange(body_pts.shape[1]), body_pts.shape[:2])
    pos = frame.to_rest(body_pts)
    joints = frame.to_rest(np.ascontiguousarray(frames.p[:, 1:-1]))
    allpos = frame.to_rest(np.stack([allpts.x, allpts.y, allpts.z], axis=-1))
    return _SpatialRest(frames, rock, frame, pos[..., 0], pos[..., 1], pos[..., 2], ident, owner,
                        _chain_partner(frames), robot.k0 * share, joints, frame.rotate(frames.joint_axes), allpos,
                        kinks(rock.boundary, robot.spread))


@record(eq=False, repr=False)
class _SpatialLoads:
    """A spatial motion and what it asks of each link's neighbours and of the floor."""

    a: np.ndarray  # (T, N, 3) m/s^2, the links' accelerations (floor frame)
    hdot: np.ndarray  # (T, N, 3) the rate of their own angular momentum
    f: np.ndarray  # (T, N, 3) N, m (a - g) of each link
    mom: np.ndarray  # (T, N, 3) N m, its moment about the CoG
    force: np.ndarray  # (T, 3) N, what the floor must give, rest orientation
    L: np.ndarray  # (T, 3) N m, the rate of angular momentum about the CoG, rest orientation
    moment: np.ndarray  # (T, 2) N m, the sums N X and N Y the supports must give


def _spatial_loads(rest: _SpatialRest, robot: _Robot, env: Environment, world: Frames, psi: np.ndarray,
                   windows: list[list[Window]] | None) -> _SpatialLoads:
    """The motion of the poses ``world`` (heading ``psi``) with the kinks' impulses delivered over
    ``windows`` (None: their spikes removed), and its loads against gravity."""
    dt, events = robot.dt, rest.events
    T, N = rest.frames.samples, rest.frames.links
    a = impulse(second_derivative(world.com, dt), events, windows)
    omega = angular_velocity(world.R, dt)
    alpha = impulse(derivative(omega, dt), events, windows)
    hdot = momentum_rate(world.R, robot.inertia, omega, alpha)
    zero = np.zeros((T, N, 3))
    wcog = world.cog
    f, mom = link_loads(world, a, hdot, env.gravity, zero, zero, wcog)
    back = np.swapaxes(_rz(psi), 1, 2)
    force = mv(back, f.sum(axis=1))  # what the floor must give, rest orientation
    L = mv(back, mom.sum(axis=1))  # rate of angular momentum about the CoG
    h = rest.frame.h
    moment = np.stack([-h * force[:, 0] - L[:, 1], L[:, 0] - h * force[:, 1]], axis=1)
    return _SpatialLoads(a, hdot, f, mom, force, L, moment)


def _spatial_split(rest: _SpatialRest, robot: _Robot, world: Frames, loads: _SpatialLoads,
                   active: np.ndarray | None) -> Split:
    """The normal forces (T, P) that carry ``loads``: the floor's springs and the servos' yield
    (``split_normals``), started from the loaded sets ``active`` when given."""
    tau0 = sweep(world, loads.f, loads.mom, world.cog).torque
    J, A = rest.joints, rest.axes
    chain = Chain(J[..., 0], J[..., 1], A[..., 0], A[..., 1], robot.compliance, tau0)
    return split_normals(rest.X, rest.Y, rest.Z, rest.owner, rest.stiffness, loads.force[:, 2], loads.moment, chain,
                         False, robot.frames.links, robot.reach, active)


def _spatial_split_at(rest: _SpatialRest, robot: _Robot, world: Frames, loads: _SpatialLoads, before: Split,
                      rows: np.ndarray) -> Split:
    """``_spatial_split`` at the instants ``rows`` only, started from ``before``'s loaded sets."""
    tau0 = sweep(world, loads.f, loads.mom, world.cog).torque[rows]
    J, A = rest.joints, rest.axes
    chain = Chain(J[rows, :, 0], J[rows, :, 1], A[rows, :, 0], A[rows, :, 1], robot.compliance, tau0)
    return split_normals(rest.X[rows], rest.Y[rows], rest.Z[rows], rest.owner, rest.stiffness, loads.force[rows, 2],
                         loads.moment[rows], chain, False, robot.frames.links, robot.reach, before.active[rows])


def _spatial_friction(rest: _SpatialRest, robot: _Robot, model: str, mu: float, split: Split,
                      loads: _SpatialLoads, twist: np.ndarray | None) -> tuple[_Supports, fr.FrictionSolution]:
    """The supports of ``split`` and the friction they give against the force and yaw moment the
    motion needs (chapter: ``twist`` the body's motion along its own curve)."""
    sup = _supports(split.normal, rest.X, rest.Y)
    u = _spatial_point_velocity(rest.allpos, rest.ident, sup, robot.dt)
    need = np.stack([loads.force[:, 0], loads.force[:, 1], loads.L[:, 2]], axis=1)
    return sup, _friction(model, sup, u, need, mu, twist)


@record(eq=False, repr=False)
class _SpatialPassA:
    """Pass A's results: the smooth rest motion's normal forces and the travel they allow."""

    split: Split
    twist: np.ndarray | None  # (T, 3) chapter: the body's motion along its own curve
    psi: np.ndarray  # (T,) rad, the heading
    world: Frames  # the link poses in the floor frame, the travel included


def _spatial_pass_a(rest: _SpatialRest, robot: _Robot, env: Environment, model: str) -> _SpatialPassA:
    """Pass A: the smooth part of the rest motion, its normal forces and the travel they allow."""
    T, dt = rest.frames.samples, robot.dt
    psi0 = np.zeros(T)
    world = rest.place(psi0, np.zeros((T, 2)))
    loads = _spatial_loads(rest, robot, env, world, psi0, None)
    split = _spatial_split(rest, robot, world, loads, None)
    twist = _spatial_along_curve(rest.frames, rest.frame.to_rest, rest.frame.rotate, dt) if model == "chapter" else None
    sup, first = _spatial_friction(rest, robot, model, env.friction, split, loads, twist)
    omega = first.twist[:, 2:]
    if model == "stick":
        # the friction the supports can give bounds how fast the body's speed and turning change
        acc = env.friction * np.maximum(loads.force[:, 2], 0.0) / robot.mass
        # the turn: the supports' friction moment about the CoG's foot over the body's moment of
        # inertia about the vertical (one support resists a turn only through its contact patch)
        moment_cap = env.friction * (sup.normal * (np.hypot(sup.X, sup.Y) + 2.0 / 3.0 * fr.PATCH)).sum(axis=1)
        rel = world.com[..., :2] - world.cog[:, None, :2]
        yaw_inertia = (rel * rel).sum(axis=2) @ world.masses + robot.inertia[:, 2].sum()
        omega = grip_limited(omega, moment_cap / np.maximum(yaw_inertia, 1e-12), dt)
    psi = _cumtrapz(omega[:, 0], dt)
    odot = (_rz(psi)[:, :2, :2] @ first.twist[:, :2, None])[..., 0]
    if model == "stick":
        odot = grip_limited(odot, acc, dt)
    return _SpatialPassA(split, twist, psi, rest.place(psi, _cumtrapz(odot, dt)))


def _spatial_pass_b(rest: _SpatialRest, robot: _Robot, env: Environment,
                    a: _SpatialPassA) -> tuple[Split, _SpatialLoads, list[list[Window]]]:
    """Pass B, warm-started: the kinks' impulses on the new supports; the elastic split takes the
    sustained load and the hand-overs (slow enough for the body to follow), an impact's impulse is
    taken where the floor is struck (``_strike``)."""
    windows = _windows(rest.events, rest.rock.supports, rest.ident, a.split.normal, robot,
                       corners=8 if boxed(rest.frames) else 0)
    calm = [[w for w in parts if w.start < k2] for parts, (_, k2) in zip(windows, rest.events, strict=True)]
    loads_c = _spatial_loads(rest, robot, env, a.world, a.psi, calm)
    split = _spatial_split(rest, robot, a.world, loads_c, a.split.active)
    loads = _spatial_loads(rest, robot, env, a.world, a.psi, windows)
    struck, bad = _strike(split.normal, rest.X, rest.Y, loads.force[:, 2] - loads_c.force[:, 2],
                          loads.moment - loads_c.moment,
                          _landed(split.normal, rest.events, windows, robot.handover, rest.ident, rest.rock.supports),
                          _landed(split.normal, rest.events, windows, robot.handover)[0])
    if bad.size:  # the resting supports cannot take it without pulling: the elastic split of it all
        struck[bad] = _spatial_split_at(rest, robot, a.world, loads, split, bad).normal
    return dataclasses.replace(split, normal=struck), loads, windows


def _spatial_outcome(rest: _SpatialRest, robot: _Robot, env: Environment, model: str, world: Frames,
                     psi: np.ndarray, split: Split, loads: _SpatialLoads, sup: _Supports, sol: fr.FrictionSolution,
                     windows: list[list[Window]]) -> _Outcome:
    """The floor's forces on the links (floor frame, moments about the CoG), the chapter model's
    pull at the head, what the contact could not balance, and the joint torques."""
    T, N = rest.frames.samples, rest.frames.links
    X, Y, owner, partner = rest.X, rest.Y, rest.owner, rest.partner
    Rz = _rz(psi)
    f_rest = np.stack([_scatter(sol.force[..., 0], sup, X.shape), _scatter(sol.force[..., 1], sup, X.shape),
                       split.normal], axis=-1)
    arm = np.stack([X, Y, np.broadcast_to(-rest.frame.h[:, None], X.shape)], axis=-1)
    m_rest = cross(arm, f_rest)
    ext_f = _to_links(f_rest, owner, partner, N) @ np.swapaxes(Rz, 1, 2)
    ext_m = _to_links(m_rest, owner, partner, N) @ np.swapaxes(Rz, 1, 2)
    need_f, need_m = mv(Rz, loads.force), mv(Rz, loads.L)
    pull = np.zeros((T, 3))
    wcog = world.cog
    if model == "chapter":
        pull = need_f - ext_f.sum(axis=1)
        arm_head = world.p[:, 0] - wcog
        couple = need_m - ext_m.sum(axis=1) - cross(arm_head, pull)
        ext_f[:, 0] += pull
        ext_m[:, 0] += cross(arm_head, pull) + couple
    residual = np.concatenate([need_f - ext_f.sum(axis=1), need_m - ext_m.sum(axis=1)], axis=1)
    f, mom = link_loads(world, loads.a, loads.hdot, env.gravity, ext_f, ext_m, wcog)
    tail = sweep(world, f, mom, wcog, side="tail")
    # what the contact could not balance changes the body's rigid motion, link by link as inertia
    df, dm = _unbalanced(world, robot.inertia, residual, wcog)
    both = sweep(world, f - df, mom - dm, wcog, side="head")
    moment_origin = ext_m + cross(np.broadcast_to(wcog[:, None, :], ext_f.shape), ext_f)
    normal = _to_links(split.normal, owner, partner, N)
    return _Outcome(both.torque, tail.torque, wcog, sol.required, sol.slip, pull, residual, normal,
                    lambda: (ext_f, moment_origin, world), _transients(T, rest.events, windows), psi, rest.rock.up)


def _spatial(env: Environment, model: str, robot: _Robot, up0: np.ndarray | None = None) -> _Outcome:
    """The estimate of a body bending in both planes, in 3-D arrays."""
    rest = _spatial_rest(env, robot, up0)
    a = _spatial_pass_a(rest, robot, env, model)
    split, loads, windows = _spatial_pass_b(rest, robot, env, a)
    sup, sol = _spatial_friction(rest, robot, model, env.friction, split, loads, a.twist)
    return _spatial_outcome(rest, robot, env, model, a.world, a.psi, split, loads, sup, sol, windows)


def _landed(normal: np.ndarray, events: list[tuple[int, int]], windows: list[list[Window]],
            settle: int, ident: np.ndarray | None = None,
            supports: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """(T, P) the sustained normal forces ``normal`` (T, P) with, on the samples an impact is
    delivered over, their mean over the body's elastic time ``settle`` (samples) from the kink on:
    the supports the body comes to rest on after the landing, in their shares; and the points the
    landing lifts off on those samples ((T, P) bool; None without ``ident``, or where none is).

    With ``ident`` (T, P) (the candidate points' material identities) and ``supports`` (T, S) (the
    rest's supports before and after each kink, -1: none), only the points that land -- those that
    were not supports just before the kink -- are struck: they meet the floor moving toward it. The
    points the body rested on are not moving into it, and the floor cannot pull: for the impact's
    duration they are lifted (MuJoCo: flapping's middle links, its old supports, carry nothing for
    ~15 ms while its ends land and the body arches up off them). Where none of the points the body
    rests on after the kink is new, nothing is lifted.
    """
    T = normal.shape[0]
    if ident is None or supports is None:
        return _landed_rested(normal, events, windows, settle), None
    out = normal
    lifted = None
    for (k1, k2), parts in zip(events, windows, strict=True):
        for w in parts:
            if w.start >= k2 and w.share > 0:
                if out is normal:
                    out = normal.copy()
                w0, w1 = min(max(int(w.start), 0), T - 1), min(max(int(w.stop), int(w.start) + 1), T)
                after = normal[k2:min(k2 + max(settle, 1), T)]
                if ident is not None and supports is not None:
                    old = supports[max(k1 - 1, 0)]
                    old = old[old >= 0]
                    lands = after * ~np.isin(ident[k2:k2 + after.shape[0]], old)
                    if lands.sum() > 0:
                        if lifted is None:
                            lifted = np.zeros(normal.shape, dtype=bool)
                        lifted[w0:w1] = np.isin(ident[w0:w1], old)
                        after = lands
                out[w0:w1] = after.mean(axis=0)
    return out, lifted


def _landed_rested(normal: np.ndarray, events: list[tuple[int, int]], windows: list[list[Window]],
                   settle: int) -> np.ndarray:
    """``_landed`` without identities: every impact window gets the mean of ``normal`` over the
    ``settle`` samples from its kink on (all the full-length means gathered at once; where
    windows overlap, the later one's, as a loop in event order would leave it)."""
    T = normal.shape[0]
    L = max(settle, 1)
    ws = [(w0, w1, k2) for (_, k2), parts in zip(events, windows, strict=True) for w in parts
          if w.start >= k2 and w.share > 0
          for w0, w1 in [(min(max(int(w.start), 0), T - 1), min(max(int(w.stop), int(w.start) + 1), T))]]
    if not ws:
        return normal
    which = np.full(T, -1)
    for j, (w0, w1, _) in enumerate(ws):
        which[w0:w1] = j
    k2s = np.array([k2 for _, _, k2 in ws])
    means = np.empty((len(ws), normal.shape[1]))
    whole = np.flatnonzero(k2s + L <= T)
    # summed in the order .mean(axis=0) of one window's rows sums them: along time where time is the
    # contiguous axis (pairwise), else row after row
    if normal.strides[0] < normal.strides[1]:
        means[whole] = np.take(normal.T, k2s[whole, None] + np.arange(L), axis=1).sum(axis=-1).T / L
    else:
        total = normal[k2s[whole]]
        for lag in range(1, L):
            total += normal[k2s[whole] + lag]
        means[whole] = total / L
    for j in np.flatnonzero(k2s + L > T).tolist():  # a kink within the elastic time of the end
        means[j] = normal[k2s[j]:T].mean(axis=0)
    out = normal.copy()
    at = np.flatnonzero(which >= 0)
    out[at] = means[which[at]]
    return out


def _strike(normal: np.ndarray, X: np.ndarray, Y: np.ndarray | None, load: np.ndarray, moment: np.ndarray,
            landing: tuple[np.ndarray, np.ndarray | None], rested: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``_struck`` for impacts that land on new points: ``landing`` = ``_landed(..., ident, supports)``
    (the points that land in their shares, the points lifted). The lifted points' sustained load
    moves onto the landing points with the impact's (the total and its moments unchanged). Rows
    where the landing points cannot take it without pulling (too few, or all to one side of the
    load) are struck where the body rests after the landing, ``rested`` (T, P), lifting nothing."""
    pattern, lifted = landing
    if lifted is None:
        return _struck(normal, X, Y, load, moment, rested)
    moved = np.where(lifted, normal, 0.0)
    arms = [X] if Y is None else [X, Y]
    carried = moment.copy()
    carried[:, :len(arms)] += np.stack([(moved * a).sum(axis=1) for a in arms], axis=1)
    out, bad = _struck(normal - moved, X, Y, load + moved.sum(axis=1), carried, pattern)
    if bad.size:
        again, worse = _struck(normal[bad], X[bad], None if Y is None else Y[bad], load[bad], moment[bad],
                               rested[bad])
        out[bad] = again
        bad = bad[worse]
    return out, bad


def _gram_solve(G: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """(R, D) ``pinv(G, rcond=1e-9) @ rhs`` for symmetric positive semi-definite G (R, D, D), D 2 or
    3: in closed form (Cramer's rule) where G is clearly of full rank (its smallest eigenvalue
    over 1e-6 of its largest, bounded from det and trace), by the pseudo-inverse elsewhere."""
    if G.shape[1] == 2:
        a, b, d = G[:, 0, 0], G[:, 0, 1], G[:, 1, 1]
        det = a * d - b * b
        tr = a + d
        full = det > 1e-6 * tr * tr  # lambda_min / lambda_max >= det / tr^2
        inv = np.divide(1.0, det, out=np.zeros_like(det), where=full)
        coef = np.stack([(d * rhs[:, 0] - b * rhs[:, 1]) * inv, (a * rhs[:, 1] - b * rhs[:, 0]) * inv], axis=1)
    else:
        a, b, c = G[:, 0, 0], G[:, 0, 1], G[:, 0, 2]
        e, f, i = G[:, 1, 1], G[:, 1, 2], G[:, 2, 2]
        A, B, C = e * i - f * f, c * f - b * i, b * f - c * e  # the adjugate's first row (and column)
        E, F, I_ = a * i - c * c, b * c - a * f, a * e - b * b
        det = a * A + b * B + c * C
        tr = a + e + i
        full = det > 1e-6 * tr * tr * tr  # lambda_min / lambda_max >= det / tr^3
        inv = np.divide(1.0, det, out=np.zeros_like(det), where=full)
        r0, r1, r2 = rhs[:, 0], rhs[:, 1], rhs[:, 2]
        coef = np.stack([(A * r0 + B * r1 + C * r2) * inv, (B * r0 + E * r1 + F * r2) * inv,
                         (C * r0 + F * r1 + I_ * r2) * inv], axis=1)
    rest = np.flatnonzero(~full)
    if rest.size:
        coef[rest] = (np.linalg.pinv(G[rest], rcond=1e-9) @ rhs[rest, :, None])[..., 0]
    return coef


def _struck(normal: np.ndarray, X: np.ndarray, Y: np.ndarray | None, load: np.ndarray, moment: np.ndarray,
            pattern: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(T, P) normal forces with an impact's impulsive load (T,) N and moments (T, 2) (sum N X, sum N Y)
    added where the body rests, in proportion to the sustained loads ``normal`` (T, P) on each
    point (scaled linearly across the support, ``N (a + b X + c Y)``, to balance the moments).

    An impact lasts milliseconds, far shorter than the body's elastic time: it does not sag the
    body onto supports it does not rest on, as the same force held still would (the elastic split
    of the impulsive force spreads it over every point within reach: a flat-lying body struck
    evenly, no bending). The points struck are those carrying the body, in their shares. Returns
    the forces and the rows where those supports cannot take the impulse without pulling (or cannot
    balance it), which the caller splits elastically instead.
    """
    rows = np.flatnonzero((np.abs(load) + np.abs(moment).sum(axis=1)) > 1e-12)
    if rows.size == 0:
        return normal, rows
    n = (normal if pattern is None else pattern)[rows]
    axes = [np.ones_like(n), X[rows]] + ([] if Y is None else [Y[rows]])
    basis = np.stack(axes, axis=1)  # (R, 2 or 3, P)
    G = (n[:, None, :] * basis) @ np.swapaxes(basis, 1, 2)
    rhs = np.concatenate([load[rows, None], moment[rows, :basis.shape[1] - 1]], axis=1)
    coef = _gram_solve(G, rhs)
    out = normal.copy()
    new = normal[rows] + n * (coef[:, :, None] * basis).sum(axis=1)
    residual = np.abs((G @ coef[..., None])[..., 0] - rhs).max(axis=1)
    scale = 1e-6 * (1.0 + np.abs(rhs).max(axis=1) + normal[rows].sum(axis=1))
    ok = (new.min(axis=1) >= -scale) & (residual <= scale * 1e3)
    out[rows] = np.maximum(new, 0.0)
    return out, rows[~ok]


def _unbalanced(world: Frames, inertia: np.ndarray, residual: np.ndarray,
                ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, N, 3) force and moment about ``ref`` per link of a rigid-body motion change that takes up
    ``residual`` (T, 6): the force and moment (about ``ref``, the CoG) the floor could not give.

    The body then accelerates by ``R_f / M`` and turns by ``alpha = I_G^-1 R_m``: each link carries
    ``m_k (R_f / M + alpha x r_k)`` and ``r_k x that + I_k alpha``. The head and tail sweeps then agree,
    instead of the missing load being put half at each end of the chain (which loads the end joints
    with the whole body's imbalance).
    """
    m = world.masses
    r = world.com - ref[:, None, :]
    R = world.R
    inert = ((R * inertia[None, :, None, :]) @ np.swapaxes(R, 2, 3)).sum(axis=1)
    rr = np.einsum("tki,tkj->tij", r * m[None, :, None], r)
    I_G = inert + np.trace(rr, axis1=1, axis2=2)[:, None, None] * np.eye(3) - rr
    I_G += np.eye(3) * 1e-12 * (1.0 + np.abs(I_G).max(axis=(1, 2)))[:, None, None]
    alpha = np.linalg.solve(I_G, residual[:, 3:, None])[..., 0]
    force = m[None, :, None] * (residual[:, None, :3] / m.sum() + cross(np.broadcast_to(alpha[:, None, :], r.shape), r))
    a_link = np.einsum("tkji,tj->tki", R, alpha)  # alpha in each link's frame
    Ia = np.einsum("tkij,tkj->tki", R, inertia[None] * a_link)
    return force, cross(r, force) + Ia


def _spatial_point_velocity(allpos: np.ndarray, ident: np.ndarray, sup: _Supports, dt: float) -> np.ndarray:
    """(T, K, 2) m/s: in-plane rest-frame velocity of each support's material point (central
    differences of the same corner, one-sided at the ends)."""
    T, K = sup.index.shape
    if T < 2:
        return np.zeros((T, K, 2))
    ids = np.take_along_axis(ident, sup.index, axis=1)
    t = np.arange(T)[:, None]
    ahead, behind = np.minimum(t + 1, T - 1), np.maximum(t - 1, 0)
    span = (ahead - behind) * dt
    v = (allpos[ahead, ids, :2] - allpos[behind, ids, :2]) / span[..., None]
    return v * sup.valid[..., None]


def _spatial_along_curve(frames: Frames, to_rest: Callable[[np.ndarray], np.ndarray],
                         rotate: Callable[[np.ndarray], np.ndarray], dt: float) -> np.ndarray:
    com = to_rest(frames.com)
    vel = derivative(com, dt)
    axis = rotate(np.ascontiguousarray(frames.R[..., :, 0]))
    return fr.along_curve(frames.masses, com, vel, axis)


# ============================================================================ the entry point


def estimate(traj: Trajectory, profile: Profile, env: Environment, *, friction_model: str = "stick",
             window: float = 0.02, frames: Frames | None = None) -> TorqueEstimate:
    """Joint torques and derived figures of ``traj`` (angles (T, J) rad) on ``profile`` and ``env``.

    friction_model: ``stick`` (static friction up to mu N, the body's travel from its supports) or
                    ``chapter`` (eq. 30 everywhere, the body sliding along its own curve)
    window:         s, averaging window of the sustained peak (0 or < one sample: no averaging)
    frames:         ``link_frames(profile, traj.angles)`` when the caller has it already
    """
    _validate(traj, profile, friction_model, window)
    return _figures(traj, env, friction_model, window, outcome(traj, profile, env, friction_model, frames))


#: the per-sample results of an estimate before its figures (``outcome``); ``gaitc.check.blocked``
#: computes them over time blocks and joins them
Outcome = _Outcome


def outcome(traj: Trajectory, profile: Profile, env: Environment, friction_model: str = "stick",
            frames: Frames | None = None, up: np.ndarray | None = None, lies: bool = True) -> _Outcome:
    """The per-sample results of ``estimate`` (torques, supports, the CoG's travel, transients).
    up: (3,) a spatial body's floor normal (body frame) before the first sample, where a part of a
    longer run starts (that run's ``_Outcome.up`` there): the rest depends on how the body lay.

    Put down from straight above (up None), a spatial first pose that cannot lie as it is put down
    falls, and may come to rest in more than one lie (``contact.first_lies``): the outcome is then
    the worse of theirs (``worse``), as a safety check must take it. lies=False: the rest found from
    straight above only (the check's time blocks choose among the lies over the whole run)."""
    if not isinstance(env, Environment):
        raise InputError(f"environment must be an Environment, not {type(env).__name__}")
    if frames is None or frames.samples != traj.samples:
        frames = link_frames(profile, traj.angles)
    dt = 1.0 / traj.rate if traj.samples > 1 else 1.0
    robot = _robot(profile, frames, dt)
    if frames.pitch is not None:
        return _planar(env, friction_model, robot, frames.pitch)
    if up is None and lies:
        found = lying_first(frames)
        if len(found) > 1:
            return worse([_spatial(env, friction_model, robot, lie) for lie in found], profile, 1.0 / dt)
    return _spatial(env, friction_model, robot, up)


def lying_first(frames: Frames) -> list[np.ndarray | None]:
    """The lies a spatial body's first pose, put down from straight above, can come to rest in
    (``contact.first_lies``: None for the rest found from there, then floor normals); [None] for a
    planar body."""
    if frames.pitch is not None or frames.samples == 0:
        return [None]
    return first_lies(spatial_points(frames), frames.cog)


#: s, the window over which ``worse`` compares the lies' joint torques (the check's sustained peak)
LIE_WINDOW = 0.02


def worse(outcomes: list[_Outcome], profile: Profile, rate: float) -> _Outcome:
    """What a safety check must assume of one run (sampled at ``rate`` Hz) from several first lies:
    every joint's torque from the lie in which that joint is loaded most (its largest torque over
    ``LIE_WINDOW``, as the check's sustained peak), the friction the
    supports need at least as much as any lie needs, a transient wherever any lie has one; the rest
    (supports, travel, the body's lie) from the lie whose largest joint torque over its servo's
    stall torque is largest."""
    if len(outcomes) == 1:
        return outcomes[0]
    stall = np.array([j.servo.stall_torque for j in profile.joints], dtype=float)
    scale = np.where(stall > 0, stall, 1.0)
    w = max(1, round(LIE_WINDOW * rate))
    peaks = np.stack([np.abs(windowed(o.torque, w)).max(axis=0, initial=0.0) for o in outcomes])  # (lies, J)
    base = outcomes[int((peaks / scale).max(axis=1).argmax())]
    pick = peaks.argmax(axis=0)
    torque, tail = base.torque.copy(), base.torque_tail.copy()
    for j, k in enumerate(pick):
        torque[:, j], tail[:, j] = outcomes[k].torque[:, j], outcomes[k].torque_tail[:, j]
    with np.errstate(invalid="ignore"):
        required = np.fmax.reduce([o.required for o in outcomes])
    impact = np.logical_or.reduce([o.impact for o in outcomes])
    return dataclasses.replace(base, torque=torque, torque_tail=tail, required=required, impact=impact)


def figures(traj: Trajectory, env: Environment, model: str, window: float, out: _Outcome) -> TorqueEstimate:
    """The estimate of ``traj`` from its per-sample results ``out`` (the whole run's)."""
    return _figures(traj, env, model, window, out)


def _figures(traj: Trajectory, env: Environment, model: str, window: float, out: _Outcome) -> TorqueEstimate:
    T = traj.samples
    dt = 1.0 / traj.rate if T > 1 else 1.0
    torque = out.torque
    w = max(1, round(window * traj.rate)) if T > 1 else 1
    series = windowed(torque, w)
    sustained = np.abs(series)
    J = torque.shape[1]
    if T and J:
        idx = sustained.argmax(axis=0)
        peak = sustained[idx, np.arange(J)]
        peak_time = traj.time[idx]
        raw = np.abs(torque).max(axis=0)
        rms = np.sqrt(np.mean(torque**2, axis=0))
        # an impact's peak: its averaging window overlaps a landing's transient
        near = np.concatenate([[0], np.cumsum(out.impact)])
        lo, hi = np.clip(idx - (w - 1) // 2, 0, T), np.clip(idx + w // 2 + 1, 0, T)
        impact = (near[hi] - near[lo]) > 0
    else:
        peak = raw = rms = peak_time = np.zeros(J)
        impact = np.zeros(J, dtype=bool)
    speed = derivative(np.asarray(traj.angles, dtype=float), dt) if T > 1 else np.zeros_like(torque)
    power = torque * speed
    mag = np.abs(power)
    energy = float(0.5 * dt * (mag[1:].sum() + mag[:-1].sum())) if T > 1 else 0.0
    cog = out.cog
    shift = cog[-1, :2] - cog[0, :2]
    distance = float(np.hypot(*shift))
    advance = float(shift[0])
    note = ""
    if energy <= NO_ENERGY:
        epd = 0.0
    elif distance <= STILL:
        epd = float("inf")
        note = "the body does not move over the floor: energy per distance is infinite"
    else:
        epd = energy / distance
    required = out.required
    slipping = np.nan_to_num(required, nan=0.0) > env.friction * (1 + 1e-9)
    for arr in (torque, series, out.torque_tail, speed, power, required, out.normal, out.pull, out.residual):
        arr.flags.writeable = False
    return TorqueEstimate(
        torque=torque, sustained_torque=series, peak_torque=peak, raw_peak=raw, rms_torque=rms,
        peak_time=peak_time, peak_impact=impact, speed=speed,
        power=power, energy=energy, distance=distance, advance=advance, energy_per_distance=epd,
        required_friction=required, slipping=slipping, slip_fraction=out.slip,
        contact=out.normal > 0, normal_force=out.normal, pull=out.pull, residual=out.residual,
        torque_tail=out.torque_tail, deferred=out.deferred, friction_model=model, window=float(window),
        environment=env, note=note,
    )

"""World motion of every link and the joint torques by one recursive Newton-Euler sweep.

Velocities and accelerations are finite differences of the sampled world poses (central, second
order): the world pose of the body exists only at the samples, because the rest on the floor
(which supports, which way the body tips) and the travel over it (stick or slide) are decided
sample by sample; differencing the poses the servos are commanded to is then consistent with
what the floor does between them. The angles of a compiled gait are smooth, so the error is
O(dt^2); a tip from one support to the next shows as a spike one or two samples wide.

The sweep (the chapter's eqs. 13-24, spatial, O(n) per step): cut the chain at joint j; the
head-side part (links 0..j) obeys

    f_j = sum_{k<=j} [m_k (a_k - g) - F_k]                      (force from the tail side)
    n_j = sum_{k<=j} [(c_k - o_j) x m_k (a_k - g) + dH_k/dt - M_k(o_j)]   (moment about o_j)

with F_k, M_k the external (contact, pull) forces on link k and their moment, dH_k/dt the rate of
the link's own angular momentum (I alpha + omega x I omega), o_j the joint's position. Both sums
are cumulative sums over links, with ``sum (c - o) x X = sum c x X - o x sum X``; no double sums.
The servo supplies the component about the joint axis: ``tau_j = -n_j . axis_j`` (positive
drives q_j up; the tail side pushes on the head side with -tau). The tail-side sweep
(links j+1..N-1) gives the same torque when the external forces balance the motion.
"""

from __future__ import annotations

from typing import Literal, overload

import numpy as np

from gaitc._record import record
from gaitc.dynamics._vec import cross, dot, mtv, mv
from gaitc.dynamics.kinematics import Frames


def derivative(x: np.ndarray, dt: float) -> np.ndarray:
    """d/dt along axis 0: central differences, second-order one-sided at the ends."""
    if x.shape[0] < 2:
        return np.zeros_like(x)
    return np.gradient(x, dt, axis=0, edge_order=2 if x.shape[0] >= 3 else 1)


def second_derivative(x: np.ndarray, dt: float) -> np.ndarray:
    """d2/dt2 along axis 0: the three-point second difference (ends take their neighbour's)."""
    out = np.zeros_like(x)
    if x.shape[0] >= 3:
        out[1:-1] = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
        out[0], out[-1] = out[1], out[-2]
    return out


def angular_velocity(R: np.ndarray, dt: float) -> np.ndarray:
    """(T, ..., 3) rad/s from orientations (T, ..., 3, 3): the axial vector of dR/dt R^T."""
    W = derivative(R, dt) @ np.swapaxes(R, -1, -2)
    return 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0],
                           W[..., 1, 0] - W[..., 0, 1]], axis=-1)


def momentum_rate(R: np.ndarray, inertia: np.ndarray, omega: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """(T, N, 3) N m: d/dt of each link's angular momentum about its CoM, I alpha + omega x I omega.

    inertia: (N, 3) kg m^2 principal moments in the link frame (Ixx, Iyy, Izz)
    """
    wl = mtv(R, omega)
    al = mtv(R, alpha)
    return mv(R, inertia * al + cross(wl, inertia * wl))


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Sweep:
    """What each joint transmits.

    torque: (T, J) N m about the joint axis (what the servo supplies; positive drives q up)
    moment: (T, J, 3) N m, world frame: the whole moment the tail side exerts on the head side
            about the joint (the part off the axis is carried by the joint's bearings)
    force:  (T, J, 3) N, world frame: the force the tail side exerts on the head side
    """

    torque: np.ndarray
    moment: np.ndarray
    force: np.ndarray


def link_loads(world: Frames, a: np.ndarray, hdot: np.ndarray, gravity: np.ndarray,
               ext_force: np.ndarray, ext_moment: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per link: the force and the moment about ``ref`` (T, 3) that the rest of the chain must give.

    a: (T, N, 3) m/s^2 link CoM accelerations; hdot: (T, N, 3) N m rates of the links' own angular
    momentum; ext_force: (T, N, 3) N external force on each link; ext_moment: (T, N, 3) N m their
    moment about ``ref``. Returns (T, N, 3) each: m (a - g) - F and (c - ref) x m (a - g) + dH/dt - M.
    """
    m = world.masses[None, :, None]
    inertial = m * (a - gravity)
    f = inertial - ext_force
    mom = cross(world.com - ref[:, None, :], inertial) + hdot - ext_moment
    return f, mom


def sweep(world: Frames, f: np.ndarray, mom: np.ndarray, ref: np.ndarray, side: str = "head") -> Sweep:
    """Joint loads from per-link loads ``f``, ``mom`` (T, N, 3) (from ``link_loads``).

    side: ``head`` sums links 0..j (the recursion from the free head end), ``tail`` sums links
    j+1..N-1 (from the free tail end, the chapter's eqs. 22-24). They agree when the external
    forces balance the motion.
    """
    J = world.links - 1
    Fc = np.cumsum(f, axis=1)[:, :J]
    Mc = np.cumsum(mom, axis=1)[:, :J]
    if side == "tail":
        Fc = f.sum(axis=1, keepdims=True) - Fc
        Mc = mom.sum(axis=1, keepdims=True) - Mc
    elif side != "head":
        raise ValueError(f"side must be 'head' or 'tail', not {side!r}")
    o = world.p[:, 1:-1] - ref[:, None, :]
    n = Mc - cross(o, Fc)
    axis = world.joint_axes
    tau = dot(n, axis)
    if side == "head":  # the tail side's pull on the head side; the servo's torque is its opposite
        return Sweep(-tau, n, Fc)
    return Sweep(tau, -n, -Fc)


# --------------------------------------------------------------------------------- impacts


def kinks(boundary: np.ndarray, gap: int = 2) -> list[tuple[int, int]]:
    """The velocity kinks of a motion whose support set changes at samples ``boundary`` (T,) bool:
    (first, last) sample of each, kinks at most ``gap`` samples apart (and at least 2: the stencil
    of one overlaps the next) taken as one event (one impact landing on several points); those too
    near the ends to be measured are left out."""
    T = boundary.shape[0]
    ks = np.flatnonzero(boundary)
    if ks.size == 0 or T < 4:
        return []
    breaks = np.flatnonzero(np.diff(ks) > max(2, int(gap)))
    firsts = np.r_[ks[0], ks[breaks + 1]]
    lasts = np.r_[ks[breaks], ks[-1]]
    return [(int(a), int(b)) for a, b in zip(firsts, lasts, strict=True) if a >= 2 and b <= T - 2]


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Window:
    """One share of a kink's impulse, delivered uniformly over samples ``start`` to ``stop - 1``.

    weight: per column of the motion (shape ``acc.shape[1:]``), the part of the share each column
    takes (the links beyond the supports of a struck cantilever); None: every column alike.
    """

    start: int
    stop: int
    share: float
    weight: np.ndarray | None = None

    def __init__(self, start: int, stop: int, share: float, weight: np.ndarray | None = None) -> None:
        # the fields as the record's own __init__ sets them (no slots or descriptors: into the
        # instance's __dict__), without its general binding: ~10^4 windows per estimate at 8 links
        d = self.__dict__
        d["start"], d["stop"], d["share"], d["weight"] = start, stop, share, weight


def impulse(acc: np.ndarray, events: list[tuple[int, int]],
            windows: list[list[Window]] | None) -> np.ndarray:
    """Second differences ``acc`` (T, ...) with each velocity kink's impulse delivered over its window.

    At a kink between samples k-1 and k the three-point stencil puts the impulse dv / dt on
    samples k-1 and k, whatever the contact does. The spike (what exceeds the straight line
    between the neighbouring samples) is removed and the same impulse (its integral) delivered
    uniformly over ``windows[i]`` = (start, stop) samples: from k on for an impact (the supports
    the body lands on stop it), or over the samples a support was already taking load through the
    body's compliance for a hand-over (the body's motion changed as its load shifted). A window
    with a ``weight`` (shape ``acc.shape[1:]``) applies only that part of its share to each column
    (the rebound of the links beyond the supports, see ``estimator._windows``). Without
    ``windows`` the spikes are only removed (the smooth part of the motion).
    """
    smooth, excess = spikes(acc, events)
    return smooth if windows is None else deliver(smooth, excess, windows)


def spikes(acc: np.ndarray, events: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    """``impulse`` in two steps, first: the motion without its kinks' spikes (T, ...) and each
    kink's impulse rate (E, ...) (the spike's integral per sample)."""
    out = np.array(acc, dtype=float, copy=True)
    excess = np.zeros((len(events), *out.shape[1:]))
    if not events:
        return out, excess
    ev = np.array(events)
    single = ev[:, 0] == ev[:, 1]
    # single-sample kinks, all at once: span k-1, k between anchors k-2 and k+1
    k = ev[single, 0]
    if k.size:
        a0, a3 = acc[k - 2], acc[k + 1]
        s1, s2 = a0 + (a3 - a0) / 3.0, a0 + 2.0 * (a3 - a0) / 3.0
        excess[single] = acc[k - 1] - s1 + acc[k] - s2
        out[k - 1], out[k] = s1, s2
    for i in np.flatnonzero(~single):
        k1, k2 = events[i]
        lo, hi = k1 - 2, k2 + 1
        span = np.arange(k1 - 1, k2 + 1)
        f = ((span - lo) / (hi - lo)).reshape((-1,) + (1,) * (out.ndim - 1))
        smooth = acc[lo] + f * (acc[hi] - acc[lo])
        excess[i] = (acc[span] - smooth).sum(axis=0)
        out[span] = smooth
    return out, excess


def deliver(smooth: np.ndarray, excess: np.ndarray, windows: list[list[Window]]) -> np.ndarray:
    """``impulse`` in two steps, second: ``spikes``' smooth motion with each kink's impulse
    ``excess[i]`` delivered over its ``windows[i]`` (a new array).

    Each sample takes its windows' increments in window order (as one window at a time would add
    them): the (sample, window) pairs sorted by sample, stably, are added a layer at a time -- every
    sample's first window, then every second, ... -- each layer one gather and scatter of rows."""
    out = smooth.copy()
    T = out.shape[0]
    every = [w for parts in windows for w in parts]
    if not every:
        return out
    which = [i for i, parts in enumerate(windows) for _ in parts]
    weighted = [(j, w.weight) for j, w in enumerate(every) if w.weight is not None]
    w0 = np.clip(np.array([w.start for w in every], dtype=np.int64), 0, T - 1)
    w1 = np.minimum(np.maximum(np.array([w.stop for w in every], dtype=np.int64), w0 + 1), T)
    length = w1 - w0
    flat = out.reshape(T, -1)
    rate = np.array([w.share for w in every], dtype=float) / length
    values = excess.reshape(excess.shape[0], -1)[which] * rate[:, None]  # (W, C): each window's increment
    if weighted:
        values[[j for j, _ in weighted]] *= np.concatenate([weight for _, weight in weighted],
                                                           axis=None).reshape(len(weighted), -1)
    # every window's samples, window by window; sorted by sample (stably: window order within one)
    rows = np.repeat(w0 - np.cumsum(length) + length, length) + np.arange(int(length.sum()))
    order = np.argsort(rows, kind="stable")
    rows = rows[order]
    src = np.repeat(np.arange(length.size), length)[order]
    firsts = np.flatnonzero(np.concatenate(([True], rows[1:] != rows[:-1])))
    depth = np.diff(np.append(firsts, rows.size))  # windows over each sample
    for layer in range(int(depth.max())):
        at = firsts[depth > layer] + layer
        flat[rows[at]] += values[src[at]]
    return out


# --------------------------------------------------------------------------------- planar bodies


@overload
def planar_sweep(fx: np.ndarray, fz: np.ndarray, mom: np.ndarray, ox: np.ndarray, oz: np.ndarray,
                 pitch: np.ndarray, side: Literal["head", "tail"] = "head") -> np.ndarray: ...


@overload
def planar_sweep(fx: np.ndarray, fz: np.ndarray, mom: np.ndarray, ox: np.ndarray, oz: np.ndarray,
                 pitch: np.ndarray, side: Literal["both"]) -> tuple[np.ndarray, np.ndarray]: ...


def planar_sweep(fx: np.ndarray, fz: np.ndarray, mom: np.ndarray, ox: np.ndarray, oz: np.ndarray,
                 pitch: np.ndarray, side: str = "head") -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Joint torques (J, T) of a body moving in its x-z plane from per-link loads, links first.

    fx, fz: (N, T) N the force each link needs from the rest of the chain (``m (a - g) - F``);
    mom: (N, T) N m its moment about the reference point (y component); ox, oz: (J, T) m joint
    positions relative to that point; pitch: (J,) bool, joints turning about y (the others, yaw
    joints held straight, carry no in-plane moment). Same conventions as ``sweep``; side "both":
    (head, tail), the prefix sums shared.
    """
    J = ox.shape[0]
    if side not in ("head", "tail", "both"):
        raise ValueError(f"side must be 'head', 'tail' or 'both', not {side!r}")
    F = np.empty((3, J, fx.shape[1]))  # the head side's force (x, z) and moment at each joint
    F[0], F[1], F[2] = fx[:J], fz[:J], mom[:J]
    for j in range(1, J):  # prefix sums over the few links: a loop of long rows (all three at once)
        np.add(F[:, j], F[:, j - 1], out=F[:, j])

    def torque(F: np.ndarray) -> np.ndarray:
        n = F[2] - (oz * F[0] - ox * F[1])
        if not pitch.all():
            n *= pitch[:, None]
        return n

    if side == "head":
        return -torque(F)
    tail = torque(np.stack([fx.sum(axis=0), fz.sum(axis=0), mom.sum(axis=0)])[:, None, :] - F)
    return tail if side == "tail" else (-torque(F), tail)

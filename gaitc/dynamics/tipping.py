"""Tipping over: the body falling from one support set onto the next, under gravity.

The quasi-static rest (``contact``) is the pose a slow motion reaches on a rigid floor. It is right
while the centre of gravity's foot stays inside the support polygon. When the shape change carries
the foot out over a support (a point in the plane, an edge or a point in space), the rest jumps
within a sample to the next support set: a rotation by the angle between the two (up to tens of
degrees in the chapter's section 3.3 gaits). A real body does not jump. It pivots about the support
it is leaving from, starting at rest from the balance point, its rotation driven by the CoG's
offset past the pivot:

    I_p phi'' = M (r_G - r_P) x g . u        (Euler about the pivot axis u)

with I_p the body's moment of inertia about that axis (links' masses and own inertia), until
another point touches the floor. That fall takes a time set by gravity and the body (about
0.1-0.6 s for the chapter's robots) and ends in an impact: the landing velocity is stopped within
a few milliseconds by the new support. Both are what the estimator then differentiates: the fall
as a smooth rotation, the landing as a velocity kink whose impulse ``newton_euler`` delivers at
the new support (``impulse``).

The fall is simulated only where the rest jumps (a loop over those events with the geometry of
every sample it spans, RK4 steps of at most ``SUBSTEP`` s). In the plane the body's support pair
also carries history (``settle_planar``): it keeps resting in the equilibrium it is in.
Approximations, stated: the shape change's own inertial coupling (dI/dt, the links' relative
motion) is left out of the pivot equation; the body pivots about material points of the old
support (rolling of the box edge is neglected).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from gaitc._record import record
from gaitc.dynamics.contact import PlanarBody, PlanarRest
from gaitc.dynamics.kinematics import Frames

#: rad, a rest that turns by more than this from one sample to the next (with its supports
#: changed) has tipped over
TIP_ANGLE = 1e-6
#: s, longest integration step of a fall (RK4)
SUBSTEP = 5e-3
#: s, a fall that has not landed after this long is ended (the body keeps the rest pose)
LONGEST_FALL = 3.0
#: m, how far below the floor a point may be before the fall counts as landed
_LAND_TOL = 1e-9
#: samples within which a rock's landing is looked for first (``_fall``; it changes no result)
ROCK_FIRST = 2


@record
class Fall:
    """One fall: from time ``start`` (s) pivoting on ``pivot`` (material point) to the sample
    ``landed`` (index of the first sample resting again), over samples ``first`` .. landed - 1;
    ``angle`` rad turned and ``speed`` rad/s at landing. Spatial falls also give ``normal`` (3,), the
    floor's upward normal in the body frame at the landing sample, ``pivots`` (the edge or corner
    pivoted on) and ``touched``, the point that reached the floor (-1: none)."""

    start: float
    first: int
    landed: int
    pivot: int
    angle: float
    speed: float
    normal: np.ndarray | None = None
    pivots: tuple[int, ...] = ()
    touched: int = -1


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Rocking:
    """The rest with every tip replaced by a fall (planar).

    gamma, height: (T,) as in PlanarRest; boundary: (T,) bool, a sample where the body lands on a
    new support set (its velocity jumps there: an impact); falling: (T,) bool; falls: the events;
    a, b: (T,) the support pair followed (both the pivot while falling).
    """

    gamma: np.ndarray
    height: np.ndarray
    boundary: np.ndarray
    falling: np.ndarray
    falls: list[Fall]
    a: np.ndarray | None = None
    b: np.ndarray | None = None


def _wrap(a: np.ndarray | float) -> np.ndarray | float:
    if isinstance(a, float):  # (numpy's float64 too) the same arithmetic without an array
        return (a + math.pi) % (2 * math.pi) - math.pi
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class _PairState:
    """A support pair (a behind, b ahead) carried to some samples: floor angle, CoG height, the
    CoG's foot along a -> b as a fraction of their distance, and the lowest other point."""

    gamma: np.ndarray
    height: np.ndarray
    foot: np.ndarray
    low: np.ndarray  # m, height of the lowest other contact point above the line


class _At(NamedTuple):
    """``_PairState`` at one sample, in floats."""

    gamma: float
    height: float
    foot: float
    low: float

    @property
    def valid(self) -> bool:
        """``_valid`` of it."""
        return -_FOOT_TOL <= self.foot <= 1 + _FOOT_TOL and self.low >= -_LAND_TOL


def _pair_state(frames: PlanarBody, cog: np.ndarray, a, b, rows: np.ndarray, tan_slope: float) -> _PairState:
    """The support pair(s) a -> b (material identities, scalars or (R,)) carried to ``rows`` (R,)."""
    R = rows.size
    if R == 1 and np.ndim(a) == 0 and np.ndim(b) == 0:
        at = _pair_state_at(frames, cog, int(a), int(b), int(rows[0]), tan_slope)
        return _PairState(np.array([at.gamma]), np.array([at.height]), np.array([at.foot]), np.array([at.low]))
    a = np.broadcast_to(np.asarray(a), (R,))
    b = np.broadcast_to(np.asarray(b), (R,))
    xa, za = frames.point(a, rows)
    xb, zb = frames.point(b, rows)
    g = np.arctan2(zb - za, xb - xa)
    c, s = np.cos(g), np.sin(g)
    length = np.maximum((xb - xa) * c + (zb - za) * s, 1e-12)
    gc = cog[rows]
    xg = (gc[:, 0] - xa) * c + (gc[:, 2] - za) * s
    hg = -(gc[:, 0] - xa) * s + (gc[:, 2] - za) * c
    foot = (xg - hg * tan_slope) / length
    z = frames.heights(g, rows, xa, za)
    r = np.arange(R)
    z[a, r] = np.inf
    z[b, r] = np.inf
    return _PairState(g, hg, foot, z.min(axis=0))


def _pair_state_at(frames: PlanarBody, cog: np.ndarray, a: int, b: int, t: int, tan_slope: float) -> _At:
    """``_pair_state`` at one sample, in scalars (the loop over a body's history calls it often)."""
    cx, cz = frames.corners_at(t)
    xa, za, xb, zb = float(cx[a]), float(cz[a]), float(cx[b]), float(cz[b])
    g = math.atan2(zb - za, xb - xa)
    c, s = math.cos(g), math.sin(g)
    length = max((xb - xa) * c + (zb - za) * s, 1e-12)
    gx, gz = float(cog[t, 0]), float(cog[t, 2])
    xg = (gx - xa) * c + (gz - za) * s
    hg = -(gx - xa) * s + (gz - za) * c
    z = (cz - za) * c - (cx - xa) * s
    z[a] = z[b] = np.inf
    return _At(g, hg, (xg - hg * tan_slope) / length, float(z.min()))


#: how far (share of the pair's span) the CoG's foot may be outside a support pair and still count
#: as over it (ties: a straight body's foot right over a corner)
_FOOT_TOL = 1e-6


def _valid(st: _PairState) -> np.ndarray:
    return (st.foot >= -_FOOT_TOL) & (st.foot <= 1 + _FOOT_TOL) & (st.low >= -_LAND_TOL)


def _bridge_at(frames: PlanarBody, cog: np.ndarray, gamma: float, row: int, tan_slope: float) -> tuple[int, int]:
    """The lower-hull edge under the CoG's foot seen in the frame of floor angle ``gamma``."""
    from gaitc.dynamics.contact import _bridge

    cx, cz, ident = frames.low_corners(np.array([gamma]), np.array([row]))
    g = cog[row]
    c, s = math.cos(gamma), math.sin(gamma)
    px, pz = cx[:, 0] - g[0], cz[:, 0] - g[2]
    x, z = px * c + pz * s, -px * s + pz * c
    ia, ib = _bridge(x[:, None], z[:, None], np.array([z.min() * tan_slope]))
    ids = ident[:, 0] if ident is not None else np.arange(x.size)
    return int(ids[ia[0]]), int(ids[ib[0]])


def settle_planar(frames: PlanarBody, qs: PlanarRest, gravity: np.ndarray, inertia_yy: np.ndarray, dt: float,
                  slope: float = 0.0, block: int = 16, elastic: float | None = None) -> Rocking:
    """The rest a planar body really follows: the quasi-static rest ``qs`` where it is the body's
    current support pair, the current pair carried on while it stays valid (a body resting in one
    equilibrium does not jump to another that happens to exist), a continuous hand-over where a
    new point touches, and a fall where the CoG's foot leaves the pair (module notes).

    gravity: (2,) m/s^2 in the floor frame (X along the heading, Z up); inertia_yy: (N,) kg m^2
    each link's own moment of inertia about its pitch axis. Only the quasi-static rest's changes
    of support are examined (all at once), and only where the body's pair differs from it is the
    body followed sample by sample. elastic: s, the body's elastic time; with it, a point struck
    at a hand-over may rock the body over it (``_rock``); None: never.
    """
    walk = _Settling(frames, qs, gravity, inertia_yy, dt, slope, block, elastic)
    T = frames.samples
    if T < 2:
        return walk.rocking()
    cur = walk.qpair(0)
    t = 1  # the body follows ``cur`` up to t - 1
    carried = 0  # samples the current carry has gone one at a time
    while t < T:
        if cur == walk.qpair(t):  # following the quasi-static rest: jump to its next change
            carried = 0
            t = walk.next_change(t)
            continue
        # the body's pair is not the quasi-static one at t: is it still valid there?
        st, ok = walk.check(cur, t)
        if ok:  # carry it while valid (or until the quasi-static rest comes back to it)
            carried += 1
            t = walk.carry(cur, t, st, carried)
            continue
        carried = 0
        # the body's pair fails at t: a new point touches (hand-over) or the CoG leaves (fall)
        foot = st.foot
        if -_FOOT_TOL <= foot <= 1 + _FOOT_TOL:
            cur, t = walk.hand_over(cur, t, st)
            continue
        cur, t = walk.tip(cur, t, foot)
    return walk.rocking()


class _Settling:
    """``settle_planar``'s walk through the samples: the rest written so far (starting as the
    quasi-static one) and the quasi-static rest's changes of support, examined all at once."""

    def __init__(self, frames: PlanarBody, qs: PlanarRest, gravity: np.ndarray, inertia_yy: np.ndarray,
                 dt: float, slope: float, block: int, elastic: float | None = None):
        T = frames.samples
        self.frames, self.qs, self.dt, self.block, self.elastic = frames, qs, dt, block, elastic
        self.gravity, self.inertia_yy = gravity, inertia_yy
        self.gamma, self.height = qs.gamma.copy(), qs.height.copy()
        self.a, self.b = qs.a.copy(), qs.b.copy()
        self.boundary = np.zeros(T, dtype=bool)
        self.falling = np.zeros(T, dtype=bool)
        self.falls: list[Fall] = []
        if T < 2:
            return
        self.cog = frames.cog
        self.tan_slope = math.tan(slope)
        self.M = float(frames.frames.masses.sum())
        self.changes = np.flatnonzero((qs.a[1:] != qs.a[:-1]) | (qs.b[1:] != qs.b[:-1])) + 1
        self.qa, self.qb = qs.a.tolist(), qs.b.tolist()  # (the walk reads single samples: Python ints)
        # the previous quasi-static pair carried to every change, all at once
        pre = _pair_state(frames, self.cog, qs.a[self.changes - 1], qs.b[self.changes - 1], self.changes,
                          self.tan_slope)
        self.pre = [_At(*v) for v in zip(pre.gamma.tolist(), pre.height.tolist(), pre.foot.tolist(),
                                          pre.low.tolist(), strict=True)]
        self.at_change = {k: i for i, k in enumerate(self.changes.tolist())}
        self.change_list = self.changes.tolist()
        self.ci = 0  # the next change not yet passed
        # samples the last fall from each (pair, pivot) took to land, the landing sample included:
        # where the next one's landing is looked for first (a gait's falls repeat)
        self.fall_took: dict[tuple[int, int, int], int] = {}

    def rocking(self) -> Rocking:
        return Rocking(self.gamma, self.height, self.boundary, self.falling, self.falls, self.a, self.b)

    def qpair(self, k: int) -> tuple[int, int]:
        """The quasi-static rest's support pair at sample k."""
        return self.qa[k], self.qb[k]

    def pair_state(self, pair: tuple[int, int], rows: np.ndarray) -> _PairState:
        return _pair_state(self.frames, self.cog, pair[0], pair[1], rows, self.tan_slope)

    def pair_at(self, pair: tuple[int, int], t: int) -> _At:
        return _pair_state_at(self.frames, self.cog, pair[0], pair[1], t, self.tan_slope)

    def write(self, rows: np.ndarray, pair: tuple[int, int], st: _PairState) -> None:
        self.gamma[rows], self.height[rows], self.a[rows], self.b[rows] = st.gamma, st.height, pair[0], pair[1]

    def write_at(self, t: int, pair: tuple[int, int], st: _At) -> None:
        self.gamma[t], self.height[t], self.a[t], self.b[t] = st.gamma, st.height, pair[0], pair[1]

    def next_change(self, t: int) -> int:
        """The first change of the quasi-static pair after sample t (the end: none left)."""
        changes = self.change_list
        while self.ci < len(changes) and changes[self.ci] <= t:
            self.ci += 1
        return changes[self.ci] if self.ci < len(changes) else self.frames.samples

    def check(self, cur: tuple[int, int], t: int) -> tuple[_At, bool]:
        """The pair ``cur`` carried to sample t and whether the body can rest on it there (the
        changes' states were found at once: taken from there when they fit)."""
        i = self.at_change.get(t)
        st = self.pre[i] if i is not None and cur == self.qpair(t - 1) else self.pair_at(cur, t)
        return st, st.valid

    def carry(self, cur: tuple[int, int], t: int, st: _At, carried: int) -> int:
        """Keep the body on ``cur`` from sample t (valid there, ``st``) while it stays valid and
        the quasi-static rest is elsewhere; returns the first sample not carried. Most carries end
        within a sample or two: blocks of samples only from the third on."""
        self.write_at(t, cur, st)
        if carried <= 2:
            return t + 1
        qs, T, block = self.qs, self.frames.samples, self.block
        stop = t + 1
        while stop < T:
            rows = np.arange(stop, min(T, stop + block))
            bs = self.pair_state(cur, rows)
            keep = _valid(bs) & ~((qs.a[rows] == cur[0]) & (qs.b[rows] == cur[1]))
            n = int(np.argmin(keep)) if not keep.all() else rows.size
            if n:
                self.write(rows[:n], cur, _take(bs, slice(0, n)))
            stop += n
            if n < rows.size:
                break
        return stop

    def hand_over(self, cur: tuple[int, int], t: int, st: _At) -> tuple[tuple[int, int], int]:
        """The CoG's foot is still over ``cur`` but a new point touches at t: the pair the body
        goes on with (the quasi-static one if its floor is close, else the bridge under the foot)
        and the next sample to examine -- after the rock over the new point where it strikes the
        floor hard enough to lift the pair's other point (``_rock``)."""
        new = self.qpair(t) if abs(float(_wrap(self.gamma[t] - st.gamma))) < 0.02 else \
            _bridge_at(self.frames, self.cog, st.gamma, t, self.tan_slope)
        self.boundary[t] = True
        if new != self.qpair(t):
            self.write_at(t, new, self.pair_at(new, t))
        struck = [p for p in new if p not in cur]
        if self.elastic is None or len(struck) != 1:
            return new, t + 1
        Q, (ia, ib) = struck[0], cur
        angles = tuple(_line_angle(self.frames, ia, ib, s) for s in (t - 2, t - 1, t))
        rocked = self.rock(new, Q, ia, angles, t)
        return (new, t + 1) if rocked is None else rocked

    def rock(self, pair: tuple[int, int], Q: int, anchor: int, angles: tuple,
             t: int) -> tuple[tuple[int, int], int] | None:
        """The rock over Q of a body landing on ``pair`` at t (``_rock``) and where it lands: the
        pair after it and the next sample to examine; None: it comes to rest on ``pair``."""
        if self.elastic is None or t < 2:
            return None
        P = pair[0] if pair[1] == Q else pair[1]
        rock = _rock(self.frames, anchor, Q, P, angles, t, self.M, self.inertia_yy, self.gravity, self.dt,
                     self.elastic)
        if rock is None:
            return None
        fall, landed_pair = _fall(self.frames, pair, Q, t, self.M, float(self.gravity[0]), float(self.gravity[1]),
                                  self.inertia_yy, self.dt, self.gamma, self.height, self.tan_slope, self.block,
                                  start=rock)
        if fall.landed == fall.first:  # back down within the sample
            return None
        return self.landed(pair, Q, fall, landed_pair)

    def tip(self, cur: tuple[int, int], t: int, foot: float) -> tuple[tuple[int, int], int]:
        """The CoG's foot has left ``cur`` at sample t (``foot`` < 0: behind it): the fall over its
        end and the landing. Returns the pair after it and the next sample to examine."""
        pivot = cur[0] if foot < 0 else cur[1]
        event = (cur[0], cur[1], pivot)
        fall, landed_pair = _fall(self.frames, cur, pivot, t, self.M, float(self.gravity[0]), float(self.gravity[1]),
                                  self.inertia_yy, self.dt, self.gamma, self.height, self.tan_slope, self.block,
                                  first=self.fall_took.get(event, self.block))
        self.fall_took[event] = fall.landed - fall.first + 1
        if fall.landed == fall.first:  # it lands at once: no fall, the next rest at once
            self.boundary[t] = True
            new = self.qpair(t)
            struck = [p for p in new if p not in cur]
            if len(struck) == 1:  # struck at that point: it may rock over it
                ia, ib = cur
                angles = (_line_angle(self.frames, ia, ib, t - 2), _line_angle(self.frames, ia, ib, t - 1), None)
                rocked = self.rock(new, struck[0], ia, angles, t)
                if rocked is not None:
                    return rocked
            return new, t + 1
        return self.landed(cur, pivot, fall, landed_pair)

    def landed(self, cur: tuple[int, int], pivot: int, fall: Fall,
               landed_pair: tuple[int, int] | None) -> tuple[tuple[int, int], int]:
        """Record a fall (or rock) from ``cur`` about ``pivot`` and its landing: the pair after it
        and the next sample to examine."""
        T = self.frames.samples
        self.falls.append(fall)
        self.falling[fall.first:fall.landed] = True
        self.a[fall.first:fall.landed], self.b[fall.first:fall.landed] = pivot, pivot
        j = fall.landed
        if j >= T:
            return cur, T
        self.boundary[j] = True
        cur = self.qpair(j)
        if landed_pair is not None and landed_pair != cur:
            # where it landed, if that is a rest (else the rest the shape has by then)
            st = self.pair_at(landed_pair, j)
            if st.valid:
                cur = landed_pair
                self.write_at(j, cur, st)
        hit = None if landed_pair is None else landed_pair[0] if landed_pair[1] == pivot else landed_pair[1]
        if hit is not None and hit != pivot and hit in cur:
            # landed with the speed of the fall: it may rock over the point it landed on
            rocked = self.rock(cur, hit, pivot, (float(self.gamma[j - 2]), float(self.gamma[j - 1]), None), j)
            if rocked is not None:
                return rocked
        return cur, j + 1


def _line_angle(frames: PlanarBody, a: int, b: int, s: int) -> float:
    """The floor angle (body frame) of a pair a -> b resting on the floor at sample s."""
    cx, cz = frames.cornerT_x, frames.cornerT_z
    return math.atan2(cz[b, s] - cz[a, s], cx[b, s] - cx[a, s])


def _rock(frames: PlanarBody, anchor: int, Q: int, P: int, angles: tuple[float, float, float | None], t: int,
          M: float, inertia_yy: np.ndarray, gravity: np.ndarray, dt: float,
          elastic: float) -> tuple[float, float] | None:
    """A landing that rocks the body over the point Q it lands on: (the body's rate of turn about
    Q rad/s relative to the frame holding Q and P on the floor, where in the sample t - 1 .. t it
    strikes), or None where the body comes to rest on Q and P.

    The body reaches the floor with Q between samples t - 1 and t, moving as the material point
    ``anchor`` on the floor and the floor angles ``angles`` (body frame) at t - 2, t - 1 and t
    say (None at t: Q is known to land at t). Struck at Q alone, it keeps its angular momentum
    about Q (the rocking block): Q stops, and the body turns about it by ``M (r_G - r_Q) x v_Q /
    I_Q`` more. Where that lifts P (the floor would have to pull there to hold it down) the body
    pivots on Q, gravity turning it back, until it lands again -- unless the rock would be over
    within the body's ``elastic`` time (s): then the servos' yield takes the strike up (the body
    bends, P stays down), as a hand-over does.
    """
    if t < 2 or Q == P:
        return None
    cx, cz = frames.cornerT_x, frames.cornerT_z
    pos = []
    for s, g in zip((t - 2, t - 1, t), angles, strict=True):
        if g is None:
            continue
        c, si = math.cos(g), math.sin(g)

        def world(x: float, z: float, s=s, c=c, si=si) -> tuple[float, float]:
            dx, dz = x - cx[anchor, s], z - cz[anchor, s]
            return dx * c + dz * si, -dx * si + dz * c

        pos.append((world(cx[Q, s], cz[Q, s]), world(cx[P, s], cz[P, s]),
                    world(frames.gx[s], frames.gz[s])))
    (qb, pb, _), (q0, p0, g0) = pos[0], pos[1]
    if len(pos) == 3:  # Q reaches the floor within the sample t - 1 .. t
        q1 = pos[2][0]
        if not (q0[1] >= -_LAND_TOL and q1[1] < -_LAND_TOL):
            return None
        frac = q0[1] / (q0[1] - q1[1])
    else:
        frac = 1.0
    # m/s in the frame of the support held before, over the sample before the strike
    vqx, vqz, vpz = (q0[0] - qb[0]) / dt, (q0[1] - qb[1]) / dt, (p0[1] - pb[1]) / dt
    if vqz >= 0.0:
        return None
    rx, rz = g0[0] - q0[0], g0[1] - q0[1]
    lx = frames.cx[t - 1] - cx[Q, t - 1]
    lz = frames.cz[t - 1] - cz[Q, t - 1]
    IQ = float((lx * lx + lz * lz) @ frames.frames.masses + inertia_yy.sum())
    omega = M * (rz * vqx - rx * vqz) / IQ
    xp = p0[0] - q0[0]
    vp_after = vpz - vqz - omega * xp
    if vp_after <= 0.0 or abs(xp) < 1e-9:
        return None
    omega0 = -vp_after / xp  # the turn relative to the frame holding Q and P down
    restoring = abs(M * (rz * float(gravity[0]) - rx * float(gravity[1])) / IQ)  # gravity's, about Q
    if 2.0 * abs(omega0) < restoring * elastic:  # back down within the elastic time
        return None
    return omega0, frac


def _take(st: _PairState, sel) -> _PairState:
    return _PairState(st.gamma[sel], st.height[sel], st.foot[sel], st.low[sel])


class _Pivoting:
    """A planar body leaving the support pair ``old``: its geometry about a pivot corner along the
    samples, and its pivot equation (module notes)."""

    def __init__(self, frames: PlanarBody, old: tuple[int, int], M: float, g_along: float, g_up: float,
                 inertia_yy: np.ndarray):
        self.frames, self.old = frames, old
        self.M, self.g_along, self.g_up = M, g_along, g_up
        self.Isum = float(inertia_yy.sum())
        self.masses = frames.frames.masses

    def geometry(self, rows: np.ndarray, pv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(carried floor angle (R,), CoG - pivot (R, 2), inertia about the pivot (R,)) at ``rows``
        (consecutive samples: slices)."""
        frames = self.frames
        Cx, Cz = frames.cornerT_x, frames.cornerT_z
        ia, ib = self.old
        span = slice(int(rows[0]), int(rows[-1]) + 1)
        xa, za = Cx[ia, span], Cz[ia, span]
        xb, zb = Cx[ib, span], Cz[ib, span]
        px, pz = Cx[pv, span], Cz[pv, span]
        dx, dz = frames.cx[span] - px[:, None], frames.cz[span] - pz[:, None]
        r = np.stack([frames.gx[span] - px, frames.gz[span] - pz], axis=1)
        return np.arctan2(zb - za, xb - xa), r, (dx * dx + dz * dz) @ self.masses + self.Isum

    def accel(self, g: float, r0: float, r1: float, Ip: float) -> float:
        """Angular acceleration about +y of the body pivoting with the floor at angle g:
        (r x M g)_y / I_p, r = CoG - pivot in the floor frame (X along, Z up)."""
        c, s = math.cos(g), math.sin(g)
        X, Z = r0 * c + r1 * s, -r0 * s + r1 * c
        return self.M * (Z * self.g_along - X * self.g_up) / Ip


def _fall(frames: PlanarBody, old: tuple[int, int], pivot: int, k: int, M: float, g_along: float, g_up: float,
          inertia_yy: np.ndarray, dt: float, gamma: np.ndarray, height: np.ndarray,
          tan_slope: float, block: int = 16, start: tuple[float, float] | None = None,
          first: int | None = None) -> tuple[Fall, tuple[int, int] | None]:
    """Simulate the fall of a body whose support pair ``old`` fails at sample k because the CoG's
    foot passed over ``pivot``; write the falling poses into ``gamma``/``height`` (samples k ..
    landed - 1). Returns the fall and the pair it landed on (None: it had not landed).
    start: (rad/s, fraction of the sample k - 1 .. k): a rock over ``pivot`` struck then, turning
    at that rate (``_rock``), instead of a fall from rest at the balance point.

    The body pivots about a material corner; when another corner reaches the floor and the CoG
    is beyond it, the body rolls on over that one (a box tipping over its edge); when the CoG is
    between the two, it has landed. The geometry of a block of samples is taken at once, the
    rotation integrated through it (``_rotate_through``), then the block checked for a landing at
    once (``_first_touch``, ``_roll_on``). ``first``: after how many samples a landing is expected
    (the first block is integrated and checked that far first; the blocks stay the same); None: a
    block for a fall from rest, ``ROCK_FIRST`` for a rock (another corner comes down within a
    sample or two: the landing is looked for there first, then block by block).
    """
    T = frames.samples
    body = _Pivoting(frames, old, M, g_along, g_up, inertia_yy)
    # the fall turns the floor angle (body frame) the way the CoG went: + when over the ahead end
    sign = 1.0 if pivot == old[1] else -1.0
    last = min(T, k + max(1, int(math.ceil(LONGEST_FALL / dt))))
    # samples k - 1, k and the first block's at once
    g_, r_, I_ = body.geometry(np.arange(k - 1, min(last, k + block)), pivot)
    if start is None:
        t_prev, prev = _balance_point(body, g_[:2], r_[:2], I_[:2], k, dt)
        omega = 0.0
    else:
        omega, frac = start
        t_prev = (k - 1 + frac) * dt
        prev = (g_[0] + frac * (g_[1] - g_[0]), r_[0] + frac * (r_[1] - r_[0]), I_[0] + frac * (I_[1] - I_[0]))
        if first is None:
            first = ROCK_FIRST
    if first is None:
        first = block
    ahead: tuple[np.ndarray, np.ndarray, np.ndarray] | None = (g_[1:], r_[1:], I_[1:])
    phi = 0.0
    began = t_prev
    landed_on = None
    j = k
    while j < last and landed_on is None:
        if ahead is not None:  # the first block (j = k): found with the start, in two parts
            gc, rc, Ic = ahead
            ahead = (gc[first:], rc[first:], Ic[first:]) if 0 < first < gc.size else None
            if ahead is not None:
                gc, rc, Ic = gc[:first], rc[:first], Ic[:first]
            first = 0
            rows = np.arange(j, j + gc.size)
        else:
            rows = np.arange(j, min(last, j + block))
            gc, rc, Ic = body.geometry(rows, pivot)
        state, back, (phi, omega, prev, t_prev) = _rotate_through(body, gc, rc, Ic, rows, dt, sign,
                                                                  (phi, omega, prev, t_prev))
        n = len(state)
        if n:
            f, gd, z, c, s = _first_touch(frames, pivot, rows[:n], gc[:n], rc[:n], state, gamma, height)
            if f < n:
                # a corner reached the floor at sample rows[f]: roll on over it, or landed
                phi, omega, prev, t_prev = state[f]
                row = int(rows[f])
                pivot, landed_on, prev = _roll_on(body, pivot, row, (float(gd[f]), float(c[f]), float(s[f])),
                                                  z[:, f].copy(), rc[f], prev, tan_slope, gamma, height)
                j = row if landed_on is not None else row + 1
                ahead = None  # (a new pivot: its own geometry from there)
                continue
        if back:
            landed_on = old
            j = int(rows[n])
            break
        j = int(rows[-1]) + 1
    return Fall(began, k, j, pivot, abs(phi), abs(omega)), landed_on


def _balance_point(body: _Pivoting, g2: np.ndarray, r2: np.ndarray, I2: np.ndarray, k: int,
                   dt: float) -> tuple[float, tuple]:
    """When the fall starts (s) and the geometry there: where the CoG's offset past the pivot
    (its acceleration about it) crosses zero between samples k - 1 and k (at k - 1 if it does not)."""
    l0 = body.accel(g2[0], r2[0, 0], r2[0, 1], I2[0])
    l1 = body.accel(g2[1], r2[1, 0], r2[1, 1], I2[1])
    frac = min(max(float(l0 / (l0 - l1)), 0.0), 1.0) if l0 * l1 < 0 else 0.0
    prev = (g2[0] + frac * (g2[1] - g2[0]), r2[0] + frac * (r2[1] - r2[0]), I2[0] + frac * (I2[1] - I2[0]))
    return (k - 1 + frac) * dt, prev


def _rotate_through(body: _Pivoting, gc: np.ndarray, rc: np.ndarray, Ic: np.ndarray, rows: np.ndarray, dt: float,
                    sign: float, at: tuple) -> tuple[list[tuple], bool, tuple]:
    """Integrate the pivot equation (RK4, steps of at most ``SUBSTEP``, the geometry interpolated
    across each sample) from ``at`` = (phi, omega, geometry, time) through the samples ``rows``
    whose geometry is gc, rc, Ic. Returns each sample's (phi, omega, geometry, time), whether the
    body fell back onto its old pair (phi turned against ``sign``: the samples stop there) and the
    state reached."""
    M, g_along, g_up = body.M, body.g_along, body.g_up
    phi, omega, prev, t_prev = at
    gl, rl, il = gc.tolist(), rc.tolist(), Ic.tolist()  # Python floats: the loop below is scalar
    state = []
    back = False
    cos, sin, ceil = math.cos, math.sin, math.ceil
    g0, (x0, z0), i0 = float(prev[0]), (float(prev[1][0]), float(prev[1][1])), float(prev[2])
    for row, g1, (x1, z1), i1 in zip(rows.tolist(), gl, rl, il, strict=True):
        t_row = row * dt
        span = t_row - t_prev
        n = max(1, int(ceil(span / SUBSTEP - 1e-6)))
        h = span / n
        dg, dx, dz, di = g1 - g0, x1 - x0, z1 - z0, i1 - i0
        half = 0.5 * h
        # (a step's end is the next one's start: i / n, the same number)
        ga, ra0, ra1, Ia = g0, x0, z0, i0  # s = 0: 0 * d added, exact
        for i in range(n):  # RK4 on (phi, omega); ``accel`` written out, the geometry
            # interpolated across the sample
            sm, s1 = (i + 0.5) / n, (i + 1) / n
            gm, rm0, rm1, Im = g0 + sm * dg, x0 + sm * dx, z0 + sm * dz, i0 + sm * di
            gb, rb0, rb1, Ib = g0 + s1 * dg, x0 + s1 * dx, z0 + s1 * dz, i0 + s1 * di
            a = ga + phi
            c, s = cos(a), sin(a)
            k1v = M * ((-ra0 * s + ra1 * c) * g_along - (ra0 * c + ra1 * s) * g_up) / Ia
            a = gm + (phi + half * omega)
            c, s = cos(a), sin(a)
            k2v = M * ((-rm0 * s + rm1 * c) * g_along - (rm0 * c + rm1 * s) * g_up) / Im
            k2x = omega + half * k1v
            a = gm + (phi + half * k2x)
            c, s = cos(a), sin(a)
            k3v = M * ((-rm0 * s + rm1 * c) * g_along - (rm0 * c + rm1 * s) * g_up) / Im
            k3x = omega + half * k2v
            a = gb + (phi + h * k3x)
            c, s = cos(a), sin(a)
            k4v = M * ((-rb0 * s + rb1 * c) * g_along - (rb0 * c + rb1 * s) * g_up) / Ib
            k4x = omega + h * k3v
            phi += h * (omega + 2 * k2x + 2 * k3x + k4x) / 6
            omega += h * (k1v + 2 * k2v + 2 * k3v + k4v) / 6
            ga, ra0, ra1, Ia = gb, rb0, rb1, Ib
        g0, x0, z0, i0, t_prev = g1, x1, z1, i1, t_row
        if sign * phi < 0:
            back = True
            break
        state.append((phi, omega, (g1, [x1, z1], i1), t_prev))
    prev = (g0, [x0, z0], i0) if state or back else prev
    return state, back, (phi, omega, prev, t_prev)


def _first_touch(frames: PlanarBody, pivot: int, sub: np.ndarray, gc: np.ndarray, rc: np.ndarray, state: list[tuple],
                 gamma: np.ndarray, height: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rotated poses of the samples ``sub`` checked at once for a corner below the floor:
    returns the first such sample's index in ``sub`` (len: none), the floor angles there, every
    corner's height (C, len) and the angles' cosines and sines; the poses before it are written
    into ``gamma``/``height``."""
    n = sub.size
    gd = gc + np.array([st[0] for st in state])
    c, s = np.cos(gd), np.sin(gd)
    px, pz = frames.cornerT_x[pivot, sub[0]:sub[-1] + 1], frames.cornerT_z[pivot, sub[0]:sub[-1] + 1]
    z = frames.heights(gd, slice(sub[0], sub[-1] + 1), px, pz)  # row = material identity
    z[pivot] = np.inf
    hit = z.min(axis=0) < -_LAND_TOL
    f = int(np.argmax(hit)) if hit.any() else n
    gamma[sub[:f]] = gd[:f]
    height[sub[:f]] = -rc[:f, 0] * s[:f] + rc[:f, 1] * c[:f]
    return f, gd, z, c, s


def _roll_on(body: _Pivoting, pivot: int, row: int, angle: tuple[float, float, float], zz: np.ndarray,
             rg: np.ndarray, prev: tuple, tan_slope: float, gamma: np.ndarray,
             height: np.ndarray) -> tuple[int, tuple[int, int] | None, tuple]:
    """Corners reached the floor at sample ``row`` (floor angle, its cos and sin: ``angle``;
    heights ``zz`` above the pivot's line; CoG - pivot ``rg``): where the CoG is beyond the lowest,
    the body rolls on over it (a box tipping over its edge: the pose is written and the fall goes
    on about it); where the CoG is between, it has landed. Returns the pivot, the pair landed on
    (None: rolling on) and the geometry the integration goes on from."""
    frames = body.frames
    g, cf, sf = angle
    cxr, czr = frames.corners_at(row)
    P = np.array([frames.cornerT_x[pivot, row], frames.cornerT_z[pivot, row]])
    while zz.min() < -_LAND_TOL:
        i = int(np.argmin(zz))
        xc = (cxr[i] - P[0]) * cf + (czr[i] - P[1]) * sf
        xg = rg[0] * cf + rg[1] * sf - (-rg[0] * sf + rg[1] * cf) * tan_slope
        if not (xc * xg > 0 and abs(xg) > abs(xc)):
            return pivot, ((pivot, i) if xc > 0 else (i, pivot)), prev
        pivot = i  # the CoG is beyond it
        P = np.array([cxr[i], czr[i]])
        zz = (czr - P[1]) * cf - (cxr - P[0]) * sf
        zz[pivot] = np.inf
        gnew, rnew, Inew = body.geometry(np.array([row]), pivot)
        rg = rnew[0]
        prev = (gnew[0], rnew[0], Inew[0])
    gamma[row] = g
    height[row] = -rg[0] * sf + rg[1] * cf
    return pivot, None, prev


# ------------------------------------------------------------------------------ spatial bodies


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class SpatialRocking:
    """The spatial rest with every tip replaced by a fall: ``up`` (T, 3) floor normal in the body
    frame, ``height`` (T,), ``boundary``, ``falling`` (T,) bool, ``falls``; ``supports`` (T, S)
    the support points followed at each sample (indices into the contact points, -1 padding)."""

    up: np.ndarray
    height: np.ndarray
    boundary: np.ndarray
    falling: np.ndarray
    falls: list[Fall]
    supports: np.ndarray


def _rotate(v: np.ndarray, u: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(u, v) * s + u * (u @ v) * (1 - c)


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))


def rock_spatial(frames: Frames, points, rest, gravity: np.ndarray, inertia: np.ndarray, dt: float) -> SpatialRocking:
    """The spatial rest (``contact.SpatialRest`` of ``points``) with its tips replaced by falls.

    A fall lands on its pivot and the point that touched; where the CoG's foot is outside that
    support too, the body falls on over it (from rest: the landing stopped it). Where it lies
    still, the rest is rolled again from the landed pose until it rejoins the one found before
    (the shape has changed during the fall: the old rest would make the body jump there).

    gravity: (3,) m/s^2 floor frame (only its component along the floor normal drives a fall);
    inertia: (N, 3) kg m^2 each link's principal moments about its CoM.
    """
    from gaitc.dynamics.contact import carried_normal

    walk = _SpatialWalk(frames, points, rest, gravity, inertia, dt)
    T = frames.samples
    if T < 2:
        return walk.rocking(rest.sets, rest.which)
    cog, down, which, sets = frames.cog, walk.down, walk.which, walk.sets
    k = 1
    while k < T:
        nxt = np.flatnonzero(which[k:] != which[k - 1:-1])
        if nxt.size == 0:
            break
        k += int(nxt[0])
        old = sets[which[k - 1]]
        n_c = carried_normal(points, cog, np.array([k]), old, -down[k - 1])[0]
        if float(_angle(n_c, -down[k])) <= TIP_ANGLE:
            walk.boundary[k] = True
            k += 1
            continue
        fall = walk.fall(old, sets[which[k]], -down[k - 1], -down[k], k)
        if fall is None:
            walk.boundary[k] = True
            k += 1
            continue
        j = walk.record(fall)
        j, resume = walk.fall_on(fall, j)
        if j < T:
            walk.boundary[j] = True
            walk.rest_from(j, resume)
        k = j + 1
    return walk.rocking(sets, which)


class _SpatialWalk:
    """``rock_spatial``'s walk through the rest's changes of support: the rest written so far,
    re-rolled after every landing from where the fall put the body, and the falls found."""

    def __init__(self, frames: Frames, points, rest, gravity: np.ndarray, inertia: np.ndarray, dt: float):
        T = frames.samples
        self.frames, self.points, self.inertia, self.dt = frames, points, inertia, dt
        self.up = rest.up.copy()
        self.height = rest.height.copy()
        self.boundary = np.zeros(T, dtype=bool)
        self.falling = np.zeros(T, dtype=bool)
        self.falls: list[Fall] = []
        self.pivots: list[tuple[int, int, int]] = []  # (first, landed, pivot) of every fall
        self.landings: list[tuple[int, np.ndarray]] = []  # (sample, points landed on) a fall goes on from
        if T < 2:
            return
        self.down = -rest.up  # the rest, re-rolled after every landing from where the fall put the body
        self.which = rest.which.copy()
        self.sets = list(rest.sets)
        self.g_n = abs(float(gravity[2]))
        self.M = float(frames.masses.sum())
        self.W = np.stack([points.x, points.y, points.z], axis=-1)
        self.Wc = self.W - frames.cog[:, None, :]

    def rocking(self, sets: list[np.ndarray], which: np.ndarray) -> SpatialRocking:
        """The result, the supports followed being ``sets[which]`` but the pivot alone while falling,
        and at a landing the body falls on from within its sample, the points it landed on: the
        landing strikes them whatever the rate (at a finer one the body lies on them for a sample or
        more before the fall on starts)."""
        supports = _support_table(sets, which)
        for first, landed, pivot in self.pivots:
            supports[first:landed] = -1
            supports[first:landed, 0] = pivot
        width = max([supports.shape[1]] + [land.size for _, land in self.landings])
        if width > supports.shape[1]:
            supports = np.pad(supports, ((0, 0), (0, width - supports.shape[1])), constant_values=-1)
        for j, land in self.landings:
            supports[j] = -1
            supports[j, :land.size] = land
        return SpatialRocking(self.up, self.height, self.boundary, self.falling, self.falls, supports)

    def fall(self, old: np.ndarray, new: np.ndarray, up0: np.ndarray, up1: np.ndarray, k: int) -> Fall | None:
        return _fall_spatial(self.frames, self.points, self.W, old, new, up0, up1, k, self.M, self.g_n,
                             self.inertia, self.dt, self.up, self.height)

    def record(self, fall: Fall) -> int:
        """Mark the samples of ``fall`` as falling; returns the sample it landed at."""
        self.falls.append(fall)
        self.falling[fall.first:fall.landed] = True
        self.boundary[fall.first:fall.landed] = False
        self.pivots.append((fall.first, fall.landed, fall.pivot))
        return fall.landed

    def fall_on(self, fall: Fall, j: int) -> tuple[int, np.ndarray]:
        """Landed at sample j on the pivot and the point that touched: if the CoG's foot is
        outside that support too, the body falls on over it (from rest: the landing stops it),
        again until it lies still. Returns the sample it lies still at and the floor normal the
        rest goes on from there."""
        from gaitc.dynamics.contact import _roll_to_rest, carried_normal

        T = self.frames.samples
        W, Wc, cog = self.W, self.Wc, self.frames.cog
        assert fall.normal is not None  # a spatial fall gives its landing normal
        resume: np.ndarray = fall.normal  # where the rest goes on from
        while j < T and fall.touched >= 0:
            assert fall.normal is not None
            z = (W[j] - W[j, fall.pivots[0]]) @ fall.normal
            land = np.union1d(np.array(fall.pivots), np.flatnonzero(z < -_LAND_TOL))
            n_l = carried_normal(self.points, cog, np.array([j]), land, fall.normal)[0]
            resume = n_l
            if not _pivot(Wc[j], land, n_l):
                break
            d_roll, S_roll = _roll_to_rest(Wc[j], -fall.normal)
            again = self.fall(land, S_roll, fall.normal, -d_roll, j)
            if again is None:
                break
            self.landings.append((j, land))
            fall = again
            assert fall.normal is not None
            resume = fall.normal
            j = self.record(fall)
            self.boundary[fall.first] = True  # the landing it falls on from
        return j, resume

    def rest_from(self, j: int, resume: np.ndarray) -> None:
        """The body lies at sample j where the fall left it, floor normal ``resume``: the rest goes
        on from there, not from a rest found before the fall (its shape has changed meanwhile),
        until it rejoins the one found before."""
        from gaitc.dynamics.contact import rest_run

        Wc, down = self.Wc, self.down
        stop = rest_run(Wc, j, -resume, down, self.which, self.sets, rejoin=True)
        self.up[j:stop] = -down[j:stop]
        self.height[j:stop] = np.einsum("tpi,ti->tp", Wc[j:stop], down[j:stop]).max(axis=1)


def _support_table(sets: list[np.ndarray], which: np.ndarray) -> np.ndarray:
    """(T, S) the support points of ``sets[which]`` at every sample, -1 padding."""
    width = max(len(s) for s in sets)
    table = np.full((len(sets), width), -1, dtype=np.int64)
    for i, s in enumerate(sets):
        table[i, :len(s)] = s
    return table[which]


def _pivot(W: np.ndarray, old: np.ndarray, up: np.ndarray) -> list[int]:
    """The support points (indices into W (P, 3), relative to the CoG) of the old polygon's edge
    or corner nearest the CoG's foot on the floor of upward normal ``up``; [] if the foot is inside."""
    from gaitc.dynamics.contact import _basis, _closest_on_polygon, _hull2d

    b1, b2 = _basis(-up)
    S = W[old]
    poly = np.stack([S @ b1, S @ b2], axis=1)
    hull = _hull2d(poly)
    _, feat, inside = _closest_on_polygon(poly[hull])
    return [] if inside else [int(old[hull[f]]) for f in feat]


def _spatial_pivots(W: np.ndarray, cog: np.ndarray, old: np.ndarray, new: np.ndarray, n_k: np.ndarray,
                    hint: np.ndarray) -> tuple[list[int], np.ndarray]:
    """What a spatial body tips about at sample k (W (P, 3), cog (3,) there; n_k the old supports'
    normal): the edge or corner of the old polygon its CoG's foot has crossed, with the axis's
    sense (the CoG falling away from the polygon); where the foot is still inside (a point has
    pushed through the old floor plane), the supports old and new share. ``hint``: the axis
    turning the old normal to the new one, kept where the pivots do not set it."""
    pivots = _pivot(W - cog, old, n_k)
    if pivots:
        # the body tips over the edge or corner its CoG's foot has crossed, the CoG falling away
        r = cog - W[pivots[0]]
        axis = np.cross(r - (r @ n_k) * n_k, n_k) if len(pivots) == 1 else W[pivots[-1]] - W[pivots[0]]
        axis -= (axis @ n_k) * n_k
        if np.linalg.norm(axis) > 1e-12:
            axis /= np.linalg.norm(axis)
            # the edge's sense: the CoG (outside it) falls away from the polygon, V decreasing
            hint = axis if float(np.cross(axis, n_k) @ r) <= 0 else -axis
        return pivots, hint
    shared = [int(p) for p in old if p in set(int(q) for q in new)]
    if not shared:
        centre = W[new].mean(axis=0)
        shared = [int(old[np.argmin(np.linalg.norm(W[old] - centre, axis=1))])]
    return shared, hint


class _SpatialPivoting:
    """A spatial body pivoting on ``pivots`` (an edge or a corner) of its old supports ``old``
    from sample k: the floor normal turning about the pivot axis, its geometry along the samples
    and the pivot equation I phi'' = -dV/dphi."""

    def __init__(self, frames: Frames, points, W: np.ndarray, old: np.ndarray, up0: np.ndarray, k: int,
                 M: float, g_n: float, inertia: np.ndarray, pivots: list[int], hint: np.ndarray):
        self.frames, self.points, self.W, self.old, self.up0, self.k = frames, points, W, old, up0, k
        self.M, self.g_n, self.inertia = M, g_n, inertia
        self.pivots, self.hint = pivots, hint
        self._rows = 0
        self._normals = np.zeros((0, 3))

    def reference(self, row: int) -> np.ndarray:
        """The old supports' plane (upward normal) at ``row``, carried from sample k - 1 on,
        computed for a block of samples at a time."""
        from gaitc.dynamics.contact import carried_normal

        k = self.k
        i = row - (k - 1)
        if i >= self._rows:
            n = min(self.frames.samples - (k - 1), max(32, 2 * (i + 1)))
            self._normals = carried_normal(self.points, self.frames.cog, np.arange(k - 1, k - 1 + n), self.old,
                                           self.up0)
            self._rows = n
        return self._normals[i]

    def geometry(self, row: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(reference normal, axis, CoG - pivot, inertia about the axis) at ``row``."""
        frames, W = self.frames, self.W
        n_c = self.reference(row)
        piv = self.pivots
        P = W[row, piv[0]]
        hint = self.hint
        if len(piv) >= 2:
            far = W[row, piv]
            i = int(np.argmax(np.linalg.norm(far - P, axis=1)))
            u = far[i] - P
            u = u - (u @ n_c) * n_c
            u = u / max(np.linalg.norm(u), 1e-300)
            u = u if u @ hint >= 0 else -u
        else:
            u = hint - (hint @ n_c) * n_c
            u = u / max(np.linalg.norm(u), 1e-300)
        d = frames.com[row] - P
        lever = np.cross(u, d)
        Ru = np.einsum("kij,i->kj", frames.R[row], u)  # the axis in each link's frame
        Ip = float(frames.masses @ (lever * lever).sum(axis=1) + (self.inertia * Ru * Ru).sum())
        return n_c, u, frames.cog[row] - P, Ip

    def accel(self, n_c: np.ndarray, u: np.ndarray, r: np.ndarray, Ip: float, phi: float) -> float:
        """phi'' with the floor normal turned about u by phi: I phi'' = -dV/dphi, V = M g (n(phi) . r)."""
        n = _rotate(n_c, u, phi)
        return -self.M * self.g_n * float(np.cross(u, n) @ r) / Ip

    def between(self, a: tuple, b: tuple, s: float, ph: float) -> float:
        """``accel`` with the geometry interpolated a share s of the way from sample a's to b's."""
        nc = a[0] + s * (b[0] - a[0])
        u = a[1] + s * (b[1] - a[1])
        return self.accel(nc / np.linalg.norm(nc), u / max(np.linalg.norm(u), 1e-300), a[2] + s * (b[2] - a[2]),
                          a[3] + s * (b[3] - a[3]), ph)


def _fall_spatial(frames: Frames, points, W: np.ndarray, old: np.ndarray, new: np.ndarray, up0: np.ndarray,
                  up1: np.ndarray, k: int, M: float, g_n: float, inertia: np.ndarray, dt: float, up: np.ndarray,
                  height: np.ndarray) -> Fall | None:
    """Simulate the fall the spatial rest's jump between samples k-1 and k stands for; writes
    ``up``/``height`` (samples k .. landed - 1).

    The body pivots about the edge or corner of the old polygon that its CoG's foot has crossed
    (where instead a point has pushed through the old floor plane, the foot still inside, about
    the supports the old and new polygons share; ``_spatial_pivots``), the floor normal turning
    about that axis, until another point reaches the floor: it has landed (``rock_spatial`` goes
    on from there).
    """
    from gaitc.dynamics.contact import carried_normal

    T = frames.samples
    cog = frames.cog
    n_k = carried_normal(points, cog, np.array([k]), old, up0)[0]
    axis0 = np.cross(n_k, up1)
    if np.linalg.norm(axis0) < 1e-12:
        return None
    pivots, hint = _spatial_pivots(W[k], cog[k], old, new, n_k, axis0 / np.linalg.norm(axis0))
    body = _SpatialPivoting(frames, points, W, old, up0, k, M, g_n, inertia, pivots, hint)
    c0, c1 = body.geometry(k - 1), body.geometry(k)
    l0, l1 = body.accel(*c0, 0.0), body.accel(*c1, 0.0)
    frac = float(np.clip(l0 / (l0 - l1), 0.0, 1.0)) if l0 * l1 < 0 else 0.0
    start = (k - 1 + frac) * dt
    ends: list[tuple[Any, Any]] = list(zip(c0, c1, strict=True))
    prev = tuple(a + frac * (b - a) for a, b in ends)
    phi, omega = 0.0, 0.0
    end, touched = n_k, -1
    t_prev = start
    last = min(T, k + max(1, int(math.ceil(LONGEST_FALL / dt))))
    j = k
    while j < last:
        cur = body.geometry(j)
        span = j * dt - t_prev
        n = max(1, int(math.ceil(span / SUBSTEP - 1e-6)))
        phi, omega = _rk4(lambda s, ph, a=prev, b=cur: body.between(a, b, s, ph), phi, omega, n, span / n)
        if phi < 0:  # fell back onto the old supports
            end = cur[0]
            break
        nd = _rotate(cur[0], cur[1], phi)
        end = nd
        z = (W[j] - W[j, pivots[0]]) @ nd
        z[old] = np.inf  # they lift off: the body turns over an edge or corner of their polygon
        z[pivots] = np.inf
        if z.min() < -_LAND_TOL:  # another point reached the floor: landed (the rest takes over)
            touched = int(np.argmin(z))
            break
        up[j] = nd
        height[j] = float((cog[j] - W[j, pivots[0]]) @ nd)
        prev, t_prev = cur, j * dt
        j += 1
    if j == k:
        return None
    return Fall(start, k, j, pivots[0], abs(phi), abs(omega), end, tuple(pivots), touched)


def _rk4(f, phi: float, omega: float, n: int, h: float) -> tuple[float, float]:
    """n RK4 steps of h on phi'' = f(s, phi), s the share of the way through the n steps."""
    for i in range(n):
        s0, sm, s1 = i / n, (i + 0.5) / n, (i + 1) / n
        k1v, k1x = f(s0, phi), omega
        k2v, k2x = f(sm, phi + 0.5 * h * k1x), omega + 0.5 * h * k1v
        k3v, k3x = f(sm, phi + 0.5 * h * k2x), omega + 0.5 * h * k2v
        k4v, k4x = f(s1, phi + h * k3x), omega + h * k3v
        phi += h * (k1x + 2 * k2x + 2 * k3x + k4x) / 6
        omega += h * (k1v + 2 * k2v + 2 * k3v + k4v) / 6
    return phi, omega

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
from dataclasses import dataclass
from typing import Any

import numpy as np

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


@dataclass(frozen=True)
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


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class _PairState:
    """A support pair (a behind, b ahead) carried to some samples: floor angle, CoG height, the
    CoG's foot along a -> b as a fraction of their distance, and the lowest other point."""

    gamma: np.ndarray
    height: np.ndarray
    foot: np.ndarray
    low: np.ndarray  # m, height of the lowest other contact point above the line


def _pair_state(frames: PlanarBody, cog: np.ndarray, a, b, rows: np.ndarray, tan_slope: float) -> _PairState:
    """The support pair(s) a -> b (material identities, scalars or (R,)) carried to ``rows`` (R,)."""
    R = rows.size
    if R == 1 and np.ndim(a) == 0 and np.ndim(b) == 0:
        return _pair_state_at(frames, cog, int(a), int(b), int(rows[0]), tan_slope)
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


def _pair_state_at(frames: PlanarBody, cog: np.ndarray, a: int, b: int, t: int, tan_slope: float) -> _PairState:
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
    return _PairState(np.array([g]), np.array([hg]), np.array([(xg - hg * tan_slope) / length]), np.array([z.min()]))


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
                  slope: float = 0.0, block: int = 16) -> Rocking:
    """The rest a planar body really follows: the quasi-static rest ``qs`` where it is the body's
    current support pair, the current pair carried on while it stays valid (a body resting in one
    equilibrium does not jump to another that happens to exist), a continuous hand-over where a
    new point touches, and a fall where the CoG's foot leaves the pair (module notes).

    gravity: (2,) m/s^2 in the floor frame (X along the heading, Z up); inertia_yy: (N,) kg m^2
    each link's own moment of inertia about its pitch axis. Only the quasi-static rest's changes
    of support are examined (all at once), and only where the body's pair differs from it is the
    body followed sample by sample.
    """
    T = frames.samples
    gamma, height = qs.gamma.copy(), qs.height.copy()
    a, b = qs.a.copy(), qs.b.copy()
    boundary = np.zeros(T, dtype=bool)
    falling = np.zeros(T, dtype=bool)
    falls: list[Fall] = []
    if T < 2:
        return Rocking(gamma, height, boundary, falling, falls, a, b)
    cog = frames.cog
    tan_slope = math.tan(slope)
    M = float(frames.frames.masses.sum())
    changes = np.flatnonzero((qs.a[1:] != qs.a[:-1]) | (qs.b[1:] != qs.b[:-1])) + 1
    # the previous quasi-static pair carried to every change, all at once
    pre = _pair_state(frames, cog, qs.a[changes - 1], qs.b[changes - 1], changes, tan_slope)
    pre_ok = _valid(pre)
    at_change = {int(k): i for i, k in enumerate(changes)}

    def qpair(k: int) -> tuple[int, int]:
        return int(qs.a[k]), int(qs.b[k])

    def write(rows: np.ndarray, pair: tuple[int, int], st: _PairState) -> None:
        gamma[rows], height[rows], a[rows], b[rows] = st.gamma, st.height, pair[0], pair[1]

    cur = qpair(0)
    t = 1  # the body follows ``cur`` up to t - 1
    ci = 0
    carried = 0  # samples the current carry has gone one at a time
    while t < T:
        if cur == qpair(t):  # following the quasi-static rest: jump to its next change
            carried = 0
            while ci < changes.size and changes[ci] <= t:
                ci += 1
            if ci >= changes.size:
                break
            t = int(changes[ci])
            continue
        # the body's pair is not the quasi-static one at t: is it still valid there?
        i = at_change.get(t)
        if i is not None and cur == qpair(t - 1):
            st = _take(pre, slice(i, i + 1))
            ok = bool(pre_ok[i])
        else:
            st = _pair_state(frames, cog, cur[0], cur[1], np.array([t]), tan_slope)
            ok = bool(_valid(st)[0])
        if ok:  # carry it while valid (or until the quasi-static rest comes back to it)
            # valid at t, and not the quasi-static pair there: the first sample is kept as found
            # (most carries end within a sample or two: no block of them at first)
            gamma[t], height[t], a[t], b[t] = st.gamma[0], st.height[0], cur[0], cur[1]
            carried += 1
            if carried <= 2:
                t += 1
                continue
            stop = t + 1
            while stop < T:
                rows = np.arange(stop, min(T, stop + block))
                bs = _pair_state(frames, cog, cur[0], cur[1], rows, tan_slope)
                keep = _valid(bs) & ~((qs.a[rows] == cur[0]) & (qs.b[rows] == cur[1]))
                n = int(np.argmin(keep)) if not keep.all() else rows.size
                if n:
                    write(rows[:n], cur, _take(bs, slice(0, n)))
                stop += n
                if n < rows.size:
                    break
            t = stop
            continue
        carried = 0
        # the body's pair fails at t: a new point touches (hand-over) or the CoG leaves (fall)
        foot = float(st.foot[0])
        if -_FOOT_TOL <= foot <= 1 + _FOOT_TOL:
            new = qpair(t) if abs(float(_wrap(gamma[t] - st.gamma[0]))) < 0.02 else \
                _bridge_at(frames, cog, float(st.gamma[0]), t, tan_slope)
            boundary[t] = True
            if new != qpair(t):
                write(np.array([t]), new, _pair_state(frames, cog, new[0], new[1], np.array([t]), tan_slope))
            cur = new
            t += 1
            continue
        pivot = cur[0] if foot < 0 else cur[1]
        fall, landed_pair = _fall(frames, cur, pivot, t, M, float(gravity[0]), float(gravity[1]),
                                  inertia_yy, dt, gamma, height, tan_slope)
        if fall.landed == fall.first:  # it lands at once: no fall, the next rest at once
            boundary[t] = True
            cur = qpair(t)
            t += 1
            continue
        falls.append(fall)
        falling[fall.first:fall.landed] = True
        a[fall.first:fall.landed], b[fall.first:fall.landed] = pivot, pivot
        j = fall.landed
        if j >= T:
            break
        boundary[j] = True
        cur = qpair(j)
        if landed_pair is not None and landed_pair != cur:
            # where it landed, if that is a rest (else the rest the shape has by then)
            st = _pair_state(frames, cog, landed_pair[0], landed_pair[1], np.array([j]), tan_slope)
            if _valid(st)[0]:
                cur = landed_pair
                write(np.array([j]), cur, st)
        t = j + 1
    return Rocking(gamma, height, boundary, falling, falls, a, b)


def _take(st: _PairState, sel) -> _PairState:
    return _PairState(st.gamma[sel], st.height[sel], st.foot[sel], st.low[sel])


def _fall(frames: PlanarBody, old: tuple[int, int], pivot: int, k: int, M: float, g_along: float, g_up: float,
          inertia_yy: np.ndarray, dt: float, gamma: np.ndarray, height: np.ndarray,
          tan_slope: float, block: int = 16) -> tuple[Fall, tuple[int, int] | None]:
    """Simulate the fall of a body whose support pair ``old`` fails at sample k because the CoG's
    foot passed over ``pivot``; write the falling poses into ``gamma``/``height`` (samples k ..
    landed - 1). Returns the fall and the pair it landed on (None: it had not landed).

    The body pivots about a material corner; when another corner reaches the floor and the CoG
    is beyond it, the body rolls on over that one (a box tipping over its edge); when the CoG is
    between the two, it has landed. The geometry of a block of samples is taken at once, the
    rotation integrated through it, then the block checked for a landing at once.
    """
    T = frames.samples
    ia, ib = old
    Isum = float(inertia_yy.sum())
    masses = frames.frames.masses

    Cx, Cz = frames.cornerT_x, frames.cornerT_z

    def geometry(rows: np.ndarray, pv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(carried floor angle (R,), CoG - pivot (R, 2), inertia about the pivot (R,)) at ``rows``
        (consecutive samples: slices)."""
        span = slice(int(rows[0]), int(rows[-1]) + 1)
        xa, za = Cx[ia, span], Cz[ia, span]
        xb, zb = Cx[ib, span], Cz[ib, span]
        px, pz = Cx[pv, span], Cz[pv, span]
        dx, dz = frames.cx[span] - px[:, None], frames.cz[span] - pz[:, None]
        r = np.stack([frames.gx[span] - px, frames.gz[span] - pz], axis=1)
        return np.arctan2(zb - za, xb - xa), r, (dx * dx + dz * dz) @ masses + Isum

    def accel(g: float, r0: float, r1: float, Ip: float) -> float:
        """Angular acceleration about +y of the body pivoting with the floor at angle g:
        (r x M g)_y / I_p, r = CoG - pivot in the floor frame (X along, Z up)."""
        c, s = math.cos(g), math.sin(g)
        X, Z = r0 * c + r1 * s, -r0 * s + r1 * c
        return M * (Z * g_along - X * g_up) / Ip

    # the fall turns the floor angle (body frame) the way the CoG went: + when over the ahead end
    sign = 1.0 if pivot == ib else -1.0
    # the start: where the CoG's offset past the pivot (carried frame) crosses zero
    last = min(T, k + max(1, int(math.ceil(LONGEST_FALL / dt))))
    # samples k - 1, k and the first block's at once
    g_, r_, I_ = geometry(np.arange(k - 1, min(last, k + block)), pivot)
    g2, r2, I2 = g_[:2], r_[:2], I_[:2]
    ahead: tuple[np.ndarray, np.ndarray, np.ndarray] | None = (g_[1:], r_[1:], I_[1:])
    l0 = accel(g2[0], r2[0, 0], r2[0, 1], I2[0])
    l1 = accel(g2[1], r2[1, 0], r2[1, 1], I2[1])
    frac = float(np.clip(l0 / (l0 - l1), 0.0, 1.0)) if l0 * l1 < 0 else 0.0
    start = (k - 1 + frac) * dt
    phi, omega = 0.0, 0.0
    prev = (g2[0] + frac * (g2[1] - g2[0]), r2[0] + frac * (r2[1] - r2[0]), I2[0] + frac * (I2[1] - I2[0]))
    t_prev = start
    landed_on = None
    j = k
    while j < last and landed_on is None:
        rows = np.arange(j, min(last, j + block))
        if ahead is not None:  # the first block (j = k): found with the start
            (gc, rc, Ic), ahead = ahead, None
        else:
            gc, rc, Ic = geometry(rows, pivot)
        gl, rl, il = gc.tolist(), rc.tolist(), Ic.tolist()  # Python floats: the loop below is scalar
        state = []
        back = False
        for m in range(rows.size):
            span = int(rows[m]) * dt - t_prev
            n = max(1, int(math.ceil(span / SUBSTEP - 1e-6)))
            h = span / n
            g0, g1 = float(prev[0]), gl[m]
            x0, x1, z0, z1 = float(prev[1][0]), rl[m][0], float(prev[1][1]), rl[m][1]
            i0, i1 = float(prev[2]), il[m]
            dg, dx, dz, di = g1 - g0, x1 - x0, z1 - z0, i1 - i0
            cos, sin = math.cos, math.sin

            for i in range(n):  # RK4 on (phi, omega); ``accel`` written out, the geometry
                # interpolated across the sample
                s0, sm, s1 = i / n, (i + 0.5) / n, (i + 1) / n
                ga, ra0, ra1, Ia = g0 + s0 * dg, x0 + s0 * dx, z0 + s0 * dz, i0 + s0 * di
                gm, rm0, rm1, Im = g0 + sm * dg, x0 + sm * dx, z0 + sm * dz, i0 + sm * di
                gb, rb0, rb1, Ib = g0 + s1 * dg, x0 + s1 * dx, z0 + s1 * dz, i0 + s1 * di
                c, s = cos(ga + phi), sin(ga + phi)
                k1v, k1x = M * ((-ra0 * s + ra1 * c) * g_along - (ra0 * c + ra1 * s) * g_up) / Ia, omega
                p = phi + 0.5 * h * k1x
                c, s = cos(gm + p), sin(gm + p)
                k2v, k2x = M * ((-rm0 * s + rm1 * c) * g_along - (rm0 * c + rm1 * s) * g_up) / Im, omega + 0.5 * h * k1v
                p = phi + 0.5 * h * k2x
                c, s = cos(gm + p), sin(gm + p)
                k3v, k3x = M * ((-rm0 * s + rm1 * c) * g_along - (rm0 * c + rm1 * s) * g_up) / Im, omega + 0.5 * h * k2v
                p = phi + h * k3x
                c, s = cos(gb + p), sin(gb + p)
                k4v, k4x = M * ((-rb0 * s + rb1 * c) * g_along - (rb0 * c + rb1 * s) * g_up) / Ib, omega + h * k3v
                phi += h * (k1x + 2 * k2x + 2 * k3x + k4x) / 6
                omega += h * (k1v + 2 * k2v + 2 * k3v + k4v) / 6
            prev, t_prev = (gl[m], rl[m], il[m]), int(rows[m]) * dt
            if sign * phi < 0:
                back = True
                break
            state.append((phi, omega, prev, t_prev))
        n = len(state)
        if n:
            sub = rows[:n]
            gd = gc[:n] + np.array([st[0] for st in state])
            c, s = np.cos(gd), np.sin(gd)
            px, pz = Cx[pivot, sub[0]:sub[-1] + 1], Cz[pivot, sub[0]:sub[-1] + 1]
            z = frames.heights(gd, slice(sub[0], sub[-1] + 1), px, pz)  # row = material identity
            z[pivot] = np.inf
            hit = z.min(axis=0) < -_LAND_TOL
            f = int(np.argmax(hit)) if hit.any() else n
            gamma[sub[:f]] = gd[:f]
            height[sub[:f]] = -rc[:f, 0] * s[:f] + rc[:f, 1] * c[:f]
            if f < n:
                # a corner reached the floor at sample sub[f]: roll on over it, or landed
                phi, omega, prev, t_prev = state[f]
                row, g, cf, sf = int(sub[f]), float(gd[f]), float(c[f]), float(s[f])
                zz, P = z[:, f].copy(), np.array([px[f], pz[f]])
                rg = rc[f]
                cxr, czr = frames.corners_at(row)
                while zz.min() < -_LAND_TOL:
                    i = int(np.argmin(zz))
                    xc = (cxr[i] - P[0]) * cf + (czr[i] - P[1]) * sf
                    xg = rg[0] * cf + rg[1] * sf - (-rg[0] * sf + rg[1] * cf) * tan_slope
                    if not (xc * xg > 0 and abs(xg) > abs(xc)):
                        landed_on = (pivot, i) if xc > 0 else (i, pivot)
                        break
                    pivot = i  # the CoG is beyond it
                    P = np.array([cxr[i], czr[i]])
                    zz = (czr - P[1]) * cf - (cxr - P[0]) * sf
                    zz[pivot] = np.inf
                    gnew, rnew, Inew = geometry(np.array([row]), pivot)
                    rg = rnew[0]
                    prev = (gnew[0], rnew[0], Inew[0])
                if landed_on is not None:
                    j = row
                    break
                gamma[row] = g
                height[row] = -rg[0] * sf + rg[1] * cf
                j = row + 1
                continue
        if back:
            landed_on = old
            j = int(rows[n])
            break
        j = int(rows[-1]) + 1
    return Fall(start, k, j, pivot, abs(phi), abs(omega)), landed_on


# ------------------------------------------------------------------------------ spatial bodies


@dataclass(frozen=True)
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
    from gaitc.dynamics.contact import _roll_to_rest, carried_normal, rest_run

    T = frames.samples
    up = rest.up.copy()
    height = rest.height.copy()
    boundary = np.zeros(T, dtype=bool)
    falling = np.zeros(T, dtype=bool)
    falls: list[Fall] = []
    if T < 2:
        return SpatialRocking(up, height, boundary, falling, falls, _support_table(rest.sets, rest.which))
    cog = frames.cog
    down = -rest.up  # the rest, re-rolled after every landing from where the fall put the body
    which = rest.which.copy()
    sets = list(rest.sets)
    g_n = abs(float(gravity[2]))
    M = float(frames.masses.sum())
    W = np.stack([points.x, points.y, points.z], axis=-1)
    Wc = W - cog[:, None, :]
    pivots: list[tuple[int, int, int]] = []
    k = 1
    while k < T:
        nxt = np.flatnonzero(which[k:] != which[k - 1:-1])
        if nxt.size == 0:
            break
        k += int(nxt[0])
        old = sets[which[k - 1]]
        n_c = carried_normal(points, cog, np.array([k]), old, -down[k - 1])[0]
        if float(_angle(n_c, -down[k])) <= TIP_ANGLE:
            boundary[k] = True
            k += 1
            continue
        fall = _fall_spatial(frames, points, W, old, sets[which[k]], -down[k - 1], -down[k], k, M, g_n, inertia,
                             dt, up, height)
        if fall is None:
            boundary[k] = True
            k += 1
            continue
        j = _record(fall, falls, falling, boundary, pivots)
        assert fall.normal is not None  # a spatial fall gives its landing normal
        resume: np.ndarray = fall.normal  # where the rest goes on from
        while j < T and fall.touched >= 0:
            assert fall.normal is not None
            # landed on the pivot and the point that touched: if the CoG's foot is outside that
            # support too, the body falls on over it (from rest: the landing stops it)
            z = (W[j] - W[j, fall.pivots[0]]) @ fall.normal
            land = np.union1d(np.array(fall.pivots), np.flatnonzero(z < -_LAND_TOL))
            n_l = carried_normal(points, cog, np.array([j]), land, fall.normal)[0]
            resume = n_l
            if not _pivot(Wc[j], land, n_l):
                break
            d_roll, S_roll = _roll_to_rest(Wc[j], -fall.normal)
            again = _fall_spatial(frames, points, W, land, S_roll, fall.normal, -d_roll, j, M, g_n, inertia,
                                  dt, up, height)
            if again is None:
                break
            fall = again
            assert fall.normal is not None
            resume = fall.normal
            j = _record(fall, falls, falling, boundary, pivots)
            boundary[fall.first] = True  # the landing it falls on from
        if j < T:
            boundary[j] = True
            # the body lies where the fall left it: the rest goes on from there, not from a rest
            # found before the fall (its shape has changed meanwhile)
            stop = rest_run(Wc, j, -resume, down, which, sets, rejoin=True)
            up[j:stop] = -down[j:stop]
            height[j:stop] = np.einsum("tpi,ti->tp", Wc[j:stop], down[j:stop]).max(axis=1)
        k = j + 1
    supports = _support_table(sets, which)
    for first, landed, pivot in pivots:
        supports[first:landed] = -1
        supports[first:landed, 0] = pivot
    return SpatialRocking(up, height, boundary, falling, falls, supports)


def _record(fall: Fall, falls: list[Fall], falling: np.ndarray, boundary: np.ndarray,
            pivots: list[tuple[int, int, int]]) -> int:
    falls.append(fall)
    falling[fall.first:fall.landed] = True
    boundary[fall.first:fall.landed] = False
    pivots.append((fall.first, fall.landed, fall.pivot))
    return fall.landed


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


def _fall_spatial(frames: Frames, points, W: np.ndarray, old: np.ndarray, new: np.ndarray, up0: np.ndarray,
                  up1: np.ndarray, k: int, M: float, g_n: float, inertia: np.ndarray, dt: float, up: np.ndarray,
                  height: np.ndarray) -> Fall | None:
    """Simulate the fall the spatial rest's jump between samples k-1 and k stands for; writes
    ``up``/``height`` (samples k .. landed - 1).

    The body pivots about the edge or corner of the old polygon that its CoG's foot has crossed
    (where instead a point has pushed through the old floor plane, the foot still inside, about
    the supports the old and new polygons share), the floor normal turning about that axis, until
    another point reaches the floor: it has landed (``rock_spatial`` goes on from there).
    """
    from gaitc.dynamics.contact import carried_normal

    T = frames.samples
    cog = frames.cog
    n_k = carried_normal(points, cog, np.array([k]), old, up0)[0]
    axis0 = np.cross(n_k, up1)
    if np.linalg.norm(axis0) < 1e-12:
        return None
    state = {"pivots": _pivot(W[k] - cog[k], old, n_k), "hint": axis0 / np.linalg.norm(axis0)}
    if state["pivots"]:
        # the body tips over the edge or corner its CoG's foot has crossed, the CoG falling away
        piv = state["pivots"]
        r = cog[k] - W[k, piv[0]]
        hint = np.cross(r - (r @ n_k) * n_k, n_k) if len(piv) == 1 else W[k, piv[-1]] - W[k, piv[0]]
        hint -= (hint @ n_k) * n_k
        if np.linalg.norm(hint) > 1e-12:
            hint /= np.linalg.norm(hint)
            # the edge's sense: the CoG (outside it) falls away from the polygon, V decreasing
            state["hint"] = hint if float(np.cross(hint, n_k) @ r) <= 0 else -hint
    else:  # the foot is still inside: a point has pushed through; pivot on what old and new share
        shared = [int(p) for p in old if p in set(int(q) for q in new)]
        if not shared:
            centre = W[k, new].mean(axis=0)
            shared = [int(old[np.argmin(np.linalg.norm(W[k, old] - centre, axis=1))])]
        state["pivots"] = shared

    cache: dict[str, Any] = {"rows": 0, "normals": np.zeros((0, 3))}

    def reference(row: int) -> np.ndarray:
        # the old supports' plane from sample k - 1 on, computed for a block of samples at a time
        i = row - (k - 1)
        if i >= cache["rows"]:
            n = min(T - (k - 1), max(32, 2 * (i + 1)))
            cache["normals"] = carried_normal(points, cog, np.arange(k - 1, k - 1 + n), old, up0)
            cache["rows"] = n
        return cache["normals"][i]

    def geometry(row: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """(reference normal, axis, CoG - pivot, inertia about the axis) at ``row``."""
        n_c = reference(row)
        piv = state["pivots"]
        P = W[row, piv[0]]
        hint = state["hint"]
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
        Ip = float(frames.masses @ (lever * lever).sum(axis=1) + (inertia * Ru * Ru).sum())
        return n_c, u, cog[row] - P, Ip

    def accel(n_c: np.ndarray, u: np.ndarray, r: np.ndarray, Ip: float, phi: float) -> float:
        # I phi'' = -dV/dphi, V = M g (n(phi) . r): the floor normal turns about u by phi
        n = _rotate(n_c, u, phi)
        return -M * g_n * float(np.cross(u, n) @ r) / Ip

    c0, c1 = geometry(k - 1), geometry(k)
    l0, l1 = accel(*c0, 0.0), accel(*c1, 0.0)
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
        cur = geometry(j)
        span = j * dt - t_prev
        n = max(1, int(math.ceil(span / SUBSTEP - 1e-6)))
        h = span / n

        def f(s: float, ph: float, a=prev, b=cur) -> float:  # the geometry interpolated across the sample
            nc = a[0] + s * (b[0] - a[0])
            u = a[1] + s * (b[1] - a[1])
            return accel(nc / np.linalg.norm(nc), u / max(np.linalg.norm(u), 1e-300), a[2] + s * (b[2] - a[2]),
                         a[3] + s * (b[3] - a[3]), ph)

        for i in range(n):  # RK4 on (phi, omega)
            s0, sm, s1 = i / n, (i + 0.5) / n, (i + 1) / n
            k1v, k1x = f(s0, phi), omega
            k2v, k2x = f(sm, phi + 0.5 * h * k1x), omega + 0.5 * h * k1v
            k3v, k3x = f(sm, phi + 0.5 * h * k2x), omega + 0.5 * h * k2v
            k4v, k4x = f(s1, phi + h * k3x), omega + h * k3v
            phi += h * (k1x + 2 * k2x + 2 * k3x + k4x) / 6
            omega += h * (k1v + 2 * k2v + 2 * k3v + k4v) / 6
        if phi < 0:  # fell back onto the old supports
            end = cur[0]
            break
        nd = _rotate(cur[0], cur[1], phi)
        end = nd
        piv = state["pivots"]
        z = (W[j] - W[j, piv[0]]) @ nd
        z[old] = np.inf  # they lift off: the body turns over an edge or corner of their polygon
        z[piv] = np.inf
        if z.min() < -_LAND_TOL:  # another point reached the floor: landed (the rest takes over)
            touched = int(np.argmin(z))
            break
        up[j] = nd
        height[j] = float((cog[j] - W[j, piv[0]]) @ nd)
        prev, t_prev = cur, j * dt
        j += 1
    if j == k:
        return None
    return Fall(start, k, j, state["pivots"][0], abs(phi), abs(omega), end, tuple(state["pivots"]), touched)

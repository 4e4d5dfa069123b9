"""Where the body touches the floor: contact points, the quasi-static rest, and the normal forces.

Contact points
    The corners of every link's box (``Link.size``); links of zero size touch at their chain points
    (head tip, joints, tail tip), as in the chapter's model. A corner stands for a share of the
    body's length (a floor-stiffness weight): half its box's length in the plane, a quarter in
    space, so that a straight body lying flat is carried link by link, never as a beam on its two
    end points. Only the corners that can touch matter: in the plane the two corners of each
    box's face that looks most downward, in space the four.

Resting (quasi-static, rigid)
    At every instant the body lies in the pose a slow motion would reach on a rigid floor: the
    floor is a supporting plane of the convex hull of the contact points with the centre of
    gravity's foot inside the support polygon (the chapter's u, u' of eqs. 28-29 in the plane).
    A *planar* body (all joints pitch, or all yaw angles zero) lies on the lower-hull edge under
    its CoG (the bridge over the CoG's foot, by alternating tangents, vectorised over time; the
    foot is projected along gravity on a slope). A *spatial* body is rolled to rest: from the
    previous floor normal it tips about the nearest point or edge of its support polygon until
    the CoG's foot is inside; the support set is then carried forward while it stays valid, so
    the search runs only where the supports change. Where the rest jumps from one support set to
    another (the CoG's foot leaves the polygon) the body really falls over: ``gaitc.dynamics.tipping``
    replaces the jump by that fall.

Normal forces
    In ``gaitc.dynamics.normals``: the servos' yield and a compliant floor share the load where
    statics cannot (three troughs in a line, a flat face).
"""

from __future__ import annotations

import math

import numpy as np

from gaitc._record import record
from gaitc.dynamics.kinematics import Frames

#: m, how far the whole weight sinks a link-length of body into the floor (the floor's stiffness)
FLOOR_SINK = 1e-4
#: m, height tolerance for points of a support set
_HEIGHT_TOL = 1e-9
#: m, tolerance when carrying a support set forward
_CARRY_TOL = 1e-6


# =============================================================================== contact points


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Points:
    """Contact points at every instant, in some frame.

    x, y, z: (T, P) m coordinates; owner: (P,) link of each point (non-decreasing: points grouped
    by link); share: (P,) m of body length each point stands for (relative floor stiffness);
    ident: (T, P) int material identity of each point (the same corner has the same number at
    every instant), or None when the points are the same material points throughout.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    owner: np.ndarray
    share: np.ndarray
    ident: np.ndarray | None = None


def boxed(frames: Frames) -> bool:
    """True when every link has a box to touch the floor with (else chain points are used)."""
    return bool(np.all(frames.sizes[:, 0] > 0) and np.all(frames.sizes[:, 2] > 0))


def chain_shares(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner (N+1,), share (N+1,)) of the chain points of zero-size links."""
    N = len(lengths)
    share = np.zeros(N + 1)
    share[:-1] += 0.5 * lengths
    share[1:] += 0.5 * lengths
    return np.maximum(np.arange(N + 1) - 1, 0), share


# ------------------------------------------------------------------------------ planar bodies


class PlanarBody:
    """A body bent in its vertical plane, as the contact computations see it (body frame x-z),
    with every corner of every box computed once for all instants.

    Link k at pitch theta has axes ``x_k = (cos t, -sin t)``, ``z_k = (sin t, cos t)``. A floor at
    angle gamma has ``e1 = (cos g, sin g)`` and normal ``e3 = (-sin g, cos g)``; with
    ``phi = theta + gamma`` the faces +-z look down by ``-+cos phi`` and +-x by ``+-sin phi``, and
    the two lowest corners of a rectangle are always those of its most downward face. A corner's
    material identity is ``4 k + 2 [bx > 0] + [bz > 0]`` (b: its sign along the link's x and z),
    its row in ``cornerT_x``/``cornerT_z`` (C, T); zero-size links touch at their chain points
    (identity = index).
    """

    def __init__(self, frames: Frames):
        self.frames = frames
        self.samples, self.links = frames.samples, frames.links
        self.boxed = boxed(frames)
        self.cx = np.ascontiguousarray(frames.com[..., 0])
        self.cz = np.ascontiguousarray(frames.com[..., 2])
        self.px = np.ascontiguousarray(frames.p[..., 0])
        self.pz = np.ascontiguousarray(frames.p[..., 2])
        self.hx = 0.5 * frames.sizes[:, 0]
        self.hz = 0.5 * frames.sizes[:, 2]
        self.cog = frames.cog
        self.gx, self.gz = self.cog[:, 0].copy(), self.cog[:, 2].copy()
        N = self.links
        first = np.ascontiguousarray  # of a transpose: links (corners) first, time last
        if self.boxed:
            self.owner = np.repeat(np.arange(N), 2)
            self.share = np.repeat(self.hx, 2)
            # cos and sin of the links' pitch: the rotation matrices hold them (R = Rot_y(pitch))
            self.cT, self.sT = first(frames.R[..., 0, 0].T), first(frames.R[..., 0, 2].T)
            self.cxT, self.czT = first(self.cx.T), first(self.cz.T)
            c, s, cx, cz = self.cT, self.sT, self.cxT, self.czT
            hx, hz = self.hx[:, None], self.hz[:, None]
            self.cornerT_x = self._corners(cx, hx * c, hz * s)
            self.cornerT_z = self._corners(cz, -hx * s, hz * c)
        else:
            self.owner, self.share = chain_shares(frames.lengths)
            self.cornerT_x, self.cornerT_z = first(self.px.T), first(self.pz.T)
            self.cxT, self.czT = first(self.cx.T), first(self.cz.T)
        self._base = 4 * np.arange(N)

    @staticmethod
    def _corners(centre: np.ndarray, along: np.ndarray, up: np.ndarray) -> np.ndarray:
        """(4 N, T) one coordinate of every corner, row 4 k + 2 [bx > 0] + [bz > 0] (corner-major:
        operations over time run along contiguous rows), from the link centres' and the
        half-axes' components (N, T) each: ``centre + bx along + bz up``."""
        N, T = centre.shape
        out = np.empty((N, 4, T))
        back, front = centre - along, centre + along
        np.subtract(back, up, out=out[:, 0])
        np.add(back, up, out=out[:, 1])
        np.subtract(front, up, out=out[:, 2])
        np.add(front, up, out=out[:, 3])
        return out.reshape(4 * N, T)

    def low_corners(self, gamma: np.ndarray, rows: np.ndarray | slice = slice(None)):
        """The contact points for floor angle(s) ``gamma`` (R,) at samples ``rows``, points first:
        (x, z, ident), each (P, R) (body frame): the two corners of each box's most downward face
        (rows 2 k, 2 k + 1 for link k) and their material identities, or the chain points (ident
        None: identity = row)."""
        if not self.boxed:
            return self.cornerT_x[:, rows], self.cornerT_z[:, rows], None
        c, s = self.cT[:, rows], self.sT[:, rows]
        cg, sg = np.cos(gamma), np.sin(gamma)
        cp = c * cg - s * sg  # cos(theta + gamma)
        sp = s * cg + c * sg
        zface = np.abs(cp) >= np.abs(sp)
        # the face's fixed corner bit (-z face down when cos phi > 0, +x face when sin phi > 0)
        # and the weight of the bit that runs over its two corners
        fixed = np.where(zface, cp <= 0, 2 * (sp > 0)) + self._base[:, None]
        N, R = c.shape
        ident = np.empty((N, 2, R), dtype=np.int64)
        ident[:, 0] = fixed
        ident[:, 1] = fixed + np.where(zface, 2, 1)
        points = ident.reshape(2 * N, R)
        x, z = self.point(points, np.arange(self.samples)[rows])
        return x, z, points

    def point(self, ident: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body-frame (x, z) of material points ``ident`` at samples ``rows`` (broadcast together)."""
        at = ident * self.samples + np.asarray(rows)
        return np.take(self.cornerT_x, at), np.take(self.cornerT_z, at)

    def corners_at(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        """(C,) each: every corner's body-frame x and z at sample t (index = material identity)."""
        return self.cornerT_x[:, t], self.cornerT_z[:, t]

    def heights(self, gamma: np.ndarray, rows: np.ndarray | slice, x0: np.ndarray, z0: np.ndarray) -> np.ndarray:
        """(C, R) m: every corner's height above the line at floor angle ``gamma`` (R,) through
        the body-frame point (x0, z0) (R,) at samples ``rows``; row = material identity. The
        lowest corner of a box is always one of its downward face's, so minima over all corners
        are those over ``points``."""
        c, s = np.cos(gamma), np.sin(gamma)
        out = self.cornerT_z[:, rows] * c
        out -= self.cornerT_x[:, rows] * s
        out -= z0 * c - x0 * s
        return out

    def lowest(self, gamma: np.ndarray, rows: np.ndarray | slice, x0: np.ndarray, z0: np.ndarray) -> np.ndarray:
        """(R,) ``heights(...).min(axis=0)``: the offset subtracted after the minimum (rounding is
        monotone, so the same numbers), one pass over the corners fewer."""
        c, s = np.cos(gamma), np.sin(gamma)
        out = self.cornerT_z[:, rows] * c
        out -= self.cornerT_x[:, rows] * s
        return out.min(axis=0) - (z0 * c - x0 * s)


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class PlanarRest:
    """The rigid rest of a planar body: floor angle, CoG height and the two bridge supports.

    gamma:  (T,) rad, the floor's direction in the body's x-z plane, ``e1 = (cos, 0, sin)``
    height: (T,) m, the CoG's height above the floor
    a, b:   (T,) material identities of the supports behind and ahead of the CoG's foot
    """

    gamma: np.ndarray
    height: np.ndarray
    a: np.ndarray
    b: np.ndarray


def _bridge(x: np.ndarray, z: np.ndarray, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices (a, b), (R,) each, of the lower-hull edge over abscissa ``xs`` (R,) of points
    (P, R) (points first).

    a is left of (or at) xs, b right of it; every point lies on or above the line a-b.
    Alternating tangents: the lowest tangent from a to the right set, then from b to the left set.
    """
    R = x.shape[1]
    cols = np.arange(R)
    lo, hi = x.min(axis=0), x.max(axis=0)
    span = np.maximum(hi - lo, 1e-12)
    xs = np.clip(xs, lo + 1e-9 * span, hi - 1e-9 * span)
    left = x <= xs
    right = ~left
    a = np.where(left, z, np.inf).argmin(axis=0)
    b = np.zeros(R, dtype=int)
    # the columns whose a changed (b and the next a follow from a: the others are settled)
    todo, xt, zt, lt, rt, at = cols, x, z, left, right, a
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(2 * x.shape[0] + 2):
            c = np.arange(todo.size)
            xa, za = xt[at, c], zt[at, c]
            slope = (zt - za) / (xt - xa)
            slope[lt] = np.inf
            bt = slope.argmin(axis=0)
            b[todo] = bt
            xb, zb = xt[bt, c], zt[bt, c]
            slope = (zb - zt) / (xb - xt)
            slope[rt] = -np.inf
            a_new = slope.argmax(axis=0)
            moved = a_new != at
            if not moved.any():
                break
            a[todo] = a_new
            todo, at = todo[moved], a_new[moved]
            xt, zt, lt, rt = x[:, todo], z[:, todo], left[:, todo], right[:, todo]
    return a, b


def rest_planar(body: PlanarBody, slope: float = 0.0) -> PlanarRest:
    """The rigid rest of a planar body at every instant (see the module notes).

    The first floor guess is the chord (tail tip -> head tip); the bridge under the CoG's foot
    (projected along gravity) is found in that frame, made the floor, and re-checked in its own
    frame (with the corners that look down there) until the foot lies over it.
    """
    T = body.samples
    rows = np.arange(T)
    gx, gz = body.gx, body.gz
    gamma = np.arctan2(body.pz[:, 0] - body.pz[:, -1], body.px[:, 0] - body.px[:, -1])  # the chord
    tan_slope = math.tan(slope)
    ida = np.zeros(T, dtype=np.int64)
    idb = np.zeros(T, dtype=np.int64)
    height = np.zeros(T)
    todo = rows
    foot = np.zeros(T)
    for it in range(12):
        sel = slice(None) if todo.size == T else todo
        cx, cz, ident = body.low_corners(gamma[sel], sel)  # (P, R), points first
        px, pz = cx - gx[sel], cz - gz[sel]
        c, s = np.cos(gamma[todo]), np.sin(gamma[todo])
        x = px * c
        x += pz * s
        z = pz * c
        z -= px * s  # -px s + pz c
        a_t, b_t = _bridge(x, z, z.min(axis=0) * tan_slope if it == 0 else foot[todo])
        r = np.arange(len(todo))
        ax_, az_, bx_, bz_ = px[a_t, r], pz[a_t, r], px[b_t, r], pz[b_t, r]
        g = np.arctan2(bz_ - az_, bx_ - ax_)
        cg, sg = np.cos(g), np.sin(g)
        h = ax_ * sg - az_ * cg
        xa, xb = ax_ * cg + az_ * sg, bx_ * cg + bz_ * sg
        f = -h * tan_slope
        # the new frame: the foot over the edge, and no corner (those looking down there) below it
        gamma[todo], height[todo], foot[todo] = g, h, f
        if ident is not None:
            ida[todo], idb[todo] = ident[a_t, r], ident[b_t, r]
        else:
            ida[todo], idb[todo] = a_t, b_t
        span = 1e-12 * (np.abs(xa) + np.abs(xb)) + 1e-12
        ok = (xa <= f + span) & (xb >= f - span)
        if ident is not None:
            ok &= body.lowest(g, sel, gx[sel], gz[sel]) + h >= -1e-9
        todo = todo[~ok]
        if todo.size == 0:
            break
    return PlanarRest(gamma, height, ida, idb)


# ------------------------------------------------------------------------------ spatial bodies


def spatial_points(frames: Frames) -> Points:
    """Every box corner (or chain point) in the body frame; identity = index."""
    N = frames.links
    if boxed(frames):
        pts = frames.box_corners().reshape(frames.samples, 8 * N, 3)
        owner = np.repeat(np.arange(N), 8)
        share = np.repeat(frames.sizes[:, 0] / 4.0, 8)
    else:
        pts = frames.p
        owner, share = chain_shares(frames.lengths)
    return Points(pts[..., 0], pts[..., 1], pts[..., 2], owner, share, None)


def spatial_low_corners(frames: Frames, up: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For a floor with upward normal ``up`` (T, 3) (body frame): the four corners of each box's
    most downward face. Returns (index (T, 4 N) into the 8 N box corners, owner (4 N,), share)."""
    T, N = frames.samples, frames.links
    d = np.einsum("tkij,ti->tkj", frames.R, up)  # the floor normal in each link's frame
    axis = np.abs(d).argmax(axis=2)  # (T, N): the link axis most nearly vertical
    bit = (np.take_along_axis(d, axis[..., None], axis=2)[..., 0] < 0).astype(int)  # face at + or -
    shift = 2 - axis  # corner index bit of that axis: 4 b_x + 2 b_y + b_z
    free = np.array([[1, 2], [0, 2], [0, 1]])[axis]  # (T, N, 2) the other two axes
    out = np.zeros((T, N, 4), dtype=np.int64)
    for c, (u, v) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
        out[..., c] = (bit << shift) | (u << (2 - free[..., 0])) | (v << (2 - free[..., 1]))
    out += 8 * np.arange(N)[None, :, None]
    owner = np.repeat(np.arange(N), 4)
    share = np.repeat(frames.sizes[:, 0] / 4.0, 4)
    return out.reshape(T, 4 * N), owner, share


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class SpatialRest:
    """The rigid rest of a spatial body.

    up:     (T, 3) the floor's upward normal in the body frame
    height: (T,) m, the CoG's height above the floor
    sets:   the support polygons found (ccw hull vertex indices into ``spatial_points``)
    which:  (T,) int, the support polygon in use at each instant (index into ``sets``)
    """

    up: np.ndarray
    height: np.ndarray
    sets: list[np.ndarray]
    which: np.ndarray


def _basis(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing ``d`` to an orthonormal basis."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = np.cross(d, helper)
    b1 /= np.linalg.norm(b1)
    return b1, np.cross(d, b1)


def _hull2d(pts: np.ndarray) -> np.ndarray:
    """Indices of the convex hull of 2-D points, counter-clockwise (collinear: the two ends)."""
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    if len(order) <= 2:
        return order
    span = float(np.ptp(pts, axis=0).max()) if len(pts) else 0.0
    eps = 1e-10 * span * span  # area below which three points count as collinear

    def half(seq: np.ndarray) -> list[int]:
        out: list[int] = []
        for i in seq:
            while len(out) >= 2:
                o, a = pts[out[-2]], pts[out[-1]]
                cross = (a[0] - o[0]) * (pts[i][1] - o[1]) - (a[1] - o[1]) * (pts[i][0] - o[0])
                if cross > eps:
                    break
                out.pop()
            out.append(int(i))
        return out

    lower, upper = half(order), half(order[::-1])
    hull = lower[:-1] + upper[:-1]
    return np.array(hull if hull else [order[0], order[-1]], dtype=int)


def _closest_on_polygon(poly: np.ndarray) -> tuple[np.ndarray, list[int], bool]:
    """Closest point of a convex polygon (k, 2) (ccw, k >= 1) to the origin.

    Returns (point, feature vertex positions in ``poly``, origin inside).
    """
    k = len(poly)
    if k == 1:
        return poly[0], [0], bool(np.linalg.norm(poly[0]) < _CARRY_TOL)
    if k >= 3:
        e = np.roll(poly, -1, axis=0) - poly
        cross = e[:, 0] * (-poly[:, 1]) - e[:, 1] * (-poly[:, 0])
        scale = np.linalg.norm(e, axis=1)
        if np.all(cross >= -1e-12 * scale):
            return np.zeros(2), list(range(k)), True
    best: np.ndarray | None = None
    feat, best_d = [0], np.inf
    edges = range(k) if k >= 3 else range(1)
    for i in edges:
        a, b = poly[i], poly[(i + 1) % k]
        ab = b - a
        t = float(np.clip(-(a @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0))
        q = a + t * ab
        dist = float(np.linalg.norm(q))
        if dist < best_d - 1e-15:
            best, best_d = q, dist
            feat = [i] if t <= 1e-12 else [(i + 1) % k] if t >= 1 - 1e-12 else [i, (i + 1) % k]
    inside = k == 2 and best_d < _CARRY_TOL
    assert best is not None  # every polygon has a closest point
    return best, feat, inside


def _roll_to_rest(W: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roll a body with contact points ``W`` (P, 3) relative to its CoG from down-direction ``d``.

    Steepest descent of h(d) = max_i W_i . d over the unit sphere: tip about the point of the
    support polygon nearest the CoG's foot until a new point touches, until the foot is inside.
    Returns the resting down-direction and the support set (indices into W).
    """
    d, S, _ = _roll(W, d)
    return d, S


def _roll(W: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """``_roll_to_rest`` and the sense of its last tip: the unit vector the down-direction was
    turning toward as the body came to rest (None: it was at rest where it was put)."""
    d = d / np.linalg.norm(d)
    toward = None
    S = np.array([int(np.argmax(W @ d))])
    for _ in range(4 * len(W) + 8):
        e = W @ d
        S = np.flatnonzero(e >= e.max() - _HEIGHT_TOL)
        b1, b2 = _basis(d)
        w2 = np.stack([W[S] @ b1, W[S] @ b2], axis=1)
        hull = _hull2d(w2)
        q, feat, inside = _closest_on_polygon(w2[hull])
        if inside:
            break
        qn = float(np.linalg.norm(q))
        if qn < 1e-15:
            break
        dirn = -(q[0] * b1 + q[1] * b2) / qn  # the CoG falls this way: d(phi) = cos d + sin dirn
        a = S[hull[feat[0]]]
        A = (W - W[a]) @ d
        B = (W - W[a]) @ dirn
        cand = 1e-12 * max(1.0, float(np.abs(B).max())) < B
        if not cand.any():
            break
        phi = np.arctan2(-A[cand], B[cand]).min()
        d_old = d
        d = math.cos(phi) * d + math.sin(phi) * dirn
        d /= np.linalg.norm(d)
        toward = -math.sin(phi) * d_old + math.cos(phi) * dirn  # d's direction of travel at the end
    return d, S, toward


def first_lies(points: Points, cog: np.ndarray, turns: int = 8, steps: int = 1440) -> list[np.ndarray | None]:
    """The lies a body put down from straight above in its first pose can come to rest in: None
    for the rest ``rest_spatial`` finds from there, then the floor normals (body frame) of the rests
    beyond it along the same roll that its fall can reach.

    A first pose that cannot lie as it is put down (an arch on its ends) falls; the rest ends the
    fall at rest, but the fall has released M g (h0 - h), h0 the CoG's height as put down. Rolling
    on the same way (the floor normal turning on along the great circle it was turning along), the
    CoG's height is the body's support function max_i W_i . d; with no loss at the landings the
    body rolls on over the first hump of it wherever that is below h0, and falls to the next rest.
    Which of them a real fall ends in is set by its landings' losses, so a safety check takes the
    worse (``estimator.outcome``). A first pose that lies as put down has one lie. cog: (T, 3);
    only the first sample is read."""
    W = np.stack([points.x[0], points.y[0], points.z[0]], axis=-1) - cog[0]
    d0 = np.array([0.0, 0.0, -1.0])
    h0 = float((W @ d0).max())
    d, _, toward = _roll(W, d0)
    lies: list[np.ndarray | None] = [None]
    seen = [d]
    theta = np.linspace(0.0, math.pi, steps + 1)[1:]
    for _ in range(turns):
        if toward is None or h0 - float((W @ d).max()) <= _HEIGHT_TOL:
            break
        t = toward - (toward @ d) * d
        t /= max(float(np.linalg.norm(t)), 1e-300)
        path = np.cos(theta)[:, None] * d + np.sin(theta)[:, None] * t  # rolling on the same way
        h = (path @ W.T).max(axis=1)
        falling = np.flatnonzero(np.diff(h) < -_HEIGHT_TOL)
        if falling.size == 0:
            break
        crest = int(falling[0])  # the first hump's top
        if h[crest] >= h0 - _HEIGHT_TOL:
            break  # the released energy does not carry the CoG over it
        d, _, toward = _roll(W, path[crest + 1])
        if any(float(np.abs(d - q).max()) <= 1e-6 for q in seen):
            break
        seen.append(d)
        lies.append(-d)
    return lies



def _carry(W: np.ndarray, d0: np.ndarray, support: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Carry a support polygon forward over a block of instants.

    W: (B, P, 3) contact points relative to the CoG; d0: (3,) the down-direction where the
    support set was found; support: ccw hull indices (>= 1) of the support polygon.
    Returns the down-directions (B, 3) the same supports give and a (B,) bool: still valid.
    """
    B = W.shape[0]
    S = W[:, support]  # (B, k, 3)
    k = len(support)
    if k >= 3:
        # a wide triangle of the polygon at the event: a vertex, the one farthest from it, and the
        # one farthest from the line through both
        P0 = S[0]
        i = 0
        j = int(np.argmax(np.linalg.norm(P0 - P0[i], axis=1)))
        axis = P0[j] - P0[i]
        off = np.linalg.norm(np.cross(P0 - P0[i], axis), axis=1)
        m = int(np.argmax(off))
        span = float(np.linalg.norm(axis))
        if off[m] <= 1e-8 * span * span:  # a degenerate polygon: carry its two ends as an edge
            return _carry(W, d0, support[[i, j]])
        tri = (i, j, m)
        n = np.cross(S[:, tri[1]] - S[:, tri[0]], S[:, tri[2]] - S[:, tri[0]])
        size = np.linalg.norm(n, axis=1, keepdims=True)
        flat = size[:, 0] <= 1e-12 * span * span  # the triangle has collapsed: keep the old normal
        n = np.where(flat[:, None], d0[None, :], n / np.where(size > 0, size, 1.0))
        n *= np.where(n @ d0 < 0, -1.0, 1.0)[:, None]
    elif k == 2:
        edge = S[:, 1] - S[:, 0]
        edge /= np.maximum(np.linalg.norm(edge, axis=1, keepdims=True), 1e-300)
        n = d0[None, :] - (edge @ d0)[:, None] * edge
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    else:
        n = np.broadcast_to(d0, (B, 3)).copy()
    h = np.einsum("bi,bi->b", S[:, 0], n)
    e = np.einsum("bpi,bi->bp", W, n) - h[:, None]
    ok = (e.max(axis=1) <= _CARRY_TOL) & (np.abs(np.linalg.norm(n, axis=1) - 1) < 1e-9)
    es = np.einsum("bki,bi->bk", S, n) - h[:, None]
    ok &= np.abs(es).max(axis=1) <= _CARRY_TOL
    if k >= 3:
        # the CoG's foot (origin) inside the polygon: each edge's cross product with it >= 0
        b1 = np.cross(n, np.array([1.0, 0.0, 0.0]))
        bad = np.linalg.norm(b1, axis=1) < 0.1
        b1[bad] = np.cross(n[bad], np.array([0.0, 1.0, 0.0]))
        b1 /= np.maximum(np.linalg.norm(b1, axis=1, keepdims=True), 1e-300)
        b2 = np.cross(n, b1)
        u, v = np.einsum("bki,bi->bk", S, b1), np.einsum("bki,bi->bk", S, b2)
        # orientation of the polygon in this basis: compare with its signed area
        un, vn = np.roll(u, -1, axis=1), np.roll(v, -1, axis=1)
        area = np.sum(u * vn - un * v, axis=1)
        cross = (un - u) * (-v) - (vn - v) * (-u)
        ok &= np.all(cross * np.sign(area)[:, None] >= -1e-12, axis=1)
    elif k == 2:
        b = S[:, 1] - S[:, 0]
        bb = np.einsum("bi,bi->b", b, b)
        t = -np.einsum("bi,bi->b", S[:, 0], b) / np.where(bb > 0, bb, 1.0)
        ok &= bb > 0
        foot = S[:, 0] + t[:, None] * b
        perp = foot - np.einsum("bi,bi->b", foot, n)[:, None] * n
        ok &= (t >= 0) & (t <= 1) & (np.linalg.norm(perp, axis=1) < _CARRY_TOL)
    else:
        perp = S[:, 0] - np.einsum("bi,bi->b", S[:, 0], n)[:, None] * n
        ok &= np.linalg.norm(perp, axis=1) < _CARRY_TOL
    return n, ok


def rest_spatial(points: Points, cog: np.ndarray, block: int = 32, up: np.ndarray | None = None) -> SpatialRest:
    """The rigid rest of a spatial body at every instant (see the module notes). up: (3,) the
    floor normal (body frame) to roll to rest from at the first sample, where the body lay before
    it (a part of a longer run); else it is put down from straight above."""
    T = points.x.shape[0]
    W = np.stack([points.x, points.y, points.z], axis=-1) - cog[:, None, :]
    down = np.zeros((T, 3))
    which = np.zeros(T, dtype=int)
    sets: list[np.ndarray] = []
    rest_run(W, 0, np.array([0.0, 0.0, -1.0]) if up is None else -np.asarray(up, dtype=float), down, which, sets,
             block)
    height = np.einsum("tpi,ti->tp", W, down).max(axis=1)
    return SpatialRest(-down, height, sets, which)


def rest_run(W: np.ndarray, t: int, d: np.ndarray, down: np.ndarray, which: np.ndarray, sets: list[np.ndarray],
             block: int = 32, rejoin: bool = False) -> int:
    """Roll to rest at sample ``t`` from down-direction ``d`` (3,) and carry the support polygon
    forward, rolling on wherever it fails; writes ``down`` (T, 3), ``which`` (T,) and appends to
    ``sets`` in place. W: (T, P, 3) contact points relative to the CoG.

    rejoin: the arrays already hold a rest; stop where the new one coincides with it (same
    support polygon and normal), from where on it is the same. Returns the sample it stopped at.
    """
    T = W.shape[0]
    while t < T:
        d, S = _roll_to_rest(W[t], d)
        b1, b2 = _basis(d)
        w2 = np.stack([W[t, S] @ b1, W[t, S] @ b2], axis=1)
        support = S[_hull2d(w2)]
        if rejoin and np.array_equal(support, sets[which[t]]) and np.abs(down[t] - d).max() <= 1e-9:
            return t
        sets.append(support)
        which[t] = len(sets) - 1
        down[t] = d
        t += 1
        while t < T:
            n, ok = _carry(W[t:t + block], d, support)
            good = int(np.argmin(ok)) if not ok.all() else len(ok)
            if rejoin and good:
                old = which[t:t + good]
                same = np.zeros(good, dtype=bool)
                for i in np.unique(old):
                    if np.array_equal(support, sets[i]):
                        same |= old == i
                same &= np.abs(down[t:t + good] - n[:good]).max(axis=1) <= 1e-9
                if same.any():
                    stop = int(np.argmax(same))
                    down[t:t + stop] = n[:stop]
                    which[t:t + stop] = len(sets) - 1
                    return t + stop
            down[t:t + good] = n[:good]
            which[t:t + good] = len(sets) - 1
            t += good
            if good < len(ok):
                # roll on from where the old supports would have put it now: a point that has
                # just touched (or a foot that just left) is a small step from there
                d = down[t - 1]
                break
    return T


def carried_normal(points: Points, cog: np.ndarray, rows: np.ndarray, support: np.ndarray,
                   up0: np.ndarray) -> np.ndarray:
    """(R, 3) the upward floor normal that the support polygon ``support`` (found with normal
    ``up0``) gives at sample ``rows``, whether or not it is still valid there."""
    W = np.stack([points.x[rows], points.y[rows], points.z[rows]], axis=-1) - cog[rows, None, :]
    n, _ = _carry(W, -np.asarray(up0, dtype=float), support)
    return -n


def rest_frame(up: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rows e1, e2, up of the rest frame in body coordinates: e1 the ``heading`` (T, 3)
    (the tail-to-head chord) in the floor plane, or the head's x axis when the body stands on end."""
    T = up.shape[0]
    up = up / np.linalg.norm(up, axis=1, keepdims=True)
    e1 = heading - np.einsum("ti,ti->t", heading, up)[:, None] * up
    norm = np.linalg.norm(e1, axis=1)
    fallback = norm < 1e-9
    if fallback.any():
        ex = np.broadcast_to(np.array([1.0, 0.0, 0.0]), (T, 3))
        e1[fallback] = ex[fallback] - np.einsum("ti,ti->t", ex, up)[fallback, None] * up[fallback]
        norm = np.linalg.norm(e1, axis=1)
    e1 = e1 / norm[:, None]
    e2 = np.cross(up, e1)
    return np.stack([e1, e2, up], axis=1)

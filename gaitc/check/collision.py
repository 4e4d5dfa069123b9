"""Self-collision of non-adjacent links, from the links' box sizes.

Each link is an oriented box: centred at the link's midpoint, its axes those of the link frame
(x along the link toward the head, y left, z up), its extents the profile's ``size``
(along, across, height). Adjacent links share a joint and always touch there, so only pairs two
or more links apart are tested. Collision depends on the shape alone, so the test runs in the
body frame of the forward kinematics; no floor placement is needed.

Narrow phase: the separating-axis theorem for two boxes (3 + 3 face normals and 9 edge-edge
cross products, in closed form), vectorised over (time, pair) rows. The largest separation over
the 15 axes is negative exactly when the boxes overlap; its magnitude is then the penetration
depth along the best axis. When positive it is a lower bound of the true distance (exact when the
nearest features are a face, or two edges), raised to the bounding-sphere gap when that is larger.

Broad phase, so that the cost grows with the rows (step, pair) that come close, not with pairs x
steps. A row is dropped when a lower bound of its figure is above the threshold: the smallest
figure found so far (seeded by the closest few pairs two links apart), never less than 0. So every
overlap is tested, the reported clearance is the narrow-phase figure of the truly closest pair (at
its first time), and every dropped row keeps the bound that dropped it. The bounds, cheapest first:

* Pairs two links apart are never far apart: their sphere gaps are taken at every step.
* The chain: two points S apart along the chain are at least S minus its slack apart (the slack:
  length less the head-to-tail chord, at its largest over time); this drops, at every step at
  once, the pairs far enough along a body that never curls up.
* The pairs left, when more than a couple of offsets (b - a): time is cut into blocks of
  ``_STEPS`` steps, each link gets a sphere holding it over the whole block (each step first
  turned onto the block's middle step about the links' centroid when, unturned, the spheres of a
  long body would leave more rows than the turn costs: they then grow by the body's bending, not
  by its turning), and per block a hierarchy of
  ranges of 2^l consecutive links drops the pairs of ranges whose spheres are far apart; the link
  pairs left get their sphere gap step by step.
* Rows left: the face axes of the SAT (float32) bound the figure; all 15 axes are computed where
  the boxes may overlap or could be the closest, in increasing order of that bound.

The float32 sphere gaps and face bounds give up a margin of 1e-5 of the body's size (at least
1 m) for their rounding, so they stay lower bounds; the sphere gap in a figure is that gap.
"""

from __future__ import annotations

import numpy as np

from gaitc._record import record
from gaitc.types import Clearance, Finding, Profile

TOUCH = 1e-6  # m: overlaps shallower than this are contact, not collision
_CHUNK = 20_000  # (time, pair) rows per narrow-phase batch: bounds memory to a few MB
_SEED = 64  # rows seeding the clearance bound
_STEPS = 16  # time steps per block of the broad phase
_DENSE = 3  # pairs per link left after the chain bound: up to this, tested at every step
_CELLS = 32_768  # (block, pair) cells expanded to time steps at a time: bounds the memory
_MARGIN = 1e-5  # m per m of body size (at least 1 m): rounding allowance of the sphere gaps


def nonadjacent_pairs(links: int, gap: int = 2) -> np.ndarray:
    """(P, 2) index pairs (a, b) with b - a >= gap, in order of a then b."""
    a, b = np.triu_indices(links, k=gap)
    return np.stack([a, b], axis=1)


# The narrow phase works in structure-of-arrays layout: the row index last, so that every term
# of the closed form is one operation over all rows. Axis index rolls: i -> i + 1, i + 2 (mod 3).
_R1, _R2 = [1, 2, 0], [2, 0, 1]


def _faces(
    d: np.ndarray, ra: np.ndarray, ha: np.ndarray, rb: np.ndarray, hb: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Face-normal part of the SAT: (M,) m, a lower bound of the full separation.

    d: (3, M) cb - ca; ra, rb: (3, 3, M), ``r[k, i]`` component k of box axis i; ha, hb: (3, M).
    Also returns ``C = A^T B`` and ``|C|`` (3, 3, M) and ``t = A^T d`` (3, M) for the edge axes.
    """
    C = ra[0][:, None] * rb[0][None] + ra[1][:, None] * rb[1][None] + ra[2][:, None] * rb[2][None]
    absC = np.abs(C)
    t = ra[0] * d[0] + ra[1] * d[1] + ra[2] * d[2]
    face_a = np.abs(t) - ha - (absC[:, 0] * hb[0] + absC[:, 1] * hb[1] + absC[:, 2] * hb[2])
    u = t[0] * C[0] + t[1] * C[1] + t[2] * C[2]  # B^T d
    face_b = np.abs(u) - hb - (ha[0] * absC[0] + ha[1] * absC[1] + ha[2] * absC[2])
    return np.maximum(face_a.max(axis=0), face_b.max(axis=0)), C, absC, t


def _edges(C: np.ndarray, absC: np.ndarray, t: np.ndarray, ha: np.ndarray, hb: np.ndarray) -> np.ndarray:
    """Best of the 9 edge-edge axes ``A_i x B_j``, each normalised: (M,) m (-inf: all parallel)."""
    ra_e = ha[_R1][:, None] * absC[_R2] + ha[_R2][:, None] * absC[_R1]
    rb_e = hb[_R1][None] * absC[:, _R2] + hb[_R2][None] * absC[:, _R1]
    dist_e = np.abs(t[_R2][:, None] * C[_R1] - t[_R1][:, None] * C[_R2])
    norm = np.sqrt(np.clip(1.0 - C**2, 0.0, None))  # |A_i x B_j|
    usable = norm > 1e-6  # parallel edges give no axis; their face normals cover that case
    edge = np.where(usable, (dist_e - ra_e - rb_e) / np.where(usable, norm, 1.0), -np.inf)
    return edge.reshape(9, -1).max(axis=0)


def box_separation(
    ca: np.ndarray, ra: np.ndarray, ha: np.ndarray, cb: np.ndarray, rb: np.ndarray, hb: np.ndarray
) -> np.ndarray:
    """SAT separation of box pairs, (M,) m.

    ca, cb: (M, 3) centres; ra, rb: (M, 3, 3) rotations whose columns are the box axes;
    ha, hb: (M, 3) half extents along those axes. Negative: overlap, magnitude = penetration
    along the best of the 15 axes. Positive: a lower bound of the distance.

    Closed form in A's frame (Gottschalk's OBB test, each axis normalised so that every figure
    is a distance): ``C = A^T B``, ``t = A^T (cb - ca)``.
    """
    ha, hb = np.asarray(ha, dtype=float).T, np.asarray(hb, dtype=float).T
    face, C, absC, t = _faces(
        (np.asarray(cb) - np.asarray(ca)).T, np.moveaxis(np.asarray(ra), 0, -1), ha,
        np.moveaxis(np.asarray(rb), 0, -1), hb,
    )
    return np.maximum(face, _edges(C, absC, t, ha, hb))


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class PairResult:
    """Separation of every tested link pair over the whole trajectory.

    pairs:          (P, 2) link indices (head first), second >= first + 2
    min_separation: (P,) m, the smallest separation over time: < 0 the deepest overlap (its
                    magnitude the penetration depth), > 0 a lower bound of the closest approach
                    (the narrow-phase figure for the closest pair of all)
    min_index:      (P,) time index of that smallest separation (of a bound that holds over
                    several steps: one of them)
    first_hit:      (P,) first time index with an overlap deeper than ``TOUCH``; -1 for never
    """

    pairs: np.ndarray
    min_separation: np.ndarray
    min_index: np.ndarray
    first_hit: np.ndarray


class _Boxes:
    """The link boxes of every step, as rows (step, link) for the gathers of the pair tests."""

    def __init__(self, p: np.ndarray, R: np.ndarray, half: np.ndarray) -> None:
        T, N = R.shape[:2]
        self.steps, self.links = T, N
        self.block = min(_STEPS, T)  # time steps per block of the broad phase
        Tp = -(-T // self.block) * self.block
        self.pt = pt = np.ascontiguousarray(p.transpose(2, 0, 1))  # (3, T, N+1)
        # link centres (the midpoints of their joint points), per coordinate: (3, T N)
        c = pt[:, :, :-1] + pt[:, :, 1:]
        c *= 0.5
        self.c = c.reshape(3, T * N)
        self.R9 = R.reshape(T * N, 9)
        # (3, Tp, N) float32 centres, the last step repeated to whole blocks
        self.c3 = np.empty((3, Tp, N), dtype=np.float32)
        self.c3[:, :T] = c
        self.c3[:, T:] = self.c3[:, T - 1 : T]
        self.c32 = self.c3.reshape(3, Tp * N)
        self.half = half
        self.half32 = half.astype(np.float32)
        self.radius = np.linalg.norm(half, axis=1)
        # Sphere gaps and face bounds run in float32 (half the memory traffic); the margin, 1e-5
        # of the coordinates' size, covers their rounding (a few 1e-7 of it): they stay bounds.
        size = max(float(c.max()), -float(c.min()), float(half.max())) if c.size else 1.0
        self.margin = _MARGIN * max(1.0, size)

    def sphere_gap(self, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(M,) m: centre distance less both bounding-sphere radii and the margin."""
        ia, ib = t * self.links + a, t * self.links + b
        c = self.c32
        d = np.take(c[0], ib) - np.take(c[0], ia)
        d2 = d * d
        d = np.take(c[1], ib) - np.take(c[1], ia)
        d2 += d * d
        d = np.take(c[2], ib) - np.take(c[2], ia)
        d2 += d * d
        return np.sqrt(d2).astype(np.float64) - (self.radius[a] + self.radius[b] + self.margin)

    def band(self, gap: int) -> np.ndarray:
        """(T, N - gap) m: :meth:`sphere_gap` of the pairs (a, a + gap) at every step."""
        c = self.c3[:, : self.steps]
        d = c[0, :, gap:] - c[0, :, :-gap]
        d2 = d * d
        d = c[1, :, gap:] - c[1, :, :-gap]
        d2 += d * d
        d = c[2, :, gap:] - c[2, :, :-gap]
        d2 += d * d
        return np.sqrt(d2).astype(np.float64) - (self.radius[:-gap] + self.radius[gap:] + self.margin)

    def faces(self, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(M,) m: a lower bound of the SAT separation from its face axes (in float32)."""
        ia, ib = t * self.links + a, t * self.links + b
        M = len(t)
        d = np.take(self.c32, ib, axis=1) - np.take(self.c32, ia, axis=1)
        ra = np.ascontiguousarray(np.take(self.R9, ia, axis=0).T, dtype=np.float32).reshape(3, 3, M)
        rb = np.ascontiguousarray(np.take(self.R9, ib, axis=0).T, dtype=np.float32).reshape(3, 3, M)
        face = _faces(d, ra, np.take(self.half32, a, axis=0).T, rb, np.take(self.half32, b, axis=0).T)[0]
        return face.astype(np.float64) - self.margin

    def separation(self, t: np.ndarray, a: np.ndarray, b: np.ndarray, gap: np.ndarray) -> np.ndarray:
        """(M,) m: the narrow-phase figure. Overlap: the SAT depth; apart: the better of the SAT
        bound and the sphere gap ``gap``."""
        ia, ib = t * self.links + a, t * self.links + b
        M = len(t)
        d = np.take(self.c, ib, axis=1) - np.take(self.c, ia, axis=1)
        ra = np.ascontiguousarray(np.take(self.R9, ia, axis=0).T).reshape(3, 3, M)
        rb = np.ascontiguousarray(np.take(self.R9, ib, axis=0).T).reshape(3, 3, M)
        ha, hb = np.take(self.half, a, axis=0).T, np.take(self.half, b, axis=0).T
        face, C, absC, tt = _faces(d, ra, ha, rb, hb)
        sat = np.maximum(face, _edges(C, absC, tt, ha, hb))
        return np.where(sat <= 0.0, sat, np.maximum(sat, gap))


class _Lowest:
    """Smallest value and its earliest time per cell of an (n, n) grid of link(-range) pairs."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, a: np.ndarray, b: np.ndarray, value: np.ndarray, time: np.ndarray) -> None:
        if len(a):
            self.parts.append((a * self.n + b, value, time))

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """(n, n) smallest values (inf where none) and their earliest times."""
        value = np.full(self.n * self.n, np.inf)
        time = np.full(self.n * self.n, np.iinfo(np.int64).max)
        if self.parts:
            key, v, t = (np.concatenate(x) for x in zip(*self.parts, strict=True))
            np.minimum.at(value, key, v)
            at = v == value[key]
            np.minimum.at(time, key[at], t[at])
        return value.reshape(self.n, self.n), time.reshape(self.n, self.n)


def _ascending(key: np.ndarray, limit, process, n: int) -> int:
    """Call ``process(i, j)`` on runs of the sorted ``key`` while ``key[i] <= limit()``, in
    batches growing from ``n`` rows (the limit falls as they are processed). Returns where it
    stopped."""
    i = 0
    while i < len(key) and key[i] <= limit():
        j = i + int(np.searchsorted(key[i : i + n], limit(), side="right"))
        process(i, j)
        i, n = j, min(2 * n, _CHUNK)
    return i


class _Search:
    """The narrow phase over the rows the broad phase leaves, and the running results."""

    def __init__(self, boxes: _Boxes) -> None:
        self.boxes = boxes
        N = boxes.links
        self.low = _Lowest(N)  # per link pair: smallest separation or bound, and its time
        self.hits = np.full(N * N, boxes.steps, dtype=np.int64)  # per link pair: first collision step
        self.best = np.inf  # smallest narrow-phase separation so far
        self.rows: list[tuple[np.ndarray, ...]] = []  # (t, a, b, sphere gap) left for the narrow phase

    @property
    def threshold(self) -> float:
        """Rows whose lower bound is above this can neither be the closest nor collide."""
        return max(self.best, 0.0)

    def narrow(self, t: np.ndarray, a: np.ndarray, b: np.ndarray, sphere: np.ndarray) -> None:
        """The narrow-phase figure of rows (step t, links a, b) with sphere gaps ``sphere``."""
        for i in range(0, len(t), _CHUNK):
            ti, ai, bi = t[i : i + _CHUNK], a[i : i + _CHUNK], b[i : i + _CHUNK]
            sep = self.boxes.separation(ti, ai, bi, sphere[i : i + _CHUNK])
            self.low.add(ai, bi, sep, ti)
            hit = sep < -TOUCH
            if hit.any():
                np.minimum.at(self.hits, ai[hit] * self.boxes.links + bi[hit], ti[hit])
            self.best = min(self.best, float(sep.min()))

    def offer(self, t: np.ndarray, a: np.ndarray, b: np.ndarray, sphere: np.ndarray) -> None:
        """Rows whose sphere gap is not above the threshold, for :meth:`finish`."""
        self.rows.append((t.ravel(), a.ravel(), b.ravel(), sphere.ravel()))

    def finish(self) -> None:
        """Narrow phase of the rows offered while they may matter: those that may overlap first
        (they settle the collisions, and a collision ends the search for the clearance), then
        the others under the threshold."""
        if not self.rows:
            return
        t, a, b, g = (np.concatenate(x) for x in zip(*self.rows, strict=True))
        self.rows = []
        for part in (g <= 0.0, ~(g <= 0.0)):
            k = np.flatnonzero(part)
            for i in range(0, len(k), _CHUNK):
                r = k[i : i + _CHUNK]
                skip = g[r] > self.threshold
                self.low.add(a[r[skip]], b[r[skip]], g[r[skip]], t[r[skip]])
                self._batch(t, a, b, g, r[~skip])

    def _batch(self, t: np.ndarray, a: np.ndarray, b: np.ndarray, g: np.ndarray, r: np.ndarray) -> None:
        """Rows r: the face bound first; all 15 axes where the boxes may overlap, or be closer
        than the smallest figure found (in increasing order of their bound)."""
        face = self.boxes.faces(t[r], a[r], b[r])
        # A positive sphere gap or face bound: the boxes are apart and the larger of the two
        # bounds the figure; otherwise they may overlap and always get the full test.
        over = (face <= 0.0) & (g[r] <= 0.0)
        k = r[over]
        self.narrow(t[k], a[k], b[k], g[k])
        k, bound = r[~over], np.maximum(face[~over], g[r[~over]])
        need = bound <= self.best
        self.low.add(a[k[~need]], b[k[~need]], bound[~need], t[k[~need]])
        k, bound = k[need], bound[need]
        order = np.argsort(bound)
        k, bound = k[order], bound[order]

        def full(i: int, j: int) -> None:
            self.narrow(t[k[i:j]], a[k[i:j]], b[k[i:j]], g[k[i:j]])

        i = _ascending(bound, lambda: self.best, full, 16 * _SEED)
        self.low.add(a[k[i:]], b[k[i:]], bound[i:], t[k[i:]])


def _swept(c3: np.ndarray, steps: int, turn: bool) -> tuple[np.ndarray, np.ndarray]:
    """Per block of ``steps`` time steps, a sphere per link centre holding it at every step.

    c3: (3, NB steps, N) m centres. Returns sphere centres (NB, N, 3) m (the block's middle step,
    about the links' centroid) and radii (NB, N) m, in float32 (the caller adds a margin for its
    rounding). ``turn``: first turn each step about the centroid onto the block's middle step, by
    the least-squares rotation to first order (made exact by Rodrigues' formula), so that the
    spheres grow only by the links' motion relative to the body, not by the whole body turning.
    """
    N = c3.shape[2]
    x = c3.reshape(3, -1, steps, N)  # (3, NB, steps, N)
    x = x - x.mean(axis=3, keepdims=True)
    y = x[:, :, steps // 2 : steps // 2 + 1]  # (3, NB, 1, N)
    if turn:
        x = _turned(x, y)
    d2 = (x[0] - y[0]) ** 2 + (x[1] - y[1]) ** 2 + (x[2] - y[2]) ** 2
    sweep = np.sqrt(d2.max(axis=1)).astype(np.float64)  # (NB, N)
    return y[:, :, 0].transpose(1, 2, 0).astype(np.float64), sweep


def _turned(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x (3, B, S, N) turned onto y (3, B, 1, N) per (B, S) by the first-order least-squares
    rotation w: (tr(S) I - S) w = sum_k x_k cross y_k with S = sum_k x_k x_k^T."""
    S = {(i, j): (x[i] * x[j]).sum(axis=-1, dtype=np.float64) for i in range(3) for j in range(i, 3)}
    w = [(x[i] * y[j] - x[j] * y[i]).sum(axis=-1, dtype=np.float64) for i, j in ((1, 2), (2, 0), (0, 1))]
    tr = S[0, 0] + S[1, 1] + S[2, 2]
    reg = 1e-6 * tr  # a straight body leaves the turn about its own axis free
    a, b, c = tr - S[0, 0] + reg, tr - S[1, 1] + reg, tr - S[2, 2] + reg
    d, e, f = -S[0, 1], -S[1, 2], -S[0, 2]  # J = [[a, d, f], [d, b, e], [f, e, c]]
    k00, k01, k02 = b * c - e * e, f * e - d * c, d * e - b * f
    k11, k12, k22 = a * c - f * f, d * f - a * e, a * b - d * d
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / (a * k00 + d * k01 + f * k02)
        om = [(k00 * w[0] + k01 * w[1] + k02 * w[2]) * inv, (k01 * w[0] + k11 * w[1] + k12 * w[2]) * inv,
              (k02 * w[0] + k12 * w[1] + k22 * w[2]) * inv]
    o0, o1, o2 = (np.where(np.isfinite(o), o, 0.0) for o in om)
    th2 = o0 * o0 + o1 * o1 + o2 * o2
    th = np.sqrt(th2)
    small = th < 1e-9
    ths = np.where(small, 1.0, th)
    s1 = np.where(small, 1.0, np.sin(ths) / ths)
    s2 = np.where(small, 0.5, 2.0 * (np.sin(0.5 * ths) / ths) ** 2)
    # Rodrigues: R = I + s1 [w]x + s2 [w]x^2 is a rotation whatever w is
    rot = [[(1.0 - s2 * (th2 - o0 * o0)), s2 * o0 * o1 - s1 * o2, s2 * o0 * o2 + s1 * o1],
           [s2 * o0 * o1 + s1 * o2, 1.0 - s2 * (th2 - o1 * o1), s2 * o1 * o2 - s1 * o0],
           [s2 * o0 * o2 - s1 * o1, s2 * o1 * o2 + s1 * o0, 1.0 - s2 * (th2 - o2 * o2)]]
    rot = [[r.astype(np.float32)[..., None] for r in row] for row in rot]
    return np.stack([row[0] * x[0] + row[1] * x[1] + row[2] * x[2] for row in rot])


def _ranges(X: np.ndarray, rho: np.ndarray, top: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Spheres of the link ranges of levels 0..top: level l holds 2^l consecutive links.

    X: (NB, N, 3) m, rho: (NB, N) m link spheres. Level l: centres (3, NB n_l), radii (NB, n_l),
    with N padded to a multiple of 2^top by repeating the tail link (a range holds real links only).
    """
    NB, N = rho.shape
    pad = -N % (1 << top)
    Xp = np.concatenate([X, np.repeat(X[:, -1:], pad, axis=1)], axis=1) if pad else X
    rp = np.concatenate([rho, np.repeat(rho[:, -1:], pad, axis=1)], axis=1) if pad else rho
    out = [(Xp, rp)]
    for level in range(1, top + 1):
        s = 1 << level
        Xs = Xp.reshape(NB, -1, s, 3)
        c = Xs.mean(axis=2)
        r = (np.sqrt(((Xs - c[:, :, None]) ** 2).sum(axis=3)) + rp.reshape(NB, -1, s)).max(axis=2)
        out.append((c, r))
    return [(np.ascontiguousarray(c.reshape(-1, 3).T), r) for c, r in out]


def _traverse(
    levels: list[tuple[np.ndarray, np.ndarray]], N: int, gap: int, reach: int, thr: float,
    margin: float, steps: int, leaf: _Lowest,
) -> tuple[list[_Lowest], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Pairs of link ranges per block, from the top level down: a pair whose spheres are more
    than ``thr`` apart is dropped with its bound (into ``leaf`` for link pairs, else into the
    returned grid of its level); the others split into the pairs of their halves. Returns those
    grids and the (block, a, b) link pairs ``gap`` or more apart that are left. Pairs ``reach``
    or more apart are left out."""
    top = len(levels) - 1
    NB = levels[0][1].shape[0]
    lows = [leaf] + [_Lowest(levels[level][1].shape[1]) for level in range(1, top + 1)]
    A, B = np.triu_indices(-(-N >> top))  # the ranges holding real links at the top
    if top == 0:
        A, B = A[(gap <= B - A) & (reach > B - A)], B[(gap <= B - A) & (reach > B - A)]
    blk = np.repeat(np.arange(NB), len(A))
    A, B = np.tile(A, NB), np.tile(B, NB)
    for level in range(top, -1, -1):
        if level < top:
            same = A == B
            sb, sa = blk[same], A[same]
            ob, oa, ob2 = blk[~same], A[~same], B[~same]
            blk = np.concatenate([sb, sb, sb, ob, ob, ob, ob])
            A = np.concatenate([2 * sa, 2 * sa, 2 * sa + 1, 2 * oa, 2 * oa, 2 * oa + 1, 2 * oa + 1])
            B = np.concatenate([2 * sa, 2 * sa + 1, 2 * sa + 1, 2 * ob2, 2 * ob2 + 1, 2 * ob2, 2 * ob2 + 1])
            if level > 0:  # real links, and some pair closer than reach along the chain
                keep = ((B << level) < N) & ((np.maximum(B - A - 1, 0) << level) + 1 < reach)
            else:
                keep = (B < N) & (gap <= B - A) & (reach > B - A)
            blk, A, B = blk[keep], A[keep], B[keep]
        c, r = levels[level]  # (3, NB n), (NB n)
        ka, kb = blk * r.shape[1] + A, blk * r.shape[1] + B
        r = r.ravel()
        d2 = (np.take(c[0], ka) - np.take(c[0], kb)) ** 2
        d2 += (np.take(c[1], ka) - np.take(c[1], kb)) ** 2
        d2 += (np.take(c[2], ka) - np.take(c[2], kb)) ** 2
        g = np.sqrt(d2) - np.take(r, ka) - np.take(r, kb) - 2.0 * margin
        cut = g > thr  # NaN never cuts
        lows[level].add(A[cut], B[cut], g[cut], blk[cut] * steps)
        blk, A, B = blk[~cut], A[~cut], B[~cut]
    return lows[1:], (blk, A, B)


def _others(search: _Search, gap: int, reach: int) -> list[_Lowest]:
    """Offer the rows of the pairs ``gap`` to ``reach - 1`` links apart that the hierarchy of link
    ranges leaves; returns the bounds of the dropped pairs of ranges, per level from 1 up."""
    boxes = search.boxes
    T, N = boxes.steps, boxes.links
    steps = boxes.block
    depth = max(0, int(np.ceil(np.log2(N))))
    top = max(0, depth - 3)  # start with at most 8 ranges: 36 pairs of them per block
    for turn in (False, True):
        X, sweep = _swept(boxes.c3, steps, turn)
        levels = _ranges(X, boxes.radius[None, :] + sweep + boxes.margin, top)
        lows, (blk, A, B) = _traverse(levels, N, gap, reach, search.threshold, boxes.margin, steps, search.low)
        # Turning every step costs about as much as testing T N link pairs step by step: worth it
        # only when the body's turning leaves more than that (long bodies).
        if len(blk) * steps <= T * N:
            break
    offs = np.arange(steps)
    for lo in range(0, len(blk), _CELLS):
        cb, ca, cc = blk[lo : lo + _CELLS], A[lo : lo + _CELLS], B[lo : lo + _CELLS]
        t = cb[:, None] * steps + offs[None, :]
        valid = t < T
        t = np.minimum(t, T - 1)
        a2 = np.broadcast_to(ca[:, None], t.shape)
        b2 = np.broadcast_to(cc[:, None], t.shape)
        g = boxes.sphere_gap(t.ravel(), a2.ravel(), b2.ravel()).reshape(t.shape)
        close = valid & ~(g > search.threshold)
        far = np.where(valid & ~close, g, np.inf)
        k = far.argmin(axis=1)
        v = far[np.arange(len(k)), k]
        some = np.isfinite(v)
        search.low.add(ca[some], cc[some], v[some], t[some, k[some]])
        search.offer(t[close], a2[close], b2[close], g[close])
    return lows


def _band(search: _Search, a: np.ndarray, b: np.ndarray, g: np.ndarray) -> None:
    """Offer the rows of the link pairs (a, b) whose sphere gaps g (T, P) are not above the
    threshold; the others give each pair its smallest gap as a bound."""
    close = ~(g > search.threshold)  # NaN is close
    ts, cs = np.nonzero(close)
    search.offer(ts, a[cs], b[cs], g[ts, cs])
    far = np.ascontiguousarray(np.where(close, np.inf, g).T)
    k = far.argmin(axis=1)
    v = far[np.arange(len(k)), k]
    cs = np.flatnonzero(np.isfinite(v))
    search.low.add(a[cs], b[cs], v[cs], k[cs])


def _slack_bound(boxes: _Boxes, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, int]:
    """A lower bound (P,) m of the separation of link pairs (a, b) at every step, and the step.

    Two points of the chain, S apart along it, are at least S - (length - chord) apart, the chord
    being the straight line from head tip to tail tip: the chain's slack is all the path can lose.
    S from the links' shortest lengths over time, the slack its largest (at the step returned).
    """
    pt = boxes.pt
    d = pt[0, :, 1:] - pt[0, :, :-1]
    d2 = d * d
    for k in (1, 2):
        d = pt[k, :, 1:] - pt[k, :, :-1]
        d2 += d * d
    length = np.sqrt(d2)  # (T, N)
    tip = pt[:, :, -1] - pt[:, :, 0]
    slack = length.sum(axis=1) - np.sqrt(tip[0] ** 2 + tip[1] ** 2 + tip[2] ** 2)
    at = int(np.argmax(slack))
    short = length.min(axis=0)
    along = np.concatenate([[0.0], np.cumsum(short)])[:-1] + 0.5 * short  # centres, along the chain
    r = boxes.radius
    return along[b] - along[a] - slack[at] - r[a] - r[b] - 2.0 * boxes.margin, at


def separations(profile: Profile, R: np.ndarray, p: np.ndarray, gap: int = 2) -> PairResult:
    """Separation of every link pair ``gap`` (>= 1) or more links apart, summarised over time.

    R: (T, N, 3, 3) link frames (columns x, y, z); p: (T, N+1, 3) m chain points, head tip first.
    """
    T, N = R.shape[:2]
    half = 0.5 * np.array([link.size for link in profile.links], dtype=float)
    pairs = nonadjacent_pairs(N, gap)
    P = len(pairs)
    if P == 0 or T == 0:
        return PairResult(pairs, np.full(P, np.inf), np.zeros(P, dtype=int), np.full(P, -1, dtype=int))
    boxes = _Boxes(p, R, half)
    search = _Search(boxes)
    # The pairs `gap` apart, at every step: never far apart, they make most of the close rows,
    # and their few closest by sphere gap seed the threshold.
    g = boxes.band(gap)
    flat = g.ravel()
    ts, cs = np.unravel_index(np.argpartition(flat, min(_SEED, flat.size - 1))[:_SEED], g.shape)
    search.narrow(ts, cs, cs + gap, g[ts, cs])
    _band(search, np.arange(N - gap), np.arange(gap, N), g)
    # The chain: the pairs whose bound from the body's slack is above the threshold at every step
    a, b = pairs[:, 0], pairs[:, 1]
    bound, at = _slack_bound(boxes, a, b)
    near = (b - a > gap) & ~(bound > search.threshold)
    reach = int((b - a)[near].max()) + 1 if near.any() else gap + 1  # pairs this far apart or more
    done = b - a >= reach
    search.low.add(a[done], b[done], bound[done], np.full(int(done.sum()), at))
    lows: list[_Lowest] = []
    left = np.flatnonzero((b - a > gap) & (b - a < reach))
    if reach - gap - 1 <= 2:  # one or two offsets b - a left: at every step
        for m in range(gap + 1, reach):
            _band(search, np.arange(N - m), np.arange(m, N), boxes.band(m))
    elif len(left) <= _DENSE * N:  # the few pairs left, at every step
        ts = np.repeat(np.arange(T), len(left))
        ka, kb = np.tile(a[left], T), np.tile(b[left], T)
        _band(search, ka[: len(left)], kb[: len(left)], boxes.sphere_gap(ts, ka, kb).reshape(T, -1))
    else:
        lows = _others(search, gap + 1, reach)
    search.finish()
    # push the bounds of the dropped pairs of ranges down to their link pairs
    grids = [low.grid() for low in [search.low, *lows]]
    value, time = grids[-1]
    for v0, t0 in reversed(grids[:-1]):
        m = v0.shape[0]
        vu = np.repeat(np.repeat(value, 2, axis=0), 2, axis=1)[:m, :m]
        tu = np.repeat(np.repeat(time, 2, axis=0), 2, axis=1)[:m, :m]
        take = (vu < v0) | ((vu == v0) & (tu < t0))
        value, time = np.where(take, vu, v0), np.where(take, tu, t0)
    first = search.hits[a * N + b]
    return PairResult(pairs, value[a, b], time[a, b].astype(int), np.where(first < T, first, -1))


def closest(result: PairResult, time: np.ndarray) -> Clearance | None:
    """The pair and time of the smallest separation, or None when no pair can be tested."""
    if len(result.pairs) == 0:
        return None
    k = int(np.argmin(result.min_separation))
    a, b = result.pairs[k]
    return Clearance((int(a), int(b)), float(result.min_separation[k]), float(time[result.min_index[k]]))


def check_collisions(
    profile: Profile, R: np.ndarray | None, p: np.ndarray | None, time: np.ndarray,
    result: PairResult | None = None,
) -> tuple[list[Finding], Clearance | None]:
    """``collision`` errors, one per colliding pair in order of first contact; when none collide,
    a ``clearance`` info naming the closest pair. Also returns the closest pair.

    R: (T, N, 3, 3) link frames; p: (T, N+1, 3) m chain points; time: (T,) s; or ``result``, the
    separations already computed (``gaitc.check.blocked.blocked_collisions``).
    """
    if result is None:
        assert R is not None and p is not None, "link frames or separations are needed"
        result = separations(profile, R, p)
    names = [link.name for link in profile.links]
    out: list[Finding] = []
    colliding = np.flatnonzero(result.first_hit >= 0)
    for k in sorted(colliding, key=lambda k: (result.first_hit[k], k)):
        a, b = (int(x) for x in result.pairs[k])
        depth = float(-result.min_separation[k])
        t0 = float(time[result.first_hit[k]])
        out.append(Finding(
            "collision", "error",
            f"collide from t={t0:.3f} s (penetration up to {depth * 1000:.1f} mm at "
            f"t={time[result.min_index[k]]:.3f} s)",
            links=(a, b), link_names=(names[a], names[b]), time=t0, value=depth, limit=0.0, unit="m",
        ))
    near = closest(result, time)
    if not out and near is not None:
        a, b = near.links
        out.append(Finding(
            "clearance", "info",
            f"closest non-adjacent pair: at least {near.separation * 1000:.1f} mm apart "
            f"(t={near.time:.3f} s)",
            links=(a, b), link_names=(names[a], names[b]), time=near.time, value=near.separation,
            limit=0.0, unit="m",
        ))
    return out, near

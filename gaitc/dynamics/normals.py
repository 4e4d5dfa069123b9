"""The normal forces on the supports: a compliant floor and the servos' yield.

Statics splits the body's load uniquely over two supports in the plane or three in space. Beyond
that (the chapter's 16-link K = 2 body rests on troughs in a line; a link lies flat on a face) the
body's elasticity decides. Two compliances are modelled, both physical:

* the floor: a bed of springs, equal stiffness per length of body (``FLOOR_SINK``: the weight of a
  link-length of body sinks it that far), so a straight body lying flat is carried link by link;
* the servos: a position servo gives its stall torque at a few degrees of error, compliance
  ``c_j`` rad per N m at joint j.

With ``tau(N) = tau0 + B N`` the joint torques for normal forces N (tau0: with none, B: each
force's lever about each joint on the head side), the forces minimise the complementary energy

    U(N) = sum_j c_j tau_j^2 / 2 + sum_i (Z_i N_i + N_i^2 / (2 k_i)),   N >= 0,
    sum_i N_i = load,  sum_i N_i X_i = moment_X,  sum_i N_i Y_i = moment_Y

(Menabrea-Castigliano with unilateral contacts; Z_i the point's height above the rest plane).
The multipliers are the rigid body's sinkage and tilt; at a loaded point the floor's compression
equals the rigid motion minus the sag, at an unloaded one the remaining gap is >= 0.

How it is solved, per instant and vectorised over time: a primal-dual active set method. Each
iteration solves the equality-constrained problem on the loaded set (a small KKT system; the
flexibility ``B^T C B`` among the loaded points comes from six suffix sums over the joints, so
nothing of size J x J is formed), then computes the torques (prefix sums over the links) and the
sag at every candidate point (suffix sums over the joints) in O(J + P), and moves points whose
force went negative out and points the sag pushes into the floor in. Most instants settle in one
or two iterations; that exchange can cycle, so the planar split goes on from there with a primal
active-set method (steps that keep every force >= 0, one point in or out per round: the energy
falls every round). The general split finishes the instants still unsettled by a primal method
on the bounds with the balance as a penalty, batched over those instants, and carries those on to
the optimum by a primal active-set method with the balance held exactly (the penalty method, like
the exchange, can stop at a set near but not at the optimum, and which one jumps with the input).
When the required centre of pressure is outside every support's reach the body cannot be held
(it tips): the supports give what they can and the rest is ``unbalanced``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import field

import numpy as np

from gaitc._record import record
from gaitc.dynamics.contact import FLOOR_SINK

#: the general (spatial) split drops the servos' yield for bodies of more links than this: its
#: dense system per instant costs ~100x more per link-step there (a 65-link body: 23 s against 0.17);
#: the planar split solves the chain's structure and needs no limit
ELASTIC_LINKS = 64


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Chain:
    """The joints as the normal-force split sees them, in the rest frame (T samples, J joints).

    X, Y:  (T, J) m, joint positions (floor plane; origin at the CoG's foot)
    ax, ay: (T, J) horizontal components of each joint's unit axis
    compliance: (J,) rad per N m
    tau0:  (T, J) N m, the joint torques with no floor force (gravity and inertia only)
    """

    X: np.ndarray
    Y: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    compliance: np.ndarray
    tau0: np.ndarray


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class LineChain:
    """The joints of a body bent in its vertical plane as ``split_planar`` sees them (J joints, T
    samples, joints first): on the line Y = 0, with pitch axes only, so no Y and no ax.

    X:     (J, T) m, joint positions along the rest frame's X
    ay:    (J,) 1.0 for a pitch joint, 0.0 for a yaw joint held straight (it carries no in-plane load)
    compliance: (J,) rad per N m
    tau0:  (J, T) N m, the joint torques with no floor force (gravity and inertia only)
    """

    X: np.ndarray
    ay: np.ndarray
    compliance: np.ndarray
    tau0: np.ndarray


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Split:
    """The normal forces found.

    normal: (T, P) N on each candidate point (0 where unloaded)
    active: (T, P) bool, loaded points
    unbalanced: (T, 3) force (N) and moments (N m, sum N X and sum N Y) the supports could not give
    floor:  (T, 3) the floor as the loaded body meets it, in rest coordinates: the plane
            ``Z = floor[0] + floor[1] X + floor[2] Y`` with the head link held where the rest put it
            (the multipliers: sinkage and tilt)
    torque: (T, J) N m the joint torques with these forces (None without a chain)
    problem: the planar solver's prepared geometry (reused by a later split of the same poses)
    """

    normal: np.ndarray
    active: np.ndarray
    unbalanced: np.ndarray
    floor: np.ndarray
    torque: np.ndarray | None = None
    problem: object = field(default=None, repr=False)


class _Links:
    """Per-link reductions of per-point arrays (points grouped by link)."""

    def __init__(self, owner: np.ndarray, links: int):
        self.owner = owner
        self.links = links
        counts = np.bincount(owner, minlength=links)
        self.uniform = bool(np.all(counts == counts[0])) and counts[0] > 0
        self.per = int(counts[0])
        self.starts = np.flatnonzero(np.r_[True, np.diff(owner) != 0])

    def sum(self, v: np.ndarray) -> np.ndarray:
        if self.uniform:
            return v.reshape(v.shape[0], self.links, self.per).sum(axis=2)
        return np.add.reduceat(v, self.starts, axis=1)


def _suffix(v: np.ndarray) -> np.ndarray:
    """(T, J + 1) suffix sums over joints: out[:, j] = sum_{j' >= j} v[:, j'], out[:, J] = 0."""
    T, J = v.shape
    out = np.zeros((T, J + 1))
    np.cumsum(v[:, ::-1], axis=1, out=out[:, J - 1::-1] if J else out[:, :0])
    return out


class _Problem:
    """One split problem: points, joints and loads, with the sums every iteration reuses."""

    def __init__(self, X, Y, Z, owner, stiffness, target, chain: Chain | None, planar: bool, links: int):
        self.X, self.Y, self.Z = X, Y, Z
        self.owner = owner
        self.inv_k = 1.0 / stiffness
        self.target = target
        self.planar = planar
        self.m = 2 if planar else 3
        self.links = _Links(owner, links)
        self.chain = chain
        T = X.shape[0]
        if chain is None or chain.X.shape[1] == 0:
            self.chain = None
            self.sag0 = np.zeros_like(Z)
            return
        c = chain.compliance[None, :]
        ax, ay = chain.ax, chain.ay
        w = chain.Y * ax - chain.X * ay
        self.w = w
        self.S = {"bb": _suffix(c * ay * ay), "bw": _suffix(c * ay * w), "ww": _suffix(c * w * w)}
        if not planar:
            self.S.update(aa=_suffix(c * ax * ax), ab=_suffix(c * ax * ay), aw=_suffix(c * ax * w))
        self.Jp = chain.X.shape[1] + 1
        self.flat = {k: v.ravel() for k, v in self.S.items()}
        self.sag0 = self.sag(chain.tau0, np.arange(T))

    # -- the chain's response

    def torque(self, N: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(R, J) joint torques with normal forces N (R, P) at ``rows``."""
        ch = self.chain
        assert ch is not None
        J = ch.X.shape[1]
        X = self.X[rows]
        q0 = np.cumsum(self.links.sum(N), axis=1)[:, :J]
        qx = np.cumsum(self.links.sum(N * X), axis=1)[:, :J]
        tau = ch.tau0[rows] - ch.ay[rows] * qx - self.w[rows] * q0
        if not self.planar:
            qy = np.cumsum(self.links.sum(N * self.Y[rows]), axis=1)[:, :J]
            tau += ch.ax[rows] * qy
        return tau

    def sag(self, tau: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(R, P) m: how far each point moves down (into the floor) as the servos yield to ``tau``."""
        ch = self.chain
        assert ch is not None
        c = ch.compliance[None, :]
        ct = c * tau
        ub = np.take(_suffix(ct * ch.ay[rows]), self.owner, axis=1)
        uw = np.take(_suffix(ct * self.w[rows]), self.owner, axis=1)
        out = -self.X[rows] * ub - uw
        if not self.planar:
            out += self.Y[rows] * np.take(_suffix(ct * ch.ax[rows]), self.owner, axis=1)
        return out

    def flexibility(self, rows: np.ndarray, Xa: np.ndarray, Ya: np.ndarray, oa: np.ndarray) -> np.ndarray:
        """(R, n, n) m/N: B^T C B among the points (R, n) at ``rows``."""
        m = np.maximum(oa[:, :, None], oa[:, None, :]) + (rows * self.Jp)[:, None, None]
        x1, x2 = Xa[:, :, None], Xa[:, None, :]
        f = self.flat
        G = x1 * x2 * np.take(f["bb"], m) + (x1 + x2) * np.take(f["bw"], m) + np.take(f["ww"], m)
        if not self.planar:
            y1, y2 = Ya[:, :, None], Ya[:, None, :]
            G += y1 * y2 * np.take(f["aa"], m) - (y1 * x2 + x1 * y2) * np.take(f["ab"], m) \
                - (y1 + y2) * np.take(f["aw"], m)
        return G


def _frame(Xa: np.ndarray, Ya: np.ndarray, valid: np.ndarray, planar: bool, tol: np.ndarray):
    """Per row: the constraint basis of the loaded points and how many constraints they can hold.

    Returns (u (R, 2), v (R, 2), rank (R,)): unit vectors in the floor plane (u along the points'
    main direction) and 1 (a point), 2 (a line of points) or 3 (a polygon; planar: at most 2);
    tol (R,) m: below this spread the points are one point, or in a line.
    """
    R = Xa.shape[0]
    cnt = np.maximum(valid.sum(axis=1), 1)
    if planar:
        u = np.zeros((R, 2))
        u[:, 0] = 1.0
        v = np.zeros((R, 2))
        v[:, 1] = 1.0
        spread = np.where(valid, Xa, -np.inf).max(axis=1) - np.where(valid, Xa, np.inf).min(axis=1)
        return u, v, np.where(spread > tol, 2, 1)
    mx = np.where(valid, Xa, 0).sum(axis=1) / cnt
    my = np.where(valid, Ya, 0).sum(axis=1) / cnt
    dx, dy = np.where(valid, Xa - mx[:, None], 0), np.where(valid, Ya - my[:, None], 0)
    sxx, syy, sxy = (dx * dx).sum(1) / cnt, (dy * dy).sum(1) / cnt, (dx * dy).sum(1) / cnt
    angle = 0.5 * np.arctan2(2 * sxy, sxx - syy)
    u = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    v = np.stack([-u[:, 1], u[:, 0]], axis=1)
    tr, det = sxx + syy, sxx * syy - sxy * sxy
    disc = np.sqrt(np.maximum(0.25 * tr * tr - det, 0.0))
    big, small = 0.5 * tr + disc, np.maximum(0.5 * tr - disc, 0.0)
    rank = np.where(np.sqrt(big) <= tol, 1, np.where(np.sqrt(small) <= tol, 2, 3))
    return u, v, rank


def _cholesky_solve(H, B: np.ndarray) -> np.ndarray:
    """X with H X = B for many small SPD systems: H (K, K, R) (an array, or nested lists of (R,)
    arrays), B (K, q, R) -> (K, q, R).

    Written as loops over the matrix size with every operation over the R systems at once (for
    the few-point systems here this is several times faster than batched LAPACK calls)."""
    K = len(H)
    L: list[list[np.ndarray]] = [[np.empty(0)] * K for _ in range(K)]
    for j in range(K):
        d = np.array(H[j][j], dtype=float)
        for k in range(j):
            d -= L[j][k] * L[j][k]
        ljj = np.sqrt(np.maximum(d, 1e-300))
        L[j][j] = ljj
        for i in range(j + 1, K):
            x = np.array(H[i][j], dtype=float)
            for k in range(j):
                x -= L[i][k] * L[j][k]
            L[i][j] = x / ljj
    y: list[np.ndarray] = [np.empty(0)] * K
    for i in range(K):
        x = B[i].copy()
        for k in range(i):
            x -= L[i][k] * y[k]
        y[i] = x / L[i][i]
    out = np.empty_like(B)
    for i in range(K - 1, -1, -1):
        x = y[i]
        for k in range(i + 1, K):
            x = x - L[k][i] * out[k]
        out[i] = x / L[i][i]
    return out


def _small_solve(S: np.ndarray, r: np.ndarray) -> np.ndarray:
    """x with S x = r for many 1x1, 2x2 or 3x3 systems: S (m, m, R), r (m, R) -> (m, R)."""
    m = S.shape[0]
    if m == 1:
        return r / np.where(S[0, 0] != 0, S[0, 0], 1.0)
    if m == 2:
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        det = np.where(det != 0, det, 1.0)
        return np.stack([(S[1, 1] * r[0] - S[0, 1] * r[1]) / det, (S[0, 0] * r[1] - S[1, 0] * r[0]) / det])
    c00 = S[1, 1] * S[2, 2] - S[1, 2] * S[2, 1]
    c01 = S[1, 2] * S[2, 0] - S[1, 0] * S[2, 2]
    c02 = S[1, 0] * S[2, 1] - S[1, 1] * S[2, 0]
    det = S[0, 0] * c00 + S[0, 1] * c01 + S[0, 2] * c02
    det = np.where(det != 0, det, 1.0)
    inv = [[c00, S[0, 2] * S[2, 1] - S[0, 1] * S[2, 2], S[0, 1] * S[1, 2] - S[0, 2] * S[1, 1]],
           [c01, S[0, 0] * S[2, 2] - S[0, 2] * S[2, 0], S[0, 2] * S[1, 0] - S[0, 0] * S[1, 2]],
           [c02, S[0, 1] * S[2, 0] - S[0, 0] * S[2, 1], S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]]]
    return np.stack([(inv[i][0] * r[0] + inv[i][1] * r[1] + inv[i][2] * r[2]) / det for i in range(3)])


def _solve_active(P: _Problem, rows: np.ndarray, active: np.ndarray):
    """Equality-constrained split on the loaded sets ``active`` (R, P) at ``rows``.

    Every row's loaded points are packed (padding: a unit row, no load), sets of similar size
    together (``_solve_sets``). A set that cannot hold a moment (one point; points in a line in
    space) keeps the balance it can: the constraints it cannot meet are dropped (their tilt held at
    zero) and what is left over is returned as unbalanced.

    Returns N (R, P), lam (R, 3) (sinkage, tilt along X, tilt along Y) and the unbalanced
    balance (R, 3) in the X/Y basis.
    """
    R, Pn = active.shape
    N = np.zeros((R, Pn))
    lam = np.zeros((R, 3))
    unb = np.zeros((R, 3))
    counts = active.sum(axis=1)
    empty = counts == 0
    unb[empty] = -P.target[rows[empty]]
    for lo, hi in ((1, 3), (4, 6), (7, 10), (11, 16), (17, Pn)):
        sel = np.flatnonzero((counts >= lo) & (counts <= hi))
        if sel.size:
            N[sel], lam[sel], unb[sel, 1:] = _solve_sets(P, rows[sel], active[sel])
    return N, lam, unb


def _solve_sets(P: _Problem, r: np.ndarray, act: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_solve_active`` for the sets ``act`` (G, P) at rows ``r``, packed to the most points in
    any of them: in each set's own basis (u along the points' main direction, v across) the
    constraints it can meet, the KKT system solved by ``_kkt``. Returns N (G, P), lam (G, 3) and
    the unbalanced moments (G, 2) in the X/Y basis."""
    m = P.m
    Pn = act.shape[1]
    idx, valid = (np.ascontiguousarray(a.T) for a in _pack(act.T))  # (G, K)
    G, K = r.size, idx.shape[1]
    Xa = np.take_along_axis(P.X[r], idx, axis=1) * valid
    Ya = np.take_along_axis(P.Y[r], idx, axis=1) * valid
    f = np.where(valid, np.take_along_axis(P.Z[r], idx, axis=1) + np.take_along_axis(P.sag0[r], idx, axis=1), 0.0)
    # (each set's own size: the rank of a set must not depend on the other sets solved with it)
    span = np.maximum(np.maximum(np.abs(Xa).max(axis=1), np.abs(Ya).max(axis=1)), 1e-3)
    u, v, rank = _frame(Xa, Ya, valid, P.planar, 1e-9 * span)
    Xu = Xa * u[:, 0, None] + Ya * u[:, 1, None]
    Yv = Xa * v[:, 0, None] + Ya * v[:, 1, None]
    e = P.target[r]
    eu = e[:, 1] * u[:, 0] + e[:, 2] * u[:, 1]
    ev = e[:, 1] * v[:, 0] + e[:, 2] * v[:, 1]
    both = valid[:, :, None] & valid[:, None, :]
    H = np.where(both, P.flexibility(r, Xa, Ya, P.owner[idx]), 0.0) if P.chain is not None else np.zeros((G, K, K))
    d = np.arange(K)
    H[:, d, d] += np.where(valid, P.inv_k[idx], 1.0)
    keep = np.arange(m)[None, :] < rank[:, None]  # the constraints this set can meet
    E = np.stack([valid.astype(float), Xu, Yv][:m], axis=1) * keep[:, :, None]  # (G, m, K)
    ek = np.stack([e[:, 0], eu, ev][:m], axis=1) * keep
    Nn, lk_m = _kkt(H, E, ek, f, keep)
    Nn *= valid
    lk = np.zeros((G, 3))
    lk[:, :m] = lk_m
    Ng = np.zeros((G, Pn))
    gi, gk = np.nonzero(valid)
    Ng[gi, idx[gi, gk]] = Nn[gi, gk]
    lam = np.stack([lk[:, 0], lk[:, 1] * u[:, 0] + lk[:, 2] * v[:, 0], lk[:, 1] * u[:, 1] + lk[:, 2] * v[:, 1]], axis=1)
    # what a single point (or a line of points in space) cannot hold
    du = np.where(rank < 2, (Nn * Xu).sum(axis=1) - eu, 0.0)
    dv = np.where(rank < 3, (Nn * Yv).sum(axis=1) - ev, 0.0) if not P.planar else 0.0
    unb = np.stack([du * u[:, 0] + dv * v[:, 0], du * u[:, 1] + dv * v[:, 1]], axis=1)
    return Ng, lam, unb


def _kkt(H: np.ndarray, E: np.ndarray, ek: np.ndarray, f: np.ndarray,
         keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forces and multipliers of many small KKT systems: minimise ``N H N / 2 + f N`` subject to
    ``E N = ek`` (H (G, K, K) the points' flexibility, servos' yield and floor springs; E (G, m, K)
    the balance rows, zero where a constraint is dropped: ``keep`` (G, m)). ``N = H^-1 (E^T lam -
    f)`` with ``(E H^-1 E^T) lam = ek + E H^-1 f`` (the Schur complement; H by a vectorised
    Cholesky for few points, batched LAPACK for more). Returns N (G, K) and lam (G, m)."""
    m = E.shape[1]
    K = H.shape[1]
    rhs = np.concatenate([np.swapaxes(E, 1, 2), f[:, :, None]], axis=2)  # (G, K, m + 1)
    if K <= 8:
        Y = np.moveaxis(_cholesky_solve(np.moveaxis(H, 0, -1), np.moveaxis(rhs, 0, -1)), -1, 0)
    else:
        Y = np.linalg.solve(H, rhs)
    S = E @ Y[:, :, :m]  # (G, m, m)
    S[:, np.arange(m), np.arange(m)] += np.where(keep, 0.0, 1.0)
    rr = ek + (E @ Y[:, :, m:])[..., 0]
    lk_m = _small_solve(np.moveaxis(S, 0, -1), rr.T).T  # (G, m)
    return (Y[:, :, :m] @ lk_m[..., None])[..., 0] - Y[:, :, m], lk_m


def _tip_toward(P: _Problem, rows: np.ndarray, gaps: np.ndarray, unb: np.ndarray, cand: np.ndarray,
                active: np.ndarray, N: np.ndarray) -> np.ndarray:
    """Where the loaded points cannot hold the moment, the candidate the body tips onto first:
    rotating about the loaded points' centre of load toward the unbalanced moment, the point
    with the smallest gap per lever. Returns (R, P) bool of points to add."""
    need = np.hypot(unb[:, 1], unb[:, 2]) > 1e-9 * (1.0 + np.abs(P.target[rows, 0]))
    add = np.zeros_like(active)
    if not need.any():
        return add
    r = np.flatnonzero(need)
    Nsum = np.maximum(N[r].sum(axis=1), 1e-300)
    cx = (N[r] * P.X[rows[r]]).sum(axis=1) / Nsum
    cy = (N[r] * P.Y[rows[r]]).sum(axis=1) / Nsum
    # the moment is short by -unb: the body tips toward the direction (-unb_x, -unb_y)
    dx, dy = -unb[r, 1], -unb[r, 2]
    norm = np.maximum(np.hypot(dx, dy), 1e-300)
    lever = ((P.X[rows[r]] - cx[:, None]) * dx[:, None] + (P.Y[rows[r]] - cy[:, None]) * dy[:, None]) / norm[:, None]
    ok = cand[r] & ~active[r] & (lever > 1e-6)
    score = np.where(ok, np.maximum(gaps[r], 0.0) / np.where(ok, lever, 1.0), np.inf)
    best = score.argmin(axis=1)
    has = np.isfinite(score[np.arange(len(r)), best])
    add[r[has], best[has]] = True
    return add


def split_normals(X: np.ndarray, Y: np.ndarray, Z: np.ndarray, owner: np.ndarray, stiffness: np.ndarray,
                  load: np.ndarray, moment: np.ndarray, chain: Chain | None, planar: bool, links: int,
                  reach: float, active: np.ndarray | None = None, iterations: int = 40) -> Split:
    """Normal forces on contact points by the compliant floor and the servos' yield (module notes).

    X, Y, Z: (T, P) m rest coordinates of the points (Z above the rest plane); owner (P,) their
    links (grouped); stiffness (P,) N/m floor springs; load (T,) N the total normal force needed;
    moment (T, 2) N m the needed sum N X and sum N Y (planar: the first only); chain: the joints
    (None: a rigid body on the springs); reach: m, points more than this above the lowest cannot
    be reached by the body's sag; active: (T, P) a first guess of the loaded points.

    The loaded sets by the primal-dual exchange (``_exchange``) at every instant at once; the
    instants it does not settle in ``iterations`` rounds, or that come back to a set they had in
    the one-at-a-time rounds (a cycle), are finished by ``_finish_primal`` and carried on to the
    optimum by ``_optimum`` (the problem is strictly convex: one optimum, so nearby inputs give
    nearby forces). Each instant's course is its own: none depends on the others solved with it.
    Bodies of more than ``ELASTIC_LINKS`` links share their load on the floor's springs alone here
    (the planar split has no such limit).
    """
    T, Pn = Z.shape
    m = 2 if planar else 3
    if links > ELASTIC_LINKS:
        chain = None  # a very long body: the floor's springs alone share its load
    target = np.zeros((T, 3))
    target[:, 0] = np.maximum(load, 0.0)
    target[:, 1:m] = moment[:, :m - 1]
    prob = _Problem(X, Y, Z, owner, stiffness, target, chain, planar, links)
    zmin = Z.min(axis=1, keepdims=True)
    cand = zmin + max(reach, 4 * FLOOR_SINK) > Z
    if active is None:
        active = zmin + 4 * FLOOR_SINK > Z
    active = active & cand
    N = np.zeros((T, Pn))
    floor = np.zeros((T, 3))
    unbalanced = np.zeros((T, 3))
    loaded = target[:, 0] > 0
    unbalanced[~loaded] = -target[~loaded]
    todo = np.flatnonzero(loaded)
    seen: dict[int, set[bytes]] = {}  # the sets each instant had in the one-at-a-time rounds
    cycling: list[int] = []  # instants whose one-at-a-time exchange came back to a set: it cycles
    for it in range(iterations):
        if todo.size == 0:
            break
        A = active[todo]
        Nt, lam, unb = _solve_active(prob, todo, A)
        new = _exchange(prob, todo, A, Nt, lam, unb, cand[todo], it)
        done = (new == A).all(axis=1)
        N[todo] = Nt
        floor[todo] = lam
        unbalanced[todo] = unb
        active[todo] = new
        if it >= _ONE_AT_A_TIME:
            _cycles(seen, todo, new, done, cycling)
        todo = todo[~done]
    todo = np.concatenate([todo, np.array(cycling, dtype=todo.dtype)]) if cycling else todo
    if todo.size:
        first = _finish_primal(prob, todo, cand[todo])
        N[todo], floor[todo], unbalanced[todo] = _optimum(prob, todo, cand[todo], *first)
    torque = prob.torque(N, np.arange(T)) if prob.chain is not None else None
    return Split(N, N > 0, unbalanced, floor, torque)


#: from this round of ``split_normals``' exchange on, points move one at a time
_ONE_AT_A_TIME = 12


def _cycles(seen: dict[int, set[bytes]], todo: np.ndarray, new: np.ndarray, done: np.ndarray,
            cycling: list[int]) -> None:
    """The instants ``todo`` whose next set ``new`` (R, P) is one they had before in the
    one-at-a-time rounds (``seen``, updated): they would cycle; marked ``done`` and listed in
    ``cycling`` (in place), for the primal method."""
    for i in np.flatnonzero(~done).tolist():
        key, sets = np.packbits(new[i]).tobytes(), seen.setdefault(int(todo[i]), set())
        if key in sets:
            cycling.append(int(todo[i]))
            done[i] = True
        sets.add(key)


def _exchange(P: _Problem, rows: np.ndarray, A: np.ndarray, Nt: np.ndarray, lam: np.ndarray, unb: np.ndarray,
              cand: np.ndarray, it: int) -> np.ndarray:
    """The next loaded sets (R, P) after round ``it`` of the primal-dual exchange at ``rows``: the
    points whose force went negative out, those the sag pushes into the floor in (and the one the
    body tips onto where the set cannot hold the moment, ``_tip_toward``). From round 3 on points
    out, else points in (the full exchange can cycle); from round 12 one at a time."""
    tol_n = 1e-10 * P.target[rows, :1]
    sag = P.sag(P.torque(Nt, rows), rows) if P.chain is not None else 0.0
    gaps = P.Z[rows] + sag - (lam[:, :1] + lam[:, 1:2] * P.X[rows] + lam[:, 2:3] * P.Y[rows])
    drop = A & (Nt <= tol_n)
    grow = cand & ~A & (gaps < -1e-10)
    grow |= _tip_toward(P, rows, gaps, unb, cand, A, Nt)
    if it >= 3:
        out = drop.any(axis=1)
        grow &= ~out[:, None]
        if it >= _ONE_AT_A_TIME:
            rr = np.arange(rows.size)
            worst = np.where(drop, Nt, np.inf).argmin(axis=1)
            most = np.where(grow, gaps, np.inf).argmin(axis=1)
            pick = grow.any(axis=1)
            drop = np.zeros_like(drop)
            drop[rr[out], worst[out]] = True
            grow = np.zeros_like(grow)
            grow[rr[pick], most[pick]] = True
    return (A & ~drop) | grow


def _finish_primal(P: _Problem, rows: np.ndarray, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The instants the loaded-set search left unsettled: the loaded set of the primal method
    (``_primal``), its equality-constrained split taken where every force stays >= 0 (else the
    primal method's forces, floor unknown: 0). Returns N (R, P), floor (R, 3), unbalanced (R, 3)."""
    Np, _ = _primal(P, rows, cand)
    Nt, lam, unb = _solve_active(P, rows, Np > 0)
    good = (Nt >= -1e-9 * P.target[rows, :1]).all(axis=1)
    return np.where(good[:, None], np.maximum(Nt, 0.0), Np), np.where(good[:, None], lam, 0.0), unb


def _optimum(P: _Problem, rows: np.ndarray, cand: np.ndarray, N: np.ndarray, floor: np.ndarray, unb: np.ndarray,
             rounds: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The primal method's answers (N, floor, unbalanced at ``rows``) carried on to the optimum
    by a primal active-set method with the balance held exactly: solve on the loaded set; where a
    force goes negative step back to the first one that reaches zero and unload it, else load the
    candidate of most negative gap; until no force is negative and no gap (the KKT conditions).
    The energy falls every round, so it cannot cycle, and the problem being strictly convex (the
    floor's springs), the answer is its one optimum, not one of several sets the exchange or the
    penalty method can stop at for inputs a rounding apart. Only balanced answers are carried
    on, and only while every set on the way holds the whole balance (a set that drops a
    constraint would give up the balance): an instant that stops on the way keeps the last set's
    solution it had with no force negative (the steps between are not returned)."""
    floor, unb = floor.copy(), unb.copy()
    out, N = N.copy(), N.copy()  # the last solution of each instant at a set; where it steps
    scale = 1.0 + np.abs(P.target[rows, :1])
    live = np.flatnonzero((np.abs(unb) <= 1e-9 * scale).all(axis=1) & (N >= 0).all(axis=1) & (N > 0).any(axis=1))
    A = N > 0
    for _ in range(rounds):
        if live.size == 0:
            break
        r = rows[live]
        Nt, lam, un = _solve_active(P, r, A[live])
        holds = (np.abs(un) <= 1e-9 * scale[live]).all(axis=1)
        tol_n = 1e-12 * scale[live]
        neg = A[live] & (Nt < -tol_n)
        back = holds & neg.any(axis=1)
        if back.any():  # step toward the set's solution until the first force reaches zero
            b = live[back]
            Nb, Tb, nb = N[b], Nt[back], neg[back]
            ratio = np.where(nb, Nb / np.where(nb, Nb - Tb, 1.0), np.inf)
            k = ratio.argmin(axis=1)
            a = np.clip(ratio[np.arange(b.size), k], 0.0, 1.0)[:, None]
            Nb = np.maximum(Nb + a * (Tb - Nb), 0.0)
            Nb[np.arange(b.size), k] = 0.0
            N[b] = Nb
            A[b, k] = False
        at = holds & ~neg.any(axis=1)
        if at.any():
            g = live[at]
            Ng = np.maximum(Nt[at], 0.0)
            N[g], out[g], floor[g], unb[g] = Ng, Ng, lam[at], un[at]
            A[g] = Ng > 0
            sag = P.sag(P.torque(Ng, rows[g]), rows[g]) if P.chain is not None else 0.0
            lg = lam[at]
            gaps = P.Z[rows[g]] + sag - (lg[:, :1] + lg[:, 1:2] * P.X[rows[g]] + lg[:, 2:3] * P.Y[rows[g]])
            gaps = np.where(cand[g] & ~A[g], gaps, np.inf)
            k = gaps.argmin(axis=1)
            grow = gaps[np.arange(g.size), k] < -1e-12
            A[g[grow], k[grow]] = True
            at[np.flatnonzero(at)[~grow]] = False  # at the optimum
        live = live[back | at]
    return out, floor, unb


def _primal(P: _Problem, rows: np.ndarray, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The instants the primal-dual iteration left unsettled, by a primal active-set method on
    the bound constraints (it cannot cycle), with the balance as a stiff penalty (so the body's
    balance is met where it can be and the rest is left unbalanced). Returns (N (R, P), unbalanced).

    Every instant's problem is packed (its candidates, at most the 24 lowest; padding: a unit
    diagonal, never free) and the method runs over all of them at once (``_nonnegative``)."""
    R, Pn = cand.shape
    N = np.zeros((R, Pn))
    unb = np.zeros((R, 3))
    m = P.m
    if R == 0:
        return N, unb
    over = np.flatnonzero(cand.sum(axis=1) > 24)
    if over.size:  # the 24 lowest: a primal method is for the few stubborn instants
        cand = cand.copy()
        low = np.argsort(np.where(cand[over], P.Z[rows[over]], np.inf), axis=1, kind="stable")[:, :24]
        cand[over] = False
        cand[over[:, None], low] = True
    idx, valid = (np.ascontiguousarray(a.T) for a in _pack(cand.T))  # (R, K)
    counts = cand.sum(axis=1)
    n = idx.shape[1]
    Xa = np.take_along_axis(P.X[rows], idx, axis=1) * valid
    Ya = np.take_along_axis(P.Y[rows], idx, axis=1) * valid
    both = valid[:, :, None] & valid[:, None, :]
    if P.chain is not None:
        H = np.where(both, P.flexibility(rows, Xa, Ya, P.owner[idx]), 0.0)
    else:
        H = np.zeros((R, n, n))
    d = np.arange(n)
    H[:, d, d] += np.where(valid, P.inv_k[idx], 0.0)
    E = np.stack([valid.astype(float), Xa, Ya][:m], axis=1)  # (R, m, n)
    e = P.target[rows, :m]
    scale = np.abs(H[:, d, d]).max(axis=1) * 1e-7
    span = np.maximum(np.abs(E[:, 1:]).max(axis=(1, 2)), 1e-3) if m > 1 else np.ones(R)
    w = 1.0 / (scale[:, None] * np.concatenate([np.ones((R, 1)), np.repeat((span ** -2)[:, None], m - 1, axis=1)],
                                                axis=1))  # (R, m)
    Q = H + np.einsum("rmi,rm,rmj->rij", E, w, E)
    Q[:, d, d] += np.where(valid, 0.0, 1.0)
    Q = np.where(both | (d[:, None] == d[None, :]), Q, 0.0)
    f = np.take_along_axis(P.Z[rows], idx, axis=1) + np.take_along_axis(P.sag0[rows], idx, axis=1)
    q = np.where(valid, f - np.einsum("rmi,rm->ri", E, w * e), 0.0)
    x = _nonnegative(Q, q, valid, counts)
    ri, ki = np.nonzero(valid)
    N[ri, idx[ri, ki]] = x[ri, ki]
    none = counts == 0
    unb[:, :m] = np.einsum("rmi,ri->rm", E, x) - e
    unb[none, :m] = -e[none]
    return N, unb


def _nonnegative(Q: np.ndarray, q: np.ndarray, valid: np.ndarray, n: np.ndarray) -> np.ndarray:
    """x >= 0 minimising ``x Q x / 2 + q x`` for many small problems at once: Q (R, K, K) SPD, q (R, K),
    valid (R, K) the variables (the others stay 0), n (R,) how many.

    A primal active-set method (Lawson-Hanson): from x = 0, free the variable of most negative
    gradient; solve on the free set; step back to the first bound a negative component crosses
    and fix it there, until the free set's solution is >= 0; again until no gradient is negative
    (at most 4 n + 10 frees, n + 1 steps back after each). Each round takes one step of every
    problem not yet done, with one batched solve (fixed variables: unit rows)."""
    R, K = q.shape
    x = np.zeros((R, K))
    free = np.zeros((R, K), dtype=bool)
    tol = 1e-14 * (1.0 + np.abs(q).max(axis=1))
    outer = np.zeros(R, dtype=np.int64)
    inner = np.zeros(R, dtype=np.int64)
    adding = np.ones(R, dtype=bool)
    live = n > 0
    while live.any():
        a = np.flatnonzero(live & adding)
        if a.size:
            spent = outer[a] >= 4 * n[a] + 10
            live[a[spent]] = False
            a = a[~spent]
            outer[a] += 1
            grad = np.einsum("rij,rj->ri", Q[a], x[a]) + q[a]
            cin = ~free[a] & valid[a] & (grad < -tol[a, None])
            has = cin.any(axis=1)
            live[a[~has]] = False
            a, cin, grad = a[has], cin[has], grad[has]
            free[a, np.argmin(np.where(cin, grad, np.inf), axis=1)] = True
            adding[a] = False
            inner[a] = 0
        s = np.flatnonzero(live & ~adding)
        if s.size == 0:
            continue
        tired = inner[s] >= n[s] + 1
        adding[s[tired]] = True
        s = s[~tired]
        if s.size == 0:
            continue
        F = free[s]
        y = _lstsq(Q[s], np.where(F, -q[s], 0.0), F)
        neg = F & (y < 0)
        ok = ~neg.any(axis=1)
        x[s[ok]] = y[ok]
        adding[s[ok]] = True
        b = np.flatnonzero(~ok)
        if b.size:
            r = s[b]
            xb, yb, nb = x[r], y[b], neg[b]
            ratio = np.where(nb, xb / np.where(nb, xb - yb, 1.0), np.inf)
            k = np.argmin(ratio, axis=1)
            xb = xb + ratio[np.arange(b.size), k][:, None] * (yb - xb)
            free[r, k] = False
            xb[np.arange(b.size), k] = 0.0
            x[r] = np.maximum(xb, 0.0)
            inner[r] += 1
    return x


def _lstsq(Q: np.ndarray, b: np.ndarray, F: np.ndarray) -> np.ndarray:
    """y with y_F the least-squares solution of Q_FF y_F = b_F (singular values below machine
    precision times the size dropped, as ``np.linalg.lstsq``) and 0 elsewhere, for many systems:
    Q (R, K, K) symmetric, b (R, K), F (R, K) bool. The fixed rows are set apart with a unit diagonal
    scaled to Q's largest entry (so they neither set nor fall below the cut-off)."""
    K = b.shape[1]
    eye = np.eye(K, dtype=bool)
    M = np.where(F[:, :, None] & F[:, None, :], Q, 0.0)
    big = np.abs(M).max(axis=(1, 2))
    M[:, eye] = np.where(F, M[:, eye], np.where(big > 0, big, 1.0)[:, None])
    u, sv, vt = np.linalg.svd(M)
    cut = np.finfo(float).eps * F.sum(axis=1)[:, None] * sv[:, :1]
    inv = np.where(sv > cut, 1.0 / np.where(sv > 0, sv, 1.0), 0.0)
    c = np.einsum("rki,rk->ri", u, b) * inv
    return np.where(F, np.einsum("rik,ri->rk", vt, c), 0.0)


# ------------------------------------------------------------------------------ planar bodies
#
# The same split for a body bent in its vertical plane, written for speed: every per-point and
# per-joint array is laid out (points or joints, time) so that each operation runs over the long
# time axis, and the small dimensions (points of a loaded set, joints, links) are explicit loops.


def _by_rows(v: np.ndarray) -> bool:
    """Sum along the first axis of ``v`` (J, R) a row at a time (else by ``np.cumsum``): a row
    addition costs a few microseconds of call, cumsum ~10x as much per element as an addition."""
    return v.ndim == 1 or v.shape[1] >= 128


def _suffix_rows(v: np.ndarray) -> np.ndarray:
    """(J + 1, R) suffix sums over the rows of ``v`` (J, R): out[j] = sum_{j' >= j} v[j'], out[J] = 0.

    (A loop over rows where the rows are long: numpy's cumsum along the first axis costs ~10x a
    row addition per element.)"""
    J = v.shape[0]
    out = np.zeros((J + 1, *v.shape[1:]))
    if J and not _by_rows(v):
        np.cumsum(v[::-1], axis=0, out=out[J - 1::-1])
        return out
    for j in range(J - 1, -1, -1):
        np.add(out[j + 1], v[j], out=out[j])
    return out


def _suffix_stack(v: np.ndarray) -> np.ndarray:
    """``_suffix_rows`` of both halves of ``v`` (2, J, R) at once: (2, J + 1, R)."""
    J = v.shape[1]
    out = np.zeros((2, J + 1, *v.shape[2:]))
    if J and not _by_rows(v[0]):
        for i in range(2):
            np.cumsum(v[i, ::-1], axis=0, out=out[i, J - 1::-1])
        return out
    for j in range(J - 1, -1, -1):
        np.add(out[:, j + 1], v[:, j], out=out[:, j])
    return out


class _PlanarProblem:
    """The planar split's data in (points | joints, time) layout."""

    X: np.ndarray
    Z: np.ndarray
    ay: np.ndarray
    cp: np.ndarray
    Xj: np.ndarray
    S2: np.ndarray
    S1: np.ndarray
    S0: np.ndarray
    tau0: np.ndarray
    compliance: np.ndarray
    chain: LineChain | None
    _f0: np.ndarray | None

    def __init__(self, X, Z, owner, stiffness, load, moment, chain: LineChain | None, links: int,
                 like: _PlanarProblem | None = None):
        """X, Z (P, T), the chain's X, tau0 (J, T) and ay (J,). ``like``: a problem of the same body
        and poses (only the loads differ): its geometry is reused."""
        same = like is not None and like.X.shape == X.shape and (like.chain is None) == (chain is None)
        self.X = like.X if like is not None and same else np.ascontiguousarray(X)  # (P, T)
        self.Z = like.Z if like is not None and same else np.ascontiguousarray(Z)
        self._f0 = None
        self.owner = owner
        self.sorted_owner = bool(np.all(np.diff(owner) >= 0))
        self.stiffness = stiffness
        self.inv_k = 1.0 / stiffness
        self.links = links
        self.load = np.maximum(load, 0.0)
        self.moment = moment
        self.chain = chain
        if chain is None or chain.X.shape[1] == 0:
            self.chain = None
            self.sag0 = np.zeros_like(self.Z)
            return
        if like is not None and same:
            self.ay, self.cp, self.Xj, self.S2, self.S1, self.S0 = like.ay, like.cp, like.Xj, like.S2, like.S1, like.S0
        else:
            self.ay = chain.ay  # (J,)
            self.cp = chain.compliance * self.ay
            self.Xj = np.ascontiguousarray(chain.X)  # (J, T)
            self.S2 = _suffix_rows(self.cp[:, None])[:, 0]  # (J + 1,)
            v = np.empty((2, *self.Xj.shape))
            np.multiply(-self.cp[:, None], self.Xj, out=v[0])
            np.multiply(self.cp[:, None] * self.Xj, self.Xj, out=v[1])
            self.S1, self.S0 = _suffix_stack(v)  # (J + 1, T) each
        self.tau0 = np.ascontiguousarray(chain.tau0)
        self.compliance = chain.compliance
        self._f0 = self.sag(self.tau0, slice(None), plus=self.Z)  # Z + sag0, in one buffer

    @property
    def f0(self) -> np.ndarray:
        """(P, T) m: each point's gap to the rest plane with the servos yielding to the loads
        without floor forces (the KKT system's right-hand side)."""
        if self._f0 is None:  # (no chain: no sag)
            self._f0 = self.Z + self.sag0
        return self._f0

    def _yield_sums(self, tau: np.ndarray, cols: np.ndarray | slice) -> tuple[np.ndarray, np.ndarray]:
        """(J + 1, R) each: suffix sums over the joints of ``c tau`` and ``c tau X_j``."""
        J, R = tau.shape
        v = np.empty((2, J, R))
        np.multiply(self.cp[:, None], tau, out=v[0])
        np.multiply(v[0], self.Xj[:, cols], out=v[1])
        out = _suffix_stack(v)
        return out[0], out[1]

    def sag(self, tau: np.ndarray, cols: np.ndarray | slice, plus: np.ndarray | None = None) -> np.ndarray:
        """(P, R) m each point rises as the servos yield to ``tau`` (J, R) at samples ``cols``
        (plus: (P, R) added to it)."""
        ub, uw = self._yield_sums(tau, cols)
        X = self.X[:, cols]
        if self.owner.size == 2 * self.links:  # two corners per link: broadcast over the pairs
            R = X.shape[1]
            out = X.reshape(self.links, 2, R) * ub[:, None, :]
            np.subtract(uw[:, None, :], out, out=out)
            out = out.reshape(2 * self.links, R)
        else:
            out = uw[self.owner] - X * ub[self.owner]
        if plus is not None:
            out += plus
        return out

    def gaps(self, tau: np.ndarray, cols: np.ndarray | slice, lam: np.ndarray) -> np.ndarray:
        """(P, R) m each point's height above the loaded body's floor (the plane ``lam`` (2, R):
        sinkage and tilt) with the servos yielding to ``tau`` (J, R): negative where it would be
        pushed into the floor. ``Z + sag(tau) - lam0 - lam1 X`` in as few passes as possible."""
        ub, uw = self._yield_sums(tau, cols)
        X, Z = self.X[:, cols], self.Z[:, cols]
        if self.owner.size == 2 * self.links:  # two corners per link: broadcast over the pairs
            R = X.shape[1]
            L = self.links
            out = Z.reshape(L, 2, R) + (uw - lam[0])[:, None, :]
            out -= X.reshape(L, 2, R) * (ub + lam[1])[:, None, :]
            return out.reshape(2 * L, R)
        return Z + (uw - lam[0])[self.owner] - X * (ub + lam[1])[self.owner]

    def torque(self, Nf: np.ndarray, cols: np.ndarray | slice) -> np.ndarray:
        """(J, R) N m joint torques with forces Nf (P, R) on the points at samples ``cols``."""
        L = self.links
        J = L - 1
        NX = Nf * self.X[:, cols]
        q = np.empty((2, L, Nf.shape[1]))  # per link: the force and its moment sum N X
        if self.owner.size == 2 * L:  # two corners per link
            np.add(Nf[0::2], Nf[1::2], out=q[0])
            np.add(NX[0::2], NX[1::2], out=q[1])
        else:  # chain points: point k belongs to link max(k - 1, 0)
            q[0], q[1] = Nf[1:], NX[1:]
            q[0, 0] += Nf[0]
            q[1, 0] += NX[0]
        if not _by_rows(Nf):
            np.cumsum(q, axis=1, out=q)
        else:  # prefix sums over the head-side links of each joint (both at once)
            for j in range(1, J):
                np.add(q[:, j - 1], q[:, j], out=q[:, j])
        q0, qx = q[0], q[1]
        pitch = self.ay != 0
        load = qx[:J] - self.Xj[:, cols] * q0[:J]
        return self.tau0[:, cols] - (load if pitch.all() else np.where(pitch[:, None], load, 0.0))

    def solve(self, A: np.ndarray, cols: np.ndarray):
        """The equality-constrained split on the loaded sets A (P, R) at samples ``cols``.

        Returns (N (P, R), lam (2, R), unbalanced moment (R,)). With the servos' yield, by the
        chain's own structure in O(points) per set (``_solve_chain``); a rigid body on the springs
        (no chain) is the diagonal case (``_solve_floor``)."""
        P, R = A.shape
        counts = A.sum(axis=0)
        Nf = np.zeros((P, R))
        lam = np.zeros((2, R))
        unb = np.zeros(R)
        if self.chain is None:
            groups: tuple[tuple[int, int, Callable[..., tuple]], ...] = ((0, P, self._solve_floor),)
        elif not self.sorted_owner:
            groups = ((0, P, self._solve_big),)
        else:  # many sets: those of similar size together (a padded point costs as much as a loaded one)
            cuts = (0, 2, 4, 8, 16, 32, 64) if R > 512 else (0,)
            groups = tuple((lo + (lo > 0), hi, self._solve_chain) for lo, hi in zip(cuts, (*cuts[1:], P), strict=True))
        bits = _col_bits(A)
        for lo, hi, how in groups:
            sel = np.flatnonzero((counts >= lo) & (counts <= hi))
            if sel.size == 0:
                continue
            if bits is not None:
                idx, valid = _unpack_bits(bits[sel], max(int(counts[sel].max()), 1))
            else:
                idx, valid = _pack(A[:, sel])
            c = cols[sel]
            at = idx * self.X.shape[1] + c  # flat (point, sample) indices: one gather each
            Xk = np.take(self.X, at) * valid
            fk = np.take(self.f0, at) * valid
            Nk, lk, ub = how(idx, valid, Xk, fk, self.owner[idx], self.load[c], self.moment[c], c)
            Nf.ravel()[(idx * R + sel)[valid]] = Nk[valid]
            lam[:, sel] = lk
            unb[sel] = ub
        return Nf, lam, unb

    def _solve_chain(self, idx, valid, Xk, fk, ok, e0, e1, cols):
        """The loaded sets' system by its structure: for points a <= b in order along the body the
        flexibility is ``u_a . M_b u_b`` (u = (X, 1); M_b the 2 x 2 suffix sums over the joints
        beyond b's link), a semiseparable matrix plus the floor's diagonal. Its Cholesky factor is
        semiseparable too, ``L_ab = p_a . g_b`` (p_a = M_a u_a), found with a 2 x 2 running sum
        G = sum g g^T; forward and back substitution carry 2-vectors. O(K) per set, every
        operation over the R sets at once."""
        K, R = idx.shape
        at = ok * self.S1.shape[1] + cols
        S2, S1, S0 = self.S2[ok], np.take(self.S1, at), np.take(self.S0, at)
        p0 = (S2 * Xk + S1) * valid  # p = M u (Xk is 0 on padding)
        p1 = (S1 * Xk + S0) * valid
        E0 = valid.astype(float)
        diag = np.where(valid, self.inv_k[idx], 1.0) + Xk * p0 + p1
        two = _two(Xk, valid)
        E1 = Xk * two
        rhs = np.stack([E0, E1, fk], axis=1)  # (K, 3, R)
        G00, G01, G11 = np.zeros(R), np.zeros(R), np.zeros(R)
        s0, s1 = np.zeros((3, R)), np.zeros((3, R))  # sum g y over the points before
        lkk = np.empty((K, R))
        g0, g1 = np.empty((K, R)), np.empty((K, R))
        y = np.empty((K, 3, R))
        for k in range(K):
            a, b = p0[k], p1[k]
            q0 = G00 * a + G01 * b
            q1 = G01 * a + G11 * b
            d = np.sqrt(np.maximum(diag[k] - a * q0 - b * q1, 1e-300))
            lkk[k] = d
            g0[k] = (Xk[k] - q0) / d
            g1[k] = (E0[k] - q1) / d
            G00 += g0[k] * g0[k]
            G01 += g0[k] * g1[k]
            G11 += g1[k] * g1[k]
            y[k] = (rhs[k] - a * s0 - b * s1) / d
            s0 += g0[k] * y[k]
            s1 += g1[k] * y[k]
        t0, t1 = np.zeros((3, R)), np.zeros((3, R))  # sum p x over the points after
        for k in range(K - 1, -1, -1):
            y[k] -= g0[k] * t0 + g1[k] * t1
            y[k] /= lkk[k]
            t0 += p0[k] * y[k]
            t1 += p1[k] * y[k]
        return _schur(y, E0, E1, Xk, valid, two, e0, e1)

    def _solve_big(self, idx, valid, Xk, fk, ok, e0, e1, cols):
        """The same system with batched LAPACK, for points not in order along the body."""
        K, R = idx.shape
        if self.chain is not None:
            mab = np.maximum(ok[:, None, :], ok[None, :, :])
            c2 = np.broadcast_to(cols, mab.shape)
            G = Xk[:, None] * Xk[None, :] * self.S2[mab] + (Xk[:, None] + Xk[None, :]) * self.S1[mab, c2] \
                + self.S0[mab, c2]
            G = np.where(valid[:, None] & valid[None, :], G, 0.0)
        else:
            G = np.zeros((K, K, R))
        d = np.arange(K)
        G[d, d] += np.where(valid, self.inv_k[idx], 1.0)
        two = _two(Xk, valid)
        E0 = valid.astype(float)
        E1 = Xk * two
        rhs = np.stack([E0, E1, fk], axis=1)  # (K, 3, R)
        Y = np.moveaxis(np.linalg.solve(np.moveaxis(G, -1, 0), np.moveaxis(rhs, -1, 0)), 0, -1)
        return _schur(Y, E0, E1, Xk, valid, two, e0, e1)

    def _solve_floor(self, idx, valid, Xk, fk, ok, e0, e1, cols):
        """Many loaded points: the floor's springs alone (H diagonal), O(points)."""
        k = np.where(valid, 1.0 / self.inv_k[idx], 0.0)
        two = _two(Xk, valid)
        E0 = valid.astype(float)
        E1 = Xk * two
        Y = np.stack([E0 * k, E1 * k, fk * k], axis=1)  # H^-1 applied: k times
        return _schur(Y, E0, E1, Xk, valid, two, e0, e1)


#: times a word of eight 0/1 bytes (little-endian): the eight flags as the bits of its top byte
_GATHER = np.uint64(0x0102040810204080)


def _col_bits(mask: np.ndarray) -> np.ndarray | None:
    """(R,) uint64: bit p set where ``mask`` (P, R) is True in row p; None for P > 52 (the bits
    are read back through float64, ``_unpack_bits``).

    Each column's flags are laid out as bytes (0 or 1) in 64-bit words, eight to a word; a
    multiplication gathers a word's eight into one byte (no carries: every product lands on a bit
    of its own), and the bytes are or-ed into place."""
    P, R = mask.shape
    if P > 52:
        return None
    words = max((P + 7) // 8, 1)
    flags = np.zeros((R, 8 * words), dtype=np.uint8)
    flags[:, :P] = mask.T
    gathered = (flags.view(np.uint64) * _GATHER) >> np.uint64(56)  # (R, words)
    bits = gathered[:, 0].copy()
    for w in range(1, words):
        bits |= gathered[:, w] << np.uint64(8 * w)
    return bits


def _unpack_bits(bits: np.ndarray, K: int) -> tuple[np.ndarray, np.ndarray]:
    """``_pack`` from ``_col_bits``: the set bits of each column, lowest first, (K, R) each."""
    R = bits.size
    idx = np.zeros((K, R), dtype=np.int64)
    valid = np.zeros((K, R), dtype=bool)
    b = bits.copy()
    for k in range(K):
        low = b & np.negative(b)  # the lowest set bit
        np.not_equal(low, 0, out=valid[k])
        e = low.astype(np.float64).view(np.int64) >> 52  # its biased exponent
        e -= 1023
        np.maximum(e, 0, out=idx[k])
        b ^= low
    return idx, valid


def _pack(mask: np.ndarray, counts: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per column the row indices of the True entries of ``mask`` (P, R), padded: (index, valid),
    (K, R) each, K the most in any column (>= 1); counts: (R,) the True entries per column, when
    known. (For a (T, P) mask: ``_pack(mask.T)``, transposed back.)"""
    R = mask.shape[1]
    bits = _col_bits(mask) if R else None
    if bits is not None:
        counts = mask.sum(axis=0) if counts is None else counts
        return _unpack_bits(bits, max(int(counts.max()), 1))
    ti, pi = np.nonzero(mask.T)
    counts = np.bincount(ti, minlength=R)
    K = max(int(counts.max()) if R else 0, 1)
    col = np.arange(ti.size) - np.repeat(np.cumsum(counts) - counts, counts)
    idx = np.zeros((K, R), dtype=np.int64)
    valid = np.zeros((K, R), dtype=bool)
    idx[col, ti] = pi
    valid[col, ti] = True
    return idx, valid


def _two(Xk: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(R,) the loaded points are spread along X (they can hold a moment)."""
    xmax = np.where(valid, Xk, -np.inf).max(axis=0)
    xmin = np.where(valid, Xk, np.inf).min(axis=0)
    return (xmax - xmin) > 1e-9 * max(float(np.abs(Xk).max()), 1e-3)


def _schur(Y, E0, E1, Xk, valid, two, e0, e1):
    """Forces and multipliers from Y = H^-1 [E0, E1, f] (K, 3, R) (the KKT system's Schur
    complement): (N (K, R), lam (2, R), unbalanced moment (R,))."""
    S00 = (E0 * Y[:, 0]).sum(axis=0)
    S01 = (E0 * Y[:, 1]).sum(axis=0)
    S11 = (E1 * Y[:, 1]).sum(axis=0) + np.where(two, 0.0, 1.0)
    r0 = e0 + (E0 * Y[:, 2]).sum(axis=0)
    r1 = np.where(two, e1, 0.0) + (E1 * Y[:, 2]).sum(axis=0)
    none = ~valid.any(axis=0)  # nothing loaded: nothing can be held
    S00 = np.where(none, 1.0, S00)
    det = S00 * S11 - S01 * S01
    det = np.where(det != 0, det, 1.0)
    l0 = np.where(none, 0.0, (S11 * r0 - S01 * r1) / det)
    l1 = np.where(none, 0.0, (S00 * r1 - S01 * r0) / det)
    Nk = (Y[:, 0] * l0 + Y[:, 1] * l1 - Y[:, 2]) * valid
    # one round of refinement: an ill-conditioned set (a long, soft body) misses the balance by
    # cond x rounding; the same complement takes the miss back
    d0 = np.where(none, 0.0, e0 - (E0 * Nk).sum(axis=0))
    d1 = np.where(two & ~none, e1 - (E1 * Nk).sum(axis=0), 0.0)
    m0, m1 = (S11 * d0 - S01 * d1) / det, (S00 * d1 - S01 * d0) / det
    Nk += (Y[:, 0] * m0 + Y[:, 1] * m1) * valid
    l0, l1 = l0 + m0, l1 + m1
    unb = np.where(two, 0.0, (Nk * Xk).sum(axis=0) - e1)
    return Nk, np.stack([l0, l1]), unb


def split_planar(X: np.ndarray, Z: np.ndarray, owner: np.ndarray, stiffness: np.ndarray, load: np.ndarray,
                 moment: np.ndarray, chain: LineChain | None, links: int, reach: float,
                 active: np.ndarray | None = None, iterations: int = 60, like: Split | None = None,
                 fallback: bool = True) -> Split:
    """``split_normals`` for a planar body (Y = 0, pitch axes): the same forces, faster.

    Every array is laid out (points | joints, time): X, Z (P, T) m rest coordinates; load (T,) N;
    moment (T,) N m the needed sum N X; chain: X, tau0 (J, T), ay (J,); active (P, T);
    the split's normal, active (P, T) and torque (J, T). Others as ``split_normals``.
    like: an earlier split of the same body and poses (other loads): its geometry is reused.

    The loaded sets by a primal active-set method (``_search_sets``), warm-started: from ``active``,
    else from the split of every 8th instant where that pays (``_coarse_start``), else from the
    points near the lowest. Instants still unsettled after
    ``iterations`` rounds, and those it would cycle on (a set that cannot hold the moment, the body
    tipping, whose next set is the one before), are finished by ``_primal`` and carried on to the
    optimum (``_planar_primal``; fallback False: leave them as they are -- a warm start needs no
    more). The problem is strictly convex: the answer does not depend on the start.
    """
    return _split_planar(X, Z, owner, stiffness, load, moment, chain, links, reach, active, iterations, like,
                         fallback)[0]


def _split_planar(X: np.ndarray, Z: np.ndarray, owner: np.ndarray, stiffness: np.ndarray, load: np.ndarray,
                  moment: np.ndarray, chain: LineChain | None, links: int, reach: float, active: np.ndarray | None,
                  iterations: int, like: Split | None, fallback: bool) -> tuple[Split, int]:
    """``split_planar`` and the rounds its search took."""
    T = X.shape[1]
    if active is None and T >= 64:
        active = _coarse_start(X, Z, owner, stiffness, load, moment, chain, links, reach)
    before = like.problem if like is not None and isinstance(like.problem, _PlanarProblem) else None
    prob = _PlanarProblem(X, Z, owner, stiffness, load, moment, chain, links, before)
    Zp = prob.Z
    zmin = Zp.min(axis=0)
    cand = Zp < zmin + max(reach, 4 * FLOOR_SINK)
    if active is None:
        active = Zp < zmin + 4 * FLOOR_SINK
    N, lam, unb, tau, todo, rounds = _search_sets(prob, active & cand, cand, iterations, owner.size == 2 * links)
    loaded = prob.load > 0
    unbalanced = np.zeros((T, 3))
    unbalanced[:, 1] = unb
    unbalanced[~loaded, 0] = -np.maximum(load[~loaded], 0.0)
    unbalanced[~loaded, 1] = -moment[~loaded]
    floor = np.zeros((T, 3))
    floor[:, :2] = lam.T
    if todo.size and fallback:  # the few left unsettled: the general method's primal fallback
        N[:, todo], floor[todo], unbalanced[todo], torque = _planar_primal(prob, todo, cand)
        if torque is not None:
            tau[:, todo] = torque
    return Split(N, N > 0, unbalanced, floor, tau if prob.chain is not None else None, prob), rounds


#: rounds of the plain start at the coarsest level up to which it is kept at every level
#: (``_coarse_start``): a full-size round costs about what the finer levels' start saves there
QUICK_ROUNDS = 5


def _coarse_start(X: np.ndarray, Z: np.ndarray, owner: np.ndarray, stiffness: np.ndarray, load: np.ndarray,
                  moment: np.ndarray, chain: LineChain | None, links: int, reach: float) -> np.ndarray | None:
    """(P, T) a first guess of the loaded sets, or None: the plain start (the points near the lowest).

    The loaded sets change slowly, so those of every 8th instant (settled in turn from every
    64th, ...: each level starts close to its answer), each instant starting from the nearest.
    That pays where the plain start needs many rounds (a long body's troughs take a point a round);
    the coarsest level, solved from the plain start first, says whether it does: where it took at
    most ``QUICK_ROUNDS`` rounds, the plain start is kept. (The answer is the same either way.)"""
    T = X.shape[1]
    strides = [8]
    while -(-T // strides[-1]) >= 64:
        strides.append(8 * strides[-1])
    active = None
    for stride in reversed(strides):  # the coarsest level first
        sub = np.arange(0, T, stride)
        ch = None if chain is None else LineChain(chain.X[:, sub], chain.ay, chain.compliance, chain.tau0[:, sub])
        level, rounds = _split_planar(X[:, sub], Z[:, sub], owner, stiffness, load[sub], moment[sub], ch, links,
                                      reach, active, 60, None, False)
        if active is None and rounds <= QUICK_ROUNDS:
            return None
        finer = T if stride == 8 else -(-T // (stride // 8))  # the next level's instants
        active = level.active[:, np.minimum(np.round(np.arange(finer) / 8).astype(int), sub.size - 1)]
    return active


def _search_sets(prob: _PlanarProblem, A: np.ndarray, cand: np.ndarray, iterations: int,
                 pairs: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """The loaded sets from ``A`` (P, T) by rounds of ``_step`` at every loaded instant not yet
    settled (all columns at once while every instant is: views, no gathers). Returns the last
    round's forces N (P, T), multipliers lam (2, T), unbalanced moment (T,) and torques (J, T) at
    each instant, the instants left unsettled or that the search would cycle on, and the rounds taken."""
    Pn, T = A.shape
    N = np.zeros((Pn, T))
    lam = np.zeros((2, T))
    unb = np.zeros(T)
    tau = np.zeros((max(prob.links - 1, 0), T))
    todo = np.flatnonzero(prob.load > 0)
    held = np.zeros((Pn, T))  # the primal method's forces: >= 0, balanced where they can be
    feasible = np.zeros(T, dtype=bool)  # ``held`` is set
    last = np.zeros((Pn, T), dtype=bool)  # each instant's set the round before
    stuck: list[np.ndarray] = []  # instants the search would cycle on
    rounds = 0
    for it in range(iterations):
        if todo.size == 0:
            break
        rounds += 1
        full = todo.size == T
        cols = todo
        at = slice(None) if full else cols  # the columns, as a view when all
        Ac = A if full else A[:, cols]
        Nc, lk, ub = prob.solve(Ac, cols)
        Xc = prob.X if full else prob.X[:, cols]
        tc, gaps = _torques_and_gaps(prob, Nc, lk, at, Xc)
        cc = cand if full else cand[:, cols]
        drop, grow, tip = _step(Ac, Nc, gaps, ub, cc, Xc, prob.load[cols], held, feasible, cols, pairs, it < 2)
        new = (Ac & ~drop) | grow
        # a set that cannot hold the moment, whose points in would bring back the set before
        # (which some force left): the search would cycle; the fallback finishes it
        back = tip & (new == (last if full else last[:, cols])).all(axis=0)
        last[:, at] = Ac
        done = (new == Ac).all(axis=0) | back
        if full:  # every column: take the new arrays as they are
            N, lam, unb, A = Nc, lk, ub, new
            if tc is not None:
                tau = tc
        else:
            N[:, at] = Nc
            lam[:, at] = lk
            unb[at] = ub
            if tc is not None:
                tau[:, at] = tc
            A[:, at] = new
        todo = cols[~done]
        stuck.append(cols[back])
    todo = np.concatenate([todo, *stuck]) if stuck else todo
    return N, lam, unb, tau, todo, rounds


def _torques_and_gaps(prob: _PlanarProblem, Nc: np.ndarray, lk: np.ndarray, at: np.ndarray | slice,
                      Xc: np.ndarray) -> tuple[np.ndarray | None, np.ndarray]:
    """The joint torques (J, R) (None without a chain) with forces Nc (P, R) at samples ``at``,
    and each point's gap (P, R) to the loaded body's floor ``lk`` (2, R) with the servos yielding."""
    if prob.chain is not None:
        tc = prob.torque(Nc, at)
        return tc, prob.gaps(tc, at, lk)
    return None, prob.Z[:, at] - lk[0] - lk[1] * Xc


def _planar_primal(prob: _PlanarProblem, todo: np.ndarray,
                   cand: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """The instants ``todo`` the planar search left, finished by the general split's primal method
    (``_finish_primal``) on a ``_Problem`` of those instants alone and carried on to the optimum
    (``_optimum``: the penalty method's set can be near but not at it, and which one it stops at
    depends on where the search started). Returns N (P, R), floor (R, 3), unbalanced (R, 3) and
    the torques (J, R) (None without a chain)."""
    Pn, T = prob.X.shape
    R = todo.size
    target = np.zeros((T, 3))
    target[:, 0] = prob.load
    target[:, 1] = prob.moment
    Jn = prob.Xj.shape[0] if prob.chain is not None else 0
    spatial = None if prob.chain is None else Chain(
        prob.Xj[:, todo].T, np.zeros((R, Jn)), np.zeros((R, Jn)),
        np.broadcast_to(prob.ay, (R, Jn)).astype(float), prob.compliance, prob.tau0[:, todo].T)
    gen = _Problem(prob.X[:, todo].T, np.zeros((R, Pn)), prob.Z[:, todo].T, prob.owner, prob.stiffness,
                   target[todo], spatial, True, prob.links)
    local = np.arange(R)
    cand_t = np.ascontiguousarray(cand[:, todo].T)
    N, floor, unbalanced = _optimum(gen, local, cand_t, *_finish_primal(gen, local, cand_t))
    torque = gen.torque(np.ascontiguousarray(N), local).T if prob.chain is not None else None
    return N.T, floor, unbalanced, torque


def _step(A: np.ndarray, Nc: np.ndarray, gaps: np.ndarray, ub: np.ndarray, cand: np.ndarray, X: np.ndarray,
          load: np.ndarray, held: np.ndarray, feasible: np.ndarray, cols: np.ndarray,
          pairs: bool, exchange: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One round of the loaded-set search at samples ``cols``: the points to drop and to add ((P, R)
    each) and where the set cannot hold the moment ((R,)), from the forces ``Nc`` on the sets
    ``A``, the gaps and the unbalanced moment ``ub`` they leave (all (P, R) or (R,); ``held``,
    ``feasible`` at every sample, updated in place); pairs:
    the points are the links' corner pairs (else points in order along the body); exchange: a
    first round (every point whose force went negative out, the troughs' lowest in, at once: most
    instants settle in a round or two).

    A primal active-set method: where the forces are >= 0 and balanced they are taken (``held``)
    and the points pushed into the floor deepest along the body (each run's lowest: one per
    trough, ``_trough_lows``) come in; where some force went negative the step from ``held``
    toward ``Nc`` stops where the first reaches 0, and that point leaves (``_step_back``). Its
    energy falls every round, so it cannot cycle. Until an instant has balanced forces >= 0
    (``feasible``), every point whose force went negative leaves at once, and a set that cannot
    hold the moment (a point, the body tipping) also takes the point it tips onto
    (``_tip_onto``)."""
    drop = A & (Nc <= 1e-10 * load)
    out = drop.any(axis=0)
    free = cand & ~A
    low = _trough_lows(free & (gaps < -1e-10), gaps, pairs)
    tip = ~out & (np.abs(ub) > 1e-9 * (1.0 + load))
    grow = low if exchange else np.where(out, False, low)
    if tip.any():
        _tip_onto(np.flatnonzero(tip), Nc, X, ub, gaps, free, grow)
    good = ~out & ~tip  # balanced forces >= 0: the primal method's point
    if cols.size == held.shape[1]:  # every sample (in order): no column gather
        np.copyto(held, Nc, where=good[None, :])
        feasible |= good
    else:
        c = cols[good]
        held[:, c] = Nc[:, good]
        feasible[c] = True
    step = out & feasible[cols] & (not exchange)
    if step.any():
        _step_back(np.flatnonzero(step), cols, Nc, held, drop)
    return drop, grow, tip


def _trough_lows(deep: np.ndarray, gaps: np.ndarray, pairs: bool) -> np.ndarray:
    """(P, R) of the points pushed into the floor (``deep``), the lowest of each run along the
    body (one per trough); pairs: the lower corner of each link's pair stands for its link."""
    g = np.where(deep, gaps, np.inf)
    if pairs:
        P = g.shape[0]
        g2 = g.reshape(P // 2, 2, -1)
        second = g2[:, 1] < g2[:, 0]
        gl = np.where(second, g2[:, 1], g2[:, 0])
    else:
        gl = g
    low = np.isfinite(gl)
    low[1:] &= gl[1:] <= gl[:-1]
    low[:-1] &= gl[:-1] <= gl[1:]
    if pairs:
        low = np.stack([low & ~second, low & second], axis=1).reshape(g.shape)
    return low


def _tip_onto(t: np.ndarray, Nc: np.ndarray, X: np.ndarray, ub: np.ndarray, gaps: np.ndarray, free: np.ndarray,
              grow: np.ndarray) -> None:
    """At the columns ``t`` whose set cannot hold the moment, add to ``grow`` (in place) the point
    the body tips onto: rotating about the loaded points' centre of load toward the unbalanced
    moment ``ub``, the one of the ``free`` candidates with the smallest gap per lever."""
    Nt = np.maximum(Nc[:, t], 0.0)
    cx = (Nt * X[:, t]).sum(axis=0) / np.maximum(Nt.sum(axis=0), 1e-300)
    lever = (X[:, t] - cx) * np.sign(-ub[t])
    ok = free[:, t] & (lever > 1e-6)
    score = np.where(ok, np.maximum(gaps[:, t], 0.0) / np.where(ok, lever, 1.0), np.inf)
    best = score.argmin(axis=0)
    has = np.isfinite(score[best, np.arange(t.size)])
    grow[best[has], t[has]] = True


def _step_back(s: np.ndarray, cols: np.ndarray, Nc: np.ndarray, held: np.ndarray, drop: np.ndarray) -> None:
    """The primal step at columns ``s`` (of ``cols``) where some force went negative: from the
    held forces toward ``Nc`` until the first reaches 0 (``held`` moved there, in place); only that
    point (and any already at 0) is dropped (``drop`` narrowed in place)."""
    c = cols[s]
    Nh, Ny, d = held[:, c], Nc[:, s], drop[:, s]
    down = d & (Ny < Nh)
    ratio = np.where(down, Nh / np.where(down, Nh - Ny, 1.0), np.inf)
    k = ratio.argmin(axis=0)
    i = np.arange(s.size)
    moved = Nh + np.minimum(ratio[k, i], 1.0) * (Ny - Nh)
    np.maximum(moved, 0.0, out=moved)
    moved[k, i] = 0.0
    held[:, c] = moved
    first = np.zeros_like(d)
    first[k, i] = True
    drop[:, s] = d & (first | ~down)  # the point that reaches 0 (and any already at 0)

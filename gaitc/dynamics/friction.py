"""Friction at the supports and the body's travel over the floor: the two models.

Both work in the rest frame of each instant (origin at the CoG's foot, Z the floor normal); the
unknown is the body's in-plane motion relative to it, a twist ``(Vx, Vy, Omega)``: the velocity of
the floor-frame point under the CoG and the yaw rate. A support's sliding velocity is

    v_i = u_i + (Vx - Omega Y_i, Vy + Omega X_i)

where ``u_i`` is the in-plane velocity of that material point in the rest frame (the shape change
and the rolling of the rest pose, by finite differences) and ``(X_i, Y_i)`` its position.

``stick`` (default, what a physics engine finds for a free robot)
    Coulomb friction with static friction: a support grips up to ``mu N_i`` and slides (eq. 30)
    only where more would be needed. For a slow (quasi-static) body this is the principle of
    maximum dissipation: the twist minimises the friction power ``sum_i mu N_i |v_i|`` minus the
    power of the force and moment the supports must transmit (the body's inertia and the
    downhill pull of gravity). Its optimum has every sliding support at ``mu N_i`` against its
    slip and the gripping ones inside their cones, with the forces summing to what Newton's law
    needs. ``|v|`` is smoothed as ``sqrt(|v|^2 + CREEP^2)``: below ``CREEP`` a contact creeps
    (a stiff viscous grip, like the soft contacts of physics engines) instead of chattering.
    With one mu everywhere the motion then does not depend on mu at all; mu only bounds what the
    floor can hold. The friction the gait needs (``required``) is the smallest mu at which the
    supports could transmit the force and moment with loads proportional to their normal forces.

``chapter`` (eqs. 20-27 and 30, to reproduce the chapter's figures)
    The body slides along its own curve (every link's velocity along its own axis, fitted by
    least squares, as a serpenoid moving at ds/dt does), and every support slides with eq. 30,
    ``F_i = -mu N_i sgn(v_i)``. Those forces do not balance the body's motion: the difference is
    an outside pull (about mu x weight), which the chapter's tail-to-head recursion leaves at the
    head (eqs. 16, 22-24). The estimator applies it there, as a tow at the head tip.
"""

from __future__ import annotations

import numpy as np

from gaitc._record import record

#: m/s, slip speed below which a contact creeps instead of sliding at the full mu N
CREEP = 1e-3
#: the supports may be asked for at most this share of mu * sum(N) when the floor cannot hold
_CAPACITY = 0.98
#: m, radius of a support's contact patch: what lets a single point resist a yaw moment
PATCH = 0.005
#: where the supports cannot hold the body, its twist is held near this many times their speeds
_BREAK = 100.0
#: the last smoothing (eps = CREEP) gets this many times the iterations of each earlier one
_LAST = 6


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class FrictionSolution:
    """Friction forces on the supports and the body's in-plane twist.

    force:    (T, K, 2) N, friction on each support (rest frame X, Y; zero on padding)
    twist:    (T, 3) the body's (Vx m/s, Vy m/s, Omega rad/s) in the rest frame
    required: (T,) the friction coefficient the supports need (nan when unloaded)
    short:    (T,) bool, the floor's mu cannot hold the body -- the supports slide
    slip:     (T,) share of the normal load on supports sliding faster than CREEP
    """

    force: np.ndarray
    twist: np.ndarray
    required: np.ndarray
    short: np.ndarray
    slip: np.ndarray


def required_friction(N: np.ndarray, X: np.ndarray, Y: np.ndarray, need: np.ndarray) -> np.ndarray:
    """(T,) the mu the supports need to transmit the force ``need[:, :2]`` and the yaw moment
    ``need[:, 2]`` with friction ``N_i (alpha + Omega z x r_i)`` (load-proportional, rigid-like:
    the smallest sum of F_i^2 / N_i), as the largest |F_i| / N_i.

    N, X, Y: (T, K) normal forces N (0 on padding) and rest-frame positions m of the supports.
    """
    Nsum = N.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        T = N.shape[0]
        A = np.zeros((T, 3, 3))
        A[:, 0, 0] = A[:, 1, 1] = Nsum
        A[:, 0, 2] = A[:, 2, 0] = -(N * Y).sum(axis=1)
        A[:, 1, 2] = A[:, 2, 1] = (N * X).sum(axis=1)
        A[:, 2, 2] = (N * (X * X + Y * Y + PATCH**2)).sum(axis=1)
        A += np.eye(3) * 1e-12 * (1 + Nsum)[:, None, None]
        sol = np.linalg.solve(A, need[..., None])[..., 0]
        fx = sol[:, 0, None] - sol[:, 2, None] * Y
        fy = sol[:, 1, None] + sol[:, 2, None] * X
        # a patch of radius PATCH turning at Omega adds |Omega| PATCH to the traction at its rim
        carries = 1e-6 * Nsum[:, None] < N
        ratio = np.where(carries, np.hypot(fx, fy) + np.abs(sol[:, 2, None]) * PATCH, -np.inf).max(axis=1)
        return np.where(Nsum > 0, ratio, np.nan)


def _velocity(theta: np.ndarray, X: np.ndarray, Y: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return (u[..., 0] + theta[:, 0, None] - theta[:, 2, None] * Y,
            u[..., 1] + theta[:, 1, None] + theta[:, 2, None] * X)


def _slip_share(N: np.ndarray, vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    Nsum = N.sum(axis=1)
    slid = (N * (np.hypot(vx, vy) > CREEP)).sum(axis=1)
    return np.where(Nsum > 0, slid / np.maximum(Nsum, 1e-300), 0.0)


def stick(N: np.ndarray, X: np.ndarray, Y: np.ndarray, u: np.ndarray, need: np.ndarray, mu: float,
          iterations: int = 30) -> FrictionSolution:
    """The stick model (see the module notes) for a body moving in the floor plane (a planar
    body: ``stick_line``).

    N, X, Y: (T, K) supports' normal forces N (0 on padding) and rest-frame positions m
    u:    (T, K, 2) m/s, in-plane velocity of each support's material point in the rest frame
    need: (T, 3) force (N) and yaw moment about the CoG's foot (N m) the friction must give
    """
    T = N.shape[0]
    required = required_friction(N, X, Y, need)
    w = mu * N
    cap = w.sum(axis=1)
    need = need.copy()
    short = np.nan_to_num(required, nan=0.0) > mu * (1 + 1e-9)
    # where the floor cannot hold the body, ask for what it can give (the motion is then a bound)
    force_need = np.hypot(need[:, 0], need[:, 1])
    limit = _CAPACITY * cap
    need *= np.where(force_need > limit, limit / np.maximum(force_need, 1e-300), 1.0)[:, None]
    theta = np.zeros((T, 3))
    if mu == 0 or not np.any(w > 0):
        return FrictionSolution(np.zeros((*N.shape, 2)), theta, required, short, np.ones(T))
    theta = _solve_plane(w, X, Y, u, need, iterations)
    vx, vy = _velocity(theta, X, Y, u)
    s = np.sqrt(vx * vx + vy * vy + CREEP**2)
    force = np.stack([-w * vx / s, -w * vy / s], axis=-1)
    return FrictionSolution(force, theta, required, short, _slip_share(N, vx, vy))


def _solve_line(w: np.ndarray, u: np.ndarray, need: np.ndarray, iterations: int,
                guess: np.ndarray | None = None) -> np.ndarray:
    """(T,) V with sum_i -w_i (u_i + V) / sqrt((u_i + V)^2 + CREEP^2) = need (monotone in V):
    safeguarded Newton inside a bracket that always holds the root (|need| < sum w).

    w, u: (K, T) supports first (the sums over a few supports run along contiguous rows);
    guess: (T,) a start near the root (a solution for nearly the same supports), else the root
    without smoothing."""
    K = u.shape[0]
    loaded = w > 0
    empty = ~loaded.any(axis=0)
    W = w.sum(axis=0)
    if guess is not None:
        V = np.array(guess, dtype=float)
    else:
        # the exact root without smoothing: a load-weighted quantile of -u (the support that grips)
        order = np.argsort(np.where(loaded, -u, np.inf), axis=0)
        vals = np.take_along_axis(-u, order, axis=0)
        cum = np.cumsum(np.take_along_axis(w, order, axis=0), axis=0)
        pick = np.minimum((cum < 0.5 * (W - need)).sum(axis=0), K - 1)
        V = np.take_along_axis(vals, pick[None, :], axis=0)[0]
    V[empty] = 0.0

    def residual(V: np.ndarray) -> np.ndarray:
        x = u + V
        return -(w * x / np.sqrt(x * x + CREEP**2)).sum(axis=0) - need

    lo, hi = V - 20 * CREEP, V + 20 * CREEP
    wide = (residual(lo) < 0) | (residual(hi) > 0)
    if wide.any():
        lo = np.where(wide, np.where(loaded, -u, np.inf).min(axis=0) - 10 * CREEP, lo)
        hi = np.where(wide, np.where(loaded, -u, -np.inf).max(axis=0) + 10 * CREEP, hi)
    lo[empty], hi[empty] = -1.0, 1.0
    tol = 1e-10 * (1.0 + W)
    cols = np.arange(V.size)  # the instants not yet converged
    for _ in range(iterations):
        if cols.size == V.size:  # all of them: no gathers
            x = u + V
            wc, nc, tc = w, need, tol
        else:
            x = u[:, cols] + V[cols]
            wc, nc, tc = w[:, cols], need[cols], tol[cols]
        q = 1.0 / np.sqrt(x * x + CREEP**2)
        wq = wc * q
        x *= wq
        G = -x.sum(axis=0) - nc
        done = np.abs(G) <= tc
        if done.all():
            break
        wq *= q
        wq *= q
        dG = -CREEP**2 * wq.sum(axis=0)  # G decreases in V
        keep = ~done
        cols, G, dG = cols[keep], G[keep], dG[keep]
        v = V[cols]
        h = hi[cols] = np.where(G < 0, v, hi[cols])
        l = lo[cols] = np.where(G > 0, v, lo[cols])
        with np.errstate(divide="ignore", invalid="ignore"):
            Vn = v - G / dG
        bad = ~np.isfinite(Vn) | (Vn <= l) | (Vn >= h)
        V[cols] = np.where(bad, 0.5 * (l + h), Vn)
    return np.where(empty, 0.0, V)


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class LineFriction:
    """Friction of a body moving along a line (the plane of a planar body), supports first.

    force: (K, T) N along X on each support (zero on padding); V: (T,) m/s the body's travel
    speed in the rest frame; required, short, slip: as in FrictionSolution.
    """

    force: np.ndarray
    V: np.ndarray
    required: np.ndarray
    short: np.ndarray
    slip: np.ndarray


def _line_forces(N: np.ndarray, w: np.ndarray, vx: np.ndarray):
    s = np.sqrt(vx * vx + CREEP**2)
    Nsum = N.sum(axis=0)
    slid = (N * (np.abs(vx) > CREEP)).sum(axis=0)
    return -w * vx / s, np.where(Nsum > 0, slid / np.maximum(Nsum, 1e-300), 0.0)


def _line_required(N: np.ndarray, need: np.ndarray) -> np.ndarray:
    Nsum = N.sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(Nsum > 0, np.abs(need) / Nsum, np.nan)


def stick_line(N: np.ndarray, u: np.ndarray, need: np.ndarray, mu: float, iterations: int = 30,
               guess: np.ndarray | None = None) -> LineFriction:
    """``stick`` for a planar body: N, u (K, T) supports' normal forces (0 on padding) and
    rest-frame velocities along X of their material points, need (T,) N the force along X the
    friction must give; guess (T,) m/s a travel speed near the answer (warm start)."""
    T = N.shape[1]
    required = _line_required(N, need)
    w = mu * N
    short = np.nan_to_num(required, nan=0.0) > mu * (1 + 1e-9)
    # where the floor cannot hold the body, ask for what it can give (the motion is then a bound)
    limit = _CAPACITY * w.sum(axis=0)
    need = need * np.where(np.abs(need) > limit, limit / np.maximum(np.abs(need), 1e-300), 1.0)
    if mu == 0 or not np.any(w > 0):
        return LineFriction(np.zeros_like(N), np.zeros(T), required, short, np.ones(T))
    V = _solve_line(w, u, need, iterations, guess)
    force, slip = _line_forces(N, w, u + V)
    return LineFriction(force, V, required, short, slip)


def chapter_line(N: np.ndarray, u: np.ndarray, V: np.ndarray, need: np.ndarray, mu: float) -> LineFriction:
    """``chapter`` for a planar body: eq. 30 at every support, the body's speed V (T,) given."""
    w = mu * N
    required = _line_required(N, need)
    force, slip = _line_forces(N, w, u + V)
    return LineFriction(force, V, required, np.nan_to_num(required, nan=0.0) > mu * (1 + 1e-9), slip)


def _objective(theta: np.ndarray, w: np.ndarray, X: np.ndarray, Y: np.ndarray, u: np.ndarray,
               need: np.ndarray, eps: np.ndarray, cap: _Cap) -> np.ndarray:
    vx, vy = _velocity(theta, X, Y, u)
    r = np.sqrt((cap.metric * theta * theta).sum(axis=1))
    over = np.maximum(r - cap.radius, 0.0)
    return ((w * np.sqrt(vx * vx + vy * vy + (eps * eps)[:, None])).sum(axis=1) + (need * theta).sum(axis=1)
            + 0.5 * cap.stiffness * over * over)


@record(eq=False, repr=False)
class _Cap:
    """The bound on the stick solve's twist (rows of the instants solved): |theta|_D beyond
    ``radius`` costs stiffness / 2 (|theta|_D - radius)^2, D = diag(metric)."""

    metric: np.ndarray  # (R, 3) 1, 1 and the supports' gyration radius^2 (m^2) about the origin
    radius: np.ndarray  # (R,) m/s
    stiffness: np.ndarray  # (R,) N s/m

    def rows(self, keep: np.ndarray) -> _Cap:
        return _Cap(self.metric[keep], self.radius[keep], self.stiffness[keep])


def _solve_plane(w: np.ndarray, X: np.ndarray, Y: np.ndarray, u: np.ndarray, need: np.ndarray,
                 iterations: int) -> np.ndarray:
    """(T, 3) twist minimising sum_i w_i sqrt(|v_i|^2 + eps^2) + need . theta (its optimum has the
    friction forces sum to ``need``): damped Newton with backtracking, eps lowered to CREEP.

    Every instant is solved on its own (its eps schedule from its own supports' speeds, its own
    convergence test), so the twist at an instant does not depend on which other instants share
    the batch. Where the supports cannot give the force and moment asked of them together (one
    support asked for a yaw moment; a moment beyond what the polygon holds), that objective falls
    without bound: the body breaks away. There the twist is held at ``_BREAK`` times the supports'
    own speeds (``_Cap``; every instant that grips has its optimum well inside): the supports slide
    at mu N the way the body breaks away, and the rest is what the contact cannot balance."""
    T = w.shape[0]
    Wsum = w.sum(axis=1)
    W = np.maximum(Wsum, 1e-300)
    theta = np.zeros((T, 3))
    theta[:, 0] = -(w * u[..., 0]).sum(axis=1) / W
    theta[:, 1] = -(w * u[..., 1]).sum(axis=1) / W
    loaded = w > 0
    speed = np.where(loaded[..., None], np.abs(u), 0.0).max(axis=(1, 2), initial=0.0)
    radius = _BREAK * np.maximum(speed, CREEP)
    gyration = (w * (X * X + Y * Y)).sum(axis=1) / W + PATCH**2
    cap_all = _Cap(np.stack([np.ones(T), np.ones(T), gyration], axis=1), radius, W / radius)
    schedule = [np.maximum(speed, 10 * CREEP), np.maximum(0.1 * speed, 3 * CREEP), np.full(T, CREEP)]
    per = max(1, iterations // len(schedule))
    tol = 1e-10 * (1.0 + Wsum)
    for stage, eps_all in enumerate(schedule):
        rows = np.flatnonzero(Wsum > 0)  # the instants not yet converged at this eps
        for _ in range(per if stage < len(schedule) - 1 else _LAST * per):
            if rows.size == 0:
                break
            th, wr, Xr, Yr, ur, nr = theta[rows], w[rows], X[rows], Y[rows], u[rows], need[rows]
            eps, cap = eps_all[rows], cap_all.rows(rows)
            vx, vy = _velocity(th, Xr, Yr, ur)
            s2 = vx * vx + vy * vy + (eps * eps)[:, None]
            a = wr / np.sqrt(s2)
            gx, gy = a * vx, a * vy
            grad = np.stack([gx.sum(1), gy.sum(1), (gy * Xr - gx * Yr).sum(1)], axis=1) + nr
            dth = cap.metric * th
            r = np.sqrt((dth * th).sum(axis=1))
            over = np.maximum(r - cap.radius, 0.0)
            grad += (cap.stiffness * over / np.maximum(r, 1e-300))[:, None] * dth
            going = np.abs(grad).max(axis=1) > tol[rows]
            if not going.all():
                rows, th, grad, eps, cap = rows[going], th[going], grad[going], eps[going], cap.rows(going)
                wr, Xr, Yr, ur, nr = wr[going], Xr[going], Yr[going], ur[going], nr[going]
                vx, vy, s2, a, dth, r, over = (x[going] for x in (vx, vy, s2, a, dth, r, over))
                if rows.size == 0:
                    break
            hxx, hyy, hxy = a - a * vx * vx / s2, a - a * vy * vy / s2, -a * vx * vy / s2
            H = np.empty((rows.size, 3, 3))
            H[:, 0, 0], H[:, 1, 1] = hxx.sum(1), hyy.sum(1)
            H[:, 0, 1] = H[:, 1, 0] = hxy.sum(1)
            H[:, 0, 2] = H[:, 2, 0] = (hxy * Xr - hxx * Yr).sum(1)
            H[:, 1, 2] = H[:, 2, 1] = (hyy * Xr - hxy * Yr).sum(1)
            H[:, 2, 2] = (hxx * Yr * Yr - 2 * hxy * Xr * Yr + hyy * Xr * Xr).sum(1)
            # the cap's curvature: k (R/r) q q^T / r^2 + k (1 - R/r) D beyond its radius
            beyond = over > 0
            if beyond.any():
                k, rb, qb = cap.stiffness[beyond], r[beyond], dth[beyond]
                lean = cap.radius[beyond] / rb
                H[beyond] += (k * lean / (rb * rb))[:, None, None] * qb[:, :, None] * qb[:, None, :]
                H[beyond] += (k * (1 - lean))[:, None, None] * (cap.metric[beyond][:, :, None] * np.eye(3))
            H += np.eye(3) * (1e-12 * (1 + np.abs(H).max(axis=(1, 2))))[:, None, None]
            step = -np.linalg.solve(H, grad[..., None])[..., 0]
            f0 = _objective(th, wr, Xr, Yr, ur, nr, eps, cap)
            t = np.ones(rows.size)
            for _ in range(8):
                worse = _objective(th + t[:, None] * step, wr, Xr, Yr, ur, nr, eps, cap) > f0 + 1e-14 * np.abs(f0)
                if not worse.any():
                    break
                t = np.where(worse, 0.5 * t, t)
            theta[rows] = th + t[:, None] * step
    return theta


def along_curve(masses: np.ndarray, pos: np.ndarray, vel: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """(T, 3) the twist that makes every link move along its own axis (least squares, mass-weighted).

    masses: (N,) kg; pos, vel, axis: (T, N, 3) rest-frame link centres m, their velocities m/s
    (shape change and rest pose only) and the links' x axes.
    """
    # residual r_k = P_k (vel_k + [Vx, Vy, 0] + Omega z x pos_k), P_k = I - a a^T
    cols = np.zeros((*pos.shape[:2], 3, 3))  # columns of d(velocity)/d(twist)
    cols[..., 0, 0] = 1.0
    cols[..., 1, 1] = 1.0
    cols[..., 0, 2] = -pos[..., 1]
    cols[..., 1, 2] = pos[..., 0]
    proj = np.eye(3) - axis[..., :, None] * axis[..., None, :]
    PA = proj @ cols
    Pv = (proj @ vel[..., None])[..., 0]
    m = masses[None, :, None, None]
    A = (m * (np.swapaxes(PA, -1, -2) @ PA)).sum(axis=1)
    b = -(masses[None, :, None] * (np.swapaxes(PA, -1, -2) @ Pv[..., None])[..., 0]).sum(axis=1)
    A += np.eye(3) * 1e-12 * (1 + np.abs(A).max(axis=(1, 2)))[:, None, None]
    return np.linalg.solve(A, b[..., None])[..., 0]


def chapter(N: np.ndarray, X: np.ndarray, Y: np.ndarray, u: np.ndarray, twist: np.ndarray, need: np.ndarray,
            mu: float) -> FrictionSolution:
    """Eq. 30 at every support with the body's twist given (``along_curve``); a planar body:
    ``chapter_line``."""
    vx, vy = _velocity(twist, X, Y, u)
    s = np.sqrt(vx * vx + vy * vy + CREEP**2)
    w = mu * N
    force = np.stack([-w * vx / s, -w * vy / s], axis=-1)
    required = required_friction(N, X, Y, need)
    short = np.nan_to_num(required, nan=0.0) > mu * (1 + 1e-9)
    return FrictionSolution(force, twist, required, short, _slip_share(N, vx, vy))

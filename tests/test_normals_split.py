"""The planar normal-force split against independent truth: statics where it is determinate (the
lever rule), mirror symmetry, and the elastic optimum's conditions checked by a dense computation
written here from the model's definition (module notes of gaitc.dynamics.normals):

    tau_j = tau0_j - sum_{i on links <= j} (X_i - Xj_j) N_i        (joint torques)
    g_i   = Z_i + N_i / k_i - sum_{j >= link(i)} c_j tau_j (X_i - Xj_j)   (the energy's gradient)

At the optimum there is a plane lam0 + lam1 X with g_i = plane at every loaded point and
g_i >= plane at every other candidate, N >= 0, sum N = load and sum N X = moment.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitc.dynamics.normals import LineChain, _nonnegative, split_planar

G = 9.81
LINK = 0.1  # m
MASS = 0.1  # kg per link
COMPLIANCE = math.radians(3) / 2.0  # rad per N m: 3 degrees at 2 N m
SINK = 1e-4  # m: a link-length of body's weight sinks the floor this far


def body(L: int, T: int, amplitude: float, waves: float = 2.0, phase: float = 0.0):
    """A planar chain of L links (two corner points each) bent into a cosine of ``waves`` waves
    along its length, at T phases: points X, Z (P, T), joints Xj (J, T), link centres (L, T)."""
    s_pts = np.repeat(np.arange(L + 1, dtype=float), 2)[1:-1] * LINK  # corners: link l from l to l + 1
    s_joint = np.arange(1, L, dtype=float) * LINK
    s_mid = (np.arange(L) + 0.5) * LINK
    ph = phase + np.linspace(0.0, 2 * np.pi, T, endpoint=False)
    length = L * LINK

    def height(s):
        return amplitude * (1.0 - np.cos(2 * np.pi * waves * s[:, None] / length + ph[None, :]))

    Xp = np.broadcast_to(s_pts[:, None], (2 * L, T)).copy()
    Xj = np.broadcast_to(s_joint[:, None], (L - 1, T)).copy()
    Xm = np.broadcast_to(s_mid[:, None], (L, T)).copy()
    Zp, Zm = height(s_pts), height(s_mid)
    Zp -= Zp.min(axis=0)
    Zm -= Zp.min(axis=0)
    centre = (Xm * MASS).sum(axis=0) / (MASS * L)  # the CoG's foot is the origin
    return Xp - centre, Zp, Xj - centre, Xm - centre


def problem(L: int, T: int, amplitude: float, elastic: bool = True, **kw):
    X, Z, Xj, Xm = body(L, T, amplitude, **kw)
    owner = np.repeat(np.arange(L), 2)
    weight = MASS * G
    k = np.full(2 * L, weight * L / (SINK * LINK) * LINK / 2)  # the estimator's floor: k0 x share
    # with no floor force the joints carry the head side's weight: tau0_j = sum_{l <= j} w (x_l - Xj_j)
    head_side = np.arange(L)[None, :] <= np.arange(L - 1)[:, None]  # (J, L)
    tau0 = weight * np.einsum("jl,lt->jt", head_side, Xm) - weight * head_side.sum(axis=1)[:, None] * Xj
    chain = LineChain(Xj, np.ones(L - 1), np.full(L - 1, COMPLIANCE), tau0) if elastic else None
    load = np.full(T, weight * L)
    moment = weight * Xm.sum(axis=0)  # the weight's moment: the floor must give it back
    return X, Z, owner, k, load, moment, chain, L, 0.025 * L * LINK


def gradient(N, X, Z, owner, k, chain):
    """g (P,) and tau (J,) of forces N (P,) at one instant by explicit loops (the definition)."""
    P = N.size
    if chain is None:
        return Z + N / k, np.zeros(0)
    J = chain.X.shape[0]
    Xj, c, tau0 = chain.X[:, 0], chain.compliance, chain.tau0[:, 0]
    tau = np.array([tau0[j] - sum((X[i] - Xj[j]) * N[i] for i in range(P) if owner[i] <= j) for j in range(J)])
    g = np.array([Z[i] + N[i] / k[i] - sum(c[j] * tau[j] * (X[i] - Xj[j]) for j in range(J) if j >= owner[i])
                  for i in range(P)])
    return g, tau


def assert_optimal(split, X, Z, owner, k, load, moment, chain, reach, tol=1e-9):
    """The optimality conditions at every instant (see the module notes)."""
    T = X.shape[1]
    for t in range(T):
        N = split.normal[:, t]
        ch = None if chain is None else LineChain(chain.X[:, t:t + 1], chain.ay, chain.compliance,
                                                  chain.tau0[:, t:t + 1])
        g, tau = gradient(N, X[:, t], Z[:, t], owner, k, ch)
        on = N > 0
        assert (N >= 0).all()
        assert N.sum() == pytest.approx(load[t], rel=1e-9)
        assert (N * X[:, t]).sum() == pytest.approx(moment[t], rel=1e-7, abs=1e-9 * load[t])
        assert on.sum() >= 2
        A = np.stack([np.ones(on.sum()), X[on, t]], axis=1)
        lam = np.linalg.lstsq(A, g[on], rcond=None)[0]
        plane = lam[0] + lam[1] * X[:, t]
        scale = max(float(np.abs(g[on]).max()), 1e-6)
        assert np.abs(g[on] - plane[on]).max() <= 1e-7 * scale, f"instant {t}: loaded points off the plane"
        cand = Z[:, t] < Z[:, t].min() + max(reach, 4e-4)
        assert (g[cand & ~on] - plane[cand & ~on]).min(initial=np.inf) >= -tol, f"instant {t}: a point in the floor"
        if chain is not None:
            assert np.allclose(split.torque[:, t], tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())


@pytest.mark.parametrize("elastic", [False, True])
def test_two_supports_share_the_load_by_the_lever_rule(elastic):
    # only the two end corners touch: statics alone decides, the elasticity cannot matter
    L = 6
    X, Z, owner, k, load, moment, chain, _, _ = problem(L, 3, 0.0, elastic)
    Z[1:-1] = 0.05  # every other point high above the floor
    reach = 0.01
    split = split_planar(X, Z, owner, k, load, moment, chain, L, reach)
    a, b = X[0], X[-1]
    # N_a + N_b = W, N_a a + N_b b = M
    Nb = (moment - load * a) / (b - a)
    Na = load - Nb
    assert np.allclose(split.normal[0], Na, rtol=1e-12)
    assert np.allclose(split.normal[-1], Nb, rtol=1e-12)
    assert (split.normal[1:-1] == 0).all()


@pytest.mark.parametrize("L", [8, 9, 40])
def test_a_symmetric_body_on_a_flat_floor_gets_mirror_symmetric_forces(L):
    X, Z, owner, k, load, moment, chain, _, reach = problem(L, 1, 0.0)
    assert abs(moment[0]) < 1e-12  # (the body is centred)
    split = split_planar(X, Z, owner, k, load, moment, chain, L, reach)
    N = split.normal[:, 0]
    assert np.allclose(N, N[::-1], rtol=0, atol=1e-9 * load[0])
    assert N.sum() == pytest.approx(load[0], rel=1e-12)
    # a straight body lying flat on a uniform floor is carried link by link: no joint torque
    assert np.abs(split.torque).max() < 1e-9 * MASS * G * L * LINK


@pytest.mark.parametrize("L, amplitude", [(8, 0.02), (16, 0.03), (32, 0.08), (64, 0.3)])
def test_bent_bodies_get_the_elastic_optimum(L, amplitude):
    # 64 links: the primal-dual exchange of the earlier split cycled at most instants here and its
    # fallback left points up to 0.6 m inside the floor
    args = problem(L, 24, amplitude)
    split = split_planar(*args)
    assert_optimal(split, *args[:-2], args[-1])


def test_a_body_of_more_than_64_links_still_yields_at_its_servos():
    # (the earlier split dropped the servos' yield above 64 links: no torque, the rigid floor's forces)
    L = 100
    args = problem(L, 6, 0.4)
    split = split_planar(*args)
    assert split.torque is not None
    assert_optimal(split, *args[:-2], args[-1])


def test_the_warm_started_split_of_many_instants_equals_each_instant_alone():
    # the levels every 64th / 8th instant only choose where each instant starts: the answer is the
    # optimum, the same as an instant split on its own
    L = 24
    X, Z, owner, k, load, moment, chain, _, reach = problem(L, 160, 0.05)
    full = split_planar(X, Z, owner, k, load, moment, chain, L, reach)
    for t in (0, 37, 101, 159):
        ch = LineChain(chain.X[:, t:t + 1], chain.ay, chain.compliance, chain.tau0[:, t:t + 1])
        one = split_planar(X[:, t:t + 1], Z[:, t:t + 1], owner, k, load[t:t + 1], moment[t:t + 1], ch, L, reach)
        assert np.allclose(full.normal[:, t], one.normal[:, 0], rtol=1e-9, atol=1e-9 * load[t])


def brute_nnls(Q: np.ndarray, q: np.ndarray) -> np.ndarray:
    """argmin x Q x / 2 + q x over x >= 0 by trying every support (small K only)."""
    K = q.size
    best, value = np.zeros(K), 0.0
    for mask in range(1, 2 ** K):
        F = np.array([(mask >> i) & 1 for i in range(K)], dtype=bool)
        x = np.zeros(K)
        x[F] = np.linalg.solve(Q[np.ix_(F, F)], -q[F])
        if (x >= 0).all() and 0.5 * x @ Q @ x + q @ x < value - 1e-12:
            best, value = x, 0.5 * x @ Q @ x + q @ x
    return best


def test_the_batched_bound_constrained_method_finds_each_problems_optimum():
    rng = np.random.default_rng(3)
    R, K = 40, 6
    M = rng.normal(size=(R, K, K))
    Q = M @ np.swapaxes(M, 1, 2) + 0.1 * np.eye(K)
    q = rng.normal(size=(R, K))
    n = rng.integers(1, K + 1, size=R)  # problems of 1 to K variables, padded
    valid = np.arange(K)[None, :] < n[:, None]
    Qp = np.where(valid[:, :, None] & valid[:, None, :], Q, 0.0)
    Qp[:, np.arange(K), np.arange(K)] += np.where(valid, 0.0, 1.0)
    x = _nonnegative(Qp, np.where(valid, q, 0.0), valid, n)
    for r in range(R):
        m = n[r]
        assert np.allclose(x[r, :m], brute_nnls(Q[r, :m, :m], q[r, :m]), atol=1e-9)
        assert (x[r, m:] == 0).all()



@pytest.mark.parametrize("L", [40, 150])
def test_a_long_body_lying_on_many_points_keeps_the_servos_yield(L):
    # a body lying nearly flat (bumps of a tenth of a millimetre) rests on most of its points at
    # once; the earlier split solved sets of more than 24 points on the floor's springs alone
    args = problem(L, 4, 0.0)
    Z = args[1]
    Z += np.random.default_rng(L).uniform(0.0, 1e-4, size=Z.shape)
    split = split_planar(*args)
    assert (split.normal > 0).sum(axis=0).min() > 24
    assert_optimal(split, *args[:-2], args[-1])

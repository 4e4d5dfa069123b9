"""The spatial normal split returns the optimum of its problem (a strictly convex QP with the floor's
springs), so inputs a rounding apart give forces a rounding apart.

The oracle is the model's definition, evaluated densely: the complementary energy
U(N) = sum_j c_j tau_j^2 / 2 + sum_i (Z_i N_i + N_i^2 / (2 k_i)), tau = tau0 + B N with B_ji the
moment of a unit force at point i about joint j's axis (points on the links head-side of j), and
its KKT conditions: N >= 0, the balance, and the multipliers (sinkage, tilts) such that
dU/dN_i equals the rigid motion at a loaded point and is no smaller at an unloaded candidate.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitc.check import blocked, resolve_environment
from gaitc.dynamics import estimator
from gaitc.dynamics.contact import FLOOR_SINK
from gaitc.dynamics.kinematics import link_frames
from gaitc.dynamics.normals import Chain, LineChain, split_normals, split_planar
from gaitc.gait.compiler import compile_gait

# bar-crossing at 40 Hz, the first pass's split: two instants of a fall where the block's inputs
# (its own rest frame) and the whole run's differ by 1e-16..1e-13
ROWS = (985, 989)
LO, HI = 896, 1184


@pytest.fixture(scope="module")
def inputs():
    """The first spatial split's arguments of the whole run and of the block LO..HI."""
    traj, profile = compile_gait("bar-crossing", rate=40.0)
    env, _ = resolve_environment(traj)
    calls: list = []
    real = estimator.split_normals

    def spy(*args):
        calls.append(args)
        return real(*args)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(estimator, "split_normals", spy)
        whole = estimator.outcome(traj, profile, env)
        first = len(calls)
        piece = blocked.part(traj, LO, HI)
        estimator.outcome(piece, profile, env, "stick", link_frames(profile, piece.angles, False), whole.up[LO])
    return calls[0], calls[first]


def _row(args, t: int, dz: np.ndarray | None = None):
    X, Y, Z, owner, stiffness, load, moment, chain, planar, links, reach, _ = args
    r = np.array([t])
    Zr = Z[r] if dz is None else Z[r] + dz
    ch = Chain(chain.X[r], chain.Y[r], chain.ax[r], chain.ay[r], chain.compliance, chain.tau0[r])
    return (X[r], Y[r], Zr, owner, stiffness, load[r], moment[r], ch, planar, links, reach, None)


def _kkt_violation(args) -> tuple[float, float, float]:
    """(worst force below zero or balance error, N; worst stationarity error on the loaded points
    and worst negative gap off them, m) of the split of the one-row problem ``args``."""
    X, Y, Z, owner, stiffness, load, moment, chain, _, _, reach, _ = args
    N = split_normals(*args).normal[0]
    x, y, z = X[0], Y[0], Z[0]
    J = chain.X.shape[1]
    head_side = owner[None, :] <= np.arange(J)[:, None]  # (J, P)
    B = head_side * (chain.ax[0][:, None] * (y[None, :] - chain.Y[0][:, None])
                     - chain.ay[0][:, None] * (x[None, :] - chain.X[0][:, None]))
    tau = chain.tau0[0] + B @ N
    grad = z + N / stiffness + B.T @ (chain.compliance * tau)
    cand = z.min() + max(reach, 4 * FLOOR_SINK) > z
    on = N > 0
    E = np.stack([np.ones_like(x), x, y])
    lam, *_ = np.linalg.lstsq(E[:, on].T, grad[on], rcond=None)
    gap = grad - lam @ E
    force = max(float(-N.min()), float(np.abs(E @ N - np.array([load[0], *moment[0, :2]])).max()))
    return force, float(np.abs(gap[on]).max()), float(-gap[cand & ~on].min(initial=0.0))


@pytest.mark.parametrize("t", ROWS)
@pytest.mark.parametrize("side", ["whole run", "block"])
def test_the_spatial_split_meets_the_kkt_conditions_of_its_energy(inputs, t: int, side: str) -> None:
    args = inputs[0] if side == "whole run" else inputs[1]
    force, stationary, gap = _kkt_violation(_row(args, t if side == "whole run" else t - LO))
    assert force <= 1e-9
    assert stationary <= 1e-9
    assert gap <= 1e-9


@pytest.mark.parametrize("t", ROWS)
def test_inputs_a_rounding_apart_give_forces_a_rounding_apart(inputs, t: int) -> None:
    whole, part = inputs
    ref = split_normals(*_row(whole, t)).normal[0]
    assert np.abs(split_normals(*_row(part, t - LO)).normal[0] - ref).max() < 1e-6
    rng = np.random.default_rng(t)
    for _ in range(5):
        dz = rng.uniform(-1e-13, 1e-13, size=ref.shape)
        assert np.abs(split_normals(*_row(whole, t, dz)).normal[0] - ref).max() < 1e-6


# ------------------------------------------------------------------------------ the planar split


@pytest.fixture(scope="module")
def planar_inputs():
    """The first planar split's arguments of a matrix case whose search leaves instants to the
    fallback (a 24-link wave, benchmarks/estimator_vs_mujoco.py's 'wave (planar) #1')."""
    from benchmarks.estimator_vs_mujoco import find_case, matrix_profile, matrix_trajectory
    from gaitc.dynamics import Environment

    case = find_case("wave (planar) #1")
    assert case is not None
    profile = matrix_profile(case)
    traj = matrix_trajectory(case, profile)
    calls: list = []
    real = estimator.split_planar

    def spy(*args, **kwargs):
        calls.append(args)
        return real(*args, **kwargs)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(estimator, "split_planar", spy)
        estimator.outcome(traj, profile, Environment.from_meta(traj.meta))
    return calls[0]


def _planar_kkt_violation(args, N: np.ndarray, t: int) -> tuple[float, float, float]:
    """``_kkt_violation`` for the planar split's forces N (P,) at instant t of its problem ``args``:
    tau = tau0 + B N with B_ji = -(x_i - X_j) for points head-side of pitch joint j."""
    X, Z, owner, stiffness, load, moment, chain, _, reach = args[:9]
    x, z = X[:, t], Z[:, t]
    J = chain.X.shape[0]
    B = -1.0 * (owner[None, :] <= np.arange(J)[:, None]) * chain.ay[:, None] * (x[None, :] - chain.X[:, t][:, None])
    tau = chain.tau0[:, t] + B @ N
    grad = z + N / stiffness + B.T @ (chain.compliance * tau)
    cand = z.min() + max(reach, 4 * FLOOR_SINK) > z
    on = N > 0
    E = np.stack([np.ones_like(x), x])
    lam, *_ = np.linalg.lstsq(E[:, on].T, grad[on], rcond=None)
    gap = grad - lam @ E
    force = max(float(-N.min()), float(np.abs(E @ N - np.array([load[t], moment[t]])).max()))
    return force, float(np.abs(gap[on]).max()), float(-gap[cand & ~on].min(initial=0.0))


def test_the_planar_split_is_the_optimum_whatever_it_starts_from(planar_inputs) -> None:
    """From the loaded sets of every 8th instant (the nearest's) and from the plain start (the
    points near the lowest), the same forces: the instants the search leaves to the fallback
    (three of them from the plain start, where the penalty method stopped on a set 28 N from the
    optimum) are carried on to the optimum, which meets the KKT conditions of the energy."""
    args = planar_inputs
    X, Z, owner, stiffness, load, moment, chain, links, reach = args[:9]
    T = X.shape[1]
    sub = np.arange(0, T, 8)
    coarse = split_planar(X[:, sub], Z[:, sub], owner, stiffness, load[sub], moment[sub],
                          LineChain(chain.X[:, sub], chain.ay, chain.compliance, chain.tau0[:, sub]), links, reach,
                          fallback=False)
    near = np.minimum(np.round(np.arange(T) / 8).astype(int), sub.size - 1)
    plain = Z.min(axis=0) + 4 * FLOOR_SINK > Z
    own = split_planar(*args[:9], coarse.active[:, near]).normal
    other = split_planar(*args[:9], plain).normal
    assert np.abs(own - other).max() < 1e-6
    assert np.abs(split_planar(*args).normal - other).max() < 1e-6
    for t in (261, 262, 263):
        force, stationary, gap = _planar_kkt_violation(args, other[:, t], t)
        assert force <= 1e-9
        assert stationary <= 1e-9
        assert gap <= 1e-9

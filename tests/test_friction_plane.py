"""The stick model's spatial friction solve (gaitc.dynamics.friction.stick) is per instant.

Its answer at an instant must not depend on which other instants share the batch (the blocked
check cuts a run into batches at will), and where the supports cannot give what is asked of them
it must still be a definite answer: every support sliding at mu N the way the body breaks away,
not a Newton iterate running off to 1e11 m/s. Oracles: the Coulomb limit (|F_i| = mu N_i, the
forces' moment about the turning centre), the same instant solved alone, and the balance of the
forces against the need where the floor can hold the body.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitc.dynamics import friction as fr

MU = 0.5


def _rows(*rows):
    """Stack instants given as (N (K,), X (K,), Y (K,), u (K, 2), need (3,)) padded to one K."""
    K = max(len(r[0]) for r in rows)

    def pad(a, shape):
        out = np.zeros(shape)
        out[:len(a)] = a
        return out
    N = np.stack([pad(r[0], K) for r in rows])
    X = np.stack([pad(r[1], K) for r in rows])
    Y = np.stack([pad(r[2], K) for r in rows])
    u = np.stack([pad(np.asarray(r[3], dtype=float).reshape(-1, 2), (K, 2)) for r in rows])
    need = np.stack([np.asarray(r[4], dtype=float) for r in rows])
    return N, X, Y, u, need


# two supports 0.2 m apart, 2 N each: they hold at most 2 * mu * 2 N * 0.1 m = 0.2 N m of yaw
PAIR = ([2.0, 2.0], [-0.1, 0.1], [0.0, 0.0])
# four supports, gripping while the body moves slowly and pushes lightly
HELD = ([1.0, 2.0, 1.5, 0.5], [-0.15, -0.05, 0.05, 0.15], [0.02, -0.03, 0.01, 0.0],
        [[0.01, 0.002], [0.0, -0.001], [-0.004, 0.003], [0.002, 0.0]], [0.05, -0.08, 0.01])
# the same supports, much faster (what sets the smoothing schedule of a whole batch)
FAST = (*HELD[:3], [[0.9, 0.2], [-0.7, 0.1], [0.3, -0.8], [0.5, 0.5]], [0.3, 0.1, -0.02])


def test_twisting_beyond_the_pair_s_grip_slides_both_supports_at_mu_n():
    """A yaw moment of 0.5 N m on two supports that hold 0.2 N m: the body spins about their middle,
    both slide at mu N across the line joining them, and the 0.3 N m left is what the contact cannot
    balance. The twist is a definite spin, not a runaway."""
    N, X, Y, u, need = _rows((*PAIR, [[0, 0], [0, 0]], [0.0, 0.0, 0.5]))
    sol = fr.stick(N, X, Y, u, need, MU)
    F = sol.force[0]
    # (to the creep law's smoothing: 1 - |F| / mu N ~ (CREEP / |v|)^2 / 2, the supports at ~0.1 m/s)
    assert np.allclose(np.hypot(F[:, 0], F[:, 1]), MU * N[0], rtol=1e-4)
    assert np.allclose(F[:, 0], 0.0, atol=1e-6 * MU * N[0].max())  # across the pair's line
    moment = float((X[0] * F[:, 1] - Y[0] * F[:, 0]).sum())
    assert moment == pytest.approx(2 * MU * 2.0 * 0.1, rel=1e-4)  # the pair's whole grip, with the need
    Vx, Vy, Omega = sol.twist[0]
    assert Omega < 0 and abs(Vx) < 1e-9 and abs(Vy) < 1e-9  # spins against the moment, about the middle
    assert abs(Omega) * 0.1 < 1e3  # held near 100x the supports' speeds (here CREEP), not 1e11 m/s
    assert sol.slip[0] == 1.0


def test_one_support_asked_for_yaw_gives_no_force_and_a_finite_spin():
    """One support cannot resist a turn about itself: it grips (zero force, as it does not move) and
    the moment is left unbalanced; the answer is finite and the same however often it is asked."""
    N, X, Y, u, need = _rows(([3.0], [0.0], [0.0], [[0.0, 0.0]], [0.0, 0.0, -0.2]))
    sol = fr.stick(N, X, Y, u, need, MU)
    assert np.all(np.isfinite(sol.twist)) and np.abs(sol.twist).max() < 1e3
    assert np.abs(sol.force).max() < 1e-6
    assert sol.twist[0, 2] > 0


@pytest.mark.parametrize("alone", [
    (*PAIR, [[0, 0], [0, 0]], [0.0, 0.0, 0.5]),  # beyond the grip
    ([3.0], [0.0], [0.0], [[0.01, 0.0]], [0.2, 0.1, -0.2]),  # one support, a force and a turn
    HELD,  # held
])
def test_an_instant_s_answer_does_not_depend_on_its_batch(alone):
    """The same instant alone, beside a fast-moving one, and beside many others: the same twist and
    forces to rounding (the smoothing schedule and the convergence test are the instant's own)."""
    one = fr.stick(*_rows(alone), MU)
    for batch in ((alone, FAST), (FAST, HELD, alone, (*PAIR, [[0.3, 0], [-0.3, 0]], [0.1, 0.0, 0.05]))):
        rows = _rows(*batch)
        at = batch.index(alone)
        sol = fr.stick(*rows, MU)
        K = one.force.shape[1]
        assert np.allclose(sol.twist[at], one.twist[0], rtol=1e-9, atol=1e-12), (sol.twist[at], one.twist[0])
        assert np.allclose(sol.force[at, :K], one.force[0], rtol=1e-9, atol=1e-12)
        assert np.all(sol.force[at, K:] == 0)


def test_where_the_floor_holds_the_forces_balance_the_need():
    """Gripping supports: the friction forces sum to the need and their moment is the need's."""
    N, X, Y, u, need = _rows(HELD, FAST)
    sol = fr.stick(N, X, Y, u, need, MU)
    assert not sol.short[0]
    F = sol.force[0]
    got = np.array([F[:, 0].sum(), F[:, 1].sum(), (X[0] * F[:, 1] - Y[0] * F[:, 0]).sum()])
    assert np.allclose(got, need[0], atol=1e-8)

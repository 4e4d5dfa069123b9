"""The estimator's per-event steps done for all events at once equal the one-event-at-a-time rules."""

import numpy as np
import pytest

from gaitc.dynamics import estimator as est
from gaitc.dynamics.newton_euler import Window


@pytest.mark.parametrize("D", [2, 3])
def test_gram_solve_is_the_pseudo_inverse_full_rank_or_not(D):
    rng = np.random.default_rng(D)
    R, P = 60, 5
    n = rng.random((R, P))
    n[::3, 1:] = 0.0  # one loaded point: rank 1
    n[1::3, 2:] = 0.0  # two: rank 2 (full in the plane)
    basis = np.concatenate([np.ones((R, 1, P)), rng.normal(size=(R, D - 1, P))], axis=1)
    basis[2::6, 1] = 0.3  # every point at the same X: rank-deficient
    G = (n[:, None, :] * basis) @ np.swapaxes(basis, 1, 2)
    rhs = rng.normal(size=(R, D))
    want = (np.linalg.pinv(G, rcond=1e-9) @ rhs[..., None])[..., 0]
    np.testing.assert_allclose(est._gram_solve(G, rhs), want, rtol=1e-9, atol=1e-12)


def test_landed_means_every_impact_window_later_windows_win():
    rng = np.random.default_rng(7)
    T, P, settle = 200, 6, 9
    normal = np.asfortranarray(rng.random((T, P)))
    events = [(10, 12), (40, 41), (44, 46), (195, 196)]  # overlapping windows; one kink near the end
    windows = [[Window(12, 30, 0.7), Window(5, 13, 0.3)], [Window(41, 50, 1.0)], [Window(46, 55, 0.5)],
               [Window(196, 210, 1.0)]]
    for layout in (normal, np.ascontiguousarray(normal)):  # time contiguous (planar) or not (spatial)
        out, lifted = est._landed(layout, events, windows, settle)
        want = layout.copy()
        for (_, k2), parts in zip(events, windows, strict=True):
            for w in parts:
                if w.start >= k2 and w.share > 0:
                    want[w.start:min(w.stop, T)] = layout[k2:min(k2 + settle, T)].mean(axis=0)
        assert lifted is None
        assert np.array_equal(out, want)


def test_releases_where_the_impulse_centre_lies_beyond_the_reachable_points():
    rng = np.random.default_rng(3)
    N, P, T = 4, 8, 30
    m, Iy = rng.random(N) + 0.1, rng.random(N) * 1e-3
    X, Z = rng.normal(size=(P, T)), rng.random((P, T)) * 0.02
    rx, rz, h = rng.normal(size=(N, T)) * 0.1, rng.normal(size=(N, T)) * 0.01, rng.random(T) * 0.05
    events = [(k - 1, k) for k in range(1, T)]
    excess = rng.normal(size=(len(events), 3 * N))
    want = []
    for (_, k2), ex in zip(events, excess, strict=True):
        ax, az, al = ex[:N] * m, ex[N:2 * N] * m, ex[2 * N:]
        Fz = az.sum()
        if Fz <= 0:
            want.append(True)
            continue
        centre = (-h[k2] * ax.sum() - (rz[:, k2] @ ax - rx[:, k2] @ az + Iy @ al)) / Fz
        xs = X[Z[:, k2] <= Z[:, k2].min() + 0.01, k2]
        want.append(not (xs.min() <= centre <= xs.max()))
    assert est._releases(events, excess, X, Z, 0.01, rx, rz, h, m, Iy) == want
    assert True in want and False in want


def test_deliver_adds_every_window_in_order_as_one_window_at_a_time():
    from gaitc.dynamics.newton_euler import deliver

    rng = np.random.default_rng(11)
    T = 50
    smooth, excess = rng.normal(size=(T, 3, 2)), rng.normal(size=(4, 3, 2))
    windows = [[Window(5, 9, 0.4), Window(7, 20, 0.6, rng.random((3, 2)))], [Window(8, 8, 1.0)],
               [Window(-3, 4, 0.5), Window(45, 80, 0.5)], []]  # overlapping, empty, clipped at both ends
    want = smooth.copy()
    for i, parts in enumerate(windows):
        for w in parts:
            w0 = min(max(w.start, 0), T - 1)
            w1 = min(max(w.stop, w0 + 1), T)
            want[w0:w1] += excess[i] * (w.share / (w1 - w0)) * (1.0 if w.weight is None else w.weight)
    assert np.array_equal(deliver(smooth, excess, windows), want)
    assert np.array_equal(deliver(smooth, excess, [[], []]), smooth)

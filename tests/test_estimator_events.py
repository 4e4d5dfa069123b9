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


def _windows_one_at_a_time(events, supports, ident, normal, robot, points_first=False, corners=0, owner=None,
                           released=None):
    """``_windows``' rules event by event, as sets and loops (docs/dynamics.md, "Landings")."""
    impact, look, N = robot.handover, 8 * robot.handover, robot.frames.links
    if not points_first:
        ident, normal = ident.T, normal.T
    held = normal > 1e-3 * normal.sum(axis=0)
    out, struck = [], []
    for i, (k1, k2) in enumerate(events):
        if released is not None and released[i]:
            out.append([Window(max(0, k2 + 1 - impact), k2 + 1, 1.0)])
            continue
        new = set(supports[k2].tolist()) - set(supports[k1 - 1].tolist()) - {-1}
        rocked = {p // corners for p in supports[k1 - 1].tolist() if p >= 0} if corners else set()
        start, lo = None, max(0, k1 - look)
        for p in new:
            if corners and p // corners in rocked:
                continue  # the other corner of a supporting link: struck
            loaded = [bool(np.any((ident[:, s] == p) & held[:, s])) for s in range(lo, k1)]
            if loaded[-1]:
                s0 = lo + max([j + 1 for j, on in enumerate(loaded) if not on], default=0)
                start = s0 if start is None else min(start, s0)
        part = 0.0 if start is None else min(max((k2 - start) / impact, 0.0), 1.0)
        parts = [Window(k2, k2 + robot.spread, 1.0 - part)]
        if start is not None and part > 0:
            parts.append(Window(start, k2 + 1, part))
        out.append(parts)
        loaded = owner[normal[:, k2] > 0] if owner is not None else np.zeros(0)
        if owner is None or part >= 1.0 or not new or loaded.size == 0:
            continue
        first, last = int(loaded.min()), int(loaded.max())
        if corners:  # box corner 4 k + 2 b_x + b_z: b_x = 1 the head-side corner
            head = first if any(p // 4 == first and (p // 2) % 2 == 1 for p in new) else 0
            tail = last + 1 if any(p // 4 == last and (p // 2) % 2 == 0 for p in new) else N
        else:  # chain point i: the head end of link i
            head = min(new) if min(new) <= first else 0
            tail = max(new) if max(new) >= last + 1 else N
        k = np.arange(N)
        if head > 0:
            struck.append((parts, k2, part, (k < head).astype(float), head - 1))
        if tail < N:
            struck.append((parts, k2, part, (k >= tail).astype(float), tail - 1))
    if struck:
        swing = est._rebound_samples(robot, np.array([s[3] for s in struck]), np.array([s[4] for s in struck]),
                                     np.array([s[1] for s in struck]))
        for (parts, k2, part, beyond, _), n in zip(struck, swing, strict=True):
            kick = est.REBOUND * (1.0 - part)
            parts.extend([Window(k2, k2 + robot.spread, part - 1.0, beyond),
                          Window(k2, k2 + n, 1.0 - part + kick, beyond),
                          Window(k2 + n, k2 + n + robot.handover, -kick, beyond)])
    return out


@pytest.mark.parametrize("plane", ["pitch", "spatial"])
@pytest.mark.parametrize("size", [(0.1, 0.033, 0.055), None])
def test_windows_for_all_events_at_once_equal_the_rules_event_by_event(monkeypatch, plane, size):
    """The kinks of real runs (box corners and chain points, planar and spatial bodies: releases,
    hand-overs, rocked links' other corners, struck cantilevers), all events at once."""
    from gaitc.dynamics import Environment, estimate
    from tests._dynamics_support import make_profile, serpenoid, trajectory

    n = 8
    axes = ["pitch"] * (n - 1) if plane == "pitch" else ["pitch", "yaw"] * ((n - 1) // 2) + ["pitch"] * ((n - 1) % 2)
    prof = make_profile(axes, size=size)
    t = np.arange(1200) / 100.0
    s = 0.2 * t
    angles = serpenoid(s, np.pi / 5, 1.5, n, 0.1 * n)
    if plane == "spatial":
        angles[:, 1::2] = serpenoid(s + 0.05, np.pi / 8, 0.75, n, 0.1 * n)[:, 1::2]
    seen = []
    fast = est._windows

    def recorded(*args, **kwargs):
        got = fast(*args, **kwargs)
        seen.append((got, _windows_one_at_a_time(*args, **kwargs)))
        return got

    monkeypatch.setattr(est, "_windows", recorded)
    estimate(trajectory(prof, t, angles, s), prof, Environment(0.3, g=9.8))
    # (a spatial first pose that can come to rest in more than one lie: one call per lie)
    assert seen and all(len(got) == len(want) for got, want in seen) and sum(len(got) for got, _ in seen) > 20
    kinds = set()
    for a, b in ((a, b) for got, want in seen for a, b in zip(got, want, strict=True)):
        assert [(w.start, w.stop, w.share) for w in a] == [(w.start, w.stop, w.share) for w in b]
        for wa, wb in zip(a, b, strict=True):
            assert (wa.weight is None and wb.weight is None) or np.array_equal(wa.weight, wb.weight)
        kinds.add(len(a))
    assert len(kinds) > 1  # not every event alike

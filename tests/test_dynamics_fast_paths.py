"""The estimator's vectorised helpers against brute-force references written here: the packing of
loaded sets (bit path and the nonzero path), the stacked suffix sums, the lower-hull bridge, the
friction's Newton solve, the cantilevers' rebound times, and the heap setting of the CLI."""

from __future__ import annotations

import ctypes
import math
import sys

import numpy as np
import pytest

from gaitc._heap import keep_freed_memory
from gaitc.dynamics.contact import _bridge
from gaitc.dynamics.estimator import _rebound_samples
from gaitc.dynamics.friction import CREEP, _solve_line
from gaitc.dynamics.normals import _col_bits, _pack, _suffix_stack, _unpack_bits


def packed_by_hand(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    P, R = mask.shape
    K = max([int(mask[:, r].sum()) for r in range(R)] + [1])
    idx = np.zeros((K, R), dtype=np.int64)
    valid = np.zeros((K, R), dtype=bool)
    for r in range(R):
        rows = [p for p in range(P) if mask[p, r]]
        for k, p in enumerate(rows):
            idx[k, r], valid[k, r] = p, True
    return idx, valid


@pytest.mark.parametrize("P", [1, 5, 32, 52, 53, 70])
def test_pack_matches_a_loop(P):
    rng = np.random.default_rng(P)
    mask = rng.random((P, 41)) < rng.random(41)  # columns from empty to full
    mask[:, 0] = False
    mask[:, 1] = True
    idx, valid = _pack(mask)
    ref_idx, ref_valid = packed_by_hand(mask)
    assert np.array_equal(valid, ref_valid)
    assert np.array_equal(idx, ref_idx)


def test_unpack_bits_pads_beyond_the_set_bits():
    mask = np.zeros((52, 3), dtype=bool)
    mask[[0, 51], 0] = True  # the lowest and the highest bit a column can hold
    mask[7, 2] = True
    bits = _col_bits(mask)
    assert bits.tolist() == [1 + 2**51, 0, 2**7]
    idx, valid = _unpack_bits(bits, 4)
    assert idx[:, 0].tolist() == [0, 51, 0, 0] and valid[:, 0].tolist() == [True, True, False, False]
    assert not valid[:, 1].any() and idx[:, 1].tolist() == [0, 0, 0, 0]
    assert idx[0, 2] == 7 and valid[:, 2].tolist() == [True, False, False, False]
    assert _col_bits(np.zeros((53, 2), dtype=bool)) is None


@pytest.mark.parametrize("P", [1, 7, 8, 9, 16, 31, 52])
def test_col_bits_sets_bit_p_where_row_p_is_set(P):
    rng = np.random.default_rng(P)
    mask = rng.random((P, 300)) < 0.4
    mask[:, 0], mask[:, 1] = True, False  # every bit, none
    want = [sum(1 << p for p in range(P) if mask[p, r]) for r in range(mask.shape[1])]
    assert _col_bits(mask).tolist() == want
    assert _col_bits(mask[:, ::2]).tolist() == want[::2]  # a strided view


@pytest.mark.parametrize("R", [9, 200])  # (summed by cumsum, and a row at a time)
@pytest.mark.parametrize("J", [0, 1, 15, 70])
def test_suffix_stack_is_a_suffix_sum(J, R):
    v = np.random.default_rng(J).normal(size=(2, J, R))
    out = _suffix_stack(v)
    assert out.shape == (2, J + 1, R)
    for i in range(2):
        for j in range(J + 1):
            assert np.allclose(out[i, j], v[i, j:].sum(axis=0), rtol=1e-13, atol=1e-13)


def bridge_by_hand(x: np.ndarray, z: np.ndarray, xs: float) -> tuple[int, int]:
    """The lower-hull edge over xs: the pair (left of or at xs, right of it) with every point on
    or above their line."""
    P = x.size
    for i in range(P):
        for j in range(P):
            if not (x[i] <= xs < x[j]):
                continue
            line = z[i] + (z[j] - z[i]) * (x - x[i]) / (x[j] - x[i])
            if np.all(z >= line - 1e-12):
                return i, j
    raise AssertionError("no bridge")


def test_bridge_matches_the_lower_hull():
    rng = np.random.default_rng(3)
    P, R = 12, 60
    x = rng.random((P, R))
    z = rng.random((P, R)) ** 2
    xs = rng.uniform(x.min(axis=0) + 0.05, x.max(axis=0) - 0.05)
    a, b = _bridge(x, z, xs)
    for r in range(R):
        assert (int(a[r]), int(b[r])) == bridge_by_hand(x[:, r], z[:, r], xs[r])


def test_solve_line_balances_the_need():
    rng = np.random.default_rng(5)
    K, T = 4, 200
    w = rng.random((K, T)) * (rng.random((K, T)) > 0.3)
    w[:, :3] = 0.0  # instants with no support
    u = rng.normal(scale=0.05, size=(K, T))
    need = 0.8 * w.sum(axis=0) * rng.uniform(-1, 1, T)
    V = _solve_line(w, u, need, 60)
    x = u + V
    G = -(w * x / np.sqrt(x * x + CREEP**2)).sum(axis=0) - need
    loaded = w.sum(axis=0) > 0
    assert np.all(np.abs(G[loaded]) <= 1e-9 * (1 + w.sum(axis=0)[loaded]))
    assert np.all(V[~loaded] == 0.0)


class _Frames:
    def __init__(self, com, p, masses):
        self.com, self.p, self.masses = com, p, masses


class _Robot:
    def __init__(self, frames, inertia, compliance, dt):
        self.frames, self.inertia, self.compliance, self.dt = frames, inertia, compliance, dt


def test_rebound_samples_quarter_period():
    rng = np.random.default_rng(8)
    T, N = 20, 6
    frames = _Frames(rng.normal(size=(T, N, 3)), rng.normal(size=(T, N + 1, 3)), rng.uniform(0.05, 0.2, N))
    robot = _Robot(frames, rng.uniform(1e-5, 1e-4, (N, 3)), rng.uniform(0.05, 0.5, N - 1), 0.002)
    links = np.array([[1.0] * 2 + [0.0] * 4, [0.0] * 3 + [1.0] * 3])
    root, t = np.array([1, 2]), np.array([4, 17])
    got = _rebound_samples(robot, links, root, t)
    for c in range(2):
        inertia = 0.0
        for k in range(N):
            if links[c, k] > 0:
                d = frames.com[t[c], k] - frames.p[t[c], root[c] + 1]
                inertia += frames.masses[k] * float(d @ d) + robot.inertia[k, 1]
        quarter = 0.5 * math.pi * math.sqrt(inertia * robot.compliance[root[c]])
        assert got[c] == max(1, round(quarter / robot.dt))


@pytest.mark.skipif(not sys.platform.startswith("linux") or not hasattr(ctypes.CDLL(None), "mallopt"),
                    reason="glibc's mallopt")
def test_keep_freed_memory_is_set_once():
    assert keep_freed_memory() is True
    assert keep_freed_memory() is True


@pytest.mark.parametrize("share", [2.0, 0.6, None])
def test_check_dynamics_findings_as_the_series_gives_them(share):
    """The torque findings from the estimate's own sustained series: the same as the check of the
    torque averaged here (``sustained``), limits above, across and right at the peaks."""
    import dataclasses

    from gaitc.check.torque import check_dynamics, check_torque, sustained
    from gaitc.dynamics import Environment, estimate
    from tests._dynamics_support import chapter_case

    traj, prof = chapter_case(T=6.0)
    est = estimate(traj, prof, Environment(0.3))
    peak = np.asarray(est.peak_torque)
    joints = []
    for j, joint in enumerate(prof.joints):
        limit = peak[j] if share is None and j == 3 else (share or 1.5) * float(np.median(peak))
        # (the margin moves the limit; the stall torque would change the servos' yield too)
        servo = dataclasses.replace(joint.servo, torque_margin=limit / joint.servo.stall_torque)
        joints.append(dataclasses.replace(joint, servo=servo))
    prof = dataclasses.replace(prof, joints=tuple(joints))
    tq, findings = check_dynamics(traj, prof, Environment(0.3))
    torque = np.asarray(est.torque)
    expected = check_torque(sustained(torque, traj.rate, 0.02), traj.time, prof, raw=torque, band=tq.band,
                            sources=tq.peak_source)
    got = [f for f in findings if f.code.startswith("torque")]
    assert [(f.code, f.message) for f in got] == [(f.code, f.message) for f in expected]
    if share == 0.6:
        assert got  # some joints over their limit

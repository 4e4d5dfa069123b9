"""Landings on a compliant chain: where a kink's impulse goes and how a struck cantilever springs back.

Truth: the impulse of a velocity kink is dv (conservation of momentum, whatever the windows do);
which end of a body is struck at its root follows from the geometry of the landing (docs/dynamics.md,
"Landings"); and the physics engine (MuJoCo) for the chapter body's sustained peaks, where the
estimator used to be 26-40 % low on the head half (the head end springing back off its servos).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitc.dynamics import Environment, estimate
from gaitc.dynamics.estimator import _cantilevers
from gaitc.dynamics.newton_euler import Window, impulse, second_derivative
from tests._dynamics_support import make_profile, serpenoid, trajectory

DT = 0.01


def _kinked(T: int = 40, k: int = 20, v0: float = -0.04, v1: float = 0.05) -> np.ndarray:
    """(T, 2) positions moving at v0, then from sample k on at v1 (two columns, the same motion)."""
    t = np.arange(T) * DT
    x = np.where(np.arange(T) < k, v0 * t, v0 * t[k] + v1 * (t - t[k]))
    return np.stack([x, x], axis=1)


def test_windows_deliver_the_kinks_impulse_and_weights_act_per_column() -> None:
    k, dv = 20, 0.09
    acc = second_derivative(_kinked(k=k), DT)
    # plain window: the whole kink lands on sample k (the straight line elsewhere is zero)
    plain = impulse(acc, [(k, k)], [[Window(k, k + 1, 1.0)]])
    assert plain.sum(axis=0) * DT == pytest.approx([dv, dv], abs=1e-12)
    assert plain[k] * DT == pytest.approx([dv, dv], abs=1e-12)
    # a weighted pair (a rebound and its give-back) on column 1 only: column 0 as before, column 1
    # gets twice the impulse over the first three samples and the same net impulse in the end
    w = np.array([0.0, 1.0])
    parts = [Window(k, k + 1, 1.0), Window(k, k + 1, -1.0, w), Window(k, k + 3, 2.0, w),
             Window(k + 3, k + 10, -1.0, w)]
    out = impulse(acc, [(k, k)], [parts])
    assert out.sum(axis=0) * DT == pytest.approx([dv, dv], abs=1e-12)
    assert out[k:k + 3].sum(axis=0) * DT == pytest.approx([dv, 2 * dv], abs=1e-12)
    assert out[k + 3:k + 10, 1] * DT == pytest.approx(np.full(7, -dv / 7), abs=1e-12)
    assert out[k + 3:k + 10, 0] == pytest.approx(np.zeros(7), abs=1e-9)


def test_a_cantilever_is_struck_only_when_the_landing_is_at_its_root() -> None:
    N = 10
    owner = np.repeat(np.arange(N), 2)  # the two bottom corners of every box, link by link
    normal = np.zeros(2 * N)
    normal[[2 * 3, 2 * 3 + 1, 2 * 7]] = 5.0  # the body rests on links 3 and 7

    def corner(link: int, head: bool) -> int:  # planar identity 4 k + 2 b_x + b_z, bottom face
        return 4 * link + 2 * int(head)

    def struck(*points: int) -> list[tuple[list[float], int]]:
        """The cantilevers one landing on ``points`` strikes: (links, root joint) each."""
        after = np.array([list(points)])
        head, tail = _cantilevers(after, np.ones_like(after, dtype=bool), owner, normal[:, None], N, True)
        k = np.arange(N)
        return ([((k < head[0]).astype(float).tolist(), int(head[0]) - 1)] if head[0] > 0 else []) + \
            ([((k >= tail[0]).astype(float).tolist(), int(tail[0]) - 1)] if tail[0] < N else [])

    # link 3's head-side corner lands: the head end (links 0-2) hangs off it, root joint 2
    assert struck(corner(3, True)) == [([1.0] * 3 + [0.0] * 7, 2)]
    # its tail-side corner lands: the head end's root is lifted, not struck
    assert struck(corner(3, False)) == []
    # link 7's tail-side corner lands: the tail end (links 8, 9) is struck at joint 7
    assert struck(corner(7, False)) == [([0.0] * 8 + [1.0] * 2, 7)]
    assert struck(corner(7, True)) == []
    # a landing between the outermost supports strikes no cantilever
    assert struck(corner(5, True)) == []
    # both ends at once (two corners landed on), the head end first
    assert struck(corner(3, True), corner(7, False)) == [([1.0] * 3 + [0.0] * 7, 2), ([0.0] * 8 + [1.0] * 2, 7)]


def test_chapter_body_head_half_matches_the_engine() -> None:
    """MuJoCo, chapter 3.2 body (12 s at 0.2 m/s, 20 N m servos): joints 3-6, whose sustained peaks
    are the head end springing back after a trough link rocks onto its head-side corner, within 25 %
    (they were 26-40 % low), and the tail half not pushed out of 25 % by it."""
    pytest.importorskip("mujoco")
    from gaitc.dynamics import Environment, estimate
    from gaitc.gait.compiler import compile_gait
    from gaitc.sim.mjcf import SimSettings
    from gaitc.sim.run import simulate

    traj, profile = compile_gait("sim16-wave", duration=12.0,
                                 overrides={"motion.ramp": "1.2s", "motion.accel": "0.1666666667m/s^2"})
    joints = tuple(dataclasses.replace(j, servo=dataclasses.replace(j.servo, stall_torque=20.0))
                   for j in profile.joints)
    profile = dataclasses.replace(profile, joints=joints)
    sim = simulate(traj, profile, SimSettings(), estimate=False)
    est = estimate(traj, profile, Environment.from_meta(traj.meta))
    ratio = np.array([j.peak_torque for j in sim.joints]) / est.peak_torque
    assert np.all(np.abs(ratio[2:6] - 1) <= 0.25), ratio
    assert np.all(np.abs(ratio[6:] - 1) <= 0.25), ratio


def test_a_support_letting_go_takes_no_impulse():
    # a long, low wave (17 links, K = 0.78): every so often the rest's pivot passes from the head
    # (or tail) link to a trough link's face and the end lifts off. That kink of the rest is a
    # release: the impulse would have to come from the end letting go (the old estimate put 12 N,
    # more than the whole 8.8 N body, on the head link for one sample, and read joint 1 1.5x high)
    n = 17
    prof = make_profile(["pitch"] * (n - 1), length=0.1, mass=0.053, size=(0.1, 0.04, 0.04),
                        inertia=0.053 * (0.01 + 0.0016) / 12)
    servo = dataclasses.replace(prof.joints[0].servo, stall_torque=7.5, stall_deflection=np.radians(1.08))
    prof = dataclasses.replace(prof, joints=tuple(dataclasses.replace(j, servo=servo) for j in prof.joints))
    t = np.arange(801) / 100
    L, K = 1.7, 0.78
    s = 0.175 * L / K * np.where(t < 1, 0.5 * t * t, t - 0.5)
    est = estimate(trajectory(prof, t, serpenoid(s, np.radians(29), K, n, L), s), prof, Environment(0.54))
    weight = n * 0.053 * 9.81
    assert est.normal_force[:, 0].max() < weight and est.normal_force[:, -1].max() < weight


# ---------------------------------------------------------------- an impact lands where the body rests


def test_an_impacts_load_is_taken_by_the_supports_in_their_sustained_shares():
    # lever rule: two supports at X = -1 and +1 carrying 2 N each, a third point between them
    # carrying nothing; a 6 N impulsive load with a moment of 2 N m about the origin goes to the
    # two supports (2 and 4 N: their sum 6, moment 4 - 2 = 2), none to the idle point (the elastic
    # split of the same force held still would sag the body onto it)
    from gaitc.dynamics.estimator import _struck

    normal = np.array([[2.0, 0.0, 2.0], [2.0, 0.0, 2.0]])
    X = np.array([[-1.0, 0.0, 1.0]] * 2)
    Y = np.array([[0.0, 0.5, 0.0]] * 2)
    out, bad = _struck(normal, X, Y, np.array([6.0, 0.0]), np.array([[2.0, 0.0], [0.0, 0.0]]))
    assert bad.size == 0
    np.testing.assert_allclose(out[0], [4.0, 0.0, 6.0])
    np.testing.assert_allclose(out[1], normal[1])  # no impulse: the sustained loads as they are
    # planar form (no Y), and a moment beyond the supports: they would have to pull
    out, bad = _struck(normal, X, None, np.array([1.0, 0.0]), np.array([[10.0], [0.0]]))
    assert bad.tolist() == [0]


def test_links_idle_after_a_landing_are_not_struck_by_it():
    # flapping on a 9-link flat box body (the fidelity matrix's flapping #0): the box rolls over
    # its edge onto its next face about every 0.4 s, the floor giving ~0.35 N s. MuJoCo's impulse
    # lands on the links the body then rests on (its ends), none on the middle links that carry
    # nothing after; the earlier estimate spread it evenly over every link (the idle ones took
    # 0.997 of the mean link's share), so the joints felt no bending from it
    from benchmarks.estimator_vs_mujoco import matrix_cases, matrix_profile, matrix_trajectory

    case = next(c for c in matrix_cases() if c.family == "flapping" and c.number == 0)
    profile = matrix_profile(case)
    traj = matrix_trajectory(case, profile)
    N = estimate(traj, profile, Environment.from_meta(traj.meta)).normal_force
    weight = float(np.median(N.sum(axis=1)))
    landings = np.flatnonzero(N.sum(axis=1) > 1.5 * weight)
    assert landings.size >= 6
    worst = 0.0
    for t in landings:
        idle = N[t + 1:t + 6].mean(axis=0) < 0.05 * weight / N.shape[1]
        if idle.any():
            worst = max(worst, float(N[t, idle].max() / N[t].mean()))
    assert 0.0 < worst < 0.75

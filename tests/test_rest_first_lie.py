"""The spatial rest's first lie: a body put down in a pose that cannot stand tips the way gravity
turns it (contact.rest_spatial from straight above), and where its fall can carry it on to other
lies, the estimate takes the worse of them (contact.first_lies, estimator.outcome)."""

import math

import numpy as np
import pytest

from gaitc.dynamics.contact import Points, first_lies, rest_spatial


def _arch(bulge: float, height: float = 0.3) -> tuple[Points, np.ndarray]:
    """A rigid arch of tube points (4 cm square) in the body's x-z plane standing on its ends (the
    middle ``height`` m up), bowed sideways by ``bulge`` m at its crown; equal masses, so the CoG is
    the points' mean."""
    s = np.linspace(-1.0, 1.0, 41)
    rows = []
    for dy in (-0.02, 0.02):
        for dz in (-0.02, 0.02):
            rows.append(np.stack([0.5 * s, bulge * (1 - s * s) + dy, height * (1 - s * s) + dz], axis=1))
    pts = np.concatenate(rows)[None]  # (1, P, 3)
    P = pts.shape[1]
    points = Points(pts[..., 0], pts[..., 1], pts[..., 2], np.zeros(P, dtype=int), np.full(P, 1.0 / P))
    return points, pts.mean(axis=1)


def _W(points: Points, cog: np.ndarray) -> np.ndarray:
    return np.stack([points.x[0], points.y[0], points.z[0]], axis=-1) - cog[0]


@pytest.mark.parametrize("bulge", [0.05, -0.05, 0.08, -0.04])
def test_an_arch_on_its_ends_falls_to_the_side_its_cog_leans_to(bulge):
    # standing on its two ends its support is a line; the CoG's foot lies off it on the bulge's
    # side, so gravity's moment about that line turns the arch over onto that side, where it lies
    # with its plane on the floor: the floor's normal (body frame) points away from the bulge
    points, cog = _arch(bulge)
    up = rest_spatial(points, cog).up[0]
    assert np.sign(up[1]) == -np.sign(bulge)
    assert abs(up[1]) > 0.95  # lying on its side, not balanced on its ends
    assert abs(up[2]) < 0.3


def test_an_arch_whose_cog_stays_over_its_feet_stands():
    # bowed by 1 cm its CoG's foot (0.6 cm off the line) stays on the feet's 4 cm width: it stands,
    # and a body that lies as it is put down has that one lie
    points, cog = _arch(0.01)
    rest = rest_spatial(points, cog)
    assert np.allclose(rest.up[0], [0.0, 0.0, 1.0], atol=1e-9)
    assert rest.height[0] == pytest.approx(cog[0, 2] + 0.02)
    assert first_lies(points, cog) == [None]


def _hump(W: np.ndarray, up: np.ndarray) -> float:
    """The CoG's highest height rolling on about the arch's long axis (x) from the lie ``up``, away
    from standing (the way its fall turned it): the support function along the roll, by angle."""
    phi0 = math.atan2(-up[1], up[2])  # up = (0, -sin phi, cos phi) after turning phi about x
    sense = math.copysign(1.0, phi0)
    h = []
    for phi in phi0 + sense * np.linspace(0.0, math.pi, 2001)[1:]:
        down = np.array([0.0, math.sin(phi), -math.cos(phi)])
        h.append(float((W @ down).max()))
    h = np.array(h)
    top = int(np.flatnonzero(np.diff(h) < 0)[0])
    return float(h[top])


@pytest.mark.parametrize("height,bulge", [(0.3, 0.1), (0.3, 0.05), (0.05, 0.1), (0.02, 0.05), (0.2, 0.1)])
def test_a_fall_rolls_on_over_the_next_hump_only_with_the_energy_it_released(height, bulge):
    # no loss at the landings: the arch falls from its CoG's height as put down (h0) and rolls on
    # over the hump ahead of its first lie if, and only if, that hump is lower than h0; every lie
    # found is a rest (put down on it, it stays) below h0
    points, cog = _arch(bulge, height)
    W = _W(points, cog)
    h0 = float((W @ np.array([0.0, 0.0, -1.0])).max())
    lies = first_lies(points, cog)
    assert lies[0] is None
    first = rest_spatial(points, cog).up[0]
    assert first[2] < 1.0 - 1e-6  # it fell
    assert (len(lies) > 1) == (_hump(W, first) < h0)
    for up in lies[1:]:
        rest = rest_spatial(points, cog, up=up)
        assert np.allclose(rest.up[0], up, atol=1e-9)
        assert rest.height[0] < h0
        assert not np.allclose(up, first, atol=1e-6)


def _sidewinding_0():
    from benchmarks.estimator_vs_mujoco import find_case, matrix_profile, matrix_trajectory

    case = find_case("sidewinding #0")  # 31 links, K 0.58: its first pose is an arch 0.48 m high
    profile = matrix_profile(case)
    return matrix_trajectory(case, profile), profile


def test_the_estimate_of_a_falling_first_pose_takes_the_worse_lie_at_every_joint():
    # MuJoCo's body (put down upright) falls over, past its side, and lies upside down; the rest
    # from straight above lies on its side. Both lies are within the fall's reach: every joint's
    # sustained peak is the larger of the two, and the friction need the larger
    from gaitc.dynamics import Environment, estimate
    from gaitc.dynamics.estimator import figures, lying_first, outcome
    from gaitc.dynamics.kinematics import link_frames

    traj, profile = _sidewinding_0()
    env = Environment.from_meta(traj.meta)
    lies = lying_first(link_frames(profile, traj.angles))
    assert len(lies) == 2 and lies[1][2] < -0.8  # on its side, and rolled on over onto its back
    each = [figures(traj, env, "stick", 0.02, outcome(traj, profile, env, up=lie, lies=False)) for lie in lies]
    est = estimate(traj, profile, env)
    peaks = np.stack([e.peak_torque for e in each])
    assert np.allclose(est.peak_torque, peaks.max(axis=0), rtol=1e-12, atol=1e-12)
    assert np.any(peaks[1] > peaks[0] * 1.2)  # the other lie loads some joints far more
    need = np.fmax(each[0].required_friction, each[1].required_friction)
    assert np.allclose(est.required_friction, need, equal_nan=True)


def test_a_falling_first_pose_is_checked_in_blocks_as_a_whole():
    from gaitc.check import blocked
    from gaitc.dynamics import Environment
    from gaitc.dynamics.estimator import outcome

    traj, profile = _sidewinding_0()
    env = Environment.from_meta(traj.meta)
    whole = outcome(traj, profile, env)
    stats: dict = {}
    part = blocked.blocked_outcome(traj, profile, env, block=250, pad=90, stats=stats)
    for name in ("torque", "torque_tail", "required", "normal"):
        a, b = np.asarray(getattr(whole, name)), np.asarray(getattr(part, name))
        ok = np.isfinite(a)
        assert np.array_equal(ok, np.isfinite(b)), name
        assert np.abs(a[ok] - b[ok]).max() <= 1e-9 * np.abs(a[ok]).max() + 1e-12, name
    assert stats["seams"] > 0

"""The estimator as a measurement: the same physical motion gives the same answer at any sample
rate, a body that does nothing costs nothing, no floating-point trouble, and the pieces (the
elastic split of the normal forces, a fall) against independent truth."""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest

from gaitc.dynamics import Environment, estimate
from gaitc.dynamics.contact import PlanarBody, rest_planar
from gaitc.dynamics.kinematics import link_frames
from gaitc.dynamics.normals import LineChain, split_planar
from gaitc.dynamics.tipping import settle_planar
from tests._dynamics_support import make_profile, serpenoid, sim16, trajectory

G = 9.81


def chapter_wave(rate: float, speed: float, seconds: float = 6.0):
    """The chapter's 16-link K = 2 wave at a constant, slow ds/dt, sampled at ``rate``."""
    prof = sim16()
    t = np.arange(int(round(seconds * rate)) + 1) / rate
    s = speed * t
    return trajectory(prof, t, serpenoid(s, np.pi / 6, 2, 16, 1.6), s), prof


# ----------------------------------------------------------------------------- the sample rate


def test_a_slow_gait_gives_the_same_sustained_peaks_at_every_rate():
    peaks = []
    for rate in (30, 60, 120, 240, 1000):
        traj, prof = chapter_wave(rate, speed=0.02)
        peaks.append(estimate(traj, prof, Environment(0.3)).peak_torque)
    peaks = np.array(peaks)
    spread = (peaks.max(axis=0) - peaks.min(axis=0)) / peaks.max(axis=0)
    assert spread.max() < 0.03
    assert peaks.max() > 1.0  # the wave does load the body


def test_a_faster_gait_converges_as_the_rate_rises():
    # impacts (boxes landing on their next corner) grow with speed; once the 20 ms window spans
    # several samples their sustained average no longer depends on the rate
    a = estimate(*chapter_wave(240, speed=0.05, seconds=4.0), Environment(0.3)).peak_torque
    b = estimate(*chapter_wave(1000, speed=0.05, seconds=4.0), Environment(0.3)).peak_torque
    assert np.abs(a - b).max() < 0.03 * b.max()


@pytest.mark.parametrize("axes", [["pitch", "yaw"] * 4, ["pitch"] * 8])
@pytest.mark.parametrize("rate", [30.0, 100.0, 1000.0])
def test_a_nearly_straight_body_lying_still_costs_nothing_at_any_rate(axes, rate):
    # the streaming engineer's case: one pitch joint bent by -3 mrad, a robot lying still
    prof = make_profile(axes, length=[0.1] + [0.06] * 8, mass=[0.15] + [0.08] * 8, size=(0.06, 0.0465, 0.034))
    prof = _with_stall(prof, 1.4)
    q = np.zeros(len(axes))
    q[2] = -0.003
    t = np.arange(int(rate) + 1) / rate
    est = estimate(trajectory(prof, t, np.tile(q, (t.size, 1))), prof, Environment(0.3))
    assert est.energy < 1e-12 and est.energy_per_distance == 0 and est.distance < 1e-12
    assert np.abs(est.torque - est.torque[0]).max() < 1e-9  # nothing happens over time
    # the bend is at most flattened by the servos' yield: no more than 3 mrad / compliance
    compliance = math.radians(3.0) / 1.4
    assert np.abs(est.torque).max() <= 0.003 / compliance * 1.02
    assert np.abs(est.residual).max() < 1e-6


def _with_stall(prof, stall: float):
    import dataclasses

    joints = tuple(dataclasses.replace(j, servo=dataclasses.replace(j.servo, stall_torque=stall)) for j in prof.joints)
    return dataclasses.replace(prof, joints=joints)


def test_no_floating_point_warnings_on_planar_or_spatial_gaits():
    prof = make_profile(["pitch", "yaw"] * 4, length=[0.14] + [0.07] * 8, mass=[0.2] + [0.1] * 8)
    t = np.arange(0, 3.0, 1 / 100)
    ph = 2 * np.pi * 0.5 * t[:, None]
    i = np.arange(4)[None, :]
    cases = [
        np.stack([0.5 * np.sin(ph[:, 0] + i[0, k]) for k in range(4) for _ in (0, 1)], axis=1),  # rolling
        np.stack([0.6 * np.sin(ph[:, 0] + np.pi * k / 2 + (np.pi / 2 if j else 0.0))
                  for k in range(4) for j in (0, 1)], axis=1),  # sidewinding-like
        np.where(np.arange(8)[None, :] % 2 == 0, 0.7 * np.sin(ph - np.arange(8)[None, :]), 0.0),  # planar wave
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(all="raise", under="ignore"):
            for q in cases:
                est = estimate(trajectory(prof, t, q), prof, Environment(0.3))
                assert np.all(np.isfinite(est.torque))


def test_a_spatial_body_tipping_over_at_a_high_rate_stays_bounded():
    # a lateral rolling motion sampled at 1000 Hz: the rest tips from edge to edge; the falls
    # and landings are simulated, so nothing scales with 1/dt (earlier versions: 2e10 N m)
    prof = make_profile(["pitch", "yaw"] * 4, length=[0.14] + [0.07] * 8, mass=[0.2] + [0.1] * 8)
    peaks = []
    for rate in (100.0, 1000.0):
        t = np.arange(0, 1.5, 1 / rate)
        phase = 2 * np.pi * 0.5 * t[:, None]
        pitch = 0.5 * np.sin(phase)
        yaw = 0.5 * np.sin(phase + np.pi / 2)
        q = np.concatenate([np.repeat(pitch, 1, axis=1), np.repeat(yaw, 1, axis=1)] * 4, axis=1)
        est = estimate(trajectory(prof, t, q), prof, Environment(0.5))
        assert np.all(np.isfinite(est.torque))
        peaks.append(est.peak_torque.max())
    assert peaks[1] < 1.5 * peaks[0] + 0.05


# ----------------------------------------------------------------------------- the normal-force split


def _brute_force_split(X, Z, owner, k, load, moment, joints_x, compliance, tau0):
    """The elastic split by enumeration of the loaded set, written apart from gaitc: for every
    subset of points, the KKT system of min sum c tau^2/2 + sum (Z N + N^2/2k) subject to
    sum N = load, sum N X = moment; keep the solution with N >= 0 and every unloaded point's gap
    >= 0 (the complementarity conditions of the convex problem: its unique optimum)."""
    P, J = X.size, joints_x.size
    B = np.zeros((J, P))  # torque at joint j per unit upward force at point i (head side only)
    for j in range(J):
        for i in range(P):
            if owner[i] <= j:
                B[j, i] = -(X[i] - joints_x[j])
    H = B.T @ np.diag(compliance) @ B + np.diag(1.0 / k)
    f = Z + B.T @ (compliance * tau0)
    E = np.stack([np.ones(P), X])
    best = None
    for n in range(1, P + 1):
        for A in itertools.combinations(range(P), n):
            A = list(A)
            M = np.zeros((n + 2, n + 2))
            M[:n, :n] = H[np.ix_(A, A)]
            M[:n, n:] = -E[:, A].T
            M[n:, :n] = E[:, A]
            rhs = np.concatenate([-f[A], [load, moment]])
            try:
                y = np.linalg.solve(M, rhs)
            except np.linalg.LinAlgError:
                continue
            N = np.zeros(P)
            N[A] = y[:n]
            lam = y[n:]
            gap = H @ N + f - E.T @ lam
            if N.min() >= -1e-9 and all(gap[i] >= -1e-9 for i in range(P) if i not in A):
                best = N
                break
        if best is not None:
            break
    return best


def test_elastic_split_matches_enumeration_of_the_loaded_set():
    rng = np.random.default_rng(5)
    N_links, J = 6, 5
    owner = np.repeat(np.arange(N_links), 2)
    X = np.sort(rng.uniform(-0.3, 0.3, size=12))
    Z = np.abs(rng.normal(0, 0.002, size=12))
    Z[[2, 7, 10]] = 0.0  # three troughs on the floor, the rest a little above
    joints_x = np.linspace(0.25, -0.25, J)
    compliance = np.full(J, math.radians(3) / 2.0)
    tau0 = rng.normal(0, 0.3, size=J)
    k = np.full(12, 2e4)
    load, moment = 9.0, 0.2
    truth = _brute_force_split(X, Z, owner, k, load, moment, joints_x, compliance, tau0)
    chain = LineChain(joints_x[:, None], np.ones(J), compliance, tau0[:, None])  # (J, T) layout
    got = split_planar(X[:, None], Z[:, None], owner, k, np.array([load]), np.array([moment]), chain, N_links, 0.05)
    assert truth is not None
    assert np.allclose(got.normal[:, 0], truth, atol=1e-6 * load)
    assert got.normal[:, 0].sum() == pytest.approx(load)
    assert (got.normal[:, 0] * X).sum() == pytest.approx(moment)


# ----------------------------------------------------------------------------- a fall


def test_a_fall_conserves_energy_about_its_pivot():
    # two links, the tail heavy and leaning forward over the head link (q > 90 deg); as q slowly
    # falls below about 75 deg the CoG passes behind the head link's tail-end corner and the body
    # falls backward about it until the tail link's end lands. With the shape nearly frozen during
    # the fall, 1/2 I_p w^2 + M g h is constant (I_p about the pivot, h the CoG's height over it),
    # computed here from the rest the estimator followed.
    prof = make_profile(["pitch"], length=[0.2, 0.2], mass=[0.1, 0.4], size=(0.2, 0.03, 0.02))
    rate = 1000.0
    t = np.arange(0, 7.0, 1 / rate)
    q = np.maximum(2.0 - 0.1 * t, 1.2)
    frames = link_frames(prof, q[:, None])
    body = PlanarBody(frames)
    inertia = np.array([lk.inertia for lk in prof.links])
    rock = settle_planar(body, rest_planar(body), np.array([0.0, -G]), inertia[:, 1], 1 / rate)
    assert len(rock.falls) == 1
    fall = rock.falls[0]
    assert fall.angle > 0.5 and fall.landed - fall.first > 50  # a real fall, over many samples
    rows = np.arange(fall.first + 2, fall.landed - 2)
    omega = np.gradient(rock.gamma, 1 / rate)[rows]
    px, pz = body.point(np.full(rows.size, fall.pivot), rows)
    d = frames.com[rows][:, :, [0, 2]] - np.stack([px, pz], axis=1)[:, None, :]
    Ip = (d * d).sum(axis=2) @ frames.masses + inertia[:, 1].sum()
    M = float(frames.masses.sum())
    energy = 0.5 * Ip * omega**2 + M * G * rock.height[rows]
    assert np.ptp(energy) < 0.03 * M * G * rock.height[rows].max()
    assert fall.speed == pytest.approx(abs(omega[-1]), rel=0.05)
    assert abs(omega[-1]) > 5  # it lands hard: the impact the estimator then delivers


def test_the_bar_crossing_roll_at_1000_hz_stays_bounded():
    # the body of the bar-crossing gait rolls onto its side around t = 10.5 s; at 1000 Hz an
    # earlier version found 5e7 N m there (a yaw rate left undetermined on a single support)
    from gaitc.gait.compiler import compile_gait

    peaks = []
    for rate in (100.0, 1000.0):
        traj, prof = compile_gait("bar-crossing", rate=rate)
        sel = (traj.time >= 10.3) & (traj.time <= 11.1)
        piece = trajectory(prof, traj.time[sel] - traj.time[sel][0], traj.angles[sel])
        est = estimate(piece, prof, Environment(0.3))
        need = est.required_friction[~np.isnan(est.required_friction)]
        assert np.all(np.isfinite(est.torque)) and np.all(np.isfinite(need))
        peaks.append(est.peak_torque.max())
    assert peaks[1] < max(3.0 * peaks[0], 2.0)


# spatial gaits around their falls and landings (where the rolled rest changes support): the bar-crossing
# roll onto its side and its fall back, sidewinding rolling over, sidewinding on the dynamixel snake
SPATIAL_EVENTS = [("bar-crossing", None, 10.3, 11.1), ("bar-crossing", None, 24.2, 25.0),
                  ("sidewinding", None, 1.5, 3.0), ("sidewinding", "dynamixel-x-snake", 5.0, 6.0)]


@pytest.mark.parametrize(("gait", "profile", "start", "end"), SPATIAL_EVENTS)
def test_spatial_gaits_give_the_same_sustained_peaks_from_100_to_1000_hz(gait, profile, start, end):
    # the same motion sampled at 100 ... 1000 Hz: falls start from the edge or corner the CoG's foot
    # crossed, landings go on from where the fall put the body, so no rest jumps within a sample
    # (the earlier version: up to 75 % of the largest peak apart between rates here)
    from gaitc.gait.compiler import compile_gait

    peaks = {}
    for rate in (100.0, 200.0, 500.0, 1000.0):
        traj, prof = compile_gait(gait, profile, rate=rate)
        sel = (traj.time >= start - 1e-9) & (traj.time <= end + 1e-9)
        piece = trajectory(prof, traj.time[sel] - traj.time[sel][0], traj.angles[sel])
        peaks[rate] = estimate(piece, prof, Environment(0.3)).peak_torque
    ref = peaks[1000.0]
    assert ref.max() > 0.3  # the piece does load the body
    for rate, p in peaks.items():
        assert np.abs(p - ref).max() <= 0.1 * ref.max(), (rate, np.round(p, 3), np.round(ref, 3))


def test_an_unbalanced_load_is_taken_up_by_the_whole_body():
    # the force and moment the floor cannot give change the body's rigid motion: spread over the
    # links by mass and inertia they add up to the residual exactly (checked against the sums here)
    from gaitc.dynamics.estimator import _unbalanced

    prof = make_profile(["pitch", "yaw"] * 3, length=[0.14] + [0.07] * 6, mass=[0.2] + [0.1] * 6)
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.6, 0.6, size=(5, 6))
    world = link_frames(prof, q)
    inertia = np.array([link.inertia for link in prof.links], dtype=float).reshape(-1, 3)
    residual = rng.normal(size=(5, 6))
    ref = world.cog
    df, dm = _unbalanced(world, inertia, residual, ref)
    assert np.allclose(df.sum(axis=1), residual[:, :3])
    assert np.allclose(dm.sum(axis=1), residual[:, 3:])
    # a pure force moves every link alike: each carries its mass share
    df, dm = _unbalanced(world, inertia, np.concatenate([residual[:, :3], np.zeros((5, 3))], axis=1), ref)
    share = np.array([link.mass for link in prof.links]) / sum(link.mass for link in prof.links)
    assert np.allclose(df, share[None, :, None] * residual[:, None, :3])

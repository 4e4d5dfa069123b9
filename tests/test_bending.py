"""The chain's bending at a strike (gaitc.dynamics.bending) against independent truth: the
bending frequency of two free links on a torsional spring, a damped torsional oscillator, and the
impulse-momentum law (over the whole response the joints carry the rigid body's share)."""

import math

import numpy as np
import pytest

from gaitc.dynamics import bending as bd


def _two_links(m: float = 0.2, l: float = 0.1):
    """Two equal rods end to end along x (head at +x), joint at the origin."""
    cx, cz = np.array([l / 2, -l / 2]), np.zeros(2)
    M, _ = bd.chain_matrices(cx, cz, np.full(2, m), np.full(2, m * l * l / 12), np.zeros(1), np.zeros(1),
                             np.array([True]))
    return M


def test_two_free_links_bend_at_the_rods_frequency():
    # two free rods of mass m, length l joined by a spring k: the bending mode turns each rod about
    # its own centre (momentum), so 2 (m l^2 / 12) theta'' = -4 k theta: w^2 = 24 k / (m l^2)
    m, l, k = 0.2, 0.1, 5.0
    r = bd.strike(_two_links(m, l), np.zeros((0, 4)), np.array([0.0, -1.0, 0.0, 0.0]), np.array([k]),
                  np.array([0.0]), np.array([0]))
    assert r.lam.size == 2
    assert np.allclose(np.abs(r.lam.imag), math.sqrt(24 * k / (m * l * l)), rtol=1e-9)
    assert np.allclose(r.lam.real, 0.0, atol=1e-9)


def test_a_held_link_and_its_neighbour_ring_as_a_damped_oscillator():
    # link 0 held (its centre and its turn), the body turning rigidly about the joint at rate W is
    # stopped: link 1 goes on at W and swings on the servo (k, c) about the joint, I = m l^2 / 3
    m, l, k, c, W = 0.2, 0.1, 5.0, 0.05, 2.0
    M = _two_links(m, l)
    held = np.eye(4)[:3]
    # the rigid rest's change: the whole body stops turning about the joint (at the origin)
    cx = np.array([l / 2, -l / 2])
    du = -np.array([0.0, -W * cx[0], W, 0.0])  # v_z = -W x for a turn about +y
    r = bd.strike(M, held, du, np.array([k]), np.array([c]), np.array([0]))
    I = m * l * l / 3
    w0, zeta = math.sqrt(k / I), c / (2 * math.sqrt(k * I))
    wd = w0 * math.sqrt(1 - zeta * zeta)
    t = np.linspace(0.0, 0.2, 401)
    delta = W / wd * np.exp(-zeta * w0 * t) * np.sin(wd * t)
    rate = W * np.exp(-zeta * w0 * t) * (np.cos(wd * t) - zeta * w0 / wd * np.sin(wd * t))
    assert np.allclose(r.at(t)[0], -(k * delta + c * rate), atol=1e-9 * k * W / wd)
    # the interval averages are the integral of the same history
    avg = r.averaged(0.0, 0.01, 20)[0]
    fine = r.at(np.linspace(0.0, 0.2, 200001))[0]
    assert np.allclose(avg, fine[:-1].reshape(20, -1).mean(axis=1), atol=2e-3 * np.abs(avg).max())


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_over_the_response_the_joints_carry_the_rigid_share(seed):
    # a bent 6-link chain stopped at two supports (normal) with one of them sticking (along): the
    # supports' impulses are then fixed by the base's momentum, so the joints' torque impulses over
    # the whole damped response equal those that keep the body rigid through the same change
    rng = np.random.default_rng(seed)
    N, l = 6, 0.1
    m = rng.uniform(0.1, 0.3, N)
    ang = np.cumsum(rng.uniform(-0.3, 0.3, N))
    p = np.zeros((N + 1, 2))
    p[1:, 0], p[1:, 1] = np.cumsum(-l * np.cos(ang)), np.cumsum(l * np.sin(ang))
    c, j = 0.5 * (p[:-1] + p[1:]), p[1:-1]
    flexes = np.ones(N - 1, dtype=bool)
    args = (c[:, 0], c[:, 1], j[:, 0], j[:, 1], flexes)
    M, _ = bd.chain_matrices(c[:, 0], c[:, 1], m, m * l * l / 12, j[:, 0], j[:, 1], flexes)
    ends = np.array([0, N - 1])
    G = np.concatenate([bd.point_rows(c[ends, 0], c[ends, 1], ends, *args),
                        bd.point_rows(c[ends[1:], 0], c[ends[1:], 1], ends[1:], *args, along=True)])
    du = np.zeros(3 + N - 1)
    du[:3] = rng.normal(size=3)
    kp, kv = rng.uniform(2.0, 5.0, N - 1), rng.uniform(0.01, 0.05, N - 1)
    r = bd.strike(M, G, du, kp, kv, np.arange(N - 1))
    total = r.averaged(0.0, 1e-3, int(20 * r.decay / 1e-3)).sum(axis=1) * 1e-3
    assert np.allclose(total, bd.rigid_torques(M, G, du), rtol=1e-6, atol=1e-9)


def test_stiffer_servos_bend_faster_and_carry_the_same_impulse():
    M = _two_links()
    held = np.eye(4)[:3]
    du = -np.array([0.0, -0.05 * 2.0, 2.0, 0.0])
    soft = bd.strike(M, held, du, np.array([2.0]), np.array([0.01]), np.array([0]))
    stiff = bd.strike(M, held, du, np.array([32.0]), np.array([0.04]), np.array([0]))  # same damping ratio
    assert stiff.decay == pytest.approx(soft.decay / 4)
    assert np.abs(stiff.at(np.linspace(0, 0.1, 2001))).max() == pytest.approx(
        4 * np.abs(soft.at(np.linspace(0, 0.4, 8001))).max(), rel=1e-3)


def _stiff(profile, degrees: float):
    import dataclasses

    return dataclasses.replace(profile, joints=tuple(
        dataclasses.replace(j, servo=dataclasses.replace(j.servo, stall_deflection=math.radians(degrees)))
        for j in profile.joints))


def test_the_estimator_s_bending_tends_to_the_rigid_delivery_as_the_servos_stiffen(monkeypatch):
    # estimator.BENDING replaces each planar strike's rigid delivery (and the struck cantilevers'
    # rebound rule, REBOUND) by the supported chain's bending: with servos a thousand times stiffer
    # than a hobby servo the chain is rigid again and the sustained torques those of the rigid rest
    from gaitc.dynamics import Environment, estimate
    from gaitc.dynamics import estimator as est
    from gaitc.gait.compiler import compile_gait

    traj, profile = compile_gait("sim16-wave", duration=6.0)
    env = Environment.from_meta(traj.meta)
    monkeypatch.setattr(est, "REBOUND", 0.0)
    peaks = {}
    for degrees in (3.0, 0.0003):
        body = _stiff(profile, degrees)
        rigid = estimate(traj, body, env)
        monkeypatch.setattr(est, "BENDING", True)
        bent = estimate(traj, body, env)
        monkeypatch.setattr(est, "BENDING", False)
        assert np.all(np.isfinite(bent.torque))
        peaks[degrees] = np.abs(bent.peak_torque / rigid.peak_torque - 1).max()
    assert peaks[3.0] > 0.05  # hobby servos: the bending moves the strikes' peaks
    assert peaks[0.0003] < 0.02

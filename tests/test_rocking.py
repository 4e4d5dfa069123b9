"""A landing that rocks the body over the point it lands on (``tipping._rock``), against the
impulse-momentum laws of a rigid body struck at one point, solved here from Newton-Euler."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from gaitc.dynamics.contact import PlanarBody, rest_planar
from gaitc.dynamics.kinematics import link_frames
from gaitc.dynamics.tipping import settle_planar
from tests._dynamics_support import make_profile

G = 9.81
RATE = 1000.0
SPEED = 10.0  # rad/s: the tail link is lowered at this rate until it strikes


def struck_motion(head_mass: float):
    """Three 20 cm box links: the head link raised (a 0.5 rad bend), the middle one lying flat,
    the tail link lowered onto the floor at SPEED and held there. Its tail corner strikes the
    floor at t = 30 ms while the body rests on the middle link. (profile, time, angles)"""
    prof = make_profile(["pitch", "pitch"], length=0.2, mass=[head_mass, 0.1, 0.1], size=(0.2, 0.03, 0.02))
    t = np.arange(0, 0.5, 1 / RATE)
    return prof, t, np.stack([np.full_like(t, 0.5), np.maximum(0.3 - SPEED * t, -0.002)], axis=1)


def struck_body(head_mass: float):
    prof, _, q = struck_motion(head_mass)
    frames = link_frames(prof, q)
    body = PlanarBody(frames)
    inertia = np.array([lk.inertia for lk in prof.links])[:, 1]
    return frames, body, inertia


def settle(body, inertia, elastic):
    return settle_planar(body, rest_planar(body), np.array([0.0, -G]), inertia, 1 / RATE, elastic=elastic)


def rock_rate(frames, inertia, k: int) -> float:
    return _struck_at(frames, inertia, k)[0]


def _struck_at(frames, inertia, k: int) -> tuple[float, float, float, float, float]:
    """(rad/s the struck body turns about the struck corner Q (relative to the frame holding both Q
    and the middle link's head corner P on the floor), from the impulse J at Q alone:
    M dV = J, I_G dw = (r_Q - r_G) x J, Q at rest after it -- P's speed after it over |PQ|; the
    body's inertia about Q, its mass, and the CoG's and P's distances from Q along the floor)."""
    p = frames.p[k][:, [0, 2]]  # chain points, body frame
    c = frames.com[k][:, [0, 2]]
    m = frames.masses
    # the floor line: the tail link's and the middle link's lower faces, in line (both flat)
    u = p[1] - p[2]
    u /= np.linalg.norm(u)
    n = np.array([-u[1], u[0]])
    down = -0.01 * n  # box half height below the chain axis
    Q, P = p[3] + down, p[1] + down

    def world(r):
        return np.array([(r - Q) @ u, (r - Q) @ n])

    rc = np.array([world(x) for x in c])
    rG = (m[:, None] * rc).sum(axis=0) / m.sum()
    IG = float((m * ((rc - rG) ** 2).sum(axis=1)).sum() + inertia.sum())
    M = float(m.sum())
    d = -rG  # r_Q - r_G (Q is the origin)
    vQ = np.array([0.0, -SPEED * 0.2])  # the tail link turning down about its joint, lying flat
    # unknowns dVx, dVz, dw, Jx, Jz
    A = np.array([[M, 0, 0, -1, 0], [0, M, 0, 0, -1], [0, 0, IG, -d[1], d[0]],
                  [1, 0, d[1], 0, 0], [0, 1, -d[0], 0, 0]], dtype=float)
    b = np.array([0, 0, 0, -vQ[0], -vQ[1]])
    _, dVz, dw, _, _ = np.linalg.solve(A, b)
    xP = world(P)[0]
    vP = dVz - dw * (xP - rG[0])  # P was at rest
    IQ = IG + M * float(rG @ rG)
    return float(vP / xP), IQ, M, float(rG[0]), float(xP)


def test_a_strike_within_the_centre_of_percussion_rocks_the_body_at_the_impulse_laws_rate():
    # the raised head link's mass lies beyond P: P is nearer Q than Q's centre of percussion,
    # so the impulse at Q lifts it; the body turns about Q, gravity turns it back, and with the
    # shape held it lands back on P at the rate it left with (energy conserved). Landing on P it
    # rocks over P in turn, and so on, each landing losing speed (the rocking block)
    frames, body, inertia = struck_body(0.3)
    rock = settle(body, inertia, 0.0)
    assert [f.pivot for f in rock.falls[:2]] == [8, 6]  # Q = the tail link's tail-end lower corner
    speeds = [f.speed for f in rock.falls]
    assert all(b < a for a, b in itertools.pairwise(speeds))
    fall = rock.falls[0]
    assert abs(fall.first - 31) <= 1 and fall.landed - fall.first > 5
    expected = rock_rate(frames, inertia, 31)
    assert expected > 0.05  # a real rock
    assert fall.speed == pytest.approx(expected, rel=0.05)
    assert rock.boundary[fall.first] and rock.boundary[fall.landed]  # struck, and landed again


def test_a_strike_beyond_the_centre_of_percussion_rests_on_both():
    # a light head link: P lies beyond Q's centre of percussion, the impulse at Q presses it down
    frames, body, inertia = struck_body(0.02)
    assert rock_rate(frames, inertia, 31) < 0
    assert settle(body, inertia, 0.0).falls == []


def test_a_rock_over_within_the_elastic_time_is_taken_up_by_the_servos():
    _, body, inertia = struck_body(0.3)
    long = settle(body, inertia, 10.0)
    none = settle(body, inertia, None)
    assert long.falls == [] == none.falls
    assert np.array_equal(long.gamma, none.gamma) and np.array_equal(long.boundary, none.boundary)


def test_the_estimator_lifts_the_body_off_p_as_high_as_the_rock_carries_it():
    # the rock (about 40 ms) outlasts this body's elastic time (25 ms): the estimate's body pivots
    # on Q, and P rises as far as the rate the impulse laws give carries it against gravity,
    # theta = I_Q w^2 / (2 M g x_G) (small angles), then comes down again (the old estimate held
    # P on the floor throughout)
    from gaitc.dynamics import Environment, estimate
    from tests._dynamics_support import trajectory

    prof, t, q = struck_motion(0.3)
    frames, _, inertia = struck_body(0.3)
    w, IQ, M, xG, xP = _struck_at(frames, inertia, 31)
    est = estimate(trajectory(prof, t, q), prof, Environment(0.5))
    corners = est.world.box_corners()[:, 1]  # the middle link's (T, 8, 3), floor frame
    low = corners[0, :, 2] < 1e-9  # its lower face, on the floor at the start
    ahead = low & (corners[0, :, 0] > corners[0, low, 0].mean())  # P: that face's edge toward the head
    lift = corners[:, ahead, 2].mean(axis=1)
    assert np.abs(lift[:30]).max() < 1e-9 and np.abs(lift[100:]).max() < 1e-9
    assert lift.max() == pytest.approx(IQ * w * w / (2 * M * G * xG) * xP, rel=0.1)

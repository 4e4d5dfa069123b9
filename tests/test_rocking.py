"""A landing that rocks the body over the point it lands on (``tipping._rock``), against the
impulse-momentum laws of a rigid body struck at one point, solved here from Newton-Euler."""

from __future__ import annotations

import numpy as np
import pytest

from gaitc.dynamics.contact import PlanarBody, rest_planar
from gaitc.dynamics.kinematics import link_frames
from gaitc.dynamics.tipping import settle_planar
from tests._dynamics_support import make_profile

G = 9.81
RATE = 1000.0
SPEED = 10.0  # rad/s: the tail link is lowered at this rate until it strikes


def struck_body(head_mass: float):
    """Three 20 cm box links: the head link raised (a 0.5 rad bend), the middle one lying flat,
    the tail link lowered onto the floor at SPEED and held there. Its tail corner strikes the
    floor at t = 30 ms while the body rests on the middle link."""
    prof = make_profile(["pitch", "pitch"], length=0.2, mass=[head_mass, 0.1, 0.1], size=(0.2, 0.03, 0.02))
    t = np.arange(0, 0.5, 1 / RATE)
    q = np.stack([np.full_like(t, 0.5), np.maximum(0.3 - SPEED * t, -0.002)], axis=1)
    frames = link_frames(prof, q)
    body = PlanarBody(frames)
    inertia = np.array([lk.inertia for lk in prof.links])[:, 1]
    return frames, body, inertia


def settle(body, inertia, elastic):
    return settle_planar(body, rest_planar(body), np.array([0.0, -G]), inertia, 1 / RATE, elastic=elastic)


def rock_rate(frames, inertia, k: int) -> float:
    """rad/s the struck body turns about the struck corner Q (relative to the frame holding both Q
    and the middle link's head corner P on the floor), from the impulse J at Q alone:
    M dV = J, I_G dw = (r_Q - r_G) x J, Q at rest after it; P's speed after it over |PQ|."""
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
    return float(vP / xP)


def test_a_strike_within_the_centre_of_percussion_rocks_the_body_at_the_impulse_laws_rate():
    # the raised head link's mass lies beyond P: P is nearer Q than Q's centre of percussion,
    # so the impulse at Q lifts it; the body turns about Q, gravity turns it back, and with the
    # shape held it lands back on P at the rate it left with (energy conserved)
    frames, body, inertia = struck_body(0.3)
    rock = settle(body, inertia, 0.0)
    assert len(rock.falls) == 1
    fall = rock.falls[0]
    assert abs(fall.first - 31) <= 1 and fall.landed - fall.first > 5
    assert fall.pivot == 8  # the tail link's tail-end lower corner (4 k + 2 b_x + b_z)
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

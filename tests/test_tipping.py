"""The planar fall's integration does not depend on how its samples are cut into blocks: the
estimator looks for a landing first where the last fall of the same pair and pivot landed
(``tipping._Settling``), and that guess must never change the fall."""

from __future__ import annotations

import numpy as np
import pytest

from gaitc.dynamics.contact import PlanarBody, rest_planar
from gaitc.dynamics.estimator import _robot
from gaitc.dynamics.kinematics import link_frames
from gaitc.dynamics.tipping import _fall, settle_planar
from tests._dynamics_support import make_profile, serpenoid, trajectory

G = 9.81


def short_wave(links: int = 8, steps: int = 1200):
    """A short body in a K = 2 wave: it tips over a corner every few tenths of a second."""
    prof = make_profile(["pitch"] * (links - 1))
    t = np.arange(steps) / 100.0
    s = 0.2 * t
    traj = trajectory(prof, t, serpenoid(s, np.pi / 6, 2.0, links, 0.1 * links), s)
    frames = link_frames(prof, traj.angles)
    return PlanarBody(frames), _robot(prof, frames, 0.01).inertia[:, 1]


@pytest.mark.parametrize("links", [8, 16])
def test_a_fall_is_the_same_whatever_the_sample_its_landing_is_first_looked_for_at(links):
    body, inertia_yy = short_wave(links)
    rest = rest_planar(body)
    rock = settle_planar(body, rest, np.array([0.0, -G]), inertia_yy, 0.01)
    assert len(rock.falls) >= 4  # falls of more than one length (not all guessed right)
    assert len({f.landed - f.first for f in rock.falls}) >= 2
    M = float(body.frames.masses.sum())
    for fall in rock.falls[:6]:
        k = fall.first
        old = (int(rock.a[k - 1]), int(rock.b[k - 1]))
        runs = []
        for first in (1, 2, fall.landed - k, fall.landed - k + 1, fall.landed - k + 2, 16, 40):
            gamma, height = rest.gamma.copy(), rest.height.copy()
            got, landed_on = _fall(body, old, fall.pivot, k, M, 0.0, -G, inertia_yy, 0.01, gamma, height, 0.0,
                                   first=first)
            runs.append((got, landed_on, gamma, height))
        ref = runs[0]
        assert ref[0].landed == fall.landed and ref[0].angle == fall.angle
        for got, landed_on, gamma, height in runs[1:]:
            assert got == ref[0] and landed_on == ref[1]
            assert np.array_equal(gamma, ref[2]) and np.array_equal(height, ref[3])

"""A spatial landing the body falls on from within its sample is the same landing at any sample
rate: it strikes the points it landed on (``tipping._SpatialWalk``), so the impacts flagged and the
peaks do not depend on whether the fall on starts a sample or more after the landing."""

from __future__ import annotations

import numpy as np

from gaitc.dynamics import Environment
from gaitc.dynamics.contact import spatial_points
from gaitc.dynamics.estimator import figures, outcome
from gaitc.dynamics.kinematics import link_frames
from gaitc.gait.compiler import compile_gait
from tests._dynamics_support import trajectory

# the floor normal (body frame) of the dynamixel sidewinding piece's first pose rolled on past the
# lie the rest finds from above (the second of contact's first lies): falling from it, the body
# lands at 0.58 s on a triangle whose CoG foot it leaves within milliseconds
ROLLED_ON = np.array([-0.276, 0.458, 0.845])
RATES = (100.0, 200.0, 1000.0)


def _piece(rate: float):
    traj, prof = compile_gait("sidewinding", "dynamixel-x-snake", rate=rate)
    sel = (traj.time >= 5.0 - 1e-9) & (traj.time <= 6.0 + 1e-9)
    return trajectory(prof, traj.time[sel] - traj.time[sel][0], traj.angles[sel]), prof


def _landings(rate: float, up: np.ndarray) -> list[tuple[float, float]]:
    """(time s, share of its impulse delivered as an impact) of every landing of the piece."""
    from gaitc.dynamics import estimator as est

    piece, prof = _piece(rate)
    env = Environment(0.3)
    robot = est._robot(prof, link_frames(prof, piece.angles), 1.0 / rate)
    rest = est._spatial_rest(env, robot, up)
    _, _, windows = est._spatial_pass_b(rest, robot, env, est._spatial_pass_a(rest, robot, env, "stick"))
    return [(k2 / rate, sum(w.share for w in parts if w.start >= k2))
            for (_, k2), parts in zip(rest.events, windows, strict=True)]


def test_a_landing_fallen_on_from_within_its_sample_is_the_same_impact_at_every_rate():
    # the landing at 0.58 s: at 1000 Hz the body lies 3 samples on the landed triangle before it
    # falls on, at 100-200 Hz it falls on from the landing sample; the triangle's new points had
    # been taking load for 0.14 s (a hand-over) at every rate, so the impact share is small at all
    # (the old walk showed only the next fall's pivot there: a landing on nothing new, all impact)
    up = ROLLED_ON / np.linalg.norm(ROLLED_ON)
    ref = _landings(1000.0, up)
    for rate in RATES[:-1]:
        got = _landings(rate, up)
        assert len(got) == len(ref), (rate, got, ref)
        for (t, share), (t_ref, share_ref) in zip(got, ref, strict=True):
            # (the last landing comes 13 ms early at 100-200 Hz: the fall on from a landing starts
            # up to a sample before it; within the check's 20 ms window)
            assert abs(t - t_ref) <= 0.02 and abs(share - share_ref) <= 0.1, (rate, got, ref)
    peaks = {}
    for rate in RATES:
        piece, prof = _piece(rate)
        env = Environment(0.3)
        peaks[rate] = figures(piece, env, "stick", 0.02, outcome(piece, prof, env, up=up)).peak_torque
    assert peaks[1000.0].max() > 0.3  # the piece does load the body
    for rate, p in peaks.items():  # tests/test_dynamics_robust.py's bound
        assert np.abs(p - peaks[1000.0]).max() <= 0.1 * peaks[1000.0].max(), (rate, np.round(p, 3))


def test_the_supports_at_a_landing_are_the_points_landed_on_even_where_the_fall_goes_on():
    from gaitc.dynamics.contact import rest_spatial
    from gaitc.dynamics.tipping import rock_spatial

    up = ROLLED_ON / np.linalg.norm(ROLLED_ON)
    for rate in RATES:
        piece, prof = _piece(rate)
        frames = link_frames(prof, piece.angles)
        pts = spatial_points(frames)
        inertia = np.array([link.inertia for link in prof.links], dtype=float)
        rock = rock_spatial(frames, pts, rest_spatial(pts, frames.cog, up=up), np.array([0.0, 0.0, -9.81]),
                            inertia, 1.0 / rate)
        # every landing sample: the supports there hold the point that touched and the pivots
        for fall in rock.falls:
            if fall.touched >= 0 and fall.landed < frames.samples:
                at = set(rock.supports[fall.landed].tolist())
                assert fall.touched in at and set(fall.pivots) <= at, (rate, fall, sorted(at))

"""The safe edges of a stream (approach, end, stop) and the plan built from them."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gaitc.errors import ViolationError
from gaitc.files.profile import load_profile
from gaitc.stream import safety, session
from tests.helpers import trajectory_of, with_controller


@pytest.fixture(scope="module")
def spatial():
    return load_profile("chen2007-spatial")


def test_slow_move_respects_half_of_max_speed(spatial) -> None:
    start = np.zeros(8)
    goal = np.linspace(-1.0, 1.2, 8)
    rate = 50.0
    frames = safety.slow_move(start, goal, spatial, rate)
    assert np.array_equal(frames[-1], goal)
    path = np.vstack([start, frames])
    speed = np.abs(np.diff(path, axis=0)).max(axis=0) * rate
    limit = np.array([j.servo.max_speed for j in spatial.joints])
    assert np.all(speed <= 0.5 * limit * (1 + 1e-9))
    # and not absurdly slow: the busiest joint reaches at least 90% of the allowed half speed
    assert speed.max() >= 0.45 * limit.max()
    # it starts and ends at rest: the first and last steps are small
    steps = np.abs(np.diff(path, axis=0)).max(axis=1)
    assert steps[0] < 0.05 * steps.max() and steps[-1] < 0.05 * steps.max()


def test_slow_move_duration_is_the_raised_cosine_bound(spatial) -> None:
    # peak speed of (1 - cos(pi t / T)) / 2 * d is pi d / 2T: T = pi * 1.2 / (2 * 0.5 * 300 deg/s)
    t = safety.move_duration(np.zeros(8), np.full(8, 1.2), spatial)
    assert t == pytest.approx(math.pi * 1.2 / (2 * 0.5 * math.radians(300)))


def test_slow_move_respects_max_accel(spatial) -> None:
    servo = replace(spatial.joints[0].servo, max_accel=2.0)
    prof = replace(spatial, joints=tuple(replace(j, servo=servo) for j in spatial.joints))
    t = safety.move_duration(np.zeros(8), np.full(8, 1.0), prof)
    assert t == pytest.approx(math.pi * math.sqrt(1.0 / (2 * 0.5 * 2.0)))
    frames = safety.slow_move(np.zeros(8), np.full(8, 1.0), prof, 200.0)
    acc = np.abs(np.diff(np.vstack([np.zeros(8), frames]), n=2, axis=0)).max() * 200.0**2
    assert acc <= 0.5 * 2.0 * 1.01


def test_no_move_when_already_there(spatial) -> None:
    assert safety.slow_move(np.ones(8) * 0.1, np.ones(8) * 0.1, spatial, 50).shape == (0, 8)


def test_end_and_stop_states(spatial) -> None:
    last = np.full(8, 0.4)
    assert safety.end_frames(last, spatial, 50).shape == (0, 8)  # hold: nothing more
    np.testing.assert_array_equal(safety.stop_frames(last, spatial, 50), last[None, :])  # hold: again
    home = with_controller(spatial, end="home")
    frames = safety.end_frames(last, home, 50)
    np.testing.assert_array_equal(frames[-1], np.zeros(8))
    assert len(frames) > 3
    np.testing.assert_array_equal(safety.stop_frames(last, home, 50), frames)


def test_torque_packets_only_for_bus_servos(spatial) -> None:
    snake = load_profile("dynamixel-x-snake")
    packets = safety.torque_packets(snake, True)
    # one Torque Enable write per ID; ID 1's matches the reference vector byte for byte
    assert len(packets) == 8
    assert packets[0] == bytes.fromhex("FF FF FD 00 01 06 00 03 40 00 01 DB 66")
    assert safety.torque_packets(spatial, True) == []


def test_plan_segments_and_units(spatial) -> None:
    prof = with_controller(spatial, protocol="maestro", baud=115200, rate=50.0)
    rate = 50.0
    angles = np.tile(np.linspace(0.1, 0.5, 8), (25, 1))
    plan = session.build_plan(trajectory_of(prof, angles, rate), prof, loops=2)
    names = [s[0] for s in plan.segments]
    assert names == ["approach", "gait", "join", "gait", "end"]
    assert plan.count("gait") == 50 and plan.count("join") == 0  # start == end: no join needed
    assert len(plan.frames) == len(plan.units) == len(plan.angles)
    # 0.5 rad on a 500-2500 us servo over +-90 deg: 4 * (1500 + 0.5 / (pi/2) * 1000) qus
    assert plan.units[-1, 7] == round(4 * (1500 + 0.5 / (math.pi / 2) * 1000))
    assert plan.frames[-1] == b"".join(
        bytes([0x84, ch, v & 0x7F, v >> 7]) for ch, v in enumerate(plan.units[-1]))


def test_plan_refuses_out_of_range_unless_forced(spatial) -> None:
    prof = with_controller(spatial, protocol="maestro", baud=115200, rate=50.0)
    angles = np.zeros((10, 8))
    angles[5, 2] = 2.0  # beyond +90 deg
    traj = trajectory_of(prof, angles, 50.0)
    with pytest.raises(ViolationError):
        session.build_plan(traj, prof)
    plan = session.build_plan(traj, prof, force=True)
    assert plan.clamped == 1
    assert plan.units.max() == 10000 and plan.units.min() >= 2000


def test_line_budget_names_the_highest_rate(spatial) -> None:
    with pytest.raises(ViolationError, match=r"at most 40\.00 frames/s.*--rate 40 "):
        session.check_line_budget(spatial, 41.0)
    session.check_line_budget(spatial, 40.0)  # exactly the line rate fits
    # verify queries take their share of a Maestro line: 1-byte query + 2-byte reply every 0.2 s
    maestro = with_controller(spatial, protocol="maestro", baud=9600)
    session.check_line_budget(maestro, 30.0)  # 8 x Set Target = 32 B x 30 Hz = 960 B/s: exactly full
    with pytest.raises(ViolationError, match=r"at most 29\.53 frames/s.*with --verify"):
        session.check_line_budget(maestro, 30.0, verify=True)  # (960 - 15) / 32 = 29.53

"""Servo-limit checks against hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitc.check.findings import chapter_joint
from gaitc.check.limits import check_accel, check_angles, check_limits, check_speed, motion, servo_angles
from gaitc.types import Finding
from tests.check_support import DEG, chain, traj


def codes(findings: list[Finding]) -> list[tuple[str, int | None]]:
    return [(f.code, f.joint) for f in findings]


def test_chapter_numbering_counts_free_ends():
    # the chapter's "joint 9" of the 16-link body is the 8th actuated joint from the head (index 7)
    assert chapter_joint(7) == 9
    assert chapter_joint(0) == 2


def test_calibration_sign_and_offset():
    p = chain(["pitch", "yaw"], joint_kw=[{"sign": -1, "offset": 5 * DEG}, {}])
    q = np.array([[10 * DEG, 20 * DEG]])
    assert servo_angles(q, p) == pytest.approx(np.array([[-5 * DEG, 20 * DEG]]))


def test_angle_out_of_range_first_time_and_worst_value():
    p = chain(["pitch", "pitch"])
    rate, w = 100.0, 2 * math.pi * 0.5  # 0.5 Hz sine of amplitude 100 deg on joint 1 only
    t = np.arange(200) / rate
    q = np.zeros((200, 2))
    q[:, 1] = 100 * DEG * np.sin(w * t)
    f = check_angles(motion(traj(q, rate, p), p), traj(q, rate, p), p)
    assert codes(f) == [("angle-range", 1)]
    first_true = math.asin(0.9) / w  # sin crosses 0.9 here; the first sample after it is flagged
    assert f[0].time == pytest.approx(math.ceil(first_true * rate) / rate)
    assert f[0].value == pytest.approx(100 * DEG)  # t = 0.5 s is a sample: the crest
    assert f[0].limit == pytest.approx(90 * DEG)
    assert f[0].severity == "error" and f[0].chapter_joint == 3 and f[0].unit == "rad"


def test_angle_exactly_at_range_end_passes_but_is_near():
    p = chain(["pitch"])
    q = np.array([[0.0], [90 * DEG], [0.0]])
    f = check_angles(motion(traj(q, 10, p), p), traj(q, 10, p), p)
    assert codes(f) == [("angle-near-range", 0)]
    assert f[0].severity == "warning" and f[0].value == pytest.approx(90 * DEG) and f[0].time == 0.1


def test_offset_pushes_angle_out_of_range():
    q = np.array([[0.0], [-86 * DEG], [0.0]])
    inside = chain(["pitch"])
    outside = chain(["pitch"], joint_kw=[{"offset": -5 * DEG}])
    assert codes(check_angles(motion(traj(q, 10, inside), inside), traj(q, 10, inside), inside)) == [
        ("angle-near-range", 0)]
    f = check_angles(motion(traj(q, 10, outside), outside), traj(q, 10, outside), outside)
    assert codes(f) == [("angle-range", 0)]
    assert f[0].value == pytest.approx(-91 * DEG) and f[0].limit == pytest.approx(-90 * DEG)


def test_far_from_range_gives_nothing():
    p = chain(["pitch"])
    q = np.array([[0.0], [40 * DEG], [-40 * DEG]])
    assert check_angles(motion(traj(q, 1, p), p), traj(q, 1, p), p) == []


@pytest.mark.parametrize(("speed_deg", "expected"), [(200, []), (400, [("speed", 0)])])
def test_speed_of_a_ramp(speed_deg, expected):
    p = chain(["yaw"], servo_kw={"range": (-10.0, 10.0)})
    t = np.arange(50) / 50.0
    q = (speed_deg * DEG * t)[:, None]
    f = check_speed(motion(traj(q, 50, p), p), p)
    assert codes(f) == expected
    if f:
        assert f[0].value == pytest.approx(400 * DEG) and f[0].limit == pytest.approx(300 * DEG)
        assert f[0].time == 0.0 and f[0].unit == "rad/s"


def test_speed_step_is_caught_between_frames():
    # one frame jumps 10 deg at 50 Hz: 500 deg/s, over a 300 deg/s servo, at the frame it starts
    p = chain(["pitch"])
    q = np.zeros((10, 1))
    q[6:, 0] = 10 * DEG
    f = check_speed(motion(traj(q, 50, p), p), p)
    assert codes(f) == [("speed", 0)]
    assert f[0].time == pytest.approx(5 / 50) and f[0].value == pytest.approx(500 * DEG)


def test_accel_of_a_parabola_is_exact():
    a = 50.0  # rad/s^2
    t = np.arange(40) / 100.0
    q = (0.5 * a * t**2)[:, None]
    limited = chain(["pitch"], servo_kw={"max_accel": 40.0, "max_speed": 100.0})
    unlimited = chain(["pitch"], servo_kw={"max_speed": 100.0})
    m = motion(traj(q, 100, limited), limited)
    assert m.accel == pytest.approx(np.full((38, 1), a))
    f = check_accel(m, limited)
    assert codes(f) == [("accel", 0)]
    assert f[0].value == pytest.approx(a) and f[0].limit == 40.0 and f[0].time == pytest.approx(0.01)
    assert check_accel(motion(traj(q, 100, unlimited), unlimited), unlimited) == []


def test_check_limits_collects_all_kinds():
    p = chain(["pitch", "yaw"], servo_kw={"max_accel": 10.0})
    q = np.zeros((20, 2))
    q[10:, 0] = 95 * DEG  # out of range and a step
    _, f = check_limits(traj(q, 20, p), p)
    assert sorted(codes(f)) == [("accel", 0), ("angle-range", 0), ("speed", 0)]
    assert all(x.joint_name == "j0" for x in f)

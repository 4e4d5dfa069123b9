"""The ros2-trajectory target: the YAML parses back (yaml.safe_load) to the trajectory it was made from."""

import math

import numpy as np
import pytest
import yaml

from gaitc.errors import ViolationError
from gaitc.gait.compiler import compile_gait
from gaitc.targets import get_target
from gaitc.targets.ros2_trajectory import yaml_float
from tests.test_targets_roundtrip import DEG, PROFILES, make_traj

POINT_KEYS = {"positions", "velocities", "accelerations", "effort", "time_from_start"}


def load(data: bytes) -> dict:
    doc = yaml.safe_load(data.decode("ascii"))
    assert set(doc) == {"header", "joint_names", "points"}
    assert doc["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}
    for p in doc["points"]:
        assert set(p) == POINT_KEYS
        assert set(p["time_from_start"]) == {"sec", "nanosec"}
        assert all(isinstance(v, int) for v in p["time_from_start"].values())
        assert 0 <= p["time_from_start"]["nanosec"] < 10**9
    return doc


def positions(doc: dict) -> np.ndarray:
    return np.array([p["positions"] for p in doc["points"]], dtype=float)


def test_a_compiled_gait_parses_back_exactly():
    traj, profile = compile_gait("sidewinding")
    doc = load(get_target("ros2-trajectory").render(traj, profile))
    assert doc["joint_names"] == [j.name for j in profile.joints]
    assert len(doc["points"]) == traj.samples
    got = positions(doc)
    assert all(isinstance(v, float) for p in doc["points"] for v in p["positions"] + p["velocities"])
    assert np.array_equal(got, traj.angles)  # repr floats: exact
    # time_from_start: whole nanoseconds of the sample times, independently split
    for p, t in zip(doc["points"], traj.time - traj.time[0], strict=True):
        ns = round(float(t) * 1e9)
        assert p["time_from_start"] == {"sec": ns // 10**9, "nanosec": ns % 10**9}
    # rate 30 Hz: sample 31 is at 1.0333... s -> 1 s and 33333333 ns
    assert doc["points"][31]["time_from_start"] == {"sec": 1, "nanosec": 33333333}
    assert all(p["accelerations"] == [] and p["effort"] == [] for p in doc["points"])


def test_a_constant_speed_ramp_has_its_speed_at_every_point():
    p = PROFILES["rc8"]
    speed = np.linspace(-0.8, 0.8, len(p.joints))  # rad/s per joint, some negative, one near zero
    t = np.arange(41) / 20.0
    angles = speed[None, :] * t[:, None] - 0.5 * speed[None, :]  # stays within +-0.8 rad < 90 deg - 3 deg
    doc = load(get_target("ros2-trajectory").render(make_traj(p, angles), p))
    vel = np.array([pt["velocities"] for pt in doc["points"]])
    assert vel.shape == angles.shape
    assert np.allclose(vel, speed[None, :], atol=1e-9, rtol=0)
    assert np.array_equal(positions(doc), angles)


def test_a_sine_has_its_analytic_derivative_inside():
    p = PROFILES["rc8"]
    rate, w = 200.0, 2 * math.pi * 0.5
    t = np.arange(400) / rate
    angles = np.repeat((0.5 * np.sin(w * t))[:, None], len(p.joints), axis=1)
    doc = load(get_target("ros2-trajectory").render(make_traj(p, angles, rate), p))
    vel = np.array([pt["velocities"] for pt in doc["points"]])[:, 0]
    exact = 0.5 * w * np.cos(w * t)
    # central differences: error w^3 h^2 / 6 * amplitude inside; ends second order too
    assert np.max(np.abs(vel - exact)) < 0.5 * w**3 / rate**2


def test_angles_are_joint_angles_before_calibration_and_out_of_range_is_refused():
    p = PROFILES["rc8"]  # offsets and a reversed servo: servo angle = sign * q + offset
    angles = np.zeros((3, len(p.joints)))
    doc = load(get_target("ros2-trajectory").render(make_traj(p, angles), p))
    assert np.array_equal(positions(doc), angles)  # not the offsets
    bad = angles.copy()
    bad[1, 2] = 89.5 * DEG  # joint 3 has offset -1 deg: servo 88.5 ok; joint 2 offset +2 deg, reversed
    get_target("ros2-trajectory").render(make_traj(p, bad), p)
    bad[1, 1] = -89.0 * DEG  # servo angle -(-89) + 2 = 91 deg > 90
    with pytest.raises(ViolationError, match="j2"):
        get_target("ros2-trajectory").render(make_traj(p, bad), p)


def test_one_sample_has_zero_velocity():
    p = PROFILES["rc8"]
    doc = load(get_target("ros2-trajectory").render(make_traj(p, np.full((1, len(p.joints)), 0.1)), p))
    assert doc["points"][0]["velocities"] == [0.0] * len(p.joints)
    assert doc["points"][0]["time_from_start"] == {"sec": 0, "nanosec": 0}


@pytest.mark.parametrize("x", [1e-05, -3e-300, 1e16, 0.0, -0.0, 0.1, 5e-324, 1.7976931348623157e308])
def test_floats_read_back_as_the_same_float(x):
    assert yaml.safe_load(yaml_float(x)) == x and isinstance(yaml.safe_load(yaml_float(x)), float)


def test_joint_names_that_need_quoting_survive():
    from dataclasses import replace

    p = PROFILES["rc8"]
    names = ["a: b", "#c", "[d]", "ü", "'e'", '"f"', "g, h", "-"]
    p = replace(p, joints=tuple(replace(j, name=n) for j, n in zip(p.joints, names, strict=True)))
    doc = load(get_target("ros2-trajectory").render(make_traj(p, np.zeros((2, 8))), p))
    assert doc["joint_names"] == names


def test_the_file_works_inside_a_send_goal_mapping():
    """The documented `"{trajectory: $(cat traj.yaml)}"` is one YAML mapping around the message."""
    traj, profile = compile_gait("flapping")
    text = get_target("ros2-trajectory").render(traj, profile).decode()
    goal = yaml.safe_load("{trajectory: " + text + "}")
    assert goal["trajectory"] == yaml.safe_load(text)

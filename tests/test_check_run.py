"""run_checks end to end on the built-in gaits and robots."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gaitc.check import DEFAULT_FRICTION, resolve_environment, run_checks
from gaitc.errors import InputError
from gaitc.files import builtin
from gaitc.files.profile import load_profile
from gaitc.gait.compiler import compile_gait

BUILTIN_GAITS = builtin.names("gaits")


@pytest.fixture(scope="module")
def compiled():
    cache: dict = {}

    def get(name: str):
        if name not in cache:
            cache[name] = compile_gait(name)
        return cache[name]

    return get


def test_the_builtin_gaits_are_all_here():
    assert {"flapping", "linear-rolling", "curved-rolling", "traveling-wave"} <= set(BUILTIN_GAITS)


@pytest.mark.parametrize("name", BUILTIN_GAITS)
def test_builtin_gait_passes_or_is_a_documented_counter_example(compiled, name):
    traj, profile = compiled(name)
    report = run_checks(traj, profile)
    reason = traj.meta.get("counter_example")
    if reason:
        assert not report.ok, f"{name} is marked as a counter-example but passes the check"
        assert any(f.code == "counter-example" and reason in f.message for f in report.findings)
    else:
        assert report.ok, f"{name} fails on {profile.name}: " + "; ".join(f.text for f in report.errors)


def test_curved_rolling_is_refused_for_self_collision_head_on_tail(compiled):
    traj, profile = compiled("curved-rolling")
    report = run_checks(traj, profile)
    collisions = [f for f in report.errors if f.code == "collision"]
    assert collisions, "the chapter's curved rolling must be found colliding"
    first = min(collisions, key=lambda f: f.time)
    assert first.links == (0, len(profile.links) - 1)  # head and tail
    assert first.link_names[0] == "head" and first.time in traj.time
    # how close the servos come to their +-90 deg stops: 2 (pi/3) sin(pi/4) = 84.85 deg
    near = [f for f in report.findings if f.code == "angle-near-range"]
    assert {f.joint for f in near} == set(range(len(profile.joints)))
    expected_margin = math.pi / 2 - 2 * (math.pi / 3) * math.sin(math.pi / 4)
    for j in report.joints:
        assert j.range_margin == pytest.approx(expected_margin, abs=1e-3)


@pytest.mark.parametrize("name", ["flapping", "linear-rolling"])
def test_flapping_and_linear_rolling_pass_on_the_chapter_robot(compiled, name):
    traj, profile = compiled(name)
    assert profile.name == "chen2007-spatial"
    report = run_checks(traj, profile)
    assert report.ok and not any(f.code == "collision" for f in report.findings)


def test_weak_servo_fails_naming_that_joint(compiled):
    traj, profile = compiled("linear-rolling")
    weak = 3
    joints = list(profile.joints)
    joints[weak] = replace(joints[weak], servo=replace(joints[weak].servo, stall_torque=1e-4))
    report = run_checks(traj, replace(profile, joints=tuple(joints)))
    assert not report.ok
    torque = [f for f in report.errors if f.code == "torque"]
    assert [f.joint for f in torque] == [weak]
    f = torque[0]
    assert f.chapter_joint == weak + 2 and f.joint_name == joints[weak].name
    assert f.time in traj.time and f.limit == pytest.approx(0.8e-4) and f.value > f.limit


def test_narrow_range_fails_at_the_first_frame_outside(compiled):
    traj, profile = compiled("flapping")
    narrow = math.radians(10)
    joints = tuple(replace(j, servo=replace(j.servo, range=(-narrow, narrow))) for j in profile.joints)
    report = run_checks(traj, replace(profile, joints=joints))
    assert not report.ok
    by_joint = {f.joint: f for f in report.errors if f.code == "angle-range"}
    for j in range(len(joints)):
        outside = np.flatnonzero(np.abs(traj.angles[:, j]) > narrow)
        if outside.size:
            assert by_joint[j].time == pytest.approx(traj.time[outside[0]])
            assert by_joint[j].value == pytest.approx(np.abs(traj.angles[:, j]).max() * np.sign(by_joint[j].value))
        else:
            assert j not in by_joint
    assert by_joint  # flapping's 14 deg swing leaves a 10 deg range


def test_line_budget_is_an_error_only_for_wire(compiled):
    traj, profile = compiled("flapping")  # 30 Hz; Mini SSC II at 9600 baud carries 40 frames/s
    slow = replace(profile, controller=replace(profile.controller, baud=2400))  # 10 frames/s
    wire = run_checks(traj, slow, purpose="wire")
    file = run_checks(traj, slow, purpose="file")
    assert [f.severity for f in wire.findings if f.code == "line-budget"] == ["error"]
    assert [f.severity for f in file.findings if f.code == "line-budget"] == ["warning"]
    assert not wire.ok and file.ok


def test_environment_resolution(compiled):
    from gaitc.dynamics.environment import Environment

    traj, _ = compiled("flapping")
    env, source = resolve_environment(traj)
    assert source == "gait" and env.friction == traj.meta["environment"]["friction"]
    bare = traj.with_angles(np.array(traj.angles))
    bare.meta.pop("environment", None)
    env, source = resolve_environment(bare)
    assert source == "default" and env.friction == DEFAULT_FRICTION
    env, source = resolve_environment(traj, Environment(friction=0.7))
    assert source == "given" and env.friction == 0.7


def test_report_carries_the_gait_totals(compiled):
    traj, profile = compiled("traveling-wave")
    report = run_checks(traj, profile)
    assert report.distance > 0 and report.energy_per_distance > 0
    assert report.settings["friction_model"] == "stick" and report.settings["window"] == 0.02
    assert len(report.joints) == len(profile.joints)
    for j in report.joints:
        assert j.raw_peak_torque >= j.peak_torque - 1e-12  # averaging never raises the peak
        assert j.rms_torque <= j.raw_peak_torque + 1e-12


def test_mismatched_sequence_is_bad_input(compiled):
    traj, _ = compiled("sim16-wave")
    with pytest.raises(InputError, match="joints"):
        run_checks(traj, load_profile("chen2007-spatial"))


def test_bad_settings_are_bad_input(compiled):
    traj, profile = compiled("flapping")
    with pytest.raises(InputError, match="friction model"):
        run_checks(traj, profile, friction_model="sliding")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="window"):
        run_checks(traj, profile, window=-1.0)

"""``gaitc check`` through the real entry point: exit codes, JSON, plain text."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gaitc.files import builtin
from tests.helpers import run_cli, write


def _spatial_with(tmp_path: Path, old: str, new: str, name: str = "robot.yaml") -> Path:
    text = builtin.resolve("chen2007-spatial", "profiles").read_text()
    assert old in text
    return write(tmp_path, name, text.replace(old, new))


def test_clean_gait_exits_0_with_a_joint_table():
    code, out, err = run_cli(["check", "flapping"])
    assert code == 0, err
    assert "check passed" in out and "j1" in out and "j8" in out


def test_curved_rolling_exits_1_naming_the_links_and_time():
    code, out, _ = run_cli(["check", "curved-rolling", "--json"])
    assert code == 1
    doc = json.loads(out)
    assert doc["ok"] is False
    hits = [f for f in doc["findings"] if f["code"] == "collision"]
    assert hits and hits[0]["links"] == [0, 8] and hits[0]["link_names"][0] == "head"
    assert isinstance(hits[0]["time"], float)
    assert len(doc["joints"]) == 8
    assert {"name", "axis", "peak_torque", "rms_torque", "peak_speed", "peak_angle"} <= set(doc["joints"][0])
    assert doc["settings"]["profile"] == "chen2007-spatial"


def test_plain_text_findings_when_not_a_terminal():
    code, out, _ = run_cli(["check", "curved-rolling"])
    assert code == 1
    assert any(line.startswith("error: collision: links 0 head & 8 ") for line in out.splitlines())
    assert "check FAILED" in out


def test_narrow_range_exits_1_naming_joint_and_time(tmp_path):
    robot = _spatial_with(tmp_path, "range: [-90deg, 90deg]", "range: [-10deg, 10deg]")
    code, out, _ = run_cli(["check", "flapping", "--profile", str(robot), "--json"])
    assert code == 1
    bad = [f for f in json.loads(out)["findings"] if f["code"] == "angle-range"]
    assert bad and all(f["joint_name"] and f["time"] is not None for f in bad)


def test_weak_servo_exits_1_naming_joint_and_time(tmp_path):
    robot = _spatial_with(tmp_path, "stall_torque: 1.5 N m", "stall_torque: 0.001 N m")
    code, out, _ = run_cli(["check", "linear-rolling", "--profile", str(robot), "--json"])
    assert code == 1
    bad = [f for f in json.loads(out)["findings"] if f["code"] == "torque"]
    assert bad and all(f["joint"] is not None and f["chapter_joint"] == f["joint"] + 2 for f in bad)
    assert all(f["time"] is not None and f["limit"] == pytest.approx(0.0008) for f in bad)


def test_friction_window_and_model_reach_the_settings():
    code, out, err = run_cli(["check", "flapping", "--json", "--friction", "0.6", "--window", "50ms",
                              "--friction-model", "chapter"])
    assert code in (0, 1), err  # dragging the body along its curve may well overload a joint
    s = json.loads(out)["settings"]
    assert s["friction"] == 0.6 and s["friction_source"] == "given"
    assert s["window"] == pytest.approx(0.05) and s["friction_model"] == "chapter"


def test_wire_target_makes_the_line_budget_an_error():
    code, out, _ = run_cli(["check", "flapping", "--rate", "50Hz", "--target", "mini-ssc", "--json"])
    assert code == 1
    (f,) = [f for f in json.loads(out)["findings"] if f["code"] == "line-budget"]
    assert f["severity"] == "error" and f["value"] == pytest.approx(24 * 50) and f["limit"] == 960
    code, out, _ = run_cli(["check", "flapping", "--rate", "50Hz", "--json"])
    assert code == 0
    assert [f["severity"] for f in json.loads(out)["findings"] if f["code"] == "line-budget"] == ["warning"]


def test_compiled_sequences_are_checked_as_they_are(tmp_path):
    seq = tmp_path / "flap.json"
    code, _, err = run_cli(["compile", "flapping", "-o", str(seq)])
    assert code == 0, err
    code, out, err = run_cli(["check", str(seq), "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["settings"]["profile"] == "chen2007-spatial" and doc["ok"] is True
    csv = tmp_path / "flap.csv"
    assert run_cli(["compile", "flapping", "-o", str(csv)])[0] == 0
    code, out, _ = run_cli(["check", str(csv), "--profile", "chen2007-spatial", "--json"])  # a CSV names no robot
    assert code == 0 and json.loads(out)["settings"]["friction_source"] == "default"


@pytest.mark.parametrize(
    "args",
    [
        ["check", "no-such-gait"],
        ["check", "flapping", "--window", "fast"],
        ["check", "flapping", "--friction", "-0.2"],
        ["check", "flapping", "--friction-model", "sliding"],
        ["check", "flapping", "--target", "no-such-target"],
    ],
)
def test_bad_input_exits_2_without_a_traceback(args):
    code, out, err = run_cli(args)
    assert code == 2
    assert "Traceback" not in out + err and err.strip()


def test_sequence_for_another_robot_is_bad_input(tmp_path):
    csv = tmp_path / "flap.csv"  # 8 joints
    assert run_cli(["compile", "flapping", "-o", str(csv)])[0] == 0
    code, _, err = run_cli(["check", str(csv), "--profile", "chen2007-sim16"])  # 15 joints
    assert code == 2 and "Traceback" not in err

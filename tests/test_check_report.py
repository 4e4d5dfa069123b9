"""Report as data (JSON schema) and its human renderings."""

from __future__ import annotations

import io
import json
import math

from rich.console import Console

from gaitc.check.findings import joint_finding
from gaitc.check.report import sort_findings
from gaitc.cli.check_render import plain_finding, render_findings, render_report
from gaitc.types import Finding, JointSummary, Report

JOINT_KEYS = {"name", "axis", "peak_torque", "raw_peak_torque", "rms_torque", "peak_speed", "peak_angle",
              "peak_time"}
FINDING_KEYS = {"code", "severity", "message", "joint", "joint_name", "chapter_joint", "links", "link_names",
                "time", "value", "limit", "unit"}


def _joint(j: int, peak: float = 0.5) -> JointSummary:
    return JointSummary(
        index=j, name=f"j{j + 1}", chapter_joint=j + 2, axis="pitch", peak_torque=peak, raw_peak_torque=0.7,
        rms_torque=0.2, peak_time=1.5, peak_source="sustained", impact_share=0.05, torque_limit=0.8,
        stall_torque=1.0, stall_deflection=math.radians(3.0), damping=0.5, peak_speed=1.0, max_speed=5.0,
        peak_accel=3.0,
        max_accel=None, peak_angle=0.4, servo_min=-0.4, servo_max=0.4, range=(-math.pi / 2, math.pi / 2),
        range_margin=math.pi / 2 - 0.4, peak_power=0.1,
    )


def _report(findings: list[Finding]) -> Report:
    return Report(sort_findings(findings), (_joint(0), _joint(1, peak=0.9)), float("inf"), 0.0, float("nan"),
                  {"gait": "g", "profile": "p", "friction": 0.3, "friction_source": "default",
                   "friction_model": "stick", "window": 0.02, "rate": 30.0, "samples": 10})


TORQUE = joint_finding("torque", "error", "sustained torque 0.900 N m exceeds 0.8", 1, "j2",
                       time=2.0, value=0.9, limit=0.8, unit="N m")
COLLIDE = Finding("collision", "error", "collide from t=1.000 s", links=(0, 8), link_names=("head", "l9"),
                  time=1.0, value=0.03, limit=0.0, unit="m")
NEAR = joint_finding("angle-near-range", "warning", "close", 0, "j1", time=0.5, value=1.48, limit=1.57,
                     unit="rad")
BUDGET = Finding("line-budget", "warning", "too fast", value=1200.0, limit=960.0, unit="B/s")
INFO = Finding("clearance", "info", "fine", links=(2, 4), link_names=("l3", "l5"), time=0.1, value=0.05,
               unit="m")


def test_ok_means_no_errors():
    assert _report([NEAR, BUDGET, INFO]).ok
    assert not _report([NEAR, TORQUE]).ok


def test_findings_sorted_errors_first_then_time():
    r = _report([INFO, NEAR, TORQUE, BUDGET, COLLIDE])
    assert [f.code for f in r.findings] == ["collision", "torque", "line-budget", "angle-near-range",
                                            "clearance"]


def test_json_schema_and_non_finite_values():
    doc = json.loads(_report([TORQUE, COLLIDE, INFO]).to_json())
    assert doc["ok"] is False
    assert {f["code"] for f in doc["findings"]} == {"torque", "collision", "clearance"}
    assert all(set(f) == FINDING_KEYS for f in doc["findings"])
    assert all(set(j) >= JOINT_KEYS for j in doc["joints"])
    collide = next(f for f in doc["findings"] if f["code"] == "collision")
    assert collide["links"] == [0, 8] and collide["link_names"] == ["head", "l9"] and collide["joint"] is None
    torque = next(f for f in doc["findings"] if f["code"] == "torque")
    assert (torque["joint"], torque["chapter_joint"], torque["joint_name"]) == (1, 3, "j2")
    assert doc["energy_per_distance"] is None and doc["required_friction"] is None  # inf / NaN
    assert doc["distance"] == 0.0
    assert doc["joints"][1]["range"] == [-math.pi / 2, math.pi / 2]


def test_summary_counts_codes():
    s = _report([TORQUE, NEAR, INFO]).summary()
    assert s["ok"] is False and s["errors"] == 1 and s["warnings"] == 1
    assert s["codes"] == ["angle-near-range", "torque"]


def _console(terminal: bool) -> tuple[Console, io.StringIO]:
    buf = io.StringIO()
    return Console(file=buf, force_terminal=terminal, width=220, color_system=None), buf


def test_plain_findings_one_line_each():
    console, buf = _console(False)
    render_findings(_report([TORQUE, COLLIDE, NEAR]), console)
    lines = buf.getvalue().splitlines()
    assert lines[0] == "error: collision: links 0 head & 8 l9: collide from t=1.000 s"
    assert lines[1] == plain_finding(TORQUE)
    assert lines[1].startswith("error: torque: joint 1 j2 (chapter 3): ")
    assert lines[-1] == "check FAILED: 2 error(s), 1 warning(s)"


def test_plain_findings_are_capped():
    many = [joint_finding("speed", "error", f"fast {k}", 0, "j1", time=float(k)) for k in range(25)]
    console, buf = _console(False)
    render_findings(_report(many), console, max_rows=20)
    lines = buf.getvalue().splitlines()
    assert len(lines) == 22 and lines[20] == "... and 5 more"


def test_rich_tables_on_a_terminal():
    console, buf = _console(True)
    render_report(_report([TORQUE, NEAR]), console)
    out = buf.getvalue()
    assert "Findings" in out and "torque" in out and "angle-near-range" in out
    assert "check FAILED" in out and "0.900" in out  # the joint table shows joint 2's sustained peak


def test_plain_report_has_a_row_per_joint_and_marks_excess():
    console, buf = _console(False)
    r = _report([TORQUE])
    render_report(r, console)
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("g on p")
    rows = [line for line in lines if line.split()[:1] in (["0"], ["1"])]
    assert len(rows) == 2
    assert "0.900!" in rows[1] and "!" not in rows[0]  # over the 0.8 N m limit is marked

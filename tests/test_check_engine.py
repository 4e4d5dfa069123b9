"""The check's torque engines (estimator | mujoco), servo stiffness as profile data, and how sure
the verdict is (peak source, the estimator's error band)."""

from __future__ import annotations

import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gaitc.check import run_checks
from gaitc.check.engines import (
    ESTIMATOR_BAND,
    IMPACT_SHARE,
    SPIKE,
    JointTorques,
    estimator_torques,
    peak_sources,
)
from gaitc.check.torque import check_torque
from gaitc.dynamics import Environment, estimate
from gaitc.errors import InputError
from gaitc.files import builtin
from gaitc.files.profile import load_profile
from gaitc.gait.compiler import compile_gait
from tests.check_support import chain
from tests.helpers import run_cli, write

DEG = math.pi / 180


def _spatial(tmp_path: Path, servo_lines: str, name: str = "robot.yaml") -> Path:
    """chen2007-spatial with its servo block's stall torque line replaced by ``servo_lines``."""
    text = builtin.resolve("chen2007-spatial", "profiles").read_text()
    old = "  stall_torque: 1.5 N m\n"
    assert old in text
    text = "\n".join(line for line in text.replace(old, servo_lines).splitlines()
                     if not line.lstrip().startswith("stall_deflection: 3deg")
                     and "a few degrees off its target" not in line) + "\n"
    return write(tmp_path, name, text)


# ------------------------------------------------------------------ servo stiffness as data


def test_stall_deflection_is_read_per_joint_and_sets_mujoco_kp_exactly(tmp_path) -> None:
    from gaitc.sim.mjcf import SimSettings, joint_gains

    path = _spatial(tmp_path, "  stall_torque: 1.5 N m\n  stall_deflection: 1deg\n")
    text = path.read_text().replace("joints:\n", "joints:\n  servo: {j3: {stall_deflection: 5deg}}\n", 1)
    path.write_text(text)
    prof = load_profile(str(path))
    deflection = [j.servo.stall_deflection for j in prof.joints]
    assert deflection[2] == pytest.approx(5 * DEG)
    assert all(d == pytest.approx(1 * DEG) for k, d in enumerate(deflection) if k != 2)
    kp, _ = joint_gains(prof, SimSettings())
    assert kp == pytest.approx([1.5 / d for d in deflection], rel=1e-12)
    kp_all, _ = joint_gains(prof, SimSettings(stall_deflection=2 * DEG))  # --stall-deflection
    assert kp_all == pytest.approx(np.full(8, 1.5 / (2 * DEG)), rel=1e-12)


def test_simulate_stall_deflection_option_sets_the_exported_gains(tmp_path) -> None:
    import xml.etree.ElementTree as ET

    out = tmp_path / "robot.xml"
    code, _, err = run_cli(["simulate", "flapping", "--duration", "5", "--stall-deflection", "0.5deg",
                            "--export-mjcf", str(out), "--export-only"])
    assert code == 0, err
    gains = [float(a.get("gainprm")) for a in ET.parse(out).getroot().iter("general")]
    assert gains == pytest.approx([1.5 / (0.5 * DEG)] * 8, rel=1e-9)
    code, _, err = run_cli(["simulate", "flapping", "--kp", "10", "--stall-deflection", "1deg"])
    assert code == 2 and "not both" in err


def test_estimator_compliance_follows_the_profile() -> None:
    from gaitc.dynamics.estimator import _robot
    from gaitc.dynamics.kinematics import link_frames

    traj, prof = compile_gait("traveling-wave")
    frames = link_frames(prof, traj.angles)
    peaks = []
    for deg in (0.5, 3.0, 10.0):
        servo = replace(prof.joints[0].servo, stall_deflection=deg * DEG)
        p = replace(prof, joints=tuple(replace(j, servo=servo) for j in prof.joints))
        robot = _robot(p, frames, 1.0 / traj.rate)
        assert robot.compliance == pytest.approx(np.full(8, deg * DEG / 1.5), rel=1e-12)
        peaks.append(estimate(traj, p, Environment(0.3)).raw_peak)
    # stiffness shapes the impacts: the unsmoothed peaks are not those of another stiffness
    assert not np.allclose(peaks[0], peaks[2], rtol=1e-3)


def test_check_json_reports_each_joints_stall_deflection_and_torque(tmp_path) -> None:
    path = _spatial(tmp_path, "  stall_torque: 1.5 N m\n  stall_deflection: 0.7deg\n")
    code, out, err = run_cli(["check", "flapping", "--profile", str(path), "--json"])
    assert code in (0, 1), err
    doc = json.loads(out)
    for j in doc["joints"]:
        assert j["stall_deflection"] == pytest.approx(0.7 * DEG)
        assert j["stall_torque"] == pytest.approx(1.5)
        assert j["peak_source"] in ("impact", "sustained", "none")
    assert doc["settings"]["engine"] == "estimator"
    assert doc["settings"]["error_band"] == ESTIMATOR_BAND


# ------------------------------------------------------------------ how sure: the band, the peak source


def test_within_the_band_of_the_limit_is_a_warning_not_a_silent_pass() -> None:
    p = chain(["pitch"])  # stall 1 N m, margin 0.8: limit 0.8 N m
    t = np.arange(50) / 100.0
    at = lambda v: np.full((50, 1), v)  # noqa: E731
    # read 25 % high, 0.65 N m could be 0.8125 > 0.8: warn; 0.63 -> 0.7875: no finding
    (f,) = check_torque(at(0.65), t, p, band=0.25)
    assert (f.code, f.severity, f.joint) == ("torque-near-limit", "warning", 0)
    assert f.value == pytest.approx(0.65) and f.limit == pytest.approx(0.8)
    assert "within the estimator's measured error" in f.message and "as low as 0.80x" in f.message
    assert "verify with `gaitc check --engine mujoco`" in f.message
    assert check_torque(at(0.63), t, p, band=0.25) == []
    assert check_torque(at(0.65), t, p, band=0.0) == []  # an exact engine: a pass is a pass
    (e,) = check_torque(at(0.85), t, p, band=0.25)  # over the limit: the error, not also a warning
    assert (e.code, e.severity) == ("torque", "error")


def test_run_checks_warns_for_a_joint_near_its_limit_and_stays_ok(tmp_path) -> None:
    traj, prof = compile_gait("traveling-wave")
    peak = float(estimate(traj, prof, Environment.from_meta(traj.meta)).peak_torque.max())
    # the limit 10 % above the estimated peak (a smaller margin; the servos, so the estimate, unchanged)
    servo = replace(prof.joints[0].servo, torque_margin=1.1 * peak / prof.joints[0].servo.stall_torque)
    weak = replace(prof, joints=tuple(replace(j, servo=servo) for j in prof.joints))
    report = run_checks(traj, weak)
    near = [f for f in report.findings if f.code == "torque-near-limit"]
    assert report.ok and near and all(f.severity == "warning" for f in near)
    assert max(f.value for f in near) == pytest.approx(peak)


def _series(load: np.ndarray, rate: float = 1000.0) -> JointTorques:
    t = np.arange(load.shape[0]) / rate
    return JointTorques("test", t, load, load, load * 0, 0.0, 0.0, None, 0.0)


def test_peak_source_impact_or_sustained_from_the_series() -> None:
    n = 2000
    held = np.full((n, 1), 0.5)  # a load held for 2 s
    blow = np.full((n, 1), 0.1)
    blow[1000:1010] = 2.0  # a 10 ms blow on a small load: the 0.1 s average keeps under a fifth of it
    short = np.full((n, 1), 0.5)
    short[1000:1090] = 0.55  # 90 ms at 10 % more: most of the peak is held through 0.1 s
    t = _series(np.hstack([held, blow, short]))
    assert peak_sources(t) == ("sustained", "impact", "sustained")
    # the share is the definition: 1 - (mean over SPIKE around the peak) / peak
    k = int(t.peak_index[1])
    half = round(SPIKE * 1000 / 2)
    mean = blow[k - half: k + half + 1, 0].mean()
    assert t.impact_share[1] == pytest.approx(1 - mean / 2.0)
    assert t.impact_share[1] >= IMPACT_SHARE > t.impact_share[2]
    told = replace(t, peak_source=("impact", "impact", "impact"))  # an engine that knows says so
    assert peak_sources(told) == ("impact", "impact", "impact")
    # a joint under 1 % of its stall torque carries no load: no source to name
    assert peak_sources(t, stall=np.array([60.0, 1.0, 1.0])) == ("none", "impact", "sustained")


def test_estimator_engine_gives_the_estimates_own_figures() -> None:
    traj, prof = compile_gait("flapping")
    env = Environment.from_meta(traj.meta)
    est = estimate(traj, prof, env)
    tq = estimator_torques(traj, prof, env)
    assert tq.peak_torque == pytest.approx(est.peak_torque, rel=1e-12)
    assert tq.peak_time == pytest.approx(est.peak_time)
    assert tq.raw_peak == pytest.approx(est.raw_peak) and tq.rms_torque == pytest.approx(est.rms_torque)
    assert tq.band == ESTIMATOR_BAND
    # the estimator knows where its landings are: its own classification is the check's
    assert peak_sources(tq) == tuple("impact" if b else "sustained" for b in est.peak_impact)


def test_unknown_engine_is_bad_input() -> None:
    traj, prof = compile_gait("flapping")
    with pytest.raises(InputError, match="mujoco"):
        run_checks(traj, prof, engine="mujoko")


# ------------------------------------------------------------------ --engine mujoco


def test_missing_mujoco_exits_2_with_the_install_command(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now raises ImportError
    code, _, err = run_cli(["check", "flapping", "--engine", "mujoco"])
    assert code == 2
    assert "pip install 'gaitc[sim]'" in err and "--engine mujoco" in err
    code, out, err = run_cli(["check", "flapping", "--json"])  # the default path never imports it
    assert code == 0, err
    assert json.loads(out)["settings"]["engine"] == "estimator"


def test_mujoco_engine_rejects_the_chapter_friction_model() -> None:
    code, _, err = run_cli(["check", "flapping", "--engine", "mujoco", "--friction-model", "chapter"])
    assert code == 2 and "stick" in err


def test_mujoco_check_of_sim16_has_the_estimators_schema() -> None:
    short = ["--duration", "6", "--set", "motion.ramp=0.6s"]
    code_e, out_e, err = run_cli(["check", "sim16-wave", *short, "--json"])
    assert code_e in (0, 1), err
    code_m, out_m, err = run_cli(["check", "sim16-wave", *short, "--engine", "mujoco", "--json"])
    assert code_m in (0, 1), err
    est, sim = json.loads(out_e), json.loads(out_m)
    assert set(sim) == set(est)
    assert [set(j) for j in sim["joints"]] == [set(j) for j in est["joints"]]
    finding_keys = set(est["findings"][0])
    assert all(set(f) == finding_keys for f in sim["findings"])
    assert sim["settings"]["engine"] == "mujoco" and sim["settings"]["error_band"] == 0.0
    assert sim["settings"]["engine_settings"]["mujoco"]
    assert not any(f["code"] == "torque-near-limit" for f in sim["findings"])  # MuJoCo is the reference
    assert sim["required_friction"] is None  # MuJoCo simulates the sliding; no friction need


def test_a_gait_over_the_limit_in_mujoco_fails(tmp_path) -> None:
    from gaitc.sim.mjcf import SimSettings
    from gaitc.sim.run import simulate

    # servos of 0.9 N m: limit 0.72 N m; MuJoCo's traveling wave needs ~0.8 N m at joint 3
    path = _spatial(tmp_path, "  stall_torque: 0.9 N m\n")
    traj, prof = compile_gait("traveling-wave", profile=str(path), duration=8.0)
    env = Environment.from_meta(traj.meta)
    sim = simulate(traj, prof, SimSettings(friction=env.friction), toward="forward", estimate=False)
    peaks = np.array([j.peak_torque for j in sim.joints])
    assert peaks.max() > 0.72  # the premise
    code, out, err = run_cli(["check", "traveling-wave", "--profile", str(path), "--duration", "8",
                              "--engine", "mujoco", "--json"])
    assert code == 1, err
    doc = json.loads(out)
    assert [j["peak_torque"] for j in doc["joints"]] == pytest.approx(peaks, rel=1e-9)
    over = [f for f in doc["findings"] if f["code"] == "torque"]
    assert {f["joint"] for f in over} == set(np.flatnonzero(peaks > 0.72).tolist())
    assert all(f["severity"] == "error" for f in over)


def test_mujoco_engine_refines_its_step_until_the_servos_are_resolved() -> None:
    from gaitc.check.engines import mujoco_torques
    from gaitc.sim.mjcf import SimSettings
    from gaitc.sim.run import CHATTER, simulate

    traj, prof = compile_gait("sim16-wave", duration=4.0, overrides={"motion.ramp": "0.4s"})
    env = Environment.from_meta(traj.meta)
    tq = mujoco_torques(traj, prof, env)  # 1 ms chatters at the force limit (see test_sim_mjcf)
    assert tq.settings["timestep"] < 0.001
    fine = simulate(traj, prof, SimSettings(friction=env.friction, timestep=0.00025), toward="forward",
                    estimate=False)
    assert fine.chatter <= CHATTER
    stall = prof.joints[0].servo.stall_torque
    assert tq.peak_torque == pytest.approx([j.peak_torque for j in fine.joints], rel=0.1, abs=0.03 * stall)


def test_the_footer_states_the_estimators_measured_low_reading_not_a_symmetric_band():
    """The band is one-sided (the estimator has read low, never by a symmetric ±): the footer says how low."""
    from gaitc.check.engines import ESTIMATOR_BAND, ESTIMATOR_LOWEST_RATIO
    from gaitc.cli.check_render import _engine

    text = _engine({"engine": "estimator", "error_band": ESTIMATOR_BAND})
    assert f"as low as {ESTIMATOR_LOWEST_RATIO:.2f}x of MuJoCo's" in text and "±" not in text
    assert "--engine mujoco to verify" in text

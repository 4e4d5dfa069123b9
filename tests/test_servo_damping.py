"""The servo's damping as profile data (``servo.damping``): read, validated, used by both engines
(MuJoCo's kv) and reported by ``check --json``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from gaitc.dynamics.servo import ARMATURE, damping, side_inertia
from gaitc.files import builtin
from gaitc.files.profile import load_profile, parse_profile
from gaitc.files.profile_io import profile_document
from gaitc.files.source import read_yaml
from tests.check_support import chain
from tests.helpers import run_cli, write

DEG = math.pi / 180


def _spatial(tmp_path: Path, servo_extra: str = "", joints_servo: str = "") -> Path:
    """chen2007-spatial with ``servo_extra`` lines added to its servo block and ``joints_servo``
    (a flow mapping) as its per-joint servo overrides."""
    text = builtin.resolve("chen2007-spatial", "profiles").read_text()
    old = "  stall_torque: 1.5 N m\n"
    assert old in text
    text = text.replace(old, old + servo_extra)
    if joints_servo:
        text = text.replace("joints:\n", f"joints:\n  servo: {joints_servo}\n", 1)
    return write(tmp_path, "robot.yaml", text)


def test_servo_damping_is_read_with_units_and_per_joint(tmp_path) -> None:
    from gaitc.sim.mjcf import SimSettings, joint_gains

    path = _spatial(tmp_path, "  damping: 0.25 N m s/rad\n", "{j3: {damping: 2000 mN m s/rad}}")
    prof = load_profile(str(path))
    given = [j.servo.damping for j in prof.joints]
    assert given[2] == pytest.approx(2.0)
    assert all(d == pytest.approx(0.25) for k, d in enumerate(given) if k != 2)
    _, kv = joint_gains(prof, SimSettings())
    assert kv == pytest.approx(given, rel=1e-12)  # MuJoCo's servos: the profile's damping
    _, kv_all = joint_gains(prof, SimSettings(kv=0.7))  # --kv: one value for every joint
    assert kv_all == pytest.approx(np.full(8, 0.7))
    # the document written back reads the same servo
    again = parse_profile(_as_mapping(tmp_path, profile_document(prof)))
    assert [j.servo.damping for j in again.joints] == pytest.approx(given)


def _as_mapping(tmp_path: Path, doc: dict):
    import yaml

    path = tmp_path / "again.yaml"
    path.write_text(yaml.safe_dump(doc))
    return read_yaml(path)[0]


def test_default_damping_is_critical_for_the_lighter_side() -> None:
    # two equal links (length l, mass m, Iyy): the lighter side about the joint is one link,
    # m (l/2)^2 + Iyy; critical damping on kp = stall / deflection: 2 sqrt(kp (I + armature))
    p = chain(["pitch"], length=0.1, mass=0.2)
    servo = p.joints[0].servo
    assert servo.damping is None
    inertia = 0.2 * 0.05**2 + 1e-5
    assert side_inertia(p) == pytest.approx([inertia], rel=1e-12)
    kp = servo.stall_torque / servo.stall_deflection
    assert damping(p) == pytest.approx([2 * math.sqrt(kp * (inertia + ARMATURE))], rel=1e-12)


@pytest.mark.parametrize("value, words", [
    ("-1 N m s/rad", ["servo.damping", "greater than zero"]),
    ("0 N m s/rad", ["servo.damping", "greater than zero"]),
    ("3 N m", ["servo.damping", "damping"]),
    ("1e9 N m s/rad", ["servo.damping", "at most"]),
    ("lots", ["servo.damping"]),
])
def test_bad_servo_damping_is_a_clear_error_exit_2(tmp_path, value, words) -> None:
    path = _spatial(tmp_path, f"  damping: {value}\n")
    code, _, err = run_cli(["check", "flapping", "--profile", str(path)])
    assert code == 2, err
    assert "Traceback" not in err
    for word in words:
        assert word in err, err


def test_misspelt_servo_damping_says_did_you_mean(tmp_path) -> None:
    path = _spatial(tmp_path, "  dampng: 1 N m s/rad\n")
    code, _, err = run_cli(["check", "flapping", "--profile", str(path)])
    assert code == 2 and "damping" in err and "Traceback" not in err, err


def test_check_json_reports_each_joints_damping(tmp_path) -> None:
    path = _spatial(tmp_path, "  damping: 0.25 N m s/rad\n", "{j3: {damping: 2 N m s/rad}}")
    code, out, err = run_cli(["check", "flapping", "--profile", str(path), "--json"])
    assert code in (0, 1), err
    joints = json.loads(out)["joints"]
    assert [j["damping"] for j in joints] == pytest.approx([0.25, 0.25, 2.0] + [0.25] * 5)
    keys = list(joints[0])
    assert keys.index("damping") == keys.index("stall_deflection") + 1
    # without the key: the default rule, as the MuJoCo model gets it
    code, out, err = run_cli(["check", "flapping", "--json"])
    assert code in (0, 1), err
    prof = load_profile("chen2007-spatial")
    assert [j["damping"] for j in json.loads(out)["joints"]] == pytest.approx(damping(prof).tolist(), rel=1e-12)

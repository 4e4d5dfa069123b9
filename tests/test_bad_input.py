"""Every class of bad input: exit code 2, the location in the message, and no traceback."""

import subprocess
import sys

import pytest

from tests.helpers import profile_yaml, run_cli, write

GOOD = """\
gait: g
kind: traveling-wave
amplitude: 30deg
waves: 1
motion: {speed: 5 cm/s, duration: 4 s}
"""

BROKEN_GAITS = [
    # (file text, expected line:col or None, fragment of the message)
    ("gait: g\nkind: travelling-wave\namplitude: 30deg\nwaves: 1\nmotion: {speed: 5 cm/s, duration: 4 s}\n",
     "2:7", "did you mean 'traveling-wave'"),
    ("gait: g\nkind: flapping\namplitude: 30deg\nwaves: 1\nmotion: {speed: 5 cm/s, duration: 4 s}\n",
     "2:7", "preset: flapping"),
    (GOOD + "amplitud: 20deg\n", "6:11", "did you mean 'amplitude'"),
    (GOOD.replace("30deg", "30 dgr"), "3:12", "unknown unit"),
    (GOOD.replace("30deg", ".nan"), "3:12", "not a finite number"),
    (GOOD.replace("duration: 4 s", "duration: 0 s"), "5:35", "greater than zero"),
    (GOOD.replace("duration: 4 s", "duration: -3 s"), "5:35", "greater than zero"),
    (GOOD.replace("waves: 1", "waves: 0"), "4:8", "greater than zero"),
    (GOOD.replace("waves: 1", "waves: 101"), "4:8", "must be at most 100, got 101"),
    (GOOD.replace("duration: 4 s", "duration: 1e12 s"), "5:35", "samples"),
    (GOOD.replace("waves: 1", "waves: many"), "4:8", "finite number"),
    (GOOD + "rate: 0 Hz\n", "6:7", "greater than zero"),
    (GOOD.replace("duration: 4 s", "duration: 1e9 s") + "rate: 1000 Hz\n", "6:7", "samples"),
    (GOOD.replace("gait: g", "gait: !!python/object/apply:os.system [echo hi]"), "1:7", "not allowed"),
    (GOOD + "kind: serpentine\n", "6:1", "duplicate key"),
    (GOOD.replace("motion: {", "motion: {ramp: 3 s, "), "5:", "do not fit"),
    (GOOD.replace("{speed: 5 cm/s, ", "{"), "5:", "missing `speed`"),
    (GOOD.replace("amplitude: 30deg\n", ""), "1:1", "missing required key 'amplitude'"),
    ("gait: g\nkind: [1, 2\n", "3:1", "not valid YAML"),
    ("- just\n- a list\n", None, "must be a mapping"),
    (GOOD + "environment: {friction: -1}\n", "6:25", "between"),
    (GOOD + "direction: sideways\n", "6:12", "expected one of: forward, backward"),
    (GOOD + "phase: 90deg\n", "6:8", "two-plane kinds"),
    (GOOD.replace("traveling-wave", "serpentine") + "profile: chen2007-planar\n", "2:7", "chen2007-planar-wheels"),
]


@pytest.mark.parametrize(("text", "where", "fragment"), BROKEN_GAITS)
def test_broken_gait_files(tmp_path, text, where, fragment):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    code, _, err = run_cli(["compile", str(path), "-o", str(tmp_path / "out.json")])
    assert code == 2, err
    assert "Traceback" not in err
    assert fragment in err
    if where:
        assert f"{path}:{where}" in err
    assert not (tmp_path / "out.json").exists()


BROKEN_PROFILES = [
    ("joints:\n  axes: [pitch, yaw]\n", "axes", "expected a list of 3 values"),
    ("servo:\n  range: [90deg, -90deg]\n", "servo.range", "low < high"),
    ("servo:\n  pulse: [2500 us, 500 us]\n", "servo.pulse", "low < high"),
    ("calibration:\n  offset: [0deg, 1deg]\n", "calibration.offset", "expected a list of 3 values"),
    ("calibration:\n  sign: [1, 2, 1]\n", "calibration.sign[1]", "1 or -1"),
    ("controller:\n  channels: [0, 0, 1]\n", "controller.channels", "distinct"),
    ("links:\n  count: 1\n", "links.count", "between 2"),
    ("servo:\n  stall_torque: 0 N m\n", "servo.stall_torque", "greater than zero"),
    ("servo:\n  torque_margni: 0.5\n", "servo.torque_margni", "did you mean 'torque_margin'"),
    ("controller:\n  protocol: minissc\n", "controller.protocol", "did you mean 'mini-ssc'"),
    ("servo:\n  torque_margin: 1.1\n", "servo.torque_margin", "must be at most 1, got 1.1"),
]


def _profile_with(patch: str) -> str:
    """The 3-joint test profile with one section replaced by ``patch``'s keys."""
    import yaml

    base = yaml.safe_load(profile_yaml(["pitch", "yaw", "pitch"]))
    for key, value in yaml.safe_load(patch).items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            base[key].update(value)
        else:
            base[key] = value
    return yaml.safe_dump(base, sort_keys=False)


@pytest.mark.parametrize(("patch", "key", "fragment"), BROKEN_PROFILES)
def test_broken_profiles(tmp_path, patch, key, fragment):
    prof = tmp_path / "robot.yaml"
    prof.write_text(_profile_with(patch))
    gait = write(tmp_path, "g.yaml", GOOD)
    code, _, err = run_cli(["compile", str(gait), "--profile", str(prof), "-o", str(tmp_path / "o.json")])
    assert code == 2, err
    assert "Traceback" not in err
    assert f"{prof}:" in err and key in err and fragment in err


def test_bad_command_line_values(tmp_path):
    code, _, err = run_cli(["compile", "flapping", "--rate", "fast"])
    assert code == 2 and "rate" in err
    code, _, err = run_cli(["compile", "flapping", "--target", "jsn"])
    assert code == 2 and "did you mean 'json'" in err
    code, _, err = run_cli(["compile", "flaping"])
    assert code == 2 and "did you mean 'flapping'" in err
    code, _, err = run_cli(["compile", "flapping", "-o", str(tmp_path / "no" / "such" / "dir.json")])
    assert code == 2 and "does not exist" in err


def test_real_process_prints_no_traceback(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("gait: g\nkind: !!python/name:os.system\n")
    proc = subprocess.run([sys.executable, "-m", "gaitc", "compile", str(path)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and f"{path}:2:7" in proc.stderr


@pytest.mark.parametrize("command", ["check", "simulate"])
def test_window_is_read_and_refused_the_same_everywhere(command):
    # the shared --window option: the same parse error, and a negative window refused by the same rule
    # (simulate too, even with --no-estimate, where the estimator would not run to refuse it)
    extra = ["--no-estimate"] if command == "simulate" else []
    code, _, err = run_cli([command, "flapping", "--window", "fast", *extra])
    assert code == 2 and "--window: cannot read 'fast' as a time" in err
    code, _, err = run_cli([command, "flapping", "--window", "-5ms", *extra])
    assert code == 2 and "--window: must be at least 0 s, got '-5ms'" in err

"""The json and csv targets as DESIGN section 3 specifies, and reading them back."""

import json

import numpy as np

from gaitc.files.sequence_io import load_sequence
from gaitc.gait.compiler import compile_gait
from gaitc.targets import get_target


def test_json_layout_and_exact_round_trip(tmp_path):
    traj, profile = compile_gait("sidewinding")
    data = get_target("json").render(traj, profile)
    doc = json.loads(data)
    assert doc["format"] == "gaitc-trajectory/1"
    assert doc["gait"]["name"] == "sidewinding" and len(doc["gait"]["hash"]) == 12
    assert doc["profile"] == {"name": "chen2007-spatial", "hash": profile.digest}
    assert doc["rate"] == 30.0
    assert len(doc["time"]) == traj.samples and len(doc["angles"]) == traj.samples
    assert doc["joints"][:2] == [{"name": "j1", "axis": "pitch"}, {"name": "j2", "axis": "yaw"}]
    assert "check" in doc
    path = tmp_path / "s.json"
    path.write_bytes(data)
    back = load_sequence(path, profile)
    assert np.array_equal(back.angles, traj.angles) and np.array_equal(back.time, traj.time)


def test_csv_header_and_round_trip(tmp_path):
    traj, profile = compile_gait("traveling-wave")
    text = get_target("csv").render(traj, profile).decode()
    lines = text.splitlines()
    assert lines[0] == "time_s," + ",".join(f"j{i}_rad" for i in range(1, 9))
    assert len(lines) == traj.samples + 1
    path = tmp_path / "s.csv"
    path.write_text(text)
    back = load_sequence(path, profile)
    assert np.allclose(back.angles, traj.angles, atol=1e-11)
    assert back.rate == traj.rate


def test_hand_edited_sequences_are_checked(tmp_path):
    import pytest

    from gaitc.errors import InputError

    path = tmp_path / "s.csv"
    path.write_text("time_s,j1_rad\n0,0\n0.1,nope\n")
    with pytest.raises(InputError, match=r"s\.csv:3:5: j1_rad: expected a number of radians, got 'nope'"):
        load_sequence(path)
    path.write_text("time_s,j1_rad\n0,0\n0.1,0\n0.5,0\n")
    with pytest.raises(InputError, match="evenly spaced"):
        load_sequence(path)


def test_write_atomic_leaves_no_temporary_and_normal_mode(tmp_path):
    import os

    from gaitc.files.fileio import write_atomic

    target = tmp_path / "out.bin"
    write_atomic(target, b"abc")
    umask = os.umask(0)
    os.umask(umask)
    assert target.read_bytes() == b"abc"
    assert (target.stat().st_mode & 0o777) == (0o666 & ~umask)
    assert [p.name for p in tmp_path.iterdir()] == ["out.bin"]


def test_the_check_summary_is_an_argument_of_the_json_target_only():
    from gaitc.check import run_checks

    traj, profile = compile_gait("sidewinding")
    summary = run_checks(traj, profile, None).summary()
    meta = dict(traj.meta)
    json_target, csv_target = get_target("json"), get_target("csv")
    def written(target, check=None):
        data = target.output(traj, profile, check)
        return data if isinstance(data, bytes) else b"".join(data)

    assert json.loads(written(json_target, summary))["check"] == json.loads(json.dumps(summary))
    assert json.loads(written(json_target))["check"] == {"ok": None, "note": "not checked"}
    assert written(csv_target, summary) == csv_target.render(traj, profile)
    assert traj.meta == meta  # the trajectory carries no check summary

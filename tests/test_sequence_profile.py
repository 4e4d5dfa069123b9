"""A compiled sequence carries its robot (DESIGN section 3, "Compiled sequence").

The JSON embeds the resolved profile; check, stream, plot and simulate use it; an explicit
--profile that differs is named in a warning and refused by stream without --force; a CSV (which
cannot embed) needs --profile. And a hand-made or hostile trajectory file is refused with the key
path of what is wrong.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import fields, is_dataclass, replace

import numpy as np
import pytest

from gaitc.files import builtin
from gaitc.files.profile import load_profile, profile_from_document
from gaitc.files.profile_io import profile_document, profile_hash
from gaitc.types import Controller, Joint, Link, Profile, Servo, Ticks
from tests.helpers import run_cli, write

SPATIAL = builtin.folder("profiles") / "chen2007-spatial.yaml"


def _reloaded(profile: Profile) -> Profile:
    """Profile -> document -> JSON text -> the profile loader."""
    text = json.dumps(profile_document(profile))
    return profile_from_document(json.loads(text), "seq.json", "robot.document")


def _same(a: Profile, b: Profile) -> None:
    assert replace(a, source="", digest="") == replace(b, source="", digest="")
    assert a.controller.options == b.controller.options  # options are not part of Controller's ==


# -- the embedded profile --------------------------------------------------------------------------


@pytest.mark.parametrize("name", builtin.names("profiles"))
def test_every_builtin_profile_round_trips_through_its_document(name):
    profile = load_profile(name)
    _same(_reloaded(profile), profile)


FULL_PROFILE = """\
    profile: every-field
    description: each optional key set, joints unlike each other
    notes: test
    links:
      list:
        - {name: head, length: 11 cm, mass: 0.21 kg, size: [11 cm, 4 cm, 5 cm], inertia: [1e-5, 2e-4, 3e-4]}
        - {length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm], inertia: 1.5e-4}
        - {length: 6.5 cm, mass: 90 g}
        - {name: tail, length: 5 cm, mass: 0.05 kg}
    joints:
      axes: [pitch, yaw, pitch]
      names: [a, b, c]
      servo:
        b: {max_accel: 2000 deg/s^2, stall_torque: 0.7 N m, stall_deflection: 5 deg, damping: 0.4 N m s/rad,
           pulse: [600 us, 2400 us]}
        3: {range: [-60deg, 80deg], torque_margin: 0.55}
    servo:
      range: [-90deg, 90deg]
      pulse: [500 us, 2500 us]
      max_speed: 300 deg/s
      stall_torque: 1.1 N m
      stall_deflection: 2 deg
      torque_margin: 0.75
    controller:
      protocol: maestro
      baud: 57600
      rate: 40 Hz
      channels: [5, 3, 9]
      model: mini12
      device: 7
      crc: true
      end: home
      torque_after: "off"
      options: {pins: [9, 10, 11], note: {nested: [1, 2.5, "x"]}}
    calibration:
      offset: [1deg, -2deg, 0.5deg]
      sign: [1, -1, 1]
    home: [0, 5deg, -3deg]
    """


def test_a_profile_with_every_field_set_round_trips(tmp_path):
    profile = load_profile(write(tmp_path, "full.yaml", FULL_PROFILE))
    assert len({j.servo for j in profile.joints}) == 3  # the joints really differ
    _same(_reloaded(profile), profile)


def _perturbed(value):
    """Another valid value of the same type (a few per cent away, or the other choice)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return value * 0.97 if value else 0.01
    if isinstance(value, tuple) and value and isinstance(value[0], float):
        return tuple(v * 0.97 if v else 0.01 for v in value)
    if isinstance(value, tuple) and value and isinstance(value[0], int):
        return tuple(v + 1 for v in value)
    return None


def _variants(obj, path=""):
    """(path, copy of obj with one field perturbed) for every numeric field in obj's dataclass tree."""
    for f in fields(obj):
        value = getattr(obj, f.name)
        if is_dataclass(value):
            for sub, changed in _variants(value, f"{path}{f.name}."):
                yield sub, replace(obj, **{f.name: changed})
            continue
        new = _perturbed(value)
        if new is not None:
            yield f"{path}{f.name}", replace(obj, **{f.name: new})


def test_every_numeric_field_of_the_robot_survives_the_round_trip_and_moves_the_hash(tmp_path):
    # a field added to the model and forgotten by the document fails here (a built-in whose value is
    # the default would not show it)
    profile = load_profile(write(tmp_path, "full.yaml", FULL_PROFILE))
    bus = load_profile("dynamixel-x-snake")
    cases = []
    j = profile.joints[1]
    for path, servo in _variants(j.servo):
        if path in ("range", "pulse"):
            continue  # scaled as a pair below (both ends must stay ordered)
        cases.append((f"servo.{path}", replace(j, servo=servo)))
    cases.append(("servo.range", replace(j, servo=replace(j.servo, range=(-1.2, 1.3)))))
    cases.append(("servo.pulse", replace(j, servo=replace(j.servo, pulse=(700.0, 2300.0)))))
    cases += [(f"joint.{p}", joint) for p, joint in _variants(j) if not p.startswith("servo.") and p != "sign"]
    cases.append(("joint.sign", replace(j, sign=1)))
    base_hash = profile_hash(profile)
    seen = set()
    for path, joint in cases:
        changed = replace(profile, joints=(profile.joints[0], joint, profile.joints[2]))
        _same(_reloaded(changed), changed)
        assert profile_hash(changed) != base_hash, path
        seen.add(path.split(".")[-1])
    for path, link in _variants(profile.links[1]):
        changed = replace(profile, links=(profile.links[0], link, *profile.links[2:]))
        _same(_reloaded(changed), changed)
        assert profile_hash(changed) != base_hash, path
        seen.add(path)
    for path, controller in _variants(profile.controller):
        changed = replace(profile, controller=controller)
        _same(_reloaded(changed), changed)
        assert profile_hash(changed) != base_hash, path
        seen.add(path)
    ticks = bus.joints[0].servo.ticks
    for path, t in _variants(ticks):
        if path in ("max", "centre"):
            t = replace(ticks, **{path: getattr(ticks, path) - 1})
        servo = replace(bus.joints[0].servo, ticks=t)
        changed = replace(bus, joints=(replace(bus.joints[0], servo=servo), *bus.joints[1:]))
        _same(_reloaded(changed), changed)
        assert profile_hash(changed) != profile_hash(bus), path
        seen.add(f"ticks.{path}")
    wanted = {f.name for f in fields(Servo)} | {f.name for f in fields(Link) if f.name != "name"} | \
             {f"ticks.{f.name}" for f in fields(Ticks)} | {"offset", "sign", "home"} | \
             {f.name for f in fields(Controller) if f.name in ("baud", "rate", "device", "crc", "channels")}
    assert wanted <= seen | {"ticks"}, wanted - seen
    assert {f.name for f in fields(Joint)} == {"name", "axis", "servo", "offset", "sign", "home"}


def test_the_hash_is_the_robot_not_the_file(tmp_path):
    text = SPATIAL.read_text()
    same = write(tmp_path, "copy.yaml", "# my copy\n" + text.replace("0.1 kg", "100 g"))
    assert profile_hash(load_profile(same)) == profile_hash(load_profile("chen2007-spatial"))
    other = write(tmp_path, "other.yaml", text.replace("offset: [0deg, 0deg", "offset: [1deg, 0deg"))
    assert load_profile(other).joints[0].offset == pytest.approx(math.radians(1))
    assert profile_hash(load_profile(other)) != profile_hash(load_profile("chen2007-spatial"))


# -- the CLI: the sequence's robot is the one it was compiled for ----------------------------------


def _weak_robot(tmp_path):
    text = SPATIAL.read_text().replace("profile: chen2007-spatial", "profile: my-robot")
    lines = [("  stall_torque: 0.05 N m" if line.startswith("  stall_torque:") else line) for line in text.splitlines()]
    return write(tmp_path, "my-robot.yaml", "\n".join(lines) + "\n")


def _compile(tmp_path, *args, name="my.json"):
    out = tmp_path / name
    code, _, err = run_cli(["compile", *args, "-o", str(out)])
    assert code == 0, err
    return out


def test_a_json_compiled_for_a_weak_robot_fails_its_check(tmp_path):
    seq = _compile(tmp_path, "flapping", "--profile", str(_weak_robot(tmp_path)), "--force")
    doc = json.loads(seq.read_text())
    assert doc["robot"]["document"]["profile"] == "my-robot"
    code, out, err = run_cli(["check", str(seq), "--json"])
    assert code == 1, err
    report = json.loads(out)
    assert report["settings"]["profile"] == "my-robot"
    assert any(f["code"] == "torque" and f["severity"] == "error" for f in report["findings"])


def test_an_explicit_profile_wins_with_a_warning_naming_both(tmp_path):
    seq = _compile(tmp_path, "flapping", "--profile", str(_weak_robot(tmp_path)), "--force")
    code, out, err = run_cli(["check", str(seq), "--profile", "chen2007-spatial", "--json"])
    assert code == 0, err
    assert json.loads(out)["settings"]["profile"] == "chen2007-spatial"
    assert "warning" in err and "chen2007-spatial" in err and "my-robot" in err
    # the same robot given explicitly is no mismatch
    same = _compile(tmp_path, "flapping", name="same.json")
    code, _, err = run_cli(["check", str(same), "--profile", str(SPATIAL)])
    assert code == 0 and "warning" not in err


def test_stream_refuses_another_robot_unless_forced(tmp_path):
    seq = _compile(tmp_path, "flapping")  # for chen2007-spatial
    recal = write(tmp_path, "recal.yaml", SPATIAL.read_text().replace("profile: chen2007-spatial",
                                                                      "profile: recalibrated")
                  .replace("sign: [1, 1", "sign: [-1, 1"))
    code, out, err = run_cli(["stream", str(seq), "--dry-run", "--profile", str(recal)])
    assert code == 2, err
    assert "not streamed" in err and "recalibrated" in err and "chen2007-spatial" in err and "--force" in err
    code, out, err = run_cli(["stream", str(seq), "--dry-run", "--profile", str(recal), "--force", "--json"])
    assert code == 0, err
    assert json.loads(out)["outcome"] == "completed" and "FORCED" not in out
    code, _, err = run_cli(["stream", str(seq), "--dry-run", "--json"])  # its own robot
    assert code == 0, err


def test_a_csv_needs_a_profile(tmp_path):
    seq = _compile(tmp_path, "flapping", name="flap.csv")
    code, _, err = run_cli(["check", str(seq)])
    assert code == 2 and "--profile" in err and "Traceback" not in err
    code, _, err = run_cli(["stream", str(seq), "--dry-run"])
    assert code == 2 and "--profile" in err
    code, _, err = run_cli(["check", str(seq), "--profile", "chen2007-spatial"])
    assert code == 0, err


def test_csv_columns_in_another_order_are_refused(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("time_s,j2_rad,j1_rad,j3_rad,j4_rad,j5_rad,j6_rad,j7_rad,j8_rad\n"
                    + "".join(f"{k / 30},0,0,0,0,0,0,0,0\n" for k in range(10)))
    code, _, err = run_cli(["check", str(path), "--profile", "chen2007-spatial"])
    assert code == 2 and "order" in err


def _old_file(seq, **profile):
    """The file as gaitc wrote it before sequences embedded their robot."""
    doc = json.loads(seq.read_text())
    del doc["robot"]
    doc["profile"].update(profile)
    seq.write_text(json.dumps(doc))
    return seq


def test_old_json_without_robot_uses_the_builtin_it_names_only_when_its_hash_matches(tmp_path):
    seq = _old_file(_compile(tmp_path, "flapping"))
    code, out, err = run_cli(["check", str(seq), "--json"])
    assert code == 0, err
    assert json.loads(out)["settings"]["profile"] == "chen2007-spatial"
    stale = _old_file(_compile(tmp_path, "flapping", name="stale.json"), hash="0123456789ab")
    code, _, err = run_cli(["check", str(stale)])
    assert code == 2 and "--profile" in err and "0123456789ab" in err
    custom = _old_file(_compile(tmp_path, "flapping", "--profile", str(_weak_robot(tmp_path)), "--force",
                                name="custom.json"))
    code, _, err = run_cli(["check", str(custom)])
    assert code == 2 and "--profile" in err and "my-robot" in err and "not a built-in" in err
    code, _, err = run_cli(["check", str(custom), "--profile", str(_weak_robot(tmp_path))])
    assert code == 1, err
    code, _, err = run_cli(["stream", str(custom), "--dry-run", "--profile", "chen2007-spatial"])
    assert code == 2 and "not streamed" in err


def test_an_edited_embedded_profile_is_checked_like_a_file(tmp_path):
    seq = _compile(tmp_path, "flapping")
    doc = json.loads(seq.read_text())
    doc["robot"]["document"]["servo"]["stall_torque"] = -1
    doc["robot"]["document"]["servo"]["stall_torqe"] = 1
    seq.write_text(json.dumps(doc))
    code, _, err = run_cli(["check", str(seq)])
    assert code == 2, err
    assert "robot.document.servo.stall_torque: must be greater than zero" in err
    assert "robot.document.servo.stall_torqe: unknown key 'stall_torqe'" in err and "did you mean" in err
    doc["robot"]["document"]["servo"] = {**doc["robot"]["document"]["servo"], "stall_torque": 0.05}
    del doc["robot"]["document"]["servo"]["stall_torqe"]
    seq.write_text(json.dumps(doc))
    code, _, err = run_cli(["check", str(seq)])
    assert code == 1 and "was edited after compiling" in err


# -- the compiled JSON stands in for its gait exactly ----------------------------------------------


@pytest.mark.parametrize("gait, profile", [("curved-rolling", None), ("carpet-wave", None), ("bar-crossing", None),
                                           ("flapping", "dynamixel-x-snake")])
def test_checking_the_json_gives_the_findings_of_checking_the_gait(tmp_path, gait, profile):
    from gaitc.gait.compiler import compile_gait
    from gaitc.targets import get_target

    extra = ["--profile", profile] if profile else []
    traj, prof = compile_gait(gait, profile)
    seq = tmp_path / "seq.json"  # the compiled JSON as written, before any --force clamping
    seq.write_bytes(get_target("json").render(traj, prof))
    code_yaml, out_yaml, _ = run_cli(["check", gait, *extra, "--json"])
    code_json, out_json, err = run_cli(["check", str(seq), "--json"])
    assert code_json == code_yaml, err
    a, b = json.loads(out_yaml), json.loads(out_json)
    sources_yaml, sources_json = a["settings"].pop("sources"), b["settings"].pop("sources")
    assert a["findings"] == b["findings"] and a["settings"] == b["settings"]
    assert sources_json["profile"] == sources_json["rate"] == "sequence file"  # where they come from differs
    assert sources_yaml["profile"] == ("option" if profile else "gait file")
    if gait == "curved-rolling":  # a documented counter-example stays one
        assert any(f["code"] == "counter-example" for f in b["findings"])


@pytest.mark.parametrize("gait, profile, target", [("flapping", None, "mini-ssc"),
                                                    ("flapping", "dynamixel-x-snake", "dynamixel2"),
                                                    ("linear-rolling", None, "maestro")])
def test_json_then_wire_gives_the_bytes_of_the_gait(tmp_path, gait, profile, target):
    extra = ["--profile", profile] if profile else []
    seq = _compile(tmp_path, gait, *extra)
    direct = _compile(tmp_path, gait, *extra, "--target", target, name="direct.bin")
    via = _compile(tmp_path, str(seq), "--target", target, name="via.bin")
    assert via.read_bytes() == direct.read_bytes() and via.stat().st_size > 0


# -- hostile and hand-made trajectory files: exit 2 with the key path ------------------------------


def _flapping_doc(tmp_path):
    return json.loads(_compile(tmp_path, "flapping", name="base.json").read_text())


def _edit(doc, path, value):
    out = json.loads(json.dumps(doc))
    node = out
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


_DELETE = object()
BAD_JSON = [
    (("time",), 5, "time: expected a list of numbers, got 5"),
    (("time",), None, "time: expected a list of numbers, got null"),
    (("time",), [[0.0]], "time[0]: expected a number of seconds, got a list"),
    (("gait",), "flapping", "gait: expected a mapping of keys"),
    (("gait", "name"), 5, "gait.name: expected a word or text"),
    (("profile",), ["chen2007-spatial"], "profile: expected a mapping of keys, got a list"),
    (("environment",), 0.3, "environment: expected a mapping of keys"),
    (("environment", "friction"), 1e308, "environment.friction: must be between 0 and 5"),
    (("environment", "slope"), 1.5, "environment.slope: must be at most 60"),
    (("environment", "frction"), 0.3, "environment.frction: unknown key 'frction' (did you mean 'friction'?)"),
    (("enviroment",), {"friction": 0.3}, "enviroment: unknown key 'enviroment' (did you mean 'environment'?)"),
    (("angles", 12, 3), "x", 'angles[12][3]: expected a number of radians, got "x"'),
    (("angles", 12, 3), True, "angles[12][3]: expected a number of radians, got true"),
    (("angles", 4), [0.0], "angles[4]: expected 8 radians (one per joint), got 1 values"),
    (("angles",), {}, "angles: expected 601 lists"),
    (("joints", 2, "axis"), "roll", 'joints[2].axis: expected "pitch" or "yaw", got "roll"'),
    (("rate",), "30 Hz", "rate: expected a finite number"),
    (("rate",), _DELETE, "rate: missing required key 'rate'"),
    (("robot",), 1, "robot: expected a mapping of keys, got 1"),
    (("robot", "document"), _DELETE, "robot: missing required key 'document'"),
    (("robot", "document", "links"), 7, "robot.document.links: expected a mapping of keys"),
    (("check",), 1, "check: expected the check summary"),
]


@pytest.mark.parametrize("path, value, message", BAD_JSON, ids=lambda v: str(v)[:30])
def test_a_bad_trajectory_json_names_the_key(tmp_path, path, value, message):
    seq = tmp_path / "my.json"
    seq.write_text(json.dumps(_edit(_flapping_doc(tmp_path), path, value)))
    code, out, err = run_cli(["check", str(seq)])
    assert code == 2, err
    assert f"{seq}: {message}" in err
    assert "Traceback" not in out + err


@pytest.mark.parametrize("text, message", [
    ('{"format": "gaitc-trajectory/1", "rate": NaN}', "my.json:1:42: NaN is not a finite number"),
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ('{"format": "gaitc-trajectory/1", "rate": ' + "9" * 5000 + "}", "my.json:1:42: a number with 5000 digits"),
    ('{"format": 7}', 'my.json: format: expected a JSON object with "format": "gaitc-trajectory/1", got 7'),
    ('{"format": "gaitc-trajectory/1", "rate": 30, "angles": [[1e400]]}', "1e400 is not a finite number"),
    ("\xff\xfe", "not UTF-8 text"),
])
def test_malformed_json_is_bad_input(tmp_path, text, message):
    seq = tmp_path / "my.json"
    seq.write_bytes(text.encode("latin-1"))
    code, out, err = run_cli(["check", str(seq), "--profile", "chen2007-spatial"])
    assert code == 2 and message in err and "Traceback" not in out + err


@pytest.mark.parametrize("body, message", [
    ("0,0\n0.1,nope\n", "s.csv:3:5: j1_rad: expected a number of radians, got 'nope'"),
    ("0,0\n0.1,inf\n", "s.csv:3:5: j1_rad: expected a number of radians, got 'inf'"),
    ("0,0\nnan,0\n", "s.csv:3:1: time_s: expected a number of seconds, got 'nan'"),
    ("0,0\n0.1,0\n0.05,0\n", "s.csv:4:1: time_s: time must increase strictly"),
    ("0,0\n0.1,0,0\n", "s.csv:3:1: expected 2 values"),
    ("0,0\n", "needs at least two samples"),
    ("0,0\n0.1," + "1" * 200_000 + "\n", "s.csv:3:1: not valid CSV: field larger than field limit"),
    ("0,0\n0.1,\x000\n", "s.csv:3:5: a NUL character"),
])
def test_a_bad_csv_names_line_column_and_joint(tmp_path, body, message):
    path = tmp_path / "s.csv"
    path.write_text("time_s,j1_rad\n" + body)
    profile = write(tmp_path, "one.yaml", SPATIAL.read_text())  # 8 joints: the CSV has 1, never reached
    code, out, err = run_cli(["check", str(path), "--profile", str(profile)])
    assert code == 2 and message in err and "Traceback" not in out + err


def test_a_fifo_or_folder_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    code, _, err = run_cli(["check", str(fifo)])
    assert code == 2 and "not a regular file" in err
    folder = tmp_path / "dir.csv"
    folder.mkdir()
    code, _, err = run_cli(["check", str(folder), "--profile", "chen2007-spatial"])
    assert code == 2 and "Traceback" not in err


def test_reading_back_gives_the_compiled_trajectory(tmp_path):
    from gaitc.files.sequence_io import open_sequence
    from gaitc.gait.compiler import compile_gait

    traj, profile = compile_gait("sim16-wave")
    seq = _compile(tmp_path, "sim16-wave")
    loaded = open_sequence(seq)
    assert np.array_equal(loaded.trajectory.angles, traj.angles)
    assert np.array_equal(loaded.trajectory.time, traj.time)
    assert loaded.trajectory.meta["environment"] == traj.meta["environment"]
    assert loaded.trajectory.provenance == traj.provenance
    _same(loaded.profile, profile)
    assert loaded.mismatch is None and loaded.notes == ()


def test_the_channels_are_the_controllers_field_and_no_option(tmp_path):
    text = SPATIAL.read_text().replace("channels: [0, 1, 2, 3, 4, 5, 6, 7]", "channels: [7, 3, 5, 1, 0, 2, 4, 6]")
    profile = load_profile(write(tmp_path, "wired.yaml", text))
    assert profile.controller.channels == (7, 3, 5, 1, 0, 2, 4, 6)
    assert profile.controller.options == {}
    assert profile_document(profile)["controller"]["channels"] == [7, 3, 5, 1, 0, 2, 4, 6]
    with pytest.raises(ValueError, match="7 controller channels for 8 joints"):
        replace(profile, controller=replace(profile.controller, channels=(0, 1, 2, 3, 4, 5, 6)))

"""Property tests of the safety invariants over random valid gaits (issue 11, part 6).

Every kind, every built-in profile (and calibrated test robots), every target that fits the profile,
with and without ``--force``, through the real entry point (``gaitc.cli.main``) in-process:

- the exit code is 0, 1 or 2, and no traceback or "internal error" is printed;
- ``check --json`` parses and its verdict agrees with the exit code;
- nothing written is outside a servo's range: each target's output is decoded by the tests' own
  decoders (tests/test_targets_roundtrip.py) back to servo angles, which must lie in ``servo.range``;
- checking the compiled JSON gives the findings of checking the YAML;
- compile -> JSON -> compile to a wire target gives the bytes of compiling the YAML to it directly.

Deterministic (``derandomize``) and small: short gaits, a modest number of examples.
"""

from __future__ import annotations

import csv
import io
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st

from gaitc.cli import main
from gaitc.targets import TARGETS, get_target
from gaitc.types import Profile, Trajectory
from tests import strategies as gs
from tests.test_targets_roundtrip import (
    assert_round_trip,
    decode_arduino,
    decode_dxl1,
    decode_dxl2,
    decode_lx16a,
    decode_maestro,
    decode_mini_ssc,
    decode_ssc32,
    frames_by_channel,
    joint_limits,
    run_maestro_script,
    unit_line,
)

SETTINGS = settings(derandomize=True, deadline=None, database=None, max_examples=3,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
ANGLE_TOL = 1e-9  # rad: float noise of a gait that uses the full range
WIRE = tuple(name for name, t in TARGETS if t.kind == "wire")


# ----------------------------------------------------------------------------- running the CLI


class _Entry:
    """Adapter so CliRunner drives ``gaitc.cli.main`` (the error mapping), not the bare click group."""

    name = "gaitc"

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        main(list(args or []))


def gaitc(*args: str) -> tuple[int, bytes, str]:
    """(exit code, stdout bytes, stderr) of ``gaitc ARGS``; asserts the exit code and no traceback."""
    result = CliRunner().invoke(_Entry(), list(args), catch_exceptions=True)
    out, err = result.stdout_bytes, result.stderr
    code = result.exit_code
    text = out.decode("utf-8", "replace") + err
    note(f"gaitc {' '.join(args)} -> {code}\n{err.strip()[:2000]}")
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert code in (0, 1, 2), f"gaitc {' '.join(args)}: exit {code}\n{err}"
    assert "Traceback" not in text and "internal error" not in text, text
    return code, out, err


@pytest.fixture(scope="module")
def robots(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The folder holding the calibrated test robots' profile files."""
    folder = tmp_path_factory.mktemp("robots")
    for name, text in gs.CUSTOM_PROFILES.items():
        (folder / f"{name}.yaml").write_text(text)
    return str(folder)


def profile_args(case: gs.Case, robots: str) -> list[str]:
    if case.profile_mode != "option":
        return []
    return ["--profile", f"{robots}/{case.profile}.yaml" if case.custom else case.profile]


def write_gait(case: gs.Case, work: Path) -> str:
    path = work / "gait.yaml"
    path.write_text(yaml.safe_dump(case.doc, sort_keys=False))
    note(f"profile {case.profile} ({case.profile_mode}), target {case.target}, force {case.force}, "
         f"options {' '.join((*case.gait_options, *case.check_options))}\n"
         + path.read_text())
    return str(path)


def draw_case(data: st.DataObject, robots: str, profile: str, targets: tuple[str, ...] | None = None) -> gs.Case:
    case = data.draw(gs.cases(robots, profile, targets))
    event(f"target {case.target}")
    event("sequence" if "sequence" in case.doc else f"kind {case.doc['kind']}")
    return case


# ----------------------------------------------------------------------------- decoding outputs


def decode_csv(data: bytes, p: Profile) -> np.ndarray:
    rows = list(csv.reader(io.StringIO(data.decode("ascii"))))
    assert rows[0] == ["time_s", *(f"{j.name}_rad" for j in p.joints)]
    return np.array([[float(v) for v in row[1:]] for row in rows[1:]])


def decode_json(data: bytes, p: Profile) -> np.ndarray:
    doc = json.loads(data)
    assert doc["format"] == "gaitc-trajectory/1"
    assert [j["name"] for j in doc["joints"]] == [j.name for j in p.joints]
    return np.array(doc["angles"], dtype=float)


def decode_ros2(data: bytes, p: Profile) -> np.ndarray:
    doc = yaml.safe_load(data)
    assert doc["joint_names"] == [j.name for j in p.joints]
    return np.array([pt["positions"] for pt in doc["points"]], dtype=float)


def decode_script(data: bytes, p: Profile, traj: Trajectory) -> np.ndarray:
    timeline, _, _ = run_maestro_script(data.decode("ascii"))
    return frames_by_channel(p, [timeline[t] for t in sorted(timeline)])


def _period(traj: Trajectory) -> int:
    return math.floor(1000 / traj.rate + 0.5)


# target -> decoder (bytes, profile, trajectory) -> (T, J) values in the target's unit
DECODERS = {
    "json": lambda d, p, t: decode_json(d, p),
    "csv": lambda d, p, t: decode_csv(d, p),
    "maestro": lambda d, p, t: decode_maestro(d, p, False),
    "pololu": lambda d, p, t: decode_maestro(d, p, True),
    "mini-ssc": lambda d, p, t: decode_mini_ssc(d, p),
    "ssc32": lambda d, p, t: decode_ssc32(d, p, _period(t)),
    "dynamixel2": lambda d, p, t: decode_dxl2(d, p),
    "dynamixel1": lambda d, p, t: decode_dxl1(d, p),
    "lx16a": lambda d, p, t: decode_lx16a(d, p, _period(t)),
    "maestro-script": decode_script,
    "arduino": decode_arduino,
    "ros2-trajectory": lambda d, p, t: decode_ros2(d, p),
}


def servo_angles(values: np.ndarray, p: Profile, unit: str) -> np.ndarray:
    """(T, J) servo angles rad of decoded values: joint angles through the calibration, or units
    through the straight line of each servo's range (formulas of the protocol notes)."""
    if unit == "rad":
        return values * np.array([j.sign for j in p.joints]) + np.array([j.offset for j in p.joints])
    out = np.empty(values.shape)
    for k, (a0, a1, u0, u1) in enumerate(unit_line(p, unit)):
        out[:, k] = a0 + (values[:, k] - u0) * (a1 - a0) / (u1 - u0)
    return out


def assert_within_range(values: np.ndarray, p: Profile, unit: str) -> None:
    a = servo_angles(values.astype(float), p, unit)
    lo = np.array([j.servo.range[0] for j in p.joints])
    hi = np.array([j.servo.range[1] for j in p.joints])
    bad = (a < lo - ANGLE_TOL) | (a > hi + ANGLE_TOL) | ~np.isfinite(a)
    if bad.any():
        t, k = np.argwhere(bad)[0]
        raise AssertionError(f"frame {t}, joint {p.joints[k].name}: servo angle {math.degrees(a[t, k]):.4f} deg "
                             f"outside [{math.degrees(lo[k]):.4f}, {math.degrees(hi[k]):.4f}] deg "
                             f"({int(bad.sum())} value(s) out of range)")
    if unit == "ticks":
        ticks_lo = np.array([j.servo.ticks.min for j in p.joints])  # type: ignore[union-attr]
        ticks_hi = np.array([j.servo.ticks.max for j in p.joints])  # type: ignore[union-attr]
        assert ((values >= ticks_lo) & (values <= ticks_hi)).all()


def test_every_target_has_a_decoder():
    assert set(DECODERS) == {name for name, _ in TARGETS}
    assert set(gs.TICK_LIMITS) == {name for name, t in TARGETS if t.unit == "ticks"}


def test_the_cases_cover_every_kind_profile_and_target():
    from gaitc.kinds import KINDS

    folder = tempfile.mkdtemp()
    try:
        for name, text in gs.CUSTOM_PROFILES.items():
            Path(folder, f"{name}.yaml").write_text(text)
        profiles = [*gs.builtin_profiles(), *gs.CUSTOM_PROFILES]
        kinds = {k for p in profiles for k in gs.kinds_for(gs.profile_of(p, folder))}
        targets = {t for p in profiles for t in gs.targets_for(gs.profile_of(p, folder))}
    finally:
        import shutil

        shutil.rmtree(folder)
    assert kinds == {name for name, _ in KINDS}
    assert targets == {name for name, _ in TARGETS}


# ----------------------------------------------------------------------------- the properties


@pytest.mark.parametrize("profile", gs.profile_names())
@SETTINGS
@given(data=st.data())
def test_check_exits_0_1_2_and_its_json_agrees(robots, profile, data):
    case = draw_case(data, robots, profile)
    with tempfile.TemporaryDirectory() as work:
        gait = write_gait(case, Path(work))
        args = ["check", gait, *profile_args(case, robots), *case.gait_options, *case.check_options]
        if data.draw(st.booleans(), "--target"):
            args += ["--target", case.target]
        code, out, _ = gaitc(*args, "--json")
        event(f"check exit {code}")
        assert code != 2, "a valid gait on a profile and target that fit it was refused as bad input"
        report = json.loads(out)
        assert report["ok"] is (code == 0)
        errors = [f for f in report["findings"] if f["severity"] == "error"]
        assert bool(errors) is (code == 1), errors
        if data.draw(st.integers(0, 3), "human output too") == 0:
            human, _, _ = gaitc(*args)
            assert human == code


@pytest.mark.parametrize("profile", gs.profile_names())
@SETTINGS
@given(data=st.data())
def test_nothing_written_is_outside_a_servo_range(robots, profile, data):
    case = draw_case(data, robots, profile)
    with tempfile.TemporaryDirectory() as work:
        gait = write_gait(case, Path(work))
        out = Path(work) / "out.bin"
        force = ["--force"] if case.force else []
        opts = (*profile_args(case, robots), *case.gait_options, *case.check_options)
        code, _, _ = gaitc("compile", gait, *opts, "-t", case.target, "-o", str(out), *force)
        event(f"compile exit {code}{' (forced)' if case.force else ''}")
        if not case.force and code in (0, 1):  # compile refuses exactly what check --target refuses
            check_code, _, _ = gaitc("check", gait, *opts, "--target", case.target, "--json")
            assert check_code == code
        if code != 0:
            assert not out.exists(), "a refused compile wrote its output"
            assert not (case.force and code == 1), "--force refused a sequence of a target that fits the profile"
            return
        traj, prof = compile_in_process(case, gait, robots, case.gait_options)
        tgt = get_target(case.target)
        values = DECODERS[case.target](out.read_bytes(), prof, traj)
        assert_within_range(values, prof, tgt.unit)
        # and what was written is what was asked, clamped to the range (only with --force)
        lo, hi = joint_limits(prof)
        wanted = np.clip(traj.angles, lo, hi)
        assert case.force or np.allclose(wanted, traj.angles, rtol=0, atol=ANGLE_TOL)
        # a script may go home after the sequence (controller.end: home): those frames come last
        assert len(values) == traj.samples or (case.target == "maestro-script" and len(values) > traj.samples)
        if tgt.unit == "rad":
            assert np.allclose(values, wanted, rtol=0, atol=1e-9)
        else:
            assert_round_trip(values[:traj.samples], prof, tgt.unit, wanted)


def compile_in_process(case: gs.Case, gait: str, robots: str, options: tuple[str, ...]
                       ) -> tuple[Trajectory, Profile]:
    """The trajectory the CLI compiled (its times and rate, to decode timed outputs)."""
    from gaitc.gait.compiler import compile_gait

    kwargs: dict = {"overrides": {}}
    for flag, value in zip(options[::2], options[1::2], strict=True):
        if flag == "--rate":
            kwargs["rate"] = float(value.removesuffix("Hz"))
        elif flag == "--duration":
            kwargs["duration"] = float(value.removesuffix("s"))
        elif flag == "--set":
            key, _, raw = value.partition("=")
            kwargs["overrides"][key] = yaml.safe_load(raw)  # as the CLI reads a --set value
        elif flag == "--friction":
            kwargs["overrides"]["friction"] = float(value)
    spec = f"{robots}/{case.profile}.yaml" if case.custom else (
        case.profile if case.profile_mode == "option" else None)
    traj, prof = compile_gait(gait, spec, **kwargs)
    assert prof.name == case.profile
    return traj, prof


def _finding_key(f: dict) -> tuple:
    return (f["code"], f["severity"], f["joint"], tuple(f["links"] or ()))


def assert_same_findings(a: list[dict], b: list[dict]) -> None:
    assert sorted(map(_finding_key, a)) == sorted(map(_finding_key, b))
    for fa, fb in zip(sorted(a, key=_finding_key), sorted(b, key=_finding_key), strict=True):
        for key in ("value", "limit", "time"):
            if fa[key] is None or fb[key] is None:
                assert fa[key] == fb[key], (key, fa, fb)
            else:
                assert math.isclose(fa[key], fb[key], rel_tol=1e-6, abs_tol=1e-9), (key, fa, fb)


@pytest.mark.parametrize("profile", gs.profile_names())
@SETTINGS
@given(data=st.data())
def test_checking_the_compiled_json_gives_the_findings_of_the_yaml(robots, profile, data):
    case = draw_case(data, robots, profile)
    with tempfile.TemporaryDirectory() as work:
        gait = write_gait(case, Path(work))
        seq = str(Path(work) / "seq.json")
        opts = (*profile_args(case, robots), *case.gait_options, *case.check_options)
        code, _, _ = gaitc("compile", gait, *opts, "-o", seq, "--force")
        assert code == 0
        yaml_code, yaml_out, _ = gaitc("check", gait, *opts, "--json")
        report = json.loads(yaml_out)
        if any(f["code"] == "angle-range" and f["severity"] == "error" for f in report["findings"]):
            event("angles clamped by --force: findings differ")
            return
        # the sequence carries its robot: no --profile
        json_code, json_out, _ = gaitc("check", seq, *case.check_options, "--json")
        assert json_code == yaml_code
        assert_same_findings(json.loads(json_out)["findings"], report["findings"])


@pytest.mark.parametrize("profile", gs.profile_names())
@SETTINGS
@given(data=st.data())
def test_compiling_the_compiled_json_gives_the_bytes_of_the_yaml(robots, profile, data):
    case = draw_case(data, robots, profile, WIRE)
    with tempfile.TemporaryDirectory() as work:
        gait = write_gait(case, Path(work))
        seq, direct, via = (str(Path(work) / n) for n in ("seq.json", "direct.bin", "via.bin"))
        force = ["--force"] if case.force else []
        opts = (*profile_args(case, robots), *case.gait_options, *case.check_options)
        code, _, _ = gaitc("compile", gait, *opts, "-o", seq, *force)
        if code != 0:
            return
        direct_code, _, _ = gaitc("compile", gait, *opts, "-t", case.target, "-o", direct, *force)
        via_code, _, _ = gaitc("compile", seq, *case.check_options, "-t", case.target, "-o", via, *force)
        event(f"wire exit {direct_code}")
        assert via_code == direct_code
        if direct_code == 0:
            assert Path(via).read_bytes() == Path(direct).read_bytes()


class _FakeTime:
    """A clock that sleeping moves on: the stream's frames go out at once, in deadline order."""

    def __init__(self) -> None:
        self.now = 0.0

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += max(seconds, 0.0)


@pytest.mark.parametrize("profile", gs.profile_names())
@SETTINGS
@given(data=st.data())
def test_nothing_sent_is_outside_a_servo_range(robots, profile, data):
    """``stream --dry-run`` with the line recorded: approach, sequence, joins and the way home."""
    from gaitc.stream import schedule, session, transport

    case = draw_case(data, robots, profile, WIRE)
    loops = data.draw(st.integers(1, 2), "--loop")
    sent: list[bytes] = []

    class Recorder(transport.NullTransport):
        def write(self, data: bytes) -> None:
            sent.append(bytes(data))
            super().write(data)

    def scheduler(rate: float, **kw: object) -> schedule.Scheduler:
        ft = _FakeTime()
        return schedule.Scheduler(rate, **{**kw, "clock": ft.clock, "sleep": ft.sleep, "spin": 0.0})

    with tempfile.TemporaryDirectory() as work, pytest.MonkeyPatch.context() as mp:
        mp.setattr(transport, "NullTransport", Recorder)
        mp.setattr(session, "Scheduler", scheduler)
        gait = write_gait(case, Path(work))
        force = ["--force"] if case.force else []
        code, out, _ = gaitc("stream", gait, *profile_args(case, robots), *case.stream_options(), "--dry-run",
                             "--protocol", case.target,
                             "--loop", str(loops), "--json", *force)
        event(f"stream exit {code}{' (forced)' if case.force else ''}")
        if code != 0:
            assert not sent, "a refused stream sent bytes"
            assert not (case.force and code == 1 and b"check-failed" in out), "--force did not stream"
            return
        summary = json.loads(out)
        traj, prof = compile_in_process(case, gait, robots, case.stream_options())
        prof = session.stream_profile(prof, protocol=case.target, rate=traj.rate)
        tgt = get_target(case.target)
        values = DECODERS[case.target](b"".join(sent), prof, traj)
        assert len(values) == summary["frames_sent"] >= loops * traj.samples
        assert_within_range(values, prof, tgt.unit)

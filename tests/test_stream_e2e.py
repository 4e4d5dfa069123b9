"""End to end: `gaitc stream` (a real process) into `gaitc emulate` (another) over a real pty.

For every wire protocol the emulator's record must equal the sequence after calibration and
rounding, computed here from the profile with the documented formulas (not with gaitc's encoders),
behind a slow approach move that never exceeds a servo's max_speed. Then the faults: the port
vanishing, Ctrl-C, an error report, a write timeout, a missing or forbidden port. None may leave a
traceback, a half-written record, or a target outside a servo's range.

Sequences are short (about a second) and rates high, so the file runs in well under a minute.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from gaitc.emulate.record import read_record
from gaitc.files.profile import load_profile
from tests.helpers import FakeClock, ThreadEmulator, bus_snake_yaml

pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs pseudo-terminals")

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
ENV.pop("GAITC_DEBUG", None)

# --------------------------------------------------------------------------------------------------
# independent truth: the unit of each protocol from the profile, by the formulas of DESIGN section 3


def expected_units(angles: np.ndarray, profile, unit: str) -> np.ndarray:
    """angles (T, J) rad -> (T, J) ints: servo = sign q + offset, a straight line from range onto the
    unit's ends, rounded to nearest (ties away from zero)."""
    out = np.zeros(angles.shape, dtype=np.int64)
    for j, joint in enumerate(profile.joints):
        s = joint.servo
        servo = joint.sign * angles[:, j] + joint.offset
        f = (servo - s.range[0]) / (s.range[1] - s.range[0])
        if unit in ("qus", "us"):
            k = 4.0 if unit == "qus" else 1.0
            value = k * s.pulse[0] + f * k * (s.pulse[1] - s.pulse[0])
        elif unit == "ssc":
            value = 254.0 * f
        else:
            value = s.ticks.centre + servo * s.ticks.per_turn / (2 * math.pi)
        out[:, j] = np.sign(value) * np.floor(np.abs(value) + 0.5)
    return out


def max_step_units(profile, unit: str, rate: float) -> np.ndarray:
    """(J,) the most a target may change from one frame to the next at max_speed, in units."""
    steps = []
    for joint in profile.joints:
        s = joint.servo
        span = (s.range[1] - s.range[0])
        if unit in ("qus", "us"):
            per_rad = (4.0 if unit == "qus" else 1.0) * abs(s.pulse[1] - s.pulse[0]) / span
        elif unit == "ssc":
            per_rad = 254.0 / span
        else:
            per_rad = s.ticks.per_turn / (2 * math.pi)
        steps.append(s.max_speed / rate * per_rad)
    return np.array(steps)


def write_sequence(path: Path, profile, rate: float, seconds: float, amplitude: float = 0.3,
                   bias: float = 0.3) -> np.ndarray:
    """A CSV sequence that starts away from home (so the approach move is needed) and at rest.

    Yaw joints bend and unbend (a different amount each); pitch joints stay almost straight (a
    distinct 0.1 deg step each), so the body lies flat and the torque check has nothing to object to.
    """
    t = np.arange(int(round(rate * seconds)) + 1) / rate
    J = len(profile.joints)
    yaw = np.array([j.axis == "yaw" for j in profile.joints])
    shape = (1 - np.cos(2 * math.pi * t / t[-1])) / 2
    wave = bias + amplitude * shape[:, None] * np.linspace(1.0, -0.6, J)[None, :]
    flat = 0.002 * (1 + np.arange(J))[None, :] * np.ones_like(wave)
    angles = np.where(yaw[None, :], wave, flat)
    lines = ["time_s," + ",".join(f"{j.name}_rad" for j in profile.joints)]
    lines += [f"{tt:.9f}," + ",".join(f"{a:.12f}" for a in row) for tt, row in zip(t, angles, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return angles


AX12_PROFILE = bus_snake_yaml("ax12-snake", "AX-12A servos on Protocol 1.0 (1024 ticks over 300 deg, centre 512)",
                              "{centre: 512, per_turn: 1228.8, min: 0, max: 1023}", "dynamixel1", 1000000)

HOME_PROFILE = """\
profile: spatial-home
description: the chapter robot, ending every stream at home
links:
  default: {length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm]}
  count: 9
  head: {name: head, length: 14 cm, mass: 0.2 kg, size: [14 cm, 3.3 cm, 5.5 cm]}
joints:
  axes: [pitch, yaw, pitch, yaw, pitch, yaw, pitch, yaw]
servo:
  range: [-90deg, 90deg]
  pulse: [500 us, 2500 us]
  max_speed: 300 deg/s
  stall_torque: 1.0 N m
  torque_margin: 0.8
controller:
  protocol: maestro
  baud: 115200
  rate: 50 Hz
  channels: [0, 1, 2, 3, 4, 5, 6, 7]
  model: mini12
  end: home
calibration:
  offset: [0deg, 2deg, -1deg, 0deg, 0deg, 0deg, 3deg, 0deg]
  sign: [1, -1, 1, 1, 1, 1, -1, 1]
home: [0, 0.1, 0, 0, 0, 0, 0, 0]
"""

# --------------------------------------------------------------------------------------------------
# processes


class Emulator:
    def __init__(self, tmp: Path, protocol: str, profile: str | None, *extra: str) -> None:
        self.record = tmp / f"record-{protocol}.csv"
        args = [sys.executable, "-m", "gaitc", "emulate", "--protocol", protocol, "--json",
                "--record", str(self.record), *extra]
        if profile:
            args += ["--profile", profile]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     env=ENV, cwd=tmp)
        line = self.proc.stdout.readline()
        assert line, self.proc.stderr.read()
        self.port = json.loads(line)["port"]
        self.summary: dict = {}

    def stop(self) -> dict:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        out, err = self.proc.communicate(timeout=20)
        assert self.proc.returncode == 0, err
        assert "Traceback" not in err
        self.summary = json.loads(out.strip().splitlines()[-1])
        return self.summary

    def rows(self) -> list[tuple[float, int, int, int]]:
        return read_record(self.record)


def run_stream(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gaitc", "stream", *args], capture_output=True, text=True,
                          env=ENV, timeout=timeout)


def start_stream(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "gaitc", "stream", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)


def interrupt_mid_stream(tmp_path: Path, profile, protocol: str, profile_arg: str, *extra: str):
    """(exit code, stderr, stopped emulator) of ``gaitc stream`` of a 20 s sequence sent SIGINT once
    frames have arrived (mid-stream for sure, however long a busy machine takes to start it)."""
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 50, 20.0)
    emu = ThreadEmulator(protocol, profile)
    try:
        proc = start_stream(str(seq), "--port", emu.port, "--profile", profile_arg, *extra)
        emu.wait_for(lambda: emu.controller.stats.frames >= 5 or proc.poll() is not None, "frames to arrive")
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=30)
    finally:
        emu.stop()
    return proc.returncode, err, emu


def per_channel(rows, channels: list[int]) -> np.ndarray:
    """Record rows -> (N, J) values, channel by channel in the profile's order."""
    cols = [[v for _, ch, v, _ in rows if ch == c] for c in channels]
    n = {len(c) for c in cols}
    assert len(n) == 1, f"channels got different numbers of targets: {[len(c) for c in cols]}"
    return np.array(cols).T


def no_temp_files(folder: Path) -> None:
    assert not [p for p in folder.iterdir() if p.name.endswith(".tmp")], list(folder.iterdir())


def assert_within_range(summary: dict) -> None:
    assert summary["out_of_range"] == 0, summary["out_of_range_examples"]
    assert summary["checksum_errors"] == 0 and summary["malformed"] == 0 and summary["protocol_errors"] == 0


# --------------------------------------------------------------------------------------------------
# each wire protocol, record == sequence

CASES = [
    # protocol, profile, baud, rate Hz, unit
    ("mini-ssc", "chen2007-spatial", 9600, 30, "ssc"),
    ("maestro", "chen2007-spatial", 115200, 100, "qus"),
    ("pololu", "chen2007-spatial", 115200, 100, "qus"),
    ("ssc32", "chen2007-spatial", 115200, 100, "us"),
    ("dynamixel2", "dynamixel-x-snake", 1000000, 200, "ticks"),
    ("dynamixel1", "AX12", 1000000, 200, "ticks"),
    ("maestro", "HOME", 115200, 100, "qus"),  # Mini Maestro (Set Multiple Targets), calibration, end home
]


def _profile_path(tmp_path: Path, profile_name: str) -> str:
    if profile_name == "AX12":
        (tmp_path / "ax12.yaml").write_text(AX12_PROFILE)
        return str(tmp_path / "ax12.yaml")
    if profile_name == "HOME":
        (tmp_path / "home.yaml").write_text(HOME_PROFILE)
        return str(tmp_path / "home.yaml")
    return profile_name


def stream_on_fake_clock(seq: Path, port: str, profile_name: str, protocol: str, baud: int,
                         force: bool = False) -> dict:
    """The stream command's own steps (load, plan, open the port, run) in this process, timed on a
    fake clock: every frame goes at its deadline, so what arrives must be the plan exactly, however
    busy the machine is. The bytes still cross a real pty into a real emulator process."""
    from gaitc.cli.common import load_input
    from gaitc.stream import session
    from gaitc.stream.transport import open_port

    traj, prof = load_input(str(seq), profile_name)
    plan = session.build_plan(traj, session.stream_profile(prof, protocol=protocol, baud=baud, rate=traj.rate),
                              force=force)
    fake = FakeClock()
    line = open_port(port, baud, write_timeout=30.0)  # a busy emulator may be slow to read: that is not a fault
    try:
        result = session.run_stream(plan, line, clock=fake.clock, sleep=fake.sleep)
    finally:
        line.close()
    assert result.outcome == "completed", result.message
    return result.summary


def check_record(got: np.ndarray, out: dict, angles: np.ndarray, profile, unit: str, rate: float) -> None:
    """The record against the plan, frame by frame, where ``out['skipped']`` lists the plan frames the
    scheduler skipped (none on the fake clock): the sequence after calibration and rounding, behind a
    slow approach from home that never exceeds max_speed, and home at the end where the profile says so."""
    skipped = set(out["skipped"])
    assert len(skipped) == out["skipped_frames"]  # every frame not sent is listed
    kept = [k for k in range(out["frames_planned"]) if k not in skipped]
    assert len(got) == len(kept) == out["frames_sent"]  # nothing lost, nothing extra, in order
    first = out["approach_frames"]
    assert first > 1
    want = expected_units(angles, profile, unit)
    rows = [i for i, k in enumerate(kept) if first <= k < first + len(angles)]
    np.testing.assert_array_equal(got[rows], want[[kept[i] - first for i in rows]])
    # the approach, from home: a step over g planned frames moves at most g frames' worth of max_speed
    home = expected_units(np.array([[j.home for j in profile.joints]]), profile, unit)[0]
    upto = [i for i, k in enumerate(kept) if k <= first]
    path = np.vstack([home, got[upto]])
    gaps = np.diff([-1] + [kept[i] for i in upto])[:, None]
    steps = np.abs(np.diff(path, axis=0))
    limit = max_step_units(profile, unit, rate)[None, :] * gaps + 1
    assert np.all(steps <= limit), (steps.max(axis=0), max_step_units(profile, unit, rate))
    if profile.controller.end == "home":
        np.testing.assert_array_equal(got[-1], home)  # the last frame is never skipped
        assert out["end_frames"] > 1


@pytest.mark.parametrize(("protocol", "profile_name", "baud", "rate", "unit"), CASES,
                         ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_stream_to_emulator_record_equals_sequence(tmp_path: Path, protocol: str, profile_name: str, baud: int,
                                                   rate: float, unit: str) -> None:
    profile_name = _profile_path(tmp_path, profile_name)
    profile = load_profile(profile_name)
    seq = tmp_path / "seq.csv"
    angles = write_sequence(seq, profile, rate, 1.0)
    emu = Emulator(tmp_path, protocol, profile_name)
    out = stream_on_fake_clock(seq, emu.port, profile_name, protocol, baud)
    summary = emu.stop()
    assert out["skipped"] == [] and out["late_frames"] == 0 and out["frames_sent"] == out["frames_planned"]
    assert_within_range(summary)
    channels = list(profile.controller.channels)
    check_record(per_channel(emu.rows(), channels), out, angles, profile, unit, rate)
    if protocol.startswith("dynamixel"):
        ids = [str(c) for c in channels]
        want_torque = protocol != "dynamixel1"  # the AX-12 test profile says torque_after: off
        assert all(summary["torque"][i] is want_torque for i in ids)
        assert summary["goal_while_torque_off"] == 0  # torque came on before the first goal
    no_temp_files(tmp_path)


def test_stream_end_to_end_on_the_real_clock(tmp_path: Path) -> None:
    """The one test of `gaitc stream` on the real clock, as a user runs it (200 Hz into the emulator).
    It asserts only what a busy machine still guarantees: the frames arrive in order, each one whole
    and equal to the plan, and a frame that was not sent is listed as skipped (late frames are
    counted, never asserted to be none)."""
    profile_name = _profile_path(tmp_path, "HOME")
    profile = load_profile(profile_name)
    seq = tmp_path / "seq.csv"
    angles = write_sequence(seq, profile, 200, 1.0)
    emu = Emulator(tmp_path, "maestro", profile_name)
    res = run_stream(str(seq), "--port", emu.port, "--profile", profile_name, "--json")
    summary = emu.stop()
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    out = json.loads(res.stdout)
    assert out["outcome"] == "completed" and out["rate_hz"] == 200
    assert out["frames_sent"] + out["skipped_frames"] == out["frames_planned"]
    assert 0 <= out["late_frames"] <= out["frames_sent"]
    assert_within_range(summary)
    check_record(per_channel(emu.rows(), list(profile.controller.channels)), out, angles, profile, "qus", 200)
    no_temp_files(tmp_path)


# --------------------------------------------------------------------------------------------------
# refusals before anything is sent


def test_rate_the_line_cannot_carry_is_refused_before_sending(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 50, 0.5)
    emu = Emulator(tmp_path, "mini-ssc", "chen2007-spatial")
    # Mini SSC, 8 servos, 9600 baud: 40 frames/s at most
    res = run_stream(str(seq), "--port", emu.port, "--profile", "chen2007-spatial")
    summary = emu.stop()
    assert res.returncode == 1
    assert "at most 40.00 frames/s" in res.stderr and "--rate 40" in res.stderr
    assert summary["bytes"] == 0


def test_a_failing_check_sends_nothing_and_force_stays_in_range(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 100, 0.6, amplitude=1.0, bias=0.8)  # yaw peaks at 1.8 rad > 90 deg
    refused = Emulator(tmp_path, "maestro", "chen2007-spatial")
    res = run_stream(str(seq), "--port", refused.port, "--profile", "chen2007-spatial", "--protocol", "maestro",
                     "--baud", "115200")
    assert res.returncode == 1, res.stderr
    assert "not streamed" in res.stderr
    assert refused.stop()["bytes"] == 0
    forced = run_stream(str(seq), "--dry-run", "--profile", "chen2007-spatial", "--protocol", "maestro", "--baud",
                        "115200", "--force", "--json")
    assert forced.returncode == 0, forced.stderr
    assert "--force" in forced.stderr and "FAILS THE CHECK" in forced.stderr
    assert json.loads(forced.stdout)["clamped_samples"] > 0
    # what a forced stream sends, frame by frame (fake clock: no frame skipped, the peak included)
    emu = Emulator(tmp_path, "maestro", "chen2007-spatial")
    out = stream_on_fake_clock(seq, emu.port, "chen2007-spatial", "maestro", 115200, force=True)
    summary = emu.stop()
    assert out["forced"] and out["clamped_samples"] > 0 and out["frames_sent"] == out["frames_planned"]
    assert_within_range(summary)
    values = np.array([v for _, _, v, _ in emu.rows()])
    assert values.max() == 10000  # clamped onto the range end (2500 us), never past it


# --------------------------------------------------------------------------------------------------
# faults


def test_controller_unplugged_mid_stream(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 100, 20.0)  # long: the stream cannot end before the emulator, however busy
    emu = Emulator(tmp_path, "maestro", "chen2007-spatial", "--fault", "close-after 40")
    res = run_stream(str(seq), "--port", emu.port, "--profile", "chen2007-spatial", "--protocol", "maestro",
                     "--baud", "115200")
    # the close fault ends the emulator by itself: wait for it, since a SIGTERM from stop() that lands
    # after its handlers are restored (while the interpreter shuts down) would kill it
    emu.proc.wait(timeout=20)
    summary = emu.stop()
    assert res.returncode == 3, res.stderr
    assert "Traceback" not in res.stderr
    assert "went away" in res.stderr
    assert "frames sent" in res.stderr
    sent = int(res.stderr.split("stream stopped:")[1].split(" of ")[0].rsplit(";", 1)[1].split()[0])
    assert 40 <= sent < 2000
    assert summary["frames"] == 40 and summary["stopped_by"].startswith("fault")
    assert_within_range(summary)
    no_temp_files(tmp_path)


@pytest.mark.parametrize("end", ["hold", "home"])
def test_ctrl_c_mid_stream_sends_the_stop_state(tmp_path: Path, end: str) -> None:
    if end == "hold":
        profile_name, protocol, extra = "chen2007-spatial", "maestro", ["--protocol", "maestro", "--baud", "115200"]
    else:
        (tmp_path / "home.yaml").write_text(HOME_PROFILE)
        profile_name, protocol, extra = str(tmp_path / "home.yaml"), "maestro", []
    profile = load_profile(profile_name)
    returncode, err, emu = interrupt_mid_stream(tmp_path, profile, protocol, profile_name, *extra)
    summary = emu.controller.summary()
    assert returncode == 130, err
    assert "Traceback" not in err
    found = re.search(r"interrupted \(SIGINT\); stop state sent \((holding the last pose|going home), "
                      r"(\d+) frame\(s\)\); (\d+) of (\d+) frames sent", err)
    assert found, err
    state, stop_frames, sent = found.group(1), int(found.group(2)), int(found.group(3))
    assert state == ("holding the last pose" if end == "hold" else "going home")
    assert_within_range(summary)
    got = per_channel(emu.rows(), list(profile.controller.channels))
    assert 5 <= sent < 1000 and len(got) == sent + stop_frames  # every frame arrived, whole
    unit_home = expected_units(np.array([[j.home for j in profile.joints]]), profile, "qus")[0]
    if end == "hold":
        assert stop_frames == 1
        np.testing.assert_array_equal(got[-1], got[sent - 1])  # the last pose, sent again
    else:
        np.testing.assert_array_equal(got[-1], unit_home)  # back home ...
        # ... slowly: the move runs at half of max_speed, so even with a skipped frame here and there
        # (a busy machine) no step reaches twice max_speed; a jump home would be many times more
        steps = np.abs(np.diff(got[sent - 1:], axis=0)).max(axis=0)
        assert np.all(steps <= 2 * max_step_units(profile, "qus", 50) + 1)
        assert stop_frames > 5
    no_temp_files(tmp_path)


@pytest.mark.parametrize(("protocol", "profile_name", "baud", "needle"), [
    ("maestro", "chen2007-spatial", 115200, "Maestro reports errors: serial signal error"),
    ("dynamixel2", "dynamixel-x-snake", 1000000, "reports: hardware alert"),
])
def test_controller_error_report_with_verify(tmp_path: Path, protocol: str, profile_name: str, baud: int,
                                             needle: str) -> None:
    profile = load_profile(profile_name)
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 100, 3.0)
    emu = Emulator(tmp_path, protocol, profile_name, "--fault", "error-after 30")
    res = run_stream(str(seq), "--port", emu.port, "--profile", profile_name, "--protocol", protocol,
                     "--baud", str(baud), "--verify", "--json")
    summary = emu.stop()
    assert res.returncode == 3, res.stderr
    out = json.loads(res.stdout)
    assert out["outcome"] == "controller" and needle in out["message"]
    assert 30 <= out["frames_sent"] < 200
    assert out["stop_frames_sent"] >= 1 and out["verify"]["queries"] >= 1
    assert_within_range(summary)


def test_write_timeout_when_the_controller_stalls(tmp_path: Path) -> None:
    profile = load_profile("dynamixel-x-snake")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 1000, 4.0)
    emu = Emulator(tmp_path, "dynamixel2", "dynamixel-x-snake", "--fault", "stall-after 20")
    res = run_stream(str(seq), "--port", emu.port, "--profile", "dynamixel-x-snake", "--write-timeout", "0.2",
                     "--json")
    summary = emu.stop()
    assert res.returncode == 3, res.stderr
    out = json.loads(res.stdout)
    assert out["outcome"] == "timeout" and "write timeout" in out["message"]
    assert 20 <= out["frames_sent"] < 4000
    assert "Traceback" not in res.stderr
    assert summary["frames"] >= 20
    assert_within_range(summary)


def test_port_that_does_not_exist(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 30, 0.5)
    res = run_stream(str(seq), "--port", "/dev/ttyGAITC-NO-SUCH-PORT", "--profile", "chen2007-spatial")
    assert res.returncode == 3
    assert "does not exist" in res.stderr and "gaitc ports" in res.stderr
    assert "Traceback" not in res.stderr


def test_port_that_is_not_permitted(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 30, 0.5)
    master, slave = os.openpty()
    path = os.ttyname(slave)
    try:
        if os.geteuid() != 0:
            os.chmod(path, 0)
            res = run_stream(str(seq), "--port", path, "--profile", "chen2007-spatial")
            code, err = res.returncode, res.stderr
        else:
            # root may open anything: load everything with a dry run, then drop to 'nobody' and open
            os.chmod(path, 0o600)
            shared = Path(tempfile.mkdtemp())
            shared.chmod(0o755)
            (shared / "seq.csv").write_text(seq.read_text())
            (shared / "seq.csv").chmod(0o644)
            seq = shared / "seq.csv"
            script = (
                "import os, sys, serial\n"
                "from gaitc.cli import main\n"
                "args = [sys.argv[1], '--port', sys.argv[2], '--profile', 'chen2007-spatial']\n"
                "try:\n    main(['stream', sys.argv[1], '--dry-run', '--profile', 'chen2007-spatial'])\n"
                "except SystemExit:\n    pass\n"
                "os.setgid(65534); os.setuid(65534)\n"
                "main(['stream', *args])\n"
            )
            res = subprocess.run([sys.executable, "-c", script, str(seq), path], capture_output=True, text=True,
                                 env=ENV, timeout=60)
            code, err = res.returncode, res.stderr
    finally:
        os.close(slave)
        os.close(master)
    assert code == 3, err
    assert "permission denied" in err
    assert "Traceback" not in err


def test_dry_run_opens_no_port(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 30, 0.5)
    res = run_stream(str(seq), "--dry-run", "--profile", "chen2007-spatial", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["dry_run"] and out["frames_sent"] + out["skipped_frames"] == out["frames_planned"]
    assert out["bytes"] == 24 * out["frames_sent"]  # Mini SSC: 3 bytes x 8 servos per frame


def test_verify_stops_when_the_controller_never_answers(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 100, 3.0)
    emu = Emulator(tmp_path, "maestro", "chen2007-spatial", "--fault", "silent")
    res = run_stream(str(seq), "--port", emu.port, "--profile", "chen2007-spatial", "--protocol", "maestro",
                     "--baud", "115200", "--verify",
                     "--json")
    summary = emu.stop()
    assert res.returncode == 3, res.stderr
    out = json.loads(res.stdout)
    assert out["outcome"] == "controller" and "did not answer Get Errors" in out["message"]
    assert out["frames_sent"] < 150  # stopped within about half a second, not at the end
    assert out["stop_frames_sent"] == 1
    assert_within_range(summary)


def test_unknown_protocol_is_bad_input(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 30, 0.5)
    res = run_stream(str(seq), "--dry-run", "--profile", "chen2007-spatial", "--protocol", "maestor")
    assert res.returncode == 2
    assert "did you mean 'maestro'" in res.stderr

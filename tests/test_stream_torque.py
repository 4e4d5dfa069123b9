"""``controller.torque_after``: what a stream sends to let the servos go, and when.

Byte vectors are worked out by hand here: LX-16A ``55 55 ID 04 1F P CHK`` with
``CHK = ~(ID + 4 + 0x1F + P) & 0xFF`` (shared/reference section 5; command 31 and its parameter from
maximkulkin/lewansoul-lx16a and ethanlipson/PyLX-16A, see docs/streaming.md), Maestro Set Target 0
``84 ch 00 00`` (section 1: 0 = pulses off), SSC-32 ``#<ch>P0`` in ASCII. In-process runs use a
recording transport; the end-to-end ones stream into ``gaitc emulate`` over a pty.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pytest

from gaitc.errors import ExitCode
from gaitc.files.profile import load_profile
from gaitc.stream import safety, session
from gaitc.stream.progress import Progress
from gaitc.stream.transport import NullTransport, TransportError
from tests.helpers import FakeClock, bus_snake_yaml, trajectory_of, with_controller
from tests.test_stream_e2e import (
    Emulator,
    assert_within_range,
    expected_units,
    interrupt_mid_stream,
    no_temp_files,
    per_channel,
    stream_on_fake_clock,
    write_sequence,
)


def lx_packet(ident: int, command: int, *params: int) -> bytes:
    """An LX-16A packet by the reference's rule (independent of gaitc.protocols.lx16a)."""
    length = len(params) + 3
    return bytes([0x55, 0x55, ident, length, command, *params, ~(ident + length + command + sum(params)) & 0xFF])


# by hand: ID 1: 1 + 4 + 31 + 0 = 36 = 0x24 -> ~ = 0xDB; ID 2: 37 = 0x25 -> 0xDA; ID 3: 0xD9; ID 4: 0xD8
UNLOAD = [bytes.fromhex(x) for x in ("55 55 01 04 1F 00 DB", "55 55 02 04 1F 00 DA", "55 55 03 04 1F 00 D9",
                                     "55 55 04 04 1F 00 D8")]
# load: one more in the sum, one less in the checksum
LOAD = [bytes.fromhex(x) for x in ("55 55 01 04 1F 01 DA", "55 55 02 04 1F 01 D9", "55 55 03 04 1F 01 D8",
                                   "55 55 04 04 1F 01 D7")]


@pytest.fixture
def lx16a(tmp_path: Path):
    def make(end: str = "hold", torque_after: str = "off"):
        path = tmp_path / f"lx16a-{end}-{torque_after}.yaml"
        path.write_text(bus_snake_yaml("lx16a-snake", "LX-16A bus servos (1000 positions over 240 deg, centre 500)",
                                       "{centre: 500, per_turn: 1500, min: 0, max: 1000}", "lx16a", 115200,
                                       end, torque_after))
        return load_profile(path), str(path)
    return make


@pytest.fixture(scope="module")
def spatial():
    return load_profile("chen2007-spatial")


class Recorder(NullTransport):
    """A line that keeps every write; ``vanish_at``: the write (0-based) at which the port goes away."""

    name = "recorder"

    def __init__(self, vanish_at: int | None = None) -> None:
        self.writes: list[bytes] = []
        self.attempts = 0
        self.vanish_at = vanish_at

    def write(self, data: bytes) -> None:
        self.attempts += 1
        if self.vanish_at is not None and self.attempts > self.vanish_at:
            raise TransportError("vanished", "the port went away")
        self.writes.append(bytes(data))

    def read_available(self) -> bytes:
        return b""

    def read_for(self, seconds: float, until: int | None = None) -> bytes:
        return b""

    def discard_output(self) -> None:
        pass


def fake_clock() -> dict:
    """run_stream's clock and sleep, faked: the frames go at their deadlines however busy the machine."""
    fake = FakeClock()
    return {"clock": fake.clock, "sleep": fake.sleep}


def _plan(profile, frames: int = 12, rate: float = 200.0):
    angles = np.tile(np.linspace(0.05, 0.2, len(profile.joints)), (frames, 1))
    return session.build_plan(trajectory_of(profile, angles, rate), profile)


# --------------------------------------------------------------------------------------------------
# the packets


def test_lx16a_load_and_unload_packets_by_hand(lx16a) -> None:
    from gaitc.protocols import lx16a as proto

    assert proto.LOAD_OR_UNLOAD_WRITE == 31
    assert proto.load_or_unload(1, False) == bytes.fromhex("55 55 01 04 1F 00 DB")
    assert proto.load_or_unload(1, True) == bytes.fromhex("55 55 01 04 1F 01 DA")
    # broadcast: 254 + 4 + 31 = 289 -> low byte 0x21 -> ~ = 0xDE
    assert proto.load_or_unload(0xFE, False) == bytes.fromhex("55 55 FE 04 1F 00 DE")
    assert all(proto.load_or_unload(i, on) == lx_packet(i, 31, int(on)) for i in range(254) for on in (0, 1))
    profile, _ = lx16a()
    assert safety.torque_packets(profile, False) == UNLOAD
    assert safety.torque_packets(profile, True) == LOAD


def _crc7(data: bytes) -> int:
    """Maestro CRC-7 by the reference's bitwise rule, written here."""
    crc = 0
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc ^ 0x91) >> 1 if crc & 1 else crc >> 1
    return crc


def test_rc_controllers_pulses_off(spatial) -> None:
    maestro = with_controller(spatial, protocol="maestro", baud=115200)
    assert safety.torque_packets(maestro, False) == [bytes([0x84, ch, 0, 0]) for ch in range(8)]
    assert safety.torque_packets(maestro, True) == []  # the first frame switches the pulses on
    pololu = with_controller(spatial, protocol="pololu", baud=115200, device=12, crc=True)
    want = [bytes([0xAA, 0x0C, 0x04, ch, 0, 0]) for ch in range(8)]
    assert safety.torque_packets(pololu, False) == [w + bytes([_crc7(w)]) for w in want]
    ssc = with_controller(spatial, protocol="ssc32", baud=115200)
    assert safety.torque_packets(ssc, False) == [b"#0P0#1P0#2P0#3P0#4P0#5P0#6P0#7P0\r"]
    assert safety.torque_packets(ssc, True) == []
    assert safety.torque_packets(with_controller(spatial, protocol="mini-ssc"), False) == []  # no way to stop


# --------------------------------------------------------------------------------------------------
# in process: the order of what is written


def test_lx16a_loads_before_the_first_frame_and_unloads_after_the_last(lx16a) -> None:
    profile, _ = lx16a()
    plan = _plan(profile)
    line = Recorder()
    result = session.run_stream(plan, line, **fake_clock())
    assert result.outcome == "completed", result.message
    assert line.writes[:4] == LOAD
    assert line.writes[4:-4] == plan.frames
    assert line.writes[-4:] == UNLOAD
    assert result.summary["torque_after"] == "off"


def test_torque_after_on_leaves_the_lx16a_loaded(lx16a) -> None:
    profile, _ = lx16a(torque_after="on")
    plan = _plan(profile)
    line = Recorder()
    assert session.run_stream(plan, line, **fake_clock()).outcome == "completed"
    assert line.writes == LOAD + plan.frames


def test_lx16a_stop_state_then_unload(lx16a) -> None:
    profile, _ = lx16a()
    plan = _plan(profile, frames=200)
    line = Recorder()
    polls = iter(range(10**6))
    result = session.run_stream(plan, line, stop=lambda: next(polls) > 20, **fake_clock())
    assert result.outcome == "interrupted" and result.exit_code == int(ExitCode.INTERRUPTED)
    sent = result.summary["last_frame_index"] + 1
    assert 0 < sent < len(plan.frames)
    # load, the frames sent, the last pose again (hold), then unload
    assert line.writes == LOAD + plan.frames[:sent] + [plan.frames[sent - 1]] + UNLOAD


def test_a_vanished_port_gets_nothing_more(lx16a) -> None:
    profile, _ = lx16a()
    plan = _plan(profile, frames=50)
    line = Recorder(vanish_at=10)
    result = session.run_stream(plan, line, **fake_clock())
    assert result.outcome == "vanished"
    assert line.attempts == 11  # the failing write, and not one attempt after it
    assert not any(w in UNLOAD for w in line.writes)


@pytest.mark.parametrize("protocol", ["maestro", "pololu", "ssc32"])
def test_rc_controllers_switch_pulses_off_after_the_last_frame(spatial, protocol: str) -> None:
    profile = with_controller(spatial, protocol=protocol, baud=115200, torque_after="off")
    plan = _plan(profile)
    line = Recorder()
    result = session.run_stream(plan, line, **fake_clock())
    assert result.outcome == "completed"
    off = safety.torque_packets(profile, False)
    assert line.writes == plan.frames + off
    assert result.summary["torque_after"] == "off"


def test_mini_ssc_says_it_keeps_holding(spatial) -> None:
    profile = with_controller(spatial, torque_after="off", rate=30.0)
    plan = _plan(profile, rate=30.0)
    line = Recorder()
    out = io.StringIO()
    result = session.run_stream(plan, line, progress=Progress(len(plan.frames), 30.0, stream=out),
                                **fake_clock())
    assert result.outcome == "completed"
    assert line.writes == plan.frames  # nothing after the last frame
    assert "torque_after: off has no effect on mini-ssc" in out.getvalue()
    assert result.summary["torque_after"] is None


# --------------------------------------------------------------------------------------------------
# end to end: gaitc stream -> pty -> gaitc emulate


def test_lx16a_stream_ends_unloaded(tmp_path: Path, lx16a) -> None:
    profile, path = lx16a()
    seq = tmp_path / "seq.csv"
    angles = write_sequence(seq, profile, 50, 1.0)
    emu = Emulator(tmp_path, "lx16a", path)
    out = stream_on_fake_clock(seq, emu.port, path, "lx16a", 115200)
    summary = emu.stop()
    assert out["outcome"] == "completed" and out["torque_after"] == "off"
    assert_within_range(summary)
    assert summary["commands"]["load_or_unload_write"] == 8  # 4 loads, 4 unloads
    assert all(v is False for v in summary["torque"].values()) and len(summary["torque"]) == 4
    # every goal arrived while loaded, and the servos end unloaded: the unloads came after the last goal
    assert summary["goal_while_torque_off"] == 0
    got = per_channel(emu.rows(), [1, 2, 3, 4])
    first = out["approach_frames"]
    assert not out["skipped"]
    np.testing.assert_array_equal(got[first:first + len(angles)], expected_units(angles, profile, "ticks"))
    no_temp_files(tmp_path)


def test_lx16a_ctrl_c_unloads_after_the_stop_state(tmp_path: Path, lx16a) -> None:
    profile, path = lx16a()
    returncode, err, emu = interrupt_mid_stream(tmp_path, profile, "lx16a", path)
    summary = emu.controller.summary()
    assert returncode == 130, err
    assert "Traceback" not in err and "torque could not be switched off" not in err
    found = re.search(r"stop state sent \(holding the last pose, (\d+) frame\(s\)\); (\d+) of \d+ frames sent", err)
    assert found, err
    stop_frames, sent = int(found.group(1)), int(found.group(2))
    got = per_channel(emu.rows(), [1, 2, 3, 4])
    assert len(got) == sent + stop_frames
    np.testing.assert_array_equal(got[-1], got[sent - 1])
    assert all(v is False for v in summary["torque"].values())
    assert summary["goal_while_torque_off"] == 0  # the unloads came after the stop state
    assert_within_range(summary)


@pytest.mark.parametrize("protocol", ["maestro", "ssc32"])
def test_rc_stream_ends_with_pulses_off(tmp_path: Path, protocol: str) -> None:
    profile_path = tmp_path / "spatial-off.yaml"
    text = Path(load_profile("chen2007-spatial").source).read_text()
    profile_path.write_text(re.sub(r"(\ncontroller:\n)", r"\1  torque_after: 'off'\n", text, count=1))
    profile = load_profile(profile_path)
    assert profile.controller.torque_after == "off"
    seq = tmp_path / "seq.csv"
    angles = write_sequence(seq, profile, 100, 1.0)
    emu = Emulator(tmp_path, protocol, str(profile_path))
    out = stream_on_fake_clock(seq, emu.port, str(profile_path), protocol, 115200)
    summary = emu.stop()
    assert out["outcome"] == "completed" and not out["skipped"]
    assert_within_range(summary)  # the zeros are "off", never a target out of range
    assert summary["outputs_off"] == list(profile.controller.channels)
    got = per_channel(emu.rows(), list(profile.controller.channels))
    assert len(got) == out["frames_sent"]  # no zero was recorded as a target
    unit = "qus" if protocol == "maestro" else "us"
    first = out["approach_frames"]
    kept = [k for k in range(len(angles)) if first + k not in set(out["skipped"])]
    skipped_before = sum(1 for s in out["skipped"] if s < first)
    np.testing.assert_array_equal(got[first - skipped_before: first - skipped_before + len(kept)],
                                  expected_units(angles, profile, unit)[kept])

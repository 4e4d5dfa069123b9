"""``--verify``: only a real status reply counts; anything else is a controller failure (exit 3).

Good replies are the reference vectors' canned status packets (tests/data/reference/vectors.json:
Dynamixel 2.0 Ping status ``FF FF FD 00 01 07 00 55 00 06 04 26 65 5D`` from the ROBOTIS SDK, 1.0
``FF FF 01 02 00 FC``), a Maestro Get Errors reply is 2 bytes, low byte first, bits 0-8 defined
(Pololu guide; reference section 1). Bad ones are built here: the CRC-16 (polynomial 0x8005, as in
the ROBOTIS spec) and the 1.0 checksum are computed by this file's own code.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gaitc.files.profile import load_profile
from gaitc.stream import session
from gaitc.stream.transport import NullTransport
from gaitc.stream.verify import ControllerError, Verifier, bus_exchange
from tests.helpers import FakeClock, run_cli, trajectory_of, with_controller
from tests.test_stream_e2e import Emulator, run_stream, write_sequence

PING2_STATUS_ID1 = bytes.fromhex("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D")
PING1_STATUS_ID1 = bytes.fromhex("FF FF 01 02 00 FC")


def crc16(data: bytes) -> int:
    crc = 0
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = (crc << 1 ^ 0x8005) & 0xFFFF if crc & 0x8000 else crc << 1 & 0xFFFF
    return crc


def status2(ident: int, error: int, params: bytes) -> bytes:
    body = bytes([0xFF, 0xFF, 0xFD, 0x00, ident, len(params) + 4, 0, 0x55, error]) + params
    c = crc16(body)
    return body + bytes([c & 0xFF, c >> 8])


def status1(ident: int, error: int, params: bytes = b"") -> bytes:
    body = bytes([ident, len(params) + 2, error]) + params
    return b"\xff\xff" + body + bytes([~sum(body) & 0xFF])


def test_own_packets_match_the_reference() -> None:
    assert status2(1, 0, bytes.fromhex("06 04 26")) == PING2_STATUS_ID1
    assert status1(1, 0) == PING1_STATUS_ID1


@pytest.fixture(scope="module")
def maestro():
    return with_controller(load_profile("chen2007-spatial"), protocol="maestro", baud=115200)


@pytest.fixture(scope="module")
def dxl2():
    return load_profile("dynamixel-x-snake")


def _asked(v: Verifier, now: float = 0.0) -> bytes:
    query = v.query_bytes()
    v.sent(now)
    return query


# -------------------------------------------------------------------------------------------------- Maestro


def test_maestro_good_replies(maestro) -> None:
    v = Verifier(maestro)
    assert _asked(v) == bytes([0xA1])
    v.feed(b"\x00", 0.01)  # half a reply: waiting
    v.feed(b"\x00", 0.02)
    assert v.replies == 1 and not v.pending
    _asked(v, 0.3)
    with pytest.raises(ControllerError, match="serial protocol error"):
        v.feed(bytes.fromhex("10 00"), 0.31)  # the reference's reply: bit 4


@pytest.mark.parametrize(("what", "data", "needle"), [
    ("a steady stream of zeros", bytes(64), "nobody asked for"),
    ("three bytes for one query", bytes(3), r"1 byte\(s\) nobody asked for"),
    ("an undefined register bit", bytes.fromhex("00 10"), "not a Get Errors register"),
    ("0xFF noise", b"\xff\xff", "not a Get Errors register"),
])
def test_maestro_bad_replies(maestro, what: str, data: bytes, needle: str) -> None:
    v = Verifier(maestro)
    _asked(v)
    with pytest.raises(ControllerError, match=needle):
        v.feed(data, 0.01)


def test_maestro_bytes_without_a_query(maestro) -> None:
    v = Verifier(maestro)
    with pytest.raises(ControllerError, match="nobody asked for"):
        v.feed(bytes(2), 0.0)


# -------------------------------------------------------------------------------------------------- Dynamixel


def test_dynamixel_good_ping_status(dxl2) -> None:
    v = Verifier(dxl2)
    assert _asked(v)[4] == 1  # the first Ping goes to ID 1
    v.feed(PING2_STATUS_ID1[:5], 0.01)
    v.feed(PING2_STATUS_ID1[5:], 0.02)
    assert v.replies == 1 and not v.pending
    assert _asked(v, 0.3)[4] == 2
    with pytest.raises(ControllerError, match="hardware alert"):
        v.feed(status2(2, 0x80, bytes.fromhex("06 04 26")), 0.31)


@pytest.mark.parametrize(("what", "data", "needle"), [
    ("zeros", bytes(40), "bytes outside any status packet"),
    ("a bad CRC", PING2_STATUS_ID1[:-1] + bytes([PING2_STATUS_ID1[-1] ^ 1]), "bad CRC"),
    ("another servo", status2(3, 0, bytes.fromhex("06 04 26")), "answered by ID 3"),
    ("the wrong length", status2(1, 0, b""), r"0 parameter byte\(s\)"),
    ("junk, then a good status", b"\x00" + PING2_STATUS_ID1, "bytes outside any status packet"),
])
def test_dynamixel_bad_replies(dxl2, what: str, data: bytes, needle: str) -> None:
    v = Verifier(dxl2)
    _asked(v)
    with pytest.raises(ControllerError, match=needle):
        v.feed(data, 0.01)


def test_dynamixel_status_without_a_ping(dxl2) -> None:
    v = Verifier(dxl2)
    with pytest.raises(ControllerError, match="nobody asked for"):
        v.feed(PING2_STATUS_ID1, 0.0)


def test_dynamixel1_checksum_and_id(dxl2) -> None:
    ax = with_controller(dxl2, protocol="dynamixel1")
    v = Verifier(ax)
    _asked(v)
    v.feed(PING1_STATUS_ID1, 0.01)
    assert v.replies == 1
    _asked(v, 0.3)
    with pytest.raises(ControllerError, match="bad checksum"):
        v.feed(status1(2, 0)[:-1] + b"\x00", 0.31)


class Answering(NullTransport):
    """A line that answers every write with ``reply(written)``."""

    name = "answering"

    def __init__(self, reply) -> None:
        self.reply = reply
        self.inbox = b""
        self.writes: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.writes.append(bytes(data))
        self.inbox += self.reply(bytes(data))

    def read_available(self) -> bytes:
        data, self.inbox = self.inbox, b""
        return data

    def read_for(self, seconds: float, until: int | None = None) -> bytes:
        return self.read_available()

    def discard_output(self) -> None:
        pass


def test_bus_exchange_takes_only_the_servo_asked(dxl2) -> None:
    from gaitc.protocols import dynamixel as dxl

    other = Answering(lambda data: status2(2, 0, bytes.fromhex("06 04 26")))
    assert bus_exchange(other, dxl.ping2(1), "dynamixel2", timeout=0.01) is None
    right = Answering(lambda data: b"\x00" + PING2_STATUS_ID1)
    status = bus_exchange(right, dxl.ping2(1), "dynamixel2", timeout=0.01)
    assert status is not None and status.id == 1


def test_a_stream_answered_by_zeros_fails(maestro) -> None:
    fake = FakeClock()
    angles = np.tile(np.linspace(0.05, 0.2, 8), (200, 1))
    plan = session.build_plan(trajectory_of(maestro, angles, 50.0), maestro)
    line = Answering(lambda data: bytes(len(data)))
    result = session.run_stream(plan, line, verify=True, clock=fake.clock, sleep=fake.sleep)
    assert result.outcome == "controller" and result.exit_code == 3
    assert "nobody asked for" in result.message
    assert result.summary["frames_sent"] < 20  # found at the first look, not at the end


def test_a_stream_with_real_replies_completes(maestro, dxl2) -> None:
    angles = np.tile(np.linspace(0.05, 0.2, 8), (200, 1))
    plan = session.build_plan(trajectory_of(maestro, angles, 50.0), maestro)
    line = Answering(lambda data: b"\x00\x00" if data == b"\xa1" else b"")  # only Get Errors is answered
    fake = FakeClock()
    result = session.run_stream(plan, line, verify=True, clock=fake.clock, sleep=fake.sleep)
    assert result.outcome == "completed", result.message
    v = result.summary["verify"]
    assert v["queries"] >= len(plan.frames) / 50 / 0.2 - 1 and v["replies"] == v["queries"]
    # Dynamixel: Torque Enable and the start-pose read answered by the servo addressed, Pings by status
    model = bytes.fromhex("06 04 26")

    def servo(data: bytes) -> bytes:
        if data[7] == 0x01:  # Ping
            return status2(data[4], 0, model)
        if data[7] == 0x02:  # Read Present Position: 2048 ticks = centre
            return status2(data[4], 0, (2048).to_bytes(4, "little"))
        if data[7] == 0x03:  # Write (Torque Enable)
            return status2(data[4], 0, b"")
        return b""  # Sync Write: broadcast, never answered

    angles = np.tile(np.linspace(0.05, 0.2, len(dxl2.joints)), (100, 1))
    plan = session.build_plan(trajectory_of(dxl2, angles, 50.0), dxl2)
    fake = FakeClock()
    result = session.run_stream(plan, Answering(servo), verify=True, clock=fake.clock, sleep=fake.sleep)
    assert result.outcome == "completed", result.message
    assert result.summary["start_from"] == "present position"
    assert result.summary["verify"]["replies"] == result.summary["verify"]["queries"] >= 2


def test_verify_against_an_emulator_that_answers_zeros(tmp_path: Path) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 50, 2.0)
    emu = Emulator(tmp_path, "maestro", "chen2007-spatial", "--fault", "zeros")
    res = run_stream(str(seq), "--port", emu.port, "--profile", "chen2007-spatial", "--protocol", "maestro",
                     "--baud", "115200", "--verify", "--json")
    emu.stop()
    assert res.returncode == 3, res.stderr
    out = json.loads(res.stdout)
    assert out["outcome"] == "controller" and "nobody asked for" in out["message"]
    assert out["frames_sent"] < out["frames_planned"]


# -------------------------------------------------------------------------------------------------- bounds


@pytest.mark.parametrize(("args", "needle"), [
    (["--write-timeout", "1e10"], "--write-timeout: must be between 0.001 s and 600 s"),
    (["--write-timeout", "0"], "--write-timeout: must be between"),
    (["--write-timeout", "nan"], "--write-timeout"),
    (["--baud", "99999999999999999999"], "'--baud'"),
    (["--baud", "50"], "'--baud'"),
    (["--loop", "99999999999"], "--loop: 99999999999 loops"),
])
def test_stream_option_bounds(tmp_path: Path, args: list[str], needle: str) -> None:
    seq = tmp_path / "seq.csv"
    write_sequence(seq, load_profile("chen2007-spatial"), 30, 1.0)
    code, out, err = run_cli(["stream", str(seq), "--dry-run", "--profile", "chen2007-spatial", *args])
    assert code == 2, (out, err)
    assert needle in err and "Traceback" not in err and "internal error" not in err


def test_loop_bound_is_the_plan_size(tmp_path: Path) -> None:
    seq = tmp_path / "seq.csv"
    write_sequence(seq, load_profile("chen2007-spatial"), 30, 1.0)  # 31 frames of 8 joints
    most = session.MAX_PLAN_VALUES // 8 // 31
    code, _, err = run_cli(["stream", str(seq), "--dry-run", "--profile", "chen2007-spatial", "--loop", str(most + 1)])
    assert code == 2 and f"use --loop {most} or less" in err


def test_profile_baud_out_of_range_names_the_profile(tmp_path: Path) -> None:
    import re

    text = Path(load_profile("chen2007-spatial").source).read_text()
    path = tmp_path / "fast.yaml"
    path.write_text(re.sub(r"baud: *\d+", "baud: 99999999999", text, count=1))
    seq = tmp_path / "seq.csv"
    write_sequence(seq, load_profile("chen2007-spatial"), 30, 1.0)
    code, _, err = run_cli(["stream", str(seq), "--dry-run", "--profile", str(path)])
    assert code == 2, err
    assert "controller.baud" in err and "Traceback" not in err


@pytest.mark.parametrize(("args", "needle"), [
    (["--protocol", "maestro", "--seconds", "1e10"], "--seconds: must be more than 0 s and at most"),
    (["--protocol", "dynamixel2", "--fault", "error-after 1:999"], "error code must be 1 to 0xFF"),
    (["--protocol", "maestro", "--fault", "error-after 1:0"], "error code must be 1 to 0xFFFF"),
    (["--protocol", "mini-ssc", "--fault", "error-after 1:3"], "has no error report"),
    (["--protocol", "maestro", "--fault", "stall:3"], "only error-after takes a :CODE"),
])
def test_emulate_option_bounds(args: list[str], needle: str) -> None:
    code, out, err = run_cli(["emulate", *args])
    assert code == 2, (out, err)
    assert needle in err and "Traceback" not in err

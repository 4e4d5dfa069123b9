"""Every vector of tests/data/reference/vectors.json (a copy of the servo reference) reproduced byte
for byte by gaitc.protocols.

The vectors were produced by vendor host libraries or taken from vendor manuals (see the file's
``verification`` field); nothing here is computed by the code under test to check itself.
"""

from __future__ import annotations

import json
import re

import pytest

from gaitc.protocols import dynamixel as dxl
from gaitc.protocols import lx16a, maestro, minissc, ssc32
from tests.helpers import REFERENCE

ALL = json.loads((REFERENCE / "vectors.json").read_text())


def h(text: str) -> bytes:
    return bytes.fromhex(text)


def _maestro(v: dict, device: int | None, crc: bool) -> bytes:
    i, d = v["input"], v["description"]
    kw = {"device": device, "crc": crc}
    if "targets_qus" in i:
        return maestro.set_multiple_targets(i["first_channel"], i["targets_qus"], **kw)
    if "target_qus" in i:
        return maestro.set_target(i["channel"], i["target_qus"], **kw)
    if "speed" in i:
        return maestro.set_speed(i["channel"], i["speed"], **kw)
    if "acceleration" in i:
        return maestro.set_acceleration(i["channel"], i["acceleration"], **kw)
    if "on_time" in i:
        return maestro.set_pwm(i["on_time"], i["period"], **kw)
    if "subroutine" in i:
        return maestro.restart_script(i["subroutine"], **kw)
    if d.startswith("Get Position"):
        assert maestro.parse_position(h(i["canned_reply"])) == i["parsed"]
        return maestro.get_position(i["channel"], **kw)
    if "Get Moving State" in d:
        assert maestro.parse_moving_state(b"\x01") is True and maestro.parse_moving_state(b"\x00") is False
        return maestro.get_moving_state(**kw)
    if "Get Errors" in d:
        if "canned_reply" in i:
            register = maestro.parse_errors(h(i["canned_reply"]))
            assert register == i["parsed"]
            assert maestro.error_names(register) == ["serial protocol error"]  # bit 4
        return maestro.get_errors(**kw)
    if "Go Home" in d:
        return maestro.go_home(**kw)
    if "Stop Script" in d:
        return maestro.stop_script(**kw)
    raise LookupError


def _dxl2(v: dict) -> bytes:
    i, d = v["input"], v["description"]
    if "goals" in i:
        return dxl.sync_write2_values(i["address"], i["data_length"], [(int(k), g) for k, g in i["goals"].items()])
    if "raw_data" in i:
        return dxl.write2(i["id"], i["address"], h(i["raw_data"]))
    if "value" in i:
        packet = dxl.write2_value(i["id"], i["address"], i["value"], i["length"])
        if "rx_status_hex" in v:
            status = dxl.parse_status2(h(v["rx_status_hex"]))
            assert (status.id, status.error) == (i["id"], v["rx_parsed"]["error"])
            assert dxl.error2_names(status.error) == ["data range error"]
        if i["address"] == dxl.X_TORQUE_ENABLE:
            assert dxl.torque_enable2(i["id"], bool(i["value"])) == packet
        return packet
    if d.startswith("Ping"):
        status = dxl.parse_status2(h(v["rx_status_hex"]))
        assert status.error == v["rx_parsed"]["error"]
        assert int.from_bytes(status.params[:2], "little") == v["rx_parsed"]["model_number"]
        return dxl.ping2(i["id"])
    if d.startswith("Read"):
        status = dxl.parse_status2(h(v["rx_status_hex"]))
        assert status.value() == v["rx_parsed"]["value"] and status.error == 0
        return dxl.read2(i["id"], i["address"], i["length"])
    if d.startswith("Status packet"):
        packet = dxl.status2(i["id"], i["error"])
        assert dxl.parse_status2(packet) == dxl.Status(i["id"], i["error"], b"")
        return packet
    raise LookupError


def _dxl1(v: dict) -> bytes:
    i, d = v["input"], v["description"]
    if "goals" in i:
        return dxl.sync_write1_values(i["address"], i["data_length"], [(int(k), g) for k, g in i["goals"].items()])
    if i.get("data_length") == 4:
        # the e-Manual example: ID 0 position 0x010 speed 0x150, ID 1 position 0x220 speed 0x360
        ids = [(0, 0x010, 0x150), (1, 0x220, 0x360)]
        return dxl.sync_write1(i["address"], 4, [(n, dxl.value_bytes(p, 2) + dxl.value_bytes(s, 2))
                                                 for n, p, s in ids])
    if "data" in i:
        return dxl.write1(i["id"], i["address"], bytes(i["data"]))
    if "value" in i:
        packet = dxl.write1_value(i["id"], i["address"], i["value"], i["length"])
        if i["address"] == dxl.AX_TORQUE_ENABLE:
            assert dxl.torque_enable1(i["id"], bool(i["value"])) == packet
        return packet
    if d.startswith("P1 Ping"):
        canned = re.search(r"canned status ([0-9A-F ]+)\)", d)
        assert canned
        assert dxl.parse_status1(h(canned.group(1))) == dxl.Status(i["id"], 0, b"")
        return dxl.ping1(i["id"])
    raise LookupError


def _lx16a(v: dict) -> bytes:
    i, d = v["input"], v["description"]
    if "time_ms" in i:
        move = lx16a.move_time_wait_write if "WAIT_WRITE" in d else lx16a.move_time_write
        return move(i["id"], i["position"], i["time_ms"])
    if "MOVE_START" in d:
        return lx16a.move_start(i["id"])
    if "POS_READ request" in d:
        return lx16a.pos_read(i["id"])
    if "POS_READ reply" in d:
        packet = lx16a.packet(i["id"], lx16a.POS_READ, i["position"].to_bytes(2, "little"))
        assert lx16a.parse_position(packet) == i["position"]
        return packet
    raise LookupError


def _ssc32(v: dict) -> bytes:
    i, d = v["input"], v["description"]
    if "moves" in i:
        return ssc32.group_move([tuple(m) for m in i["moves"]], i.get("time_ms"))
    if d.startswith("SSC-32: query movement"):
        assert ssc32.parse_movement(b"+") is True and ssc32.parse_movement(b".") is False
        return ssc32.query_movement()
    if d.startswith("SSC-32: query pulse"):
        assert ssc32.parse_pulse_width(b"\x96") == [1500]
        return ssc32.query_pulse_width(i["channel"])
    raise LookupError


def build(v: dict) -> bytes:
    """The bytes gaitc produces for one vector's input (and its reply parsing, where it has one)."""
    p, i = v["protocol"], v["input"]
    if p == "maestro_compact":
        return _maestro(v, None, False)
    if p == "maestro_compact_crc":
        return _maestro(v, None, i["crc"])
    if p == "maestro_pololu":
        return _maestro(v, i["device"], False)
    if p == "maestro_pololu_crc":
        return _maestro(v, i["device"], i["crc"])
    if p == "maestro_crc7":
        data = h(i["bytes"])
        return data + bytes((maestro.crc7(data),))
    if p == "maestro_minissc":
        return maestro.mini_ssc(i["channel_address"], i["target8"])
    if p == "minissc2":
        return minissc.packet(i["servo"], i["position"])
    if p == "ssc32":
        return _ssc32(v)
    if p == "dynamixel_p2":
        return _dxl2(v)
    if p == "dynamixel_p1":
        return _dxl1(v)
    if p == "lx16a":
        return _lx16a(v)
    raise LookupError


def _id(v: dict) -> str:
    return f"{v['protocol']}:{v['description'][:60]}"


@pytest.mark.parametrize("vector", ALL, ids=[_id(v) for v in ALL])
def test_vector(vector: dict) -> None:
    expected = h(vector["hex"])
    if "warning" in vector:
        # dynamixel_sdk 4.1.0's actual, unstuffed wire bytes: not a conformance vector. gaitc stuffs per
        # the specification, so it must NOT reproduce them, and must give the spec-correct form instead.
        got = dxl.write2(vector["input"]["id"], vector["input"]["address"], h(vector["input"]["raw_data"]))
        assert got != expected
        assert got == h("FF FF FD 00 01 0A 00 03 74 00 FF FF FD FD 00 21 E7")
        return
    try:
        got = build(vector)
    except LookupError:
        pytest.fail(f"no encoder mapped for vector {vector['protocol']}: {vector['description']}")
    assert got.hex(" ").upper() == expected.hex(" ").upper()


def test_every_vector_is_covered() -> None:
    assert len(ALL) == 64


def test_crc16_check_value() -> None:
    # CRC-16/UMTS (BUYPASS) catalogue check value
    assert dxl.crc16(b"123456789") == 0xFEE8


def test_stuffing_round_trip_and_invariant() -> None:
    import random

    rng = random.Random(4)
    alphabet = [0xFF, 0xFD, 0x00, 0x01]
    for _ in range(3000):
        data = bytes(rng.choice(alphabet) for _ in range(rng.randint(0, 16)))
        stuffed = dxl.stuff(data)
        assert dxl.unstuff(stuffed) == data
        # on the wire, every FF FF FD is followed by the stuffed FD
        for k in range(len(stuffed) - 2):
            if stuffed[k:k + 3] == b"\xff\xff\xfd":
                assert k + 3 < len(stuffed) and stuffed[k + 3] == 0xFD

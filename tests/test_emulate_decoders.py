"""The emulator's receive-side decoders against the reference byte vectors (independent truth).

Every one of the 64 vectors in ``tests/data/reference/vectors.json`` (a copy of the servo reference)
is decoded back to the input it was made from. The decoders share no code with the encoders in
``gaitc.targets``/``gaitc.protocols``.
"""

from __future__ import annotations

import json

import pytest

from gaitc.emulate import decoders as d
from tests.helpers import REFERENCE

VECTORS = json.loads((REFERENCE / "vectors.json").read_text())


def _bytes(hexstr: str) -> bytes:
    return bytes.fromhex(hexstr.replace(" ", ""))


def _only(packets: list[d.Packet]) -> d.Packet:
    assert len(packets) == 1, packets
    return packets[0]


def _check_maestro(v: dict, pkt: d.Packet) -> None:
    inp, desc = v["input"], v["description"].lower()
    data = pkt.data
    assert pkt.kind == "command", pkt
    if "target_qus" in inp:
        assert data["cmd"] == "set_target"
        assert (data["channel"], data["target_qus"]) == (inp["channel"], inp["target_qus"])
    elif "targets_qus" in inp:
        assert data["cmd"] == "set_multiple_targets"
        assert data["first_channel"] == inp["first_channel"]
        assert data["targets_qus"] == inp["targets_qus"]
    elif "speed" in inp:
        assert (data["cmd"], data["channel"], data["speed"]) == ("set_speed", inp["channel"], inp["speed"])
    elif "acceleration" in inp:
        assert (data["cmd"], data["channel"], data["acceleration"]) == (
            "set_acceleration", inp["channel"], inp["acceleration"])
    elif "on_time" in inp:
        assert (data["cmd"], data["on_time"], data["period"]) == ("set_pwm", inp["on_time"], inp["period"])
    elif "subroutine" in inp:
        assert (data["cmd"], data["subroutine"]) == ("restart_script", inp["subroutine"])
    elif "get position" in desc:
        assert (data["cmd"], data["channel"]) == ("get_position", inp["channel"])
        # the reply the emulator would send for that position is the canned reply
        assert d.maestro_u16_le(inp["parsed"]) == _bytes(inp["canned_reply"])
    elif "get errors" in desc:
        assert data["cmd"] == "get_errors"
        if "canned_reply" in inp:
            assert d.maestro_u16_le(inp["parsed"]) == _bytes(inp["canned_reply"])
    elif "moving state" in desc:
        assert data["cmd"] == "get_moving_state"
    elif "go home" in desc:
        assert data["cmd"] == "go_home"
    elif "stop script" in desc:
        assert data["cmd"] == "stop_script"
    else:
        raise AssertionError(f"vector not understood by the test: {v['description']}")
    if "device" in inp:
        assert data["device"] == inp["device"]


def check_vector(v: dict) -> None:
    proto, raw, inp = v["protocol"], _bytes(v["hex"]), v["input"]
    if proto in ("maestro_compact", "maestro_pololu", "maestro_compact_crc", "maestro_pololu_crc"):
        framer = d.MaestroFramer(crc=bool(inp.get("crc")), device=inp.get("device", 12))
        _check_maestro(v, _only(framer.feed(raw)))
    elif proto == "maestro_crc7":
        assert d.crc7_maestro(_bytes(inp["bytes"])) == raw[-1]
        assert raw[:-1] == _bytes(inp["bytes"])
    elif proto == "maestro_minissc":
        pkt = _only(d.MaestroFramer().feed(raw))
        assert (pkt.data["channel_address"], pkt.data["target8"]) == (inp["channel_address"], inp["target8"])
    elif proto == "minissc2":
        pkt = _only(d.MiniSscFramer().feed(raw))
        assert (pkt.data["servo"], pkt.data["position"]) == (inp["servo"], inp["position"])
    elif proto == "ssc32":
        pkt = _only(d.Ssc32Framer().feed(raw))
        desc = v["description"]
        if "moves" in inp:
            assert pkt.data["cmd"] == "move"
            assert pkt.data["moves"] == inp["moves"]
            assert pkt.data["time_ms"] == inp.get("time_ms")
        elif "QP" in desc:
            assert (pkt.data["cmd"], pkt.data["channel"]) == ("query_pulse", inp["channel"])
        else:
            assert pkt.data["cmd"] == "query_movement"
    elif proto == "dynamixel_p2":
        _check_dxl2(v, raw)
    elif proto == "dynamixel_p1":
        _check_dxl1(v, raw)
    elif proto == "lx16a":
        pkt = _only(d.Lx16aFramer().feed(raw))
        assert pkt.data["id"] == inp["id"]
        desc = v["description"]
        if "MOVE_TIME_WRITE" in desc or "WAIT_WRITE" in desc:
            want = "move_time_wait_write" if "WAIT" in desc else "move_time_write"
            assert (pkt.data["cmd"], pkt.data["position"], pkt.data["time_ms"]) == (
                want, inp["position"], inp["time_ms"])
        elif "MOVE_START" in desc:
            assert pkt.data["cmd"] == "move_start"
        elif desc.startswith("SERVO_POS_READ reply"):
            assert (pkt.data["cmd"], pkt.data["position"]) == ("pos_read", inp["position"])
        else:
            assert pkt.data["cmd"] == "pos_read" and pkt.data["params"] == b""
    else:
        raise AssertionError(f"no decoder for vector protocol {proto}")


def _check_dxl2(v: dict, raw: bytes) -> None:
    inp, desc = v["input"], v["description"]
    pkts = d.Dxl2Framer().feed(raw)
    pkt = _only(pkts)
    if "non-conformant" in desc:
        # the SDK's unstuffed wire form must be rejected by a spec-following receiver
        assert pkt.kind == "error" and pkt.data["error"] == "malformed"
        return
    if desc.startswith("Status packet"):
        assert pkt.kind == "status"
        assert (pkt.data["id"], pkt.data["error"], pkt.data["params"]) == (inp["id"], inp["error"], b"")
        assert d.dxl2_status(inp["id"], inp["error"]) == raw
        return
    assert pkt.kind == "instruction", pkt
    data = pkt.data
    if "goals" in inp:
        assert data["name"] == "sync_write" and data["id"] == d.DXL_BROADCAST
        addr, size, items = d.parse_sync_write(data["params"], 2)
        assert (addr, size) == (inp["address"], inp["data_length"])
        assert {str(i): d.le_signed(b) for i, b in items} == inp["goals"]
        return
    assert data["id"] == inp["id"]
    if desc.startswith("Ping"):
        assert data["name"] == "ping" and data["params"] == b""
    elif desc.startswith("Read"):
        assert data["name"] == "read"
        p = data["params"]
        assert (p[0] | p[1] << 8, p[2] | p[3] << 8) == (inp["address"], inp["length"])
    else:
        assert data["name"] == "write"
        p = data["params"]
        assert p[0] | p[1] << 8 == inp["address"]
        if "raw_data" in inp:
            assert p[2:] == _bytes(inp["raw_data"])
        else:
            assert len(p) - 2 == inp["length"]
            assert int.from_bytes(p[2:], "little") == inp["value"]
    if "rx_status_hex" in v:
        status = _only(d.Dxl2Framer().feed(_bytes(v["rx_status_hex"])))
        assert status.kind == "status"
        assert status.data["error"] == v["rx_parsed"]["error"]
        if "value" in v["rx_parsed"]:
            assert int.from_bytes(status.data["params"], "little") == v["rx_parsed"]["value"]
        if "model_number" in v["rx_parsed"]:
            assert int.from_bytes(status.data["params"][:2], "little") == v["rx_parsed"]["model_number"]
        # the emulator's own status encoder reproduces the servo's reply byte for byte
        assert d.dxl2_status(status.data["id"], status.data["error"], status.data["params"]) == _bytes(
            v["rx_status_hex"])


def _check_dxl1(v: dict, raw: bytes) -> None:
    inp, desc = v["input"], v["description"]
    pkt = _only(d.Dxl1Framer().feed(raw))
    assert pkt.kind == "instruction"
    data = pkt.data
    if "Sync Write" in desc:
        assert data["name"] == "sync_write" and data["id"] == d.DXL_BROADCAST
        addr, size, items = d.parse_sync_write(data["params"], 1)
        assert (addr, size) == (inp["address"], inp["data_length"])
        if "goals" in inp:
            assert {str(i): int.from_bytes(b, "little") for i, b in items} == inp["goals"]
        else:  # e-Manual example: ID0 pos 0x010 speed 0x150, ID1 pos 0x220 speed 0x360
            decoded = [(i, int.from_bytes(b[:2], "little"), int.from_bytes(b[2:], "little"))
                       for i, b in items]
            assert decoded == [(0, 0x010, 0x150), (1, 0x220, 0x360)]
        return
    assert data["id"] == inp["id"]
    if "Ping" in desc:
        assert data["name"] == "ping" and data["params"] == b""
        # the canned status in the description: FF FF 01 02 00 FC
        assert d.dxl1_status(1, 0) == _bytes("FF FF 01 02 00 FC")
        return
    assert data["name"] == "write"
    p = data["params"]
    assert p[0] == inp["address"]
    if "data" in inp:
        assert list(p[1:]) == inp["data"]
    else:
        assert len(p) - 1 == inp["length"]
        assert int.from_bytes(p[1:], "little") == inp["value"]


@pytest.mark.parametrize("vector", VECTORS, ids=[f"{i}-{v['protocol']}" for i, v in enumerate(VECTORS)])
def test_vector_decodes_to_its_input(vector: dict) -> None:
    check_vector(vector)


def test_every_vector_is_covered() -> None:
    assert len(VECTORS) == 64


# --- checksums against published check values ------------------------------------------------------


def test_crc16_check_value() -> None:
    assert d.crc16_dxl(b"123456789") == 0xFEE8  # CRC-16/UMTS check value


def test_crc7_guide_example() -> None:
    assert d.crc7_maestro(bytes([0x83, 0x01])) == 0x17


# --- malformed input is rejected, counted and resynchronised -------------------------------------


def test_maestro_protocol_errors() -> None:
    f = d.MaestroFramer()
    pkts = f.feed(bytes.fromhex("05 84 00 70 84 00 70 2E 8F"))
    kinds = [(p.kind, p.data.get("error")) for p in pkts]
    assert kinds == [("error", "protocol"), ("error", "protocol"), ("command", None), ("error", "protocol")]
    assert pkts[2].data["target_qus"] == 6000


def test_maestro_crc_mismatch() -> None:
    f = d.MaestroFramer(crc=True)
    pkts = f.feed(bytes.fromhex("84 00 70 2E 2C 84 00 70 2E 2B"))
    assert pkts[0].data["error"] == "checksum"
    assert pkts[1].data["target_qus"] == 6000


def test_maestro_pololu_other_device_is_skipped() -> None:
    pkts = d.MaestroFramer(device=12).feed(bytes.fromhex("AA 0D 04 00 70 2E"))
    assert _only(pkts).data["cmd"] == "other_device"


def test_maestro_baud_detect_only_first() -> None:
    pkts = d.MaestroFramer().feed(bytes.fromhex("AA 84 00 70 2E AA 84 00 70 2E"))
    assert [p.name for p in pkts] == ["baud_detect", "set_target", "protocol", "set_target"]


def test_maestro_split_across_reads() -> None:
    f = d.MaestroFramer()
    raw = bytes.fromhex("9F 04 00 70 2E 20 1F 40 3E 58 36")
    out = []
    for b in raw:
        out += f.feed(bytes([b]))
    assert _only(out).data["targets_qus"] == [6000, 4000, 8000, 7000]


def test_minissc_resync() -> None:
    pkts = d.MiniSscFramer().feed(bytes.fromhex("12 FF 03 FF 02 7F FF 07"))
    assert [p.kind for p in pkts] == ["error", "error", "command"]
    assert (pkts[2].data["servo"], pkts[2].data["position"]) == (2, 127)


def test_ssc32_malformed_and_cancel() -> None:
    f = d.Ssc32Framer()
    pkts = f.feed(b"#0P15X0\r#1P1500\x1b#2 p 1600 t 100\r\n")
    assert pkts[0].data["error"] == "malformed"
    assert pkts[1].data["cmd"] == "cancel"
    assert pkts[2].data == {"cmd": "move", "moves": [[2, 1600, None]], "time_ms": 100}


def test_dxl2_crc_error_then_resync() -> None:
    good = bytes.fromhex("FF FF FD 00 01 03 00 01 19 4E")
    bad = bytearray(good)
    bad[-1] ^= 1
    pkts = d.Dxl2Framer().feed(b"\x00\x01" + bytes(bad) + good)
    assert [p.name for p in pkts] == ["malformed", "checksum", "instruction"]


def test_dxl2_stuffed_round_trip() -> None:
    params = bytes.fromhex("FF FF FD 00 FF FF FD")
    assert d.dxl2_unstuff(d.dxl2_stuff(params)) == params
    assert d.dxl2_stuff(params) == bytes.fromhex("FF FF FD FD 00 FF FF FD FD")


def test_dxl1_checksum_error() -> None:
    raw = bytearray(bytes.fromhex("FF FF 01 05 03 1E 00 02 D6"))
    raw[-1] = 0xD7
    assert _only(d.Dxl1Framer().feed(bytes(raw))).data["error"] == "checksum"


def test_sync_write_length_mismatch() -> None:
    with pytest.raises(ValueError, match="whole number"):
        d.parse_sync_write(bytes.fromhex("74 00 04 00 01 00 08 00"), 2)


def test_lx16a_load_or_unload_write_is_decoded() -> None:
    # 55 55 ID 04 1F P CHK, CHK = ~(ID + 4 + 31 + P) & 0xFF: ID 3 unload 3+4+31 = 38 = 0x26 -> 0xD9
    pkts = d.Lx16aFramer().feed(bytes.fromhex("55 55 03 04 1F 00 D9 55 55 03 04 1F 01 D8"))
    assert [(p.data["id"], p.data["cmd"], p.data["load"]) for p in pkts] == [
        (3, "load_or_unload_write", 0), (3, "load_or_unload_write", 1)]
    bad = d.Lx16aFramer().feed(bytes.fromhex("55 55 03 04 1F 00 DA"))
    assert bad[0].kind == "error" and bad[0].data["error"] == "checksum"


def test_crc7_agrees_with_the_encoders_register_form() -> None:
    """Two formulations of one CRC (division here, a shifted register in gaitc.protocols.maestro)."""
    import random

    from gaitc.protocols.maestro import crc7

    rng = random.Random(7)
    for n in range(1, 40):
        data = bytes(rng.randrange(256) for _ in range(n))
        assert d.crc7_maestro(data) == crc7(data)

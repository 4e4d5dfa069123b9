"""The virtual controller's device models, fed reference bytes in-process (no pty)."""

from __future__ import annotations

import pytest

from gaitc.emulate.controller import Fault, VirtualController, unit_limits
from gaitc.errors import InputError
from gaitc.files.profile import load_profile
from gaitc.protocols import dynamixel as host_dxl
from gaitc.protocols import maestro as host_maestro

H = bytes.fromhex


@pytest.fixture(scope="module")
def spatial():
    return load_profile("chen2007-spatial")


@pytest.fixture(scope="module")
def snake():
    return load_profile("dynamixel-x-snake")


def test_unit_limits_from_the_profile(spatial, snake) -> None:
    # chen2007-spatial: 500-2500 us over +-90 deg -> 2000-10000 qus; mini-ssc spans 0-254
    lim = unit_limits("maestro", spatial)
    assert (lim[0].lo, lim[0].hi) == (2000.0, 10000.0)
    assert (unit_limits("ssc32", spatial)[7].lo, unit_limits("ssc32", spatial)[7].hi) == (500.0, 2500.0)
    assert (unit_limits("mini-ssc", spatial)[3].lo, unit_limits("mini-ssc", spatial)[3].hi) == (0.0, 254.0)
    # X series: 2048 +- 100 deg * 4096 / 360 = 2048 +- 1137.78
    lim = unit_limits("dynamixel2", snake)[1]
    assert lim.lo == pytest.approx(2048 - 100 * 4096 / 360)
    assert lim.hi == pytest.approx(2048 + 100 * 4096 / 360)
    with pytest.raises(InputError, match="no position ticks"):
        unit_limits("dynamixel2", spatial)
    with pytest.raises(InputError, match="no pulse widths"):
        unit_limits("maestro", snake)


def test_maestro_records_frames_and_checks_ranges(spatial) -> None:
    vc = VirtualController("maestro", spatial)
    frame = b"".join(H(f"84 {ch:02X} 70 2E") for ch in range(8))  # every channel to 6000 qus
    vc.receive(frame, 0.0)
    vc.receive(frame[:6], 0.01)  # half a frame so far
    assert vc.stats.frames == 1
    vc.receive(frame[6:], 0.02)
    assert vc.stats.frames == 2 and vc.stats.targets == 16
    assert vc.stats.out_of_range == 0
    vc.receive(H("84 03 7F 7F"), 0.03)  # 16383 qus is far outside 2000-10000
    assert vc.stats.out_of_range == 1
    assert vc.out_of_range[0]["channel"] == 3
    assert [(e.channel, e.value) for e in vc.events[:2]] == [(0, 6000), (1, 6000)]


def test_maestro_get_errors_reports_and_clears(spatial) -> None:
    vc = VirtualController("maestro", spatial)
    assert vc.receive(H("A1"), 0.0) == H("00 00")
    vc.receive(H("05"), 0.0)  # a stray data byte: serial protocol error, bit 4
    assert vc.receive(H("A1"), 0.0) == H("10 00")  # the reference vector's canned reply
    assert vc.receive(H("A1"), 0.0) == H("00 00")  # reading cleared it
    assert vc.stats.protocol_errors == 1


def test_maestro_get_position_reply(spatial) -> None:
    vc = VirtualController("maestro", spatial)
    vc.receive(H("84 00 70 2E"), 0.0)
    assert vc.receive(H("90 00"), 0.0) == H("70 17")  # reference: reply 70 17 = 6000


def test_maestro_crc_errors_are_counted(spatial) -> None:
    vc = VirtualController("maestro", spatial, crc=True)
    vc.receive(H("84 00 70 2E 2B"), 0.0)  # good CRC (reference vector)
    vc.receive(H("84 00 70 2E 2C"), 0.0)
    assert vc.stats.targets == 1 and vc.stats.checksum_errors == 1
    assert host_maestro.parse_errors(vc.receive(H("A1 ") + bytes([host_maestro.crc7(b"\xa1")]), 0.0)) == 0x08


def test_micro_maestro_rejects_set_multiple_targets(spatial) -> None:
    vc = VirtualController("maestro", spatial, model="micro6")
    vc.receive(H("9F 02 03 00 00 70 2E"), 0.0)
    assert vc.stats.rejected == 1 and vc.stats.targets == 0


def test_pololu_protocol_for_another_device_is_ignored(spatial) -> None:
    vc = VirtualController("pololu", spatial)  # device 12
    vc.receive(H("AA 0D 04 00 70 2E"), 0.0)
    vc.receive(H("AA 0C 04 00 70 2E"), 0.0)
    assert vc.stats.targets == 1 and vc.stats.ignored == 1


def test_error_fault_sets_the_maestro_register(spatial) -> None:
    vc = VirtualController("maestro", spatial, faults=(Fault.parse("error-after 2"),))
    frame = b"".join(H(f"84 {ch:02X} 70 2E") for ch in range(8))
    vc.receive(frame, 0.0)
    assert vc.receive(H("A1"), 0.0) == H("00 00")
    vc.receive(frame * 2, 0.0)
    assert vc.receive(H("A1"), 0.0) == H("01 00")


def test_close_fault_after_n_frames(spatial) -> None:
    vc = VirtualController("mini-ssc", spatial, faults=(Fault.parse("close-after 3"),))
    frame = b"".join(bytes([0xFF, ch, 127]) for ch in range(8))
    vc.receive(frame * 2, 0.0)
    assert not vc.closed
    vc.receive(frame * 2, 0.0)
    assert vc.closed and vc.stats.frames == 3  # it stops taking bytes at the moment it "unplugs"


def test_fault_parse_errors() -> None:
    assert Fault.parse("error-after 5:0x10") == Fault("error", 5, 0x10)
    assert Fault.parse("stall") == Fault("stall", 0)
    with pytest.raises(InputError, match="did you mean"):
        Fault.parse("closed-after 3")
    with pytest.raises(InputError):
        Fault.parse("close-after x")


def test_ssc32_group_and_queries(spatial) -> None:
    vc = VirtualController("ssc32", spatial)
    line = "".join(f"#{ch}P1500" for ch in range(8)) + "T100\r"
    vc.receive(line.encode(), 1.0)
    assert vc.stats.frames == 1 and vc.stats.targets == 8
    assert vc.receive(b"Q\r", 1.05) == b"+"  # still moving: the group takes 100 ms
    assert vc.receive(b"Q\r", 1.2) == b"."
    assert vc.receive(b"QP0\r", 1.2) == H("96")  # reference: 1500 us -> 0x96
    vc.receive(b"#0P3000T100\r", 1.3)
    assert vc.stats.out_of_range == 1


def test_dynamixel2_bus(snake) -> None:
    vc = VirtualController("dynamixel2", snake)
    # torque enable ID 1 (reference vector): answered with a clean status packet
    reply = vc.receive(H("FF FF FD 00 01 06 00 03 40 00 01 DB 66"), 0.0)
    status = host_dxl.parse_status2(reply)
    assert (status.id, status.error) == (1, 0)
    assert vc.torque[1] is True and vc.torque[2] is False
    # Sync Write IDs 1-4 = 1024, 2048, 3072, 4095 (reference vector): broadcast, no reply
    assert vc.receive(H("FF FF FD 00 FE 1B 00 83 74 00 04 00 01 00 04 00 00 02 00 08 00 00 03 00 0C 00 00 04 "
                        "FF 0F 00 00 40 FF"), 0.1) == b""
    assert [(e.channel, e.value) for e in vc.events] == [(1, 1024), (2, 2048), (3, 3072), (4, 4095)]
    # 1024 and 3072 are inside 2048 +- 1137.8; 4095 is not
    assert vc.stats.out_of_range == 1 and vc.out_of_range[0]["channel"] == 4
    assert vc.stats.frames == 1
    assert vc.goal_while_torque_off == 3  # IDs 2-4 had no torque
    # Read Present Position ID 1 (reference request) -> the goal it was given
    status = host_dxl.parse_status2(vc.receive(H("FF FF FD 00 01 07 00 02 84 00 04 00 1D 15"), 0.2))
    assert status.value() == 1024
    # Ping: status with model number
    status = host_dxl.parse_status2(vc.receive(H("FF FF FD 00 01 03 00 01 19 4E"), 0.3))
    assert status.error == 0 and len(status.params) == 3


def test_dynamixel2_crc_error_is_answered(snake) -> None:
    vc = VirtualController("dynamixel2", snake)
    reply = vc.receive(H("FF FF FD 00 01 03 00 01 19 4F"), 0.0)
    assert host_dxl.parse_status2(reply).error == 3  # CRC error
    assert vc.stats.checksum_errors == 1


def test_dynamixel2_error_fault_in_status(snake) -> None:
    vc = VirtualController("dynamixel2", snake, faults=(Fault.parse("error-after 1"),))
    ping = H("FF FF FD 00 01 03 00 01 19 4E")
    assert host_dxl.parse_status2(vc.receive(ping, 0.0)).error == 0
    goals = host_dxl.sync_write_goal_position2([(ch, 2048) for ch in snake.controller.channels])
    vc.receive(goals, 0.1)
    assert host_dxl.parse_status2(vc.receive(ping, 0.2)).error & 0x80  # hardware alert


def test_dynamixel1_sync_write_vector() -> None:
    vc = VirtualController("dynamixel1")  # no profile: every ID present, no range check
    vc.receive(H("FF FF FE 10 83 1E 02 01 00 00 02 00 02 03 FF 03 04 00 01 3F"), 0.0)
    assert [(e.channel, e.value) for e in vc.events] == [(1, 0), (2, 512), (3, 1023), (4, 256)]
    reply = vc.receive(H("FF FF 01 02 01 FB"), 0.0)  # ping ID 1 -> FF FF 01 02 00 FC
    assert reply == H("FF FF 01 02 00 FC")


def test_lx16a_load_and_unload() -> None:
    vc = VirtualController("lx16a")  # no profile: every ID present, all unloaded at first
    vc.receive(H("55 55 01 04 1F 01 DA"), 0.0)  # load ID 1 (checksum by hand: ~(1+4+31+1) = 0xDA)
    assert vc.torque[1] is True and vc.torque[2] is False
    vc.receive(H("55 55 01 07 01 F4 01 E8 03 16"), 0.1)  # reference: ID 1 to 500 in 1000 ms
    vc.receive(H("55 55 02 07 01 E8 03 F4 01 15"), 0.2)  # reference: ID 2 to 1000, not loaded
    assert [(e.channel, e.value) for e in vc.events] == [(1, 500), (2, 1000)]
    assert vc.goal_while_torque_off == 1
    vc.receive(H("55 55 FE 04 1F 00 DE"), 0.3)  # broadcast unload: ~(254+4+31) & 0xFF = 0xDE
    assert not any(vc.torque.values())
    vc.receive(H("55 55 01 04 1F 02 D9"), 0.4)  # parameter 2 means nothing
    assert vc.stats.rejected == 1 and not vc.torque[1]
    assert vc.stats.commands["load_or_unload_write"] == 3


def test_maestro_and_ssc32_pulses_off_are_not_targets(spatial) -> None:
    vc = VirtualController("maestro", spatial)
    vc.receive(H("84 00 00 00") + H("84 01 00 00"), 0.0)  # Set Target 0: pulses off (reference section 1)
    assert vc.outputs_off == {0, 1} and vc.stats.targets == 0 and vc.stats.out_of_range == 0
    vc.receive(H("84 00 70 2E"), 0.1)  # reference: ch0 = 6000, the channel pulses again
    assert vc.outputs_off == {1} and vc.stats.targets == 1
    assert vc.summary()["outputs_off"] == [1]
    ssc = VirtualController("ssc32", spatial)
    ssc.receive(b"#0P1500#1P1500T100\r", 0.0)
    ssc.receive(b"#0P0#1P0\r", 0.2)
    assert ssc.outputs_off == {0, 1} and ssc.stats.targets == 2 and ssc.stats.out_of_range == 0
    assert ssc.stats.frames == 1  # a pulses-off line is no frame

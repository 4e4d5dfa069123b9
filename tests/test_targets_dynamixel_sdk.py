"""Dynamixel frames against ROBOTIS's own host library (dynamixel-sdk 4.1.0, a test-only dependency).

The SDK's GroupSyncWrite writes to a pseudo-terminal (its PortHandler opens a device path); what
arrives on the pty master must equal gaitc's frame byte for byte. Goal positions 0-4095 never need
byte stuffing, so the SDK's transmit bug (it drops the stuffed packet) does not affect these.
"""

from __future__ import annotations

import os
import select
import sys

import pytest

sdk = pytest.importorskip("dynamixel_sdk", reason="dynamixel-sdk==4.1.0 is in the `test` extra")
pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="needs a POSIX pseudo-terminal")

from gaitc.protocols import dynamixel as dxl  # noqa: E402
from gaitc.targets import get_target  # noqa: E402
from tests.test_targets_roundtrip import PROFILES, gait_random, gait_wave  # noqa: E402


@pytest.fixture
def pty_port():
    """(PortHandler on the pty slave, master fd)."""
    master, slave = os.openpty()
    port = sdk.PortHandler(os.ttyname(slave))
    assert port.openPort() and port.setBaudRate(1_000_000)
    yield port, master
    port.closePort()
    os.close(master)
    os.close(slave)


def read_exactly(fd: int, n: int) -> bytes:
    data = b""
    while len(data) < n:
        ready, _, _ = select.select([fd], [], [], 2.0)
        assert ready, f"timed out after {len(data)} of {n} bytes"
        data += os.read(fd, n - len(data))
    return data


def sdk_sync_write(port, protocol: float, address: int, size: int, goals: list[tuple[int, int]], master: int) -> bytes:
    handler = sdk.PacketHandler(protocol)
    group = sdk.GroupSyncWrite(port, handler, address, size)
    for dxl_id, value in goals:
        data = [sdk.DXL_LOBYTE(sdk.DXL_LOWORD(value)), sdk.DXL_HIBYTE(sdk.DXL_LOWORD(value)),
                sdk.DXL_LOBYTE(sdk.DXL_HIWORD(value)), sdk.DXL_HIBYTE(sdk.DXL_HIWORD(value))][:size]
        assert group.addParam(dxl_id, data)
    assert group.txPacket() == sdk.COMM_SUCCESS
    expected = (14 if protocol == 2.0 else 8) + (size + 1) * len(goals)
    return read_exactly(master, expected)


@pytest.mark.parametrize("gait", [gait_wave, gait_random])
def test_protocol2_sync_write_matches_the_sdk(pty_port, gait):
    port, master = pty_port
    p = PROFILES["dxl-x"]
    target = get_target("dynamixel2")
    units = target.to_units(gait(p, 25), p)
    ids = list(p.controller.channels)
    for row in units:
        ours = target.encode_frame(row, p)
        theirs = sdk_sync_write(port, 2.0, 116, 4, list(zip(ids, row.tolist(), strict=True)), master)
        assert ours == theirs


def test_protocol2_extreme_goals_match_the_sdk(pty_port):
    port, master = pty_port
    goals = [(1, 0), (2, 4095), (3, 2048), (252, 1), (7, 0xFFF)]
    assert dxl.sync_write_goal_position2(goals) == sdk_sync_write(port, 2.0, 116, 4, goals, master)


@pytest.mark.parametrize("gait", [gait_wave, gait_random])
def test_protocol1_sync_write_matches_the_sdk(pty_port, gait):
    port, master = pty_port
    p = PROFILES["ax12"]
    target = get_target("dynamixel1")
    units = target.to_units(gait(p, 25), p)
    ids = list(p.controller.channels)
    for row in units:
        ours = target.encode_frame(row, p)
        assert ours == sdk_sync_write(port, 1.0, 30, 2, list(zip(ids, row.tolist(), strict=True)), master)


@pytest.mark.parametrize("dxl_id", [1, 17, dxl.BROADCAST_ID])
def test_torque_enable_matches_the_sdk(pty_port, dxl_id):
    port, master = pty_port
    for protocol, ours, address in ((2.0, dxl.torque_enable2, 64), (1.0, dxl.torque_enable1, 24)):
        for on in (True, False):
            handler = sdk.PacketHandler(protocol)
            assert handler.write1ByteTxOnly(port, dxl_id, address, int(on)) == sdk.COMM_SUCCESS
            packet = ours(dxl_id, on)
            assert read_exactly(master, len(packet)) == packet


def test_read_present_position_request_matches_the_sdk(pty_port):
    port, master = pty_port
    handler = sdk.PacketHandler(2.0)
    assert handler.readTx(port, 3, 132, 4) == sdk.COMM_SUCCESS
    packet = dxl.read2(3, dxl.X_PRESENT_POSITION, 4)
    assert read_exactly(master, len(packet)) == packet

# ROBOTIS Dynamixel Protocol 2.0 and 1.0 (ROBOTIS e-Manual).
#
# Protocol 2.0 (X series, MX 2.0, PRO):
#   packet := FF FF FD 00 id len_lo len_hi inst param* crc_lo crc_hi
#   len    := (number of inst + param bytes after stuffing) + 2
#   crc    := CRC-16/UMTS (poly 0x8005, init 0, no reflection, no xorout) of FF..last param, after stuffing
#   stuff  := in inst..params, every FF FF FD is followed by an inserted FD
#   status := FF FF FD 00 id len 55 err param* crc     err bit 7 = alert, bits 0-6 = error number
#   Sync Write := id FE, inst 83, params addr_lo addr_hi size_lo size_hi (id data[size])*
# Protocol 1.0 (AX-12A, MX 1.0):
#   packet := FF FF id len inst param* chk,  len = params + 2,  chk = ~(id + len + inst + params) & 0xFF
#   status := FF FF id len err param* chk    err: bit flags (see ERROR1_BITS)
#   Sync Write := id FE, inst 83, params addr size (id data[size])*
"""Dynamixel instruction packets, CRC-16, byte stuffing and status parsing for both protocols.

Values are little-endian; negative values (extended position modes) are two's complement.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

BROADCAST_ID = 0xFE
HEADER2 = b"\xff\xff\xfd\x00"
HEADER1 = b"\xff\xff"

PING = 0x01
READ = 0x02
WRITE = 0x03
REG_WRITE = 0x04
ACTION = 0x05
FACTORY_RESET = 0x06
REBOOT = 0x08
CLEAR = 0x10
STATUS = 0x55
SYNC_READ = 0x82
SYNC_WRITE = 0x83
BULK_READ = 0x92
BULK_WRITE = 0x93

# X-series control table (Protocol 2.0)
X_OPERATING_MODE = 11
X_STATUS_RETURN_LEVEL = 68
X_TORQUE_ENABLE = 64
X_HARDWARE_ERROR_STATUS = 70
X_PROFILE_ACCELERATION = 108
X_PROFILE_VELOCITY = 112
X_GOAL_POSITION = 116
X_PRESENT_POSITION = 132
X_GOAL_SIZE = 4

# AX-12A control table (Protocol 1.0)
AX_TORQUE_ENABLE = 24
AX_GOAL_POSITION = 30
AX_PRESENT_POSITION = 36
AX_GOAL_SIZE = 2

ERROR2_NUMBERS: dict[int, str] = {
    1: "result fail",
    2: "instruction error",
    3: "CRC error",
    4: "data range error",
    5: "data length error",
    6: "data limit error",
    7: "access error",
}
ERROR1_BITS: dict[int, str] = {
    0: "input voltage error",
    1: "angle limit error",
    2: "overheating error",
    3: "range error",
    4: "checksum error",
    5: "overload error",
    6: "instruction error",
}


class PacketError(ValueError):
    """A received packet is malformed: bad header, length, CRC/checksum or instruction."""


def _crc_table() -> tuple[int, ...]:
    table = []
    for i in range(256):
        crc = i << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
        table.append(crc)
    return tuple(table)


_CRC_TABLE = _crc_table()


def crc16(data: Iterable[int], crc: int = 0) -> int:
    """CRC-16/UMTS as Protocol 2.0 uses it (check value of b'123456789' is 0xFEE8)."""
    for byte in data:
        crc = ((crc << 8) & 0xFFFF) ^ _CRC_TABLE[((crc >> 8) ^ byte) & 0xFF]
    return crc


def stuff(payload: bytes) -> bytes:
    """Byte stuffing of the instruction and parameters: an FD after every FF FF FD."""
    out = bytearray()
    for byte in payload:
        out.append(byte)
        if byte == 0xFD and len(out) >= 3 and out[-3] == 0xFF and out[-2] == 0xFF:
            out.append(0xFD)
    return bytes(out)


def unstuff(payload: bytes) -> bytes:
    """Undo ``stuff``: drop the FD that follows each FF FF FD."""
    out = bytearray()
    i = 0
    while i < len(payload):
        byte = payload[i]
        out.append(byte)
        i += 1
        stuffed = byte == 0xFD and len(out) >= 3 and out[-3] == 0xFF and out[-2] == 0xFF
        if stuffed and i < len(payload) and payload[i] == 0xFD:
            i += 1
    return bytes(out)


def value_bytes(value: int, size: int) -> bytes:
    """``value`` as ``size`` little-endian bytes, two's complement when negative."""
    lo, hi = -(1 << (8 * size - 1)), (1 << (8 * size)) - 1
    if not lo <= value <= hi:
        raise ValueError(f"value {value} does not fit in {size} bytes")
    return (value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")


def _check_id(dxl_id: int, top: int) -> None:
    if not 0 <= dxl_id <= top and dxl_id != BROADCAST_ID:
        raise ValueError(f"Dynamixel ID {dxl_id} must be 0-{top} or broadcast {BROADCAST_ID}")


# ---------------------------------------------------------------------------- Protocol 2.0


def packet2(dxl_id: int, instruction: int, params: bytes = b"") -> bytes:
    """A Protocol 2.0 packet, stuffed, with its length and CRC-16 filled in."""
    _check_id(dxl_id, 252)
    body = stuff(bytes((instruction,)) + params)
    length = len(body) + 2
    head = HEADER2 + bytes((dxl_id, length & 0xFF, length >> 8))
    crc = crc16(head + body)
    return head + body + bytes((crc & 0xFF, crc >> 8))


def ping2(dxl_id: int) -> bytes:
    return packet2(dxl_id, PING)


def read2(dxl_id: int, address: int, length: int) -> bytes:
    """Read ``length`` bytes from ``address``; the status packet's params hold the data."""
    return packet2(dxl_id, READ, value_bytes(address, 2) + value_bytes(length, 2))


def write2(dxl_id: int, address: int, data: bytes) -> bytes:
    return packet2(dxl_id, WRITE, value_bytes(address, 2) + bytes(data))


def write2_value(dxl_id: int, address: int, value: int, size: int) -> bytes:
    return write2(dxl_id, address, value_bytes(value, size))


def torque_enable2(dxl_id: int, on: bool = True) -> bytes:
    """Write Torque Enable (X series address 64); ``dxl_id`` may be the broadcast ID."""
    return write2_value(dxl_id, X_TORQUE_ENABLE, int(on), 1)


def sync_write2(address: int, size: int, items: Sequence[tuple[int, bytes]]) -> bytes:
    """Sync Write of ``size`` bytes at ``address`` to several IDs: items of (id, data)."""
    params = bytearray(value_bytes(address, 2) + value_bytes(size, 2))
    for dxl_id, data in items:
        _check_id(dxl_id, 252)
        if len(data) != size:
            raise ValueError(f"Sync Write data for ID {dxl_id} must be {size} bytes")
        params.append(dxl_id)
        params += data
    return packet2(BROADCAST_ID, SYNC_WRITE, bytes(params))


def sync_write2_values(address: int, size: int, items: Sequence[tuple[int, int]]) -> bytes:
    """Sync Write of integer values: items of (id, value)."""
    return sync_write2(address, size, [(i, value_bytes(v, size)) for i, v in items])


def sync_write_goal_position2(items: Sequence[tuple[int, int]]) -> bytes:
    """Sync Write of Goal Position (X series: address 116, 4 bytes) to (id, ticks) pairs."""
    return sync_write2_values(X_GOAL_POSITION, X_GOAL_SIZE, items)


def status2(dxl_id: int, error: int = 0, params: bytes = b"") -> bytes:
    """A status packet as a servo sends it (for the virtual controller and tests)."""
    return packet2(dxl_id, STATUS, bytes((error,)) + params)


@dataclass(frozen=True)
class Status:
    """A parsed status packet: the servo's ID, its error byte and the returned parameters."""

    id: int
    error: int
    params: bytes

    def value(self, signed: bool = False) -> int:
        """The params as one little-endian integer (e.g. a Read of Present Position)."""
        return int.from_bytes(self.params, "little", signed=signed)


def packet2_length(buffer: bytes) -> int | None:
    """Total length of the Protocol 2.0 packet at the start of ``buffer`` (None until 7 bytes)."""
    if len(buffer) < 7:
        return None
    if buffer[:4] != HEADER2:
        raise PacketError(f"not a Protocol 2.0 header: {buffer[:4].hex(' ')}")
    return 7 + (buffer[5] | buffer[6] << 8)


def parse_status2(packet: bytes) -> Status:
    """A whole Protocol 2.0 status packet: CRC checked on the bytes as received, then unstuffed."""
    total = packet2_length(packet)
    if total is None or len(packet) != total:
        raise PacketError(f"status packet length {len(packet)} does not match its LEN field")
    crc = crc16(packet[:-2])
    if crc != (packet[-2] | packet[-1] << 8):
        raise PacketError(f"status packet CRC mismatch (computed {crc:04X})")
    body = unstuff(packet[7:-2])
    if len(body) < 2 or body[0] != STATUS:
        raise PacketError("not a status packet (instruction 0x55 expected)")
    return Status(packet[4], body[1], bytes(body[2:]))


def error2_names(error: int) -> list[str]:
    """Names in a Protocol 2.0 error byte: the error number and the hardware-alert bit."""
    names = []
    if error & 0x7F:
        names.append(ERROR2_NUMBERS.get(error & 0x7F, f"error {error & 0x7F}"))
    if error & 0x80:
        names.append("hardware alert (read Hardware Error Status, address 70)")
    return names


# ---------------------------------------------------------------------------- Protocol 1.0


def checksum1(body: Iterable[int]) -> int:
    """Protocol 1.0 checksum of id, length, instruction/error and params."""
    return ~sum(body) & 0xFF


def packet1(dxl_id: int, instruction: int, params: bytes = b"") -> bytes:
    _check_id(dxl_id, 253)
    body = bytes((dxl_id, len(params) + 2, instruction)) + params
    if body[1] > 0xFF:
        raise ValueError("Protocol 1.0 packet too long")
    return HEADER1 + body + bytes((checksum1(body),))


def ping1(dxl_id: int) -> bytes:
    return packet1(dxl_id, PING)


def read1(dxl_id: int, address: int, length: int) -> bytes:
    return packet1(dxl_id, READ, bytes((address, length)))


def write1(dxl_id: int, address: int, data: bytes) -> bytes:
    return packet1(dxl_id, WRITE, bytes((address,)) + bytes(data))


def write1_value(dxl_id: int, address: int, value: int, size: int) -> bytes:
    return write1(dxl_id, address, value_bytes(value, size))


def torque_enable1(dxl_id: int, on: bool = True) -> bytes:
    """Write Torque Enable (AX-12A address 24)."""
    return write1_value(dxl_id, AX_TORQUE_ENABLE, int(on), 1)


def sync_write1(address: int, size: int, items: Sequence[tuple[int, bytes]]) -> bytes:
    params = bytearray((address, size))
    for dxl_id, data in items:
        _check_id(dxl_id, 253)
        if len(data) != size:
            raise ValueError(f"Sync Write data for ID {dxl_id} must be {size} bytes")
        params.append(dxl_id)
        params += data
    return packet1(BROADCAST_ID, SYNC_WRITE, bytes(params))


def sync_write1_values(address: int, size: int, items: Sequence[tuple[int, int]]) -> bytes:
    return sync_write1(address, size, [(i, value_bytes(v, size)) for i, v in items])


def sync_write_goal_position1(items: Sequence[tuple[int, int]]) -> bytes:
    """Sync Write of Goal Position (AX-12A: address 30, 2 bytes) to (id, ticks) pairs."""
    return sync_write1_values(AX_GOAL_POSITION, AX_GOAL_SIZE, items)


def packet1_length(buffer: bytes) -> int | None:
    """Total length of the Protocol 1.0 packet at the start of ``buffer`` (None until 4 bytes)."""
    if len(buffer) < 4:
        return None
    if buffer[:2] != HEADER1:
        raise PacketError(f"not a Protocol 1.0 header: {buffer[:2].hex(' ')}")
    return 4 + buffer[3]


def parse_status1(packet: bytes) -> Status:
    """A whole Protocol 1.0 status packet, checksum verified."""
    total = packet1_length(packet)
    if total is None or len(packet) != total or total < 6:
        raise PacketError(f"status packet length {len(packet)} does not match its LEN field")
    if checksum1(packet[2:-1]) != packet[-1]:
        raise PacketError("status packet checksum mismatch")
    return Status(packet[2], packet[4], bytes(packet[5:-1]))


def error1_names(error: int) -> list[str]:
    return [name for bit, name in ERROR1_BITS.items() if error >> bit & 1]

# Hiwonder / LewanSoul LX-16A bus servo protocol (from the lewansoul-lx16a and lx16a libraries).
#
#   packet := 55 55 id len cmd param* chk      len = params + 3, chk = ~(id + len + cmd + params) & 0xFF
#   MOVE_TIME_WRITE (1): pos_lo pos_hi t_lo t_hi    pos 0-1000 over 0-240 deg (500 = centre), t 0-30000 ms
#   MOVE_TIME_WAIT_WRITE (7) then MOVE_START (11) to broadcast FE: a synchronised start
#   POS_READ (28) -> 55 55 id 05 1C lo hi chk (signed position);  half-duplex TTL 115200 8N1
#   LOAD_OR_UNLOAD_WRITE (31): one parameter, 0 = unload (motor off, no torque), 1 = load; no reply.
#     Not in shared/reference; from maximkulkin/lewansoul-lx16a, lewansoul-lx16a/lewansoul_lx16a.py
#     (SERVO_LOAD_OR_UNLOAD_WRITE = 31; motor_on sends 1, motor_off 0) and ethanlipson/PyLX-16A,
#     lx16a.py (loadOrUnloadWrite: 55 55 id 04 1F power chk, 0 power down, 1 power on).
"""LX-16A packets and replies. Writes are not acknowledged."""

from __future__ import annotations

from dataclasses import dataclass

HEADER = b"\x55\x55"
BROADCAST_ID = 0xFE
MOVE_TIME_WRITE = 1
MOVE_TIME_READ = 2
MOVE_TIME_WAIT_WRITE = 7
MOVE_START = 11
MOVE_STOP = 12
POS_READ = 28
LOAD_OR_UNLOAD_WRITE = 31
LED_ERROR_READ = 36
MAX_POSITION = 1000
MAX_TIME_MS = 30000
LED_ERRORS = {1: "over temperature", 2: "over voltage", 4: "locked rotor"}


def checksum(body: bytes) -> int:
    return ~sum(body) & 0xFF


def packet(servo_id: int, command: int, params: bytes = b"") -> bytes:
    """One packet with its length and checksum filled in."""
    if not 0 <= servo_id <= 0xFE:
        raise ValueError(f"LX-16A ID {servo_id} must be 0-254")
    body = bytes((servo_id, len(params) + 3, command)) + params
    return HEADER + body + bytes((checksum(body),))


def _move_params(position: int, time_ms: int) -> bytes:
    if not 0 <= position <= MAX_POSITION:
        raise ValueError(f"LX-16A position {position} must be 0-{MAX_POSITION}")
    if not 0 <= time_ms <= MAX_TIME_MS:
        raise ValueError(f"LX-16A move time {time_ms} ms must be 0-{MAX_TIME_MS}")
    return position.to_bytes(2, "little") + time_ms.to_bytes(2, "little")


def move_time_write(servo_id: int, position: int, time_ms: int) -> bytes:
    """Move to ``position`` in ``time_ms`` now."""
    return packet(servo_id, MOVE_TIME_WRITE, _move_params(position, time_ms))


def move_time_wait_write(servo_id: int, position: int, time_ms: int) -> bytes:
    """Load a move that starts on the next MOVE_START."""
    return packet(servo_id, MOVE_TIME_WAIT_WRITE, _move_params(position, time_ms))


def move_start(servo_id: int = BROADCAST_ID) -> bytes:
    return packet(servo_id, MOVE_START)


def load_or_unload(servo_id: int, load: bool) -> bytes:
    """LOAD_OR_UNLOAD_WRITE: motor power on (``load``) or off, the LX-16A's torque enable.

    ``55 55 id 04 1F 01|00 chk``; ID 1 unload is ``55 55 01 04 1F 00 DB``.
    """
    return packet(servo_id, LOAD_OR_UNLOAD_WRITE, bytes((int(bool(load)),)))


def pos_read(servo_id: int) -> bytes:
    return packet(servo_id, POS_READ)


def led_error_read(servo_id: int) -> bytes:
    return packet(servo_id, LED_ERROR_READ)


@dataclass(frozen=True)
class Reply:
    id: int
    command: int
    params: bytes


def parse_reply(data: bytes) -> Reply:
    """A whole reply packet, checksum verified."""
    if len(data) < 6 or data[:2] != HEADER or data[3] != len(data) - 3:
        raise ValueError(f"malformed LX-16A reply {data.hex(' ')}")
    if checksum(data[2:-1]) != data[-1]:
        raise ValueError("LX-16A reply checksum mismatch")
    return Reply(data[2], data[4], bytes(data[5:-1]))


def parse_position(data: bytes) -> int:
    """The POS_READ reply: the position (signed, may go slightly below 0 or above 1000)."""
    reply = parse_reply(data)
    if reply.command != POS_READ or len(reply.params) != 2:
        raise ValueError("not a POS_READ reply")
    return int.from_bytes(reply.params, "little", signed=True)

"""Receive-side parsers for every wire protocol gaitc speaks, written as a controller reads its line.

This module is deliberately independent of ``gaitc.targets`` and ``gaitc.protocols``: it shares no
code with the encoders (its own CRC-7 as a polynomial division and CRC-16 bit by bit, where the
encoders shift a register and read a table; its own checksums and framing), so that a mistake in one
side is caught by the other in the end-to-end tests. Each ``*Framer`` is a byte-at-a-time (or
buffered) state machine: ``feed(data) -> list[Packet]``. Malformed input is reported as an error
packet and the framer resynchronises the way the device would; nothing raises.

Grammars (see ``/shared/reference/servo-protocols.md``; hex in transmission order):

- Maestro compact:  ``cmd data...`` (cmd has the MSB set, data bytes 0..0x7F; 14-bit values ``lo, hi``)
- Maestro Pololu:   ``AA dev cmd&0x7F data...``;  Mini SSC inside a Maestro: ``FF addr value``
- Maestro CRC-7:    one byte after each compact/Pololu command (never after Mini SSC)
- Mini SSC II:      ``FF servo position`` (255 is the sync byte; servo and position 0..254)
- SSC-32:           ASCII ``#<ch>P<pw>[S<spd>]...[T<ms>]`` CR; ``Q`` CR; ``QP<ch>`` CR; ESC cancels
- Dynamixel 2.0:    ``FF FF FD 00 ID LEN_L LEN_H INST PARAM... CRC_L CRC_H`` (CRC-16/UMTS, stuffing)
- Dynamixel 1.0:    ``FF FF ID LEN INST PARAM... CHK`` (CHK = ~sum & 0xFF)
- LX-16A:           ``55 55 ID LEN CMD PARAM... CHK``
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

# --------------------------------------------------------------------------------------------------
# checksums (own implementations: bitwise, no tables shared with the encoders)


def crc7_maestro(data: bytes) -> int:
    """Pololu Maestro CRC-7 as the polynomial division it is: the message's bits (each byte least
    significant bit first) times x^7, divided by x^7 + x^3 + 1; the remainder's x^6 .. x^0
    coefficients are the CRC's bits 0 .. 6. (The encoder shifts a reflected register instead.)"""
    bits = [(b >> i) & 1 for b in data for i in range(8)] + [0] * 7
    divisor = (1, 0, 0, 0, 1, 0, 0, 1)  # x^7 + x^3 + 1, highest power first
    for i in range(len(bits) - 7):
        if bits[i]:
            for j, d in enumerate(divisor):
                bits[i + j] ^= d
    return sum(bit << k for k, bit in enumerate(bits[-7:]))


def crc16_dxl(data: bytes) -> int:
    """CRC-16/UMTS (poly 0x8005, init 0, MSB first, no reflection, no final XOR), bit by bit."""
    crc = 0
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def checksum_inverted_sum(data: bytes) -> int:
    """Dynamixel 1.0 and LX-16A checksum: the bitwise NOT of the byte sum, low 8 bits."""
    return (~sum(data)) & 0xFF


# --------------------------------------------------------------------------------------------------


@dataclass
class Packet:
    """One decoded unit of a protocol stream.

    kind: ``command`` (Maestro / Mini SSC / SSC-32 command), ``instruction`` (bus packet to a servo),
          ``status`` (bus reply packet), or ``error`` (``data["error"]`` is ``checksum``, ``malformed``
          or ``protocol`` and ``data["detail"]`` says what was wrong)
    data: the decoded fields; key names follow the reference vectors (``channel``, ``target_qus``...)
    raw:  the bytes this packet was decoded from
    """

    kind: str
    data: dict = field(default_factory=dict)
    raw: bytes = b""

    @property
    def name(self) -> str:
        return str(self.data.get("cmd") or self.data.get("error") or self.kind)


def _error(error: str, detail: str, raw: bytes | bytearray = b"", **more: object) -> Packet:
    return Packet("error", {"error": error, "detail": detail, **more}, bytes(raw))


# --------------------------------------------------------------------------------------------------
# Pololu Maestro: compact, Pololu and Mini SSC protocols on one line, optional CRC-7

# command byte -> (name, its data fields in order as (field, bytes): 1 = one data byte, 2 = a 14-bit
# value as lo, hi; None = Set Multiple Targets: count, first channel, then count 14-bit targets)
MAESTRO_COMMANDS: dict[int, tuple[str, tuple[tuple[str, int], ...] | None]] = {
    0x84: ("set_target", (("channel", 1), ("target_qus", 2))),
    0x87: ("set_speed", (("channel", 1), ("speed", 2))),
    0x89: ("set_acceleration", (("channel", 1), ("acceleration", 2))),
    0x8A: ("set_pwm", (("on_time", 2), ("period", 2))),
    0x90: ("get_position", (("channel", 1),)),
    0x93: ("get_moving_state", ()),
    0x9F: ("set_multiple_targets", None),
    0xA1: ("get_errors", ()),
    0xA2: ("go_home", ()),
    0xA4: ("stop_script", ()),
    0xA7: ("restart_script", (("subroutine", 1),)),
    0xA8: ("restart_script_with_parameter", (("subroutine", 1), ("parameter", 2))),
    0xAE: ("get_script_status", ()),
}


def _u14(lo: int, hi: int) -> int:
    return lo | (hi << 7)


def _maestro_length(cmd: int) -> int | None:
    """Data bytes after the command byte (None: Set Multiple Targets, whose first data byte says)."""
    fields = MAESTRO_COMMANDS[cmd][1]
    return None if fields is None else sum(width for _, width in fields)


def _maestro_fields(cmd: int, data: bytes) -> dict:
    name, fields = MAESTRO_COMMANDS[cmd]
    out: dict = {"cmd": name}
    if fields is None:
        n = data[0]
        out.update(first_channel=data[1], targets_qus=[_u14(data[2 + 2 * k], data[3 + 2 * k]) for k in range(n)])
        return out
    at = 0
    for field_name, width in fields:
        out[field_name] = data[at] if width == 1 else _u14(data[at], data[at + 1])
        at += width
    return out


def _to_header(buf: bytearray, header: bytes, out: list[Packet], spare: int | None = None) -> bool:
    """Drop what comes before the first ``header`` in ``buf`` (as one ``malformed`` packet in ``out``);
    True when ``buf`` now starts with it. Without one, False, and the bytes at the end that could
    begin a header are kept for the next feed. ``spare``: a byte that, repeated after the header,
    is one more sync byte rather than the packet's first (the header starts at the last of them)."""
    i = buf.find(header)
    if i < 0:
        keep = next((k for k in range(len(header) - 1, 0, -1) if buf.endswith(header[:k])), 0)
        if len(buf) > keep:
            out.append(_error("malformed", "bytes outside a packet", buf[: len(buf) - keep]))
            del buf[: len(buf) - keep]
        return False
    while spare is not None and i + len(header) < len(buf) and buf[i + len(header)] == spare:
        i += 1
    if i > 0:
        out.append(_error("malformed", "bytes outside a packet", buf[:i]))
        del buf[:i]
    return True


class Framer(Protocol):
    """Splits one protocol's byte stream into packets (bytes may come in any pieces)."""

    def feed(self, data: bytes) -> list[Packet]: ...


class MaestroFramer:
    """A Maestro's serial parser: compact, Pololu (``AA dev``) and Mini SSC commands, any order.

    crc:     expect a CRC-7 byte after each compact/Pololu command (the controller's "CRC" setting)
    device:  this controller's Pololu-protocol device number; commands for other numbers are skipped
    mini_ssc_offset: Mini SSC address of channel 0

    As on the device, a data byte where a command byte was expected, a command cut short by a new
    command byte, or an unknown command is a *protocol* error (error bit 4); a bad CRC is a
    *checksum* error (bit 3). A lone ``AA`` at the very start is the baud-detection byte.
    """

    def __init__(self, crc: bool = False, device: int = 12, mini_ssc_offset: int = 0) -> None:
        self.crc = crc
        self.device = device
        self.mini_ssc_offset = mini_ssc_offset
        self._reset()
        self._packets = 0  # commands decoded so far (a lone AA is baud detection only before any)

    def _reset(self) -> None:
        self._state = "idle"  # idle | dev | pcmd | data | crc | ssc
        self._raw = bytearray()
        self._cmd = 0
        self._need: int | None = 0
        self._data = bytearray()
        self._dev: int | None = None

    def feed(self, data: bytes) -> list[Packet]:
        out: list[Packet] = []
        for b in data:
            self._byte(b, out)
        return out

    def _byte(self, b: int, out: list[Packet]) -> None:
        if self._state == "ssc":
            if b == 0xFF:  # a sync byte inside a Mini SSC packet: that packet is lost
                out.append(_error("malformed", "Mini SSC packet cut short by a new sync byte", self._raw))
                self._reset()
                self._state = "ssc"
                self._raw.append(b)
                return
            self._raw.append(b)
            self._data.append(b)
            if len(self._data) == 2:
                addr, value = self._data
                out.append(
                    Packet(
                        "command",
                        {"cmd": "mini_ssc", "channel_address": addr, "target8": value,
                         "channel": addr - self.mini_ssc_offset},
                        bytes(self._raw),
                    )
                )
                self._reset()
            return
        if b & 0x80:
            if self._state == "dev" and self._raw == b"\xaa" and self._packets == 0:
                # "AA" then a command byte, before anything else: AA was the baud-detection byte
                out.append(Packet("command", {"cmd": "baud_detect"}, bytes(self._raw)))
                self._reset()
            elif self._state != "idle":
                out.append(_error("protocol", f"command 0x{b:02X} arrived before the previous one was "
                                  "complete", self._raw))
                self._reset()
            self._raw.append(b)
            if b == 0xFF:
                self._state = "ssc"
            elif b == 0xAA:
                self._state = "dev"
            else:
                self._start(b, out)
            return
        # a data byte
        self._raw.append(b)
        if self._state == "idle":
            out.append(_error("protocol", f"data byte 0x{b:02X} where a command byte was expected",
                              self._raw))
            self._reset()
        elif self._state == "dev":
            self._dev = b
            self._state = "pcmd"
        elif self._state == "pcmd":
            self._start(b | 0x80, out)
        elif self._state == "data":
            self._data.append(b)
            if self._cmd == 0x9F and len(self._data) == 1:
                self._need = 2 + 2 * b
            if len(self._data) == self._need:
                if self.crc:
                    self._state = "crc"
                else:
                    self._finish(out)
        elif self._state == "crc":
            expected = crc7_maestro(bytes(self._raw[:-1]))
            if b != expected:
                out.append(_error("checksum", f"CRC-7 0x{b:02X}, expected 0x{expected:02X}", self._raw,
                                  cmd=MAESTRO_COMMANDS[self._cmd][0]))
                self._reset()
            else:
                self._finish(out)

    def _start(self, cmd: int, out: list[Packet]) -> None:
        if cmd not in MAESTRO_COMMANDS:
            out.append(_error("protocol", f"unknown command 0x{cmd:02X}", self._raw))
            self._reset()
            return
        self._cmd = cmd
        self._need = _maestro_length(cmd)
        self._data = bytearray()
        self._state = "data"
        if self._need == 0:
            if self.crc:
                self._state = "crc"
            else:
                self._finish(out)

    def _finish(self, out: list[Packet]) -> None:
        fields = _maestro_fields(self._cmd, bytes(self._data))
        if self._dev is not None:
            fields["device"] = self._dev
        if self.crc:
            fields["crc"] = True
        if self._dev is None or self._dev == self.device:
            out.append(Packet("command", fields, bytes(self._raw)))
        else:
            out.append(Packet("command", {**fields, "cmd": "other_device"}, bytes(self._raw)))
        self._packets += 1
        self._reset()


def maestro_u16_le(value: int) -> bytes:
    """A Maestro reply value (Get Position, Get Errors): two 8-bit bytes, low byte first."""
    return bytes((value & 0xFF, (value >> 8) & 0xFF))


# --------------------------------------------------------------------------------------------------
# Scott Edwards Mini SSC II


class MiniSscFramer:
    """``FF servo position``: servo and position 0..254; a 255 anywhere starts a new packet.

    servo_base: 0 for the default unit, 8 with the "I" jumper (outputs 0..7 answer to servos 8..15).
    """

    def __init__(self, servo_base: int = 0) -> None:
        self.servo_base = servo_base
        self._buf = bytearray()
        self._noise = bytearray()

    def feed(self, data: bytes) -> list[Packet]:
        out: list[Packet] = []
        for b in data:
            if b == 0xFF:
                if self._noise:
                    out.append(_error("malformed", "bytes outside a packet (no sync byte)", self._noise))
                    self._noise = bytearray()
                if self._buf:
                    out.append(_error("malformed", "packet cut short by a new sync byte", self._buf))
                self._buf = bytearray([b])
            elif not self._buf:
                self._noise.append(b)
            else:
                self._buf.append(b)
                if len(self._buf) == 3:
                    servo, position = self._buf[1], self._buf[2]
                    out.append(Packet("command", {"cmd": "position", "servo": servo, "position": position,
                                                  "channel": servo - self.servo_base}, bytes(self._buf)))
                    self._buf = bytearray()
        return out


# --------------------------------------------------------------------------------------------------
# Lynxmotion SSC-32 (ASCII lines)

SSC32_MAX_LINE = 2048


def parse_ssc32_line(text: str) -> dict:
    """One SSC-32 command line (without the CR) -> fields; raises ValueError when malformed.

    ``#<ch>P<pw>[S<spd>]`` groups then an optional ``T<ms>``: {"cmd": "move", "moves": [[ch, pw,
    spd|None]], "time_ms": ms|None}; ``Q``: query_movement; ``QP<ch>``: query_pulse; ``#<ch>PO<n>``
    offset; ``STOP <ch>``. Spaces are ignored and case does not matter, as on the device.
    """
    s = "".join(text.split()).upper()
    if not s:
        raise ValueError("empty command line")
    if s == "Q":
        return {"cmd": "query_movement"}
    if s.startswith("QP"):
        chans = s[2:]
        if not chans.isdigit():
            raise ValueError(f"QP needs a channel number, got {text!r}")
        return {"cmd": "query_pulse", "channel": int(chans)}
    if s.startswith("STOP"):
        if not s[4:].isdigit():
            raise ValueError(f"STOP needs a channel number, got {text!r}")
        return {"cmd": "stop", "channel": int(s[4:])}
    if not s.startswith("#"):
        raise ValueError(f"unknown command {text!r}")
    moves: list[list[int | None]] = []
    time_ms: int | None = None
    i = 0
    n = len(s)

    def number(at: int, signed: bool = False) -> tuple[int, int]:
        j = at
        if signed and j < n and s[j] in "+-":
            j += 1
        k = j
        while k < n and s[k].isdigit():
            k += 1
        if k == j:
            raise ValueError(f"expected a number at column {at + 1} of {text!r}")
        return int(s[at:k]), k

    while i < n:
        c = s[i]
        if c == "#":
            if time_ms is not None:
                raise ValueError(f"T must come last in {text!r}")
            ch, i = number(i + 1)
            if i + 1 < n and s[i] == "P" and s[i + 1] == "O":
                off, i = number(i + 2, signed=True)
                if moves or i < n:
                    raise ValueError(f"an offset command stands alone: {text!r}")
                return {"cmd": "offset", "channel": ch, "offset_us": off}
            if i >= n or s[i] != "P":
                raise ValueError(f"expected P after #{ch} in {text!r}")
            pw, i = number(i + 1)
            spd = None
            if i < n and s[i] == "S":
                spd, i = number(i + 1)
            moves.append([ch, pw, spd])
        elif c == "T":
            if not moves or time_ms is not None:
                raise ValueError(f"T without a move in {text!r}")
            time_ms, i = number(i + 1)
        else:
            raise ValueError(f"unexpected {c!r} at column {i + 1} of {text!r}")
    return {"cmd": "move", "moves": moves, "time_ms": time_ms}


class Ssc32Framer:
    """Collect ASCII up to CR; ESC (0x1B) cancels the line; LF and NUL are ignored."""

    def __init__(self) -> None:
        self._line = bytearray()
        self._overflow = False

    def feed(self, data: bytes) -> list[Packet]:
        out: list[Packet] = []
        for b in data:
            if b == 0x0D:
                raw = bytes(self._line) + b"\r"
                if self._overflow:
                    out.append(_error("malformed", f"line longer than {SSC32_MAX_LINE} bytes", raw[-64:]))
                elif any(c > 0x7E or (c < 0x20 and c != 0x09) for c in self._line):
                    out.append(_error("malformed", "non-ASCII byte in a command line", raw))
                elif self._line.strip():
                    try:
                        out.append(Packet("command", parse_ssc32_line(self._line.decode("ascii")), raw))
                    except ValueError as exc:
                        out.append(_error("malformed", str(exc), raw))
                self._line = bytearray()
                self._overflow = False
            elif b == 0x1B:
                out.append(Packet("command", {"cmd": "cancel"}, bytes(self._line) + b"\x1b"))
                self._line = bytearray()
                self._overflow = False
            elif b in (0x0A, 0x00):
                continue
            elif len(self._line) >= SSC32_MAX_LINE:
                self._overflow = True
            else:
                self._line.append(b)
        return out


# --------------------------------------------------------------------------------------------------
# ROBOTIS Dynamixel Protocol 2.0

DXL_BROADCAST = 0xFE
DXL2_MAX_LEN = 4096
DXL2_INSTRUCTIONS = {
    0x01: "ping", 0x02: "read", 0x03: "write", 0x04: "reg_write", 0x05: "action",
    0x06: "factory_reset", 0x08: "reboot", 0x10: "clear", 0x55: "status", 0x82: "sync_read",
    0x83: "sync_write", 0x92: "bulk_read", 0x93: "bulk_write",
}


def dxl2_unstuff(body: bytes) -> bytes:
    """Remove the FD stuffed after each ``FF FF FD`` in INST..params; ValueError if one is missing."""
    out = bytearray()
    i = 0
    n = len(body)
    while i < n:
        if body[i : i + 3] == b"\xff\xff\xfd":
            if i + 3 >= n or body[i + 3] != 0xFD:
                raise ValueError("FF FF FD inside the packet without the stuffed FD")
            out += b"\xff\xff\xfd"
            i += 4
        else:
            out.append(body[i])
            i += 1
    return bytes(out)


def dxl2_stuff(body: bytes) -> bytes:
    """Insert FD after each ``FF FF FD`` (used by the emulator for its own status packets)."""
    out = bytearray()
    for b in body:
        out.append(b)
        if len(out) >= 3 and out[-3:] == b"\xff\xff\xfd":
            out.append(0xFD)
    return bytes(out)


def dxl2_status(ident: int, error: int, params: bytes = b"") -> bytes:
    """A Protocol 2.0 status packet, as a servo sends it (stuffed, CRC-16 LE)."""
    body = dxl2_stuff(bytes([0x55, error]) + params)
    length = len(body) + 2
    head = bytes([0xFF, 0xFF, 0xFD, 0x00, ident, length & 0xFF, length >> 8]) + body
    crc = crc16_dxl(head)
    return head + bytes([crc & 0xFF, crc >> 8])


class Dxl2Framer:
    """Find ``FF FF FD 00``, read ID and LEN, check the CRC on the bytes as received, unstuff.

    Instruction packets -> ``instruction`` with ``id``, ``inst`` (code), ``name``, ``params``;
    status packets (0x55) -> ``status`` with ``id``, ``error``, ``params``.
    """

    def __init__(self) -> None:
        self._buf = bytearray()

    def feed(self, data: bytes) -> list[Packet]:
        self._buf += data
        out: list[Packet] = []
        while True:
            pkt = self._next(out)
            if pkt is None:
                return out
            out.append(pkt)

    def _next(self, out: list[Packet]) -> Packet | None:
        buf = self._buf
        if not _to_header(buf, b"\xff\xff\xfd\x00", out):
            return None
        if len(buf) < 7:
            return None
        ident = buf[4]
        length = buf[5] | (buf[6] << 8)
        if length < 3 or length > DXL2_MAX_LEN or ident == 0xFF or ident == 0xFD:
            bad = bytes(buf[:7])
            del buf[:1]
            return _error("malformed", f"impossible header (ID {ident}, LEN {length})", bad)
        total = 7 + length
        if len(buf) < total:
            return None
        raw = bytes(buf[:total])
        del buf[:total]
        crc_rx = raw[-2] | (raw[-1] << 8)
        crc = crc16_dxl(raw[:-2])
        if crc_rx != crc:
            return _error("checksum", f"CRC 0x{crc_rx:04X}, expected 0x{crc:04X}", raw, id=ident)
        try:
            body = dxl2_unstuff(raw[7:-2])
        except ValueError as exc:
            return _error("malformed", str(exc), raw, id=ident)
        inst = body[0]
        if inst == 0x55:
            if len(body) < 2:
                return _error("malformed", "status packet without an error byte", raw, id=ident)
            return Packet("status", {"id": ident, "error": body[1], "params": body[2:]}, raw)
        return Packet(
            "instruction",
            {"id": ident, "inst": inst, "name": DXL2_INSTRUCTIONS.get(inst, f"0x{inst:02X}"),
             "params": body[1:]},
            raw,
        )


def parse_sync_write(params: bytes, addr_size: int) -> tuple[int, int, list[tuple[int, bytes]]]:
    """Sync Write parameters -> (address, data length, [(id, data bytes)]); ValueError if malformed.

    addr_size: 2 for Protocol 2.0 (address and length are 2 bytes LE each), 1 for Protocol 1.0.
    """
    head = 2 * addr_size
    if len(params) < head:
        raise ValueError("Sync Write without address and length")
    if addr_size == 2:
        addr = params[0] | (params[1] << 8)
        size = params[2] | (params[3] << 8)
    else:
        addr, size = params[0], params[1]
    rest = params[head:]
    if size == 0 or len(rest) % (size + 1):
        raise ValueError(f"Sync Write data of {len(rest)} bytes is not a whole number of (ID + {size})")
    items = [(rest[k], bytes(rest[k + 1 : k + 1 + size])) for k in range(0, len(rest), size + 1)]
    return addr, size, items


def le_signed(data: bytes) -> int:
    """Little-endian two's-complement integer (Dynamixel 4-byte goal positions)."""
    return int.from_bytes(data, "little", signed=True)


# --------------------------------------------------------------------------------------------------
# ROBOTIS Dynamixel Protocol 1.0

DXL1_INSTRUCTIONS = {0x01: "ping", 0x02: "read", 0x03: "write", 0x04: "reg_write", 0x05: "action",
                     0x06: "reset", 0x83: "sync_write"}


def dxl1_status(ident: int, error: int, params: bytes = b"") -> bytes:
    """A Protocol 1.0 status packet: ``FF FF ID LEN ERR PARAM... CHK``."""
    body = bytes([ident, len(params) + 2, error]) + params
    return b"\xff\xff" + body + bytes([checksum_inverted_sum(body)])


class _HeaderLenFramer:
    """Shared shape of Protocol 1.0 and LX-16A: ``SYNC SYNC ID LEN ... CHK``, LEN counts from LEN on."""

    sync = 0xFF
    len_extra = 0  # total packet = 4 + LEN - len_extra bytes
    min_len = 2
    max_len = 250
    skip_extra_sync = False  # Protocol 1.0: an ID is never 0xFF, so FF FF FF means a spare sync

    def __init__(self) -> None:
        self._buf = bytearray()

    def _packet(self, raw: bytes) -> Packet:
        """One whole packet with a good checksum, decoded (each protocol's own)."""
        raise NotImplementedError

    def feed(self, data: bytes) -> list[Packet]:
        self._buf += data
        out: list[Packet] = []
        hdr = bytes([self.sync, self.sync])
        while True:
            buf = self._buf
            # extra sync bytes (FF FF FF ID ...) are skipped where the ID is never the sync value
            if not _to_header(buf, hdr, out, self.sync if self.skip_extra_sync else None):
                return out
            if len(buf) < 4:
                return out
            length = buf[3]
            if length < self.min_len or length > self.max_len:
                bad = bytes(buf[:4])
                del buf[:1]
                out.append(_error("malformed", f"impossible length {length}", bad))
                continue
            total = 4 + length - self.len_extra
            if len(buf) < total:
                return out
            raw = bytes(buf[:total])
            del buf[:total]
            chk = checksum_inverted_sum(raw[2:-1])
            if raw[-1] != chk:
                out.append(_error("checksum", f"checksum 0x{raw[-1]:02X}, expected 0x{chk:02X}", raw,
                                  id=raw[2]))
                continue
            out.append(self._packet(raw))


class Dxl1Framer(_HeaderLenFramer):
    """``FF FF ID LEN INST PARAM... CHK`` with LEN = params + 2.

    Instruction packets -> ``instruction`` (``id``, ``inst``, ``name``, ``params``). A status packet
    looks the same on the wire (its INST position holds the error byte).
    """

    sync = 0xFF
    min_len = 2
    skip_extra_sync = True

    def _packet(self, raw: bytes) -> Packet:
        inst = raw[4]
        return Packet(
            "instruction",
            {"id": raw[2], "inst": inst, "name": DXL1_INSTRUCTIONS.get(inst, f"0x{inst:02X}"),
             "params": raw[5:-1]},
            raw,
        )


# --------------------------------------------------------------------------------------------------
# Hiwonder / LewanSoul LX-16A

LX16A_COMMANDS = {1: "move_time_write", 2: "move_time_read", 7: "move_time_wait_write", 11: "move_start",
                  12: "move_stop", 28: "pos_read", 31: "load_or_unload_write", 32: "load_or_unload_read",
                  36: "led_error_read"}


class Lx16aFramer(_HeaderLenFramer):
    """``55 55 ID LEN CMD PARAM... CHK`` with LEN = params + 3 (LEN counts itself, CMD and CHK)."""

    sync = 0x55
    min_len = 3
    len_extra = 1

    def _packet(self, raw: bytes) -> Packet:
        cmd = raw[4]
        params = raw[5:-1]
        fields: dict = {"id": raw[2], "cmd": LX16A_COMMANDS.get(cmd, f"0x{cmd:02X}"), "code": cmd,
                        "params": params}
        if cmd in (1, 7) and len(params) == 4:
            fields.update(position=params[0] | params[1] << 8, time_ms=params[2] | params[3] << 8)
        elif cmd == 28 and len(params) == 2:
            fields.update(position=int.from_bytes(params, "little", signed=True))
        elif cmd == 31 and len(params) == 1:  # 0 = unload (motor off), 1 = load
            fields.update(load=params[0])
        return Packet("command", fields, raw)

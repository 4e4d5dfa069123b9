"""Read-back from the controller while streaming (``--verify``), where the protocol has one.

- Maestro (compact or Pololu protocol): Get Errors (``A1``) every ``interval`` s; the 2-byte reply
  is the error register (it clears on read); any bit set ends the stream.
- Dynamixel 2.0 / 1.0: Sync Write is broadcast and never answered, so a Ping goes to one servo
  after another; the status packet's error byte (2.0: error number and hardware-alert bit; 1.0: the
  error bits) must be 0. Torque Enable writes and the start-pose read are answered the same way.
- Mini SSC II and SSC-32 have no error read-back: ``--verify`` says so and streams without.

Only a real reply counts: a Maestro reply is exactly 2 bytes per Get Errors with no bit set above
the documented ones (0-8); a Dynamixel reply is a whole status packet (header, the pinged ID, the
Ping's parameter count, a good CRC-16 / checksum). Anything else (bytes nobody asked for, a steady
stream of zeros, a wrong length, a bad CRC, another servo's ID) ends the stream as a controller
failure (exit 3): a controller that does not speak the protocol cannot be said to report no error.

Queries go out right after a frame, when the next deadline leaves room; replies are read in the
idle time between frames, so verifying never moves a deadline. A reply that does not come within
``timeout`` s ends the stream too (the controller is not listening).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from gaitc.errors import HardwareError
from gaitc.types import Profile

if TYPE_CHECKING:
    from gaitc.protocols.dynamixel import Status
    from gaitc.stream.transport import Transport

SUPPORTED = ("maestro", "pololu", "dynamixel2", "dynamixel1")
INTERVAL = 0.2  # s between queries
TIMEOUT = 0.5  # s for a reply


class ControllerError(HardwareError):
    """The controller reported an error (or stopped answering)."""

    kind = "controller"


def supported(protocol: str) -> bool:
    return protocol in SUPPORTED


class StatusReader:
    """Splits Dynamixel reply bytes into parsed status packets (host side, ``gaitc.protocols``)."""

    def __init__(self, protocol: str) -> None:
        self.protocol = protocol
        self.buf = bytearray()
        self.bad = 0  # packets with a valid header but a bad CRC/checksum or not a status packet
        self.junk = 0  # bytes outside any packet
        self.last_bad: bytes = b""

    def feed(self, data: bytes) -> list[Status]:
        from gaitc.protocols import dynamixel as dxl

        self.buf += data
        out: list[Status] = []
        header = dxl.HEADER2 if self.protocol == "dynamixel2" else dxl.HEADER1
        length = dxl.packet2_length if self.protocol == "dynamixel2" else dxl.packet1_length
        parse = dxl.parse_status2 if self.protocol == "dynamixel2" else dxl.parse_status1
        while True:
            i = self.buf.find(header)
            if i < 0:
                cut = max(0, len(self.buf) - len(header) + 1)
                self._junk(cut)
                return out
            self._junk(i)
            total = length(bytes(self.buf))
            if total is None or len(self.buf) < total:
                return out
            packet = bytes(self.buf[:total])
            del self.buf[:total]
            try:
                out.append(parse(packet))
            except ValueError:
                self.bad += 1
                self.last_bad = packet[:16]

    def _junk(self, n: int) -> None:
        if n:
            self.junk += n
            self.last_bad = bytes(self.buf[: min(n, 16)])
            del self.buf[:n]


def describe_dxl_error(protocol: str, error: int) -> str:
    from gaitc.protocols import dynamixel as dxl

    names = dxl.error2_names(error) if protocol == "dynamixel2" else dxl.error1_names(error)
    return ", ".join(names) or f"error byte 0x{error:02X}"


@dataclass
class Verifier:
    """Periodic error read-back for one stream (see the module docstring)."""

    profile: Profile
    interval: float = INTERVAL
    timeout: float = TIMEOUT
    queries: int = 0
    replies: int = 0
    _pending_since: float | None = None
    _next: float = 0.0
    _buf: bytearray = field(default_factory=bytearray)
    _ids_turn: int = 0
    _reader: StatusReader | None = None
    _asked: int | None = None  # the ID the pending Ping went to

    def __post_init__(self) -> None:
        self.protocol = self.profile.controller.protocol
        if self.protocol.startswith("dynamixel"):
            self._reader = StatusReader(self.protocol)

    # -- queries

    def query_bytes(self) -> bytes:
        ctrl = self.profile.controller
        if self.protocol in ("maestro", "pololu"):
            from gaitc.protocols import maestro

            return maestro.get_errors(device=ctrl.device if self.protocol == "pololu" else None, crc=ctrl.crc)
        from gaitc.protocols import dynamixel as dxl

        ids = list(self.profile.controller.channels)
        ident = ids[self._ids_turn % len(ids)]
        self._ids_turn += 1
        self._asked = ident
        return dxl.ping2(ident) if self.protocol == "dynamixel2" else dxl.ping1(ident)

    def query_line_bytes(self) -> int:
        """Bytes a query and its reply take on the line (for the budget, per ``interval``)."""
        if self.protocol in ("maestro", "pololu"):
            return len(self.query_bytes()) + 2
        return 10 + 14 if self.protocol == "dynamixel2" else 6 + 6

    def due(self, now: float) -> bool:
        return self._pending_since is None and now >= self._next

    def sent(self, now: float) -> None:
        self.queries += 1
        self._pending_since = now
        self._next = now + self.interval

    @property
    def pending(self) -> bool:
        return self._pending_since is not None

    # -- replies

    def feed(self, data: bytes, now: float) -> None:
        """Reply bytes that arrived; raises ``ControllerError`` when one reports an error."""
        if data:
            if self._reader is not None:
                statuses = self._reader.feed(data)
                if self._reader.junk or self._reader.bad:
                    what = "bytes outside any status packet" if self._reader.junk else \
                        "a status packet with a bad CRC" if self.protocol == "dynamixel2" else \
                        "a status packet with a bad checksum"
                    raise ControllerError(f"the controller sent {what} ({self._reader.last_bad.hex(' ')}): "
                                          f"not a Dynamixel {self.protocol[-1]}.0 status")
                for status in statuses:
                    self._status(status)
            else:
                self._buf += data
                while len(self._buf) >= 2 and self._pending_since is not None:
                    reply, self._buf = bytes(self._buf[:2]), self._buf[2:]
                    self._maestro(reply)
                if self._buf and self._pending_since is None:
                    raise ControllerError(f"the controller sent {len(self._buf)} byte(s) nobody asked for "
                                          f"({bytes(self._buf[:16]).hex(' ')}): not a Get Errors reply")
        if self._pending_since is not None and now - self._pending_since > self.timeout:
            what = "Get Errors" if self.protocol in ("maestro", "pololu") else "a Ping"
            raise ControllerError(f"the controller did not answer {what} within {self.timeout:g} s "
                                  "(is it powered, and is this the right port and baud rate?)")

    def _maestro(self, reply: bytes) -> None:
        from gaitc.protocols import maestro

        self.replies += 1
        self._pending_since = None
        register = maestro.parse_errors(reply)
        if register >> (max(maestro.ERROR_BITS) + 1):
            raise ControllerError(f"the reply {reply.hex(' ')} is not a Get Errors register (bits above "
                                  f"{max(maestro.ERROR_BITS)} are set): is this a Maestro?")
        if register:
            names = ", ".join(maestro.error_names(register)) or "unknown bits"
            raise ControllerError(f"the Maestro reports errors: {names} (error register 0x{register:04X})")

    def _status(self, status: Status) -> None:
        ident = status.id
        if self._pending_since is None:
            raise ControllerError(f"a status packet from ID {ident} that nobody asked for")
        if ident != self._asked:
            raise ControllerError(f"a Ping of servo ID {self._asked} was answered by ID {ident}")
        want = 3 if self.protocol == "dynamixel2" else 0  # model number (2) + firmware (1); 1.0: none
        got = len(status.params)
        if got != want:
            raise ControllerError(f"servo ID {ident} answered a Ping with {got} parameter byte(s), "
                                  f"not {want}: not a Ping status")
        self.replies += 1
        self._pending_since = None
        error = status.error
        if error:
            raise ControllerError(f"servo ID {status.id} reports: "
                                  f"{describe_dxl_error(self.protocol, error)}")

    def wait_reply(self, transport: Transport, now_fn=time.perf_counter, sleep=time.sleep) -> None:
        """Block until the pending reply has come (or ``timeout`` on ``now_fn``'s clock): the last
        check of a stream."""
        while self._pending_since is not None:
            self.feed(transport.read_available(), now_fn())
            sleep(0.0005)


def bus_exchange(transport: Transport, packet: bytes, protocol: str, timeout: float = 0.1) -> Status | None:
    """Send one instruction to one servo and return its status packet: a whole one, good CRC or
    checksum, from the servo addressed (None: no such answer within ``timeout`` s)."""
    reader = StatusReader(protocol)
    ident = packet[4] if protocol == "dynamixel2" else packet[2]
    transport.write(packet)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        for status in reader.feed(transport.read_available()):
            if status.id == ident:
                return status
        time.sleep(0.0005)
    return None

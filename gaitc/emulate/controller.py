"""Device models of the virtual controller: what a Maestro, a Mini SSC II, an SSC-32 or a bus of
Dynamixel servos does with the packets ``decoders`` finds.

``VirtualController(protocol, profile).receive(data, t) -> reply bytes`` is the whole interface the
pseudo-terminal loop needs. It records every target it accepts as (time, channel, value) in the
protocol's own unit (Maestro: quarter-microseconds; Mini SSC: 0..254; SSC-32: microseconds;
Dynamixel and LX-16A: position ticks), checks each against the range the profile allows on that
channel, counts checksum errors and malformed or rejected packets, and replies where the real device
replies. A Maestro target of 0 and an SSC-32 pulse width of 0 are "pulses off" on that channel, not
targets: they are kept in ``outputs_off`` (a later target switches the channel back on). Bus servos keep
their torque state (Dynamixel Torque Enable, LX-16A LOAD_OR_UNLOAD_WRITE) in ``torque``.
It can be told to misbehave (``Fault``) so that the host side's failure handling is tested.

The unit ranges are worked out here from the profile's servo table (its own arithmetic, not the
encoders'): R/C pulse widths at the two ends of ``range`` (x4 for quarter-microseconds); bus ticks
``centre + servo_angle * per_turn / 2 pi`` limited to ``[min, max]``; Mini SSC positions 0..254
spanning ``range``. A value may sit up to half a unit beyond a range end (rounding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from gaitc.emulate import decoders as d
from gaitc.errors import InputError, did_you_mean

if TYPE_CHECKING:
    from gaitc.types import Joint, Profile

# the protocols there is a decoder and a device model for -> the unit of the targets it records
UNITS = {"maestro": "qus", "pololu": "qus", "mini-ssc": "ssc", "ssc32": "us", "dynamixel2": "ticks",
         "dynamixel1": "ticks", "lx16a": "ticks"}
PROTOCOLS = tuple(UNITS)
MAX_EXAMPLES = 20

# the Maestro models and their channel counts; Set Multiple Targets exists on the Mini Maestros only
MAESTRO_CHANNELS = {"micro6": 6, "mini12": 12, "mini18": 18, "mini24": 24}
# Maestro error register bits
MAESTRO_ERR_SIGNAL, MAESTRO_ERR_CRC, MAESTRO_ERR_PROTOCOL = 0x0001, 0x0008, 0x0010


@dataclass(frozen=True)
class Fault:
    """A misbehaviour to inject: ``kind`` after ``after`` whole frames (0 = from the start).

    error:  report a controller error (Maestro error register; Dynamixel status error byte)
    close:  close the port, as if the controller were unplugged
    stall:  stop reading, so the host's writes block and time out
    silent: never reply (a host waiting for a status packet or Get Errors times out)
    zeros:  answer every byte received with a 0x00 byte instead of the device's replies (a device
            that does not speak the protocol; a host that takes its bytes for replies is fooled)
    """

    kind: str
    after: int = 0
    code: int | None = None

    KINDS = ("error", "close", "stall", "silent", "zeros")

    @classmethod
    def parse(cls, text: str) -> Fault:
        """``error-after N[:CODE]``, ``close-after N``, ``stall``, ``stall-after N``, ``silent``, ``zeros``
        (every kind takes ``-after N``; N may follow after a space or ``=``: ``error-after=100``)."""
        spec = text.strip().lower()
        code = None
        if ":" in spec:
            spec, code_text = spec.split(":", 1)
            try:
                code = int(code_text, 0)
            except ValueError:
                raise InputError(f"--fault {text!r}: error code {code_text!r} is not a number") from None
        kind, _, after = spec.partition("-after")
        after = after.strip().removeprefix("=").strip()
        if kind not in cls.KINDS:
            raise InputError(f"--fault: unknown fault {text!r}{did_you_mean(kind, cls.KINDS)}; "
                             "expected error-after N[:CODE], close-after N, stall[-after N], silent or zeros")
        if _ and not (after.isascii() and after.isdigit()):
            raise InputError(f"--fault {text!r}: expected a frame count after '-after'")
        if code is not None and kind != "error":
            raise InputError(f"--fault {text!r}: only error-after takes a :CODE")
        return cls(kind, int(after) if after.strip() else 0, code)


@dataclass
class Limits:
    """Allowed values on one channel, in the protocol's unit (inclusive, +-0.5 for rounding)."""

    lo: float
    hi: float
    joint: str = ""

    def ok(self, value: float) -> bool:
        return self.lo - 0.5 <= value <= self.hi + 0.5


def unit_limits(protocol: str, profile: Profile) -> dict[int, Limits]:
    """Channel -> the range of values the profile allows, in ``protocol``'s unit."""
    out: dict[int, Limits] = {}
    unit = UNITS[protocol]
    for joint, channel in zip(profile.joints, profile.controller.channels, strict=True):
        servo = joint.servo
        lo_a, hi_a = min(servo.range), max(servo.range)
        if unit in ("qus", "us"):
            if servo.pulse is None:
                raise InputError(f"profile {profile.name}: joint {joint.name} has no pulse widths, so it "
                                 f"cannot be driven by a {protocol} controller")
            scale = 4.0 if unit == "qus" else 1.0
            lo, hi = scale * min(servo.pulse), scale * max(servo.pulse)
        elif unit == "ssc":
            lo, hi = _ssc_limits(profile, joint)
        else:
            if servo.ticks is None:
                raise InputError(f"profile {profile.name}: joint {joint.name} has no position ticks, so it "
                                 f"cannot be driven by a {protocol} bus")
            t = servo.ticks
            a = t.centre + lo_a * t.per_turn / (2 * math.pi)
            b = t.centre + hi_a * t.per_turn / (2 * math.pi)
            lo, hi = max(min(a, b), t.min), min(max(a, b), t.max)
        out[channel] = Limits(lo, hi, joint.name)
    return out


def _ssc_limits(profile: Profile, joint: Joint) -> tuple[float, float]:
    """Mini SSC positions the joint may take: 0..254 spans the servo's range, unless the profile's
    ``controller.options.ssc_pulse: [P0, P254]`` gives the pulse widths at positions 0 and 254; then
    the positions of the servo's own pulse range (never beyond 0..254)."""
    raw = profile.controller.options.get("ssc_pulse")
    if raw is None:
        return 0.0, 254.0
    from gaitc.files.units import parse_quantity

    p0, p254 = (parse_quantity(v, "pulse") for v in raw)
    pulse = joint.servo.pulse
    if pulse is None:
        raise InputError(f"profile {profile.name}: ssc_pulse needs the servos' pulse widths")
    a, b = ((p - p0) * 254.0 / (p254 - p0) for p in pulse)
    return max(min(a, b), 0.0), min(max(a, b), 254.0)


@dataclass
class Event:
    """One accepted target: seconds since the emulator started, channel (or bus ID), value."""

    t: float
    channel: int
    value: int
    frame: int


@dataclass
class Stats:
    bytes: int = 0
    packets: int = 0
    frames: int = 0
    targets: int = 0
    checksum_errors: int = 0
    malformed: int = 0
    protocol_errors: int = 0
    rejected: int = 0
    out_of_range: int = 0
    replies: int = 0
    reply_bytes: int = 0
    ignored: int = 0
    commands: dict = field(default_factory=dict)


class VirtualController:
    """A controller of ``protocol`` wired to the robot of ``profile`` (None: no range checks, every
    channel or ID present). ``receive`` returns the bytes the device answers with."""

    def __init__(self, protocol: str, profile: Profile | None = None, *, faults: tuple[Fault, ...] = (),
                 model: str | None = None, crc: bool | None = None, device: int | None = None) -> None:
        if protocol not in PROTOCOLS:
            raise InputError(f"unknown protocol {protocol!r}{did_you_mean(protocol, PROTOCOLS)}; "
                             f"known: {', '.join(PROTOCOLS)}")
        self.protocol = protocol
        self.profile = profile
        self.unit = UNITS[protocol]
        self.limits = unit_limits(protocol, profile) if profile is not None else {}
        self.channels = list(profile.controller.channels) if profile is not None else []
        ctrl = profile.controller if profile is not None else None
        self.model = model or (ctrl.model if ctrl and ctrl.model else None)
        self.crc = crc if crc is not None else bool(ctrl.crc) if ctrl else False
        self.device = device if device is not None else ctrl.device if ctrl else 12
        self.faults = faults
        for f in faults:
            self._check_code(f)
        self.stats = Stats()
        self.events: list[Event] = []
        self.out_of_range: list[dict] = []
        self.errors: list[dict] = []  # first few malformed / checksum / rejected packets
        self.current: dict[int, int] = {}  # channel -> last target
        self.torque: dict[int, bool] = {}
        self.outputs_off: set[int] = set()  # R/C channels told to stop pulsing (target / pulse width 0)
        self.goal_while_torque_off = 0
        self.closed = False  # a close fault fired
        self.stalled = False  # a stall fault fired
        self.error_injected = False
        self._frame_set: set[int] = set()
        self._maestro_errors = 0
        self._moving_until = 0.0
        self._build()

    # ------------------------------------------------------------------ setup

    def _build(self) -> None:
        p = self.protocol
        self.framer: d.Framer
        if p in ("maestro", "pololu"):
            self.framer = d.MaestroFramer(crc=self.crc, device=self.device)
            self.n_channels = MAESTRO_CHANNELS.get(self.model or "mini24", 24)
        elif p == "mini-ssc":
            self.framer = d.MiniSscFramer()
            self.n_channels = 8
        elif p == "ssc32":
            self.framer = d.Ssc32Framer()
            self.n_channels = 32
        elif p == "dynamixel2":
            self.framer = d.Dxl2Framer()
        elif p == "dynamixel1":
            self.framer = d.Dxl1Framer()
        else:
            self.framer = d.Lx16aFramer()
        if p.startswith("dynamixel") or p == "lx16a":
            ids = self.channels or list(range(253))
            self.torque = dict.fromkeys(ids, False)
            self.table: dict[int, dict[int, int]] = {i: {} for i in ids}

    def _check_code(self, fault: Fault) -> None:
        """An error code must fit where it goes: the Maestro's 16-bit error register (bits 0-8 are
        documented), a Dynamixel status error byte; 0 would be no error at all."""
        if fault.code is None:
            return
        top = 0xFFFF if self.protocol in ("maestro", "pololu") else 0xFF if self.protocol.startswith("dyna") else 0
        if not top:
            raise InputError(f"--fault error-after: {self.protocol} has no error report to inject a code into")
        if not 1 <= fault.code <= top:
            raise InputError(f"--fault error-after {fault.after}:{fault.code}: the {self.protocol} error code must "
                             f"be 1 to 0x{top:X}")

    def _fault(self, kind: str) -> Fault | None:
        for f in self.faults:
            if f.kind == kind and self.stats.frames >= f.after:
                return f
        return None

    # ------------------------------------------------------------------ the one entry point

    def receive(self, data: bytes, t: float) -> bytes:
        """Feed bytes received at time ``t`` (s); returns the reply bytes to send back."""
        self.stats.bytes += len(data)
        reply = bytearray()
        for pkt in self.framer.feed(data):
            out = self._handle(pkt, t)
            if out and not self._fault("silent"):
                reply += out
                self.stats.replies += 1
                self.stats.reply_bytes += len(out)
            if self._fault("close"):
                self.closed = True
                break
            if self._fault("stall"):
                self.stalled = True
        if self._fault("zeros") and not self.closed:
            return bytes(len(data))
        return bytes(reply)

    def _handle(self, pkt: d.Packet, t: float) -> bytes:
        if pkt.kind == "error":
            err = pkt.data["error"]
            if err == "checksum":
                self.stats.checksum_errors += 1
            elif err == "protocol":
                self.stats.protocol_errors += 1
            else:
                self.stats.malformed += 1
            self._note_error(t, pkt)
            if self.protocol in ("maestro", "pololu"):
                self._maestro_errors |= MAESTRO_ERR_CRC if err == "checksum" else MAESTRO_ERR_PROTOCOL
            if self.protocol == "dynamixel2" and err == "checksum":
                return self._dxl_status(pkt.data.get("id"), 3)
            if self.protocol == "dynamixel1" and err == "checksum":
                return self._dxl_status(pkt.data.get("id"), 0x10)
            return b""
        self.stats.packets += 1
        name = pkt.data.get("cmd") or pkt.data.get("name") or pkt.kind
        self.stats.commands[name] = self.stats.commands.get(name, 0) + 1
        handler = getattr(self, "_on_" + self.protocol.replace("-", "_"))
        return handler(pkt, t)

    def _note_error(self, t: float, pkt: d.Packet, detail: str | None = None) -> None:
        if len(self.errors) < MAX_EXAMPLES:
            self.errors.append({"time_s": round(t, 6), "error": pkt.data.get("error", "rejected"),
                                "detail": detail or pkt.data.get("detail", ""), "bytes": pkt.raw.hex(" ")})

    def _reject(self, t: float, pkt: d.Packet, detail: str) -> None:
        self.stats.rejected += 1
        if len(self.errors) < MAX_EXAMPLES:
            self.errors.append({"time_s": round(t, 6), "error": "rejected", "detail": detail,
                                "bytes": pkt.raw.hex(" ")})

    # ------------------------------------------------------------------ targets and frames

    def _target(self, t: float, channel: int, value: int) -> bool:
        """Record one target; False (and counted) when the profile does not allow it."""
        lim = self.limits.get(channel)
        inside = lim is None or lim.ok(value)
        if self.limits and lim is None:
            inside = False
        if not inside:
            self.stats.out_of_range += 1
            if len(self.out_of_range) < MAX_EXAMPLES:
                self.out_of_range.append({
                    "time_s": round(t, 6), "channel": channel, "value": value,
                    "allowed": None if lim is None else [lim.lo, lim.hi],
                    "detail": "no joint on this channel" if lim is None
                    else f"outside joint {lim.joint}'s range",
                })
        self.stats.targets += 1
        self.outputs_off.discard(channel)
        self.events.append(Event(t, channel, value, self.stats.frames))
        self.current[channel] = value
        return inside

    def _single(self, t: float, channel: int, value: int) -> bool:
        """A one-channel command: a frame is complete once every channel of the profile has been set
        (without a profile: when a channel is set a second time)."""
        if not self.channels and channel in self._frame_set:
            self._end_frame()
        ok = self._target(t, channel, value)
        self._frame_set.add(channel)
        if self.channels and self._frame_set.issuperset(self.channels):
            self._end_frame()
        return ok

    def _group(self, t: float, targets: list[tuple[int, int]]) -> bool:
        ok = all([self._target(t, ch, v) for ch, v in targets])
        self._frame_set.clear()
        self._end_frame()
        return ok

    def _end_frame(self) -> None:
        self._frame_set.clear()
        self.stats.frames += 1

    # ------------------------------------------------------------------ Pololu Maestro

    def _on_maestro(self, pkt: d.Packet, t: float) -> bytes:
        data = pkt.data
        cmd = data["cmd"]
        if self._fault("error") and not self.error_injected:
            self.error_injected = True
            fault = self._fault("error")
            self._maestro_errors |= fault.code if fault and fault.code is not None else MAESTRO_ERR_SIGNAL
        if cmd == "set_target":
            if data["channel"] >= self.n_channels:
                self._maestro_errors |= MAESTRO_ERR_PROTOCOL
                self._reject(t, pkt, f"channel {data['channel']} on a {self.n_channels}-channel Maestro")
                return b""
            if data["target_qus"] == 0:  # 0 = stop sending pulses (the servo goes limp)
                self.outputs_off.add(data["channel"])
            else:
                self._single(t, data["channel"], data["target_qus"])
        elif cmd == "set_multiple_targets":
            first, values = data["first_channel"], data["targets_qus"]
            if self.n_channels < 12:
                self._maestro_errors |= MAESTRO_ERR_PROTOCOL
                self._reject(t, pkt, "Set Multiple Targets on a Micro Maestro (Mini Maestros only)")
                return b""
            if first + len(values) > self.n_channels:
                self._maestro_errors |= MAESTRO_ERR_PROTOCOL
                self._reject(t, pkt, f"channels {first}..{first + len(values) - 1} on a "
                             f"{self.n_channels}-channel Maestro")
                return b""
            self.outputs_off.update(first + k for k, v in enumerate(values) if v == 0)
            targets = [(first + k, v) for k, v in enumerate(values) if v != 0]
            if targets:
                self._group(t, targets)
        elif cmd == "mini_ssc":
            ch = data["channel"]
            if 0 <= ch < self.n_channels:
                # 8-bit target: 127 = 1500 us, 0 and 254 = 1500 us -/+ 476.25 us (default settings)
                self._single(t, ch, round(4 * (1500 + (data["target8"] - 127) * 476.25 / 127)))
            else:
                self.stats.ignored += 1
        elif cmd == "get_errors":
            value, self._maestro_errors = self._maestro_errors, 0
            return d.maestro_u16_le(value)
        elif cmd == "get_position":
            return d.maestro_u16_le(self.current.get(data["channel"], 0))
        elif cmd == "get_moving_state":
            return b"\x00"
        elif cmd == "get_script_status":
            return b"\x01"  # no script running
        elif cmd == "other_device":
            self.stats.ignored += 1
        return b""

    _on_pololu = _on_maestro

    # ------------------------------------------------------------------ Mini SSC II

    def _on_mini_ssc(self, pkt: d.Packet, t: float) -> bytes:
        servo = pkt.data["channel"]
        if 0 <= servo < 8:
            self._single(t, servo, pkt.data["position"])
        else:
            self.stats.ignored += 1  # a servo number for the other unit on the line
        return b""

    # ------------------------------------------------------------------ SSC-32

    def _on_ssc32(self, pkt: d.Packet, t: float) -> bytes:
        data = pkt.data
        cmd = data["cmd"]
        if cmd == "move":
            bad = [m for m in data["moves"] if not 0 <= m[0] < self.n_channels]
            if bad:
                self._reject(t, pkt, f"channel {bad[0][0]} on a 32-channel SSC-32")
                return b""
            # P0 stops the channel's pulses (Lynxmotion support; not in the user guide)
            self.outputs_off.update(ch for ch, pw, _ in data["moves"] if pw == 0)
            targets = [(ch, pw) for ch, pw, _ in data["moves"] if pw != 0]
            if targets:
                self._group(t, targets)
                self._moving_until = t + (data["time_ms"] or 0) / 1000.0
        elif cmd == "query_movement":
            return b"+" if t < self._moving_until else b"."
        elif cmd == "query_pulse":
            return bytes([min(255, self.current.get(data["channel"], 1500) // 10)])
        return b""

    # ------------------------------------------------------------------ Dynamixel

    def _dxl_status(self, ident: int | None, error: int, params: bytes = b"") -> bytes:
        if ident is None or ident == d.DXL_BROADCAST or ident not in self.torque:
            return b""
        fault = self._fault("error")
        if fault is not None:  # the servo is in error from then on: every status carries it
            self.error_injected = True
            default = 0x80 if self.protocol == "dynamixel2" else 0x20  # hardware alert / overload
            error |= fault.code if fault.code is not None else default
        if self.protocol == "dynamixel2":
            return d.dxl2_status(ident, error, params)
        return d.dxl1_status(ident, error, params)

    def _dxl_layout(self) -> tuple[int, int, int, int, int]:
        """(torque address, goal address, goal size, present address, address size)."""
        if self.protocol == "dynamixel2":
            return 64, 116, 4, 132, 2
        return 24, 30, 2, 36, 1

    def _dxl_write(self, t: float, pkt: d.Packet, ident: int, addr: int, data: bytes,
                   group: bool = False) -> int:
        """Apply a write to one servo's control table; returns the status error byte for it.

        A Goal Position inside a Sync Write (``group``) is one target of that packet's frame; a
        single Write of it is a one-channel command (the frame ends once every ID has a goal)."""
        torque_addr, goal_addr, goal_size, _, _ = self._dxl_layout()
        range_error = 4 if self.protocol == "dynamixel2" else 0x08
        limit_error = 4 if self.protocol == "dynamixel2" else 0x02
        if addr == torque_addr and len(data) >= 1:
            if data[0] not in (0, 1):
                self._reject(t, pkt, f"Torque Enable value {data[0]} for ID {ident}")
                return range_error
            self.torque[ident] = bool(data[0])
            data = data[1:]
            addr += 1
            if not data:
                return 0
        if addr == goal_addr and len(data) == goal_size:
            value = d.le_signed(data) if goal_size == 4 else int.from_bytes(data, "little")
            if not self.torque.get(ident):
                self.goal_while_torque_off += 1
            if (self.protocol == "dynamixel2" and not -1_048_575 <= value <= 1_048_575) or (
                    self.protocol == "dynamixel1" and not 0 <= value <= 1023):
                self._reject(t, pkt, f"goal {value} outside the servo's register range (ID {ident})")
                self.stats.out_of_range += 1
                return range_error
            ok = self._target(t, ident, value) if group else self._single(t, ident, value)
            return 0 if ok else limit_error
        for k, b in enumerate(data):
            self.table[ident][addr + k] = b
        return 0

    def _on_dynamixel2(self, pkt: d.Packet, t: float) -> bytes:
        return self._on_dxl(pkt, t)

    def _on_dynamixel1(self, pkt: d.Packet, t: float) -> bytes:
        return self._on_dxl(pkt, t)

    def _on_dxl(self, pkt: d.Packet, t: float) -> bytes:
        if pkt.kind == "status":
            self.stats.ignored += 1  # another servo's reply on the shared bus
            return b""
        data = pkt.data
        ident, name, params = data["id"], data["name"], data["params"]
        asize = self._dxl_layout()[4]
        goal_addr = self._dxl_layout()[1]
        ours = ident in self.torque
        if name == "sync_write":
            try:
                addr, _size, items = d.parse_sync_write(params, asize)
            except ValueError as exc:
                self._reject(t, pkt, str(exc))
                return b""
            for i, chunk in items:
                if i in self.torque:
                    self._dxl_write(t, pkt, i, addr, chunk, group=True)
                else:
                    self.stats.ignored += 1
            if addr <= goal_addr < addr + _size:
                self._end_frame()
            return b""
        if not ours and ident != d.DXL_BROADCAST:
            self.stats.ignored += 1
            return b""
        if name == "ping":
            if self.protocol == "dynamixel2":  # model number (XL430-W250: 1060) and firmware version
                return self._dxl_status(ident, 0, (1060).to_bytes(2, "little") + bytes([52]))
            return self._dxl_status(ident, 0)
        if name in ("write", "reg_write"):
            if len(params) < asize + 1:
                self._reject(t, pkt, "Write without data")
                return self._dxl_status(ident, 5 if self.protocol == "dynamixel2" else 0x40)
            addr = int.from_bytes(params[:asize], "little")
            err = 0
            for i in [ident] if ours else list(self.torque):
                err |= self._dxl_write(t, pkt, i, addr, params[asize:])
            return self._dxl_status(ident, err)
        if name == "read":
            if len(params) != 2 * asize:
                return self._dxl_status(ident, 5 if self.protocol == "dynamixel2" else 0x40)
            addr = int.from_bytes(params[:asize], "little")
            length = int.from_bytes(params[asize:], "little")
            return self._dxl_status(ident, 0, self._dxl_read(ident, addr, length))
        if name in ("action", "reboot", "factory_reset", "reset", "clear"):
            return self._dxl_status(ident, 0)
        self._reject(t, pkt, f"unsupported instruction {name}")
        return self._dxl_status(ident, 2 if self.protocol == "dynamixel2" else 0x40)

    def _dxl_read(self, ident: int, addr: int, length: int) -> bytes:
        torque_addr, goal_addr, goal_size, present_addr, _ = self._dxl_layout()
        regs = dict(self.table.get(ident, {}))
        regs[torque_addr] = int(self.torque.get(ident, False))
        goal = self.current.get(ident, 2048 if self.protocol == "dynamixel2" else 512)
        for base in (goal_addr, present_addr):
            for k, b in enumerate((goal & (2 ** (8 * goal_size) - 1)).to_bytes(goal_size, "little")):
                regs[base + k] = b
        return bytes(regs.get(addr + k, 0) for k in range(length))

    # ------------------------------------------------------------------ LX-16A

    def _on_lx16a(self, pkt: d.Packet, t: float) -> bytes:
        data = pkt.data
        ident = data["id"]
        if ident != d.DXL_BROADCAST and ident not in self.torque:
            self.stats.ignored += 1
            return b""
        targets = [ident] if ident != d.DXL_BROADCAST else list(self.torque)
        if data["cmd"] == "move_time_write" and "position" in data:
            for i in targets:
                if not self.torque.get(i):
                    self.goal_while_torque_off += 1
                self._single(t, i, data["position"])
        elif data["cmd"] == "load_or_unload_write":
            if data.get("load") not in (0, 1):
                self._reject(t, pkt, f"LOAD_OR_UNLOAD_WRITE needs one parameter 0 or 1, got {data['params'].hex()}")
                return b""
            for i in targets:
                self.torque[i] = bool(data["load"])
        elif data["cmd"] == "pos_read" and ident != d.DXL_BROADCAST:
            pos = self.current.get(ident, 500)
            body = bytes([ident, 5, 28, pos & 0xFF, (pos >> 8) & 0xFF])
            return b"\x55\x55" + body + bytes([d.checksum_inverted_sum(body)])
        return b""

    # ------------------------------------------------------------------ results

    def summary(self) -> dict:
        """Everything worth knowing after a session, JSON-ready."""
        s = self.stats
        times = [e.t for e in self.events]
        out: dict[str, Any] = {
            "protocol": self.protocol,
            "unit": self.unit,
            "profile": self.profile.name if self.profile is not None else None,
            "bytes": s.bytes,
            "packets": s.packets,
            "frames": s.frames,
            "targets": s.targets,
            "checksum_errors": s.checksum_errors,
            "malformed": s.malformed,
            "protocol_errors": s.protocol_errors,
            "rejected": s.rejected,
            "out_of_range": s.out_of_range,
            "ignored": s.ignored,
            "replies": s.replies,
            "reply_bytes": s.reply_bytes,
            "commands": dict(sorted(s.commands.items())),
            "first_target_s": round(times[0], 6) if times else None,
            "last_target_s": round(times[-1], 6) if times else None,
            "last": {str(k): v for k, v in sorted(self.current.items())},
            "errors": self.errors,
            "out_of_range_examples": self.out_of_range,
            "faults": [f"{f.kind}-after {f.after}" for f in self.faults],
        }
        if self.protocol.startswith("dynamixel") or self.protocol == "lx16a":
            out["torque"] = {str(k): v for k, v in sorted(self.torque.items()) if k in (self.channels or [])}
            out["goal_while_torque_off"] = self.goal_while_torque_off
        elif self.protocol in ("maestro", "pololu", "ssc32"):
            out["outputs_off"] = sorted(self.outputs_off)
        return out

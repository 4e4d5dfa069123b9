# Lynxmotion SSC-32 / SSC-32U ASCII protocol (SSC-32U user guide).
#
#   line   := move+ [ "T" time ] CR              the group starts at CR; every servo in it
#   move   := "#" ch "P" pw [ "S" speed ]         arrives together after `time`
#   ch 0-31, pw 500-2500 us (1500 = centre), speed us/s, time ms (<= 65535; the guide's field text
#   says microseconds but its example T2500 is 2.5 s)
#   query  := "Q" CR -> "." done | "+" moving;  "QP" ch CR -> one binary byte = pw / 10
#   off    := ("#" ch "P0")+ CR                  pulse width 0: the channel stops pulsing (servo limp).
#     Not in the user guide: Lynxmotion/RobotShop support's answer in "Servo release with SSC-32U"
#     (community.robotshop.com/forum/t/servo-release-with-ssc-32u: "#5P0" cancels the channel's
#     movement and stops its signal), and Lynxmotion's Phoenix code, KurtE/Arduino_Phoenix_Parts,
#     Phoenix_Driver_SSC32/Phoenix_Driver_SSC32.h, FreeServos() sends "#<n>P0" for all 32 channels.
"""SSC-32 command lines and queries. No checksum and no acknowledgement."""

from __future__ import annotations

from collections.abc import Sequence

CR = b"\r"
MIN_PULSE = 500
MAX_PULSE = 2500
MAX_CHANNEL = 31
MAX_TIME_MS = 65535


def move(channel: int, pulse_us: int, speed: int | None = None) -> bytes:
    """One ``#<ch>P<pw>[S<spd>]`` element of a group move."""
    if not 0 <= channel <= MAX_CHANNEL:
        raise ValueError(f"SSC-32 channel {channel} must be 0-{MAX_CHANNEL}")
    if not MIN_PULSE <= pulse_us <= MAX_PULSE:
        raise ValueError(f"SSC-32 pulse width {pulse_us} us must be {MIN_PULSE}-{MAX_PULSE}")
    text = f"#{channel}P{pulse_us}"
    if speed is not None:
        if speed < 0:
            raise ValueError("SSC-32 speed must be >= 0 us/s")
        text += f"S{speed}"
    return text.encode("ascii")


def group_move(moves: Sequence[tuple[int, int, int | None]], time_ms: int | None = None) -> bytes:
    """A whole line: ``moves`` of (channel, pulse us, speed us/s or None), then ``T<ms>`` and CR."""
    if not moves:
        raise ValueError("an SSC-32 group move needs at least one servo")
    line = b"".join(move(ch, pw, spd) for ch, pw, spd in moves)
    if time_ms is not None:
        if not 0 <= time_ms <= MAX_TIME_MS:
            raise ValueError(f"SSC-32 group time {time_ms} ms must be 0-{MAX_TIME_MS}")
        line += f"T{time_ms}".encode("ascii")
    return line + CR


def pulses_off(channels: Sequence[int]) -> bytes:
    """``#<ch>P0...<CR>``: stop the pulses on ``channels``, so their servos go limp."""
    if not channels:
        raise ValueError("SSC-32 pulses off needs at least one channel")
    for ch in channels:
        if not 0 <= ch <= MAX_CHANNEL:
            raise ValueError(f"SSC-32 channel {ch} must be 0-{MAX_CHANNEL}")
    return b"".join(f"#{ch}P0".encode("ascii") for ch in channels) + CR


def query_movement() -> bytes:
    """``Q<CR>``: is the previous move finished?"""
    return b"Q" + CR


def parse_movement(reply: bytes) -> bool:
    """The reply to ``Q``: True while moving (``+``), False when done (``.``)."""
    if reply == b"+":
        return True
    if reply == b".":
        return False
    raise ValueError(f"SSC-32 Q reply must be '.' or '+', got {reply!r}")


def query_pulse_width(channel: int) -> bytes:
    """``QP<ch><CR>``: the current pulse width of one servo."""
    if not 0 <= channel <= MAX_CHANNEL:
        raise ValueError(f"SSC-32 channel {channel} must be 0-{MAX_CHANNEL}")
    return f"QP{channel}".encode("ascii") + CR


def parse_pulse_width(reply: bytes) -> list[int]:
    """The reply to ``QP``: one binary byte per servo queried, pulse width / 10; returned in us."""
    return [b * 10 for b in reply]

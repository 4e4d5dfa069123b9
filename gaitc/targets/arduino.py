# Target `arduino`: a C header holding the frames as a PROGMEM table, with a player sketch in its comment.
#
#   header := comment(sketch) guard shim defines pins attach-limits table accessor
#   shim   := <avr/pgmspace.h> on AVR; elsewhere PROGMEM and pgm_read_word defined if missing, so the
#             header is plain C that any host compiler checks (gcc -fsyntax-only)
#   table  := static const uint16_t gaitc_frames[FRAMES][JOINTS] PROGMEM = { {us, ...}, ... };
#             pulse widths in whole microseconds (servo.pulse line, nearest, ties away from zero)
#   defines: GAITC_JOINTS, GAITC_FRAMES, GAITC_PERIOD_US (frame period), GAITC_START_MS
#   pins   := gaitc_pins[j] = the Arduino pin of joint j's servo: controller.options.pins, else FIRST_PIN + j
#             (2, 3, ...: pins 0 and 1 are the Uno's serial RX/TX, which uploading and Serial use)
#   The sketch (Servo library) attaches each pin with limits covering its pulse range, holds the first
#   frame GAITC_START_MS, then shows frame floor(elapsed / period) on an absolute schedule (no drift)
#   and holds the last frame. The table is at most 32767 bytes (AVR object limit).
"""Arduino target: standalone playback from flash for robots without a host."""

from __future__ import annotations

import re

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.targets import calibration
from gaitc.targets._text import ascii_printable
from gaitc.targets._wire import for_target
from gaitc.types import Profile, Target, Trajectory

MAX_TABLE_BYTES = 32767
START_MS = 1000
FIRST_PIN = 2  # the default pins are 2, 3, ...: 0 and 1 are the serial RX/TX of an Uno (and Nano, Mega)
SERIAL_PINS = (0, 1)
# Arduino AVR Servo library: attach(pin, min, max) stores (544 - min) / 4 and (2400 - max) / 4 in int8_t
ATTACH_MIN_RANGE = (36, 1052)
ATTACH_MAX_RANGE = (1892, 2908)
PER_ROW = 12  # values per source line inside a frame


def sketch(header: str = "gait.h") -> str:
    """A minimal player sketch (C++, Arduino Servo library) for the header saved as ``header``."""
    return f"""// gait.ino: plays {header} once from flash, then holds the last frame.
#include <Servo.h>
#include "{header}"

Servo servos[GAITC_JOINTS];
unsigned long start_us;
long shown = -1;

void setup() {{
  for (uint8_t j = 0; j < GAITC_JOINTS; j++) {{
    servos[j].writeMicroseconds(gaitc_pulse(0, j));  // before attach: the first pulse is frame 0
    servos[j].attach(gaitc_pins[j], gaitc_attach_min[j], gaitc_attach_max[j]);
  }}
  delay(GAITC_START_MS);
  start_us = micros();
}}

void loop() {{
  unsigned long k = (micros() - start_us) / GAITC_PERIOD_US;  // absolute schedule: no drift
  if (k >= GAITC_FRAMES || (long)k == shown) return;
  shown = (long)k;
  for (uint8_t j = 0; j < GAITC_JOINTS; j++) servos[j].writeMicroseconds(gaitc_pulse(k, j));
}}
"""


def c_comment(text: str) -> str:
    """``text`` safe as one line inside a C block comment: printable ASCII, no ``*/`` or ``/*``.

    A name holding ``*/`` would end the comment and put its remainder into the code; a line break
    or other control character is written as ``\\xNN`` (non-ASCII as ``\\uNNNN``) so every name
    stays on its comment line.
    """
    out = ascii_printable(text)
    while "*/" in out or "/*" in out:
        out = out.replace("*/", "*\\/").replace("/*", "/\\*")
    return out


def _identifier(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_").upper() or "GAIT"


def _c_array(values: list[int]) -> str:
    return "{" + ", ".join(str(v) for v in values) + "}"


def arduino_pins(profile: Profile) -> list[int]:
    """The pin of each joint: ``controller.options.pins`` if given, else 2, 3, ... in joint order
    (``FIRST_PIN``: never the serial pins 0 and 1, which a servo there would twitch on every upload
    and which ``Serial`` needs)."""
    where = Location(profile.source or profile.name, key="controller.options.pins")
    raw = profile.controller.options.get("pins")
    pins = [FIRST_PIN + j for j in range(len(profile.joints))] if raw is None else raw
    if (not isinstance(pins, (list, tuple)) or len(pins) != len(profile.joints)
            or any(isinstance(p, bool) or not isinstance(p, int) or not 0 <= p <= 255 for p in pins)
            or len(set(pins)) != len(pins)):
        raise InputError(f"Arduino pins must be {len(profile.joints)} distinct integers 0-255 (one per joint), "
                         f"got {pins!r}", where)
    return list(pins)


def _attach_limits(profile: Profile, where: Location) -> tuple[np.ndarray, np.ndarray]:
    """The pulse range each servo is attached with: its own, widened to what the Servo library
    stores (refused when the range is beyond what it can attach)."""
    m = calibration.unit_map(profile, "us")
    lo, hi = m.lo_int, m.hi_int
    if lo.min() < ATTACH_MIN_RANGE[0] or hi.max() > ATTACH_MAX_RANGE[1]:
        raise InputError(f"pulse widths {lo.min()}-{hi.max()} us are beyond what the Arduino Servo library "
                         f"can attach ({ATTACH_MIN_RANGE[0]}-{ATTACH_MAX_RANGE[1]} us)", where)
    return np.minimum(lo, ATTACH_MIN_RANGE[1]), np.maximum(hi, ATTACH_MAX_RANGE[0])


def _table_bytes(frames: int, joints: int, where: Location) -> int:
    """The frame table's size in flash (refused above what one AVR object holds)."""
    table_bytes = 2 * frames * joints
    if table_bytes > MAX_TABLE_BYTES:
        raise InputError(f"the frame table is {table_bytes} bytes ({frames} frames x {joints} joints x 2); an AVR "
                         f"object holds at most {MAX_TABLE_BYTES}: lower --rate or --duration", where)
    return table_bytes


def _comment(traj: Trajectory, profile: Profile, pins: list[int], table_bytes: int) -> list[str]:
    """The leading block comment: provenance, the table's shape, the pins, and the player sketch."""
    p = traj.provenance
    frames, joints = traj.angles.shape
    lines = [
        f"gaitc arduino: gait {p.gait} ({p.gait_hash[:12]}) on profile {p.profile} ({p.profile_hash[:12]})",
        f"{frames} frames x {joints} joints at {traj.rate:g} Hz ({traj.duration:.3f} s); table {table_bytes} "
        "bytes of flash",
        "gaitc_frames[k][j]: pulse width of joint j in frame k, microseconds; gaitc_pins[j]: its pin",
        "joints: " + ", ".join(f"{j.name}->pin {pin}" for j, pin in zip(profile.joints, pins, strict=True)),
        *([f"pins {', '.join(str(p) for p in pins if p in SERIAL_PINS)} are the serial RX/TX of an Uno, Nano "
           "or Mega (uploads and Serial use them): move those servos unless the board's USB is separate"]
          if set(pins) & set(SERIAL_PINS) else []),
        "",
        "Player sketch: save this header as gait.h beside a sketch containing:",
        "",
        *sketch("gait.h").splitlines(),
    ]
    return ["/*"] + [f" * {c_comment(line)}".rstrip() for line in lines] + [" */"]


# plain C on any compiler: the AVR flash attributes where they exist, ordinary const data elsewhere
SHIM = [
    "#include <stdint.h>",
    "#if defined(__AVR__)",
    "#include <avr/pgmspace.h>",
    "#endif",
    "#ifndef PROGMEM",
    "#define PROGMEM /* host or core without flash attributes: plain const data */",
    "#endif",
    "#ifndef pgm_read_word",
    "#define pgm_read_word(addr) (*(const uint16_t *)(addr))",
    "#endif",
]

ACCESSOR = [
    "/* Pulse width (us) of joint j in frame k, read from flash. */",
    "static inline uint16_t gaitc_pulse(unsigned long k, uint8_t j) {",
    "  return pgm_read_word(&gaitc_frames[k][j]);",
    "}",
]


def _defines(traj: Trajectory, joints: int, frames: int) -> list[str]:
    period_us = int(calibration.round_half_away(np.array(1e6 / traj.rate)))
    return [f"#define GAITC_JOINTS {joints}", f"#define GAITC_FRAMES {frames}UL",
            f"#define GAITC_PERIOD_US {period_us}UL", f"#define GAITC_START_MS {START_MS}UL"]


def _servo_arrays(pins: list[int], attach_min: np.ndarray, attach_max: np.ndarray) -> list[str]:
    return [
        f"static const uint8_t gaitc_pins[GAITC_JOINTS] = {_c_array(pins)};",
        f"static const uint16_t gaitc_attach_min[GAITC_JOINTS] = {_c_array([int(v) for v in attach_min])};",
        f"static const uint16_t gaitc_attach_max[GAITC_JOINTS] = {_c_array([int(v) for v in attach_max])};",
    ]


def _frame_table(units: np.ndarray) -> list[str]:
    """The PROGMEM table, one frame per entry, PER_ROW values per source line."""
    frames = units.shape[0]
    out = ["static const uint16_t gaitc_frames[GAITC_FRAMES][GAITC_JOINTS] PROGMEM = {"]
    for k in range(frames):
        row = [str(int(v)) for v in units[k]]
        chunks = [", ".join(row[i:i + PER_ROW]) for i in range(0, len(row), PER_ROW)]
        out.append("  {" + ",\n   ".join(chunks) + "}" + ("," if k < frames - 1 else ""))
    return [*out, "};"]


def render(traj: Trajectory, profile: Profile) -> bytes:
    """The header as ASCII text; refused when a pin, a pulse range or the table size does not fit."""
    with for_target("arduino"):
        units = calibration.to_units(traj.angles, profile, "us", time=traj.time)
    pins = arduino_pins(profile)
    where = Location(profile.source or profile.name)
    attach_min, attach_max = _attach_limits(profile, where)
    frames, joints = units.shape
    table_bytes = _table_bytes(frames, joints, where)
    guard = f"GAITC_{_identifier(traj.provenance.gait)}_H"
    out = [
        *_comment(traj, profile, pins, table_bytes),
        f"#ifndef {guard}", f"#define {guard}", "",
        *SHIM, "",
        *_defines(traj, joints, frames), "",
        *_servo_arrays(pins, attach_min, attach_max), "",
        *_frame_table(units), "",
        *ACCESSOR, "",
        f"#endif /* {guard} */", "",
    ]
    return "\n".join(out).encode("ascii", "replace")


TARGET = Target(
    name="arduino", kind="file", suffix=".h", unit="us",
    description="Arduino C header: frames as a PROGMEM table (pulse us) plus a Servo-library player sketch",
    render=render,
)

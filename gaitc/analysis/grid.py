"""Parameter grids for ``gaitc sweep`` and ``gaitc tune``: which gait keys vary, over which values.

    vary   := KEY '=' range | KEY '=' value (',' value)*
    range  := START ':' STOP [':' STEP]          # STOP included (to within 1e-9 of a step)
    value  := a quantity in the key's dimension  # 20deg, pi/6, 5cm/s, 0.3; a bare number is SI

Keys are dotted gait keys (``amplitude``, ``amplitude.pitch``, ``motion.speed``, ``waves``), with
short names for the common ones (``speed`` = ``motion.speed``, ``friction`` =
``environment.friction``). The key decides the dimension (``amplitude`` is an angle); a key not in
the table takes the dimension its units name, and bare numbers are SI.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from gaitc.errors import InputError
from gaitc.files.units import UNITS, format_quantity, parse_quantity

#: short names people type -> the dotted gait key
ALIASES: dict[str, str] = {
    "friction": "environment.friction",
    "mu": "environment.friction",
    "slope": "environment.slope",
    "speed": "motion.speed",
    "frequency": "motion.frequency",
    "duration": "motion.duration",
    "ramp": "motion.ramp",
    "accel": "motion.accel",
    "alpha": "amplitude",
    "K": "waves",
}

#: dotted gait key -> dimension of its value (gaitc.files.units)
DIMENSIONS: dict[str, str] = {
    "amplitude": "angle",
    "amplitude.pitch": "angle",
    "amplitude.yaw": "angle",
    "offset": "angle",
    "offset.pitch": "angle",
    "offset.yaw": "angle",
    "phase": "angle",
    "waves": "number",
    "n": "number",
    "n.pitch": "number",
    "n.yaw": "number",
    "environment.friction": "number",
    "environment.slope": "angle",
    "motion.speed": "speed",
    "motion.frequency": "frequency",
    "motion.duration": "time",
    "motion.ramp": "time",
    "motion.accel": "accel",
    "rate": "frequency",
    "blend": "time",
}

#: keys that change the floor, not the trajectory (one compile serves every value of them)
ENVIRONMENT_KEYS = ("environment.friction", "environment.slope")

MAX_POINTS = 100_000
MAX_AXIS = 10_000


def canonical_key(key: str) -> str:
    """The dotted gait key for ``key`` (aliases resolved)."""
    key = key.strip()
    if not key:
        raise InputError("an empty parameter name: write KEY=START:STOP:STEP, e.g. amplitude=20deg:80deg:10deg")
    return ALIASES.get(key, key)


def _guess_dimension(texts: list[str]) -> str:
    """The dimension whose units read every one of ``texts`` (bare numbers: 'number')."""
    for dimension in ("number", *UNITS):
        if dimension == "pulse":
            continue
        try:
            for text in texts:
                parse_quantity(text, dimension)
        except InputError:
            continue
        return dimension
    return "number"


def dimension_of(key: str, texts: list[str] | None = None) -> str:
    """The dimension of a (canonical) key's values."""
    if key in DIMENSIONS:
        return DIMENSIONS[key]
    return _guess_dimension(texts or [])


@dataclass(frozen=True)
class Axis:
    """One varied parameter: its dotted key, its dimension and its values (SI)."""

    key: str
    dimension: str
    values: tuple[float, ...]
    label: str = ""  # what the user typed (``friction``), for tables

    @property
    def name(self) -> str:
        return self.label or self.key

    def format(self, value: float) -> str:
        """A value as people read it (angles in degrees; a plain number to 6 digits)."""
        return format_quantity(value, self.dimension, digits=6 if self.dimension == "number" else 4)


def _parse(text: str, dimension: str, what: str, spec: str) -> float:
    try:
        return parse_quantity(text.strip(), dimension)
    except InputError as exc:
        raise InputError(f"{spec}: {what}: {exc.message}") from None


def parse_range(spec: str, key: str, body: str) -> tuple[str, tuple[float, ...]]:
    """(dimension, values) of ``START:STOP[:STEP]`` or ``v1,v2,...`` for ``key``."""
    if ":" in body:
        parts = body.split(":")
        if len(parts) != 3 or not all(p.strip() for p in parts):
            raise InputError(f"--vary {spec}: expected START:STOP:STEP (e.g. amplitude=20deg:80deg:10deg) "
                             "or a list V1,V2,...")
        dimension = dimension_of(key, parts)
        start = _parse(parts[0], dimension, "START", f"--vary {spec}")
        stop = _parse(parts[1], dimension, "STOP", f"--vary {spec}")
        step = _parse(parts[2], dimension, "STEP", f"--vary {spec}")
        return dimension, _arange(spec, start, stop, step)
    texts = [t for t in body.split(",")]
    if not all(t.strip() for t in texts):
        raise InputError(f"--vary {spec}: an empty value in the list")
    dimension = dimension_of(key, texts)
    return dimension, tuple(_parse(t, dimension, "value", f"--vary {spec}") for t in texts)


def _arange(spec: str, start: float, stop: float, step: float) -> tuple[float, ...]:
    """START, START+STEP, ... up to STOP inclusive; values computed as start + k*step (no drift)."""
    if step == 0 or not math.isfinite(step):
        raise InputError(f"--vary {spec}: STEP must not be zero")
    if (stop - start) * step < 0:
        raise InputError(f"--vary {spec}: STEP goes away from STOP (START {start:g}, STOP {stop:g}, "
                         f"STEP {step:g} in SI units)")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    if count > MAX_AXIS:
        raise InputError(f"--vary {spec}: {count:,} values on one axis; the limit is {MAX_AXIS:,}")
    values = [start + k * step for k in range(count)]
    # snap the last value onto STOP when it is STOP up to rounding (0.1:0.9:0.2 ends at 0.9, not 0.8999..)
    if abs(values[-1] - stop) <= 1e-9 * max(abs(step), abs(stop)):
        values[-1] = stop
    return tuple(_tidy(v, step) for v in values)


def _tidy(value: float, step: float) -> float:
    """Round away float noise (0.30000000000000004 -> 0.3) when the rounded value is short; values
    like k*pi/12 keep every digit."""
    if value == 0:
        return 0.0
    digits = max(0, 9 - int(math.floor(math.log10(abs(step))))) if step else 9
    candidate = float(round(value, min(digits, 15)))
    return candidate if len(repr(candidate).lstrip("-").replace(".", "").lstrip("0")) <= 8 else value


def parse_vary(spec: str) -> Axis:
    """One ``--vary KEY=...`` option as an Axis."""
    key, sep, body = spec.partition("=")
    if not sep or not body.strip():
        raise InputError(f"--vary expects KEY=START:STOP:STEP or KEY=V1,V2,..., got {spec!r}")
    label = key.strip()
    canon = canonical_key(label)
    dimension, values = parse_range(spec, canon, body)
    return Axis(canon, dimension, values, label)


def grid(axes: list[Axis]) -> list[dict[str, float]]:
    """Every combination of the axes' values, the last axis varying fastest: [{key: value}, ...]."""
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise InputError(f"--vary {dup} is given twice")
    count = math.prod(len(a.values) for a in axes)
    if count > MAX_POINTS:
        raise InputError(f"the grid has {count:,} points; the limit is {MAX_POINTS:,}: use larger steps")
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*(a.values for a in axes))]


def parse_interval(text: str, key: str) -> tuple[str, float, float]:
    """``LO:HI`` for ``gaitc tune --within`` as (dimension, lo, hi) in SI, lo < hi."""
    parts = text.split(":")
    if len(parts) != 2 or not all(p.strip() for p in parts):
        raise InputError(f"--within expects LO:HI (e.g. 20deg:80deg), got {text!r}")
    dimension = dimension_of(key, parts)
    lo = _parse(parts[0], dimension, "LO", f"--within {text}")
    hi = _parse(parts[1], dimension, "HI", f"--within {text}")
    if not lo < hi:
        raise InputError(f"--within {text}: LO must be below HI")
    return dimension, lo, hi

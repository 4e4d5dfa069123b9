"""Quantities with units, parsed by a small grammar (never ``eval``).

    quantity := number [unit] | pi-fraction [rad]
    number   := [+-] digits [. digits] [e [+-] digits]
    pi-fraction := [+-] [number] 'pi' ['/' number]        e.g. pi/6, -pi/2, 2pi/3, 0.5 pi
    unit     := a name from the table of the quantity's dimension (deg, cm, ms, Hz, N m, kg cm, ...)

A bare number is in SI units (rad, m, s, kg, Hz, N m). Every value returned is SI; pulse widths
are returned in microseconds, the unit servo datasheets use. Every value is finite and at most
``MAX_MAGNITUDE`` in size (as is every number the grammar reads), and the text of a quantity is at
most ``MAX_TEXT`` characters, so no input can make the grammar yield NaN or inf or run long.
"""

from __future__ import annotations

import math
import re
from typing import Literal

from gaitc.errors import InputError, Location, did_you_mean

_KGF = 9.80665
MAX_MAGNITUDE = 1e15  # the largest number read or returned (gaitc.files.source.MAX_NUMBER for plain numbers)
MAX_TEXT = 64  # characters in one quantity ("-2.5e-3 kg cm^2" is 15)

# dimension -> unit spelling -> factor to SI
UNITS: dict[str, dict[str, float]] = {
    "angle": {"rad": 1.0, "deg": math.pi / 180, "°": math.pi / 180, "degree": math.pi / 180,
              "degrees": math.pi / 180, "mrad": 1e-3},
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "min": 60.0},
    "frequency": {"Hz": 1.0, "hz": 1.0, "kHz": 1e3, "1/s": 1.0},
    "mass": {"kg": 1.0, "g": 1e-3},
    "torque": {"N m": 1.0, "Nm": 1.0, "N*m": 1.0, "N.m": 1.0, "mN m": 1e-3, "kg cm": _KGF * 1e-2,
               "kgf cm": _KGF * 1e-2, "kg*cm": _KGF * 1e-2, "kgcm": _KGF * 1e-2},
    "pulse": {"us": 1.0, "µs": 1.0, "ms": 1e3},  # returned in microseconds
    "speed": {"m/s": 1.0, "cm/s": 1e-2, "mm/s": 1e-3},
    "accel": {"m/s^2": 1.0, "m/s2": 1.0, "cm/s^2": 1e-2, "cm/s2": 1e-2, "mm/s^2": 1e-3},
    "angular_speed": {"rad/s": 1.0, "deg/s": math.pi / 180, "rpm": 2 * math.pi / 60},
    "angular_accel": {"rad/s^2": 1.0, "rad/s2": 1.0, "deg/s^2": math.pi / 180, "deg/s2": math.pi / 180},
    "inertia": {"kg m^2": 1.0, "kg m2": 1.0, "kg*m^2": 1.0, "g cm^2": 1e-7, "kg cm^2": 1e-4},
    # a servo's damping: torque per angular speed at its output shaft
    "damping": {"N m s/rad": 1.0, "Nm s/rad": 1.0, "N*m*s/rad": 1.0, "N m/(rad/s)": 1.0, "mN m s/rad": 1e-3},
    "number": {},
}

SI_NAME = {"angle": "rad", "length": "m", "time": "s", "frequency": "Hz", "mass": "kg", "torque": "N m",
           "pulse": "us", "speed": "m/s", "accel": "m/s^2", "angular_speed": "rad/s",
           "angular_accel": "rad/s^2", "inertia": "kg m^2", "damping": "N m s/rad", "number": ""}

_UNSIGNED = r"(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER = rf"[+-]?{_UNSIGNED}"
_QUANTITY = re.compile(rf"^\s*(?P<num>{_NUMBER})\s*(?P<unit>.*?)\s*$")
_PI = re.compile(rf"^\s*(?P<sign>[+-]?)\s*(?P<mul>{_UNSIGNED})?\s*\*?\s*pi\s*(?:/\s*(?P<div>{_NUMBER}))?"
                 r"\s*(?P<unit>rad)?\s*$")


def _normalise_unit(unit: str) -> str:
    return re.sub(r"\s+", " ", unit.replace("·", " ").replace("⋅", " ")).strip()


def parse_quantity(value: object, dimension: str, where: Location | None = None) -> float:
    """``value`` (a YAML scalar) as a float in SI units of ``dimension`` (pulse: microseconds).

    Raises InputError naming the value, what was expected and close unit spellings.
    """
    table = UNITS[dimension]
    if isinstance(value, bool) or value is None:
        raise InputError(f"expected {_a(dimension)}, got {value!r}", where)
    if isinstance(value, (int, float)):
        number = _finite(value, value, where)
        if dimension == "pulse":
            raise InputError(f"a pulse width needs a unit, e.g. '{number:g} us'", where)
        return number
    if not isinstance(value, str):
        raise InputError(f"expected {_a(dimension)}, got {type(value).__name__}", where)
    text = value.strip()
    if len(text) > MAX_TEXT:
        raise InputError(f"expected {_a(dimension)}, got {len(text)} characters of text {text[:20]!r}...", where)
    if dimension == "angle" and "pi" in text:
        match = _PI.match(text)
        if not match:
            raise InputError(f"cannot read {value!r} as a fraction of pi (write e.g. pi/6 or 2pi/3)", where)
        mul = _finite(float(match["mul"]), value, where) if match["mul"] else 1.0
        div = _finite(float(match["div"]), value, where) if match["div"] else 1.0
        if div == 0:
            raise InputError(f"{value!r} divides by zero", where)
        sign = -1.0 if match["sign"] == "-" else 1.0
        return _finite(sign * mul * math.pi / div, value, where)
    match = _QUANTITY.match(text)
    if not match:
        raise InputError(f"cannot read {value!r} as {_a(dimension)}", where)
    number = _finite(float(match["num"]), value, where)
    unit = _normalise_unit(match["unit"])
    if not unit:
        if dimension == "pulse":
            raise InputError(f"a pulse width needs a unit, e.g. '{number:g} us'", where)
        return number
    if dimension == "number":
        raise InputError(f"expected a plain number, got {value!r}", where)
    if unit not in table:
        compact = unit.replace(" ", "")
        for spelling, factor in table.items():
            if spelling.replace(" ", "") == compact:
                return _finite(number * factor, value, where)
        raise InputError(
            f"unknown unit {unit!r} for {_a(dimension)}{did_you_mean(unit, table)}; "
            f"use one of: {', '.join(table)}",
            where,
        )
    return _finite(number * table[unit], value, where)


def _finite(number: float, raw: object, where: Location | None) -> float:
    """``number`` as a float if it is finite and at most MAX_MAGNITUDE in size (an ``int`` of any size)."""
    try:
        number = float(number)
    except OverflowError:  # an int beyond any float: too large, not NaN
        number = 2 * MAX_MAGNITUDE
    shown = repr(raw) if len(repr(raw)) <= 40 else f"{repr(raw)[:24]}... ({len(repr(raw))} characters)"
    if not math.isfinite(number):
        raise InputError(f"{shown} is not a finite number", where)
    if abs(number) > MAX_MAGNITUDE:
        raise InputError(f"{shown} is too large (at most {MAX_MAGNITUDE:g} in magnitude)", where)
    return number


def _describe(dimension: str) -> str:
    """The dimension's name without its article (callers write 'a'/'an' via ``_a``)."""
    names = {"accel": "linear acceleration", "angular_speed": "angular speed",
             "angular_accel": "angular acceleration", "pulse": "pulse width",
             "damping": "damping (torque per angular speed)"}
    return names.get(dimension, dimension.replace("_", " "))


def _a(dimension: str) -> str:
    name = _describe(dimension)
    return ("an " if name[0] in "aeiou" else "a ") + name


def format_quantity(value: float | None, unit: str, *, style: Literal["text", "compact"] = "text",
                    digits: int = 4) -> str:
    """``value``, in the SI ``unit``, as people read it: the one formatter of values for messages and tables.

    unit:   an SI unit name (``rad``, ``rad/s``, ``m``, ``N m``, ``B/s``, ``""`` for a plain number), a
            dimension of ``UNITS`` (``angle`` is ``rad``, ``number`` is ``""``), or ``%`` for a fraction
            shown in percent (0.25 is ``25.0 %``)
    style:  ``text`` (messages): ``digits`` significant digits, angles and their rates in ``deg``;
            ``compact`` (table cells, figures compared across lines): fixed decimals for the units people
            compare (angles 0.1°, angular rates 1°/s, lengths 0.1 mm, torques 0.001 N m, percent 0.1 %),
            ``digits`` significant digits otherwise
    None or a non-finite value is ``-``.
    """
    if value is None or not math.isfinite(value):
        return "-"
    unit = SI_NAME.get(unit, unit)
    if unit == "rad" or unit.startswith("rad/"):
        degrees = math.degrees(value)
        if style == "compact":
            return f"{degrees:.1f}°" if unit == "rad" else f"{degrees:.0f}°/{unit[4:]}"
        return f"{degrees:.{digits}g} deg{unit[3:]}"
    if unit == "%":
        return f"{100 * value:.1f} %" if style == "compact" else f"{100 * value:.{digits}g} %"
    if style == "compact" and unit == "m":
        return f"{value * 1000:.1f} mm"
    if style == "compact" and unit == "N m":
        return f"{value:.3f} N m"
    return f"{value:.{digits}g} {unit}".strip()

"""Typed reading of a YAML mapping with located errors, collected and raised once.

A ``Reader`` wraps one mapping and a declared set of allowed keys; each accessor checks the type,
units and range of one value, records an error (file:line:col: key.path: message) instead of
raising, and returns a safe value so that one pass finds every problem in a file.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace
from typing import overload

from gaitc._record import record
from gaitc.errors import InputError, InputErrors, Location, did_you_mean
from gaitc.files.source import Mapping, Sequence
from gaitc.files.units import SI_NAME, format_quantity, parse_quantity


@record
class Given:
    """A value from outside any file (a command-line option or an API argument) with the Location
    its errors name, e.g. ``Location("--rate")`` or ``Location("--set amplitud")``: placed into a
    gait document, it is read by the same rules as a file value and blamed on the option."""

    value: object
    where: Location


def given(value: object, name: str) -> Given:
    """``value`` as a Given named ``name`` (kept as is when it already is one)."""
    return value if isinstance(value, Given) else Given(value, Location(name))


def _bare_number(raw: object) -> bool:
    if isinstance(raw, bool):
        return False
    if isinstance(raw, (int, float)):
        return True
    try:
        float(str(raw).strip())
    except ValueError:
        return False
    return True


def limit_problem(
    value: float, raw: object, dimension: str, *, minimum: float | None = None, maximum: float | None = None,
    positive: bool = False,
) -> str | None:
    """What is wrong with ``value`` (SI, read from ``raw``) against its limits, or None when it is
    within them. One rule for file values and command-line options; a bare number out of range
    gets a reminder that it was read in SI units (``20`` as an angle is 20 rad)."""
    if positive and not value > 0:
        problem = f"must be greater than zero, got {raw!r}"
    elif minimum is not None and not value >= minimum:
        problem = f"must be at least {format_quantity(minimum, dimension)}, got {raw!r}"
    elif maximum is not None and not value <= maximum:
        problem = f"must be at most {format_quantity(maximum, dimension)}, got {raw!r}"
    else:
        return None
    si = SI_NAME.get(dimension, "")
    if si and _bare_number(raw) and value != 0:
        degrees = {"angle": "deg", "angular_speed": "deg/s", "angular_accel": "deg/s^2"}.get(dimension)
        if degrees:
            problem += (f" (a bare number is in {'radians' if si == 'rad' else si}: {raw} {si} = "
                        f"{format_quantity(value, dimension)}; write '{raw}{degrees}' for degrees)")
        else:
            problem += f" (a bare number is in {si})"
    return problem


class Reader:
    """Read the values of one mapping. ``errors`` is shared with child readers."""

    def __init__(
        self, mapping: Mapping, allowed: Iterable[str] | None, errors: list[InputError] | None = None,
        misplaced: dict[str, str] | None = None,
    ) -> None:
        """``allowed`` None accepts any key (the caller checks them). ``misplaced``: keys that are
        known elsewhere but wrong here, each with the message that says where it belongs."""
        self.mapping = mapping
        self.allowed = known = tuple(allowed) if allowed is not None else None
        self.errors: list[InputError] = [] if errors is None else errors
        for key in mapping if known is not None else ():
            if misplaced and key in misplaced:
                self.error(misplaced[key], key)
            elif known is not None and key not in known:
                self.error(
                    f"unknown key {key!r}{did_you_mean(str(key), known)}; allowed here: {', '.join(known)}",
                    key,
                )

    # -- plumbing ---------------------------------------------------------------------------------
    def where(self, key: str | None = None) -> Location:
        return self.mapping.where(key) if key is not None else self.mapping.location

    def error(self, message: str, key: str | None = None, where: Location | None = None) -> None:
        self.errors.append(InputError(message, where or self.where(key)))

    def has(self, key: str) -> bool:
        return key in self.mapping

    def raise_errors(self) -> None:
        """Raise every collected error at once (one error as itself). An error met more than once
        (a ``--set`` key applied to every segment of a sequence) is reported once."""
        unique = list({str(e): e for e in self.errors}.values())
        if len(unique) == 1:
            raise unique[0]
        if unique:
            raise InputErrors(unique)

    def missing(self, key: str, what: str) -> None:
        """A required key that is absent: reported at its mapping, under the key's own path."""
        loc = self.mapping.location
        path = f"{loc.key}.{key}" if loc.key else key
        self.error(f"missing required key {key!r} ({what})", where=replace(loc, key=path))

    # -- accessors --------------------------------------------------------------------------------
    def quantity(
        self,
        key: str,
        dimension: str,
        default: float | None = None,
        *,
        required: bool = False,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
    ) -> float | None:
        """A value with units, in SI; checked against ``minimum``/``maximum`` (and > 0 if positive)."""
        if key not in self.mapping:
            if required:
                self.missing(key, f"a {dimension.replace('_', ' ')}")
            return default
        return self.value_quantity(self.mapping[key], dimension, self.where(key), minimum, maximum, positive)

    def value_quantity(
        self,
        raw: object,
        dimension: str,
        where: Location,
        minimum: float | None = None,
        maximum: float | None = None,
        positive: bool = False,
    ) -> float | None:
        try:
            value = parse_quantity(raw, dimension, where)
        except InputError as exc:
            self.errors.append(exc)
            return None
        problem = limit_problem(value, raw, dimension, minimum=minimum, maximum=maximum, positive=positive)
        if problem:
            self.error(problem, where=where)
            return None
        return value

    def quantity_list(
        self, key: str, dimension: str, length: int | None = None, *, required: bool = False,
        minimum: float | None = None, maximum: float | None = None, positive: bool = False,
    ) -> list[float] | None:
        """A list of quantities (optionally of a fixed length)."""
        seq = self.sequence(key, required=required, length=length)
        if seq is None:
            return None
        values = [self.value_quantity(item, dimension, seq.where(i), minimum, maximum, positive)
                  for i, item in enumerate(seq)]
        read = [v for v in values if v is not None]
        return read if len(read) == len(values) else None

    def sequence(self, key: str, *, required: bool = False, length: int | None = None) -> Sequence | None:
        if key not in self.mapping:
            if required:
                self.missing(key, "a list")
            return None
        value = self.mapping[key]
        if not isinstance(value, Sequence):
            self.error(f"expected a list, got {_kind(value)}", key)
            return None
        if length is not None and len(value) != length:
            self.error(f"expected a list of {length} values, got {len(value)}", key)
            return None
        return value

    @overload
    def string(self, key: str, default: str, *, required: bool = False,
               choices: Iterable[str] | None = None) -> str: ...

    @overload
    def string(self, key: str, default: None = None, *, required: bool = False,
               choices: Iterable[str] | None = None) -> str | None: ...

    def string(
        self, key: str, default: str | None = None, *, required: bool = False, choices: Iterable[str] | None = None
    ) -> str | None:
        """A word; ``default`` where it is absent or invalid (the error is collected)."""
        if key not in self.mapping:
            if required:
                self.missing(key, "a word")
            return default
        value = self.mapping[key]
        if not isinstance(value, str):
            self.error(f"expected a word or text, got {_kind(value)}", key)
            return default
        if choices is not None:
            choices = tuple(choices)
            if value not in choices:
                self.error(
                    f"unknown value {value!r}{did_you_mean(value, choices)}; expected one of: {', '.join(choices)}",
                    key,
                )
                return default
        return value

    @overload
    def integer(self, key: str, default: int, *, required: bool = False, minimum: int | None = None,
                maximum: int | None = None) -> int: ...

    @overload
    def integer(self, key: str, default: None = None, *, required: bool = False, minimum: int | None = None,
                maximum: int | None = None) -> int | None: ...

    def integer(
        self, key: str, default: int | None = None, *, required: bool = False,
        minimum: int | None = None, maximum: int | None = None,
    ) -> int | None:
        if key not in self.mapping:
            if required:
                self.missing(key, "a whole number")
            return default
        return self.value_integer(self.mapping[key], self.where(key), minimum, maximum, default)

    @overload
    def value_integer(self, value: object, where: Location, minimum: int | None, maximum: int | None,
                      default: int) -> int: ...

    @overload
    def value_integer(self, value: object, where: Location, minimum: int | None = None, maximum: int | None = None,
                      default: None = None) -> int | None: ...

    def value_integer(
        self, value: object, where: Location, minimum: int | None = None, maximum: int | None = None,
        default: int | None = None,
    ) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(f"expected a whole number, got {value!r}", where=where)
            return default
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            self.error(f"must be {_bounds(minimum, maximum)}, got {value}", where=where)
            return default
        return value

    def number(
        self, key: str, default: float | None = None, *, minimum: float | None = None,
        maximum: float | None = None, positive: bool = False,
    ) -> float | None:
        """A plain (unitless) number."""
        if key not in self.mapping:
            return default
        value = self.mapping[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.error(f"expected a finite number, got {value!r}", key)
            return default
        if positive and not value > 0:
            self.error(f"must be greater than zero, got {value!r}", key)
            return default
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            self.error(f"must be {_bounds(minimum, maximum)}, got {value!r}", key)
            return default
        return float(value)

    def boolean(self, key: str, default: bool) -> bool:
        if key not in self.mapping:
            return default
        value = self.mapping[key]
        if not isinstance(value, bool):
            self.error(f"expected true or false, got {value!r}", key)
            return default
        return value

    def child(self, key: str, allowed: Iterable[str] | None, *, required: bool = False) -> Reader | None:
        """A reader for the mapping under ``key`` (None when absent or not a mapping)."""
        if key not in self.mapping:
            if required:
                self.missing(key, "a mapping")
            return None
        value = self.mapping[key]
        if not isinstance(value, Mapping):
            self.error(f"expected a mapping of keys, got {_kind(value)}", key)
            return None
        return Reader(value, allowed, self.errors)


def _bounds(minimum: float | None, maximum: float | None) -> str:
    if minimum is not None and maximum is not None:
        return f"between {minimum:g} and {maximum:g}"
    return f"at least {minimum:g}" if minimum is not None else f"at most {maximum:g}"


def _kind(value: object) -> str:
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, Sequence):
        return "a list"
    return repr(value)

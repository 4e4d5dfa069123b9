"""Typed reading of a YAML mapping with located errors, collected and raised once.

A ``Reader`` wraps one mapping and a declared set of allowed keys; each accessor checks the type,
units and range of one value, records an error (file:line:col: key.path: message) instead of
raising, and returns a safe value so that one pass finds every problem in a file.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace

from gaitc.errors import InputError, InputErrors, Location, did_you_mean
from gaitc.source import Mapping, Sequence
from gaitc.units import format_quantity, parse_quantity


class Reader:
    """Read the values of one mapping. ``errors`` is shared with child readers."""

    def __init__(
        self, mapping: Mapping, allowed: Iterable[str] | None, errors: list[InputError] | None = None
    ) -> None:
        """``allowed`` None accepts any key (the caller checks them)."""
        self.mapping = mapping
        self.allowed = tuple(allowed) if allowed is not None else None
        self.errors: list[InputError] = [] if errors is None else errors
        for key in mapping if self.allowed is not None else ():
            if key not in self.allowed:
                self.error(
                    f"unknown key {key!r}{did_you_mean(str(key), self.allowed)}; "
                    f"allowed here: {', '.join(self.allowed)}",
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
        """Raise every collected error at once (one error as itself)."""
        if len(self.errors) == 1:
            raise self.errors[0]
        if self.errors:
            raise InputErrors(list(self.errors))

    def _missing(self, key: str, what: str) -> None:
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
                self._missing(key, f"a {dimension.replace('_', ' ')}")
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
        if positive and not value > 0:
            self.error(f"must be greater than zero, got {raw!r}", where=where)
            return None
        if minimum is not None and value < minimum:
            self.error(f"must be at least {format_quantity(minimum, dimension)}, got {raw!r}", where=where)
            return None
        if maximum is not None and value > maximum:
            self.error(f"must be at most {format_quantity(maximum, dimension)}, got {raw!r}", where=where)
            return None
        return value

    def quantity_list(
        self, key: str, dimension: str, length: int | None = None, *, required: bool = False, **limits: float
    ) -> list[float] | None:
        """A list of quantities (optionally of a fixed length)."""
        seq = self.sequence(key, required=required, length=length)
        if seq is None:
            return None
        values = [self.value_quantity(item, dimension, seq.where(i), **limits) for i, item in enumerate(seq)]
        return None if any(v is None for v in values) else values  # type: ignore[return-value]

    def sequence(self, key: str, *, required: bool = False, length: int | None = None) -> Sequence | None:
        if key not in self.mapping:
            if required:
                self._missing(key, "a list")
            return None
        value = self.mapping[key]
        if not isinstance(value, Sequence):
            self.error(f"expected a list, got {_kind(value)}", key)
            return None
        if length is not None and len(value) != length:
            self.error(f"expected a list of {length} values, got {len(value)}", key)
            return None
        return value

    def string(
        self, key: str, default: str | None = None, *, required: bool = False, choices: Iterable[str] | None = None
    ) -> str | None:
        if key not in self.mapping:
            if required:
                self._missing(key, "a word")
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

    def integer(
        self, key: str, default: int | None = None, *, required: bool = False,
        minimum: int | None = None, maximum: int | None = None,
    ) -> int | None:
        if key not in self.mapping:
            if required:
                self._missing(key, "a whole number")
            return default
        return self.value_integer(self.mapping[key], self.where(key), minimum, maximum, default)

    def value_integer(
        self, value: object, where: Location, minimum: int | None = None, maximum: int | None = None,
        default: int | None = None,
    ) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(f"expected a whole number, got {value!r}", where=where)
            return default
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            self.error(f"must be between {minimum} and {maximum}, got {value}", where=where)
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
            bounds = (f"between {minimum:g} and {maximum:g}" if minimum is not None and maximum is not None
                      else f"at least {minimum:g}" if minimum is not None else f"at most {maximum:g}")
            self.error(f"must be {bounds}, got {value!r}", key)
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
                self._missing(key, "a mapping")
            return None
        value = self.mapping[key]
        if not isinstance(value, Mapping):
            self.error(f"expected a mapping of keys, got {_kind(value)}", key)
            return None
        return Reader(value, allowed, self.errors)


def _kind(value: object) -> str:
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, Sequence):
        return "a list"
    return repr(value)

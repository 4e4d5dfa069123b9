"""Bounds on the values a user gives, in SI units, read by the gait schema and by the command-line
options alike, so that a value is held to one rule wherever it comes from (a file, ``--set`` or an
option). Each entry is keyword arguments of ``Reader.quantity`` / ``Quantity``."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from gaitc.errors import InputError, Location

if TYPE_CHECKING:
    from gaitc.files.reader import Reader
    from gaitc.types import Profile

RATE = {"positive": True, "maximum": 10_000.0}  # sample rate, Hz
DURATION = {"positive": True}  # s; the sample-count bound (MAX_SAMPLES below) limits it with the rate
FRICTION = {"minimum": 0.0, "maximum": 5.0}  # Coulomb mu of the floor
SLOPE = {"minimum": -math.radians(60), "maximum": math.radians(60)}  # floor incline, rad
BLEND = {"minimum": 0.0, "maximum": 3600.0}  # s
WINDOW = {"minimum": 0.0, "maximum": 1.0}  # torque averaging window, s (and shorter than the gait)

MAX_SAMPLES = 2_000_000  # samples in one trajectory (11 h at 50 Hz)
MAX_CHECK_BYTES = 4 * 2**30  # memory the check of one trajectory may take
# Peak memory of `gaitc check` per sample, measured (benchmarks/check_memory.py): a planar
# body (pitch joints only) about 0.8 kB per link, a spatial one about 30 B per link^3 (9 links: 19 kB,
# 17: 134 kB, 33: 735 kB)
_PLANAR_BYTES_PER_LINK = 800
_SPATIAL_BYTES_PER_LINK3 = 30


def check_bytes(samples: int, profile: Profile) -> float:
    """The memory (bytes) checking ``samples`` samples on ``profile`` takes, from the measured model above."""
    links = len(profile.links)
    if all(j.axis == "pitch" for j in profile.joints):
        return float(samples) * _PLANAR_BYTES_PER_LINK * links
    return float(samples) * _SPATIAL_BYTES_PER_LINK3 * links**3


def refuse_oversize(samples: float, profile: Profile, where: Location | None, what: str) -> None:
    """An ``InputError`` at ``where`` when a trajectory of ``samples`` samples (``what``: how it came to
    be that long) exceeds ``MAX_SAMPLES`` or would need more than ``MAX_CHECK_BYTES`` to check."""
    need = check_bytes(samples, profile)  # type: ignore[arg-type]
    if not (samples <= MAX_SAMPLES and need <= MAX_CHECK_BYTES):
        count = f"{samples:,.0f}" if samples < 1e15 else (f"{samples:.3g}" if math.isfinite(samples) else "over 1e308")
        raise InputError(
            f"{what} is {count} samples; checking them on profile {profile.name!r} ({len(profile.links)} "
            f"links) would take about {need / 2**30:.3g} GiB of memory. The limits are {MAX_SAMPLES:,} samples "
            f"and {MAX_CHECK_BYTES / 2**30:g} GiB: lower the rate or the duration",
            where,
        )


def read_environment(top: Reader) -> dict:
    """A gait's or sequence's ``environment:`` (friction, slope), each held to its bound above."""
    er = top.child("environment", ("friction", "slope"))
    if er is None:
        return {}
    env = {}
    mu = er.number("friction", None, **FRICTION)
    if mu is not None:
        env["friction"] = mu
    slope = er.quantity("slope", "angle", **SLOPE)
    if slope is not None:
        env["slope"] = slope
    return env

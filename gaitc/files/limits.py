"""Bounds on the values a user gives, in SI units, read by the gait schema and by the command-line
options alike, so that a value is held to one rule wherever it comes from (a file, ``--set`` or an
option). Each entry is keyword arguments of ``Reader.quantity`` / ``Quantity``."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypedDict

from gaitc.errors import InputError, Location

if TYPE_CHECKING:
    from gaitc.files.reader import Reader
    from gaitc.types import Profile


class Limits(TypedDict, total=False):
    """Keyword arguments of ``Reader.quantity`` / ``Quantity``: the bounds of one value."""

    minimum: float
    maximum: float
    positive: bool


RATE: Limits = {"positive": True, "maximum": 10_000.0}  # sample rate, Hz
DURATION: Limits = {"positive": True}  # s; the sample-count bound (MAX_SAMPLES below) limits it with the rate
FRICTION: Limits = {"minimum": 0.0, "maximum": 5.0}  # Coulomb mu of the floor
SLOPE: Limits = {"minimum": -math.radians(60), "maximum": math.radians(60)}  # floor incline, rad
BLEND: Limits = {"minimum": 0.0, "maximum": 3600.0}  # s
WINDOW: Limits = {"minimum": 0.0, "maximum": 1.0}  # torque averaging window, s (and shorter than the gait)

MAX_SAMPLES = 10_000_000  # samples in one trajectory (2.8 h at 1 kHz)
MAX_CHECK_BYTES = 4 * 2**30  # memory the check of one trajectory may take
# The check runs its heavy stages over time blocks (gaitc.check.blocked): its memory is what it keeps
# per sample (the trajectory, the torque series) plus one block's work. Work per sample of a block,
# measured (benchmarks/check_memory.py, unblocked): a planar body (pitch joints only) about 0.8 kB
# per link, a spatial one about 30 B per link^3 (9 links: 19 kB, 17: 134 kB)
_PLANAR_BYTES_PER_LINK = 800
_SPATIAL_BYTES_PER_LINK3 = 30
# kept per sample: about 64 B per joint (angles, torques, sustained, power, speeds) and 8 B per link
# (normal forces) over some 200 B of time, CoG, friction need (measured: 611 B for 8 joints, 9 links)
_KEPT_BYTES_PER_JOINT = 64
_KEPT_BYTES_PER_LINK = 8
_KEPT_BYTES = 200
CHECK_BLOCK_BYTES = 64 * 2**20  # the work of one block
CHECK_PAD_TIME = 1.5  # s of overlap on each side of a block (see gaitc.check.blocked)


def work_bytes(profile: Profile) -> float:
    """Bytes the check's estimator works with per sample of a block on ``profile`` (measured model)."""
    links = len(profile.links)
    if all(j.axis == "pitch" for j in profile.joints):
        return float(_PLANAR_BYTES_PER_LINK * links)
    return float(_SPATIAL_BYTES_PER_LINK3 * links**3)


def check_block(profile: Profile, rate: float) -> tuple[int, int]:
    """(samples a block of the check keeps, samples of overlap on each side) at ``rate`` Hz: a block's
    work about CHECK_BLOCK_BYTES, and at least 4 times its overlap."""
    pad = max(32, int(math.ceil(CHECK_PAD_TIME * rate))) if rate > 0 and math.isfinite(rate) else 32
    return max(4 * pad, int(CHECK_BLOCK_BYTES // work_bytes(profile))), pad


def check_bytes(samples: float, profile: Profile, rate: float = 100.0) -> float:
    """The memory (bytes) checking ``samples`` samples at ``rate`` Hz on ``profile`` takes, from the
    measured model above: what is kept per sample, and one block's work (the whole run's, when
    shorter)."""
    block, pad = check_block(profile, rate)
    kept = (_KEPT_BYTES_PER_JOINT * len(profile.joints) + _KEPT_BYTES_PER_LINK * len(profile.links)
            + _KEPT_BYTES)
    return float(samples) * kept + min(float(samples), 2.0 * (block + 2 * pad)) * work_bytes(profile)


def refuse_oversize(samples: float, profile: Profile, where: Location | None, what: str,
                    rate: float = 100.0) -> None:
    """An ``InputError`` at ``where`` when a trajectory of ``samples`` samples at ``rate`` Hz (``what``:
    how it came to be that long) exceeds ``MAX_SAMPLES`` or would need more than ``MAX_CHECK_BYTES``
    to check."""
    need = check_bytes(samples, profile, rate)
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

"""Calibration: joint angles (rad) to the units a servo controller speaks, per joint, through the profile.

    servo_angle = sign * joint_angle + offset                      (rad; ``servo.range`` limits it)
    f           = (servo_angle - range_lo) / (range_hi - range_lo)  (0 at one end, 1 at the other)
    value       = u_lo * (1 - f) + u_hi * f                         (a straight line, exact at both ends)
    units       = round(value), nearest with ties away from zero

where (u_lo, u_hi), the units at the two ends of ``servo.range``, are:

- ``us``   R/C pulse width in microseconds: ``servo.pulse``;
- ``qus``  Maestro quarter-microseconds: 4 x ``servo.pulse``;
- ``ssc``  Mini SSC position 0-254 (127 = neutral, the middle): by default the range's ends map onto
  0 and 254 (the Mini SSC II has no published microseconds per step, so the servo's travel is assumed
  to span the controller's); with ``controller.options.ssc_pulse: [P0, P254]`` (pulse widths at
  positions 0 and 254, e.g. the Maestro's 1023.75 us and 1976.25 us) the position is the straight-line
  map of the servo's pulse width instead, so values beyond 0-254 are possible and are refused;
- ``ticks`` bus-servo position: ``centre + servo_angle * per_turn / (2 pi)`` from ``servo.ticks``
  (Dynamixel X: 4096 per turn, centre 2048; AX-12: 1228.8 per turn = 1024 per 300 deg, centre 512).

Rounding is to the nearest unit, ties away from zero (never banker's rounding), so a decoded angle is
within half a unit of the requested one. Where an end of the range is not a whole unit (e.g. an AX-12 at
149 deg, tick 1020.59), a value that would round past it is kept at the last whole unit inside the range
(1020): there the error is under one unit. A servo angle outside ``servo.range`` is never
turned into units: ``to_units`` raises ``ViolationError`` naming the joint, the time and the value unless
``clamp=True`` (what ``compile --force`` uses, after ``check`` has reported it). Angles within 1e-9 rad of
an end count as the end (floating-point noise of a gait that uses the full range). Values a controller
cannot take (``limits``: Mini SSC 0-254, Maestro 14 bits, SSC-32 500-2500 us, ``ticks.min``-``max``)
are refused the same way, even with ``clamp``: they mean the profile and the controller disagree.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from gaitc._record import record
from gaitc.errors import InputError, Location, ViolationError
from gaitc.types import Profile, Ticks, Trajectory

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

UNITS: tuple[str, ...] = ("us", "qus", "ssc", "ticks")
ANGLE_TOLERANCE = 1e-9  # rad
SSC_MAX = 254


@record
class UnitMap:
    """The straight line of one unit for every joint: servo angles ``a_lo, a_hi`` (J,) rad map to
    ``u_lo, u_hi`` (J,) units; ``lo_int, hi_int`` (J,) are the whole units inside that span."""

    unit: str
    a_lo: np.ndarray
    a_hi: np.ndarray
    u_lo: np.ndarray
    u_hi: np.ndarray

    @property
    def lo_int(self) -> np.ndarray:
        return np.ceil(np.minimum(self.u_lo, self.u_hi) - 1e-9).astype(np.int64)

    @property
    def hi_int(self) -> np.ndarray:
        return np.floor(np.maximum(self.u_lo, self.u_hi) + 1e-9).astype(np.int64)

    @property
    def step(self) -> np.ndarray:
        """(J,) rad of servo angle per unit."""
        return np.abs((self.a_hi - self.a_lo) / (self.u_hi - self.u_lo))


def round_half_away(x: np.ndarray) -> np.ndarray:
    """Round to the nearest integer, ties away from zero (2.5 -> 3, -2.5 -> -3); int64."""
    x = np.asarray(x, dtype=float)
    return (np.sign(x) * np.floor(np.abs(x) + 0.5)).astype(np.int64)


def _joint_arrays(profile: Profile) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    sign = np.array([j.sign for j in profile.joints], dtype=float)
    offset = np.array([j.offset for j in profile.joints], dtype=float)
    lo = np.array([j.servo.range[0] for j in profile.joints], dtype=float)
    hi = np.array([j.servo.range[1] for j in profile.joints], dtype=float)
    return sign, offset, lo, hi


def servo_angles(angles: np.ndarray, profile: Profile) -> np.ndarray:
    """angles: (T, J) joint angles rad -> (T, J) servo angles rad (``sign * q + offset``)."""
    sign, offset, _, _ = _joint_arrays(profile)
    angles = np.asarray(angles, dtype=float)
    if angles.ndim != 2 or angles.shape[1] != len(profile.joints):
        raise ValueError(f"angles must be (T, {len(profile.joints)}), got {angles.shape}")
    return angles * sign + offset


def joint_range(profile: Profile) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (J,) joint-angle limits rad equivalent to each servo's range under its calibration."""
    sign, offset, lo, hi = _joint_arrays(profile)
    a, b = (lo - offset) / sign, (hi - offset) / sign
    return np.minimum(a, b), np.maximum(a, b)


def clamp_angles(angles: np.ndarray, profile: Profile) -> np.ndarray:
    """angles: (T, J) joint angles rad clipped so every servo angle is inside its range."""
    lo, hi = joint_range(profile)
    return np.clip(np.asarray(angles, dtype=float), lo, hi)


def clamp_to_range(traj: Trajectory, profile: Profile) -> Trajectory:
    """The trajectory with every joint angle clipped to its servo's range (``compile --force``)."""
    return traj.with_angles(clamp_angles(traj.angles, profile))


def _when(time: np.ndarray | None, t: int) -> str:
    return f"t={float(time[t]):.3f} s" if time is not None else f"sample {t}"


def _first_bad(mask: np.ndarray) -> tuple[int, int, int]:
    """(time index, joint index, count) of the first True in a (T, J) mask, earliest time first."""
    t, j = np.argwhere(mask)[0]
    return int(t), int(j), int(mask.sum())


def check_range(angles: np.ndarray, profile: Profile, time: np.ndarray | None = None) -> None:
    """Raise ``ViolationError`` if any servo angle of ``angles`` (T, J) rad is outside its range."""
    a = servo_angles(angles, profile)
    _, _, lo, hi = _joint_arrays(profile)
    bad = (a < lo - ANGLE_TOLERANCE) | (a > hi + ANGLE_TOLERANCE) | ~np.isfinite(a)
    if not bad.any():
        return
    t, j, count = _first_bad(bad)
    more = f"; {count - 1} more sample(s) out of range" if count > 1 else ""
    joint = profile.joints[j]
    raise ViolationError(
        f"joint {joint.name!r} (joint {j + 1}) at {_when(time, t)}: servo angle "
        f"{math.degrees(a[t, j]):.2f} deg (joint angle {math.degrees(float(np.asarray(angles)[t, j])):.2f} deg) "
        f"is outside the servo range [{math.degrees(lo[j]):.2f}, {math.degrees(hi[j]):.2f}] deg{more}"
    )


def _need(profile: Profile, what: str, unit: str) -> None:
    missing = [j.name for j in profile.joints if getattr(j.servo, what) is None]
    if missing:
        kind = "R/C pulse widths (servo.pulse)" if what == "pulse" else "bus-servo ticks (servo.ticks)"
        raise InputError(
            f"unit {unit!r} needs {kind}, which joint(s) {', '.join(missing)} of profile "
            f"{profile.name!r} do not give", Location(profile.source or profile.name, key="servo." + what)
        )


def _pulses(profile: Profile, unit: str) -> np.ndarray:
    """(J, 2) us: each joint's pulse widths at its range's two ends (an InputError where one has none)."""
    _need(profile, "pulse", unit)
    return np.array([j.servo.pulse for j in profile.joints if j.servo.pulse is not None], dtype=float).reshape(-1, 2)


def _ticks(profile: Profile, unit: str) -> list[Ticks]:
    """Each joint's position ticks (an InputError where one has none)."""
    _need(profile, "ticks", unit)
    return [j.servo.ticks for j in profile.joints if j.servo.ticks is not None]


def ssc_pulse(profile: Profile) -> tuple[float, float] | None:
    """``controller.options.ssc_pulse``: pulse widths (us) at Mini SSC positions 0 and 254, or None."""
    raw = profile.controller.options.get("ssc_pulse")
    if raw is None:
        return None
    where = Location(profile.source or profile.name, key="controller.options.ssc_pulse")
    if not isinstance(raw, (list, tuple)) or len(raw) != 2:
        raise InputError("expected [pulse at position 0, pulse at position 254], e.g. [1000 us, 2000 us]",
                         where)
    from gaitc.files.units import parse_quantity

    p0, p254 = (parse_quantity(v, "pulse", where) for v in raw)
    if p0 == p254:
        raise InputError("the pulse widths at positions 0 and 254 must differ", where)
    return p0, p254


def unit_map(profile: Profile, unit: str) -> UnitMap:
    """The straight-line map of ``unit`` for every joint of ``profile`` (see the module docstring)."""
    _, _, lo, hi = _joint_arrays(profile)
    if unit in ("us", "qus"):
        scale = 4.0 if unit == "qus" else 1.0
        pulse = _pulses(profile, unit)
        u_lo, u_hi = pulse[:, 0] * scale, pulse[:, 1] * scale
    elif unit == "ssc":
        pulses = ssc_pulse(profile)
        if pulses is None:
            u_lo, u_hi = np.zeros_like(lo), np.full_like(hi, float(SSC_MAX))
        else:
            p0, p254 = pulses
            pulse = _pulses(profile, unit)
            p_lo, p_hi = pulse[:, 0], pulse[:, 1]
            u_lo, u_hi = (p_lo - p0) * SSC_MAX / (p254 - p0), (p_hi - p0) * SSC_MAX / (p254 - p0)
    elif unit == "ticks":
        ticks = _ticks(profile, unit)
        centre = np.array([t.centre for t in ticks], dtype=float)
        k = np.array([t.per_turn for t in ticks], dtype=float) / (2 * math.pi)
        u_lo, u_hi = centre + lo * k, centre + hi * k
    else:
        raise ValueError(f"unknown unit {unit!r}; known: {', '.join(UNITS)}")
    return UnitMap(unit, lo, hi, np.asarray(u_lo, dtype=float), np.asarray(u_hi, dtype=float))


def device_limits(profile: Profile, unit: str) -> tuple[np.ndarray, np.ndarray] | None:
    """The limits the unit itself imposes: ssc 0-254, ticks ``min``-``max``; None for us/qus."""
    n = len(profile.joints)
    if unit == "ssc":
        return np.zeros(n, dtype=np.int64), np.full(n, SSC_MAX, dtype=np.int64)
    if unit == "ticks":
        ticks = _ticks(profile, unit)
        return (np.array([t.min for t in ticks], dtype=np.int64), np.array([t.max for t in ticks], dtype=np.int64))
    return None


def to_units(angles: np.ndarray, profile: Profile, unit: str, *, time: np.ndarray | None = None,
             clamp: bool = False, limits: tuple[ArrayLike, ArrayLike] | None = None,
             limit_name: str = "") -> np.ndarray:
    """angles: (T, J) joint angles rad -> (T, J) int64 servo units (``us``, ``qus``, ``ssc``, ``ticks``).

    ``time`` (T,) s names the moment of a violation; ``clamp`` clips servo angles to their range
    instead of raising; ``limits`` (lo, hi), scalars or (J,), are what the controller accepts
    (``limit_name`` says whose limits they are in the message).
    """
    angles = np.asarray(angles, dtype=float)
    if clamp:
        angles = clamp_angles(angles, profile)
    else:
        check_range(angles, profile, time)
    m = unit_map(profile, unit)
    a = np.clip(servo_angles(angles, profile), m.a_lo, m.a_hi)  # only the 1e-9 rad tolerance is clipped
    f = (a - m.a_lo) / (m.a_hi - m.a_lo)
    units = np.clip(round_half_away(m.u_lo * (1.0 - f) + m.u_hi * f), m.lo_int, m.hi_int)
    bounds = [(b, name) for b, name in ((device_limits(profile, unit), f"the servo's {unit} limits"),
                                        (limits, limit_name or "the controller's limits")) if b is not None]
    for (lo, hi), name in bounds:
        bad = (units < np.asarray(lo)) | (units > np.asarray(hi))
        if bad.any():
            t, j, count = _first_bad(bad)
            lo_j, hi_j = np.broadcast_to(lo, units.shape[1:])[j], np.broadcast_to(hi, units.shape[1:])[j]
            more = f"; {count - 1} more sample(s)" if count > 1 else ""
            raise ViolationError(
                f"joint {profile.joints[j].name!r} (joint {j + 1}) at {_when(time, t)}: servo angle "
                f"{math.degrees(a[t, j]):.2f} deg maps to {units[t, j]} {unit}, outside {name} "
                f"{lo_j}-{hi_j} {unit}{more}; the profile's calibration and its controller disagree"
            )
    return units


def from_units(units: np.ndarray, profile: Profile, unit: str) -> np.ndarray:
    """units: (T, J) servo units -> (T, J) joint angles rad: the inverse straight line.

    For the virtual controller and for reports; tests check it against independent formulas.
    """
    m = unit_map(profile, unit)
    sign, offset, _, _ = _joint_arrays(profile)
    f = (np.asarray(units, dtype=float) - m.u_lo) / (m.u_hi - m.u_lo)
    return (m.a_lo * (1.0 - f) + m.a_hi * f - offset) / sign


def resolution(profile: Profile, unit: str) -> np.ndarray:
    """(J,) joint-angle rad per unit; a decoded angle is within half of it of the one requested."""
    return unit_map(profile, unit).step

"""How the curve parameter s advances with time: the trapezoidal speed profile of eq. (31).

    s'' = +a for 0 <= t < ramp,  0 while cruising,  -a for duration - ramp <= t <= duration

so s' rises linearly to the cruise speed v = a * ramp, holds, and falls back to zero at the end; a
ramp of 0 is constant speed. The chapter's case is a = 0.0625 m/s^2, T = 32 s, ramp = T/10.
"""

from __future__ import annotations

import numpy as np

from gaitc.types import Motion


def sample_times(duration: float, rate: float) -> np.ndarray:
    """(T,) s: 0, 1/rate, ... up to and including ``duration`` (rounded to the nearest sample)."""
    count = int(round(duration * rate)) + 1
    return np.arange(count, dtype=float) / rate


def curve_parameter(t: np.ndarray, motion: Motion) -> np.ndarray:
    """s(t) in m for times ``t`` (T,) s, per eq. (31), with s(0) = 0."""
    t = np.clip(np.asarray(t, dtype=float), 0.0, motion.duration)
    v, r, d = motion.cruise, motion.ramp, motion.duration
    if r <= 0:
        return motion.sign * v * t
    a = v / r
    s = np.where(
        t < r,
        0.5 * a * t**2,
        np.where(t <= d - r, 0.5 * a * r**2 + v * (t - r), motion.travel - 0.5 * a * (d - t) ** 2),
    )
    return motion.sign * s

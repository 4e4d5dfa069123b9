"""s(t) against eq. (31): constant acceleration a for the ramp, cruise, deceleration to rest."""

import numpy as np
import pytest

from gaitc.gait.motion import curve_parameter, sample_times
from gaitc.types import Motion


def test_chapter_case_matches_eq31():
    a, big_t = 0.0625, 32.0
    motion = Motion(cruise=a * big_t / 10, duration=big_t, ramp=big_t / 10)
    t = sample_times(big_t, 1000.0)
    s = curve_parameter(t, motion)
    dt = 1e-3
    # eq. 31 integrated by hand: piecewise constant s'' (a, 0, -a)
    sdd = np.where(t < big_t / 10, a, np.where(t < 9 * big_t / 10, 0.0, -a))
    v_expected = np.concatenate([[0.0], np.cumsum(0.5 * (sdd[1:] + sdd[:-1]) * dt)])
    v = np.gradient(s, dt)
    assert np.max(np.abs(v[1:-1] - v_expected[1:-1])) < 2e-4
    assert s[0] == 0.0
    assert np.gradient(s, dt)[0] == pytest.approx(0.0, abs=1e-3)
    assert (s[-1] - s[-2]) / dt == pytest.approx(0.0, abs=1e-3)
    assert v[len(t) // 2] == pytest.approx(0.2, rel=1e-9)
    assert s[-1] == pytest.approx(0.2 * (32 - 3.2), rel=1e-12)


def test_backward_mirrors_forward_and_constant_speed_has_no_ramp():
    fwd = Motion(0.1, 10.0, 1.0, 1)
    back = Motion(0.1, 10.0, 1.0, -1)
    t = sample_times(10.0, 50.0)
    assert np.allclose(curve_parameter(t, back), -curve_parameter(t, fwd))
    flat = curve_parameter(t, Motion(0.1, 10.0, 0.0))
    assert np.allclose(flat, 0.1 * t)


def test_sample_times_include_both_ends():
    t = sample_times(2.0, 50.0)
    assert t[0] == 0.0 and t[-1] == pytest.approx(2.0) and len(t) == 101

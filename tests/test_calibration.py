"""Calibration: joint angles to servo units, against values worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitc.errors import InputError, ViolationError
from gaitc.targets import calibration as cal
from gaitc.types import Controller, Joint, JointInfo, Link, Profile, Provenance, Servo, Ticks, Trajectory

DEG = math.pi / 180


def profile(servos: list[Servo], offsets=None, signs=None, options=None, channels=None) -> Profile:
    n = len(servos)
    links = tuple(Link(f"l{k}", 0.07, 0.1, (0.07, 0.03, 0.03), (1e-5, 1e-5, 1e-5)) for k in range(n + 1))
    joints = tuple(Joint(f"j{k + 1}", "pitch", s, (offsets or [0.0] * n)[k], (signs or [1] * n)[k])
                   for k, s in enumerate(servos))
    return Profile("cal-test", "", links, joints, Controller("mini-ssc", 9600, 30.0, options=options or {},
                                                             channels=tuple(channels or range(n))))


def rc(lo=-90 * DEG, hi=90 * DEG, pulse=(500.0, 2500.0)) -> Servo:
    return Servo((lo, hi), 5.0, 1.0, 0.8, pulse=pulse)


X_TICKS = Ticks(2048, 4096, 0, 4095)


def bus(lo=-100 * DEG, hi=100 * DEG, ticks=X_TICKS) -> Servo:
    return Servo((lo, hi), 5.0, 1.0, 0.8, ticks=ticks)


def test_round_half_away_from_zero():
    got = cal.round_half_away(np.array([0.5, 1.5, 2.5, -0.5, -2.5, 2.4999, 1510.5]))
    assert got.tolist() == [1, 2, 3, -1, -3, 2, 1511]


def test_exact_at_both_ends_and_middle_for_every_unit():
    p = profile([rc()])
    q = np.array([[-90 * DEG], [0.0], [90 * DEG]])
    assert cal.to_units(q, p, "us")[:, 0].tolist() == [500, 1500, 2500]
    assert cal.to_units(q, p, "qus")[:, 0].tolist() == [2000, 6000, 10000]
    assert cal.to_units(q, p, "ssc")[:, 0].tolist() == [0, 127, 254]
    pb = profile([bus(-90 * DEG, 90 * DEG)])
    assert cal.to_units(q, pb, "ticks")[:, 0].tolist() == [1024, 2048, 3072]


def test_ties_round_away_not_to_even():
    # range [-512, 512] rad onto [1000, 2024] us: 1 us per rad, every value below is exact in binary
    p = profile([rc(-512.0, 512.0, (1000.0, 2024.0))])
    q = np.array([[0.5], [-1.5], [-0.5]])  # 1512.5, 1510.5, 1511.5 us
    assert cal.to_units(q, p, "us")[:, 0].tolist() == [1513, 1511, 1512]


def test_sign_and_offset():
    p = profile([rc(), rc()], offsets=[10 * DEG, 0.0], signs=[1, -1])
    q = np.array([[20 * DEG, 45 * DEG]])
    # servo angles 30 deg and -45 deg: 1500 + 1000 * 30/90 and 1500 - 500
    assert cal.to_units(q, p, "us")[0].tolist() == [1833, 1000]
    lo, hi = cal.joint_range(p)
    assert np.allclose(np.degrees(lo), [-100, -90]) and np.allclose(np.degrees(hi), [80, 90])


def test_asymmetric_range_and_reversed_pulse_slope_is_a_straight_line():
    p = profile([rc(-60 * DEG, 120 * DEG, (900.0, 2100.0))])
    q = np.array([[-60 * DEG], [30 * DEG], [120 * DEG], [0.0]])
    # 1200 us over 180 deg: 6.667 us/deg; 0 deg -> 900 + 60 * 6.667 = 1300
    assert cal.to_units(q, p, "us")[:, 0].tolist() == [900, 1500, 2100, 1300]


def test_ticks_dynamixel_x_and_ax12():
    px = profile([bus()])
    q = np.array([[0.0], [90 * DEG], [-45 * DEG], [1 * DEG]])
    assert cal.to_units(q, px, "ticks")[:, 0].tolist() == [2048, 3072, 1536, 2059]  # 2048 + 11.38 -> 2059
    ax = profile([bus(-150 * DEG, 149 * DEG, Ticks(512, 1228.8, 0, 1023))])
    q = np.array([[0.0], [-150 * DEG], [149 * DEG], [60 * DEG]])
    # 1024 ticks per 300 deg: 3.4133 ticks/deg; 149 deg is tick 1020.59, the range's end: rounding to 1021
    # would pass the end, so it stays at 1020 (the nearest whole tick inside the range)
    assert cal.to_units(q, ax, "ticks")[:, 0].tolist() == [512, 0, 1020, 717]
    assert cal.to_units(np.array([[148.5 * DEG]]), ax, "ticks")[0, 0] == 1019  # 1018.88, inside: nearest


def test_mini_ssc_with_pulse_options():
    # Maestro defaults: positions 0 and 254 are 1023.75 and 1976.25 us
    p = profile([rc(-90 * DEG, 90 * DEG, (1000.0, 2000.0))], options={"ssc_pulse": ["1023.75 us", "1976.25 us"]})
    q = np.array([[0.0], [-85 * DEG], [85 * DEG]])
    # 0 deg = 1500 us = 127; -85 deg = 1027.78 us -> 254 * 4.028/952.5 = 1.07 -> 1; 85 deg -> 253
    assert cal.to_units(q, p, "ssc")[:, 0].tolist() == [127, 1, 253]
    # -90 deg = 1000 us = position (1000 - 1023.75) * 254 / 952.5 = -6.3: beyond what the Maestro takes
    with pytest.raises(ViolationError, match=r"'j1'.*t=0\.000 s.*-6 ssc.*0-254"):
        cal.to_units(np.array([[-90 * DEG]]), p, "ssc", time=np.array([0.0]))


def test_outside_range_raises_naming_joint_time_and_value():
    p = profile([rc(), rc()])
    q = np.array([[0.0, 0.0], [0.0, 95 * DEG], [0.0, 100 * DEG]])
    with pytest.raises(ViolationError) as e:
        cal.to_units(q, p, "us", time=np.array([0.0, 0.5, 1.0]))
    msg = str(e.value)
    assert "'j2'" in msg and "t=0.500 s" in msg and "95.00 deg" in msg and "1 more" in msg
    assert cal.to_units(q, p, "us", clamp=True)[:, 1].tolist() == [1500, 2500, 2500]


def test_float_noise_at_the_end_is_the_end():
    p = profile([rc()])
    q = np.array([[math.pi / 2 + 1e-12]])
    assert cal.to_units(q, p, "us")[0, 0] == 2500


def test_non_integer_range_end_is_never_passed_by_rounding():
    # 500.4 us at the low end: rounding would give 500, outside the servo's pulse range
    p = profile([rc(-90 * DEG, 90 * DEG, (500.4, 2499.6))])
    u = cal.to_units(np.array([[-90 * DEG], [90 * DEG]]), p, "us")[:, 0]
    assert u.tolist() == [501, 2499]


def test_device_limits_refuse_even_with_clamp():
    # +-180 deg onto 4096 ticks per turn: +180 deg is tick 4096, one past max 4095
    p = profile([bus(-math.pi, math.pi)])
    with pytest.raises(ViolationError, match="4096 ticks"):
        cal.to_units(np.array([[math.pi]]), p, "ticks", clamp=True)
    with pytest.raises(ViolationError, match="the SSC-32's"):
        cal.to_units(np.array([[-90 * DEG]]), profile([rc()]), "us", limits=(600, 2400), limit_name="the SSC-32's")


def test_missing_pulse_or_ticks_is_input_error():
    with pytest.raises(InputError, match=r"servo\.pulse"):
        cal.to_units(np.zeros((1, 1)), profile([bus()]), "us")
    with pytest.raises(InputError, match=r"servo\.ticks"):
        cal.to_units(np.zeros((1, 1)), profile([rc()]), "ticks")


def test_clamp_to_range_returns_a_clipped_trajectory():
    p = profile([rc(), rc()], offsets=[10 * DEG, 0.0], signs=[-1, 1])
    angles = np.array([[120 * DEG, -120 * DEG], [0.0, 0.0]])
    traj = Trajectory(np.array([0.0, 0.1]), angles, (JointInfo("j1", "pitch"), JointInfo("j2", "pitch")), 10.0,
                      Provenance("g", "", "p", ""))
    out = cal.clamp_to_range(traj, p)
    # joint 1: servo = -q + 10 deg in [-90, 90] -> q in [-80, 100] deg
    assert np.allclose(np.degrees(out.angles), [[100, -90], [0, 0]])
    assert out.time.tolist() == traj.time.tolist()
    cal.check_range(out.angles, p)  # no longer raises


def test_vectorised_over_time_and_shape_checked():
    p = profile([rc()] * 3)
    q = np.tile(np.linspace(-80, 80, 1001)[:, None] * DEG, (1, 3))
    u = cal.to_units(q, p, "qus")
    assert u.shape == (1001, 3) and u.dtype == np.int64
    expected = np.floor(6000 + 4000 * np.linspace(-80, 80, 1001) / 90 + 0.5)
    assert np.array_equal(u[:, 0], expected)
    with pytest.raises(ValueError):
        cal.to_units(np.zeros((4, 2)), p, "us")


def test_from_units_inverts_the_line():
    pa = profile([rc()], signs=[-1], offsets=[5 * DEG])
    # 1000 us is servo -45 deg; q = (-45 - 5) / -1 = 50 deg
    assert np.degrees(cal.from_units(np.array([[1000]]), pa, "us"))[0, 0] == pytest.approx(50.0)
    pb = profile([bus()])
    assert np.degrees(cal.from_units(np.array([[3072]]), pb, "ticks"))[0, 0] == pytest.approx(90.0)
    assert cal.resolution(pa, "us")[0] == pytest.approx(math.pi / 2000)
    assert cal.resolution(pb, "ticks")[0] == pytest.approx(2 * math.pi / 4096)

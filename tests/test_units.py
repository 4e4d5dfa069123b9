"""The units grammar against hand-written SI values."""

import math

import pytest

from gaitc.errors import InputError
from gaitc.files.units import parse_quantity

CASES = [
    ("60deg", "angle", math.pi / 3),
    ("60 deg", "angle", math.pi / 3),
    ("-90deg", "angle", -math.pi / 2),
    ("1.2 rad", "angle", 1.2),
    (0.4, "angle", 0.4),
    ("pi/6", "angle", math.pi / 6),
    ("-pi/2", "angle", -math.pi / 2),
    ("2pi/3", "angle", 2 * math.pi / 3),
    ("0.5 pi", "angle", math.pi / 2),
    ("pi", "angle", math.pi),
    ("7 cm", "length", 0.07),
    ("55 mm", "length", 0.055),
    ("1.6 m", "length", 1.6),
    ("20 ms", "time", 0.02),
    ("2 s", "time", 2.0),
    ("50 Hz", "frequency", 50.0),
    ("100 g", "mass", 0.1),
    ("0.1 kg", "mass", 0.1),
    ("1.0 N m", "torque", 1.0),
    ("1.0Nm", "torque", 1.0),
    ("10 kg cm", "torque", 10 * 9.80665 / 100),
    ("500 us", "pulse", 500.0),
    ("1.5 ms", "pulse", 1500.0),
    ("5 cm/s", "speed", 0.05),
    ("0.0625 m/s^2", "accel", 0.0625),
    ("300 deg/s", "angular_speed", 300 * math.pi / 180),
    ("1e-4 kg m^2", "inertia", 1e-4),
]


@pytest.mark.parametrize(("text", "dimension", "expected"), CASES)
def test_parses_to_si(text, dimension, expected):
    assert parse_quantity(text, dimension) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "dimension", "fragment"),
    [
        ("60 dg", "angle", "did you mean 'deg'"),
        ("nan", "angle", "cannot read"),
        (float("inf"), "length", "not a finite number"),
        (1500, "pulse", "needs a unit"),
        ("pi/0", "angle", "divides by zero"),
        ("fast", "speed", "cannot read"),
        ("3 kg", "length", "unknown unit 'kg'"),
        (True, "time", "expected a time"),
        ("__import__('os')", "angle", "cannot read"),
    ],
)
def test_refuses_with_a_reason(text, dimension, fragment):
    with pytest.raises(InputError, match=None) as err:
        parse_quantity(text, dimension)
    assert fragment in str(err.value)


@pytest.mark.parametrize(
    ("value", "dimension", "fragment"),
    [
        ("1e400pi/1e400", "angle", "not a finite number"),  # inf/inf: was NaN
        ("1e400 pi", "angle", "not a finite number"),
        ("pi/1e-300", "angle", "too large"),  # finite, but 3e300 rad
        ("1e300 pi/1e-300", "angle", "too large"),
        (10**400, "time", "too large"),  # an int beyond any float: was OverflowError
        (-(10**400), "length", "too large"),
        ("1e14 kHz", "frequency", "too large"),  # the number is in range, the SI value is not
        ("2e15", "mass", "too large"),
        ("1e400 s", "time", "not a finite number"),
        ("1" * 400 + " deg", "angle", "expected an angle, got 404 characters"),
    ],
)
def test_every_value_is_finite_and_bounded(value, dimension, fragment):
    with pytest.raises(InputError) as err:
        parse_quantity(value, dimension)
    assert fragment in str(err.value)
    assert len(str(err.value)) < 200  # a 400-digit value is not echoed whole


def test_the_largest_values_still_read():
    assert parse_quantity("1e15", "time") == 1e15
    assert parse_quantity(-(10**15), "length") == -1e15
    assert parse_quantity("1e11 pi/1e-3", "angle") == pytest.approx(math.pi * 1e14)


@pytest.mark.parametrize("text", ["2" + " " * 20_000 + "x pi", "pi/" + "1" * 300 + " " * 20_000 + "x",
                                  "1" + " " * 50_000 + "x"])
def test_long_text_is_refused_before_the_grammar_runs(text):
    """The pi pattern backtracks quadratically over runs of spaces (20 kB took 2-8 s); the text of a
    quantity is at most 64 characters, so it never meets more than that."""
    with pytest.raises(InputError, match="characters of text"):
        parse_quantity(text, "angle")

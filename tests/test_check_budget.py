"""Serial line budget: bytes per frame x rate against baud / 10 (8N1)."""

from __future__ import annotations

import pytest

from gaitc.check.budget import check_budget
from gaitc.types import Target
from tests.check_support import chain


def _render(traj, profile):  # never called by the budget check
    raise AssertionError("render is not part of the budget")


# a Mini SSC II-shaped wire target: 3 bytes per servo (0xFF, channel, position)
THREE_PER_SERVO = Target("three-per-servo", "wire", ".bin", "ssc", "test", _render,
                         bytes_per_frame=lambda p: 3 * len(p.joints))
CSV_LIKE = Target("csv-like", "file", ".csv", "rad", "test", _render)


@pytest.mark.parametrize("rate", [30.0, 40.0])
def test_within_budget_passes(rate):
    p = chain(["pitch", "yaw"] * 4)
    assert check_budget(p, rate, "wire", THREE_PER_SERVO) == []


@pytest.mark.parametrize(("purpose", "severity"), [("wire", "error"), ("file", "warning")])
def test_over_budget_error_for_wire_warning_for_file(purpose, severity):
    p = chain(["pitch", "yaw"] * 4, baud=9600)
    (f,) = check_budget(p, 50.0, purpose, THREE_PER_SERVO)
    assert f.code == "line-budget" and f.severity == severity
    assert f.value == pytest.approx(24 * 50) and f.limit == pytest.approx(960) and f.unit == "B/s"
    assert "40.0 frames/s" in f.message


def test_file_target_falls_back_to_the_profile_protocol():
    # a CSV has no frame size: the line that matters is the profile's controller protocol
    p = chain(["pitch"] * 8, protocol="no-such-protocol")
    (f,) = check_budget(p, 50.0, "file", CSV_LIKE)
    assert f.code == "line-budget-unknown" and f.severity == "info"


def test_unknown_target_name_is_bad_input():
    from gaitc.errors import InputError

    with pytest.raises(InputError, match="unknown target"):
        check_budget(chain(["pitch"]), 10.0, "wire", "no-such-target")


def test_builtin_mini_ssc_on_the_chapter_robot():
    # reference/timing.md: Mini SSC, 8 servos (24 B) at 9600 baud carries 40 frames/s
    from gaitc.files.profile import load_profile

    p = load_profile("chen2007-spatial")
    assert check_budget(p, p.controller.rate, "wire") == []  # 30 Hz fits 40
    assert check_budget(p, 40.0, "wire") == []
    (f,) = check_budget(p, 50.0, "wire")
    assert f.severity == "error" and f.limit == pytest.approx(960) and f.value == pytest.approx(1200)
    assert "mini-ssc" in f.message and "40.0 frames/s" in f.message

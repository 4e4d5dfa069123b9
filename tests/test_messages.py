"""Messages say what they mean: each once, with the right unit and the right count."""

from __future__ import annotations

import re

import numpy as np
import pytest
from click.testing import CliRunner

from gaitc.cli import cli
from gaitc.cli.emulate_cmd import join_fault_counts
from gaitc.emulate.controller import Fault
from gaitc.errors import InputError

# -- gaitc emulate --fault, as docs/streaming.md writes it

@pytest.mark.parametrize("args", [
    ["--fault", "error-after", "100"],
    ["--fault", "error-after=100"],
    ["--fault", "error-after 100"],
    ["--fault=error-after", "100"],
])
def test_every_spelling_of_a_fault_count_is_read_alike(args):
    joined = join_fault_counts(["--protocol", "maestro", *args, "--frames", "3"])
    (spec,) = [joined[i + 1] for i, a in enumerate(joined) if a == "--fault"] or \
              [a.split("=", 1)[1] for a in joined if a.startswith("--fault=")]
    assert Fault.parse(spec) == Fault("error", 100, None)


def test_fault_counts_with_a_code_and_other_kinds():
    assert join_fault_counts(["--fault", "error-after", "5:0x10", "--fault", "stall-after", "7", "x"]) == \
        ["--fault", "error-after 5:0x10", "--fault", "stall-after 7", "x"]
    assert Fault.parse("error-after 5:0x10") == Fault("error", 5, 16)
    assert Fault.parse("close-after=3") == Fault("close", 3, None)
    # a word that is not a count is left alone (and stays an error of its own)
    assert join_fault_counts(["--fault", "stall", "100"]) == ["--fault", "stall", "100"]
    assert join_fault_counts(["--fault", "error-after", "x1"]) == ["--fault", "error-after", "x1"]
    with pytest.raises(InputError, match="expected a frame count"):
        Fault.parse("error-after=\u00b2")  # a superscript two is a digit to str.isdigit, not a count


def test_emulate_takes_the_fault_as_the_docs_write_it(monkeypatch):
    import gaitc.emulate.controller as controller

    seen = []

    def spy(self, protocol, prof, *, faults=(), **kw):
        seen.extend(faults)
        raise SystemExit(0)  # no pty needed: the options were read

    monkeypatch.setattr(controller.VirtualController, "__init__", spy)
    result = CliRunner().invoke(cli, ["emulate", "--protocol", "maestro", "--fault", "error-after", "100"])
    assert result.exit_code == 0, result.output
    assert seen == [Fault("error", 100, None)]


# -- a controller's range, said once with its unit

@pytest.mark.parametrize(("target", "protocol", "unit", "low", "high"), [
    ("dynamixel1", "dynamixel1", "ticks", 0, 1023),
    ("lx16a", "lx16a", "ticks", 0, 1000),
])
def test_a_controller_range_is_said_once_with_its_unit(target, protocol, unit, low, high):
    from gaitc.errors import ViolationError
    from gaitc.targets import get_target
    from gaitc.types import Controller, Servo, Ticks
    from tests.test_targets_roundtrip import make_profile, make_traj

    deg = np.pi / 180
    servo = Servo((-160 * deg, 160 * deg), 5.0, 1.0, 0.8, ticks=Ticks(512, 1228.8, -100, 2000))
    p = make_profile("x", servo, [1], Controller(protocol, 1_000_000, 20.0))
    with pytest.raises(ViolationError) as info:
        get_target(target).render(make_traj(p, np.array([[0.0], [155 * deg]])), p)
    message = str(info.value)
    assert message.count(f"{low}-{high}") == 1, message
    assert f"{low}-{high} {unit}" in message


# -- the stream summary: bytes are bytes, queries are queries

def test_the_stream_summary_counts_query_bytes_as_bytes_and_queries_as_queries(dxl2, capsys):
    from gaitc.cli.stream_cmd import _print_summary
    from gaitc.stream import session
    from tests.helpers import FakeClock, trajectory_of
    from tests.test_stream_verify import Answering, status2

    model = bytes.fromhex("06 04 26")

    def servo(data: bytes) -> bytes:
        if data[7] == 0x01:
            return status2(data[4], 0, model)
        if data[7] == 0x02:
            return status2(data[4], 0, (2048).to_bytes(4, "little"))
        if data[7] == 0x03:
            return status2(data[4], 0, b"")
        return b""

    angles = np.tile(np.linspace(0.05, 0.2, len(dxl2.joints)), (100, 1))
    plan = session.build_plan(trajectory_of(dxl2, angles, 50.0), dxl2)
    fake = FakeClock()
    result = session.run_stream(plan, Answering(servo), verify=True, clock=fake.clock, sleep=fake.sleep)
    s = result.summary
    queries = s["verify"]["queries"]
    assert queries >= 2
    assert s["other_bytes"] == 10 * queries  # a Protocol 2.0 Ping: FF FF FD 00 ID 03 00 01 CRC CRC
    _print_summary(s)
    out = capsys.readouterr().out
    assert f"(+{10 * queries} bytes of {queries} verify queries)" in out
    assert re.search(rf"{queries} verify queries \({10 * queries} bytes\), {queries} replies", out)


@pytest.fixture
def dxl2():
    from gaitc.files.profile import load_profile

    return load_profile("dynamixel-x-snake")


# -- a friction peak explained

def test_a_friction_peak_at_near_zero_load_says_so():
    from gaitc.check.torque import check_friction

    t = np.arange(101) / 100.0
    need = np.full(101, 0.05)
    need[40] = 4.88  # one instant ...
    load = np.ones(101)
    load[40] = 0.02  # ... when the floor carries 2 % of the weight
    (f,) = check_friction(need, t, 0.3, load)
    assert f.value == pytest.approx(4.88) and f.time == pytest.approx(0.40)
    assert "up to 4.88 at t=0.400 s" in f.message
    assert "only 2% of the body's weight" in f.message and "near-zero load" in f.message
    assert "at that one sample only" in f.message and "median need is 0.05" in f.message
    assert "slide 1% of the time" in f.message


def test_a_friction_need_under_full_load_says_how_long_it_lasts():
    from gaitc.check.torque import check_friction

    t = np.arange(101) / 100.0
    need = np.where((t >= 0.2) & (t <= 0.5), 0.8, 0.1)
    (f,) = check_friction(need, t, 0.3, np.ones(101))
    assert "the floor carrying 100% of the body's weight" in f.message and "near-zero" not in f.message
    assert "above the floor's mu=0.3 for 0.3 s around the peak" in f.message
    assert check_friction(np.full(5, 0.1), t[:5], 0.3) == []


# -- the Arduino header's default pins

def test_the_arduino_default_pins_are_not_the_serial_pins():
    from dataclasses import replace

    from gaitc.targets import get_target
    from tests.test_targets_roundtrip import PROFILES, gait_wave, make_traj

    p = PROFILES["rc6-gaps"]
    traj = make_traj(p, gait_wave(p, 10))
    text = get_target("arduino").render(traj, p).decode()
    pins = [int(v) for v in re.search(r"gaitc_pins\[GAITC_JOINTS\] = \{([^}]*)\}", text).group(1).split(",")]
    assert pins == [2, 3, 4, 5, 6, 7] and not {0, 1} & set(pins)
    assert "serial RX/TX" not in text
    chosen = replace(p, controller=replace(p.controller, options={"pins": [0, 1, 4, 5, 6, 7]}))
    text = get_target("arduino").render(traj, chosen).decode()
    assert "pins 0, 1 are the serial RX/TX of an Uno" in text

"""The target registry (built-ins and the entry-point group), the line budget against
tests/data/reference/timing.md (a copy of the servo reference), and what targets refuse."""

from __future__ import annotations

import importlib
import importlib.metadata
import re
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gaitc.errors import InputError, ViolationError
from gaitc.protocols import dynamixel as dxl
from gaitc.targets import TARGETS, get_target
from gaitc.targets.budget import line_budget, max_frame_rate
from gaitc.types import Controller, Servo, Ticks
from tests.helpers import REFERENCE, with_controller
from tests.test_targets_roundtrip import DEG, PROFILES, gait_wave, make_profile, make_traj

WIRE = ["maestro", "pololu", "mini-ssc", "ssc32", "dynamixel2", "dynamixel1", "lx16a"]
FILES = ["maestro-script", "arduino"]


def test_builtins_are_registered_with_kind_and_unit():
    names = set(TARGETS.names())
    assert set(WIRE + FILES) <= names
    for name in WIRE:
        t = get_target(name)
        assert t.kind == "wire" and t.encode_frame and t.bytes_per_frame and t.to_units
    assert {get_target(n).unit for n in WIRE + FILES} == {"qus", "ssc", "us", "ticks"}


@pytest.mark.parametrize("module", [m for m in importlib.import_module("gaitc.targets").BUILTIN_MODULES
                                    if not m.endswith(("csv_file", "json_file"))])
def test_each_target_module_opens_with_its_grammar(module: str):
    source = Path(importlib.import_module(module).__file__).read_text()
    first = source.splitlines()[0]
    assert first.startswith("# Target `"), first
    name = first.split("`")[1]
    assert get_target(name).name == name
    assert ":=" in source.split('"""')[0], "the header comment gives the grammar"


def test_unknown_target_suggests_close_names():
    with pytest.raises(InputError, match="did you mean 'maestro'"):
        get_target("maestro2")


PLUGIN = '''
from gaitc.targets import Target, register

def _render(traj, profile):
    return b"fake:%d" % traj.samples

register(Target("fake-servo", "file", ".fake", "rad", "a target from another package", _render))
'''


def _fake_entry_points(module: str):
    real = importlib.metadata.entry_points

    def entry_points(**kw):
        if kw.get("group") == "gaitc.targets":
            return [importlib.metadata.EntryPoint("fake-servo", module, "gaitc.targets")]
        return real(**kw)

    return entry_points


def test_entry_point_group_adds_a_target(tmp_path, monkeypatch):
    (tmp_path / "gaitc_fake_plugin.py").write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(importlib.metadata, "entry_points", _fake_entry_points("gaitc_fake_plugin"))
    get_target("maestro")  # built-ins loaded; the copy below is thrown away after the test
    monkeypatch.setattr(TARGETS, "_items", dict(TARGETS._items))
    monkeypatch.setattr(TARGETS, "_loaded", False)
    monkeypatch.delitem(sys.modules, "gaitc_fake_plugin", raising=False)
    t = get_target("fake-servo")
    assert t.description == "a target from another package"
    assert "fake-servo" in TARGETS.names() and "maestro" in TARGETS.names()
    p = PROFILES["rc8"]
    assert t.render(make_traj(p, gait_wave(p, 7)), p) == b"fake:7"


def test_a_broken_plugin_warns_and_leaves_the_builtins(tmp_path, monkeypatch):
    (tmp_path / "gaitc_broken_plugin.py").write_text("raise RuntimeError('broken on purpose')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(importlib.metadata, "entry_points", _fake_entry_points("gaitc_broken_plugin"))
    monkeypatch.setattr(TARGETS, "_items", dict(TARGETS._items))
    monkeypatch.setattr(TARGETS, "_loaded", False)
    with pytest.warns(UserWarning, match="broken on purpose"):  # the plug-ins are scanned for every name
        assert "maestro" in TARGETS.names()
    assert get_target("maestro").name == "maestro"


# ----------------------------------------------------------------------------- line budget vs timing.md

TIMING = REFERENCE / "timing.md"


def _timing_rows() -> list[tuple[str, int, int, list[int]]]:
    rows = []
    for line in TIMING.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 7 and cells[1].isdigit():
            rows.append((cells[0], int(cells[1]), int(cells[2]), [int(c) for c in cells[3:]]))
    return rows


def _profile_for(row: str, n: int):
    """A profile for a timing.md row, or None for a frame no gaitc target sends."""
    rc_servo = Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, pulse=(1000.0, 2000.0))  # 4-digit pulse widths
    chans = list(range(n))
    table = [
        ("Maestro compact, N x Set Target", "maestro", rc_servo, None, 30.0),
        ("Maestro compact, Set Multiple Targets", "maestro", rc_servo, "mini24", 30.0),
        ("Maestro Pololu proto, N x Set Target", "pololu", rc_servo, None, 30.0),
        ("Maestro Pololu proto, Set Multiple Targets", "pololu", rc_servo, "mini24", 30.0),
        ("Mini SSC", "mini-ssc", rc_servo, None, 30.0),
        ("SSC-32 group", "ssc32", rc_servo, None, 10.0),  # T100
        ("Dynamixel P2 Sync Write", "dynamixel2",
         Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(2048, 4096, 0, 4095)), None, 30.0),
        ("Dynamixel P1 Sync Write", "dynamixel1",
         Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(512, 1228.8, 0, 1023)), None, 30.0),
        ("LX-16A", "lx16a", Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(500, 1500, 0, 1000)), None, 30.0),
    ]
    for prefix, target, servo, model, rate in table:
        if row.startswith(prefix):
            ids = [c + 1 for c in chans] if target.startswith(("dynamixel", "lx")) else chans
            return target, make_profile("budget", servo, ids, Controller(target, 9600, rate, model=model))
    return None


ROWS = _timing_rows()


def test_timing_md_has_its_rows():
    assert len(ROWS) >= 9 * 4, ROWS  # every protocol at several servo counts, never an empty parametrize


@pytest.mark.parametrize(("row", "n", "nbytes", "rates"), ROWS, ids=[f"{r[0][:30]}-N{r[1]}" for r in ROWS])
def test_bytes_per_frame_and_max_rate_match_timing_md(row, n, nbytes, rates):
    found = _profile_for(row, n)
    if found is None:
        assert row.startswith("Dynamixel P2 N x Write")  # no target sends separate Writes; check the size
        assert len(dxl.write2_value(1, 116, 2048, 4)) * n == nbytes
        return
    target, profile = found
    t = get_target(target)
    if n == 1 and "Set Multiple" in row:
        # one servo: gaitc sends Set Target (4 or 6 bytes), shorter than a one-target 0x9F (5 or 7)
        assert t.bytes_per_frame(profile) == nbytes - 1
        return
    assert t.bytes_per_frame(profile) == nbytes
    for baud, hz in zip((9600, 57600, 115200, 1_000_000), rates, strict=True):
        assert int(max_frame_rate(t, profile, baud) + 0.5) == hz
    # and a rendered frame really is that long
    frame = t.encode_frame(t.to_units(np.zeros((1, n)), profile)[0], profile)
    assert len(frame) == nbytes


def test_chapter_robot_budget():
    from gaitc.files.profile import load_profile

    p = load_profile("chen2007-spatial")  # Mini SSC II, 8 servos, 9600 baud
    assert max_frame_rate("mini-ssc", p) == pytest.approx(40.0)
    b = line_budget("mini-ssc", p, rate=30.0)
    assert b.bytes_per_frame == 24 and b.fits and b.load == pytest.approx(0.75)
    assert not line_budget("mini-ssc", p, rate=50.0).fits
    with pytest.raises(InputError, match="file target"):
        max_frame_rate("maestro-script", p)


def test_ssc32_bytes_per_frame_follows_digits_and_rate():
    servo = Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, pulse=(500.0, 900.0))  # 3-digit pulse widths
    p = make_profile("s", servo, [0, 12], Controller("ssc32", 9600, 30.0))
    # "#0P900" 6 + "#12P900" 7 + "T33" 3 + CR = 17
    assert get_target("ssc32").bytes_per_frame(p) == 17
    frame = get_target("ssc32").encode_frame(np.array([900, 899]), p)
    assert frame == b"#0P900#12P899T33\r"


def test_dynamixel2_budget_allows_for_stuffing_with_negative_ticks():
    servo = Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(0, 4096, -1_048_575, 1_048_575))
    p = make_profile("ext", servo, [1, 2], Controller("dynamixel2", 1_000_000, 50.0))
    assert get_target("dynamixel2").bytes_per_frame(p) == 14 + 6 * 2
    # -131073 = FF FF FD FF: stuffed, one byte longer
    frame = get_target("dynamixel2").encode_frame(np.array([-131073, 5]), p)
    assert len(frame) == 14 + 5 * 2 + 1 and b"\xff\xff\xfd\xfd\xff" in frame


# ----------------------------------------------------------------------------- refusals


@pytest.mark.parametrize("target", WIRE + FILES)
def test_out_of_range_angles_are_never_encoded(target):
    p = PROFILES["dxl-x" if target == "dynamixel2" else "ax12" if target == "dynamixel1" else
                 "lx16a" if target == "lx16a" else "rc8"]
    angles = gait_wave(p, 10)
    angles[4, 2] = 3.0  # rad, beyond every range here
    with pytest.raises(ViolationError, match=r"'j3'.*t=0\.200 s"):
        get_target(target).render(make_traj(p, angles), p)


def with_channels(p, channels):
    return with_controller(p, channels=tuple(channels))


def test_channel_checks():
    p = PROFILES["rc8"]
    dup = with_channels(p, (0, 0, *p.controller.channels[2:]))
    with pytest.raises(InputError, match="share channel 0"):
        get_target("maestro").encode_frame(np.full(8, 6000), dup)
    micro = replace(p, controller=replace(p.controller, model="micro6"))
    with pytest.raises(InputError, match="channels 0-5"):
        get_target("maestro").bytes_per_frame(micro)
    with pytest.raises(InputError, match="unknown Maestro model 'mini8'"):
        get_target("pololu").bytes_per_frame(replace(p, controller=replace(p.controller, model="mini8")))
    far = with_channels(p, (*p.controller.channels[:-1], 32))
    with pytest.raises(InputError, match=r"ssc32.*0-31"):
        get_target("ssc32").encode_frame(np.full(8, 1500), far)
    with pytest.raises(ValueError, match="8 values"):
        get_target("mini-ssc").encode_frame(np.full(7, 127), p)


def test_bus_targets_need_ticks_and_rc_targets_need_pulses():
    with pytest.raises(InputError, match=r"target 'dynamixel2'.*servo\.ticks"):
        get_target("dynamixel2").render(make_traj(PROFILES["rc8"], gait_wave(PROFILES["rc8"], 3)), PROFILES["rc8"])
    p = PROFILES["dxl-x"]
    with pytest.raises(InputError, match=r"target 'maestro'.*servo\.pulse"):
        get_target("maestro").render(make_traj(p, gait_wave(p, 3)), p)


def test_controller_limits_are_refused_not_clamped():
    # an AX-12 profile whose range reaches past goal 1023 is refused where it does
    servo = Servo((-160 * DEG, 160 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(512, 1228.8, -100, 2000))
    p = make_profile("ax", servo, [1], Controller("dynamixel1", 1_000_000, 20.0))
    angles = np.array([[0.0], [155 * DEG]])  # 512 + 529 = 1041 > 1023
    with pytest.raises(ViolationError, match=r"1041 ticks.*0-1023"):
        get_target("dynamixel1").render(make_traj(p, angles), p)


def test_timed_targets_carry_the_trajectory_period_and_stream_uses_the_profile_rate():
    p = PROFILES["lx16a"]
    traj = make_traj(p, gait_wave(p, 3), rate=25.0)  # 40 ms frames
    data = get_target("lx16a").render(traj, p)
    assert {int.from_bytes(data[k + 7:k + 9], "little") for k in range(0, len(data), 10)} == {40}
    frame = get_target("lx16a").encode_frame(np.full(6, 500), p)  # profile rate 20 Hz: 50 ms
    assert frame[7:9] == (50).to_bytes(2, "little")
    ssc = get_target("ssc32").encode_frame(np.full(8, 1500), PROFILES["rc8"], period_ms=12.5)
    assert re.search(rb"T13\r$", ssc)  # 12.5 ms rounds away from zero

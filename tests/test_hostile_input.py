"""Each class of hostile input, one mechanism each: the bounded reader, the bounded YAML loader, the
JSON/CSV sequence reader, profile value bounds and the check's memory bound."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest

from gaitc.errors import InputError
from gaitc.files import limits, source
from gaitc.files.profile import load_profile
from gaitc.files.source import load_yaml_text, parse_json, read_bounded
from gaitc.gait import plan
from gaitc.gait.plan import load_gait
from tests.helpers import run_cli

GAIT = "gait: g\nkind: traveling-wave\namplitude: 30deg\nwaves: 1\nmotion: {speed: 5 cm/s, duration: 2 s}\n"


def _refused(text: str, fragment: str, where: str = "f.yaml:") -> InputError:
    with pytest.raises(InputError) as info:
        load_yaml_text(text, "f.yaml")
    assert fragment in str(info.value)
    assert str(info.value).startswith(where)
    return info.value


# -- the bounded reader -------------------------------------------------------------------------------

def test_read_bounded_refuses_special_files_before_opening_them(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)  # opening it for reading would block until a writer came
    with pytest.raises(InputError, match="FIFO"):
        read_bounded(fifo, 1000)
    with pytest.raises(InputError, match="directory"):
        read_bounded(tmp_path, 1000)
    with pytest.raises(InputError, match="character device"):
        read_bounded("/dev/zero", 1000)  # would be read until memory ran out
    with pytest.raises(InputError, match="no such file"):
        read_bounded(tmp_path / "missing.yaml", 1000)


def test_read_bounded_checks_the_size_before_reading(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as fh:
        fh.truncate(2 * 2**30)  # sparse: reading it whole would take 2 GiB
    with pytest.raises(InputError, match="2,147,483,648 bytes; the limit is 1,000 bytes"):
        read_bounded(big, 1000)
    small = tmp_path / "small.yaml"
    small.write_bytes(b"x" * 1000)
    assert read_bounded(small, 1000) == b"x" * 1000
    with pytest.raises(InputError, match="limit is 999"):
        read_bounded(small, 999)


def test_gait_digest_is_of_the_bytes_read_once(tmp_path):
    path = tmp_path / "g.yaml"
    path.write_text(GAIT, encoding="utf-8")
    assert load_gait(path).digest == hashlib.sha256(GAIT.encode()).hexdigest()[:12]


def test_use_and_profile_naming_a_fifo_are_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    seq = tmp_path / "s.yaml"
    seq.write_text(f"gait: s\nsequence:\n  - use: {fifo}\n", encoding="utf-8")
    code, _, err = run_cli(["check", str(seq)])
    assert code == 2 and f"{seq}:3:10: sequence[0].use" in err and "FIFO" in err
    code, _, err = run_cli(["check", "flapping", "--profile", str(fifo)])
    assert code == 2 and "FIFO" in err


# -- the YAML loader ------------------------------------------------------------------------------------

@pytest.mark.parametrize("value, fragment", [
    ('!!int "abc"', "cannot read 'abc' as a whole number"),
    ('!!float "x"', "cannot read 'x' as a number"),
    ('!!bool "maybe"', "as true or false"),
    ("!!binary aGVsbG8=", "not allowed"),
    ("!!python/object/apply:os.system [ls]", "not allowed"),
    ("!local x", "not allowed"),
    ("!!set {a, b}", "not allowed"),
])
def test_tags_are_refused_or_read_as_plain_values_at_their_place(value, fragment):
    _refused(GAIT.replace("waves: 1", f"waves: {value}"), fragment, "f.yaml:4:8: waves")


@pytest.mark.parametrize("value, fragment", [
    ("1" * 400, "(400 digits) is too large"),
    ("0x" + "f" * 5000, "too large"),
    ("1.0e+16", "too large"),
    (".nan", "not a finite number"),
    ("-.inf", "not a finite number"),
])
def test_numbers_are_finite_and_bounded_when_loaded(value, fragment):
    _refused(GAIT.replace("waves: 1", f"waves: {value}"), fragment, "f.yaml:4:8: waves")


def test_nesting_is_bounded_in_flow_block_and_through_aliases():
    _refused(GAIT + "x: " + "[" * 20000 + "]" * 20000 + "\n", "nested more than 64 levels", "f.yaml:6:")
    _refused(GAIT + "".join(f"{'  ' * i}k{i}:\n" for i in range(100)) + "  " * 100 + "x: 1\n", "nested more than 64")
    chain = "".join(f"c{i}: &c{i} [*c{i - 1}]\n" for i in range(1, 100))
    _refused(GAIT + "c0: &c0 [1]\n" + chain, "once its aliases are expanded, the document is nested more than 64")


def test_recursive_aliases_are_refused():
    _refused(GAIT + "x: &a [1, *a]\n", "the alias *a lies inside its own anchor &a", "f.yaml:6:11")
    _refused(GAIT + "x: &m {y: *m}\n", "inside its own anchor")
    _refused(GAIT + "x: &m {<<: *m}\n", "inside its own anchor")


def test_alias_bombs_are_refused_before_being_built():
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 12)]
    err = _refused(GAIT + "\n".join(lines) + "\n", "more than 100,000 values (an alias bomb?)")
    assert err.location.key == "a5" and err.location.line == 11  # the first anchor that expands too far


def test_merge_keys_merge_and_bad_merges_are_located():
    doc = load_yaml_text("base: &b {speed: 5 cm/s, duration: 2 s}\nmotion: {<<: *b, duration: 3 s}\n", "f.yaml")
    assert dict(doc["motion"]) == {"duration": "3 s", "speed": "5 cm/s"}  # own keys win
    assert doc["motion"].where("speed").line == 1
    doc = load_yaml_text("a: &a {x: 1}\nb: &b {x: 2, y: 2}\nc: {<<: [*a, *b]}\n", "f.yaml")
    assert dict(doc["c"]) == {"x": 1, "y": 2}  # earlier sources win
    _refused(GAIT + "<<: 5\n", "`<<` merges a mapping", "f.yaml:6:5")
    _refused(GAIT + "<<: [1, 2]\n", "`<<` merges a mapping", "f.yaml:6:6")


def test_binary_content_is_located():
    with pytest.raises(InputError, match=r"^f.yaml:2:7: not UTF-8 text \(byte 0xff\)"):
        source.decode_text(b"gait: x\nkind: \xff\n", "f.yaml")
    _refused("gait: x\nkind: a\x00b\n", "NUL character", "f.yaml:2:8")
    _refused("gait: x\nkind: a\x07b\n", "U+0007 is not allowed", "f.yaml:2:8")


def test_files_over_the_limit_are_refused(tmp_path):
    path = tmp_path / "g.yaml"
    path.write_text(GAIT + "# " + "x" * source.MAX_FILE_BYTES + "\n", encoding="utf-8")
    code, _, err = run_cli(["check", str(path)])
    assert code == 2 and f"{path}: the file is" in err and "the limit is 256,000 bytes" in err


# -- compiled sequences ----------------------------------------------------------------------------------

@pytest.mark.parametrize("text, where, fragment", [
    (b'{"rate": NaN}', "1:10", "NaN is not a finite number"),
    (b'{"rate":\n -Infinity}', "2:2", "-Infinity is not a finite number"),
    (b'{"rate": 1e999}', "1:10", "1e999 is not a finite number"),
    (b'{"rate": ' + b"1" * 400 + b"}", "1:10", "a number with 400 digits"),
    (b'{"a": ' + b"[" * 100_000 + b"]" * 100_000 + b"}", "1:", "nested too deeply"),
    (b'{"a": "\xff"}', "1:8", "not UTF-8"),
])
def test_json_is_parsed_finite_and_bounded_with_a_location(text, where, fragment):
    with pytest.raises(InputError) as info:
        parse_json(text, "s.json")
    assert str(info.value).startswith(f"s.json:{where}") and fragment in str(info.value)


def test_json_numbers_keep_their_type():
    assert parse_json(b'{"a": [1, 2.5, -3]}', "s.json") == {"a": [1, 2.5, -3]}
    assert isinstance(parse_json(b"[7]", "s.json")[0], int)


def test_a_huge_csv_field_is_bad_input_at_its_line(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("time_s,j1_rad\n0,0\n0.1," + "1" * 200_000 + "\n", encoding="utf-8")
    code, _, err = run_cli(["check", str(path), "--profile", "chen2007-sim16"])
    assert code == 2 and f"{path}:3:1: not valid CSV: field larger than field limit" in err


# -- the check's memory bound ------------------------------------------------------------------------------

def test_the_sample_limit_follows_what_the_check_needs():
    """A gait is refused, naming the limits, when checking it would take more than MAX_CHECK_BYTES
    of memory. The check works over time blocks (gaitc.check.blocked): it keeps some 600 B per
    sample on the chapter's 8-joint robots (measured 611 B, benchmarks/check_memory.py) and works in
    one block's memory, so 200 000 s at 30 Hz (6 M samples: about 4.5 GiB) is refused and 20 000 s
    (600 000 samples, which the unblocked check could not hold) is accepted."""
    spatial, planar = load_profile("chen2007-spatial"), load_profile("chen2007-sim16")
    gait = load_gait("flapping")
    with pytest.raises(InputError) as info:
        plan.resolve(gait, spatial, duration=200_000.0)
    message = str(info.value)
    assert "6,000,001 samples" in message and "GiB of memory" in message and "4 GiB" in message
    assert plan.resolve(gait, spatial, duration=20_000.0).rate == 30
    for profile in (spatial, planar):
        per_sample = (limits.check_bytes(2e6, profile) - limits.check_bytes(1e6, profile)) / 1e6
        assert 500 < per_sample < 1600, per_sample  # what is kept per sample, not the work
        assert limits.check_bytes(1e6, profile) - 1e6 * per_sample < 2**30  # one block's work
    assert limits.check_bytes(1, planar) > 10e3  # a short run is one block: its whole work


def test_a_loaded_sequence_is_held_to_the_same_bound(tmp_path, monkeypatch):
    code, _, err = run_cli(["compile", "flapping", "--target", "json", "-o", str(tmp_path / "f.json")])
    assert code == 0, err
    monkeypatch.setattr(limits, "MAX_CHECK_BYTES", 1e6)
    code, _, err = run_cli(["check", str(tmp_path / "f.json")])
    assert code == 2 and f"{tmp_path / 'f.json'}: time: the sequence is 601 samples" in err


# -- profile value bounds --------------------------------------------------------------------------------

def _profile(tmp_path, old: str, new: str) -> tuple[int, str]:
    text = (Path(__file__).parents[1] / "profiles" / "chen2007-spatial.yaml").read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "p.yaml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    code, _, err = run_cli(["check", "flapping", "--duration", "5", "--profile", str(path)])
    return code, err.replace(str(path), "p.yaml")


@pytest.mark.parametrize("pulses, fragment", [
    ("[1500 us, 1500 us]", "the first below the second"),
    ("[2500 us, 500 us]", "the first below the second"),
    ("[3000 us, 4000 us]", "does not meet the pulse range"),
    ("[1500, 2500]", "needs a unit"),
    ("[1 us, 2000 us]", "at least"),
])
def test_ssc_pulse_must_be_an_increasing_span_that_meets_the_servos(tmp_path, pulses, fragment):
    code, err = _profile(tmp_path, "  end: hold\n", f"  end: hold\n  options: {{ssc_pulse: {pulses}}}\n")
    assert code == 2 and "p.yaml:" in err and "controller.options.ssc_pulse" in err and fragment in err, err


def test_a_valid_ssc_pulse_is_kept(tmp_path):
    code, err = _profile(tmp_path, "  end: hold\n", "  end: hold\n  options: {ssc_pulse: [1000 us, 2000 us]}\n")
    assert code in (0, 1), err


@pytest.mark.parametrize("ticks, fragment", [
    ("{centre: 2048, per_turn: 1.0e-300, min: 0, max: 4095}", "servo.ticks.per_turn: must be between 16"),
    ("{centre: 2048, per_turn: 0, min: 0, max: 4095}", "servo.ticks.per_turn: must be between 16"),
    ("{centre: 2048, per_turn: 4096, min: 2048, max: 2048}", "servo.ticks.max: min (2048) must be below max"),
    ("{centre: 2048, per_turn: 4096, min: 4095, max: 0}", "must be below max"),
])
def test_bus_servo_ticks_are_bounded(tmp_path, ticks, fragment):
    code, err = _profile(tmp_path, "  pulse: [500 us, 2500 us]\n", f"  ticks: {ticks}\n")
    assert code == 2 and fragment in err, err


def test_a_controller_rate_below_one_hertz_is_refused(tmp_path):
    code, err = _profile(tmp_path, "rate: 30 Hz", "rate: 1e-300 Hz")
    assert code == 2 and "p.yaml:" in err and "controller.rate: must be at least" in err


def test_emulate_refuses_a_zero_width_ssc_pulse_instead_of_dividing_by_zero(tmp_path):
    code, err = _profile(tmp_path, "  end: hold\n", "  end: hold\n  options: {ssc_pulse: [1500 us, 1500 us]}\n")
    assert code == 2
    path = tmp_path / "p.yaml"
    code, _, err = run_cli(["emulate", "--protocol", "mini-ssc", "--profile", str(path), "--seconds", "0.01"])
    assert code == 2 and "ssc_pulse" in err, err


def test_number_bounds_message_names_the_one_bound_given(tmp_path):
    code, _, err = run_cli(["check", "flapping", "--set", "waves=1000000"])
    assert code == 2 and "waves: must be at most 100, got 1000000" in err

"""Bad input inside sequence segments reaches the user exactly as at top level: exit 2,
``file:line:col: sequence[i].key: ...`` with "did you mean", and no segment is ever skipped."""

from __future__ import annotations

import pytest

from gaitc.files.profile import load_profile
from gaitc.gait.plan import load_gait, resolve
from tests.helpers import run_cli, write

# segment 0 is good; segment 1 is the one under test (at line 8 of the file)
HEAD = """\
gait: seq
blend: 1 s
sequence:
  - kind: traveling-wave
    amplitude: 20deg
    waves: 1
    motion: {speed: 5 cm/s, duration: 3 s}
"""
INLINE = """\
  - kind: traveling-wave
    amplitude: 20deg
    waves: 1
    motion: {speed: 5 cm/s, duration: 3 s}
"""


def _with_segment(segment: str) -> str:
    return HEAD + segment


BROKEN_SEGMENTS = [
    # (segment 1, expected line:col and key path, fragment of the message)
    (INLINE.replace("waves: 1", "wave: 1"), "10:11: sequence[1].wave", "did you mean 'waves'"),
    (INLINE.replace("waves: 1", "wavez: 1"), "10:12: sequence[1].wavez", "did you mean 'waves'"),
    (INLINE.replace("20deg", "30 cm"), "9:16: sequence[1].amplitude", "unknown unit 'cm'"),
    (INLINE.replace("waves: 1", "waves: 1\n    environment: {friction: -0.4}"), "11:18: sequence[1].environment",
     "belongs to the whole sequence"),
    (INLINE.replace("waves: 1", "waves: 1\n    rate: 50 Hz"), "11:11: sequence[1].rate", "belongs to the whole"),
    (INLINE.replace("duration: 3 s", "duration: -3 s"), "11:39: sequence[1].motion.duration", "greater than zero"),
    (INLINE.replace("    waves: 1\n", ""), "8:5: sequence[1].waves", "missing required key 'waves'"),
    ("  - use: flapping\n    motion: {frequncy: 0.5 Hz}\n", "9:24: sequence[1].motion.frequncy",
     "did you mean 'frequency'"),
    ("  - use: flapping\n    amplitud: 5deg\n", "9:15: sequence[1].amplitud", "did you mean 'amplitude'"),
    ("  - use: flapping\n    kind: rolling\n", "9:11: sequence[1].kind", "unknown"),
    ("  - 5\n", "8:5: sequence[1]", "each segment is a mapping"),
    ("  - use: flaping\n", "8:10: sequence[1].use", "did you mean 'flapping'"),
]


@pytest.mark.parametrize(("segment", "where", "fragment"), BROKEN_SEGMENTS)
def test_an_error_in_a_segment_is_exit_2_with_its_location(tmp_path, segment, where, fragment):
    path = write(tmp_path, "seq.yaml", _with_segment(segment))
    code, out, err = run_cli(["check", str(path)])
    assert code == 2, (out, err)
    assert "Traceback" not in err and "check passed" not in out
    assert f"{path}:{where}:" in err, err
    assert fragment in err, err


def test_every_segment_error_is_reported_in_one_run(tmp_path):
    path = write(tmp_path, "seq.yaml", """\
        gait: seq
        sequence:
          - kind: traveling-wave
            amplitude: 20deg
            wavez: 1
            motion: {speed: 5 cm/s, duration: 3 s}
          - use: traveling-wave
            motion: {frequncy: 0.5 Hz}
          - kind: traveling-wave
            amplitude: 30 cm
            waves: 1
            motion: {speed: 5 cm/s, duration: 3 s}
        """)
    code, _, err = run_cli(["compile", str(path), "-o", str(tmp_path / "out.json")])
    assert code == 2
    for where in ("5:12: sequence[0].wavez", "8:24: sequence[1].motion.frequncy", "10:16: sequence[2].amplitude"):
        assert f"{path}:{where}:" in err, err
    assert not (tmp_path / "out.json").exists()


def test_an_error_in_a_used_gait_names_that_file(tmp_path):
    used = write(tmp_path, "wave.yaml", """\
        gait: wave
        kind: traveling-wave
        amplitude: 20deg
        wavs: 1
        motion: {speed: 5 cm/s, duration: 3 s}
        """)
    path = write(tmp_path, "seq.yaml", "gait: seq\nsequence:\n  - use: wave.yaml\n  - use: wave.yaml\n")
    code, _, err = run_cli(["check", str(path)])
    assert code == 2
    assert f"{used}:4:7: wavs: unknown key 'wavs' (did you mean 'waves'?)" in err, err


def test_the_compiled_motion_is_the_one_written(tmp_path):
    # every segment's duration and both blends: nothing dropped, nothing defaulted
    path = write(tmp_path, "seq.yaml", HEAD + INLINE.replace("3 s}", "4 s}")
                 + "  - use: flapping\n    motion: {frequency: 0.5 Hz, duration: 5 s}\n")
    plan = resolve(load_gait(path), load_profile("chen2007-spatial"))
    assert [s.motion.duration for s in plan.segments] == [3.0, 4.0, 5.0]
    assert plan.duration == pytest.approx(3 + 4 + 5 + 2 * 1.0)
    assert plan.segments[2].motion.cruise == pytest.approx(0.5 * 0.7 / 1)  # f L / K of the override


# ---------------------------------------------------------------------------------------- profile


def test_a_segment_naming_another_profile_is_an_error_naming_both(tmp_path):
    path = write(tmp_path, "seq.yaml", _with_segment(INLINE + "    profile: chen2007-planar\n"))
    code, _, err = run_cli(["check", str(path)])
    assert code == 2
    assert f"{path}:12:14: sequence[1].profile:" in err
    assert "'chen2007-planar'" in err and "'chen2007-spatial'" in err and "one robot" in err


def test_a_segment_naming_the_sequences_profile_is_fine(tmp_path):
    prof = load_profile("chen2007-planar")
    for name in ("chen2007-planar", prof.source):  # by name, or the file itself
        path = write(tmp_path, "seq.yaml", _with_segment(INLINE + f"    profile: {name}\n"))
        assert len(resolve(load_gait(path), prof).segments) == 2


def test_a_segment_naming_a_profile_that_does_not_exist(tmp_path):
    path = write(tmp_path, "seq.yaml", _with_segment(INLINE + "    profile: chen2007-spatail\n"))
    code, _, err = run_cli(["check", str(path)])
    assert code == 2 and "sequence[1].profile" in err and "did you mean 'chen2007-spatial'" in err


# ---------------------------------------------------------------------------------- what `use` takes


def test_nested_sequences_are_refused_with_a_location(tmp_path):
    path = write(tmp_path, "seq.yaml", _with_segment("  - sequence:\n      - use: flapping\n"))
    code, _, err = run_cli(["check", str(path)])
    assert code == 2 and f"{path}:9:7: sequence[1].sequence: segments cannot nest" in err, err
    path = write(tmp_path, "seq2.yaml", _with_segment("  - use: bar-crossing\n"))
    code, _, err = run_cli(["check", str(path)])
    assert code == 2 and f"{path}:8:10: sequence[1].use: 'bar-crossing' is itself a sequence" in err, err


def test_use_of_a_compiled_sequence_is_refused(tmp_path):
    code, _, err = run_cli(["compile", "flapping", "--duration", "5", "-o", str(tmp_path / "f.json")])
    assert code == 0, err
    path = write(tmp_path, "seq.yaml", _with_segment("  - use: f.json\n"))
    code, _, err = run_cli(["check", str(path)])
    assert code == 2 and f"{path}:8:10: sequence[1].use: 'f.json' is a compiled sequence" in err, err


def test_use_of_a_file_that_is_no_gait_is_refused_without_echoing_it(tmp_path):
    secret = tmp_path / "shadow"
    secret.write_text("root:$6$hash:20228:0:99999:7:::\n")
    (tmp_path / "secret.yaml").write_text("root: $6$hash\n")
    for ref, fragment in ((str(secret), "is not a gait file"), ("secret.yaml", "is not a gait file"),
                          (str(tmp_path), "is not a gait file")):
        path = write(tmp_path, "seq.yaml", _with_segment(f"  - use: {ref}\n"))
        code, _, err = run_cli(["check", str(path)])
        assert code == 2 and f"{path}:8:10: sequence[1].use:" in err and fragment in err, err
        assert "$6$hash" not in err


# ------------------------------------------------------------------------------------ --set, --duration


def test_a_bad_set_key_on_a_sequence_is_reported_once_at_the_option():
    code, _, err = run_cli(["check", "bar-crossing", "--set", "amplitud=20deg"])
    assert code == 2
    assert err.count("--set amplitud: unknown key 'amplitud' (did you mean 'amplitude'?)") == 1, err
    assert "bar-crossing.yaml" not in err


def test_set_reaches_every_segment_and_its_errors_name_the_option():
    code, _, err = run_cli(["check", "bar-crossing", "--set", "motion.frequncy=1Hz"])
    assert code == 2 and err.count("--set motion.frequncy: unknown key 'frequncy'") == 1, err


def test_duration_on_a_sequence_names_the_option():
    code, _, err = run_cli(["check", "bar-crossing", "--duration", "5s"])
    assert code == 2 and "--duration: applies to a single gait" in err, err

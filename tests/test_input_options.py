"""Command-line values are held to the same rules as file values, and their errors name the option
(``--rate: ...``, ``--set amplitud: ...``), never a file the user did not write."""

from __future__ import annotations

import pytest

from gaitc.errors import InputError
from gaitc.gait.compiler import compile_gait
from tests.helpers import run_cli, write

SHORT = """\
gait: short
kind: traveling-wave
amplitude: 20deg
waves: 1
motion: {speed: 5 cm/s, duration: 0.8 s, ramp: 0.1 s}
"""

# (option arguments, what the message must say); each is refused at the option, before any work
BAD_OPTIONS = [
    (["--rate", "0"], "--rate: must be greater than zero"),
    (["--rate", "-5"], "--rate: must be greater than zero"),
    (["--rate", "1e308"], "--rate: '1e308' is too large"),
    (["--rate", "1e6"], "--rate: must be at most 1e+04 Hz"),
    (["--rate", "fast"], "--rate: cannot read 'fast' as a frequency"),
    (["--duration", "0"], "--duration: must be greater than zero"),
    (["--duration", "1e308"], "--duration: '1e308' is too large"),
    (["--duration", "1e12"], "--duration: 1e+12 s at 30 Hz is"),
    (["--window", "20"], "--window: must be at most 1 s, got '20' (a bare number is in s)"),
    (["--window", "1e308"], "--window: '1e308' is too large"),
    (["--window", "1e12"], "--window: must be at most 1 s"),
    (["--window", "-5ms"], "--window: must be at least 0 s"),
    (["--friction", "1e308"], "--friction: '1e308' is too large"),
    (["--friction", "1e12"], "--friction: must be at most 5"),
    (["--friction", "-0.1"], "--friction: must be at least 0"),
    (["--set", "amplitud=20deg"], "--set amplitud: unknown key 'amplitud' (did you mean 'amplitude'?)"),
    (["--set", "amplitude=20"], "--set amplitude: must be at most 360 deg, got 20 (a bare number is in radians"),
    (["--set", "motion.frequncy=1Hz"], "--set motion.frequncy: unknown key 'frequncy' (did you mean 'frequency'?)"),
    (["--set", "waves=0"], "--set waves: must be greater than zero"),
    (["--set", "friction=-1"], "--set friction: must be between 0 and 5"),
    (["--set", "amplitude=!!python/name:os.system"], "is not allowed"),
    (["--set", "amplitude"], "--set: expects KEY=VALUE"),
    (["--set", "profile=chen2007-planar"], "--set profile: the robot is chosen with --profile"),
]


@pytest.mark.parametrize(("args", "message"), BAD_OPTIONS)
@pytest.mark.parametrize("command", ["check", "compile"])
def test_a_bad_option_value_is_exit_2_naming_the_option(tmp_path, command, args, message):
    out = ["-o", str(tmp_path / "out.json")] if command == "compile" else []
    code, stdout, err = run_cli([command, "flapping", *args, *out])
    assert code == 2, (stdout, err)
    assert message in err, err
    assert "flapping.yaml" not in err and "Traceback" not in err
    assert not (tmp_path / "out.json").exists()


@pytest.mark.parametrize("command", [
    ["plot", "flapping", "-o", "never.png"],
    ["simulate", "flapping", "--export-mjcf", "never.xml", "--export-only"],
    ["sweep", "flapping", "--vary", "friction=0.2,0.4"],
    ["tune", "flapping", "--adjust", "amplitude", "--within", "5deg:15deg"],
])
@pytest.mark.parametrize(("args", "message"), [
    (["--rate", "0"], "--rate: must be greater than zero"),
    (["--window", "20"], "--window: must be at most 1 s"),
    (["--set", "amplitud=20deg"], "--set amplitud: unknown key 'amplitud' (did you mean 'amplitude'?)"),
    (["--duration", "1e308"], "--duration: '1e308' is too large"),
    (["--duration", "1e12"], "--duration: 1e+12 s at 30 Hz is"),
])
def test_every_command_reads_the_shared_options_alike(tmp_path, monkeypatch, command, args, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli([*command, *args])
    assert code == 2, err
    assert message in err, err
    assert "flapping.yaml" not in err
    assert not list(tmp_path.iterdir())


def test_window_must_be_shorter_than_the_gait(tmp_path):
    gait = write(tmp_path, "short.yaml", SHORT)
    code, _, err = run_cli(["check", str(gait), "--window", "0.9s"])
    assert code == 2 and "--window: the torque window (0.9 s) must be shorter than the gait (0.8 s)" in err, err
    code, _, err = run_cli(["check", str(gait), "--window", "0.5s"])
    assert code in (0, 1), err


@pytest.mark.parametrize(("args", "message"), [
    (["--settle", "1e12"], "--settle: must be at most 60 s"),
    (["--timestep", "0"], "--timestep: must be greater than zero"),
    (["--kp", "nan"], "--kp: cannot read 'nan'"),
    (["--kv", "-1"], "--kv: must be greater than zero"),
    (["--armature", "-1"], "--armature: must be at least 0"),
    (["--obstacle-height", "-1cm"], "--obstacle-height: must be at least 0 m"),
    (["--slope", "80deg"], "--slope: must be at most 60 deg"),
    (["--tracking-tolerance", "0"], "--tracking-tolerance: must be greater than zero"),
])
def test_simulate_options_name_themselves(args, message):
    code, _, err = run_cli(["simulate", "flapping", "--export-mjcf", "never.xml", "--export-only", *args])
    assert code == 2 and message in err, err


def test_sweep_refuses_a_bad_set_once_instead_of_failing_every_point():
    code, out, err = run_cli(["sweep", "flapping", "--vary", "friction=0.2,0.4", "--set", "wavs=2"])
    assert code == 2 and "--set wavs: unknown key 'wavs' (did you mean 'waves'?)" in err, (out, err)


def test_a_target_the_profile_cannot_drive_is_refused_before_the_check(tmp_path, monkeypatch):
    import gaitc.check

    def never(*_args, **_kwargs):
        raise AssertionError("the torque check ran before the target was found incompatible")

    monkeypatch.setattr(gaitc.check, "run_checks", never)
    for args in (["compile", "flapping", "--target", "dynamixel2", "-o", str(tmp_path / "x.bin")],
                 ["compile", "flapping", "--target", "dynamixel2", "--force", "-o", str(tmp_path / "x.bin")],
                 ["check", "flapping", "--target", "dynamixel2"]):
        code, _, err = run_cli(args)
        assert code == 2, err
        assert "chen2007-spatial.yaml: servo.ticks:" in err and "bus-servo ticks" in err, err
    assert not (tmp_path / "x.bin").exists()


def test_the_python_api_names_its_arguments():
    with pytest.raises(InputError, match=r"^rate \(argument\): must be greater than zero"):
        compile_gait("flapping", rate=0.0)
    with pytest.raises(InputError, match=r"^override amplitud: unknown key 'amplitud'"):
        compile_gait("flapping", overrides={"amplitud": "20deg"})


# ------------------------------------------------------------------------------- file values, same rules


@pytest.mark.parametrize(("patch", "where", "message"), [
    (("waves: 1", "waves: 101"), "4:8: waves", "must be at most 100, got 101"),
    (("duration: 0.8 s", "duration: 1e12 s"), "5:35: motion.duration", "1e+12 s at 30 Hz is"),
    (("duration: 0.8 s", "duration: 1e308 s"), "5:35: motion.duration", "too large"),
    (("waves: 1", "waves: 1\nrate: 1e6 Hz"), "5:7: rate", "must be at most 1e+04 Hz"),
    (("waves: 1", "waves: 1\nrate: 0 Hz"), "5:7: rate", "must be greater than zero"),
])
def test_huge_and_out_of_range_file_values_are_exit_2_with_a_location(tmp_path, patch, where, message):
    gait = write(tmp_path, "g.yaml", SHORT.replace(*patch))
    code, _, err = run_cli(["check", str(gait)])
    assert code == 2, err
    assert f"{gait}:{where}:" in err and message in err, err

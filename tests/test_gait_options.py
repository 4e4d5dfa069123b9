"""Every command that takes a gait takes the same gait options (``--rate``, ``--duration``, ``--set``,
``--friction``), read by the same rules; a ``--duration`` shorter than the file's ramps shrinks them."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitc.cli import cli
from tests.helpers import run_cli, write

GAIT_OPTIONS = {"rate": "--rate", "duration": "--duration", "overrides": "--set", "friction": "--friction"}


def _gait_commands() -> dict:
    import click

    ctx = click.Context(cli)
    commands = {name: cli.get_command(ctx, name) for name in cli.list_commands(ctx)}
    return {name: cmd for name, cmd in commands.items()
            if any(p.name == "gait" and p.param_type_name == "argument" for p in cmd.params)}


def test_every_command_that_takes_a_gait_has_the_same_gait_options():
    commands = _gait_commands()
    assert {"check", "compile", "plot", "simulate", "stream", "sweep", "tune"} <= set(commands)
    first = None
    for name, command in commands.items():
        params = {p.name: p for p in command.params}
        assert set(GAIT_OPTIONS) <= set(params), name
        shape = {k: (params[k].opts, params[k].metavar, params[k].help, params[k].multiple,
                     getattr(params[k].type, "limits", None)) for k in GAIT_OPTIONS}
        assert first is None or shape == first, name
        first = shape


@pytest.mark.parametrize(("args", "message"), [
    (["--rate", "0"], "--rate: must be greater than zero"),
    (["--duration", "1e12"], "--duration: 1e+12 s at 30 Hz is"),
    (["--set", "amplitud=20deg"], "--set amplitud: unknown key 'amplitud' (did you mean 'amplitude'?)"),
    (["--friction", "-0.1"], "--friction: must be at least 0"),
    (["--friction", "0.5", "--set", "friction=0.4"], "--friction: environment.friction is also set by --set"),
    (["--duration", "3", "--set", "motion={duration: 4 s}"], "--duration: motion.duration is also set by --set motion"),
    (["--rate", "40", "--set", "rate=50"], "--rate: rate is also set by --set rate"),
])
def test_stream_reads_the_gait_options_as_compile_does(args, message):
    for command in (["stream", "flapping", "--dry-run"], ["compile", "flapping"]):
        code, out, err = run_cli([*command, *args])
        assert code == 2, (command, out, err)
        assert message in err, err
        assert "Traceback" not in err


def test_stream_applies_the_gait_options():
    code, out, err = run_cli(["stream", "flapping", "--dry-run", "--json", "--rate", "25", "--duration", "4",
                              "--set", "amplitude=8deg", "--friction", "0.6"])
    assert code == 0, err
    s = json.loads(out)
    assert s["rate_hz"] == 25 and s["gait_frames"] == 4 * 25 + 1


def test_friction_reaches_the_check_of_stream_as_of_check(monkeypatch):
    import gaitc.check as check

    seen = []
    real = check.run_checks

    def spy(traj, prof, env=None, **kw):
        seen.append(env.friction)
        return real(traj, prof, env, **kw)

    monkeypatch.setattr(check, "run_checks", spy)
    for command in (["stream", "flapping", "--dry-run"], ["check", "flapping"]):
        code, _, err = run_cli([*command, "--friction", "0.45", "--duration", "4"])
        assert code in (0, 1), err
    assert seen == [0.45, 0.45]


def _at_rest(traj, start: float, end: float) -> tuple[float, float, float]:
    """(|joint speed| at the first and at the last sample of [start, end], the peak between), rad/s."""
    i, j = round(start * traj.rate), round(end * traj.rate)
    speed = np.abs(np.diff(traj.angles[i:j + 1], axis=0)).max(axis=1) * traj.rate
    return float(speed[0]), float(speed[-1]), float(speed.max())


def test_a_duration_shorter_than_the_ramps_shrinks_them_keeping_their_share(tmp_path):
    from gaitc.cli.common import GaitOptions

    out = tmp_path / "f.json"
    # flapping: 20 s with 2 s ramps (10 %); 3 s cannot hold 2 x 2 s
    code, _, err = run_cli(["compile", "flapping", "--duration", "3", "--rate", "200", "-o", str(out)])
    assert code == 0, err
    notes = [line for line in err.splitlines() if line.startswith("gaitc: note:")]
    assert notes == ["gaitc: note: --duration: the ramps (2 s up and down) do not fit in 3 s; shrunk to 0.3 s, "
                     "their share (10 %) of the file's 20 s"]
    traj, _ = GaitOptions(rate=200.0, duration=3.0).load("flapping", None)
    assert traj.duration == pytest.approx(3.0)
    # s'' = a on [0, 0.3 s]: s(t) = v t^2 / (2 * 0.3) there, then v t - 0.15 v
    v = traj.meta["speed"]
    t = traj.time
    ramp = t <= 0.3
    assert traj.s[ramp] - traj.s[0] == pytest.approx(v * t[ramp] ** 2 / 0.6, abs=1e-9)
    first, last, peak = _at_rest(traj, 0.0, traj.duration)
    assert first < 0.03 * peak and last < 0.03 * peak


def test_ramps_written_with_the_duration_still_must_fit():
    code, _, err = run_cli(["compile", "flapping", "--duration", "3", "--set", "motion.ramp=2s"])
    assert code == 2 and "--set motion.ramp: the ramps (2 s up and down) do not fit" in err


def test_a_shortened_sequence_shrinks_each_segment_and_rests_at_every_join(tmp_path):
    from gaitc.cli.common import GaitOptions

    code, _, err = run_cli(["compile", "bar-crossing", "--set", "motion.duration=1", "--rate", "200",
                            "-o", str(tmp_path / "b.json")])
    assert code == 0, err
    notes = [line for line in err.splitlines() if line.startswith("gaitc: note:")]
    assert len(notes) == 3 and "segment 2 (roll over the bar)" in notes[1]
    assert "shrunk to 0.125 s, their share (12.5 %) of the file's 12 s" in notes[1]
    traj, _ = GaitOptions(rate=200.0, sets=("motion.duration=1",)).load("bar-crossing", None)
    for seg in traj.meta["segments"]:
        assert seg["end"] - seg["start"] == pytest.approx(1.0)
        first, last, peak = _at_rest(traj, seg["start"], seg["end"])
        assert first < 0.05 * peak and last < 0.05 * peak, seg


def test_a_sequence_item_over_its_used_gait_shrinks_the_used_ramps(tmp_path):
    seq = write(tmp_path, "seq.yaml", """\
        gait: two
        sequence:
          - use: flapping
            motion: {duration: 2 s}
          - use: flapping
        """)
    code, _, err = run_cli(["compile", str(seq), "-o", str(tmp_path / "s.json")])
    assert code == 0, err
    assert "segment 1 (flapping):" in err and "shrunk to 0.2 s, their share (10 %) of the file's 20 s" in err


def test_a_tuned_gait_under_a_short_duration_holds_the_shrunk_ramps(tmp_path):
    from gaitc.gait.plan import load_gait

    out = tmp_path / "t.yaml"
    code, _, err = run_cli(["tune", "flapping", "--adjust", "amplitude", "--within", "5deg:10deg", "--points", "3",
                            "--duration", "3", "--jobs", "1", "-o", str(out)])
    assert code == 0, err
    motion = load_gait(out).doc["motion"]
    assert motion["duration"] == "3 s" and motion["ramp"] == "0.3 s"  # 10 % of 3 s, as in the 20 s file
    code, _, err = run_cli(["check", str(out)])
    assert code in (0, 1) and "note" not in err, err  # it reads back as written, nothing left to shrink

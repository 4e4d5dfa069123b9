"""``gaitc sweep``: grids, agreement with separate ``gaitc check`` runs, tables, CSV, plots."""

from __future__ import annotations

import csv
import json
import math

import pytest

from gaitc.analysis.grid import grid, parse_interval, parse_vary
from gaitc.errors import InputError
from tests.helpers import run_cli

# sim16-wave shortened (its ramps take 3.2 s each) and sampled coarsely: fast, still a wave
SIM16 = ["sim16-wave", "--duration", "8", "--rate", "25"]
WAVE = ["traveling-wave", "--duration", "5"]


# --------------------------------------------------------------------------- grid parsing


def test_ranges_include_stop_and_read_units():
    assert parse_vary("friction=0.1:0.9:0.2").values == (0.1, 0.3, 0.5, 0.7, 0.9)
    amp = parse_vary("amplitude=20deg:80deg:10deg")
    assert amp.key == "amplitude" and amp.dimension == "angle"
    assert amp.values == pytest.approx([math.radians(d) for d in range(20, 81, 10)], rel=1e-12)
    alpha = parse_vary("alpha=pi/12:pi/3:pi/12")
    assert alpha.key == "amplitude"
    assert alpha.values == pytest.approx([math.pi / 12, math.pi / 6, math.pi / 4, math.pi / 3], rel=1e-12)
    speed = parse_vary("speed=5cm/s:20cm/s:5cm/s")
    assert speed.key == "motion.speed" and speed.values == pytest.approx([0.05, 0.10, 0.15, 0.20])
    assert parse_vary("waves=1,1.5,2").values == (1.0, 1.5, 2.0)
    assert parse_vary("friction=0.9:0.1:-0.4").values == pytest.approx([0.9, 0.5, 0.1])
    # a key not in the table takes the dimension of its units
    assert parse_vary("motion.ramp=500ms:1.5s:0.5s").values == pytest.approx([0.5, 1.0, 1.5])


@pytest.mark.parametrize("spec,needle", [
    ("friction=0.1:0.9:0", "zero"),
    ("friction=0.1:0.9:-0.1", "away from STOP"),
    ("amplitude=20deg:80deg:10furlongs", "unknown unit"),
    ("friction", "KEY=START:STOP:STEP"),
    ("friction=0.1:0.9", "START:STOP:STEP"),
    ("waves=1,,2", "empty"),
])
def test_bad_ranges_are_input_errors(spec, needle):
    with pytest.raises(InputError, match=needle):
        parse_vary(spec)


def test_grid_is_every_combination_last_axis_fastest():
    pts = grid([parse_vary("waves=1,2"), parse_vary("friction=0.1,0.5,0.9")])
    assert pts == [{"waves": w, "environment.friction": mu} for w in (1.0, 2.0) for mu in (0.1, 0.5, 0.9)]
    with pytest.raises(InputError, match="twice"):
        grid([parse_vary("friction=0.1,0.2"), parse_vary("mu=0.3,0.4")])


def test_interval_for_tune():
    assert parse_interval("20deg:80deg", "amplitude") == ("angle", pytest.approx(math.radians(20)),
                                                          pytest.approx(math.radians(80)))
    with pytest.raises(InputError, match="below"):
        parse_interval("80deg:20deg", "amplitude")


# --------------------------------------------------------------------------- against gaitc check


def _check(args: list[str]) -> dict:
    code, out, err = run_cli(["check", *args, "--json"])
    assert code in (0, 1), err
    return json.loads(out)


def _sweep(args: list[str]) -> dict:
    code, out, err = run_cli(["sweep", *args, "--json"])
    assert code == 0, err
    return json.loads(out)


@pytest.mark.parametrize("model", ["stick", "chapter"])
def test_friction_sweep_agrees_with_separate_checks(model):
    mus = (0.1, 0.5, 0.9)
    doc = _sweep([*SIM16, "--vary", "friction=0.1:0.9:0.4", "--friction-model", model, "--jobs", "1"])
    assert [r["params"] for r in doc["rows"]] == [{"friction": mu} for mu in mus]
    for mu, row in zip(mus, doc["rows"], strict=True):
        ref = _check([*SIM16, "--friction", str(mu), "--friction-model", model])
        assert row["ok"] == ref["ok"]
        assert row["peak_torque"] == pytest.approx([j["peak_torque"] for j in ref["joints"]], rel=1e-12)
        assert row["energy_per_distance"] == pytest.approx(ref["energy_per_distance"], rel=1e-12)
        assert row["distance"] == pytest.approx(ref["distance"], rel=1e-12)
        limit = [j["torque_limit"] for j in ref["joints"]]
        margin = min((lim - p) / lim for lim, p in zip(limit, row["peak_torque"], strict=True))
        assert row["worst_margin"] == pytest.approx(margin, rel=1e-12)


def test_amplitude_sweep_agrees_with_set_checks():
    doc = _sweep([*WAVE, "--vary", "amplitude=20deg,40deg", "--jobs", "1"])
    for deg, row in zip((20, 40), doc["rows"], strict=True):
        assert row["params"]["amplitude"] == pytest.approx(math.radians(deg), rel=1e-12)
        ref = _check([*WAVE, "--set", f"amplitude={deg}deg"])
        assert row["ok"] == ref["ok"]
        assert row["peak_torque"] == pytest.approx([j["peak_torque"] for j in ref["joints"]], rel=1e-12)


def test_parallel_and_serial_runs_give_the_same_rows():
    """8 points (the pool threshold) over two keys: worker processes change nothing but the speed."""
    args = [*WAVE, "--vary", "amplitude=20deg:50deg:10deg", "--vary", "friction=0.2,0.8"]
    serial = _sweep([*args, "--jobs", "1"])["rows"]
    parallel = _sweep([*args, "--jobs", "2"])["rows"]
    assert len(serial) == 8
    assert [r["params"] for r in parallel] == [r["params"] for r in serial]
    for a, b in zip(serial, parallel, strict=True):
        assert a["peak_torque"] == pytest.approx(b["peak_torque"], rel=1e-12)
        assert a["ok"] == b["ok"]


def test_speed_replaces_the_gaits_frequency():
    """traveling-wave gives motion.frequency; sweeping speed drops it (ds/dt is then the value)."""
    from gaitc.analysis.evaluate import Setup, compile_point
    from gaitc.files.profile import load_profile
    from gaitc.gait.plan import load_gait

    gait = load_gait("traveling-wave")
    prof = load_profile("chen2007-spatial")
    traj = compile_point(gait, prof, Setup(str(gait.path), prof, duration=5.0), {"motion.speed": 0.05})
    assert traj.meta["speed"] == pytest.approx(0.05)
    doc = _sweep([*WAVE, "--vary", "speed=5cm/s:10cm/s:5cm/s"])
    assert [r["params"]["speed"] for r in doc["rows"]] == pytest.approx([0.05, 0.10])
    assert doc["rows"][1]["speed"] > doc["rows"][0]["speed"]


# --------------------------------------------------------------------------- output forms


def test_table_shows_the_grid_values_and_a_verdict():
    code, out, err = run_cli(["sweep", *WAVE, "--vary", "friction=0.1:0.9:0.4", "--joint", "j3,chapter:7"])
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("# sweep of traveling-wave")
    header = lines[1].split("\t")
    assert header[:3] == ["friction", "check", "worst margin"]
    assert header[-2:] == ["j3 N m", "j6 N m"]  # chapter joint 7 is 0-based joint 5, named j6
    firsts = [line.split("\t")[0] for line in lines[2:]]
    assert firsts == ["0.1", "0.5", "0.9"]
    assert all(line.split("\t")[1].split()[0] in ("pass", "FAIL") for line in lines[2:])


def test_transpose_puts_one_point_per_column():
    code, out, err = run_cli(["sweep", *WAVE, "--vary", "friction=0.1,0.5", "--transpose"])
    assert code == 0, err
    lines = out.splitlines()
    assert lines[1].split("\t") == ["", "friction = 0.1", "friction = 0.5"]
    assert any(line.startswith("E (J/m)\t") for line in lines)


def test_csv_file_has_si_values(tmp_path):
    path = tmp_path / "s.csv"
    code, _, err = run_cli(["sweep", *WAVE, "--vary", "amplitude=20deg,30deg", "--csv", str(path)])
    assert code == 0, err
    rows = list(csv.DictReader(path.open()))
    assert [float(r["amplitude"]) for r in rows] == pytest.approx([math.radians(20), math.radians(30)])
    expected = {"ok", "worst_margin", "energy_per_distance_J_per_m", "peak_torque_j1_Nm", "peak_torque_j8_Nm"}
    assert expected <= set(rows[0])


@pytest.mark.parametrize("varies", [["--vary", "friction=0.1,0.5,0.9"],
                                    ["--vary", "amplitude=20deg,40deg", "--vary", "friction=0.2,0.8"]],
                         ids=["1-D", "2-D"])
def test_sweep_plots(tmp_path, varies):
    pytest.importorskip("matplotlib")
    Image = pytest.importorskip("PIL.Image")
    import numpy as np

    path = tmp_path / "s.png"
    code, _, err = run_cli(["sweep", *SIM16[:1], "--duration", "7", "--rate", "10", *varies, "--joint", "chapter:9",
                            "--plot", str(path)])
    assert code == 0, err
    with Image.open(path) as im:
        assert im.format == "PNG"
        grey = np.asarray(im.convert("L"), dtype=float)
    assert grey.std() > 10.0 and (grey < 200).mean() > 0.01


def test_three_axes_cannot_be_plotted(tmp_path):
    code, _, err = run_cli(["sweep", *WAVE, "--vary", "waves=1,2", "--vary", "friction=0.1,0.2",
                            "--vary", "amplitude=20deg,30deg", "--plot", str(tmp_path / "x.png")])
    assert code == 2 and "one or two" in err


def test_unknown_key_exits_2_naming_it():
    code, _, err = run_cli(["sweep", *WAVE, "--vary", "amplitud=20deg,30deg"])
    assert code == 2
    assert "amplitud" in err and "Traceback" not in err


def test_compiled_sequence_is_refused(tmp_path):
    seq = tmp_path / "s.json"
    code, _, err = run_cli(["compile", *WAVE, "-o", str(seq)])
    assert code == 0, err
    code, _, err = run_cli(["sweep", str(seq), "--vary", "friction=0.1,0.2"])
    assert code == 2 and "compiled sequence" in err


def test_a_value_the_gait_cannot_take_marks_only_its_row():
    doc = _sweep([*WAVE, "--vary", "waves=0:1:0.5"])
    rows = doc["rows"]
    assert [r["params"]["waves"] for r in rows] == [0.0, 0.5, 1.0]
    assert "greater than zero" in rows[0]["error"] and rows[0]["ok"] is False
    assert all("error" not in r and r["peak_torque"] for r in rows[1:])

"""``gaitc sweep``: compile + check over a grid of gait parameters (the chapter's Table 1, Figs. 8-9)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from gaitc.cli.common import GaitOptions, estimator_options, gait_options, profile_option
from gaitc.cli.completion_cmd import gaits
from gaitc.files.units import format_quantity

if TYPE_CHECKING:
    from gaitc.analysis.evaluate import Row, Setup
    from gaitc.analysis.grid import Axis
    from gaitc.types import Profile


def setup_for(gait: str, profile: str | None, gait_opts: GaitOptions, friction_model: str, window: float,
              series: tuple[int, ...] = (), probe: dict[str, float] | None = None):
    """(Setup, Profile) shared by sweep and tune: the gait file resolved, the profile loaded.

    The fixed part (``--set``, ``--friction``, ``--rate``, ``--duration``, ``--window``) is read once
    with one point of the grid (``probe``): an error about an option is bad input (exit 2) naming the option, not a
    failed row at every point; errors that depend on the point stay the rows' own.
    """
    from gaitc.analysis.evaluate import Setup
    from gaitc.analysis.grid import canonical_key
    from gaitc.cli.common import plain
    from gaitc.errors import InputError
    from gaitc.files.builtin import is_sequence_file
    from gaitc.files.profile import load_profile
    from gaitc.gait.plan import DEFAULT_PROFILE, load_gait

    if is_sequence_file(gait):
        raise InputError(f"{gait} is a compiled sequence; sweep and tune vary gait keys, so give a gait file "
                         "or a built-in gait name")
    gait_file = load_gait(gait)
    prof = load_profile(profile or gait_file.profile or DEFAULT_PROFILE)
    located = {canonical_key(k): v for k, v in gait_opts.overrides().items()}
    rate, duration = gait_opts.rate, gait_opts.duration
    _refuse_bad_options(gait_file, prof, rate, duration, located, probe or {}, window)
    return Setup(str(gait_file.path.resolve()), prof, rate, duration, plain(located), friction_model, window,
                 series), prof


def _refuse_bad_options(gait_file, prof, rate, duration, located: dict, probe: dict, window: float) -> None:
    """Compile-read one point as every point is read; raise the errors located at an option."""
    from dataclasses import replace

    from gaitc.analysis.evaluate import _without_conflicts
    from gaitc.analysis.grid import ENVIRONMENT_KEYS
    from gaitc.cli.common import check_window
    from gaitc.errors import InputError, InputErrors
    from gaitc.files.reader import given
    from gaitc.gait.plan import resolve

    values = {**located, **{k: v for k, v in probe.items() if k not in ENVIRONMENT_KEYS}}
    try:
        plan = resolve(replace(gait_file, doc=_without_conflicts(gait_file.doc, values)), prof,
                       rate=None if rate is None else given(rate, "--rate"),
                       duration=None if duration is None else given(duration, "--duration"), overrides=values)
    except InputError as exc:
        errors = exc.errors if isinstance(exc, InputErrors) else [exc]
        options = [e for e in errors if e.location is not None and e.location.file.startswith("--")]
        if options:
            raise options[0] if len(options) == 1 else InputErrors(options) from None
        return
    check_window(window, plan.duration)


def _fmt(x: float, spec: str = ".4g") -> str:
    import math

    return "-" if x is None or not math.isfinite(x) else format(x, spec)


def table_rows(axes, rows, prof, joints: list[int]) -> tuple[list[str], list[list[str]]]:
    """Column names and formatted rows of the sweep table."""
    names = [j.name for j in prof.joints]
    shown = joints or list(range(len(names)))
    columns = [a.name for a in axes] + ["check", "worst margin", "worst joint", "E (J/m)", "distance (m)"]
    columns += [f"{names[j]} N m" for j in shown]
    out = []
    for row in rows:
        cells = [a.format(row.params[a.name]) for a in axes]
        if row.error is not None:
            cells += ["input error: " + row.error] + [""] * (len(columns) - len(cells) - 1)
            out.append(cells)
            continue
        verdict = "pass" if row.ok else "FAIL " + ", ".join(row.errors[:3]) + (" ..." if len(row.errors) > 3 else "")
        worst = "-" if row.worst_joint is None else names[row.worst_joint]
        margin = format_quantity(row.worst_margin, "%", style="compact")
        cells += [verdict, margin, worst, _fmt(row.energy_per_distance),
                  _fmt(row.distance, ".3f")]
        cells += [_fmt(row.peak_torque[j], ".3f") for j in shown]
        out.append(cells)
    return columns, out


def transposed(columns: list[str], rows: list[list[str]], n_axes: int) -> tuple[list[str], list[list[str]]]:
    """The chapter's Table 1 layout: one column per grid point, one row per figure."""
    heads = ["", *[", ".join(f"{columns[k]} = {r[k]}" for k in range(n_axes)) for r in rows]]
    body = [[columns[c], *[r[c] for r in rows]] for c in range(n_axes, len(columns))]
    return heads, body


def csv_text(axes, rows, prof) -> str:
    """CSV of the sweep, SI numbers: params, ok, worst margin/joint, E, distance, peak per joint."""
    import csv
    import io
    import math

    names = [j.name for j in prof.joints]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([a.name for a in axes] + ["ok", "worst_margin", "worst_joint", "energy_per_distance_J_per_m",
                                         "distance_m", "required_friction", "errors"]
               + [f"peak_torque_{n}_Nm" for n in names])

    def num(x):
        return "" if x is None or not math.isfinite(x) else repr(float(x))

    for r in rows:
        w.writerow([repr(float(r.params[a.name])) for a in axes]
                   + [str(r.ok).lower(), num(r.worst_margin), "" if r.worst_joint is None else names[r.worst_joint],
                      num(r.energy_per_distance), num(r.distance), num(r.required_friction),
                      r.error if r.error is not None else ";".join(r.errors)]
                   + [num(v) for v in r.peak_torque] + [""] * (len(names) - len(r.peak_torque)))
    return buf.getvalue()


@click.command(name="sweep")
@click.argument("gait", metavar="GAIT", shell_complete=gaits)
@click.option("--vary", "varies", multiple=True, required=True, metavar="KEY=START:STOP:STEP",
              help="A gait key and its values: START:STOP:STEP (STOP included) or V1,V2,...; units allowed, "
                   "e.g. amplitude=20deg:80deg:10deg, friction=0.1:0.9:0.2, speed=5cm/s:20cm/s:5cm/s. Repeat "
                   "for a grid.")
@profile_option
@estimator_options
@gait_options
@click.option("--joint", "joint_text", metavar="J,...",
              help="Joints to show (names like j8, 0-based indices, or chapter:9); with --plot on a 1-D "
                   "sweep their torque over time is drawn too (the chapter's Figs. 8-9).")
@click.option("--json", "as_json", is_flag=True, help="Print {\"rows\": [...]} as JSON (SI numbers).")
@click.option("--csv", "csv_path", metavar="FILE", help="Also write the rows as CSV (SI numbers).")
@click.option("--plot", "plot_path", metavar="FIG", help="Also draw the sweep (1-D or 2-D) to FIG (.png/.svg).")
@click.option("--transpose", is_flag=True, help="One column per grid point (the chapter's Table 1 layout).")
@click.option("--jobs", "-j", type=click.IntRange(1, 256), default=None,
              help="Worker processes for large grids (default: every core).")
@click.option("--scheduler", metavar="ADDRESS",
              help="Send the points to a Dask cluster: a scheduler's tcp://HOST:PORT, or local:N for N worker "
                   "processes here (cluster extra: pip install 'gaitc[cluster]'). The rows are the same.")
def command(gait: str, varies: tuple[str, ...], profile: str | None, friction_model: str, window: float,
            gait_opts: GaitOptions, joint_text: str | None, as_json: bool, csv_path: str | None,
            plot_path: str | None, transpose: bool, jobs: int | None, scheduler: str | None) -> None:
    """Prints, per point, pass/fail, the worst torque margin ((limit - peak) / limit over the joints),
    the energy per distance (eq. 32) and each joint's sustained peak torque. The exit code is 0
    whether or not points fail the check (2 on bad input, 3 when --scheduler cannot be reached).
    """
    from pathlib import Path

    from gaitc.analysis.grid import grid, parse_vary

    scheduler = _check_scheduler(scheduler, jobs)
    axes = [parse_vary(v) for v in varies]
    count = len(grid(axes))
    _check_outputs(axes, csv_path, plot_path)
    setup, prof, joints = _setup(gait, profile, gait_opts, friction_model, window, axes, joint_text,
                                 plot_path, count)
    rows = _run(setup, axes, count, jobs, scheduler)
    if csv_path:
        from gaitc.files.fileio import write_atomic

        write_atomic(csv_path, csv_text(axes, rows, prof).encode())
    if plot_path:
        from gaitc.plot.sweep import plot_sweep

        plot_sweep(axes, rows, plot_path, joint_names=[j.name for j in prof.joints], joints=joints,
                   title=f"{Path(setup.gait).stem} on {prof.name}, {friction_model} friction")
    if as_json:
        _print_json(axes, rows, prof, setup, friction_model, window)
        return
    from gaitc.cli.tables import print_table

    columns, cells = table_rows(axes, rows, prof, joints)
    if transpose:
        columns, cells = transposed(columns, cells, len(axes))
    passed = sum(1 for r in rows if r.ok)
    print_table(f"sweep of {Path(setup.gait).stem} on {prof.name} ({friction_model} friction): "
                f"{passed} of {len(rows)} points pass", columns, cells)


def _check_scheduler(scheduler: str | None, jobs: int | None) -> str | None:
    """The parsed --scheduler address (None: none given); --jobs with it is bad input, and so is a
    missing cluster extra."""
    if scheduler is None:
        return None
    from gaitc.analysis.cluster import parse_scheduler, require_distributed
    from gaitc.errors import InputError, Location

    scheduler = parse_scheduler(scheduler)
    if jobs is not None:
        raise InputError("sets local worker processes; with --scheduler the cluster's workers run the points "
                         "(local:N for N processes here)", Location("--jobs"))
    require_distributed()
    return scheduler


def _check_outputs(axes: list[Axis], csv_path: str | None, plot_path: str | None) -> None:
    """Refuse unwritable --csv/--plot paths, a plot over more than two axes, or --plot without
    matplotlib, before any point runs."""
    from gaitc.errors import InputError
    from gaitc.files.fileio import check_output

    for path in (csv_path, plot_path):
        if path:
            check_output(path)
    if plot_path:
        if len(axes) > 2:
            raise InputError(f"--plot draws sweeps over one or two parameters, this one varies {len(axes)}")
        from gaitc.plot import require_matplotlib

        require_matplotlib()


def _setup(gait: str, profile: str | None, gait_opts: GaitOptions, friction_model: str, window: float,
           axes: list[Axis], joint_text: str | None, plot_path: str | None,
           count: int) -> tuple[Setup, Profile, list[int]]:
    """(Setup, Profile, --joints indices): a varied key may not also be fixed; a small one-axis plot
    of chosen joints records their torque series."""
    from gaitc.analysis import parse_joints
    from gaitc.analysis.grid import grid
    from gaitc.errors import InputError

    setup, prof = setup_for(gait, profile, gait_opts, friction_model, window, probe=grid(axes)[0])
    fixed = [a.key for a in axes if a.key in setup.base]
    if fixed:
        raise InputError(f"--vary {fixed[0]} is also fixed by --set/--friction; drop one of them")
    joints = parse_joints(joint_text, prof)
    if plot_path and joints and len(axes) == 1 and count <= 12:
        from dataclasses import replace

        setup = replace(setup, series=tuple(joints))
    return setup, prof, joints


def _run(setup: Setup, axes: list[Axis], count: int, jobs: int | None, scheduler: str | None) -> list[Row]:
    """Every point's row, with a progress bar; a warning names how many could not be compiled."""
    from pathlib import Path

    from gaitc.analysis.runner import run_sweep
    from gaitc.cli.progress import ProgressBar

    with ProgressBar(f"sweep {Path(setup.gait).stem}", count) as bar:
        rows = run_sweep(setup, axes, jobs=jobs, progress=bar.advance, scheduler=scheduler)
    bad = [r for r in rows if r.error is not None]
    if bad:
        from gaitc.cli.output import warn

        warn(f"{len(bad)} of {len(rows)} points could not be compiled (first: {bad[0].error})")
    return rows


def _print_json(axes: list[Axis], rows: list[Row], prof: Profile, setup: Setup, friction_model: str,
                window: float) -> None:
    """The --json document: rows, axes, joints and the settings the sweep ran with."""
    import json
    from pathlib import Path

    doc = {
        "rows": [r.to_dict() for r in rows],
        "axes": [{"key": a.key, "name": a.name, "dimension": a.dimension, "values": list(a.values)}
                 for a in axes],
        "joints": [{"name": j.name, "axis": j.axis, "torque_limit": j.servo.torque_limit} for j in prof.joints],
        "settings": {"gait": Path(setup.gait).stem, "profile": prof.name, "friction_model": friction_model,
                     "window": window, "set": {k: str(v) for k, v in setup.base.items()}},
    }
    click.echo(json.dumps(doc, indent=2, allow_nan=False))

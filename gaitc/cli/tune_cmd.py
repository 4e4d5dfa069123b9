"""``gaitc tune``: the value of one gait key that passes every check with the most torque margin
(or the fastest gait that passes), written as a tuned gait file."""

from __future__ import annotations

import click

from gaitc.cli.common import GaitOptions, estimator_options, gait_options, profile_option
from gaitc.cli.completion_cmd import gaits
from gaitc.files.units import format_quantity


def _describe_row(row) -> str:
    if row is None:
        return ""
    if row.error is not None:
        return f"cannot compile: {row.error}"
    if row.ok:
        return "passes"
    return "fails: " + ", ".join(row.errors[:4]) + (" ..." if len(row.errors) > 4 else "")


@click.command(name="tune")
@click.argument("gait", metavar="GAIT", shell_complete=gaits)
@click.option("--adjust", "key_text", required=True, metavar="KEY",
              help="The gait key to tune: amplitude, waves, speed, phase, friction, or any numeric dotted key.")
@click.option("--within", "within", required=True, metavar="LO:HI",
              help="The interval to search, with units: 20deg:80deg, 5cm/s:20cm/s, 1:3.")
@click.option("--goal", type=click.Choice(["margin", "speed"]), default="margin", show_default=True,
              help="margin: the largest worst torque margin; speed: the fastest gait (distance per second) "
                   "that passes.")
@click.option("--output", "-o", metavar="TUNED.yaml", help="Write the tuned gait file (atomically).")
@profile_option
@estimator_options
@gait_options
@click.option("--points", type=click.IntRange(3, 1000), default=17, show_default=True,
              help="Values of the first, even scan of the interval.")
@click.option("--tolerance", metavar="X", help="How close the pass/fail bounds are found (default: 1/1000 "
              "of the interval), in the key's units.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON (SI numbers).")
@click.option("--jobs", "-j", type=click.IntRange(1, 256), default=None, help="Worker processes for the scan.")
def command(gait: str, key_text: str, within: str, goal: str, output: str | None, profile: str | None,
            friction_model: str, window: float, gait_opts: GaitOptions, points: int, tolerance: str | None,
            as_json: bool, jobs: int | None) -> None:
    """It searches LO:HI (--within) for the value with the largest worst torque margin (or, with --goal
    speed, the fastest gait that passes) and writes the tuned gait file (-o).

    The chapter's advice as a command: on a grippy floor, raise the winding angle until the torque
    fits the motor (gaitc tune GAIT --adjust amplitude --within 20deg:80deg --friction 0.7).
    Exit 0 when a value passes, 1 when none in the interval does, 2 on bad input.
    """
    import json
    from pathlib import Path

    from gaitc.analysis.grid import canonical_key, parse_interval
    from gaitc.analysis.tune import tune
    from gaitc.cli.progress import ProgressBar
    from gaitc.cli.sweep_cmd import setup_for
    from gaitc.errors import ExitCode, InputError, Location
    from gaitc.files.units import parse_quantity

    key = canonical_key(key_text)
    dimension, lo, hi = parse_interval(within, key)
    tol = None
    if tolerance is not None:
        tol = parse_quantity(tolerance, dimension, Location("--tolerance"))
        if not tol > 0:
            raise InputError(f"must be greater than zero, got {tolerance}", Location("--tolerance"))
    if output and Path(output).suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"-o {output}: a tuned gait file is YAML (.yaml)")
    setup, prof = setup_for(gait, profile, gait_opts, friction_model, window, probe={key: lo})
    if output:
        from gaitc.files.fileio import check_output

        check_output(output)
    if key in setup.base:
        raise InputError(f"--adjust {key_text} is also fixed by --set/--friction; drop one of them")
    with ProgressBar(f"tune {key_text}", points) as bar:
        result = tune(setup, key, key_text, dimension, (lo, hi), goal=goal, points=points, tolerance=tol,
                      jobs=jobs, progress=bar.advance)
    written = None
    if result.ok and output:
        written = _write_tuned(gait, output, result, setup, profile, gait_opts.rate, gait_opts.duration, prof)
    if as_json:
        click.echo(json.dumps(_to_json(result, written), indent=2, allow_nan=False))
    else:
        _print(result, prof, written)
    if not result.ok:
        raise SystemExit(int(ExitCode.VIOLATION))


def _fmt(result, value: float | None) -> str:
    from gaitc.analysis.grid import Axis

    if value is None:
        return "-"
    return Axis(result.key, result.dimension, (), result.label).format(value)


def _print(result, prof, written: str | None) -> None:
    import math

    from gaitc.cli.tables import print_table

    names = [j.name for j in prof.joints]
    rows = []
    for v, row in zip([r.params[result.label] for r in result.scan], result.scan, strict=True):
        margin = format_quantity(row.worst_margin, "%", style="compact")
        speed = "-" if not math.isfinite(row.speed) else f"{row.speed * 100:.2f} cm/s"
        joint = "-" if row.worst_joint is None else names[row.worst_joint]
        rows.append([_fmt(result, v), _describe_row(row), margin, joint, speed])
    print_table(f"tune {result.label} in [{_fmt(result, result.interval[0])}, {_fmt(result, result.interval[1])}]"
                f" ({result.goal}): scan", [result.label, "check", "worst margin", "worst joint", "speed"], rows)
    if not result.ok:
        closest = max(result.scan, key=lambda r: r.worst_margin if math.isfinite(r.worst_margin) else -math.inf)
        click.echo(f"gaitc: no value of {result.label} in [{_fmt(result, result.interval[0])}, "
                   f"{_fmt(result, result.interval[1])}] passes the check ({result.evaluations} values tried); "
                   f"the closest, {_fmt(result, closest.params[result.label])}, {_describe_row(closest)}", err=True)
        return
    row = result.row
    worst = names[row.worst_joint] if row.worst_joint is not None else "-"
    lines = [f"{result.label} = {_fmt(result, result.value)}: passes every check, worst torque margin "
             f"{format_quantity(row.worst_margin, '%', style='compact')} ({worst}), "
             f"speed {row.speed * 100:.2f} cm/s, E {row.energy_per_distance:.4g} J/m"]
    low, high = result.passes
    lines.append(f"passes from {_fmt(result, low)} to {_fmt(result, high)} "
                 f"(found to within {_fmt(result, result.tolerance)}):")
    if result.fails_below is not None:
        lines.append(f"  below: {_fmt(result, result.fails_below)} {_describe_row(result.below_row)}")
    else:
        lines.append("  below: the interval's lower end passes")
    if result.fails_above is not None:
        lines.append(f"  above: {_fmt(result, result.fails_above)} {_describe_row(result.above_row)}")
    else:
        lines.append("  above: the interval's upper end passes")
    if written:
        lines.append(f"wrote {written}")
    for line in lines:
        click.echo(line)


def _to_json(result, written: str | None) -> dict:
    def num(x):
        import math

        return None if x is None or not math.isfinite(x) else float(x)

    return {
        "ok": result.ok,
        "key": result.key,
        "goal": result.goal,
        "interval": list(result.interval),
        "value": num(result.value),
        "passes": list(result.passes) if result.passes else None,
        "fails_below": num(result.fails_below),
        "fails_above": num(result.fails_above),
        "tolerance": result.tolerance,
        "row": result.row.to_dict() if result.row else None,
        "scan": [r.to_dict() for r in result.scan],
        "evaluations": result.evaluations,
        "written": written,
    }


def _fit_ramps(gait_file, prof, overrides: dict[str, object]) -> None:
    """A --duration shorter than the file's ramps shrank them (``gaitc.gait.plan``); the tuned file, which
    holds that duration, then holds the shrunk ramp too, or it would not read back."""
    from gaitc.gait.plan import resolve

    plan = resolve(gait_file, prof, overrides={k: v for k, v in overrides.items() if k != "profile"})
    if plan.notes and not plan.is_sequence:
        overrides["motion.ramp"] = f"{plan.segments[0].motion.ramp:.9g} s"


def _write_tuned(gait: str, output: str, result, setup, profile: str | None, rate: float | None,
                 duration: float | None, prof) -> str:
    """Write the tuned gait file (comments kept where the edit allows), after checking that the
    file as written compiles and passes; returns the path."""
    from pathlib import Path

    from gaitc.analysis.evaluate import Setup, compile_point
    from gaitc.analysis.tune import tuned_document, value_text
    from gaitc.analysis.yamledit import rewrite
    from gaitc.check import run_checks
    from gaitc.errors import GaitcError
    from gaitc.files.fileio import write_atomic
    from gaitc.files.source import Mapping, load_yaml_text
    from gaitc.gait.plan import GaitFile, load_gait

    gait_file = load_gait(gait)
    overrides: dict[str, object] = dict(setup.base)
    overrides[result.key] = value_text(result.value, result.dimension)
    if profile:
        overrides["profile"] = profile
    if rate is not None:
        overrides["rate"] = format_quantity(rate, "Hz", digits=9)
    if duration is not None:
        overrides["motion.duration"] = format_quantity(duration, "s", digits=9)
        _fit_ramps(gait_file, prof, overrides)
    doc = tuned_document(gait_file, overrides)
    row = result.row
    header = (f"tuned by gaitc tune from {gait_file.path.name}: {result.label} = "
              f"{_fmt(result, result.value)} (goal {result.goal}; worst torque margin "
              f"{format_quantity(row.worst_margin, '%', style='compact')}, {setup.friction_model} friction, "
              f"profile {prof.name})")
    text = rewrite(gait_file.path.read_text(encoding="utf-8"), doc, header)
    try:
        tuned_doc = load_yaml_text(text, output)
        assert isinstance(tuned_doc, Mapping)  # the text was written from the gait's mapping
        tuned = GaitFile(tuned_doc, str(Path(output)), "")
        traj = compile_point(tuned, prof, Setup(output, prof, None, None, {}, setup.friction_model,
                                                setup.window), {})
        report = run_checks(traj, prof, None, friction_model=setup.friction_model, window=setup.window)
    except GaitcError as exc:
        raise GaitcError(f"internal: the tuned gait does not read back ({exc}); not written") from None
    if not report.ok:
        raise GaitcError(f"internal: the tuned gait as written fails the check ({len(report.errors)} "
                         "error(s)); not written")
    write_atomic(output, text.encode("utf-8"))
    return output

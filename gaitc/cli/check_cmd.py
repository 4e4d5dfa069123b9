"""``gaitc check``: servo limits, self-collision, line budget and estimated torques of a gait."""

from __future__ import annotations

import click

from gaitc.cli.common import (
    GaitOptions,
    check_target,
    estimator_options,
    gait_argument,
    gait_options,
    profile_option,
    value_sources,
)
from gaitc.cli.completion_cmd import targets


@click.command(name="check")
@gait_argument
@profile_option
@estimator_options
@click.option("--target", "-t", metavar="T", shell_complete=targets,
              help="Check for this target: a wire target makes the line budget an error.")
@gait_options
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object (docs/check.md) instead of tables.")
@click.option("--engine", type=click.Choice(["estimator", "mujoco"]), default="estimator", show_default=True,
              help="Where the joint torques come from: the built-in estimator, or the same trajectory "
              "simulated in MuJoCo on the same body (sim extra: pip install 'gaitc[sim]').")
@click.pass_context
def command(ctx: click.Context, gait: str, profile: str | None, friction_model: str, window: float,
            target: str | None, gait_opts: GaitOptions, as_json: bool, engine: str) -> None:
    """It checks every servo limit, self-collision, the serial line budget and the joint torques (from
    the built-in estimator, or with --engine mujoco from a MuJoCo run).

    Exit 0 when clean, 1 when a check fails (errors), 2 on bad input or a missing extra.
    """
    from dataclasses import replace

    from gaitc.check import run_checks
    from gaitc.errors import ExitCode

    tgt = None
    if target:
        from gaitc.targets import get_target

        tgt = get_target(target)
    traj, prof = gait_opts.load(gait, profile, window=window)
    if tgt is not None:
        check_target(tgt, traj, prof)  # a profile the target cannot drive: before the long check
    env = gait_opts.environment(traj)  # --friction on the gait's slope, else the gait's floor
    from gaitc.cli.progress import ProgressBar

    with ProgressBar(f"check {traj.provenance.gait or 'sequence'}") as bar:
        report = run_checks(traj, prof, env, friction_model=friction_model, window=window,
                            purpose="wire" if tgt is not None and tgt.kind == "wire" else "file", target=tgt,
                            engine=engine, progress=bar.tick)
    # where each setting came from (docs/check.md), for --json and the human title
    sources = value_sources(ctx, gait, gait_opts.overrides(friction=False))
    report = replace(report, settings={**report.settings, "sources": sources})
    if as_json:
        click.echo(report.to_json())
    else:
        from gaitc.cli.check_render import render_report
        from gaitc.cli.output import console

        render_report(report, console())
    if not report.ok:
        raise SystemExit(int(ExitCode.VIOLATION))

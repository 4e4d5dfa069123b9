"""``gaitc compile``: gait -> trajectory -> check -> target file (or stdout)."""

from __future__ import annotations

import sys
from typing import Literal

import click

from gaitc.cli.common import GaitOptions, check_target, estimator_options, gait_argument, gait_options, profile_option
from gaitc.cli.completion_cmd import targets


def _target_for(target: str | None, output: str | None):
    from pathlib import Path

    from gaitc.errors import InputError
    from gaitc.targets import TARGETS, get_target

    if target:
        return get_target(target)
    if output:
        suffix = Path(output).suffix.lower()
        matches = [t for _, t in TARGETS if t.suffix == suffix]
        if len(matches) == 1:
            return matches[0]
        if len(matches) > 1:
            raise InputError(f"several targets write {suffix} files ({', '.join(t.name for t in matches)}): "
                             f"choose one with --target")
    return get_target("json")


@click.command(name="compile")
@gait_argument
@profile_option
@click.option("--target", "-t", metavar="T", shell_complete=targets,
              help="Output target (gaitc list targets). Default: from the "
              "-o suffix, else json.")
@click.option("--output", "-o", metavar="FILE", help="Output file (written whole or not at all). Default: "
              "stdout for text targets.")
@gait_options
@estimator_options
@click.option("--force", is_flag=True, help="Write even if the check finds violations (angles are still "
              "clamped to each servo's range).")
def command(gait: str, profile: str | None, target: str | None, output: str | None, gait_opts: GaitOptions,
            friction_model: Literal["stick", "chapter"], window: float, force: bool) -> None:
    """The sequence is checked first; a violation stops the compile (exit 1) unless --force."""
    from gaitc.check import run_checks
    from gaitc.cli.check_render import render_findings
    from gaitc.cli.output import warn
    from gaitc.errors import ExitCode
    from gaitc.files.fileio import check_output, write_atomic

    tgt = _target_for(target, output)
    traj, prof = gait_opts.load(gait, profile, window=window)
    if output:
        check_output(output)  # before the check's work: a missing folder, an input as the output
    check_target(tgt, traj, prof)  # a profile the target cannot drive: before the long check
    from gaitc.cli.progress import ProgressBar

    with ProgressBar(f"check {traj.provenance.gait or 'sequence'}") as bar:
        report = run_checks(traj, prof, gait_opts.environment(traj), friction_model=friction_model,
                            window=window, purpose="wire" if tgt.kind == "wire" else "file", target=tgt.name,
                            progress=bar.tick)
    if not report.ok:
        render_findings(report)
        if not force:
            click.echo(f"gaitc: not written: the check found {len(report.errors)} violation(s); "
                       "fix the gait or pass --force", err=True)
            raise SystemExit(int(ExitCode.VIOLATION))
        warn(f"--force: writing a sequence that FAILS the check ({len(report.errors)} violation(s)); "
             "angles are clamped to each servo's range")
        from gaitc.targets.calibration import clamp_to_range

        traj = clamp_to_range(traj, prof)
    # a streamed target's text goes to the file block by block, never whole in memory
    data = tgt.output(traj, prof, report.summary())
    if output:
        size = write_atomic(output, data)
        click.echo(f"wrote {output}: {tgt.name}, {traj.samples} samples x {len(traj.joints)} joints at "
                   f"{traj.rate:g} Hz ({size:,} bytes)", err=True)
    elif sys.stdout.isatty() and tgt.unit not in ("rad",) and tgt.kind == "wire" and tgt.name != "ssc32":
        from gaitc.errors import InputError

        raise InputError(f"{tgt.name} output is binary: write it to a file with -o")
    else:
        for chunk in [data] if isinstance(data, bytes) else data:
            sys.stdout.buffer.write(chunk)
        sys.stdout.flush()

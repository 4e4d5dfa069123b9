"""``gaitc plot``: joint angles, torques and body shapes of a gait as a figure, or a GIF of it moving."""

from __future__ import annotations

import click

from gaitc.cli.common import GaitOptions, estimator_options, gait_argument, gait_options, profile_option


def _what(text: str) -> tuple[str, ...]:
    from gaitc.errors import InputError, did_you_mean
    from gaitc.plot import KINDS

    kinds = tuple(k.strip() for k in text.split(",") if k.strip())
    for kind in kinds:
        if kind not in KINDS:
            raise InputError(f"--what {kind!r} is not a plot{did_you_mean(kind, KINDS)}; choose from "
                             f"{', '.join(KINDS)}")
    if not kinds:
        raise InputError(f"--what needs at least one of {', '.join(KINDS)}")
    return tuple(dict.fromkeys(kinds))


def _times(text: str | None, count: int, duration: float) -> list[float]:
    """The snapshot times: ``--at`` (s, with units), else ``count`` evenly spread over the gait."""
    from gaitc.errors import InputError
    from gaitc.files.units import parse_quantity

    if not text:
        if count < 1:
            raise InputError(f"--snapshots must be at least 1, got {count}")
        return [duration * k / max(count - 1, 1) for k in range(count)] if count > 1 else [0.0]
    out = []
    for part in text.split(","):
        if not part.strip():
            raise InputError(f"--at {text!r}: an empty time in the list")
        t = parse_quantity(part.strip(), "time")
        if not 0 <= t <= duration + 1e-9:
            raise InputError(f"--at {part.strip()}: the gait runs from 0 s to {duration:g} s")
        out.append(min(t, duration))
    return out


def _size(text: str | None) -> tuple[float, float] | None:
    from gaitc.errors import InputError

    if not text:
        return None
    w, sep, h = text.lower().partition("x")
    try:
        size = (float(w), float(h))
    except ValueError:
        size = None
    if not sep or size is None or not (0.5 <= size[0] <= 100 and 0.5 <= size[1] <= 100):
        raise InputError(f"--size expects WIDTHxHEIGHT in inches (e.g. 10x8), got {text!r}")
    return size


@click.command(name="plot")
@gait_argument
@click.option("--output", "-o", required=True, metavar="FIG",
              help="Figure file: .png, .svg or .pdf; .gif draws the body moving (--animate).")
@click.option("--what", "what_text", default="angles,torques,shape", show_default=True, metavar="LIST",
              help="Comma-separated plots: angles (with each servo's range), torques (with the limit), "
                   "shape (body snapshots).")
@click.option("--at", "at_text", metavar="T1,T2,...", help="Snapshot times for the shape plot, e.g. 0s,1.5s,3s.")
@click.option("--snapshots", type=click.IntRange(1, 100), default=4, show_default=True, metavar="N",
              help="Number of evenly spread snapshots when --at is not given.")
@click.option("--animate", is_flag=True, help="Write a GIF of the body moving (with -o FIG.gif).")
@click.option("--fps", type=click.FloatRange(1, 50), default=15.0, show_default=True,
              help="Animation frames per second of gait time.")
@click.option("--max-frames", type=click.IntRange(2, 2000), default=240, show_default=True,
              help="Most frames in an animation (longer gaits are played with fewer frames per second).")
@profile_option
@estimator_options
@gait_options
@click.option("--size", "size_text", metavar="WxH", help="Figure size in inches (default: from the content).")
@click.option("--dpi", type=click.FloatRange(20, 600), default=None, help="Pixels per inch (default 100; GIF 80).")
def command(gait: str, output: str, what_text: str, at_text: str | None, snapshots: int, animate: bool,
            fps: float, max_frames: int, profile: str | None, friction_model: str, window: float,
            gait_opts: GaitOptions, size_text: str | None, dpi: float | None) -> None:
    """The joint angles are drawn with each servo's range, the estimated torques with the limit, the
    body's shape at chosen times; with --animate -o FIG.gif, the body moving.

    matplotlib is an optional extra: pip install 'gaitc[plot]'.
    """
    from pathlib import Path

    from gaitc.errors import InputError
    from gaitc.files.fileio import check_output
    from gaitc.plot import require_matplotlib

    require_matplotlib()
    suffix = Path(output).suffix.lower()
    if suffix == ".gif":
        animate = True
    elif animate:
        raise InputError(f"--animate writes a GIF: give -o FILE.gif, not {output!r}")
    elif suffix not in (".png", ".svg", ".pdf"):
        raise InputError(f"-o {output}: the figure is written as .png, .svg or .pdf (or .gif with --animate)")
    what = _what(what_text)
    size = _size(size_text)
    traj, prof = gait_opts.load(gait, profile, window=window)
    check_output(output)
    from gaitc.cli.progress import ProgressBar

    with ProgressBar(f"plot {traj.provenance.gait or 'sequence'}") as bar:
        _plot(bar, traj, prof, output, what, at_text, snapshots, animate, fps, max_frames, gait_opts,
              friction_model, window, size, dpi)


def _plot(bar, traj, prof, output: str, what: tuple[str, ...], at_text: str | None, snapshots: int, animate: bool,
          fps: float, max_frames: int, gait_opts: GaitOptions, friction_model: str, window: float,
          size: tuple[float, float] | None, dpi: float | None) -> None:
    """The plot's work in stages, each moving the bar on: the estimate, then the GIF's frames one by
    one, or the figure and its file."""
    from gaitc.errors import InputError

    est, sustained = _estimate(traj, prof, gait_opts, friction_model, window,
                               needed=animate or "torques" in what or "shape" in what)
    bar.tick(1, 3)
    world = est.world if est is not None else None
    title = f"{traj.provenance.gait} on {prof.name}"
    if animate:
        from gaitc.plot.animate import animate as make_gif

        frames = make_gif(traj, prof, output, fps=fps, max_frames=max_frames, size=size,
                          dpi=dpi or 80.0, title=title, world=world,
                          progress=lambda done, total: bar.tick(1 + done, 1 + total))
        click.echo(f"wrote {output}: {frames} frames")
        return
    if "torques" in what and est is None:
        raise InputError("the torque estimate is not available for this input")
    import numpy as np

    from gaitc.plot import save_figure
    from gaitc.plot.body import body_poses
    from gaitc.plot.figures import PlotData, make_figure

    poses = None
    if "shape" in what:
        times = _times(at_text, snapshots, traj.duration)
        idx = np.clip(np.round(np.asarray(times) * traj.rate).astype(int), 0, traj.samples - 1)
        poses = body_poses(traj, prof, idx, world=world)
    env_text = ""
    if est is not None and est.environment is not None:
        env_text = f", floor mu={est.environment.friction:g} ({friction_model} friction)"
    data = PlotData(traj, prof, None if est is None else np.asarray(est.torque), sustained, poses,
                    title + env_text, window)
    fig = make_figure(data, what, size)
    bar.tick(2, 3)
    save_figure(fig, output, dpi or 100.0)
    bar.tick(3, 3)
    w, h = fig.get_size_inches() * (dpi or 100.0)
    click.echo(f"wrote {output} ({', '.join(what)}; {round(w)}x{round(h)} px)")


def _estimate(traj, prof, gait_opts: GaitOptions, model: str, window: float, needed: bool):
    """(TorqueEstimate or None, sustained torque (T, J) or None) on the gait's floor (or --friction)."""
    if not needed:
        return None, None
    from gaitc.check import resolve_environment
    from gaitc.dynamics import estimate

    env = gait_opts.environment(traj) or resolve_environment(traj)[0]
    est = estimate(traj, prof, env, friction_model=model, window=window)
    return est, est.sustained_torque

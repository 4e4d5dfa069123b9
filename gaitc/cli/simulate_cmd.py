"""``gaitc simulate``: run a gait in the MuJoCo physics engine and report what the robot did."""

from __future__ import annotations

import math

import click

from gaitc.cli.common import GaitOptions, Quantity, gait_argument, gait_options, profile_option, window_option
from gaitc.files.limits import SLOPE


def _pair(text: str | None, count: int, name: str) -> tuple[float, ...] | None:
    from gaitc.errors import InputError

    if text is None:
        return None
    parts = text.replace(",", " ").split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != count:
        raise InputError(f"--{name} expects {count} numbers separated by spaces, got {text!r}")
    return values


@click.command(name="simulate")
@gait_argument
@profile_option
@gait_options
@click.option("--export-mjcf", "export", metavar="FILE", help="Write the MJCF model of the scene (profile, "
              "floor, bars, slope; keyframe 'start' = the rest pose the run starts from).")
@click.option("--export-only", is_flag=True, help="With --export-mjcf: write the model and do not run.")
@click.option("--obstacle-height", "heights", type=Quantity("length", minimum=0.0), multiple=True, metavar="H",
              help="Put a bar of height H across the path (repeatable; the chapter's Fig. 13 bar is "
              "8cm).")
@click.option("--obstacle-distance", "distances", type=Quantity("length", minimum=0.0), multiple=True, metavar="D",
              help="Gap between the body's initial footprint and each bar's near face (default 3cm).")
@click.option("--obstacle-width", type=Quantity("length", positive=True), metavar="W",
              help="Bar thickness along the path (default: equal to its height, a square bar).")
@click.option("--toward", type=click.Choice(["auto", "forward", "backward", "left", "right"]), default="auto",
              show_default=True, help="Side the bars and the uphill face; auto: where a short flat pre-run "
              "of the gait moves the body.")
@click.option("--slope", type=Quantity("angle", **SLOPE), metavar="A", help="Floor incline, uphill toward --toward "
              "(default: the gait's environment.slope, else 0).")
@click.option("--timestep", type=Quantity("time", positive=True), default="1ms", show_default=True,
              help="Physics time step.")
@click.option("--integrator", type=click.Choice(["implicitfast", "implicit", "Euler", "RK4"]),
              default="implicitfast", show_default=True)
@click.option("--solver", type=click.Choice(["Newton", "CG", "PGS"]), default="Newton", show_default=True)
@click.option("--iterations", type=click.IntRange(1, 100_000), default=100, show_default=True,
              help="Constraint solver iterations.")
@click.option("--cone", type=click.Choice(["elliptic", "pyramidal"]), default="elliptic", show_default=True,
              help="Friction cone.")
@click.option("--condim", type=click.Choice(["1", "3", "4", "6"]), default="3", show_default=True,
              help="Contact dimensionality (3: sliding friction; 4: + torsional; 6: + rolling).")
@click.option("--solref", metavar="'TC DAMP'", help="Contact softness: time constant s and damping ratio "
              "(default '0.005 1').")
@click.option("--solimp", metavar="'D0 DW W'", help="Contact impedance (default '0.9 0.95 0.001').")
@click.option("--kp", type=Quantity("number", positive=True), metavar="N_M_PER_RAD",
              help="Servo stiffness for every joint (default: stall_torque / stall_deflection per joint, "
              "from the profile).")
@click.option("--stall-deflection", type=Quantity("angle", positive=True), metavar="A",
              help="The servos' yield at stall for every joint instead of the profile's servo.stall_deflection "
              "(kp = stall torque / A).")
@click.option("--kv", type=Quantity("number", positive=True), metavar="N_M_S_PER_RAD",
              help="Servo damping for every joint (default: the profile's servo.damping per joint, else critical "
              "for the lighter side of the body).")
@click.option("--armature", type=Quantity("number", minimum=0.0), default=1e-4, show_default=True, metavar="KG_M2",
              help="Reflected rotor inertia per joint.")
@click.option("--settle", type=Quantity("time", minimum=0.0, maximum=60.0), default="1s", show_default=True,
              help="Time holding the first pose so the body comes to rest before the gait starts.")
@click.option("--interpolation", type=click.Choice(["linear", "hold"]), default="linear", show_default=True,
              help="Servo targets between samples: linear, or held until the next frame (as a controller).")
@window_option
@click.option("--tracking-tolerance", type=Quantity("angle", positive=True, maximum=math.pi), default="10deg",
              show_default=True,
              help="Tracking error that counts as lost tracking when it lasts 0.1 s or more.")
@click.option("--no-estimate", is_flag=True, help="Do not run the built-in estimator for the ratio column.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--plot", metavar="FIG", help="Write a figure of the path and the torques (plot extra).")
def command(gait: str, profile: str | None, gait_opts: GaitOptions, export: str | None, export_only: bool,
            heights: tuple[float, ...], distances: tuple[float, ...], obstacle_width: float | None, toward: str,
            slope: float | None,
            timestep: float, integrator: str, solver: str, iterations: int, cone: str,
            condim: str, solref: str | None, solimp: str | None, kp: float | None,
            stall_deflection: float | None, kv: float | None,
            armature: float, settle: float, interpolation: str, window: float, tracking_tolerance: float,
            no_estimate: bool, as_json: bool, plot: str | None) -> None:
    """The robot is the gait's own (or --profile). Reports the distance and direction moved (forward =
    the head direction of the initial pose, lateral = to its left), heading change, each bar crossed or
    not, per-joint peak and RMS torque next to the built-in estimate, saturation, tracking,
    self-contact and energy per distance. The exit code is 0 whenever the simulation ran; the
    findings are in the report.
    """
    from gaitc.errors import InputError
    from gaitc.sim import require_mujoco
    from gaitc.sim.mjcf import Bar, SimSettings

    if not window >= 0:  # the estimator's rule, also when --no-estimate leaves it out
        raise InputError(f"the torque window must be a duration >= 0 s, not {window!r}")
    if export_only and not export:
        raise InputError("--export-only needs --export-mjcf FILE")
    if distances and len(distances) not in (1, len(heights)):
        raise InputError(f"give one --obstacle-distance, or one per --obstacle-height ({len(heights)})")
    require_mujoco()
    traj, prof = gait_opts.load(gait, profile, window=window)
    from gaitc.files.fileio import check_output

    for path in (export, plot):
        if path:
            check_output(path)
    defaults = SimSettings()
    settings = SimSettings(
        timestep=timestep, integrator=integrator, solver=solver, iterations=iterations, cone=cone,
        condim=int(condim), friction=gait_opts.friction, kp=kp, stall_deflection=stall_deflection, kv=kv,
        armature=armature, settle=settle,
        interpolation=interpolation, slope=slope,
        solref=(ref[0], ref[1]) if (ref := _pair(solref, 2, "solref")) else defaults.solref,
        solimp=(imp[0], imp[1], imp[2]) if (imp := _pair(solimp, 3, "solimp")) else defaults.solimp,
    )
    gaps = distances if len(distances) == len(heights) else (distances or (0.03,)) * len(heights)
    bars = tuple(Bar(h, d, width=obstacle_width) for h, d in zip(heights, gaps, strict=True))
    _simulate(traj, prof, settings, bars, toward, export, export_only, (window, tracking_tolerance),
              not no_estimate, as_json, plot)


def _simulate(traj, prof, settings, bars, toward, export, export_only, limits, estimate, as_json,
              plot) -> None:
    from gaitc.cli import sim_render as report
    from gaitc.cli.progress import ProgressBar
    from gaitc.files.fileio import write_atomic
    from gaitc.sim.run import prepare, run

    with ProgressBar("simulating") as bar:
        prep = prepare(traj, prof, settings, bars=bars, toward=toward, progress=bar.tick)
        if export:
            write_atomic(export, prep.mjcf.encode())
        if export_only:
            from gaitc.cli.output import printable

            click.echo(f"wrote {export}: MJCF model of {printable(prof.name)} ({len(prof.links)} links, "
                       f"{len(bars)} bars)", err=as_json)
            return
        result = run(prep, window=limits[0], tracking_tolerance=limits[1], estimate=estimate, progress=bar.tick)
    if plot:
        report.plot(result, plot)
    if as_json:
        click.echo(report.to_json(result))
    else:
        report.render(result)
        if export:
            print(f"wrote the MJCF model to {export}")
        if plot:
            print(f"wrote the figure to {plot}")

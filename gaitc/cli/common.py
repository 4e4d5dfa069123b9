"""What several commands share: the GAIT|SEQUENCE argument, unit-aware options, loading input.

A command-line value is held to the same rules as a file value and its errors name the option:
``Quantity`` options check units and limits (``gaitc.limits``, the table the gait schema reads too)
and report ``--rate: ...``; values that become gait keys (``--set``, ``--rate``, ``--duration``,
``--friction``) travel as ``Given`` values carrying ``Location("--set amplitude")`` & co, so that
every later error about them (unknown key, range, sample count) names the option, never a file
the user did not write.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from gaitc import limits
from gaitc.errors import InputError, Location


def option_name(param: click.Parameter | None, fallback: str = "option") -> str:
    """The long name of an option (``--rate``), as errors about its value name it."""
    if param is None:
        return fallback
    opts = list(getattr(param, "opts", ())) or [param.name or fallback]
    return next((o for o in opts if o.startswith("--")), opts[0])


class Quantity(click.ParamType):
    """A command-line value with units (``50Hz``, ``20ms``, ``40deg``); bare numbers are SI.

    ``minimum``/``maximum``/``positive`` are checked as for a file value (``gaitc.limits``); an
    error is ``--OPTION: what is wrong`` (exit 2).
    """

    def __init__(self, dimension: str, *, minimum: float | None = None, maximum: float | None = None,
                 positive: bool = False) -> None:
        self.dimension = dimension
        self.name = dimension
        self.limits = {"minimum": minimum, "maximum": maximum, "positive": positive}

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        from gaitc.reader import limit_problem
        from gaitc.units import parse_quantity

        where = Location(option_name(param, self.name))
        number = parse_quantity(value, self.dimension, where)
        problem = limit_problem(number, value, self.dimension, **self.limits)  # type: ignore[arg-type]
        if problem:
            raise InputError(problem, where)
        return number


def gait_argument(func: Callable) -> Callable:
    return click.argument("gait", metavar="GAIT|SEQUENCE")(func)


def profile_option(func: Callable) -> Callable:
    return click.option("--profile", "-p", metavar="P",
                        help="Robot profile: a file or a built-in name (default: the gait's own, else "
                             "chen2007-spatial; for a compiled sequence, the robot it records).")(func)


def rate_option(func: Callable) -> Callable:
    return click.option("--rate", type=Quantity("frequency", **limits.RATE), metavar="HZ",
                        help="Sample rate (default: the gait's, else the profile's controller rate).")(func)


def duration_option(func: Callable) -> Callable:
    return click.option("--duration", type=Quantity("time", **limits.DURATION), metavar="S",
                        help="Override the gait's motion.duration.")(func)


def set_option(func: Callable) -> Callable:
    return click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                        help="Override a gait key, e.g. --set amplitude=40deg --set motion.speed=5cm/s.")(func)


def parse_overrides(pairs: tuple[str, ...] | list[str]) -> dict[str, object]:
    """``KEY=VALUE`` pairs into ``{KEY: Given(value, Location("--set KEY"))}``; each value is read
    as YAML (``0.3``, ``40deg``, ``{pitch: 20deg}``) by the same safe, bounded loader as a file."""
    from gaitc.reader import Given
    from gaitc.source import load_yaml_text

    out: dict[str, object] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"expects KEY=VALUE, got {pair!r}", Location("--set"))
        name = f"--set {key}"
        parsed = load_yaml_text(value, name) if value.strip() else value
        out[key] = Given(parsed, Location(name))
    return out


def plain(overrides: dict[str, object]) -> dict[str, object]:
    """The values of ``parse_overrides`` without their locations."""
    from gaitc.reader import Given

    return {k: v.value if isinstance(v, Given) else v for k, v in overrides.items()}


def load_input(
    spec: str,
    profile: str | None = None,
    rate: float | None = None,
    duration: float | None = None,
    overrides: dict[str, object] | None = None,
    *,
    window: float | None = None,
):
    """(Trajectory, Profile) for a gait (name or YAML path) or a compiled sequence (.json/.csv).

    ``rate`` and ``duration`` are the options' values (errors about them name ``--rate`` and
    ``--duration``); ``overrides`` those of ``parse_overrides``; ``window`` the ``--window`` to
    check against the gait's length.
    """
    from gaitc.reader import given
    from gaitc.sequence_io import is_sequence_file

    if is_sequence_file(spec):
        if duration is not None:
            raise InputError(f"applies to gait files, not to compiled sequences ({spec})", Location("--duration"))
        for value in (overrides or {}).values():
            where = getattr(value, "where", Location("--set"))
            raise InputError(f"applies to gait files, not to compiled sequences ({spec})", where)
        traj, prof = _load_sequence(spec, profile, rate)
    else:
        from gaitc.compiler import compile_gait

        traj, prof = compile_gait(spec, profile, rate=None if rate is None else given(rate, "--rate"),
                                  duration=None if duration is None else given(duration, "--duration"),
                                  overrides=overrides)
    check_window(window, traj.duration)
    return traj, prof


def _load_sequence(spec: str, profile_spec: str | None, rate: float | None):
    """A compiled sequence and its robot: ``--profile`` when given (a warning when it is not the robot
    the sequence records; the trajectory's ``meta["profile_mismatch"]`` says what differs, for
    ``stream`` to refuse), else the robot it embeds (or, for an old JSON, the built-in it names)."""
    from gaitc.cli.output import printable
    from gaitc.profile import load_profile
    from gaitc.sequence_io import open_sequence

    explicit = load_profile(profile_spec) if profile_spec is not None else None
    loaded = open_sequence(spec, explicit, profile_spec)
    traj = loaded.trajectory
    for note in loaded.notes:
        click.echo(f"gaitc: warning: {printable(note)}", err=True)
    if loaded.mismatch:
        traj.meta["profile_mismatch"] = loaded.mismatch
        click.echo(f"gaitc: warning: {printable(loaded.mismatch)}; using --profile {printable(profile_spec)}", err=True)
    if rate is not None and abs(rate - traj.rate) > 1e-9 * rate:
        raise InputError(f"the sequence is sampled at {traj.rate:g} Hz; --rate {rate:g} would need resampling")
    return traj, loaded.profile


def friction_option(func: Callable) -> Callable:
    return click.option("--friction", type=Quantity("number", **limits.FRICTION), metavar="MU",
                        help="Floor friction coefficient (default: the gait's environment.friction, "
                             "else 0.3).")(func)


def window_option(func: Callable) -> Callable:
    """--window: the torque averaging window of the sustained peak (check, plot, simulate, ...)."""
    return click.option("--window", type=Quantity("time", **limits.WINDOW), default="20ms", show_default=True,
                        metavar="S", help="Averaging window of the sustained torque peak, the value compared "
                        "with the limit (0: unsmoothed; at most 1 s and shorter than the gait).")(func)


def check_window(window: float | None, duration: float) -> None:
    """A torque window must be shorter than the gait it averages (its bound is ``limits.WINDOW``)."""
    if window is not None and window > 0 and not window < duration:
        raise InputError(f"the torque window ({window:g} s) must be shorter than the gait ({duration:g} s)",
                         Location("--window"))


def check_target(target, traj, profile) -> None:
    """Refuse a target the profile cannot drive (a bus-servo target on a profile without
    ``servo.ticks``, an R/C target without ``servo.pulse`` ...) before any long work: the target
    renders the first two frames, clamped to the servos' ranges, and its own error is raised."""
    from gaitc.calibration import clamp_angles
    from gaitc.trajectory import Trajectory

    head = slice(0, min(traj.samples, 2))
    probe = Trajectory(traj.time[head], clamp_angles(traj.angles[head], profile), traj.joints, traj.rate,
                       traj.provenance, None if traj.s is None else traj.s[head], dict(traj.meta))
    target.render(probe, profile)


def friction_model_option(func: Callable) -> Callable:
    return click.option("--friction-model", type=click.Choice(["stick", "chapter"]), default="stick",
                        show_default=True,
                        help="stick: supports grip up to mu N, the body's travel follows; chapter: eq. 30 "
                             "at every support, the body sliding along its own curve.")(func)


def estimator_options(func: Callable) -> Callable:
    """--friction-model and --window: how the torque estimator runs (the same for every command)."""
    return friction_model_option(window_option(func))

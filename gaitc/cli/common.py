"""What several commands share: the GAIT|SEQUENCE argument, unit-aware options, loading input."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from gaitc.errors import InputError


class Quantity(click.ParamType):
    """A command-line value with units (``50Hz``, ``20ms``, ``40deg``); bare numbers are SI."""

    def __init__(self, dimension: str) -> None:
        self.dimension = dimension
        self.name = dimension

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float):
            return value
        from gaitc.units import parse_quantity

        try:
            return parse_quantity(value, self.dimension)
        except InputError as exc:
            self.fail(exc.message, param, ctx)


def gait_argument(func: Callable) -> Callable:
    return click.argument("gait", metavar="GAIT|SEQUENCE")(func)


def profile_option(func: Callable) -> Callable:
    return click.option("--profile", "-p", metavar="P",
                        help="Robot profile: a file or a built-in name (default: the gait's own, else "
                             "chen2007-spatial; for a compiled sequence, the robot it records).")(func)


def rate_option(func: Callable) -> Callable:
    return click.option("--rate", type=Quantity("frequency"), metavar="HZ",
                        help="Sample rate (default: the gait's, else the profile's controller rate).")(func)


def duration_option(func: Callable) -> Callable:
    return click.option("--duration", type=Quantity("time"), metavar="S",
                        help="Override the gait's motion.duration.")(func)


def set_option(func: Callable) -> Callable:
    return click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                        help="Override a gait key, e.g. --set amplitude=40deg --set motion.speed=5cm/s.")(func)


def parse_overrides(pairs: tuple[str, ...] | list[str]) -> dict[str, object]:
    """``KEY=VALUE`` pairs into a dict; values are read as YAML scalars (``0.3``, ``40deg``)."""
    import yaml

    out: dict[str, object] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise InputError(f"--set expects KEY=VALUE, got {pair!r}")
        try:
            out[key.strip()] = yaml.safe_load(value) if value.strip() else value
        except yaml.YAMLError:
            out[key.strip()] = value
    return out


def load_input(
    spec: str,
    profile: str | None = None,
    rate: float | None = None,
    duration: float | None = None,
    overrides: dict[str, object] | None = None,
):
    """(Trajectory, Profile) for a gait (name or YAML path) or a compiled sequence (.json/.csv)."""
    from gaitc.sequence_io import is_sequence_file

    if is_sequence_file(spec):
        if duration is not None or overrides:
            raise InputError("--duration and --set apply to gait files, not to compiled sequences")
        return _load_sequence(spec, profile, rate)
    from gaitc.compiler import compile_gait

    return compile_gait(spec, profile, rate=rate, duration=duration, overrides=overrides)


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
    return click.option("--friction", type=Quantity("number"), metavar="MU",
                        help="Floor friction coefficient (default: the gait's environment.friction, "
                             "else 0.3).")(func)


def window_option(func: Callable) -> Callable:
    """--window: the torque averaging window of the sustained peak (check, plot, simulate, ...)."""
    return click.option("--window", type=Quantity("time"), default="20ms", show_default=True, metavar="S",
                        help="Averaging window of the sustained torque peak, the value compared with the "
                             "limit (0: unsmoothed).")(func)


def friction_model_option(func: Callable) -> Callable:
    return click.option("--friction-model", type=click.Choice(["stick", "chapter"]), default="stick",
                        show_default=True,
                        help="stick: supports grip up to mu N, the body's travel follows; chapter: eq. 30 "
                             "at every support, the body sliding along its own curve.")(func)


def estimator_options(func: Callable) -> Callable:
    """--friction-model and --window: how the torque estimator runs (the same for every command)."""
    return friction_model_option(window_option(func))

"""What several commands share: the GAIT|SEQUENCE argument, unit-aware options, loading input.

``GAITC_PROFILE`` and ``GAITC_PORT`` give ``--profile`` and ``--port`` their defaults (``ENVIRONMENT``;
the command line wins, and the robot a JSON sequence records wins over GAITC_PROFILE); a bad value is
an error naming the variable. ``value_sources`` says where each setting came from.

A command-line value is held to the same rules as a file value and its errors name the option:
``Quantity`` options check units and limits (``gaitc.files.limits``, the table the gait schema reads too)
and report ``--rate: ...``; values that become gait keys (``--set``, ``--rate``, ``--duration``,
``--friction``) travel as ``Given`` values carrying ``Location("--set amplitude")`` & co, so that
every later error about them (unknown key, range, sample count) names the option, never a file
the user did not write.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import click

from gaitc._record import record
from gaitc.errors import InputError, Location
from gaitc.files import limits


def option_name(param: click.Parameter | None, fallback: str = "option") -> str:
    """The long name of an option (``--rate``), as errors about its value name it."""
    if param is None:
        return fallback
    opts = list(getattr(param, "opts", ())) or [param.name or fallback]
    return next((o for o in opts if o.startswith("--")), opts[0])


class Quantity(click.ParamType):
    """A command-line value with units (``50Hz``, ``20ms``, ``40deg``); bare numbers are SI.

    ``minimum``/``maximum``/``positive`` are checked as for a file value (``gaitc.files.limits``); an
    error is ``--OPTION: what is wrong`` (exit 2).
    """

    def __init__(self, dimension: str, *, minimum: float | None = None, maximum: float | None = None,
                 positive: bool = False) -> None:
        self.dimension = dimension
        self.name = dimension
        self.minimum, self.maximum, self.positive = minimum, maximum, positive

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        from gaitc.files.reader import limit_problem
        from gaitc.files.units import parse_quantity

        where = Location(option_name(param, self.name))
        number = parse_quantity(value, self.dimension, where)
        problem = limit_problem(number, value, self.dimension, minimum=self.minimum, maximum=self.maximum,
                                positive=self.positive)
        if problem:
            raise InputError(problem, where)
        return number


class Names(click.Choice):
    """A choice among names listed when a value is checked or help is shown (a registry's), not
    when the command is defined: a target added to the registry is offered without editing the command."""

    def __init__(self, names: Callable[[], Sequence[str]]) -> None:
        self._names = names
        super().__init__(())

    @property
    def choices(self) -> tuple[str, ...]:
        return tuple(self._names())

    @choices.setter
    def choices(self, value: tuple[str, ...]) -> None:  # click's __init__ sets it: the names stay live
        pass


class ListingOption(click.Option):
    """An option whose help names a list looked up when the help is shown: ``{}`` in its help
    becomes ``listing()``'s names, comma-separated (``--protocol``: the registry's wire protocols)."""

    def __init__(self, *args: Any, listing: Callable[[], Sequence[str]], **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.listing = listing

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        record = super().get_help_record(ctx)
        if record is None:
            return None
        spec, text = record
        return spec, text.replace("{}", ", ".join(self.listing()))


def gait_argument(func: Callable) -> Callable:
    from gaitc.cli.completion_cmd import gaits

    return click.argument("gait", metavar="GAIT|SEQUENCE", shell_complete=gaits)(func)


def profile_option(func: Callable) -> Callable:
    from gaitc.cli.completion_cmd import profiles

    return click.option("--profile", "-p", metavar="P", envvar=ENVIRONMENT["profile"], callback=environment_default,
                        shell_complete=profiles,
                        help="Robot profile: a file or a built-in name (default: $GAITC_PROFILE, else the "
                             "gait's own, else chen2007-spatial; for a compiled sequence, the robot it "
                             "records).")(func)


# option -> the environment variable that gives its default; the command line wins over it
ENVIRONMENT = {"profile": "GAITC_PROFILE", "port": "GAITC_PORT"}


def environment_default(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    """Callback of an option with an environment default (``ENVIRONMENT``): a value taken from the
    variable is checked here, and a bad one is an error naming the variable (exit 2)."""
    from click.core import ParameterSource

    if value is None or param.name is None or ctx.get_parameter_source(param.name) != ParameterSource.ENVIRONMENT:
        return value
    variable = ENVIRONMENT.get(param.name, param.name)
    where = Location(variable)
    from gaitc.cli.output import printable

    if printable(value) != value or not value.strip():
        raise InputError(f"{printable(value)!r} is not a {param.name} (a control character or only spaces)", where)
    if param.name == "profile":
        from gaitc.files import builtin

        try:
            builtin.resolve_name(value, "profiles")
        except InputError as exc:
            raise InputError(f"{exc.message} (unset {variable} or give --profile)", where) from None
    elif param.name == "port":
        _check_port_url(value, where)
    return value


def _check_port_url(value: str, where: Location) -> None:
    """A pyserial URL (``scheme://...``) must name a scheme pyserial has; a device path is opened later."""
    import importlib.util

    scheme, sep, _ = value.partition("://")
    if not sep:
        return
    known = ("loop", "socket", "spy", "rfc2217", "hwgrep", "alt", "cp2110")
    if scheme not in known or importlib.util.find_spec(f"serial.urlhandler.protocol_{scheme}") is None:
        from gaitc.errors import did_you_mean

        raise InputError(f"unknown port URL scheme {scheme + '://'!r}{did_you_mean(scheme, known)}; pyserial "
                         f"knows {', '.join(k + '://' for k in known)}", where)


def records_its_robot(spec: str) -> bool:
    """A compiled JSON sequence names or embeds its robot; a CSV does not."""
    from gaitc.files.builtin import path_suffix

    return path_suffix(spec).lower() == ".json"


def from_environment(name: str) -> bool:
    """Whether the running command's option ``name`` took its value from its environment variable."""
    from click.core import ParameterSource

    ctx = click.get_current_context(silent=True)
    return ctx is not None and name in ctx.params and ctx.get_parameter_source(name) == ParameterSource.ENVIRONMENT


def value_sources(ctx: click.Context, spec: str, overrides: dict[str, object] | None = None) -> dict[str, str]:
    """Where each of the command's settings came from: ``option``, ``environment``, ``gait file``,
    ``sequence file``, ``profile`` (the controller's rate) or ``default`` (``check --json``'s
    ``settings.sources``)."""
    from click.core import ParameterSource

    from gaitc.files.builtin import is_sequence_file

    sequence = is_sequence_file(spec)
    doc: Mapping = {}
    if not sequence:
        from gaitc.gait.plan import load_gait

        doc = load_gait(spec).doc
    motion = doc.get("motion")
    motion = motion if isinstance(motion, Mapping) else {}
    environment = doc.get("environment")
    environment = environment if isinstance(environment, Mapping) else {}
    set_keys = set(overrides or ())
    fallback = {  # when no option gives the value
        "profile": "sequence file" if sequence else "gait file" if "profile" in doc else "default",
        "rate": "sequence file" if sequence else "gait file" if "rate" in doc else "profile",
        "duration": "sequence file" if sequence else "gait file" if "duration" in motion or "sequence" in doc
        else "default",
        "friction": "gait file" if "friction" in environment else "default",
    }
    given = {"rate": "rate", "duration": "motion.duration", "friction": "friction"}  # their --set keys
    out = {}
    for name in ctx.params:
        if name in ("gait", "overrides", "as_json"):
            continue
        source = ctx.get_parameter_source(name)
        if source == ParameterSource.COMMANDLINE or (name in given and {given[name], f"environment.{name}"} & set_keys):
            out[name] = "option"
        elif source == ParameterSource.ENVIRONMENT and not (name == "profile" and records_its_robot(spec)):
            out[name] = "environment"
        else:
            out[name] = fallback.get(name, "default")
    return out


def rate_option(func: Callable) -> Callable:
    return click.option("--rate", type=Quantity("frequency", **limits.RATE), metavar="HZ",
                        help="Sample rate (default: the gait's, else the profile's controller rate).")(func)


def duration_option(func: Callable) -> Callable:
    return click.option("--duration", type=Quantity("time", **limits.DURATION), metavar="S",
                        help="Override the gait's motion.duration.")(func)


def set_option(func: Callable) -> Callable:
    return click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                        help="Override a gait key, e.g. --set amplitude=40deg --set motion.speed=5cm/s.")(func)


def friction_option(func: Callable) -> Callable:
    return click.option("--friction", type=Quantity("number", **limits.FRICTION), metavar="MU",
                        help="Floor friction coefficient (default: the gait's environment.friction, "
                             "else 0.3).")(func)


# the gait keys each option sets: the same key given twice (`--set rate=... --rate ...`) is refused
_OPTION_KEYS = {"--rate": ("rate",), "--duration": ("motion.duration",),
                "--friction": ("friction", "environment.friction")}


@record
class GaitOptions:
    """The gait options of every command that takes a gait: ``--rate``, ``--duration``, ``--set``,
    ``--friction`` (``gait_options`` declares them once). Each value is read by the gait file's own
    rules, and an error about it names the option."""

    rate: float | None = None
    duration: float | None = None
    sets: tuple[str, ...] = ()
    friction: float | None = None

    def overrides(self, *, friction: bool = True) -> dict[str, object]:
        """``--set`` pairs (``parse_overrides``) and ``--friction`` as located gait keys; a key set
        twice (by ``--set`` and by its own option) is refused, never silently chosen."""
        from gaitc.files.reader import Given

        values = parse_overrides(self.sets)
        given = {"--rate": self.rate, "--duration": self.duration, "--friction": self.friction}
        for option, keys in _OPTION_KEYS.items():
            if given[option] is None:
                continue
            for key, value in values.items():
                inner = value.value if isinstance(value, Given) else value
                nested = any(k.startswith(f"{key}.") and isinstance(inner, dict) and k[len(key) + 1:] in inner
                             for k in keys)
                if key in keys or nested:
                    raise InputError(f"{keys[-1]} is also set by --set {key}; give one of them",
                                     Location(option))
        if friction and self.friction is not None:
            values["friction"] = Given(self.friction, Location("--friction"))
        return values

    def load(self, spec: str, profile: str | None, *, window: float | None = None):
        """(Trajectory, Profile) of a gait or a compiled sequence with these options applied (``load_input``).

        ``--friction`` is the floor: for a gait its ``environment.friction``, for a compiled
        sequence the environment it records, changed for this run."""
        from gaitc.files.builtin import is_sequence_file

        sequence = is_sequence_file(spec)
        values = self.overrides(friction=not sequence)
        traj, prof = load_input(spec, profile, self.rate, self.duration, values or None, window=window)
        if sequence and self.friction is not None:
            traj.meta["environment"] = {**(traj.meta.get("environment") or {}), "friction": self.friction}
        return traj, prof

    def environment(self, traj):
        """The floor ``--friction`` gives (the gait's slope kept), or None: the gait's own floor."""
        if self.friction is None:
            return None
        from dataclasses import replace

        from gaitc.check import resolve_environment

        return replace(resolve_environment(traj)[0], friction=self.friction)


def gait_options(func: Callable) -> Callable:
    """``--rate``, ``--duration``, ``--set`` and ``--friction``, passed to the command as one
    ``gait_opts: GaitOptions``: every command that takes a gait takes these, defined here once."""

    @functools.wraps(func)
    def wrapper(*args: Any, rate: float | None = None, duration: float | None = None,
                overrides: tuple[str, ...] = (), friction: float | None = None, **kwargs: Any) -> Any:
        return func(*args, gait_opts=GaitOptions(rate, duration, tuple(overrides), friction), **kwargs)

    command: Callable = wrapper
    for option in (friction_option, set_option, duration_option, rate_option):
        command = option(command)
    return command


def parse_overrides(pairs: tuple[str, ...] | list[str]) -> dict[str, object]:
    """``KEY=VALUE`` pairs into ``{KEY: Given(value, Location("--set KEY"))}``; each value is read
    as YAML (``0.3``, ``40deg``, ``{pitch: 20deg}``) by the same safe, bounded loader as a file."""
    from gaitc.files.reader import Given
    from gaitc.files.source import load_yaml_text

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
    from gaitc.files.reader import Given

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
    from gaitc.files.builtin import is_sequence_file
    from gaitc.files.reader import given

    if is_sequence_file(spec):
        if duration is not None:
            raise InputError(f"applies to gait files, not to compiled sequences ({spec})", Location("--duration"))
        for value in (overrides or {}).values():
            where = getattr(value, "where", Location("--set"))
            raise InputError(f"applies to gait files, not to compiled sequences ({spec})", where)
        traj, prof = _load_sequence(spec, profile, rate)
    else:
        from gaitc.gait.compiler import compile_gait

        traj, prof = compile_gait(spec, profile, rate=None if rate is None else given(rate, "--rate"),
                                  duration=None if duration is None else given(duration, "--duration"),
                                  overrides=overrides)
    for note in traj.meta.pop("notes", ()):  # what reading changed (ramps shrunk to fit --duration)
        from gaitc.cli.output import printable

        click.echo(f"gaitc: note: {printable(note)}", err=True)
    check_window(window, traj.duration)
    return traj, prof


def _load_sequence(spec: str, profile_spec: str | None, rate: float | None):
    """A compiled sequence and its robot: ``--profile`` when given (a warning when it is not the robot
    the sequence records; the trajectory's ``meta["profile_mismatch"]`` says what differs, for
    ``stream`` to refuse), else the robot it embeds (or, for an old JSON, the built-in it names)."""
    from gaitc.cli.output import printable
    from gaitc.files.profile import load_profile
    from gaitc.files.sequence_io import open_sequence

    if profile_spec is not None and records_its_robot(spec) and from_environment("profile"):
        profile_spec = None  # a default never replaces the robot the sequence records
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
    from gaitc.targets.calibration import clamp_angles
    from gaitc.types import Trajectory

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

"""One point of a sweep: compile the gait with some keys set, check it, keep the figures that matter.

This is the same path as ``gaitc check --set KEY=VALUE`` (and ``--friction MU`` for the floor keys):
the trajectory is compiled with the gait keys overridden, and the floor keys (``environment.*``)
change the checked floor, keeping whatever the gait file says about the rest of it. The floor does
not change the trajectory, so points that differ only in their floor share one compile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from gaitc.analysis.grid import ENVIRONMENT_KEYS
from gaitc.errors import InputError

if TYPE_CHECKING:
    from gaitc.check import Report
    from gaitc.gait.plan import GaitFile
    from gaitc.types import Profile, Trajectory

# keys of `motion` of which a gait gives at most two (speed|frequency, ramp, accel): setting one
# drops the one it would contradict, so `speed` can vary on a gait written with `frequency`
_MOTION_RATE = ("speed", "frequency")


@dataclass(frozen=True)
class Setup:
    """What every point of a sweep shares (picklable: it is sent to worker processes).

    gait: path of the gait file (built-in names resolved); profile: a Profile, or None for the
    gait's own; base: fixed overrides (``--set``); series: joints whose torque over time to keep;
    gait_file: the file as read (``run_sweep`` reads it once, so workers need not read it).
    """

    gait: str
    profile: Profile | None = None
    rate: float | None = None
    duration: float | None = None
    base: dict = field(default_factory=dict)
    friction_model: str = "stick"
    window: float = 0.02
    series: tuple[int, ...] = ()
    gait_file: GaitFile | None = None


@dataclass
class Row:
    """The figures of one grid point (SI units: N m, J/m, m)."""

    params: dict[str, float]
    ok: bool = False
    peak_torque: list[float] = field(default_factory=list)
    torque_limit: list[float] = field(default_factory=list)
    worst_margin: float = math.nan
    worst_joint: int | None = None
    energy_per_distance: float = math.nan
    distance: float = math.nan
    speed: float = math.nan
    required_friction: float = math.nan
    errors: list[str] = field(default_factory=list)
    error: str | None = None  # the point could not be compiled (bad value for a key)
    series: dict[int, list[float]] = field(default_factory=dict)
    time: list[float] = field(default_factory=list)

    def to_dict(self) -> dict:
        """The JSON form of ``gaitc sweep --json`` (non-finite numbers as null)."""
        out = {
            "params": dict(self.params),
            "ok": self.ok,
            "peak_torque": [_num(v) for v in self.peak_torque],
            "worst_margin": _num(self.worst_margin),
            "worst_joint": self.worst_joint,
            "energy_per_distance": _num(self.energy_per_distance),
            "distance": _num(self.distance),
            "speed": _num(self.speed),
            "required_friction": _num(self.required_friction),
            "errors": list(self.errors),
        }
        if self.error is not None:
            out["error"] = self.error
        return out


def _num(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def torque_margin(peak: list[float], limit: list[float]) -> tuple[float, int | None]:
    """(worst margin, its joint): the smallest ``(limit - peak) / limit`` over the joints.

    1 means no load, 0 a joint exactly at ``torque_margin x stall_torque``, below 0 over it.
    """
    best, joint = math.inf, None
    for j, (p, lim) in enumerate(zip(peak, limit, strict=True)):
        m = (lim - p) / lim if lim > 0 else -math.inf
        if m < best:
            best, joint = m, j
    return (best if joint is not None else math.nan), joint


def split_params(params: dict[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """(gait keys, floor keys) of one point."""
    gait = {k: v for k, v in params.items() if k not in ENVIRONMENT_KEYS}
    floor = {k: v for k, v in params.items() if k in ENVIRONMENT_KEYS}
    return gait, floor


def _without_conflicts(doc, overrides: dict[str, object]):
    """``doc`` with the motion keys removed that the set motion keys would contradict.

    A gait gives at most two of (speed | frequency), ramp and accel. Setting ``speed`` drops
    ``frequency`` (and the reverse); when three would then be given, ``accel`` goes (the ramp
    time stays, as in eq. 31 where it is T/10), or ``ramp`` when ``accel`` is the key set.
    """
    import copy

    from gaitc.files.source import Mapping

    keys = {k.split(".", 1)[1] for k in overrides if k.startswith("motion.")}
    if not keys & {"speed", "frequency", "ramp", "accel"}:
        return doc

    def strip(segment: Mapping) -> None:
        motion = segment.get("motion")
        if not isinstance(motion, Mapping):
            return
        for a, b in (("speed", "frequency"), ("frequency", "speed")):
            if a in keys and b not in keys:
                motion.pop(b, None)
        final = set(motion) | keys
        if final & set(_MOTION_RATE) and {"ramp", "accel"} <= final:
            drop = "ramp" if "accel" in keys else "accel"
            if drop not in keys:
                motion.pop(drop, None)

    out = copy.deepcopy(doc)
    if "sequence" in out:
        for seg in out["sequence"]:
            if isinstance(seg, Mapping):
                strip(seg)
    else:
        strip(out)
    return out


def compile_point(gait_file: GaitFile, profile: Profile, setup: Setup, gait_params: dict[str, float]
                  ) -> Trajectory:
    """The trajectory of ``gait_file`` with ``setup.base`` and ``gait_params`` set."""
    from gaitc.gait.generate import generate
    from gaitc.gait.plan import resolve

    overrides: dict[str, object] = {**setup.base, **gait_params}
    doc = _without_conflicts(gait_file.doc, overrides)
    plan = resolve(replace(gait_file, doc=doc), profile, rate=setup.rate, duration=setup.duration,
                   overrides=overrides or None)
    return generate(plan, profile)


def floor_for(traj: Trajectory, floor: dict[str, float]):
    """The Environment to check on: the gait's (or the default) with the point's floor keys set,
    as ``gaitc check --friction MU`` does; None when the point sets no floor key."""
    if not floor:
        return None
    from gaitc.check import resolve_environment

    env = resolve_environment(traj)[0]
    changes = {k.split(".", 1)[1]: float(v) for k, v in floor.items()}
    return replace(env, **changes)


def short_finding(f) -> str:
    """``code`` with the joint or the two links it is about: ``torque j8``, ``collision l0/l8``."""
    if f.joint_name:
        return f"{f.code} {f.joint_name}"
    if f.link_names:
        return f"{f.code} {f.link_names[0]}/{f.link_names[1]}"
    return f.code


def summarise(report: Report, params: dict[str, float], duration: float) -> Row:
    """A Row from a check Report."""
    peak = [j.peak_torque for j in report.joints]
    limit = [j.torque_limit for j in report.joints]
    margin, joint = torque_margin(peak, limit)
    errors = [short_finding(f) for f in report.errors]
    return Row(
        params=dict(params), ok=report.ok, peak_torque=peak, torque_limit=limit, worst_margin=margin,
        worst_joint=joint, energy_per_distance=report.energy_per_distance, distance=report.distance,
        speed=report.distance / duration if duration > 0 else math.nan,
        required_friction=report.required_friction, errors=sorted(set(errors), key=errors.index),
    )


def evaluate_group(setup: Setup, points: list[tuple[int, dict[str, float], dict[str, float]]]
                   ) -> list[tuple[int, Row]]:
    """Rows for points that share their gait keys: [(index, Row)], one compile for all of them.

    points: (index in the grid, params as reported, canonical key -> SI value) per point.
    An InputError (a value the gait cannot take) becomes the Row's ``error``.
    """
    from gaitc.check import run_checks
    from gaitc.files.profile import load_profile
    from gaitc.gait.plan import load_gait

    gait_file = setup.gait_file or load_gait(setup.gait)
    out: list[tuple[int, Row]] = []
    gait_params, _ = split_params(points[0][2])
    try:
        profile = setup.profile or load_profile(gait_file.profile or _default_profile())
        traj = compile_point(gait_file, profile, setup, gait_params)
    except InputError as exc:
        return [(i, Row(params=dict(shown), error=exc.message)) for i, shown, _ in points]
    for index, shown, canon in points:
        try:
            env = floor_for(traj, split_params(canon)[1])
            report = run_checks(traj, profile, env, friction_model=setup.friction_model,
                                window=setup.window, purpose="file")
        except InputError as exc:
            out.append((index, Row(params=dict(shown), error=exc.message)))
            continue
        row = summarise(report, shown, traj.duration)
        if setup.series:
            row.series = _torque_series(traj, profile, env, setup)
            row.time = traj.time.tolist()
        out.append((index, row))
    return out


def _torque_series(traj: Trajectory, profile: Profile, env, setup: Setup) -> dict[int, list[float]]:
    """The sustained (window-averaged) torque over time of the joints in ``setup.series``, N m."""
    from gaitc.check import resolve_environment
    from gaitc.dynamics import estimate

    env = resolve_environment(traj, env)[0]
    est = estimate(traj, profile, env, friction_model=setup.friction_model, window=setup.window)
    series = est.sustained_torque
    return {j: series[:, j].tolist() for j in setup.series if 0 <= j < series.shape[1]}


def _default_profile() -> str:
    from gaitc.gait.plan import DEFAULT_PROFILE

    return DEFAULT_PROFILE

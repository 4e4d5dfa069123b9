"""Where the check's joint torques come from: an engine turns a trajectory on a body into torques.

    ENGINES["estimator"]  the built-in estimator (``gaitc.dynamics.estimate``, numpy only): the default
    ENGINES["mujoco"]     the same trajectory run in MuJoCo on the same body (the ``sim`` extra)

Each engine returns a ``JointTorques``: per-joint torque series with their own time base (the
trajectory's samples for the estimator, MuJoCo's physics steps for the simulation), the sustained
series (averaged over the same span), power, the gait's totals and the engine's accuracy ``band``.
The torque findings, the joint table and the JSON read only that, so the verdict is computed by the
same code whichever engine ran.

``band`` is what a joint's sustained peak may be off by: within it of the limit, a pass is not
sure and the check warns (``torque-near-limit``). MuJoCo is the reference the estimator is measured
against, so its band is 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import field, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from gaitc._record import record
from gaitc.check.findings import joint_finding
from gaitc.errors import InputError, did_you_mean
from gaitc.types import Finding, Profile, Trajectory

if TYPE_CHECKING:
    from gaitc.dynamics import Environment
    from gaitc.dynamics.kinematics import Frames

#: The estimator's measured accuracy where it reads low: the lowest ratio of its largest joint's
#: sustained peak to MuJoCo's 20 ms-smoothed peak over both halves of the fidelity matrix
#: (``benchmarks/estimator_vs_mujoco.py --matrix``, docs/dynamics.md: 0.66x tuning, 0.51x held-out).
ESTIMATOR_LOWEST_RATIO = 0.51
#: A sustained peak that, read this share higher, would pass the limit may be over it in truth.
ESTIMATOR_BAND = 1.0 / ESTIMATOR_LOWEST_RATIO - 1.0
#: s: a load a servo carries for less than this is a spike (the saturation rule of ``gaitc simulate``)
SPIKE = 0.1
#: a peak of which at least this share is gone when the torque is averaged over SPIKE is an impact
IMPACT_SHARE = 0.2
#: s, the finest physics step the MuJoCo engine refines to (from SimSettings' 1 ms, halving)
MIN_TIMESTEP = 0.00025
#: a joint whose sustained peak is below this share of its stall torque carries no load to speak of
#: (issue 12's test of a body at rest: every joint below 1 % of stall)
NO_LOAD = 0.01


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class JointTorques:
    """One engine's joint torques of a trajectory (S samples of its own time base, J joints head first).

    time:      (S,) s; torque (S, J) N m, signed; sustained (S, J) N m, averaged over the check's
               window (what a servo stalls on); power (S, J) W, torque x joint speed
    energy_per_distance: J/m (eq. 32; inf when it costs energy and does not move); distance: m moved
    required_friction: (T,) the friction coefficient the supports need (the estimator's stick
               model), None when the engine gives none (MuJoCo simulates the sliding itself)
    support_load: (T,) the floor's normal force on the body as a share of its weight, when the engine
               gives it (what a friction need is a ratio over)
    band:      the engine's accuracy (share of the peak); findings: what only this engine sees
    peak_source: per joint ``impact`` or ``sustained`` when the engine tells; None: derived from
               the series (``peak_sources``)
    settings:  what the engine assumed, for the report
    """

    engine: str
    time: np.ndarray
    torque: np.ndarray
    sustained: np.ndarray
    power: np.ndarray
    energy_per_distance: float
    distance: float
    required_friction: np.ndarray | None
    band: float
    findings: tuple[Finding, ...] = ()
    peak_source: tuple[str, ...] | None = None
    settings: dict = field(default_factory=dict)
    support_load: np.ndarray | None = None

    @cached_property
    def peak_index(self) -> np.ndarray:
        """(J,) sample of each joint's sustained peak (the first, where several are equal)."""
        if not self.sustained.size:
            return np.zeros(self.sustained.shape[1], dtype=int)
        return np.nan_to_num(np.abs(self.sustained), nan=-1.0).argmax(axis=0)

    @cached_property
    def peak_torque(self) -> np.ndarray:
        """(J,) N m, peak |sustained torque|."""
        return np.abs(self.sustained[self.peak_index, np.arange(self.sustained.shape[1])])

    @cached_property
    def peak_time(self) -> np.ndarray:
        return np.asarray(self.time, dtype=float)[self.peak_index]

    @cached_property
    def raw_peak(self) -> np.ndarray:
        return np.abs(self.torque).max(axis=0) if self.torque.size else np.zeros(self.torque.shape[1])

    @cached_property
    def rms_torque(self) -> np.ndarray:
        return np.sqrt(np.mean(self.torque**2, axis=0)) if self.torque.size else np.zeros(self.torque.shape[1])

    @cached_property
    def impact_share(self) -> np.ndarray:
        """(J,) share of each sustained peak that is gone when the torque is averaged over SPIKE
        around the peak instant: 0 for a load held that long, near 1 for a blow."""
        return impact_share(self.torque, self.time, self.peak_index, self.peak_torque)


def impact_share(torque: np.ndarray, time: np.ndarray, at: np.ndarray, peak: np.ndarray) -> np.ndarray:
    """(J,) ``1 - |mean torque over SPIKE centred on sample at[j]| / peak[j]`` (0 where peak is 0)."""
    torque = np.asarray(torque, dtype=float)
    S, J = torque.shape
    if S < 2 or J == 0:
        return np.zeros(J)
    dt = float(time[1] - time[0])
    half = max(0, round(SPIKE / dt / 2))
    out = np.zeros(J)
    for j in range(J):
        k = int(at[j])
        slow = abs(float(np.mean(torque[max(0, k - half): k + half + 1, j])))
        p = float(peak[j])
        out[j] = min(1.0, max(0.0, 1.0 - slow / p)) if p > 0 and math.isfinite(slow) else 0.0
    return out


def peak_sources(t: JointTorques, stall: np.ndarray | None = None) -> tuple[str, ...]:
    """Per joint, whether its sustained peak comes from an ``impact`` or from the ``sustained`` load
    (``none``: under NO_LOAD of the joint's ``stall`` torque (J,) N m, when given).

    The engine's own classification when it gives one; otherwise the peak is an impact when at
    least IMPACT_SHARE of it is gone in the torque averaged over SPIKE (0.1 s) around the peak
    instant: a blow (a link landing on a new corner, a wave crest striking the floor) rather than
    a load the servo has to hold. The one place that decides it, whichever engine ran.
    """
    J = t.sustained.shape[1]
    idle = (np.zeros(J, dtype=bool) if stall is None
            else t.peak_torque < NO_LOAD * np.asarray(stall, dtype=float))
    told = t.peak_source
    derived = ["impact" if s >= IMPACT_SHARE else "sustained" for s in t.impact_share]
    return tuple("none" if idle[j] else (told[j] if told is not None else derived[j]) for j in range(J))


# ---------------------------------------------------------------------------------------------- engines

Engine = Callable[..., JointTorques]
ENGINES: dict[str, Engine] = {}


def register(name: str) -> Callable[[Engine], Engine]:
    """Register an engine ``fn(traj, profile, env, *, friction_model, window, frames, progress)
    -> JointTorques`` (``progress``: None or a ``tick(done, total)`` for long work)."""
    def deco(fn: Engine) -> Engine:
        ENGINES[name] = fn
        return fn
    return deco


def get_engine(name: str) -> Engine:
    """The engine called ``name``, or an InputError naming the choices."""
    try:
        return ENGINES[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown torque engine {name!r}; expected one of {', '.join(ENGINES)}"
                         f"{did_you_mean(str(name), tuple(ENGINES))}") from None


@register("estimator")
def estimator_torques(traj: Trajectory, profile: Profile, env: Environment, *, friction_model: str = "stick",
                      window: float = 0.02, frames: Frames | None = None,
                      progress: Callable[[int, int], None] | None = None) -> JointTorques:
    """The built-in estimator's torques (``gaitc.dynamics.estimate``), at the trajectory's samples;
    a peak is an impact where the estimator says its window overlaps a landing's transient.

    Without ``frames`` the estimator runs over time blocks (``gaitc.check.blocked``: the same
    figures, in the memory of one block's work)."""
    from gaitc.dynamics import estimate

    if frames is None:
        from gaitc.check.blocked import blocked_outcome
        from gaitc.dynamics.estimator import _validate, figures

        _validate(traj, profile, friction_model, window)
        est = figures(traj, env, friction_model, window, blocked_outcome(traj, profile, env, friction_model))
    else:
        est = estimate(traj, profile, env, friction_model=friction_model, window=window, frames=frames)
    weight = sum(link.mass for link in profile.links) * env.g
    return JointTorques(
        engine="estimator", time=np.asarray(traj.time, dtype=float), torque=est.torque,
        sustained=est.sustained_torque, power=est.power, energy_per_distance=float(est.energy_per_distance),
        distance=float(est.distance), required_friction=np.asarray(est.required_friction, dtype=float),
        band=ESTIMATOR_BAND,
        peak_source=tuple("impact" if hit else "sustained" for hit in np.asarray(est.peak_impact, dtype=bool)),
        support_load=np.asarray(est.normal_force, dtype=float).sum(axis=1) / weight if weight > 0 else None,
    )


@register("mujoco")
def mujoco_torques(traj: Trajectory, profile: Profile, env: Environment, *, friction_model: str = "stick",
                   window: float = 0.02, frames: Frames | None = None,
                   progress: Callable[[int, int], None] | None = None) -> JointTorques:
    """The servo torques of the trajectory run in MuJoCo (``gaitc.sim``, default settings) on the
    same body and floor, at every physics step; averaged over the span the estimator averages
    (``max(1, round(window x rate))`` trajectory samples), as ``gaitc simulate`` reports them.

    The physics step starts at 1 ms and is halved (down to MIN_TIMESTEP) while the servos chatter
    at their force limit (``gaitc.sim.run.CHATTER``); still chattering is an InputError (exit 2)
    rather than a verdict on torques that are not resolved.

    MuJoCo's servos give at most their stall torque: a servo held there for SUSTAIN (0.1 s) or
    more is a ``saturation`` error (the gait asks for more than the servo has), a joint that falls
    more than 10 deg behind for as long a ``tracking`` warning (the robot did not move as planned,
    so its torques are those of another motion).
    """
    if friction_model != "stick":
        raise InputError(f"the {friction_model!r} friction model is the estimator's; MuJoCo simulates "
                         "Coulomb friction (the stick model): use --friction-model stick with --engine mujoco")
    from gaitc.sim import require_mujoco

    require_mujoco("gaitc check --engine mujoco")
    from gaitc.sim.mjcf import SimSettings
    from gaitc.sim.run import CHATTER, SUSTAIN, TRACKING_TOLERANCE, effective_window, simulate, sustained

    settings = SimSettings(friction=env.friction, slope=env.slope, gravity=env.g)
    while True:  # halve the step until the servos are resolved at their force limit (CHATTER)
        # uphill along the initial heading, as the estimator takes it
        result = simulate(traj, profile, settings, toward="forward", window=window, estimate=False,
                          progress=progress)
        if result.chatter <= CHATTER or settings.timestep <= MIN_TIMESTEP * (1 + 1e-9):
            break
        settings = replace(settings, timestep=settings.timestep / 2)
    if result.chatter > CHATTER:
        raise InputError(f"MuJoCo's servos still chatter at their force limit with a {1000 * settings.timestep:g} ms "
                         "step: no trustworthy torques; check with the estimator or gaitc simulate --timestep")
    dt = settings.timestep
    span = effective_window(window, traj.rate)
    torque = np.asarray(result.torque, dtype=float)
    findings: list[Finding] = []
    t0 = float(traj.time[0]) if traj.samples else 0.0
    for j, (joint, out) in enumerate(zip(profile.joints, result.joints, strict=True)):
        if out.saturated and out.saturated_time is not None:
            findings.append(joint_finding(
                "saturation", "error",
                f"MuJoCo's servo held its stall torque {out.stall_torque:.3f} N m for {SUSTAIN:g} s or more "
                f"from t={t0 + out.saturated_time:.3f} s ({100 * out.saturated_fraction:.1f} % of the time): "
                "the gait needs more than the servo gives",
                j, joint.name, time=t0 + out.saturated_time, value=out.stall_torque,
                limit=joint.servo.torque_limit, unit="N m"))
        if out.lost_tracking and out.lost_tracking_time is not None:
            findings.append(joint_finding(
                "tracking", "warning",
                f"in MuJoCo the joint fell up to {math.degrees(out.max_tracking_error):.1f}° behind its target "
                f"from t={t0 + out.lost_tracking_time:.3f} s: the robot does not move as planned",
                j, joint.name, time=t0 + out.lost_tracking_time, value=out.max_tracking_error,
                limit=TRACKING_TOLERANCE, unit="rad"))
    energy = float(result.energy)
    epd = result.energy_per_distance
    if epd is None:
        epd = 0.0 if energy <= 1e-9 else float("inf")
    return JointTorques(
        engine="mujoco", time=t0 + np.asarray(result.time, dtype=float), torque=torque,
        sustained=sustained(torque, 1.0 / dt, span), power=torque * np.asarray(result.joint_speed, dtype=float),
        energy_per_distance=float(epd), distance=float(result.distance), required_friction=None, band=0.0,
        findings=tuple(findings),
        settings={"mujoco": result.settings.get("mujoco"), "timestep": dt, "integrator": settings.integrator,
                  "averaged_over": span,
                  "settle": settings.settle, "kp": result.settings.get("kp"),
                  "notes": [w for w in result.warnings if "settling" in w]},
    )

"""``check``: is a trajectory safe for this robot on this floor? Findings as data, in a Report.

In: a ``Trajectory``, its ``Profile``, a floor (``gaitc.dynamics.Environment``) and the wire target
for the line budget; out: a ``Report`` (``gaitc.types``) of ``Finding``s and per-joint figures.
Rendering a Report for people is the CLI's (``gaitc.cli.check_render``).

    run_checks(traj, profile, env) -> Report

Checks (each finding names the joint or links, the time, the value and the limit):

* servo angle range after calibration, and how close the angles come to it (``limits``);
* angular speed and acceleration, frame to frame (``limits``);
* self-collision of non-adjacent links from their box sizes (``collision``);
* the serial line budget of the controller's protocol (``budget``);
* sustained joint torque against ``torque_margin x stall_torque`` (a warning within the engine's
  accuracy of it) and the floor's friction against what the gait needs, from a torque engine:
  the built-in estimator (``gaitc.dynamics``) or MuJoCo (``engines``, ``torque``).

Errors fail the check (``Report.ok`` is False, ``gaitc check`` exits 1); warnings and info do not.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from gaitc._record import record
from gaitc.check.budget import Purpose, check_budget, resolve_wire_target
from gaitc.check.collision import check_collisions
from gaitc.check.engines import ENGINES, JointTorques, get_engine
from gaitc.check.findings import chapter_joint
from gaitc.check.limits import check_limits
from gaitc.check.report import sort_findings
from gaitc.check.torque import check_dynamics
from gaitc.dynamics.environment import DEFAULT_FRICTION
from gaitc.dynamics.servo import damping as servo_damping
from gaitc.errors import InputError
from gaitc.types import Finding, JointSummary, Profile, Report, Trajectory

if TYPE_CHECKING:
    from gaitc.dynamics.environment import Environment
    from gaitc.types import Target

__all__ = ["DEFAULT_FRICTION", "ENGINES", "Finding", "JointSummary", "JointTorques", "Report", "resolve_environment",
           "run_checks"]



def resolve_environment(traj: Trajectory, env: Environment | None = None) -> tuple[Environment, str]:
    """The floor to check on and where it came from: ``env`` ("given"), else the gait file's
    ``environment`` ("gait"), else mu = DEFAULT_FRICTION (0.3) on a level floor ("default")."""
    from gaitc.dynamics.environment import Environment

    if env is not None:
        return env, "given"
    spec = traj.meta.get("environment") or {}
    return Environment.from_meta(traj.meta), "gait" if "friction" in spec else "default"


def _validate(traj: Trajectory, profile: Profile, friction_model: str, window: float, purpose: str,
              engine: str) -> None:
    if len(traj.joints) != len(profile.joints):
        raise InputError(
            f"the sequence has {len(traj.joints)} joints, profile {profile.name} has {len(profile.joints)}"
        )
    if friction_model not in ("stick", "chapter"):
        raise InputError(f"friction model must be 'stick' or 'chapter', not {friction_model!r}")
    get_engine(engine)  # an unknown name raises, naming the choices
    if purpose not in ("file", "wire"):
        raise InputError(f"purpose must be 'file' or 'wire', not {purpose!r}")
    if isinstance(window, bool) or not isinstance(window, (int, float)) or not (window >= 0 and np.isfinite(window)):
        raise InputError(f"the torque window must be a duration >= 0 s, not {window!r}")
    if traj.samples < 2:
        raise InputError("a sequence to check needs at least two frames")


def run_checks(
    traj: Trajectory,
    profile: Profile,
    env: Environment | None = None,
    *,
    friction_model: str = "stick",
    window: float = 0.02,
    purpose: Purpose = "file",
    target: Target | str | None = None,
    engine: str = "estimator",
    progress: Callable[[int, int], None] | None = None,
) -> Report:
    """Every check of ``traj`` (angles (T, J) rad) on ``profile`` and floor ``env``.

    env:     floor friction and slope; None: the gait file's ``environment``, else mu 0.3, level
    friction_model: ``stick`` (supports grip up to mu N) or ``chapter`` (eq. 30, sliding along the curve)
    window:  s, the averaging window of the sustained torque peak (0: no averaging)
    purpose: ``wire`` (streaming or wire bytes: the line budget is an error) or ``file`` (a warning)
    target:  the target (object or name) the sequence is for; its frame size sets the line budget
             when it is a wire target, else the profile's controller protocol does
    engine:  where the joint torques come from: ``estimator`` (built in) or ``mujoco`` (the same
             trajectory simulated on the same body; the ``sim`` extra), see ``gaitc.check.engines``
    progress: None or ``tick(done, total)``, called as the checks go: after each of the limits, the
             collisions and the line budget, and through the torques as the engine reports (MuJoCo)
    """
    from gaitc.check.blocked import blocked_collisions, whole_frames

    _validate(traj, profile, friction_model, window, purpose, engine)
    env, env_source = resolve_environment(traj, env)
    tick = progress or (lambda done, total: None)
    step = 1000  # one stage, in the ticks' unit; the torques are the fourth of four
    peaks, findings = _limit_peaks(traj, profile)
    tick(step, 4 * step)
    # the link frames are made a block of samples at a time (gaitc.check.blocked): the memory of a
    # long check is its trajectory and per-sample results, not its work; a short one (one block)
    # makes them once for the collisions and the torques
    frames = whole_frames(profile, traj)
    collisions, clearance = check_collisions(profile, None, None, traj.time,
                                             result=blocked_collisions(profile, traj, frames=frames))
    findings += collisions
    tick(2 * step, 4 * step)
    findings += check_budget(profile, traj.rate, purpose, target)
    tick(3 * step, 4 * step)

    def engine_tick(done: int, total: int) -> None:
        tick(3 * step + (step * done) // max(total, 1), 4 * step)

    torques, dynamic = check_dynamics(traj, profile, env, friction_model, window, frames, engine=engine,
                                      progress=engine_tick)
    del frames
    tick(4 * step, 4 * step)
    findings += dynamic
    reason = traj.meta.get("counter_example")
    if reason:
        findings.append(Finding("counter-example", "info", f"documented counter-example: {reason}"))
    settings = _settings(traj, profile, env, env_source, friction_model, window, engine, purpose, target, torques)
    return Report(
        findings=sort_findings(findings),
        joints=_summaries(traj, profile, peaks, torques),
        energy_per_distance=float(torques.energy_per_distance),
        distance=float(torques.distance),
        required_friction=_required_friction(torques, traj.samples),
        settings=settings,
        clearance=clearance,
    )


def _limit_peaks(traj: Trajectory, profile: Profile) -> tuple[_MotionPeaks, list[Finding]]:
    """The joint-limit findings and each joint's motion peaks (the (T, J) motion arrays are not kept:
    their per-joint peaks are all the summaries need)."""
    motion, findings = check_limits(traj, profile)
    return _MotionPeaks(motion.peak_speed(), motion.peak_accel(), motion.servo_angle.max(axis=0),
                        motion.servo_angle.min(axis=0)), findings


def _settings(traj: Trajectory, profile: Profile, env: Environment, env_source: str, friction_model: str,
              window: float, engine: str, purpose: Purpose, target: Target | str | None,
              torques: JointTorques) -> dict:
    """The report's ``settings``: what the check ran with (floor, models, engine, target, rate)."""
    wire = resolve_wire_target(profile, target)
    return {
        "gait": traj.provenance.gait, "profile": profile.name, "friction": env.friction,
        "friction_source": env_source, "slope": env.slope, "g": env.g, "friction_model": friction_model,
        "window": window, "engine": engine, "error_band": torques.band,
        "engine_settings": torques.settings, "purpose": purpose,
        "target": None if target is None else getattr(target, "name", target),
        "line_protocol": None if wire is None else wire.name, "baud": profile.controller.baud,
        "rate": traj.rate, "samples": traj.samples, "duration": traj.duration,
    }


def _required_friction(torques: JointTorques, samples: int) -> float:
    """The highest friction coefficient any finite sample needs (NaN when none is known)."""
    required = (np.full(samples, np.nan) if torques.required_friction is None
                else np.asarray(torques.required_friction, dtype=float))
    finite = required[np.isfinite(required)]
    return float(finite.max()) if finite.size else float("nan")


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class _MotionPeaks:
    """Per joint (J,): peak |speed| rad/s, peak |acceleration| rad/s^2, highest and lowest servo angle rad."""

    speed: np.ndarray
    accel: np.ndarray
    top: np.ndarray
    bottom: np.ndarray


def _summaries(
    traj: Trajectory, profile: Profile, m: _MotionPeaks, est: JointTorques
) -> tuple[JointSummary, ...]:
    power = np.asarray(est.power)
    sources, share = est.peak_source or ("sustained",) * len(profile.joints), est.impact_share
    peak_speed, peak_accel = m.speed, m.accel
    top, bottom = m.top, m.bottom
    damping = servo_damping(profile)  # what both engines use: servo.damping or its default rule
    out = []
    for j, joint in enumerate(profile.joints):
        lo, hi = joint.servo.range
        out.append(JointSummary(
            index=j, name=joint.name, chapter_joint=chapter_joint(j), axis=joint.axis,
            peak_torque=float(est.peak_torque[j]), raw_peak_torque=float(est.raw_peak[j]),
            rms_torque=float(est.rms_torque[j]), peak_time=float(est.peak_time[j]),
            peak_source=sources[j], impact_share=float(share[j]),
            torque_limit=joint.servo.torque_limit, stall_torque=joint.servo.stall_torque,
            stall_deflection=joint.servo.stall_deflection, damping=float(damping[j]),
            peak_speed=float(peak_speed[j]), max_speed=joint.servo.max_speed,
            peak_accel=float(peak_accel[j]), max_accel=joint.servo.max_accel,
            peak_angle=float(np.abs(traj.angles[:, j]).max()),
            servo_min=float(bottom[j]), servo_max=float(top[j]), range=(lo, hi),
            range_margin=float(min(hi - top[j], bottom[j] - lo)),
            peak_power=float(np.abs(power[:, j]).max()),
        ))
    return tuple(out)

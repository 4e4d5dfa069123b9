"""Torque and friction findings from an engine's joint torques (``gaitc.check.engines``).

A servo rides through brief spikes (tipping from one support to the next) but stalls under a
sustained load, so the check compares the torque averaged over a short window (``window`` s,
centred) with ``torque_margin x stall_torque``. An engine is only as sure as its measured accuracy
(``band``): a sustained peak under the limit but within that band of it is a warning, not a silent
pass. The floor's friction is compared with what the gait needs (stick model): where the supports
would need more than mu they slide, and a wave that relies on them gripping stops pushing the body
along. The robot then slips rather than breaks, so that finding is a warning.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from gaitc.check.findings import joint_finding
from gaitc.types import Finding, Profile, Trajectory

if TYPE_CHECKING:
    from gaitc.check.engines import JointTorques
    from gaitc.dynamics import Environment
    from gaitc.dynamics.kinematics import Frames

_ENGINE_LABEL = {"estimator": "the estimator", "mujoco": "MuJoCo"}


def sustained(torque: np.ndarray, rate: float, window: float) -> np.ndarray:
    """(T, J) N m: ``torque`` (T, J) averaged over a centred window of ``window`` s at ``rate`` Hz.

    The window spans ``max(1, round(window * rate))`` samples; near the ends it shrinks to the
    samples that exist (no padding, so the ends are not pulled toward zero). This is the
    estimator's own ``windowed``, so the check's times and the estimate's peaks agree.
    """
    from gaitc.dynamics import windowed

    return windowed(torque, max(1, round(window * rate)))


def check_torque(
    series: np.ndarray, time: np.ndarray, profile: Profile, raw: np.ndarray | None = None, *,
    band: float = 0.0, sources: tuple[str, ...] | None = None, engine: str = "estimator",
) -> list[Finding]:
    """``torque`` errors where the sustained |torque| (T, J) N m exceeds the servo's
    ``torque_margin x stall_torque``: first time, the peak and when it happens. A joint whose
    torque the engine could not give (not finite) is a ``torque-unknown`` error: an unverified
    load is not a safe one. A joint within the limit whose peak, read ``band`` (a share) higher,
    would be over it is a ``torque-near-limit`` warning. ``sources``: per joint ``impact`` or
    ``sustained`` (or ``none``), named in the messages; ``engine``: who computed the torques."""
    limit = np.array([j.servo.torque_limit for j in profile.joints], dtype=float)
    mag = np.abs(np.asarray(series, dtype=float))
    finite = np.isfinite(mag)
    over = finite & (np.where(finite, mag, 0.0) > limit * (1 + 1e-12))
    who = _ENGINE_LABEL.get(engine, engine)
    out: list[Finding] = []
    for j, joint in enumerate(profile.joints):
        what = "" if sources is None else f"; its peak is {_SOURCE_TEXT[sources[j]]}"
        if not finite[:, j].all():
            bad = int(np.argmax(~finite[:, j]))
            out.append(joint_finding(
                "torque-unknown", "error",
                f"{who} gave no finite torque at {int((~finite[:, j]).sum())} of {len(time)} "
                f"samples (first at t={time[bad]:.3f} s)",
                j, joint.name, time=float(time[bad]), limit=float(limit[j]), unit="N m",
            ))
        worst = int(np.argmax(np.where(finite[:, j], mag[:, j], -np.inf)))
        v = float(mag[worst, j])
        if not over[:, j].any():
            if band > 0 and finite[:, j].any() and v * (1 + band) > limit[j] * (1 + 1e-12):
                out.append(joint_finding(
                    "torque-near-limit", "warning",
                    f"sustained torque {v:.3f} N m at t={time[worst]:.3f} s is {v / limit[j]:.0%} of the limit "
                    f"{limit[j]:.3f} N m, within {who}'s measured error (it has read as low as "
                    f"{1 / (1 + band):.2f}x of the true peak: it may be up to {v * (1 + band):.3f} N m{what}): "
                    f"verify with `gaitc check --engine mujoco`",
                    j, joint.name, time=float(time[worst]), value=v, limit=float(limit[j]), unit="N m",
                ))
            continue
        first = int(over[:, j].argmax())
        extra = ""
        if raw is not None:
            raw_j = np.abs(np.asarray(raw, dtype=float)[:, j])
            extra = f", unsmoothed {float(np.max(raw_j[np.isfinite(raw_j)])):.3f} N m"
        out.append(joint_finding(
            "torque", "error",
            f"sustained torque {v:.3f} N m exceeds {joint.servo.torque_margin:g} x stall "
            f"{joint.servo.stall_torque:.3f} N m = {limit[j]:.3f} N m (first at t={time[first]:.3f} s, "
            f"peak at t={time[worst]:.3f} s{extra}{what})",
            j, joint.name, time=float(time[first]), value=v, limit=float(limit[j]), unit="N m",
        ))
    return out


# share of the body's weight on the floor below which a friction need is a ratio over almost nothing
NEAR_ZERO_LOAD = 0.1


def check_friction(required: np.ndarray, time: np.ndarray, mu: float,
                   load: np.ndarray | None = None) -> list[Finding]:
    """A ``friction`` warning when the friction coefficient the gait needs, (T,), exceeds the
    floor's ``mu`` at some time: first time and share of time it is short, and what the peak need
    is: when, for how long it stays above ``mu``, the load it is a ratio over (``load``: (T,) the
    floor's normal force as a share of the body's weight) and the median need beside it. A peak
    many times the median is one instant (a kink, a support lifting off), not the gait's need."""
    need = np.asarray(required, dtype=float)
    finite = np.isfinite(need)
    short = finite & (need > mu * (1 + 1e-12))
    if not short.any():
        return []
    first = int(short.argmax())
    k = int(np.where(finite, need, -np.inf).argmax())
    peak = float(need[k])
    lo, hi = k, k  # the run of samples above mu around the peak
    while lo > 0 and short[lo - 1]:
        lo -= 1
    while hi < len(need) - 1 and short[hi + 1]:
        hi += 1
    span = float(time[hi] - time[lo]) if hi > lo else 0.0
    share = float(short.mean())
    median = float(np.median(need[finite]))
    when = f"at t={time[k]:.3f} s"
    if load is not None and np.isfinite(load[k]):
        carried = float(load[k])
        when += (f", an instant when the floor carries only {carried:.0%} of the body's weight (the need is the "
                 "sideways force over that near-zero load)" if carried < NEAR_ZERO_LOAD
                 else f", the floor carrying {carried:.0%} of the body's weight")
    above = (f"above the floor's mu={mu:g} for {span:.3g} s around the peak" if span > 0
             else f"above the floor's mu={mu:g} at that one sample only")
    return [Finding(
        "friction", "warning",
        f"the gait needs friction up to {peak:.2f} {when}; {above}, its median need is {median:.2g}: "
        f"supports slide {share:.0%} of the time (first at t={time[first]:.3f} s)",
        time=float(time[first]), value=peak, limit=float(mu), unit="",
    )]


def check_dynamics(
    traj: Trajectory, profile: Profile, env: Environment, friction_model: str = "stick", window: float = 0.02,
    frames: Frames | None = None, engine: str = "estimator", progress: Callable[[int, int], None] | None = None,
) -> tuple[JointTorques, list[Finding]]:
    """Run the torque ``engine`` (``gaitc.check.engines``) on ``traj`` and return its torques (with
    each joint's ``peak_source`` settled by ``peak_sources``) and the ``torque`` (``torque-unknown``,
    ``torque-near-limit``) findings, the engine's own findings
    and, for the stick model where the engine gives it, the ``friction`` finding. The chapter model
    assumes the body slides along its curve everywhere, so a friction need is not a finding there.
    ``frames``: the trajectory's forward kinematics, when already computed; ``progress``: a
    ``tick(done, total)`` for an engine's long work (MuJoCo)."""
    from gaitc.check.engines import get_engine, peak_sources

    torques = get_engine(engine)(traj, profile, env, friction_model=friction_model, window=window, frames=frames,
                                 progress=progress)
    sources = peak_sources(torques, np.array([j.servo.stall_torque for j in profile.joints], dtype=float))
    torques = replace(torques, peak_source=sources)
    findings = check_torque(torques.sustained, torques.time, profile, raw=torques.torque, band=torques.band,
                            sources=sources, engine=torques.engine)
    findings += torques.findings
    if friction_model == "stick" and torques.required_friction is not None:
        findings += check_friction(torques.required_friction, traj.time, env.friction, torques.support_load)
    return torques, findings


_SOURCE_TEXT = {"impact": "an impact", "sustained": "the sustained load", "none": "no load to speak of"}

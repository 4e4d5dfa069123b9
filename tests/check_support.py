"""Builders for the check tests: small profiles and trajectories made by hand (no loaders)."""

from __future__ import annotations

import math

import numpy as np

from gaitc.types import Controller, Joint, JointInfo, Link, Profile, Provenance, Servo, Trajectory

DEG = math.pi / 180


def servo(**kw: object) -> Servo:
    base = dict(range=(-90 * DEG, 90 * DEG), max_speed=300 * DEG, stall_torque=1.0, torque_margin=0.8)
    base.update(kw)
    return Servo(**base)  # type: ignore[arg-type]


def chain(
    axes: list[str],
    length: float = 0.07,
    size: tuple[float, float, float] = (0.07, 0.033, 0.055),
    mass: float = 0.1,
    servo_kw: dict | None = None,
    joint_kw: list[dict] | None = None,
    protocol: str = "no-such-protocol",
    baud: int = 9600,
) -> Profile:
    """len(axes) joints, len(axes)+1 identical box links."""
    n = len(axes) + 1
    links = tuple(Link(f"l{k}", length, mass, size, (1e-5, 1e-5, 1e-5)) for k in range(n))
    joints = tuple(
        Joint(f"j{k}", a, servo(**(servo_kw or {})), **((joint_kw or [{}] * len(axes))[k]))  # type: ignore[arg-type]
        for k, a in enumerate(axes)
    )
    return Profile("test-chain", "hand-made", links, joints,
                   Controller(protocol, baud, 30.0, channels=tuple(range(len(axes)))))


def traj(angles: np.ndarray, rate: float, profile: Profile, meta: dict | None = None) -> Trajectory:
    angles = np.asarray(angles, dtype=float)
    t = np.arange(angles.shape[0]) / rate
    joints = tuple(JointInfo(j.name, j.axis) for j in profile.joints)
    return Trajectory(t, angles, joints, rate, Provenance("hand", "", profile.name, ""), meta=meta or {})


def rolling(profile: Profile, alpha: float, waves: float, seconds: float, rate: float,
            ramp: float = 0.0, n: int = 4, length: float = 0.7, freq: float = 0.5) -> np.ndarray:
    """Eq. 34 (lateral rolling) written out independently: every pitch joint the same angle,
    every yaw joint the same angle a quarter period later; amplitude ramped up over ``ramp`` s."""
    t = np.arange(round(seconds * rate)) / rate
    s = freq * length / waves * t
    amp = -2 * alpha * math.sin(waves * math.pi / n)
    env = np.clip(t / ramp, 0, 1) if ramp > 0 else np.ones_like(t)
    q = np.zeros((len(t), len(profile.joints)))
    for j, joint in enumerate(profile.joints):
        shift = 0.0 if joint.axis == "pitch" else math.pi / 2
        q[:, j] = env * amp * np.sin(2 * waves * math.pi * s / length + shift)
    return q

"""Shared builders for the kinematics and dynamics tests: robots and serpenoid motions made by hand.

These do not use gaitc's loaders or compiler, so the tests stay independent of them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from gaitc.types import Controller, Joint, JointInfo, Link, Profile, Provenance, Servo, Trajectory

SERVO = Servo(range=(-np.pi / 2, np.pi / 2), max_speed=7.0, stall_torque=2.5, torque_margin=0.8)
CONTROLLER = Controller(protocol="maestro", baud=115200, rate=100.0)


def make_profile(
    axes: list[str],
    length: float | list[float] = 0.1,
    mass: float | list[float] = 0.1,
    size: tuple[float, float, float] | None = (0.1, 0.033, 0.055),
    inertia: float = 1e-4,
    name: str = "test-body",
) -> Profile:
    """A chain of len(axes) + 1 links; ``size=None`` gives zero-size (point-contact) links."""
    n = len(axes) + 1
    lengths = np.broadcast_to(np.asarray(length, dtype=float), (n,))
    masses = np.broadcast_to(np.asarray(mass, dtype=float), (n,))
    links = tuple(
        Link(
            name=f"link{k}",
            length=float(lengths[k]),
            mass=float(masses[k]),
            size=(float(lengths[k]), size[1], size[2]) if size is not None else (0.0, 0.0, 0.0),
            inertia=(inertia, inertia, inertia),
        )
        for k in range(n)
    )
    joints = tuple(Joint(name=f"j{j + 1}", axis=a, servo=SERVO) for j, a in enumerate(axes))
    controller = replace(CONTROLLER, channels=tuple(range(len(axes))))
    return Profile(name=name, description="test body", links=links, joints=joints, controller=controller)


def sim16(size: tuple[float, float, float] | None = (0.1, 0.033, 0.055), mass: float = 0.1) -> Profile:
    """The chapter's simulation body: 16 links of 0.1 m, 0.1 kg, I = 1e-4 kg m^2, 15 pitch joints."""
    return make_profile(["pitch"] * 15, 0.1, mass, size, 1e-4, name="sim16")


def trapezoid_s(T: float = 32.0, a: float = 0.0625, rate: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 31: time (s) and s(t) (m) for accel a over T/10, cruise, decel over the last T/10."""
    t = np.arange(round(T * rate) + 1) / rate
    t1, t2 = T / 10, 9 * T / 10
    v = a * t1
    s = np.where(
        t < t1,
        0.5 * a * t**2,
        np.where(t < t2, 0.5 * a * t1**2 + v * (t - t1), 0.5 * a * t1**2 + v * (t2 - t1)
                 + v * (t - t2) - 0.5 * a * (t - t2) ** 2),
    )
    return t, s


def serpenoid(s: np.ndarray, alpha: float, K: float, n: int, L: float) -> np.ndarray:
    """(T, n-1) rad: q_i(s) = -2 alpha sin(K pi / n) sin(2 K pi s / L + 2 K pi i / n), i = 1..n-1."""
    i = np.arange(1, n)
    return -2 * alpha * np.sin(K * np.pi / n) * np.sin(2 * K * np.pi * s[:, None] / L + 2 * K * np.pi * i / n)


def trajectory(profile: Profile, time: np.ndarray, angles: np.ndarray, s: np.ndarray | None = None,
               meta: dict | None = None) -> Trajectory:
    rate = 1.0 / (time[1] - time[0]) if len(time) > 1 else 100.0
    joints = tuple(JointInfo(j.name, j.axis) for j in profile.joints)
    prov = Provenance("test", "", profile.name, "")
    return Trajectory(time, angles, joints, rate, prov, s, meta or {})


def chapter_case(alpha: float = np.pi / 6, T: float = 32.0, rate: float = 100.0,
                 size: tuple[float, float, float] | None = (0.1, 0.033, 0.055)) -> tuple[Trajectory, Profile]:
    """Section 3.2: 16 links, K = 2, L = 1.6 m, eq. 31 motion (a = 0.0625 m/s^2, T = 32 s)."""
    prof = sim16(size)
    t, s = trapezoid_s(T, 0.0625, rate)
    q = serpenoid(s, alpha, 2, 16, 1.6)
    return trajectory(prof, t, q, s), prof

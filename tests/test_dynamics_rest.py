"""A body at rest carries no torque (issue 12, item 4), and the per-joint impact attribution.

The straight body lying on a flat floor: every link rests on its own face, so statics is met with
no joint torque at all; the estimator must find that on every built-in profile and on synthetic
bodies from 8 to 32 links, flat and tall, however many of their corners touch at once.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitc.dynamics import Environment, estimate
from gaitc.files.profile import load_profile
from gaitc.types import Profile
from tests._dynamics_support import chapter_case, make_profile, trajectory

G = 9.81


def still(profile, pose, samples: int = 40, rate: float = 100.0):
    t = np.arange(samples) / rate
    return trajectory(profile, t, np.tile(np.asarray(pose, dtype=float), (samples, 1)))


def stall(profile) -> np.ndarray:
    return np.array([j.servo.stall_torque for j in profile.joints])


def uniform(links: int, axes: tuple[str, ...], size: tuple[float, float, float], mass: float,
            deflection_deg: float) -> Profile:
    """A symmetric body: equal box links, every servo yielding ``deflection_deg`` at stall."""
    prof = make_profile([axes[j % len(axes)] for j in range(links - 1)], length=size[0], mass=mass, size=size,
                        inertia=mass * (size[0] ** 2 + size[2] ** 2) / 12)
    yielding = np.radians(deflection_deg)
    joints = tuple(dataclasses.replace(j, servo=dataclasses.replace(j.servo, stall_deflection=yielding))
                   for j in prof.joints)
    return dataclasses.replace(prof, joints=joints)


@pytest.mark.parametrize("name", ["chen2007-sim16", "chen2007-planar", "chen2007-spatial", "dynamixel-x-snake"])
def test_a_straight_body_at_rest_on_a_built_in_profile_carries_no_torque(name):
    prof = load_profile(name)
    est = estimate(still(prof, np.zeros(len(prof.joints))), prof, Environment(0.3))
    assert (est.peak_torque < 0.01 * stall(prof)).all()
    assert (np.abs(est.torque) < 0.01 * stall(prof)).all()
    # the whole weight on the floor, and nothing moves
    assert est.normal_force.sum(axis=1) == pytest.approx(np.full(est.torque.shape[0],
                                                                 sum(lk.mass for lk in prof.links) * G), rel=1e-9)
    assert est.distance < 1e-12


def test_the_chapter_body_at_rest_carries_each_link_on_its_own_face():
    # 16 equal links: 32 corners on the floor at once (the old split put 8 N on link 12 and
    # 0.78 N m on joint 12, from the servos' sag of a body held by no floor at all)
    prof = load_profile("chen2007-sim16")
    est = estimate(still(prof, np.zeros(15)), prof, Environment(0.3))
    assert np.abs(est.torque).max() < 1e-9
    assert np.allclose(est.normal_force, 0.1 * G, rtol=1e-9)


@pytest.mark.parametrize("links", [8, 14, 20, 32])
@pytest.mark.parametrize("size", [(0.06, 0.06, 0.02), (0.03, 0.03, 0.06)])  # flat and tall boxes
@pytest.mark.parametrize("deflection", [0.25, 5.0])
def test_a_symmetric_straight_body_at_rest_has_no_torque_and_mirror_symmetric_loads(links, size, deflection):
    prof = uniform(links, ("pitch", "yaw"), size, 0.15, deflection)
    est = estimate(still(prof, np.zeros(links - 1)), prof, Environment(0.5))
    assert (np.abs(est.torque) < 0.01 * stall(prof)).all()
    # symmetric head to tail, to rounding
    scale = 0.15 * G * size[0]
    assert np.abs(est.peak_torque - est.peak_torque[::-1]).max() <= 1e-9 * scale
    assert np.abs(est.normal_force - est.normal_force[:, ::-1]).max() <= 1e-9 * 0.15 * G
    assert np.allclose(est.normal_force, 0.15 * G, rtol=1e-9)


# ----------------------------------------------------------------------------- impact attribution


def test_a_still_or_slowly_lifted_body_has_no_impact_peaks():
    prof = make_profile(["pitch"] * 5, size=None)
    assert not estimate(still(prof, np.zeros(5)), prof, Environment(0.3)).peak_impact.any()
    # the tail link raised slowly to 30 deg: its joint's peak is the sustained gravity load as it
    # leaves the floor, m g l / 2
    t = np.arange(300) / 100
    q = np.zeros((300, 5))
    q[:, 4] = np.radians(30) * np.clip(t / 2.5, 0, 1)
    est = estimate(trajectory(prof, t, q), prof, Environment(0.3))
    assert est.peak_impact.shape == (5,) and est.peak_impact.dtype == bool
    assert not est.peak_impact[4]
    assert est.peak_torque[4] == pytest.approx(0.1 * G * 0.05, rel=0.02)


def test_impact_peaks_sit_at_changes_of_support():
    # the chapter's wave: its trough links rock onto their next corner every 0.5 s; a joint whose
    # peak is an impact has it within a torque window (plus the transient) of a change of the
    # corners the body stands on (read from the world poses: each loaded link's lowest corner)
    traj, prof = chapter_case(T=8.0)
    est = estimate(traj, prof, Environment(0.3))
    assert est.peak_impact.any()
    low = est.world.box_corners()[..., 2].argmin(axis=2)
    corner = np.where(est.normal_force > 0, 2 * (low >> 2) + (low & 1), -1)  # (b_x, b_z): y pairs alike
    changes = traj.time[1:][np.any(corner[1:] != corner[:-1], axis=1)]
    for j in np.flatnonzero(est.peak_impact):
        assert np.min(np.abs(changes - est.peak_time[j])) <= 0.05

"""benchmarks/estimator_vs_mujoco.py: the matrix starts the estimator from MuJoCo's settled lie; --contacts' statics."""

import math

import numpy as np
import pytest

from benchmarks.estimator_vs_mujoco import floor_normal


def _rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    n = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


@pytest.mark.parametrize(("axis", "angle"), [((1, 0, 0), math.pi), ((0, 1, 0), 0.3), ((1, 2, 3), 2.1),
                                             ((0, 0, 1), 1.0), ((-0.2, 1, 0.1), -2.8)])
def test_the_floor_normal_is_the_worlds_up_in_the_body_frame(axis, angle):
    # a body turned by R (body -> world) sees the world's up as R^T e_z: Rodrigues' rotation as truth
    n = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    quat = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * n])
    R = _rodrigues(n, angle)
    assert np.allclose(floor_normal(quat), R.T @ np.array([0.0, 0.0, 1.0]), atol=1e-12)
    assert np.allclose(floor_normal(-3.0 * quat), R.T @ np.array([0.0, 0.0, 1.0]), atol=1e-12)  # q ~ -q, unnormalised


def test_upside_down_is_down():
    # sidewinding #0's settled head link in MuJoCo: turned half a turn about its long axis
    assert np.allclose(floor_normal([0.0, 1.0, 0.0, 0.0]), [0.0, 0.0, -1.0])


def test_the_floors_moment_on_a_joint_is_the_statics_of_a_body_dragged_sideways():
    # --contacts: a three-link body along x (joints at x = 0.1 and 0, links 0.1 m), pulled sideways by
    # F on the head link's centre and pressed down by W on the tail link's centre: the yaw joint next
    # to the head carries F times the head link's half length (its shorter side: the head link), the
    # pitch joint next to the tail W times the tail link's half length (its shorter side: the tail)
    from benchmarks.estimator_vs_mujoco import _contact_part

    F, W = 2.0, 3.0
    centres = np.array([[0.15, 0.0, 0.0], [0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
    force = np.zeros((1, 3, 3))
    force[0, 0] = [0.0, F, 0.0]
    force[0, 2] = [0.0, 0.0, W]
    moment = np.cross(centres[None], force)
    R = np.broadcast_to(np.eye(3), (1, 3, 3, 3))
    joints = np.array([[[0.1, 0.0, 0.0], [0.0, 0.0, 0.0]]])
    part = _contact_part(force, moment, R, joints, ["yaw", "pitch"])
    assert np.allclose(part[0], [F * 0.05, W * 0.05], atol=1e-12)

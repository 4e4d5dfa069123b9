"""The fidelity matrix starts the estimator from MuJoCo's settled lie (benchmarks/estimator_vs_mujoco.py)."""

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

"""benchmarks/reference_step.py: the matrix reference's step convergence (issue 12)."""

import numpy as np
import pytest

import benchmarks.estimator_vs_mujoco as evm
from benchmarks.reference_step import change, converged


def test_the_change_on_halving_rates_joints_as_the_matrix_does():
    coarse = np.array([1.0, 0.5, 0.05, 0.2])
    fine = np.array([1.01, 0.52, 0.08, 0.2])  # joint 3 moved 60 % but carries 5-8 % of the largest: not rated
    worst, joint, largest = change(coarse, fine)
    assert joint == 1 and worst == pytest.approx(0.04)
    assert largest == pytest.approx(0.01)
    assert not converged(worst, largest)  # 4 % >= 3 %
    assert converged(0.029, 0.019) and not converged(0.01, 0.02)


def test_a_joint_rated_on_either_step_counts():
    coarse = np.array([1.0, 0.05])
    fine = np.array([1.0, 0.2])  # rated at the finer step only
    worst, joint, _ = change(coarse, fine)
    assert joint == 1 and worst == pytest.approx(3.0)


def test_step_halvings_halve_the_matrix_step_and_key_its_cache(monkeypatch):
    pytest.importorskip("mujoco")
    case = evm.matrix_cases()[0]
    profile = evm.matrix_profile(case)
    h, key = evm._timestep(profile), evm._cache_key(case)
    monkeypatch.setattr(evm, "STEP_HALVINGS", 2)
    assert evm._timestep(profile) == pytest.approx(h / 4, rel=1e-15)
    assert evm._settings(profile).timestep == pytest.approx(h / 4, rel=1e-15)
    assert evm._cache_key(case) != key  # another step's run is never read from the cache as this one's

"""The spatial normal-force split of an instant is that instant's own: solving it with others (a
whole run, or the time blocks the check works in) gives the same forces as solving it alone."""

from __future__ import annotations

import numpy as np

from gaitc.check import resolve_environment
from gaitc.dynamics import estimator
from gaitc.dynamics.normals import Chain, split_normals
from gaitc.gait.compiler import compile_gait


def test_the_spatial_split_of_an_instant_does_not_depend_on_the_instants_solved_with_it(monkeypatch):
    # bar-crossing at 40 Hz: at sample 989 the first pass's exchange cycles on a degenerate set
    traj, profile = compile_gait("bar-crossing", rate=40.0)
    env, _ = resolve_environment(traj)
    calls = []

    def spy(*args):
        calls.append(args)
        return split_normals(*args)

    monkeypatch.setattr(estimator, "split_normals", spy)
    estimator.outcome(traj, profile, env)
    X, Y, Z, owner, stiffness, load, moment, chain, planar, links, reach, active = calls[0]
    assert not planar and chain is not None and X.shape[0] == traj.samples
    whole = split_normals(*calls[0])

    def alone(rows: np.ndarray):
        ch = Chain(chain.X[rows], chain.Y[rows], chain.ax[rows], chain.ay[rows], chain.compliance, chain.tau0[rows])
        return split_normals(X[rows], Y[rows], Z[rows], owner, stiffness, load[rows], moment[rows], ch, planar,
                             links, reach, None if active is None else active[rows])

    T = X.shape[0]
    for rows in [np.arange(989, 990), np.arange(980, 1000), np.arange(929, T),
                 *(np.arange(i, min(i + 25, T)) for i in range(0, T, 150))]:
        part = alone(rows)
        tol = 1e-7 * (1.0 + np.abs(load[rows]))[:, None]
        assert (np.abs(part.normal - whole.normal[rows]) <= tol).all(), rows[0]

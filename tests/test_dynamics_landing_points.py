"""An impact's impulse is taken where the floor is struck: by the points that land, not by those the
body already rested on (spatial bodies, ``estimator._landed`` / ``_strike``).

Truth: the floor can only push, and only a point moving into it is struck; a point resting on it
before the landing is not moving into it, and the landing's impulse through the body lifts it for
the impact's duration. Momentum: the impulse and its moments are the same wherever they land (the
lever rule fixes the shares of two points, analytically). MuJoCo (docs/dynamics.md, "What the
spatial families' peaks depend on"): flapping's middle links, its old supports, carry nothing for
~15 ms while its ends land.
"""

from __future__ import annotations

import numpy as np

from gaitc.dynamics.estimator import _landed, _strike, _struck
from gaitc.dynamics.newton_euler import Window


def _landing() -> tuple[np.ndarray, ...]:
    """Three points at X = -1, 0, 1 (identities 0, 1, 2). Before the kink at sample 2 the body rests
    on the middle one (10 N); from it on on all three (3, 4, 3 N). The kink's impact is delivered
    on sample 2, an impulsive load of 6 N with no moment."""
    T = 5
    normal = np.array([[0.0, 10.0, 0.0]] * 2 + [[3.0, 4.0, 3.0]] * 3)
    ident = np.broadcast_to(np.arange(3), (T, 3))
    supports = np.array([[1, -1, -1]] * 2 + [[0, 1, 2]] * 3)
    X = np.broadcast_to(np.array([-1.0, 0.0, 1.0]), (T, 3))
    Y = np.zeros((T, 3))
    load = np.array([0.0, 0.0, 6.0, 0.0, 0.0])
    return normal, ident, supports, X, Y, load


def test_the_points_that_land_take_the_impact_and_the_load_of_those_they_lift() -> None:
    normal, ident, supports, X, Y, load = _landing()
    events, windows = [(2, 2)], [[Window(2, 3, 1.0)]]
    pattern, lifted = _landed(normal, events, windows, 2, ident, supports)
    assert lifted is not None and lifted[2].tolist() == [False, True, False] and not lifted[[0, 1, 3, 4]].any()
    rested = _landed(normal, events, windows, 2)[0]
    out, bad = _strike(normal, X, Y, load, np.zeros((5, 2)), (pattern, lifted), rested)
    assert bad.size == 0
    # the two ends carry the sustained 3 + 3 N, the middle's 4 N and the 6 N impact: 8 N each
    np.testing.assert_allclose(out[2], [8.0, 0.0, 8.0])
    np.testing.assert_allclose(out[[0, 1, 3, 4]], normal[[0, 1, 3, 4]])  # no impact: as they were
    # where the body rests after the landing, in its shares (the rule before): the middle struck too
    before, _ = _struck(normal, X, Y, load, np.zeros((5, 2)), rested)
    np.testing.assert_allclose(before[2], [4.8, 6.4, 4.8])
    np.testing.assert_allclose(out.sum(axis=1), before.sum(axis=1))  # the same impulse either way


def test_the_landing_points_share_by_the_lever_rule() -> None:
    # a moment of 2 N m about the origin with the 6 N impact: the ends take 10 N together, their
    # moment 2 + 0 (the middle's 4 N at X = 0 moved onto them has none): 4 and 6 N above their 3 N
    normal, ident, supports, X, Y, load = _landing()
    events, windows = [(2, 2)], [[Window(2, 3, 1.0)]]
    moment = np.zeros((5, 2))
    moment[2, 0] = 2.0
    out, bad = _strike(normal, X, Y, load, moment, _landed(normal, events, windows, 2, ident, supports),
                       _landed(normal, events, windows, 2)[0])
    assert bad.size == 0
    np.testing.assert_allclose(out[2], [3.0 + 4.0, 0.0, 3.0 + 6.0])


def test_landing_points_that_cannot_balance_the_impact_leave_it_where_the_body_rests() -> None:
    # only the point at X = 1 is new; a centred impact would need the floor to pull at it: the
    # impact is struck where the body rests after the landing (all three), nothing lifted
    normal, ident, supports, X, Y, load = _landing()
    supports = supports.copy()
    supports[:2] = [0, 1, -1]
    events, windows = [(2, 2)], [[Window(2, 3, 1.0)]]
    rested = _landed(normal, events, windows, 2)[0]
    out, bad = _strike(normal, X, Y, load, np.zeros((5, 2)), _landed(normal, events, windows, 2, ident, supports),
                       rested)
    assert bad.size == 0
    np.testing.assert_allclose(out, _struck(normal, X, Y, load, np.zeros((5, 2)), rested)[0])


def test_no_new_point_lifts_nothing() -> None:
    normal, ident = _landing()[:2]
    supports = np.array([[0, 1, 2]] * 5)  # the same supports before and after the kink
    pattern, lifted = _landed(normal, [(2, 2)], [[Window(2, 3, 1.0)]], 2, ident, supports)
    assert lifted is None
    np.testing.assert_allclose(pattern, _landed(normal, [(2, 2)], [[Window(2, 3, 1.0)]], 2)[0])

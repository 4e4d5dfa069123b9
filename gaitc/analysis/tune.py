"""``gaitc tune``: the value of one gait key, within an interval, that passes every check best.

The chapter's advice (section 3.2): where the floor grips hard and the joint torque exceeds the
motor's, raise the initial winding angle alpha until the torque fits. Here that is a search:

1. scan the interval on an even grid (``points`` values, both ends included), compiling and checking
   each (on all cores, through the sweep runner);
2. among the values that pass, take the best by the goal: ``margin``, the largest worst torque
   margin ``min_j (limit_j - peak_j) / limit_j``; or ``speed``, the largest distance per second;
3. find the edges of the passing stretch around it by bisection, down to ``tolerance``: the bound
   that passes and the value just outside it that does not (unless the edge is the interval's end);
4. for ``margin``, refine the best value by a golden-section search between its grid neighbours
   (the margin is smooth in most keys; any point that fails counts as worst).

Every value reported has been compiled and checked; the value written to the tuned gait file is
the reported one, printed with enough digits to read back the same.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from gaitc.analysis.evaluate import Row, Setup, evaluate_group
from gaitc.analysis.grid import Axis
from gaitc.analysis.runner import run_sweep
from gaitc.errors import InputError

GOALS = ("margin", "speed")
_GOLDEN = (math.sqrt(5) - 1) / 2


@dataclass
class TuneResult:
    """What tune found (SI values).

    value: the best passing value (None when nothing in the interval passes), with its ``row``.
    passes: (low, high) the passing stretch around ``value`` found by bisection.
    fails_below / fails_above: the nearest failing values found just outside it (None when the
    stretch reaches that end of the interval), with their rows.
    scan: the rows of the grid scan, evaluations: how many compiles + checks were made.
    """

    key: str
    label: str
    dimension: str
    goal: str
    interval: tuple[float, float]
    value: float | None = None
    row: Row | None = None
    passes: tuple[float, float] | None = None
    fails_below: float | None = None
    fails_above: float | None = None
    below_row: Row | None = None
    above_row: Row | None = None
    scan: list[Row] = field(default_factory=list)
    evaluations: int = 0
    tolerance: float = 0.0

    @property
    def ok(self) -> bool:
        return self.value is not None


def score(row: Row, goal: str) -> float:
    """How good a passing row is for ``goal`` (failing rows: -inf)."""
    if not row.ok or row.error is not None:
        return -math.inf
    value = row.worst_margin if goal == "margin" else row.speed
    return value if math.isfinite(value) else -math.inf


def round_value(value: float, dimension: str) -> float:
    """``value`` as it will be written (9 significant digits in the unit written)."""
    from gaitc.files.units import parse_quantity

    return parse_quantity(value_text(value, dimension), dimension)


def value_text(value: float, dimension: str) -> str:
    """The YAML text of a tuned value: degrees for angles, SI units otherwise."""
    from gaitc.files.units import SI_NAME

    if dimension == "angle":
        return f"{math.degrees(value):.9g}deg"
    if dimension == "number":
        return f"{value:.9g}"
    return f"{value:.9g} {SI_NAME[dimension]}"


class _Evaluator:
    """Compile + check one value at a time, remembering every row."""

    def __init__(self, setup: Setup, key: str, label: str, dimension: str) -> None:
        self.setup, self.key, self.label, self.dimension = setup, key, label, dimension
        self.rows: dict[float, Row] = {}

    def __call__(self, value: float) -> Row:
        value = round_value(value, self.dimension)
        if value not in self.rows:
            point = (0, {self.label: value}, {self.key: value})
            self.rows[value] = evaluate_group(self.setup, [point])[0][1]
        return self.rows[value]


def _bisect(ev: _Evaluator, good: float, bad: float, tol: float) -> tuple[float, float]:
    """(last passing, first failing) between a passing and a failing value, |gap| <= tol."""
    while abs(bad - good) > tol:
        mid = round_value(0.5 * (good + bad), ev.dimension)
        if mid in (good, bad):
            break
        if ev(mid).ok:
            good = mid
        else:
            bad = mid
    return good, bad


def _golden(ev: _Evaluator, lo: float, hi: float, goal: str, tol: float) -> None:
    """Golden-section search for the best score in [lo, hi] (every point evaluated is kept)."""
    a, b = lo, hi
    c, d = b - _GOLDEN * (b - a), a + _GOLDEN * (b - a)
    fc, fd = score(ev(c), goal), score(ev(d), goal)
    while b - a > tol:
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - _GOLDEN * (b - a)
            fc = score(ev(c), goal)
        else:
            a, c, fc = c, d, fd
            d = a + _GOLDEN * (b - a)
            fd = score(ev(d), goal)


def tune(
    setup: Setup,
    key: str,
    label: str,
    dimension: str,
    interval: tuple[float, float],
    *,
    goal: str = "margin",
    points: int = 17,
    tolerance: float | None = None,
    jobs: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> TuneResult:
    """Search ``interval`` of gait key ``key`` (SI) for the best passing value (see module notes)."""
    if goal not in GOALS:
        raise InputError(f"--goal must be one of {', '.join(GOALS)}, not {goal!r}")
    if points < 2:
        raise InputError(f"--points must be at least 2, got {points}")
    lo, hi = interval
    tol = tolerance if tolerance is not None else (hi - lo) / 1000.0
    if not tol > 0:
        raise InputError(f"--tolerance must be greater than zero, got {tol:g}")
    ev = _Evaluator(replace(setup, series=()), key, label, dimension)
    grid_values = tuple(round_value(lo + (hi - lo) * k / (points - 1), dimension) for k in range(points))
    axis = Axis(key, dimension, grid_values, label)
    scan = run_sweep(ev.setup, [axis], jobs=jobs, progress=progress)
    for v, row in zip(grid_values, scan, strict=True):
        ev.rows[v] = row
    result = TuneResult(key, label, dimension, goal, (lo, hi), scan=scan, tolerance=tol)
    scores = [score(r, goal) for r in scan]
    best = max(range(points), key=lambda i: scores[i])
    if scores[best] == -math.inf:
        result.evaluations = len(ev.rows)
        return result
    # the passing stretch around the best grid value, edges by bisection
    i = best
    while i > 0 and scan[i - 1].ok:
        i -= 1
    k = best
    while k < points - 1 and scan[k + 1].ok:
        k += 1
    low, below = grid_values[i], None
    if i > 0:
        low, below = _bisect(ev, grid_values[i], grid_values[i - 1], tol)
    high, above = grid_values[k], None
    if k < points - 1:
        high, above = _bisect(ev, grid_values[k], grid_values[k + 1], tol)
    if goal == "margin":
        a = max(low, grid_values[max(best - 1, 0)])
        b = min(high, grid_values[min(best + 1, points - 1)])
        if b > a:
            _golden(ev, a, b, goal, tol)
    inside = {v: r for v, r in ev.rows.items() if low <= v <= high}
    value = max(inside, key=lambda v: (score(inside[v], goal), -abs(v - grid_values[best])))
    result.value, result.row = value, ev.rows[value]
    result.passes = (low, high)
    result.fails_below, result.fails_above = below, above
    result.below_row = ev.rows.get(below) if below is not None else None
    result.above_row = ev.rows.get(above) if above is not None else None
    result.evaluations = len(ev.rows)
    return result


def tuned_document(gait_file, overrides: dict[str, object]):
    """The gait file's mapping with ``overrides`` (dotted keys, YAML-style values) applied, and the
    motion keys they contradict removed (as the sweep does)."""
    from gaitc.analysis.evaluate import _without_conflicts
    from gaitc.gait.plan import apply_overrides

    doc = _without_conflicts(gait_file.doc, overrides)
    return apply_overrides(doc, overrides)

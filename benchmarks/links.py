"""The torque estimator's cost per link-step from 8 to 1024 links (issue 14 item 2: flat within 2x).

    python benchmarks/links.py [--quick] [--waves]

Planar serpenoid bodies (pitch joints, 0.1 m links of 0.1 kg, ds/dt 0.2 m/s, 100 Hz) of 8 ... 1024
links, K = 2 waves over the body (the goal's family, as benchmarks/estimator.py), with the number
of steps chosen to keep links x steps near 2.6e5 (at least 250 steps). ``--waves`` adds a second
family with the same local shape at every size (a wave every 8 links: a long body then rests on
many troughs at once, dozens of loaded points). Each row is the best process CPU time of a few
estimates (single-threaded BLAS); the columns give the ns per link-step, its ratio to the cheapest
row, and the part of it spent in the normal-force split (``gaitc.dynamics.normals.split_planar``,
timed by wrapping it). ``links_table()`` returns the rows for a combined report; the goal is a
spread (max / min per link-step) of at most 2.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

LINKS = (8, 16, 32, 64, 65, 128, 256, 512, 1024)
LINK_STEPS = 256_000
GOAL_SPREAD = 2.0


def body(n: int, steps: int, waves: float = 2.0):
    """A planar serpenoid body of n links and its trajectory of ``steps`` samples at 100 Hz."""
    from tests._dynamics_support import make_profile, serpenoid, trajectory

    prof = make_profile(["pitch"] * (n - 1), name=f"wave{n}")
    t = np.arange(steps) / 100.0
    s = 0.2 * t
    return trajectory(prof, t, serpenoid(s, np.pi / 6, waves, n, 0.1 * n), s), prof


class _SplitClock:
    """Process CPU time spent in the estimator's planar normal-force split while in use."""

    def __init__(self):
        import gaitc.dynamics.estimator as est

        self.module, self.inner, self.spent = est, est.split_planar, 0.0

    def __enter__(self):
        def timed(*args, **kwargs):
            c0 = time.process_time()
            try:
                return self.inner(*args, **kwargs)
            finally:
                self.spent += time.process_time() - c0

        self.module.split_planar = timed
        return self

    def __exit__(self, *exc):
        self.module.split_planar = self.inner


def _best(fn, repeat: int, clock: _SplitClock | None = None) -> tuple[float, float]:
    """Best process CPU time (s) of ``repeat`` calls, and the split's part of that call."""
    out = []
    for _ in range(repeat):
        if clock is not None:
            clock.spent = 0.0
        c0 = time.process_time()
        fn()
        out.append((time.process_time() - c0, clock.spent if clock is not None else 0.0))
    return min(out)


def links_table(links=LINKS, link_steps: int = LINK_STEPS, repeat: int = 3,
                waves: float | None = 2.0) -> list[tuple[int, int, float]]:
    """(links, steps, CPU s per estimate) for each body size (waves None: a wave every 8 links)."""
    return [row[:3] for row in _table(links, link_steps, repeat, waves, split=False)]


def _table(links, link_steps: int, repeat: int, waves: float | None, split: bool):
    from gaitc.dynamics import Environment, estimate

    env = Environment(0.3, g=9.8)
    rows = []
    for n in links:
        traj, prof = body(n, max(250, link_steps // n), n / 8 if waves is None else waves)
        estimate(traj, prof, env)  # warm up
        run = lambda traj=traj, prof=prof: estimate(traj, prof, env)  # noqa: E731
        if split:
            with _SplitClock() as clock:
                cpu, part = _best(run, repeat, clock)
        else:
            cpu, part = _best(run, repeat)
        rows.append((n, traj.samples, cpu, part))
    return rows


def spread(rows: list[tuple[int, int, float]]) -> float:
    """max / min of the CPU time per link-step over the rows."""
    per = [cpu / (n * T) for n, T, cpu, *_ in rows]
    return max(per) / min(per)


def _print(title: str, rows) -> None:
    base = min(cpu / (n * T) for n, T, cpu, _ in rows)
    print(f"{title}\n")
    print("| links | steps | CPU ms | ns per link-step | vs cheapest | of which the split |")
    print("|---|---|---|---|---|---|")
    for n, T, cpu, part in rows:
        per = cpu / (n * T)
        print(f"| {n} | {T} | {1e3 * cpu:.0f} | {1e9 * per:.0f} | {per / base:.2f}x | {1e9 * part / (n * T):.0f} |")
    s = spread(rows)
    splits = [part / (n * T) for n, T, _, part in rows]
    verdict = "met" if s <= GOAL_SPREAD else "NOT met"
    print(f"\nspread (max / min per link-step) {s:.2f}x, goal <= {GOAL_SPREAD:g}x: {verdict}; "
          f"the split alone {max(splits) / min(splits):.2f}x\n")


def main() -> None:
    quick = "--quick" in sys.argv
    from gaitc._heap import keep_freed_memory

    keep_freed_memory()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs\n")
    steps, repeat = (LINK_STEPS // 4, 1) if quick else (LINK_STEPS, 3)
    _print("K = 2 waves over the body (the goal)", _table(LINKS, steps, repeat, 2.0, split=True))
    if "--waves" in sys.argv:
        _print("a wave every 8 links", _table(LINKS, steps, repeat, None, split=True))


if __name__ == "__main__":
    main()

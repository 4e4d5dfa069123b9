"""The torque estimator's cost per link-step from 8 to 1024 links (issue 14 item 2: flat within 2x).

    python benchmarks/links.py [--quick]

Planar serpenoid bodies (pitch joints, K = 2 waves over the body, 0.1 m links of 0.1 kg, ds/dt
0.2 m/s, 100 Hz) of 8 ... 1024 links, with the number of steps chosen to keep links x steps near
2.6e5 (at least 250 steps). Each row is the best process CPU time of a few estimates (single-threaded
BLAS); the last columns are the ns per link-step and its ratio to the cheapest row. ``links_table()``
returns the rows for a combined benchmark report; the goal is a spread (max / min) of at most 2.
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


def body(n: int, steps: int):
    """A planar serpenoid body of n links and its trajectory of ``steps`` samples at 100 Hz."""
    from tests._dynamics_support import make_profile, serpenoid, trajectory

    prof = make_profile(["pitch"] * (n - 1), name=f"wave{n}")
    t = np.arange(steps) / 100.0
    s = 0.2 * t
    return trajectory(prof, t, serpenoid(s, np.pi / 6, 2, n, 0.1 * n), s), prof


def _best_cpu(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        c0 = time.process_time()
        fn()
        out.append(time.process_time() - c0)
    return min(out)


def links_table(links=LINKS, link_steps: int = LINK_STEPS, repeat: int = 3) -> list[tuple[int, int, float]]:
    """(links, steps, CPU s per estimate) for each body size."""
    from gaitc.dynamics import Environment, estimate

    env = Environment(0.3, g=9.8)
    rows = []
    for n in links:
        traj, prof = body(n, max(250, link_steps // n))
        estimate(traj, prof, env)  # warm up
        cpu = _best_cpu(lambda traj=traj, prof=prof: estimate(traj, prof, env), repeat)
        rows.append((n, traj.samples, cpu))
    return rows


def spread(rows: list[tuple[int, int, float]]) -> float:
    """max / min of the CPU time per link-step over the rows."""
    per = [cpu / (n * T) for n, T, cpu in rows]
    return max(per) / min(per)


def main() -> None:
    quick = "--quick" in sys.argv
    from gaitc._heap import keep_freed_memory

    keep_freed_memory()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs\n")
    rows = links_table(link_steps=LINK_STEPS // 4 if quick else LINK_STEPS, repeat=1 if quick else 3)
    base = min(cpu / (n * T) for n, T, cpu in rows)
    print("| links | steps | CPU ms | ns per link-step | vs cheapest |")
    print("|---|---|---|---|---|")
    for n, T, cpu in rows:
        per = cpu / (n * T)
        print(f"| {n} | {T} | {1e3 * cpu:.0f} | {1e9 * per:.0f} | {per / base:.2f}x |")
    s = spread(rows)
    verdict = "met" if s <= GOAL_SPREAD else "NOT met"
    print(f"\nspread (max / min per link-step) {s:.2f}x, goal <= {GOAL_SPREAD:g}x: {verdict}")


if __name__ == "__main__":
    main()

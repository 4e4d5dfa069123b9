"""Torque estimator throughput, and the whole ``gaitc check`` of the chapter's case against its target.

    python benchmarks/estimator.py

Part 1: link-steps per second (links x samples / CPU time) for the chapter's section 3.2 body
(16 links, 32 s at 100 Hz, eq. 31 motion), the same motion sampled 4x as often (400 Hz: cost
linear in steps), and planar serpenoid bodies of 100, 1000 and 10000 links (K = 2 waves, 0.1 m
links, ds/dt 0.2 m/s) with the number of steps chosen to keep links x steps near 3.2e5.

Part 2: ``gaitc check sim16-wave`` (run_checks: limits, kinematics, self-collision, line budget,
estimator) in CPU ms, split by stage, with the ratio to issue 3's target of 50 ms.

Times are the best of several runs of process CPU time (single-threaded BLAS), so a busy shared
machine inflates them less than wall clock; the load average is printed. The heap is set up as
``gaitc`` sets it (``gaitc._heap``: freed memory kept for reuse); ``--default-malloc`` leaves
glibc's defaults (each large temporary mapped and unmapped again: ~8 ms more on the check).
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

from gaitc.dynamics import Environment, estimate
from tests._dynamics_support import chapter_case, make_profile, serpenoid, trajectory

TARGET_MS = 50.0


def body(n: int, steps: int):
    prof = make_profile(["pitch"] * (n - 1), name=f"wave{n}")
    t = np.arange(steps) / 100.0
    s = 0.2 * t
    return trajectory(prof, t, serpenoid(s, np.pi / 6, 2, n, 0.1 * n), s), prof


def best_cpu(fn, repeat: int) -> float:
    """Best process CPU time (s) of ``repeat`` calls."""
    out = []
    for _ in range(repeat):
        c0 = time.process_time()
        fn()
        out.append(time.process_time() - c0)
    return min(out)


def throughput() -> None:
    env = Environment(0.3, g=9.8)
    cases = [("chapter 3.2 (16 links, 32 s @ 100 Hz)", *chapter_case())]
    cases.append(("same motion @ 400 Hz (4x the steps)", *chapter_case(rate=400.0)))
    for n in (100, 1000, 10000):
        cases.append((f"{n} links", *body(n, max(32, 320000 // n))))
    print("| case | links | steps | link-steps | CPU ms | link-steps/s | ns per link-step |")
    print("|---|---|---|---|---|---|---|")
    base = None
    for name, traj, prof in cases:
        estimate(traj, prof, env)  # warm up
        n, T = len(prof.links), traj.samples
        cpu = best_cpu(lambda traj=traj, prof=prof: estimate(traj, prof, env), 5 if n * T < 1e6 else 2)
        per = 1e9 * cpu / (n * T)
        base = base or per
        print(f"| {name} | {n} | {T} | {n * T} | {1e3 * cpu:.1f} | {n * T / cpu:.3g} | {per:.0f} ({per / base:.2f}x) |")


def check_total() -> None:
    from gaitc.check import run_checks
    from gaitc.check.budget import check_budget
    from gaitc.check.collision import check_collisions
    from gaitc.check.limits import check_limits
    from gaitc.dynamics.kinematics import link_frames
    from gaitc.gait.compiler import compile_gait

    traj, profile = compile_gait("sim16-wave")
    env = Environment.from_meta(traj.meta)
    frames = link_frames(profile, traj.angles)
    stages = {
        "limits": lambda: check_limits(traj, profile),
        "kinematics": lambda: link_frames(profile, traj.angles),
        "self-collision": lambda: check_collisions(profile, frames.R, frames.p, traj.time),
        "line budget": lambda: check_budget(profile, traj.rate),
        "torque estimator": lambda: estimate(traj, profile, env),
    }
    run_checks(traj, profile)  # warm up
    total = best_cpu(lambda: run_checks(traj, profile), 15)
    print(f"\ngaitc check sim16-wave ({traj.samples} steps x {len(profile.links)} links), CPU ms "
          f"(stages best of 7, the whole check best of 15):")
    for name, fn in stages.items():
        print(f"  {name:18s} {1e3 * best_cpu(fn, 7):7.1f}")
    ratio = 1e3 * total / TARGET_MS
    print(f"  {'run_checks (all)':18s} {1e3 * total:7.1f}  -> {ratio:.2f}x the {TARGET_MS:g} ms target")
    first = [first_call() for _ in range(3)]
    print(f"  first run_checks in a fresh process (imports excluded; its memory faulted in for the first "
          f"time): {', '.join(f'{x:.1f}' for x in first)} ms")


FIRST_CALL = """
import sys, time
sys.path.insert(0, {root!r})
from gaitc._heap import keep_freed_memory
keep_freed_memory()
from gaitc.check import run_checks
from gaitc.gait.compiler import compile_gait
import gaitc.check.collision, gaitc.dynamics, gaitc.targets.budget
traj, profile = compile_gait("sim16-wave")
t0 = time.process_time()
run_checks(traj, profile)
print(1e3 * (time.process_time() - t0))
"""


def first_call() -> float:
    """CPU ms of the first ``run_checks`` of the chapter case in a new interpreter (as one ``gaitc
    check`` runs it): the steady figure plus the cost of touching its memory for the first time."""
    import subprocess

    root = str(Path(__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", FIRST_CALL.format(root=root)], capture_output=True, text=True,
                         check=True, env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    if "--default-malloc" not in sys.argv:  # as ``gaitc`` runs (gaitc.cli.main)
        from gaitc._heap import keep_freed_memory

        keep_freed_memory()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs\n")
    throughput()
    check_total()


if __name__ == "__main__":
    main()

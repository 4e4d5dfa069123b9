"""Where the time of ``gaitc check`` goes, stage by stage, on the chapter's cases.

    python benchmarks/check_stages.py

Prints the median of several runs per stage (limits, forward kinematics, self-collision, line
budget, the torque estimator, the whole run_checks) and the self-collision cost for chains of 16,
64, 256 and 1024 links: per (pair x step), which falls as the broad phase drops the pairs far
apart, and per (link x step), which stays near flat (the cost grows with the rows that come close).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gaitc.check import run_checks
from gaitc.check.budget import check_budget
from gaitc.check.collision import check_collisions, nonadjacent_pairs
from gaitc.check.limits import check_limits
from gaitc.dynamics import estimate
from gaitc.dynamics.environment import Environment
from gaitc.dynamics.kinematics import link_frames
from gaitc.gait.compiler import compile_gait
from gaitc.types import Controller, Joint, Link, Profile, Servo


def median_ms(fn, runs: int = 5) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def stages(gait: str) -> None:
    traj, profile = compile_gait(gait)
    frames = link_frames(profile, traj.angles)
    env = Environment(friction=0.3)
    rows = {
        "limits": lambda: check_limits(traj, profile),
        "kinematics": lambda: link_frames(profile, traj.angles),
        "self-collision": lambda: check_collisions(profile, frames.R, frames.p, traj.time),
        "line budget": lambda: check_budget(profile, traj.rate),
        "estimator": lambda: estimate(traj, profile, env),
        "run_checks (all)": lambda: run_checks(traj, profile),
    }
    print(f"{gait} on {profile.name}: {traj.samples} steps x {len(profile.links)} links")
    for name, fn in rows.items():
        print(f"  {name:18s} {median_ms(fn):8.1f} ms")


def chain(n: int) -> Profile:
    servo = Servo((-1.6, 1.6), 5.0, 1.0, 0.8)
    links = tuple(Link(f"l{k}", 0.07, 0.1, (0.07, 0.033, 0.055), (1e-5, 1e-5, 1e-5)) for k in range(n))
    joints = tuple(Joint(f"j{k}", "pitch" if k % 2 == 0 else "yaw", servo) for k in range(n - 1))
    return Profile(f"chain-{n}", "benchmark", links, joints,
                   Controller("mini-ssc", 9600, 30.0, channels=tuple(range(n - 1))))


def collision_scaling() -> None:
    print("self-collision cost (pitch/yaw wave, 400 steps):")
    base = None
    for n in (16, 64, 256, 1024):
        p = chain(n)
        t = np.arange(400) / 100.0
        k = np.arange(n - 1)
        q = 0.4 * np.sin(2 * np.pi * (0.5 * t[:, None] + k[None, :] / 8.0))
        f = link_frames(p, q)
        ms = median_ms(lambda p=p, f=f, t=t: check_collisions(p, f.R, f.p, t), runs=3)
        cells = len(nonadjacent_pairs(n)) * len(t)
        ns = 1e6 * ms / cells
        per_link = 1e6 * ms / (n * len(t))
        base = base or ns
        print(f"  {n:4d} links: {ms:8.1f} ms, {cells:>11,d} pair-steps, {ns:6.1f} ns per pair-step "
              f"(x{ns / base:.2f} of 16 links), {per_link:6.0f} ns per link-step")


if __name__ == "__main__":
    stages("sim16-wave")
    stages("curved-rolling")
    collision_scaling()

"""How fast each target renders a long sequence, and what share of it is calibration.

    python benchmarks/targets.py [--writers]

``--writers`` (or ``writer_figures()``): the json and csv writers' joint-samples per second of CPU
time, streamed to /dev/null as ``gaitc compile -o`` writes them, beside the goal (5 M/s, issue 14)
and beside the writers they replaced (``json.dumps`` of lists, ``np.savetxt``) measured in the same
run, with the peak memory of the streamed write (tracemalloc).

A 20 000-frame, 8-joint sequence (11 minutes at 30 Hz) is rendered by every target that fits it;
prints the median of 3 runs, frames per second, bytes written, and the ratio of the whole render to
the vectorised calibration alone (the rest is per-frame byte packing in Python).
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gaitc.targets import calibration, get_target
from gaitc.types import Controller, Joint, JointInfo, Link, Profile, Provenance, Servo, Ticks, Trajectory

FRAMES, JOINTS, RATE = 20_000, 8, 30.0
DEG = math.pi / 180


def profile(servo: Servo, channels: list[int], protocol: str, model: str | None = None) -> Profile:
    links = tuple(Link(f"l{k}", 0.07, 0.1, (0.07, 0.03, 0.03), (1e-5, 1e-5, 1e-5)) for k in range(JOINTS + 1))
    joints = tuple(Joint(f"j{k + 1}", "pitch", servo) for k in range(len(channels)))
    controller = Controller(protocol, 115200, RATE, model=model, channels=tuple(channels))
    return Profile("bench", "", links, joints, controller)


def median_time(fn, runs: int = 3) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


WRITER_GOAL = 5e6  # joint-samples/s, issue 14


def _cpu(fn, runs: int = 3) -> float:
    times = []
    for _ in range(runs):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return statistics.median(times)


def writer_figures(samples: int = 200_000, joints: int = 8) -> list[tuple[str, float, float, float, float]]:
    """Per writer (json, csv): (name, M joint-samples/s streamed, goal M/s, x the old writer, peak MB)."""
    import io
    import json
    import tracemalloc

    from gaitc.targets import csv_file, json_file

    t = np.arange(samples) / 1000.0
    angles = 0.5 * np.sin(2 * math.pi * 0.5 * t[:, None] + np.arange(joints)[None, :])
    traj = Trajectory(t, angles, tuple(JointInfo(f"j{k + 1}", "pitch") for k in range(joints)), 1000.0,
                      Provenance("bench", "0" * 16, "bench", "0" * 16))
    prof = profile(Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, pulse=(500.0, 2500.0)), list(range(joints)),
                   "maestro", "mini12")
    cut = Trajectory(t[:20_000], angles[:20_000], traj.joints, traj.rate, traj.provenance)

    def old_json() -> None:
        json.dumps({"time": cut.time.tolist(), "angles": cut.angles.tolist()}, separators=(",", ":"))

    def old_csv() -> None:
        np.savetxt(io.StringIO(), np.column_stack([cut.time, cut.angles]), delimiter=",", fmt="%.12g")

    def drain(chunks) -> None:
        for _ in chunks:
            pass

    rows = []
    for name, module, old in (("json", json_file, old_json), ("csv", csv_file, old_csv)):
        new = _cpu(lambda m=module: drain(m.stream(traj, prof)))
        before = _cpu(old)
        tracemalloc.start()
        drain(module.stream(traj, prof))
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        rate = samples * joints / new
        rows.append((name, rate / 1e6, WRITER_GOAL / 1e6, rate / (cut.samples * joints / before), peak / 2**20))
    return rows


def print_writers() -> None:
    print("streamed writers (CPU time):")
    for name, rate, goal, ratio, peak in writer_figures():
        verdict = "ok" if rate >= goal else "BELOW GOAL"
        print(f"  {name:<5} {rate:6.2f} M joint-samples/s (goal >= {goal:g}: {verdict}); {ratio:4.1f}x the old "
              f"writer in this run; peak {peak:.1f} MB while streaming 1.6 M joint-samples")


def main() -> None:
    if "--writers" in sys.argv:
        print_writers()
        return
    rc = profile(Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, pulse=(500.0, 2500.0)), list(range(JOINTS)),
                 "maestro", "mini12")
    bus = profile(Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(2048, 4096, 0, 4095)),
                  list(range(1, JOINTS + 1)), "dynamixel2")
    ax = profile(Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(512, 1228.8, 0, 1023)),
                 list(range(1, JOINTS + 1)), "dynamixel1")
    lx = profile(Servo((-90 * DEG, 90 * DEG), 5.0, 1.0, 0.8, ticks=Ticks(500, 1500, 0, 1000)),
                 list(range(1, JOINTS + 1)), "lx16a")
    t = np.arange(FRAMES) / RATE
    angles = 80 * DEG * np.sin(2 * math.pi * 0.5 * t[:, None] + np.arange(JOINTS)[None, :])
    traj = Trajectory(t, angles, tuple(JointInfo(f"j{k + 1}", "pitch") for k in range(JOINTS)), RATE,
                      Provenance("bench", "0" * 16, "bench", "0" * 16))
    print(f"{FRAMES} frames x {JOINTS} joints")
    print(f"{'target':<15}{'median s':>10}{'frames/s':>12}{'bytes':>10}{'x calibration':>15}")
    cases = [("maestro", rc, "qus"), ("pololu", rc, "qus"), ("mini-ssc", rc, "ssc"), ("ssc32", rc, "us"),
             ("dynamixel2", bus, "ticks"), ("dynamixel1", ax, "ticks"), ("lx16a", lx, "ticks")]
    for name, prof, unit in cases:
        target = get_target(name)
        cal = median_time(lambda p=prof, u=unit: calibration.to_units(angles, p, u))
        total = median_time(lambda tg=target, p=prof: tg.render(traj, p))
        size = len(target.render(traj, prof))
        print(f"{name:<15}{total:>10.3f}{FRAMES / total:>12.0f}{size:>10}{total / cal:>15.0f}")
    short = Trajectory(t[:300], angles[:300], traj.joints, RATE, traj.provenance)
    for name in ("maestro-script", "arduino"):
        total = median_time(lambda n=name: get_target(n).render(short, rc))
        print(f"{name:<15}{total:>10.3f}{300 / total:>12.0f}{len(get_target(name).render(short, rc)):>10}"
              f"{'(300 frames)':>15}")
    print_writers()


if __name__ == "__main__":
    main()

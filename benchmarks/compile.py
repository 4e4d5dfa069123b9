"""Benchmark of the compiler (issue 2): joint-samples per second and `gaitc --help` start-up time.

    python benchmarks/compile.py

Cases: the chapter's 16-link, 32 s traveling wave at 100 Hz (the built-in sim16-wave), and a
1000-joint, 100k-sample gait. Targets: tens of millions of joint-samples per second; --help in
well under 0.3 s.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from gaitc.files.profile import load_profile
from gaitc.gait.compiler import compile_gait
from gaitc.gait.generate import generate
from gaitc.gait.plan import load_gait, resolve

BIG_PROFILE = """\
profile: bench-1000
description: 1000 pitch joints
links: {default: {length: 1 cm, mass: 10 g}, count: 1001}
joints: {axes: [%s]}
servo: {range: [-90deg, 90deg], pulse: [500 us, 2500 us], max_speed: 1000 deg/s, stall_torque: 1 N m}
controller: {protocol: maestro, baud: 115200, rate: 100 Hz}
"""
BIG_GAIT = """\
gait: bench
kind: traveling-wave
amplitude: 30deg
waves: 10
motion: {speed: 5 cm/s, duration: 99.999 s}
rate: 1000 Hz
"""


def best_of(func, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    profile = load_profile("chen2007-sim16")
    gait = load_gait("sim16-wave")
    plan = resolve(gait, profile)
    t = best_of(lambda: generate(plan, profile), 20)
    traj = generate(plan, profile)
    js = traj.angles.size
    print(f"sim16-wave: {traj.samples} samples x {len(traj.joints)} joints in {t * 1e3:.2f} ms "
          f"-> {js / t / 1e6:.1f} M joint-samples/s (generate only)")
    t_full = best_of(lambda: compile_gait("sim16-wave"), 5)
    print(f"sim16-wave: load + resolve + generate {t_full * 1e3:.1f} ms")

    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "p.yaml"
        p.write_text(BIG_PROFILE % ", ".join(["pitch"] * 1000))
        g = Path(tmp) / "g.yaml"
        g.write_text(BIG_GAIT)
        big_profile = load_profile(p)
        big_plan = resolve(load_gait(g), big_profile)
        t_big = best_of(lambda: generate(big_plan, big_profile), 3)
        big = generate(big_plan, big_profile)
        n = big.angles.size
        print(f"1000 joints x {big.samples} samples = {n / 1e6:.0f} M joint-samples in {t_big:.2f} s "
              f"-> {n / t_big / 1e6:.1f} M joint-samples/s ({big.angles.nbytes / 1e6:.0f} MB of angles)")
        del big

    runs = []
    for _ in range(7):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "gaitc", "--help"], check=True, capture_output=True)
        runs.append(time.perf_counter() - start)
    base = []
    for _ in range(7):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True, capture_output=True)
        base.append(time.perf_counter() - start)
    med, med_base = statistics.median(runs), statistics.median(base)
    print(f"gaitc --help: {med * 1e3:.0f} ms median of 7 (bare python start-up {med_base * 1e3:.0f} ms; "
          f"gaitc's own {max(med - med_base, 0) * 1e3:.0f} ms); target < 300 ms")


if __name__ == "__main__":
    main()

"""Sweep throughput: grid points (compile + full check) per second, one process vs every core.

    python benchmarks/sweep.py [POINTS]

Runs the chapter's 16-link case (sim16-wave, 32 s at 100 Hz, 15 joints) over an amplitude grid
(each point compiles its own trajectory) and over a friction grid (one compile per worker task,
the floor changes only the check), serially and with a process pool, and prints the wall time,
points per second and the speed-up. Wall-clock figures; they depend on how busy the machine is.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gaitc.analysis.evaluate import Setup
from gaitc.analysis.grid import Axis
from gaitc.analysis.runner import default_jobs, run_sweep
from gaitc.files.profile import load_profile
from gaitc.gait.plan import load_gait


def main() -> None:
    points = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    gait = load_gait("sim16-wave")
    setup = Setup(str(gait.path), load_profile("chen2007-sim16"))
    cores = default_jobs()
    grids = {
        "amplitude": Axis("amplitude", "angle",
                          tuple(math.radians(15 + 30 * k / (points - 1)) for k in range(points)), "amplitude"),
        "friction": Axis("environment.friction", "number",
                         tuple(0.1 + 0.8 * k / (points - 1) for k in range(points)), "friction"),
    }
    print(f"sim16-wave (3201 samples x 15 joints), {points} points, {cores} core(s) available")
    print(f"{'grid':<10} {'jobs':>4} {'wall s':>8} {'points/s':>9} {'speed-up':>9}")
    for name, axis in grids.items():
        base = None
        for jobs in sorted({1, cores}):
            t0 = time.perf_counter()
            rows = run_sweep(setup, [axis], jobs=jobs)
            wall = time.perf_counter() - t0
            assert len(rows) == points
            base = base or wall
            print(f"{name:<10} {jobs:>4} {wall:>8.2f} {points / wall:>9.2f} {base / wall:>8.2f}x")


if __name__ == "__main__":
    main()

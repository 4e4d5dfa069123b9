"""The chapter's claims, checked in MuJoCo (needs the sim extra). Prints the figures that
docs/simulation.md quotes, each with the gaitc command that reproduces it.

    python benchmarks/sim_claims.py

Also: the time-step study (1 ms vs 0.5 ms) and the estimator-vs-simulation ratio on slow gaits.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from gaitc.gait.compiler import compile_gait
from gaitc.sim.mjcf import Bar, SimSettings
from gaitc.sim.run import simulate


def sim(gait: str, settings: SimSettings | None = None, bars=(), toward="auto", estimate=False, **ov):
    duration = ov.pop("duration", None)
    traj, profile = compile_gait(gait, duration=duration, overrides=ov or None)
    return simulate(traj, profile, settings or SimSettings(), bars=bars, toward=toward, estimate=estimate)


def peaks(r) -> str:
    return " ".join(f"{j.peak_torque:.2f}" for j in r.joints)


def main() -> None:
    t0 = time.perf_counter()
    print("# curved rolling over an 8 cm bar (chapter: crosses at about 4 cm/s)")
    print("  gaitc simulate curved-rolling --obstacle-height 8cm")
    r = sim("curved-rolling", bars=(Bar(0.08, 0.03),))
    b = r.bars[0]
    print(f"  crossed {b.crossed}, touched {b.touched}, side {b.side}, speed {100 * r.speed:.1f} cm/s, "
          f"saturated joints {sum(j.saturated for j in r.joints)}, lost tracking "
          f"{sum(j.lost_tracking for j in r.joints)}, self-contacts "
          f"{[(c.name_a, c.name_b) for c in r.self_contacts]}")
    free = sim("curved-rolling")
    print(f"  without the bar: forward {free.forward:.3f} m, lateral {free.lateral:.3f} m, "
          f"{100 * free.speed:.1f} cm/s")

    print("\n# flapping translates laterally")
    print("  gaitc simulate flapping")
    r = sim("flapping")
    print(f"  forward {r.forward:.3f} m, lateral {r.lateral:.3f} m in {r.duration:g} s "
          f"({100 * abs(r.lateral) / r.duration:.1f} cm/s sideways), heading change "
          f"{math.degrees(r.heading_change):.1f} deg")

    print("\n# linear rolling rolls with almost every joint touching")
    print("  gaitc simulate linear-rolling")
    r = sim("linear-rolling")
    print(f"  lateral {r.lateral:.3f} m, forward {r.forward:.3f} m; links touching on average "
          f"{r.mean_links_touching:.1f} of {len(r.floor_contact)}; per link "
          + " ".join(f"{100 * f:.0f}%" for f in r.floor_contact))
    for g in ("flapping", "curved-rolling"):
        o = sim(g)
        print(f"  (for comparison {g}: {o.mean_links_touching:.1f} links touching)")

    print("\n# traveling wave: more torque on mu = 0.7 than on mu = 0.3 (Fig. 8, section 3.3)")
    for gait in ("traveling-wave", "sim16-wave"):
        for mu in (0.1, 0.3, 0.5, 0.7):
            print(f"  gaitc simulate {gait} --friction {mu}")
            r = sim(gait, SimSettings(friction=mu))
            print(f"    peak torque per joint {peaks(r)}; max {max(j.peak_torque for j in r.joints):.3f} N m; "
                  f"forward {r.forward:.3f} m; E {r.energy_per_distance or float('nan'):.1f} J/m")

    print("\n# torque falls as alpha rises (Fig. 9, mu = 0.5)")
    for gait in ("traveling-wave", "sim16-wave"):
        for alpha in ("pi/12", "pi/6", "pi/4", "pi/3"):
            print(f"  gaitc simulate {gait} --friction 0.5 --set amplitude={alpha}")
            r = sim(gait, SimSettings(friction=0.5), amplitude=alpha)
            print(f"    max peak {max(j.peak_torque for j in r.joints):.3f} N m (per joint {peaks(r)}); "
                  f"forward {r.forward:.3f} m; saturated {sum(j.saturated for j in r.joints)}")

    print("\n# halving the time step (1 ms -> 0.5 ms)")
    for gait in ("traveling-wave", "flapping", "linear-rolling", "curved-rolling"):
        a = sim(gait, SimSettings())
        b = sim(gait, SimSettings(timestep=0.0005))
        dpk = max(abs(x.peak_torque - y.peak_torque) / max(y.peak_torque, 1e-9)
                  for x, y in zip(a.joints, b.joints, strict=True) if y.peak_torque > 0.05)
        dd = abs(a.distance - b.distance) / max(b.distance, 1e-9)
        print(f"  {gait:<15} distance {a.distance:.3f} vs {b.distance:.3f} m ({100 * dd:.1f} %), "
              f"worst sustained-peak change {100 * dpk:.1f} %")

    print("\n# simulated vs estimated sustained peak torque (stick friction), slow gaits")
    for gait, ov in (("traveling-wave", {"motion.frequency": "0.1Hz"}),
                     ("carpet-wave", {"motion.frequency": "0.1Hz"}),
                     ("sim16-wave", {"motion.accel": "0.02m/s^2"}),
                     ("flapping", {"motion.frequency": "0.1Hz"}),
                     ("linear-rolling", {"motion.frequency": "0.1Hz"})):
        r = sim(gait, estimate=True, **ov)
        ratios = np.array([j.ratio for j in r.joints if j.ratio is not None
                           and (j.estimated_peak_torque or 0) > 0.05])
        print(f"  {gait:<15} {ov}: ratio sim/est per joint "
              + " ".join(f"{x:.2f}" for x in ratios)
              + (f"; median {np.median(ratios):.2f}, worst {ratios[np.argmax(abs(ratios - 1))]:.2f}"
                 if ratios.size else ""))
    print(f"\n{time.perf_counter() - t0:.0f} s wall")


if __name__ == "__main__":
    main()

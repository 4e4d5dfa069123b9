"""Which lateral-rolling gaits cross which bars, in MuJoCo (needs the sim extra).

    python benchmarks/sim_rolling_search.py [--quick] [--jobs 2] [--json OUT]

1. The chapter's three rolling gaits as shipped (flapping, linear-rolling, curved-rolling): the
   highest bar each one crosses (bars 1 cm apart, bisection), and how fast it rolls without one.
2. A grid over amplitude, waves, frequency and floor friction for the lateral-rolling kind:
   the highest bar each setting crosses; the settings that cross 8 cm (the chapter's Fig. 13).
3. No rolling setting crosses 8 cm, so: the head-first alternative, a pitch traveling wave on the
   same robot over a bar across its path, over amplitude, frequency and friction.
4. Robustness of the best waves over 8 cm: crossing is sensitive to the exact contact history, so
   each candidate is rerun with other settle times (0.5, 1, 1.5 s) and bar gaps (3, 8 cm) on
   mu 0.3, 0.4, 0.5; the shipped gait (gaits/bar-wave.yaml) is the one that crosses every time
   on the lowest friction, then with the least torque.

A bar lies across the path parallel to the body, on the side the gait rolls to (found by a free
run first), 3 cm from the body; "crossed" means every link's centre ends beyond its far face.
Runs last 20 s of robot time at a 1 ms step; figures printed as tables.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

HEIGHTS_CM = list(range(1, 13))  # 1 .. 12 cm
DURATION = 20.0


def _side(forward: float, lateral: float) -> str:
    if abs(lateral) >= abs(forward):
        return "left" if lateral > 0 else "right"
    return "forward" if forward > 0 else "backward"


def evaluate(job: tuple[str, dict]) -> dict:
    """Free run, then the highest bar crossed (bisection over HEIGHTS_CM)."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.sim.mjcf import Bar, SimSettings
    from gaitc.sim.run import simulate

    gait, overrides = job
    settings = SimSettings(settle=0.5, friction=overrides.pop("friction", None))
    traj, profile = compile_gait(gait, duration=DURATION, overrides=overrides or None)
    free = simulate(traj, profile, settings, estimate=False)
    side = _side(free.forward, free.lateral)
    out = {"gait": gait, "overrides": overrides, "friction": free.settings["friction"],
           "speed": free.speed, "forward": free.forward, "lateral": free.lateral, "side": side,
           "saturated": sum(j.saturated for j in free.joints),
           "self_contact": len(free.self_contacts), "touching": free.mean_links_touching,
           "peak_torque": max(j.peak_torque for j in free.joints)}
    lo, hi = 0, len(HEIGHTS_CM)  # HEIGHTS_CM[:lo] crossed (assumed monotone), [hi:] not
    speed_at = {}
    while lo < hi:
        mid = (lo + hi) // 2
        h = HEIGHTS_CM[mid] / 100
        r = simulate(traj, profile, settings, bars=(Bar(h, 0.03),), toward=side, estimate=False)
        if r.bars[0].crossed:
            lo = mid + 1
            speed_at[HEIGHTS_CM[mid]] = r.bars[0].crossed_time
        else:
            hi = mid
    out["highest_bar_cm"] = HEIGHTS_CM[lo - 1] if lo else 0
    out["crossed_time"] = speed_at.get(out["highest_bar_cm"])
    return out


def evaluate_wave(job: tuple[str, dict]) -> dict:
    """A head-first traveling wave: the highest bar crossed (bar ahead of the head, 3 cm away)."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.sim.mjcf import Bar, SimSettings
    from gaitc.sim.run import simulate

    gait, overrides = job
    settings = SimSettings(settle=0.5, friction=overrides.pop("friction", None))
    traj, profile = compile_gait(gait, duration=30.0, overrides=overrides or None)
    free = simulate(traj, profile, settings, estimate=False)
    out = {"gait": gait, "overrides": overrides, "friction": free.settings["friction"], "speed": free.speed,
           "forward": free.forward, "lateral": free.lateral, "side": "forward",
           "saturated": sum(j.saturated for j in free.joints), "self_contact": len(free.self_contacts),
           "touching": free.mean_links_touching, "peak_torque": max(j.peak_torque for j in free.joints)}
    best, best_time, best_peak = 0, None, None
    for cm in (4, 6, 8, 10):
        r = simulate(traj, profile, settings, bars=(Bar(cm / 100, 0.03),), toward="forward", estimate=False)
        if not r.bars[0].crossed:
            break
        best, best_time, best_peak = cm, r.bars[0].crossed_time, max(j.peak_torque for j in r.joints)
        out["saturated_over_bar"] = sum(j.saturated for j in r.joints)
    out.update(highest_bar_cm=best, crossed_time=best_time, peak_torque_over_bar=best_peak)
    return out


def robustness(job: tuple[str, str, float, float, float]) -> tuple[tuple[str, str, float], bool, float]:
    """One rerun of a wave over an 8 cm bar: ((amplitude, frequency, mu), crossed, peak torque)."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.sim.mjcf import Bar, SimSettings
    from gaitc.sim.run import simulate

    amp, freq, mu, settle, gap = job
    traj, profile = compile_gait("traveling-wave", duration=30.0,
                                 overrides={"amplitude": amp, "motion.frequency": freq})
    r = simulate(traj, profile, SimSettings(friction=mu, settle=settle), bars=(Bar(0.08, gap),),
                 toward="forward", estimate=False)
    return (amp, freq, mu), r.bars[0].crossed, max(j.peak_torque for j in r.joints)


def _row(res: dict) -> str:
    ov = ", ".join(f"{k}={v}" for k, v in res["overrides"].items()) or "(as shipped)"
    return (f"{res['gait']:<15} {ov:<58} mu {res['friction']:<4g} {100 * res['speed']:5.1f} cm/s "
            f"{res['side']:<8} bar {res['highest_bar_cm']:>2} cm  sat {res['saturated']} self "
            f"{res['self_contact']} touching {res['touching']:.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small grid (a minute or two)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", help="write every result to this file")
    args = ap.parse_args()

    shipped = [(g, {}) for g in ("flapping", "linear-rolling", "curved-rolling")]
    if args.quick:
        amps, waves, freqs, mus = (30, 45), (0.75, 1.0), (0.3,), (0.3,)
    else:
        amps, waves, freqs, mus = (20, 30, 40, 50, 60), (0.5, 0.75, 1.0), (0.2, 0.3, 0.5), (0.3, 0.7)
    grid = [("curved-rolling", {"amplitude": f"{a}deg", "waves": k, "motion.frequency": f"{f}Hz",
                                "friction": mu})
            for a, k, f, mu in itertools.product(amps, waves, freqs, mus)]
    if args.quick:
        w_amps, w_freqs, w_mus = ("0.75rad", "0.9rad"), ("0.25Hz",), (0.5,)
    else:
        w_amps = ("0.6rad", "0.75rad", "0.85rad", "0.9rad", "0.95rad", "1.05rad")
        w_freqs, w_mus = ("0.15Hz", "0.2Hz", "0.25Hz", "0.3Hz"), (0.3, 0.4, 0.5)
    wave_grid = [("traveling-wave", {"amplitude": a, "motion.frequency": f, "friction": mu})
                 for a, f, mu in itertools.product(w_amps, w_freqs, w_mus)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        base = list(pool.map(evaluate, shipped))
        print("# 1. the shipped rolling gaits: highest bar crossed (1 cm steps), free rolling speed")
        for res in base:
            print(_row(res))
        results = list(pool.map(evaluate, grid))
        waves = list(pool.map(evaluate_wave, wave_grid))
    print(f"\n# 2. lateral-rolling grid ({len(grid)} settings): best first")
    results.sort(key=lambda r: (-r["highest_bar_cm"], r["saturated"], -r["speed"]))
    for res in results[:25]:
        print(_row(res))
    eight = [r for r in results if r["highest_bar_cm"] >= 8]
    print(f"\n{len(eight)} of {len(grid)} rolling settings cross an 8 cm bar; best bar "
          f"{results[0]['highest_bar_cm']} cm")
    print(f"\n# 3. head-first traveling wave ({len(wave_grid)} settings): those crossing 8 cm, least "
          "friction and torque first")
    waves.sort(key=lambda r: (-(r["highest_bar_cm"] >= 8), r["friction"], r["peak_torque_over_bar"] or 9))
    for res in waves[:20]:
        extra = (f"  over 8+ cm: crossed at {res['crossed_time']:.1f} s, peak {res['peak_torque_over_bar']:.2f} N m"
                 if res["highest_bar_cm"] >= 8 else "")
        print(_row(res) + extra)
    lowest = min((r["friction"] for r in waves if r["highest_bar_cm"] >= 8), default=None)
    print(f"\nlowest floor friction at which a wave crosses 8 cm (once): {lowest}")
    seen: list[tuple[str, str]] = []
    for r in waves:
        key = (r["overrides"]["amplitude"], r["overrides"]["motion.frequency"])
        if r["highest_bar_cm"] >= 8 and key not in seen:
            seen.append(key)
    seen = seen[: 2 if args.quick else 6]
    jobs = [(a, f, mu, settle, gap) for (a, f) in seen for mu in (0.3, 0.4, 0.5)
            for settle in (0.5, 1.0, 1.5) for gap in (0.03, 0.08)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        reruns = list(pool.map(robustness, jobs))
    tally: dict[tuple[str, str, float], list[tuple[bool, float]]] = {}
    for key, ok, peak in reruns:
        tally.setdefault(key, []).append((ok, peak))
    print("\n# 4. robustness over 8 cm (6 reruns each: settle 0.5/1/1.5 s x gap 3/8 cm)")
    for (a, f, mu), runs in tally.items():
        print(f"  amplitude {a:<8} frequency {f:<7} mu {mu}: {sum(o for o, _ in runs)}/{len(runs)} crossed, "
              f"peak torque up to {max(p for _, p in runs):.2f} N m")
    robust = [(mu, max(p for _, p in runs), a, f) for (a, f, mu), runs in tally.items() if all(o for o, _ in runs)]
    if robust:
        mu, peak, a, f = min(robust)
        print(f"\nbest: amplitude {a}, frequency {f}: crosses 8 cm every time from mu {mu} "
              f"(peak {peak:.2f} N m)")
    print(f"{time.perf_counter() - t0:.0f} s wall")
    if args.json:
        Path(args.json).write_text(json.dumps({"shipped": base, "grid": results, "waves": waves,
                                               "robustness": [[list(k), o, p] for k, o, p in reruns]}, indent=1))


if __name__ == "__main__":
    main()

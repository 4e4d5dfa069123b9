"""The chapter's section 3 figures beside the estimator's two friction models.

    python benchmarks/chapter_figures.py

Chen et al. 2007, section 3.2: 16 links, l = 0.1 m, m = 0.1 kg, I = 1e-4 kg m^2, L = 1.6 m, K = 2,
eq. 31 motion (a = 0.0625 m/s^2, T = 32 s), 100 Hz, g = 9.8; section 3.3: the 9-link robot on
carpet. Prints Markdown tables (the ones in docs/dynamics.md). "joint 9" is the chapter's
numbering (the free head end is its joint 1): our 8th actuated joint.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gaitc.dynamics import Environment, estimate, windowed
from tests._dynamics_support import chapter_case

J9 = 7
TABLE1 = {0.1: 430, 0.3: 380, 0.5: 320, 0.7: 500, 0.9: 700}


def cruise_peak(traj, est, joint: int = J9) -> float:
    """Sustained peak of one joint over the cruise phase (T/10 + 1 s .. 9T/10 - 1 s): the steady
    periodic torque the chapter's Figs. 6-9 plot, without the start/stop transients."""
    T = traj.time[-1]
    sel = (traj.time > T / 10 + 1) & (traj.time < 0.9 * T - 1)
    w = max(1, round(est.window * traj.rate))
    return float(np.abs(windowed(est.torque, w)[sel, joint]).max())


def run(mu: float, alpha: float = math.pi / 6, model: str = "stick", size=(0.1, 0.033, 0.055)):
    traj, prof = chapter_case(alpha=alpha, size=size)
    return traj, estimate(traj, prof, Environment(mu, g=9.8), friction_model=model)


def main() -> None:
    print("## Fig. 8 / Table 1: mu sweep, alpha = pi/6 (box links; [points] = zero-size links)\n")
    print("| mu | chapter E (Table 1) | E chapter model | E stick | E stick [points] | joint-9 cruise peak chapter "
          "model (whole run) | joint-9 cruise peak stick (whole run) | largest peak stick (joint) | "
          "distance chapter / stick / [points] m |")
    print("|---|---|---|---|---|---|---|---|---|")
    for mu, E in TABLE1.items():
        traj, ch = run(mu, model="chapter")
        _, st = run(mu)
        _, pt = run(mu, size=None)
        big = int(np.argmax(st.peak_torque))
        print(f"| {mu} | {E} | {ch.energy_per_distance:.0f} | {st.energy_per_distance:.0f} | "
              f"{pt.energy_per_distance:.0f} | {cruise_peak(traj, ch):.2f} ({ch.peak_torque[J9]:.2f}) | "
              f"{cruise_peak(traj, st):.2f} ({st.peak_torque[J9]:.2f}) | "
              f"{st.peak_torque[big]:.2f} ({big + 2}) | {ch.distance:.2f} / {st.distance:.2f} / {pt.distance:.2f} |")
    print("\n## Fig. 9: alpha sweep, mu = 0.5 (chapter: joint-9 torque falls as alpha grows)\n")
    print("| alpha | joint-9 cruise peak chapter model | joint-9 RMS chapter model | joint-9 cruise peak stick | "
          "joint-9 RMS stick | largest peak stick | advance stick m [points] | (1 - J0(alpha)) x wave travel m |")
    print("|---|---|---|---|---|---|---|---|")
    for name, alpha in (("pi/12", math.pi / 12), ("pi/6", math.pi / 6), ("pi/4", math.pi / 4), ("pi/3", math.pi / 3)):
        traj, ch = run(0.5, alpha, "chapter")
        _, st = run(0.5, alpha)
        _, pt = run(0.5, alpha, size=None)
        t = np.linspace(0, np.pi, 2001)
        j0 = float(np.trapezoid(np.cos(alpha * np.sin(t)), t) / np.pi)
        travel = (1 - j0) * (traj.s[-1] - traj.s[0])
        print(f"| {name} | {cruise_peak(traj, ch):.2f} | {ch.rms_torque[J9]:.2f} | {cruise_peak(traj, st):.2f} | "
              f"{st.rms_torque[J9]:.2f} | {st.peak_torque.max():.2f} | {st.advance:.3f} [{pt.advance:.3f}] | "
              f"{travel:.3f} |")
    print("\n## Fig. 6/7: mu = 0.3, alpha = pi/6, stick (chapter: joint 9 > 7 > 3, 13; mirror pairs alike)\n")
    traj, st = run(0.3)
    _, ch = run(0.3, model="chapter")
    print("| chapter joint | " + " | ".join(str(j + 2) for j in range(15)) + " |")
    print("|---|" + "---|" * 15)
    print("| peak stick N m | " + " | ".join(f"{v:.2f}" for v in st.peak_torque) + " |")
    print("| RMS stick N m | " + " | ".join(f"{v:.2f}" for v in st.rms_torque) + " |")
    print("| peak chapter model | " + " | ".join(f"{v:.2f}" for v in ch.peak_torque) + " |")
    print(f"\nrequired friction (stick): max {np.nanmax(st.required_friction):.3f}, "
          f"median {np.nanmedian(st.required_friction):.4f}; chapter model pull: median "
          f"{np.median(np.hypot(ch.pull[:, 0], ch.pull[:, 1])):.2f} N (mu x weight = {0.3 * 1.6 * 9.8:.2f} N)")
    print("\n## Section 3.3: the 9-link robot, alpha = 0.4 rad (gait carpet-wave, chen2007-planar)\n")
    from gaitc.gait.compiler import compile_gait

    traj, prof = compile_gait("carpet-wave")
    print("| floor | chapter max joint torque | stick max sustained (raw) | chapter model max | required mu |")
    print("|---|---|---|---|---|")
    for label, env, quoted in (("flat carpet mu 0.3", Environment(0.3), "0.5 N m"),
                               ("20 deg slope mu 0.7", Environment(0.7, slope=math.radians(20)), "0.82 N m")):
        st = estimate(traj, prof, env)
        ch = estimate(traj, prof, env, friction_model="chapter")
        print(f"| {label} | {quoted} | {st.peak_torque.max():.2f} ({st.raw_peak.max():.2f}) | "
              f"{ch.peak_torque.max():.2f} | {np.nanmax(st.required_friction):.2f} |")


if __name__ == "__main__":
    main()

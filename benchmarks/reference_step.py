"""Is the fidelity matrix's MuJoCo reference converged in its time step? (issue 12)

    python benchmarks/reference_step.py [--half tuning|held-out|diagnostic] [--cache DIR] [--max-halvings N]
                                        [--only "serpentine #2"]

For each case of the half asked (default: the tuning half; ``diagnostic``: the diagnostic planar
waves), MuJoCo's side is run as the matrix runs it (``estimator_vs_mujoco._simulated``: the same
body, servo strengths and cache) at the matrix's step h and at h/2; where halving moved the case
more than the criterion, at h/4 too (up to ``--max-halvings``, default 2). Criterion
(docs/dynamics.md, stated before any run): halving the step moves every rated joint's 20 ms
sustained peak (rated: at least ``RATED`` of the case's largest, as in the matrix) by less than
``JOINT`` and the largest joint by less than ``LARGEST``. Printed per case: the largest joint at
each step, the worst rated joint's change and the largest's on each halving, the CPU of each run,
and the largest step at which the case is converged. Cases run one at a time, the cheapest first
(CPU of MuJoCo grows as 1 / step). With ``--cache`` every run is kept (keys by step), so the
matrix can then use the finer step's runs: ``estimator_vs_mujoco.py --matrix --step-halvings N``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import estimator_vs_mujoco as evm

JOINT, LARGEST = 0.03, 0.02  # the criterion: per rated joint, and the case's largest joint


def _run(case: evm.Case, cache: Path | None, halvings: int) -> tuple[float, np.ndarray, float]:
    """MuJoCo's side of ``case`` at the matrix's step halved ``halvings`` times: (strength, peaks, CPU s)."""
    old = evm.STEP_HALVINGS
    evm.STEP_HALVINGS = halvings
    try:
        strength, peaks, _, seconds = evm._simulated(case, cache)
    finally:
        evm.STEP_HALVINGS = old
    return strength, peaks, seconds


def _at_strength(case: evm.Case, halvings: int, strength: float) -> tuple[float, np.ndarray, float]:
    """MuJoCo's side of ``case`` with its servos at ``strength`` (not the matrix's search for one
    that does not saturate), at the matrix's step halved ``halvings`` times; not cached."""
    import time

    from gaitc.sim.run import simulate

    old = evm.STEP_HALVINGS
    evm.STEP_HALVINGS = halvings
    try:
        profile = evm.matrix_profile(case, strength)
        t0 = time.process_time()
        sim = simulate(evm.matrix_trajectory(case, profile), profile, evm._settings(profile), estimate=False)
    finally:
        evm.STEP_HALVINGS = old
    return strength, np.array([j.peak_torque for j in sim.joints]), time.process_time() - t0


def change(coarse: np.ndarray, fine: np.ndarray) -> tuple[float, int, float]:
    """(worst relative change of a rated joint, that joint (0-based), change of the largest joint)
    from the ``coarse`` step's peaks to the ``fine`` step's; rated on either step."""
    rated = (coarse >= evm.RATED * coarse.max()) | (fine >= evm.RATED * fine.max())
    rel = np.where(rated, np.abs(fine / np.maximum(coarse, 1e-12) - 1), 0.0)
    j = int(rel.argmax())
    return float(rel[j]), j, float(abs(fine.max() / max(coarse.max(), 1e-12) - 1))


def converged(worst: float, largest: float) -> bool:
    return worst < JOINT and largest < LARGEST


def _step(halvings: int) -> str:
    return "h" if halvings == 0 else f"h/{2 ** halvings}"


def _cost(case: evm.Case) -> float:
    """Relative CPU of a case's MuJoCo run: steps x links (for running the cheapest first)."""
    profile = evm.matrix_profile(case)
    return case.links / evm._timestep(profile)


def main() -> None:
    try:
        import mujoco  # noqa: F401
    except ImportError:
        print("MuJoCo is not installed (pip install gaitc[sim]): nothing to measure")
        return
    args = sys.argv[1:]
    cache = Path(args[args.index("--cache") + 1]) if "--cache" in args else None
    half = args[args.index("--half") + 1] if "--half" in args else "tuning"
    most = int(args[args.index("--max-halvings") + 1]) if "--max-halvings" in args else 2
    cases = evm.diagnostic_cases() if half == "diagnostic" else [c for c in evm.matrix_cases() if c.half == half]
    if "--only" in args:
        only = args[args.index("--only") + 1]
        cases = [c for c in cases if f"{c.family} #{c.number}" == only]
    cases.sort(key=_cost)
    print(f"# MuJoCo's step convergence, {half} half ({len(cases)} cases): criterion, on halving the step, every "
          f"rated joint's 20 ms peak moves < {100 * JOINT:g} % and the largest joint < {100 * LARGEST:g} %\n")
    print("| case | step h ms | largest joint N m at h, h/2, h/4 | worst rated joint's change h->h/2, h/2->h/4 | "
          "largest joint's change | CPU s at h, h/2, h/4 | converged at |")
    print("|---|---|---|---|---|---|---|")
    from gaitc.sim import run as sim_run

    sim_run.MAX_VALUES *= 4  # a user's memory guard; these runs are known (8 s, <= 31 links, h/4: ~1.2 GB)
    for case in cases:
        runs = [_run(case, cache, 0)]
        moves: list[tuple[float, int, float]] = []
        at = None
        note = ""
        for k in range(1, most + 1):
            runs.append(_run(case, cache, k))
            if runs[-1][0] != runs[0][0]:  # the matrix's servo search ended elsewhere: compare the same body
                note += (f" (at {_step(k)} the matrix's servos x{runs[-1][0]:g}: {runs[-1][1].max():.4g} N m; "
                         f"compared at x{runs[0][0]:g})")
                runs[-1] = _at_strength(case, k, runs[0][0])
            moves.append(change(runs[-2][1], runs[-1][1]))
            if converged(moves[-1][0], moves[-1][2]):
                at = k - 1
                break
        step = evm._timestep(evm.matrix_profile(case, runs[0][0])) * 1000
        print(f"| {case.family} #{case.number} ({case.links} links, yield {case.deflection:.2f} deg, mu "
              f"{case.friction:.2f}) | {step:.4g} | " + ", ".join(f"{r[1].max():.4g}" for r in runs) + " | "
              + ", ".join(f"{100 * w:.1f} % (joint {j + 1})" for w, j, _ in moves) + " | "
              + ", ".join(f"{100 * g:.1f} %" for _, _, g in moves) + " | "
              + ", ".join(f"{r[2]:.0f}" for r in runs) + " | "
              + (f"not at {_step(most - 1)}" if at is None else _step(at))
              + note
              + " |", flush=True)


if __name__ == "__main__":
    main()

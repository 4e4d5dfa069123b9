"""The torque estimator against a physics engine (MuJoCo, through ``gaitc.sim``).

    python benchmarks/estimator_vs_mujoco.py [--all]
    python benchmarks/estimator_vs_mujoco.py --matrix [--quick] [--half tuning|held-out] [--cache DIR]
                                             [--damping model|servo] [--start own|mujoco]
                                             [--step-halvings N]
    python benchmarks/estimator_vs_mujoco.py --series "flapping #0"
    python benchmarks/estimator_vs_mujoco.py --variants "flapping #0"
    python benchmarks/estimator_vs_mujoco.py --contacts "serpentine #0" [--start own|mujoco]
    python benchmarks/estimator_vs_mujoco.py --diagnostic [--cache DIR]
    python benchmarks/estimator_vs_mujoco.py --stiffness "wave (planar) #107" [--cache DIR]
    python benchmarks/estimator_vs_mujoco.py --bending [--cache DIR]

``--series CASE``: one matrix case step by step around its largest sustained peak (``series``);
``--variants CASE``: the case's MuJoCo side with its servo damping, contact softness and time step
changed one at a time (``variants``); ``--contacts CASE``: the floor's forces link by link in both
engines, the friction's moment on each joint, the body's tilt (``contacts``). ``--diagnostic``:
eight planar waves drawn like the matrix's
from another seed (numbered #100-#107, half "diagnostic"; not part of the matrix), for finding what
makes the estimator read low without looking at the held-out half; ``--stiffness CASE``: a case
with its servos' yield at stall x0.25, x1 and x4 in both engines. CASE is a matrix or diagnostic case.
``--bending``: the waves the planar path computes (tuning half and diagnostic cases) with each
strike delivered as the rigid rest does (the estimator's default) and as the chain's bending on its
servos (``gaitc.dynamics.estimator.BENDING``).
``--matrix``: the fidelity matrix of issue 12 (``MATRIX``, below): bodies and gaits the estimator
was not shaped on, each case compared joint by joint (estimate / MuJoCo of the 20 ms sustained
peak), with the goal figures per case, per half and per gait family. ``--cache DIR`` keeps
MuJoCo's side of each case (it does not depend on the estimator): a rerun then takes seconds.
``--damping servo`` runs MuJoCo with the servos' own damping (``DAMPINGS``) instead of gaitc.sim's.
``--start mujoco`` starts a spatial case's estimate from the floor normal MuJoCo's body settled on
(``_settled_up``) instead of the estimator's own rest: a diagnostic that tells a modelling error from
a start-pose error; the matrix's figures (what a user's ``gaitc check`` gets) use the estimator's own.

For each case: MuJoCo's sustained peak torque per joint (torque averaged over the same window
the estimator uses, 20 ms or one sample), the estimator's (stick friction), and their ratio
simulator / estimator. The goal (issue 3): every joint within 25 % on slow gaits.

Cases: the chapter's section 3.2 body (sim16-wave shortened to 12 s at the same 0.2 m/s cruise,
servos made strong enough to track -- 20 N m stall, compliance 3 deg / 20 N m in both models), and
``traveling-wave`` and ``flapping`` on chen2007-spatial as compiled (30 Hz). ``--all`` adds the
chapter body at a third of the speed, carpet-wave, gap-crossing, linear-rolling and sidewinding.
Joints with an estimated sustained peak under 0.05 N m are not rated (ratio of small numbers).
Needs the ``sim`` extra (mujoco); takes about a second of simulation per case.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gaitc.dynamics import Environment, estimate
from gaitc.dynamics.estimator import windowed
from gaitc.gait.compiler import compile_gait

CASES = [
    ("chapter 3.2, 12 s, 0.2 m/s, 20 N m servos", "sim16-wave",
     {"duration": 12.0, "overrides": {"motion.ramp": "1.2s", "motion.accel": "0.1666666667m/s^2"}}, 20.0),
    ("traveling-wave (chen2007-spatial, 30 Hz)", "traveling-wave", {}, None),
    ("flapping (chen2007-spatial, 30 Hz)", "flapping", {}, None),
]
MORE = [
    ("chapter 3.2, 16 s, 0.1 m/s, 20 N m servos", "sim16-wave",
     {"duration": 16.0, "overrides": {"motion.ramp": "1.6s", "motion.accel": "0.0625m/s^2"}}, 20.0),
    ("carpet-wave (chen2007-planar)", "carpet-wave", {}, None),
    ("gap-crossing (chen2007-planar)", "gap-crossing", {}, None),
    ("linear-rolling (chen2007-spatial)", "linear-rolling", {}, None),
    ("sidewinding (chen2007-spatial)", "sidewinding", {}, None),
]


def with_stall(profile, stall: float):
    joints = tuple(dataclasses.replace(j, servo=dataclasses.replace(j.servo, stall_torque=stall))
                   for j in profile.joints)
    return dataclasses.replace(profile, joints=joints)


def run(label: str, gait: str, kw: dict, stall: float | None) -> np.ndarray:
    from gaitc.sim.mjcf import SimSettings
    from gaitc.sim.run import simulate

    traj, profile = compile_gait(gait, **kw)
    if stall is not None:
        profile = with_stall(profile, stall)
    t0 = time.perf_counter()
    sim = simulate(traj, profile, SimSettings(), estimate=False)
    wall = time.perf_counter() - t0
    est = estimate(traj, profile, Environment.from_meta(traj.meta))
    simulated = np.array([j.peak_torque for j in sim.joints])
    rated = est.peak_torque > 0.05
    ratio = np.where(rated, simulated / np.maximum(est.peak_torque, 1e-12), np.nan)
    print(f"## {label}  (MuJoCo {wall:.1f} s; distance MuJoCo {sim.distance:.3f} m, estimator {est.distance:.3f} m)\n")
    print("| joint | " + " | ".join(str(j + 1) for j in range(ratio.size)) + " |")
    print("|---|" + "---|" * ratio.size)
    print("| MuJoCo N m | " + " | ".join(f"{v:.2f}" for v in simulated) + " |")
    print("| estimator N m | " + " | ".join(f"{v:.2f}" for v in est.peak_torque) + " |")
    print("| ratio | " + " | ".join("-" if np.isnan(r) else f"{r:.2f}" for r in ratio) + " |")
    good = np.abs(ratio[rated] - 1) <= 0.25
    worst = ratio[rated][np.argmax(np.abs(np.log(ratio[rated])))] if rated.any() else float("nan")
    print(f"\nwithin 25 %: {int(good.sum())} of {int(rated.sum())} rated joints; worst ratio {worst:.2f}\n")
    return ratio


# ============================================================================ the matrix
#
# A deterministic design (seeded, fixed before any result was seen): for each gait family a Latin
# hypercube over the named axes, cases numbered within their family; even numbers are the tuning
# half, odd numbers the held-out half (measured only, never tuned on). Axes: amplitude 15-45 deg
# (flapping, a small-amplitude roll by definition: 10-20 deg), waves K 0.5-3 (at most a third of
# the joints in the wave's plane per wave; rolling gaits 0.5-1), speed x0.5-x2 of the family's
# built-in gait, floor friction 0.1-0.8, link mass x0.5-x3 of 1 kg per metre of body, 8-32 links,
# box cross-sections from flat (6 x 2 cm) to tall (3 x 6 cm), servo yield at stall 0.25-5 deg.
# Servos are strong enough not to saturate (stall four times w s^2 / 8 for a body of w N/m over a
# wave's length s, and at least 3 m g l N for N links of mass m, length l; where MuJoCo's servos
# still hold their stall torque for 0.1 s the case is run again with 2.5 and 6 times that), so the
# comparison is of the dynamics, not of a clamp (sat.: joints saturated in the run reported).

#: family -> (gait file, plane of the body, cases, base frequency Hz, amplitude range deg, K range)
FAMILIES = {
    "wave (planar)": ("traveling-wave", "planar", 6, 0.25, (15.0, 45.0), (0.5, 3.0)),
    "wave (spatial)": ("traveling-wave", "spatial", 4, 0.25, (15.0, 45.0), (0.5, 3.0)),
    "serpentine": ("serpentine", "spatial", 4, 0.5, (15.0, 45.0), (0.5, 3.0)),
    "sidewinding": ("sidewinding", "spatial", 4, 0.25, (15.0, 45.0), (0.5, 3.0)),
    "flapping": ("flapping", "spatial", 4, 0.3, (10.0, 20.0), (0.5, 1.0)),
    "linear rolling": ("linear-rolling", "spatial", 4, 0.3, (15.0, 45.0), (0.5, 1.0)),
}
SECTIONS = {"flat 6x2": (0.06, 0.02), "4x4": (0.04, 0.04), "3.3x5.5": (0.033, 0.055), "tall 3x6": (0.03, 0.06)}
SEED = 12
DIAGNOSTIC_SEED, DIAGNOSTIC_FIRST = 777, 100  # the diagnostic cases: another draw, numbered from 100
DURATION, RAMP, RATE = 8.0, 1.0, 100.0
WITHIN, LOW, HIGH = 0.25, 0.9, 1.35  # the goal: joints within 25 %, the largest joint 0.9-1.35x
STRENGTHS = (1.0, 2.5, 6.0)  # stall torque factors tried in turn (a saturating servo clamps the peak)
RATED = 0.1  # joints whose MuJoCo peak is under this share of the case's largest are not rated
#: MuJoCo's servo damping in the matrix: ``model`` is gaitc.sim's default (critical damping of the
#: lighter side of the straight body about each joint); ``servo`` is the servo's own torque-speed
#: slope, stall torque / max speed (a DC motor's back-EMF damping at the output, the profile's
#: max speed standing for the no-load speed: an upper bound where the motor is faster)
DAMPINGS = ("model", "servo")
#: the matrix's MuJoCo step is ``_timestep``'s rule halved this many times, chosen by the reference's
#: step convergence alone (docs/dynamics.md; ``benchmarks/reference_step.py``); ``--step-halvings N``
#: sets it. A nonzero value is part of the cache key, so caches of the unhalved rule stay valid
STEP_HALVINGS = 0


def _settings(profile, damping: str = "model"):
    """MuJoCo's settings for a matrix case: the step ``_timestep`` and the ``damping`` chosen."""
    from gaitc.sim.mjcf import SimSettings

    settings = SimSettings(timestep=_timestep(profile))
    if damping == "servo":
        servo = profile.joints[0].servo  # one servo for every joint of a matrix body
        settings = dataclasses.replace(settings, kv=servo.stall_torque / servo.max_speed)
    return settings


@dataclasses.dataclass(frozen=True)
class Case:
    family: str
    number: int  # within the family
    links: int
    section: str
    link_length: float
    mass: float  # x of 1 kg/m
    deflection: float  # deg
    amplitude: float  # deg
    waves: float
    speed: float  # x the family's base frequency
    friction: float

    @property
    def half(self) -> str:
        if self.number >= DIAGNOSTIC_FIRST:
            return "diagnostic"
        return "tuning" if self.number % 2 == 0 else "held-out"

    @property
    def label(self) -> str:
        return (f"{self.family} #{self.number}: {self.links} links {self.section} {self.link_length * 100:.0f} cm, "
                f"m x{self.mass:.2f}, yield {self.deflection:.2f} deg, A {self.amplitude:.0f} deg, "
                f"K {self.waves:.2f}, f x{self.speed:.2f}, mu {self.friction:.2f}")


def _lhs(rng: np.random.Generator, n: int, d: int) -> np.ndarray:
    """(n, d) in [0, 1): one sample in each of n strata per axis, strata shuffled per axis."""
    u = (np.arange(n)[:, None] + rng.random((n, d))) / n
    for k in range(d):
        u[:, k] = u[rng.permutation(n), k]
    return u


def _design(rng: np.random.Generator, family: str, n: int, first: int = 0) -> list[Case]:
    """n cases of a family from a Latin hypercube drawn from ``rng``, numbered from ``first``."""
    _, plane, _, _, amp, kr = FAMILIES[family]
    names = list(SECTIONS)
    u = _lhs(rng, n, 9)
    cases = []
    for i in range(n):
        links = 8 + int(u[i, 0] * 25)  # 8 .. 32
        if plane == "spatial":
            links = min(links + 1 - links % 2, 31)  # an odd count: pitch/yaw joint pairs
        per_plane = links if plane == "planar" else (links - 1) // 2
        k_hi = min(kr[1], per_plane / 3)
        cases.append(Case(
            family, first + i, links, names[int(u[i, 1] * len(names))], (0.07, 0.1)[int(u[i, 2] * 2)],
            float(0.5 * 6.0 ** u[i, 3]), float(0.25 * 20.0 ** u[i, 4]), float(amp[0] + (amp[1] - amp[0]) * u[i, 5]),
            float(kr[0] + (k_hi - kr[0]) * u[i, 6]), float(0.5 * 4.0 ** u[i, 7]), float(0.1 + 0.7 * u[i, 8])))
    return cases


def matrix_cases() -> list[Case]:
    rng = np.random.default_rng(SEED)
    return [case for family, spec in FAMILIES.items() for case in _design(rng, family, spec[2])]


def diagnostic_cases() -> list[Case]:
    """Planar traveling waves drawn like the matrix's from another seed, numbered from
    ``DIAGNOSTIC_FIRST`` (``--diagnostic``): for finding what makes the estimator read low without
    looking at the held-out half. Not part of the matrix or its summary."""
    return _design(np.random.default_rng(DIAGNOSTIC_SEED), "wave (planar)", 8, DIAGNOSTIC_FIRST)


def find_case(name: str) -> Case | None:
    """A matrix or diagnostic case by its name, e.g. 'flapping #0', 'wave (planar) #101'."""
    family, _, number = name.rpartition(" #")
    return next((c for c in matrix_cases() + diagnostic_cases() if c.family == family and str(c.number) == number),
                None)


def matrix_profile(case: Case, strength: float = 1.0):
    """The case's body: equal box links (solid boxes' inertia), pitch or pitch/yaw joints."""
    import math

    from gaitc.types import Controller, Joint, Link, Profile, Servo

    width, height = SECTIONS[case.section]
    l = case.link_length
    m = case.mass * 1.0 * l
    inertia = (m * (width**2 + height**2) / 12, m * (l**2 + height**2) / 12, m * (l**2 + width**2) / 12)
    links = tuple(Link(f"l{k}", l, m, (l, width, height), inertia) for k in range(case.links))
    weight = m / l * 9.81  # N per m of body
    span = min(case.links * l, case.links * l / case.waves)  # a wave's length, at most the body
    stall = strength * max(3.0 * weight * l * l * case.links, 0.5 * weight * span * span)  # 4 w span^2 / 8
    servo = Servo(range=(-math.pi / 2, math.pi / 2), max_speed=20.0, stall_torque=stall, torque_margin=0.8,
                  stall_deflection=math.radians(case.deflection))
    plane = FAMILIES[case.family][1]
    axes = ["pitch" if plane == "planar" or j % 2 == 0 else "yaw" for j in range(case.links - 1)]
    joints = tuple(Joint(f"j{j + 1}", a, servo) for j, a in enumerate(axes))
    name = f"matrix-{case.family.split()[0]}-{case.number}"
    controller = Controller("maestro", 115200, RATE, channels=tuple(range(len(axes))))
    return Profile(name, case.label, links, joints, controller)


def matrix_trajectory(case: Case, profile):
    gait, _, _, base, _, _ = FAMILIES[case.family]
    overrides = {"waves": round(case.waves, 4), "motion.frequency": f"{base * case.speed:.6g}Hz",
                 "motion.duration": f"{DURATION}s", "motion.ramp": f"{RAMP}s", "friction": round(case.friction, 4),
                 "rate": f"{RATE}Hz"}
    if case.family == "sidewinding":  # its vertical wave half the lateral one, as the built-in gait
        overrides["amplitude.yaw"] = f"{case.amplitude:.4g}deg"
        overrides["amplitude.pitch"] = f"{case.amplitude / 2:.4g}deg"
    else:
        overrides["amplitude"] = f"{case.amplitude:.4g}deg"
    traj, _ = compile_gait(gait, profile, overrides=overrides)
    return traj


def _timestep(profile) -> float:
    """s: MuJoCo's step, short enough for the stiffest local mode (a link turning about its centre
    between two servos: w = sqrt(2 kp / (I + armature)), w dt <= 0.35; at most 1 ms), halved
    ``STEP_HALVINGS`` times."""
    from gaitc.sim.mjcf import SimSettings, joint_gains

    kp, _ = joint_gains(profile, SimSettings())
    link = profile.links[len(profile.links) // 2]
    inertia = link.inertia[1] + SimSettings().armature
    return float(min(0.001, max(2e-5, 0.35 / np.sqrt(2 * kp.max() / inertia)))) / 2**STEP_HALVINGS


@dataclasses.dataclass(frozen=True)
class Outcome:
    case: Case
    simulated: np.ndarray
    estimated: np.ndarray
    rated: np.ndarray
    saturated: int
    seconds: float
    stall: float  # N m, the servos' stall torque in the run reported

    @property
    def ratio(self) -> np.ndarray:
        return self.estimated / np.maximum(self.simulated, 1e-12)

    @property
    def share(self) -> float:
        r = self.ratio[self.rated]
        return float(np.mean(np.abs(r - 1) <= WITHIN)) if r.size else float("nan")

    @property
    def largest(self) -> float:
        return float(self.estimated.max() / max(self.simulated.max(), 1e-12))

    @property
    def worst(self) -> float:
        r = self.ratio[self.rated]
        return float(r[np.argmax(np.abs(np.log(r)))]) if r.size else float("nan")

    @property
    def met(self) -> bool:
        return self.share >= 0.9 and LOW <= self.largest <= HIGH


def _cache_key(case: Case, damping: str = "model") -> str:
    """The name of a case's MuJoCo side in ``--cache``: the case, the model's settings, mujoco's version."""
    import hashlib

    import mujoco

    from gaitc.sim.mjcf import SimSettings

    what = (case, STRENGTHS, DURATION, RAMP, RATE, SimSettings(), mujoco.__version__)
    if damping != "model":
        what += (damping,)
    if STEP_HALVINGS:
        what += (("step halvings", STEP_HALVINGS),)
    return hashlib.sha256(repr(what).encode()).hexdigest()[:16]


def _simulated(case: Case, cache: Path | None, damping: str = "model") -> tuple[float, np.ndarray, int, float]:
    """MuJoCo's side of a case: (servo strength used, sustained peaks (J,), saturated joints, CPU s).
    With ``cache`` (a directory) the result is kept under a key of the case, the model's settings
    and the mujoco version, so rerunning the matrix after an estimator change costs seconds."""
    import json

    from gaitc.sim.run import simulate

    path = None if cache is None else cache / f"{_cache_key(case, damping)}.json"
    if path is not None and path.exists():
        d = json.loads(path.read_text())
        return d["strength"], np.array(d["peak"]), d["saturated"], d["seconds"]
    t0 = time.process_time()
    for strength in STRENGTHS:  # stronger servos (and as much stiffer) until MuJoCo's never saturate
        profile = matrix_profile(case, strength)
        traj = matrix_trajectory(case, profile)
        sim = simulate(traj, profile, _settings(profile, damping), estimate=False)
        saturated = sum(j.saturated for j in sim.joints)
        if not saturated:
            break
    out = (strength, np.array([j.peak_torque for j in sim.joints]), saturated, time.process_time() - t0)
    if path is not None:
        cache.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"label": case.label, "strength": out[0], "peak": out[1].tolist(),
                                    "saturated": out[2], "seconds": out[3]}))
    return out


def floor_normal(quat) -> np.ndarray:
    """(3,) the world's up, e_z, in the frame of a body whose orientation is the unit quaternion
    ``quat`` (w, x, y, z; MuJoCo's order): R^T e_z, the third row of R."""
    w, x, y, z = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)])


def _settled_up(case: Case, profile, traj, cache: Path | None, damping: str = "model") -> list[float] | None:
    """MuJoCo's floor normal in the head link's frame after its settle (the lie the run starts
    from), for a spatial case; None for a planar one. Kept beside the case's MuJoCo side in ``cache``.

    MuJoCo holds the first pose for ``SimSettings.settle`` from being put down upright; a first pose
    that cannot lie on its belly (sidewinding #0: an arch standing 0.48 m high on its ends) falls
    over and lands where its fall takes it (there upside down), which the estimator's rest, rolled
    quasi-statically from upright, cannot know. ``--start mujoco`` starts the estimator from the
    same lie (``outcome(up=)``), so that both run the gait on the same side of the body."""
    import json

    if FAMILIES[case.family][1] == "planar":
        return None
    path = None
    if cache is not None:
        key = _cache_key(case, damping)
        path = cache / f"{key}.json"
        if path.exists():
            d = json.loads(path.read_text())
            if "up" in d:
                return d["up"]
    from gaitc.sim import run as sim_run

    up = [float(v) for v in floor_normal(sim_run.prepare(traj, profile, _settings(profile, damping)).start[3:7])]
    if path is not None and path.exists():
        d = json.loads(path.read_text())
        d["up"] = up
        path.write_text(json.dumps(d))
    return up


#: where a spatial case's estimate starts: ``own`` its own rest (what ``gaitc check`` does), ``mujoco``
#: the lie MuJoCo's body settled on (``_settled_up``: a diagnostic of start-pose errors)
STARTS = ("own", "mujoco")


def run_case(case: Case, cache: Path | None = None, damping: str = "model", start: str = "own") -> Outcome:
    from gaitc.dynamics.estimator import figures, outcome

    strength, simulated, saturated, seconds = _simulated(case, cache, damping)
    profile = matrix_profile(case, strength)
    traj = matrix_trajectory(case, profile)
    env = Environment.from_meta(traj.meta)
    up = _settled_up(case, profile, traj, cache, damping) if start == "mujoco" else None
    est = figures(traj, env, "stick", 0.02, outcome(traj, profile, env, up=None if up is None else np.array(up)))
    rated = simulated >= RATED * simulated.max()
    return Outcome(case, simulated, est.peak_torque.copy(), rated, saturated, seconds,
                   profile.joints[0].servo.stall_torque)


def _summary(rows: list[Outcome]) -> str:
    if not rows:
        return "-"
    share = np.mean([o.share for o in rows])
    joints = np.concatenate([np.abs(o.ratio[o.rated] - 1) <= WITHIN for o in rows])
    largest = [o.largest for o in rows]
    worst = min((o.worst for o in rows), key=lambda r: -abs(np.log(r)))
    return (f"{len(rows)} cases, goal met on {sum(o.met for o in rows)}; "
            f"joints within 25 %: {100 * joints.mean():.0f} % "
            f"(case mean {100 * share:.0f} %); largest joint {min(largest):.2f}-{max(largest):.2f}x; "
            f"worst joint {worst:.2f}x")


def matrix(quick: bool, half: str | None, cache: Path | None = None, damping: str = "model",
           start: str = "own") -> None:
    cases = matrix_cases()
    if half:
        cases = [c for c in cases if c.half == half]
    if quick:  # the first case of each family in each half
        cases = [c for c in cases if c.number < 2]
    print(f"# estimator vs MuJoCo: {len(cases)} cases (ratio = estimate / MuJoCo, 20 ms sustained peaks; "
          f"goal: >= 90 % of joints within 25 %, largest joint {LOW}-{HIGH}x)"
          + ("" if damping == "model" else f"; MuJoCo's servo damping: {damping}")
          + ("" if start == "own" else "; the estimate starts from MuJoCo's settled lie") + "\n")
    print("| case | half | within 25 % | largest joint | worst joint | MuJoCo peak N m | stall N m | sat. | met |")
    print("|---|---|---|---|---|---|---|---|---|")
    done = []
    for case in cases:
        o = run_case(case, cache, damping, start)
        done.append(o)
        print(f"| {case.label} | {case.half} | {int(round(o.share * o.rated.sum()))} of {int(o.rated.sum())} | "
              f"{o.largest:.2f} | {o.worst:.2f} | {o.simulated.max():.2f} | {o.stall:.1f} | {o.saturated} | "
              f"{'yes' if o.met else 'no'} |", flush=True)
    print("\n## summary\n")
    for name in ("tuning", "held-out"):
        print(f"* {name}: {_summary([o for o in done if o.case.half == name])}")
    for family in FAMILIES:
        for name in ("tuning", "held-out"):
            rows = [o for o in done if o.case.family == family and o.case.half == name]
            if rows:
                print(f"* {family}, {name}: {_summary(rows)}")
    print(f"\n(MuJoCo CPU {sum(o.seconds for o in done):.0f} s)")


def _row(o: Outcome) -> str:
    return (f"| {o.case.label} | {o.case.half} | {int(round(o.share * o.rated.sum()))} of {int(o.rated.sum())} | "
            f"{o.largest:.2f} | {o.worst:.2f} | {o.simulated.max():.2f} | {o.stall:.1f} | {o.saturated} |")


def diagnostic(cache: Path | None = None) -> None:
    """``--diagnostic``: the diagnostic planar cases (``diagnostic_cases``), as the matrix prints
    its rows; not part of the matrix or its summary."""
    print("| case | half | within 25 % | largest joint | worst joint | MuJoCo peak N m | stall N m | sat. |\n"
          "|---|---|---|---|---|---|---|---|")
    for case in diagnostic_cases():
        print(_row(run_case(case, cache)), flush=True)


STIFFNESS = (0.25, 1.0, 4.0)  # factors on a case's servo yield at stall (both engines)


def stiffness(name: str, cache: Path | None = None) -> None:
    """``--stiffness CASE``: the case with its servos' yield at stall (``stall_deflection``) scaled
    by each of ``STIFFNESS`` in both engines: how each one's largest joint follows the servos'
    stiffness."""
    case = find_case(name)
    if case is None:
        print(f"no case {name!r}; cases are named like 'wave (planar) #0' or 'wave (planar) #100'")
        return
    print(f"# {case.label}\n\n| servo yield at stall | MuJoCo largest joint N m | estimator's N m | "
          "estimate / MuJoCo, largest | joints within 25 % |\n|---|---|---|---|---|")
    for factor in STIFFNESS:
        o = run_case(dataclasses.replace(case, deflection=case.deflection * factor), cache)
        rated = int(o.rated.sum())
        print(f"| {case.deflection * factor:.2f} deg (x{factor:g}) | {o.simulated.max():.2f} | "
              f"{o.estimated.max():.2f} | {o.largest:.2f} | {int(round(o.share * rated))} of {rated} |", flush=True)



def bending(cache: Path | None = None) -> None:
    """``--bending``: the planar-path waves of the tuning half and the diagnostic cases with the
    strikes delivered rigidly (the default) and through the chain's bending (``BENDING``)."""
    from gaitc.dynamics import estimator

    cases = [c for c in matrix_cases() + diagnostic_cases()
             if c.family.startswith("wave") and c.half in ("tuning", "diagnostic")]
    print("| case | half | within 25 %: rigid / bending | largest joint: rigid / bending |\n|---|---|---|---|")
    counts = np.zeros((2, 2), dtype=int)
    for case in cases:
        rows = []
        for k, on in enumerate((False, True)):
            estimator.BENDING = on
            try:
                o = run_case(case, cache)
            finally:
                estimator.BENDING = False
            within = int(round(o.share * o.rated.sum()))
            counts[k] += (within, int(o.rated.sum()))
            rows.append((within, int(o.rated.sum()), o.largest))
        (w0, n, l0), (w1, _, l1) = rows
        print(f"| {case.label} | {case.half} | {w0} / {w1} of {n} | {l0:.2f} / {l1:.2f} |", flush=True)
    print(f"\njoints within 25 %: rigid {counts[0, 0]} of {counts[0, 1]}, bending {counts[1, 0]} of {counts[1, 1]}")


def _case_body(name: str):
    """The matrix case called ``name`` with its profile and trajectory, or None (said on stdout)."""
    case = find_case(name)
    if case is None:
        print(f"no case {name!r}; cases are named like 'flapping #0' (families: {', '.join(FAMILIES)})")
        return None
    profile = matrix_profile(case)
    return case, profile, matrix_trajectory(case, profile)

def series(name: str, span: float = 0.06) -> None:
    """``--series "flapping #0"``: what happens at the case's largest sustained peak, step by step.

    Runs MuJoCo on the case (the strength ``run_case`` would use first) recording every step's
    joint torques and per-link floor normal force (``mj_contactForce``), and prints around the
    largest joint's sustained peak, every 2 ms: that joint's torque (raw and 20 ms-averaged) beside
    the estimator's sustained torque, and each link's normal force (MuJoCo 20 ms-averaged, then the
    estimator's). Where a landing's impulse goes and how the joint carries it shows here.
    """
    from gaitc.sim import run as sim_run

    found = _case_body(name)
    if found is None:
        return
    case, profile, traj = found
    settings = _settings(profile)
    prep = sim_run.prepare(traj, profile, settings)
    model = sim_run._Model(profile, settings, prep.scene, prep.friction, prep.slope)
    model.set_state(prep.start)
    mj, m, d = model.mj, model.m, model.d
    steps = prep.ctrl.shape[0]
    torque = np.zeros((steps, model.J))
    spring = np.zeros((steps, model.J))
    normal = np.zeros((steps, model.n))
    f6 = np.zeros(6)
    qadr = np.array([m.jnt_qposadr[m.actuator_trnid[a, 0]] for a in range(m.nu)])
    for i in range(steps):
        d.ctrl[:] = prep.ctrl[i]
        mj.mj_step(m, d)
        torque[i] = d.actuator_force
        spring[i] = prep.kp * (prep.reference[i] - d.qpos[qadr])
        for c in range(d.ncon):
            a, b = model.role[d.contact.geom1[c]], model.role[d.contact.geom2[c]]
            if min(a, b) < 0 <= max(a, b):
                mj.mj_contactForce(m, d, c, f6)
                normal[i, max(a, b)] += f6[0]
    dt = settings.timestep
    w = max(1, round(0.02 / dt))
    kernel = np.ones(w) / w
    smooth = np.stack([np.convolve(x, kernel, mode="same") for x in torque.T], axis=1)
    nsmooth = np.stack([np.convolve(x, kernel, mode="same") for x in normal.T], axis=1)
    est = estimate(traj, profile, Environment.from_meta(traj.meta))
    j = int(np.abs(smooth).max(axis=0).argmax())
    k = int(np.abs(smooth[:, j]).argmax())
    print(f"# {case.label}\n\njoint {j + 1}: MuJoCo's sustained peak {abs(smooth[k, j]):.3f} N m at "
          f"{prep.time[k]:.3f} s; the estimator's {est.peak_torque[j]:.3f} N m at {est.peak_time[j]:.3f} s\n")
    print(f"MuJoCo's servo: kp {prep.kp[j]:.4g} N m/rad, kv {prep.kv[j]:.4g} N m s/rad; its torque is the spring "
          "kp (q_ref - q) plus the damping kv (qdot_ref - qdot)\n")
    print("| t s | MuJoCo raw | spring | damping | MuJoCo 20 ms | estimator | MuJoCo N per link (20 ms) | "
          "estimator N per link |")
    print("|---|---|---|---|---|---|---|---|")
    for t in np.arange(prep.time[k] - span / 2, prep.time[k] + span / 2, 0.002):
        i, e = int(round(t / dt)), int(round(t * traj.rate))
        if not (0 <= i < steps and 0 <= e < traj.samples):
            continue
        print(f"| {t:.3f} | {torque[i, j]:.3f} | {spring[i, j]:.3f} | {torque[i, j] - spring[i, j]:.3f} | "
              f"{smooth[i, j]:.3f} | {est.sustained_torque[e, j]:.3f} | "
              + " ".join(f"{v:.1f}" for v in nsmooth[i]) + " | " + " ".join(f"{v:.1f}" for v in est.normal_force[e])
              + " |")


def _record_contacts(case: Case, profile, traj):
    """MuJoCo's run of a case: joint torques every step; every ~1 ms each link's floor force (normal,
    friction, world frame) and its moment about the world origin, the number of loaded contacts
    per link, the links' rotations and centres, and the settled start."""
    from gaitc.sim import run as sim_run

    settings = _settings(profile)
    prep = sim_run.prepare(traj, profile, settings)
    model = sim_run._Model(profile, settings, prep.scene, prep.friction, prep.slope)
    model.set_state(prep.start)
    mj, m, d = model.mj, model.m, model.d
    steps, dt = prep.ctrl.shape[0], settings.timestep
    stride = max(1, round(0.001 / dt))
    rows, n = (steps + stride - 1) // stride, model.n
    rec = {"torque": np.zeros((steps, model.J)), "normal": np.zeros((rows, n)), "force": np.zeros((rows, n, 3)),
           "moment": np.zeros((rows, n, 3)), "points": np.zeros((rows, n)), "R": np.zeros((rows, n, 3, 3)),
           "centre": np.zeros((rows, n, 3))}
    f6 = np.zeros(6)
    for i in range(steps):
        d.ctrl[:] = prep.ctrl[i]
        mj.mj_step(m, d)
        rec["torque"][i] = d.actuator_force
        if i % stride:
            continue
        r = i // stride
        rec["R"][r] = d.xmat[model.bodies].reshape(-1, 3, 3)
        rec["centre"][r] = model.link_centres()
        for c in range(d.ncon):
            a, b = model.role[d.contact.geom1[c]], model.role[d.contact.geom2[c]]
            if not min(a, b) < 0 <= max(a, b):
                continue
            mj.mj_contactForce(m, d, c, f6)
            world = d.contact.frame[c].reshape(3, 3).T @ f6[:3]  # on geom2, from geom1
            if a >= 0:  # the link is geom1
                world = -world
            k = max(a, b)
            rec["normal"][r, k] += f6[0]
            rec["force"][r, k] += world
            rec["moment"][r, k] += np.cross(d.contact.pos[c], world)
            rec["points"][r, k] += f6[0] > 1e-4
    return rec, stride * dt, dt, prep.start


def _contact_part(force, moment, R, joints, axes):
    """(T, J) the moment of the floor's forces on the shorter side of each joint about its axis."""
    T, N = force.shape[:2]
    out = np.zeros((T, N - 1))
    cF, cM = np.cumsum(force, axis=1), np.cumsum(moment, axis=1)
    for j in range(N - 1):
        o = joints[:, j]
        if j >= (N - 1) // 2:
            n = (cM[:, -1] - cM[:, j]) - np.cross(o, cF[:, -1] - cF[:, j])
        else:
            n = cM[:, j] - np.cross(o, cF[:, j])
        out[:, j] = (n * R[:, j + 1, :, 1 if axes[j] == "pitch" else 2]).sum(axis=1)
    return out


def contacts(name: str, start: str = "own") -> None:
    """``--contacts CASE``: where the floor carries the body and how its friction pulls, link by
    link, MuJoCo beside the estimate (from its own rest; ``start="mujoco"``: from MuJoCo's settled lie).

    Per link (after the first 2 s): the mean normal force, the share of the time it touches, MuJoCo's
    loaded contact points while it touches, the 20 ms friction resultant over mu N (1: every point
    slides the same way; a link spinning on four corners gives less), the lateral friction's RMS
    (the link's own y, the yaw joints' load) and how the two engines' lateral friction correlate.
    Per joint: the 95th percentile of the floor forces' moment on the joint's shorter side and of
    the 20 ms torque, and the peak ratio. Then the body's tilt (head link z . up) over time."""
    from gaitc.dynamics.estimator import figures, outcome

    found = _case_body(name)
    if found is None:
        return
    case, profile, traj = found
    rec, dt, step, settled = _record_contacts(case, profile, traj)
    up = floor_normal(settled[3:7]) if FAMILIES[case.family][1] == "spatial" and start == "mujoco" else None
    env = Environment.from_meta(traj.meta)
    est = figures(traj, env, "stick", 0.02, outcome(traj, profile, env, up=up))
    w = max(1, round(0.02 / dt))
    kernel = np.ones(w) / w

    def smooth(x: np.ndarray) -> np.ndarray:
        flat = x.reshape(x.shape[0], -1)
        return np.stack([np.convolve(c, kernel, mode="same") for c in flat.T], axis=1).reshape(x.shape)

    at = np.clip(np.round(traj.time / dt).astype(int), 0, rec["normal"].shape[0] - 1)
    late = traj.time > 2.0
    Nm, Fm = smooth(rec["normal"])[at], smooth(rec["force"])[at]
    Ne, Fe = est.normal_force, np.asarray(est.link_force)
    Rm, Re = rec["R"][at], est.world.R
    mu = env.friction

    def lateral(F: np.ndarray, R: np.ndarray) -> np.ndarray:  # along the floor, across the link's axis
        x = R[..., :, 0] * np.array([1.0, 1.0, 0.0])
        x /= np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-12)
        return F[..., 1] * x[..., 0] - F[..., 0] * x[..., 1]

    lm, le = lateral(Fm, Rm), lateral(Fe, Re)
    print(f"# {case.label}\n\nfloor mu {mu:.3f}; MuJoCo settled with the head link's z . up = "
          f"{float(rec['R'][0, 0, 2, 2]):+.2f}\n")
    print("| link | N mean MuJoCo / est | touching MuJoCo / est | MuJoCo points | |F| / mu N (20 ms) MuJoCo / est | "
          "lateral RMS MuJoCo / est | correlation |\n|---|---|---|---|---|---|---|")
    touch = rec["normal"] > 1e-3
    pts = np.where(touch, rec["points"], np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        um = np.hypot(Fm[..., 0], Fm[..., 1]) / (mu * Nm)
        ue = np.hypot(Fe[..., 0], Fe[..., 1]) / (mu * Ne)
    touching = touch[at][late]
    for k in range(len(profile.links)):
        loaded_m = late & (Nm[:, k] > 0.05 * Nm[late].sum(axis=1).mean() / Nm.shape[1])
        loaded_e = late & (Ne[:, k] > 0)
        a, b = lm[late, k], le[late, k]
        corr = np.corrcoef(a, b)[0, 1] if a.std() > 0 and b.std() > 0 else np.nan
        points = np.nanmean(pts[at][late, k]) if touching[:, k].any() else 0.0
        grip_m = np.nanmedian(um[loaded_m, k]) if loaded_m.any() else np.nan
        grip_e = np.nanmedian(ue[loaded_e, k]) if loaded_e.any() else np.nan
        print(f"| {k} | {Nm[late, k].mean():.2f} / {Ne[late, k].mean():.2f} | {touching[:, k].mean():.2f} / "
              f"{(Ne[late, k] > 0).mean():.2f} | {points:.1f} | {grip_m:.2f} / {grip_e:.2f} | "
              f"{np.sqrt((a * a).mean()):.3f} / {np.sqrt((b * b).mean()):.3f} | {corr:+.2f} |")
    axes = [j.axis for j in profile.joints]
    L = np.array([link.length for link in profile.links])
    joints_m = (rec["centre"] + 0.5 * L[None, :, None] * rec["R"][..., :, 0])[:, 1:]
    cm = smooth(_contact_part(rec["force"], rec["moment"], rec["R"], joints_m, axes))[at]
    ce = windowed(_contact_part(Fe, np.asarray(est.link_moment), Re, est.world.p[:, 1:-1], axes),
                  max(1, round(0.02 * traj.rate)))
    per_step = np.ones(max(1, round(0.02 / step))) / max(1, round(0.02 / step))
    torque = np.stack([np.convolve(c, per_step, mode="same") for c in rec["torque"].T], axis=1)
    tm = torque[np.clip(np.round(traj.time / step).astype(int), 0, torque.shape[0] - 1)]
    print("\n| joint | floor's moment, shorter side, p95 MuJoCo / est | 20 ms torque p95 MuJoCo / est | peak "
          "est / MuJoCo |\n|---|---|---|---|")
    for j, axis in enumerate(axes):
        p95 = [float(np.percentile(np.abs(x[late, j]), 95)) for x in (cm, ce, tm, est.sustained_torque)]
        peak = float(np.abs(torque[:, j]).max())
        print(f"| {j + 1} {axis} | {p95[0]:.3f} / {p95[1]:.3f} | {p95[2]:.3f} / {p95[3]:.3f} | "
              f"{est.peak_torque[j] / max(peak, 1e-12):.2f} |")
    print("\n| t s | tilt MuJoCo (head, middle, tail) | tilt estimate |\n|---|---|---|")
    mid = Rm.shape[1] // 2
    for t in np.arange(0.0, traj.duration + 1e-9, 1.0):
        i = min(int(round(t * traj.rate)), traj.samples - 1)
        print(f"| {t:.1f} | {Rm[i, 0, 2, 2]:+.2f} {Rm[i, mid, 2, 2]:+.2f} {Rm[i, -1, 2, 2]:+.2f} | "
              f"{Re[i, 0, 2, 2]:+.2f} {Re[i, mid, 2, 2]:+.2f} {Re[i, -1, 2, 2]:+.2f} |")



#: --variants: MuJoCo settings changed one at a time (the estimator's side is unchanged)
VARIANTS = {
    "as in the matrix": {},
    "servo damping kv 3x": {"kv": 3.0},
    "servo damping kv 0.3x": {"kv": 0.3},
    "servo damping stall torque / max speed": {"servo": True},
    "contact time constant 2.5 ms (solref; 5 ms default)": {"solref": (0.0025, 1.0)},
    "contact time constant 10 ms": {"solref": (0.01, 1.0)},
    "time step / 2": {"step": 0.5},
}


def variants(name: str) -> None:
    """``--variants "flapping #0"``: what MuJoCo's sustained peak depends on. The case is run with
    each of ``VARIANTS`` (kv: one damping for every joint, that factor times the median of the
    joints' default kv) and compared with the estimate of the same body: where a variant changes
    the servos' damping, the estimator gets it too (the profile's ``servo.damping``), so both
    engines see one servo."""
    from gaitc.sim.mjcf import SimSettings, joint_gains

    found = _case_body(name)
    if found is None:
        return
    case, profile, traj = found
    env = Environment.from_meta(traj.meta)
    print(f"# {case.label}\n\n| MuJoCo variant | largest joint N m | estimator's N m | estimate / MuJoCo, largest | "
          "joints within 25 % | sat. |\n|---|---|---|---|---|---|")
    for label, change in VARIANTS.items():
        settings = SimSettings(timestep=_timestep(profile) * change.get("step", 1.0),
                               solref=change.get("solref", SimSettings().solref))
        if "servo" in change:
            settings = dataclasses.replace(settings, kv=_settings(profile, "servo").kv)
        if "kv" in change:
            settings = dataclasses.replace(
                settings, kv=float(np.median(joint_gains(profile, settings)[1])) * change["kv"])
        _variant_row(label, traj, profile, settings, env)


def _variant_row(label: str, traj, profile, settings, env: Environment) -> None:
    """One ``--variants`` row: MuJoCo with ``settings``, the estimator on the same servos."""
    from gaitc.sim.run import simulate

    if settings.kv is not None:  # the same damping for the estimator: the profile's servo.damping
        joints = tuple(dataclasses.replace(j, servo=dataclasses.replace(j.servo, damping=settings.kv))
                       for j in profile.joints)
        est_profile = dataclasses.replace(profile, joints=joints)
    else:
        est_profile = profile
    est = estimate(traj, est_profile, env).peak_torque
    sim = simulate(traj, profile, settings, estimate=False)
    peak = np.array([j.peak_torque for j in sim.joints])
    rated = peak >= RATED * peak.max()
    within = np.abs(est[rated] / peak[rated] - 1) <= WITHIN
    print(f"| {label} | {peak.max():.3f} | {est.max():.3f} | {est.max() / peak.max():.2f} | {int(within.sum())} of "
          f"{int(rated.sum())} | {sum(j.saturated for j in sim.joints)} |", flush=True)


def main() -> None:
    try:
        import mujoco  # noqa: F401
    except ImportError:
        print("MuJoCo is not installed (pip install gaitc[sim]): nothing to compare against")
        return
    args = sys.argv[1:]
    global STEP_HALVINGS
    STEP_HALVINGS = int(args[args.index("--step-halvings") + 1]) if "--step-halvings" in args else STEP_HALVINGS
    cache = Path(args[args.index("--cache") + 1]) if "--cache" in args else None
    if "--diagnostic" in args:
        diagnostic(cache)
        return
    if "--bending" in args:
        bending(cache)
        return
    if "--stiffness" in args:
        stiffness(args[args.index("--stiffness") + 1], cache)
        return
    if "--variants" in args:
        variants(args[args.index("--variants") + 1])
        return
    if "--contacts" in args:
        contacts(args[args.index("--contacts") + 1], args[args.index("--start") + 1] if "--start" in args else "own")
        return
    if "--series" in args:
        series(args[args.index("--series") + 1])
        return
    if "--matrix" in args:
        half = args[args.index("--half") + 1] if "--half" in args else None
        damping = args[args.index("--damping") + 1] if "--damping" in args else "model"
        if damping not in DAMPINGS:
            print(f"--damping {damping!r}: expected one of {', '.join(DAMPINGS)}")
            return
        start = args[args.index("--start") + 1] if "--start" in args else "own"
        if start not in STARTS:
            print(f"--start {start!r}: expected one of {', '.join(STARTS)}")
            return
        matrix("--quick" in args, half, cache, damping, start)
        return
    for case in CASES + (MORE if "--all" in args else []):
        run(*case)


if __name__ == "__main__":
    main()

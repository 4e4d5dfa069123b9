"""The check over time blocks (gaitc.check.blocked) gives the unblocked check's results.

The oracle is the unblocked computation itself (the estimator and the self-collision test run once
over the whole trajectory), which the blocks must reproduce to rounding at every sample: on every
built-in gait, with blocks small enough to cut through ramps, a sequence's segment joins and
landings. And the memory of a check grows with the trajectory's per-sample results only.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from gaitc.check import blocked, resolve_environment, run_checks
from gaitc.check.collision import check_collisions, separations
from gaitc.dynamics.estimator import estimate, outcome
from gaitc.dynamics.kinematics import link_frames
from gaitc.files import builtin, limits
from gaitc.files.profile import load_profile
from gaitc.gait.compiler import compile_gait

RATE = 40.0


def _close(a, b, what: str, rtol: float = 1e-9, atol: float = 1e-12) -> None:
    """Equal to rounding, relative to the largest |value| (the iterative solves converge to 1e-10
    of the load, every instant on its own; a state carried wrongly across a seam differs by the
    load itself)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, what
    assert np.array_equal(np.isfinite(a), np.isfinite(b)), what
    ok = np.isfinite(a)
    scale = float(np.abs(a[ok]).max(initial=0.0))
    assert np.all(np.abs(a[ok] - b[ok]) <= rtol * scale + atol), (what, float(np.abs(a[ok] - b[ok]).max()))


@pytest.fixture(scope="module")
def compiled():
    cache = {}

    def get(gait: str):
        if gait not in cache:
            cache[gait] = compile_gait(gait, rate=RATE)
        return cache[gait]
    return get


SIZES = ((97, 41), (160, 64), (230, 90))


@pytest.fixture(scope="module")
def unblocked(compiled):
    cache: dict = {}

    def get(gait: str):
        if gait not in cache:
            traj, profile = compiled(gait)
            env, _ = resolve_environment(traj)
            cache[gait] = (traj, profile, env, outcome(traj, profile, env))
        return cache[gait]
    return get


@pytest.mark.parametrize("gait,block,pad", [(g, b, p) for g in builtin.names("gaits") for b, p in SIZES])
def test_blocked_estimate_equals_unblocked(gait: str, block: int, pad: int, unblocked) -> None:
    traj, profile, env, whole = unblocked(gait)
    stats: dict = {}
    part = blocked.blocked_outcome(traj, profile, env, block=block, pad=pad, stats=stats)
    for name in ("torque", "torque_tail", "normal", "required", "slip", "cog", "pull"):
        _close(getattr(whole, name), getattr(part, name), f"{gait} {block}: {name}")
    # what the contact could not balance: noise about zero on most instants
    _close(whole.residual, part.residual, f"{gait} {block}: residual", atol=1e-9)
    assert np.array_equal(whole.impact, part.impact)
    assert stats["seams"] > 0  # it was cut and joined


@pytest.mark.parametrize("gait,profile", [("traveling-wave", "chen2007-planar"), ("sim16-wave", None),
                                          ("bar-wave", None), ("flapping", None), ("sidewinding", None)])
def test_seams_are_taken(gait: str, profile: str | None) -> None:
    """The blocks do join (not one block grown over the whole run), planar and spatial, both models."""
    traj, prof = compile_gait(gait, profile, rate=RATE)
    env, _ = resolve_environment(traj)
    for model in ("stick", "chapter"):
        stats: dict = {}
        joined = blocked.blocked_outcome(traj, prof, env, model, block=120, pad=50, stats=stats)
        assert stats["seams"] >= 2, stats
        whole = outcome(traj, prof, env, model)
        _close(whole.torque, joined.torque, f"{gait} {model}")
        _close(whole.cog, joined.cog, f"{gait} {model} cog")


@pytest.mark.parametrize("gait", builtin.names("gaits"))
def test_blocked_collisions_equal_unblocked(gait: str, compiled) -> None:
    traj, profile = compiled(gait)
    frames = link_frames(profile, traj.angles)
    want = check_collisions(profile, frames.R, frames.p, traj.time)
    whole = separations(profile, frames.R, frames.p)
    for block in (7, 64, 500):
        res = blocked.blocked_collisions(profile, traj, block=block)
        assert np.array_equal(res.first_hit, whole.first_hit)
        hit = whole.first_hit >= 0
        assert np.array_equal(res.min_separation[hit], whole.min_separation[hit])
        assert check_collisions(profile, None, None, traj.time, result=res) == want


def test_collision_found_across_blocks(compiled) -> None:
    """A collision in one block only: its first contact and deepest overlap, at their times."""
    traj, profile = compiled("traveling-wave")
    angles = np.array(traj.angles)
    T = angles.shape[0]
    angles[T // 2: T // 2 + 5] = np.radians(85.0)  # curled up for 5 samples in the middle
    curled = traj.with_angles(angles)
    frames = link_frames(profile, curled.angles)
    want = check_collisions(profile, frames.R, frames.p, curled.time)
    assert want[0] and want[0][0].code == "collision"
    assert check_collisions(profile, None, None, curled.time,
                            result=blocked.blocked_collisions(profile, curled, block=T // 2 + 2)) == want


@pytest.mark.parametrize("gait", ["flapping", "sim16-wave"])
def test_report_equals_unblocked(gait: str, monkeypatch: pytest.MonkeyPatch, compiled) -> None:
    traj, profile = compiled(gait)
    monkeypatch.setattr(limits, "CHECK_BLOCK_BYTES", 2**40)
    whole = run_checks(traj, profile)
    monkeypatch.setattr(limits, "CHECK_BLOCK_BYTES", 200 * limits.work_bytes(profile))
    monkeypatch.setattr(limits, "CHECK_PAD_TIME", 1.5)
    monkeypatch.setattr(blocked, "COLLISION_LINK_STEPS", 100 * len(profile.links))
    part = run_checks(traj, profile)
    assert [(f.code, f.severity, f.joint, f.links) for f in part.findings] == \
        [(f.code, f.severity, f.joint, f.links) for f in whole.findings]
    sustained = estimate(traj, profile, resolve_environment(traj)[0]).sustained_torque
    for a, b in zip(whole.joints, part.joints, strict=True):
        assert a.peak_source == b.peak_source
        # a periodic gait has equal peaks in every period: either instant is the peak
        k = int(np.argmin(np.abs(traj.time - b.peak_time)))
        assert abs(sustained[k, a.index]) == pytest.approx(a.peak_torque, rel=1e-7)
        assert a.peak_torque == pytest.approx(b.peak_torque, rel=1e-7)
        assert a.rms_torque == pytest.approx(b.rms_torque, rel=1e-7)
    assert part.distance == pytest.approx(whole.distance, rel=1e-7)
    assert part.energy_per_distance == pytest.approx(whole.energy_per_distance, rel=1e-7)


def _check_peak(duration: float) -> tuple[int, int]:
    traj, profile = compile_gait("traveling-wave", "chen2007-planar", rate=RATE, duration=duration)
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        run_checks(traj, profile)
        return tracemalloc.get_traced_memory()[1] - base, traj.samples
    finally:
        tracemalloc.stop()


def test_check_memory_grows_only_with_results(monkeypatch: pytest.MonkeyPatch) -> None:
    """Peak memory of run_checks on two durations: the growth per sample is that of the results
    kept per sample (well under the 7 kB per sample the unblocked estimator took), not the work."""
    monkeypatch.setattr(limits, "CHECK_BLOCK_BYTES", 400 * limits.work_bytes(load_profile("chen2007-planar")))
    monkeypatch.setattr(limits, "CHECK_PAD_TIME", 2.0)
    monkeypatch.setattr(blocked, "COLLISION_LINK_STEPS", 9 * 400)
    (short, n_short), (long, n_long) = _check_peak(100.0), _check_peak(400.0)
    per_sample = (long - short) / (n_long - n_short)
    assert per_sample < 1500, per_sample


def _sidewinding_blocked(duration: float):
    """Sidewinding's blocked estimate over ``duration`` s: (peak bytes traced, trajectory, profile,
    outcome, stats)."""
    traj, profile = compile_gait("sidewinding", rate=RATE, duration=duration)
    env, _ = resolve_environment(traj)
    stats: dict = {}
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        out = blocked.blocked_outcome(traj, profile, env, block=160, pad=64, stats=stats)
        return tracemalloc.get_traced_memory()[1] - base, traj, profile, out, stats
    finally:
        tracemalloc.stop()


def test_long_sidewinding_is_checked_in_bounded_blocks():
    """Sidewinding lies on its side: its rest depends on how it lay before (a block that put the body
    down from straight above found another face for ~3 s), so its blocks never agreed and the
    whole run was held in one block. Each block now starts from its predecessor's rest: the seams
    are taken, no block grows, the memory per sample is that of the results kept, and the joined
    estimate is the unblocked one to rounding."""
    short, traj_s, _, _, stats_s = _sidewinding_blocked(40.0)
    long, traj, profile, part, stats = _sidewinding_blocked(160.0)
    for st in (stats_s, stats):
        assert st["refused"] <= st["seams"] // 4 and st["largest"] <= 2 * 160, st
    per_sample = (long - short) / (traj.samples - traj_s.samples)
    assert per_sample < 1500, per_sample  # the unblocked estimate works in ~7 kB per sample
    whole = outcome(traj, profile, resolve_environment(traj)[0])
    for name in ("torque", "torque_tail", "normal", "required", "slip", "cog", "pull"):
        _close(getattr(whole, name), getattr(part, name), f"sidewinding 160 s: {name}")
    assert np.array_equal(whole.impact, part.impact)

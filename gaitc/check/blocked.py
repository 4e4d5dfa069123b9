"""The check's heavy stages over time blocks: memory grows with the output, not with the work.

The estimator holds some hundred numbers per link and sample while it works, the self-collision
test a few dozen; over an hour at 100 Hz that is gigabytes. Both are run here a block of samples at
a time and joined, so the peak is the trajectory, the per-sample results the check keeps (torques,
friction need) and one block's work.

Self-collision (``blocked_collisions``): the pairs' smallest separations, their first times and
first contacts are minima over time, so per-block results join exactly: the smallest value (the
earliest on a tie), the first contact.

The estimator (``blocked_outcome``) carries state from sample to sample: the support pair the body
rests on, a fall in progress, the travel catching up with its supports' grip, the windows over
which a landing's impulse is spread (they look back and forward a few elastic times). A spatial
body's rest is history-dependent (it may lie on either side; put down from straight above it
could find another face for seconds), so each block starts from how its predecessor had the body
lying at its first sample (``outcome(up=)``). Each block
is computed with ``pad`` samples of its neighbours on either side, and a seam between two blocks
is taken only where both computations agree over ``2 * check`` samples around it: there the
later block's state has become the earlier one's (a deterministic sequence from the same state
goes on the same way), and the earlier block's results do not yet feel its end. Where they
disagree (a carry or a fall spanning the seam), the block grows by another block and the seam is
tried further on. The joined results are the unblocked ones to rounding; the CoG's travel and
heading, integrated from zero in every block, are continued across each seam.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from gaitc.check.collision import PairResult, separations
from gaitc.types import Profile, Trajectory

if TYPE_CHECKING:
    from gaitc.dynamics.estimator import Outcome
    from gaitc.dynamics.kinematics import Frames

#: agreement at a seam: relative to the largest |value| of the compared samples
SEAM_RTOL = 1e-6
#: link-steps per block of the self-collision test
COLLISION_LINK_STEPS = 100_000


def block_size(profile: Profile, rate: float) -> tuple[int, int]:
    """(samples kept per block, samples of overlap on each side) for ``profile`` at ``rate``
    (``gaitc.files.limits.check_block``: the memory model the plan refuses oversized gaits by)."""
    from gaitc.files.limits import check_block

    return check_block(profile, rate)


def planar_run(profile: Profile, traj: Trajectory) -> bool | None:
    """None where the whole trajectory is computed in the plane (no yaw joint moves), else False:
    every block is computed in space as the whole is (``link_frames(planar=...)``)."""
    yaw = np.array([j.axis == "yaw" for j in profile.joints], dtype=bool)
    return None if not yaw.any() or not np.any(traj.angles[:, yaw]) else False


def part(traj: Trajectory, lo: int, hi: int) -> Trajectory:
    """Samples lo..hi-1 of ``traj`` (views, no copy)."""
    s = None if traj.s is None else traj.s[lo:hi]
    return Trajectory(traj.time[lo:hi], traj.angles[lo:hi], traj.joints, traj.rate, traj.provenance, s,
                      dict(traj.meta))


def whole_frames(profile: Profile, traj: Trajectory) -> Frames | None:
    """The whole run's link frames when both stages below take it as one block (a short check):
    then they are computed once, for both; None for a longer run, whose blocks make their own."""
    n = traj.samples
    B, P = block_size(profile, traj.rate)
    if not 0 < n <= min(_collision_block(profile), B + 2 * P):
        return None
    from gaitc.dynamics.kinematics import link_frames

    return link_frames(profile, traj.angles)


# ------------------------------------------------------------------------------------------ collision


def _collision_block(profile: Profile) -> int:
    """Samples per block of the self-collision test."""
    return max(1024, COLLISION_LINK_STEPS // max(len(profile.links), 1))


def blocked_collisions(profile: Profile, traj: Trajectory, block: int | None = None,
                       frames: Frames | None = None) -> PairResult:
    """``collision.separations`` of the whole trajectory, computed a block of samples at a time;
    ``frames``: the whole run's link frames (``whole_frames``), used when it is one block."""
    from gaitc.dynamics.kinematics import link_frames

    T = traj.samples
    size = block or _collision_block(profile)
    if frames is not None and frames.samples == T <= size:
        return separations(profile, frames.R, frames.p)
    planar = planar_run(profile, traj)
    merged: PairResult | None = None
    for lo in range(0, T, size):
        hi = min(T, lo + size)
        frames = link_frames(profile, traj.angles[lo:hi], planar)
        res = separations(profile, frames.R, frames.p)
        del frames
        res = PairResult(res.pairs, res.min_separation, res.min_index + lo,
                         np.where(res.first_hit >= 0, res.first_hit + lo, -1))
        merged = res if merged is None else _join_pairs(merged, res)
    if merged is None:  # no samples
        frames = link_frames(profile, traj.angles)
        return separations(profile, frames.R, frames.p)
    return merged


def _join_pairs(a: PairResult, b: PairResult) -> PairResult:
    """Two blocks' pair results as one (b later than a): smallest separation (earliest on a tie),
    first contact."""
    take = b.min_separation < a.min_separation
    hit = np.where(a.first_hit >= 0, a.first_hit, b.first_hit)
    return PairResult(a.pairs, np.where(take, b.min_separation, a.min_separation),
                      np.where(take, b.min_index, a.min_index), hit)


# ------------------------------------------------------------------------------------------ estimator


def blocked_outcome(traj: Trajectory, profile: Profile, env, friction_model: str = "stick",
                    block: int | None = None, pad: int | None = None, stats: dict | None = None):
    """``estimator.outcome`` of the whole trajectory, computed over overlapping blocks and joined at
    seams where neighbouring blocks agree (module notes). ``block``/``pad``: samples (tests);
    ``stats``: filled with the seams taken and the seams refused."""
    from gaitc.dynamics.estimator import lying_first, outcome, worse
    from gaitc.dynamics.kinematics import link_frames

    T = traj.samples
    B, P = block_size(profile, traj.rate)
    B, P = block or B, pad or P
    if T <= B + 2 * P:
        return outcome(traj, profile, env, friction_model)
    check = max(2, P // 4)

    planar = planar_run(profile, traj)
    stats = {} if stats is None else stats
    stats.update(seams=0, refused=0, largest=0)
    # a first pose that falls may come to rest in more than one lie: each is run through the
    # blocks, and the worse taken of the joined runs, as the whole run's outcome does
    lies = [None] if planar is None else lying_first(link_frames(profile, traj.angles[:1], planar))
    joined = [_blocks(traj, profile, env, friction_model, B, P, check, planar, lie, stats) for lie in lies]
    return worse(joined, profile, traj.rate)


def _blocks(traj: Trajectory, profile: Profile, env, friction_model: str, B: int, P: int, check: int,
            planar: bool | None, up0: np.ndarray | None, stats: dict):
    """``blocked_outcome`` from the first lie ``up0`` (None: the rest found from straight above)."""
    from gaitc.dynamics.estimator import outcome
    from gaitc.dynamics.kinematics import link_frames

    T = traj.samples

    def run(lo: int, hi: int, up: np.ndarray | None):
        piece = part(traj, lo, hi)
        return lo, outcome(piece, profile, env, friction_model, link_frames(profile, piece.angles, planar), up,
                           lies=False)

    def lying(block, at: int) -> np.ndarray | None:
        """How a block's body lies at sample ``at`` (where the next block starts from)."""
        first, out = block
        return None if out.up is None else out.up[at - first]

    join = _Joiner(T)
    start, start_up = 0, up0  # the current block's first kept sample, how the body lies at its first
    current = run(0, min(T, B + P), up0)
    end = min(T, B)
    while end < T:
        nxt_up = lying(current, end - P)
        nxt = run(end - P, min(T, end + B + P), nxt_up)
        if _agree(current, nxt, end - check, min(T, end + check)):
            join.add(start, end, current[1], current[0])
            stats["seams"] += 1
            stats["largest"] = max(stats["largest"], end - start)
            start, start_up, current, end = end, nxt_up, nxt, min(T, end + B)
            continue
        stats["refused"] += 1
        # no seam here: this block grows by one block and its end is tried again further on
        end = min(T, end + B)
        current = None  # (its memory back before the larger block is computed)
        current = run(max(0, start - P), min(T, end + P), start_up)
    # the last block runs to the end
    if current[0] + current[1].torque.shape[0] < T:
        current = run(max(0, start - P), T, start_up)
    join.add(start, T, current[1], current[0])
    stats["largest"] = max(stats["largest"], T - start)
    return join.result()


def _agree(a, b, lo: int, hi: int) -> bool:
    """Do two blocks' outcomes (first sample, outcome) agree on samples lo..hi-1?"""
    (a0, oa), (b0, ob) = a, b
    for name in ("normal", "required", "torque"):
        x = np.asarray(getattr(oa, name))[lo - a0:hi - a0]
        y = np.asarray(getattr(ob, name))[lo - b0:hi - b0]
        both = np.isfinite(x) & np.isfinite(y)
        if not np.array_equal(np.isfinite(x), np.isfinite(y)):
            return False
        scale = float(np.max(np.abs(np.where(both, x, 0.0)), initial=0.0))
        if not np.all(np.abs(np.where(both, x - y, 0.0)) <= SEAM_RTOL * scale + 1e-12):
            return False
    ia = np.asarray(oa.impact)[lo - a0:hi - a0]
    ib = np.asarray(ob.impact)[lo - b0:hi - b0]
    return bool(np.array_equal(ia, ib))


def _turned(v: np.ndarray, angle: float) -> np.ndarray:
    """(n, 3) vectors with their x, y turned by ``angle`` rad about z."""
    out = np.array(v, dtype=float)
    if angle:
        c, s = math.cos(angle), math.sin(angle)
        out[:, 0] = c * v[:, 0] - s * v[:, 1]
        out[:, 1] = s * v[:, 0] + c * v[:, 1]
    return out


class _Joiner:
    """One outcome of samples 0..T-1 from the kept spans of the blocks, added in order (each
    block's arrays are copied in and may then be dropped).

    Every block integrates the body's travel and turn from zero at its first sample, so its floor
    frame is the whole run's turned about the vertical and moved (wherever the blocks agree, the
    rates are the same). At each seam both blocks hold the seam sample: the later block's frame is
    turned by the heading difference there and moved so that its CoG lands on the earlier one's;
    floor-frame vectors (pull, residual) are turned alike."""

    def __init__(self, T: int) -> None:
        self.T = T
        self.first: Outcome | None = None
        # (outcome, its first sample, its turn, its shift) of the last block added
        self.prev: tuple[Outcome, int, float, np.ndarray] | None = None

    def _allocate(self, out) -> None:
        T, J, N = self.T, out.torque.shape[1], out.normal.shape[1]
        self.first = out
        self.torque, self.tail = np.empty((T, J)), np.empty((T, J))
        self.cog, self.pull, self.residual = np.empty((T, 3)), np.empty((T, 3)), np.empty((T, 6))
        self.required, self.slip = np.empty(T), np.empty(T)
        self.normal = np.empty((T, N))
        self.impact = np.empty(T, dtype=bool)
        self.heading = None if out.heading is None else np.empty(T)

    def add(self, lo: int, hi: int, out, off: int) -> None:
        if self.first is None:
            self._allocate(out)
        turn, shift = 0.0, np.zeros(3)  # this block's frame -> the whole run's
        if self.prev is not None:
            p_out, p_off, p_turn, p_shift = self.prev
            at, here = lo - p_off, lo - off
            if self.heading is not None and p_out.heading is not None and out.heading is not None:
                turn = float(p_out.heading[at] + p_turn - out.heading[here])
            seam = _turned(p_out.cog[at:at + 1], p_turn)[0] + p_shift
            shift = seam - _turned(out.cog[here:here + 1], turn)[0]
            shift[2] = 0.0
        k = slice(lo - off, hi - off)
        self.torque[lo:hi] = out.torque[k]
        self.tail[lo:hi] = out.torque_tail[k]
        self.required[lo:hi] = out.required[k]
        self.slip[lo:hi] = out.slip[k]
        self.normal[lo:hi] = out.normal[k]
        self.impact[lo:hi] = out.impact[k]
        self.cog[lo:hi] = _turned(out.cog[k], turn) + shift
        self.pull[lo:hi] = _turned(out.pull[k], turn)
        self.residual[lo:hi, :3] = _turned(out.residual[k, :3], turn)
        self.residual[lo:hi, 3:] = _turned(out.residual[k, 3:], turn)
        if self.heading is not None and out.heading is not None:
            self.heading[lo:hi] = out.heading[k] + turn
        self.prev = (out, off, turn, shift)

    def result(self) -> Outcome:
        self.prev = None
        assert self.first is not None, "no block was added"
        return replace(self.first, torque=self.torque, torque_tail=self.tail, cog=self.cog, required=self.required,
                       slip=self.slip, pull=self.pull, residual=self.residual, normal=self.normal,
                       impact=self.impact, heading=self.heading, deferred=_no_deferred)


def _no_deferred():
    raise NotImplementedError("a blocked estimate keeps no link forces or world poses: run the estimator "
                              "unblocked for them")

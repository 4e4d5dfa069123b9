"""``gaitc plot``: one figure with joint angles, joint torques and body shapes, stacked.

* angles: one small panel per joint, its angle (deg) over time, with the joint-space range that the
  servo allows shaded: ``servo_angle = sign * q + offset`` must lie in the servo's ``range``, so q
  lies between ``(lo - offset) / sign`` and ``(hi - offset) / sign``;
* torques: one panel per joint, the estimated torque (thin: raw; thick: averaged over the
  check's window, the value checked) with the limit ``+-torque_margin x stall_torque`` dashed;
* shape: the body at chosen times resting on the floor, stacked, as a side view for a body that
  bends only in its vertical plane, and as side and top views otherwise.

Sequences (``sequence:`` gaits) mark their segments on the time axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitc.plot.body import Poses, silhouettes
from gaitc.types import Profile, Trajectory

WIDTH = 10.0  # inches, default figure width
_PANEL_H = 1.15  # inches per row of joint panels


@dataclass(frozen=True)
class PlotData:
    """What a figure draws: the trajectory, the robot, torques (T, J) N m if asked, poses if asked."""

    traj: Trajectory
    profile: Profile
    torque: np.ndarray | None = None
    sustained: np.ndarray | None = None
    poses: Poses | None = None
    title: str = ""
    window: float = 0.02


def joint_range(profile: Profile, j: int) -> tuple[float, float]:
    """(low, high) rad: the joint angles the servo's range allows, through the calibration."""
    joint = profile.joints[j]
    lo, hi = joint.servo.range
    a, b = (lo - joint.offset) / joint.sign, (hi - joint.offset) / joint.sign
    return (min(a, b), max(a, b))


def grid_shape(count: int) -> tuple[int, int]:
    """(rows, columns) of small panels for ``count`` joints."""
    cols = 1 if count <= 3 else 2 if count <= 8 else 3
    return math.ceil(count / cols), cols


def shape_height(poses: Poses, width: float) -> float:
    """Inches for the shape section: the stacked snapshots drawn at equal scale across ``width``."""
    from gaitc.plot.body import VIEWS

    views = ("side",) if poses.planar else ("side", "top")
    panel = max((width - 0.9 * len(views)) / len(views), 1.0)
    ratio = 0.0
    for view in views:
        a, b = VIEWS[view][:2]
        offsets, _ = snapshot_offsets(poses, view)
        xs = poses.corners[..., a]
        ys = poses.corners[..., b] + offsets[:, None, None]
        ratio = max(ratio, float(np.ptp(ys)) / max(float(np.ptp(xs)), 1e-6))
    return float(np.clip(1.0 + panel * ratio * 1.1, 1.8, 12.0))


def section_heights(data: PlotData, what: tuple[str, ...], width: float = WIDTH) -> list[float]:
    """Inches for each section of the figure."""
    rows, _ = grid_shape(len(data.traj.joints))
    out = []
    for kind in what:
        if kind in ("angles", "torques"):
            out.append(0.6 + rows * _PANEL_H)
        else:
            assert data.poses is not None
            out.append(shape_height(data.poses, width))
    return out


def _joint_title(profile: Profile, j: int) -> str:
    joint = profile.joints[j]
    return f"joint {j} {joint.name} ({joint.axis}, chapter {j + 2})"


def _segments(ax: Any, traj: Trajectory) -> None:
    segs = traj.meta.get("segments") or []
    if len(segs) < 2:
        return
    for seg in segs:
        ax.axvspan(seg["start"], seg["end"], color="0.5", alpha=0.06, lw=0)


def _panels(sub: Any, count: int) -> list[Any]:
    rows, cols = grid_shape(count)
    axes = sub.subplots(rows, cols, sharex=True, squeeze=False)
    flat = list(axes.ravel())
    for ax in flat[count:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    # the panels whose bottom neighbour is hidden still need their time labels
    for k in range(count):
        if k + cols >= count and k + cols < rows * cols:
            flat[k].xaxis.set_tick_params(labelbottom=True)
            flat[k].set_xlabel("t (s)")
    return flat[:count]


def draw_angles(sub: Any, data: PlotData) -> None:
    traj, profile = data.traj, data.profile
    t = np.asarray(traj.time)
    q = np.degrees(np.asarray(traj.angles))
    sub.suptitle("Joint angles (shaded: the servo's range, in joint angles)", fontsize="medium")
    for j, ax in enumerate(_panels(sub, len(traj.joints))):
        lo, hi = np.degrees(joint_range(profile, j))
        ax.axhspan(lo, hi, color="tab:green", alpha=0.12, lw=0)
        ax.axhline(lo, color="tab:green", lw=0.6)
        ax.axhline(hi, color="tab:green", lw=0.6)
        _segments(ax, traj)
        outside = (q[:, j] < lo) | (q[:, j] > hi)
        ax.plot(t, q[:, j], color="tab:blue", lw=1.0)
        if outside.any():
            ax.plot(t[outside], q[outside, j], ".", color="tab:red", ms=2)
        pad = 0.08 * (hi - lo)
        ax.set_ylim(min(lo, q[:, j].min()) - pad, max(hi, q[:, j].max()) + pad)
        ax.set_title(_joint_title(profile, j), fontsize="small")
        ax.set_ylabel("deg", fontsize="small")
        ax.tick_params(labelsize="x-small")


def draw_torques(sub: Any, data: PlotData) -> None:
    traj, profile = data.traj, data.profile
    assert data.torque is not None and data.sustained is not None
    t = np.asarray(traj.time)
    sub.suptitle(f"Estimated joint torques (thick: {data.window * 1000:g} ms average, dashed: the limit "
                 "torque_margin x stall_torque)", fontsize="medium")
    for j, ax in enumerate(_panels(sub, len(traj.joints))):
        limit = profile.joints[j].servo.torque_limit
        raw, avg = data.torque[:, j], data.sustained[:, j]
        _segments(ax, traj)
        ax.plot(t, raw, color="tab:orange", lw=0.5, alpha=0.5)
        over = np.abs(avg) > limit
        ax.plot(t, avg, color="tab:purple", lw=1.1)
        if over.any():
            ax.plot(t[over], avg[over], ".", color="tab:red", ms=2)
        ax.axhline(limit, color="tab:red", ls="--", lw=0.8)
        ax.axhline(-limit, color="tab:red", ls="--", lw=0.8)
        ax.axhline(0, color="0.6", lw=0.4)
        top = max(limit, float(np.abs(avg).max()) if avg.size else 0.0) * 1.15
        ax.set_ylim(-top, top)
        peak = float(np.abs(avg).max()) if avg.size else 0.0
        ax.set_title(f"{_joint_title(profile, j)}: peak {peak:.3f} N m", fontsize="small")
        ax.set_ylabel("N m", fontsize="small")
        ax.tick_params(labelsize="x-small")


def snapshot_offsets(poses: Poses, view: str) -> tuple[np.ndarray, float]:
    """Vertical offsets that stack the snapshots of ``view`` without overlap, and the gap."""
    from gaitc.plot.body import VIEWS

    b = VIEWS[view][1]
    lo = poses.corners[..., b].reshape(len(poses.time), -1).min(axis=1)
    hi = poses.corners[..., b].reshape(len(poses.time), -1).max(axis=1)
    height = float((hi - lo).max()) if len(lo) else 0.0
    gap = max(0.25 * height, 0.02)
    offsets = np.zeros(len(lo))
    for k in range(1, len(lo)):
        offsets[k] = offsets[k - 1] + lo[k - 1] - hi[k] - gap
    return offsets, gap


def draw_body(ax: Any, corners: np.ndarray, stripe: np.ndarray, view: str, dz: float = 0.0,
              color: Any = "tab:blue", floor: bool = True, label: str | None = None) -> list[Any]:
    """Draw one pose (corners (N, 8, 3), stripe (N, 2, 3)) in ``view``, shifted up by ``dz``.

    Returns the artists (for animation)."""
    from matplotlib.collections import LineCollection, PolyCollection

    from gaitc.plot.body import VIEWS

    a, b = VIEWS[view][:2]
    polys = [poly + np.array([0.0, dz]) for poly in silhouettes(corners, view)]
    coll = PolyCollection(polys, facecolors=color, edgecolors="black", linewidths=0.5, alpha=0.55)
    ax.add_collection(coll)
    lines = LineCollection([seg[:, [a, b]] + np.array([0.0, dz]) for seg in stripe], colors="black",
                           linewidths=1.4)
    ax.add_collection(lines)
    head = corners[0, :, [a, b]].mean(axis=1) + np.array([0.0, dz])
    marker = ax.plot([head[0]], [head[1]], "o", color="tab:red", ms=3, zorder=5)[0]
    artists = [coll, lines, marker]
    if floor and view in ("side", "end"):
        artists.append(ax.axhline(dz, color="0.4", lw=0.8))
    if label:
        from matplotlib.transforms import blended_transform_factory

        top = float(corners[..., b].max()) + dz
        tr = blended_transform_factory(ax.transAxes, ax.transData)
        artists.append(ax.text(0.005, top, label, transform=tr, fontsize="x-small", va="bottom"))
    return artists


def draw_shapes(sub: Any, data: PlotData) -> None:
    assert data.poses is not None
    poses = data.poses
    views = ("side",) if poses.planar else ("side", "top")
    what = "side view" if poses.planar else "side and top views"
    sub.suptitle(f"Body shape on the floor ({what}; red dot: head; black: each link's back)", fontsize="medium")
    axes = sub.subplots(1, len(views), squeeze=False)[0]
    import matplotlib as mpl

    cmap = mpl.colormaps["viridis"]
    for ax, view in zip(axes, views, strict=True):
        offsets, _ = snapshot_offsets(poses, view)
        F = len(poses.time)
        for k in range(F):
            color = cmap(0.15 + 0.7 * k / max(F - 1, 1))
            draw_body(ax, poses.corners[k], poses.stripe[k], view, offsets[k], color=color,
                      label=f"t = {poses.time[k]:.2f} s")
        from gaitc.plot.body import VIEWS

        a, b, xl, yl = VIEWS[view]
        xs = poses.corners[..., a]
        ys = poses.corners[..., b] + offsets[:, None, None]
        pad = 0.05 * max(float(np.ptp(xs)), 0.05)
        ax.set_xlim(float(xs.min()) - pad, float(xs.max()) + pad)
        ax.set_ylim(float(ys.min()) - pad, float(ys.max()) + pad)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl if view == "top" else "z (m), snapshots stacked")
        ax.set_title(f"{view} view", fontsize="small")
        ax.tick_params(labelsize="x-small")


DRAW = {"angles": draw_angles, "torques": draw_torques, "shape": draw_shapes}


def make_figure(data: PlotData, what: tuple[str, ...], size: tuple[float, float] | None = None) -> Any:
    """The figure with one section per entry of ``what`` (angles, torques, shape), stacked."""
    from gaitc.plot import require_matplotlib

    require_matplotlib()
    from matplotlib.figure import Figure

    width = size[0] if size is not None else WIDTH
    heights = section_heights(data, what, width)
    height = size[1] if size is not None else sum(heights) + (0.4 if data.title else 0.0)
    fig = Figure(figsize=(width, height), layout="constrained")
    if data.title:
        fig.suptitle(data.title, fontsize="large")
    subs = fig.subfigures(len(what), 1, height_ratios=heights, squeeze=False)[:, 0]
    for sub, kind in zip(subs, what, strict=True):
        DRAW[kind](sub, data)
    return fig

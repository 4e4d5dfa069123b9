"""The body as it lies on the floor, for drawing: every link's box and a stripe on its back.

Poses are the estimator's: ``TorqueEstimate.world``, every link in the floor frame (X along the
initial heading, Z up from the floor), the body's travel and roll included. They follow the whole
trajectory (a spatial body's roll depends on its previous pose), so they are found for every
sample and only then cut to the times drawn. A lateral-rolling gait therefore shows the body
rolling: the stripe on each link's back (its +z face) turns with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitc.types import Profile, Trajectory


@dataclass(frozen=True)
class Poses:
    """Where the body is at some times (rest coordinates, m).

    time:    (F,) s
    points:  (F, N+1, 3) chain points: head tip, joints, tail tip
    corners: (F, N, 8, 3) every link's box corners
    stripe:  (F, N, 2, 3) a segment along the middle of each link's back (+z face)
    planar:  the body stays in its x-z plane (side view enough)
    cog:     (F, 3) the centre of gravity
    """

    time: np.ndarray
    points: np.ndarray
    corners: np.ndarray
    stripe: np.ndarray
    planar: bool
    cog: np.ndarray


def is_planar_gait(traj: Trajectory, profile: Profile) -> bool:
    """True when no yaw joint moves: the body bends only in its vertical plane."""
    yaw = [j for j, joint in enumerate(profile.joints) if joint.axis == "yaw"]
    return not yaw or bool(np.all(np.asarray(traj.angles)[:, yaw] == 0.0))


def _stripe(frames) -> np.ndarray:
    """(T, N, 2, 3): a segment along the middle of each link's back (its +z face), 80 % long."""
    half_len, half_h = 0.4 * frames.sizes[:, 0], 0.5 * frames.sizes[:, 2]
    x_axis, z_axis = frames.R[..., :, 0], frames.R[..., :, 2]  # (T, N, 3)
    back = frames.com + half_h[None, :, None] * z_axis
    return np.stack([back + half_len[None, :, None] * x_axis, back - half_len[None, :, None] * x_axis], axis=2)


def body_poses(traj: Trajectory, profile: Profile, indices: np.ndarray | None = None,
               slope: float | None = None, world=None) -> Poses:
    """Poses of the body at samples ``indices`` (all when None), on the floor.

    world: the estimator's link poses in the floor frame (``TorqueEstimate.world``, the body's
    travel included); when None the estimator is run here on the gait's floor (its ``slope``
    replaced when one is given).
    """
    if world is None:
        from dataclasses import replace

        from gaitc.check import resolve_environment
        from gaitc.dynamics import estimate

        env = resolve_environment(traj)[0]
        if slope is not None:
            env = replace(env, slope=slope)
        world = estimate(traj, profile, env).world
    planar = is_planar_gait(traj, profile)
    points, corners, stripe = world.p, world.box_corners(), _stripe(world)
    idx = np.arange(traj.samples) if indices is None else np.asarray(indices, dtype=int)
    return Poses(np.asarray(traj.time)[idx], points[idx], corners[idx], stripe[idx], planar, world.cog[idx])


def hull2d(points: np.ndarray) -> np.ndarray:
    """(k, 2) the convex hull of 2-D ``points`` (P, 2), counter-clockwise (monotone chain)."""
    pts = np.unique(np.round(points, 12), axis=0)
    if len(pts) <= 2:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


#: projections: name -> (horizontal axis, vertical axis) of rest coordinates, and axis labels
VIEWS = {
    "side": (0, 2, "x (m)", "z (m)"),
    "top": (0, 1, "x (m)", "y (m)"),
    "end": (1, 2, "y (m)", "z (m)"),
}


def silhouettes(corners: np.ndarray, view: str) -> list[np.ndarray]:
    """The outline of every link's box (N, 8, 3) seen in ``view``: N polygons (k, 2)."""
    a, b = VIEWS[view][:2]
    return [hull2d(box[:, [a, b]]) for box in corners]

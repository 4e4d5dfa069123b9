"""``gaitc plot --animate -o FIG.gif``: the body moving on the floor, frame by frame.

A body that bends only in its vertical plane is shown from the side; a spatial body from the
side, end-on (looking from the tail) and from above, where a rolling gait's roll is plain to see
from the stripe along each link's back. The camera follows the body; the floor's grid lines scroll
past, so the body keeps its size however far it travels. Frames are the trajectory's samples at
``fps`` per second of gait time (at most ``max_frames``; beyond that the frames are spread out and
played slower, so that the GIF still runs in real time). Drawn on matplotlib's Agg canvas,
written by Pillow, atomically.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitc.plot.body import VIEWS, Poses, body_poses, silhouettes
from gaitc.types import Profile, Trajectory

if TYPE_CHECKING:
    from matplotlib.typing import HashableList


def frame_indices(traj: Trajectory, fps: float, max_frames: int) -> tuple[np.ndarray, float]:
    """(sample indices of the frames, playback frames per second) for a real-time animation."""
    wanted = max(int(math.floor(traj.duration * fps + 1e-9)) + 1, 1)
    step = max(1, math.ceil(wanted / max_frames))
    times = np.arange(0, wanted, step) / fps
    idx = np.unique(np.clip(np.round(times * traj.rate).astype(int), 0, traj.samples - 1))
    return idx, fps / step


def _nice_step(extent: float) -> float:
    """A round grid spacing (1, 2 or 5 x 10^k m) giving about six lines over ``extent``."""
    raw = max(extent, 1e-3) / 6
    base = 10 ** math.floor(math.log10(raw))
    return next(m * base for m in (1, 2, 5, 10) if m * base >= raw)


def _limits(rel: np.ndarray, view: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """Fixed view limits around the body, ``rel`` (F, N, 8, 3) corners relative to the CoG's foot."""
    a, b = VIEWS[view][:2]
    xs, ys = rel[..., a], rel[..., b]
    pad = 0.05 * max(float(np.ptp(xs)), float(np.ptp(ys)), 0.05)
    ylo = min(float(ys.min()), 0.0) if view in ("side", "end") else float(ys.min())
    return (float(xs.min()) - pad, float(xs.max()) + pad), (ylo - pad, float(ys.max()) + pad)


def _grid_lines(lo: float, hi: float, offset: float, step: float, span: tuple[float, float],
                vertical: bool) -> list[np.ndarray]:
    """Floor lines at world coordinates k * step, seen from a camera at ``offset``: segments over
    ``span`` in the other direction; vertical lines when ``vertical``."""
    first = math.ceil((lo + offset) / step)
    last = math.floor((hi + offset) / step)
    out = []
    for k in range(first, last + 1):
        c = k * step - offset
        out.append(np.array([[c, span[0]], [c, span[1]]]) if vertical else np.array([[span[0], c], [span[1], c]]))
    return out


def animate(traj: Trajectory, profile: Profile, path: str, *, fps: float = 15.0, max_frames: int = 240,
            size: tuple[float, float] | None = None, dpi: float = 80.0,
            title: str = "", world=None, progress: Callable[[int, int], None] | None = None) -> int:
    """Write a GIF of the body moving to ``path``; returns the number of frames.

    The camera follows the body (its centre of gravity's foot stays put) and the floor's grid lines,
    fixed in the world, scroll past: the body keeps its size however far it travels.
    world: the estimator's link poses in the floor frame (``TorqueEstimate.world``); when None the
    estimator is run on the gait's floor. progress: None or ``tick(done, total)``, called as the
    frames are drawn.
    """
    from gaitc.plot import require_matplotlib, require_pillow

    require_matplotlib()
    require_pillow()
    from matplotlib.figure import Figure

    from gaitc.files.fileio import write_atomic

    idx, play_fps = frame_indices(traj, fps, max_frames)
    poses = body_poses(traj, profile, idx, world=world)
    camera = _Camera.following(poses)
    layout, auto_size = _layout(camera, poses.planar)
    fig = Figure(figsize=auto_size if size is None else size, layout="constrained", dpi=dpi)
    artists = _add_views(fig, layout, camera)
    heading = fig.suptitle("", fontsize="medium")

    def update(k: int) -> None:
        _draw_views(artists, camera, k)
        moved = float(np.hypot(*(poses.cog[k, :2] - poses.cog[0, :2])))
        heading.set_text(f"{title}  t = {poses.time[k]:.2f} s, moved {moved:.3f} m (grid {camera.step:g} m)".strip())

    frames = _render(fig, [a for group in artists for a in group[:4]] + [heading], update, len(idx), progress)
    write_atomic(path, _gif_bytes(frames, play_fps))
    return len(idx)


@dataclass(frozen=True, eq=False, repr=False)
class _Camera:
    """The camera over the body's CoG: per frame its shift (F, 3) and the body relative to it, each
    view's fixed limits and the floor grid's spacing."""

    shift: np.ndarray
    corners: np.ndarray
    stripe: np.ndarray
    limits: dict[str, tuple[tuple[float, float], tuple[float, float]]]
    step: float

    @classmethod
    def following(cls, poses: Poses) -> _Camera:
        """The camera following ``poses``' CoG on the floor, with the views the body needs."""
        shift = np.zeros_like(poses.cog)
        shift[:, :2] = poses.cog[:, :2]  # camera: over the CoG, on the floor
        rel_corners = poses.corners - shift[:, None, None, :]
        rel_stripe = poses.stripe - shift[:, None, None, :]
        views = ("side",) if poses.planar else ("side", "end", "top")
        limits = {view: _limits(rel_corners, view) for view in views}
        step = _nice_step(max(x1 - x0 for (x0, x1), _ in limits.values()))
        return cls(shift, rel_corners, rel_stripe, limits, step)


def _layout(camera: _Camera, planar: bool) -> tuple[list[HashableList[str]], tuple[float, float]]:
    """(the views' mosaic, the figure size in inches fitting their limits)."""
    def tall(view: str, width: float) -> float:
        (x0, x1), (y0, y1) = camera.limits[view]
        return width * (y1 - y0) / max(x1 - x0, 1e-6)

    width = 8.0
    layout: list[HashableList[str]]
    if planar:
        layout = [["side"]]
        height = 1.1 + tall("side", width - 0.8)
    else:
        layout = [["side", "end"], ["top", "top"]]
        height = 1.6 + max(tall("side", width / 2 - 0.8), tall("end", width / 2 - 0.8)) + tall("top", width - 0.8)
    return layout, (width, float(np.clip(height, 2.2, 9.0)))


def _add_views(fig: Any, layout: list[HashableList[str]], camera: _Camera) -> list[tuple[Any, Any, Any, Any, str]]:
    """Each view's axes with its fixed limits and labels; its (grid, bodies, stripes, head, view) artists."""
    from matplotlib.collections import LineCollection, PolyCollection

    axes = fig.subplot_mosaic(layout)
    artists: list[tuple[Any, Any, Any, Any, str]] = []
    names = {"side": "side", "top": "from above", "end": "end-on (from the tail)"}
    for view in camera.limits:
        ax = axes[view]
        _, _, xl, yl = VIEWS[view]
        (x0, x1), (y0, y1) = camera.limits[view]
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(xl + ", following the body", fontsize="x-small")
        ax.set_ylabel(yl, fontsize="x-small")
        ax.tick_params(labelsize="xx-small")
        ax.set_title(names[view], fontsize="small")
        if view in ("side", "end"):
            ax.axhline(0.0, color="0.4", lw=0.8)
        grid = LineCollection([], colors="0.85", linewidths=0.8, zorder=0)
        polys = PolyCollection([], facecolors="tab:blue", edgecolors="black", linewidths=0.5, alpha=0.6)
        lines = LineCollection([], colors="black", linewidths=1.5)
        for coll in (grid, polys, lines):
            ax.add_collection(coll)
        (head,) = ax.plot([], [], "o", color="tab:red", ms=3, zorder=5)
        artists.append((grid, polys, lines, head, view))
    return artists


def _draw_views(artists: list[tuple[Any, Any, Any, Any, str]], camera: _Camera, k: int) -> None:
    """Set every view's moving artists to frame ``k``: the scrolled floor grid, the body, the head."""
    for grid, polys, lines, head, view in artists:
        a, b = VIEWS[view][:2]
        (x0, x1), (y0, y1) = camera.limits[view]
        segs = _grid_lines(x0, x1, camera.shift[k, a], camera.step, (y0, y1) if view == "top" else (0.0, -1.0), True)
        if view == "top":
            segs += _grid_lines(y0, y1, camera.shift[k, b], camera.step, (x0, x1), False)
        else:  # tick marks on the floor line
            segs = [np.array([[s[0, 0], 0.0], [s[0, 0], y0]]) for s in segs]
        grid.set_segments(segs)
        polys.set_verts(silhouettes(camera.corners[k], view))
        lines.set_segments([seg[:, [a, b]] for seg in camera.stripe[k]])
        centre = camera.corners[k, 0][:, [a, b]].mean(axis=0)
        head.set_data([centre[0]], [centre[1]])


def _render(fig: Any, moving: list[Any], update: Callable[[int], None], count: int,
            progress: Callable[[int, int], None] | None) -> list[Any]:
    """The ``count`` frames as paletted Pillow images, ``update(k)`` setting the moving artists of each."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    # Lay the figure out and draw what does not move once (axes, ticks, floor line); per frame
    # restore that background and draw only the moving artists (blitting): ~5x faster than a
    # full redraw of every frame.
    canvas = FigureCanvasAgg(fig)
    for a in moving:
        a.set_animated(True)
    canvas.draw()
    fig.set_layout_engine("none")
    background = canvas.copy_from_bbox(fig.bbox)
    frames: list[Any] = []
    for k in range(count):
        update(k)
        canvas.restore_region(background)
        for a in moving:
            fig.draw_artist(a)
        rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())
        # one palette for every frame (the first frame's): Pillow then stores only what changed
        frames.append(rgb.quantize(colors=64, method=Image.Quantize.MEDIANCUT) if not frames
                      else rgb.quantize(palette=frames[0], dither=Image.Dither.NONE))
        if progress is not None:
            progress(k + 1, count)
    return frames


def _gif_bytes(frames: list[Any], play_fps: float) -> bytes:
    """The frames as one looping GIF played at ``play_fps``."""
    import io

    buf = io.BytesIO()
    frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:], optimize=False,
                   duration=max(int(round(1000 / play_fps)), 20), loop=0)
    return buf.getvalue()

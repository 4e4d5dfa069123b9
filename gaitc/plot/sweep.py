"""``gaitc sweep --plot``: figures of a one- or two-parameter sweep.

One parameter: the sustained peak torque of every joint against it (the joints asked for with
``--joint`` drawn bold, the others thin), with the servo limit and pass/fail marks; energy per
distance (eq. 32) against it; and, with ``--joint``, that joint's torque over time for each value
(the layout of the chapter's Figs. 8 and 9). Two parameters: maps of the worst torque margin and of
the energy per distance over the grid, failing points crossed out.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gaitc.analysis.evaluate import Row
from gaitc.analysis.grid import Axis
from gaitc.errors import InputError


def _axis_values(axis: Axis) -> tuple[np.ndarray, str]:
    """Values in the unit people read (degrees for angles) and the axis label."""
    v = np.asarray(axis.values, dtype=float)
    from gaitc.files.units import SI_NAME

    if axis.dimension == "angle":
        return np.degrees(v), f"{axis.name} (deg)"
    unit = SI_NAME.get(axis.dimension, "")
    return v, f"{axis.name} ({unit})" if unit else axis.name


def _array(rows: list[Row], attr: str) -> np.ndarray:
    return np.array([getattr(r, attr) if r.error is None else math.nan for r in rows], dtype=float)


def plot_sweep(axes: list[Axis], rows: list[Row], path: str, *, joint_names: list[str],
               joints: list[int] | None = None, title: str = "", dpi: float = 100.0,
               size: tuple[float, float] | None = None) -> None:
    """Write the figure of a sweep over one or two axes to ``path`` (.png, .svg, .pdf)."""
    from gaitc.plot import require_matplotlib, save_figure

    require_matplotlib()
    from matplotlib.figure import Figure

    if len(axes) == 1:
        with_series = bool(joints) and any(r.series for r in rows)
        panels = 3 if with_series else 2
        fig = Figure(figsize=size or (9.0, 3.2 * panels), layout="constrained")
        subs = fig.subplots(panels, 1, squeeze=False)[:, 0]
        _one_axis(subs, axes[0], rows, joint_names, joints or [])
    elif len(axes) == 2:
        fig = Figure(figsize=size or (11.0, 4.6), layout="constrained")
        subs = fig.subplots(1, 2, squeeze=False)[0]
        _two_axes(fig, subs, axes, rows)
    else:
        raise InputError(f"--plot draws sweeps over one or two parameters, this one varies {len(axes)}")
    if title:
        fig.suptitle(title, fontsize="medium")
    save_figure(fig, path, dpi)


def _one_axis(subs: Any, axis: Axis, rows: list[Row], names: list[str], chosen: list[int]) -> None:
    x, label = _axis_values(axis)
    good = [r for r in rows if r.error is None and r.peak_torque]
    J = len(good[0].peak_torque) if good else 0
    peak = np.full((len(rows), J), np.nan)
    for i, r in enumerate(rows):
        if r.error is None and len(r.peak_torque) == J:
            peak[i] = r.peak_torque
    ax = subs[0]
    import matplotlib as mpl

    cmap = mpl.colormaps["tab10"]
    for j in range(J):
        if j in chosen:
            continue
        ax.plot(x, peak[:, j], color="0.7", lw=0.8, marker=".", ms=3)
    for k, j in enumerate(chosen):
        ax.plot(x, peak[:, j], color=cmap(k % 10), lw=2.0, marker="o", ms=4,
                label=f"joint {j} {names[j]} (chapter {j + 2})")
    limits = {round(v, 12) for r in good for v in r.torque_limit}
    for lim in sorted(limits):
        ax.axhline(lim, color="tab:red", ls="--", lw=0.9)
    if limits:
        ax.text(0.995, max(limits), " limit", color="tab:red", fontsize="x-small", ha="right", va="bottom",
                transform=ax.get_yaxis_transform())
    top = np.nanmax(peak, axis=1) if J else np.full(len(rows), np.nan)
    ok = np.array([r.ok for r in rows])
    if ok.any():
        ax.plot(x[ok], top[ok], "o", mfc="none", mec="tab:green", ms=9, label="passes check")
    if (~ok).any():
        ax.plot(x[~ok], top[~ok], "x", color="tab:red", ms=8, label="fails check")
    ax.set_xlabel(label)
    ax.set_ylabel("sustained peak torque (N m)")
    ax.set_title("Peak torque per joint (grey: the other joints)", fontsize="small")
    ax.legend(fontsize="x-small", loc="best")
    ax = subs[1]
    ax.plot(x, _array(rows, "energy_per_distance"), "o-", color="tab:blue")
    ax.set_xlabel(label)
    ax.set_ylabel("E per distance (J/m)")
    ax.set_title("Energy per unit distance (eq. 32)", fontsize="small")
    if len(subs) > 2:
        ax = subs[2]
        cmap = mpl.colormaps["viridis"]
        n = len(rows)
        for i, r in enumerate(rows):
            for j in chosen:
                if j in r.series and r.time:
                    ax.plot(r.time, r.series[j], color=cmap(0.1 + 0.8 * i / max(n - 1, 1)), lw=0.9,
                            label=f"{axis.name} = {axis.format(axis.values[i])}" + (
                                f", joint {names[j]}" if len(chosen) > 1 else ""))
        ax.set_xlabel("t (s)")
        ax.set_ylabel("torque (N m)")
        which = ", ".join(f"{names[j]} (chapter {j + 2})" for j in chosen)
        ax.set_title(f"Torque of joint {which} over time", fontsize="small")
        ax.legend(fontsize="x-small", loc="upper right", ncols=2)


def _two_axes(fig: Any, subs: Any, axes: list[Axis], rows: list[Row]) -> None:
    xa, xl = _axis_values(axes[0])
    ya, yl = _axis_values(axes[1])
    shape = (len(axes[0].values), len(axes[1].values))
    margin = _array(rows, "worst_margin").reshape(shape) * 100.0
    energy = _array(rows, "energy_per_distance").reshape(shape)
    ok = np.array([r.ok for r in rows]).reshape(shape)
    for ax, values, what, cmap in ((subs[0], margin, "worst torque margin (%)", "RdYlGn"),
                                   (subs[1], energy, "E per distance (J/m)", "viridis")):
        finite = values[np.isfinite(values)]
        kw = {}
        if what.startswith("worst") and finite.size:
            span = max(abs(float(finite.min())), abs(float(finite.max())), 1e-9)
            kw = {"vmin": -span, "vmax": span}
        mesh = ax.pcolormesh(_edges(ya), _edges(xa), np.ma.masked_invalid(values), cmap=cmap, shading="flat", **kw)
        fig.colorbar(mesh, ax=ax, label=what)
        yy, xx = np.meshgrid(ya, xa)
        ax.plot(yy[~ok], xx[~ok], "x", color="black", ms=6, label="fails check")
        ax.set_xlabel(yl)
        ax.set_ylabel(xl)
        ax.set_title(what, fontsize="small")
        if (~ok).any():
            ax.legend(fontsize="x-small", loc="upper right")


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around the centres ``v`` (pcolormesh with one cell per grid value)."""
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])

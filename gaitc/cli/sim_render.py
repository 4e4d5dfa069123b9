"""Render a simulation result: tables for people, one JSON object for programs, a figure.

The JSON object is ``SimResult.summary()``: at least ``forward``, ``lateral`` (m, in the start
frame: forward along the head direction of the initial pose, lateral to the robot's left),
``speed`` (m/s), ``heading_change`` (rad), ``obstacles`` (``height``, ``crossed``, ...), ``joints``
(``name``, ``peak_torque``, ``estimated_peak_torque``, ``ratio``, ...) and ``settings``.
"""

from __future__ import annotations

import json
import math

from gaitc.sim.run import SimResult


def to_json(result: SimResult) -> str:
    """The summary as indented JSON text (NaN and infinities become null)."""

    def clean(value):
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [clean(v) for v in value]
        return value

    return json.dumps(clean(result.summary()), indent=2)


def settings_line(result: SimResult) -> str:
    """One line stating every physics setting that shapes the figures."""
    s = result.settings
    kp, kv = s["kp"], s["kv"]
    same = max(kp) - min(kp) < 1e-9
    gains = f"kp {kp[0]:.3g} N m/rad" if same else f"kp {min(kp):.3g}..{max(kp):.3g} N m/rad"
    gains += f", kv {min(kv):.3g}..{max(kv):.3g} N m s/rad"
    return (
        f"MuJoCo {s['mujoco']}: time step {1000 * s['timestep']:g} ms, {s['integrator']} integrator, "
        f"{s['solver']} solver ({s['iterations']} iterations, tolerance {s['tolerance']:g}), "
        f"{s['cone']} cone, "
        f"condim {s['condim']}, solref {s['solref'][0]:g} {s['solref'][1]:g}, "
        f"solimp {' '.join(f'{v:g}' for v in s['solimp'])}; floor mu {s['friction']:g}, slope "
        f"{math.degrees(s['slope']):.1f} deg; servos: {gains}, armature {s['armature']:g} kg m^2, "
        f"force limit = stall torque; settle {s['settle']:g} s; targets {s['interpolation']}; torque "
        f"averaged over {1000 * s['averaged_over']:.0f} ms like the estimator"
    )


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def render(result: SimResult) -> None:
    """Print the result as tables (rich on a terminal, tab-separated otherwise)."""
    from gaitc.cli.output import printable
    from gaitc.cli.tables import print_table

    L = result.body_length
    T = result.duration or 1.0
    rows = [[name, _fmt(value), _fmt(value / L, 2), _fmt(value / T, 4)]
            for name, value in (("forward", result.forward), ("lateral", result.lateral),
                                ("distance", result.distance))]
    print_table("Motion (start frame: forward = head direction of the initial pose, lateral = to its left)",
                ["quantity", "m", "body lengths", "m/s"], rows)
    epd = result.energy_per_distance
    print_table("Gait", ["quantity", "value"], [
        ["duration", f"{result.duration:g} s"],
        ["heading change", f"{math.degrees(result.heading_change):.1f} deg"],
        ["energy (eq. 32 numerator)", f"{result.energy:.3f} J"],
        ["energy per distance", "-" if epd is None else f"{epd:.2f} J/m"],
        ["links touching the floor (mean)",
         f"{result.mean_links_touching:.2f} of {len(result.floor_contact)}"],
        ["floor contact per link", " ".join(f"{100 * f:.0f}%" for f in result.floor_contact)],
    ])
    if result.bars:
        print_table("Obstacles (bars across the path)", [
            "height m", "distance m", "side", "touched", "crossed", "crossed at s", "rear past far face m"], [
            [f"{b.height:g}", f"{b.distance:g}", b.side, "yes" if b.touched else "no",
             "YES" if b.crossed else "no", _fmt(b.crossed_time, 2), _fmt(b.progress)] for b in result.bars])
    print_table("Joint torques (simulated vs the built-in estimator, stick friction)", [
        "joint", "axis", "peak N m", "raw peak", "RMS", "estimate", "ratio", "stall", "saturated",
        "max error deg", "tracking"], [
        [j.name, j.axis, _fmt(j.peak_torque), _fmt(j.raw_peak_torque), _fmt(j.rms_torque),
         _fmt(j.estimated_peak_torque), _fmt(j.ratio, 2), f"{j.stall_torque:g}",
         f"{100 * j.saturated_fraction:.1f}%" + (" SAT" if j.saturated else ""),
         f"{math.degrees(j.max_tracking_error):.1f}",
         "LOST" if j.lost_tracking else "ok"] for j in result.joints])
    if result.self_contacts:
        print_table("Self-contact of non-adjacent links", ["links", "first at s", "for s", "deepest mm"], [
            [f"{c.name_a} - {c.name_b}", f"{c.first_time:.2f}", f"{c.duration:.2f}",
             f"{1000 * c.max_depth:.1f}"] for c in result.self_contacts])
    print(printable(settings_line(result)))
    for warning in result.warnings:
        print(f"warning: {printable(warning)}")


def plot(result: SimResult, path: str) -> None:
    """Write a figure: the path seen from above (start and end body, bars) and the joint torques."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        from gaitc.sim import MissingExtraError

        raise MissingExtraError("--plot needs matplotlib: pip install 'gaitc[plot]'") from None
    import io
    from pathlib import Path

    import numpy as np

    from gaitc.files.fileio import write_atomic

    fig, (ax_path, ax_tau) = plt.subplots(1, 2, figsize=(13, 5.5))
    links = result.links_path
    ax_path.plot(result.path[:, 0], result.path[:, 1], color="k", lw=1, label="centre of mass")
    for row, colour, label in ((0, "tab:blue", "start"), (-1, "tab:red", "end")):
        ax_path.plot(links[row, :, 0], links[row, :, 1], "o-", color=colour, ms=3,
                     label=f"body at the {label}")
        ax_path.plot(links[row, 0, 0], links[row, 0, 1], "s", color=colour, ms=6)
    for bar in result.settings.get("obstacles", []):
        u = np.array(bar["direction"], dtype=float)
        v = np.array([-u[1], u[0]])
        near, far, half = bar["near_face"], bar["near_face"] + bar["width"], bar["length"] / 2
        corners = np.array([near * u + half * v, far * u + half * v, far * u - half * v,
                            near * u - half * v, near * u + half * v])
        ax_path.fill(corners[:, 0], corners[:, 1], color="tab:brown", alpha=0.4)
        ax_path.text(*(corners[0] + corners[2]) / 2, f"{100 * bar['height']:.0f} cm", ha="center")
    span = max(np.ptp(links[..., 0]), np.ptp(links[..., 1]), 0.2)
    centre = (links[..., :2].reshape(-1, 2).max(axis=0) + links[..., :2].reshape(-1, 2).min(axis=0)) / 2
    ax_path.set_xlim(centre[0] - 0.6 * span, centre[0] + 0.6 * span)
    ax_path.set_ylim(centre[1] - 0.6 * span, centre[1] + 0.6 * span)
    ax_path.set_aspect("equal")
    ax_path.set_xlabel("forward m")
    ax_path.set_ylabel("left m")
    ax_path.set_title(f"path: forward {result.forward:.3f} m, lateral {result.lateral:.3f} m")
    ax_path.legend(loc="best", fontsize=8)
    for j, joint in enumerate(result.joints):
        ax_tau.plot(result.time, result.torque[:, j], lw=0.7, label=joint.name)
    stall = max(j.stall_torque for j in result.joints)
    ax_tau.axhline(stall, color="r", ls="--", lw=0.8)
    ax_tau.axhline(-stall, color="r", ls="--", lw=0.8)
    ax_tau.set_xlabel("time s")
    ax_tau.set_ylabel("actuator torque N m")
    ax_tau.set_title("simulated joint torques (dashed: stall)")
    ax_tau.legend(loc="upper right", fontsize=7, ncol=2)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", dpi=110)
    plt.close(fig)
    write_atomic(path, buffer.getvalue())

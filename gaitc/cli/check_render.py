"""Human output of a Report: rich tables on a terminal, plain lines otherwise.

``render_findings`` is shared by ``check``, ``compile`` and ``stream`` (which refuse on errors and
show why); ``render_report`` adds the per-joint table and the gait's totals.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from gaitc.cli.output import markup, printable
from gaitc.cli.tables import Cell, Column, show_table
from gaitc.files.units import format_quantity
from gaitc.types import Finding, Report

if TYPE_CHECKING:
    from rich.console import Console

    from gaitc.cli.output import PlainConsole

MAX_ROWS = 20  # findings listed before "... and N more"
_STYLE = {"error": "bold red", "warning": "yellow", "info": "dim"}


def _time(t: float | None) -> str:
    return "-" if t is None else f"{t:.3f} s"


def plain_finding(f: Finding) -> str:
    """One line: ``severity: code: where: message``."""
    return f"{f.severity}: {f.code}: {f.text}"


def _rich(console: Console | PlainConsole) -> Console:
    """A console on a terminal: always rich's (``gaitc.cli.output.console``)."""
    from rich.console import Console

    assert isinstance(console, Console), console
    return console


def render_findings(report: Report, console: Console | PlainConsole | None = None, max_rows: int = MAX_ROWS) -> None:
    """The findings (errors first) as a rich table on a terminal, one plain line each otherwise.

    console: where to print; None prints to stderr (so a command's stdout keeps only its data).
    """
    if console is None:
        from gaitc.cli.output import console as make_console

        console = make_console(stderr=True)
    findings = report.findings
    shown, more = findings[:max_rows], len(findings) - max_rows
    verdict = (f"check {'passed' if report.ok else 'FAILED'}: {len(report.errors)} error(s), "
               f"{len(report.warnings)} warning(s)")
    if not console.is_terminal:
        for f in shown:
            console.print(printable(plain_finding(f)), markup=False, highlight=False, soft_wrap=True)
        if more > 0:
            console.print(f"... and {more} more", markup=False, highlight=False)
        console.print(verdict, markup=False, highlight=False)
        return
    if findings:
        columns = [Column("severity", label=""), *(Column(head) for head in ("code", "where", "time", "value",
                                                                             "limit", "message"))]
        rows = [[(c, _STYLE[f.severity]) for c in (f.severity, f.code, f.where, _time(f.time),
                                                    format_quantity(f.value, f.unit, style="compact"),
                                                    format_quantity(f.limit, f.unit, style="compact"),
                                                    f.message)] for f in shown]
        show_table(_rich(console), "Findings", columns, rows, heading=(0, 1))
        if more > 0:
            console.print(f"... and {more} more")
    console.print(verdict, style="bold green" if report.ok else "bold red")


# the joints table's columns; ORDER: the figures that decide the verdict first (torque, speed,
# acceleration, servo angles against their limits), the context after them
_JOINT_COLUMNS = (
    Column("joint", "right"), Column("chapter", "right"), Column("name"), Column("axis"),
    Column("torque N m", "right"), Column("limit", "right", "torque limit"), Column("raw", "right", "raw peak"),
    Column("rms", "right"), Column("t peak", "right", "peak at s"), Column("peak from"),
    Column("speed °/s", "right"), Column("limit", "right", "speed limit"), Column("accel °/s²", "right"),
    Column("angle range °", "right"), Column("servo range °", "right"), Column("margin °", "right"),
)
ORDER = (0, 4, 5, 10, 11, 12, 13, 15, 2, 14, 9, 8, 6, 7, 3, 1)
VERDICT_COLUMNS = 8  # joint, torque and its limit, speed and its limit, acceleration, angle range, margin


def _joint_cells(report: Report) -> tuple[list[str], list[list[tuple[str, bool]]]]:
    """Column heads and, per joint, (cell text, over-limit?) pairs for the joints table."""
    heads = [c.head for c in _JOINT_COLUMNS]
    rows = []
    for j in report.joints:
        deg = math.degrees
        accel_over = j.max_accel is not None and j.peak_accel > j.max_accel
        rows.append([
            (str(j.index), False), (str(j.chapter_joint), False), (j.name, False), (j.axis, False),
            (f"{j.peak_torque:.3f}", j.peak_torque > j.torque_limit), (f"{j.torque_limit:.3f}", False),
            (f"{j.raw_peak_torque:.3f}", False), (f"{j.rms_torque:.3f}", False),
            (f"{j.peak_time:.2f}", False), (j.peak_source, False),
            (f"{deg(j.peak_speed):.0f}", j.peak_speed > j.max_speed), (f"{deg(j.max_speed):.0f}", False),
            (f"{deg(j.peak_accel):.0f}" + ("" if j.max_accel is None else f" / {deg(j.max_accel):.0f}"),
             accel_over),
            (f"{deg(j.servo_min):.1f} .. {deg(j.servo_max):.1f}", j.range_margin < 0),
            (f"{deg(j.range[0]):.0f} .. {deg(j.range[1]):.0f}", False),
            (f"{deg(j.range_margin):.1f}", j.range_margin < 0),
        ])
    return heads, rows


def _totals(report: Report) -> str:
    s = report.settings
    parts = [
        f"distance {report.distance:.3f} m" if math.isfinite(report.distance) else "distance -",
        (f"energy per distance {report.energy_per_distance:.3g} J/m"
         if math.isfinite(report.energy_per_distance) else "energy per distance -"),
        (f"peak friction need {report.required_friction:.2f}"
         + (" (when, and over what load: see the friction warning)"
            if any(f.code == "friction" for f in report.findings) else "")
         + f"; floor mu {s.get('friction')} ({s.get('friction_source')})"
         if math.isfinite(report.required_friction)
         else f"floor mu {s.get('friction')}"),
        f"model {s.get('friction_model')}, window {s.get('window', 0) * 1000:.0f} ms",
        _engine(s),
    ]
    c = report.clearance
    if c is not None:
        parts.append(f"closest links {c.links[0]} & {c.links[1]}: {c.separation * 1000:.1f} mm apart"
                     if c.separation >= 0 else
                     f"deepest overlap {-c.separation * 1000:.1f} mm (links {c.links[0]} & {c.links[1]})")
    return "; ".join(parts)


def _engine(s: dict) -> str:
    engine = s.get("engine", "estimator")
    band = s.get("error_band") or 0.0
    if engine == "estimator":
        low = f"it has read as low as {1 / (1 + band):.2f}x of MuJoCo's; " if band else ""
        return f"torques from the estimator ({low}--engine mujoco to verify)"
    return f"torques from {engine}" + (f" (±{100 * band:.0f} %)" if band else "")


def render_report(report: Report, console: Console | PlainConsole) -> None:
    """Joints table, the gait's totals, then the findings."""
    heads, rows = _joint_cells(report)
    s = report.settings
    robot = str(s.get("profile", ""))
    if (s.get("sources") or {}).get("profile") == "environment":
        from gaitc.cli.common import ENVIRONMENT

        robot += f" (${ENVIRONMENT['profile']})"  # a default the user may have forgotten setting
    title = f"{s.get('gait', '')} on {robot}: {s.get('samples')} frames at {s.get('rate')} Hz"
    if not console.is_terminal:
        console.print(printable(title), markup=False, highlight=False)
        cells = [heads] + [[printable(c) + ("!" if bad else "") for c, bad in r] for r in rows]
        widths = [max(len(r[i]) for r in cells) for i in range(len(heads))]
        for r in cells:
            line = "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True))
            console.print(line, markup=False, highlight=False, soft_wrap=True)
        console.print(printable(_totals(report)), markup=False, highlight=False, soft_wrap=True)
    else:
        styled: list[list[Cell]] = [[(c, "bold red") if bad else c for c, bad in r] for r in rows]
        show_table(_rich(console), title, _JOINT_COLUMNS, styled, order=ORDER, required=VERDICT_COLUMNS,
                   heading=(0, 2))
        console.print(markup(_totals(report)), highlight=False)
    render_findings(report, console)

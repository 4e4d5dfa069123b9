"""The result of ``run_checks``: findings, per-joint figures and the gait's totals, as data.

``Report.to_dict`` is the JSON schema of ``gaitc check --json`` (see docs/check.md): every value
SI (N m, rad, rad/s, rad/s^2, m, J/m), NaN and infinities as ``null``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

from gaitc.check.collision import Clearance
from gaitc.check.findings import Finding

_SEVERITY_ORDER = {"error": 0, "warning": 1, "info": 2}


@dataclass(frozen=True)
class JointSummary:
    """One joint's figures over the whole trajectory (SI units).

    peak_torque: sustained peak |torque| (window average), N m; raw_peak_torque unsmoothed;
    peak_time: s, when the sustained peak happens; peak_source: ``impact`` (a blow: at least
    ``engines.IMPACT_SHARE`` of the peak is gone in a 0.1 s average), ``sustained`` (a load held) or
    ``none`` (under 1 % of the stall torque);
    impact_share: that share; torque_limit = torque_margin x stall_torque, N m; stall_deflection:
    rad the servo yields off its target at stall torque (its stiffness, profile data).
    peak_angle: largest |joint angle|, rad; servo_min/servo_max: the servo angle's extremes, rad;
    range_margin: rad from the nearest range end (negative: outside the range).
    peak_speed/peak_accel: largest |servo rate| (frame to frame), rad/s and rad/s^2.
    peak_power: largest |mechanical power| tau x omega, W.
    """

    index: int
    name: str
    chapter_joint: int
    axis: str
    peak_torque: float
    raw_peak_torque: float
    rms_torque: float
    peak_time: float
    peak_source: str
    impact_share: float
    torque_limit: float
    stall_torque: float
    stall_deflection: float
    peak_speed: float
    max_speed: float
    peak_accel: float
    max_accel: float | None
    peak_angle: float
    servo_min: float
    servo_max: float
    range: tuple[float, float]
    range_margin: float
    peak_power: float


@dataclass(frozen=True)
class Report:
    """Findings (errors first, then by time), per-joint summaries and the gait's totals.

    energy_per_distance: J/m (eq. 32); distance: m moved; required_friction: the largest friction
    coefficient the gait needs (stick model) over time; settings: what the check assumed.
    """

    findings: tuple[Finding, ...]
    joints: tuple[JointSummary, ...]
    energy_per_distance: float
    distance: float
    required_friction: float
    settings: dict = field(default_factory=dict)
    clearance: Clearance | None = None

    @property
    def ok(self) -> bool:
        """True when no finding is an error."""
        return not self.errors

    @property
    def errors(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "error")

    @property
    def warnings(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "warning")

    def summary(self) -> dict:
        """A short form for embedding (e.g. the ``check`` key of a compiled sequence)."""
        return {
            "ok": self.ok,
            "errors": len(self.errors),
            "warnings": len(self.warnings),
            "codes": sorted({f.code for f in self.findings if f.severity != "info"}),
            "settings": _clean(self.settings),
        }

    def to_dict(self) -> dict:
        joints = []
        for j in self.joints:
            d = asdict(j)
            d["range"] = list(j.range)
            joints.append(d)
        clearance = None
        if self.clearance is not None:
            clearance = {"links": list(self.clearance.links), "separation": self.clearance.separation,
                         "time": self.clearance.time}
        return _clean({
            "ok": self.ok,
            "findings": [f.to_dict() for f in self.findings],
            "joints": joints,
            "energy_per_distance": self.energy_per_distance,
            "distance": self.distance,
            "required_friction": self.required_friction,
            "clearance": clearance,
            "settings": self.settings,
        })

    def to_json(self, indent: int | None = 2) -> str:
        """The report as one JSON object (the output of ``gaitc check --json``)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


def sort_findings(findings: list[Finding]) -> tuple[Finding, ...]:
    """Errors first, then warnings, then info; within each, by time (timeless first), then joint."""
    def key(f: Finding) -> tuple:
        return (_SEVERITY_ORDER[f.severity], -1.0 if f.time is None else f.time,
                -1 if f.joint is None else f.joint)

    return tuple(sorted(findings, key=key))


def _clean(x: object) -> object:
    """JSON-ready: floats that are not finite become None, numpy scalars plain Python, tuples lists."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if hasattr(x, "item"):  # numpy scalar
        x = x.item()
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    return x

"""The result of ``run_checks``: findings, per-joint figures and the gait's totals, as data.

``Report.to_dict`` is the JSON schema of ``gaitc check --json`` (see docs/check.md): every value
SI (N m, rad, rad/s, rad/s^2, m, J/m), NaN and infinities as ``null``.
"""

from __future__ import annotations

from gaitc.types import Finding

_SEVERITY_ORDER = {"error": 0, "warning": 1, "info": 2}


def sort_findings(findings: list[Finding]) -> tuple[Finding, ...]:
    """Errors first, then warnings, then info; within each, by time (timeless first), then joint."""
    def key(f: Finding) -> tuple:
        return (_SEVERITY_ORDER[f.severity], -1.0 if f.time is None else f.time,
                -1 if f.joint is None else f.joint)

    return tuple(sorted(findings, key=key))



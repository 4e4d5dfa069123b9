"""A finding is data: what was checked, where (joint or links), when, the value and the limit.

Joints are numbered two ways. Here joint ``j`` (0-based, head first) sits between link ``j`` and
link ``j + 1``. The chapter counts joint *points* 1..n+1 along the body with the free head and
tail ends as 1 and n+1, so joint ``j`` is the chapter's joint ``j + 2``; both are carried so a
report can quote the chapter. Values and limits are SI (rad, rad/s, rad/s^2, N m, m, B/s);
messages show degrees for people.
"""

from __future__ import annotations

from typing import Any

from gaitc.types import Finding, Severity


def chapter_joint(j: int) -> int:
    """The chapter's number of 0-based joint ``j`` (joint points 1..n+1, free ends 1 and n+1)."""
    return j + 2


def joint_finding(
    code: str, severity: Severity, message: str, joint: int, joint_name: str, **fields: Any
) -> Finding:
    """A finding about joint ``joint``, with its chapter number filled in."""
    return Finding(
        code, severity, message, joint=joint, joint_name=joint_name, chapter_joint=chapter_joint(joint),
        **fields,
    )

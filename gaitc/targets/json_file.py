"""``json``: the compiled sequence as one JSON object (DESIGN section 3, docs/targets.md).

    {"format": "gaitc-trajectory/1",
     "gait": {"name", "hash", "source"[, "counter_example"]}, "profile": {"name", "hash"},
     "robot": {"hash", "document": {the resolved profile}},
     "rate": Hz, "time": [T s], "joints": [{"name", "axis"}], "angles": [T x [J rad]],
     "check": {the summary of findings}, "environment": {"friction", "slope"}}

``robot`` is the profile the sequence was compiled for, written as a profile document that the
profile loader reads back to the same Profile (``gaitc.profile_io``), so the file carries its robot.
"""

from __future__ import annotations

import json

from gaitc.model import Profile
from gaitc.targets import Target, register
from gaitc.trajectory import Trajectory

FORMAT = "gaitc-trajectory/1"


def render(traj: Trajectory, profile: Profile) -> bytes:
    """The whole trajectory as JSON (floats written exactly, round-trip safe)."""
    from gaitc.profile_io import profile_document, profile_hash

    p = traj.provenance
    gait = {"name": p.gait, "hash": p.gait_hash, "source": p.source}
    if traj.meta.get("counter_example"):
        gait["counter_example"] = traj.meta["counter_example"]
    doc = {
        "format": FORMAT,
        "gait": gait,
        "profile": {"name": p.profile, "hash": p.profile_hash},
        "robot": {"hash": profile_hash(profile), "document": profile_document(profile)},
        "rate": traj.rate,
        "time": traj.time.tolist(),
        "joints": [{"name": j.name, "axis": j.axis} for j in traj.joints],
        "angles": traj.angles.tolist(),
        "check": traj.meta.get("check", {"ok": None, "note": "not checked"}),
    }
    if "environment" in traj.meta:
        doc["environment"] = traj.meta["environment"]
    return (json.dumps(doc, separators=(",", ":")) + "\n").encode()


TARGET = register(Target(name="json", kind="file", suffix=".json", unit="rad",
                         description="The compiled sequence as JSON (gaitc-trajectory/1)", render=render))

"""``json``: the compiled sequence as one JSON object (DESIGN section 3, docs/targets.md).

    {"format": "gaitc-trajectory/1",
     "gait": {"name", "hash", "source"[, "counter_example"]}, "profile": {"name", "hash"},
     "robot": {"hash", "document": {the resolved profile}},
     "rate": Hz, "time": [T s], "joints": [{"name", "axis"}], "angles": [T x [J rad]],
     "check": {the summary of findings}, "environment": {"friction", "slope"}}

``robot`` is the profile the sequence was compiled for, written as a profile document that the
profile loader reads back to the same Profile (``gaitc.files.profile_io``), so the file carries its robot.
The text is ``json.dumps(document, separators=(",", ":"))`` and a newline, byte for byte; the
``time`` and ``angles`` arrays are written block by block (``gaitc.targets._floats``: Python's
``repr`` of every float, formatted in numpy), so the whole text is never held in memory.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from gaitc.types import Profile, Target, Trajectory

FORMAT = "gaitc-trajectory/1"
BLOCK_VALUES = 32_768  # floats formatted at a time (the formatter's arrays stay in the CPU's cache)


NOT_CHECKED = {"ok": None, "note": "not checked"}


def document(traj: Trajectory, profile: Profile, check: Mapping[str, Any] | None = None) -> dict:
    """The JSON document, with ``time`` and ``angles`` as the trajectory's arrays (not lists);
    ``check`` is the check's summary (None: not checked)."""
    from gaitc.files.profile_io import profile_document, profile_hash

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
        "time": traj.time,
        "joints": [{"name": j.name, "axis": j.axis} for j in traj.joints],
        "angles": traj.angles,
        "check": dict(check) if check is not None else NOT_CHECKED,
    }
    if "environment" in traj.meta:
        doc["environment"] = traj.meta["environment"]
    return doc


def table_text(table: np.ndarray, nested: bool) -> Iterator[bytes]:
    """A float array as a JSON array, block by block: (T,) as ``[a,b]``, (T, J) as ``[[a,b],[c,d]]``."""
    from gaitc.targets._floats import rows_text

    table = np.asarray(table, dtype=float)
    rows = table.shape[0]
    cols = table.shape[1] if nested else 1
    if rows == 0:
        yield b"[]"
        return
    if cols == 0:  # rows without values
        yield b"[" + b",".join([b"[]"] * rows) + b"]"
        return
    yield b"[[" if nested else b"["
    step = max(1, BLOCK_VALUES // cols)
    inner, row_end = b",", (b"],[" if nested else b",")
    for i in range(0, rows, step):
        block = table[i:i + step].reshape(-1, cols)
        last = i + step >= rows
        yield rows_text(block, "repr", inner, row_end, (b"]]" if nested else b"]") if last else row_end)


def stream(traj: Trajectory, profile: Profile, check: Mapping[str, Any] | None = None) -> Iterator[bytes]:
    """The whole trajectory as JSON (floats written exactly, round-trip safe), in chunks."""
    doc = document(traj, profile, check)
    yield b"{"
    for i, (key, value) in enumerate(doc.items()):
        head = (b"," if i else b"") + json.dumps(key).encode() + b":"
        if key in ("time", "angles"):
            yield head
            yield from table_text(value, nested=key == "angles")
        else:
            yield head + json.dumps(value, separators=(",", ":")).encode()
    yield b"}\n"


def render(traj: Trajectory, profile: Profile, check: Mapping[str, Any] | None = None) -> bytes:
    """The whole trajectory as JSON (floats written exactly, round-trip safe)."""
    return b"".join(stream(traj, profile, check))


TARGET = Target(name="json", kind="file", suffix=".json", unit="rad",
                description="The compiled sequence as JSON (gaitc-trajectory/1)", render=render,
                stream=stream, stream_checked=stream)

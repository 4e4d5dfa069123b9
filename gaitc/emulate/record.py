"""The virtual controller's record: every target it accepted, written whole or not at all.

CSV (default)::

    # gaitc emulate record: protocol maestro, unit qus, profile chen2007-spatial
    time_s,channel,value,frame
    0.012345,0,6000,0

``time_s`` is seconds since the emulator started, ``channel`` the channel or bus ID, ``value`` the
target in the protocol's unit, ``frame`` the number of whole frames completed before it. A path
ending in ``.json`` gets one JSON object instead: the summary plus ``events`` as [t, ch, value, frame].
"""

from __future__ import annotations

import io
import json
from pathlib import Path

from gaitc.emulate.controller import VirtualController
from gaitc.files.fileio import write_atomic
from gaitc.targets._text import ascii_printable


def record_bytes(controller: VirtualController, path: Path, summary: dict) -> bytes:
    """The record file's content for ``path`` (CSV, or JSON when the suffix is .json)."""
    if path.suffix.lower() == ".json":
        doc = {"format": "gaitc-emulate-record/1", **summary,
               "events": [[round(e.t, 6), e.channel, e.value, e.frame] for e in controller.events]}
        return (json.dumps(doc, indent=None) + "\n").encode()
    buf = io.StringIO()
    profile = ascii_printable(controller.profile.name) if controller.profile is not None else "none"
    buf.write(f"# gaitc emulate record: protocol {controller.protocol}, unit {controller.unit}, "
              f"profile {profile}\n")
    buf.write("time_s,channel,value,frame\n")
    for e in controller.events:
        buf.write(f"{e.t:.6f},{e.channel},{e.value},{e.frame}\n")
    return buf.getvalue().encode()


def write_record(controller: VirtualController, path: Path, summary: dict) -> None:
    """Write the record atomically (temporary file, then rename)."""
    write_atomic(path, record_bytes(controller, path, summary))


def read_record(path: Path) -> list[tuple[float, int, int, int]]:
    """A CSV or JSON record back as (time_s, channel, value, frame) rows (for tests and tools)."""
    text = Path(path).read_text()
    if Path(path).suffix.lower() == ".json":
        return [(float(t), int(c), int(v), int(f)) for t, c, v, f in json.loads(text)["events"]]
    rows = []
    for line in text.splitlines():
        if not line or line.startswith("#") or line.startswith("time_s"):
            continue
        t, c, v, f = line.split(",")
        rows.append((float(t), int(c), int(v), int(f)))
    return rows

"""``csv``: one row per sample, ``time_s,<joint>_rad,...`` (DESIGN section 3).

Values are ``'%.12g'`` text (what ``np.savetxt(fmt="%.12g")`` writes), formatted in numpy a block
of rows at a time (``gaitc.targets._floats``) and streamed: the whole text is never in memory.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator

import numpy as np

from gaitc.types import Profile, Target, Trajectory

BLOCK_VALUES = 32_768  # floats formatted at a time


def header(traj: Trajectory) -> bytes:
    out = io.StringIO()
    # quoted where a joint name needs it (a comma, a quote, a line break): the header stays one record
    csv.writer(out, lineterminator="\n").writerow(["time_s", *(f"{j.name}_rad" for j in traj.joints)])
    return out.getvalue().encode()


def stream(traj: Trajectory, profile: Profile) -> Iterator[bytes]:
    """Header ``time_s,<joint>_rad,...`` then T rows; 12 significant digits (about 1e-12 rad)."""
    from gaitc.targets._floats import rows_text

    yield header(traj)
    cols = len(traj.joints) + 1
    step = max(1, BLOCK_VALUES // cols)
    for i in range(0, traj.samples, step):
        block = np.column_stack([traj.time[i:i + step], traj.angles[i:i + step]])
        yield rows_text(block, "g12", b",", b"\n", b"\n")


def render(traj: Trajectory, profile: Profile) -> bytes:
    """Header ``time_s,<joint>_rad,...`` then T rows; 12 significant digits (about 1e-12 rad)."""
    return b"".join(stream(traj, profile))


TARGET = Target(name="csv", kind="file", suffix=".csv", unit="rad",
                description="The compiled sequence as CSV: time_s,<joint>_rad,...", render=render,
                stream=stream)

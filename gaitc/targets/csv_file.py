"""``csv``: one row per sample, ``time_s,<joint>_rad,...`` (DESIGN section 3)."""

from __future__ import annotations

import csv
import io

import numpy as np

from gaitc.model import Profile
from gaitc.targets import Target, register
from gaitc.trajectory import Trajectory


def render(traj: Trajectory, profile: Profile) -> bytes:
    """Header ``time_s,<joint>_rad,...`` then T rows; 12 significant digits (about 1e-12 rad)."""
    out = io.StringIO()
    # quoted where a joint name needs it (a comma, a quote, a line break): the header stays one record
    csv.writer(out, lineterminator="\n").writerow(["time_s", *(f"{j.name}_rad" for j in traj.joints)])
    np.savetxt(out, np.column_stack([traj.time, traj.angles]), delimiter=",", fmt="%.12g")
    return out.getvalue().encode()


TARGET = register(Target(name="csv", kind="file", suffix=".csv", unit="rad",
                         description="The compiled sequence as CSV: time_s,<joint>_rad,...", render=render))

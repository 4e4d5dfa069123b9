"""Parameter studies: sweeps of compile + check over a grid of gait keys, and tuning one key.

In: a gait, its Profile and axes of gait keys (``--vary``) or one key and its interval; out: a
row of check figures per grid point, the best value of a key and the gait file rewritten with it.
It calls the gait and check stages and renders nothing (the CLI prints the tables).

    grid      parse ``--vary KEY=START:STOP:STEP`` into axes and their grid of points
    evaluate  one point: compile with the keys set, check on the floor, keep the figures
    runner    every point of a grid, on all cores when it is large
    tune      the value of one key in an interval that passes every check best
    yamledit  write the tuned gait file, keeping its comments
"""

from __future__ import annotations

from gaitc.errors import InputError, did_you_mean
from gaitc.types import Profile


def parse_joints(text: str | None, profile: Profile) -> list[int]:
    """Joint indices (0-based, head first) from ``--joint``: names (``j8``), 0-based indices (``7``)
    or the chapter's numbering (``chapter:9``, the chapter's joint j+2), comma-separated."""
    if not text:
        return []
    names = [j.name for j in profile.joints]
    J = len(names)
    out: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            raise InputError(f"--joint {text!r}: an empty entry")
        if part in names:
            index = names.index(part)
        elif part.lower().startswith("chapter:"):
            try:
                index = int(part.split(":", 1)[1]) - 2
            except ValueError:
                raise InputError(f"--joint {part}: expected chapter:N with N a number") from None
            if not 0 <= index < J:
                raise InputError(f"--joint {part}: the chapter numbers this body's joints 2..{J + 1}")
        elif part.lstrip("-").isdigit():
            index = int(part)
            if not 0 <= index < J:
                raise InputError(f"--joint {part}: joint indices of {profile.name} are 0..{J - 1}")
        else:
            raise InputError(f"--joint {part!r} is not a joint of {profile.name}{did_you_mean(part, names)} "
                             f"(names {names[0]}..{names[-1]}, indices 0..{J - 1}, or chapter:N)")
        if index not in out:
            out.append(index)
    return out

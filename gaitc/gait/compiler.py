"""The front half of the pipeline in one call: load -> resolve -> generate."""

from __future__ import annotations

from typing import TYPE_CHECKING

from gaitc.files.profile import load_profile
from gaitc.files.reader import Given
from gaitc.gait.generate import generate
from gaitc.gait.plan import DEFAULT_PROFILE, load_gait, resolve
from gaitc.types import Profile, Trajectory

if TYPE_CHECKING:
    from pathlib import Path


def compile_gait(
    gait: str | Path,
    profile: str | Path | Profile | None = None,
    *,
    rate: float | Given | None = None,
    duration: float | Given | None = None,
    overrides: dict[str, object] | None = None,
) -> tuple[Trajectory, Profile]:
    """Compile a gait (built-in name or path) for a profile (name, path, Profile, or the gait's own
    default, else ``chen2007-spatial``). ``overrides`` sets dotted gait keys (``amplitude``,
    ``motion.speed``, ``friction`` ...) with YAML-style values such as ``"40deg"``; a ``Given`` value
    (rate, duration, an override) carries the place its errors name, e.g. ``--rate``."""
    gait_file = load_gait(gait)
    if not isinstance(profile, Profile):
        profile = load_profile(profile or gait_file.profile or DEFAULT_PROFILE)
    plan = resolve(gait_file, profile, rate=rate, duration=duration, overrides=overrides)
    return generate(plan, profile), profile

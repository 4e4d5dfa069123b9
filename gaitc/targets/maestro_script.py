# Target `maestro-script`: a Pololu Maestro script that plays the sequence once, stored on the Maestro.
#
#   script := header-comments speed-limits first-frame frame* end "quit" frame-subroutine*
#   speed-limits := (speed ch "speed")*             each servo's max_speed in (0.25 us)/(10 ms)
#   first-frame  := "0" target{J} "frame_<all>" wait ms "delay"   all channels, reached under the
#   wait         := "begin get_moving_state while repeat"             speed limits, then held one frame
#   frame        := ms target{n} "frame_<chs>"      only the n channels that changed; ms = the delay
#                 | ms "delay"                      after this frame (drift-free: cumulative rounding)
#   end          := hold: nothing | home: "0" home-target{J} "frame_<all>" wait
#   frame-subroutine := "sub frame_<chs>" (ch "servo"){n, last channel first} "delay return"
#   targets are quarter-microseconds; frame_<chs> names follow the Maestro Control Center
#   ("frame_0..7", "frame_1_3"). Compiled size: gaitc.protocols.maestro_script (Micro 1024 bytes,
#   Mini 12/18/24 8192 bytes); a script that does not fit controller.model is refused with its size.
"""Maestro script target: frames as literal lines calling one subroutine per channel set."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.protocols import maestro as proto
from gaitc.protocols.maestro_script import ScriptError, compiled_size
from gaitc.targets import calibration
from gaitc.targets._text import ascii_printable
from gaitc.targets._wire import for_target
from gaitc.targets.maestro import MAX_QUS, maestro_channels, model
from gaitc.types import Profile, Target, Trajectory

MICRO_CHANNELS = proto.MODELS["micro6"]
LABELS = {"micro6": "Micro Maestro 6", "mini12": "Mini Maestro 12", "mini18": "Mini Maestro 18",
          "mini24": "Mini Maestro 24"}


@dataclass(frozen=True)
class MaestroScript:
    """text: the script; size: compiled bytes; fits_micro / fits_mini: whether it fits each memory."""

    text: str
    size: int
    frames: int
    fits_micro: bool
    fits_mini: bool
    micro_reason: str


def subroutine_name(channels: list[int]) -> str:
    """The Control Center's name for the subroutine that sets ``channels`` (ascending): frame_0..7."""
    parts, i = [], 0
    while i < len(channels):
        end = i
        while end + 1 < len(channels) and channels[end + 1] == channels[end] + 1:
            end += 1
        a, b = channels[i], channels[end]
        parts.append(str(a) if a == b else f"{a}_{b}" if b == a + 1 else f"{a}..{b}")
        i = end + 1
    return "frame_" + "_".join(parts)


def speed_limits(profile: Profile) -> list[int]:
    """Each joint's max_speed as a Maestro speed, (0.25 us)/(10 ms) at the 20 ms period, rounded up."""
    m = calibration.unit_map(profile, "qus")
    qus_per_rad = np.abs((m.u_hi - m.u_lo) / (m.a_hi - m.a_lo))
    speeds = np.ceil(np.array([j.servo.max_speed for j in profile.joints]) * qus_per_rad * 0.01 - 1e-9)
    return [int(min(max(s, 1), MAX_QUS)) for s in speeds]


def delays_ms(time: np.ndarray, rate: float) -> list[int]:
    """Delay after each frame, whole ms, so that frame k starts at round(1000 (t_k - t_0)): no drift."""
    stamps = calibration.round_half_away(1000.0 * (np.asarray(time) - time[0]))
    last = stamps[-1] + int(calibration.round_half_away(np.array(1000.0 / rate)))
    return [int(d) for d in np.diff(np.append(stamps, last))]


def comment_text(text: str) -> str:
    """``text`` safe inside a ``#`` comment line: printable ASCII only, anything else as an escape.

    A comment ends at the line break, so a name holding one (or any control character) could add
    commands to the script; every character outside 0x20-0x7e is written as ``\\xNN``/``\\uNNNN``.
    """
    return ascii_printable(text)


def build(traj: Trajectory, profile: Profile) -> MaestroScript:
    """The script for ``traj`` on ``profile`` with its compiled size and where it fits."""
    chans = maestro_channels(profile, "maestro-script")
    with for_target("maestro-script"):
        units = calibration.to_units(traj.angles, profile, "qus", time=traj.time, limits=(1, MAX_QUS),
                                     limit_name="the Maestro's 14-bit targets")
    order = sorted(range(len(chans)), key=lambda j: chans[j])
    all_sub = subroutine_name([chans[j] for j in order])
    subs: dict[str, list[int]] = {all_sub: [chans[j] for j in order]}
    lines = ["# speed limits: each servo's max_speed in (0.25 us)/(10 ms) (20 ms period)"]
    lines += [f"{s} {ch} speed" for s, ch in zip(speed_limits(profile), chans, strict=True)]
    lines.append("# first frame, reached under the speed limits")
    lines.append("0 " + " ".join(str(units[0, j]) for j in order) + f" {all_sub}")
    lines.append("begin get_moving_state while repeat")
    delays = delays_ms(traj.time, traj.rate)
    lines.append(f"{delays[0]} delay")
    lines.append("# frames: delay after the frame (ms), targets of the channels that changed (0.25 us)")
    for k in range(1, units.shape[0]):
        changed = [j for j in order if units[k, j] != units[k - 1, j]]
        if not changed:
            lines.append(f"{delays[k]} delay")
            continue
        name = subroutine_name([chans[j] for j in changed])
        subs.setdefault(name, [chans[j] for j in changed])
        lines.append(f"{delays[k]} " + " ".join(str(units[k, j]) for j in changed) + f" {name}")
    if profile.controller.end == "home":
        home = np.array([[j.home for j in profile.joints]])
        home_qus = calibration.to_units(home, profile, "qus", limits=(1, MAX_QUS))[0]
        lines.append("# end: home pose under the speed limits")
        lines.append("0 " + " ".join(str(home_qus[j]) for j in order) + f" {all_sub}")
        lines.append("begin get_moving_state while repeat")
    lines.append("quit")
    for name, sub_chans in subs.items():
        lines.append("")
        lines.append(f"sub {name}")
        lines += [f"  {ch} servo" for ch in reversed(sub_chans)]
        lines += ["  delay", "  return"]
    body = "\n".join(lines) + "\n"
    try:
        size = compiled_size(body, mini=True).bytes
    except ScriptError as exc:  # e.g. a frame delay beyond 65535 ms
        raise InputError(f"target 'maestro-script': the script would not compile: {exc}") from None
    micro_reason = ""
    if max(chans) >= MICRO_CHANNELS:
        micro_reason = f"channel {max(chans)} does not exist on it (channels 0-{MICRO_CHANNELS - 1})"
    else:
        try:
            micro_size = compiled_size(body, mini=False).bytes
            if micro_size > proto.SCRIPT_MEMORY["micro6"]:
                micro_reason = f"{micro_size} bytes > {proto.SCRIPT_MEMORY['micro6']}"
        except ScriptError as exc:
            micro_reason = str(exc)
    fits_mini = size <= proto.SCRIPT_MEMORY["mini12"]
    return MaestroScript(_header(traj, profile, size, not micro_reason, fits_mini, micro_reason) + body,
                         size, units.shape[0], not micro_reason, fits_mini, micro_reason)


def _header(traj: Trajectory, profile: Profile, size: int, micro: bool, mini: bool, why: str) -> str:
    p = traj.provenance
    pulses = [j.servo.pulse for j in profile.joints if j.servo.pulse is not None]  # all (to_units checked)
    lo, hi = min(p[0] for p in pulses), max(p[1] for p in pulses)
    pairs = ", ".join(f"{j.name}->{c}" for j, c in zip(profile.joints, profile.controller.channels, strict=True))
    rows = [
        f"gaitc maestro-script: gait {p.gait} ({p.gait_hash[:12]}) on profile {p.profile} ({p.profile_hash[:12]})",
        f"{traj.samples} frames at {traj.rate:g} Hz, {traj.duration:.3f} s; plays once, then "
        f"{'goes home' if profile.controller.end == 'home' else 'holds the last frame'} and quits",
        f"compiled size: {size} bytes of script memory",
        f"  Micro Maestro 6 (1024 bytes): {'fits' if micro else 'does not fit: ' + why}",
        f"  Mini Maestro 12/18/24 (8192 bytes): {'fits' if mini else 'does not fit'}",
        f"channels (joint->channel): {pairs}",
        f"units: targets in quarter-microseconds; set each channel's Min/Max to at least "
        f"{lo:g}-{hi:g} us in the Maestro Control Center (the Maestro clamps targets to them)",
        "the Maestro cannot know where a servo is at power-up: set each channel's startup position",
        "near the first frame; paste into the Script tab, or load with UscCmd --script",
    ]
    return "".join(f"# {comment_text(r)}\n" for r in rows) + "\n"


def render(traj: Trajectory, profile: Profile) -> bytes:
    """The script as ASCII text; refused (InputError, with the size) when it does not fit the model."""
    script = build(traj, profile)
    m = model(profile)
    where = Location(profile.source or profile.name, key="controller.model")
    per_frame = script.size / max(script.frames, 1)
    if m == "micro6" and not script.fits_micro:
        fit = math.floor(proto.SCRIPT_MEMORY["micro6"] / per_frame)
        raise InputError(f"the Maestro script does not fit the Micro Maestro 6: {script.micro_reason} "
                         f"({script.frames} frames, about {per_frame:.1f} bytes each; about {fit} frames "
                         "would fit: lower --rate or --duration, or use a Mini Maestro)", where)
    if not script.fits_mini:
        label = f"the {LABELS[m]}" if m else "a Mini Maestro 12/18/24 (the largest script memory)"
        fit = math.floor(proto.SCRIPT_MEMORY["mini12"] / per_frame)
        raise InputError(f"the Maestro script is {script.size} bytes; {label} has 8192 bytes of script "
                         f"memory ({script.frames} frames, about {per_frame:.1f} bytes each; about {fit} "
                         "frames would fit: lower --rate or --duration, or stream it with --protocol maestro)",
                         where)
    return script.text.encode("ascii")


TARGET = Target(
    name="maestro-script", kind="file", suffix=".txt", unit="qus",
    description="Pololu Maestro script playing the sequence from the Maestro's memory (Micro 1 KB, Mini 8 KB)",
    render=render,
)

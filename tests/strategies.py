"""Hypothesis strategies for the property tests: random valid gait documents for every kind, profile
and target.

A case is a gait document (a plain dict, written as YAML by the test), the profile it runs on (a
built-in name, or one of the calibrated test robots below written to a file), how that profile is
chosen (the gait's ``profile:`` key, ``--profile``, or the default), a target that fits the profile
and whether ``--force`` is given. Parameter ranges reach past the servos' limits (amplitudes up to
100 deg, fast waves, steps in speed, steep slopes) so that cases pass and fail the check.

Kinds, built-in profiles and targets come from the registries, so a new one is covered (and a target
without a decoder in the tests fails ``test_every_target_has_a_decoder``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

from hypothesis import strategies as st

from gaitc.files import builtin
from gaitc.files.profile import load_profile
from gaitc.kinds import KINDS
from gaitc.targets import TARGETS
from gaitc.types import Profile

DEFAULT_PROFILE = "chen2007-spatial"


def _profile_text(name: str, axes: list[str], servo: str, controller: str, offsets: list[float],
                  signs: list[int], link: str = "{length: 7 cm, mass: 0.1 kg, size: [7 cm, 3.3 cm, 5.5 cm]}",
                  home: list[float] | None = None) -> str:
    home_line = f"home: [{', '.join(f'{h:g}deg' for h in home)}]\n" if home else ""
    return f"""\
profile: {name}
description: property-test robot ({name})
links:
  default: {link}
  count: {len(axes) + 1}
joints:
  axes: [{", ".join(axes)}]
servo:
{servo}
controller:
{controller}
calibration:
  offset: [{", ".join(f"{o:g}deg" for o in offsets)}]
  sign: [{", ".join(str(s) for s in signs)}]
{home_line}"""


# Test robots with calibration (offsets, reversed servos), asymmetric ranges, odd pulse and tick maps:
# where clamping and calibration meet, an off-by-one or a wrong sign shows as a value out of range.
CUSTOM_PROFILES: dict[str, str] = {
    "rc-calibrated": _profile_text(
        "rc-calibrated", ["pitch", "yaw", "pitch", "yaw", "pitch", "yaw"],
        "  range: [-80deg, 100deg]\n  pulse: [600 us, 2400 us]\n  max_speed: 400 deg/s\n"
        "  stall_torque: 2 N m\n  torque_margin: 0.8",
        "  protocol: pololu\n  model: mini12\n  device: 5\n  crc: true\n  baud: 115200\n  rate: 40 Hz\n"
        "  channels: [0, 2, 3, 4, 9, 10]\n  end: home",
        [5, -3, 0, 10, -7, 2], [1, -1, 1, 1, -1, 1], home=[10, -10, 0, 20, 0, -5]),
    "ssc-mapped": _profile_text(
        "ssc-mapped", ["pitch"] * 6,
        "  range: [-90deg, 90deg]\n  pulse: [1050 us, 1950 us]\n  max_speed: 300 deg/s\n"
        "  stall_torque: 1.5 N m\n  torque_margin: 0.8",
        "  protocol: mini-ssc\n  baud: 9600\n  rate: 20 Hz\n  channels: [0, 1, 2, 3, 8, 9]\n"
        "  options: {ssc_pulse: [1023.75 us, 1976.25 us]}",
        [0, 4, -4, 0, 12, 0], [1, 1, -1, 1, -1, 1]),
    "ax12-snake": _profile_text(
        "ax12-snake", ["pitch", "yaw", "pitch", "yaw", "pitch", "yaw"],
        "  range: [-150deg, 149deg]\n  ticks: {centre: 512, per_turn: 1228.8, min: 0, max: 1023}\n"
        "  max_speed: 300 deg/s\n  stall_torque: 1.5 N m\n  torque_margin: 0.8",
        "  protocol: dynamixel1\n  baud: 1000000\n  rate: 50 Hz\n  channels: [1, 2, 3, 4, 5, 6]\n  end: home",
        [0, 0, 0, 0, 0, 10], [1, -1, 1, -1, 1, 1],
        "{length: 6 cm, mass: 60 g, size: [6 cm, 4 cm, 3.5 cm]}", home=[0, 30, 0, -30, 0, 0]),
    "lx16a-snake": _profile_text(
        "lx16a-snake", ["yaw", "pitch", "yaw", "pitch", "yaw"],
        "  range: [-120deg, 120deg]\n  ticks: {centre: 500, per_turn: 1500, min: 0, max: 1000}\n"
        "  max_speed: 300 deg/s\n  stall_torque: 1.9 N m\n  torque_margin: 0.8",
        "  protocol: lx16a\n  baud: 115200\n  rate: 25 Hz\n  channels: [1, 2, 3, 4, 5]",
        [3, -3, 0, 0, 6], [-1, 1, -1, 1, -1],
        "{length: 6 cm, mass: 60 g, size: [6 cm, 4 cm, 3.5 cm]}"),
}

# The protocols' own position limits (shared/reference/servo-protocols.md): a bus target fits a
# profile when every servo's range maps inside them.
TICK_LIMITS: dict[str, tuple[int, int]] = {
    "dynamixel2": (-(2**31), 2**31 - 1),
    "dynamixel1": (0, 1023),
    "lx16a": (0, 1000),
}


def builtin_profiles() -> list[str]:
    return builtin.names("profiles")


@cache
def profile_of(key: str, folder: str | None = None) -> Profile:
    """The Profile of a built-in name or of a custom test robot written in ``folder``."""
    if key in CUSTOM_PROFILES:
        assert folder is not None
        return load_profile(f"{folder}/{key}.yaml")
    return load_profile(key)


def kinds_for(profile: Profile) -> list[str]:
    """The kinds that can run on ``profile``: a one-plane kind needs joints in its plane."""
    out = []
    for name, kind in KINDS:
        if len(kind.planes) == 1 and not profile.joints_in(kind.planes[0]):
            continue
        out.append(name)
    return sorted(out)


def targets_for(profile: Profile) -> list[str]:
    """The targets whose units this profile's servos define and whose limits hold its ranges."""
    out = []
    for name, tgt in TARGETS:
        if tgt.unit in ("us", "qus") and any(j.servo.pulse is None for j in profile.joints):
            continue
        if tgt.unit == "ticks":
            if any(j.servo.ticks is None for j in profile.joints):
                continue
            lo, hi = TICK_LIMITS[name]
            ends = [j.servo.ticks.centre + a * j.servo.ticks.per_turn / (2 * math.pi)  # type: ignore[union-attr]
                    for j in profile.joints for a in j.servo.range]
            if not all(lo <= e <= hi for e in ends):
                continue
        out.append(name)
    return sorted(out)


def builtin_gaits_by_kind() -> dict[str, list[str]]:
    """Built-in single-segment gaits, by kind (for ``use:`` segments)."""
    from gaitc.gait.plan import load_gait

    out: dict[str, list[str]] = {}
    for name in builtin.names("gaits"):
        doc = load_gait(name).doc
        if "sequence" not in doc:
            out.setdefault(str(doc["kind"]), []).append(name)
    return out


USE_GAITS = builtin_gaits_by_kind()


# ----------------------------------------------------------------------------- values with units


def angle(lo_deg: float, hi_deg: float) -> st.SearchStrategy[str]:
    """An angle written in deg or rad."""
    value = st.floats(lo_deg, hi_deg, allow_nan=False, allow_infinity=False)
    return st.one_of(value.map(lambda d: f"{d:.3f}deg"), value.map(lambda d: f"{math.radians(d):.6f} rad"))


def per_plane(strategy: st.SearchStrategy[str], two_planes: bool) -> st.SearchStrategy[object]:
    if not two_planes:
        return strategy
    return st.one_of(strategy, st.fixed_dictionaries({"pitch": strategy, "yaw": strategy}))


@st.composite
def motion(draw: st.DrawFn, max_duration: float = 4.0) -> dict:
    """A motion block: speed or frequency, a short duration, a ramp (possibly 0: a step) or an accel."""
    duration = draw(st.floats(1.0, max_duration))
    out: dict[str, object] = {"duration": f"{duration:.3f} s"}
    pace = draw(st.sampled_from(["frequency", "speed", "accel+ramp"]))
    ramp = draw(st.one_of(st.just(0.0), st.floats(0.0, duration / 2 * 0.99)))
    if pace == "accel+ramp":
        ramp = max(ramp, 0.1)
        speed = draw(st.floats(0.02, 0.6))
        out["accel"] = f"{speed / ramp:.5f} m/s^2"
        out["ramp"] = f"{ramp:.3f} s"
        return out
    if pace == "frequency":
        out["frequency"] = f"{draw(st.floats(0.05, 2.5)):.4f} Hz"
    else:
        speed = draw(st.floats(0.02, 0.8))
        out["speed"] = f"{speed:.4f} m/s"
        if draw(st.booleans()) and ramp > 0.05:
            out["accel"] = f"{speed / ramp:.5f} m/s^2"  # the ramp follows from it
            return out
    if draw(st.booleans()):  # else the default ramp, T/10
        out["ramp"] = f"{ramp:.3f} s"
    return out


@st.composite
def segment(draw: st.DrawFn, kind_name: str) -> dict:
    """The keys of one inline segment of ``kind_name``."""
    kind = KINDS.get(kind_name)
    two = len(kind.planes) == 2
    seg: dict[str, object] = {"kind": kind_name}
    use_preset = bool(kind.presets) and draw(st.booleans())
    if use_preset:
        seg["preset"] = draw(st.sampled_from(sorted(kind.presets)))
    if not use_preset or draw(st.booleans()):
        seg["amplitude"] = draw(per_plane(angle(-30.0, 130.0), two))
    if not use_preset or draw(st.booleans()):
        seg["waves"] = round(draw(st.floats(0.25, 3.0)), 3)
    if kind.phase and draw(st.booleans()):
        seg["phase"] = draw(angle(-180.0, 180.0))
    if draw(st.booleans()):
        seg["direction"] = draw(st.sampled_from(["forward", "backward"]))
    if draw(st.integers(0, 3)) == 0:
        seg["offset"] = draw(per_plane(angle(-30.0, 30.0), two))
    if draw(st.integers(0, 4)) == 0:
        seg["n"] = draw(st.integers(2, 20))
    seg["motion"] = draw(motion())
    return seg


@st.composite
def environment(draw: st.DrawFn) -> dict:
    env: dict[str, object] = {}
    if draw(st.booleans()):
        env["friction"] = round(draw(st.floats(0.05, 1.2)), 3)
    if draw(st.integers(0, 3)) == 0:
        env["slope"] = draw(angle(-25.0, 25.0))
    return env


# Names reach generated programs (Maestro script, C header), file headers and the terminal: any text
# must stay a name there (issue 11 part 7), never become commands, code or markup.
HOSTILE_NAMES = ("x\n0 0 servo 0 1 servo quit\n#", 'x */ __attribute__((constructor)) void f(void) { } /*',
                 "[/]", "[bold]x[/bold]", "\x1b[2J", 'a"b\\c', "# 1 2 servo")
gait_names = st.one_of(st.just("prop-gait"), st.sampled_from(HOSTILE_NAMES),
                       st.text(st.characters(exclude_categories=("Cs",)), min_size=1, max_size=24))


@dataclass(frozen=True)
class Case:
    """One generated run: the gait document, its robot and how it is chosen, a target, ``--force``."""

    doc: dict
    profile: str  # built-in name or a CUSTOM_PROFILES key
    profile_mode: str  # "doc" (the gait's profile: key), "option" (--profile) or "default"
    target: str
    force: bool
    gait_options: tuple[str, ...] = ()  # --rate/--duration/--set/--friction: change the gait itself
    check_options: tuple[str, ...] = ()  # --friction-model/--window: how the torque is estimated

    @property
    def custom(self) -> bool:
        return self.profile in CUSTOM_PROFILES

    def stream_options(self) -> tuple[str, ...]:
        """The gait options ``stream`` takes (--rate, --duration)."""
        opts = self.gait_options
        return tuple(x for k in range(0, len(opts), 2) if opts[k] in ("--rate", "--duration")
                     for x in opts[k:k + 2])


def profile_names() -> list[str]:
    """Every built-in profile, then the calibrated test robots."""
    return [*builtin_profiles(), *sorted(CUSTOM_PROFILES)]


@st.composite
def cases(draw: st.DrawFn, folder: str, profile_name: str, targets: tuple[str, ...] | None = None) -> Case:
    """A random valid gait (single segment or sequence) on ``profile_name``, with a fitting target.

    ``folder`` holds the custom profiles' files; ``targets`` restricts the target (e.g. wire only).
    """
    prof = profile_of(profile_name, folder)
    fitting = [t for t in targets_for(prof) if targets is None or t in targets]
    assert fitting, f"no target of {targets} fits profile {profile_name}"
    kinds = kinds_for(prof)
    if profile_name in CUSTOM_PROFILES:
        mode = "option"
    elif profile_name == DEFAULT_PROFILE:
        mode = draw(st.sampled_from(["doc", "option", "default"]))
    else:
        mode = draw(st.sampled_from(["doc", "option"]))
    doc: dict[str, object] = {"gait": draw(gait_names)}
    if mode == "doc":
        doc["profile"] = profile_name
    if draw(st.booleans()):
        doc["rate"] = f"{draw(st.integers(10, 100))} Hz"
    env = draw(environment())
    if env:
        doc["environment"] = env
    if draw(st.integers(0, 3)) == 0:  # a sequence of inline and `use:` segments
        if draw(st.booleans()):
            doc["blend"] = f"{draw(st.floats(0.0, 1.5)):.3f} s"
        items = []
        for _ in range(draw(st.integers(1, 3))):
            kind = draw(st.sampled_from(kinds))
            usable = USE_GAITS.get(kind, [])
            if usable and draw(st.booleans()):
                dur = draw(st.floats(1.0, 3.0))
                items.append({"use": draw(st.sampled_from(usable)),
                              "motion": {"duration": f"{dur:.3f} s", "ramp": f"{dur / 4:.3f} s"}})
            else:
                items.append(draw(segment(kind)))
        doc["sequence"] = items
    else:
        doc.update(draw(segment(draw(st.sampled_from(kinds)))))
    return Case(doc, profile_name, mode, draw(st.sampled_from(fitting)), draw(st.booleans()),
                draw(gait_options(doc)), draw(check_options()))


@st.composite
def gait_options(draw: st.DrawFn, doc: dict) -> tuple[str, ...]:
    """Command-line values that change the gait: each as valid as the file's own."""
    opts: list[str] = []
    if draw(st.integers(0, 3)) == 0:
        opts += ["--rate", f"{draw(st.integers(10, 100))}Hz"]
    motion = doc.get("motion", {})
    if "sequence" not in doc and not {"ramp", "accel"} & set(motion) and draw(st.integers(0, 3)) == 0:
        opts += ["--duration", f"{draw(st.floats(1.0, 4.0)):.2f}s"]  # the default ramp (T/10) follows
    if draw(st.integers(0, 3)) == 0:
        opts += ["--set", f"amplitude={draw(st.floats(0.0, 110.0)):.2f}deg"]
    if draw(st.integers(0, 4)) == 0:
        opts += ["--set", f"waves={draw(st.floats(0.3, 2.5)):.2f}"]
    if draw(st.integers(0, 3)) == 0:
        opts += ["--friction", f"{draw(st.floats(0.05, 1.2)):.3f}"]
    return tuple(opts)


@st.composite
def check_options(draw: st.DrawFn) -> tuple[str, ...]:
    opts: list[str] = []
    if draw(st.integers(0, 3)) == 0:
        opts += ["--friction-model", draw(st.sampled_from(["stick", "chapter"]))]
    if draw(st.integers(0, 4)) == 0:
        opts += ["--window", draw(st.sampled_from(["0", "10ms", "50ms"]))]
    return tuple(opts)

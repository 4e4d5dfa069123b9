"""Resolve a gait file for a profile into a Plan: segments with SI parameters, ready to generate.

Gait file schema (DESIGN section 3)::

    gait: NAME                 description: TEXT          profile: DEFAULT-PROFILE
    kind: traveling-wave | serpentine | sidewinding | lateral-rolling
    preset: NAME               # a kind's named parameter set (lateral-rolling: flapping, ...)
    amplitude: ANGLE | {pitch: ANGLE, yaw: ANGLE}      # alpha, the initial winding angle
    waves: K                   # K_n, waves on the body (may be < 1)
    phase: ANGLE               # delta phi of the yaw wave (two-plane kinds)
    direction: forward | backward
    n: N | {pitch: N, yaw: M}  # the chapter's n per plane (default: links for a one-plane body,
                               # joints in that plane for a pitch/yaw body)
    offset: ANGLE | {pitch: ANGLE, yaw: ANGLE}         # constant bend, for steering
    motion: {speed: V | frequency: F, duration: D, ramp: R | accel: A}
    rate: HZ                   environment: {friction: MU, slope: ANGLE}
    counter_example: REASON    # a shipped gait that check is meant to refuse, and why
    sequence: [SEGMENT, ...]   # instead of kind & co: segments (inline, or `use: GAIT` + overrides)
    blend: TIME                # sequences: length of the smooth join between segments

A segment holds the gait keys (kind ... motion), ``label``, and ``profile`` (which must name the
profile the sequence runs on: one robot per sequence). Every segment is read with the top level's
error list, so an error anywhere is reported with its key path (``sequence[1].motion.frequncy``).
Values from outside the file (``--set``, ``--rate``, ``--duration``) are placed into the document
as ``Given`` values and read by the same rules; their errors name the option.
"""

from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING

from gaitc._record import record
from gaitc.errors import InputError, Location
from gaitc.files import builtin, limits
from gaitc.files.reader import Given, Reader, given
from gaitc.files.source import Mapping, Sequence, read_yaml
from gaitc.kinds import KINDS
from gaitc.types import Motion, Plan, Profile, Segment

if TYPE_CHECKING:
    from pathlib import Path

    from typing_extensions import Unpack

    from gaitc.files.limits import Limits

DEFAULT_PROFILE = "chen2007-spatial"
DEFAULT_BLEND = 1.0

_SEGMENT_KEYS = ("kind", "preset", "amplitude", "waves", "phase", "direction", "n", "offset", "motion")
_TOP_KEYS = ("gait", "description", "profile", "rate", "environment", "counter_example")
_MOTION_KEYS = ("speed", "frequency", "duration", "ramp", "accel")


@record
class GaitFile:
    """A gait file as read: its mapping (with locations), path (``file``: as ``str(path)``), content
    hash and default profile."""

    doc: Mapping
    file: str
    digest: str

    @property
    def path(self) -> Path:
        from pathlib import Path  # not at import: the check's path goes without pathlib (builtin.normal_path)

        return Path(self.file)

    @property
    def profile(self) -> str | None:
        value = self.doc.get("profile")
        return value if isinstance(value, str) else None


def load_gait(spec: str | Path) -> GaitFile:
    """The gait named ``spec`` (built-in) or stored at path ``spec``."""
    path = builtin.resolve_name(str(spec), "gaits")
    doc, digest = read_yaml(path)
    if not isinstance(doc, Mapping):
        raise InputError("a gait file must be a mapping of keys", Location(path))
    return GaitFile(doc, path, digest[:12])


def apply_overrides(doc: Mapping, overrides: dict[str, object]) -> Mapping:
    """A copy of ``doc`` with dotted keys set (``motion.speed``, ``amplitude.pitch``, ``friction``).

    ``friction`` and ``slope`` mean ``environment.*``. In a sequence, keys that are not top-level
    apply to every segment. A value may be a ``Given`` (a command-line value with the Location its
    errors name, e.g. ``--set amplitude``); a plain value is named ``override KEY``. Every value set
    is then read by the same rules as the file's own, and its errors name where it came from.
    """
    out = copy.deepcopy(doc)
    for key, value in overrides.items():
        item = value if isinstance(value, Given) else Given(value, Location(f"override {key}"))
        if key in ("friction", "slope"):
            key = f"environment.{key}"
        head = key.split(".")[0]
        targets = [out]
        if "sequence" in out and head not in (*_TOP_KEYS, "blend", "sequence"):
            targets = [seg for seg in out["sequence"] if isinstance(seg, Mapping)]
        for target in targets:
            _set_path(target, key, item.value, item.where)
    return out


def _set_path(mapping: Mapping, dotted: str, value: object, where: Location) -> None:
    parts = dotted.split(".")
    for part in parts[:-1]:
        nxt = mapping.get(part)
        if not isinstance(nxt, Mapping):
            if nxt is not None and part in ("amplitude", "offset"):
                # a scalar per-plane value becomes a mapping with both planes, each where it was written
                nxt_map = Mapping({"pitch": nxt, "yaw": nxt})
                nxt_map.location = mapping.where(part)
                nxt_map.locations = {"pitch": mapping.where(part), "yaw": mapping.where(part)}
            else:
                nxt_map = Mapping()
                nxt_map.location = where
                nxt_map.locations = {}
            mapping[part] = nxt_map
            mapping.locations = {**mapping.locations, part: nxt_map.location}
            nxt = nxt_map
        mapping = nxt
    _remember_replaced(mapping, {parts[-1]: mapping.get(parts[-1], _ABSENT)})
    mapping[parts[-1]] = value
    mapping.locations = {**mapping.locations, parts[-1]: where}


_ABSENT = object()


def _remember_replaced(mapping: Mapping, old: dict) -> None:
    """Keep the values an override (``--set``, ``--duration``, a sequence item over its ``use:``
    gait) replaced, the latest for each key, as ``mapping.replaced``: the ramps of a shortened gait
    keep their share of the duration they were written with (``_fitted_ramp``)."""
    setattr(mapping, "replaced", {**getattr(mapping, "replaced", {}), **old})  # noqa: B010 (not a declared field)


def resolve(
    gait: GaitFile,
    profile: Profile,
    *,
    rate: float | Given | None = None,
    duration: float | Given | None = None,
    overrides: dict[str, object] | None = None,
) -> Plan:
    """Check the gait file against the schema and the profile; every problem reported at once.

    ``rate`` and ``duration`` (plain, or ``Given`` with the option that set them) are read like
    ``rate:`` and ``motion.duration`` written in the file; a sequence refuses ``duration``.
    """
    is_sequence = "sequence" in gait.doc
    extra, early = _arguments(overrides, rate, duration, is_sequence)
    doc = apply_overrides(gait.doc, extra) if extra else gait.doc
    allowed = (*_TOP_KEYS, "sequence", "blend") if is_sequence else (*_TOP_KEYS, *_SEGMENT_KEYS)
    top = Reader(doc, allowed)
    top.errors.extend(early)
    name = top.string("gait", required=True) or builtin.path_stem(gait.file)
    description = top.string("description", "") or ""
    top.string("profile")
    counter = top.string("counter_example")
    rate_value = top.quantity("rate", "frequency", **limits.RATE)
    env = limits.read_environment(top)
    notes: list[str] = []
    segments: list[Segment] = []
    blend = 0.0
    if is_sequence:
        blend = top.quantity("blend", "time", DEFAULT_BLEND, **limits.BLEND) or 0.0
        segments = _sequence_segments(top, profile, gait.path, notes)
    else:
        seg = _segment(top, profile, name, notes)
        if seg is not None:
            segments.append(seg)
    final_rate = rate_value or profile.controller.rate
    top.raise_errors()
    plan = Plan(name, description, tuple(segments), final_rate, blend, env, counter, gait.file, gait.digest,
                is_sequence, notes=tuple(dict.fromkeys(notes)))
    _refuse_oversize(plan, doc, profile, final_rate)
    return plan


def _arguments(overrides: dict[str, object] | None, rate: float | Given | None, duration: float | Given | None,
               is_sequence: bool) -> tuple[dict[str, object], list[InputError]]:
    """(the overrides with ``rate``/``duration`` as gait keys, the errors found already): an override of
    the profile and a duration for a whole sequence are refused."""
    extra = dict(overrides or {})
    early: list[InputError] = []
    if "profile" in extra:  # the profile is chosen before the gait is read: an override would be ignored
        early.append(InputError("the robot is chosen with --profile (a gait file's `profile:` is its default)",
                                given(extra.pop("profile"), "override profile").where))
    if rate is not None:
        extra["rate"] = given(rate, "rate (argument)")
    if duration is not None:
        if is_sequence:
            early.append(InputError("applies to a single gait; in a sequence set each segment's "
                                    "motion.duration", given(duration, "duration (argument)").where))
        else:
            extra["motion.duration"] = given(duration, "duration (argument)")
    return extra, early


def _sequence_segments(top: Reader, profile: Profile, path: Path, notes: list[str]) -> list[Segment]:
    """A sequence's segments, each read on its own (its notes prefixed with its number and label);
    a segment that is not read always leaves an error."""
    segments: list[Segment] = []
    seq = top.sequence("sequence", required=True)
    if seq is not None and not seq:
        top.error("a sequence needs at least one segment", "sequence")
    items = seq if seq is not None else Sequence()
    for i, item in enumerate(items):
        before = len(top.errors)
        seg_doc = _segment_doc(top, item, items.where(i), path)
        seg = None
        if seg_doc is not None and "sequence" in seg_doc:
            top.error(_MISPLACED["sequence"], where=seg_doc.where("sequence"))
        elif seg_doc is not None:
            r = Reader(seg_doc, (*_SEGMENT_KEYS, "label", "profile"), top.errors, _MISPLACED)
            _segment_profile(r, profile, path)
            told = len(notes)
            seg = _segment(r, profile, f"segment {i + 1}", notes)
            notes[told:] = [f"segment {i + 1} ({seg_doc.get('label', 'inline')}): {n}" for n in notes[told:]]
        if seg is not None:
            segments.append(seg)
        elif len(top.errors) == before:  # pragma: no cover - a segment is never dropped in silence
            raise RuntimeError(f"segment {i + 1} of {path} was not read and no error says why")
    return segments


def _refuse_oversize(plan: Plan, doc: Mapping, profile: Profile, rate: float) -> None:
    """Refuse a plan with more samples than the profile's limit, naming where its rate (or else its
    duration) was given."""
    samples = plan.duration * rate + 1  # in floats: 1e308 s must not overflow
    motion = doc.get("motion")
    if "rate" in doc:
        where = doc.where("rate")
    else:  # the duration, where it was given (the rate is the profile's)
        where = (motion.where("duration") if isinstance(motion, Mapping) and not plan.is_sequence
                 else doc.where("sequence" if plan.is_sequence else "motion"))
    limits.refuse_oversize(samples, profile, where, f"{plan.duration:.6g} s at {rate:.6g} Hz", rate)


# keys of the whole sequence that a segment may not hold, and why
_MISPLACED = {
    "sequence": "segments cannot nest: a segment is one gait (inline keys, or `use: GAIT`); put the inner "
                "sequence's segments into this one",
    **{key: f"`{key}` belongs to the whole sequence: set it at the top of the file, not in a segment"
       for key in ("gait", "description", "rate", "environment", "blend", "counter_example")},
}


def _segment_profile(r: Reader, profile: Profile, base: Path) -> None:
    """A segment's `profile:` must name the profile the sequence runs on (one robot per sequence)."""
    value = r.string("profile")
    if value is None or value == profile.name:
        return
    from pathlib import Path

    candidate = base.parent / value
    try:
        path = candidate if candidate.is_file() else builtin.resolve(value, "profiles")
        same = bool(profile.source) and (path.resolve() == Path(profile.source).resolve()
                                         or _digest(path) == profile.digest)
    except (InputError, OSError) as exc:
        r.error(f"this segment names profile {value!r}: {getattr(exc, 'message', exc)}", "profile")
        return
    if not same:
        r.error(f"this segment names profile {value!r} ({path}), but the sequence runs on {profile.name!r}"
                f"{f' ({profile.source})' if profile.source else ''}; a sequence runs on one robot: drop the "
                f"segment's `profile:` or make it the sequence's", "profile")


def _digest(path: Path) -> str:
    return read_yaml(path)[1][:12]  # the bounded reader of every input file


def _segment_doc(top: Reader, item: object, where: Location, base: Path) -> Mapping | None:
    """The mapping of one sequence item: inline, or a referenced gait with the item's overrides.

    A referenced gait gives its gait keys; its name, default profile, rate and environment are the
    sequence's. The item's own keys override the gait's (``motion`` key by key).
    """
    if not isinstance(item, Mapping):
        top.error("each segment is a mapping (inline gait keys, or `use: GAIT` with overrides)", where=where)
        return None
    if "use" not in item:
        return item
    ref = item["use"]
    if not isinstance(ref, str):
        top.error("`use` names a gait (built-in name or file)", where=item.where("use"))
        return None
    from pathlib import Path

    suffix = Path(ref).suffix.lower()
    if suffix in (".json", ".csv"):
        top.error(f"{ref!r} is a compiled sequence; `use` takes a gait (a .yaml file or a built-in name)",
                  where=item.where("use"))
        return None
    if suffix not in (".yaml", ".yml") and ("/" in ref or Path(ref).exists()):
        top.error(f"{ref!r} is not a gait file; `use` takes a gait (a .yaml/.yml file or a built-in name)",
                  where=item.where("use"))
        return None
    try:
        candidate = base.parent / ref
        used = load_gait(candidate if candidate.suffix in (".yaml", ".yml") and candidate.is_file() else ref)
    except InputError as exc:
        top.error(exc.message if exc.location is None else str(exc), where=item.where("use"))
        return None
    if "sequence" in used.doc:
        top.error(f"{ref!r} is itself a sequence; segments cannot nest", where=item.where("use"))
        return None
    if "kind" not in used.doc and "gait" not in used.doc:
        top.error(f"{ref!r} is not a gait file (it has neither `gait:` nor `kind:`)", where=item.where("use"))
        return None
    merged = Mapping({k: v for k, v in used.doc.items() if k not in _TOP_KEYS})
    merged.location = item.location
    merged.locations = {k: used.doc.where(k) for k in merged}
    for key, value in item.items():
        if key == "use":
            continue
        if key == "motion" and isinstance(value, Mapping) and isinstance(merged.get("motion"), Mapping):
            motion = Mapping({**merged["motion"], **value})
            motion.location = value.location
            motion.locations = {**merged["motion"].locations, **value.locations}
            # the used gait's values, then what an override of the item had replaced before
            _remember_replaced(motion, {**{k: merged["motion"].get(k, _ABSENT) for k in value},
                                        **getattr(value, "replaced", {})})
            value = motion
        merged[key] = value
        merged.locations[key] = item.where(key)
    merged.setdefault("label", ref)
    return merged


def _per_plane(r: Reader, key: str, dimension: str, default: float, **limits: Unpack[Limits]) -> dict | None:
    """A scalar (both planes) or a {pitch, yaw} mapping."""
    if key not in r.mapping:
        return {"pitch": default, "yaw": default}
    raw = r.mapping[key]
    if isinstance(raw, Mapping):
        sub = Reader(raw, ("pitch", "yaw"), r.errors)
        out = {}
        for axis in ("pitch", "yaw"):
            value = sub.quantity(axis, dimension, default, **limits) if dimension != "number" else sub.number(
                axis, default, **limits)
            out[axis] = value
        return None if None in out.values() else out
    value = r.quantity(key, dimension, **limits) if dimension != "number" else r.number(key, None, **limits)
    return None if value is None else {"pitch": value, "yaw": value}


def _segment(r: Reader, profile: Profile, label: str, notes: list[str]) -> Segment | None:
    kind_name = r.string("kind", required=True)
    kind = None
    if kind_name is not None:
        try:
            kind = KINDS.get(kind_name)
        except InputError as exc:
            hint = ""
            for other_name, other in KINDS:
                if kind_name in other.presets:
                    hint = f"; {kind_name!r} is a preset: write `kind: {other_name}` and `preset: {kind_name}`"
            r.error(exc.message + hint, "kind")
    if r.has("label"):
        label = r.string("label", label) or label
    defaults: dict = {}
    if r.has("preset") and kind is not None:
        preset = r.string("preset", choices=tuple(kind.presets) or ("(none for this kind)",))
        if preset is not None and preset in kind.presets:
            defaults = dict(kind.presets[preset])
    if defaults:  # preset values fill in what the file does not say, with the file's location
        merged = Mapping({**defaults, **r.mapping})
        merged.location = r.mapping.location
        merged.locations = {k: r.mapping.where("preset") for k in defaults} | dict(r.mapping.locations)
        r = Reader(merged, None, r.errors)
    amplitude = _per_plane(r, "amplitude", "angle", 0.0, minimum=-2 * math.pi, maximum=2 * math.pi)
    if "amplitude" not in r.mapping:
        r.missing("amplitude", "the winding angle alpha, e.g. 30deg")
    waves = r.number("waves", None, positive=True, maximum=100.0)
    if "waves" not in r.mapping:
        r.missing("waves", "K, the number of waves on the body, e.g. 1")
    phase = r.quantity("phase", "angle", 0.0, minimum=-2 * math.pi, maximum=2 * math.pi)
    if kind is not None and not kind.phase and r.has("phase"):
        r.error(f"`phase` shifts the yaw wave of two-plane kinds; {kind.name} drives only "
                f"{'/'.join(kind.planes)}", "phase")
    direction = r.string("direction", "forward", choices=("forward", "backward"))
    offset = _per_plane(r, "offset", "angle", 0.0, minimum=-math.pi, maximum=math.pi)
    n = _plane_counts(r, profile)
    motion = _motion(r, profile, waves, direction, notes)
    if kind is not None:
        for axis in kind.planes:
            if not profile.joints_in(axis) and (kind.planes == (axis,)):
                suggested = "chen2007-planar-wheels" if axis == "yaw" else "chen2007-planar"
                r.error(f"{kind.name} bends the {axis} joints, and profile {profile.name!r} has none "
                        f"(its joints are all {profile.joints[0].axis}); use a profile with {axis} joints, "
                        f"e.g. {suggested}", "kind")
    if kind is None or amplitude is None or waves is None or phase is None or direction is None or offset is None \
            or n is None or motion is None:
        return None
    return Segment(kind.name, amplitude, waves, phase, n, offset, motion, profile.length, label)


def _plane_counts(r: Reader, profile: Profile) -> dict | None:
    """The chapter's n per plane: links for a one-plane body, joints in the plane otherwise."""
    single_plane = len({j.axis for j in profile.joints}) == 1
    default = {axis: float(len(profile.links) if single_plane else max(len(profile.joints_in(axis)), 1))
               for axis in ("pitch", "yaw")}
    if "n" not in r.mapping:
        return default
    n = _per_plane(r, "n", "number", 0.0, positive=True, maximum=100_000.0)
    return n


def _motion(r: Reader, profile: Profile, waves: float | None, direction: str | None,
            notes: list[str]) -> Motion | None:
    mr = r.child("motion", _MOTION_KEYS, required=True)
    if mr is None:
        return None
    speed = mr.quantity("speed", "speed", positive=True, maximum=100.0)
    frequency = mr.quantity("frequency", "frequency", positive=True, maximum=1000.0)
    if mr.has("speed") and mr.has("frequency"):
        mr.error("give `speed` (ds/dt) or `frequency` (wave cycles per second), not both", "frequency")
    if frequency is not None and waves:
        speed = frequency * profile.length / waves
    dur = mr.quantity("duration", "time", required=True, **limits.DURATION)
    ramp = mr.quantity("ramp", "time", minimum=0.0)
    accel = mr.quantity("accel", "accel", positive=True)
    if mr.has("ramp") and mr.has("accel") and (mr.has("speed") or mr.has("frequency")):
        mr.error("give at most two of speed/frequency, ramp and accel (the third follows)", "accel")
        return None
    if speed is None and not (mr.has("speed") or mr.has("frequency")):
        if accel is not None and ramp is not None:
            speed = accel * ramp
        else:
            mr.error("missing `speed` or `frequency` (or `accel` with `ramp`)")
            return None
    if speed is None or dur is None or (mr.has("ramp") and ramp is None) or (mr.has("accel") and accel is None):
        return None
    if accel is not None and ramp is None:
        ramp = speed / accel
    if ramp is None:
        ramp = dur / 10.0  # eq. (31)
    if 2 * ramp > dur + 1e-12 and (fitted := _fitted_ramp(mr, ramp, dur)) is not None:
        notes.append(f"{mr.where('duration')}: the ramps ({ramp:g} s up and down) do not fit in {dur:g} s; "
                     f"shrunk to {fitted[0]:.3g} s, their share ({100 * fitted[1]:.3g} %) of the file's "
                     f"{fitted[2]:g} s")
        ramp = fitted[0]
    if 2 * ramp > dur + 1e-12:
        key = "ramp" if mr.has("ramp") else ("accel" if mr.has("accel") else "duration")
        told = mr.where("duration")
        source = f", {told}" if told.file != mr.where(key).file else ""  # e.g. --duration
        mr.error(f"the ramps ({ramp:g} s up and down) do not fit in the duration ({dur:g} s{source})", key)
        return None
    return Motion(speed, dur, ramp, 1 if direction != "backward" else -1)


def _fitted_ramp(mr: Reader, ramp: float, duration: float) -> tuple[float, float, float] | None:
    """(ramp, share, the file's duration) for a gait whose duration was shortened from outside its
    ramps (``--duration``, ``--set motion.duration``, a sequence item's ``motion.duration`` over
    its ``use:`` gait): the ramps keep the share of the duration they had. None when the ramps
    (``ramp``/``accel``) were written where the duration was (both on the command line, or both in
    one file), or had no room in the duration they were written with either."""
    from gaitc.files.units import parse_quantity

    def origin(where: Location) -> str:
        return "options" if not where.line else where.file  # an option's Location has no line

    old = getattr(mr.mapping, "replaced", {}).get("duration", _ABSENT)
    ramp_keys = [k for k in ("ramp", "accel") if mr.has(k)]
    if old is _ABSENT or any(origin(mr.where(k)) == origin(mr.where("duration")) for k in ramp_keys):
        return None
    try:
        file_duration = parse_quantity(old, "time")
    except InputError:
        return None
    share = ramp / file_duration if file_duration > 0 else math.inf
    if not share <= 0.5:
        return None
    return share * duration, share, file_duration

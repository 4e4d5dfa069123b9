"""Load a robot profile (YAML, DESIGN section 3) into a checked, frozen ``Profile``.

Schema (values carry units; see ``gaitc.files.units``)::

    profile: NAME
    description: one line
    notes: where the numbers come from
    links:                      # head first
      default: {length, mass, size: [along, across, height], inertia: I | [Ixx, Iyy, Izz]}
      count: N                  # N links, N-1 joints
      head: {...}               # overrides for link 1 (the head)
      list: [{...}, ...]        # or every link explicitly (instead of count)
    joints:
      axes: [pitch, yaw, ...]   # N-1 entries, head first
      names: [...]              # optional
      servo: {NAME_OR_INDEX: {servo keys}}   # per-joint overrides of `servo`
    servo: {range, pulse | ticks, max_speed, max_accel, stall_torque, stall_deflection, damping, torque_margin}
    controller: {protocol, baud, rate, channels, model, device, crc, end, torque_after, options}
    calibration: {offset: [...], sign: [...]}
    home: [...]                 # joint angles

A scalar ``inertia`` sets the two bending moments (Iyy = Izz); Ixx then comes from the box. Without
``inertia`` all three come from the box as a uniform solid.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from gaitc.errors import InputError, Location, did_you_mean
from gaitc.files import builtin
from gaitc.files.reader import Reader
from gaitc.files.source import Mapping, Sequence, read_yaml
from gaitc.types import Controller, Joint, Link, Profile, Servo, Ticks

if TYPE_CHECKING:
    from pathlib import Path

MAX_LINKS = 255  # channels and bus IDs 0-253 wire at most 254 joints
MAX_TICKS_PER_TURN = 2.0**24  # bus-servo resolutions are 1024..4096 (a 24-bit encoder at most)
MIN_TICKS_PER_TURN = 16.0
MIN_RATE = 1.0  # Hz, the slowest controller frame rate a profile may give
_LINK_KEYS = ("name", "length", "mass", "size", "inertia")
#: rad, a hobby servo's yield at stall when the profile does not say (docs/dynamics.md, servo stiffness)
DEFAULT_STALL_DEFLECTION = math.radians(3.0)
_SERVO_KEYS = ("range", "pulse", "ticks", "max_speed", "max_accel", "stall_torque", "stall_deflection",
               "damping", "torque_margin")
#: N m s/rad, the largest servo damping a profile may give (a 1e4 N m stall torque over 1 rad/s)
MAX_DAMPING = 1e4
_CONTROLLER_KEYS = ("protocol", "baud", "rate", "channels", "model", "device", "crc", "end", "torque_after",
                    "options")
_MAESTRO_MODELS = ("micro6", "mini12", "mini18", "mini24")


def load_profile(spec: str | Path) -> Profile:
    """The profile named ``spec`` (built-in) or stored at path ``spec``."""
    path = builtin.resolve_name(str(spec), "profiles")
    doc, digest = read_yaml(path)
    if not isinstance(doc, Mapping):
        raise InputError("a profile file must be a mapping of keys", Location(path))
    profile = parse_profile(doc)
    return replace(profile, source=path, digest=digest[:12])


def parse_profile(doc: Mapping) -> Profile:
    """Build a Profile from a parsed YAML mapping, reporting every problem at once."""
    top = Reader(doc, ("profile", "description", "notes", "links", "joints", "servo", "controller",
                       "calibration", "home"))
    name = top.string("profile", required=True) or "?"
    description = top.string("description", "") or ""
    notes = top.string("notes", "") or ""
    links = _links(top)
    n_joints = max(len(links) - 1, 0)
    joints = _joints(top, n_joints)
    controller = _controller(top, n_joints)
    top.raise_errors()
    if controller is None or joints is None:  # pragma: no cover - errors raised above
        raise InputError("invalid profile")
    _ssc_overlap(top, controller, tuple(joints))
    top.raise_errors()
    return Profile(name, description, tuple(links), tuple(joints), controller, notes=notes)


def _links(top: Reader) -> list[Link]:
    r = top.child("links", ("default", "count", "head", "list"), required=True)
    if r is None:
        return []
    default = r.mapping.get("default") if isinstance(r.mapping.get("default"), Mapping) else None
    specs: list[tuple[Mapping | None, Mapping | None, str]] = []
    if r.has("list"):
        seq = r.sequence("list") or Sequence()
        if r.has("count"):
            r.error("give either `count` or `list`, not both", "count")
        for i, item in enumerate(seq):
            if not isinstance(item, Mapping):
                r.error("each link must be a mapping", where=seq.where(i))
                continue
            specs.append((default, item, f"l{i + 1}"))
    else:
        count = r.integer("count", required=True, minimum=2, maximum=MAX_LINKS)
        if count is None:
            return []
        head = r.mapping.get("head") if isinstance(r.mapping.get("head"), Mapping) else None
        specs = [(default, head if i == 0 else None, f"l{i + 1}") for i in range(count)]
    if len(specs) < 2:
        r.error("a snake needs at least 2 links (1 joint)")
    links = []
    for i, (base, own, fallback) in enumerate(specs):
        links.append(_link(r, base, own, "head" if i == 0 else fallback))
    return links


def _link(parent: Reader, base: Mapping | None, own: Mapping | None, name: str) -> Link:
    """One link: the ``default`` mapping (``base``) overlaid with the link's own (``head`` or an item
    of ``list``). A key given but invalid reads as None (its error recorded) and still overrides the
    default; without a valid length and mass the link is a placeholder (the profile is refused anyway).
    """
    sources = [source for source in (base, own) if source is not None]
    values: dict[str, Any] = {}
    for source in sources:
        values.update(_link_values(Reader(source, _LINK_KEYS, parent.errors)))
    label = str(values.get("name") or name)
    length, mass = values.get("length"), values.get("mass")
    if length is None or mass is None:
        if "length" not in values or "mass" not in values:
            parent.error(f"link {name!r} needs a length and a mass (give them under `default`)",
                         where=sources[0].location if sources else parent.where())
        return Link(label, 0.1, 0.1, (0.1, 0.03, 0.03), (1e-5, 1e-4, 1e-4))
    given = values.get("size")
    size = (given[0], given[1], given[2]) if given else (length, 0.03, 0.03)
    return Link(label, float(length), float(mass), size, _moments(mass, size, values.get("inertia")))


def _link_values(r: Reader) -> dict[str, Any]:
    """The link keys present in ``r``'s mapping, each read (None where invalid)."""
    out: dict[str, Any] = {}
    if r.has("name"):
        out["name"] = r.string("name")
    for key in ("length", "mass"):
        if r.has(key):
            out[key] = r.quantity(key, key, positive=True, maximum=100.0)
    if r.has("size"):
        out["size"] = r.quantity_list("size", "length", 3, positive=True, maximum=100.0)
    if r.has("inertia"):
        if isinstance(r.mapping["inertia"], Sequence):
            out["inertia"] = r.quantity_list("inertia", "inertia", 3, positive=True)
        else:
            out["inertia"] = r.quantity("inertia", "inertia", positive=True)
    return out


def _moments(mass: float, size: tuple[float, float, float],
             inertia: float | list[float] | None) -> tuple[float, float, float]:
    """(Ixx, Iyy, Izz) kg m^2: the three given; a scalar as the two bending moments (Iyy = Izz) with Ixx
    from the box; or, without ``inertia``, all three of the box as a uniform solid."""
    along, across, height = size
    box = (
        mass * (across**2 + height**2) / 12,
        mass * (along**2 + height**2) / 12,
        mass * (along**2 + across**2) / 12,
    )
    if inertia is None:
        return box
    if isinstance(inertia, list):
        return (inertia[0], inertia[1], inertia[2])
    return (box[0], float(inertia), float(inertia))


def _servo(r: Reader, base: Servo | None) -> Servo | None:
    rng = r.quantity_list("range", "angle", 2, required=base is None, minimum=-7.0, maximum=7.0)
    if rng is not None and not rng[0] < rng[1]:
        r.error(f"range must be [low, high] with low < high, got {list(r.mapping['range'])}", "range")
        rng = None
    pulse = r.quantity_list("pulse", "pulse", 2, minimum=50.0, maximum=5000.0)
    if pulse is not None and not pulse[0] < pulse[1]:
        r.error("pulse must be [at range low, at range high] with low < high; reverse a servo with "
                "`calibration.sign: -1`", "pulse")
        pulse = None
    ticks = None
    tr = r.child("ticks", ("centre", "per_turn", "min", "max"))
    if tr is not None:
        centre = tr.integer("centre", required=True, minimum=0, maximum=2**31)
        per_turn = tr.number("per_turn", minimum=MIN_TICKS_PER_TURN, maximum=MAX_TICKS_PER_TURN)
        lo = tr.integer("min", 0, minimum=-(2**31), maximum=2**31)
        hi = tr.integer("max", required=True, minimum=-(2**31), maximum=2**31)
        if per_turn is None:
            tr.error("missing required key 'per_turn' (ticks per full turn, e.g. 4096)")
        elif centre is not None and lo is not None and hi is not None:
            if not lo < hi:
                tr.error(f"min ({lo}) must be below max ({hi})", "max")
            elif not lo <= centre <= hi:
                tr.error(f"centre {centre} must lie within [min, max] = [{lo}, {hi}]", "centre")
            else:
                ticks = Ticks(centre, per_turn, lo, hi)
    if pulse is not None and ticks is not None:
        r.error("give `pulse` (R/C servo) or `ticks` (bus servo), not both", "ticks")
    values: dict[str, Any] = dict(
        range=tuple(rng) if rng else None,
        max_speed=r.quantity("max_speed", "angular_speed", required=base is None, positive=True),
        max_accel=r.quantity("max_accel", "angular_accel", positive=True),
        stall_torque=r.quantity("stall_torque", "torque", required=base is None, positive=True, maximum=1e4),
        torque_margin=r.number("torque_margin", None, positive=True, maximum=1.0),
        stall_deflection=r.quantity("stall_deflection", "angle", positive=True, maximum=math.radians(45)),
        damping=r.quantity("damping", "damping", positive=True, maximum=MAX_DAMPING),
        pulse=tuple(pulse) if pulse else None,
        ticks=ticks,
    )
    if base is None:
        if None in (values["range"], values["max_speed"], values["stall_torque"]):
            return None
        return Servo(values["range"], values["max_speed"], values["stall_torque"],
                     values["torque_margin"] or 0.8, values["max_accel"], values["pulse"], ticks,
                     values["stall_deflection"] or DEFAULT_STALL_DEFLECTION, values["damping"])
    changes = {k: v for k, v in values.items() if k in r.mapping or (k == "ticks" and "ticks" in r.mapping)}
    if "pulse" in changes:
        changes["ticks"] = None
    if "ticks" in changes and changes["ticks"] is not None:
        changes["pulse"] = None
    if any(v is None for k, v in changes.items() if k in ("range", "max_speed", "stall_torque")):
        return base
    return replace(base, **changes)


def _joints(top: Reader, n: int) -> list[Joint] | None:
    servo_reader = top.child("servo", _SERVO_KEYS, required=True)
    servo = _servo(servo_reader, None) if servo_reader else None
    jr = top.child("joints", ("axes", "names", "servo"), required=True)
    if jr is None or n == 0:
        return None
    axes_seq = jr.sequence("axes", required=True, length=n) or Sequence()
    axes = []
    for i, a in enumerate(axes_seq):
        if a not in ("pitch", "yaw"):
            jr.error(f"a joint axis is 'pitch' or 'yaw', got {a!r}", where=axes_seq.where(i))
        axes.append(a)
    names_seq = jr.sequence("names", length=n)
    names = [str(x) for x in names_seq] if names_seq is not None else [f"j{i + 1}" for i in range(n)]
    if len(set(names)) != len(names):
        jr.error("joint names must be unique", "names")
    servos: list[Servo | None] = [servo] * n
    over = jr.child("servo", None)  # keys are joint names or 1-based indices, checked below
    if over is not None:
        for key, spec in over.mapping.items():
            idx = names.index(key) if key in names else (key - 1 if isinstance(key, int) and 1 <= key <= n else None)
            if idx is None:
                over.error(f"no joint {key!r}: use a joint name ({', '.join(names[:4])}...) or 1..{n}", key)
                continue
            if not isinstance(spec, Mapping):
                over.error("expected a mapping of servo keys", key)
                continue
            if servo is not None:
                servos[idx] = _servo(Reader(spec, _SERVO_KEYS, top.errors), servo)
    if servo is None or len(axes) != n:
        return None
    cal = top.child("calibration", ("offset", "sign"))
    offsets = (cal.quantity_list("offset", "angle", n, minimum=-3.2, maximum=3.2) if cal else None) or [0.0] * n
    signs_seq = cal.sequence("sign", length=n) if cal else None
    signs = [1] * n
    if cal is not None and signs_seq is not None:
        for i, sgn in enumerate(signs_seq):
            if sgn not in (1, -1) or isinstance(sgn, bool):
                cal.error(f"a sign is 1 or -1, got {sgn!r}", where=signs_seq.where(i))
            else:
                signs[i] = sgn
    home = top.quantity_list("home", "angle", n, minimum=-7.0, maximum=7.0) or [0.0] * n
    joints = []
    for j in range(n):
        sv = servos[j] or servo
        joint = Joint(names[j], axes[j], sv, offsets[j], signs[j], home[j])
        servo_home = joint.sign * joint.home + joint.offset
        if not sv.range[0] <= servo_home <= sv.range[1]:
            top.error(f"joint {names[j]}: home (after calibration) lies outside the servo range", "home")
        joints.append(joint)
    return joints


def _controller(top: Reader, n: int) -> Controller | None:
    r = top.child("controller", _CONTROLLER_KEYS, required=True)
    if r is None:
        return None
    protocol = r.string("protocol", required=True) or "mini-ssc"
    if r.has("protocol"):
        from gaitc.registry import TARGETS

        known = TARGETS.find(protocol)  # imports that one target, not all of them
        if known is None or known.kind != "wire":
            wire = [name for name, target in TARGETS if target.kind == "wire"]
            r.error(f"unknown protocol {protocol!r}{did_you_mean(protocol, wire)}; wire protocols: "
                    f"{', '.join(wire)}", "protocol")
    baud = r.integer("baud", required=True, minimum=300, maximum=20_000_000) or 9600
    rate = r.quantity("rate", "frequency", required=True, minimum=MIN_RATE, maximum=10_000.0) or 30.0
    model = r.string("model", None, choices=_MAESTRO_MODELS) if r.has("model") else None
    device = r.integer("device", 12, minimum=0, maximum=127)
    crc = r.boolean("crc", False)
    end = r.string("end", "hold", choices=("hold", "home"))
    if isinstance(r.mapping.get("torque_after"), bool):  # YAML 1.1 reads a bare on/off as a boolean
        r.mapping["torque_after"] = "on" if r.mapping["torque_after"] else "off"
    torque_after = r.string("torque_after", "on", choices=("on", "off"))
    channels_seq = r.sequence("channels", length=n)
    channels = list(range(n))
    if channels_seq is not None:
        channels = [r.value_integer(c, channels_seq.where(i), 0, 253, 0) for i, c in enumerate(channels_seq)]
        if len(set(channels)) != len(channels):
            r.error("channels must be distinct (each joint wired to its own channel or bus ID)", "channels")
    options: dict = {}
    if r.has("options"):
        raw = r.mapping["options"]
        if isinstance(raw, Mapping):
            options = dict(raw)
            _ssc_pulse(Reader(raw, None, r.errors))
        else:
            r.error("expected a mapping of target settings", "options")
    return Controller(protocol, baud, rate, model, device, crc, end, torque_after, options, tuple(channels))


def _ssc_pulse(options: Reader) -> None:
    """``controller.options.ssc_pulse: [P0, P254]``: pulse widths at Mini SSC positions 0 and 254, in
    the same bounds as ``servo.pulse`` and increasing (a zero or inverted span would divide by zero or
    turn every servo around)."""
    pulses = options.quantity_list("ssc_pulse", "pulse", 2, minimum=50.0, maximum=5000.0)
    if pulses is not None and not pulses[0] < pulses[1]:
        options.error(f"ssc_pulse must be [pulse at position 0, pulse at position 254] with the first below the "
                      f"second, got {list(options.mapping['ssc_pulse'])}", "ssc_pulse")


def _ssc_overlap(top: Reader, controller: Controller, joints: tuple[Joint, ...]) -> None:
    """Every R/C servo's pulse range must meet the span ``ssc_pulse`` gives positions 0..254."""
    raw = controller.options.get("ssc_pulse")
    if raw is None:
        return
    from gaitc.files.units import parse_quantity

    p0, p254 = (parse_quantity(v, "pulse") for v in raw)
    outside = [j.name for j in joints if j.servo.pulse is not None
               and (max(j.servo.pulse) <= p0 or min(j.servo.pulse) >= p254)]
    if outside:
        options = top.mapping["controller"]["options"]
        top.error(f"ssc_pulse [{p0:g} us, {p254:g} us] does not meet the pulse range of joint(s) "
                  f"{', '.join(outside[:4])}: no Mini SSC position could drive them",
                  where=options.where("ssc_pulse"))


def profile_from_document(doc: object, file: str, path: str) -> Profile:
    """The Profile described by plain JSON data ``doc`` (found at key ``path`` of ``file``), read and
    checked by the profile loader exactly as a profile file is."""
    from gaitc.files.profile_io import document_mapping

    tree = document_mapping(doc, file, path)
    if not isinstance(tree, Mapping):
        raise InputError("expected a profile document (a mapping of profile keys)", Location(file, key=path))
    return parse_profile(tree)

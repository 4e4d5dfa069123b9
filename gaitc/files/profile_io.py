"""A Profile written out as a profile document, so that a compiled sequence can carry its robot.

``profile_document`` gives the mapping of a profile file (the schema of ``gaitc.files.profile``) that
describes the frozen Profile exactly: every link listed with its size and three inertia moments,
every joint's servo in full, calibration, home and controller, numbers in SI (pulse widths with
their ``us`` unit, which the schema requires). Read back through the same validating loader
(``gaitc.files.profile.profile_from_document``, which takes ``document_mapping``'s located tree) it
gives a Profile equal to the original, floats bit for bit (JSON writes the shortest repr of a float,
which reads back to the same float). This module reads no profile itself, so a target that embeds the
robot (json) does not reach the loader and, through it, the registry of targets.

``profile_hash`` is the robot's identity: a hash of that document without its free text
(``description``, ``notes``), so the same robot written in two files (other comments, units,
``count`` or ``list``) has one hash, and any change to a link, servo, calibration or the
controller gives another.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import fields
from typing import Any

from gaitc.errors import InputError, Location
from gaitc.files.source import Mapping, Sequence
from gaitc.types import Profile, Servo

_FREE_TEXT = ("description", "notes")


def profile_document(profile: Profile) -> dict:
    """The profile document (plain dicts, lists, strings and numbers) that loads as ``profile``."""
    joints = profile.joints
    base = _common_servo([j.servo for j in joints])
    doc: dict = {"profile": profile.name}
    if profile.description:
        doc["description"] = profile.description
    if profile.notes:
        doc["notes"] = profile.notes
    doc["links"] = {"list": [{"name": link.name, "length": link.length, "mass": link.mass,
                              "size": list(link.size), "inertia": list(link.inertia)}
                             for link in profile.links]}
    doc["joints"] = {"axes": [j.axis for j in joints], "names": [j.name for j in joints]}
    overrides = {j.name: _servo_changes(base, j.servo) for j in joints if j.servo != base}
    if overrides:
        doc["joints"]["servo"] = overrides
    doc["servo"] = _servo_changes(None, base)
    c = profile.controller
    controller: dict = {"protocol": c.protocol, "baud": c.baud, "rate": c.rate,
                        "channels": list(c.channels)}
    if c.model is not None:
        controller["model"] = c.model
    controller.update(device=c.device, crc=c.crc, end=c.end, torque_after=c.torque_after)
    if c.options:
        controller["options"] = _plain(c.options, "controller.options", profile)
    doc["controller"] = controller
    doc["calibration"] = {"offset": [j.offset for j in joints], "sign": [j.sign for j in joints]}
    doc["home"] = [j.home for j in joints]
    return doc


def profile_hash(profile: Profile) -> str:
    """12 hex digits of SHA-256 over the canonical JSON of the document without its free text."""
    doc = {k: v for k, v in profile_document(profile).items() if k not in _FREE_TEXT}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _common_servo(servos: list[Servo]) -> Servo:
    """The servo written under ``servo:``: the first joint's, with each optional value (max_accel,
    pulse, ticks) kept only where every joint has the same one, so that no joint needs to take an
    optional value away (the schema can add or replace one, not remove it)."""
    first = servos[0]
    shared = {name: getattr(first, name) if all(getattr(s, name) == getattr(first, name) for s in servos) else None
              for name in ("max_accel", "pulse", "ticks")}
    return Servo(first.range, first.max_speed, first.stall_torque, first.torque_margin,
                 shared["max_accel"], shared["pulse"], shared["ticks"], first.stall_deflection, first.damping)


def _servo_changes(base: Servo | None, servo: Servo) -> dict:
    """The servo keys that turn ``base`` (None: nothing) into ``servo``."""
    out: dict = {}
    for f in fields(Servo):
        value = getattr(servo, f.name)
        if value is None or (base is not None and value == getattr(base, f.name)):
            continue
        if f.name == "pulse":
            out["pulse"] = [f"{value[0]!r} us", f"{value[1]!r} us"]
        elif f.name == "ticks":
            out["ticks"] = {"centre": value.centre, "per_turn": value.per_turn, "min": value.min, "max": value.max}
        elif f.name == "range":
            out["range"] = list(value)
        else:
            out[f.name] = value
    return out


def _plain(value: object, path: str, profile: Profile) -> object:
    """``value`` as plain JSON data (a copy), or an InputError naming the key that cannot be stored."""
    if isinstance(value, bool) or value is None or isinstance(value, (str, int)):
        return value
    if isinstance(value, float) and math.isfinite(value):
        return value
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{path}[{i}]", profile) for i, v in enumerate(value)]
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {k: _plain(v, f"{path}.{k}", profile) for k, v in value.items()}
    raise InputError(f"{value!r} cannot be stored in a compiled sequence (plain text, numbers, lists and "
                     "mappings with word keys only)", Location(profile.source or profile.name, key=path))


def document_mapping(value: object, file: str, path: str) -> Any:
    """Plain JSON data as the located ``Mapping``/``Sequence`` tree the profile and gait readers take,
    each value located at its key path in ``file`` (JSON gives no line numbers once parsed)."""
    where = Location(file, key=path)
    if isinstance(value, dict):
        out = Mapping()
        out.location = where
        out.locations = {}
        for key, item in value.items():
            sub = f"{path}.{key}" if path else str(key)
            out.locations[key] = Location(file, key=sub)
            out[key] = document_mapping(item, file, sub)
        return out
    if isinstance(value, list):
        seq = Sequence()
        seq.location = where
        seq.locations = []
        for i, item in enumerate(value):
            seq.locations.append(Location(file, key=f"{path}[{i}]"))
            seq.append(document_mapping(item, file, f"{path}[{i}]"))
        return seq
    return value



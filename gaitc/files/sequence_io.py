"""Read a compiled sequence (JSON ``gaitc-trajectory/1`` or CSV ``time_s,<joint>_rad,...``) back
into a Trajectory and the robot it is for, so that one edited by hand or made by another program
can be checked, plotted, simulated or streamed.

The robot: a JSON sequence embeds the resolved profile it was compiled for (``robot``), read back
through the profile loader as strictly as a profile file. An explicit profile wins; when its hash
differs from the embedded one the result says so (``mismatch``) and ``stream`` refuses it. A JSON
sequence without ``robot`` (written before gaitc embedded it) and any CSV sequence need an explicit
profile, unless the JSON names a built-in profile whose file hash matches the one it recorded.
Nothing falls back to a default robot.

Every value is checked where it stands: errors name the file and the key path (JSON:
``angles[12][3]``) or line, column and column name (CSV).
"""

from __future__ import annotations

import hashlib
import io
import itertools
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.files.limits import read_environment, refuse_oversize
from gaitc.files.source import Mapping, decode_text, parse_json, read_bounded
from gaitc.types import JointInfo, Profile, Provenance, Trajectory

FORMAT = "gaitc-trajectory/1"
MAX_BYTES = 256_000_000  # about 12 M values: more than the check can take on any profile (limits.MAX_CHECK_BYTES)
MAX_RATE = 10_000.0
#: every key of a gaitc-trajectory/1 object (docs/targets.md); any other key is refused, not dropped
JSON_KEYS = ("format", "gait", "profile", "robot", "rate", "time", "joints", "angles", "check", "environment")
_GAIT_KEYS = ("name", "hash", "source", "counter_example")
_PROFILE_KEYS = ("name", "hash")
_ROBOT_KEYS = ("hash", "document")


@dataclass(frozen=True)
class SequenceFile:
    """A compiled sequence as read, before its robot is chosen.

    robot:          the embedded profile (JSON with ``robot``), checked by the profile loader
    robot_hash:     the hash recorded beside it (differs from ``profile_hash(robot)`` after a hand edit)
    profile_name, profile_hash: the profile the file records having been compiled for ("" if none)
    axes:           the joints' planes (JSON); None for CSV, which takes them from the profile
    """

    file: str
    digest: str
    time: np.ndarray
    angles: np.ndarray
    names: tuple[str, ...]
    axes: tuple[str, ...] | None
    rate: float
    gait: str
    gait_hash: str
    source: str
    profile_name: str
    profile_hash: str
    robot: Profile | None
    robot_hash: str
    meta: dict

    @property
    def kind(self) -> str:
        return "CSV" if self.axes is None else "JSON"


@dataclass(frozen=True)
class LoadedSequence:
    """A sequence and the profile it runs on.

    notes:    warnings for the user (an explicit profile that differs, a hand-edited robot)
    mismatch: set when an explicit profile is not the one the sequence records: what differs
    """

    trajectory: Trajectory
    profile: Profile
    notes: tuple[str, ...] = ()
    mismatch: str | None = None


def load_sequence(path: str | Path, profile: Profile | None = None) -> Trajectory:
    """The trajectory stored in ``path``, for ``profile`` (None: the robot the file records)."""
    return open_sequence(path, profile).trajectory


def open_sequence(path: str | Path, profile: Profile | None = None, profile_spec: str | None = None
                  ) -> LoadedSequence:
    """Read ``path`` and choose its robot: ``profile`` when given (``profile_spec``: how the user
    named it, for messages), else the embedded one, else the built-in profile the file names."""
    seq = read_sequence(path)
    chosen, notes, mismatch = choose_profile(seq, profile, profile_spec)
    return LoadedSequence(trajectory(seq, chosen), chosen, tuple(notes), mismatch)


def read_sequence(path: str | Path) -> SequenceFile:
    """Parse and check ``path`` (.json or .csv) without choosing a robot."""
    file = str(path)
    data = read_bounded(path, MAX_BYTES)
    digest = hashlib.sha256(data).hexdigest()[:12]
    if Path(path).suffix.lower() == ".json":
        return _from_json(data, file, digest)
    return _from_csv(data, file, digest)


def choose_profile(seq: SequenceFile, explicit: Profile | None, spec: str | None = None
                   ) -> tuple[Profile, list[str], str | None]:
    """(profile, notes, mismatch) for ``seq``; an InputError when no robot can be known."""
    from gaitc.files.profile_io import profile_hash

    notes: list[str] = []
    where = Location(seq.file, key="robot")
    if seq.robot is not None:
        robot = seq.robot
        embedded_hash = profile_hash(robot)
        if seq.robot_hash and seq.robot_hash != embedded_hash:
            notes.append(f"{seq.file}: robot: the embedded profile {robot.name!r} was edited after compiling "
                         f"(hash {seq.robot_hash} recorded, {embedded_hash} now); it is used as edited")
            robot = replace(robot, digest=embedded_hash)  # no longer the profile file it was compiled from
        if explicit is None:
            return robot, notes, None
        given = profile_hash(explicit)
        if given == embedded_hash:
            return explicit, notes, None
        mismatch = (f"{_given(explicit, spec)}hash {given}) is not the robot {seq.file} was compiled for "
                    f"({robot.name}, hash {embedded_hash})")
        return explicit, notes, mismatch
    if explicit is not None:
        if seq.profile_hash and explicit.digest and seq.profile_hash != explicit.digest:
            mismatch = (f"{_given(explicit, spec)}file hash {explicit.digest}) is not the profile {seq.file} "
                        f"records ({seq.profile_name or '?'}, file hash {seq.profile_hash})")
            return explicit, notes, mismatch
        return explicit, notes, None
    if seq.axes is None:
        raise InputError("a CSV sequence does not record its robot: pass the profile it was compiled for with "
                         "--profile", Location(seq.file))
    return _named_builtin(seq, where), notes, None


def _given(profile: Profile, spec: str | None) -> str:
    """``--profile SPEC (NAME, `` or ``--profile NAME (`` as a message begins naming the explicit profile."""
    if spec and spec != profile.name:
        return f"--profile {spec} ({profile.name}, "
    return f"--profile {profile.name} ("


def _named_builtin(seq: SequenceFile, where: Location) -> Profile:
    """The built-in profile an old JSON sequence (no ``robot``) names, if its recorded hash matches."""
    from gaitc.files import builtin
    from gaitc.files.profile import load_profile

    old = "it does not embed its robot (the `robot` key)"
    if not seq.profile_name:
        raise InputError(f"{old} and names no profile: pass the profile it was compiled for with --profile", where)
    if seq.profile_name not in builtin.names("profiles"):
        raise InputError(f"{old}, and profile {seq.profile_name!r} it names is not a built-in profile: pass "
                         "that profile with --profile", where)
    profile = load_profile(seq.profile_name)
    if seq.profile_hash and seq.profile_hash != profile.digest:
        raise InputError(f"{old}, and it was compiled for profile {seq.profile_name!r} with file hash "
                         f"{seq.profile_hash}; the built-in {seq.profile_name} is {profile.digest} (another "
                         "version): pass the profile it was compiled for with --profile", where)
    return profile


def trajectory(seq: SequenceFile, profile: Profile) -> Trajectory:
    """``seq`` as a Trajectory for ``profile``: the same number of joints, bending in the same planes
    (CSV: the profile's planes, joint by joint in column order)."""
    where = Location(seq.file, key="joints")
    if len(seq.names) != len(profile.joints):
        raise InputError(f"the sequence has {len(seq.names)} joints and profile {profile.name!r} has "
                         f"{len(profile.joints)}; pass the profile it was compiled for with --profile", where)
    wanted = [j.name for j in profile.joints]
    if seq.axes is None:
        if list(seq.names) != wanted and sorted(seq.names) == sorted(wanted):
            raise InputError(f"the columns name profile {profile.name!r}'s joints in another order "
                             f"({', '.join(seq.names)}; the profile: {', '.join(wanted)}): put them in the "
                             "profile's order", Location(seq.file, 1, 1))
    else:
        for got, axis, want in zip(seq.names, seq.axes, profile.joints, strict=True):
            if axis != want.axis:
                raise InputError(f"joint {got} bends in {axis} but profile {profile.name!r} has {want.name} in "
                                 f"{want.axis}", where)
    # the profile's planes: a JSON's own were checked to be the same just above
    joints = tuple(JointInfo(n, want.axis) for n, want in zip(seq.names, profile.joints, strict=True))
    refuse_oversize(seq.time.size, profile, Location(seq.file, key="time"), "the sequence")
    provenance = Provenance(seq.gait, seq.gait_hash, profile.name, profile.digest, seq.source)
    return Trajectory(seq.time, seq.angles, joints, seq.rate, provenance, None, dict(seq.meta))


# -- reading -----------------------------------------------------------------------------------------


def _from_json(data: bytes, file: str, digest: str) -> SequenceFile:
    from gaitc.files.reader import Reader

    doc = parse_json(data, file)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        got = f", got {_kind(doc.get('format'))}" if isinstance(doc, dict) and "format" in doc else ""
        raise InputError(f"expected a JSON object with \"format\": \"{FORMAT}\"{got}", Location(file, key="format"))
    top = _top_mapping(doc, file)
    r = Reader(top, JSON_KEYS)
    for key in ("rate", "time", "joints", "angles"):
        if key not in doc:
            r.error(f"missing required key {key!r}", where=Location(file, key=key))
    gait = r.child("gait", _GAIT_KEYS)
    gait_name = (gait.string("name") if gait else None) or Path(file).stem
    gait_hash = (gait.string("hash") if gait else None) or digest
    source = (gait.string("source") if gait else None) or file
    counter = gait.string("counter_example") if gait else None
    prof = r.child("profile", _PROFILE_KEYS)
    profile_name = (prof.string("name") if prof else None) or ""
    profile_hash = (prof.string("hash") if prof else None) or ""
    robot_reader = r.child("robot", _ROBOT_KEYS)
    robot_hash = ""
    if robot_reader is not None:
        robot_hash = robot_reader.string("hash") or ""
        if "document" not in robot_reader.mapping:
            robot_reader.error("missing required key 'document' (the profile the sequence was compiled for)")
    if "check" in doc and not isinstance(doc["check"], dict):
        r.error(f"expected the check summary (a mapping), got {_kind(doc['check'])}", "check")
    env = read_environment(r)
    rate = r.number("rate", positive=True, maximum=MAX_RATE) if "rate" in doc else None
    r.raise_errors()
    robot = None
    if robot_reader is not None:
        from gaitc.files.profile import profile_from_document

        robot = profile_from_document(doc["robot"]["document"], file, "robot.document")
        robot = replace(robot, source=f"{file} (robot)", digest=profile_hash or robot_hash)
    names, axes = _joints(doc["joints"], file)
    time = _vector(doc["time"], file, "time", "a number of seconds")
    if time.size == 0:
        raise InputError("a sequence needs at least one sample", Location(file, key="time"))
    angles = _matrix(doc["angles"], file, "angles", time.size, len(names))
    assert rate is not None
    _check_time(time, rate, lambda i: Location(file, key=f"time[{i}]"))
    meta: dict = {"environment": env}
    if counter:
        meta["counter_example"] = counter
    return SequenceFile(file, digest, time, angles, names, axes, rate, gait_name, gait_hash, source,
                        profile_name, profile_hash, robot, robot_hash, meta)


def _top_mapping(doc: dict, file: str) -> Mapping:
    """The top level as a located Mapping: small values converted for the Reader, the sample
    arrays left as they are (they are checked by ``_vector``/``_matrix``)."""
    from gaitc.files.profile_io import document_mapping

    top = Mapping()
    top.location = Location(file)
    top.locations = {}
    for key, value in doc.items():
        top.locations[key] = Location(file, key=key)
        if key in ("time", "angles", "joints"):
            top[key] = value
        elif key == "robot" and isinstance(value, dict):  # its document is read by the profile loader
            robot = document_mapping({k: v for k, v in value.items() if k != "document"}, file, key)
            if "document" in value:
                robot["document"] = value["document"]
            top[key] = robot
        else:
            top[key] = document_mapping(value, file, key)
    return top


def _joints(raw: object, file: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    if not isinstance(raw, list) or not raw:
        raise InputError(f"expected a list of joints, head first, each {{\"name\": ..., \"axis\": \"pitch\"|\"yaw\"}}, "
                         f"got {_kind(raw)}", Location(file, key="joints"))
    names, axes = [], []
    for i, item in enumerate(raw):
        where = f"joints[{i}]"
        if not isinstance(item, dict):
            raise InputError(f"expected {{\"name\": ..., \"axis\": \"pitch\"|\"yaw\"}}, got {_kind(item)}",
                             Location(file, key=where))
        extra = sorted(set(item) - {"name", "axis"})
        if extra:
            raise InputError(f"unknown key {extra[0]!r}; a joint has only name and axis",
                             Location(file, key=f"{where}.{extra[0]}"))
        name, axis = item.get("name"), item.get("axis")
        if not isinstance(name, str) or not name:
            raise InputError(f"expected the joint's name, got {_kind(name)}", Location(file, key=f"{where}.name"))
        if axis not in ("pitch", "yaw"):
            raise InputError(f"expected \"pitch\" or \"yaw\", got {_kind(axis)}", Location(file, key=f"{where}.axis"))
        if name in names:
            raise InputError(f"joint name {name!r} is given twice", Location(file, key=f"{where}.name"))
        names.append(name)
        axes.append(axis)
    return tuple(names), tuple(axes)


_NUMBER_TYPES = {int, float}


def _vector(raw: object, file: str, key: str, what: str) -> np.ndarray:
    """A JSON list of numbers as a float array; the first bad item is named by its index."""
    if not isinstance(raw, list):
        raise InputError(f"expected a list of numbers, got {_kind(raw)}", Location(file, key=key))
    if not set(map(type, raw)) <= _NUMBER_TYPES:
        i, bad = next((i, x) for i, x in enumerate(raw) if type(x) not in _NUMBER_TYPES)
        raise InputError(f"expected {what}, got {_kind(bad)}", Location(file, key=f"{key}[{i}]"))
    out = np.array(raw, dtype=float)  # parse_json let through only finite numbers of at most 308 digits
    bad_at = np.flatnonzero(~np.isfinite(out))
    if bad_at.size:
        i = int(bad_at[0])
        raise InputError(f"expected a finite number, got {float(out[i])!r}", Location(file, key=f"{key}[{i}]"))
    return out


def _matrix(raw: object, file: str, key: str, rows: int, columns: int) -> np.ndarray:
    """A JSON list of ``rows`` lists of ``columns`` radians as a (rows, columns) float array."""
    shape = f"{rows} lists (one per sample of time) of {columns} radians (one per joint)"
    if not isinstance(raw, list):
        raise InputError(f"expected {shape}, got {_kind(raw)}", Location(file, key=key))
    if len(raw) != rows:
        raise InputError(f"expected {shape}, got {len(raw)} lists", Location(file, key=key))
    if set(map(type, raw)) != {list} or set(map(len, raw)) != {columns}:
        i, bad = next((i, x) for i, x in enumerate(raw) if not (type(x) is list and len(x) == columns))
        got = f"{len(bad)} values" if isinstance(bad, list) else _kind(bad)
        raise InputError(f"expected {columns} radians (one per joint), got {got}", Location(file, key=f"{key}[{i}]"))
    if not set(map(type, itertools.chain.from_iterable(raw))) <= _NUMBER_TYPES:
        i, j, bad = next((i, j, x) for i, row in enumerate(raw) for j, x in enumerate(row)
                         if type(x) not in _NUMBER_TYPES)
        raise InputError(f"expected a number of radians, got {_kind(bad)}", Location(file, key=f"{key}[{i}][{j}]"))
    out = np.array(raw, dtype=float).reshape(rows, columns)
    bad_at = np.argwhere(~np.isfinite(out))
    if bad_at.size:
        i, j = (int(v) for v in bad_at[0])
        raise InputError(f"expected a finite number of radians, got {float(out[i, j])!r}",
                         Location(file, key=f"{key}[{i}][{j}]"))
    return out


def _kind(value: object) -> str:
    """A value as a message shows it: JSON spelling for scalars, its kind for containers."""
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "null"
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    import json  # json and csv are imported where a sequence is read: a gait's check needs neither

    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _from_csv(data: bytes, file: str, digest: str) -> SequenceFile:
    import csv

    text = decode_text(data, file)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader, None)
        if header is None:
            raise InputError("the file is empty", Location(file))
        header = [h.strip() for h in header]
        if len(header) < 2 or header[0] != "time_s" or not all(h.endswith("_rad") and h != "_rad" for h in header[1:]):
            raise InputError("the header must be time_s,<joint>_rad,... (one column per joint, head first)",
                             Location(file, 1, 1))
        names = [h[: -len("_rad")] for h in header[1:]]
        twice = next((n for i, n in enumerate(names) if n in names[:i]), None)
        if twice is not None:
            raise InputError(f"joint {twice!r} has two columns", Location(file, 1, 1))
        values: list[list[float]] = []
        lines: list[int] = []
        line_no = reader.line_num
        for row in reader:
            start, line_no = line_no + 1, reader.line_num
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise InputError(f"expected {len(header)} values (time and {len(names)} joints), got {len(row)}",
                                 Location(file, start, 1))
            values.append(_csv_row(row, header, file, start))
            lines.append(start)
    except csv.Error as exc:
        raise InputError(f"not valid CSV: {exc}", Location(file, reader.line_num or 1, 1)) from None
    if len(values) < 2:
        raise InputError("a CSV sequence needs at least two samples (its rate is their spacing)",
                         Location(file, (lines[-1] if lines else 1) + 1, 1))
    table = np.asarray(values)
    time = table[:, 0]
    span = float(time[-1] - time[0])
    if not span > 0:
        raise InputError("time_s must increase from the first sample to the last", Location(file, lines[-1], 1))
    rate = float(f"{(time.size - 1) / span:.9g}")
    if rate > MAX_RATE:
        raise InputError(f"the samples are {1 / rate:g} s apart: a rate of {rate:g} Hz, more than "
                         f"{MAX_RATE:g} Hz", Location(file, lines[1], 1))
    _check_time(time, rate, lambda i: Location(file, lines[i], 1, "time_s"))
    return SequenceFile(file, digest, time, table[:, 1:], tuple(names), None, rate, Path(file).stem, digest, file,
                        "", "", None, "", {"environment": {}})


def _csv_row(row: list[str], header: list[str], file: str, line: int) -> list[float]:
    out = []
    column = 1
    for cell, name in zip(row, header, strict=True):
        try:
            value = float(cell)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or "_" in cell:
            what = "a number of seconds" if name == "time_s" else "a number of radians"
            shown = cell.strip() if len(cell) <= 40 else cell.strip()[:37] + "..."
            raise InputError(f"expected {what}, got {shown!r}", Location(file, line, column, name))
        out.append(value)
        column += len(cell) + 1
    return out


def _check_time(time: np.ndarray, rate: float, where) -> None:
    """Strictly increasing and evenly spaced at ``rate``; ``where(i)`` locates sample i."""
    if time.size < 2:
        return
    dt = np.diff(time)
    back = np.flatnonzero(dt <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise InputError(f"time must increase strictly: {time[i]!r} s follows {time[i - 1]!r} s", where(i))
    off = np.flatnonzero(np.abs(dt - 1.0 / rate) > 1e-6 + 1e-3 / rate)
    if off.size:
        i = int(off[0]) + 1
        raise InputError(f"samples must be evenly spaced at the rate ({rate:g} Hz, every {1 / rate:g} s); "
                         f"{time[i - 1]!r} s to {time[i]!r} s is not: resample the sequence", where(i))

"""Read a compiled sequence (JSON ``gaitc-trajectory/1`` or CSV ``time_s,<joint>_rad,...``) back
into a Trajectory, so that one edited by hand or made by another program can be checked or streamed."""

from __future__ import annotations

import csv
import hashlib
import io
import math
from pathlib import Path

import numpy as np

from gaitc.errors import InputError, Location
from gaitc.model import Profile
from gaitc.plan import refuse_oversize
from gaitc.source import decode_text, parse_json, read_bounded
from gaitc.trajectory import JointInfo, Provenance, Trajectory

MAX_BYTES = 256_000_000  # about 12 M values: more than the check can take on any profile (plan.MAX_CHECK_BYTES)


def is_sequence_file(spec: str) -> bool:
    return Path(spec).suffix.lower() in (".json", ".csv")


def load_sequence(path: str | Path, profile: Profile | None = None) -> Trajectory:
    """The trajectory stored in ``path``; joints are checked against ``profile`` when given."""
    path = Path(path)
    data = read_bounded(path, MAX_BYTES)
    digest = hashlib.sha256(data).hexdigest()[:12]
    if path.suffix.lower() == ".json":
        traj = _from_json(data, str(path), digest)
    else:
        traj = _from_csv(data, str(path), digest, profile)
    if profile is not None:
        _match_profile(traj, profile, str(path))
        refuse_oversize(traj.samples, profile, Location(str(path), key="time"), "the sequence")
    return traj


def _from_json(data: bytes, file: str, digest: str) -> Trajectory:
    doc = parse_json(data, file)
    if not isinstance(doc, dict) or doc.get("format") != "gaitc-trajectory/1":
        raise InputError("expected a JSON object with \"format\": \"gaitc-trajectory/1\"", Location(file, key="format"))
    for key in ("rate", "time", "joints", "angles"):
        if key not in doc:
            raise InputError(f"missing required key {key!r}", Location(file, key=key))
    joints = doc["joints"]
    if not isinstance(joints, list) or not all(
        isinstance(j, dict) and isinstance(j.get("name"), str) and j.get("axis") in ("pitch", "yaw") for j in joints
    ):
        raise InputError("each joint is {\"name\": ..., \"axis\": \"pitch\"|\"yaw\"}", Location(file, key="joints"))
    try:
        time = np.asarray(doc["time"], dtype=float)
        angles = np.asarray(doc["angles"], dtype=float)
    except (TypeError, ValueError):
        raise InputError("time and angles must be numbers (angles: T lists of J radians)",
                         Location(file, key="angles")) from None
    if angles.ndim != 2 or angles.shape != (time.shape[0], len(joints)):
        raise InputError(f"angles must be {time.shape[0]} lists of {len(joints)} radians, got shape "
                         f"{angles.shape}", Location(file, key="angles"))
    rate = doc["rate"]
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not rate > 0:
        raise InputError(f"rate must be a positive number of Hz, got {rate!r}", Location(file, key="rate"))
    gait = doc.get("gait") or {}
    prof = doc.get("profile") or {}
    provenance = Provenance(str(gait.get("name", Path(file).stem)), digest, str(prof.get("name", "")),
                            str(prof.get("hash", "")), file)
    meta = {"environment": doc.get("environment") or {}}
    return _build(time, angles, tuple(JointInfo(j["name"], j["axis"]) for j in joints), float(rate), provenance,
                  meta, file)


def _from_csv(data: bytes, file: str, digest: str, profile: Profile | None) -> Trajectory:
    text = decode_text(data, file)
    reader = csv.reader(io.StringIO(text))
    try:
        rows = list(reader)
    except csv.Error as exc:
        raise InputError(f"not valid CSV: {exc}", Location(file, reader.line_num, 1)) from None
    if not rows:
        raise InputError("the file is empty", Location(file))
    header = [h.strip() for h in rows[0]]
    if len(header) < 2 or header[0] != "time_s" or not all(h.endswith("_rad") for h in header[1:]):
        raise InputError("the header must be time_s,<joint>_rad,...", Location(file, 1, 1))
    names = [h[: -len("_rad")] for h in header[1:]]
    values = []
    for line_no, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise InputError(f"expected {len(header)} values, got {len(row)}", Location(file, line_no, 1))
        try:
            values.append([float(c) for c in row])
        except ValueError:
            bad = next(c for c in row if not _is_float(c))
            raise InputError(f"{bad.strip()!r} is not a number", Location(file, line_no, 1)) from None
    if len(values) < 1:
        raise InputError("no samples after the header", Location(file, 2, 1))
    table = np.asarray(values)
    time = table[:, 0]
    span = float(time[-1] - time[0]) if time.size > 1 else 0.0
    rate = float(f"{(time.size - 1) / span:.9g}") if span > 0 else 1.0
    axes = {j.name: j.axis for j in profile.joints} if profile else {}
    joints = tuple(JointInfo(n, axes.get(n, "pitch")) for n in names)
    provenance = Provenance(Path(file).stem, digest, profile.name if profile else "", profile.digest if profile else "",
                            file)
    return _build(time, table[:, 1:], joints, rate, provenance, {"environment": {}}, file)


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _build(time: np.ndarray, angles: np.ndarray, joints: tuple[JointInfo, ...], rate: float,
           provenance: Provenance, meta: dict, file: str) -> Trajectory:
    if not np.all(np.isfinite(time)) or not np.all(np.isfinite(angles)):
        raise InputError("time and angles must be finite numbers (no NaN or inf)", Location(file, key="angles"))
    if time.size > 1:
        dt = np.diff(time)
        if np.any(dt <= 0):
            raise InputError("time must increase strictly", Location(file, key="time"))
        if np.max(np.abs(dt - 1.0 / rate)) > 1e-6 + 1e-3 / rate:
            raise InputError(f"samples must be evenly spaced at the rate ({rate:g} Hz); resample the sequence",
                             Location(file, key="time"))
    if not math.isfinite(rate) or rate > 10_000:
        raise InputError(f"rate {rate:g} Hz is outside 0..10000 Hz", Location(file, key="rate"))
    return Trajectory(time, angles, joints, rate, provenance, None, meta)


def _match_profile(traj: Trajectory, profile: Profile, file: str) -> None:
    if len(traj.joints) != len(profile.joints):
        raise InputError(f"the sequence has {len(traj.joints)} joints and profile {profile.name!r} has "
                         f"{len(profile.joints)}; pass the profile it was compiled for with --profile",
                         Location(file, key="joints"))
    for got, want in zip(traj.joints, profile.joints, strict=True):
        if got.axis != want.axis:
            raise InputError(f"joint {got.name} bends in {got.axis} but profile {profile.name!r} has "
                             f"{want.name} in {want.axis}", Location(file, key="joints"))

"""The json and csv targets stream their text block by block, byte for byte what Python writes.

The oracle is the standard library and numpy themselves: ``json.dumps`` of the document with the
arrays as lists (floats by ``repr``) and ``np.savetxt(fmt="%.12g")``, the writers these targets
replaced. Checked on every built-in gait, on random and hostile floats (hypothesis), and across
block boundaries; the streamed write keeps write_atomic's guarantee (an error while producing the
text leaves the old file as it was, no temporary behind) and its memory does not grow with the
trajectory.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import struct
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitc.files import builtin
from gaitc.files.fileio import write_atomic
from gaitc.files.profile import load_profile
from gaitc.gait.compiler import compile_gait
from gaitc.targets import csv_file, json_file
from gaitc.targets._floats import rows_text
from tests.helpers import trajectory_of


def json_oracle(traj, profile) -> bytes:
    doc = json_file.document(traj, profile)
    doc["time"] = traj.time.tolist()
    doc["angles"] = traj.angles.tolist()
    return (json.dumps(doc, separators=(",", ":")) + "\n").encode()


def csv_oracle(traj) -> bytes:
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow(["time_s", *(f"{j.name}_rad" for j in traj.joints)])
    np.savetxt(out, np.column_stack([traj.time, traj.angles]), delimiter=",", fmt="%.12g")
    return out.getvalue().encode()


@pytest.mark.parametrize("gait", builtin.names("gaits"))
def test_builtin_gaits_byte_identical(gait: str) -> None:
    traj, profile = compile_gait(gait, rate=50.0 if gait != "flapping" else None)
    assert json_file.render(traj, profile) == json_oracle(traj, profile)
    assert csv_file.render(traj, profile) == csv_oracle(traj)


def _floats_from_bits(bits: list[int]) -> np.ndarray:
    return np.array([struct.unpack("<d", struct.pack("<Q", b))[0] for b in bits])


HOSTILE = [0.0, -0.0, 0.5, 1.0, 2.0, 1e16, 1e15, 9999999999999998.0, 1e-4, 1e-5, 0.0001, 0.1, 0.2, 0.3,
           123456789012345678.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 2.0**-30,
           99999999999.95, 999999999999.5, 0.000123456789012345, 1e22, 1e23, 9.999999999999999e22,
           math.nan, math.inf, -math.inf, 1.0000000000005, 123.4567890125, 0.30000000000000004]


def _reference(values: np.ndarray, style: str) -> bytes:
    if style == "repr":
        return b"".join(json.dumps(float(v)).encode() + b"\n" for v in values)
    out = io.StringIO()
    np.savetxt(out, values[:, None], fmt="%.12g")
    return out.getvalue().encode()


@pytest.mark.parametrize("style", ["repr", "g12"])
def test_hostile_floats(style: str) -> None:
    values = np.array(HOSTILE + [-v for v in HOSTILE])
    # every power of ten and its neighbours, every power of two
    tens = np.array([float(f"1e{k}") for k in range(-320, 309)])
    values = np.concatenate([values, tens, np.nextafter(tens, 0), np.nextafter(tens, np.inf),
                             np.ldexp(1.0, np.arange(-1074, 1024))])
    assert rows_text(values[:, None], style, b",", b"\n", b"\n") == _reference(values, style)


@pytest.mark.parametrize("style", ["repr", "g12"])
@settings(max_examples=60, deadline=None)
@given(bits=st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=200),
       scale=st.sampled_from([1.0, 1e-3, 1e3, 1e-12, 1e12]))
def test_random_floats(style: str, bits: list[int], scale: float) -> None:
    values = _floats_from_bits(bits)
    values = np.concatenate([values, np.where(np.isfinite(values), values, 0.0) % 7.0 * scale])
    assert rows_text(values[:, None], style, b",", b"\n", b"\n") == _reference(values, style)


@settings(max_examples=40, deadline=None)
@given(angles=st.lists(st.lists(st.floats(allow_nan=False, width=64), min_size=8, max_size=8), min_size=1,
                       max_size=40),
       rate=st.floats(0.5, 5000.0))
def test_random_trajectories(angles: list[list[float]], rate: float) -> None:
    profile = load_profile("chen2007-planar")
    traj = trajectory_of(profile, np.array(angles), rate)
    assert json_file.render(traj, profile) == json_oracle(traj, profile)
    assert csv_file.render(traj, profile) == csv_oracle(traj)


def test_blocks_join_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    """Blocks of one row, of a few rows, and a last block of one row: the same text."""
    profile = load_profile("chen2007-planar")
    rng = np.random.default_rng(7)
    traj = trajectory_of(profile, rng.normal(size=(37, 8)), 100.0)
    want_json, want_csv = json_oracle(traj, profile), csv_oracle(traj)
    for block in (1, 8, 9, 16, 40, 10_000):
        monkeypatch.setattr(json_file, "BLOCK_VALUES", block)
        monkeypatch.setattr(csv_file, "BLOCK_VALUES", block)
        assert json_file.render(traj, profile) == want_json
        assert csv_file.render(traj, profile) == want_csv
    assert len(list(json_file.stream(traj, profile))) > 10  # it does come in pieces


def test_stream_error_leaves_old_file(tmp_path) -> None:
    path = tmp_path / "out.json"
    path.write_bytes(b"old")

    def chunks():
        yield b"new part"
        raise RuntimeError("renderer failed")

    with pytest.raises(RuntimeError):
        write_atomic(path, chunks())
    assert path.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["out.json"]
    assert write_atomic(path, iter([b"a", b"bc"])) == 3
    assert path.read_bytes() == b"abc"


def _peak_streamed(samples: int, target) -> int:
    profile = load_profile("chen2007-planar")
    t = np.arange(samples)[:, None]
    traj = trajectory_of(profile, np.sin(0.01 * t + np.arange(8)), 100.0)
    sink = 0
    tracemalloc.start()
    try:
        for chunk in target.stream(traj, profile):
            sink += len(chunk)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("target", [json_file, csv_file])
def test_stream_memory_does_not_grow(target) -> None:
    """Streaming 4x the samples takes no more memory (the text of one block at a time)."""
    small, large = _peak_streamed(20_000, target), _peak_streamed(80_000, target)
    assert large < 1.3 * small + 2**20


@pytest.mark.parametrize("style", ["repr", "g12"])
@pytest.mark.parametrize("scientific", [1, 40, 4000])
def test_few_or_many_scientific_values(style: str, scientific: int) -> None:
    """A block's few scientific values (Python writes them) and many (an exponent in every row)."""
    rng = np.random.default_rng(scientific)
    values = rng.uniform(-3, 3, 8000)
    where = rng.choice(values.size, scientific, replace=False)
    values[where] = rng.uniform(-9.9, 9.9, scientific) * 10.0 ** rng.integers(-300, 300, scientific)
    assert rows_text(values[:, None], style, b",", b"\n", b"\n") == _reference(values, style)


@pytest.mark.parametrize("style", ["repr", "g12"])
@pytest.mark.parametrize("exponent", range(-6, 18))
def test_integer_parts_of_every_width(style: str, exponent: int) -> None:
    """Blocks whose widest value has 1..16 integer digits (the row's integer field follows it)."""
    rng = np.random.default_rng(exponent + 10)
    values = rng.uniform(-1, 1, 500) * 10.0 ** rng.integers(-6, exponent + 1, 500)
    values = np.concatenate([values, np.round(values), [10.0 ** exponent, -(10.0 ** exponent)]])
    assert rows_text(values[:, None], style, b",", b"\n", b"\n") == _reference(values, style)


def test_decimal_exponent_estimate_is_exact_to_the_floor() -> None:
    """floor(e * log10 2) as the formatter computes it, against integer arithmetic, for every
    binary exponent of a double (the formatter's power of ten is that or one more)."""
    e = np.arange(-1075, 1025)
    estimate = np.floor(e * 0.30102999566398120).astype(int)
    # floor(log10 2^e): 10^(L-1) < 2^m < 10^L for m > 0, with L the digits of 2^m
    exact = [len(str(2**k)) - 1 if k >= 0 else -len(str(2**-k)) for k in e.tolist()]
    assert estimate.tolist() == exact

"""Sequences: segments in order, joined with no jump in angle or angular velocity."""

import numpy as np
import pytest

from gaitc.gait.compiler import compile_gait
from tests.helpers import write


def _max_step_ratio(angles, start, end):
    """Largest per-sample change across a join relative to the largest inside the segments."""
    d = np.abs(np.diff(angles, axis=0))
    return d[start:end].max(), d.max()


def test_bar_crossing_blends_are_smooth():
    traj, _ = compile_gait("bar-crossing")
    segs = traj.meta["segments"]
    assert [s["kind"] for s in segs] == ["traveling-wave", "lateral-rolling", "traveling-wave"]
    rate = traj.rate
    velocity = np.diff(traj.angles, axis=0) * rate
    accel = np.diff(velocity, axis=0) * rate
    # continuity in angle: no sample-to-sample step larger than the fastest motion anywhere allows
    assert np.abs(np.diff(traj.angles, axis=0)).max() < 0.2
    # continuity in velocity: across each join the velocity changes by no more than a bounded accel
    for seg in segs[1:]:
        k = int(round(seg["start"] * rate))
        assert np.abs(velocity[k - 3:k + 3]).max() < 3.0
    assert np.abs(accel).max() < 50.0
    assert traj.s is None
    assert traj.duration == pytest.approx(10 + 12 + 10 + 2 * 1.5, abs=2 / rate)


def test_blend_matches_angle_and_velocity_at_both_ends(tmp_path):
    gait = write(tmp_path, "seq.yaml", """
        gait: seq
        profile: chen2007-spatial
        blend: 2 s
        rate: 100 Hz
        sequence:
          - kind: traveling-wave
            amplitude: 20deg
            waves: 1
            motion: {speed: 10 cm/s, duration: 3 s, ramp: 0 s}
          - kind: lateral-rolling
            amplitude: 10deg
            waves: 1
            phase: 90deg
            motion: {speed: 10 cm/s, duration: 3 s, ramp: 0 s}
        """)
    traj, _ = compile_gait(gait)
    a = traj.angles
    rate = traj.rate
    end_a = int(round(3 * rate))
    start_b = int(round(traj.meta["segments"][1]["start"] * rate))
    assert start_b - end_a == 200  # 2 s of blend
    v = np.diff(a, axis=0) * rate
    # constant-speed segments end while moving: the blend must carry that velocity on
    assert np.allclose(v[end_a], v[end_a - 1], atol=0.02)
    assert np.allclose(v[start_b - 1], v[start_b], atol=0.02)
    assert np.abs(np.diff(v, axis=0)).max() * rate < 20


def test_use_with_overrides_and_nesting_refused(tmp_path):
    gait = write(tmp_path, "seq.yaml", """
        gait: seq
        sequence:
          - use: flapping
            amplitude: 5deg
          - use: bar-crossing
        """)
    from gaitc.errors import InputError

    with pytest.raises(InputError, match="segments cannot nest"):
        compile_gait(gait)

"""Compiled angles against eqs. 33/34 evaluated independently, joint by joint, sample by sample."""

import math

import numpy as np
import pytest

from gaitc.gait.compiler import compile_gait
from tests.helpers import profile_yaml, write


def expected_angle(alpha, k, n, length, s, i, shift, traveling):
    """Eq. 33 (traveling) / eq. 34 (rolling) for one joint, written out with math only."""
    spatial = 2 * k * math.pi * i / n if traveling else 0.0
    return -2 * alpha * math.sin(k * math.pi / n) * math.sin(2 * k * math.pi * s / length + spatial + shift)


def eq31_s(t, v, ramp, duration, sign):
    a = v / ramp if ramp else 0.0
    if ramp == 0:
        s = v * t
    elif t < ramp:
        s = 0.5 * a * t * t
    elif t <= duration - ramp:
        s = 0.5 * a * ramp * ramp + v * (t - ramp)
    else:
        s = v * (duration - ramp) - 0.5 * a * (duration - t) ** 2
    return sign * s


AXES = {
    "pitch-yaw-8": ["pitch", "yaw"] * 4,
    "yaw-pitch-6": ["yaw", "pitch"] * 3,
    "planar-15": ["pitch"] * 15,
    "wheels-5": ["yaw"] * 5,
    "mixed-7": ["pitch", "pitch", "yaw", "pitch", "yaw", "yaw", "pitch"],
}

CASES = [
    # body, kind, amplitude, waves, phase (deg), direction, traveling
    ("pitch-yaw-8", "traveling-wave", 0.5, 1.0, None, "forward", True),
    ("planar-15", "traveling-wave", math.pi / 6, 2.0, None, "backward", True),
    ("wheels-5", "serpentine", 0.7, 0.8, None, "forward", True),
    ("yaw-pitch-6", "sidewinding", 0.4, 1.0, 90, "forward", True),
    ("mixed-7", "sidewinding", 0.3, 1.5, -45, "backward", True),
    ("pitch-yaw-8", "lateral-rolling", math.pi / 18, 1.0, 90, "forward", False),
    ("yaw-pitch-6", "lateral-rolling", math.pi / 6, 0.5, -90, "backward", False),
]


@pytest.mark.parametrize(("body", "kind", "alpha", "k", "phase", "direction", "traveling"), CASES)
def test_angles_follow_the_equations(tmp_path, body, kind, alpha, k, phase, direction, traveling):
    axes = AXES[body]
    prof = write(tmp_path, "p.yaml", profile_yaml(axes, link_length="5 cm"))
    phase_line = f"phase: {phase}deg\n" if phase is not None else ""
    gait = write(tmp_path, "g.yaml", f"""
        gait: t
        kind: {kind}
        amplitude: {alpha}
        waves: {k}
        {phase_line.strip()}
        direction: {direction}
        motion: {{speed: 3 cm/s, duration: 4 s, ramp: 0.5 s}}
        rate: 25 Hz
        """)
    traj, _ = compile_gait(gait, prof)
    length = 0.05 * (len(axes) + 1)
    single = len(set(axes)) == 1
    sign = 1 if direction == "forward" else -1
    shift_yaw = math.radians(phase) if phase is not None else 0.0
    for row, t in enumerate(traj.time):
        s = eq31_s(t, 0.03, 0.5, 4.0, sign)
        counters = {"pitch": 0, "yaw": 0}
        for j, axis in enumerate(axes):
            counters[axis] += 1
            plane_driven = kind in ("sidewinding", "lateral-rolling") or (
                (kind == "traveling-wave") == (axis == "pitch"))
            n = len(axes) + 1 if single else sum(1 for a in axes if a == axis)
            want = expected_angle(alpha, k, n, length, s, counters[axis],
                                  shift_yaw if axis == "yaw" else 0.0, traveling) if plane_driven else 0.0
            assert traj.angles[row, j] == pytest.approx(want, abs=1e-12), (row, j)
    assert traj.rate == 25.0 and traj.samples == 101


def test_offset_and_explicit_n_and_frequency(tmp_path):
    prof = write(tmp_path, "p.yaml", profile_yaml(["pitch", "yaw"] * 2))
    gait = write(tmp_path, "g.yaml", """
        gait: t
        kind: traveling-wave
        amplitude: 30deg
        waves: 1
        n: {pitch: 3, yaw: 2}
        offset: {pitch: 0deg, yaw: 10deg}
        motion: {frequency: 0.5 Hz, duration: 2 s, ramp: 0 s}
        rate: 10 Hz
        """)
    traj, _ = compile_gait(gait, prof)
    length = 0.35
    v = 0.5 * length / 1  # ds/dt = f L / K
    for row, t in enumerate(traj.time):
        for plane_index, j in enumerate((0, 2), start=1):
            want = expected_angle(math.radians(30), 1, 3, length, v * t, plane_index, 0.0, True)
            assert traj.angles[row, j] == pytest.approx(want, abs=1e-12)
        assert traj.angles[row, 1] == pytest.approx(math.radians(10))
        assert traj.angles[row, 3] == pytest.approx(math.radians(10))


def test_presets_fill_in_the_chapter_values():
    traj, _ = compile_gait("curved-rolling")
    # 2 (pi/3) sin(pi/4) = 84.9 deg at every joint (section 4.2)
    assert np.degrees(np.abs(traj.angles).max()) == pytest.approx(84.85, abs=0.05)
    traj, _ = compile_gait("flapping")
    assert np.abs(traj.angles).max() == pytest.approx(2 * math.pi / 18 * math.sin(math.pi / 4), rel=1e-3)


def test_every_builtin_gait_compiles_on_its_profile():
    from gaitc.files import builtin

    for name in builtin.names("gaits"):
        traj, profile = compile_gait(name)
        assert traj.angles.shape == (traj.samples, len(profile.joints))
        assert np.all(np.isfinite(traj.angles))

"""Forward kinematics against hand-computed poses and closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from gaitc.dynamics.kinematics import link_frames
from gaitc.errors import InputError
from tests._dynamics_support import make_profile


def test_straight_body_lies_along_minus_x():
    prof = make_profile(["pitch", "yaw", "pitch"], length=[0.14, 0.07, 0.07, 0.07])
    f = link_frames(prof, np.zeros((5, 3)))
    assert f.R.shape == (5, 4, 3, 3) and f.p.shape == (5, 5, 3) and f.com.shape == (5, 4, 3)
    assert np.allclose(f.R, np.eye(3))
    assert np.allclose(f.p[:, :, 0], [0, -0.14, -0.21, -0.28, -0.35])
    assert np.allclose(f.p[:, :, 1:], 0)
    assert np.allclose(f.com[0, :, 0], [-0.07, -0.175, -0.245, -0.315])
    # uniform-ish masses: CoG by hand
    assert np.allclose(f.cog[0], [(-0.07 - 0.175 - 0.245 - 0.315) / 4, 0, 0])


def test_single_pitch_90_lifts_the_tail():
    prof = make_profile(["pitch"], length=[0.2, 0.1])
    f = link_frames(prof, [np.pi / 2])
    assert np.allclose(f.R[0, 1][:, 0], [0, 0, -1])  # tail link's x points down (toward its head end)
    assert np.allclose(f.p[0, 2], [-0.2, 0, 0.1])  # tail tip straight above joint 0
    assert np.allclose(f.com[0, 1], [-0.2, 0, 0.05])
    assert np.allclose(f.joint_axes[0, 0], [0, 1, 0])


def test_single_yaw_90_swings_the_tail_right():
    prof = make_profile(["yaw"], length=[0.2, 0.1])
    f = link_frames(prof, [np.pi / 2])
    assert np.allclose(f.p[0, 2], [-0.2, -0.1, 0])  # right = -y
    assert np.allclose(f.R[0, 1][:, 2], [0, 0, 1])
    assert np.allclose(f.joint_axes[0, 0], [0, 0, 1])


def test_pitch_then_yaw_uses_the_rotated_axis():
    # pitch +90 at joint 0 makes link 1 point up; its yaw axis (z) is then the old +x
    prof = make_profile(["pitch", "yaw"], length=[0.1, 0.1, 0.1])
    f = link_frames(prof, [np.pi / 2, np.pi / 2])
    assert np.allclose(f.joint_axes[0, 1], [1, 0, 0])
    # link 2's x: Rot_y(90) Rot_z(90) e_x = Rot_y(90) e_y = e_y
    assert np.allclose(f.R[0, 2][:, 0], [0, 1, 0])
    assert np.allclose(f.p[0, 3], [-0.1, -0.1, 0.1])


def test_closed_polygon_and_arc_chord():
    n = 6  # six links bent by five 60 deg yaw joints are the six sides of a hexagon
    prof = make_profile(["yaw"] * (n - 1), length=0.1)
    f = link_frames(prof, np.full((1, n - 1), 2 * np.pi / n))
    assert np.allclose(f.p[0, -1], f.p[0, 0], atol=1e-12)  # closed: the tail tip meets the head tip
    centre = f.p[0, :-1].mean(axis=0)  # vertices all 0.1 m (the side of a regular hexagon) from the centre
    assert np.allclose(np.linalg.norm(f.p[0, :-1] - centre, axis=1), 0.1)
    # arc: m links, equal pitch bends q: chord = l sin(m q / 2) / sin(q / 2)
    m, q = 10, 0.2
    prof = make_profile(["pitch"] * (m - 1), length=0.1)
    qs = np.linspace(0, 0.3, 4)[:, None] * np.ones((1, m - 1)) + q
    f = link_frames(prof, qs)
    expect = 0.1 * np.sin(m * qs[:, 0] / 2) / np.sin(qs[:, 0] / 2)
    assert np.allclose(np.linalg.norm(f.p[:, -1] - f.p[:, 0], axis=1), expect)
    assert np.allclose(f.p[:, :, 1], 0)


def test_planar_closed_form_of_absolute_angles():
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, size=(7, 4))
    prof = make_profile(["pitch"] * 4, length=[0.1, 0.2, 0.15, 0.05, 0.12])
    f = link_frames(prof, q)
    phi = np.concatenate([np.zeros((7, 1)), np.cumsum(q, axis=1)], axis=1)  # link k's pitch, rad
    ls = np.array([0.1, 0.2, 0.15, 0.05, 0.12])
    x_tail = -np.sum(ls * np.cos(phi), axis=1)
    z_tail = np.sum(ls * np.sin(phi), axis=1)
    assert np.allclose(f.p[:, -1, 0], x_tail) and np.allclose(f.p[:, -1, 2], z_tail)


def test_rotations_orthonormal_and_world_placement():
    rng = np.random.default_rng(2)
    prof = make_profile(["pitch", "yaw"] * 4)
    q = rng.uniform(-1.5, 1.5, size=(20, 8))
    f = link_frames(prof, q)
    RtR = np.einsum("tkji,tkjl->tkil", f.R, f.R)
    assert np.allclose(RtR, np.eye(3)) and np.allclose(np.linalg.det(f.R), 1)
    assert np.allclose(np.linalg.norm(np.diff(f.p, axis=1), axis=2), 0.1)
    c, s = np.cos(0.3), np.sin(0.3)
    Rw = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    w = f.in_world(Rw, [1.0, 2.0, 0.5])
    assert np.allclose(w.p, f.p @ Rw.T + [1.0, 2.0, 0.5])
    assert np.allclose(w.R, np.einsum("ij,tkjl->tkil", Rw, f.R))
    assert np.allclose(w.cog, f.cog @ Rw.T + [1.0, 2.0, 0.5])


def test_box_corners_of_a_straight_link():
    prof = make_profile([], length=[0.1], size=(0.1, 0.04, 0.06))
    f = link_frames(prof, np.zeros((1, 0)))
    corners = f.box_corners()[0, 0]
    assert corners.shape == (8, 3)
    assert np.allclose(corners.min(axis=0), [-0.1, -0.02, -0.03])
    assert np.allclose(corners.max(axis=0), [0.0, 0.02, 0.03])
    assert np.allclose(corners[7], [0.0, 0.02, 0.03]) and np.allclose(corners[0], [-0.1, -0.02, -0.03])


def test_shape_errors_are_input_errors():
    prof = make_profile(["pitch", "pitch"])
    with pytest.raises(InputError, match="needs"):
        link_frames(prof, np.zeros((3, 5)))

"""Forward kinematics of the chain, for every time step at once.

Conventions (other stages rely on them):

* The **body frame** is the head link's frame; ``Frames`` from :func:`link_frames` are in it.
* Every link frame has x pointing toward the head (the direction of head-first travel), y to the
  robot's left, z up when the body lies straight and flat.
* Link k (0 = head) spans from point ``p[k]`` (its head-side end) to
  ``p[k+1] = p[k] - length_k * R[k][:, 0]``. ``p[0]`` is the free head tip, ``p[N]`` the free tail
  tip, and ``p[k]`` for 1 <= k <= N-1 is joint k-1. The head tip is the body-frame origin.
* Joint j connects link j and link j+1: ``R[j+1] = R[j] @ Rot(axis_j, q_j)``; the pitch axis is
  the link's y axis, the yaw axis its z axis, right-hand rule. So a positive pitch angle lifts
  the tail side (its links point up and back), a positive yaw angle swings the tail side to the
  robot's right (seen from above, the tail side turns counter-clockwise about z).
* A link's centre of mass is at its midpoint; its box (``Link.size`` = along, across, height) is
  centred there and aligned with its frame.

World placement: :meth:`Frames.in_world` applies a rigid placement (rotation and origin per time
step, e.g. from ``gaitc.dynamics.contact.rest_on_floor``) to every link; the result is a
``Frames`` in world coordinates with the same meaning of every field.
"""

from __future__ import annotations

import numpy as np

from gaitc._record import record
from gaitc.errors import InputError
from gaitc.types import Profile

#: index of the rotation axis in a link frame, per joint axis name
AXIS_INDEX = {"pitch": 1, "yaw": 2}


@record(eq=False, repr=False)  # arrays: compared by identity, unprinted (import cost)
class Frames:
    """Poses of every link over time.

    R:       (T, N, 3, 3) link orientations; column c of ``R[t, k]`` is link k's axis c
             (x toward the head, y left, z up when flat) in the reference frame
    p:       (T, N+1, 3) m, chain points: head tip, joints 0..N-2, tail tip
    com:     (T, N, 3) m, link centres of mass (midpoints)
    lengths: (N,) m, link lengths
    masses:  (N,) kg, link masses
    sizes:   (N, 3) m, link boxes (along, across, height)
    axes:    (J,) index 1 (pitch, link y) or 2 (yaw, link z) of each joint's axis in link j's frame
    pitch:   (T, N) rad or None: when every link turns about the reference y axis only (a body bent
             in its vertical plane), each link's angle about it: ``R[t, k] = Rot_y(pitch[t, k])``
             (positive lifts the link's tail end); None for a spatial body
    """

    R: np.ndarray
    p: np.ndarray
    com: np.ndarray
    lengths: np.ndarray
    masses: np.ndarray
    sizes: np.ndarray
    axes: np.ndarray
    pitch: np.ndarray | None = None

    @property
    def samples(self) -> int:
        return int(self.R.shape[0])

    @property
    def links(self) -> int:
        return int(self.R.shape[1])

    @property
    def cog(self) -> np.ndarray:
        """(T, 3) m, centre of gravity of the whole body (mass-weighted link centres)."""
        w = self.masses / self.masses.sum()
        return w @ self.com

    @property
    def joint_axes(self) -> np.ndarray:
        """(T, J, 3) unit vectors: each joint's rotation axis (link j's y or z axis)."""
        J = self.links - 1
        pick = np.broadcast_to(self.axes[None, :, None, None], (self.samples, J, 3, 1))
        return np.take_along_axis(self.R[:, :J], pick, axis=3)[..., 0]

    @property
    def joints(self) -> np.ndarray:
        """(T, J, 3) m, joint positions (``p[:, 1:-1]``)."""
        return self.p[:, 1:-1]

    def box_corners(self) -> np.ndarray:
        """(T, N, 8, 3) m, the corners of every link's box.

        Corner order: index bits (b_x, b_y, b_z) of ``4 b_x + 2 b_y + b_z``; bit 1 means the
        positive half-size along that link axis (x toward the head, y left, z up).
        """
        signs = np.array([[(c >> 2) & 1, (c >> 1) & 1, c & 1] for c in range(8)], dtype=float) * 2 - 1
        half = 0.5 * self.sizes  # (N, 3)
        local = signs[None, :, :] * half[:, None, :]  # (N, 8, 3)
        return self.com[:, :, None, :] + sum(self.R[:, :, None, :, j] * local[None, :, :, None, j] for j in range(3))

    def in_world(self, rotation: np.ndarray, origin: np.ndarray) -> Frames:
        """The same poses placed in the world: ``x_world = rotation @ x_body + origin``.

        rotation: (T, 3, 3) or (3, 3), the body frame's orientation in the world
        origin:   (T, 3) or (3,) m, where the body-frame origin (the head tip) is in the world
        """
        T = self.samples
        Rw = np.broadcast_to(np.asarray(rotation, dtype=float), (T, 3, 3))
        ow = np.broadcast_to(np.asarray(origin, dtype=float), (T, 3))
        R = Rw[:, None] @ self.R
        Rt = np.swapaxes(Rw, 1, 2)
        p = self.p @ Rt + ow[:, None, :]
        com = self.com @ Rt + ow[:, None, :]
        return Frames(R, p, com, self.lengths, self.masses, self.sizes, self.axes)


def pitch_frames(theta: np.ndarray, lengths: np.ndarray, masses: np.ndarray, sizes: np.ndarray, axes: np.ndarray,
                 origin: np.ndarray | None = None) -> Frames:
    """Frames of a body bent in its vertical (x-z) plane from each link's pitch angle.

    theta:  (T, N) rad, link k's rotation about y: ``R[t, k] = Rot_y(theta[t, k])``, its x axis
            ``(cos, 0, -sin)`` (positive lifts the tail end)
    origin: (T, 2) m, the head tip's (x, z); None: at the origin
    """
    T, N = theta.shape
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros((T, N, 3, 3))
    R[..., 0, 0] = c
    R[..., 0, 2] = s
    R[..., 1, 1] = 1.0
    R[..., 2, 0] = -s
    R[..., 2, 2] = c
    p = np.zeros((T, N + 1, 3))
    np.cumsum(-lengths * c, axis=1, out=p[:, 1:, 0])
    np.cumsum(lengths * s, axis=1, out=p[:, 1:, 2])
    if origin is not None:
        p[:, :, 0] += origin[:, 0, None]
        p[:, :, 2] += origin[:, 1, None]
    com = 0.5 * (p[:, :-1] + p[:, 1:])
    return Frames(R, p, com, lengths, masses, sizes, axes, theta)


def joint_axis_indices(profile: Profile) -> np.ndarray:
    """(J,) int: 1 for a pitch joint (link y axis), 2 for a yaw joint (link z axis)."""
    try:
        return np.array([AXIS_INDEX[j.axis] for j in profile.joints], dtype=int)
    except KeyError as exc:
        raise InputError(f"profile {profile.name}: joint axis {exc.args[0]!r} is not pitch or yaw") from None


def link_frames(profile: Profile, angles: np.ndarray, planar: bool | None = None) -> Frames:
    """Forward kinematics in the body (head link) frame, vectorised over time.

    profile: the robot; N = len(profile.links) links, J = N - 1 joints head first
    angles:  (T, J) rad joint angles, or (J,) for a single pose (then T = 1)
    planar:  None: in the plane (``Frames.pitch``) when no yaw joint moves; False: in space
             whatever the angles (a part of a trajectory computed as the whole one is)
    returns: Frames with R (T, N, 3, 3), p (T, N+1, 3) m, com (T, N, 3) m in the head frame
    """
    q = np.asarray(angles, dtype=float)
    if q.ndim == 1:
        q = q[None, :]
    N = len(profile.links)
    J = N - 1
    if len(profile.joints) != J:
        raise InputError(f"profile {profile.name}: {N} links need {J} joints, it has {len(profile.joints)}")
    if q.ndim != 2 or q.shape[1] != J:
        raise InputError(f"angles have shape {q.shape}; profile {profile.name} needs (samples, {J})")
    axes = joint_axis_indices(profile)
    T = q.shape[0]
    lengths = np.array([link.length for link in profile.links], dtype=float)
    masses = np.array([link.mass for link in profile.links], dtype=float)
    sizes = np.array([link.size for link in profile.links], dtype=float).reshape(N, 3)
    yaw = axes == 2
    if planar is not False and (not yaw.any() or not np.any(q[:, yaw])):
        # every link turns about the head's y axis: R = Rot_y(sum of the pitch angles before it)
        theta = np.zeros((T, N))
        np.cumsum(np.where(yaw[None, :], 0.0, q), axis=1, out=theta[:, 1:])
        return pitch_frames(theta, lengths, masses, sizes, axes)
    # the axes of every link as contiguous (T, 3) arrays, link by link; stacked once at the end
    ex, ey, ez = np.zeros((T, 3)), np.zeros((T, 3)), np.zeros((T, 3))
    ex[:, 0], ey[:, 1], ez[:, 2] = 1.0, 1.0, 1.0
    cols = np.empty((N, 3, T, 3))
    cols[0] = ex, ey, ez
    c, s = np.cos(q).T[:, :, None].copy(), np.sin(q).T[:, :, None].copy()  # (J, T, 1)
    for j in range(J):
        x, y, z = cols[j]
        cj, sj = c[j], s[j]
        if axes[j] == 1:  # pitch: Rot_y(q) -> x' = c x - s z, z' = s x + c z
            cols[j + 1, 0] = cj * x - sj * z
            cols[j + 1, 1] = y
            cols[j + 1, 2] = sj * x + cj * z
        else:  # yaw: Rot_z(q) -> x' = c x + s y, y' = -s x + c y
            cols[j + 1, 0] = cj * x + sj * y
            cols[j + 1, 1] = -sj * x + cj * y
            cols[j + 1, 2] = z
    R = np.ascontiguousarray(cols.transpose(2, 0, 3, 1))  # (T, N, 3 rows, 3 columns)
    steps = -lengths[None, :, None] * R[:, :, :, 0]  # (T, N, 3): p[k+1] - p[k]
    p = np.zeros((T, N + 1, 3))
    np.cumsum(steps, axis=1, out=p[:, 1:])
    com = p[:, :-1] + 0.5 * steps
    return Frames(R, p, com, lengths, masses, sizes, axes)

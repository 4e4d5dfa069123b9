# Target `ros2-trajectory`: a trajectory_msgs/msg/JointTrajectory message as YAML (flow style).
#
#   message  := {header: {stamp: {sec: 0, nanosec: 0}, frame_id: ''}, joint_names: [name, ...],
#                points: [point, ...]}
#   point    := {positions: [rad, ...], velocities: [rad/s, ...], accelerations: [], effort: [],
#                time_from_start: {sec: int, nanosec: 0..999999999}}
#   name     := the profile's joint names, head first (JSON-quoted: a valid YAML double-quoted scalar)
#   rad      := joint angle before calibration (what a ROS joint controller takes), always with a '.'
#               so that every YAML loader reads it as a float
#   rad/s    := d/dt of the joint angles (gaitc.dynamics.newton_euler.derivative: central differences,
#               second-order one-sided at the ends; zeros for a single sample)
#   time_from_start := time - time[0], in whole nanoseconds (nearest), split into sec and nanosec
#   A zero header stamp means "start on receipt" to joint_trajectory_controller. Flow style on one
#   line per point, so the file works both as `ros2 topic pub` values and inside a send_goal
#   `{trajectory: ...}` (docs/targets.md). Angles outside a servo's range are refused (exit 1).
"""ROS 2 target: the compiled sequence for joint_trajectory_controller (topic or FollowJointTrajectory)."""

from __future__ import annotations

import json

import numpy as np

from gaitc.types import Profile, Target, Trajectory

NS_PER_S = 10**9


def yaml_float(x: float) -> str:
    """A finite float as a YAML 1.1 float literal that reads back to the same value.

    Python's repr is exact, but YAML 1.1 (PyYAML, which ROS 2's command line uses) reads ``1e-05``
    as a string: a mantissa without a dot gets ``.0``."""
    r = repr(float(x))
    if "e" in r and "." not in r.split("e")[0]:
        mantissa, exponent = r.split("e")
        r = f"{mantissa}.0e{exponent}"
    return r


def durations(time: np.ndarray) -> list[tuple[int, int]]:
    """(sec, nanosec) of ``time - time[0]`` per sample, nanoseconds rounded to nearest."""
    rel = np.asarray(time, dtype=float) - float(time[0])
    return [divmod(int(round(float(t) * NS_PER_S)), NS_PER_S) for t in rel]


def velocities(traj: Trajectory) -> np.ndarray:
    """(T, J) rad/s: the project's time derivative of the joint angles."""
    from gaitc.dynamics.newton_euler import derivative

    return derivative(np.asarray(traj.angles, dtype=float), traj.dt)


def _floats(row: np.ndarray) -> str:
    return "[" + ", ".join(yaml_float(v) for v in row) + "]"


def render(traj: Trajectory, profile: Profile) -> bytes:
    """The whole trajectory as one JointTrajectory message in YAML."""
    from gaitc.targets.calibration import check_range

    if len(profile.joints) != len(traj.joints):
        raise ValueError(f"trajectory has {len(traj.joints)} joints, profile {len(profile.joints)}")
    check_range(traj.angles, profile, traj.time)
    vel = velocities(traj)
    names = ", ".join(json.dumps(j.name) for j in profile.joints)
    lines = ["{header: {stamp: {sec: 0, nanosec: 0}, frame_id: ''},",
             f" joint_names: [{names}],", " points: ["]
    for k, (sec, nsec) in enumerate(durations(traj.time)):
        sep = "," if k + 1 < traj.samples else ""
        lines.append(f"  {{positions: {_floats(traj.angles[k])}, velocities: {_floats(vel[k])}, "
                     f"accelerations: [], effort: [], time_from_start: {{sec: {sec}, nanosec: {nsec}}}}}{sep}")
    lines.append(" ]}")
    return ("\n".join(lines) + "\n").encode()


TARGET = Target(name="ros2-trajectory", kind="file", suffix=".yaml", unit="rad",
                description="ROS 2 trajectory_msgs/msg/JointTrajectory as YAML (joint angles, "
                            "velocities)", render=render)

"""A URDF model of a profile: the chain gaitc checks, for RViz, robot_state_publisher and ros2_control.

Same kinematics as the MJCF export (``gaitc.sim.mjcf``, conventions of ``gaitc.dynamics.kinematics``): link
``k`` (head first) has its frame at its head end, x toward the head, y left, z up when flat; joint
``j`` is a revolute joint whose origin is ``(-length of link j, 0, 0)`` in link ``j``'s frame, turning
about y (pitch) or z (yaw). Each link has one box (the profile's ``size``, full edge lengths, as
visual and collision) and its mass and principal inertia, all at the link midpoint
``(-length / 2, 0, 0)``. Joint limits: the servo range through the calibration (joint angles, the
same as MJCF's hinge ranges), ``velocity`` = ``servo.max_speed``, ``effort`` = ``servo.stall_torque``.

Names are the profile's, unchanged (a ros2-trajectory file's ``joint_names`` match the joints);
an unnamed link is ``link<k>``. Numbers are written with 17 significant digits (exact doubles).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from gaitc.errors import InputError
from gaitc.types import Profile


def _num(x: float) -> str:
    return repr(float(x))


def _vec(values) -> str:
    return " ".join(_num(v) for v in values)


AXES = {"pitch": (0.0, 1.0, 0.0), "yaw": (0.0, 0.0, 1.0)}


def _unique(names: list[str], what: str) -> None:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise InputError(f"URDF needs unique {what} names: {name!r} appears twice in the profile")
        seen.add(name)


def build_urdf(profile: Profile) -> str:
    """The URDF XML text of ``profile``'s chain (no floor: URDF describes only the robot)."""
    from gaitc.sim.mjcf import joint_ranges

    link_names = [link.name or f"link{k}" for k, link in enumerate(profile.links)]
    joint_names = [joint.name for joint in profile.joints]
    _unique(link_names, "link")
    _unique(joint_names, "joint")
    if len(profile.links) != len(profile.joints) + 1:
        raise InputError(f"a chain of {len(profile.joints)} joints needs {len(profile.joints) + 1} links, "
                         f"the profile has {len(profile.links)}")
    ranges = joint_ranges(profile)
    root = ET.Element("robot", name=profile.name or "robot")
    root.append(ET.Comment(
        # the name stays in the escaped attribute above: in a comment a '--' in it could end the comment
        f" gaitc export-urdf: profile hash {profile.digest or 'none'}; link frames: x toward "
        "the head, y left, z up when flat; joint j at the tail end of link j; limits are joint angles "
        "(servo range through the calibration) "))
    for k, link in enumerate(profile.links):
        el = ET.SubElement(root, "link", name=link_names[k])
        centre = _vec((-link.length / 2, 0.0, 0.0))
        inertial = ET.SubElement(el, "inertial")
        ET.SubElement(inertial, "origin", xyz=centre, rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=_num(link.mass))
        ixx, iyy, izz = link.inertia
        ET.SubElement(inertial, "inertia", ixx=_num(ixx), ixy="0", ixz="0", iyy=_num(iyy), iyz="0", izz=_num(izz))
        for part in ("visual", "collision"):
            p = ET.SubElement(el, part)
            ET.SubElement(p, "origin", xyz=centre, rpy="0 0 0")
            ET.SubElement(ET.SubElement(p, "geometry"), "box", size=_vec(link.size))
    for j, joint in enumerate(profile.joints):
        el = ET.SubElement(root, "joint", name=joint_names[j], type="revolute")
        ET.SubElement(el, "parent", link=link_names[j])
        ET.SubElement(el, "child", link=link_names[j + 1])
        ET.SubElement(el, "origin", xyz=_vec((-profile.links[j].length, 0.0, 0.0)), rpy="0 0 0")
        ET.SubElement(el, "axis", xyz=_vec(AXES[joint.axis]))
        ET.SubElement(el, "limit", lower=_num(ranges[j, 0]), upper=_num(ranges[j, 1]),
                      effort=_num(joint.servo.stall_torque), velocity=_num(joint.servo.max_speed))
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"

"""export-urdf: the URDF parsed back (xml.etree) describes the profile, agrees with the MJCF export
where both give the same quantity, and its joint chain reproduces gaitc's forward kinematics."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from gaitc.dynamics.kinematics import link_frames
from gaitc.files.profile import load_profile
from gaitc.sim.mjcf import SimSettings, build_mjcf
from gaitc.sim.urdf import build_urdf
from gaitc.targets.calibration import joint_range
from tests.helpers import run_cli
from tests.test_targets_roundtrip import PROFILES

BUILTINS = ["chen2007-spatial", "chen2007-planar", "chen2007-sim16", "dynamixel-x-snake"]


def floats(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.split()])


def parse(profile) -> ET.Element:
    root = ET.fromstring(build_urdf(profile))
    assert root.tag == "robot"
    return root


@pytest.mark.parametrize("name", BUILTINS)
def test_links_and_joints_are_the_profiles(name):
    p = load_profile(name)
    root = parse(p)
    links = root.findall("link")
    assert [el.get("name") for el in links] == [link.name for link in p.links]
    for el, link in zip(links, p.links, strict=True):
        inertial = el.find("inertial")
        assert float(inertial.find("mass").get("value")) == link.mass
        i = inertial.find("inertia")
        assert [float(i.get(k)) for k in ("ixx", "iyy", "izz")] == list(link.inertia)
        assert [float(i.get(k)) for k in ("ixy", "ixz", "iyz")] == [0.0, 0.0, 0.0]
        for part in ("inertial", "visual", "collision"):
            assert np.array_equal(floats(el.find(part).find("origin").get("xyz")), [-link.length / 2, 0, 0])
        for part in ("visual", "collision"):
            assert np.array_equal(floats(el.find(part).find("geometry/box").get("size")), link.size)
    joints = root.findall("joint")
    lo, hi = joint_range(p)
    assert [el.get("name") for el in joints] == [j.name for j in p.joints]
    for k, (el, joint) in enumerate(zip(joints, p.joints, strict=True)):
        assert el.get("type") == "revolute"
        assert el.find("parent").get("link") == p.links[k].name
        assert el.find("child").get("link") == p.links[k + 1].name
        assert np.array_equal(floats(el.find("axis").get("xyz")), [0, 1, 0] if joint.axis == "pitch" else [0, 0, 1])
        limit = el.find("limit")
        assert float(limit.get("lower")) == pytest.approx(lo[k], abs=1e-15)
        assert float(limit.get("upper")) == pytest.approx(hi[k], abs=1e-15)
        assert float(limit.get("velocity")) == joint.servo.max_speed
        assert float(limit.get("effort")) == joint.servo.stall_torque


def test_calibrated_limits_are_joint_angles():
    """rc8: range +-90 deg, offsets and a reversed servo: limits are (range - offset) / sign."""
    p = PROFILES["rc8"]
    joints = parse(p).findall("joint")
    for el, joint in zip(joints, p.joints, strict=True):
        a, b = ((r - joint.offset) / joint.sign for r in joint.servo.range)
        limit = el.find("limit")
        assert float(limit.get("lower")) == pytest.approx(min(a, b), abs=1e-15)
        assert float(limit.get("upper")) == pytest.approx(max(a, b), abs=1e-15)
    assert float(joints[1].find("limit").get("upper")) != float(joints[0].find("limit").get("upper"))


@pytest.mark.parametrize("name", BUILTINS)
def test_agrees_with_the_mjcf_export(name):
    p = load_profile(name)
    urdf = parse(p)
    mj = ET.fromstring(build_mjcf(p, SimSettings()))
    bodies = list(mj.find("worldbody").iter("body"))
    assert len(bodies) == len(p.links)
    ujoints = urdf.findall("joint")
    for k, (body, link) in enumerate(zip(bodies, urdf.findall("link"), strict=True)):
        inertial = link.find("inertial")
        assert float(inertial.find("mass").get("value")) == pytest.approx(float(body.find("inertial").get("mass")),
                                                                       rel=1e-11)
        i = inertial.find("inertia")
        assert np.allclose([float(i.get(a)) for a in ("ixx", "iyy", "izz")],
                           floats(body.find("inertial").get("diaginertia")), rtol=1e-11, atol=0)
        assert np.allclose(floats(inertial.find("origin").get("xyz")), floats(body.find("inertial").get("pos")))
        geom = body.find("geom")  # MJCF box size is half extents
        assert np.allclose(floats(link.find("collision/geometry/box").get("size")), 2 * floats(geom.get("size")))
        if k:
            hinge, uj = body.find("joint"), ujoints[k - 1]
            assert np.array_equal(floats(uj.find("axis").get("xyz")), floats(hinge.get("axis")))
            assert np.allclose([float(uj.find("limit").get(a)) for a in ("lower", "upper")],
                               floats(hinge.get("range")), rtol=1e-11, atol=1e-15)
            assert np.allclose(floats(uj.find("origin").get("xyz")), floats(body.get("pos")))
    stall = [floats(a.get("forcerange"))[1] for a in mj.find("actuator")]
    assert np.allclose([float(j.find("limit").get("effort")) for j in ujoints], stall, rtol=1e-11)


def _rot(axis: np.ndarray, q: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(q) * k + (1 - np.cos(q)) * k @ k


@pytest.mark.parametrize("name", ["chen2007-spatial", "chen2007-sim16"])
def test_the_chain_reproduces_gaitc_kinematics(name):
    p = load_profile(name)
    q = np.random.default_rng(7).uniform(-0.6, 0.6, len(p.joints))
    root = parse(p)
    R, pos = np.eye(3), np.zeros(3)
    origins, centres = [pos], [R @ floats(root.find("link").find("inertial/origin").get("xyz"))]
    links = {el.get("name"): el for el in root.findall("link")}
    for j, el in enumerate(root.findall("joint")):  # URDF: child = parent * origin * rot(axis, q)
        pos = pos + R @ floats(el.find("origin").get("xyz"))
        R = R @ _rot(floats(el.find("axis").get("xyz")), q[j])
        origins.append(pos)
        centres.append(pos + R @ floats(links[el.find("child").get("link")].find("inertial/origin").get("xyz")))
    f = link_frames(p, q)
    head_R, head_p = f.R[0, 0], f.p[0, 0]
    expect_origins = (f.p[0, : len(p.links)] - head_p) @ head_R
    expect_com = (f.com[0] - head_p) @ head_R
    assert np.allclose(origins, expect_origins, atol=1e-12)
    assert np.allclose(centres, expect_com, atol=1e-12)


def test_cli_writes_the_file_and_refuses_bad_input(tmp_path):
    out = tmp_path / "robot.urdf"
    code, _, err = run_cli(["export-urdf", "chen2007-spatial", "-o", str(out)])
    assert code == 0, err
    assert out.read_text() == build_urdf(load_profile("chen2007-spatial"))
    code, _, err = run_cli(["export-urdf", "chen2007-spatia", "-o", str(tmp_path / "x.urdf")])
    assert code == 2 and "built-in" in err
    assert not (tmp_path / "x.urdf").exists()
    code, _, err = run_cli(["export-urdf", "chen2007-spatial", "-o", str(tmp_path / "no" / "x.urdf")])
    assert code == 2 and "does not exist" in err


def test_a_hostile_profile_name_stays_a_name():
    """A name that would end an XML comment ('-->') or open an element stays the robot's name attribute."""
    from dataclasses import replace

    hostile = replace(load_profile("chen2007-spatial"), name='x --> <link name="evil"/> <!-- "&')
    root = parse(hostile)
    assert root.get("name") == hostile.name
    assert [el.get("name") for el in root.iter("link")] == [el.get("name") for el in parse(
        load_profile("chen2007-spatial")).iter("link")]

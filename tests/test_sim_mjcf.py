"""The MJCF export: MuJoCo's bodies sit where gaitc.dynamics.kinematics puts the links, with the profile's
masses, boxes, joint axes, servo limits, bars and slope; a missing MuJoCo is a clear exit 2."""

from __future__ import annotations

import math
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from gaitc.dynamics.kinematics import link_frames
from gaitc.errors import InputError
from gaitc.files.profile import load_profile
from gaitc.sim.mjcf import Bar, PlacedBar, Scene, SimSettings, build_mjcf, joint_gains

mujoco = pytest.importorskip("mujoco")


def _model(profile, scene=None, **kw):
    xml = build_mjcf(profile, SimSettings(**kw), scene)
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m), xml


@pytest.mark.parametrize("name", ["chen2007-spatial", "chen2007-planar", "chen2007-sim16"])
def test_body_frames_equal_link_frames(name: str) -> None:
    profile = load_profile(name)
    m, d, _ = _model(profile)
    rng = np.random.default_rng(7)
    poses = [np.zeros(len(profile.joints)), rng.uniform(-1.4, 1.4, len(profile.joints)),
             np.full(len(profile.joints), 0.8), rng.uniform(-0.5, 0.5, len(profile.joints))]
    for q in poses:
        d.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]
        d.qpos[7:] = q
        mujoco.mj_kinematics(m, d)
        frames = link_frames(profile, q)
        n = len(profile.links)
        np.testing.assert_allclose(d.xpos[1:n + 1], frames.p[0, :-1], atol=1e-12)
        np.testing.assert_allclose(d.xmat[1:n + 1].reshape(n, 3, 3), frames.R[0], atol=1e-12)
        # box centres at the link midpoints
        np.testing.assert_allclose(d.geom_xpos[1:n + 1], frames.com[0], atol=1e-12)


def test_hand_computed_pose() -> None:
    """Joint 0 pitched +90 deg: by the right-hand rule about y (left) link 1's x axis (toward the
    head) turns to -z, so link 1 runs from joint 0 straight up."""
    profile = load_profile("chen2007-spatial")
    m, d, _ = _model(profile)
    d.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]
    d.qpos[7:] = 0.0
    d.qpos[7] = math.pi / 2
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(d.xpos[2], [-0.14, 0, 0], atol=1e-12)  # joint 0
    np.testing.assert_allclose(d.xpos[3], [-0.14, 0, 0.07], atol=1e-12)  # joint 1, above joint 0


def test_yaw_sign_right_hand_rule() -> None:
    profile = load_profile("chen2007-spatial")
    m, d, _ = _model(profile)
    d.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]
    d.qpos[7:] = 0.0
    d.qpos[8] = math.pi / 2  # joint 1 (yaw) at p[2] = (-0.21, 0, 0)
    mujoco.mj_kinematics(m, d)
    x2 = d.xmat[3].reshape(3, 3)[:, 0]
    np.testing.assert_allclose(x2, [0, 1, 0], atol=1e-12)  # Rot_z(+90) of x is +y
    # link 2 spans p[2] .. p[2] - 0.07 x2: the tail side goes to the robot's right (-y)
    np.testing.assert_allclose(d.xpos[4], [-0.21, -0.07, 0], atol=1e-12)


def test_masses_inertia_boxes_and_servos() -> None:
    profile = load_profile("chen2007-spatial")
    m, _, xml = _model(profile)
    n = len(profile.links)
    np.testing.assert_allclose(m.body_mass[1:n + 1], [link.mass for link in profile.links])
    np.testing.assert_allclose(m.body_inertia[1:n + 1], [link.inertia for link in profile.links], rtol=1e-9)
    np.testing.assert_allclose(m.body_ipos[1:n + 1, 0], [-link.length / 2 for link in profile.links])
    np.testing.assert_allclose(m.geom_size[1:n + 1] * 2, [link.size for link in profile.links])
    # hinge axes: pitch = y, yaw = z
    axes = {"pitch": [0, 1, 0], "yaw": [0, 0, 1]}
    np.testing.assert_allclose(m.jnt_axis[1:], [axes[j.axis] for j in profile.joints])
    # actuators: force limited to the stall torque; stiffness reaches stall at 3 deg
    stall = np.array([j.servo.stall_torque for j in profile.joints])
    np.testing.assert_allclose(m.actuator_forcerange, np.stack([-stall, stall], axis=1))
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], stall / math.radians(3))
    np.testing.assert_allclose(m.jnt_range[1:], [[-math.pi / 2, math.pi / 2]] * len(profile.joints))
    assert m.opt.timestep == pytest.approx(0.001)
    root = ET.fromstring(xml)
    assert root.find("keyframe/key").get("name") == "start"


def test_servo_force_is_pd_with_feedforward_and_clamped() -> None:
    """force = kp (cmd - q) - kv qd, clamped to +-stall: with cmd = qref + kv/kp qdref the servo is
    a PD on the reference (checked on the model's own actuator force)."""
    profile = load_profile("chen2007-planar")
    m, d, _ = _model(profile)
    kp, kv = joint_gains(profile, SimSettings())
    d.qpos[:7] = [0, 0, 0.5, 1, 0, 0, 0]
    d.qpos[7:] = 0.01
    d.qvel[6:] = 0.2
    d.ctrl[:] = 0.02 + (kv / kp) * 0.1
    mujoco.mj_forward(m, d)
    expect = kp * (0.02 - 0.01) + kv * (0.1 - 0.2)
    np.testing.assert_allclose(d.actuator_force, expect, rtol=1e-9)
    d.ctrl[:] = 1.0  # far away: the force saturates at the stall torque
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.actuator_force, [j.servo.stall_torque for j in profile.joints])


def test_bar_and_slope_in_the_model() -> None:
    profile = load_profile("chen2007-spatial")
    placed = PlacedBar(Bar(0.08, 0.05), (0.0, 1.0), 0.1, 0.08, 2.4, "left")
    scene = Scene(qpos0=tuple([0.0] * 8), bars=(placed,), uphill=(0.0, 1.0))
    xml = build_mjcf(profile, SimSettings(), scene, friction=0.7, slope=math.radians(20))
    m = mujoco.MjModel.from_xml_string(xml)
    bar = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "bar0")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * m.geom_size[bar]
    world = d.geom_xpos[bar] + corners @ d.geom_xmat[bar].reshape(3, 3).T
    assert world[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    assert world[:, 2].max() == pytest.approx(0.08)
    assert world[:, 1].min() == pytest.approx(0.1)  # near face 0.1 m to the left
    assert world[:, 1].max() == pytest.approx(0.18)
    assert np.ptp(world[:, 0]) == pytest.approx(2.4)  # long axis across the path (along x)
    g = m.opt.gravity
    assert np.linalg.norm(g) == pytest.approx(9.81)
    assert math.degrees(math.atan2(-g[1], -g[2])) == pytest.approx(20.0)  # pulls downhill (-y)
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert m.geom_friction[floor, 0] == pytest.approx(0.7)
    assert m.geom_friction[bar, 0] == pytest.approx(0.7)


def test_bad_settings_are_input_errors() -> None:
    with pytest.raises(InputError, match="timestep"):
        SimSettings(timestep=0.5)
    with pytest.raises(InputError, match="solver"):
        SimSettings(solver="magic")
    with pytest.raises(InputError, match="height"):
        Bar(-0.1, 0.05)


def test_missing_mujoco_is_a_clear_exit_2(monkeypatch, tmp_path) -> None:
    from click.testing import CliRunner

    from gaitc.cli import cli, main
    from gaitc.sim import MissingExtraError, require_mujoco

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now raises ImportError
    with pytest.raises(MissingExtraError) as info:
        require_mujoco()
    assert info.value.exit_code == 2
    assert "pip install 'gaitc[sim]'" in str(info.value)
    with pytest.raises(SystemExit) as code:
        main(["simulate", "flapping", "--duration", "1"])
    assert code.value.code == 2
    result = CliRunner().invoke(cli, ["simulate", "flapping"], standalone_mode=False)
    assert isinstance(result.exception, MissingExtraError)


def test_cli_export_only_writes_a_loadable_model(tmp_path) -> None:
    from gaitc.cli import main

    out = tmp_path / "robot.xml"
    with pytest.raises(SystemExit) as code:
        main(["simulate", "flapping", "--duration", "5", "--export-mjcf", str(out), "--export-only",
              "--obstacle-height", "8cm", "--toward", "left", "--settle", "0.3s"])
    assert code.value.code == 0
    m = mujoco.MjModel.from_xml_string(out.read_text())
    assert m.nu == 8 and m.nkey == 1
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    bar = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "bar0")
    assert m.geom_size[bar, 2] * 2 == pytest.approx(0.08)
    # the bar's near face is 3 cm (the default gap) from the resting body's leftmost corner
    links = [g for g in range(m.ngeom) if m.geom_bodyid[g] > 0]
    assert len(links) == 9
    ys = [d.geom_xpos[g, 1] + np.abs(d.geom_xmat[g].reshape(3, 3)[1]) @ m.geom_size[g] for g in links]
    near = d.geom_xpos[bar, 1] - m.geom_size[bar, 1]
    assert near - max(ys) == pytest.approx(0.03, abs=1e-6)


@pytest.mark.parametrize(("args", "message"), [
    (["--export-only"], "--export-only needs --export-mjcf"),
    (["--solref", "0.01"], "--solref expects 2 numbers"),
    (["--timestep", "1s"], "timestep"),
    (["--obstacle-height", "5cm", "--obstacle-height", "6cm", "--obstacle-distance", "1cm",
      "--obstacle-distance", "2cm", "--obstacle-distance", "3cm"], "one per --obstacle-height"),
])
def test_cli_bad_options_exit_2(args: list[str], message: str, capsys) -> None:
    from gaitc.cli import main

    with pytest.raises(SystemExit) as code:
        main(["simulate", "flapping", "--duration", "5", *args])
    assert code.value.code == 2
    assert message in capsys.readouterr().err


def test_cli_plot_writes_a_png(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from gaitc.cli import main

    fig = tmp_path / "sim.png"
    with pytest.raises(SystemExit) as code:
        main(["simulate", "flapping", "--duration", "5", "--settle", "0.3s", "--no-estimate",
              "--obstacle-height", "1cm", "--plot", str(fig)])
    assert code.value.code == 0
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_too_long_a_run_is_refused() -> None:
    from gaitc.gait.compiler import compile_gait
    from gaitc.sim.run import simulate

    traj, profile = compile_gait("flapping", duration=2000.0)
    with pytest.raises(InputError, match="at most"):
        simulate(traj, profile, SimSettings(timestep=0.0005))


def test_torque_window_matches_the_estimators() -> None:
    """The simulated torque is averaged exactly as the check averages the estimate."""
    from gaitc.check.torque import sustained as check_sustained
    from gaitc.sim.run import effective_window, sustained

    x = np.random.default_rng(3).normal(size=(400, 3))
    for rate, window in ((1000.0, 0.033), (1000.0, 0.02), (100.0, 0.05), (30.0, 0.02)):
        np.testing.assert_allclose(sustained(x, rate, window), check_sustained(x, rate, window))
    assert effective_window(0.02, 30.0) == pytest.approx(1 / 30)
    assert effective_window(0.02, 100.0) == pytest.approx(0.02)


def test_a_servo_chattering_at_its_force_limit_is_measured_and_named() -> None:
    """sim16-wave's 3.4 N m servos reach their limit; at 1 ms (implicitfast) a clamped servo loses
    its implicit damping and flips between +-stall every step. The run says so; at 0.25 ms it
    does not chatter."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.sim.run import CHATTER, chatter, simulate

    traj, prof = compile_gait("sim16-wave", duration=4.0, overrides={"motion.ramp": "0.4s"})
    stall = np.array([j.servo.stall_torque for j in prof.joints])
    coarse = simulate(traj, prof, SimSettings(), toward="forward", estimate=False)
    flips = (np.sign(coarse.torque[1:]) * np.sign(coarse.torque[:-1]) < 0) & (np.abs(coarse.torque[1:]) > 0.9 * stall)
    assert coarse.chatter == pytest.approx(flips.mean(axis=0).max()) and coarse.chatter > CHATTER
    assert any("chatter" in w and "--timestep 0.5ms" in w for w in coarse.warnings)
    fine = simulate(traj, prof, SimSettings(timestep=0.00025), toward="forward", estimate=False)
    assert fine.chatter <= CHATTER and not any("chatter" in w for w in fine.warnings)
    steady = np.full((10, 2), 3.4)  # held at the limit: no flips
    assert chatter(steady, stall[:2]) == 0.0
    steady[::2, 1] = -3.4  # +-stall every step on one joint
    assert chatter(steady, stall[:2]) == pytest.approx(1.0)

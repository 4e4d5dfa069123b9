"""``gaitc plot``: every plot kind renders to a real, non-blank image of the expected size (Agg)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitc.files import builtin
from tests.helpers import run_cli, write

pytest.importorskip("matplotlib")
Image = pytest.importorskip("PIL.Image")

# short runs of built-in gaits: (name, extra args); sim16-wave's ramps are 3.2 s each
PLANAR = ("sim16-wave", ["--duration", "7", "--rate", "20"])
SPATIAL = ("linear-rolling", ["--duration", "5"])
SEQUENCE = ("bar-crossing", ["--rate", "10"])


def _image(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        im.load()
        return np.asarray(im.convert("RGB"), dtype=float)


def _assert_real_image(path: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    assert path.exists() and path.stat().st_size > 1000
    with Image.open(path) as im:
        assert im.format == "PNG"
        if size is not None:
            assert im.size == size
    pixels = _image(path)
    grey = pixels.mean(axis=2)
    assert grey.std() > 10.0, "the image is (nearly) blank"
    assert (grey < 200).mean() > 0.01, "almost no ink on the image"
    assert (grey > 250).mean() > 0.2, "no background left: not a plot"
    return pixels


@pytest.mark.parametrize("gait,extra", [PLANAR, SPATIAL], ids=["planar", "spatial"])
@pytest.mark.parametrize("what", ["angles", "torques", "shape"])
def test_each_plot_kind_renders_at_the_requested_size(tmp_path, gait, extra, what):
    out = tmp_path / f"{what}.png"
    code, stdout, err = run_cli(["plot", gait, *extra, "--what", what, "-o", str(out), "--size", "8x6",
                                 "--dpi", "50"])
    assert code == 0, err
    _assert_real_image(out, (400, 300))
    assert "wrote" in stdout


def test_all_kinds_of_a_sequence_in_one_figure(tmp_path):
    out = tmp_path / "all.png"
    code, _, err = run_cli(["plot", SEQUENCE[0], *SEQUENCE[1], "-o", str(out), "--dpi", "40",
                            "--at", "0s,12s,30s"])
    assert code == 0, err
    pixels = _assert_real_image(out)
    # default width 10 in at 40 dpi; three sections stacked make it taller than wide
    assert pixels.shape[1] == 400 and pixels.shape[0] > 400


def test_svg_output_is_an_svg(tmp_path):
    out = tmp_path / "a.svg"
    code, _, err = run_cli(["plot", SPATIAL[0], *SPATIAL[1], "--what", "angles", "-o", str(out)])
    assert code == 0, err
    text = out.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text and "</svg>" in text


@pytest.mark.parametrize("gait,extra", [PLANAR, SPATIAL], ids=["planar", "spatial"])
def test_animation_is_a_moving_gif(tmp_path, gait, extra):
    out = tmp_path / "move.gif"
    code, stdout, err = run_cli(["plot", gait, *extra, "--animate", "-o", str(out), "--fps", "4",
                                 "--dpi", "40"])
    assert code == 0, err
    with Image.open(out) as im:
        assert im.format == "GIF"
        frames = im.n_frames
        im.seek(0)
        first = np.asarray(im.convert("L"), dtype=float)
        im.seek(frames - 1)
        last = np.asarray(im.convert("L"), dtype=float)
    duration = float(extra[1])
    assert frames == math.floor(duration * 4) + 1
    assert first.std() > 10.0
    assert np.abs(first - last).mean() > 0.5, "the body did not move between the first and last frame"
    assert f"{frames} frames" in stdout


def test_gif_suffix_alone_animates_and_animate_needs_a_gif(tmp_path):
    out = tmp_path / "a.gif"
    code, _, err = run_cli(["plot", SPATIAL[0], *SPATIAL[1], "-o", str(out), "--fps", "2", "--dpi", "30"])
    assert code == 0, err
    assert out.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    code, _, err = run_cli(["plot", SPATIAL[0], "--animate", "-o", str(tmp_path / "a.png")])
    assert code == 2 and "gif" in err.lower()


@pytest.mark.parametrize("args,needle", [
    (["--what", "angels"], "angles"),
    (["--at", "99s"], "runs from 0 s"),
    (["--size", "big"], "WIDTHxHEIGHT"),
])
def test_bad_options_exit_2_with_a_message(tmp_path, args, needle):
    code, _, err = run_cli(["plot", SPATIAL[0], *SPATIAL[1], "-o", str(tmp_path / "x.png"), *args])
    assert code == 2
    assert needle in err
    assert not (tmp_path / "x.png").exists()


def test_unknown_figure_format_exits_2(tmp_path):
    code, _, err = run_cli(["plot", SPATIAL[0], "-o", str(tmp_path / "x.txt")])
    assert code == 2 and ".png" in err


def test_missing_matplotlib_says_how_to_install(tmp_path, monkeypatch):
    for name in list(sys.modules):
        if name == "matplotlib" or name.startswith("matplotlib."):
            monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    code, _, err = run_cli(["plot", SPATIAL[0], "-o", str(tmp_path / "x.png")])
    assert code == 2
    assert "pip install 'gaitc[plot]'" in err
    assert "Traceback" not in err


def test_range_shading_follows_the_calibration(tmp_path):
    """servo = sign * q + offset in [-90, 90] deg: sign -1, offset 10 deg gives q in [-80, 100] deg."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.plot.figures import PlotData, joint_range, make_figure

    text = builtin.resolve("chen2007-spatial", "profiles").read_text()
    text = text.replace("offset: [0deg, 0deg,", "offset: [10deg, -20deg,").replace("sign: [1, 1,", "sign: [-1, 1,")
    robot = write(tmp_path, "robot.yaml", text)
    traj, prof = compile_gait("linear-rolling", str(robot), duration=5.0)
    lo, hi = np.degrees(joint_range(prof, 0))
    assert (lo, hi) == pytest.approx((-80.0, 100.0))
    assert np.degrees(joint_range(prof, 1)) == pytest.approx((-70.0, 110.0))
    fig = make_figure(PlotData(traj, prof), ("angles",))
    ax0 = fig.subfigs[0].axes[0]
    edges = sorted(float(line.get_ydata()[0]) for line in ax0.lines if len(set(line.get_ydata())) == 1)
    assert edges == pytest.approx([-80.0, 100.0])
    low, high = ax0.get_ylim()
    assert low < -80.0 and high > 100.0


def test_torque_panels_draw_the_limit(tmp_path):
    """The dashed lines sit at +-torque_margin x stall_torque of the joint's servo."""
    from gaitc.check.torque import sustained
    from gaitc.dynamics import Environment, estimate
    from gaitc.gait.compiler import compile_gait
    from gaitc.plot.figures import PlotData, make_figure

    traj, prof = compile_gait("linear-rolling", duration=5.0)
    est = estimate(traj, prof, Environment(0.3))
    data = PlotData(traj, prof, np.asarray(est.torque), sustained(np.asarray(est.torque), traj.rate, 0.02))
    fig = make_figure(data, ("torques",))
    ax = fig.subfigs[0].axes[2]
    flat = sorted(float(line.get_ydata()[0]) for line in ax.lines if len(set(line.get_ydata())) == 1)
    limit = prof.joints[2].servo.torque_margin * prof.joints[2].servo.stall_torque
    assert flat == pytest.approx([-limit, 0.0, limit])


def test_straight_body_lies_flat_on_the_floor():
    """Zero angles: the 16 links of 0.1 m lie along x over 1.6 m, between z = 0 and their height."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.plot.body import body_poses

    traj, prof = compile_gait("sim16-wave", overrides={"amplitude": 0.0}, duration=7.0, rate=10.0)
    poses = body_poses(traj, prof, np.array([0, traj.samples - 1]))
    assert poses.planar
    x, z = poses.corners[..., 0], poses.corners[..., 2]
    assert np.ptp(x, axis=(1, 2)) == pytest.approx([1.6, 1.6], abs=1e-9)
    assert z.min() == pytest.approx(0.0, abs=1e-9) and z.max() == pytest.approx(0.055, abs=1e-9)
    # the back stripe is on top: the links are the right way up
    assert poses.stripe[..., 2] == pytest.approx(np.full(poses.stripe[..., 2].shape, 0.055), abs=1e-9)


def test_rolling_turns_the_back_of_the_links():
    """Linear rolling rolls the body: some time the back stripe of the head link is no longer on top."""
    from gaitc.gait.compiler import compile_gait
    from gaitc.plot.body import body_poses

    traj, prof = compile_gait("linear-rolling")
    poses = body_poses(traj, prof)
    assert not poses.planar
    heights = poses.stripe[:, 0, :, 2].mean(axis=1)
    top = prof.links[0].size[2]
    assert heights.max() > 0.8 * top
    assert heights.min() < 0.5 * top

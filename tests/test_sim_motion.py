"""What the simulated robot does: which way each gait moves it, self-contact, bars, and how the
reported figures depend on the time step. Short runs (a few seconds of robot time each).

The truth here is physics, not gaitc's own numbers: a body lying straight must stay put; a
vertical traveling wave whose crest runs tail -> head carries a gripping body head first, and
running it backward (time reversal of a quasi-static gait) carries it tail first; flipping the
sign of the yaw phase mirrors a pitch/yaw gait through the body's vertical midplane (y -> -y
maps pitch angles to themselves and yaw angles to their negatives), so the lateral motion flips
exactly and the forward motion is unchanged.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gaitc.gait.compiler import compile_gait
from gaitc.sim.mjcf import Bar, SimSettings
from gaitc.sim.run import simulate
from gaitc.types import JointInfo, Provenance, Trajectory

pytest.importorskip("mujoco")

FAST = SimSettings(settle=0.5)


def _sim(gait: str, duration: float = 6.0, settings: SimSettings = FAST, **overrides):
    traj, profile = compile_gait(gait, duration=duration, overrides=overrides or None)
    return simulate(traj, profile, settings, estimate=False), profile


def test_straight_body_stays_put() -> None:
    traj, profile = compile_gait("traveling-wave", duration=4.0, overrides={"amplitude": 0})
    assert np.all(traj.angles == 0)
    r = simulate(traj, profile, FAST, estimate=False)
    assert r.distance < 1e-4
    assert abs(r.heading_change) < 1e-4
    assert max(j.peak_torque for j in r.joints) < 1e-3
    assert r.mean_links_touching == pytest.approx(len(profile.links))  # lying flat: every link down
    assert not r.self_contacts and not r.warnings


def test_traveling_wave_moves_head_first_and_reverses() -> None:
    ahead, profile = _sim("traveling-wave")
    back, _ = _sim("traveling-wave", direction="backward")
    L = profile.length
    assert ahead.forward > 0.05 * L  # 0.22 m in 6 s at 0.25 Hz
    assert back.forward < -0.05 * L
    for r in (ahead, back):
        assert abs(r.lateral) < 0.05 * abs(r.forward)  # a planar wave stays on its line
        assert abs(r.heading_change) < math.radians(3)
        assert not any(j.saturated or j.lost_tracking for j in r.joints)


@pytest.mark.parametrize("gait", ["flapping", "linear-rolling"])
def test_lateral_rolling_direction_follows_phase_and_wave_direction(gait: str) -> None:
    """Table 2: sign(phase) x sign(direction) decides the side; flipping either one flips it."""
    runs = {(phase, direction): _sim(gait, phase=phase, direction=direction)[0]
            for phase in ("90deg", "-90deg") for direction in ("forward", "backward")}
    for r in runs.values():
        assert abs(r.lateral) > 0.1  # well over a tenth of a metre sideways in 6 s
        assert abs(r.lateral) > 3 * abs(r.forward)  # sideways, not along the body
    side = {key: np.sign(r.lateral) for key, r in runs.items()}
    assert side[("90deg", "forward")] == side[("-90deg", "backward")]
    assert side[("-90deg", "forward")] == side[("90deg", "backward")]
    assert side[("90deg", "forward")] == -side[("-90deg", "forward")]
    # the mirror image: same forward, opposite lateral
    a, b = runs[("90deg", "forward")], runs[("-90deg", "forward")]
    assert b.lateral == pytest.approx(-a.lateral, rel=0.02, abs=2e-3)
    assert b.forward == pytest.approx(a.forward, rel=0.02, abs=2e-3)


def _convex(r) -> np.ndarray:
    """Unit vector (floor plane) from the start pose's chord midpoint to its middle link: the
    convex (outer) side of the curve the body lies in."""
    links = r.links_path[0, :, :2]
    v = links[len(links) // 2] - (links[0] + links[-1]) / 2
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("phase", ["90deg", "-90deg"])
def test_curved_rolling_wave_direction_picks_inside_or_outside(phase: str) -> None:
    """Section 4.3 says the phase picks inside vs outside; by mirror symmetry it cannot (the mirror
    image keeps inside inside). The wave direction does: forward rolls toward the convex side,
    backward (the time reversal) toward the concave side, for either phase sign."""
    out, _ = _sim("curved-rolling", duration=8.0, amplitude="40deg", phase=phase)
    back, _ = _sim("curved-rolling", duration=8.0, amplitude="40deg", phase=phase, direction="backward")
    for r, sign in ((out, 1), (back, -1)):
        move = np.array([r.forward, r.lateral])
        assert sign * (move @ _convex(r)) > 0.5 * np.linalg.norm(move)


def test_our_conventions_roll_flapping_to_the_right() -> None:
    """With gaitc's axes (pitch about y, yaw about z, right-hand rule) phase +90 deg with the wave
    running forward rolls the body to its right; documented in docs/simulation.md."""
    r, _ = _sim("flapping", duration=5.0)
    assert r.lateral < -0.1


def test_linear_rolling_keeps_most_links_on_the_floor() -> None:
    r, profile = _sim("linear-rolling")
    assert r.mean_links_touching > 0.5 * len(profile.links)
    curled, _ = _sim("curved-rolling")
    assert curled.mean_links_touching < r.mean_links_touching


def test_chapter_curved_rolling_self_contact_is_simulated_and_reported() -> None:
    """pi/3, K = 1: 85 deg at every joint curls the 9-link robot into a loop; head and tail meet."""
    r, profile = _sim("curved-rolling", duration=6.0)
    tail = len(profile.links) - 1
    pairs = {(c.link_a, c.link_b) for c in r.self_contacts}
    assert (0, tail) in pairs
    contact = next(c for c in r.self_contacts if (c.link_a, c.link_b) == (0, tail))
    assert contact.duration > 0.5 and contact.max_depth > 0
    assert all(b - a >= 2 for a, b in pairs)  # only non-adjacent links are reported
    assert any(j.saturated for j in r.joints)
    assert any("self-contact" in w for w in r.warnings)
    assert sum(j.lost_tracking for j in r.joints) >= 2


def test_bars_low_crossed_tall_not() -> None:
    traj, profile = compile_gait("flapping", duration=10.0)
    low = simulate(traj, profile, FAST, bars=(Bar(0.01, 0.03),), toward="right", estimate=False)
    tall = simulate(traj, profile, FAST, bars=(Bar(0.15, 0.03),), toward="right", estimate=False)
    assert low.bars[0].crossed and low.bars[0].touched and low.bars[0].crossed_time > 0
    assert tall.bars[0].touched and not tall.bars[0].crossed
    assert tall.bars[0].progress < 0
    assert abs(tall.lateral) < abs(low.lateral)


def test_auto_side_puts_the_bar_on_the_path() -> None:
    traj, profile = compile_gait("flapping", duration=6.0)
    r = simulate(traj, profile, FAST, bars=(Bar(0.005, 0.02),), estimate=False)
    u = np.array(r.frame["toward_vector"])
    assert u @ np.array([r.forward, r.lateral]) > 0.9 * r.distance  # the bar lies across the motion
    assert r.bars[0].touched


def test_halving_the_time_step_changes_little() -> None:
    """1 ms vs 0.5 ms on the traveling wave: distance within 5 %, sustained peaks within 10 %."""
    traj, profile = compile_gait("traveling-wave", duration=6.0)
    coarse = simulate(traj, profile, FAST, estimate=False)
    fine = simulate(traj, profile, SimSettings(settle=0.5, timestep=0.0005), estimate=False)
    assert fine.forward == pytest.approx(coarse.forward, rel=0.05)
    for a, b in zip(coarse.joints, fine.joints, strict=True):
        if b.peak_torque > 0.05:
            assert a.peak_torque == pytest.approx(b.peak_torque, rel=0.10)


def test_slope_pulls_a_still_body_downhill_only_when_friction_is_low() -> None:
    traj, profile = compile_gait("traveling-wave", duration=4.0, overrides={"amplitude": 0})
    grip = simulate(traj, profile, SimSettings(settle=0.3, slope=math.radians(10), friction=0.5),
                    toward="forward", estimate=False)
    slip = simulate(traj, profile, SimSettings(settle=0.3, slope=math.radians(10), friction=0.1),
                    toward="forward", estimate=False)
    assert grip.distance < 2e-3  # tan(10 deg) = 0.18 < 0.5: it holds
    assert slip.forward < -0.05  # 0.18 > 0.1: it slides down, away from the uphill side


def test_hand_made_sequence_holds_the_head_up_with_m_g_l_over_2() -> None:
    """Any Trajectory drives the model: a slow nod of joint 0 lifts the head link (0.2 kg, 0.14 m)
    while the heavier tail side stays down; once the head is clear of the floor the servo holds
    the head's weight moment about the joint, m g (l/2) cos(q), the hand-computed static torque."""
    from gaitc.files.profile import load_profile

    profile = load_profile("chen2007-planar")
    t = np.arange(0, 4.0001, 0.02)
    q = np.zeros((t.size, len(profile.joints)))
    q[:, 0] = 0.5 * np.sin(np.pi * t / 4.0) ** 2  # lift the head and put it down
    traj = Trajectory(t, q, tuple(JointInfo(j.name, j.axis) for j in profile.joints), 50.0,
                      Provenance("nod", "", profile.name, ""))
    r = simulate(traj, profile, FAST, estimate=False)
    lifted = r.angles[:, 0] > 0.15
    assert lifted.sum() > 1000
    static = 0.2 * 9.81 * 0.07 * np.cos(r.angles[lifted, 0])
    np.testing.assert_allclose(r.torque[lifted, 0], static, rtol=0.05)  # servo PD transients at samples
    assert np.median(np.abs(r.torque[lifted, 0] / static - 1)) < 0.01
    assert r.distance < 0.01


def test_cli_json_has_the_documented_keys() -> None:
    from click.testing import CliRunner

    from gaitc.cli import cli

    result = CliRunner().invoke(cli, ["simulate", "flapping", "--duration", "5", "--settle", "0.3s",
                                      "--obstacle-height", "1cm", "--no-estimate", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    for key in ("forward", "lateral", "speed", "heading_change", "obstacles", "joints", "settings"):
        assert key in data
    assert set(data["obstacles"][0]) >= {"height", "crossed"}
    assert set(data["joints"][0]) >= {"name", "peak_torque", "estimated_peak_torque"}
    s = data["settings"]
    for key in ("timestep", "solver", "integrator", "cone", "solref", "solimp", "kp", "kv", "friction"):
        assert key in s
    assert data["obstacles"][0]["height"] == pytest.approx(0.01)


@pytest.mark.parametrize(("gait", "tolerance"), [("traveling-wave", 0.20), ("flapping", 0.40),
                                                 ("linear-rolling", 0.40)])
def test_estimator_agrees_with_the_simulation_on_slow_gaits(gait: str, tolerance: float) -> None:
    """The built-in estimator (stick friction) against MuJoCo at 0.1 Hz: the sustained peak of
    every loaded joint within ``tolerance`` (measured: wave 0.98-1.13, flapping 0.91-1.35, linear
    rolling 0.98-1.26; rolling is looser because its boxes rock on edges the estimator's point
    supports do not have). docs/simulation.md has the table and the cases where they part."""
    traj, profile = compile_gait(gait, duration=12.0, overrides={"motion.frequency": "0.1Hz"})
    r = simulate(traj, profile, FAST)
    loaded = [j for j in r.joints if (j.estimated_peak_torque or 0) > 0.05]
    assert len(loaded) >= 4
    for j in loaded:
        assert j.ratio == pytest.approx(1.0, abs=tolerance), j.name


@pytest.mark.slow
def test_shipped_bar_wave_climbs_an_8cm_bar_on_its_floor() -> None:
    """gaits/bar-wave.yaml says it crosses an 8 cm bar on the chapter's mu 0.3
    (benchmarks/sim_rolling_search.py) and the chapter's literal curved rolling does not."""
    traj, profile = compile_gait("bar-wave")
    assert traj.meta["environment"]["friction"] == pytest.approx(0.3)
    r = simulate(traj, profile, bars=(Bar(0.08, 0.03),), toward="forward", estimate=False)
    assert r.bars[0].crossed and r.bars[0].crossed_time < traj.duration
    assert not any(j.saturated or j.lost_tracking for j in r.joints)
    traj, profile = compile_gait("curved-rolling", duration=10.0)
    r = simulate(traj, profile, bars=(Bar(0.08, 0.03),), estimate=False)
    assert not r.bars[0].crossed

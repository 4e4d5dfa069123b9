"""Shared test helpers: write small gait/profile files and run the CLI in-process."""

from __future__ import annotations

import textwrap
from dataclasses import replace
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from gaitc.cli import cli, main
from gaitc.model import Profile
from gaitc.trajectory import JointInfo, Provenance, Trajectory

#: copies of the servo reference (vectors, timing table, Maestro script) kept in the repository
REFERENCE = Path(__file__).parent / "data" / "reference"


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip())
    return path


def profile_yaml(axes: list[str], link_length: str = "7 cm", mass: str = "0.1 kg", extra: str = "") -> str:
    n = len(axes)
    return textwrap.dedent(f"""\
        profile: test-{n}
        description: test robot
        links:
          default: {{length: {link_length}, mass: {mass}, size: [{link_length}, 3 cm, 3 cm]}}
          count: {n + 1}
        joints:
          axes: [{", ".join(axes)}]
        servo:
          range: [-90deg, 90deg]
          pulse: [500 us, 2500 us]
          max_speed: 1000 deg/s
          stall_torque: 10 N m
        controller:
          protocol: mini-ssc
          baud: 115200
          rate: 50 Hz
        """) + extra


def run_cli(args: list[str]) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``gaitc ARGS`` through the real entry point."""
    runner = CliRunner()
    result = runner.invoke(_Entry(), args, catch_exceptions=True)
    code = result.exit_code
    return code, result.stdout, result.stderr


class _Entry:
    """Adapter so CliRunner drives ``gaitc.cli.main`` (the error mapping) rather than the bare group."""

    name = "gaitc"

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        main(list(args or []))


__all__ = ["cli", "profile_yaml", "run_cli", "write"]


def with_controller(profile: Profile, **controller) -> Profile:
    """``profile`` with some controller settings replaced."""
    return replace(profile, controller=replace(profile.controller, **controller))


def trajectory_of(profile: Profile, angles: np.ndarray, rate: float) -> Trajectory:
    """A Trajectory of ``angles`` (T, J) rad at ``rate`` Hz for ``profile``'s joints."""
    t = np.arange(len(angles)) / rate
    return Trajectory(t, angles, tuple(JointInfo(j.name, j.axis) for j in profile.joints), rate,
                      Provenance("test", "", profile.name, ""))


def bus_snake_yaml(name: str, servos: str, ticks: str, protocol: str, baud: int, end: str = "hold",
                   torque_after: str = "off") -> str:
    """A 5-link test snake of bus servos on channels 1-4 (pitch, yaw, pitch, yaw) at 50 Hz."""
    return f"""\
profile: {name}
description: test robot, 4 {servos}
links:
  default: {{length: 6 cm, mass: 60 g, size: [6 cm, 4 cm, 3.5 cm]}}
  count: 5
joints:
  axes: [pitch, yaw, pitch, yaw]
servo:
  range: [-100deg, 100deg]
  ticks: {ticks}
  max_speed: 300 deg/s
  stall_torque: 1.5 N m
  torque_margin: 0.8
controller:
  protocol: {protocol}
  baud: {baud}
  rate: 50 Hz
  channels: [1, 2, 3, 4]
  end: {end}
  torque_after: "{torque_after}"
home: [0, 0, 0, 0]
"""

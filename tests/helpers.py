"""Shared test helpers: write small gait/profile files and run the CLI in-process."""

from __future__ import annotations

import textwrap
from dataclasses import replace
from pathlib import Path

import numpy as np
from click.testing import CliRunner

from gaitc.cli import cli, main
from gaitc.types import JointInfo, Profile, Provenance, Trajectory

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


class FakeClock:
    """A monotonic clock that moves only when slept on (and ``tick`` s per reading, so that a loop
    polling it always gets past a deadline): pass ``clock`` and ``sleep`` to ``run_stream`` and no
    result depends on how busy the machine is."""

    def __init__(self, start: float = 1000.0, tick: float = 1e-5) -> None:
        self.now = start
        self.tick = tick

    def clock(self) -> float:
        self.now += self.tick
        return self.now

    def sleep(self, seconds: float) -> None:
        assert seconds >= 0
        self.now += seconds


class ThreadEmulator:
    """``gaitc emulate``'s controller on a fresh pty, served by a thread of the test process, so a test
    can watch what it has received (``controller.stats``) while another process streams to ``port``."""

    def __init__(self, protocol: str, profile: Profile | None = None, faults: tuple[str, ...] = ()) -> None:
        import threading

        from gaitc.emulate.controller import Fault, VirtualController
        from gaitc.emulate.server import serve

        self.controller = VirtualController(protocol, profile, faults=tuple(Fault.parse(f) for f in faults))
        self.stop_list: list[str] = []
        self.port = ""
        self.session = None
        ready = threading.Event()

        def on_ready(path: str) -> None:
            self.port = path
            ready.set()

        def run() -> None:
            self.session = serve(self.controller, on_ready=on_ready, stop=self.stop_list)

        self.thread = threading.Thread(target=run, daemon=True)
        self.thread.start()
        assert ready.wait(20), "the emulator thread did not start"

    def wait_for(self, condition, what: str, timeout: float = 30.0) -> None:
        """Poll ``condition()`` until true; ``timeout`` is a generous bound, not a measurement."""
        import time

        end = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < end, f"waited {timeout:g} s for {what}"
            time.sleep(0.01)

    def stop(self) -> None:
        self.stop_list.append("test")
        self.thread.join(20)
        assert not self.thread.is_alive()

    def rows(self) -> list[tuple[float, int, int, int]]:
        return [(e.t, e.channel, e.value, e.frame) for e in self.controller.events]

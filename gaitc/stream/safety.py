"""The safe edges of a stream: how it starts, how it ends, and what it leaves behind.

- Start: a slow move from where the robot is (its home pose, or the last pose streamed) to the
  first frame. The move is a raised cosine, ``q(t) = q0 + (q1 - q0) (1 - cos(pi t / T)) / 2``, whose
  peak speed ``pi |dq| / 2T`` is at most ``speed_fraction x max_speed`` on every joint (and whose
  peak acceleration ``pi^2 |dq| / 2T^2`` at most that fraction of ``max_accel`` where one is given).
  It starts and ends at rest, so it never asks a servo for a step.
- End, per profile (``controller.end``): ``hold`` keeps the last pose (nothing more is sent), ``home``
  moves slowly back to the home pose the same way.
- Stop (Ctrl-C, a write timeout, a controller error): ``hold`` sends the last pose again, so the
  controller is left holding it; ``home`` moves slowly home. A vanished port gets nothing: there is
  no line left to send on.
- Torque, per ``controller.torque_after``: ``on`` leaves every servo holding its last pose; ``off``
  lets go after the last frame (and after a stop state): bus servos get torque off (Dynamixel Torque
  Enable 0, LX-16A unload), a Maestro a target of 0 on every channel (its "pulses off"), an SSC-32
  ``#<ch>P0`` (pulses off, see ``gaitc.protocols.ssc32``). A Mini SSC II has no way to stop its
  pulses: it keeps holding. Bus servos also get torque on (load) before the first frame.

Every pose here lies on the straight segment between two poses inside the servo ranges, so it is
inside them too (calibration is affine per joint).
"""

from __future__ import annotations

import math

import numpy as np

from gaitc.types import Profile

SPEED_FRACTION = 0.5  # "slowly": half of each servo's max_speed at the peak of the move
BUS_PROTOCOLS = ("dynamixel2", "dynamixel1")  # bus servos that answer every write with a status packet
TORQUE_ON_PROTOCOLS = (*BUS_PROTOCOLS, "lx16a")  # torque switched on before the first frame
TORQUE_OFF_PROTOCOLS = (*TORQUE_ON_PROTOCOLS, "maestro", "pololu", "ssc32")  # honour torque_after: off


def home_pose(profile: Profile) -> np.ndarray:
    """(J,) rad, the joint angles of the profile's home pose."""
    return np.array([j.home for j in profile.joints], dtype=float)


def move_duration(start: np.ndarray, goal: np.ndarray, profile: Profile,
                  speed_fraction: float = SPEED_FRACTION) -> float:
    """Shortest T (s) for the raised-cosine move from ``start`` to ``goal`` (J,) rad within limits."""
    delta = np.abs(np.asarray(goal, dtype=float) - np.asarray(start, dtype=float))
    speed = np.array([j.servo.max_speed for j in profile.joints], dtype=float) * speed_fraction
    t = float(np.max(math.pi * delta / (2.0 * speed))) if delta.size else 0.0
    for j, joint in enumerate(profile.joints):
        if joint.servo.max_accel:
            t = max(t, math.pi * math.sqrt(delta[j] / (2.0 * speed_fraction * joint.servo.max_accel)))
    return t


def slow_move(start: np.ndarray, goal: np.ndarray, profile: Profile, rate: float,
              speed_fraction: float = SPEED_FRACTION) -> np.ndarray:
    """(N, J) rad: the frames after ``start`` up to and including ``goal``, one every 1/rate s.

    N is 0 when the two poses are equal (within 1e-9 rad); the last row is exactly ``goal``.
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if np.all(np.abs(goal - start) <= 1e-9):
        return np.zeros((0, start.size))
    duration = move_duration(start, goal, profile, speed_fraction)
    n = max(1, math.ceil(duration * rate - 1e-9))
    s = (1.0 - np.cos(np.pi * np.arange(1, n + 1) / n)) / 2.0  # (N,), ends at exactly 1
    frames = start + np.outer(s, goal - start)
    frames[-1] = goal
    return frames


def end_frames(last: np.ndarray, profile: Profile, rate: float) -> np.ndarray:
    """(N, J) rad sent after the sequence: nothing to hold, the slow way home for ``home``."""
    if profile.controller.end == "home":
        return slow_move(last, home_pose(profile), profile, rate)
    return np.zeros((0, len(profile.joints)))


def stop_frames(last: np.ndarray, profile: Profile, rate: float) -> np.ndarray:
    """(N, J) rad sent when a stream is stopped early: the last pose again, or the slow way home."""
    if profile.controller.end == "home":
        move = slow_move(last, home_pose(profile), profile, rate)
        if len(move):
            return move
    return np.asarray(last, dtype=float)[None, :]


def torque_packets(profile: Profile, on: bool) -> list[bytes]:
    """The packets that switch every joint's servo on (before streaming) or off (``torque_after: off``).

    Dynamixel: one Torque Enable write per ID (each answered by a status packet); LX-16A: one
    LOAD_OR_UNLOAD_WRITE per ID (no reply). Off only: Maestro Set Target 0 per channel (compact, or
    Pololu with the profile's device number; CRC-7 if the profile sets ``crc``); SSC-32 one
    ``#<ch>P0...`` line. [] where there is nothing to send (R/C controllers when ``on``, Mini SSC).
    """
    from gaitc.protocols import dynamixel as dxl
    from gaitc.protocols import lx16a, maestro, ssc32

    ctrl = profile.controller
    ids = list(profile.controller.channels)
    if ctrl.protocol == "dynamixel2":
        return [dxl.torque_enable2(i, on) for i in ids]
    if ctrl.protocol == "dynamixel1":
        return [dxl.torque_enable1(i, on) for i in ids]
    if ctrl.protocol == "lx16a":
        return [lx16a.load_or_unload(i, on) for i in ids]
    if on:
        return []
    if ctrl.protocol in ("maestro", "pololu"):
        device = ctrl.device if ctrl.protocol == "pololu" else None
        return [maestro.set_target(ch, 0, device=device, crc=ctrl.crc) for ch in sorted(ids)]
    if ctrl.protocol == "ssc32":
        return [ssc32.pulses_off(ids)]
    return []

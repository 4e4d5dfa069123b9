"""One stream, start to end: plan the frames, check the line budget, run them, stop safely.

    plan = build_plan(traj, profile, loops=1, force=False)   # every frame, encoded, before any I/O
    check_line_budget(plan, verify)                            # refuse a rate the line cannot carry
    result = run_stream(plan, transport, verify=..., progress=..., stop=...)

The plan is the whole byte stream: the slow approach from the start pose, the sequence (``loops``
times, joined by slow moves when its end and start differ), and the end state (``safety``). Units
come from the wire target's calibration (``Target.to_units``), which refuses any servo angle outside
its range; with ``force`` the angles are clamped into range first, so no flag ever sends a target
outside a servo's range. Encoding everything up front means an encoding error can never surface
halfway through a stream, and the timing loop does nothing but write.
"""

from __future__ import annotations

import contextlib
import gc
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from gaitc.errors import ExitCode, HardwareError, InputError, ViolationError
from gaitc.stream import safety
from gaitc.stream.progress import Progress
from gaitc.stream.schedule import Scheduler, Stopped, max_rate
from gaitc.stream.signals import Abort, Interrupts, exit_code
from gaitc.stream.transport import Transport, TransportError, WriteCancelled
from gaitc.stream.verify import INTERVAL, ControllerError, StatusReader, Verifier, bus_exchange, supported
from gaitc.types import Profile, Trajectory

if TYPE_CHECKING:
    from gaitc.targets import Target

__all__ = ["Interrupts", "Result", "StreamPlan", "build_plan", "check_line_budget", "run_stream", "stream_profile"]

#: the most joint values (frames x joints) one stream may plan: every frame is encoded before the
#: port opens, so this bounds the memory (about 1 kB per frame of 8 joints, with the temporaries);
#: 500 000 frames of 8 joints are 2.8 hours at 50 Hz
MAX_PLAN_VALUES = 4_000_000
#: s, the write timeout of the stop state after a stop signal cut a blocked write: the line has just
#: shown it is not drained, so the stop state gets a short try rather than another --write-timeout
STOP_WRITE_TIMEOUT = 1.0


def stream_profile(profile: Profile, *, protocol: str | None = None, baud: int | None = None,
                   rate: float | None = None) -> Profile:
    """The profile with its controller's protocol, baud and rate replaced where given."""
    changes: dict = {}
    if protocol is not None:
        changes["protocol"] = protocol
    if baud is not None:
        changes["baud"] = int(baud)
    if rate is not None:
        changes["rate"] = float(rate)
    return replace(profile, controller=replace(profile.controller, **changes)) if changes else profile


def wire_target(profile: Profile) -> Target:
    """The wire target of the profile's protocol (an InputError for file targets)."""
    from gaitc.registry import TARGETS

    target = TARGETS.get(profile.controller.protocol)
    if target.kind != "wire" or target.encode_frame is None or target.to_units is None \
            or target.bytes_per_frame is None:
        raise InputError(f"{target.name!r} is a file target; streaming needs a wire protocol: "
                         f"{', '.join(TARGETS.names(kind='wire'))}")
    return target


@dataclass
class StreamPlan:
    """Every frame of a stream, in order.

    angles:   (N, J) rad, the joint angles of each frame
    units:    (N, J) int, the same in the target's unit (what the controller receives)
    frames:   N byte strings
    segments: (name, first, end) index ranges: approach, gait (each loop), join, end
    """

    profile: Profile
    target: Target
    rate: float
    angles: np.ndarray
    units: np.ndarray
    frames: list[bytes]
    segments: list[tuple[str, int, int]]
    start_pose: np.ndarray
    start_from: str = "home"
    forced: bool = False
    clamped: int = 0
    traj: Trajectory | None = None
    loops: int = 1

    def count(self, name: str) -> int:
        return sum(end - first for seg, first, end in self.segments if seg == name)


def build_plan(traj: Trajectory, profile: Profile, *, loops: int = 1, force: bool = False,
               start_pose: np.ndarray | None = None, start_from: str = "home") -> StreamPlan:
    """Plan the whole stream of ``traj`` (angles (T, J) rad) for ``profile`` (controller as streamed)."""
    from gaitc.targets import calibration

    if len(traj.joints) != len(profile.joints):
        raise InputError(f"the sequence has {len(traj.joints)} joints, profile {profile.name} has "
                         f"{len(profile.joints)}")
    if loops < 1:
        raise InputError(f"--loop must be at least 1, got {loops}")
    _guard_size(len(traj.angles), len(profile.joints), loops, float(traj.rate))
    target = wire_target(profile)
    rate = float(traj.rate)
    gait = np.asarray(traj.angles, dtype=float)
    clamped = 0
    if force:
        inside = calibration.clamp_angles(gait, profile)
        clamped = int(np.count_nonzero(np.abs(inside - gait) > calibration.ANGLE_TOLERANCE))
        gait = inside
    start = safety.home_pose(profile) if start_pose is None else np.asarray(start_pose, dtype=float)
    start = calibration.clamp_angles(start[None, :], profile)[0]
    pieces: list[tuple[str, np.ndarray]] = [("approach", safety.slow_move(start, gait[0], profile, rate)[:-1])]
    for k in range(loops):
        if k:
            pieces.append(("join", safety.slow_move(gait[-1], gait[0], profile, rate)[:-1]))
        pieces.append(("gait", gait))
    pieces.append(("end", safety.end_frames(gait[-1], profile, rate)))
    segments, first = [], 0
    for name, block in pieces:
        segments.append((name, first, first + len(block)))
        first += len(block)
    angles = np.concatenate([block for _, block in pieces], axis=0)
    units, frames = _encode(target, angles, profile, clamp=force)
    return StreamPlan(profile, target, rate, angles, units, frames, segments, start, start_from, force, clamped,
                traj, loops)


def _encode(target: Target, angles: np.ndarray, profile: Profile, clamp: bool) -> tuple[np.ndarray, list[bytes]]:
    """(units (N, J), the N frames) of ``angles`` (N, J) rad on a wire target, the units' range guarded."""
    assert target.to_units is not None and target.encode_frame is not None  # a wire target (wire_target)
    units = np.asarray(target.to_units(angles, profile, clamp=clamp))
    _guard_units(units, profile, target.unit)
    return units, [target.encode_frame(row, profile) for row in units]


def _guard_size(frames: int, joints: int, loops: int, rate: float) -> None:
    """Refuse (before any memory is taken) a stream longer than ``MAX_PLAN_VALUES`` joint values."""
    most = MAX_PLAN_VALUES // max(joints, 1)
    if frames * loops <= most:  # Python ints: no overflow whatever --loop says
        return
    hours = most / rate / 3600
    if loops > 1:
        raise InputError(f"--loop: {loops} loops of {frames} frames are {frames * loops:,} frames; a stream "
                         f"is planned whole before it starts and may have at most {most:,} frames of "
                         f"{joints} joints ({hours:.1f} h at {rate:g} Hz): use --loop {max(1, most // frames)} "
                         "or less")
    raise InputError(f"the sequence has {frames:,} frames of {joints} joints; a stream may have at most "
                     f"{most:,} ({hours:.1f} h at {rate:g} Hz): use a shorter --duration or a lower --rate")


def replan(plan: StreamPlan, start_pose: np.ndarray, start_from: str) -> StreamPlan:
    """The same stream from another start pose (bus servos: where they really are)."""
    assert plan.traj is not None
    return build_plan(plan.traj, plan.profile, loops=plan.loops, force=plan.forced, start_pose=start_pose,
                      start_from=start_from)


def _guard_units(units: np.ndarray, profile: Profile, unit: str) -> None:
    """Last line of defence: every value inside the unit span of its servo's range."""
    from gaitc.targets import calibration

    m = calibration.unit_map(profile, unit)
    bad = (units < m.lo_int) | (units > m.hi_int)
    if bad.any():
        t, j = np.argwhere(bad)[0]
        raise ViolationError(f"frame {t}: joint {profile.joints[j].name} would get {units[t, j]} {unit}, "
                             f"outside {m.lo_int[j]}-{m.hi_int[j]}; nothing was sent")


def line_need(profile: Profile, rate: float, verify: bool = False) -> tuple[float, float, int]:
    """(bytes/s the stream needs, bytes/s the 8N1 line carries, bytes per frame) at ``rate`` Hz."""
    bytes_per_frame = wire_target(profile).bytes_per_frame
    assert bytes_per_frame is not None  # a wire target (wire_target)
    size = int(bytes_per_frame(profile))
    extra = Verifier(profile).query_line_bytes() / INTERVAL if verify and supported(
        profile.controller.protocol) else 0.0
    return size * rate + extra, profile.controller.baud / 10.0, size


def check_line_budget(profile: Profile, rate: float, verify: bool = False) -> None:
    """Refuse (ViolationError, before anything is sent) a rate the line cannot carry, naming the
    highest rate that fits."""
    need, have, size = line_need(profile, rate, verify)
    if need <= have * (1 + 1e-12):
        return
    ctrl = profile.controller
    extra = need - size * rate
    best = max_rate(size, ctrl.baud, extra)
    best_shown = np.floor(best * 10) / 10
    raise ViolationError(
        f"{ctrl.protocol} at {ctrl.baud} baud carries at most {best:.2f} frames/s of {size} bytes"
        f"{' (with --verify queries)' if extra else ''}; {rate:g} Hz needs {need:.0f} B/s of "
        f"{have:.0f}. Refused before sending anything: use --rate {best_shown:g} or less, or a higher --baud"
    )


# ------------------------------------------------------------------------------------------ running


@dataclass
class Result:
    """How a stream ended: ``outcome`` (completed, interrupted, vanished, timeout, controller, io),
    the message for the user, the exit code, and the numbers."""

    outcome: str
    message: str
    exit_code: int
    summary: dict = field(default_factory=dict)
    plan: StreamPlan | None = None


def read_start_pose(transport: Transport, profile: Profile) -> np.ndarray | None:
    """Bus servos: their Present Position as joint angles (J,) rad, or None if any does not answer."""
    from gaitc.protocols import dynamixel as dxl
    from gaitc.targets import calibration

    protocol = profile.controller.protocol
    ticks = []
    for channel in profile.controller.channels:
        if protocol == "dynamixel2":
            status = bus_exchange(transport, dxl.read2(channel, dxl.X_PRESENT_POSITION, 4), protocol)
        else:
            status = bus_exchange(transport, dxl.read1(channel, dxl.AX_PRESENT_POSITION, 2), protocol)
        if status is None or status.error or len(status.params) not in (2, 4):
            return None
        ticks.append(status.value(signed=protocol == "dynamixel2"))
    return calibration.from_units(np.array([ticks], dtype=float), profile, "ticks")[0]


def set_torque(transport: Transport, profile: Profile, on: bool, verify: bool) -> None:
    """Torque on or off on every servo (``safety.torque_packets``); with ``verify`` each Dynamixel
    status packet must come back clean (the other protocols never answer these writes)."""
    protocol = profile.controller.protocol
    for packet in safety.torque_packets(profile, on):
        if not verify or protocol not in safety.BUS_PROTOCOLS:
            transport.write(packet)
            continue
        status = bus_exchange(transport, packet, protocol)
        ident = packet[4] if protocol == "dynamixel2" else packet[2]
        if status is None:
            raise ControllerError(f"servo ID {ident} did not answer the Torque Enable write")
        if status.error:
            from gaitc.stream.verify import describe_dxl_error

            raise ControllerError(f"servo ID {ident} refused Torque Enable: "
                                  f"{describe_dxl_error(protocol, status.error)}")
    if not verify and protocol in safety.BUS_PROTOCOLS:
        transport.read_for(0.02)  # drop the status replies


def run_stream(plan: StreamPlan, transport: Transport, *, verify: bool = False, progress: Progress | None = None,
               stop: Callable[[], bool] = lambda: False, dry_run: bool = False,
               clock: Callable[[], float] = time.perf_counter,
               sleep: Callable[[float], None] = time.sleep) -> Result:
    """Send the plan on ``transport`` and end on a defined state whatever happens.

    stop:  polled between frames (``Interrupts``: a stop signal); its ``signal`` attribute names it
    clock, sleep: the monotonic clock the frames are timed on and how to wait on it (tests pass a
    fake pair, so that no result depends on how busy the machine is)
    """
    profile = plan.profile
    protocol = profile.controller.protocol
    verifier = Verifier(profile) if verify and supported(protocol) and not dry_run else None
    scheduler = Scheduler(plan.rate, clock=clock, sleep=sleep)
    last_sent = [-1]
    extra_bytes = [0]
    progress = progress or Progress(len(plan.frames), plan.rate)
    reader = StatusReader(protocol) if protocol in safety.BUS_PROTOCOLS else None

    def send(data: bytes) -> None:
        transport.write(data)

    def after(k: int) -> None:
        last_sent[0] = k
        progress.frame(scheduler.stats.sent)

    def idle(due: float) -> None:
        now = clock()
        data = transport.read_available()
        if verifier is not None:
            verifier.feed(data, now)
            if verifier.due(now) and due - now > 0.002:
                query = verifier.query_bytes()
                transport.write(query)
                extra_bytes[0] += len(query)
                verifier.sent(now)
        elif reader is not None and data:
            reader.feed(data)  # bus replies nobody asked to check
        progress.idle(clock(), due)

    outcome, message, code = "completed", "", int(ExitCode.OK)
    stop_sent = 0
    aborted = False
    try:
        if protocol in safety.BUS_PROTOCOLS and not dry_run:
            plan = _start_bus(plan, transport, verify, progress)
        elif protocol in safety.TORQUE_ON_PROTOCOLS and not dry_run:
            set_torque(transport, profile, True, False)  # LX-16A: load every servo before its first move
        if profile.controller.torque_after == "off" and protocol not in safety.TORQUE_OFF_PROTOCOLS:
            progress.note(f"torque_after: off has no effect on {protocol}: it cannot stop its pulses, "
                          "so the servos keep holding the last pose")
        with progress, _no_gc():
            scheduler.run(plan.frames, send, idle=idle, after=after, stop=stop)
        if verifier is not None:  # a last look: an error in the final frames must not go unseen
            if not verifier.pending:
                query = verifier.query_bytes()
                transport.write(query)
                extra_bytes[0] += len(query)  # every query's bytes, as the summary's count says
                verifier.sent(clock())
            verifier.wait_reply(transport, clock, sleep)
    except (Stopped, WriteCancelled, KeyboardInterrupt, HardwareError) as exc:
        outcome, code, message = _classify(exc, getattr(stop, "signal", None))
        cut = isinstance(exc, WriteCancelled) and exc.blocked
        aborted = isinstance(exc, Abort) and exc.second
        if isinstance(exc, WriteCancelled) and cut:
            message += f" during a blocked write ({exc.sent} of {exc.size} bytes went out)"
        if outcome == "vanished":
            message += "; no stop state could be sent (the port is gone)"
        elif aborted:
            message += "; aborted by a second signal: no stop state was sent"
        elif last_sent[0] >= 0:
            stop_sent, note, aborted = _send_stop_state(plan, transport, last_sent[0], clock, sleep,
                                                        "timeout" if cut else outcome)
            message += note
    if outcome != "vanished" and not aborted and not dry_run and profile.controller.torque_after == "off" \
            and protocol in safety.TORQUE_OFF_PROTOCOLS:
        if transport.cancelled:  # a signal came before any frame
            transport.resume(STOP_WRITE_TIMEOUT)
        try:
            set_torque(transport, profile, False, False)
        except (KeyboardInterrupt, WriteCancelled):
            message += "; torque off was cut short by a second signal"
        except HardwareError as exc:
            if outcome == "completed":
                outcome, code, message = _classify(exc)
            message += f"; torque could not be switched off: {exc}" if message != str(exc) else \
                "; torque could not be switched off"
    stats = scheduler.stats.to_dict()
    summary = _summary(plan, transport, stats, outcome, message, verify, verifier, last_sent[0], stop_sent,
                       extra_bytes[0], dry_run)
    return Result(outcome, message, code, summary, plan)


@contextlib.contextmanager
def _no_gc():
    """No cyclic garbage collection while frames are timed (a collection can take milliseconds)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _start_bus(plan: StreamPlan, transport: Transport, verify: bool, progress: Progress) -> StreamPlan:
    """Bus servos: torque on, then plan the approach from where the servos really are."""
    set_torque(transport, plan.profile, True, verify)
    pose = read_start_pose(transport, plan.profile)
    if pose is None:
        progress.note("could not read the servos' present positions: starting from home")
        return plan
    plan = replan(plan, pose, "present position")
    progress.total = len(plan.frames)
    return plan


def _classify(exc: BaseException, signal_name: str | None = None) -> tuple[str, int, str]:
    """(outcome, exit code, message) of what ended a stream early; a stop signal exits 128 + its
    number (130 SIGINT, 143 SIGTERM, 129 SIGHUP, 131 SIGQUIT)."""
    if isinstance(exc, (Stopped, WriteCancelled, KeyboardInterrupt)):
        reason = exc.reason if isinstance(exc, Stopped) else exc.signal if isinstance(exc, Abort) else ""
        reason = reason or signal_name or ""
        return "interrupted", exit_code(reason), "interrupted" + (f" ({reason})" if reason else "")
    if isinstance(exc, ControllerError):
        return "controller", int(ExitCode.HARDWARE), str(exc)
    if isinstance(exc, TransportError):
        return exc.kind, int(ExitCode.HARDWARE), str(exc)
    return "io", int(ExitCode.HARDWARE), str(exc)


def _send_stop_state(plan: StreamPlan, transport: Transport, last: int, clock: Callable[[], float],
                     sleep: Callable[[float], None], outcome: str) -> tuple[int, str, bool]:
    """The defined end after a failure: hold the last pose (sent again) or go home slowly.
    Returns (frames sent, the note for the message, whether a second signal aborted it). ``outcome``
    ``timeout``: the line was stuck (a write timed out or a signal cut it), so its queued output is
    dropped first."""
    profile = plan.profile
    # a stop signal refused writes from the moment it came
    transport.resume(STOP_WRITE_TIMEOUT if outcome == "timeout" else None)
    if outcome == "timeout":
        transport.discard_output()
        if profile.controller.protocol == "ssc32":
            plan_prefix = b"\x1b"  # ESC cancels a command line cut short by the timeout
            try:
                transport.write(plan_prefix)
            except HardwareError:
                return 0, "; the stop state could not be sent", False
            except (KeyboardInterrupt, WriteCancelled):
                return 0, "; the stop state was cut short by a second signal", True
    angles = safety.stop_frames(plan.angles[last], profile, plan.rate)
    _, frames = _encode(plan.target, angles, profile, clamp=True)
    scheduler = Scheduler(plan.rate, clock=clock, sleep=sleep)
    state = "going home" if profile.controller.end == "home" else "holding the last pose"
    try:
        scheduler.run(frames, lambda b: transport.write(b))
    except (KeyboardInterrupt, WriteCancelled):
        return scheduler.stats.sent, f"; stop state ({state}) cut short by a second signal", True
    except HardwareError as exc:
        return scheduler.stats.sent, f"; the stop state ({state}) could not be sent: {exc}", False
    return scheduler.stats.sent, f"; stop state sent ({state}, {scheduler.stats.sent} frame(s))", False


def _summary(plan: StreamPlan, transport: Transport, stats: dict, outcome: str, message: str, verify: bool,
             verifier: Verifier | None, last: int, stop_sent: int, extra_bytes: int, dry_run: bool) -> dict:
    ctrl = plan.profile.controller
    need, have, size = line_need(plan.profile, plan.rate, verify)
    gait_sent = sum(max(0, min(end, last + 1) - first) for name, first, end in plan.segments if name == "gait")
    return {
        "ok": outcome == "completed",
        "outcome": outcome,
        "message": message or "completed",
        "port": transport.name,
        "dry_run": dry_run,
        "protocol": ctrl.protocol,
        "baud": ctrl.baud,
        "bytes_per_frame": size,
        "line_use": round(need / have, 4),
        "forced": plan.forced,
        "clamped_samples": plan.clamped,
        "start_from": plan.start_from,
        "end": ctrl.end,
        "torque_after": ctrl.torque_after if ctrl.protocol in safety.TORQUE_OFF_PROTOCOLS else None,
        "segments": [[name, first, end] for name, first, end in plan.segments],
        "approach_frames": plan.count("approach"),
        "gait_frames": plan.count("gait"),
        "end_frames": plan.count("end"),
        "last_frame_index": last,
        "gait_frames_sent": gait_sent,
        "stop_frames_sent": stop_sent,
        **stats,
        "other_bytes": extra_bytes,
        "verify": None if not verify else {
            "supported": supported(ctrl.protocol),
            "queries": verifier.queries if verifier else 0,
            "replies": verifier.replies if verifier else 0,
        },
    }

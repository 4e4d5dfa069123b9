"""Stop signals while streaming: SIGINT, SIGTERM, SIGHUP and SIGQUIT all end on the defined stop state
with a summary and exit 128 + the signal's number; before the port is open they end at once with
nothing sent; an interrupt ends a write blocked on a line nobody drains; a second signal aborts.

The exit codes are the Unix convention, 128 + the number from the ``signal`` module (on Linux:
SIGHUP 1, SIGINT 2, SIGQUIT 3, SIGTERM 15). In-process runs use a fake clock (``FakeClock``) and
fake lines; the subprocess runs stream into a virtual controller served by a thread of the test
(``ThreadEmulator``), so a test sends its signal only once frames have demonstrably arrived.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import signal
import struct
import subprocess
import sys
import termios
import time
import tty
from pathlib import Path

import numpy as np
import pytest

from gaitc.errors import HardwareError
from gaitc.files.profile import load_profile
from gaitc.stream import safety, session
from gaitc.stream.signals import STOP_SIGNALS, Abort, Interrupts, exit_code
from gaitc.stream.transport import TransportError, WriteCancelled
from tests.helpers import FakeClock, ThreadEmulator, run_cli, trajectory_of, with_controller
from tests.test_stream_e2e import ENV, assert_within_range, per_channel, write_sequence

pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs pseudo-terminals")

SIGNALS = ["SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT"]


def test_exit_codes_are_128_plus_the_signal_number() -> None:
    assert [s.name for s in STOP_SIGNALS] == SIGNALS
    assert {name: exit_code(name) for name in SIGNALS} == {
        name: 128 + int(getattr(signal, name)) for name in SIGNALS}
    if sys.platform.startswith("linux"):
        assert [exit_code(n) for n in SIGNALS] == [130, 143, 129, 131]
    assert exit_code(None) == 130  # a stop asked for without a signal (in-process) is an interrupt


@pytest.mark.parametrize("name", SIGNALS)
def test_interrupts_phases(name: str) -> None:
    signum = getattr(signal, name)
    cancels: list[int] = []
    with Interrupts() as stop:
        # before the port is open: at once
        with pytest.raises(Abort) as exc:
            os.kill(os.getpid(), signum)
            time.sleep(1)  # the handler runs before this returns
        assert exc.value.signal == name and not exc.value.second
    with Interrupts() as stop:
        stop.arm(lambda: cancels.append(1))
        os.kill(os.getpid(), signum)
        assert stop() and stop.signal == name and cancels == [1]  # recorded, the blocked write cancelled
        with pytest.raises(Abort) as exc:
            os.kill(os.getpid(), signal.SIGINT)  # any second one: abort
            time.sleep(1)
        assert exc.value.second and exc.value.signal == name  # named after the first
        stop.settle()
        os.kill(os.getpid(), signum)  # the summary is being printed: only recorded
    assert signal.getsignal(signum) is not stop._handler  # handlers restored


# --------------------------------------------------------------------------------------------------
# in process: a line that never drains


class StuckLine:
    """A line that takes ``take`` writes, then blocks: the next write takes 3 bytes and then waits (on
    the fake clock) for ``cancel_write`` or ``write_timeout``. ``signals``: (fake seconds into the
    block, signal) delivered to this process while it waits, as a user's Ctrl-C would be."""

    name = "stuck"

    def __init__(self, fake: FakeClock, take: int, signals: list[tuple[float, int]],
                 write_timeout: float = 30.0) -> None:
        self.fake = fake
        self.take = take
        self.signals = list(signals)
        self.write_timeout = write_timeout
        self.cancelled = False
        self.writes: list[bytes] = []
        self.blocks: list[tuple[float, str]] = []  # (fake seconds blocked, how it ended)
        self.discarded = 0
        self.resumed: list[float | None] = []

    def write(self, data: bytes) -> None:
        if self.cancelled:
            raise WriteCancelled(0, len(data))
        if len(self.writes) < self.take:
            self.writes.append(bytes(data))
            return
        self.writes.append(bytes(data[:3]))
        start = self.fake.now
        pending = list(self.signals)
        while True:
            waited = self.fake.now - start
            while pending and waited >= pending[0][0]:
                os.kill(os.getpid(), pending.pop(0)[1])  # the handler may raise (a second signal)
            if self.cancelled:
                self.blocks.append((waited, "cancel"))
                raise WriteCancelled(3, len(data), blocked=True)
            if waited >= self.write_timeout:
                self.blocks.append((waited, "timeout"))
                raise TransportError("timeout", "write timeout on stuck: the controller stopped taking bytes")
            self.fake.sleep(0.01)

    def cancel_write(self) -> None:
        self.cancelled = True

    def resume(self, write_timeout: float | None = None) -> None:
        self.cancelled = False
        self.take = 10**9  # the stuck output was dropped: the line takes bytes again
        self.resumed.append(write_timeout)
        if write_timeout is not None:
            self.write_timeout = write_timeout
        self.signals = []

    def read_available(self) -> bytes:
        return b""

    def read_for(self, seconds: float, until: int | None = None) -> bytes:
        return b""

    def discard_output(self) -> None:
        self.discarded += 1


def _plan(profile, frames: int = 100, rate: float = 50.0):
    angles = np.tile(np.linspace(0.05, 0.2, len(profile.joints)), (frames, 1))
    angles[:, 0] += np.linspace(0, 0.3, frames)
    return session.build_plan(trajectory_of(profile, angles, rate), profile)


@pytest.fixture(scope="module")
def maestro_off():
    return with_controller(load_profile("chen2007-spatial"), protocol="maestro", baud=115200, torque_after="off")


@pytest.mark.parametrize("name", SIGNALS)
def test_an_interrupt_ends_a_blocked_write_at_once(maestro_off, name: str) -> None:
    fake = FakeClock()
    plan = _plan(maestro_off)
    take = 30
    line = StuckLine(fake, take, [(0.5, getattr(signal, name))], write_timeout=30.0)
    with Interrupts() as stop:
        stop.arm(line.cancel_write)
        result = session.run_stream(plan, line, stop=stop, clock=fake.clock, sleep=fake.sleep)
    # the write ended when the signal came (0.5 s into the block), not at the 30 s write timeout
    assert line.blocks[0][1] == "cancel" and line.blocks[0][0] == pytest.approx(0.5, abs=0.02)
    assert result.outcome == "interrupted" and result.exit_code == 128 + int(getattr(signal, name))
    assert f"interrupted ({name}) during a blocked write (3 of {len(plan.frames[take])} bytes went out)" \
        in result.message
    # the stuck output is dropped, the stop state gets a short try: the last whole frame again, then
    # the pulses off (torque_after: off), and nothing else
    assert line.discarded == 1 and line.resumed[0] == session.STOP_WRITE_TIMEOUT
    off = safety.torque_packets(maestro_off, False)
    assert line.writes == [*plan.frames[:take], plan.frames[take][:3], plan.frames[take - 1], *off]
    assert result.summary["frames_sent"] == take and result.summary["stop_frames_sent"] == 1
    assert "stop state sent (holding the last pose, 1 frame(s))" in result.message


def test_a_second_signal_aborts_the_stop_state_at_once(maestro_off) -> None:
    fake = FakeClock()
    plan = _plan(maestro_off)

    class StuckTwice(StuckLine):
        def resume(self, write_timeout: float | None = None) -> None:
            super().resume(30.0)  # the stop state blocks as long as the first write could
            self.take = len(self.writes)  # and blocks at once
            self.signals = [(0.2, signal.SIGINT)]

    line = StuckTwice(fake, 20, [(0.5, signal.SIGTERM)])
    with Interrupts() as stop:
        stop.arm(line.cancel_write)
        result = session.run_stream(plan, line, stop=stop, clock=fake.clock, sleep=fake.sleep)
    assert [how for _, how in line.blocks] == ["cancel"]  # the second block ended by the abort, not a timeout
    assert result.exit_code == 143  # named after the first signal
    assert "stop state (holding the last pose) cut short by a second signal" in result.message
    assert not any(w in safety.torque_packets(maestro_off, False) for w in line.writes)  # nothing after


def test_a_second_signal_in_the_frames_sends_nothing_more(maestro_off) -> None:
    """A line that cannot be cancelled (socket://): the first signal waits for the write, the second aborts."""
    fake = FakeClock()
    plan = _plan(maestro_off)

    class Uncancellable(StuckLine):
        def cancel_write(self) -> None:
            pass

    line = Uncancellable(fake, 20, [(0.5, signal.SIGTERM), (1.0, signal.SIGINT)])
    with Interrupts() as stop:
        stop.arm(line.cancel_write)
        result = session.run_stream(plan, line, stop=stop, clock=fake.clock, sleep=fake.sleep)
    assert line.blocks == []  # ended by neither cancel nor timeout: by the abort
    assert result.outcome == "interrupted" and result.exit_code == 143
    assert "aborted by a second signal: no stop state was sent" in result.message
    assert len(line.writes) == 21


# --------------------------------------------------------------------------------------------------
# before the port is open


@pytest.mark.parametrize("as_json", [False, True])
def test_a_signal_before_the_port_opens_ends_at_once(monkeypatch, tmp_path: Path, as_json: bool) -> None:
    from gaitc.stream import transport

    seq = tmp_path / "seq.csv"
    write_sequence(seq, load_profile("chen2007-spatial"), 30, 1.0)
    opened: list[str] = []

    def open_port(url: str, baud: int, *, write_timeout: float = 1.0):
        os.kill(os.getpid(), signal.SIGTERM)  # the user's SIGTERM, while the port is being opened
        opened.append(url)  # never reached: the handler raised
        raise AssertionError("the signal did not end the stream")

    monkeypatch.setattr(transport, "open_port", open_port)
    before = signal.getsignal(signal.SIGTERM)
    code, out, err = run_cli(["stream", str(seq), "--port", "/dev/ttyFAKE", "--profile", "chen2007-spatial",
                              *(["--json"] if as_json else [])])
    assert code == 143, err
    assert not opened
    if as_json:
        got = json.loads(out)
        assert got["outcome"] == "interrupted" and got["signal"] == "SIGTERM" and got["frames_sent"] == 0
    else:
        assert "stream stopped: interrupted (SIGTERM) before streaming began; nothing was sent" in err
    assert "Traceback" not in err and "internal error" not in err
    assert signal.getsignal(signal.SIGTERM) is before  # handlers restored


# --------------------------------------------------------------------------------------------------
# real processes, real ptys


def _start(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "gaitc", "stream", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=ENV)


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP", "SIGQUIT"])
def test_signals_mid_stream_stop_like_ctrl_c(tmp_path: Path, name: str) -> None:
    profile = load_profile("chen2007-spatial")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 50, 20.0)
    emu = ThreadEmulator("maestro", profile)
    try:
        proc = _start(str(seq), "--port", emu.port, "--profile", "chen2007-spatial", "--protocol", "maestro",
                      "--baud", "115200")
        emu.wait_for(lambda: emu.controller.stats.frames >= 5 or proc.poll() is not None, "frames to arrive")
        proc.send_signal(getattr(signal, name))
        out, err = proc.communicate(timeout=30)
    finally:
        emu.stop()
    assert proc.returncode == 128 + int(getattr(signal, name)), err
    assert "Traceback" not in err
    found = re.search(rf"interrupted \({name}\); stop state sent \(holding the last pose, 1 frame\(s\)\); "
                      r"(\d+) of (\d+) frames sent", err)
    assert found, err
    sent = int(found.group(1))
    assert "frames sent" in out and "interrupted" in out  # the summary table came too
    assert_within_range(emu.controller.summary())
    got = per_channel(emu.rows(), list(profile.controller.channels))
    assert 5 <= sent < int(found.group(2)) and len(got) == sent + 1  # every frame whole, then the stop state
    np.testing.assert_array_equal(got[-1], got[sent - 1])  # the record ends holding the last pose


def _queued(master: int) -> int:
    return struct.unpack("i", fcntl.ioctl(master, termios.FIONREAD, b"\0\0\0\0"))[0]


def _blocked_in_select(pid: int) -> bool | None:
    """Whether ``pid`` sleeps in select/poll (Linux /proc/PID/wchan); None where that cannot be read."""
    try:
        return "poll_schedule_timeout" in Path(f"/proc/{pid}/wchan").read_text()
    except OSError:
        return None


def test_ctrl_c_ends_a_write_blocked_on_a_full_line(tmp_path: Path) -> None:
    """Nobody reads the pty: the stream's writes fill it and block; Ctrl-C must end the stream at once,
    not after --write-timeout (30 s here). The bound asserted (10 s) is generous for a busy machine."""
    profile = load_profile("dynamixel-x-snake")
    seq = tmp_path / "seq.csv"
    write_sequence(seq, profile, 1000, 3.0)  # 34 B frames at 1000 Hz fill the pty (about 19 kB) in 0.6 s
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        proc = _start(str(seq), "--port", os.ttyname(slave), "--profile", "dynamixel-x-snake",
                      "--write-timeout", "30")
        end = time.monotonic() + 60
        while _queued(master) < 4000:  # the line is full ...
            assert time.monotonic() < end and proc.poll() is None, proc.stderr.read() if proc.poll() else ""
            time.sleep(0.02)
        seen = 0
        while seen < 25:  # ... and the stream sits in select() on it for 0.5 s (or 3 s where /proc cannot tell)
            blocked = _blocked_in_select(proc.pid)
            seen = seen + 1 if blocked or blocked is None else 0
            assert time.monotonic() < end, "the stream never blocked"
            time.sleep(0.12 if blocked is None else 0.02)
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=40)
        took = time.monotonic() - t0
    finally:
        os.close(master)
        os.close(slave)
    assert proc.returncode == 130, err
    assert took < 10, f"the interrupt took {took:.1f} s to end a blocked write"
    assert re.search(r"interrupted \(SIGINT\) during a blocked write \(\d+ of \d+ bytes went out\)", err), err
    assert "Traceback" not in err


def test_transport_cancel_ends_a_blocked_write() -> None:
    """The real transport on a pty nobody reads: cancel_write (what the handler calls) ends the blocked
    write, reports what went out, refuses further writes until resume, and resume drops the wake-up."""
    import threading

    from gaitc.stream.transport import open_port

    master, slave = os.openpty()
    tty.setraw(slave)
    port = open_port(os.ttyname(slave), 115200, write_timeout=30.0)
    try:
        timer = threading.Timer(0.3, port.cancel_write)  # from another thread, as good as a handler
        timer.start()
        with pytest.raises(WriteCancelled) as exc:
            port.write(bytes(1_000_000))
        assert exc.value.blocked and 0 < exc.value.sent < 1_000_000
        with pytest.raises(WriteCancelled):
            port.write(b"x")
        port.resume(0.05)
        with pytest.raises(HardwareError, match="write timeout"):  # not cut by the old wake-up: timed out
            port.write(bytes(100_000))
    finally:
        port.close()
        os.close(master)
        os.close(slave)

"""The pseudo-terminal a virtual controller listens on, and the loop that feeds it.

``serve`` opens a pty pair (``os.openpty``, slave in raw mode), reports the slave's path (that is
the "serial port" a host opens), and passes every byte the host writes to the controller, writing
back its replies. It keeps its own handle on the slave, so a host may open and close the port as
often as it likes. It stops on a stop signal (SIGINT, SIGTERM, SIGHUP, SIGQUIT), on a frame or time
limit, or when a ``close`` fault fires (it then closes the pty, which a host sees as an unplugged
adapter: EIO on its next write).

A pty has no baud rate: bytes arrive as fast as the host writes them. Replies are sent at once (a
real Dynamixel waits its Return Delay Time, 500 us by default).
"""

from __future__ import annotations

import contextlib
import errno
import os
import select
import signal
import time
import tty
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from gaitc.emulate.controller import VirtualController
from gaitc.errors import HardwareError


@dataclass
class Session:
    """What happened: the pty path, why it stopped, how long it ran (s)."""

    port: str
    stopped_by: str = ""
    seconds: float = 0.0
    replies_dropped: int = 0


def _make_link(link: Path, target: str) -> None:
    tmp = link.with_name(f".{link.name}.{os.getpid()}.tmp")
    with contextlib.suppress(FileNotFoundError):
        tmp.unlink()
    os.symlink(target, tmp)
    os.replace(tmp, link)


@contextlib.contextmanager
def stop_signals() -> Iterator[list[str]]:
    """The stop signals (``gaitc.stream.signals.STOP_SIGNALS``: SIGINT, SIGTERM, SIGHUP, SIGQUIT) append
    their name to the yielded list instead of killing the process, until the block ends (so a signal
    that comes while the record is being written changes nothing)."""
    from gaitc.stream.signals import STOP_SIGNALS

    stop: list[str] = []

    def on_signal(signum: int, _frame: object) -> None:
        stop.append(signal.Signals(signum).name)

    old = {}
    for s in STOP_SIGNALS:
        with contextlib.suppress(ValueError):  # not the main thread (in-process tests): no handlers
            old[s] = signal.signal(s, on_signal)
    try:
        yield stop
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


def serve(
    controller: VirtualController,
    *,
    on_ready: Callable[[str], None],
    frames: int | None = None,
    seconds: float | None = None,
    link: Path | None = None,
    clock: Callable[[], float] = time.monotonic,
    stop: list[str] | None = None,
) -> Session:
    """Run ``controller`` on a fresh pty until a stop condition; returns the session facts.

    on_ready: called once with the slave's path, before the first byte is read
    frames:   stop once the controller has counted this many whole frames
    seconds:  stop after this long (from the start)
    link:     also make a symlink to the pty at this path (removed at the end)
    stop:     a list that signal handlers append to (``stop_signals``); None: handle the stop signals
              only while serving
    """
    if stop is None:
        with stop_signals() as own:
            return serve(controller, on_ready=on_ready, frames=frames, seconds=seconds, link=link,
                         clock=clock, stop=own)
    try:
        master, slave = os.openpty()
    except OSError as exc:
        raise HardwareError(f"cannot open a pseudo-terminal: {exc.strerror}") from None
    tty.setraw(slave)
    os.set_blocking(master, False)
    path = os.ttyname(slave)
    session = Session(port=path)
    t0 = clock()
    try:
        if link is not None:
            _make_link(link, path)
        on_ready(path)
        session.stopped_by = _loop(controller, master, session, stop, frames, seconds, t0, clock)
    finally:
        session.seconds = clock() - t0
        if link is not None:
            with contextlib.suppress(OSError):
                if link.is_symlink():
                    link.unlink()
        for fd in (master, slave):
            with contextlib.suppress(OSError):
                os.close(fd)
    return session


def _loop(controller: VirtualController, master: int, session: Session, stop: list[str],
          frames: int | None, seconds: float | None, t0: float, clock: Callable[[], float]) -> str:
    while True:
        if stop:
            if not controller.stalled:
                _drain(controller, master, session, t0, clock)
            return stop[0]
        if frames is not None and controller.stats.frames >= frames:
            return f"frames limit ({frames})"
        now = clock()
        if seconds is not None and now - t0 >= seconds:
            return f"time limit ({seconds:g} s)"
        wait = 0.05 if seconds is None else max(0.0, min(0.05, t0 + seconds - now))
        if controller.stalled:
            time.sleep(wait)  # a stalled controller reads nothing: the host's writes pile up
            continue
        try:
            ready, _, _ = select.select([master], [], [], wait)
        except InterruptedError:
            continue
        if ready and not _read_once(controller, master, session, t0, clock):
            return "port closed"
        if controller.closed:
            return "fault: closed the port"


def _read_once(controller: VirtualController, master: int, session: Session, t0: float,
               clock: Callable[[], float]) -> bool:
    try:
        data = os.read(master, 65536)
    except BlockingIOError:
        return True
    except OSError as exc:
        if exc.errno == errno.EIO:  # cannot happen while we hold the slave; treat as closed
            return False
        raise
    if not data:
        return False
    reply = controller.receive(data, clock() - t0)
    if reply and not controller.closed:
        try:
            os.write(master, reply)
        except BlockingIOError:  # the host does not read its replies and its buffer is full
            session.replies_dropped += 1
    return True


def _drain(controller: VirtualController, master: int, session: Session, t0: float,
           clock: Callable[[], float]) -> None:
    """Take whatever the host wrote before the stop, so the record is complete."""
    for _ in range(1000):
        ready, _, _ = select.select([master], [], [], 0)
        if not ready or not _read_once(controller, master, session, t0, clock) or controller.closed:
            return

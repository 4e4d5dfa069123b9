"""The serial line: any pyserial URL, every failure turned into a ``TransportError`` with a clear message.

Ports are always opened through ``serial.serial_for_url``, so a device path (``/dev/ttyUSB0``,
``COM3``), a pseudo-terminal of ``gaitc emulate``, ``loop://``, ``socket://host:port``,
``rfc2217://`` and ``spy://`` (logs the traffic) all work the same way. ``NullTransport`` is the
``--dry-run`` line: it takes every byte and answers nothing.

``TransportError.kind`` says what went wrong: ``missing`` (no such port), ``permission``, ``busy``
(another program has it), ``open`` (any other failure to open), ``vanished`` (unplugged or closed
under us), ``timeout`` (a write did not complete in time: the controller stopped taking bytes), ``io``.

A write blocked on a line that is not drained can be ended at once with ``cancel_write`` (a stop
signal's handler calls it): the write returns what went out and raises ``WriteCancelled``; every
later write is refused the same way until ``resume``. A write that is not blocked is never cut:
the cancel is looked at only while the line takes no more bytes, so a frame is cut only when the
controller has stopped draining the line. Devices and ptys (pyserial's plain POSIX port) are written
here, non-blocking, with a wake-up pipe for the cancel, so the bytes that went out are counted
exactly; other ports use pyserial's ``cancel_write`` where they have one (``spy://``), and the rest
(``socket://``, ``rfc2217://``, ``loop://``) finish or time out the write in progress and refuse
the next one.
"""

from __future__ import annotations

import contextlib
import errno
import os
import select
import time
from typing import Any, Protocol

from gaitc.errors import HardwareError, InputError

PORTS_HINT = "`gaitc ports` lists the serial ports of this machine"
MAX_WRITE_TIMEOUT = 600.0  # s: --write-timeout bounds (a larger value is "never", which no stream wants)
MIN_WRITE_TIMEOUT = 0.001
BAUD_RANGE = (110, 4_500_000)  # the standard rates: 110 baud up to Dynamixel X's 4.5 Mbaud


class WriteCancelled(Exception):
    """A write was ended by ``cancel_write`` (a stop signal); ``sent`` of ``size`` bytes went out.
    ``blocked``: the line had stopped taking bytes (else the cancel came before the write began)."""

    def __init__(self, sent: int, size: int, blocked: bool = False) -> None:
        self.sent = sent
        self.size = size
        self.blocked = blocked
        super().__init__(f"write cancelled after {sent} of {size} bytes")


class TransportError(HardwareError):
    """A hardware/transport failure (exit code 3); ``kind`` classifies it (see the module doc)."""

    def __init__(self, kind: str, message: str) -> None:
        self.kind = kind
        super().__init__(message)


class Transport(Protocol):
    """What streaming needs from a line (``SerialTransport``, ``NullTransport`` and the tests' lines).

    cancelled: a ``cancel_write`` came and no ``resume`` since (every write is refused meanwhile)
    """

    name: str
    cancelled: bool

    def write(self, data: bytes) -> None: ...

    def cancel_write(self) -> None: ...

    def resume(self, write_timeout: float | None = None) -> None: ...

    def read_available(self) -> bytes: ...

    def read_for(self, seconds: float, until: int | None = None) -> bytes: ...

    def discard_output(self) -> None: ...

    def close(self) -> None: ...


def _open_error(url: str, exc: BaseException) -> TransportError:
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code is None:  # pyserial puts the OS error inside its message
        for name in ("ENOENT", "EACCES", "EPERM", "EBUSY", "ENXIO", "ENODEV", "ECONNREFUSED"):
            num = getattr(errno, name)
            if f"[Errno {num}]" in text:
                code = num
                break
    if code == errno.ENOENT:
        return TransportError("missing", f"port {url} does not exist ({PORTS_HINT})")
    if code in (errno.EACCES, errno.EPERM):
        return TransportError("permission", f"permission denied opening {url}: this user may not use "
                              "the port (on Linux, join the 'dialout' group and log in again)")
    if code == errno.EBUSY or "exclusively lock" in text:
        return TransportError("busy", f"port {url} is busy: another program has it open")
    if code in (errno.ENXIO, errno.ENODEV):
        return TransportError("missing", f"port {url} has no device behind it (unplugged?) ({PORTS_HINT})")
    if code == errno.ECONNREFUSED:
        return TransportError("open", f"cannot connect to {url}: connection refused")
    return TransportError("open", f"cannot open port {url}: {text}")


def _io_error(url: str, exc: BaseException, doing: str) -> TransportError:
    import serial

    if isinstance(exc, serial.SerialTimeoutException):
        return TransportError("timeout", f"write timeout on {url}: the controller stopped taking bytes")
    code = getattr(exc, "errno", None)
    text = str(exc)
    gone = (errno.EIO, errno.ENXIO, errno.ENODEV, errno.EBADF, errno.EPIPE, errno.ECONNRESET)
    if code in gone or any(f"[Errno {c}]" in text for c in gone) or "disconnected" in text \
            or "Attempting to use a port that is not open" in text or "returned no data" in text:
        return TransportError("vanished", f"port {url} went away while {doing} (unplugged or closed)")
    return TransportError("io", f"serial error on {url} while {doing}: {text}")


class SerialTransport:
    """A pyserial port: 8N1 at ``baud``, non-blocking reads, writes bounded by ``write_timeout`` s."""

    def __init__(self, url: str, baud: int, *, write_timeout: float = 1.0, exclusive: bool = True) -> None:
        import serial

        self.name = url
        self.write_timeout = write_timeout
        self.cancelled = False
        self._writing = False
        kwargs: dict[str, Any] = {"baudrate": baud, "timeout": 0, "write_timeout": write_timeout}
        if exclusive and "://" not in url:
            kwargs["exclusive"] = True
        try:
            self._port = serial.serial_for_url(url, **kwargs)
        except ValueError as exc:  # a bad URL or setting: the user's input, not the hardware
            raise InputError(f"--port {url}: {exc}") from None
        except (serial.SerialException, OSError) as exc:
            raise _open_error(url, exc) from None
        self._fd = self._own_fd()
        self._wake = os.pipe() if self._fd is not None else None
        if self._wake is not None:
            for end in self._wake:
                os.set_blocking(end, False)

    def _own_fd(self) -> int | None:
        """The port's descriptor when its write is pyserial's plain POSIX one (devices, ptys)."""
        try:
            from serial import serialposix
        except ImportError:  # not a POSIX system
            return None
        if type(self._port).write is not serialposix.Serial.write:
            return None
        try:
            fd = self._port.fileno()
            os.set_blocking(fd, False)
        except (OSError, ValueError, AttributeError):
            return None
        return fd

    def write(self, data: bytes) -> None:
        """Write all of ``data``; a ``timeout`` TransportError if it does not go in time,
        ``WriteCancelled`` if ``cancel_write`` ended it (or came before it)."""
        import serial

        if self.cancelled:
            raise WriteCancelled(0, len(data))
        if self._fd is not None:
            self._write_fd(bytes(data))
            return
        self._writing = True
        try:
            n = self._port.write(data)
        except (serial.SerialException, OSError, ValueError, TypeError) as exc:
            raise _io_error(self.name, exc, "writing") from None
        finally:
            self._writing = False
        if n is not None and n != len(data):
            if self.cancelled:
                raise WriteCancelled(n, len(data), blocked=True)
            raise TransportError("timeout", f"write timeout on {self.name}: {n} of {len(data)} bytes went out")

    def _write_fd(self, data: bytes) -> None:
        """Non-blocking writes with ``select`` in between, until all of ``data`` went, the write
        timeout ran out (counted from the first moment the line took no more), or a cancel came."""
        view, sent, size = memoryview(data), 0, len(data)
        deadline = None
        assert self._fd is not None and self._wake is not None
        while True:
            try:
                sent += os.write(self._fd, view[sent:])
            except BlockingIOError:
                pass
            except OSError as exc:
                raise _io_error(self.name, exc, "writing") from None
            if sent >= size:
                return
            if self.cancelled:
                raise WriteCancelled(sent, size, blocked=True)
            now = time.monotonic()
            deadline = now + self.write_timeout if deadline is None else deadline
            if now >= deadline:
                raise TransportError("timeout", f"write timeout on {self.name}: the controller stopped taking "
                                     f"bytes ({sent} of {size} bytes went out)")
            try:
                woken, _, _ = select.select([self._wake[0]], [self._fd], [], deadline - now)
            except (OSError, ValueError) as exc:
                raise _io_error(self.name, exc, "writing") from None
            if woken:
                self._drain_wake()

    def _drain_wake(self) -> None:
        if self._wake is not None:
            with contextlib.suppress(OSError):
                os.read(self._wake[0], 1000)

    def cancel_write(self) -> None:
        """End a blocked write now (safe to call from a signal handler); refuse the next writes."""
        self.cancelled = True
        if self._wake is not None:
            with contextlib.suppress(OSError):
                os.write(self._wake[1], b"x")
            return
        cancel = getattr(self._port, "cancel_write", None)
        if self._writing and cancel is not None:
            with contextlib.suppress(Exception):
                cancel()

    def resume(self, write_timeout: float | None = None) -> None:
        """Accept writes again after ``cancel_write`` (with a new ``write_timeout`` where given)."""
        self.cancelled = False
        self._drain_wake()
        pipe = getattr(self._port, "pipe_abort_write_r", None)  # pyserial's: a cancel that found no write
        if pipe is not None and self._wake is None:
            with contextlib.suppress(OSError):
                os.read(pipe, 1000)
        if write_timeout is not None:
            self.write_timeout = write_timeout
            with contextlib.suppress(Exception):
                self._port.write_timeout = write_timeout

    def read_available(self) -> bytes:
        """Whatever has arrived, without waiting."""
        import serial

        try:
            waiting = self._port.in_waiting
            return self._port.read(waiting) if waiting else b""
        except (serial.SerialException, OSError, ValueError, TypeError) as exc:
            raise _io_error(self.name, exc, "reading") from None

    def read_for(self, seconds: float, until: int | None = None) -> bytes:
        """Read for up to ``seconds`` (or until ``until`` bytes have come)."""
        end = time.monotonic() + seconds
        buf = bytearray()
        while time.monotonic() < end and (until is None or len(buf) < until):
            chunk = self.read_available()
            if chunk:
                buf += chunk
            else:
                time.sleep(0.0005)
        return bytes(buf)

    def discard_output(self) -> None:
        """Drop bytes still queued for output (after a write timeout, before the stop state)."""
        with contextlib.suppress(Exception):  # best effort on a line that already failed
            self._port.reset_output_buffer()

    def close(self) -> None:
        with contextlib.suppress(Exception):  # closing a vanished port may fail; nothing to do then
            self._port.close()
        for end in self._wake or ():
            with contextlib.suppress(OSError):
                os.close(end)
        self._wake = None


class NullTransport:
    """The ``--dry-run`` line: counts what it is given, sends nothing, never answers."""

    cancelled = False

    def __init__(self) -> None:
        self.name = "(dry run)"
        self.bytes = 0

    def write(self, data: bytes) -> None:
        self.bytes += len(data)

    def cancel_write(self) -> None:
        pass

    def resume(self, write_timeout: float | None = None) -> None:
        pass

    def read_available(self) -> bytes:
        return b""

    def read_for(self, seconds: float, until: int | None = None) -> bytes:
        return b""

    def discard_output(self) -> None:
        pass

    def close(self) -> None:
        pass


def open_port(url: str, baud: int, *, write_timeout: float = 1.0) -> SerialTransport:
    """Open ``url`` at ``baud`` 8N1 (see ``SerialTransport``)."""
    if not url or not url.strip():
        raise InputError("--port needs a port, e.g. /dev/ttyUSB0, COM3 or loop://")
    return SerialTransport(url, baud, write_timeout=write_timeout)


def check_write_timeout(seconds: float, option: str = "--write-timeout") -> float:
    """``seconds`` if it is a usable write timeout, else an InputError naming ``option`` and the bounds."""
    if not MIN_WRITE_TIMEOUT <= seconds <= MAX_WRITE_TIMEOUT:  # also refuses NaN
        raise InputError(f"{option}: must be between {MIN_WRITE_TIMEOUT:g} s and {MAX_WRITE_TIMEOUT:g} s, "
                         f"got {seconds:g} s")
    return seconds


def check_baud(baud: int, option: str = "--baud") -> int:
    """``baud`` if it is inside the standard range (``BAUD_RANGE``), else an InputError naming ``option``."""
    lo, hi = BAUD_RANGE
    if not lo <= baud <= hi:
        raise InputError(f"{option}: must be a baud rate from {lo} to {hi:,}, got {baud}")
    return baud

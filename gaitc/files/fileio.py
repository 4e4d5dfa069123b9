"""Every file gaitc writes goes through ``write_atomic``: nothing half-written, nothing destroyed.

- A regular file (or a new path) is written whole or not at all: a temporary file beside the real
  target, fsync, then rename. The data may come as chunks (an iterator of bytes, e.g. a target's
  ``stream``): each is written as it is produced, so a long output is never whole in memory, and an
  error while producing it leaves nothing at the path (the temporary is removed). A symlink is
  kept: the file it points to is replaced (the temporary sits beside that file, so the rename never
  crosses file systems and never replaces the link).
- Anything else that stands at the path (a character device such as a serial port or /dev/null, a
  FIFO, /dev/stdout) is opened and written directly: renaming over it would destroy it.
- ``overwrite=False`` (``gaitc init``): nothing may stand at the path; the finished temporary is
  hard-linked to it, which fails if something appeared meanwhile (no check-then-write race).
- The output may not be a file this run read (the gait, the profile, a sequence): ``note_input``
  records each input as it is read and a write onto one of them is refused.
- Temporary files are named ``.NAME.gaitc-PID-RANDOM.tmp``. They are removed on every exit path
  this process controls (an error, Ctrl-C, SIGTERM and SIGHUP, after which the signal ends the
  process as it would have); one left by a killed run (its process gone, or older than a day) is
  removed by the next write into that folder.
- An ``OSError`` becomes a gaitc error naming the path and the reason (``environment_error``):
  exit 2, or 3 when the path is a device.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
import time
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Any

from gaitc.errors import GaitcError, HardwareError, InputError

if TYPE_CHECKING:
    from pathlib import Path

STALE_AGE_S = 24 * 3600.0  # a temporary this old is stale whoever made it
_TEMP = r"^\..+\.gaitc-(\d+)-[0-9a-f]+\.tmp$"  # a temporary's name (compiled when first matched)
_MAX_LINKS = 40

_inputs: dict[tuple[int, int], str] = {}  # (st_dev, st_ino) of every file read in this run -> its path


def note_input(path: str | Path) -> None:
    """Remember that ``path`` was read as an input, so that no output of this run replaces it."""
    with contextlib.suppress(OSError):
        st = os.stat(path)
        _inputs.setdefault((st.st_dev, st.st_ino), str(path))


def forget_inputs() -> None:
    """Start a new run (``gaitc.cli.main`` calls this first)."""
    _inputs.clear()


def _is_device(path: str | Path) -> bool:
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return False
    return stat.S_ISCHR(mode) or stat.S_ISBLK(mode)


def _mapped(exc: OSError, path: str) -> BaseException:
    """The error to raise for ``exc``: a reader that went away (EPIPE) stays a BrokenPipeError, which
    ``gaitc.cli.main`` ends quietly with 141 as for stdout; everything else is ``environment_error``."""
    return exc if exc.errno == errno.EPIPE else environment_error(exc, path)


def environment_error(exc: OSError, path: str | Path, action: str = "write") -> GaitcError:
    """``exc`` met on ``path`` as the one-line error a user sees: exit 3 for a device, else 2."""
    reason = exc.strerror or str(exc)
    if exc.errno == errno.ENOENT and action == "write":
        folder = os.path.dirname(os.fspath(path)) or "."
        if not os.path.isdir(folder):
            reason = f"the folder {folder} does not exist"
    elif exc.errno == errno.ENOTDIR:
        reason = "a part of the path is not a folder"
    error_type = HardwareError if _is_device(path) else InputError
    return error_type(f"cannot {action} {path}: {reason}")


def _through_proc(path: str) -> bool:
    return os.path.realpath(os.path.dirname(path) or ".").startswith("/proc/")


def _resolve(path: str) -> tuple[str, bool]:
    """(the path that is really written, write it directly?) after following symlinks.

    Links into /proc (``/dev/stdout`` -> ``/proc/self/fd/1``) stand for an open file of some
    process; that file is written in place, never replaced.
    """
    current = os.path.abspath(path)
    for _ in range(_MAX_LINKS):
        if _through_proc(current):
            return current, True
        if not os.path.islink(current):
            return os.path.realpath(current), False
        current = os.path.join(os.path.dirname(current), os.readlink(current))
    raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), path)


def check_output(path: str | Path, *, overwrite: bool = True) -> None:
    """Refuse early what ``write_atomic`` would refuse: a missing folder, a folder as the file, an input,
    and with ``overwrite=False`` anything at the path."""
    text = os.fspath(path)
    if not overwrite and _taken(text):
        raise InputError(f"cannot write {text}: it already exists (not overwritten)")
    if _own_fd(text) is not None:
        return
    try:
        real, direct = _resolve(text)
        if direct:
            return
        for folder in (os.path.dirname(text) or ".", os.path.dirname(real)):
            if not os.path.isdir(folder):
                if os.path.exists(folder):
                    raise InputError(f"cannot write {text}: {folder} is not a folder")
                raise InputError(f"cannot write {text}: the folder {folder} does not exist")
        st = os.stat(real) if os.path.lexists(real) else None
    except OSError as exc:
        raise environment_error(exc, text) from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise InputError(f"cannot write {text}: it is a folder")
        source = _inputs.get((st.st_dev, st.st_ino))
        if source is not None:
            raise InputError(f"cannot write {text}: it is the input {source}; give another output file")
    if st is None or stat.S_ISREG(st.st_mode):
        try:  # the temporary the write will need can be made there (permissions, name length, read-only)
            _check_name_length(real)
            fd, tmp = _create_temporary(real)
            os.close(fd)
            os.unlink(tmp)
        except OSError as exc:
            raise environment_error(exc, text) from None


_OWN_FD = r"^/(?:dev/fd|proc/self/fd|proc/thread-self/fd|proc/(\d+)/fd)/(\d+)$|^/dev/std(out|err)$"  # re caches it


def _own_fd(path: str) -> int | None:
    """The descriptor ``path`` names in this process (/dev/stdout, /dev/fd/N, /proc/self/fd/N), else None."""
    m = re.match(_OWN_FD, os.path.abspath(path))
    if m is None or (m.group(1) is not None and int(m.group(1)) != os.getpid()):
        return None
    return int(m.group(2)) if m.group(2) is not None else (1 if m.group(3) == "out" else 2)


def _taken(path: str) -> bool:
    try:
        os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):
        return False
    except (OSError, ValueError):
        return False  # a name that cannot be looked up: check_output says why
    return True


def write_atomic(path: str | Path, data: bytes | Iterable[bytes], *, overwrite: bool = True) -> int:
    """Write ``data`` (bytes, or chunks of bytes) to ``path``: atomically for a file, directly for a
    device or FIFO (see module doc). Returns the number of bytes written.

    overwrite: False refuses a path where anything stands, also one that appears during the write."""
    text = os.fspath(path)
    if not overwrite:
        check_output(text, overwrite=False)
        try:
            return _replace(os.path.abspath(text), data, None, exclusive=True)
        except FileExistsError:
            raise InputError(f"cannot write {text}: it already exists (not overwritten)") from None
        except OSError as exc:
            raise _mapped(exc, text) from None
    try:
        fd = _own_fd(text)
        if fd is None:
            hop, direct = _resolve(text)
            fd = _own_fd(hop) if direct else None
    except OSError as exc:
        raise environment_error(exc, text) from None
    if fd is not None:  # the open file itself, at its offset and with its O_APPEND (`>> log`)
        import sys

        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        try:
            return _write_all(fd, data)
        except OSError as exc:
            raise _mapped(exc, text) from None
    check_output(text)
    try:
        real, direct = _resolve(text)
        st = None if direct else (os.stat(real) if os.path.exists(real) else None)
        if direct or (st is not None and not stat.S_ISREG(st.st_mode)):
            return _write_direct(real, data)
        return _replace(real, data, None if st is None else stat.S_IMODE(st.st_mode))
    except OSError as exc:
        raise _mapped(exc, text) from None


def _write_direct(path: str, data: bytes | Iterable[bytes]) -> int:
    fd = os.open(path, os.O_WRONLY | getattr(os, "O_NOCTTY", 0))
    try:
        return _write_all(fd, data)
    finally:
        os.close(fd)


def _chunks(data: bytes | Iterable[bytes]) -> Iterable[bytes]:
    return (data,) if isinstance(data, bytes) else data


def _write_all(fd: int, data: bytes | Iterable[bytes]) -> int:
    total = 0
    for chunk in _chunks(data):
        view = memoryview(chunk)
        total += len(view)
        while view:
            view = view[os.write(fd, view):]
    return total


def _replace(real: str, data: bytes | Iterable[bytes], mode: int | None, exclusive: bool = False) -> int:
    """Write a temporary beside ``real``, then rename it over ``real`` (kept ``mode``, else the umask's);
    ``exclusive``: link it to ``real`` instead, FileExistsError if anything stands there."""
    folder = os.path.dirname(real)
    remove_stale(folder)
    total = 0
    with _signals_clean_up() as arm:
        fd, tmp = _create_temporary(real)
        try:
            arm()
            if mode is None:
                umask = os.umask(0)
                os.umask(umask)
                mode = 0o666 & ~umask
            os.fchmod(fd, mode)
            with os.fdopen(fd, "wb") as fh:
                for chunk in _chunks(data):
                    total += len(chunk)
                    fh.write(chunk)
                fh.flush()
                os.fsync(fh.fileno())
            if exclusive:
                _link_new(tmp, real)
            else:
                os.replace(tmp, real)
        finally:  # every exit path: an error, Ctrl-C, SIGTERM or SIGHUP (below)
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return total


def _link_new(tmp: str, real: str) -> None:
    """``tmp`` becomes ``real``, which must not exist; on a file system without hard links, the
    existence check and the rename are two steps."""
    try:
        os.link(tmp, real, follow_symlinks=False)
    except FileExistsError:
        raise
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EXDEV, errno.EMLINK):
            raise
        if os.path.lexists(real):
            raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), real) from None
        os.replace(tmp, real)


class _Signalled(BaseException):
    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise_signalled(signum: int, frame: object) -> None:
    raise _Signalled(signum)


@contextlib.contextmanager
def _signals_clean_up() -> Iterator[Callable[[], None]]:
    """While a temporary exists, SIGTERM and SIGHUP (where nobody handles them) first remove it, then
    end the process by that same signal, as they would have. Yields ``arm`` to install the handlers."""
    import signal
    import threading

    previous: dict[int, Any] = {}  # what signal.signal returned: a handler, SIG_DFL/SIG_IGN

    def arm() -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
            if sig is not None and signal.getsignal(sig) == signal.SIG_DFL:
                previous[sig] = signal.signal(sig, _raise_signalled)

    caught = None
    try:
        yield arm
    except _Signalled as exc:
        caught = exc.signum
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if caught is not None:
        os.kill(os.getpid(), caught)  # the default action, now that nothing is left behind


def _check_name_length(real: str) -> None:
    folder, name = os.path.split(real)
    try:
        limit = os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    if len(os.fsencode(name)) > limit:
        raise OSError(errno.ENAMETOOLONG, os.strerror(errno.ENAMETOOLONG), real)


def _create_temporary(real: str) -> tuple[int, str]:
    """A new, empty temporary beside ``real``: (fd open for writing, its path)."""
    folder, name = os.path.split(real)
    while True:
        # the name's first 100 characters: the temporary's name fits wherever the target's does
        tmp = os.path.join(folder, f".{name[:100]}.gaitc-{os.getpid()}-{os.urandom(4).hex()}.tmp")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), tmp
        except FileExistsError:
            continue


def remove_stale(folder: str | Path, now: float | None = None) -> list[str]:
    """Remove gaitc temporaries in ``folder`` whose process is gone or that are a day old; their names."""
    removed = []
    now = time.time() if now is None else now
    with contextlib.suppress(OSError):
        for entry in os.scandir(folder):
            m = re.match(_TEMP, entry.name)
            if m is None:
                continue
            pid = int(m.group(1))
            with contextlib.suppress(OSError):
                if pid == os.getpid() or (_alive(pid) and now - entry.stat(follow_symlinks=False).st_mtime
                                          < STALE_AGE_S):
                    continue
                os.unlink(entry.path)
                removed.append(entry.name)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True

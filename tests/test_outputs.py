"""Output paths: nothing that stands at the path is destroyed, and the environment's faults are one line.

Through ``gaitc.files.fileio.write_atomic`` (every command that writes a file uses it) and the CLI:
a symlink stays a link, a device or FIFO is written in place, an input is never replaced, a folder
that cannot be written is exit 2 naming the path, temporaries never outlive the write.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import pytest

from gaitc.errors import HardwareError, InputError
from gaitc.files import fileio
from tests.helpers import run_cli

ROOT = Path(__file__).parents[1]
FLAPPING = str(ROOT / "gaits" / "flapping.yaml")
SHORT = ["--duration", "5"]


def _gaitc(args: list[str], cwd: Path, **kw) -> subprocess.CompletedProcess:
    """gaitc in a fresh process (its own stdout and stderr, as a shell gives them)."""
    kw.setdefault("stdout", subprocess.PIPE)
    kw.setdefault("stderr", subprocess.PIPE)
    env = {k: v for k, v in os.environ.items() if k != "GAITC_DEBUG"}
    return subprocess.run([sys.executable, "-m", "gaitc", *args], cwd=cwd, env=env, timeout=300, **kw)


def _temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# ----------------------------------------------------------------------------- what stands at the path


def test_a_symlink_stays_a_link_and_its_target_gets_the_content(tmp_path: Path) -> None:
    real_dir, link_dir = tmp_path / "real", tmp_path / "links"
    real_dir.mkdir()
    link_dir.mkdir()
    (real_dir / "out.json").write_text("old")
    (link_dir / "out.json").symlink_to(real_dir / "out.json")
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-o", str(link_dir / "out.json")])
    assert code == 0, err
    assert (link_dir / "out.json").is_symlink()
    assert os.readlink(link_dir / "out.json") == str(real_dir / "out.json")
    assert (real_dir / "out.json").read_text().startswith("{")
    assert _temporaries(real_dir) == [] and _temporaries(link_dir) == []


def test_a_relative_chain_of_links_and_a_dangling_link(tmp_path: Path) -> None:
    (tmp_path / "a").symlink_to("b")
    (tmp_path / "b").symlink_to("sub/c")
    (tmp_path / "sub").mkdir()
    fileio.write_atomic(tmp_path / "a", b"one")
    assert (tmp_path / "a").is_symlink() and (tmp_path / "b").is_symlink()
    assert (tmp_path / "sub" / "c").read_bytes() == b"one"
    fileio.write_atomic(tmp_path / "a", b"two")
    assert (tmp_path / "sub" / "c").read_bytes() == b"two"


def test_a_link_loop_is_one_line_exit_2(tmp_path: Path) -> None:
    (tmp_path / "x").symlink_to("y")
    (tmp_path / "y").symlink_to("x")
    with pytest.raises(InputError, match=r"cannot write .*x: .*symbolic links"):
        fileio.write_atomic(tmp_path / "x", b"data")


def test_a_fifo_is_written_in_place(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()), daemon=True)
    reader.start()
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-t", "csv", "-o", str(fifo)])
    reader.join(timeout=60)
    assert code == 0, err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode), "the FIFO is still a FIFO"
    assert got and got[0].startswith(b"time_s,")
    assert _temporaries(tmp_path) == []


def test_an_open_descriptor_is_written_where_it_stands(tmp_path: Path) -> None:
    """-o /dev/stdout, or a link to /proc/self/fd/1: the shell's file is written at its offset (also
    `>> log`), never replaced."""
    log = tmp_path / "log.csv"
    log.write_text("first line\n")
    link = tmp_path / "to-stdout"
    link.symlink_to("/proc/self/fd/1")
    for out in ("/dev/stdout", str(link)):
        with open(log, "ab") as appended:
            res = _gaitc(["compile", "flapping", *SHORT, "-t", "csv", "-o", out], tmp_path, stdout=appended)
        assert res.returncode == 0, res.stderr
    text = log.read_text()
    assert text.startswith("first line\ntime_s,") and text.count("time_s,") == 2
    assert link.is_symlink() and _temporaries(tmp_path) == []


def test_a_device_behind_a_link_is_written_in_place(tmp_path: Path) -> None:
    link = tmp_path / "port"
    link.symlink_to(os.devnull)
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-o", str(link)])
    assert code == 0, err
    assert link.is_symlink() and stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert _temporaries(tmp_path) == []


def test_a_device_node_is_never_replaced(tmp_path: Path) -> None:
    """-o onto a character device (a serial port, /dev/null) writes it; the node stays a device."""
    node = _device_like(tmp_path, os.devnull)
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-o", str(node)])
    assert code == 0, err
    assert stat.S_ISCHR(os.lstat(node).st_mode), "the device node is still a device"


def _device_like(tmp_path: Path, device: str) -> Path:
    """A device node of our own with ``device``'s numbers (root), else ``device`` itself (a user cannot
    rename over it, so even an old gaitc could not destroy it while this test runs)."""
    node = tmp_path / Path(device).name
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.stat(device).st_rdev)
    except PermissionError:
        return Path(device)
    return node


def test_a_full_device_is_exit_3_in_one_line(tmp_path: Path) -> None:
    full = _device_like(tmp_path, "/dev/full")
    res = _gaitc(["compile", "flapping", *SHORT, "-o", str(full)], tmp_path)
    lines = res.stderr.decode().strip().splitlines()
    assert res.returncode == 3, res.stderr
    assert lines == [f"gaitc: error: cannot write {full}: No space left on device"]
    assert stat.S_ISCHR(os.lstat(full).st_mode)


def test_a_long_name_that_fits_the_folder_is_written(tmp_path: Path) -> None:
    target = tmp_path / ("y" * 250)
    fileio.write_atomic(target, b"data")
    assert target.read_bytes() == b"data" and _temporaries(tmp_path) == []


def test_replacing_a_file_keeps_its_mode(tmp_path: Path) -> None:
    target = tmp_path / "secret.json"
    target.write_text("old")
    target.chmod(0o600)
    fileio.write_atomic(target, b"new")
    assert target.read_bytes() == b"new" and stat.S_IMODE(target.stat().st_mode) == 0o600


def test_a_folder_as_the_output_is_refused(tmp_path: Path) -> None:
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-o", str(tmp_path)])
    assert code == 2 and f"cannot write {tmp_path}: it is a folder" in err


# ----------------------------------------------------------------------------- the input is not the output


def test_the_gait_file_is_never_the_output(tmp_path: Path) -> None:
    gait = tmp_path / "g.yaml"
    gait.write_text(Path(FLAPPING).read_text())
    before = gait.read_bytes()
    code, _, err = run_cli(["compile", str(gait), *SHORT, "-t", "json", "-o", str(gait)])
    assert code == 2 and "it is the input" in err and str(gait) in err
    assert gait.read_bytes() == before


def test_the_profile_file_is_never_the_output_even_through_a_link(tmp_path: Path) -> None:
    prof = tmp_path / "p.yaml"
    prof.write_text((ROOT / "profiles" / "chen2007-spatial.yaml").read_text())
    (tmp_path / "alias.yaml").symlink_to(prof)
    before = prof.read_bytes()
    code, _, err = run_cli(["compile", "flapping", *SHORT, "--profile", str(prof), "-t", "json",
                            "-o", str(tmp_path / "alias.yaml")])
    assert code == 2 and "it is the input" in err
    assert prof.read_bytes() == before


def test_the_sequence_file_is_never_the_output(tmp_path: Path) -> None:
    seq = tmp_path / "s.csv"
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-o", str(seq)])
    assert code == 0, err
    before = seq.read_bytes()
    code, _, err = run_cli(["compile", str(seq), "--profile", "chen2007-spatial", "-o", str(seq)])
    assert code == 2 and "it is the input" in err
    assert seq.read_bytes() == before


def test_tune_does_not_overwrite_the_gait_it_tunes(tmp_path: Path) -> None:
    gait = tmp_path / "g.yaml"
    gait.write_text(Path(FLAPPING).read_text())
    before = gait.read_bytes()
    code, _, err = run_cli(["tune", str(gait), "--adjust", "amplitude", "--within", "5deg:10deg",
                            "--points", "3", "--duration", "2", "-o", str(gait)])
    assert code == 2 and "it is the input" in err
    assert gait.read_bytes() == before


# ----------------------------------------------------------------------------- folders that cannot be written


def test_a_folder_under_a_regular_file_is_exit_2_naming_the_path(tmp_path: Path) -> None:
    (tmp_path / "somefile").write_text("")
    out = tmp_path / "somefile" / "out.json"
    res = _gaitc(["compile", "flapping", *SHORT, "-o", str(out)], tmp_path)
    lines = res.stderr.decode().strip().splitlines()
    assert res.returncode == 2
    assert lines == [f"gaitc: error: cannot write {out}: {tmp_path / 'somefile'} is not a folder"]


def test_a_name_the_folder_cannot_hold_is_exit_2_naming_the_path(tmp_path: Path) -> None:
    """Creating the temporary beside the target fails (ENAMETOOLONG, as root too): one line, exit 2."""
    out = tmp_path / ("x" * 300 + ".json")
    res = _gaitc(["compile", "flapping", *SHORT, "-o", str(out)], tmp_path)
    lines = res.stderr.decode().strip().splitlines()
    assert res.returncode == 2, res.stderr
    assert len(lines) == 1 and lines[0].startswith(f"gaitc: error: cannot write {out}: ")
    assert "internal error" not in lines[0]


def _unprivileged() -> dict:
    """subprocess keywords that run the child without root's power to ignore permissions."""
    if os.geteuid() != 0:
        return {}
    return {"user": 65534, "group": 65534, "extra_groups": []}


def _unprivileged_can_run_gaitc(tmp_path: Path) -> bool:
    try:
        probe = subprocess.run([sys.executable, "-c", "import gaitc.cli"], cwd=tmp_path, capture_output=True,
                               **_unprivileged())
    except OSError:  # the interpreter itself is out of its reach
        return False
    return probe.returncode == 0


def test_a_read_only_folder_is_exit_2_naming_the_path() -> None:
    with tempfile.TemporaryDirectory() as base:  # reachable by an unprivileged user (tmp_path is not)
        base_path = Path(base)
        base_path.chmod(0o755)
        folder = base_path / "ro"
        folder.mkdir()
        folder.chmod(0o555)
        if os.geteuid() == 0 and not _unprivileged_can_run_gaitc(base_path):
            # root, in a checkout an unprivileged user cannot read: the write-time error path instead
            with pytest.raises(InputError, match=r"cannot write .*: Permission denied"):
                raise fileio.environment_error(PermissionError(13, "Permission denied"), folder / "out.json")
            return
        res = _gaitc(["compile", "flapping", *SHORT, "-o", str(folder / "out.json")], base_path,
                     **_unprivileged())
        lines = res.stderr.decode().strip().splitlines()
        assert res.returncode == 2, res.stderr
        assert lines == [f"gaitc: error: cannot write {folder / 'out.json'}: Permission denied"]


def test_environment_errors_are_exit_3_for_a_device_else_2(tmp_path: Path) -> None:
    err = fileio.environment_error(OSError(5, "Input/output error"), "/dev/null")
    assert isinstance(err, HardwareError) and str(err) == "cannot write /dev/null: Input/output error"
    err = fileio.environment_error(OSError(28, "No space left on device"), tmp_path / "x.json")
    assert type(err) is InputError and str(err).endswith("x.json: No space left on device")


# ----------------------------------------------------------------------------- temporaries


def test_a_failed_write_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "out.json"
    target.write_text("old")

    def broken_fsync(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(InputError, match="No space left on device"):
        fileio.write_atomic(target, b"new")
    assert target.read_text() == "old" and _temporaries(tmp_path) == []


def test_an_interrupted_write_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def interrupted(src, dst) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        fileio.write_atomic(tmp_path / "out.json", b"new")
    assert _temporaries(tmp_path) == []


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_a_killed_writers_temporary_is_removed_by_the_next_write(tmp_path: Path) -> None:
    """A compile killed mid-write (SIGKILL: no cleanup can run) leaves its temporary; the next one
    into that folder removes it, and leaves the temporaries of live writers alone."""
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        stale = tmp_path / f".out.json.gaitc-{_dead_pid()}-0a1b2c3d.tmp"
        busy = tmp_path / f".other.csv.gaitc-{live.pid}-0a1b2c3d.tmp"
        old = tmp_path / f".old.csv.gaitc-{live.pid}-99999999.tmp"
        foreign = tmp_path / ".notes.txt.tmp"
        for p in (stale, busy, old, foreign):
            p.write_text("partial")
        day_ago = os.stat(old).st_mtime - 2 * fileio.STALE_AGE_S
        os.utime(old, (day_ago, day_ago))
        fileio.write_atomic(tmp_path / "out.json", b"{}")
        assert _temporaries(tmp_path) == sorted([busy.name, foreign.name])
    finally:
        live.kill()
        live.wait()


def test_a_real_killed_compile_is_cleaned_up(tmp_path: Path) -> None:
    """The child stops inside the write (its temporary exists) and is killed; the next write cleans."""
    child = subprocess.Popen(
        [sys.executable, "-c",
         "import os, signal, sys\n"
         "from gaitc.files import fileio\n"
         "os.fsync = lambda fd: os.kill(os.getpid(), signal.SIGKILL)\n"
         f"fileio.write_atomic({str(tmp_path / 'out.json')!r}, b'partial')\n"],
        cwd=tmp_path)
    child.wait(timeout=120)
    assert child.returncode == -9
    left = _temporaries(tmp_path)
    assert len(left) == 1 and left[0].startswith(".out.json.gaitc-")
    code, _, err = run_cli(["compile", "flapping", *SHORT, "-o", str(tmp_path / "out.json")])
    assert code == 0, err
    assert _temporaries(tmp_path) == []


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGHUP"])
def test_a_terminated_write_removes_its_temporary_and_dies_by_the_signal(tmp_path: Path, signame: str) -> None:
    child = subprocess.run(
        [sys.executable, "-c",
         "import os, signal, time\n"
         # the default disposition whoever started the tests (nohup ignores SIGHUP for its children)
         f"signal.signal(signal.{signame}, signal.SIG_DFL)\n"
         "from gaitc.files import fileio\n"
         f"os.fsync = lambda fd: (os.kill(os.getpid(), signal.{signame}), time.sleep(30))\n"
         f"fileio.write_atomic({str(tmp_path / 'out.json')!r}, b'partial')\n"
         "print('survived')\n"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert child.returncode == -getattr(__import__("signal"), signame), child.stderr
    assert "survived" not in child.stdout
    assert _temporaries(tmp_path) == [] and not (tmp_path / "out.json").exists()


def test_a_write_under_nohup_keeps_ignoring_sighup(tmp_path: Path) -> None:
    """A signal the user's shell set to be ignored (nohup) stays ignored: the write completes."""
    child = subprocess.run(
        [sys.executable, "-c",
         "import os, signal\n"
         "signal.signal(signal.SIGHUP, signal.SIG_IGN)\n"
         "from gaitc.files import fileio\n"
         "real = os.fsync\n"
         "os.fsync = lambda fd: (os.kill(os.getpid(), signal.SIGHUP), real(fd))\n"
         f"fileio.write_atomic({str(tmp_path / 'out.json')!r}, b'whole')\n"
         "print('survived')\n"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert child.returncode == 0, child.stderr
    assert "survived" in child.stdout
    assert (tmp_path / "out.json").read_bytes() == b"whole" and _temporaries(tmp_path) == []

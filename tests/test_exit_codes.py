"""Exit 70 means a bug in gaitc, never the user's environment: every command, every broken environment.

Each command runs in a fresh process (a real stdout and stderr, as a shell gives them) with:
an output path that cannot be written, stdout on a full device (/dev/full), stdout closed by its
reader, stderr on a full device, and a profile path that cannot be read. None may end in exit 70,
an "internal error" or a traceback; the documented code and one line are checked where they are
fixed (docs/exit-codes.md).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).parents[1]
LONG = "n" * 300  # longer than any file name may be: ENAMETOOLONG, also for root


def _gait(tmp_path: Path) -> Path:
    """flapping, one second long: every command's whole run stays short."""
    doc = yaml.safe_load((ROOT / "gaits" / "flapping.yaml").read_text())
    doc["motion"] = {"frequency": "0.3 Hz", "duration": "1 s", "ramp": "0.2 s"}
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


# command -> (arguments with {gait}, the option that writes a file ("" for an argument) and its suffix or None,
# takes --profile)
COMMANDS: dict[str, tuple[list[str], tuple[str, str] | None, bool]] = {
    "compile": (["compile", "{gait}"], ("-o", ".json"), True),
    "check": (["check", "{gait}"], None, True),
    "check-json": (["check", "{gait}", "--json"], None, True),
    "stream": (["stream", "{gait}", "--port", "loop://", "--dry-run"], None, True),
    "plot": (["plot", "{gait}", "--what", "angles"], ("-o", ".png"), True),
    "sweep": (["sweep", "{gait}", "--vary", "amplitude=5deg:10deg:5deg", "--jobs", "1"], ("--csv", ".csv"), True),
    "tune": (["tune", "{gait}", "--adjust", "amplitude", "--within", "5deg:10deg", "--points", "3", "--jobs", "1"],
             ("-o", ".yaml"), True),
    "simulate": (["simulate", "{gait}", "--export-only"], ("--export-mjcf", ".xml"), True),
    "emulate": (["emulate", "--protocol", "mini-ssc", "--seconds", "0.2"], ("--record", ".csv"), True),
    "list": (["list"], None, False),
    "ports": (["ports"], None, False),
    "export-urdf": (["export-urdf", "chen2007-spatial"], ("-o", ".urdf"), False),
    "show": (["show", "flapping"], None, False),
    "init": (["init", "flapping"], ("", ".yaml"), False),  # "": the output is the DIR argument
    "completion": (["completion", "bash"], None, False),
}


def _args(name: str, tmp_path: Path, output: str | None = None, profile: str | None = None) -> list[str]:
    base, writes, takes_profile = COMMANDS[name]
    args = [a.format(gait=_gait(tmp_path)) for a in base]
    if writes is not None:
        option, suffix = writes
        if output is not None:
            args += [option, output + suffix] if option else [output + suffix]
        elif option == "-o" and name == "plot":
            args += [option, str(tmp_path / "fig.png")]
        elif name == "simulate":
            args += [option, str(tmp_path / "model.xml")]
        elif name == "export-urdf":
            args += [option, str(tmp_path / "robot.urdf")]
    if profile is not None and takes_profile:
        args += ["--profile", profile]
    return args


def _run(args: list[str], cwd: Path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
         close_stdout: bool = False) -> tuple[int, str]:
    env = {k: v for k, v in os.environ.items() if k != "GAITC_DEBUG"}
    proc = subprocess.Popen([sys.executable, "-m", "gaitc", *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=stdout, stderr=stderr)
    if close_stdout:
        proc.stdout.close()  # the reader has gone before gaitc writes anything: every write is EPIPE
        err = proc.stderr.read() if proc.stderr else b""
    else:
        _, err = proc.communicate(timeout=300)
    code = proc.wait(timeout=300)
    if proc.stderr:
        proc.stderr.close()
    return code, (err or b"").decode("utf-8", "replace")


def _no_bug(code: int, err: str) -> None:
    assert code != 70, err
    assert "internal error" not in err and "Traceback" not in err, err


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("name", [n for n, (_, w, _) in COMMANDS.items() if w is not None])
@pytest.mark.parametrize("where", ["under-a-file", "too-long"])
def test_an_output_that_cannot_be_written_is_exit_2_naming_it(tmp_path: Path, name: str, where: str) -> None:
    (tmp_path / "somefile").write_text("")
    output = str(tmp_path / "somefile" / "out") if where == "under-a-file" else str(tmp_path / LONG)
    code, err = _run(_args(name, tmp_path, output=output), tmp_path)
    _no_bug(code, err)
    assert code == 2
    assert _one_line(err).startswith(f"gaitc: error: cannot write {output}")


QUIET = {"export-urdf"}  # commands that write nothing to stdout (their one line goes to stderr)


@pytest.mark.parametrize("name", [n for n in COMMANDS if n not in ("emulate", *QUIET)])
def test_stdout_on_a_full_device_is_exit_2_in_one_line(tmp_path: Path, name: str) -> None:
    with open("/dev/full", "wb") as full:
        code, err = _run(_args(name, tmp_path), tmp_path, stdout=full)
    _no_bug(code, err)
    assert code == 2
    errors = [line for line in err.splitlines() if "error" in line]
    assert errors == ["gaitc: error: cannot write to stdout: No space left on device"], err
    assert err.strip().splitlines()[-1] == errors[0]


def test_emulate_with_stdout_on_a_full_device(tmp_path: Path) -> None:
    with open("/dev/full", "wb") as full:
        code, err = _run(_args("emulate", tmp_path), tmp_path, stdout=full)
    _no_bug(code, err)
    assert code == 2 and "cannot write to stdout: No space left on device" in err


@pytest.mark.parametrize("name", sorted(QUIET))
def test_a_command_that_writes_nothing_to_stdout_ignores_it(tmp_path: Path, name: str) -> None:
    with open("/dev/full", "wb") as full:
        code, err = _run(_args(name, tmp_path), tmp_path, stdout=full)
    _no_bug(code, err)
    assert code == 0, err
    code, err = _run(_args(name, tmp_path), tmp_path, close_stdout=True)
    _no_bug(code, err)
    assert code == 0, err


@pytest.mark.parametrize("name", [n for n in COMMANDS if n not in QUIET])
def test_a_closed_stdout_ends_quietly_with_141(tmp_path: Path, name: str) -> None:
    code, err = _run(_args(name, tmp_path), tmp_path, close_stdout=True)
    _no_bug(code, err)
    assert code == 141, err
    assert "BrokenPipe" not in err and "Exception ignored" not in err
    assert "error" not in err  # what a command says on stderr as it goes (a port, a plan) may remain


@pytest.mark.parametrize("name", list(COMMANDS))
def test_stderr_on_a_full_device_is_never_a_bug(tmp_path: Path, name: str) -> None:
    with open("/dev/full", "wb") as full:
        code, _ = _run(_args(name, tmp_path), tmp_path, stderr=full)
    assert code != 70 and code in (0, 1, 2)


PROFILE_CASES = [(n, "too-long") for n, (_, _, p) in COMMANDS.items() if p] + [
    ("compile", "under-a-file"), ("compile", "a-folder"), ("check", "a-folder")]


@pytest.mark.parametrize(("name", "where"), PROFILE_CASES)
def test_a_profile_that_cannot_be_read_is_exit_2_naming_it(tmp_path: Path, name: str, where: str) -> None:
    (tmp_path / "somefile").write_text("")
    (tmp_path / "folder.yaml").mkdir()
    profile = {"too-long": str(tmp_path / LONG / "p.yaml"), "under-a-file": str(tmp_path / "somefile" / "p.yaml"),
               "a-folder": str(tmp_path / "folder.yaml")}[where]
    code, err = _run(_args(name, tmp_path, profile=profile), tmp_path)
    _no_bug(code, err)
    assert code == 2
    assert profile[:40] in err, err  # the path is named (a very long one may be cut short)


def test_a_gait_that_cannot_be_read_is_exit_2_for_every_command_that_reads_one(tmp_path: Path) -> None:
    for name, (base, _, _) in COMMANDS.items():
        if "{gait}" not in base:
            continue
        args = [a.replace("{gait}", str(tmp_path / LONG / "g.yaml")) for a in base]
        code, err = _run(args, tmp_path)
        _no_bug(code, err)
        assert code == 2, (name, err)

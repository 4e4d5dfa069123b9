"""Names from files never become code: the Maestro script, the Arduino header and the terminal.

A gait, profile or joint name is text the user (or whoever sent them the file) chose. Written into a
generated program it must stay inside its comment; printed on a terminal it must not carry escape
sequences or rich markup. Each hostile script is compared with the same script built from plain
names: the code outside the comments must be identical, token for token.
"""

from __future__ import annotations

import os
import pty
import re
import select
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from gaitc.targets import get_target
from gaitc.types import Provenance
from tests.helpers import run_cli
from tests.test_targets_roundtrip import PROFILES, gait_wave, make_traj, run_maestro_script

HOSTILE = [
    "x\n0 0 servo 0 1 servo 0 2 servo quit\n#",  # issue 11: all outputs off, then quit
    "x\r\n5 0 servo\r#",
    "x\u2028quit\u2029",
    'x */ __attribute__((constructor)) static void gaitc_injected(void) { system("touch pwned"); } /*',
    "*/ int gaitc_injected; /*",
    "a*//*b*/ int gaitc_injected = 1;",
    "x\\",
    "x\x1b]0;title\x07\x1b[2J",
    "[/] [bold]x[/bold]",
    "\x00\x7f\x85\u202e",
]
PLAIN = "x"


def _named(name: str, profile_key: str = "micro5"):
    """A trajectory and profile whose gait, profile and joint names are all ``name``-based."""
    p = PROFILES[profile_key]
    hostile = replace(p, name=name, joints=tuple(replace(j, name=f"{name}{k}") for k, j in enumerate(p.joints)))
    traj = make_traj(hostile, gait_wave(hostile, 40))
    traj = replace(traj, provenance=Provenance(name, "0123456789abcdef", name, "fedcba9876543210"))
    return traj, hostile


def _maestro_code(text: str) -> list[str]:
    """The script's tokens outside '#' comments, read the way the Maestro reads a script."""
    return [t for line in re.split(r"\r\n|\r|\n", text) for t in line.split("#", 1)[0].split()]


@pytest.mark.parametrize("name", HOSTILE)
def test_maestro_script_names_stay_in_their_comments(name: str) -> None:
    target = get_target("maestro-script")
    text = target.render(*_named(name)).decode("ascii")
    plain = target.render(*_named(PLAIN)).decode("ascii")
    assert all(" " <= c <= "~" for line in text.split("\n") for c in line), "only printable ASCII lines"
    assert _maestro_code(text) == _maestro_code(plain)
    assert text.count("\n") == plain.count("\n")  # no name added a line
    assert run_maestro_script(text)[2] == run_maestro_script(plain)[2]  # the same commands run


def _comment_block(text: str) -> tuple[list[str], str]:
    """(lines of the leading /* ... */ comment, the code after it), C's rule: the first */ ends it."""
    assert text.startswith("/*\n")
    end = text.index("*/", 2)
    return text[2:end].split("\n"), text[end + 2:]


def _code_without_comments(text: str) -> str:
    """C source with every comment removed (C's rules: /* to the first */, // to the line end)."""
    out, i = [], 0
    while i < len(text):
        if text.startswith("/*", i):
            i = text.index("*/", i + 2) + 2
            out.append(" ")
        elif text.startswith("//", i):
            i = text.find("\n", i)
            i = len(text) if i < 0 else i
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def _guard(text: str) -> str:
    return re.search(r"#ifndef (\w+)", text).group(1)


@pytest.mark.parametrize("name", HOSTILE)
def test_arduino_header_names_stay_in_the_comment(name: str) -> None:
    target = get_target("arduino")
    text = target.render(*_named(name, "rc8")).decode("ascii")
    plain = target.render(*_named(PLAIN, "rc8")).decode("ascii")
    lines, code = _comment_block(text)
    plain_lines, plain_code = _comment_block(plain)
    assert lines[-1] == " " and all(line.startswith(" *") for line in lines[1:-1]), \
        "every comment line is a ' * ' line and the block ends on its own ' */' line"
    assert len(lines) == len(plain_lines)  # no name added a line
    assert "gaitc_injected" not in _code_without_comments(text)
    assert code.replace(_guard(text), "GUARD") == plain_code.replace(_guard(plain), "GUARD")


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is not installed")
@pytest.mark.parametrize("name", [n for n in HOSTILE if "gaitc_injected" in n])
def test_arduino_header_from_hostile_names_preprocesses_to_the_plain_code(tmp_path: Path, name: str) -> None:
    target = get_target("arduino")

    def preprocessed(n: str) -> str:
        header = tmp_path / "gait.h"
        header.write_bytes(target.render(*_named(n, "rc8")))
        check = subprocess.run(["gcc", "-fsyntax-only", "-x", "c", "-std=c99", "-Wall", "-Werror", str(header)],
                               capture_output=True, text=True)
        assert check.returncode == 0, check.stderr
        run = subprocess.run(["gcc", "-E", "-P", "-x", "c", "-std=c99", str(header)], capture_output=True,
                             text=True, check=True)
        return run.stdout

    hostile = preprocessed(name)
    assert "gaitc_injected" not in hostile and "constructor" not in hostile
    assert hostile == preprocessed(PLAIN)


def _hostile_gait(tmp_path: Path, name: str, joint_name: str | None = None) -> Path:
    root = Path(__file__).parents[1]
    doc = yaml.safe_load((root / "gaits" / "flapping.yaml").read_text())
    doc["gait"] = name
    doc["motion"] = {"frequency": "0.3 Hz", "duration": "2 s", "ramp": "0.5 s"}
    if joint_name is not None:
        prof = yaml.safe_load((root / "profiles" / "chen2007-spatial.yaml").read_text())
        prof["joints"]["names"] = [f"{joint_name}{k}" for k in range(len(prof["joints"]["axes"]))]
        prof_path = tmp_path / "hostile-profile.yaml"
        prof_path.write_text(yaml.safe_dump(prof))
        doc["profile"] = str(prof_path)
    path = tmp_path / "hostile.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("target", ["maestro-script", "arduino"])
def test_compile_of_the_issue_names_through_the_cli(tmp_path: Path, target: str) -> None:
    gait = _hostile_gait(tmp_path, HOSTILE[0] if target == "maestro-script" else HOSTILE[3])
    code, out, err = run_cli(["compile", str(gait), "-t", target])
    assert code == 0, err
    if target == "maestro-script":
        assert _maestro_code(out).count("quit") == 1, "one quit: the script's own"
    else:
        assert "gaitc_injected" not in _code_without_comments(out)


TERMINAL_NAME = "[/] \x1b]0;pwned\x07[bold]x\nforged line"


def _no_raw_controls(text: str) -> None:
    assert "\x07" not in text and "\x1b]0;" not in text, "the name's escape sequence reached the output"
    assert "forged line" not in text.replace("\\nforged line", ""), "the name's line break reached the output"


def test_hostile_names_in_plain_output_are_escaped(tmp_path: Path) -> None:
    gait = _hostile_gait(tmp_path, TERMINAL_NAME, joint_name=TERMINAL_NAME)
    code, out, err = run_cli(["check", str(gait)])
    assert code in (0, 1), err
    _no_raw_controls(out + err)
    assert "\\x1b]0;pwned\\x07" in out  # shown, as an escape


def _run_on_terminal(args: list[str], cwd: Path) -> tuple[int, str]:
    """Run gaitc with stdout and stderr on a pseudo-terminal (rich's terminal path); (exit, output)."""
    master, slave = pty.openpty()
    env = {**os.environ, "COLUMNS": "200", "GAITC_DEBUG": ""}
    proc = subprocess.Popen([sys.executable, "-m", "gaitc", *args], stdin=subprocess.DEVNULL, stdout=slave,
                            stderr=slave, cwd=cwd, env=env)
    os.close(slave)
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], 120)
        if not ready:
            proc.kill()
            break
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.wait(timeout=120), b"".join(chunks).decode("utf-8", "replace")


def test_hostile_names_on_a_terminal_neither_break_rich_nor_reach_the_terminal(tmp_path: Path) -> None:
    gait = _hostile_gait(tmp_path, TERMINAL_NAME, joint_name=TERMINAL_NAME)
    code, out = _run_on_terminal(["check", str(gait)], tmp_path)
    assert code in (0, 1), out
    assert "internal error" not in out and "MarkupError" not in out
    _no_raw_controls(out)
    assert "pwned" in out  # the name is shown, escaped


def test_a_hostile_gait_name_in_the_stream_progress_on_a_terminal(tmp_path: Path) -> None:
    gait = _hostile_gait(tmp_path, TERMINAL_NAME)
    code, out = _run_on_terminal(["stream", str(gait), "--port", "loop://", "--dry-run"], tmp_path)
    assert code == 0, out
    assert "internal error" not in out and "MarkupError" not in out
    _no_raw_controls(out)


def test_hostile_names_in_error_messages_are_escaped(tmp_path: Path) -> None:
    gait = _hostile_gait(tmp_path, "ok")
    doc = yaml.safe_load(gait.read_text())
    doc["kind"] = "x\x1b]0;pwned\x07"
    gait.write_text(yaml.safe_dump(doc))
    code, _, err = run_cli(["check", str(gait)])
    assert code == 2
    assert "\x07" not in err and "\x1b" not in err


def test_print_table_escapes_cells_for_plain_and_rich_output() -> None:
    from rich.console import Console

    from gaitc.cli.output import markup, printable

    assert printable("a\x1b[31mb\nc\u202e") == "a\\x1b[31mb\\nc\\u202e"
    console = Console(record=True, force_terminal=True, width=200)
    console.print(markup("[/] [bold]x"))
    assert "[/] [bold]x" in console.export_text()
    assert np.all([printable(chr(c)) != chr(c) for c in range(0x20)])


def test_csv_header_keeps_every_joint_name_in_its_field(tmp_path: Path) -> None:
    from gaitc.files.sequence_io import load_sequence

    names = ["a,b", 'q"z', "x\ny", "plain"]
    p = PROFILES["micro5"]
    prof = replace(p, joints=tuple(replace(j, name=names[k % len(names)] + str(k)) for k, j in enumerate(p.joints)))
    traj = make_traj(prof, gait_wave(prof, 10))
    path = tmp_path / "seq.csv"
    path.write_bytes(get_target("csv").render(traj, prof))
    back = load_sequence(path, prof)
    assert [j.name for j in back.joints] == [j.name for j in prof.joints]
    np.testing.assert_allclose(back.angles, traj.angles, atol=1e-11)


def test_emulate_record_header_keeps_the_profile_name_on_its_comment_line(tmp_path: Path) -> None:
    from gaitc.emulate.controller import VirtualController
    from gaitc.emulate.record import read_record, write_record

    prof = replace(PROFILES["rc8"], name="x\n0.5,0,6000,0")
    path = tmp_path / "record.csv"
    write_record(VirtualController("maestro", prof), path, {})
    assert read_record(path) == []  # the controller received nothing: no row may appear
    assert path.read_text().count("\n") == 2

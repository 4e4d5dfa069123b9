"""Tables fit the terminal: at any width no cell is cut and no line is wider than the console.

The oracle is the data itself: the figures of ``check --json`` (formatted as the table writes them)
and the cells handed to the layout must each appear whole in what was printed.
"""

from __future__ import annotations

import io
import math
import os
import re
import select
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from rich.cells import cell_len
from rich.console import Console

from gaitc.check import run_checks
from gaitc.cli.check_render import ORDER, VERDICT_COLUMNS, _joint_cells, render_report
from gaitc.cli.common import load_input
from gaitc.cli.tables import SHORT, Column, show_table

ROOT = Path(__file__).parents[1]
WIDTHS = [60, 80, 100, 160]
ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b\][^\x07]*\x07")


def _console(width: int) -> tuple[Console, io.StringIO]:
    buf = io.StringIO()
    return Console(file=buf, force_terminal=True, width=width, color_system=None), buf


def _fits(out: str, width: int) -> list[str]:
    lines = out.splitlines()
    assert lines
    too_wide = [line for line in lines if cell_len(line) > width]
    assert not too_wide, too_wide
    assert "…" not in out  # rich's mark of a cut cell
    return lines


def _short_gait(tmp_path: Path, name: str, seconds: float = 2.0) -> Path:
    doc = yaml.safe_load((ROOT / "gaits" / f"{name}.yaml").read_text())
    motion = doc.setdefault("motion", {})
    motion.pop("cycles", None)
    motion.update({"duration": f"{seconds} s", "ramp": "0.2 s"})
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.fixture(scope="module", params=["serpentine", "curved-rolling", "sim16-wave", "serpentine/mujoco"])
def report(request, tmp_path_factory):
    """A real check: 8 joints passing, 8 joints failing (red cells, many findings), 16 joints, and the
    torques from MuJoCo (``check --engine mujoco``: the same table with that engine's figures)."""
    name, _, engine = request.param.partition("/")
    path = _short_gait(tmp_path_factory.mktemp("gait"), name, seconds=1.0 if engine else 2.0)
    traj, prof = load_input(str(path))
    return run_checks(traj, prof, engine=engine or "estimator")


@pytest.mark.parametrize("width", WIDTHS)
def test_check_report_fits_the_terminal(report, width: int) -> None:
    console, buf = _console(width)
    render_report(report, console)
    out = buf.getvalue()
    lines = _fits(out, width)
    heads, rows = _joint_cells(report)
    doc = report.to_dict()  # the --json figures: what the table must show whole
    note = _note(out, width)
    blocks = any(line.startswith("joint 0 ") for line in lines)
    for j, (row, joint) in enumerate(zip(rows, doc["joints"], strict=True)):
        torque = f"{joint['peak_torque']:.3f}"
        margin = f"{math.degrees(joint['range_margin']):.1f}"
        speed = f"{math.degrees(joint['peak_speed']):.0f}"
        if blocks:
            block = out.split(f"\njoint {j} {joint['name']}\n", 1)[1].split("\njoint ", 1)[0]
            assert f"torque N m: {torque}" in block and f"margin °: {margin}" in block
            assert f"speed °/s: {speed}" in block
            for i in ORDER[1:VERDICT_COLUMNS]:  # every verdict figure, whole, in its block (joint heads it)
                assert f": {row[i][0]}" in block.replace("\n  ", "   "), (heads[i], block)
            continue
        line = next(line for line in lines if re.match(rf"^[│ ]*{j}\s", line))
        shown = [i for i in range(len(heads)) if note is None or heads[i] not in _left_out(note)]
        assert set(ORDER[:VERDICT_COLUMNS]) <= set(shown)
        assert re.search(r"[\s│]+".join(re.escape(row[i][0]) for i in shown), line), (line, [row[i][0] for i in shown])
        assert torque in line and margin in line and speed in line
    if width >= 160:
        assert note is None and not blocks and "┃ chapter ┃" in out  # the full, ruled table
    if width == 60 and len(rows) >= 8:
        assert blocks


def _note(out: str, width: int) -> str | None:
    """The line naming the columns left out (rich may have wrapped it at a space)."""
    m = re.search(rf"^not shown at {width} columns: .*?\n(?!  )", out, re.M | re.S)
    return None if m is None else " ".join(line.strip() for line in m.group(0).splitlines())


def _left_out(note: str) -> list[str]:
    return [name.strip() for name in note.split(":", 1)[1].split(",")]


def test_the_narrow_table_names_what_it_leaves_out(report) -> None:
    console, buf = _console(80)
    render_report(report, console)
    out = buf.getvalue()
    assert out.count("not shown at 80 columns") == 1
    note = _note(out, 80)
    assert note is not None
    heads, _ = _joint_cells(report)
    left = _left_out(note)
    # the least important columns go first: what is left out is a tail of ORDER, never a verdict column
    k = len(heads) - len(left)
    assert k >= VERDICT_COLUMNS
    assert left == [heads[i] for i in sorted(ORDER[k:])]


def test_findings_fit_and_keep_every_message_word(report) -> None:
    for width in WIDTHS:
        console, buf = _console(width)
        render_report(report, console)
        out = buf.getvalue()
        _fits(out, width)
        words = set(out.split())
        for f in report.findings[:20]:
            assert set(f.message.split()) <= words, f.message


def test_the_check_command_fits_an_80_column_terminal(tmp_path: Path) -> None:
    """The real command on a pseudo-terminal with COLUMNS=80 (rich reads it), as a user runs it."""
    out = _on_a_terminal(["check", str(_short_gait(tmp_path, "serpentine"))], tmp_path, 80)
    lines = _fits(out, 80)
    assert any(line.startswith("not shown at 80 columns: ") for line in lines)
    assert any(line.startswith("check passed") for line in lines)


def test_sweep_on_an_80_column_terminal(tmp_path: Path) -> None:
    out = _on_a_terminal(["sweep", str(_short_gait(tmp_path, "serpentine")), "--vary",
                          "amplitude=20deg:30deg:10deg", "--jobs", "1"], tmp_path, 80)
    lines = _fits(out, 80)
    assert any(line.startswith("amplitude 20 deg") for line in lines)  # one block per grid point
    assert sum("j8 N m: " in line for line in lines) == 2


def _on_a_terminal(args: list[str], cwd: Path, columns: int) -> str:
    """stdout+stderr of ``gaitc ARGS`` run on a pty whose COLUMNS is ``columns``, ANSI codes removed."""
    master, slave = os.openpty()
    env = {k: v for k, v in os.environ.items() if k not in ("GAITC_DEBUG", "NO_COLOR")}
    env.update(COLUMNS=str(columns), LINES="50", TERM="xterm")
    proc = subprocess.Popen([sys.executable, "-m", "gaitc", *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=slave, stderr=slave)
    os.close(slave)
    chunks = []
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 1.0)
        if ready:
            try:
                data = os.read(master, 65536)
            except OSError:  # EIO: the child closed its side
                break
            if not data:
                break
            chunks.append(data)
        elif proc.poll() is not None:
            break
    os.close(master)
    code = proc.wait(timeout=60)
    text = b"".join(chunks).decode("utf-8", "replace").replace("\r\n", "\n")
    text = ANSI.sub("", text)
    text = "\n".join(line.rsplit("\r", 1)[-1] for line in text.split("\n"))  # progress bars redraw in place
    assert code in (0, 1), text
    return text


# the layout itself, on any table
_WORD = st.text(alphabet="abcdefghij0123456789.-°", min_size=1, max_size=10)
_CELL = st.lists(_WORD, min_size=0, max_size=6).map(" ".join)


@settings(max_examples=150, deadline=None)
@given(data=st.data(), ncols=st.integers(1, 9), nrows=st.integers(0, 5), width=st.integers(30, 200))
def test_any_table_fits_any_width_without_cutting_a_cell(data, ncols: int, nrows: int, width: int) -> None:
    heads = data.draw(st.lists(_WORD, min_size=ncols, max_size=ncols, unique=True))
    rows = data.draw(st.lists(st.lists(_CELL, min_size=ncols, max_size=ncols), min_size=nrows, max_size=nrows))
    order = data.draw(st.permutations(range(ncols)))
    required = data.draw(st.integers(1, ncols))
    columns = [Column(h, data.draw(st.sampled_from(["left", "right"]))) for h in heads]
    console, buf = _console(width)
    layout = show_table(console, "title", columns, rows, order=order, required=required)
    out = buf.getvalue()
    assert all(cell_len(line) <= width for line in out.splitlines()), out
    words = out.split()
    shown = range(ncols)
    if layout == "fewer":
        note = _note(out, width)
        assert note is not None
        left = _left_out(note)
        shown = [i for i in range(ncols) if heads[i] not in left]
        assert set(order[:required]) <= set(shown)
    for row in rows:
        for i in shown:
            for word in row[i].split():
                assert word in words, (word, out)
            if layout in ("full", "unruled", "fewer") and 0 < cell_len(row[i]) <= SHORT:
                assert any(row[i] in line for line in out.splitlines()), (row[i], out)  # never wrapped


@pytest.mark.parametrize("width", WIDTHS)
def test_print_table_fits_the_terminal(width: int, monkeypatch, capsys) -> None:
    """Every other table (sweep, simulate, tune, stream, list, ports) is a print_table: here simulate's
    widest, the joint torques of a 16-link body."""
    from gaitc.cli import output, tables

    heads = ["joint", "axis", "peak N m", "raw peak", "RMS", "estimate", "ratio", "stall", "saturated",
             "max error deg", "tracking"]
    rows = [[f"j{k + 1}", "pitch" if k % 2 else "yaw", "0.123", "0.456", "0.078", "0.110", "1.12", "1.5",
             "12.5% SAT" if k == 3 else "0.0%", "4.2", "LOST" if k == 3 else "ok"] for k in range(15)]
    monkeypatch.setattr(output, "is_terminal", lambda: True)
    monkeypatch.setenv("COLUMNS", str(width))
    tables.print_table("Joint torques (simulated vs the built-in estimator, stick friction)", heads, rows)
    out = capsys.readouterr().out
    lines = _fits(out, width)
    for row in rows:
        for cell in row:
            assert any(cell in line for line in lines), (cell, out)
    if width >= 160:
        assert "┃ max error deg ┃" in out

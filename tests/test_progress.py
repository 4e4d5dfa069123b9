"""One progress display for every long command: drawn on a terminal only, driven by the work's own
callbacks, rendered in the CLI layer (the stages never import rich)."""

from __future__ import annotations

import ast
import io
import re
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console

import gaitc
from gaitc.cli import progress as progress_mod
from gaitc.cli.progress import ProgressBar, StreamBar
from tests.helpers import FakeClock, run_cli, trajectory_of

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


def _terminal() -> tuple[Console, io.StringIO]:
    buf = io.StringIO()
    return Console(file=buf, force_terminal=True, width=100), buf


def _drawn(buf: io.StringIO) -> list[str]:
    """Every state of the bar that was drawn, in order (a redraw starts with a carriage return)."""
    return [s.strip() for s in ANSI.sub("", buf.getvalue()).split("\r") if s.strip()]


@pytest.fixture
def terminal(monkeypatch):
    """The CLI's bars drawn on a recorded console forced to be a terminal."""
    console, buf = _terminal()
    monkeypatch.setattr(progress_mod, "terminal_console", lambda: console)
    return buf


def test_the_bar_shows_what_the_work_reports_on_the_injected_clock():
    console, buf = _terminal()
    clock = FakeClock(start=0.0, tick=0.0)
    with ProgressBar("sweep x", 4, console=console, clock=clock.clock, auto_refresh=False) as bar:
        for _ in range(4):
            clock.sleep(2.0)
            bar.advance(1)
            bar.refresh()
    states = _drawn(buf)
    assert states[0].startswith("sweep x") and "0/4" in states[0]
    assert "2/4" in states[2] and "0:00:04" in states[2]  # elapsed on the fake clock
    assert "4/4" in states[-1] and "0:00:08" in states[-1]


def test_nothing_is_drawn_when_stderr_is_not_a_terminal(monkeypatch):
    monkeypatch.setattr(progress_mod, "on_terminal", lambda: False)
    bar = ProgressBar("check")
    assert not bar.enabled
    with bar:
        bar.tick(1, 2)
    assert bar._bar is None


@pytest.mark.parametrize("args", [
    ["check", "flapping", "--duration", "3"],
    ["compile", "flapping", "--duration", "3", "--target", "csv"],
    ["stream", "flapping", "--duration", "3", "--dry-run"],
    ["sweep", "flapping", "--duration", "3", "--vary", "amplitude=8deg,9deg", "--jobs", "1"],
])
def test_long_commands_add_nothing_to_stderr_off_a_terminal(args):
    code, _, err = run_cli(args)
    assert code in (0, 1), err
    assert err == "" or all(line.startswith("gaitc: ") for line in err.splitlines()), err


@pytest.mark.parametrize(("args", "label", "end"), [
    (["check", "flapping", "--duration", "3"], "check flapping", "100%"),
    (["sweep", "flapping", "--duration", "3", "--vary", "amplitude=8deg,9deg,10deg", "--jobs", "1"],
     "sweep flapping", "3/3"),
    (["tune", "flapping", "--duration", "3", "--adjust", "amplitude", "--within", "5deg:10deg", "--points", "3",
      "--jobs", "1"], "tune amplitude", "/3"),
    (["stream", "flapping", "--duration", "3", "--rate", "10", "--dry-run"], "flapping -> nowhere", "/"),
])
def test_long_commands_draw_their_bar_on_a_terminal(terminal, args, label, end):
    code, _, err = run_cli(args)
    assert code in (0, 1), err
    states = [s for s in _drawn(terminal) if s.startswith(label)]
    assert states, _drawn(terminal)
    assert end in states[-1], states[-1]


def test_the_gif_bar_moves_with_every_frame_drawn(terminal, tmp_path, monkeypatch):
    ticks: list[tuple[float, float | None]] = []
    real = ProgressBar.tick
    monkeypatch.setattr(ProgressBar, "tick", lambda self, done, total=None: (ticks.append((done, total)),
                                                                             real(self, done, total))[1])
    code, out, err = run_cli(["plot", "flapping", "--duration", "2", "--max-frames", "5", "-o",
                              str(tmp_path / "f.gif")])
    assert code == 0, err
    frames = int(re.search(r"(\d+) frames", out).group(1))
    assert ticks == [(1, 3)] + [(1 + k, 1 + frames) for k in range(1, frames + 1)]
    states = [s for s in _drawn(terminal) if s.startswith("plot flapping")]
    assert "100%" in states[-1]


def test_the_checks_report_their_progress_in_order():
    from gaitc.check import run_checks
    from gaitc.cli.common import GaitOptions

    traj, prof = GaitOptions(duration=2.0).load("flapping", None)
    ticks: list[tuple[int, int]] = []
    run_checks(traj, prof, progress=lambda done, total: ticks.append((done, total)))
    done = [d for d, _ in ticks]
    assert len(ticks) >= 4 and done == sorted(done) and ticks[-1][0] == ticks[-1][1]
    assert len({t for _, t in ticks}) == 1


def test_the_stream_bar_is_drawn_in_the_loops_idle_time_on_its_clock():
    from gaitc.files.profile import load_profile
    from gaitc.stream import session
    from gaitc.stream.transport import NullTransport

    profile = load_profile("chen2007-spatial")
    angles = np.tile(np.linspace(0.05, 0.2, len(profile.joints)), (40, 1))
    plan = session.build_plan(trajectory_of(profile, angles, 20.0), profile)
    console, buf = _terminal()
    fake = FakeClock()
    bar = StreamBar(len(plan.frames), plan.rate, "test -> nowhere", console=console, clock=fake.clock)
    result = session.run_stream(plan, NullTransport(), progress=bar, dry_run=True, clock=fake.clock,
                                sleep=fake.sleep)
    assert result.outcome == "completed"
    states = [s for s in _drawn(buf) if s.startswith("test -> nowhere")]
    assert len(states) > 3  # drawn as it went, not only at the end
    total = len(plan.frames)
    assert f"{total}/{total}" in states[-1]
    assert "20.0 Hz" in " ".join(states)  # the live rate, on the fake clock


def test_the_stages_never_import_rich():
    """Progress reaches the core as callbacks; only the CLI layer draws (check/render.py is being
    moved to the CLI by issue 13 and is left out here)."""
    root = Path(gaitc.__file__).parent
    offenders = []
    for path in root.rglob("*.py"):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("cli/") or rel in ("check/render.py", "sim/report.py"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            if any(n == "rich" or n.startswith("rich.") for n in names):
                offenders.append(rel)
    assert offenders == []

"""The hostile-file corpus (tests/data/hostile/, made by tests/corpus/generate.py): every file is refused
with exit 2 and a location, without a traceback, and nothing is executed or written."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import run_cli

CORPUS = Path(__file__).parent / "data" / "hostile"
MANIFEST = json.loads((CORPUS / "MANIFEST.json").read_text(encoding="utf-8"))


def _commands(role: str, path: str, out: str) -> list[list[str]]:
    if role == "gait":
        return [["check", path], ["compile", path, "-o", out]]
    if role == "profile":
        return [["check", "flapping", "--duration", "5", "--profile", path],
                ["compile", "flapping", "--duration", "5", "--profile", path, "-o", out]]
    return [["check", path], ["compile", path, "--target", "ssc32", "-o", out]]


def _refused(args: list[str], path: str, line: bool) -> str:
    code, _, err = run_cli(args)
    name = re.escape(path)
    assert code == 2, (args, code, err[-400:])
    assert "Traceback" not in err and "internal error" not in err, err[-400:]
    assert re.search(rf"{name}(:\d+:\d+)?: ", err), err[-400:]
    if line:
        assert re.search(rf"{name}:\d+:\d+: ", err), err[-400:]
    return err


def test_corpus_is_current_and_large():
    """The committed corpus is what the script generates (grow it there), and covers every class."""
    done = subprocess.run([sys.executable, str(Path(__file__).parent / "corpus" / "generate.py"), "--check"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    classes = {case["class"] for case in MANIFEST}
    assert {"number", "tag", "alias", "nesting", "merge", "structure", "binary", "text", "count", "bounds",
            "fuzz"} <= classes
    assert len(MANIFEST) > 500


def test_every_corpus_file_is_refused_with_a_location(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # `touch PWNED` in a tag would land here
    failures = []
    for index, case in enumerate(MANIFEST):
        path = str(CORPUS / case["file"])
        commands = _commands(case["as"], path, str(tmp_path / "out.json"))
        if case["class"] in ("number", "fuzz") and index % 4:
            commands = commands[:1]  # the many variants of one value: compile (the same reading) for every 4th
        for args in commands:
            try:
                _refused(args, path, case["line"])
            except AssertionError as exc:
                failures.append(f"{case['file']}: {exc}")
    assert not failures, f"{len(failures)} refusals failed:\n" + "\n".join(failures[:20])
    assert os.listdir(tmp_path) == []  # nothing executed, nothing written


# -- files that cannot be committed: special files and sizes ------------------------------------------

GAIT = "gait: g\nkind: traveling-wave\namplitude: 30deg\nwaves: 1\nmotion: {speed: 5 cm/s, duration: 2 s}\n"


@pytest.fixture
def specials(tmp_path):
    """name -> path of a FIFO, a device (via a symlink), a directory, a symlink loop and sparse oversized files."""
    made = {}
    for ext in ("yaml", "json", "csv"):
        fifo = tmp_path / f"fifo.{ext}"
        os.mkfifo(fifo)
        made[f"fifo.{ext}"] = fifo
        zero = tmp_path / f"zero.{ext}"
        zero.symlink_to("/dev/zero")
        made[f"zero.{ext}"] = zero
        folder = tmp_path / f"folder.{ext}"
        folder.mkdir()
        made[f"folder.{ext}"] = folder
        loop = tmp_path / f"loop.{ext}"
        loop.symlink_to(loop.name)
        made[f"loop.{ext}"] = loop
        big = tmp_path / f"big.{ext}"
        with open(big, "wb") as fh:
            fh.truncate(2 * 2**30)  # 2 GiB, sparse: refused before a byte is read
        made[f"big.{ext}"] = big
    return made


@pytest.mark.parametrize("kind", ["fifo", "zero", "folder", "loop", "big"])
def test_special_and_oversized_files_are_refused_without_reading(specials, tmp_path, kind):
    before = sorted(os.listdir(tmp_path))
    for ext in ("yaml", "json", "csv"):
        path = str(specials[f"{kind}.{ext}"])
        _refused(["check", path], path, line=False)
    path = str(specials[f"{kind}.yaml"])
    _refused(["check", "flapping", "--profile", path], path, line=False)
    seq = tmp_path / "seq.yaml"
    seq.write_text(f"gait: s\nsequence:\n  - use: {path}\n", encoding="utf-8")
    err = _refused(["check", str(seq)], str(seq), line=True)
    assert "3:" in err
    prof = tmp_path / "named.yaml"
    prof.write_text(GAIT + f"profile: {path}\n", encoding="utf-8")
    _refused(["check", str(prof)], path, line=False)
    seq.unlink()
    prof.unlink()
    assert sorted(os.listdir(tmp_path)) == before

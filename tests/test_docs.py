"""The documentation's examples run, and the figures it quotes are what the commands print.

Convention (CONTRIBUTING.md): an HTML comment marks an example as runnable.

- ``<!-- run: exit=0 -->`` right before a fenced block: every ``gaitc`` command in the block runs (one
  per line, ``\\`` continues a line, ``&&`` chains, ``$ `` marks the commands of a transcript, ``#``
  starts a comment; other commands such as ``pip install`` are not run) and must exit with one of
  the codes given (``exit=0,1``).
- ``<!-- check: cmd="gaitc ..." exit=0 -->`` anywhere: the command given runs (for figures quoted in
  prose or a table rather than under a command).
- ``reduce="--duration 4"``: those arguments are added to each command (a slow example run shorter);
  the marker's own text must then appear in the page, so the reader is told.
- Each ``expect: /REGEX/ = V1, V2 ± TOL`` line under the marker ties figures of the text to the
  output: the regex's groups (in the joined stdout and stderr) must equal the values (numbers within
  TOL, default 0, words exactly), and every value, as written, must appear in the page's text
  between the marker and the next heading (markers may stand one after another).

Commands run in-process (``gaitc.cli.main``) in an empty temporary directory with ``docs/figures/``
made in it, so that examples writing files write there; each distinct command runs once.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from tests.helpers import run_cli

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
MARK = re.compile(r"<!--\s*(run|check):(.*?)-->", re.S)
EXPECT = re.compile(r"^\s*expect:\s*/(?P<regex>.+)/\s*=\s*(?P<values>.+?)(?:\s*±\s*(?P<tol>[0-9.eE+-]+))?\s*$")
FENCE = re.compile(r"\s*```[^\n]*\n(?P<body>.*?)^```", re.S | re.M)


@dataclass
class Expect:
    regex: str
    values: list[str]
    tolerance: float


@dataclass
class Example:
    doc: Path
    line: int
    commands: list[list[str]]
    exits: set[int]
    expects: list[Expect] = field(default_factory=list)
    region: str = ""  # the page's text from the marker to the next heading, markers left out
    reduce: str = ""

    @property
    def id(self) -> str:
        return f"{self.doc.relative_to(ROOT)}:{self.line}"


def _commands(block: str) -> list[list[str]]:
    """The gaitc commands of a fenced block (see the module docstring)."""
    text = re.sub(r"\\\n", " ", block)
    lines = text.splitlines()
    if any(line.startswith("$ ") for line in lines):
        lines = [line[2:] for line in lines if line.startswith("$ ")]
    out = []
    for line in lines:
        for part in line.split("&&"):
            words = shlex.split(part, comments=True)
            if words and words[0] == "gaitc":
                out.append(words[1:])
    return out


def _visible(text: str) -> str:
    return MARK.sub(" ", text)


def _next_heading(text: str, start: int) -> int:
    """Where the first Markdown heading after ``start`` begins (a ``#`` line outside fenced blocks)."""
    inside = False
    at = 0
    for line in text.splitlines(keepends=True):
        if line.startswith("```"):
            inside = not inside
        elif at >= start and not inside and line.startswith("#"):
            return at
        at += len(line)
    return len(text)


def examples() -> list[Example]:
    found = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for m in MARK.finditer(text):
            kind, body = m.group(1), m.group(2)
            head, *rest = body.strip().splitlines() or [""]
            attrs = dict(item.split("=", 1) for item in shlex.split(head) if "=" in item)
            exits = {int(v) for v in attrs.get("exit", "0").split(",")}
            region = _visible(text[m.end():_next_heading(text, m.end())])
            if kind == "run":
                fence = FENCE.match(text, m.end())
                assert fence, f"{doc.name}: a run: marker must stand right before a fenced block"
                commands = _commands(fence.group("body"))
            else:
                assert "cmd" in attrs, f"{doc.name}: a check: marker needs cmd=\"gaitc ...\""
                words = shlex.split(attrs["cmd"])
                assert words[0] == "gaitc", attrs["cmd"]
                commands = [words[1:]]
            reduce = attrs.get("reduce", "")
            if reduce:
                commands = [[*c, *shlex.split(reduce)] for c in commands]
            expects = []
            for line in rest:
                if not line.strip():
                    continue
                e = EXPECT.match(line)
                assert e, f"{doc.name}: cannot read marker line {line!r}"
                expects.append(Expect(e["regex"], [v.strip() for v in e["values"].split(",")],
                                      float(e["tol"] or 0.0)))
            found.append(Example(doc, text.count("\n", 0, m.start()) + 1, commands, exits, expects, region,
                                 reduce))
    return found


EXAMPLES = examples()
_RESULTS: dict[tuple[str, ...], tuple[int, str]] = {}


def _run(args: list[str], tmp_path: Path, monkeypatch) -> tuple[int, str]:
    key = tuple(args)
    if key not in _RESULTS:
        (tmp_path / "docs" / "figures").mkdir(parents=True, exist_ok=True)
        monkeypatch.chdir(tmp_path)
        code, out, err = run_cli(args)
        _RESULTS[key] = (code, out + err)
    return _RESULTS[key]


def test_the_docs_mark_their_examples():
    """The markers are read (a typo would silently drop an example); the pages that quote figures
    of commands have them."""
    assert len(EXAMPLES) >= 8
    marked = {e.doc.name for e in EXAMPLES}
    assert {"README.md", "analysis.md"} <= marked
    for e in EXAMPLES:
        assert e.commands, f"{e.id}: a marked example with no gaitc command"
        if e.reduce:
            assert e.reduce in _visible(e.doc.read_text(encoding="utf-8")), \
                f"{e.id}: run with {e.reduce!r}, and the page must say so"


def _number(text: str) -> float | None:
    try:
        return float(text.replace("\u2212", "-"))
    except ValueError:
        return None


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.id for e in EXAMPLES])
def test_an_example_runs_and_prints_the_figures_its_page_quotes(example: Example, tmp_path, monkeypatch):
    outputs = []
    for args in example.commands:
        code, output = _run(args, tmp_path, monkeypatch)
        assert code in example.exits, f"{example.id}: gaitc {shlex.join(args)} exited {code}:\n{output[-2000:]}"
        outputs.append(output)
    output = "\n".join(outputs)
    for e in example.expects:
        m = re.search(e.regex, output, re.M)
        assert m, f"{example.id}: /{e.regex}/ not in the output:\n{output[-3000:]}"
        got = list(m.groups())
        assert len(got) == len(e.values), f"{example.id}: /{e.regex}/ has {len(got)} groups, {len(e.values)} values"
        for value, text in zip(e.values, got, strict=True):
            assert value in example.region, f"{example.id}: the page does not quote {value!r} where it marks it"
            want, have = _number(value), _number(text)
            if want is None:
                assert text == value, f"{example.id}: /{e.regex}/ printed {text!r}, the page says {value!r}"
            else:
                assert have is not None and abs(have - want) <= e.tolerance + 1e-12, \
                    f"{example.id}: /{e.regex}/ printed {text}, the page says {value} (± {e.tolerance:g})"


def test_the_benchmark_figures_are_a_generated_section_with_date_and_machine():
    from benchmarks.readme import BEGIN, END

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert text.count(BEGIN) == 1 and text.count(END) == 1
    block = text.split(BEGIN, 1)[1].split(END, 1)[0].strip().splitlines()
    assert re.match(r"Generated by `python benchmarks/readme.py` on \d{4}-\d\d-\d\d \d\d:\d\d UTC, on .+ logical "
                    r"CPUs.*Python \d", block[0]), block[0]
    rows = [line for line in block if line.startswith("| ") and not line.startswith("| figure")]
    assert rows and all(re.search(r"\| (met|NOT met|not judged) \|$", row) for row in rows), rows


def test_the_generator_rewrites_its_section_and_nothing_else():
    from benchmarks.readme import BEGIN, END, replace_section, section
    from benchmarks.scale import Figure

    block = section([Figure("x", "1 ms", "< 2 ms", True), Figure("y", "3 MB", "< 2 MB", False),
                     Figure("z", "quick", "-", None)], "2026-01-02 03:04 UTC", "a test machine, 2 logical CPUs",
                    0.5, False)
    page = f"# t\n\nbefore\n\n{BEGIN}\nold figures\n{END}\n\nafter\n"
    new = replace_section(page, block)
    assert new.startswith("# t\n\nbefore\n\n" + BEGIN) and new.endswith(END + "\n\nafter\n")
    assert "old figures" not in new
    assert "| x | 1 ms | < 2 ms | met |" in new and "| y | 3 MB | < 2 MB | NOT met |" in new
    assert "| z | quick | - | not judged |" in new
    assert "on 2026-01-02 03:04 UTC, on a test machine, 2 logical CPUs (load average 0.50" in new
    with pytest.raises(SystemExit):
        replace_section("no block here", block)

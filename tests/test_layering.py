"""The package's import graph: no cycles, and every stage imports only the stages below it.

Every import counts: at module level, inside functions, under ``if TYPE_CHECKING``, and a string
that names a gaitc module (how the registries and the CLI load modules lazily, by name). An import
points at the module it names (``from gaitc.files import units`` at ``gaitc.files.units``; ``from
gaitc.files.units import parse_quantity`` at ``gaitc.files.units``). The package ``__init__`` that
Python runs before a submodule is not counted as an import of the submodule's: it is a module of
its own and held to the same rules.

The stages, bottom up (the README's layout table):

    types     gaitc.types, gaitc.errors (import nothing of gaitc but gaitc._record, which imports nothing
              of gaitc); gaitc.registry, gaitc._heap
    files     gaitc.files
    gait      gaitc.gait, gaitc.kinds
    physics   gaitc.dynamics, gaitc.sim
    targets   gaitc.protocols, gaitc.targets
    check     gaitc.check
    live      gaitc.stream, gaitc.emulate
    studies   gaitc.analysis, gaitc.plot
    cli       gaitc.cli, gaitc.__main__

The registries (``gaitc.registry``) are the one place a low module names higher ones: their tables
of built-in plug-ins are names, loaded on first use; those names count for cycles, not for layering.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "gaitc"

STAGES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("types", ("gaitc.types", "gaitc.errors", "gaitc.registry", "gaitc._heap", "gaitc._record")),
    ("files", ("gaitc.files",)),
    ("gait", ("gaitc.gait", "gaitc.kinds")),
    ("physics", ("gaitc.dynamics", "gaitc.sim")),
    ("targets", ("gaitc.protocols", "gaitc.targets")),
    ("check", ("gaitc.check",)),
    ("live", ("gaitc.stream", "gaitc.emulate")),
    ("studies", ("gaitc.analysis", "gaitc.plot")),
    ("cli", ("gaitc.cli", "gaitc.__main__", "gaitc")),
)
ENTRY_POINT_GROUPS = ("gaitc.kinds", "gaitc.targets")  # strings that name a group of plug-ins, not a module
CORE = ("types", "files", "gait", "physics", "targets", "check")  # the pipeline without its front ends
PRESENTATION = ("rich", "click", "serial", "matplotlib", "mujoco", "PIL")


@dataclass(frozen=True)
class Import:
    source: str  # the importing module
    target: str  # the gaitc module or the outside top-level package it names
    line: int
    how: str  # "import", "lazy" (inside a function), "name" (a string naming a module)

    def __str__(self) -> str:
        return f"{self.source} -> {self.target} ({_path(self.source)}:{self.line}, {self.how})"


def _modules() -> dict[str, Path]:
    mods = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        mods[".".join(parts)] = path
    return mods


MODULES = _modules()


def _path(module: str) -> str:
    return str(MODULES[module].relative_to(PACKAGE.parent))


def _resolve(name: str) -> str | None:
    """The gaitc module ``name`` is or lies in (``gaitc.x.y:attr`` and ``gaitc.x.Class`` -> ``gaitc.x``)."""
    name = name.split(":")[0]
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _docstrings(tree: ast.AST) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                ids.add(id(body[0].value))
    return ids


def _names_a_module(text: str) -> bool:
    """Whether a string is a gaitc module's dotted name (``gaitc.x.y`` or ``gaitc.x.y:ATTR``)."""
    name = text.split(":")[0]
    return name in MODULES and name != "gaitc" and name not in ENTRY_POINT_GROUPS and text.count(":") <= 1


def imports_of(module: str, text: str | None = None) -> list[Import]:
    """Every import of ``module`` (its source, or ``text``), gaitc's and outside packages', wherever it stands."""
    path = MODULES[module]
    tree = ast.parse(path.read_text() if text is None else text, str(path))
    is_package = path.name == "__init__.py"
    docs = _docstrings(tree)
    found: list[Import] = []

    def add(name: str, line: int, how: str) -> None:
        if name == "gaitc" or name.startswith("gaitc."):
            target = _resolve(name)
            if target is not None and target != module:
                found.append(Import(module, target, line, how))
        else:
            found.append(Import(module, name.split(".")[0], line, how))

    def visit(node: ast.AST, lazy: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = lazy or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
            how = "lazy" if inner else "import"
            if isinstance(child, ast.Import):
                for alias in child.names:
                    add(alias.name, child.lineno, how)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = module.split(".") if is_package else module.split(".")[:-1]
                    base = base[: len(base) - child.level + 1]
                    origin = ".".join([*base, child.module] if child.module else base)
                else:
                    origin = child.module or ""
                for alias in child.names:
                    full = f"{origin}.{alias.name}"
                    add(full if _resolve(full) == full else origin, child.lineno, how)
            elif (isinstance(child, ast.Constant) and isinstance(child.value, str) and id(child) not in docs
                  and _names_a_module(child.value)):
                add(child.value, child.lineno, "name")
            visit(child, inner)

    visit(tree, False)
    return list(dict.fromkeys(found))  # one per (target, line): ``from m import a, b`` is one import


ALL = {m: imports_of(m) for m in MODULES}


def _stage(module: str) -> int:
    best, rank = -1, -1
    for i, (_, prefixes) in enumerate(STAGES):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, rank = len(p), i
    assert rank >= 0, f"{module} is in no stage: add it to STAGES and to the README's layout table"
    return rank


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one member (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def _gaitc_imports() -> list[Import]:
    return [i for imports in ALL.values() for i in imports if i.target in MODULES]


def _registry_name(i: Import) -> bool:
    """A built-in plug-in named in a registry's table: loaded on first use, above the registry by design."""
    return i.source == "gaitc.registry" and i.how == "name"


def _explain(cycle: list[str]) -> str:
    members = set(cycle)
    return "\n  ".join(str(i) for i in _gaitc_imports() if i.source in members and i.target in members)


# ----------------------------------------------------------------------------------------- the walker


PROBE = '''"""gaitc.files.units in a docstring is no import."""
from typing import TYPE_CHECKING
import gaitc.errors
from gaitc.files import units
from . import engines
from .limits import check_limits
if TYPE_CHECKING:
    from gaitc.types import Report
TABLE = {"x": "gaitc.cli.compile_cmd", "y": "gaitc.gait.plan:resolve", "group": "gaitc.kinds", "text": "gaitc.nowhere"}
def later():
    import rich
    from gaitc.dynamics import estimate
    return lambda: __import__("x")
class C:
    def method(self):
        from gaitc.sim.run import simulate
'''


def test_the_walker_sees_every_kind_of_import():
    """Module level, relative, under TYPE_CHECKING, inside functions and methods, and a module's name
    in a string (not a docstring, not an entry-point group, not a name of no module)."""
    found = {(i.target, i.how) for i in imports_of("gaitc.check", PROBE)}
    assert found == {
        ("typing", "import"), ("gaitc.errors", "import"), ("gaitc.files.units", "import"),
        ("gaitc.check.engines", "import"), ("gaitc.check.limits", "import"), ("gaitc.types", "import"),
        ("gaitc.cli.compile_cmd", "name"), ("gaitc.gait.plan", "name"),
        ("rich", "lazy"), ("gaitc.dynamics", "lazy"), ("gaitc.sim.run", "lazy"),
    }


def test_a_cycle_is_found():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


# ------------------------------------------------------------------------------------------ the rules


def test_no_import_cycles():
    graph = {m: {i.target for i in ALL[m] if i.target in MODULES} for m in MODULES}
    cycles = _cycles(graph)
    assert not cycles, "import cycles:\n" + "\n".join(f"{c}:\n  {_explain(c)}" for c in cycles)


def test_no_cycles_between_packages():
    def package(m: str) -> str:
        return ".".join(m.split(".")[:2])

    graph: dict[str, set[str]] = {}
    for i in _gaitc_imports():
        if _registry_name(i):
            continue
        a, b = package(i.source), package(i.target)
        if a != b:
            graph.setdefault(a, set()).add(b)
    assert not _cycles(graph), _cycles(graph)


def test_every_stage_imports_only_the_stages_below():
    upward = [i for i in _gaitc_imports() if _stage(i.target) > _stage(i.source) and not _registry_name(i)]
    assert not upward, "imports of a higher stage:\n" + "\n".join(
        f"{i}  [{STAGES[_stage(i.source)][0]} -> {STAGES[_stage(i.target)][0]}]" for i in upward)


def test_the_types_module_imports_nothing_of_gaitc():
    """... but the record decorator of its classes, which imports nothing of gaitc at all."""
    assert [str(i) for i in ALL["gaitc.types"] if i.target in MODULES and i.target != "gaitc._record"] == []
    assert [str(i) for i in ALL["gaitc.errors"] if i.target in MODULES and i.target != "gaitc._record"] == []
    assert [str(i) for i in ALL["gaitc._record"] if i.target in MODULES] == []


@pytest.mark.parametrize("stage", CORE)
def test_the_core_never_imports_a_front_end(stage):
    """No CLI, rich, click, pyserial, matplotlib or mujoco in the pipeline's core: they belong to
    the front ends (cli, stream, plot, sim through its one gate)."""
    rank = [name for name, _ in STAGES].index(stage)
    bad = [str(i) for m in MODULES if _stage(m) == rank for i in ALL[m]
           if i.target in PRESENTATION and not (m.startswith("gaitc.sim") and i.target == "mujoco")]
    assert not bad, "\n".join(bad)


def test_rendering_lives_in_the_cli():
    """rich (tables and colour for people) is imported only under gaitc.cli."""
    bad = [str(i) for m in MODULES for i in ALL[m] if i.target == "rich" and not m.startswith("gaitc.cli")]
    assert not bad, "\n".join(bad)


def test_a_kind_never_imports_a_target():
    bad = [str(i) for m in MODULES if m.startswith("gaitc.kinds") for i in ALL[m]
           if i.target.startswith(("gaitc.targets", "gaitc.protocols"))]
    assert not bad, "\n".join(bad)


def test_a_target_never_imports_stream_or_the_estimator():
    forbidden = ("gaitc.stream", "gaitc.emulate", "gaitc.check", "gaitc.dynamics.estimator", "serial")
    bad = [str(i) for m in MODULES if m.startswith(("gaitc.targets", "gaitc.protocols")) for i in ALL[m]
           if i.target == "serial" or i.target.startswith(forbidden)]
    assert not bad, "\n".join(bad)


def test_the_protocols_and_the_emulators_decoders_stand_apart():
    """The wire encoders import nothing of gaitc outside gaitc.protocols, and the virtual controller
    never imports them: its independent decoders are what the tests of the encoders lean on."""
    encoders = [str(i) for m in MODULES if m.startswith("gaitc.protocols") for i in ALL[m]
                if i.target in MODULES and not i.target.startswith("gaitc.protocols")]
    assert not encoders, "\n".join(encoders)
    emulator = [str(i) for m in MODULES if m.startswith("gaitc.emulate") for i in ALL[m]
                if i.target.startswith("gaitc.protocols")]
    assert not emulator, "\n".join(emulator)

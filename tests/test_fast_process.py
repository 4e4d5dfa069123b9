"""A fast process (issue 14, item 3): lazy registries, rich only on a terminal, nothing scanned that is
not needed. The speed itself is a benchmark (benchmarks/scale.py); these tests hold the mechanisms."""

from __future__ import annotations

import importlib
import importlib.metadata
import io
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rich.console import Console

import gaitc.kinds
import gaitc.targets
from gaitc.cli.check_render import render_report
from gaitc.cli.output import PlainConsole, console
from gaitc.errors import InputError, did_you_mean
from gaitc.registry import Registry
from tests.test_check_report import NEAR, TORQUE, _report

ROOT = Path(__file__).resolve().parents[1]


def _registered_by(package) -> dict[str, str]:
    """name -> module for every module of ``package`` that registers an entry on import."""
    found = {}
    for info in pkgutil.iter_modules(package.__path__):
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        item = getattr(module, "TARGET", None) or getattr(module, "KIND", None)
        if item is not None:
            found[item.name] = module.__name__
    return found


@pytest.mark.parametrize("package", [gaitc.targets, gaitc.kinds])
def test_the_builtin_table_names_every_module_that_registers(package):
    assert _registered_by(package) == package.BUILTIN


@pytest.mark.parametrize("package, registry", [(gaitc.targets, gaitc.targets.TARGETS),
                                               (gaitc.kinds, gaitc.kinds.KINDS)])
def test_each_builtin_name_finds_its_modules_entry(package, registry):
    for name, module in package.BUILTIN.items():
        item = registry.get(name)
        assert item.name == name
        assert item is (getattr(importlib.import_module(module), "TARGET", None)
                        or importlib.import_module(module).KIND)


def _counting_entry_points(monkeypatch, eps: list) -> list:
    """Replace the entry-point scan by ``eps`` for group ``test.group``; the list of groups asked for."""
    calls = []

    def entry_points(**kw):
        calls.append(kw.get("group"))
        return eps if kw.get("group") == "test.group" else []

    monkeypatch.setattr(importlib.metadata, "entry_points", entry_points)
    return calls


HOLDER: list = []  # the registry the throw-away modules below register into
REGISTERS = "import tests.test_fast_process as t\nt.HOLDER[0].register({name!r}, {value!r})\n"


def _module(tmp_path, monkeypatch, name: str, source: str) -> importlib.metadata.EntryPoint:
    """A throw-away module ``name`` (importable for this test) and an entry point naming it."""
    (tmp_path / f"{name}.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, name, raising=False)
    return importlib.metadata.EntryPoint(name, name, "test.group")


def _registry(monkeypatch, builtin: dict[str, str]) -> Registry[str]:
    reg: Registry[str] = Registry("widget", builtin, "test.group")
    monkeypatch.setattr(sys.modules[__name__], "HOLDER", [reg])
    return reg


def test_a_builtin_name_imports_its_module_alone_and_scans_no_entry_points(tmp_path, monkeypatch):
    _module(tmp_path, monkeypatch, "_registry_alpha", REGISTERS.format(name="alpha", value="A"))
    _module(tmp_path, monkeypatch, "_registry_beta", REGISTERS.format(name="beta", value="B"))
    reg = _registry(monkeypatch, {"alpha": "_registry_alpha", "beta": "_registry_beta"})
    calls = _counting_entry_points(monkeypatch, [])
    assert reg.get("alpha") == "A" and "alpha" in reg
    assert calls == []  # built in: the entry points were never read
    assert "_registry_alpha" in sys.modules and "_registry_beta" not in sys.modules
    assert reg.names() == ["alpha", "beta"] and "_registry_beta" not in sys.modules
    assert list(reg) == [("alpha", "A"), ("beta", "B")]


def test_an_unknown_name_scans_the_entry_points_once(tmp_path, monkeypatch):
    ep = _module(tmp_path, monkeypatch, "_registry_gamma", REGISTERS.format(name="gamma", value="G"))
    reg = _registry(monkeypatch, {"alpha": "_registry_never_imported"})
    calls = _counting_entry_points(monkeypatch, [ep])
    assert reg.get("gamma") == "G"
    with pytest.raises(InputError, match=r"unknown widget 'gamm'.*did you mean 'gamma'.*known: alpha, gamma"):
        reg.get("gamm")
    assert calls == ["test.group"]  # scanned for the first name not built in, not again
    assert "_registry_never_imported" not in sys.modules


def test_a_plugin_cannot_replace_a_builtin(tmp_path, monkeypatch):
    _module(tmp_path, monkeypatch, "_registry_alpha", REGISTERS.format(name="alpha", value="A"))
    ep = _module(tmp_path, monkeypatch, "_registry_thief", REGISTERS.format(name="alpha", value="stolen"))
    reg = _registry(monkeypatch, {"alpha": "_registry_alpha"})
    _counting_entry_points(monkeypatch, [ep])
    with pytest.warns(UserWarning, match="'alpha' is built in; a plug-in cannot replace it"):
        assert reg.names() == ["alpha"]
    assert reg.get("alpha") == "A"


def test_a_builtin_module_that_does_not_register_its_name_is_a_bug(tmp_path, monkeypatch):
    _module(tmp_path, monkeypatch, "_registry_silent", "")
    reg = _registry(monkeypatch, {"alpha": "_registry_silent"})
    with pytest.raises(RuntimeError, match="did not register"):
        reg.get("alpha")


def _modules_after(args: list[str], **env: str) -> tuple[set[str], str]:
    """The modules a fresh ``gaitc ARGS`` process has imported by its end (stdout a pipe)."""
    code = ("import sys, atexit\n"
            "atexit.register(lambda: sys.__stderr__.write('\\nMODULES ' + ' '.join(sorted(sys.modules))))\n"
            f"from gaitc.cli import main\nmain({args!r})\n")
    clean = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "TTY_COMPATIBLE")}
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          env={**clean, **env}, timeout=300)
    modules = set(proc.stderr.rpartition("MODULES ")[2].split())
    return modules, proc.stdout


def test_check_imports_one_kind_one_target_and_neither_rich_nor_metadata():
    modules, out = _modules_after(["check", "sim16-wave"])
    assert "check passed" in out
    targets = {m for m in modules if m.startswith("gaitc.targets.") and m.count(".") == 2}
    assert targets <= {"gaitc.targets._wire", "gaitc.targets.budget", "gaitc.targets.calibration",
                       "gaitc.targets.maestro"}  # sim16's protocol
    kinds = {m for m in modules if m.startswith("gaitc.kinds.")}
    assert kinds <= {"gaitc.kinds.traveling_wave", "gaitc.kinds.serpenoid"}
    assert not {m for m in modules if m == "rich" or m.startswith(("rich.", "importlib.metadata"))}
    assert not modules & {"statistics", "secrets", "difflib", "json", "csv", "hashlib", "pathlib"}  # ms each
    assert "gaitc.files.sequence_io" not in modules  # a gait, not a compiled sequence
    heavy = ("matplotlib", "mujoco", "serial", "distributed", "scipy", "gaitc.sim", "gaitc.analysis", "gaitc.plot",
             "gaitc.emulate", "gaitc.stream.session", "gaitc.files.profile_io")
    assert not {m for m in modules if any(m == h or m.startswith(h + ".") for h in heavy)}  # extras, other stages


def test_help_imports_no_command_and_no_numpy():
    modules, out = _modules_after(["--help"])
    assert "Commands" in out and "check" in out
    assert "numpy" not in modules and "gaitc.cli.check_cmd" not in modules and "yaml" not in modules


def test_forced_colour_still_gets_rich(monkeypatch):
    modules, out = _modules_after(["check", "sim16-wave"], FORCE_COLOR="1")
    assert "rich.console" in modules and "check passed" in out


def test_console_is_plain_off_a_terminal_and_rich_on_one(monkeypatch, capsys):
    monkeypatch.delenv("FORCE_COLOR", raising=False)
    monkeypatch.delenv("TTY_COMPATIBLE", raising=False)
    assert isinstance(console(), PlainConsole)  # capsys: stdout is not a terminal
    monkeypatch.setenv("TTY_COMPATIBLE", "1")
    assert not isinstance(console(), PlainConsole)
    monkeypatch.setenv("TTY_COMPATIBLE", "0")
    monkeypatch.setenv("FORCE_COLOR", "1")
    assert isinstance(console(stderr=True), PlainConsole)


def test_plain_console_writes_what_rich_writes_off_a_terminal(capsys):
    """rich (the renderer's former console) is the oracle for the plain report."""
    report = _report([TORQUE, NEAR])
    buf = io.StringIO()
    render_report(report, Console(file=buf, force_terminal=False, width=500))
    render_report(report, PlainConsole())
    assert capsys.readouterr().out == buf.getvalue()
    json.loads(report.to_json())  # the report itself is untouched


def test_a_short_check_makes_the_link_frames_once(monkeypatch):
    """sim16-wave is one block for the collision test and for the estimator: its forward kinematics
    is computed once for both (gaitc.check.blocked.whole_frames), with the same report as each
    stage computing its own."""
    from gaitc.check import run_checks
    from gaitc.dynamics import estimator, kinematics
    from gaitc.gait.compiler import compile_gait

    traj, profile = compile_gait("sim16-wave")
    calls = []
    original = kinematics.link_frames

    def counting(*args, **kwargs):
        calls.append(args[1].shape)
        return original(*args, **kwargs)

    monkeypatch.setattr(kinematics, "link_frames", counting)
    monkeypatch.setattr(estimator, "link_frames", counting)
    shared = run_checks(traj, profile)
    assert calls == [traj.angles.shape]
    monkeypatch.setattr("gaitc.check.blocked.whole_frames", lambda profile, traj: None)
    assert run_checks(traj, profile) == shared and len(calls) == 3  # each stage its own: the same report


def test_the_check_path_compiles_no_dataclass():
    """A @dataclass compiles its methods from source (~1 ms a class, ~60 classes on the check path);
    the check path's classes are records (gaitc/_record.py), which compile nothing."""
    code = ("import atexit, dataclasses, sys\n"
            "made = dataclasses._process_class\n"
            "compiled = []\n"
            "def process(cls, init, repr, eq, *rest):\n"
            "    if init or repr or eq:\n"
            "        compiled.append(cls.__module__ + '.' + cls.__qualname__)\n"
            "    return made(cls, init, repr, eq, *rest)\n"
            "dataclasses._process_class = process\n"
            "atexit.register(lambda: sys.__stderr__.write('\\nCOMPILED ' + ' '.join(compiled)))\n"
            "from gaitc.cli import main\nmain(['check', 'sim16-wave'])\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert "check passed" in proc.stdout
    compiled = proc.stderr.rpartition("COMPILED ")[2].split()
    assert [name for name in compiled if name.startswith("gaitc")] == []


def test_exit_skips_the_collection_of_what_lives_to_the_end_but_not_young_garbage():
    """The interpreter's shutdown collections walked every live object (~20 ms of a short check);
    gaitc freezes them at exit (gc.freeze), after collecting the young garbage, whose finalizers
    still run."""
    code = ("import atexit, gc, sys\n"
            "atexit.register(lambda: sys.__stderr__.write('\\nFROZEN %d\\n' % gc.get_freeze_count()))\n"
            "from gaitc.cli import main\n"
            "try:\n    main(['check', 'sim16-wave'])\nexcept SystemExit:\n    pass\n"
            "class Cycle:\n"
            "    def __del__(self):\n        sys.__stderr__.write('\\nFINALIZED\\n')\n"
            "c = Cycle()\nc.me = c\ndel c\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert "check passed" in proc.stdout and proc.returncode == 0
    assert "FINALIZED" in proc.stderr
    assert int(proc.stderr.rpartition("FROZEN ")[2].split()[0]) > 10_000


def test_the_file_digest_is_sha256_with_or_without_the_interpreters_own_module(monkeypatch):
    import hashlib

    from gaitc.files.source import sha256_hex

    data = bytes(range(256)) * 37
    assert sha256_hex(data) == hashlib.sha256(data).hexdigest()
    real = importlib.import_module

    def without_own(name, *args):
        if name in ("_sha2", "_sha256"):
            raise ImportError(name)
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", without_own)
    assert sha256_hex(data) == hashlib.sha256(data).hexdigest() and sha256_hex(b"") == hashlib.sha256(b"").hexdigest()


def test_printable_escapes_what_the_former_control_pattern_did():
    """printable's translation table against the regular expression it replaced (the oracle),
    over every code point, with and without newlines kept."""
    import re

    from gaitc.cli.output import printable

    control = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")

    def escape(m: re.Match[str]) -> str:
        c = m.group()
        return {"\t": "\\t", "\n": "\\n", "\r": "\\r"}.get(c) or (
            f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}")

    every = "".join(chr(c) for c in range(0x110000) if not 0xD800 <= c < 0xE000)
    assert printable(every) == control.sub(escape, every)
    text = "a\nb\x1b[31m\r\n\u202e\tz\n"
    assert printable(text, keep_newlines=True) == "\n".join(control.sub(escape, line) for line in text.split("\n"))
    assert printable(3) == "3"


@pytest.mark.parametrize("given", [None, "3"])
def test_the_process_asks_for_one_blas_thread_unless_the_user_set_a_count(given):
    """A second BLAS thread spun after each threaded call (~40 ms of CPU of a short check): gaitc
    sets the BLAS thread count to 1 before numpy loads, unless the environment sets one."""
    from gaitc.cli import BLAS_THREADS

    code = ("import atexit, os, sys\n"
            f"atexit.register(lambda: sys.__stderr__.write('\\nBLAS ' + ' '.join(os.environ.get(n, '-') "
            f"for n in {BLAS_THREADS!r})))\n"
            "from gaitc.cli import main\nmain(['check', 'sim16-wave'])\n")
    env = {k: v for k, v in os.environ.items() if k not in BLAS_THREADS}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert "check passed" in proc.stdout
    assert proc.stderr.rpartition("BLAS ")[2].split() == [given or "1", "1"]


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="/.aby", max_size=12))
def test_the_path_helpers_say_what_pathlib_says(spec):
    """builtin's path helpers (the check's path goes without pathlib) against PurePosixPath."""
    from pathlib import PurePosixPath

    from gaitc.files.builtin import normal_path, path_name, path_stem, path_suffix

    p = PurePosixPath(spec)
    assert (normal_path(spec), path_name(spec), path_suffix(spec), path_stem(spec)) == (str(p), p.name, p.suffix,
                                                                                          p.stem)


def _resolved_as_before(spec: str, kind: str) -> str:
    """builtin.resolve as it was written with pathlib (the oracle of resolve_name)."""
    from gaitc.files import builtin

    path = Path(spec)
    if path.suffix in (".yaml", ".yml", ".json", ".csv") or builtin.exists(path) or "/" in spec:
        if not builtin.exists(path):
            raise InputError(f"no such file: {spec}")
        return str(path)
    candidate = builtin.folder(kind) / f"{spec}.yaml"
    if builtin.exists(candidate):
        return str(candidate)
    what = "gait" if kind == "gaits" else "profile"
    raise InputError(f"{spec!r} is neither a file nor a built-in {what}"
                     f"{did_you_mean(spec, builtin.names(kind))}; built-in: {', '.join(builtin.names(kind))}")


def test_resolving_a_name_or_path_is_what_the_pathlib_version_gave(tmp_path, monkeypatch):
    from gaitc.files import builtin
    from gaitc.gait.plan import load_gait

    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mine.yaml").write_text("gait: x\n")
    (tmp_path / "plain").write_text("x")
    specs = ["sim16-wave", "traveling-wave", "sim16-wav", "sub/mine.yaml", "./sub/mine.yaml", "sub//mine.yaml",
             "sub/./mine.yaml", "sub/mine.yaml/", "sub", "sub/", "plain", "./plain", "missing.yaml", "missing",
             "", ".", "..", str(tmp_path / "sub" / "mine.yaml"), "//" + str(tmp_path / "plain")[1:], "a\x00b",
             "chen2007-planar", "x.json", "sub/nothing.csv"]
    for kind in ("gaits", "profiles"):
        for spec in specs:
            want = _outcome(_resolved_as_before, spec, kind)
            assert _outcome(builtin.resolve_name, spec, kind) == want, spec
            if want[0] == "ok":
                assert builtin.resolve(spec, kind) == Path(want[1])
    gait = load_gait("./sub/mine.yaml")
    assert gait.file == "sub/mine.yaml" and gait.path == Path("sub/mine.yaml")


def _outcome(call, *args):
    try:
        return ("ok", call(*args))
    except InputError as exc:
        return ("raised", str(exc))

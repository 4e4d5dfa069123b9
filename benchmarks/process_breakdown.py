"""Where the CPU of the whole ``gaitc check sim16-wave`` process goes (issue 14 item 3), beside
``python -c "import numpy"``: start-up, imports by group, class creation, reading, the checks.

    python benchmarks/process_breakdown.py [--runs N] [GAIT]

Each row is the smallest of N fresh processes (CPU time: ``time.process_time`` for the process,
``time.thread_time`` inside it; wall time on a shared machine says more about its load). Each
module's own import time (its imports subtracted, as ``-X importtime`` but in CPU time) is
summed by group; "@dataclass" is the part of a group spent creating dataclasses. The estimator's rows
are functions of gaitc/dynamics under ``outcome``, each counted once however deeply it recurses
(nested rows are parts of the row above them, not additions).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.scale import _child_env  # noqa: E402
from gaitc.cli import BLAS_THREADS  # noqa: E402

#: functions timed inside run_checks: module, name (patched where callers look it up), and depth:
#: a row is part of the nearest row above it of smaller depth
TIMED = [
    ("gaitc.check.limits", "check_limits", 0), ("gaitc.check.blocked", "whole_frames", 0),
    ("gaitc.check.blocked", "blocked_collisions", 0), ("gaitc.dynamics.estimator", "estimate", 0),
    ("gaitc.check.blocked", "blocked_outcome", 0), ("gaitc.dynamics.estimator", "outcome", 1),
    ("gaitc.dynamics.normals", "split_planar", 2), ("gaitc.dynamics.normals", "split_normals", 2),
    ("gaitc.dynamics.tipping", "settle_planar", 2), ("gaitc.dynamics.tipping", "rock_spatial", 2),
    ("gaitc.dynamics.contact", "rest_planar", 2), ("gaitc.dynamics.contact", "rest_spatial", 2),
    ("gaitc.dynamics.friction", "stick_line", 2), ("gaitc.dynamics.friction", "chapter_line", 2),
    ("gaitc.dynamics.newton_euler", "planar_sweep", 2), ("gaitc.dynamics.newton_euler", "deliver", 2),
    ("gaitc.dynamics.estimator", "figures", 1),
]

PROBE = r"""
import json, sys, time
T = time.thread_time
out = {"start": time.process_time()}
t = T(); import numpy; out["numpy"] = T() - t
import dataclasses
made = {}
process_class = dataclasses._process_class
def timed_class(cls, *a, **k):
    t = T()
    try:
        return process_class(cls, *a, **k)
    finally:
        made[cls.__module__] = made.get(cls.__module__, 0.0) + T() - t
dataclasses._process_class = timed_class
import importlib, importlib._bootstrap as boot
# each module's own import time (its imports' subtracted), as -X importtime but in CPU time
spent, stack = {}, []
load = boot._load_unlocked
def timed_load(spec):
    stack.append(0.0)
    t = T()
    try:
        return load(spec)
    finally:
        took = T() - t
        inner = stack.pop()
        spent[spec.name] = spent.get(spec.name, 0.0) + took - inner
        if stack:
            stack[-1] += took
boot._load_unlocked = timed_load
t = T()
for name in json.loads(sys.argv[1]):
    importlib.import_module(name)
out["import total"] = T() - t
boot._load_unlocked = load
out["imports"] = spent
out["dataclasses"] = made
timed = {}
def wrap(module, name):
    mod = sys.modules.get(module)
    fn = getattr(mod, name, None)
    if fn is None:
        return
    depth = [0]
    def w(*a, **k):
        depth[0] += 1
        t = T()
        try:
            return fn(*a, **k)
        finally:
            depth[0] -= 1
            if depth[0] == 0:
                timed[f"{module}.{name}"] = timed.get(f"{module}.{name}", 0.0) + T() - t
    for m in list(sys.modules.values()):
        if getattr(m, "__name__", "").startswith("gaitc") and getattr(m, name, None) is fn:
            setattr(m, name, w)
for module, name, _ in json.loads(sys.argv[2]):
    wrap(module, name)
import gaitc.check, gaitc.cli.common
stage = {}
def stage_of(obj, attr, key):
    fn = getattr(obj, attr)
    def w(*a, **k):
        t = T()
        try:
            return fn(*a, **k)
        finally:
            stage[key] = stage.get(key, 0.0) + T() - t
    setattr(obj, attr, w)
stage_of(gaitc.cli.common.GaitOptions, "load", "load")
stage_of(gaitc.check, "run_checks", "run_checks")
from gaitc.cli import main
t = T()
try:
    main(sys.argv[3:])
except SystemExit:
    pass
out["main"] = T() - t
out.update(stage)
out["timed"] = timed
out["total"] = time.process_time()
sys.stderr.write("\nBREAKDOWN " + json.dumps(out) + "\n")
"""


def _group(module: str) -> str:
    top = module.split(".")[0]
    if top in ("click", "yaml"):
        return top
    if module == "gaitc.types":
        return "gaitc.types"
    if module.startswith(("gaitc.check", "gaitc.dynamics")):
        return "gaitc.check + gaitc.dynamics"
    if top == "gaitc":
        return "gaitc (the rest)"
    return "stdlib and others"


def _grouped(by_module: dict[str, float]) -> dict[str, float]:
    out: dict[str, float] = {}
    for name, value in by_module.items():
        out[_group(name)] = out.get(_group(name), 0.0) + value
    return out


def _check_modules(args: list[str]) -> list[str]:
    """The modules a ``gaitc ARGS`` process imports beyond ``import numpy``, in import order."""
    code = ("import sys, numpy; before = set(sys.modules); from gaitc.cli import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
            "sys.stderr.write('\\nMODULES ' + ' '.join(m for m in sys.modules if m not in before))")
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=_child_env(),
                          cwd=ROOT, timeout=600)
    return proc.stderr.rpartition("MODULES ")[2].split()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("gait", nargs="?", default="sim16-wave")
    opts = parser.parse_args()
    args = ["check", opts.gait]
    env = _child_env()
    # the probe loads numpy before gaitc.cli.main could set its BLAS thread count: it is set here
    probe_env = {**{name: "1" for name in BLAS_THREADS}, **env}
    modules = _check_modules(args)
    best: dict[str, float] = {}
    numpy_cpu = []
    for _ in range(opts.runs):
        proc = subprocess.run([sys.executable, "-c", PROBE, json.dumps(modules), json.dumps(TIMED), *args],
                              capture_output=True, text=True, env=probe_env, cwd=ROOT, timeout=600)
        run = json.loads(proc.stderr.rpartition("BREAKDOWN ")[2])
        imports, made = run.pop("imports"), run.pop("dataclasses")
        run["imports"] = run.pop("import total")
        run["dataclasses"] = sum(made.values())
        for name, value in _grouped(imports).items():
            run[f"import {name}"] = value
        for name, value in _grouped(made).items():
            run[f"classes {name}"] = value
        for key, value in {**run.pop("timed"), **run}.items():
            best[key] = min(best.get(key, value), value)
        probe = subprocess.run([sys.executable, "-c", "import numpy, time, sys; "
                                "sys.stderr.write(str(time.process_time()))"],
                               capture_output=True, text=True, env=env, cwd=ROOT, timeout=600)
        numpy_cpu.append(float(probe.stderr))
    def row(label: str, seconds: float) -> None:
        print(f"{label:66s} {1e3 * seconds:7.1f}")

    print(f"gaitc {' '.join(args)}: CPU by part, smallest of {opts.runs} fresh processes (ms)\n")
    row('python -c "import numpy" (the reference), whole process', min(numpy_cpu))
    row("gaitc check: whole process", best["total"])
    row("  interpreter start-up", best["start"])
    row("  import numpy", best["numpy"])
    row(f"  imports after numpy (the check path's {len(modules)} modules)", best["imports"])
    groups = sorted((k[len("import "):] for k in best if k.startswith("import ")), key=lambda g: -best[f"import {g}"])
    for name in groups:
        row(f"    {name}" + (f" (of which @dataclass: {1e3 * best['classes ' + name]:.1f})"
                             if f"classes {name}" in best else ""), best[f"import {name}"])
    row("    of all the imports: @dataclass class creation", best["dataclasses"])
    row("  main() with everything imported", best["main"])
    row("    reading the gait and profile, generating (GaitOptions.load)", best["load"])
    row("    run_checks", best["run_checks"])
    for module, name, depth in TIMED:
        if f"{module}.{name}" in best:
            row("      " + "  " * depth + f"{module}.{name}", best[f"{module}.{name}"])
    row("    the rest (click, the report, rendering)", best["main"] - best["load"] - best["run_checks"])

if __name__ == "__main__":
    main()

"""Issue 14 in one command: every scale figure beside its goal, measured in this run.

    python benchmarks/scale.py [--quick] [--only NAME[,NAME...]]

Figures (each one function returning ``Figure`` rows; a figure that cannot be measured here says why):

    memory   peak RSS of the two long runs, each in a fresh child process (ru_maxrss)
    links    the estimator's CPU per link-step from 8 to 1024 links (benchmarks/links.py)
    process  whole-process CPU of ``gaitc check sim16-wave`` over that of ``python -c "import numpy"``
             with the same BLAS thread count (the verdict's; the plain one beside it), in interleaved
             pairs (their median ratio: it holds while the machine's speed drifts), and ``gaitc --help``
    writers  json and csv writers, joint-samples per CPU second (benchmarks/targets.py)
    cluster  a sweep on a Dask LocalCluster against the local-worker sweep: equal rows, and both times

Nothing is judged by a unit test; the verdict column compares the measurement with the goal.
``--quick`` shortens the long runs and the links table (figures then say "quick").
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gaitc.cli import BLAS_THREADS  # noqa: E402

MB = 2**20


@dataclass(frozen=True)
class Figure:
    """One measured figure: what, the value as text, the goal as text, and whether it meets it
    (None: not judged, as for a quick run, which is not the goal's run, or a figure not measured here)."""

    name: str
    measured: str
    goal: str
    met: bool | None


def _child_env() -> dict[str, str]:
    """The environment of a child ``gaitc``: this checkout first, byte-code caching on (as installed)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONDONTWRITEBYTECODE", "FORCE_COLOR",
                                                            "TTY_COMPATIBLE")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


GAITC = [sys.executable, "-c", "import sys; from gaitc.cli import main; sys.argv[0] = 'gaitc'; main()"]


def _run(args: list[str], timeout: float = 3600) -> tuple[int, float, float, float, str]:
    """(exit code, CPU s, wall s, peak RSS bytes, last line of stderr) of one child process ``args``.

    The child is started through a small Python parent whose RUSAGE_CHILDREN then holds this one
    child alone, so its ru_maxrss is the child's peak, not the largest of every earlier run.
    """
    probe = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
             "p = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True); "
             "wall = time.perf_counter() - t; r = resource.getrusage(resource.RUSAGE_CHILDREN); "
             "tail = (p.stderr.strip().splitlines() or [''])[-1]; "
             "print(p.returncode, r.ru_utime + r.ru_stime, wall, r.ru_maxrss * 1024, tail)")
    out = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, env=_child_env(),
                         cwd=ROOT, timeout=timeout, check=True)
    code, cpu, wall, rss, *tail = out.stdout.split(" ")
    return int(code), float(cpu), float(wall), float(rss), " ".join(tail).strip()


# ------------------------------------------------------------------------------------------ memory

LONG_CHECK = ["check", "traveling-wave", "--profile", "chen2007-planar", "--duration", "3600", "--rate", "100"]
LONG_COMPILE = ["compile", "traveling-wave", "--profile", "chen2007-planar", "--rate", "1000", "--duration", "600",
                "--target", "csv"]
HOUR_COMPILE = ["compile", "traveling-wave", "--profile", "chen2007-planar", "--rate", "1000", "--duration", "3600",
                "--target", "csv"]


def memory_figures(quick: bool = False) -> list[Figure]:
    """Peak RSS of ``check`` of 1 h at 100 Hz (goal < 600 MB) and of ``compile`` of 600 s at 1 kHz to
    csv (goal < 800 MB), each in a fresh process. quick: a tenth of the duration (not the goal's run)."""
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        out = str(Path(folder) / "long.csv")
        for args, goal_mb in ((LONG_CHECK, 600), ([*LONG_COMPILE, "-o", out], 800)):
            if quick:
                at = args.index("--duration") + 1
                args = [*args[:at], str(float(args[at]) / 10), *args[at + 1:]]
            code, cpu, _, rss, said = _run([*GAITC, *args])
            label = "gaitc " + " ".join(a if a != out else "OUT.csv" for a in args) + (" (quick)" if quick else "")
            ok = code in (0, 1)  # 1: the check found a violation, the run itself completed
            measured = f"{rss / MB:.0f} MB peak RSS, {cpu:.1f} s CPU" + ("" if ok else f", exit {code}: {said}")
            rows.append(Figure(label, measured, f"< {goal_mb} MB", None if quick else ok and rss < goal_mb * MB))
        if not quick:  # 1 h at 1 kHz (3.6 M samples) compiles: accepted by the plan and written
            code, cpu, _, rss, said = _run([*GAITC, *HOUR_COMPILE, "-o", out])
            measured = f"exit {code}, {rss / MB:.0f} MB peak RSS, {cpu:.0f} s CPU" + ("" if code == 0 else f": {said}")
            rows.append(Figure("gaitc " + " ".join(HOUR_COMPILE) + " -o OUT.csv", measured, "compiles (exit 0)",
                               code == 0))
    return rows


# ------------------------------------------------------------------------------------------- links

def links_figures(quick: bool = False) -> list[Figure]:
    """The estimator's CPU per link-step from 8 to 1024 links, flat within 2x (benchmarks/links.py)."""
    from benchmarks.links import LINK_STEPS, links_table, spread

    rows = links_table(link_steps=LINK_STEPS // 4 if quick else LINK_STEPS, repeat=1 if quick else 3)
    per = {n: 1e9 * cpu / (n * steps) for n, steps, cpu in rows}
    table = ", ".join(f"{n}: {ns:.0f}" for n, ns in per.items())
    s = spread(rows)
    return [Figure(f"estimator ns per link-step, links {min(per)}..{max(per)}" + (" (quick)" if quick else ""),
                   f"spread {s:.2f}x ({table})", "spread <= 2x", s <= 2.0)]


# ----------------------------------------------------------------------------------------- process

CHECK = ["check", "sim16-wave"]
NUMPY = [sys.executable, "-c", "import numpy"]
#: the reference with the BLAS thread count gaitc.cli.main sets (before numpy loads, a user's count
#: wins): plain ``import numpy`` may spin a second OpenBLAS thread, 94-170 ms on this machine by the
#: moment, so the goal's verdict compares like with like and the plain reference is printed beside it
NUMPY_ONE_BLAS = [sys.executable, "-c", f"import os\nfor k in {BLAS_THREADS!r}: os.environ.setdefault(k, '1')\n"
                                        "import numpy"]


def process_figures(pairs: int = 11) -> list[Figure]:
    """``gaitc check sim16-wave`` whole-process CPU over ``python -c "import numpy"``'s, median of the
    ratios of interleaved pairs (goal <= 1.8x), and the median CPU (and wall) time of ``gaitc --help`` (< 0.3 s)."""
    for args in (GAITC + CHECK, NUMPY, NUMPY_ONE_BLAS, [*GAITC, "--help"]):
        _run(args)  # warm-up: byte-code written, files in the page cache
    check, numpy, ratios, helps, plain, plain_ratios = [], [], [], [], [], []
    for _ in range(pairs):
        code, a, _, _, said = _run(GAITC + CHECK)
        if code != 0:
            return [Figure("gaitc check sim16-wave", f"exit {code}: {said}", "exit 0", False)]
        b = _run(NUMPY_ONE_BLAS)[1]
        c = _run(NUMPY)[1]
        check.append(a)
        numpy.append(b)
        ratios.append(a / b)
        plain.append(c)
        plain_ratios.append(a / c)
        _, help_cpu, help_wall, _, _ = _run([*GAITC, "--help"])
        helps.append((help_cpu, help_wall))
    ratio = statistics.median(ratios)
    help_cpu = statistics.median(c for c, _ in helps)
    help_wall = statistics.median(w for _, w in helps)
    return [
        Figure("gaitc check sim16-wave, whole process vs import numpy (CPU)",
               f"{ratio:.2f}x ({1e3 * statistics.median(check):.0f} ms vs {1e3 * statistics.median(numpy):.0f} ms "
               f"with gaitc's one BLAS thread, median of {pairs} pairs; vs plain import numpy "
               f"{statistics.median(plain_ratios):.2f}x, {1e3 * statistics.median(plain):.0f} ms)",
               "<= 1.8x", ratio <= 1.8),
        Figure("gaitc --help (CPU; wall beside it: it counts the machine's load)",
               f"{1e3 * help_cpu:.0f} ms CPU, {1e3 * help_wall:.0f} ms wall", "< 300 ms", help_cpu < 0.3),
    ]


# ----------------------------------------------------------------------------------------- writers

def writer_figures() -> list[Figure]:
    """json and csv writers streamed, joint-samples per CPU second (goal >= 5 M/s; benchmarks/targets.py)."""
    from benchmarks.targets import writer_figures as measure

    return [Figure(f"{name} writer, streamed", f"{rate:.2f} M joint-samples/s ({ratio:.1f}x the old writer, "
                   f"peak {peak:.1f} MB)", f">= {goal:g} M/s", rate >= goal)
            for name, rate, goal, ratio, peak in measure()]


# ----------------------------------------------------------------------------------------- cluster

SWEEP = ["sweep", "traveling-wave", "--duration", "5", "--vary", "amplitude=20deg:50deg:10deg",
         "--vary", "friction=0.2,0.8", "--json"]


def cluster_figures() -> list[Figure]:
    """A sweep's rows on a Dask LocalCluster (one in-process worker over TCP) against the
    local-worker sweep of the same grid: equal to the last bit (and both wall times)."""
    try:
        import distributed
    except ImportError:
        return [Figure("sweep on a Dask LocalCluster vs local workers", "not measured: distributed is not "
                       "installed (pip install 'gaitc[cluster]')", "rows equal", None)]
    from click.testing import CliRunner

    from gaitc.cli import cli

    def sweep(args: list[str]) -> tuple[dict, float]:
        start = time.perf_counter()
        result = CliRunner().invoke(cli, [*SWEEP, *args], catch_exceptions=False)
        if result.exit_code != 0:
            raise RuntimeError(f"gaitc {' '.join(SWEEP + args)}: exit {result.exit_code}: {result.output}")
        return json.loads(result.stdout), time.perf_counter() - start

    local, local_s = sweep(["--jobs", "1"])
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0") as lc:
        dask, dask_s = sweep(["--scheduler", lc.scheduler_address])
    same = dask == local
    return [Figure(f"sweep of {len(local['rows'])} points on a Dask LocalCluster vs local workers",
                   f"rows {'equal' if same else 'DIFFERENT'} ({dask_s:.1f} s vs {local_s:.1f} s wall)",
                   "rows equal", same)]


FIGURES: dict[str, Callable[[bool], list[Figure]]] = {
    "memory": memory_figures,
    "links": links_figures,
    "process": lambda quick: process_figures(5 if quick else 11),
    "writers": lambda quick: writer_figures(),
    "cluster": lambda quick: cluster_figures(),
}


def figure_arguments(description: str, quick_help: str) -> argparse.ArgumentParser:
    """The --quick and --only options that scale.py and readme.py share."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help=quick_help)
    parser.add_argument("--only", default=",".join(FIGURES), help=f"comma-separated subset of {', '.join(FIGURES)}")
    return parser


def figure_names(parser: argparse.ArgumentParser, only: str) -> list[str]:
    """The names of ``--only``, each a key of FIGURES (else a usage error naming the known ones)."""
    names = [n.strip() for n in only.split(",") if n.strip()]
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        parser.error(f"unknown figure(s) {', '.join(unknown)}; known: {', '.join(FIGURES)}")
    return names


def main() -> None:
    parser = figure_arguments(__doc__.splitlines()[0], "shorter long runs and links table")
    opts = parser.parse_args()
    names = figure_names(parser, opts.only)
    load = os.getloadavg()[0]
    print(f"issue 14 scale figures; load average {load:.2f} on {os.cpu_count()} CPUs\n")
    print("| figure | measured | goal | verdict |")
    print("|---|---|---|---|")
    for name in names:
        for fig in FIGURES[name](opts.quick):
            verdict = "not judged" if fig.met is None else "met" if fig.met else "NOT met"
            print(f"| {fig.name} | {fig.measured} | {fig.goal} | {verdict} |", flush=True)


if __name__ == "__main__":
    main()

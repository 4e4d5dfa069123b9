"""Run a sweep: every grid point compiled and checked, on all cores when the grid is large, or on
a Dask cluster (``gaitc.analysis.cluster``).

Points that differ only in their floor (``friction``, ``slope``) share one compile; the work is
cut into tasks of such groups and sent to a ``ProcessPoolExecutor`` when the grid has at least
``PARALLEL_MIN`` points and more than one core is asked for. On a cluster every point is its own
task (Dask spreads them; a compile is cheap next to a check). Rows come back in grid order
whatever order the workers finish in, so every way of running gives the same rows.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace

from gaitc.analysis.evaluate import Row, Setup, evaluate_group, split_params
from gaitc.analysis.grid import Axis, grid
from gaitc.errors import InputError

PARALLEL_MIN = 8  # grid points from which a sweep uses worker processes


def default_jobs() -> int:
    """Worker processes for a large grid: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


Point = tuple[int, dict[str, float], dict[str, float]]


def plan_tasks(axes: list[Axis], workers: int) -> list[list[Point]]:
    """The grid cut into tasks: points grouped by their gait keys (one compile each); groups of
    floor-only points are split so that every worker gets work."""
    points = grid(axes)
    labels = {a.key: a.name for a in axes}
    groups: dict[tuple, list[Point]] = {}
    for index, canon in enumerate(points):
        shown = {labels[k]: v for k, v in canon.items()}
        key = tuple(sorted(split_params(canon)[0].items()))
        groups.setdefault(key, []).append((index, shown, canon))
    tasks = list(groups.values())
    if workers > 1 and len(tasks) < workers:
        per = max(1, -(-len(points) // workers))
        tasks = [group[i:i + per] for group in tasks for i in range(0, len(group), per)]
    return tasks


def run_sweep(
    setup: Setup,
    axes: list[Axis],
    *,
    jobs: int | None = None,
    progress: Callable[[int], None] | None = None,
    scheduler: str | None = None,
) -> list[Row]:
    """Rows of every grid point in grid order (the last --vary axis varies fastest).

    jobs: worker processes (None: every core; 1: run here). scheduler: a Dask scheduler address or
    ``local:N`` (``gaitc.analysis.cluster.parse_scheduler``): the points go to that cluster instead.
    ``progress(n)`` is called as n more points finish. The first task runs here, before any worker
    starts, so a key the gait does not have is reported at once; if every point fails to compile the
    first error is raised.
    """
    from gaitc.gait.plan import load_gait

    workers = default_jobs() if jobs is None else max(1, jobs)
    count = len(grid(axes))
    parallel = scheduler is not None or (workers > 1 and count >= PARALLEL_MIN)
    tasks = plan_tasks(axes, count if scheduler is not None else workers if parallel else 1)
    if setup.gait_file is None:  # read once here; workers (a cluster's too) need not see the file
        setup = replace(setup, gait_file=load_gait(setup.gait))
    rows: list[Row | None] = [None] * count

    def take(results: list[tuple[int, Row]]) -> None:
        for index, row in results:
            rows[index] = row
        if progress is not None:
            progress(len(results))

    with _executor(scheduler, workers) as run_all:
        first = evaluate_group(setup, tasks[0])
        rest = tasks[1:]
        if first and all(row.error for _, row in first):
            # a key the gait does not have fails everywhere: stop now; a value out of range
            # (waves=0 at the start of a grid) fails only there, so try the far end of the grid too
            last = evaluate_group(setup, rest[-1]) if rest else []
            if not last or all(row.error for _, row in last):
                _, row = first[0]
                raise InputError(f"at {_describe(row.params)}: {row.error}")
            take(last)
            rest = rest[:-1]
        take(first)
        if rest and parallel:
            for results in run_all(setup, rest):
                take(results)
        else:
            for task in rest:
                take(evaluate_group(setup, task))
    done = [r for r in rows if r is not None]
    if done and all(r.error for r in done):
        raise InputError(f"at {_describe(done[0].params)}: {done[0].error}")
    return done


Results = list[tuple[int, Row]]


@contextlib.contextmanager
def _executor(scheduler: str | None, workers: int) -> Iterator[Callable[[Setup, list[list[Point]]], Iterator[Results]]]:
    """``run_all(setup, tasks)``: ``evaluate_group`` of every task, yielded as they finish, on the Dask
    cluster at ``scheduler`` (connected on entry) or else on up to ``workers`` local processes."""
    if scheduler is not None:
        from gaitc.analysis.cluster import cluster_pool

        with cluster_pool(scheduler) as run_all:
            yield lambda setup, tasks: run_all(evaluate_group, setup, tasks)
        return

    def on_processes(setup: Setup, tasks: list[list[Point]]) -> Iterator[Results]:
        pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)))
        try:
            futures = [pool.submit(evaluate_group, setup, task) for task in tasks]
            for future in as_completed(futures):
                yield future.result()
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)  # Ctrl-C or a worker's error: stop at once
            raise
        pool.shutdown()

    yield on_processes


def _describe(params: dict[str, float]) -> str:
    return ", ".join(f"{k}={v:.6g}" for k, v in params.items())

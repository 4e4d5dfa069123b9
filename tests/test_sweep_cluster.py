"""``gaitc sweep --scheduler``: the points on a Dask cluster give exactly the rows of the local sweep.

The cluster is a ``LocalCluster`` this module starts itself (one in-process worker over TCP, so every
point is serialised as it would be to a remote machine); ``local:1`` starts one worker process.
"""

from __future__ import annotations

import json
import socket
import sys
import threading

import distributed
import pytest

from gaitc.analysis import cluster
from gaitc.analysis.cluster import parse_scheduler
from gaitc.analysis.evaluate import Setup
from gaitc.analysis.grid import grid, parse_vary
from gaitc.analysis.runner import run_sweep
from gaitc.errors import InputError
from gaitc.files.profile import load_profile
from gaitc.gait.plan import load_gait
from tests.helpers import run_cli

WAVE = ["traveling-wave", "--duration", "5"]
GRID = ["--vary", "amplitude=20deg:50deg:10deg", "--vary", "friction=0.2,0.8"]  # 8 points, 4 compiles


@pytest.fixture(scope="module")
def scheduler():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0") as lc:
        yield lc.scheduler_address


def _sweep(args: list[str]) -> dict:
    code, out, err = run_cli(["sweep", *args, "--json"])
    assert code == 0, err
    return json.loads(out)


def test_the_cluster_gives_the_local_sweeps_rows_exactly(scheduler):
    assert scheduler.startswith("tcp://")
    local = _sweep([*WAVE, *GRID, "--jobs", "1"])
    on_cluster = _sweep([*WAVE, *GRID, "--scheduler", scheduler])
    assert len(local["rows"]) == 8
    assert on_cluster == local  # every figure, in grid order, to the last bit


def test_progress_counts_every_point_once(scheduler):
    gait = load_gait("traveling-wave")
    prof = load_profile("chen2007-spatial")
    axes = [parse_vary("amplitude=20deg,30deg,40deg"), parse_vary("friction=0.3,0.6")]
    steps: list[int] = []
    rows = run_sweep(Setup(str(gait.path), prof, duration=5.0), axes, scheduler=scheduler, progress=steps.append)
    assert sum(steps) == len(grid(axes)) == len(rows) == 6
    assert [r.params for r in rows] == [{"amplitude": a, "friction": f} for a, f in
                                        ((p["amplitude"], p["environment.friction"]) for p in grid(axes))]


def test_a_local_cluster_of_worker_processes():
    args = [*WAVE, "--vary", "amplitude=20deg,40deg", "--vary", "friction=0.3"]
    assert _sweep([*args, "--scheduler", "local:1"]) == _sweep([*args, "--jobs", "1"])


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_exit_3_naming_it(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 0.5)
    address = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    code, out, err = run_cli(["sweep", *WAVE, "--vary", "amplitude=20deg,30deg", "--scheduler", address])
    assert code == 3, err
    assert f"cannot reach the Dask scheduler at {address}" in err and "Traceback" not in err
    assert out == ""


def test_something_that_is_not_a_scheduler_is_exit_3(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 2.0)
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]

    def babble() -> None:
        with server:
            for _ in range(8):  # Dask may retry: answer each connection with bytes that are no handshake
                try:
                    conn, _ = server.accept()
                except OSError:
                    return
                with conn:
                    conn.sendall(b"HTTP/1.0 200 OK\r\n\r\n" + b"\xff" * 64)

    threading.Thread(target=babble, daemon=True).start()
    code, _, err = run_cli(["sweep", *WAVE, "--vary", "amplitude=20deg,30deg", "--scheduler",
                            f"tcp://127.0.0.1:{port}"])
    server.close()
    assert code == 3, err
    assert f"127.0.0.1:{port}" in err and "Traceback" not in err


def test_without_the_extra_the_error_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now raises ImportError
    code, _, err = run_cli(["sweep", *WAVE, "--vary", "amplitude=20deg,30deg", "--scheduler", "local:2"])
    assert code == 2
    assert "pip install 'gaitc[cluster]'" in err and "--scheduler" in err


@pytest.mark.parametrize("text, needle", [
    ("local:0", "1..256"), ("local:x", "1..256"), ("8786", "tcp://host:8786"), ("tcp://h:0", "tcp://host"),
    ("http://h:8786", "tcp://host"), ("tcp://:8786", "tcp://host"),
])
def test_bad_addresses_are_input_errors(text, needle):
    with pytest.raises(InputError, match=needle) as info:
        parse_scheduler(text)
    assert str(info.value).startswith("--scheduler: ")


def test_good_addresses():
    assert parse_scheduler("tcp://10.0.0.5:8786") == "tcp://10.0.0.5:8786"
    assert parse_scheduler(" local:04 ") == "local:4"
    assert parse_scheduler("tls://[::1]:8786") == "tls://[::1]:8786"


def test_jobs_and_scheduler_together_are_refused():
    code, _, err = run_cli(["sweep", *WAVE, "--vary", "amplitude=20deg,30deg", "--scheduler", "local:1",
                            "--jobs", "2"])
    assert code == 2 and "--jobs" in err

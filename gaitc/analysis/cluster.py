"""Sweep points on a Dask cluster: the optional ``cluster`` extra (``pip install 'gaitc[cluster]'``).

``--scheduler tcp://host:8786`` sends the points to a running Dask scheduler; ``--scheduler local:N``
starts a Dask ``LocalCluster`` of N worker processes on this machine for the run. Dask does the
scheduling: gaitc submits independent points and puts the rows back in grid order by their index,
so the rows are those of a local sweep. The workers need the same gaitc installed (with the ``sim``
extra for MuJoCo checks); the gait file and the profile travel with the points, files a sequence
``use:``s are read by the workers.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Callable, Iterator
from typing import Any

from gaitc.errors import HardwareError, InputError, Location

INSTALL_HINT = "pip install 'gaitc[cluster]'"
CONNECT_TIMEOUT_S = 5.0  # for a scheduler that does not answer: a clean error soon, not a hang
MAX_LOCAL_WORKERS = 256
_ADDRESS = re.compile(r"^(tcp|tls|ws|wss)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.-]+):(\d{1,5})$")

RunAll = Callable[[Callable[..., Any], Any, list[Any]], Iterator[Any]]


def parse_scheduler(text: str) -> str:
    """``text`` checked as a scheduler address: ``tcp://HOST:PORT`` (or tls, ws, wss) or ``local:N``."""
    where = Location("--scheduler")
    text = text.strip()
    if text.startswith("local:"):
        count = text[len("local:"):]
        if not count.isdigit() or not 1 <= int(count) <= MAX_LOCAL_WORKERS:
            raise InputError(f"local:N takes a number of worker processes 1..{MAX_LOCAL_WORKERS}, got {text!r}",
                             where)
        return f"local:{int(count)}"
    match = _ADDRESS.match(text)
    if match is None or not 1 <= int(match.group(3)) <= 65535:
        raise InputError(f"expected a Dask scheduler address such as tcp://host:8786, or local:N, got {text!r}",
                         where)
    return text


def require_distributed() -> Any:
    """The ``distributed`` module, or a clear error (exit 2) saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise InputError(f"a sweep on a Dask cluster needs Dask distributed, which is not installed: "
                         f"{INSTALL_HINT}", Location("--scheduler")) from None
    return distributed


def _reason(exc: BaseException) -> str:
    return str(exc).strip() or type(exc).__name__


@contextlib.contextmanager
def cluster_pool(address: str) -> Iterator[RunAll]:
    """``run_all(fn, common, items)`` on the Dask cluster at ``address`` (``parse_scheduler``): ``fn(common,
    item)`` for every item, one Dask task each, the results yielded as they finish.

    ``common`` is sent to the cluster once. An address that cannot be reached within
    ``CONNECT_TIMEOUT_S``, or a scheduler lost during the run, is a ``HardwareError`` naming the
    address (exit 3); an exception of ``fn`` is raised as it was raised on the worker. Leaving the block
    (also by Ctrl-C or an error) cancels what is still queued and closes the client and a local cluster.
    """
    distributed = require_distributed()
    cluster = None
    try:
        if address.startswith("local:"):
            # on this machine only; its HTTP server on a free port (the default 8787 may be taken)
            cluster = distributed.LocalCluster(n_workers=int(address[len("local:"):]), threads_per_worker=1,
                                               processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0")
            client = distributed.Client(cluster, timeout=CONNECT_TIMEOUT_S)
        else:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        _close(cluster)
        raise HardwareError(f"cannot reach the Dask scheduler at {address}: {_reason(exc)}") from None
    except Exception as exc:  # something answered, but not as a Dask scheduler (a garbled handshake)
        _close(cluster)
        raise HardwareError(f"what answers at {address} is not a Dask scheduler ({type(exc).__name__}: "
                            f"{_reason(exc)[:200]})") from None
    lost = (OSError, TimeoutError, distributed.client.FutureCancelledError)
    futures: list[Any] = []

    def run_all(fn: Callable[..., Any], common: Any, items: list[Any]) -> Iterator[Any]:
        try:
            shared = client.scatter(common, hash=False)
            batch = [client.submit(fn, shared, item, pure=False) for item in items]  # never deduplicated
        except lost as exc:
            raise HardwareError(f"lost the Dask scheduler at {address}: {_reason(exc)}") from None
        futures.extend(batch)
        for future in distributed.as_completed(batch):
            if future.status == "error":
                future.result()  # raises the point's own exception (a bug: bad input is a row), as locally
            try:
                result = future.result()
            except lost as exc:
                raise HardwareError(f"lost the Dask scheduler at {address}: {_reason(exc)}") from None
            yield result

    try:
        yield run_all
    finally:
        with contextlib.suppress(Exception):
            client.cancel([f for f in futures if not f.done()])
        with contextlib.suppress(Exception):
            client.close()
        _close(cluster)


def _close(cluster: Any) -> None:
    if cluster is not None:
        with contextlib.suppress(Exception):
            cluster.close()

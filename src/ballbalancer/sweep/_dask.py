"""The Dask side of a sweep: a client of a new local cluster or of a running one, and the
task loop (one task per chunk, results written by the driver as they finish).

Nothing here distributes work by hand: Dask schedules the tasks, and a chunk's task is the
same function a serial run calls, so the mode does not change the numbers.
"""

from __future__ import annotations

import logging
import signal
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from typing import Any

import numpy as np

from ._grid import GridAxis
from ._store import SweepStore

__all__ = ["dask_client", "run_on_dask", "sigint_ignored"]


@contextmanager
def dask_client(n_workers: int | None, address: str | None) -> Iterator[Any]:
    """A client of a new local cluster (closed on exit) or of the scheduler at ``address``."""
    # Imported here: distributed takes ~0.5 s to import and serial runs do not need it.
    from distributed import Client, LocalCluster

    with ExitStack() as stack:
        if address is None:
            # Processes with one thread each: a point's work is mostly Python around short
            # compiled kernels, so threads in one process would queue for the GIL. No
            # dashboard: it needs a free port and bokeh; to watch one, start a cluster and
            # pass its address as the scheduler.
            with sigint_ignored():
                cluster = LocalCluster(
                    n_workers=n_workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    # Closing after Ctrl-C cancels running tasks, and each worker would log a
                    # warning about it; real failures are errors and still shown.
                    silence_logs=logging.ERROR,
                )
            stack.callback(cluster.close)
            client = Client(cluster)
            stack.callback(client.close)
            stack.callback(_quiet_shutdown, client)  # runs first: callbacks run last-in first-out
        else:
            try:
                # Waits up to dask's distributed.comm.timeouts.connect (30 s by default).
                client = Client(address)
            except (OSError, TimeoutError) as exc:
                raise ConnectionError(
                    f"cannot connect to the Dask scheduler at {address}: {exc}"
                ) from None
            stack.callback(client.close)
        yield client


def _quiet_worker_logs() -> None:
    """Raise the level of this worker's ``distributed`` logger to CRITICAL (run on workers)."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)


def _quiet_shutdown(client: Any) -> None:
    """Silence the local workers before the cluster closes.

    A worker whose heartbeat is in flight while the scheduler closes logs a connection error
    with a full traceback; at shutdown nothing is wrong, so it should not alarm anyone. Task
    errors do not depend on worker logs: they are raised in the driver by ``result()``.
    """
    try:
        client.run(_quiet_worker_logs, on_error="ignore")
    except Exception:  # best effort: the cluster must be closed regardless
        logging.getLogger(__name__).debug("could not silence the workers", exc_info=True)


@contextmanager
def sigint_ignored() -> Iterator[None]:
    """Ignore SIGINT while the local workers are spawned, so that they inherit SIG_IGN.

    Ctrl-C signals the whole foreground process group. The driver alone should handle it
    (cancel, close the cluster, keep the store resumable); workers that also got it would die
    mid-task and print a KeyboardInterrupt traceback each. A child started with SIGINT ignored
    keeps it ignored (Python installs its handler only over the default one). The price: a
    Ctrl-C during the second or two of cluster start-up is lost, and must be pressed again.
    """
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers can only be changed in the main thread
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_on_dask(
    client: Any,
    task: Callable[..., np.ndarray],
    store: SweepStore,
    axes: Sequence[GridAxis],
    base: dict[str, dict[str, Any]],
    keys: tuple[str, ...],
    pending: list[int],
    write: Callable[[int, np.ndarray], None],
    *,
    local: bool,
) -> None:
    """One task per pending chunk; write each as it finishes; drop the rest on any exit."""
    from distributed import as_completed

    run = uuid.uuid4().hex[:12]
    futures = {
        client.submit(
            task,
            base,
            keys,
            store.block_values(index, axes),
            key=f"ballbalancer-sweep-{run}-{index}",
            retries=0,
        ): index
        for index in pending
    }
    try:
        for future in as_completed(futures):
            write(futures[future], future.result())
            # Release the result on the cluster at once: the data is in the store now.
            del futures[future]
    finally:
        # A local cluster is closed right after, which ends its tasks (cancelling first only
        # makes each worker log a warning); an external cluster lives on, so free it.
        if futures and not local:
            client.cancel(list(futures))

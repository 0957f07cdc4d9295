"""Running a sweep: serially, on a local Dask cluster, or on an existing one; resumable.

Every mode computes each chunk with the same module-level function, :func:`compute_block`,
which rebuilds each point's case from the base case's dict plus that point's overrides and
calls the analysis's point function (:class:`SweepAnalysis`: by default
:func:`~ballbalancer.analysis.summary_vector` of the equilibria; or the basins'
:func:`~ballbalancer.transient.basin_vector`). Nothing is reduced across points, so
the numbers do not depend on the mode, the number of workers or the order chunks finish in:
serial, local-cluster and external-cluster runs are bit-identical. Only the driver (the
process calling :func:`run_sweep`) writes the store, one finished chunk at a time.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import os
import shutil
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    Task,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.text import Text

from .._status import RESULTS
from ..analysis import MAP_FIELDS, MapField, find_equilibria, summary_vector
from ..case import Case, apply_overrides
from ._dask import dask_client, run_on_dask
from ._grid import GridAxis, check_axes
from ._store import (
    DEFAULT_CHUNK_POINTS,
    SweepStore,
    block_points,
    check_chunk_points,
    sweep_dataset,
)

__all__ = ["EQUILIBRIA", "SweepAnalysis", "SweepResult", "compute_block", "run_sweep"]


@dataclass(frozen=True)
class SweepAnalysis:
    """What a sweep computes at each grid point.

    ``name`` and ``settings`` are stored in the store, and a resume must match them;
    ``fields`` are its variables; ``point(case)`` gives their values at one point (it is
    sent to the Dask workers, so it must pickle: a module-level function or a
    ``functools.partial`` of one); ``chunk_points`` is the default chunk size;
    ``equilibria``: whether it looks for equilibria, which a time-periodic case has none
    of (:func:`run_sweep` then computes nothing)."""

    name: str
    fields: tuple[MapField, ...]
    point: Callable[[Case], np.ndarray]
    settings: dict[str, Any]
    chunk_points: int
    equilibria: bool = False


#: The sweep of the equilibria and their stability (:func:`summary_vector`).
EQUILIBRIA = SweepAnalysis(
    "equilibria", MAP_FIELDS, summary_vector, {}, DEFAULT_CHUNK_POINTS, equilibria=True
)


@dataclass(frozen=True)
class SweepResult:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    path : Path
        The Zarr store.
    shape : tuple of int
        Grid shape, one entry per axis.
    n_points : int
        Points in the grid.
    n_computed : int
        Points computed by this run.
    n_skipped : int
        Points already done in the store before this run (resume).
    wall_time : float
        Seconds this run took, cluster start-up included.
    status : RESULTS
        ``RESULTS.successful`` (every point done), ``RESULTS.interrupted`` (Ctrl-C; the
        finished chunks are kept and the store can be resumed) or
        ``RESULTS.time_periodic`` (equilibria asked of a time-periodic case: nothing
        computed, no store written; the message is :func:`find_equilibria`'s).
    message : str
        A human-readable summary.
    """

    path: Path
    shape: tuple[int, ...]
    n_points: int
    n_computed: int
    n_skipped: int
    wall_time: float
    status: RESULTS
    message: str

    def to_xarray(self) -> xr.Dataset:
        """Open the store as an :class:`xarray.Dataset` (``xarray.open_zarr``)."""
        return sweep_dataset(self.path)


def compute_block(
    base: dict[str, dict[str, Any]],
    keys: tuple[str, ...],
    values: tuple[np.ndarray, ...],
    point: Callable[[Case], np.ndarray] = summary_vector,
) -> np.ndarray:
    """Compute ``point`` (:func:`summary_vector`) at every point of one chunk (a Dask task).

    Parameters
    ----------
    base : dict
        ``case.to_dict()`` of the base case (plain data, so the task pickles cheaply).
    keys : tuple of str
        The swept ``"section.key"`` names, one per axis.
    values : tuple of ndarray
        The chunk's coordinate values along each axis.

    point : callable
        The analysis at one point (:attr:`SweepAnalysis.point`).

    Returns
    -------
    ndarray
        ``(points, fields)`` float64, the points in C order of the chunk.
    """
    rows = []
    # tolist() gives Python floats (and ints for balancer.balls) with the exact same values.
    for coordinates in itertools.product(*(np.asarray(v).tolist() for v in values)):
        overrides = dict(zip(keys, coordinates, strict=True))
        rows.append(point(Case.from_dict(apply_overrides(base, overrides))))
    return np.array(rows, dtype=np.float64)


def run_sweep(
    case: Case,
    axes: Sequence[GridAxis],
    out: str | PathLike[str],
    *,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_points: int | None = None,
    progress: bool = True,
    analysis: SweepAnalysis = EQUILIBRIA,
) -> SweepResult:
    """Compute ``analysis`` (the :data:`~ballbalancer.analysis.MAP_FIELDS` of the
    equilibria) over a grid into a Zarr store.

    Parameters
    ----------
    case : Case
        The base case; each point replaces the swept keys by the point's coordinates.
    axes : sequence of GridAxis
        One or more axes (see :func:`parse_grid`); the grid is their outer product.
    out : path
        The store directory (``*.zarr``); it must not exist unless ``resume``.
    resume : bool, default False
        Continue the existing store at ``out``: check it was made for the same case (the swept
        keys aside), grid and chunking, and compute only the chunks not done.
    workers : int, optional
        Worker processes of the local Dask cluster (1 thread each); default: every core
        this process may use. ``0`` computes serially in this process.
    scheduler : str, optional
        ``"serial"`` (same as ``workers=0``) or the address of a running Dask scheduler
        (``"tcp://host:8786"``), whose workers must have ballbalancer installed; no cluster
        is then created. Default: a local cluster, created and closed here.
    chunk_points : int, optional
        Most points per chunk, the unit of work and of storage (see
        :func:`~ballbalancer.sweep._store.chunk_shape`); default the analysis's (256 for
        the equilibria, 1 for basins) for a new store and the store's own when resuming.
    progress : bool, default True
        Show a progress bar on stderr (points done of total, points/s, time left).
    analysis : SweepAnalysis, default EQUILIBRIA
        What each point computes.

    Returns
    -------
    SweepResult
        ``status`` is ``RESULTS.interrupted`` after Ctrl-C: the cluster is closed and the
        finished chunks are kept, so ``resume=True`` finishes the sweep.  It is
        ``RESULTS.time_periodic``, with nothing computed and no store written, where the
        analysis looks for equilibria (:attr:`SweepAnalysis.equilibria`) and the case at a
        corner of the grid is time-periodic (anisotropic bearings, transverse gravity).

    Raises
    ------
    ValueError
        For an invalid grid or option, or a store made for another case or grid.
    FileExistsError
        If ``out`` exists and ``resume`` is False.
    FileNotFoundError
        If ``resume`` is True and there is no store at ``out``.
    ConnectionError
        If the scheduler at ``scheduler`` cannot be reached.
    """
    start = time.perf_counter()
    axes = tuple(axes)
    _check_grid(case, axes)
    mode, n_workers = _resolve_mode(workers, scheduler)
    if chunk_points is not None:
        check_chunk_points(chunk_points)
    path = Path(out)
    periodic = _time_periodic(case, axes) if analysis.equilibria else None
    if periodic is not None:
        shape = tuple(len(axis) for axis in axes)
        return SweepResult(
            path, shape, math.prod(shape), 0, 0, time.perf_counter() - start, *periodic
        )
    if path.exists() and not path.is_dir():
        raise FileExistsError(f"{path} is a file, not a sweep store; give another path")
    if path.exists():
        if not resume:
            raise FileExistsError(
                f"{path} already exists; pass resume=True to continue that sweep, or remove "
                "it to start again"
            )
        store = SweepStore.open(path)
        store.check_matches(
            case, axes, chunk_points, analysis.fields, analysis.name, analysis.settings
        )
    elif resume:
        raise FileNotFoundError(
            f"no sweep store at {path} to resume; leave out resume=True to start a new sweep"
        )
    else:
        points = analysis.chunk_points if chunk_points is None else chunk_points
        store = SweepStore.create(
            path, case, axes, points, analysis.fields, analysis.name, analysis.settings
        )
    try:
        with store.writer_lock():
            damaged = 0
            if resume:
                store.remove_partial_files()
                damaged = store.verify_done()
            result = _fill(case, axes, store, mode, n_workers, scheduler, progress, analysis)
    except ConnectionError:
        if not resume:  # the store just made holds nothing yet: leave no trace of it
            shutil.rmtree(path, ignore_errors=True)
        raise
    if damaged:
        message = f"{result.message}; {damaged} damaged chunks were found and computed again"
        result = dataclasses.replace(result, message=message)
    return dataclasses.replace(result, wall_time=time.perf_counter() - start)


def _fill(
    case: Case,
    axes: tuple[GridAxis, ...],
    store: SweepStore,
    mode: str,
    n_workers: int | None,
    scheduler: str | None,
    progress: bool,
    analysis: SweepAnalysis,
) -> SweepResult:
    """Compute the store's pending chunks (see :func:`run_sweep`)."""
    start = time.perf_counter()
    path = store.path
    pending = list(store.iter_pending())
    n_points = math.prod(store.shape)
    n_pending = sum(block_points(store.blocks[i]) for i in pending)
    n_skipped = n_points - n_pending
    base = case.to_dict()
    keys = tuple(axis.key for axis in axes)
    computed = 0
    interrupted = False

    def write(index: int, values: np.ndarray) -> None:
        nonlocal computed
        store.write_block(index, values)
        computed += block_points(store.blocks[index])
        advance(block_points(store.blocks[index]))

    with _progress_bar(progress, n_points, n_skipped) as advance:
        try:
            if not pending:
                pass  # a finished store resumed: nothing to compute, no cluster to start
            elif mode == "serial":
                for index in pending:
                    values = store.block_values(index, axes)
                    write(index, compute_block(base, keys, values, analysis.point))
            else:
                # More workers than chunks would only cost start-up time.
                size = None if n_workers is None else min(n_workers, len(pending))
                with dask_client(size, scheduler if mode == "external" else None) as client:
                    run_on_dask(
                        client,
                        functools.partial(compute_block, point=analysis.point),
                        store,
                        axes,
                        base,
                        keys,
                        pending,
                        write,
                        local=mode == "local",
                    )
        except KeyboardInterrupt:
            interrupted = True

    wall = time.perf_counter() - start
    left = n_points - n_skipped - computed
    if interrupted:
        status = RESULTS.interrupted
        message = (
            f"interrupted after computing {computed} points this run; {left} of {n_points} "
            "points left: rerun with resume=True to finish"
        )
    else:
        status = RESULTS.successful
        message = f"all {n_points} points done: {computed} computed, {n_skipped} already done"
    return SweepResult(
        path=path,
        shape=store.shape,
        n_points=n_points,
        n_computed=computed,
        n_skipped=n_skipped,
        wall_time=wall,
        status=status,
        message=message,
    )


def _check_grid(case: Case, axes: tuple[GridAxis, ...]) -> None:
    if not axes:
        raise ValueError("a sweep needs at least one grid axis")
    for axis in axes:
        if not isinstance(axis, GridAxis):
            raise ValueError(f"grid axes must be GridAxis objects, got {type(axis).__name__}")
    keys = [axis.key for axis in axes]
    repeated = sorted({k for k in keys if keys.count(k) > 1})
    if repeated:
        raise ValueError(f"each key may be swept by one grid only; repeated: {', '.join(repeated)}")
    check_axes(case, axes)


def _time_periodic(case: Case, axes: tuple[GridAxis, ...]) -> tuple[RESULTS, str] | None:
    """The status and message of :func:`find_equilibria` where the case at a corner of
    the grid is time-periodic (it has no equilibria); None where every corner is
    autonomous."""
    ends = [(axis.values[0].item(), axis.values[-1].item()) for axis in axes]
    for corner in itertools.product(*ends):
        overrides = {axis.key: value for axis, value in zip(axes, corner, strict=True)}
        at = case.with_overrides(overrides)
        if at.layout.periodic:
            found = find_equilibria(at)
            return found.status, found.message
    return None


def _resolve_mode(workers: int | None, scheduler: str | None) -> tuple[str, int | None]:
    """``("serial" | "local" | "external", number of local workers or None)``."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 0
    ):
        raise ValueError(f"workers = {workers!r}: must be a whole number >= 0 (0: serial)")
    if scheduler is None:
        if workers == 0:
            return "serial", None
        return "local", workers if workers is not None else _available_cores()
    if scheduler == "serial":
        if workers:
            raise ValueError(f"scheduler 'serial' runs in this process; workers = {workers} given")
        return "serial", None
    if "://" in scheduler:
        if workers is not None:
            raise ValueError(
                f"workers = {workers} applies to a local cluster only; the cluster at "
                f"{scheduler} computes with its own workers"
            )
        return "external", None
    raise ValueError(
        f"scheduler {scheduler!r}: must be 'serial' or the address of a running Dask "
        "scheduler, e.g. 'tcp://127.0.0.1:8786'"
    )


def _available_cores() -> int:
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


class _RateColumn(ProgressColumn):
    """Points per second, from rich's running estimate."""

    def render(self, task: Task) -> Text:
        speed = task.speed
        return Text("? points/s" if speed is None else f"{speed:,.0f} points/s")


@contextmanager
def _progress_bar(enabled: bool, total: int, completed: int) -> Iterator[Callable[[int], None]]:
    """Yield ``advance(points)``; draws a rich progress bar on stderr when ``enabled``."""
    if not enabled:
        yield lambda points: None
        return
    bar = Progress(
        TextColumn("sweep"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("points"),
        _RateColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
    )
    with bar:
        task = bar.add_task("sweep", total=total, completed=completed)
        yield lambda points: bar.advance(task, points)

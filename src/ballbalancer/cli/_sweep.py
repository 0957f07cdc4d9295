"""``ballbalancer sweep``: a resumable parameter sweep into a Zarr store."""

from __future__ import annotations

import math
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console

from .._status import RESULTS
from ..case import CaseError
from ._common import (
    EXIT_INTERRUPTED,
    CaseArgument,
    SetOption,
    check_outputs,
    fail,
    load_case_or_exit,
)
from ._estimate import announce, check_fits

if TYPE_CHECKING:
    from ..case import Case
    from ..sweep import GridAxis, SweepResult

__all__ = ["report_grid", "run_grid", "sweep"]


def sweep(
    case: CaseArgument,
    grid: Annotated[
        list[str],
        typer.Option(
            "--grid",
            metavar="KEY=SPEC",
            help="A grid axis: KEY=START:STOP:COUNT (both ends included, units allowed per "
            "bound, e.g. operation.speed='500 rpm:3000 rpm:100') or KEY=V1,V2,... "
            "(e.g. balancer.balls=2,3,4). Repeat for more axes; the grid is their product.",
            show_default=False,
        ),
    ],
    out: Annotated[
        Path,
        typer.Option("--out", metavar="PATH.zarr", help="Zarr store to write.", show_default=False),
    ],
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Continue the store at --out: compute only the chunks not done."
        ),
    ] = False,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            help="Processes of the local Dask cluster (default: all cores); 0 runs serially "
            "in this process.",
            show_default=False,
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            metavar="ADDRESS",
            help="Use the running Dask cluster at ADDRESS (e.g. tcp://host:8786) instead of "
            "starting one; its workers need ballbalancer installed.",
            show_default=False,
        ),
    ] = None,
    chunk_points: Annotated[
        int | None,
        typer.Option(
            "--chunk-points",
            metavar="K",
            help="Most grid points per chunk (the unit of work, storage and resume); "
            "default 256 for a new store, the store's own when resuming.",
            show_default=False,
        ),
    ] = None,
    overrides: SetOption = None,
    progress: Annotated[
        bool, typer.Option("--progress/--no-progress", help="Show a progress bar on stderr.")
    ] = True,
    allow_long: Annotated[
        bool,
        typer.Option("--allow-long", help="Run even if it is estimated to take over an hour."),
    ] = False,
) -> None:
    """Map the equilibria and their stability over a grid of parameters (Zarr, resumable).
    A grid of 1000 points or more is first timed on one of its points: an estimate over
    10 s is shown, one over an hour is refused without --allow-long, and so is a store
    larger than the free disk."""
    # Imported here: the sweep stack (xarray, zarr, dask) should not slow down the other
    # commands' start.
    from ..sweep import parse_grid

    loaded = load_case_or_exit(case, overrides)
    check_outputs(case, ("--out", out, "Zarr"))
    if not grid:
        fail("give at least one --grid KEY=SPEC, e.g. --grid operation.speed=50:500:100")
    if workers is not None and workers < 0:
        fail(f"--workers {workers}: must be a whole number >= 0 (0: serial)")
    if chunk_points is not None and chunk_points < 1:
        fail(f"--chunk-points {chunk_points}: must be a whole number >= 1")
    try:
        axes = [parse_grid(spec, loaded) for spec in grid]
    except ValueError as exc:
        fail(str(exc))
    if math.prod(len(a) for a in axes) >= _ESTIMATE_POINTS and not resume:
        _check_grid_cost(loaded, axes, out, workers, scheduler, allow_long)
    result = run_grid(
        loaded,
        axes,
        out,
        resume=resume,
        workers=workers,
        scheduler=scheduler,
        chunk_points=chunk_points,
        progress=progress,
    )
    report_grid(result, axes, "sweep")


_ESTIMATE_POINTS = 1000  # grids this large are timed on a point before they start


def _check_grid_cost(
    loaded: Case,
    axes: list[GridAxis],
    out: Path,
    workers: int | None,
    scheduler: str | None,
    allow_long: bool,
) -> None:
    """Time the sweep's analysis at the grid's middle point (after a first call), and
    announce or refuse (:func:`check_fits`) the whole grid's cost."""
    from ..analysis import MAP_FIELDS, summary_vector

    middle = {a.key: float(a.values[len(a) // 2]) for a in axes}
    try:
        at = loaded.with_overrides(middle)
        summary_vector(at)
        started = time.perf_counter()
        summary_vector(at)
        each = time.perf_counter() - started
    except (CaseError, ValueError):
        return  # the sweep itself reports the point
    points = math.prod(len(a) for a in axes)
    lanes = 1 if (workers == 0 or scheduler == "serial") else (workers or os.cpu_count() or 1)
    seconds = each * points / lanes
    disk = points * (len(MAP_FIELDS) + 2) * 8
    folder = out.parent if str(out.parent) else Path(".")
    check_fits("--grid", seconds, allow_long, disk=disk, folder=folder if folder.is_dir() else None)
    announce(
        f"sweep of {points} points ({each * 1e3:.1f} ms a point on {lanes} worker"
        f"{'s' if lanes > 1 else ''})",
        seconds,
        "; Ctrl-C stops it, and --resume goes on from where it stopped",
    )


def run_grid(loaded: Case, axes: list[GridAxis], out: Path, **options: Any) -> SweepResult:
    """:func:`~ballbalancer.sweep.run_sweep` with ``options``, or :func:`fail` naming why
    in the options' words."""
    from ..sweep import run_sweep

    try:
        return run_sweep(loaded, axes, out, **options)
    except (ValueError, FileExistsError, FileNotFoundError, ConnectionError) as exc:
        fail(_as_options(str(exc)))


def _as_options(message: str) -> str:
    """A :func:`~ballbalancer.sweep.run_sweep` message in the words of the command line
    (``resume=True`` is ``--resume``, ``workers = 3`` is ``--workers 3``)."""
    for words, option in (
        ("resume=True", "--resume"),
        ("workers = ", "--workers "),
        ("chunk_points = ", "--chunk-points "),
    ):
        message = message.replace(words, option)
    return message


def report_grid(result: SweepResult, axes: list[GridAxis], label: str) -> None:
    """The summary of a grid run (``label``: the command); exit status 130 if it was
    interrupted, and 1, with the status alone, for a time-periodic case (no equilibria:
    nothing computed, no store written)."""
    console = Console()
    if result.status is RESULTS.time_periodic:
        console.print(
            f"status: {result.status.name} — {result.message}", highlight=False, soft_wrap=True
        )
        raise typer.Exit(code=1)
    shape = " × ".join(f"{len(a)} {a.key}" for a in axes)
    rate = result.n_computed / result.wall_time if result.wall_time > 0 else float("nan")
    console.print(
        f"{label}: {result.n_points} points ({shape}); computed {result.n_computed}, "
        f"skipped {result.n_skipped} (already done); {result.wall_time:.2f} s "
        f"({rate:.0f} points/s)",
        highlight=False,
        soft_wrap=True,
    )
    console.print(
        f"status: {result.status.name} — {_as_options(result.message)}",
        highlight=False,
        soft_wrap=True,
    )
    console.print(f"store: {result.path}", highlight=False, soft_wrap=True)
    console.print(
        f"open it with: python -c \"import xarray as xr; print(xr.open_zarr('{result.path}'))\"",
        highlight=False,
        soft_wrap=True,
        markup=False,
    )
    if result.status is RESULTS.interrupted:
        raise typer.Exit(code=EXIT_INTERRUPTED)

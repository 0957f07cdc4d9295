"""``ballbalancer basins``: the probability of balancing, P(balanced), from random starts:
at the case's own parameters, or over a grid into a resumable Zarr store."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from .._status import RESULTS
from ._common import (
    EXIT_INTERRUPTED,
    SPEED_UNITS,
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_outputs,
    fail,
    first_use,
    load_case_or_exit,
    speed_units,
    wide_console,
)
from ._estimate import announce, check_fits
from ._sweep import report_grid, run_grid

if TYPE_CHECKING:
    from ..case import Case
    from ..transient import BasinEstimate, BasinOptions

__all__ = ["basins"]

_TIMED_FROM = 50  # runs in all from which one run is timed before the work starts


def _as_option(message: str) -> str:
    """A :class:`BasinOptions` message in the words of the command line: ``basin option
    t_end`` is ``--t-end``."""
    if not message.startswith("basin option "):
        return message
    name, _, rest = message.removeprefix("basin option ").partition(" ")
    return f"--{name.replace('_', '-')} {rest}"


def _estimate_table(estimate: BasinEstimate) -> Table:
    low, high = estimate.interval
    table = Table(title=f"P(balanced) from {len(estimate.verdicts)} random ball positions")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    estimated = estimate.status is not RESULTS.runs_failed  # else no estimate to show
    table.add_row("P(balanced)", f"{estimate.p_balanced:.4g}" if estimated else "—")
    interval = f"{low:.4g} … {high:.4g}" if estimated else "—"
    table.add_row(f"{estimate.options.confidence:.0%} interval (Wilson)", interval)
    for verdict, count in estimate.counts.items():
        words = verdict.replace("_", " ")
        label = "runs whose integration failed" if verdict == "failed" else f"runs ending {words}"
        table.add_row(label, str(count))
    table.add_row(escape("mean time to a verdict [s]"), f"{estimate.end_times.mean():.4g}")
    return table


def basins(
    case: CaseArgument,
    samples: Annotated[int, typer.Option("--samples", help="Runs per point.")] = 100,
    t_end: Annotated[
        float, typer.Option("--t-end", help="Length of each piece of a run, s.")
    ] = 20.0,
    limit: Annotated[
        float,
        typer.Option(
            "--limit",
            help="Longest run, s; a run with no verdict by then is counted 'not settled'.",
        ),
    ] = 200.0,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random starts.")] = 0,
    rotor_spread: Annotated[
        float,
        typer.Option(
            "--rotor-spread",
            help="Start x_c, y_c uniformly within ± this times ε (0: the rotor at rest at "
            "the origin).",
        ),
    ] = 0.0,
    grid: Annotated[
        list[str] | None,
        typer.Option(
            "--grid",
            metavar="KEY=SPEC",
            help="A grid axis, as for `sweep` (e.g. operation.speed='500 rpm:3000 rpm:20'); "
            "needs --out.",
            show_default=False,
        ),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", metavar="PATH.zarr", help="Zarr store of a --grid run."),
    ] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue the store at --out.")] = False,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            help="Threads (one point) or Dask processes (--grid); default all cores, 0 serial.",
            show_default=False,
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", metavar="ADDRESS", help="A running Dask cluster (--grid)."),
    ] = None,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    units: SpeedUnitsOption = None,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot", help="With a one-axis --grid: P(balanced) against it (PNG, SVG or PDF)."
        ),
    ] = None,
    allow_long: Annotated[
        bool,
        typer.Option("--allow-long", help="Run even if it is estimated to take over an hour."),
    ] = False,
) -> None:
    """Estimate P(balanced): the fraction of runs from random ball positions that end
    balanced, with its confidence interval; one point, or a grid (Dask, resumable).

    With 50 runs or more in all, one run is first timed (after a first, which compiles): an
    estimate over 10 s is announced, one over an hour refused unless --allow-long."""
    from ..transient import BasinOptions, basin_estimate, basin_refusal

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    try:
        options = BasinOptions(samples, t_end, limit, seed, rotor_spread)
    except ValueError as exc:
        fail(_as_option(str(exc)))
    if workers is not None and workers < 0:
        fail(f"--workers {workers}: must be a whole number >= 0 (0: serial)")
    refusal = basin_refusal(loaded)
    if refusal is not None:
        fail(refusal)
    if grid:
        if out is None:
            fail("--grid needs --out PATH.zarr (the store that a --resume continues)")
        if as_json:
            fail("--json prints one point's estimate; a --grid run writes its store (--out)")
        if plot is not None and len(grid) != 1:
            fail(f"--plot: P(balanced) is drawn against one --grid axis, not {len(grid)}")
        check_outputs(case, ("--out", out, "Zarr"), ("--plot", plot, "figure"))
        _check_cost(loaded, options, _grid_points(loaded, grid), workers, allow_long)
        _basin_sweep(loaded, grid, out, options, resume, workers, scheduler, shown, plot)
        return
    if plot is not None:
        fail("--plot goes with a one-axis --grid (P(balanced) against it)")
    if out is not None or resume or scheduler is not None:
        fail("--out, --resume and --scheduler go with --grid; one point prints its result")
    _check_cost(loaded, options, 1, workers, allow_long)
    console = wide_console()
    bar = Progress(
        TextColumn("runs"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    )
    try:
        with first_use(loaded, "simulate"), bar:
            task = bar.add_task("runs", total=samples)
            estimate = basin_estimate(
                loaded,
                options,
                workers=1 if workers == 0 else workers,  # 0: serial, one thread
                progress=lambda done, total: bar.update(task, completed=done),
            )
    except ValueError as exc:
        fail(_as_option(str(exc)))
    except KeyboardInterrupt:
        console.print("interrupted: nothing kept (a --grid run with --out can be resumed)")
        raise typer.Exit(code=EXIT_INTERRUPTED) from None
    if as_json:
        typer.echo(json.dumps(estimate.to_dict(), indent=2))
    else:
        console.print(_estimate_table(estimate))
        status = estimate.status
        console.print(
            f"status: {status.name} — {estimate.message}", highlight=False, soft_wrap=True
        )
    if estimate.status is RESULTS.runs_failed:
        raise typer.Exit(code=1)


def _grid_points(loaded: Case, grid: list[str]) -> int:
    """The number of points of the --grid axes (1 where they do not parse: the sweep
    itself reports that)."""
    import math

    from ..sweep import parse_grid

    try:
        return math.prod(len(parse_grid(spec, loaded)) for spec in grid)
    except ValueError:
        return 1


def _check_cost(
    loaded: Case, options: BasinOptions, points: int, workers: int | None, allow_long: bool
) -> None:
    """Time one run of the estimate (after a first) and announce or refuse
    (:func:`check_fits`) samples × points of them on the workers."""
    import dataclasses
    import os
    import time

    from ..transient import basin_estimate

    runs = options.samples * points
    if runs < _TIMED_FROM:
        return
    one = dataclasses.replace(options, samples=1)
    try:
        with first_use(loaded, "simulate"):
            basin_estimate(loaded, one, workers=1)
            started = time.perf_counter()
            basin_estimate(loaded, one, workers=1)
            each = time.perf_counter() - started
    except ValueError:
        return  # the estimate itself reports it
    lanes = 1 if workers == 0 else (workers or os.cpu_count() or 1)
    seconds = each * runs / lanes
    option = "--samples/--grid" if points > 1 else "--samples"
    check_fits(option, seconds, allow_long)
    announce(
        f"basins: {runs} runs ({each:.2g} s each, one run timed, on {lanes} worker"
        f"{'s' if lanes > 1 else ''})",
        seconds,
        "; runs that settle sooner cost less",
    )


def _basin_sweep(
    loaded: Case,
    grid: list[str],
    out: Path,
    options: BasinOptions,
    resume: bool,
    workers: int | None,
    scheduler: str | None,
    units: str,
    plot: Path | None,
) -> None:
    """The basins of a grid into the store ``out``, and P(balanced) along one axis (a
    speed axis in ``units``)."""
    from ..sweep import basin_analysis, parse_grid

    try:
        axes = [parse_grid(spec, loaded) for spec in grid]
    except ValueError as exc:
        fail(str(exc))
    analysis = basin_analysis(options)
    result = run_grid(
        loaded, axes, out, resume=resume, workers=workers, scheduler=scheduler, analysis=analysis
    )
    report_grid(result, axes, f"basins ({options.samples} runs a point)")
    if len(axes) == 1:
        data = result.to_xarray()
        axis = axes[0]
        table = Table(title="P(balanced)")
        speedy = axis.units == "rad/s"
        label = f"{axis.key} [{units if speedy else axis.units}]"
        for name in (label, "P(balanced)", "interval", "periodic runs"):
            table.add_column(escape(name))
        for k, value in enumerate(axis.values):
            table.add_row(
                f"{value * (SPEED_UNITS[units] if speedy else 1.0):.6g}",
                f"{float(data.p_balanced[k]):.4g}",
                f"{float(data.p_low[k]):.4g} … {float(data.p_high[k]):.4g}",
                f"{int(data.periodic_runs[k])}",
            )
        wide_console().print(table)
        if plot is not None:
            from ..plot import plot_p_balanced

            scale = 1 / SPEED_UNITS[units] if speedy else 1.0
            plot_p_balanced(data, scale=scale, unit=units if speedy else axis.units).savefig(plot)

"""``ballbalancer design``: the best balancer for a speed band."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from ..case import Case, CaseError, parameter
from ._common import (
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_outputs,
    fail,
    first_use,
    load_case_or_exit,
    show_speed,
    speed_units,
    step_bar,
    wide_console,
)
from ._estimate import announce, check_fits
from ._values import parse_bounds, parse_positive

if TYPE_CHECKING:
    import numpy as np

    from ..analysis import DesignVariable

__all__ = ["design_command"]


def _variable(text: str) -> DesignVariable:
    """``KEY=LOW:HIGH`` (with units) or ``KEY=A..B`` (whole numbers)."""
    from ..analysis import DesignVariable

    key, _, span = text.partition("=")
    key = key.strip()
    if not span:
        fail(
            f"--vary {text!r}: write KEY=LOW:HIGH (e.g. balancer.ball_mass='5 g:200 g') or KEY=A..B"
        )
    try:
        if ".." in span:
            if parameter(key).kind != "count":
                fail(f"--vary {text!r}: {key} is not a whole number; write {key}=LOW:HIGH")
            ends = [v.strip() for v in span.split("..", 1)]
            if not all(v.isdigit() for v in ends):
                fail(f"--vary {text!r}: A..B takes whole numbers, e.g. {key}=2..6")
            return DesignVariable(key, float(ends[0]), float(ends[1]), integer=True)
        low, high = parse_bounds(key, span, "--vary")
        return DesignVariable(key, low, high)
    except (CaseError, ValueError) as exc:
        fail(f"--vary {text!r}: {exc}")


def design_command(
    case: CaseArgument,
    vary: Annotated[
        list[str],
        typer.Option(
            "--vary",
            metavar="KEY=LOW:HIGH|KEY=A..B",
            help="A parameter to vary, continuous (with units) or whole (balls); repeat.",
        ),
    ],
    band: Annotated[str, typer.Option("--band", help="The speed band, e.g. '800 rpm:1400 rpm'.")],
    band_points: Annotated[int, typer.Option("--band-points", help="Speeds in the band.")] = 6,
    objective: Annotated[
        str, typer.Option("--objective", help="Minimise: whirl, tilt, or mass (of the balls).")
    ] = "whirl",
    limit: Annotated[
        str | None,
        typer.Option(
            "--balanced-below",
            help="Largest whirl of a balanced state, e.g. '10 um' (default 5 % of ε).",
        ),
    ] = None,
    min_p_balanced: Annotated[
        float | None,
        typer.Option("--min-p-balanced", help="Also need P(balanced) ≥ this at every speed."),
    ] = None,
    samples: Annotated[int, typer.Option("--samples", help="Runs per P(balanced) estimate.")] = 32,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the optimiser.")] = 0,
    maxiter: Annotated[int, typer.Option("--maxiter", help="Generations at most.")] = 40,
    popsize: Annotated[int, typer.Option("--popsize", help="Population per variable.")] = 10,
    workers: Annotated[
        int, typer.Option("--workers", help="Threads per generation (1: immediate updating).")
    ] = 1,
    allow_long: Annotated[
        bool,
        typer.Option("--allow-long", help="Run even if it is estimated to take over an hour."),
    ] = False,
    overrides: SetOption = None,
    units: SpeedUnitsOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the Pareto front: ball mass against worst whirl."),
    ] = None,
) -> None:
    """The balancer design that keeps a stable balanced state over the speed band with
    the least worst whirl (or tilt, or ball mass), by differential evolution over the
    parameters varied; with the Pareto front of ball mass against worst whirl.

    One design, the middle of the box, is first timed: a run estimated over 10 s is
    announced, and one over an hour is refused unless --allow-long is given."""
    from ..analysis import OBJECTIVES, check_design, design

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    check_outputs(case, ("--plot", plot, "figure"))
    variables = [_variable(text) for text in vary]
    try:
        check_design(loaded, variables, seed)
    except ValueError as exc:
        message = str(exc).replace("design variable ", "--vary ").replace("(band)", "(--band)")
        fail(message.replace("design seed", "--seed"))
    if objective not in OBJECTIVES:
        fail(f"--objective {objective!r}: must be one of {', '.join(OBJECTIVES)}")
    for name, value, low in (
        ("--band-points", band_points, 2),
        ("--samples", samples, 1),
        ("--maxiter", maxiter, 1),
        ("--popsize", popsize, 2),
        ("--workers", workers, 1),
    ):
        if not low <= value <= 100_000:
            fail(f"{name} {value}: must be a whole number from {low} to 100000")
    if min_p_balanced is not None and not 0 < min_p_balanced <= 1:
        fail(f"--min-p-balanced {min_p_balanced!r}: must be a probability in (0, 1]")
    low_text, _, high_text = band.partition(":")
    try:
        from ._values import parse_speed_grid

        speeds = parse_speed_grid(low_text, high_text, band_points)
        bound = None if limit is None else parse_positive(limit, "length", "--balanced-below")
    except (CaseError, ValueError) as exc:
        fail(str(exc).replace("--from", "--band").replace("--to", "--band"))
    settings: dict[str, Any] = {
        "limit": bound,
        "min_p_balanced": min_p_balanced,
        "basin_samples": samples,
        "maxiter": maxiter,
        "popsize": popsize,
        "workers": workers,
    }
    with first_use(loaded, "equilibria"):
        _check_cost(loaded, variables, speeds, settings, allow_long)
    with step_bar("design") as bar:
        task = bar.add_task("starting", total=None)
        try:
            with first_use(loaded, "equilibria"):
                found = design(
                    loaded,
                    variables,
                    speeds,
                    objective=objective,
                    seed=seed,
                    progress=lambda n: bar.update(task, description=f"{n} designs evaluated"),
                    **settings,
                )
        except (CaseError, ValueError) as exc:
            fail(str(exc))
    if plot is not None:
        from ..plot import plot_pareto

        plot_pareto(found).savefig(plot)
    if as_json:
        typer.echo(json.dumps({**found.to_dict(), "display_units": shown}, indent=1))
    else:
        _print(found, shown)
    if found.best is None:
        raise typer.Exit(code=1)


def _check_cost(
    loaded: Case,
    variables: list[DesignVariable],
    speeds: np.ndarray,
    settings: dict[str, Any],
    allow_long: bool,
) -> None:
    """Time the box's middle design and announce or refuse (:func:`check_fits`) the run
    with these ``settings`` (:func:`~ballbalancer.analysis.design_cost`'s keywords)."""
    from ..analysis import design_cost

    try:
        cost = design_cost(loaded, variables, speeds, **settings)
    except (CaseError, ValueError):
        return  # the run itself reports it
    check_fits("--maxiter/--popsize", cost.seconds, allow_long)
    announce(
        f"design: at most {cost.designs} designs ({cost.each * 1e3:.0f} ms each)",
        cost.seconds,
        "; an upper bound: differential evolution stops sooner when its population converges",
    )


def _print(found, shown: str) -> None:
    console = wide_console()
    band = f"{show_speed(found.band[0], shown, 6)} to {show_speed(found.band[-1], shown, 6)}"
    console.print(f"speed band: {band}, {len(found.band)} speeds", highlight=False)
    table = Table(title=f"Best design ({found.objective_name})")
    table.add_column("parameter")
    table.add_column("value (SI)", justify="right")
    if found.best is not None:
        for key, value in found.best.values.items():
            table.add_row(escape(key), f"{value:.6g}")
        table.add_row("total ball mass [kg]", f"{found.best.ball_mass:.6g}")
        table.add_row(escape("worst whirl over the band [µm]"), f"{found.best.whirl * 1e6:.4g}")
        table.add_row(escape("worst tilt [mrad]"), f"{found.best.tilt * 1e3:.4g}")
    console.print(table)
    front = Table(title="Pareto front: total ball mass against worst whirl")
    front.add_column("ball mass [kg]", justify="right")
    front.add_column(escape("worst whirl [µm]"), justify="right")
    front.add_column("design")
    for point in found.pareto:
        words = ", ".join(f"{k} = {v:.4g}" for k, v in point.values.items())
        front.add_row(f"{point.ball_mass:.5g}", f"{point.whirl * 1e6:.4g}", escape(words))
    console.print(front)
    console.print(f"status: {found.status.name} — {found.message}", highlight=False)

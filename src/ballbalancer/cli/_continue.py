"""``ballbalancer continue``: every branch of equilibria in one parameter, and its
bifurcations."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.markup import escape
from rich.table import Table

from ..case import CaseError, parameter
from ._common import (
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_outputs,
    fail,
    first_use,
    load_case_or_exit,
    model_words,
    show_speed,
    speed_units,
    wide_console,
)
from ._curves import draw_curves, parse_span, two_parameter_curves
from ._values import parse_parameter_value

if TYPE_CHECKING:
    from ..analysis import BranchSet
    from ..case import Case

__all__ = ["branches_table", "continue_command"]


def branches_table(found: BranchSet, show: Callable[[float], str] = "{:.6g}".format) -> Table:
    """The branches, the parameter's values written by ``show``."""
    table = Table(
        title=f"Branches over {found.parameter} ∈ [{show(found.start)}, {show(found.stop)}] "
        f"({model_words(found.case)})"
    )
    for name in ("branch", "points", "param range", "stable points", "least whirl [µm]", "ends"):
        table.add_column(escape(name))
    for k, b in enumerate(found.branches):
        table.add_row(
            str(k),
            str(len(b)),
            f"{show(float(b.parameter.min()))} … {show(float(b.parameter.max()))}",
            str(sum(s == "stable" for s in b.stability)),
            f"{b.whirl_radius.min() * 1e6:.4g}",
            ", ".join(b.end_reasons),
        )
    return table


def _range(
    case: Case,
    param: str,
    start: str,
    stop: str,
    span: tuple[str, float, float] | None,
    second: str | None,
) -> tuple[float, float]:
    """``--from`` and ``--to`` of ``--param`` in SI, after exit 2 unless both are values
    of a continuous parameter of the case's model that differ, the case is valid at each
    (:meth:`Case.check_ranges`) and, with ``--second``, at every corner of the two ranges,
    whose key the model must have too."""
    try:
        case.resolve(param, need="continuable")
    except ValueError as exc:
        fail(f"--param {param}: {exc}")
    try:
        low = parse_parameter_value(param, start, "--from")
        high = parse_parameter_value(param, stop, "--to")
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    ends = f"--from {start!r} --to {stop!r}"
    if low == high:
        fail(f"{ends}: must differ (both are {low!r} in SI); give the two ends of the range")
    try:
        case.check_ranges({param: (low, high)}, ends)
        if span is not None:
            key, key_low, key_high = span
            try:
                case.resolve(key, need="continuable")
            except ValueError as exc:
                fail(f"--second {second!r}: {exc}")
            ranges = {param: (low, high), key: (key_low, key_high)}
            case.check_ranges(ranges, f"--second {second!r} with {ends}")
    except CaseError as exc:
        fail(str(exc))
    return low, high


def continue_command(
    case: CaseArgument,
    param: Annotated[str, typer.Option("--param", help="Case parameter, e.g. operation.speed.")],
    start: Annotated[str, typer.Option("--from", help="Start value (SI or with units).")],
    stop: Annotated[str, typer.Option("--to", help="End value (SI or with units).")],
    overrides: SetOption = None,
    points: Annotated[int, typer.Option("--points", help="Points per branch, about.")] = 400,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write branches as NetCDF.")] = None,
    units: SpeedUnitsOption = None,
    second: Annotated[
        str | None,
        typer.Option(
            "--second",
            metavar="KEY=LOW:HIGH",
            help="Continue every fold and Hopf point in (--param, KEY) from LOW to HIGH.",
        ),
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="With --second: draw the curves (PNG, SVG or PDF)."),
    ] = None,
    chart: Annotated[
        int,
        typer.Option("--chart", help="With --plot: an N × N stability chart behind the curves."),
    ] = 0,
) -> None:
    """Follow every branch of equilibria in one parameter; folds, Hopf and branch points.
    With --second, continue each fold and Hopf point in two parameters (its curve, with
    its Bogdanov–Takens, cusp and generalized Hopf points)."""
    from ..analysis import ContinuationOptions, continuation

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    if (plot is not None or chart) and second is None:
        fail("--plot and --chart draw the curves of --second: give --second KEY=LOW:HIGH")
    if chart < 0 or chart == 1 or chart > 200:
        fail(f"--chart {chart}: must be 0 (none) or a grid size from 2 to 200")
    check_outputs(case, ("--out", out, "NetCDF"), ("--plot", plot, "figure"))
    span = None if second is None else parse_span(second, "--second")
    if span is not None and span[0] == param:
        fail(f"--second {second}: must be another parameter than --param {param}")
    try:
        options = ContinuationOptions(points=points)
    except ValueError as exc:
        fail(str(exc).replace("continuation points =", "--points"))
    low, high = _range(loaded, param, start, stop, span, second)
    try:
        with first_use(loaded, "continue"):
            found = continuation(loaded, param, low, high, options=options)
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    curves = [] if span is None else two_parameter_curves(found, param, span)
    if out is not None:
        try:
            found.to_xarray().to_netcdf(out, engine="scipy")
        except OSError as exc:
            fail(f"--out {out}: writing failed ({exc.strerror or exc})")
    speedy = parameter(param).dimension == "angular_speed"

    def show(value: float, digits: int = 10) -> str:
        return show_speed(value, shown, digits) if speedy else f"{value:.{digits}g}"

    if plot is not None:
        draw_curves(
            loaded, curves, (param, low, high), span, chart, plot, shown if speedy else None
        )
    if as_json:
        extra = {"curves": [c.to_dict() for c in curves]} if span is not None else {}
        typer.echo(
            json.dumps({**found.to_dict(), **extra, "display_units": shown if speedy else None})
        )
    else:
        console = wide_console()
        console.print(branches_table(found, lambda v: show(v, 6)))
        for b in found.bifurcations:
            detail = ""
            if b.type == "hopf":
                detail = f", ω_H = {b.frequency:.6g} rad/s, l₁ = {b.lyapunov:.4g} ({b.criticality})"
            console.print(
                f"{b.type:>12} at {found.parameter} = {show(b.parameter)} (branch {b.branch})"
                + detail
            )
        for onset in found.balanced_onsets():
            console.print(f"the balanced state becomes stable at {found.parameter} = {show(onset)}")
        for curve in curves:
            console.print(escape(f"{curve.kind} curve: {curve.message}"))
        console.print(f"status: {found.status.name} — {found.message} ({found.wall_time:.2f} s)")
    if not found.status.success:
        raise typer.Exit(code=1)

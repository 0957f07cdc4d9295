"""``ballbalancer cycles``: the periodic orbits that runs of a case end on."""

from __future__ import annotations

import json
from typing import Annotated

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..case import Case, CaseError
from ._common import CaseArgument, SetOption, fail, first_use, load_case_or_exit, wide_console
from ._values import parse_parameter_value

__all__ = ["cycles"]


def cycles(
    case: CaseArgument,
    starts: Annotated[int, typer.Option("--starts", help="Runs from random ball positions.")] = 16,
    limit: Annotated[
        float, typer.Option("--limit", help="Longest run, s, before it counts as not settled.")
    ] = 400.0,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random starts.")] = 0,
    overrides: SetOption = None,
    param: Annotated[
        str | None,
        typer.Option("--param", help="Continue the cycles born at the Hopf points in this."),
    ] = None,
    start: Annotated[str | None, typer.Option("--from", help="With --param: start value.")] = None,
    stop: Annotated[str | None, typer.Option("--to", help="With --param: end value.")] = None,
    points: Annotated[
        int, typer.Option("--points", help="With --param: cycles per Hopf branch.")
    ] = 20,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
) -> None:
    """List the periodic orbits (limit cycles) that runs from random ball positions end on:
    period, Floquet multipliers and stability, whirl, and each ball's drift rate.  With
    --param/--from/--to: the cycle branches born at every Hopf point of that range, by
    collocation (stable and unstable cycles, folds, period doubling, torus points)."""
    from ..transient import find_cycles

    loaded = load_case_or_exit(case, overrides)
    if param is not None or start is not None or stop is not None:
        if param is None or start is None or stop is None:
            fail("--param, --from and --to go together (the range whose Hopf points to follow)")
        if not 1 <= points <= 1000:
            fail(f"--points {points}: must be a whole number from 1 to 1000")
        _hopf_branches(loaded, param, start, stop, points, as_json)
        return
    if not 1 <= starts <= 10_000:
        fail(f"--starts {starts}: must be a whole number from 1 to 10000")
    try:
        with first_use(loaded, "simulate"):
            found = find_cycles(loaded, starts=starts, limit=limit, seed=seed)
    except ValueError as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(found.to_dict(), indent=1))
        return
    table = Table(title=f"Periodic orbits from {found.starts} random starts")
    for name in (
        "period [s]",
        "stability",
        "largest |μ|",
        "max whirl [µm]",
        "drift [rad/s]",
        "runs",
    ):
        table.add_column(escape(name))
    for orbit, runs in zip(found.cycles, found.runs, strict=True):
        assert orbit.multipliers is not None and orbit.ball_drift_rates is not None
        trivial = int(np.argmin(np.abs(orbit.multipliers - 1.0)))  # the flow's direction
        nontrivial = np.abs(np.delete(orbit.multipliers, trivial)).tolist() or [0.0]
        table.add_row(
            f"{orbit.period:.8g}",
            str(orbit.stability),
            f"{max(nontrivial):.4g}",
            f"{orbit.max_whirl * 1e6:.4g}",
            ", ".join(f"{v:.4g}" for v in orbit.ball_drift_rates),
            str(runs),
        )
    console = wide_console()
    console.print(table)
    console.print(f"status: {found.status.name} — {found.message}", highlight=False)


def _hopf_branches(
    loaded: Case, param: str, start: str, stop: str, points: int, as_json: bool
) -> None:
    """``cycles --param``: the equilibria's continuation over the range, then the cycle
    branch of each Hopf point (:func:`~ballbalancer.transient.hopf_cycle_branch`)."""
    from ..analysis import continuation
    from ..transient import hopf_cycle_branch

    try:
        low = parse_parameter_value(param, start, "--from")
        high = parse_parameter_value(param, stop, "--to")
        with first_use(loaded, "continue"):
            found = continuation(loaded, param, low, high)
        hopfs = [b for b in found.bifurcations if b.type == "hopf"]
        branches = [hopf_cycle_branch(loaded, param, h, points=points, growth=1.5) for h in hopfs]
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    ok = all(b.status.success for b in branches)
    message = f"{len(hopfs)} Hopf points in {param} = {low:.6g} … {high:.6g}"
    if as_json:
        data = {
            "hopf_branches": [b.to_dict() for b in branches],
            "status": "successful" if ok else "partial",
            "message": message,
        }
        typer.echo(json.dumps(data, indent=1))
        return
    console = wide_console()
    for branch in branches:
        hopf = branch.hopf
        assert hopf is not None
        table = Table(
            title=f"Cycles from the Hopf point at {param} = {hopf.parameter:.8g} "
            f"({hopf.criticality}, ω_H = {hopf.frequency:.6g} rad/s)"
        )
        for name in (param, "period [s]", "max whirl [µm]", "stability", "largest |μ|"):
            table.add_column(escape(name))
        for k in range(len(branch)):
            multipliers = branch.multipliers[k]
            others = np.delete(multipliers, np.argmin(np.abs(multipliers - 1.0)))
            table.add_row(
                f"{branch.values[k]:.10g}",
                f"{branch.periods[k]:.8g}",
                f"{branch.max_whirl[k] * 1e6:.4g}",
                branch.stability[k],
                f"{np.abs(others).max(initial=0.0):.6g}",
            )
        console.print(table)
        for value in branch.folds:
            console.print(f"        fold of cycles at {param} = {value:.8g}")
        for value, kind in branch.crossings:
            console.print(f"{kind:>20} at {param} = {value:.8g}")
        console.print(f"  {branch.message}", highlight=False)
    console.print(f"status: {'successful' if ok else 'partial'} — {message}", highlight=False)

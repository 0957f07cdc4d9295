"""``ballbalancer cycles``: the periodic orbits that runs of a case end on."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..case import SPEED_UNITS, Case, CaseError, parameter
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
from ._values import parse_parameter_value

if TYPE_CHECKING:
    from rich.console import Console

    from ..transient import CycleBranch

__all__ = ["cycles"]


WAYS = ("transients", "hopf", "nearby")


def cycles(
    case: CaseArgument,
    starts: Annotated[
        int, typer.Option("--starts", help="Runs from a lattice of ball positions.")
    ] = 16,
    limit: Annotated[
        float, typer.Option("--limit", help="Longest run, s, before it counts as not settled.")
    ] = 400.0,
    ways: Annotated[
        str | None,
        typer.Option(
            "--ways",
            help="How to look, comma-separated: transients, hopf, nearby (default all three; "
            "with --param: hopf, and transients to continue the cycles the runs end on).",
        ),
    ] = None,
    window: Annotated[
        float,
        typer.Option("--window", help="Hopf points searched in speed × (1 ± this)."),
    ] = 0.5,
    nearby: Annotated[
        str,
        typer.Option("--nearby", help="Nearby speeds for transients, as shares: -0.03,0.03."),
    ] = "-0.03,0.03",
    overrides: SetOption = None,
    param: Annotated[
        str | None,
        typer.Option("--param", help="Continue the cycles born at the Hopf points in this."),
    ] = None,
    start: Annotated[str | None, typer.Option("--from", help="With --param: start value.")] = None,
    stop: Annotated[str | None, typer.Option("--to", help="With --param: end value.")] = None,
    points: Annotated[
        int | None,
        typer.Option("--points", help="Most cycles per branch (20 with --param, else 60)."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            help="Write the figure (PNG, SVG or PDF): the Floquet multipliers, or with --param the "
            "bifurcation diagram with the cycle branches.",
        ),
    ] = None,
    units: SpeedUnitsOption = None,
    allow_long: Annotated[
        bool,
        typer.Option("--allow-long", help="Run even if it is estimated to take over an hour."),
    ] = False,
) -> None:
    """List every periodic orbit (limit cycle) at the case's own parameters, stable and
    unstable: period, Floquet multipliers and stability, whirl, each ball's drift rate,
    and how it was found — transients from a lattice of ball positions, the cycle branches
    born at the Hopf points near the speed (continued to it), and the cycles of transients
    at nearby speeds (continued to it).  With --param/--from/--to: the cycle branches born
    at every Hopf point of that range (stable and unstable cycles, folds, period doubling,
    torus points), with --ways hopf,transients also the cycles that the runs end on at the
    case's own value continued across the range, and the period-2 orbits born at every
    period doubling."""
    from ..transient import cycles_at

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    check_outputs(case, ("--plot", plot, "figure"))
    ranged = param is not None or start is not None or stop is not None
    if points is None:
        points = 20 if ranged else 60
    if not 1 <= points <= 1000:
        fail(f"--points {points}: must be a whole number from 1 to 1000")
    if ranged:
        if param is None or start is None or stop is None:
            fail("--param, --from and --to go together (the range whose Hopf points to follow)")
        chosen = _ways(ways or "hopf")
        if "nearby" in chosen:
            fail(f"--ways {ways!r}: with --param, some of hopf, transients")
        if not 1 <= starts <= 10_000:
            fail(f"--starts {starts}: must be a whole number from 1 to 10000")
        lattice = starts if "transients" in chosen else 0
        if lattice:
            _check_limit(limit)
            _check_cost(loaded, lattice, limit, allow_long)
        looks = ("hopf" in chosen, lattice, limit)
        _hopf_branches(loaded, param, (start, stop), points, looks, as_json, plot, shown)
        return
    if not 1 <= starts <= 10_000:
        fail(f"--starts {starts}: must be a whole number from 1 to 10000")
    _check_limit(limit)
    chosen = _ways(ways or ",".join(WAYS))
    shares = _shares(nearby) if "nearby" in chosen else ()
    if not (0 < window < 1):
        fail(f"--window {window!r}: must be a share between 0 and 1")
    if "transients" in chosen or "nearby" in chosen:
        runs = starts * (("transients" in chosen) + len(shares))
        _check_cost(loaded, runs, limit, allow_long)
    with step_bar("cycles") as bar:
        task = bar.add_task("starting", total=None)
        try:
            with first_use(loaded, "simulate"):
                found = cycles_at(
                    loaded,
                    starts=starts,
                    limit=limit,
                    window=window if "hopf" in chosen else 0.0,
                    nearby=shares,
                    points=points,
                    transients="transients" in chosen,
                    progress=lambda line: bar.update(task, description=line),
                )
        except (CaseError, ValueError) as exc:
            fail(str(exc))
    if plot is not None:
        from ..plot import plot_floquet

        labels = [f"T = {c.period:.6g} s ({c.stability})" for c in found.cycles]
        multipliers = [np.asarray(c.multipliers) for c in found.cycles]
        plot_floquet(multipliers, labels=labels).savefig(plot)
    if as_json:
        typer.echo(json.dumps({**found.to_dict(), "display_units": shown}, indent=1))
        return
    table = Table(title=f"Periodic orbits at {show_speed(loaded.operation.speed, shown, 8)}")
    for name in (
        "period [s]",
        "stability",
        "largest |μ|",
        "max whirl [µm]",
        "drift [rad/s]",
        "found by",
        "runs",
    ):
        table.add_column(escape(name))
    found_by = found.found_by or (("transients",),) * len(found.cycles)
    for orbit, runs, how in zip(found.cycles, found.runs, found_by, strict=True):
        assert orbit.multipliers is not None and orbit.ball_drift_rates is not None
        trivial = int(np.argmin(np.abs(orbit.multipliers - 1.0)))  # the flow's direction
        nontrivial = np.abs(np.delete(orbit.multipliers, trivial)).tolist() or [0.0]
        table.add_row(
            f"{orbit.period:.8g}",
            str(orbit.stability),
            f"{max(nontrivial):.4g}",
            f"{orbit.max_whirl * 1e6:.4g}",
            ", ".join(f"{v:.4g}" for v in orbit.ball_drift_rates),
            escape("; ".join(how)),
            str(runs),
        )
    console = wide_console()
    console.print(table)
    console.print(f"status: {found.status.name} — {found.message}", highlight=False)


def _check_limit(limit: float) -> None:
    from ..transient import MAX_T_END

    if not (math.isfinite(limit) and 0 < limit <= MAX_T_END):
        fail(f"--limit {limit!r}: must be a time > 0 and <= {MAX_T_END:g} s")


def _check_cost(loaded: Case, runs: int, limit: float, allow_long: bool) -> None:
    """The transients' cost at most: ``runs`` runs of ``limit`` s each, from a probe of one
    (:func:`~ballbalancer.transient.estimate_run`); announce it, or refuse it
    (:func:`check_fits`)."""
    from ..transient import estimate_run

    try:
        with first_use(loaded, "simulate"):
            each = estimate_run(loaded, limit).wall_time
    except (CaseError, ValueError):
        return  # the search itself reports it
    check_fits("--starts/--limit", each * runs, allow_long)
    announce(
        f"cycles: {runs} transients of up to {limit:g} s",
        each * runs,
        "; an upper bound: a run stops when it has a verdict",
    )


def _ways(text: str) -> tuple[str, ...]:
    chosen = tuple(w.strip() for w in text.split(",") if w.strip())
    wrong = [w for w in chosen if w not in WAYS]
    if wrong or not chosen:
        fail(f"--ways {text!r}: must be some of {', '.join(WAYS)}, comma-separated")
    return chosen


def _shares(text: str) -> tuple[float, ...]:
    try:
        shares = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        shares = (math.nan,)
    if not shares:
        fail(f"--nearby {text!r}: give at least one share of the speed, e.g. -0.03,0.03")
    if not all(math.isfinite(v) and -1 < v < 1 and v != 0 for v in shares):
        fail(f"--nearby {text!r}: must be shares of the speed, each between -1 and 1, not 0")
    return shares


def _hopf_branches(
    loaded: Case,
    param: str,
    span: tuple[str, str],
    points: int,
    looks: tuple[bool, int, float],
    as_json: bool,
    plot: Path | None,
    shown: str,
) -> None:
    """``cycles --param``: the equilibria's continuation over the range, the cycle branch of
    each Hopf point (if ``looks[0]``), those of the cycles that runs from ``looks[1]``
    lattice starts (each up to ``looks[2]`` s; none for 0) end on, and the period-2 orbits
    of each period doubling on them (:func:`~ballbalancer.transient.cycle_families`); a
    speed parameter is shown in ``shown`` units."""
    from ..transient import cycle_families

    try:
        low = parse_parameter_value(param, span[0], "--from")
        high = parse_parameter_value(param, span[1], "--to")
        with first_use(loaded, "continue"):
            with_hopf, starts, limit = looks
            families = cycle_families(
                loaded,
                param,
                low,
                high,
                points=points,
                starts=starts,
                limit=limit,
                hopf=with_hopf,
            )
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    branches, own = families.hopf_branches, families.cycle_branches
    doubled = [d.branch for d in families.doublings]
    if plot is not None:
        from ..plot import plot_cycle_branches

        plot_cycle_branches(families.continuation, [*branches, *own, *doubled]).savefig(plot)
    ok = families.status.success
    speedy = parameter(param).dimension == "angular_speed"

    def value(v: float, digits: int) -> str:
        return show_speed(v, shown, digits) if speedy else f"{v:.{digits}g}"

    message = f"{len(branches)} Hopf points in {param} = {value(low, 6)} … {value(high, 6)}"
    if not looks[0]:
        message = f"{param} = {value(low, 6)} … {value(high, 6)} (Hopf points not looked for)"
    if families.found is not None:
        message += f"; {len(own)} cycles of {families.found.starts} runs continued across it"
    if families.doublings:
        message += f"; {len(families.doublings)} period doublings switched to period 2"
    if as_json:
        data = {
            "hopf_branches": [b.to_dict() for b in branches],
            "cycle_branches": [b.to_dict() for b in own],
            "doubled_branches": [d.to_dict() for d in families.doublings],
            "status": "successful" if ok else "partial",
            "message": message,
            "display_units": shown if speedy else None,
        }
        typer.echo(json.dumps(data, indent=1))
        return
    console = wide_console()
    for branch in branches:
        hopf = branch.hopf
        assert hopf is not None
        title = (
            f"Cycles from the Hopf point at {param} = {value(hopf.parameter, 8)} "
            f"({hopf.criticality}, ω_H = {hopf.frequency:.6g} rad/s)"
        )
        _print_branch(console, branch, title, param, shown, speedy, value)
    for branch in own:
        title = f"Cycles the runs end on at the case's {param}, continued across the range"
        _print_branch(console, branch, title, param, shown, speedy, value)
    for doubling in families.doublings:
        title = (
            f"Period-2 orbits from the period doubling at {param} = "
            f"{value(doubling.value, 8)} ({doubling.criticality}, T = {doubling.period:.8g} s)"
        )
        _print_branch(console, doubling.branch, title, param, shown, speedy, value)
    console.print(f"status: {'successful' if ok else 'partial'} — {message}", highlight=False)


def _print_branch(
    console: Console,
    branch: CycleBranch,
    title: str,
    param: str,
    shown: str,
    speedy: bool,
    value: Callable[[float, int], str],
) -> None:
    """One branch's table of cycles, then its folds, crossings and message."""
    table = Table(title=title)
    column = f"{param} [{shown}]" if speedy else param
    factor = SPEED_UNITS[shown] if speedy else 1.0
    for name in (column, "period [s]", "max whirl [µm]", "stability", "largest |μ|"):
        table.add_column(escape(name))
    for k in range(len(branch)):
        multipliers = branch.multipliers[k]
        others = np.delete(multipliers, np.argmin(np.abs(multipliers - 1.0)))
        table.add_row(
            f"{branch.values[k] * factor:.10g}",
            f"{branch.periods[k]:.8g}",
            f"{branch.max_whirl[k] * 1e6:.4g}",
            branch.stability[k],
            f"{np.abs(others).max(initial=0.0):.6g}",
        )
    console.print(table)
    for fold in branch.folds:
        console.print(f"        fold of cycles at {param} = {value(fold, 8)}")
    for where, kind in branch.crossings:
        console.print(f"{kind:>20} at {param} = {value(where, 8)}")
    console.print(f"  {branch.message}", highlight=False)

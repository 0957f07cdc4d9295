"""``ballbalancer steady``: the periodic steady states of a time-periodic case."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..case import CaseError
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
    step_bar,
    wide_console,
)
from ._values import parse_parameter_value

__all__ = ["steady"]


def steady(
    case: CaseArgument,
    starts: Annotated[
        int, typer.Option("--starts", help="Runs from a lattice of ball positions (0: none).")
    ] = 16,
    relax: Annotated[
        int, typer.Option("--relax", help="Forcing periods each run goes before shooting.")
    ] = 200,
    to: Annotated[
        str | None,
        typer.Option("--to", help="Continue every steady state in speed to this (rad/s or rpm)."),
    ] = None,
    points: Annotated[
        int | None,
        typer.Option(
            "--points", help="With --to: speeds per branch [default: 20].", show_default=False
        ),
    ] = None,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the Floquet multipliers' figure (PNG, SVG or PDF)."),
    ] = None,
    units: SpeedUnitsOption = None,
) -> None:
    """The periodic steady states of a time-periodic case (anisotropic bearings, transverse
    gravity) — the role of `equilibria` for them: shooting on the forcing period 2π/ω from
    the equilibria of the autonomous counterpart and from lattice runs, with Floquet
    multipliers and stability; with --to, each continued in speed."""
    from ..transient import MAX_STEADY_POINTS, check_steady, continue_steady, steady_states

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    check_outputs(case, ("--plot", plot, "figure"))
    try:
        check_steady(starts, relax)
    except ValueError as exc:
        message = str(exc).replace("steady starts × relax =", "--starts × --relax =")
        fail(
            message.replace("steady starts = ", "--starts ").replace("steady relax = ", "--relax ")
        )
    if points is not None and to is None:
        fail(f"--points {points}: goes with --to (the speeds of each branch)")
    points = 20 if points is None else points
    if not 2 <= points <= MAX_STEADY_POINTS:
        fail(f"--points {points}: must be a whole number from 2 to {MAX_STEADY_POINTS}")
    try:
        target = None if to is None else parse_parameter_value("operation.speed", to, "--to")
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    if target is not None and not target > 0:
        fail(f"--to {to!r}: must be a speed > 0")
    if target is not None and math.isclose(target, loaded.operation.speed, rel_tol=1e-12):
        fail(f"--to {to!r}: is the case's own speed; give the other end of the range")
    with step_bar("steady") as bar:
        task = bar.add_task("starting", total=None)
        try:
            with first_use(loaded, "cycles"):
                found = steady_states(
                    loaded,
                    starts=starts,
                    relax=relax,
                    progress=lambda line: bar.update(task, description=line),
                )
        except ValueError as exc:
            fail(str(exc))
        branches = []
        if target is not None:
            for k, state in enumerate(found.states, start=1):
                bar.update(task, description=f"continuing steady state {k} in speed")
                branches.append(continue_steady(loaded, state.state, to=target, points=points))
    if plot is not None:
        from ..plot import plot_floquet

        labels = [f"#{k} ({s.stability})" for k, s in enumerate(found.states, start=1)]
        plot_floquet([s.multipliers for s in found.states], labels=labels).savefig(plot)
    if as_json:
        data = found.to_dict()
        if target is not None:
            for entry, branch in zip(data["steady_states"], branches, strict=True):
                entry["branch"] = {
                    "speeds": branch.speeds.tolist(),
                    "max_whirl": branch.max_whirl.tolist(),
                    "stability": list(branch.stability),
                    "status": branch.status.name,
                    "message": branch.message,
                    "folds": list(branch.folds),
                }
        data["display_units"] = shown
        typer.echo(json.dumps(data, indent=1))
        return
    speed = show_speed(loaded.operation.speed, shown, 8)
    table = Table(title=f"Periodic steady states at {speed} ({model_words(loaded)})")
    for name in ("#", "stability", "largest |μ|", "max whirl [µm]", "mean whirl [µm]", "from"):
        table.add_column(escape(name))
    for k, state in enumerate(found.states, start=1):
        table.add_row(
            str(k),
            state.stability,
            f"{np.abs(state.multipliers).max():.6g}",
            f"{state.max_whirl * 1e6:.4g}",
            f"{state.mean_whirl * 1e6:.4g}",
            escape(state.source),
        )
    console = wide_console()
    console.print(table)
    for k, branch in enumerate(branches, start=1):
        stable = sum(label == "stable" for label in branch.stability)
        if not len(branch.speeds):
            console.print(f"#{k} in speed: {branch.message}", highlight=False)
            continue
        ends = (show_speed(float(v), shown, 6) for v in (branch.speeds[0], branch.speeds[-1]))
        span = " to ".join(ends)
        console.print(
            f"#{k} in speed, {span}: {len(branch.speeds)} steady states, stable at {stable} "
            f"of them ({branch.status.name})"
            + "".join(f"; turned back at a fold, {show_speed(v, shown, 8)}" for v in branch.folds)
        )
    console.print(f"status: {found.status.name} — {found.message}", highlight=False)

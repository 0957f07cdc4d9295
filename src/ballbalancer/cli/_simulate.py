"""``ballbalancer simulate``: a transient or run-up of the full equations of motion."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..case import CaseError
from ._common import (
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_output_file,
    fail,
    first_use,
    load_case_or_exit,
    model_words,
    per_plane,
    show_speed,
    speed_units,
    wide_console,
)
from ._estimate import announce, check_fits
from ._values import parse_initial, parse_ramp

if TYPE_CHECKING:
    from ..transient import Trajectory

__all__ = ["simulate", "trajectory_table"]


def trajectory_table(run: Trajectory, units: str = "rad/s") -> Table:
    """The run's end, its speeds in ``units``."""
    case = run.case
    table = Table(title=f"Transient ({model_words(case)}, {run.describe_drive(units)})")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    final = run.final_state
    n = case.n_balls
    rows = [
        ("status", f"{run.status.name}: {run.message}"),
        ("t_end reached [s]", f"{run.t_final:.6g}"),
        ("final speed", show_speed(float(run.omega[-1]), units, 6)),
        ("settle time [s]", "—" if math.isnan(run.settle_time) else f"{run.settle_time:.6g}"),
        ("final whirl radius [µm]", f"{math.hypot(final[0], final[1]) * 1e6:.4g}"),
        ("final z_c [m]", f"{final[2]:.3e}"),
        ("final γ1, γ2 [mrad]", f"{final[3] * 1e3:.4g}, {final[4] * 1e3:.4g}"),
        ("final β [deg]", per_plane(case, np.degrees(final[5 : 5 + n]) % 360, ".3f")),
        ("final max |rate|", f"{np.abs(final[5 + n :]).max():.2e}"),
        ("final drive torque [N m]", f"{run.drive_torque[-1]:.4g}"),
        (
            "method, steps (rejected), rhs evaluations",
            f"{run.method}, {run.n_steps} ({run.n_rejected}), {run.nfev}",
        ),
        ("wall time [s]", f"{run.wall_time:.3f}"),
    ]
    for name, value in rows:
        table.add_row(escape(name), escape(value))
    return table


def simulate(
    case: CaseArgument,
    t_end: Annotated[float, typer.Option("--t-end", help="Final time, s.")],
    overrides: SetOption = None,
    initial: Annotated[
        list[str] | None,
        typer.Option(
            "--initial",
            metavar="NAME=VALUE",
            help="Initial value, e.g. beta=0.52,1.31 or x_c='0.1 mm' (SI/rad unless "
            "a unit is given). Repeatable.",
        ),
    ] = None,
    ramp: Annotated[
        str | None,
        typer.Option(
            "--ramp",
            metavar="FROM:TO:DURATION",
            help="Linear speed ramp from t = 0, e.g. '500 rpm:3000 rpm:10'.",
        ),
    ] = None,
    rtol: Annotated[float, typer.Option("--rtol", help="Relative tolerance.")] = 1e-8,
    method: Annotated[str, typer.Option("--method", help="auto, dop853 or radau.")] = "auto",
    samples: Annotated[int, typer.Option("--samples", help="Output samples.")] = 1001,
    stop_on_settle: Annotated[bool, typer.Option("--stop-on-settle")] = False,
    until_settled: Annotated[
        float | None,
        typer.Option(
            "--until-settled",
            metavar="LIMIT",
            help="Go on past --t-end, in pieces of --t-end seconds at the final speed, until "
            "the run rests on an equilibrium that is not unstable, up to LIMIT s in all.",
        ),
    ] = None,
    lyapunov: Annotated[
        bool,
        typer.Option(
            "--lyapunov",
            help="A run that ends moving, not on a periodic orbit: classify it by its largest "
            "Lyapunov exponent (chaotic, quasi-periodic or still converging), from 1000 s more "
            "at the final speed.",
        ),
    ] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write the run as NetCDF.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    allow_long: Annotated[
        bool,
        typer.Option("--allow-long", help="Run even if it is estimated to take over an hour."),
    ] = False,
    units: SpeedUnitsOption = None,
) -> None:
    """Integrate the full nonlinear equations of motion (transient or run-up).  A run
    longer than 1 s of simulated time is first timed on a short probe: an estimate over
    10 s is shown, one over an hour is refused without --allow-long."""
    from ..analysis import has_contact
    from ..transient import IntegratorOptions, estimate_run, refine_outcome, simulate_until_settled
    from ..transient import simulate as run_simulation

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    check_output_file(out, "--out")
    try:
        values = parse_initial(initial or [])
        profile = parse_ramp(ramp) if ramp is not None else None
        options = IntegratorOptions(method=method, rtol=rtol, stop_on_settle=stop_on_settle)
        task = "drive" if loaded.motor else "simulate"
        if has_contact(loaded):
            task = "drive+contact" if loaded.motor else "contact"
        with first_use(loaded, task):
            span = t_end if until_settled is None else max(t_end, until_settled)
            if span > 1.0:
                cost = estimate_run(
                    loaded, span, initial=values, profile=profile, samples=samples, options=options
                )
                check_fits("--t-end", cost.wall_time, allow_long, memory=cost.memory)
                announce(f"simulate over {span:g} s", cost.wall_time)
            if until_settled is None:
                run = run_simulation(
                    loaded, t_end, initial=values, profile=profile, samples=samples, options=options
                )
            else:
                run = simulate_until_settled(
                    loaded,
                    t_end,
                    until_settled,
                    initial=values,
                    profile=profile,
                    samples=samples,
                    options=options,
                )
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    refined = ("periodic", "not_settled") if lyapunov else ("periodic",)
    if run.outcome is not None and run.outcome.kind in refined:  # Floquet multipliers, or λ₁
        run = dataclasses.replace(run, outcome=refine_outcome(run))
    if out is not None:
        try:
            run.save(out)
        except OSError as exc:
            fail(f"--out {out}: writing failed ({exc.strerror or exc})")
    if as_json:
        typer.echo(json.dumps({**run.to_dict(), "display_units": shown}, indent=1))
    else:
        wide_console().print(trajectory_table(run, shown))
        if out is not None:
            Console().print(f"wrote {out}")
    if not run.status.success:
        raise typer.Exit(code=1)

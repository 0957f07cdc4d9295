"""``ballbalancer simulate``: a transient or run-up of the full equations of motion."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from .._status import RESULTS
from ..case import Case, CaseError
from ._common import (
    EXIT_INTERRUPTED,
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_outputs,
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
    from ..transient import IntegratorOptions, SpeedProfile, Trajectory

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
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Finish the interrupted run in --out: give the command of that run again.",
        ),
    ] = False,
    units: SpeedUnitsOption = None,
) -> None:
    """Integrate the full nonlinear equations of motion (transient or run-up).  A run
    longer than 1 s of simulated time is first timed on a short probe: an estimate over
    10 s is shown, one over an hour is refused without --allow-long.  A run of a few
    seconds or more shows its progress; Ctrl-C stops it, keeping in --out what it reached,
    and --resume finishes it."""
    from ..analysis import has_contact
    from ..transient import (
        MAX_SAMPLES,
        MAX_T_END,
        IntegratorOptions,
        SpeedProfile,
        check_until_settled,
        read_run,
        refine_outcome,
        resume_run,
    )

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    check_outputs(case, ("--out", out, "NetCDF"))
    for option, value in (("--t-end", t_end), ("--until-settled", until_settled)):
        if value is not None and not (math.isfinite(value) and 0 < value <= MAX_T_END):
            fail(f"{option} {value!r}: must be a time > 0 and <= {MAX_T_END:g} s")
    if not 2 <= samples <= MAX_SAMPLES:
        fail(f"--samples {samples}: must be a whole number from 2 to {MAX_SAMPLES}")
    try:
        if until_settled is not None:
            check_until_settled(t_end, until_settled)  # before the estimate's probe
    except ValueError as exc:
        fail(f"--until-settled: {str(exc).replace('t_end =', '--t-end =')}")
    if resume and out is None:
        fail("--resume: give --out, the file of the interrupted run")
    if resume and out is not None and not out.is_file():
        fail(f"--resume: --out {out}: no such file (the interrupted run's --out)")
    if resume and until_settled is not None:
        fail("--resume: an --until-settled run is not resumed; run it again")
    try:
        values = parse_initial(initial or [])
        profile = parse_ramp(ramp) if ramp is not None else None
        options = IntegratorOptions(method=method, rtol=rtol, stop_on_settle=stop_on_settle)
        task = "drive" if loaded.motor else "simulate"
        if has_contact(loaded):
            task = "drive+contact" if loaded.motor else "contact"
        with first_use(loaded, task):
            if resume:
                assert out is not None
                speeds = profile or SpeedProfile.constant(loaded.operation.speed)
                partial = read_run(out, loaded, speeds, options)
                with run_bar(t_end, float(partial.times[-1])) as progress:
                    run = resume_run(partial, t_end, samples=samples, progress=progress)
            else:
                run = _run(
                    loaded, t_end, values, profile, samples, options, until_settled, allow_long
                )
    except (CaseError, ValueError) as exc:
        fail(
            str(exc)
            .replace("IntegratorOptions.rtol =", "--rtol")
            .replace("IntegratorOptions.method =", "--method")
        )
    except KeyboardInterrupt:  # outside the compiled integrator: nothing to keep
        Console(stderr=True).print("interrupted: nothing kept")
        raise typer.Exit(code=EXIT_INTERRUPTED) from None
    refined = ("periodic", "not_settled") if lyapunov else ("periodic",)
    if (
        run.status.success and run.outcome is not None and run.outcome.kind in refined
    ):  # Floquet multipliers, or λ₁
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
    if run.status is RESULTS.interrupted:
        hint = (
            f"the same command with --resume finishes it from t = {run.times[-1]:.6g} s"
            if out is not None
            else "nothing written: give --out to keep an interrupted run and resume it"
        )
        Console(stderr=True).print(f"interrupted at t = {run.t_final:.6g} s: {hint}")
        raise typer.Exit(code=EXIT_INTERRUPTED)
    if not run.status.success:
        raise typer.Exit(code=1)


def _run(
    case: Case,
    t_end: float,
    initial: dict[str, Any],
    profile: SpeedProfile | None,
    samples: int,
    options: IntegratorOptions,
    until_settled: float | None,
    allow_long: bool,
) -> Trajectory:
    """The run, after its estimate (refused over an hour unless ``allow_long``), with a
    progress bar where it takes a few seconds."""
    from ..transient import estimate_run, simulate, simulate_until_settled

    span = t_end if until_settled is None else max(t_end, until_settled)
    wall = 0.0
    if span > 1.0:
        cost = estimate_run(
            case, span, initial=initial, profile=profile, samples=samples, options=options
        )
        check_fits("--t-end", cost.wall_time, allow_long, memory=cost.memory)
        announce(f"simulate over {span:g} s", cost.wall_time)
        wall = cost.wall_time
    if until_settled is not None:  # pieces from t = 0 each: no one bar; Ctrl-C keeps nothing
        return simulate_until_settled(
            case,
            t_end,
            until_settled,
            initial=initial,
            profile=profile,
            samples=samples,
            options=options,
        )
    shown = run_bar(t_end) if wall >= _BAR_FROM else contextlib.nullcontext(_ignore)
    with shown as progress:
        return simulate(
            case,
            t_end,
            initial=initial,
            profile=profile,
            samples=samples,
            options=options,
            progress=progress,
        )


#: Estimated seconds from which a run shows a progress bar.
_BAR_FROM = 2.0


def _ignore(t: float) -> None:
    """No progress shown, but a Ctrl-C still keeps what was computed."""


@contextmanager
def run_bar(t_end: float, start: float = 0.0) -> Iterator[Callable[[float], None]]:
    """A progress bar on stderr in simulated time; yields the callback that moves it."""
    bar = Progress(
        TextColumn("simulate"),
        BarColumn(),
        TextColumn("t = {task.completed:.4g} of {task.total:.4g} s"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    )
    task = bar.add_task("run", total=t_end)
    bar.update(task, completed=start)
    with bar:
        yield lambda t: bar.update(task, completed=t)

"""``ballbalancer report`` and ``ballbalancer demo``: the self-contained HTML report, and
the reference case end to end."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..case import Case, CaseError
from ._common import (
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_output_folder,
    check_outputs,
    derived_table,
    fail,
    first_use,
    load_case_or_exit,
    parameter_table,
    speed_units,
    step_bar,
    wide_console,
)
from ._equilibria import equilibria_table
from ._values import parse_ramp, parse_speed_grid

if TYPE_CHECKING:
    from ..model import PaperCheck
    from ..report import ReportOptions

__all__ = ["demo", "report"]


def _paper_table(report: PaperCheck) -> Table:
    table = Table(title=f"The paper's equations, proved exactly (n = {report.n_balls})")
    table.add_column("check")
    table.add_column("statement")
    table.add_column("result")
    for c in report.checks:
        if c.passed:
            verdict = "[green]holds[/]" if c.expected else "[yellow]misprint confirmed[/]"
        else:
            verdict = "[red]FAILED[/]"
        table.add_row(escape(c.name), escape(c.statement), verdict)
    return table


def _write_report(case: Case, path: Path, options: ReportOptions | None = None) -> None:
    from ..report import REPORT_STEPS, build_report

    with step_bar("report") as bar:
        task = bar.add_task("starting", total=len(REPORT_STEPS))

        def advance(step: str) -> None:
            bar.update(task, description=step, completed=REPORT_STEPS.index(step))

        build_report(case, path, options=options, progress=advance)
        bar.update(task, description="done", completed=len(REPORT_STEPS))


def report(
    case: CaseArgument,
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write.")],
    start: Annotated[
        str | None, typer.Option("--from", help="Lowest speed of the curves (default 0.3 ω_c).")
    ] = None,
    stop: Annotated[
        str | None, typer.Option("--to", help="Highest speed of the curves (default 5 ω_c).")
    ] = None,
    ramp: Annotated[
        str | None,
        typer.Option("--ramp", help="The run-up, FROM:TO:DURATION (default 0.3 ω_c to ω, 10 s)."),
    ] = None,
    duration: Annotated[float, typer.Option("--duration", help="Length of the run-up, s.")] = 30.0,
    sections: Annotated[
        str | None,
        typer.Option("--sections", help="Some of the sections, comma-separated (default all)."),
    ] = None,
    exaggerate: Annotated[
        float, typer.Option("--exaggerate", help="The 3D view's factor on the whirl.")
    ] = 1.0,
    exaggerate_tilt: Annotated[
        float, typer.Option("--exaggerate-tilt", help="The 3D view's factor on the tilt.")
    ] = 1.0,
    units: SpeedUnitsOption = None,
    overrides: SetOption = None,
) -> None:
    """Write one self-contained HTML report (works offline): case, equations, errata,
    equilibria, response curve, bifurcation diagram, Campbell diagram, run-up and what it
    ends on, periodic orbits, P(balanced) and the 3D view."""
    from ..report import REPORT_SECTIONS, ReportOptions

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    check_outputs(case, ("--output", output, "HTML"))
    if (start is None) != (stop is None):
        fail("--from and --to go together (the speed range of the curves)")
    try:
        grid = None if start is None else parse_speed_grid(start, stop or "", 2)
        speeds = None if grid is None else (float(grid[0]), float(grid[1]))
        profile = None if ramp is None else parse_ramp(ramp)
        chosen = (
            REPORT_SECTIONS
            if sections is None
            else tuple(name.strip() for name in sections.split(",") if name.strip())
        )
        options = ReportOptions(
            speeds, profile, duration, chosen, exaggerate, exaggerate_tilt, shown
        )
    except (CaseError, ValueError) as exc:
        message = (
            str(exc)
            .replace("report sections", "--sections")
            .replace("report duration", "--duration")
        )
        message = message.replace("report tilt_exaggerate", "--exaggerate-tilt")
        fail(message.replace("report exaggerate", "--exaggerate"))
    _write_report(loaded, output, options)
    Console().print(f"wrote {output}")


def demo(
    out: Annotated[
        Path, typer.Option("--out", help="Directory for report.html, equations and equilibria.")
    ] = Path("ballbalancer-demo"),
) -> None:
    """Run the built-in reference case end to end: the paper checked, every equilibrium, the
    residual vibration with and without the balancer, and the HTML report."""
    from ..analysis import find_equilibria, whirl_without_balancer
    from ..case import reference_case
    from ..model import derive, model_to_json, model_to_latex, verify_paper

    check_output_folder(out, "--out")
    case = reference_case()
    console = Console()
    console.rule("ballbalancer demo: the reference case")
    console.print(parameter_table(case))
    console.print(derived_table(case))
    frame = case.layout.torsional_damping_frame
    start = time.perf_counter()
    model = derive(case.layout)
    newton = derive(case.layout, route="newton-euler")
    seconds = time.perf_counter() - start
    console.print(
        f"Derived both routes for n = {case.n_balls} in {seconds:.2f} s "
        f"(torsional damping frame: {frame}): coordinates "
        f"q = ({', '.join(model.symbols.names)}), M(q) {model.mass_matrix.shape[0]}x"
        f"{model.mass_matrix.shape[1]}, {len(model.equilibrium.equations)} equilibrium "
        f"equations; Newton-Euler and Euler-Lagrange give the same M and f "
        f"({newton.route} route checked in the tests at random states)."
    )
    report = verify_paper(case.n_balls)
    console.print(_paper_table(report))
    verdict = "all hold" if report.passed else "SOME FAILED"
    console.print(
        f"{len(report.checks)} exact identities, {verdict}, in {report.seconds:.2f} s. "
        "Errata: src/ballbalancer/data/errata.md."
    )
    with first_use(case, "equilibria"):
        found = find_equilibria(case)
    wide = wide_console()
    wide.print(equilibria_table(found))
    wide.print(f"status: {found.status.name} — {found.message}")
    for e in found.stable:
        without = whirl_without_balancer(case)
        console.print(
            f"stable state: whirl {e.whirl_radius * 1e6:.3g} µm with the balancer vs "
            f"{without * 1e6:.3g} µm without (rigid rotor, same supports): "
            f"{e.whirl_radius / without:.2e} of it; tilt {e.tilt * 1e3:.3g} mrad; balls at "
            + ", ".join(f"{math.degrees(b):.2f}°" for b in e.beta)
        )
    out.mkdir(parents=True, exist_ok=True)
    (out / "equilibria.json").write_text(json.dumps(found.to_dict(), indent=1))
    (out / "equations.json").write_text(json.dumps(model_to_json(model), indent=1))
    (out / "equations.tex").write_text(model_to_latex(model) + "\n")
    _write_report(case, out / "report.html")
    console.print(f"wrote report.html, equations.json, equations.tex and equilibria.json to {out}")
    if not report.passed:
        raise typer.Exit(code=1)

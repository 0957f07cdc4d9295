"""Command-line interface: ``ballbalancer COMMAND CASE [OPTIONS]``.

Each command is a thin wrapper: it loads the case with :func:`_load_case_or_exit` (which turns
every :class:`~ballbalancer.CaseError` into ``error: ...`` on stderr and exit code 2), calls the
library, and renders the result. To add a command, define a function decorated with
``@app.command()`` that takes ``case: CaseArgument`` and ``overrides: SetOption``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from . import __version__
from ._case import Case
from ._cli_options import EXIT_INVALID, CaseArgument, SetOption
from ._cli_options import fail as _fail
from ._cli_values import parse_initial, parse_parameter_value, parse_ramp
from ._errors import CaseError
from ._sections import FRAMES, SECTIONS
from ._units import DIMENSIONS

if TYPE_CHECKING:  # the commands import what they use: a cold start pays only for that
    from .analysis import BranchSet, EquilibriumSet
    from .model import PaperCheck, SymbolicModel
    from .simulate import Trajectory

__all__ = ["EXIT_INVALID", "app", "main"]

app = typer.Typer(
    name="ballbalancer",
    help="Dynamics of rotors with skew-mounted automatic ball balancers.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_show_locals=False,
)


def _show_version(value: bool) -> None:
    if value:
        typer.echo(f"ballbalancer {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_show_version, is_eager=True, help="Show the version and exit."
        ),
    ] = False,
) -> None:
    """Dynamics of rotors with skew-mounted automatic ball balancers."""
    # A callback makes typer keep "check" as a subcommand even while it is the only command.


def main() -> None:
    """Run the command-line interface (the ``ballbalancer`` console script)."""
    app(prog_name="ballbalancer")


# --- shared helpers ----------------------------------------------------------------------


def _wide_console() -> Console:
    # Piped output has no terminal width: rich would fold wide tables at 80 columns.
    console = Console()
    return console if console.is_terminal else Console(width=150)


def _parse_set_options(items: Sequence[str]) -> dict[str, str]:
    """Turn ``["section.key=value", ...]`` into ``{"section.key": "value"}`` (later wins)."""
    overrides: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            _fail(f"--set {item!r}: expected SECTION.KEY=VALUE, e.g. --set balancer.tilt='2 deg'")
        overrides[key.strip()] = value.strip()
    return overrides


def _load_case_or_exit(
    path: Path | str, overrides: Sequence[str] | Mapping[str, str] | None = None
) -> Case:
    """Load and validate a case, or report the problem and exit with code 2.

    Parameters
    ----------
    path : Path or str
        TOML case file.
    overrides : sequence of str or mapping, optional
        ``--set`` values as given (``"section.key=value"``) or an already parsed mapping.

    Returns
    -------
    Case
        The validated case with the overrides applied.

    Raises
    ------
    typer.Exit
        With code 2 after printing ``error: <message>`` to stderr, if the file cannot be
        read or the case is invalid.
    """
    if overrides is None:
        parsed: Mapping[str, str] = {}
    elif isinstance(overrides, Mapping):
        parsed = overrides
    else:
        parsed = _parse_set_options(overrides)
    try:
        case = Case.from_toml(path)
        return case.with_overrides(parsed) if parsed else case
    except CaseError as exc:
        _fail(str(exc))
    except FileNotFoundError:
        _fail(f"case file not found: {path}")
    except OSError as exc:
        _fail(f"cannot read case file {path}: {exc.strerror or exc}")


def _format(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


def _parameter_table(case: Case) -> Table:
    table = Table(title="Case parameters (SI)")
    table.add_column("section")
    table.add_column("key")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for name, cls in SECTIONS.items():
        section = getattr(case, name)
        for f in fields(cls):
            dimension = f.metadata.get("dimension")
            unit = DIMENSIONS[dimension].label if dimension else ""
            table.add_row(name, f.name, _format(getattr(section, f.name)), unit)
    return table


def _derived_table(case: Case) -> Table:
    omega_c = case.critical_speed
    table = Table(title="Derived")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    table.add_row("total mass M = m + n m_b", _format(case.total_mass), "kg")
    table.add_row("critical speed sqrt(k/M)", _format(omega_c), "rad/s")
    table.add_row("critical speed sqrt(k/M)", _format(omega_c * 60.0 / (2.0 * math.pi)), "rpm")
    table.add_row("speed ratio omega / sqrt(k/M)", _format(case.operation.speed / omega_c), "")
    return table


# --- commands ----------------------------------------------------------------------------


@app.command()
def check(case: CaseArgument, overrides: SetOption = None) -> None:
    """Validate a case file and print its parameters in SI units."""
    loaded = _load_case_or_exit(case, overrides)
    console = Console()
    console.print(_parameter_table(loaded))
    console.print(_derived_table(loaded))


RouteOption = Annotated[
    str, typer.Option("--route", help="lagrange (Appendix 13a-f) or newton-euler (Eqs. 8-27).")
]
FrameOption = Annotated[
    str,
    typer.Option(
        "--frame",
        help="Torsional damping frame: rotating (paper, c_T on the tilt rates) or stationary.",
    ),
]


def _derive_or_exit(n_balls: int, route: str, frame: str) -> SymbolicModel:
    from .model import derive
    from .model._export import ROUTES

    if n_balls < 1:
        _fail(f"--balls {n_balls}: must be a whole number >= 1")
    if route not in ROUTES:
        _fail(f"--route {route!r}: must be one of {', '.join(ROUTES)}")
    if frame not in FRAMES:
        _fail(f"--frame {frame!r}: must be one of {', '.join(FRAMES)}")
    return derive(n_balls, route=route, torsional_damping_frame=frame)  # type: ignore[arg-type]


@app.command("derive")
def derive_command(
    balls: Annotated[int, typer.Option("--balls", help="Number of balls n >= 1.")] = 2,
    route: RouteOption = "lagrange",
    output_format: Annotated[
        str, typer.Option("--format", help="text, latex or json (a stable contract).")
    ] = "text",
    frame: FrameOption = "rotating",
    equations_of_motion: Annotated[
        bool, typer.Option("--equations-of-motion", help="text: also print M(q) and f(q, q').")
    ] = False,
) -> None:
    """Derive the 5+n equilibrium equations and the equations of motion M(q) q'' = f."""
    from .model import model_to_json, model_to_latex, model_to_text

    if output_format not in ("text", "latex", "json"):
        _fail(f"--format {output_format!r}: must be one of text, latex, json")
    model = _derive_or_exit(balls, route, frame)
    if output_format == "json":
        typer.echo(json.dumps(model_to_json(model), indent=1))
    elif output_format == "latex":
        typer.echo(model_to_latex(model))
    else:
        typer.echo(model_to_text(model, equations_of_motion=equations_of_motion))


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


def _write_report(case: Case, path: Path) -> None:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from .report import REPORT_STEPS, build_report

    with Progress(TextColumn("report: {task.description}"), BarColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True)) as bar:  # fmt: skip
        task = bar.add_task("starting", total=len(REPORT_STEPS))

        def advance(step: str) -> None:
            bar.update(task, description=step, completed=REPORT_STEPS.index(step))

        build_report(case, path, progress=advance)
        bar.update(task, description="done", completed=len(REPORT_STEPS))


@app.command()
def report(
    case: CaseArgument,
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write.")],
    overrides: SetOption = None,
) -> None:
    """Write one self-contained HTML report (works offline): case, equations, errata,
    equilibria, response curve, bifurcation diagram, run-up, 3D view."""
    loaded = _load_case_or_exit(case, overrides)
    _write_report(loaded, output)
    Console().print(f"wrote {output}")


@app.command()
def demo(
    out: Annotated[
        Path, typer.Option("--out", help="Directory for report.html, equations and equilibria.")
    ] = Path("ballbalancer-demo"),
) -> None:
    """Run the built-in reference case end to end: the paper checked, every equilibrium, the
    residual vibration with and without the balancer, and the HTML report."""
    from .analysis import find_equilibria, whirl_without_balancer
    from .examples import reference_case
    from .model import derive, model_to_json, model_to_latex, verify_paper

    case = reference_case()
    console = Console()
    console.rule("ballbalancer demo: the reference case")
    console.print(_parameter_table(case))
    console.print(_derived_table(case))
    frame = case.support.torsional_damping_frame
    start = time.perf_counter()
    model = derive(case.n_balls, torsional_damping_frame=frame)
    newton = derive(case.n_balls, route="newton-euler", torsional_damping_frame=frame)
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
    found = find_equilibria(case)
    wide = _wide_console()
    wide.print(_equilibria_table(found))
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


def _equilibria_table(found: EquilibriumSet) -> Table:
    case = found.case
    table = Table(
        title=f"Equilibria (n = {case.n_balls}, ω = {case.operation.speed:.6g} rad/s = "
        f"{case.operation.speed / case.critical_speed:.3g} ω_c, torsional damping frame: "
        f"{case.support.torsional_damping_frame})"
    )
    for name, justify in [
        ("#", "right"), ("stability", "left"), ("max Re λ [1/s]", "right"),
        ("whirl [µm]", "right"), ("tilt [mrad]", "right"), ("β [deg]", "left"),
        ("max |d_i| [m]", "right"), ("residual", "right"), ("flags", "left"),
        ("starts", "right"),
    ]:  # fmt: skip
        table.add_column(escape(name), justify=justify)  # type: ignore[arg-type]
    colours = {"stable": "green", "unstable": "red", "marginal": "yellow"}
    for k, e in enumerate(found.equilibria, 1):
        flags = [f for f, on in (("balanced", e.balanced), ("degenerate", e.degenerate)) if on]
        if e.family_size > 1:
            flags.append(f"continuum ({e.family_size} points)")
        label = e.stability.label
        table.add_row(
            str(k),
            f"[{colours[label]}]{label}[/]",
            f"{e.stability.max_real:.4g}",
            f"{e.whirl_radius * 1e6:.4g}",
            f"{e.tilt * 1e3:.4g}",
            ", ".join(f"{math.degrees(b):.2f}" for b in e.beta),
            f"{max(abs(float(d)) for d in e.d):.1e}",
            f"{e.residual:.1e}",
            ", ".join(flags),
            str(e.basin_starts),
        )
    return table


@app.command()
def equilibria(
    case: CaseArgument,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
) -> None:
    """Find every equilibrium of a case and its stability."""
    from .analysis import find_equilibria

    loaded = _load_case_or_exit(case, overrides)
    found = find_equilibria(loaded)
    if as_json:
        typer.echo(json.dumps(found.to_dict(), indent=1))
    else:
        console = _wide_console()
        console.print(_equilibria_table(found))
        console.print(
            f"status: {found.status.name} — {found.message} ({found.wall_time * 1e3:.1f} ms)"
        )
        if found.drivers == "interpreted":
            console.print(
                "first run: the solver ran as plain Python while it compiles in the "
                "background (same results); later runs use the compiled solver"
            )
    if not found.status.success:
        raise typer.Exit(code=1)


def _trajectory_table(run: Trajectory) -> Table:
    case = run.case
    table = Table(
        title=f"Transient (n = {case.n_balls}, {run.profile.describe()}, torsional damping "
        f"frame: {case.support.torsional_damping_frame})"
    )
    table.add_column("quantity")
    table.add_column("value", justify="right")
    final = run.final_state
    n = case.n_balls
    rows = [
        ("status", f"{run.status.name}: {run.message}"),
        ("t_end reached [s]", f"{run.t_final:.6g}"),
        ("settle time [s]", "—" if math.isnan(run.settle_time) else f"{run.settle_time:.6g}"),
        ("final whirl radius [µm]", f"{math.hypot(final[0], final[1]) * 1e6:.4g}"),
        ("final z_c [m]", f"{final[2]:.3e}"),
        ("final γ1, γ2 [mrad]", f"{final[3] * 1e3:.4g}, {final[4] * 1e3:.4g}"),
        ("final β [deg]", ", ".join(f"{math.degrees(b) % 360:.3f}" for b in final[5 : 5 + n])),
        ("final max |rate|", f"{np.abs(final[5 + n:]).max():.2e}"),
        ("final drive torque [N m]", f"{run.drive_torque[-1]:.4g}"),
        ("method, steps (rejected), rhs evaluations",
         f"{run.method}, {run.n_steps} ({run.n_rejected}), {run.nfev}"),
        ("wall time [s]", f"{run.wall_time:.3f}"),
    ]  # fmt: skip
    for name, value in rows:
        table.add_row(escape(name), escape(value))
    return table


@app.command()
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
    out: Annotated[Path | None, typer.Option("--out", help="Write the run as NetCDF.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
) -> None:
    """Integrate the full nonlinear equations of motion (transient or run-up)."""
    from .simulate import IntegratorOptions
    from .simulate import simulate as run_simulation

    loaded = _load_case_or_exit(case, overrides)
    try:
        values = parse_initial(initial or [])
        profile = parse_ramp(ramp) if ramp else None
        options = IntegratorOptions(method=method, rtol=rtol, stop_on_settle=stop_on_settle)
        run = run_simulation(loaded, t_end, initial=values, profile=profile, samples=samples,
                             options=options)  # fmt: skip
    except (CaseError, ValueError) as exc:
        _fail(str(exc))
    if out is not None:
        run.save(out)
    if as_json:
        typer.echo(json.dumps(run.to_dict(), indent=1))
    else:
        _wide_console().print(_trajectory_table(run))
        if out is not None:
            Console().print(f"wrote {out}")
    if not run.status.success:
        raise typer.Exit(code=1)


def _branches_table(found: BranchSet) -> Table:
    table = Table(
        title=f"Branches over {found.parameter} ∈ [{found.start:.6g}, {found.stop:.6g}] "
        f"(torsional damping frame: {found.case.support.torsional_damping_frame})"
    )
    for name in ("branch", "points", "param range", "stable points", "least whirl [µm]", "ends"):
        table.add_column(escape(name))
    for k, b in enumerate(found.branches):
        table.add_row(str(k), str(len(b)), f"{b.parameter.min():.6g} … {b.parameter.max():.6g}",
                      str(sum(s == "stable" for s in b.stability)),
                      f"{b.whirl_radius.min() * 1e6:.4g}", ", ".join(b.end_reasons))  # fmt: skip
    return table


@app.command("continue")
def continue_command(
    case: CaseArgument,
    param: Annotated[str, typer.Option("--param", help="Case parameter, e.g. operation.speed.")],
    start: Annotated[str, typer.Option("--from", help="Start value (SI or with units).")],
    stop: Annotated[str, typer.Option("--to", help="End value (SI or with units).")],
    overrides: SetOption = None,
    points: Annotated[int, typer.Option("--points", help="Points per branch, about.")] = 400,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write branches as NetCDF.")] = None,
) -> None:
    """Follow every branch of equilibria in one parameter; folds, Hopf and branch points."""
    from .analysis import ContinuationOptions, continuation

    loaded = _load_case_or_exit(case, overrides)
    try:
        low = parse_parameter_value(param, start)
        high = parse_parameter_value(param, stop)
        found = continuation(loaded, param, low, high, options=ContinuationOptions(points=points))
    except (CaseError, ValueError) as exc:
        _fail(str(exc))
    if out is not None:
        found.to_xarray().to_netcdf(out, engine="scipy")
    if as_json:
        typer.echo(json.dumps(found.to_dict()))
    else:
        console = _wide_console()
        console.print(_branches_table(found))
        for b in found.bifurcations:
            console.print(
                f"{b.type:>12} at {found.parameter} = {b.parameter:.10g} (branch {b.branch})"
            )
        console.print(f"status: {found.status.name} — {found.message} ({found.wall_time:.2f} s)")
    if not found.status.success:
        raise typer.Exit(code=1)


# The sweep and compile commands live in their own modules (sweep pulls in Dask and Zarr).
from ._cli_compile import register as _register_compile  # noqa: E402
from ._cli_sweep import register as _register_sweep  # noqa: E402

_register_sweep(app)
_register_compile(app)

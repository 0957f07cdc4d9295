"""``ballbalancer campbell``: natural frequencies against speed, in the fixed frame."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..case import CaseError
from ._common import (
    SPEED_UNITS,
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_outputs,
    fail,
    first_use,
    load_case_or_exit,
    show_speed,
    speed_units,
    wide_console,
)
from ._modes import WHIRL_NAMES, draw_modes, mode_rows, modes_at, print_modes
from ._values import parse_parameter_value, parse_speed_grid

if TYPE_CHECKING:
    from ..analysis import CampbellDiagram

__all__ = ["campbell_command", "campbell_contract"]

_STATES = ("rotor", "balanced", "both")


def campbell_command(
    case: CaseArgument,
    start: Annotated[str, typer.Option("--from", help="Lowest speed (SI or with units).")],
    stop: Annotated[str, typer.Option("--to", help="Highest speed (SI or with units).")],
    points: Annotated[int, typer.Option("--points", help="Speeds in the range.")] = 60,
    state: Annotated[
        str, typer.Option("--state", help="About the rotor alone, the balanced state, or both.")
    ] = "both",
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON (SI).")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Write NetCDF (one group a state).")
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the diagram and its damping ratios (PNG, SVG or PDF)."),
    ] = None,
    units: SpeedUnitsOption = None,
    modes: Annotated[
        str | None,
        typer.Option(
            "--modes", metavar="SPEED", help="Also the mode shapes at SPEED (SI or with units)."
        ),
    ] = None,
    modes_plot: Annotated[
        Path | None,
        typer.Option("--modes-plot", help="With --modes: draw the mode shapes (PNG, SVG or PDF)."),
    ] = None,
) -> None:
    """Campbell diagram: the natural frequencies (fixed frame) and damping ratios of the
    linearised rotor against speed, forward and backward whirl, cylindrical, conical and
    ball modes, with the 1X critical speeds; with --modes, the mode shapes at one speed."""
    from ..analysis import campbell

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    if state not in _STATES:
        fail(f"--state {state!r}: must be one of {', '.join(_STATES)}")
    if not 2 <= points <= 10_000:
        fail(f"--points {points}: must be a whole number from 2 to 10000")
    if modes_plot is not None and modes is None:
        fail("--modes-plot draws the modes of --modes: give --modes SPEED")
    check_outputs(
        case,
        ("--out", out, "NetCDF"),
        ("--plot", plot, "figure"),
        ("--modes-plot", modes_plot, "figure"),
    )
    try:
        at = None if modes is None else parse_parameter_value("operation.speed", modes, "--modes")
        speeds = parse_speed_grid(start, stop, points)
        with first_use(loaded, "equilibria"):
            diagrams = [
                campbell(loaded, speeds, kind)
                for kind in (("rotor", "balanced") if state == "both" else (state,))
            ]
            shapes = [] if at is None else modes_at(loaded, at, [d.state for d in diagrams])
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    if modes_plot is not None:
        draw_modes(shapes, modes_plot)
    if out is not None:
        import xarray as xr

        joined = xr.concat(
            [d.to_xarray().expand_dims(state=[d.state]) for d in diagrams],
            dim="state",
            join="outer",
            combine_attrs="drop_conflicts",
        )
        try:
            joined.to_netcdf(out, engine="scipy")
        except (OSError, ValueError) as exc:
            fail(f"--out {out}: writing failed ({exc})")
    if plot is not None:
        from matplotlib.figure import Figure

        from ..plot import plot_damping_ratios

        figure = Figure(figsize=(6.4 * len(diagrams), 7.6), layout="constrained")
        for k, diagram in enumerate(diagrams):
            scale = 1 / SPEED_UNITS[shown]
            diagram.plot(figure.add_subplot(2, len(diagrams), k + 1), scale, shown)
            below = figure.add_subplot(2, len(diagrams), len(diagrams) + k + 1)
            plot_damping_ratios(diagram, below, scale, shown)
        figure.savefig(plot)
    if as_json:
        contract = campbell_contract(diagrams, shown)
        if at is not None:
            contract["modes"] = {m.state: mode_rows(m) for m in shapes}
        typer.echo(json.dumps(contract))
        return
    console = wide_console()
    for diagram in diagrams:
        _print(console, diagram, shown)
    print_modes(shapes, shown)


def _modes_per_speed(diagram: CampbellDiagram) -> dict[str, Any] | None:
    """The contract's block of one diagram: per speed, its frequencies (rad/s, fixed frame)
    in increasing order with their damping ratios, whirl (forward, backward, or axial),
    kind and ball share alongside; a speed without the state has null; a diagram with no
    speed of it is null."""
    from ..analysis import KINDS

    block: dict[str, list[Any]] = {
        k: [] for k in ("frequencies", "damping_ratios", "whirl", "kinds", "ball_shares")
    }
    found = False
    for i in range(len(diagram.speeds)):
        finite = np.isfinite(diagram.frequency[i])
        if not finite.any():
            for values in block.values():
                values.append(None)
            continue
        found = True
        order = np.flatnonzero(finite)[np.argsort(diagram.frequency[i][finite], kind="stable")]
        block["frequencies"].append([float(diagram.frequency[i, j]) for j in order])
        block["damping_ratios"].append([float(diagram.damping[i, j]) for j in order])
        block["whirl"].append([WHIRL_NAMES[int(np.sign(diagram.whirl[i, j]))] for j in order])
        block["kinds"].append([KINDS[int(diagram.kind[i, j])] for j in order])
        block["ball_shares"].append([float(diagram.ball_share[i, j]) for j in order])
    if not found:
        return None
    return {**block, "status": diagram.status.name, "message": diagram.message}


def campbell_contract(diagrams: list[CampbellDiagram], shown: str) -> dict[str, Any]:
    """The JSON of ``ballbalancer campbell`` (SI: rad/s; the display unit named)."""
    by_state = {d.state: d for d in diagrams}
    rotor, balanced = by_state.get("rotor"), by_state.get("balanced")
    critical = [
        {"speed": speed, "mode": kind, "whirl": sense, "state": d.state}
        for d in diagrams
        for speed, kind, sense in d.critical_speeds
    ]
    return {
        "speeds": [float(v) for v in diagrams[0].speeds],
        "rotor_alone": None if rotor is None else _modes_per_speed(rotor),
        "balanced": None if balanced is None else _modes_per_speed(balanced),
        "critical_speeds": critical,
        "display_units": shown,
    }


def _print(console, diagram, shown: str) -> None:
    """The frequencies at a few speeds, and the critical speeds."""
    from ..analysis import KINDS

    title = "rotor alone" if diagram.state == "rotor" else "balanced state"
    table = Table(
        title=escape(f"Campbell diagram, {title}: natural frequencies [{shown}], fixed frame")
    )
    table.add_column(escape(f"speed [{shown}]"))
    table.add_column("modes (F forward, B backward, A axial; ζ damping ratio)")
    rows = np.unique(np.linspace(0, len(diagram.speeds) - 1, 8).round().astype(int))
    for i in rows:
        cells = []
        for f, w, z, k in zip(
            diagram.frequency[i], diagram.whirl[i], diagram.damping[i], diagram.kind[i], strict=True
        ):
            if not np.isfinite(f):
                continue
            sense = "A" if w == 0 else ("F" if w > 0 else "B")
            cells.append(f"{f * SPEED_UNITS[shown]:.4g} {sense} {KINDS[int(k)]} ζ={z:.3g}")
        table.add_row(show_speed(diagram.speeds[i], shown, 6), "; ".join(cells))
    console.print(table)
    for value, kind, sense in diagram.critical_speeds:
        console.print(
            f"critical speed ({kind}, {sense} whirl meets 1X): {show_speed(value, shown, 6)}"
        )
    if not diagram.critical_speeds:
        console.print("no cylindrical or conical rotor mode meets 1X in this range")
    console.print(f"status: {diagram.status.name} — {diagram.message}", highlight=False)

"""``ballbalancer equilibria``: every steady state of a case and its stability."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Annotated

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ._common import (
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    first_use,
    load_case_or_exit,
    model_words,
    per_plane,
    show_speed,
    speed_units,
    wide_console,
)

if TYPE_CHECKING:
    from ..analysis import EquilibriumSet

__all__ = ["equilibria", "equilibria_table"]

_COLUMNS = (
    ("#", "right"),
    ("stability", "left"),
    ("max Re λ [1/s]", "right"),
    ("whirl [µm]", "right"),
    ("tilt [mrad]", "right"),
    ("β [deg]", "left"),
    ("max |d_i| [m]", "right"),
    ("residual", "right"),
    ("flags", "left"),
    ("starts", "right"),
)
_COLOURS = {"stable": "green", "unstable": "red", "marginal": "yellow"}


def equilibria_table(found: EquilibriumSet, units: str = "rad/s") -> Table:
    """One row per equilibrium: stability, whirl, tilt, ball angles, d_i, residual, flags;
    the speed in the title in ``units``."""
    case = found.case
    table = Table(
        title=f"Equilibria ({model_words(case)}, ω = {show_speed(case.operation.speed, units, 6)}"
        f" = {case.operation.speed / case.critical_speed:.3g} ω_c)"
    )
    for name, justify in _COLUMNS:
        table.add_column(escape(name), justify=justify)  # type: ignore[arg-type]
    for k, e in enumerate(found.equilibria, 1):
        flags = [f for f, on in (("balanced", e.balanced), ("degenerate", e.degenerate)) if on]
        if e.family_size > 1:
            flags.append(f"continuum ({e.family_size} points)")
        label = e.stability.label
        table.add_row(
            str(k),
            f"[{_COLOURS[label]}]{label}[/]",
            f"{e.stability.max_real:.4g}",
            f"{e.whirl_radius * 1e6:.4g}",
            f"{e.tilt * 1e3:.4g}",
            per_plane(case, np.degrees(e.beta), ".2f"),
            f"{max((abs(float(d)) for d in e.d), default=0.0):.1e}",
            f"{e.residual:.1e}",
            ", ".join(flags),
            str(e.basin_starts),
        )
    return table


def equilibria(
    case: CaseArgument,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON contract.")] = False,
    units: SpeedUnitsOption = None,
) -> None:
    """Find every equilibrium of a case and its stability."""
    from ..analysis import MARGINAL_TOLERANCE, find_equilibria

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    with first_use(loaded, "equilibria"):
        found = find_equilibria(loaded)
    if as_json:
        typer.echo(json.dumps(found.to_dict(), indent=1))
    else:
        console = wide_console()
        console.print(equilibria_table(found, shown))
        for k, e in enumerate(found.equilibria, start=1):
            if e.stability.label == "marginal" and e.stability.max_real > 0:
                console.print(
                    f"#{k} marginal: max Re λ = {e.stability.max_real:.4g} 1/s is within the "
                    f"eigen-solve's resolution, ±{e.stability.tolerance:.3g} 1/s "
                    f"({MARGINAL_TOLERANCE:g} of its largest |λ|, "
                    f"{np.abs(e.stability.eigenvalues).max():.3g} 1/s): the case's scales are "
                    "too far apart to tell its stability",
                    highlight=False,
                    soft_wrap=True,
                )
        console.print(
            f"status: {found.status.name} — {found.message} ({found.wall_time * 1e3:.1f} ms)"
        )
    if not found.status.success:
        raise typer.Exit(code=1)

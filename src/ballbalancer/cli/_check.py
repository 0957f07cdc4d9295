"""``ballbalancer check``: validate a case and print it in SI units, with its critical
speeds."""

from __future__ import annotations

import math

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..case import Case
from ._common import (
    CaseArgument,
    SetOption,
    derived_table,
    format_value,
    frame_note,
    load_case_or_exit,
    parameter_table,
)

__all__ = ["check", "critical_speed_table"]

_SCAN_POINTS = 200  # speeds of the rotor alone's Campbell diagram searched for 1X crossings
_REFINE_POINTS = 11  # speeds of the finer diagram across each crossing's interval
_REACH = 4.0  # the scan reaches this many times the highest rotor frequency at rest


def check(case: CaseArgument, overrides: SetOption = None) -> None:
    """Validate a case file and print its parameters in SI units, the derived quantities
    and the rotor's critical speeds."""
    loaded = load_case_or_exit(case, overrides)
    console = Console()
    console.print(parameter_table(loaded))
    console.print(derived_table(loaded))
    console.print(critical_speed_table(loaded))
    console.print(frame_note(loaded), highlight=False)


def critical_speed_table(case: Case) -> Table:
    """Every 1X crossing of the Campbell diagram of the rotor alone (:func:`campbell`, state
    ``"rotor"``: the rotor's own mass m and inertias J_p, J_T, without the balls, on the
    case's supports, gyroscopic and damped), from rest to the larger of 4× its highest
    frequency at rest and 2× the operating speed; a time-periodic layout has no such
    diagram and is said so, and a diagram that cannot be computed says why."""

    title = "Critical speeds: 1X crossings of the rotor alone (mass m, inertias J_p, J_T; no balls)"
    table = Table(title=title)
    for name in ("mode", "whirl", "rad/s", "rpm"):
        table.add_column(name, justify="right" if name in ("rad/s", "rpm") else "left")
    if case.layout.periodic:
        table.add_row("none", "time-periodic layout: no constant-coefficient modes", "", "")
        return table
    try:
        found, top = _critical_speeds(case)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        table.add_row("not computed", escape(str(exc)), "", "")
        return table
    rpm = 60.0 / (2.0 * math.pi)
    for speed, kind, sense in found:
        table.add_row(kind, sense, format_value(speed), format_value(speed * rpm))
    table.caption = f"searched from rest to {top:.6g} rad/s ({top * rpm:.6g} rpm)"
    if not found:
        table.add_row("none", "", "", "")
    return table


def _critical_speeds(case: Case) -> tuple[list[tuple[float, str, str]], float]:
    """The crossings of a coarse scan, each placed again on a finer diagram across its
    interval (the crossing of the same kind and whirl nearest the coarse one), and the
    scan's top speed."""
    from ..analysis import campbell

    rest = campbell(case, [1e-6]).frequency[0]
    top = max(_REACH * float(np.nanmax(rest)), 2.0 * case.operation.speed)
    if not math.isfinite(top):
        raise ArithmeticError(f"the rotor's frequencies at rest are not finite ({top})")
    grid = np.linspace(1e-6, top, _SCAN_POINTS)
    found = []
    for speed, kind, sense in campbell(case, grid).critical_speeds:
        k = int(np.clip(np.searchsorted(grid, speed), 1, len(grid) - 1))
        fine = campbell(case, np.linspace(grid[k - 1], grid[k], _REFINE_POINTS)).critical_speeds
        same = [s for s, kf, sf in fine if (kf, sf) == (kind, sense)]
        found.append((min(same, key=lambda s: abs(s - speed)) if same else speed, kind, sense))
    return found, top

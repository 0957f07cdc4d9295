"""``ballbalancer check``: validate a case and print it in SI units, with its critical
speeds."""

from __future__ import annotations

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..case import SPEED_UNITS, Case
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
    """Every 1X crossing of the rotor alone
    (:func:`~ballbalancer.analysis.rotor_critical_speeds`); a time-periodic layout has none
    and is said so, and a diagram that cannot be computed says why."""
    from ..analysis import rotor_critical_speeds

    title = "Critical speeds: 1X crossings of the rotor alone (mass m, inertias J_p, J_T; no balls)"
    table = Table(title=title)
    for name in ("mode", "whirl", "rad/s", "rpm"):
        table.add_column(name, justify="right" if name in ("rad/s", "rpm") else "left")
    if case.layout.periodic:
        table.add_row("none", "time-periodic layout: no constant-coefficient modes", "", "")
        return table
    try:
        found = rotor_critical_speeds(case)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        table.add_row("not computed", escape(str(exc)), "", "")
        return table
    rpm, top = SPEED_UNITS["rpm"], found.searched_to
    for speed, kind, sense in found.crossings:
        table.add_row(kind, sense, format_value(speed), format_value(speed * rpm))
    table.caption = f"searched from rest to {top:.6g} rad/s ({top * rpm:.6g} rpm)"
    if not found.crossings:
        table.add_row("none", "", "", "")
    return table

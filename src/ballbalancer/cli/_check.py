"""``ballbalancer check``: validate a case and print it in SI units."""

from __future__ import annotations

from rich.console import Console

from ._common import (
    CaseArgument,
    SetOption,
    derived_table,
    frame_note,
    load_case_or_exit,
    parameter_table,
)

__all__ = ["check"]


def check(case: CaseArgument, overrides: SetOption = None) -> None:
    """Validate a case file and print its parameters in SI units."""
    loaded = load_case_or_exit(case, overrides)
    console = Console()
    console.print(parameter_table(loaded))
    console.print(derived_table(loaded))
    console.print(frame_note(loaded), highlight=False)

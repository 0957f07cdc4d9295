"""Command-line argument and option types shared by the CLI modules."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

__all__ = ["CaseArgument", "SetOption"]

CaseArgument = Annotated[
    Path, typer.Argument(metavar="CASE", help="TOML case file.", show_default=False)
]
SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="SECTION.KEY=VALUE",
        help="Override a case parameter, e.g. --set balancer.tilt='2 deg'. Repeatable.",
        show_default=False,
    ),
]

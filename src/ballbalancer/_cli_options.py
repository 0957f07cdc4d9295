"""Command-line argument and option types shared by the CLI modules."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer

__all__ = ["EXIT_INVALID", "CaseArgument", "SetOption", "fail", "register_command"]

#: Exit code for an invalid or unreadable case (the same code click uses for usage errors).
EXIT_INVALID = 2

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


def register_command(app: typer.Typer, name: str, command: Callable[..., Any]) -> None:
    """Add ``command`` to ``app`` as ``name`` unless it is there already (commands kept in
    their own modules, so that they import what they need only when run)."""
    for info in app.registered_commands:
        if info.callback is command or info.name == name:
            return
    app.command(name)(command)


def fail(message: str) -> NoReturn:
    """Print ``error: message`` on stderr and exit with :data:`EXIT_INVALID`."""
    # Plain echo rather than rich: messages must not be re-wrapped or styled on stderr.
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=EXIT_INVALID)

"""The typer application: ``ballbalancer COMMAND [OPTIONS]``.

Each command lives in a module of its own (one per command group) as a plain function that
loads the case with :func:`._common.load_case_or_exit`, calls the library and renders the
result; this module only names them.  To add a command: write the function in a module of
this package and register it below.
"""

from __future__ import annotations

import os
from typing import Annotated

import typer

from .. import __version__
from ._basins import basins
from ._campbell import campbell_command
from ._check import check
from ._compile import compile_command
from ._continue import continue_command
from ._cycles import cycles
from ._derive import derive
from ._design import design_command
from ._equilibria import equilibria
from ._report import demo, report
from ._response import response_command
from ._simulate import simulate
from ._steady import steady
from ._sweep import sweep

__all__ = ["app", "main"]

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


app.command("check")(check)
app.command("derive")(derive)
app.command("equilibria")(equilibria)
app.command("simulate")(simulate)
app.command("continue")(continue_command)
app.command("sweep")(sweep)
app.command("basins")(basins)
app.command("cycles")(cycles)
app.command("steady")(steady)
app.command("design")(design_command)
app.command("campbell")(campbell_command)
app.command("response")(response_command)
app.command("report")(report)
app.command("demo")(demo)
app.command("compile")(compile_command)


#: Set (to anything) to have an unexpected error's traceback on stderr, not in a file.
TRACEBACK_VARIABLE = "BALLBALANCER_TRACEBACK"


def main() -> None:
    """Run the command-line interface (the ``ballbalancer`` console script).  Bad input
    ends in exit status 2 with a message (:func:`._common.fail`); an unexpected error is a
    bug: it is said so in one line, exit status 1, its traceback written to a file."""
    try:
        app(prog_name="ballbalancer")
    except Exception as exc:
        if os.environ.get(TRACEBACK_VARIABLE):
            raise
        _report_bug(exc)
        raise SystemExit(1) from None


def _report_bug(exc: Exception) -> None:
    """``error: …`` on stderr for an unexpected exception, its traceback kept in a file."""
    import tempfile
    import traceback

    try:
        with tempfile.NamedTemporaryFile(
            "w", prefix="ballbalancer-error-", suffix=".txt", delete=False
        ) as file:
            traceback.print_exception(exc, file=file)
        where = f"its traceback is in {file.name}"
    except OSError:
        traceback.print_exception(exc)
        where = "its traceback is above"
    typer.echo(
        f"error: an internal error, {type(exc).__name__}: {exc} — a bug in ballbalancer, not "
        f"in the input; {where}. Please report it (set {TRACEBACK_VARIABLE}=1 to see it "
        "here).",
        err=True,
    )

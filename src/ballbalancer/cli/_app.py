"""The typer application: ``ballbalancer COMMAND [OPTIONS]``.

Each command lives in a module of its own (one per command group) as a plain function that
loads the case with :func:`._common.load_case_or_exit`, calls the library and renders the
result; this module only names them.  To add a command: write the function in a module of
this package and register it below.
"""

from __future__ import annotations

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


def main() -> None:
    """Run the command-line interface (the ``ballbalancer`` console script)."""
    app(prog_name="ballbalancer")

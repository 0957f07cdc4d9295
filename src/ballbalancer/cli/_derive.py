"""``ballbalancer derive``: the equations of motion and the equilibrium equations."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Annotated

import typer

from ..case import FRAMES, check_frame
from ._common import fail

if TYPE_CHECKING:
    from ..model import SymbolicModel

__all__ = ["derive"]

_FORMATS = ("text", "latex", "json")

RouteOption = Annotated[
    str, typer.Option("--route", help="lagrange (Appendix 13a-f) or newton-euler (Eqs. 8-27).")
]
FrameOption = Annotated[
    str,
    typer.Option(
        "--frame",
        help="Torsional damping frame: rotating (the paper's: c_T on the tilt rates) or "
        "stationary (dampers fixed to the frame).",
    ),
]


def _derive_or_exit(n_balls: int, route: str, frame: str) -> SymbolicModel:
    from ..model import ROUTES
    from ..model import derive as derive_model

    if n_balls < 1:
        fail(f"--balls {n_balls}: must be a whole number >= 1")
    if route not in ROUTES:
        fail(f"--route {route!r}: must be one of {', '.join(ROUTES)}")
    try:
        checked = check_frame(frame, f"--frame {frame!r}")
    except ValueError as exc:
        fail(str(exc))
    return derive_model(n_balls, route=route, torsional_damping_frame=checked)  # type: ignore[arg-type]


def derive(
    balls: Annotated[int, typer.Option("--balls", help="Number of balls n >= 1.")] = 2,
    route: RouteOption = "lagrange",
    output_format: Annotated[
        str, typer.Option("--format", help="text, latex or json (a stable contract).")
    ] = "text",
    frame: FrameOption = FRAMES[0],
    equations_of_motion: Annotated[
        bool, typer.Option("--equations-of-motion", help="text: also print M(q) and f(q, q').")
    ] = False,
) -> None:
    """Derive the 5+n equilibrium equations and the equations of motion M(q) q'' = f."""
    from ..model import model_to_json, model_to_latex, model_to_text

    if output_format not in _FORMATS:
        fail(f"--format {output_format!r}: must be one of {', '.join(_FORMATS)}")
    model = _derive_or_exit(balls, route, frame)
    if output_format == "json":
        typer.echo(json.dumps(model_to_json(model), indent=1))
    elif output_format == "latex":
        typer.echo(model_to_latex(model))
    else:
        typer.echo(model_to_text(model, equations_of_motion=equations_of_motion))

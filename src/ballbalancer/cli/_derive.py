"""``ballbalancer derive``: the equations of motion and the equilibrium equations."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..case import FRAMES, MAX_BALLS, check_frame
from ._common import fail, load_case_or_exit

if TYPE_CHECKING:
    from ..model import SymbolicModel

__all__ = ["derive"]

_FORMATS = ("text", "latex", "json")

RouteOption = Annotated[
    str, typer.Option("--route", help="lagrange (Appendix 13a-f) or newton-euler (Eqs. 8-27).")
]
FrameOption = Annotated[
    str | None,
    typer.Option(
        "--frame",
        help="Torsional damping frame: rotating (the paper's: c_T on the tilt rates) or "
        "stationary (dampers fixed to the frame) [default: rotating].",
    ),
]


def _derive_or_exit(
    n_balls: int | None, route: str, frame: str | None, case: Path | None
) -> SymbolicModel:
    from ..model import ROUTES
    from ..model import derive as derive_model

    if route not in ROUTES:
        fail(f"--route {route!r}: must be one of {', '.join(ROUTES)}")
    if case is not None:
        if n_balls is not None or frame is not None:
            fail("--case: give the case file, or --balls and --frame, not both")
        layout = load_case_or_exit(case, []).layout
        return derive_model(layout, route=route)  # type: ignore[arg-type]
    n_balls = 2 if n_balls is None else n_balls
    if not 1 <= n_balls <= MAX_BALLS:
        fail(f"--balls {n_balls}: must be a whole number from 1 to {MAX_BALLS}")
    try:
        checked = check_frame(FRAMES[0] if frame is None else frame, f"--frame {frame!r}")
    except ValueError as exc:
        fail(str(exc))
    return derive_model(n_balls, route=route, torsional_damping_frame=checked)  # type: ignore[arg-type]


def derive(
    balls: Annotated[
        int | None, typer.Option("--balls", help="Number of balls n >= 1 [default: 2].")
    ] = None,
    route: RouteOption = "lagrange",
    output_format: Annotated[
        str, typer.Option("--format", help="text, latex or json (a stable contract).")
    ] = "text",
    frame: FrameOption = None,
    case: Annotated[
        Path | None,
        typer.Option(
            "--case",
            help="Derive the model of this case file's layout (planes, bearings, options) "
            "instead of --balls/--frame.",
        ),
    ] = None,
    equations_of_motion: Annotated[
        bool, typer.Option("--equations-of-motion", help="text: also print M(q) and f(q, q').")
    ] = False,
) -> None:
    """Derive the 5+n equilibrium equations and the equations of motion M(q) q'' = f."""
    from ..model import model_to_json, model_to_latex, model_to_text

    if output_format not in _FORMATS:
        fail(f"--format {output_format!r}: must be one of {', '.join(_FORMATS)}")
    model = _derive_or_exit(balls, route, frame, case)
    if output_format == "json":
        typer.echo(json.dumps(model_to_json(model), indent=1))
    elif output_format == "latex":
        typer.echo(model_to_latex(model))
    else:
        typer.echo(model_to_text(model, equations_of_motion=equations_of_motion))

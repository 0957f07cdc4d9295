"""``ballbalancer campbell --modes SPEED``: the mode shapes at one speed, as a table, JSON
and a figure."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.markup import escape
from rich.table import Table

from ._common import SPEED_UNITS, fail, show_speed, wide_console

if TYPE_CHECKING:
    from ..analysis import ModeShapes
    from ..case import Case

__all__ = ["WHIRL_NAMES", "draw_modes", "mode_rows", "modes_at", "print_modes"]

#: The JSON's name of each whirl sign (+1, −1, 0), here and in the Campbell contract.
WHIRL_NAMES = {1: "forward", -1: "backward", 0: "axial"}


def modes_at(case: Case, speed: float, states: list[str]) -> list[ModeShapes]:
    """The mode shapes at ``speed`` about each of ``states`` that exists there."""
    from ..analysis import mode_shapes

    found = [mode_shapes(case, speed, state) for state in states]
    return [m for m in found if m is not None]


def mode_rows(shapes: ModeShapes) -> list[dict[str, Any]]:
    """Per mode: frequency (rad/s, fixed frame), kind, whirl, damping ratio, ball share, and
    how it moves the rotor: the share of translation in the whirl, the centre's whirl
    radius against it plus the tilt × the radius of gyration (None for an axial mode)."""
    from ..analysis import KINDS

    gyration = float(np.sqrt(shapes.case.rotor.inertia_transverse / shapes.case.rotor.mass))
    rows = []
    for k in range(len(shapes)):
        centre = float(shapes.whirl_radius(k, np.zeros(1))[0])
        tilt = float(gyration * np.abs(shapes.shapes[k, 3:5]).max())
        total = max(centre + tilt, 1e-300)
        rows.append(
            {
                "frequency": float(shapes.frequency[k]),
                "kind": KINDS[int(shapes.kind[k])],
                "whirl": WHIRL_NAMES[int(np.sign(shapes.whirl[k]))],
                "damping_ratio": float(shapes.damping[k]),
                "ball_share": float(shapes.ball_share[k]),
                "translation_share": None if shapes.whirl[k] == 0 else centre / total,
            }
        )
    return rows


def print_modes(found: list[ModeShapes], shown: str) -> None:
    console = wide_console()
    for shapes in found:
        what = "rotor alone" if shapes.state == "rotor" else "balanced state"
        table = Table(
            title=escape(f"Modes at {show_speed(shapes.speed, shown, 6)}, {what} (fixed frame)")
        )
        for name in ("frequency", "kind", "whirl", "ζ", "translation : tilt", "balls"):
            table.add_column(escape(name))
        for row in mode_rows(shapes):
            table.add_row(
                f"{row['frequency'] * SPEED_UNITS[shown]:.5g} {shown}",
                row["kind"],
                row["whirl"],
                f"{row['damping_ratio']:.3g}",
                "—"
                if row["translation_share"] is None
                else f"{row['translation_share']:.0%} : {1 - row['translation_share']:.0%}",
                f"{row['ball_share']:.0%}",
            )
        console.print(table)


def draw_modes(found: list[ModeShapes], path: Path) -> None:
    """The lowest six modes of each state, two rows of three panels a state."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.8, 5.6 * max(len(found), 1)), layout="constrained")
    axes = fig.subplots(2 * max(len(found), 1), 3, squeeze=False)
    for k, shapes in enumerate(found):
        shapes.plot(axes[2 * k : 2 * k + 2].ravel(), modes=6)
    try:
        fig.savefig(path)
    except OSError as exc:
        fail(f"--modes-plot {path}: writing failed ({exc.strerror or exc})")

"""``ballbalancer compile``: compile the solvers ahead of use.

For machines whose first runs should already be fast — container images, the nodes of a
cluster before a sweep.  Without it, each task compiles in the foreground on first use.
"""

from __future__ import annotations

import time
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..case import FRAMES
from ._common import fail, step_bar

__all__ = ["compile_command"]

_FRAME_CHOICES = (*FRAMES, "both")


def compile_command(
    balls: Annotated[
        list[int] | None,
        typer.Option("--balls", help="Numbers of balls n >= 1 (repeatable; default 2)."),
    ] = None,
    frame: Annotated[
        str,
        typer.Option("--frame", help="Torsional damping frame: rotating, stationary or both."),
    ] = "rotating",
    task: Annotated[
        list[str] | None,
        typer.Option("--task", help="equilibria, simulate or continue (repeatable; default all)."),
    ] = None,
) -> None:
    """Compile the solvers for some numbers of balls now, so that first runs are fast."""
    from ..compiled import TASKS, compile_task

    counts = balls or [2]
    tasks = task or list(TASKS)
    for n in counts:
        if n < 1:
            fail(f"--balls {n}: must be a whole number >= 1")
    if frame not in _FRAME_CHOICES:
        fail(f"--frame {frame!r}: must be one of {', '.join(_FRAME_CHOICES)}")
    for name in tasks:
        if name not in TASKS:
            fail(f"--task {name!r}: must be one of {', '.join(TASKS)}")
    frames = FRAMES if frame == "both" else (frame,)
    items = [(n, f, t) for n in counts for f in frames for t in tasks]
    table = Table(title="Compiled (cached; loaded, not rebuilt, if there already)")
    for column in ("n", "frame", "task", "seconds"):
        table.add_column(column)
    with step_bar("compile") as bar:
        progress = bar.add_task("starting", total=len(items))
        for n, f, t in items:
            bar.update(progress, description=f"n = {n}, {f}, {t}")
            start = time.perf_counter()
            compile_task(n, f, t)
            table.add_row(str(n), f, t, f"{time.perf_counter() - start:.2f}")
            bar.advance(progress)
    Console().print(table)

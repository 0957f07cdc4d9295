"""The ``ballbalancer compile`` command: compile the drivers ahead of use.

For machines whose first runs should already be fast — container images, the nodes of a
cluster before a sweep.  Without it, the first ``equilibria`` runs interpreted while the
drivers compile in the background, and ``simulate`` / ``continue`` compile on first use.
"""

from __future__ import annotations

import time
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from ._cli_options import fail, register_command
from ._sections import FRAMES

__all__ = ["register"]

_FRAME_CHOICES = (*FRAMES, "both")


def register(app: typer.Typer) -> None:
    """Add the ``compile`` command to ``app`` unless it is there already."""
    register_command(app, "compile", compile_command)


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
    from .compiled._warmup import WARMUP_TASKS, compile_task

    counts = balls or [2]
    tasks = task or list(WARMUP_TASKS)
    for n in counts:
        if n < 1:
            fail(f"--balls {n}: must be a whole number >= 1")
    if frame not in _FRAME_CHOICES:
        fail(f"--frame {frame!r}: must be one of {', '.join(_FRAME_CHOICES)}")
    for name in tasks:
        if name not in WARMUP_TASKS:
            fail(f"--task {name!r}: must be one of {', '.join(WARMUP_TASKS)}")
    frames = FRAMES if frame == "both" else (frame,)
    items = [(n, f, t) for n in counts for f in frames for t in tasks]
    table = Table(title="Compiled (cached in the kernel cache; loaded, not rebuilt, if there)")
    for column in ("n", "frame", "task", "seconds"):
        table.add_column(column)
    with Progress(TextColumn("compile: {task.description}"), BarColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True)) as bar:  # fmt: skip
        progress = bar.add_task("starting", total=len(items))
        for n, f, t in items:
            bar.update(progress, description=f"n = {n}, {f}, {t}")
            start = time.perf_counter()
            compile_task(n, f, t)
            table.add_row(str(n), f, t, f"{time.perf_counter() - start:.2f}")
            bar.advance(progress)
    Console().print(table)

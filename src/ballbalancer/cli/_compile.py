"""``ballbalancer compile``: compile the solvers ahead of use.

For machines whose first runs should already be fast — container images, the nodes of a
cluster before a sweep.  Without it, each task compiles in the foreground on first use.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..case import FRAMES, MAX_BALLS, Layout
from ._common import fail, load_case_or_exit, step_bar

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
        typer.Option(
            "--task",
            help="equilibria, simulate, continue, drive (a motor-driven run-up), contact, "
            "drive+contact or cycles (repeatable; default all).",
        ),
    ] = None,
    case: Annotated[
        list[Path] | None,
        typer.Option(
            "--case",
            help="Also compile the layout of this case file (planes, bearings, options; "
            "repeatable).",
        ),
    ] = None,
) -> None:
    """Compile the solvers for some numbers of balls, or the layouts of some case files, now,
    so that first runs are fast."""
    from ..compiled import TASKS

    tasks = task or list(TASKS)
    for name in tasks:
        if name not in TASKS:
            fail(f"--task {name!r}: must be one of {', '.join(TASKS)}")
    layouts = [load_case_or_exit(path, []).layout for path in case or []]
    if balls or not layouts:
        for n in balls or [2]:
            if not 1 <= n <= MAX_BALLS:
                fail(f"--balls {n}: must be a whole number from 1 to {MAX_BALLS}")
        if frame not in _FRAME_CHOICES:
            fail(f"--frame {frame!r}: must be one of {', '.join(_FRAME_CHOICES)}")
        frames = FRAMES if frame == "both" else (frame,)
        layouts += [Layout.single(n, f) for n in balls or [2] for f in frames]  # type: ignore[arg-type]
    _compile_all(layouts, tasks)


def _compile_all(layouts: list[Layout], tasks: list[str]) -> None:
    from ..compiled import compile_task

    items = [(layout, t) for layout in layouts for t in tasks]
    table = Table(title="Compiled (cached; loaded, not rebuilt, if there already)")
    for column in ("layout", "task", "seconds"):
        table.add_column(column)
    with step_bar("compile") as bar:
        progress = bar.add_task("starting", total=len(items))
        for layout, t in items:
            bar.update(progress, description=f"{layout.key}, {t}")
            start = time.perf_counter()
            if layout.periodic and t not in ("simulate", "drive"):
                table.add_row(layout.key, t, "— (time-periodic: simulate only)")
            else:
                compile_task(layout, t)
                table.add_row(layout.key, t, f"{time.perf_counter() - start:.2f}")
            bar.advance(progress)
    Console().print(table)

"""Compiling a task's drivers ahead of use: the background warm-up and ``ballbalancer compile``.

``python -m ballbalancer.compiled._warmup N_BALLS FRAME TASK LOCK`` (started by
:mod:`._tiers`): runs the task once on a case with that many balls and frame with the
``foreground`` policy — so numba compiles and caches its entry points with exactly the
argument types real calls use — then writes the task's ``.ready`` marker and removes the
lock.  A failure leaves no marker (the drivers keep running interpreted) and its traceback
in the ``.log`` file next to the marker.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ["WARMUP_TASKS", "compile_task"]

#: What ``ballbalancer compile`` can compile ahead of use.
WARMUP_TASKS = ("equilibria", "simulate", "continue")


def compile_task(n_balls: int, frame: str, task: str) -> None:
    """Compile (or load from the cache) every driver ``task`` uses, in this process.

    Runs the task once, briefly, on the reference case with ``n_balls`` balls and the
    torsional damping ``frame``; marks the equilibrium drivers ready for :mod:`._tiers`.
    """
    if task not in WARMUP_TASKS:
        raise ValueError(f"task = {task!r}: must be one of {', '.join(WARMUP_TASKS)}")
    policy = os.environ.get("BALLBALANCER_COMPILE")
    os.environ["BALLBALANCER_COMPILE"] = "foreground"
    try:
        _run(n_balls, frame, task)
    finally:  # leave the caller's policy as it was
        if policy is None:
            del os.environ["BALLBALANCER_COMPILE"]
        else:
            os.environ["BALLBALANCER_COMPILE"] = policy


def _run(n_balls: int, frame: str, task: str) -> None:
    from ..analysis import ContinuationOptions, continuation, find_equilibria
    from ..examples import reference_case
    from ..simulate import simulate
    from ._model import compile_model
    from ._tiers import mark_ready

    case = reference_case().with_overrides(
        {"balancer.balls": str(n_balls), "support.torsional_damping_frame": frame}
    )
    if task == "equilibria":
        find_equilibria(case)
        mark_ready(compile_model(n_balls, frame), task)
    elif task == "simulate":
        simulate(case, 0.01, samples=11)
    else:
        speed = case.operation.speed
        continuation(case, "operation.speed", speed, 1.05 * speed,
                     options=ContinuationOptions(points=20))  # fmt: skip


def main(argv: list[str]) -> int:
    n_balls, frame, task, lock = int(argv[0]), argv[1], argv[2], Path(argv[3])
    try:
        compile_task(n_balls, frame, task)
        return 0
    finally:
        lock.unlink(missing_ok=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

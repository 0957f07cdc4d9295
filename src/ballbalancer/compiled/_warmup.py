"""Background compilation of a task's drivers (started by :mod:`._tiers`).

``python -m ballbalancer.compiled._warmup N_BALLS FRAME TASK LOCK``: runs the task once on a
case with that many balls and frame with the ``foreground`` policy — so numba compiles and
caches its entry points with exactly the argument types real calls use — then writes the
task's ``.ready`` marker and removes the lock.  A failure leaves no marker (the drivers keep
running interpreted) and its traceback in the ``.log`` file next to the marker.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def _run_task(n_balls: int, frame: str, task: str) -> None:
    from ..analysis import find_equilibria
    from ..examples import reference_case

    case = reference_case().with_overrides(
        {"balancer.balls": str(n_balls), "support.torsional_damping_frame": frame}
    )
    if task == "equilibria":
        find_equilibria(case)
    else:
        raise ValueError(f"task = {task!r}: nothing to compile for it")


def main(argv: list[str]) -> int:
    n_balls, frame, task, lock = int(argv[0]), argv[1], argv[2], Path(argv[3])
    os.environ["BALLBALANCER_COMPILE"] = "foreground"
    try:
        from ._model import compile_model
        from ._tiers import mark_ready

        _run_task(n_balls, frame, task)
        mark_ready(compile_model(n_balls, frame), task)
        return 0
    finally:
        lock.unlink(missing_ok=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

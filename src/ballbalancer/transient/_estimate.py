"""What a run will cost before it starts: its wall time, from a short probe of the same
run, and the memory of its samples."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..case import Case
from ._profile import SpeedProfile
from ._setup import sample_times
from ._trajectory import IntegratorOptions

__all__ = ["PROBE_SECONDS", "RunEstimate", "estimate_run"]

#: The simulated time of the probe (s): long enough to hold many steps of the fastest
#: dynamics of the cases in ``examples/``, short enough to cost milliseconds.
PROBE_SECONDS = 0.2


@dataclass(frozen=True)
class RunEstimate:
    """The estimated ``wall_time`` (s) of a run, the ``probe`` (simulated s) it is
    extrapolated from, and the ``memory`` (bytes) of its samples."""

    wall_time: float
    probe: float
    memory: int


def estimate_run(
    case: Case,
    t_end: float,
    *,
    initial: Mapping[str, float | Sequence[float]] | np.ndarray | None = None,
    profile: SpeedProfile | None = None,
    samples: int = 1001,
    options: IntegratorOptions | None = None,
) -> RunEstimate:
    """The cost of ``simulate(case, t_end, …)`` with these arguments: the run's first
    :data:`PROBE_SECONDS` s and twice that, timed after a first call (so that what a first
    call loads, and the fixed cost of a call, drop out of the difference), and — for a
    speed profile — the same at its final speed; the largest cost a simulated second, times
    ``t_end``.  An upper bound where the run stops early (settled).  Raises ValueError for
    a ``t_end`` or ``samples`` that :func:`simulate` refuses."""
    sample_times(float(t_end), None, samples)  # t_end and samples as simulate checks them
    probe = min(float(t_end), PROBE_SECONDS)
    options = replace(options or IntegratorOptions(), stop_on_settle=False)
    rate = _cost_per_second(case, probe, initial, profile, options)
    if profile is not None:
        fastest = SpeedProfile.constant(float(np.max(profile.speeds)))
        rate = max(rate, _cost_per_second(case, probe, None, fastest, options))
    width = 2 * case.layout.size
    memory = int(samples) * (width + 2) * 8 * 2  # states and rates, times, ω, torque
    return RunEstimate(rate * float(t_end), probe, memory)


def _cost_per_second(
    case: Case,
    probe: float,
    initial: Mapping[str, float | Sequence[float]] | np.ndarray | None,
    profile: SpeedProfile | None,
    options: IntegratorOptions,
) -> float:
    """Wall seconds a simulated second: runs of ``probe`` and 2 ``probe`` s after a first
    call, differenced (and at least the mean rate of the longer)."""
    from ._simulate import simulate

    def timed(span: float) -> float:
        run = simulate(
            case, span, initial=initial, profile=profile, samples=2, options=options, outcome=False
        )
        return run.wall_time

    timed(probe)  # loads what the first call loads
    short, long = timed(probe), timed(2 * probe)
    return max((long - short) / probe, short / (2 * probe))

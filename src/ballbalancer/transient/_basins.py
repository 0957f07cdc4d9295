r"""The probability of balancing: of many runs from random ball positions, the fraction
that ends balanced (:func:`basin_estimate`).

Each run starts with the rotor at rest at the origin (or, with ``rotor_spread`` s > 0, at
x_c, y_c drawn uniformly in ±s·ε) and the balls at angles drawn uniformly on their track
(with touching balls, redrawn until no two overlap).  It runs at the case's constant speed
in pieces of ``t_end``, 2 ``t_end``, 4 ``t_end``, … seconds (a cycle of period P needs a
piece of 8 P to be seen), each piece stopping once the run is at rest, until it has a
verdict (:func:`~ballbalancer.transient.run_outcome`):

* ``balanced``: at rest on a stable or marginal equilibrium that is balanced (its whirl
  at every balance station within 5 % of ε, as ``Equilibrium.balanced``);
* ``other_equilibrium``: at rest on a stable or marginal equilibrium that is not;
* ``periodic``: on a periodic orbit (the balls circulate or oscillate);
* ``not_settled``: none of these by ``limit`` seconds (an unstable equilibrium the run
  rests near is left in time, so it is no verdict);
* ``failed``: the integration failed (the solution grew without bound, the mass matrix
  lost its definiteness, …): a numerical failure, not an end of the motion, so an
  estimate with failed runs has the status ``partial`` (``runs_failed`` if all failed).

P(balanced) = k/N with Wilson's score interval (Wilson, J. Am. Stat. Assoc. 22 (1927)
209–212; Brown, Cai & DasGupta, Stat. Sci. 16 (2001) 101–133), which stays inside [0, 1]
and is not empty at k = N: there its lower end is N / (N + z²).  Every case of one
``seed`` uses the same draws (common random numbers), so P(balanced) against speed is not
blurred by a new sample at each speed.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..analysis import MapField, is_balanced, scales_of
from ..case import Case
from ._setup import MAX_T_END, blow_up_bounds, initial_state, state_scales
from ._simulate import simulate
from ._trajectory import IntegratorOptions, Trajectory

__all__ = [
    "BASIN_FIELDS",
    "VERDICTS",
    "BasinEstimate",
    "BasinOptions",
    "basin_estimate",
    "basin_refusal",
    "basin_vector",
    "random_starts",
    "run_to_rest_or_repeat",
    "wilson_interval",
]

#: The verdict of a run, in the order of ``BasinEstimate.verdicts``' codes.
VERDICTS: tuple[str, ...] = ("balanced", "other_equilibrium", "periodic", "not_settled", "failed")

#: The fields of one basin estimate (the variables of a ``basins`` sweep store).
BASIN_FIELDS: tuple[MapField, ...] = (
    MapField("p_balanced", "1", "fraction of the runs that end balanced"),
    MapField("p_low", "1", "lower end of P(balanced)'s Wilson confidence interval"),
    MapField("p_high", "1", "upper end of P(balanced)'s Wilson confidence interval"),
    MapField("runs", "1", "number of runs"),
    *(MapField(f"{v}_runs", "1", f"runs whose verdict is {v}") for v in VERDICTS),
)


@dataclass(frozen=True)
class BasinOptions:
    """How a basin estimate samples and runs.

    ``samples`` runs; each in pieces of ``t_end`` s up to ``limit`` s; draws from ``seed``;
    ``rotor_spread`` s: x_c, y_c start uniformly within ±s·ε (0: at the origin);
    ``confidence`` of the interval; ``rtol`` of the integrator."""

    samples: int = 100
    t_end: float = 20.0
    limit: float = 200.0
    seed: int = 0
    rotor_spread: float = 0.0
    confidence: float = 0.95
    rtol: float = 1e-8

    def __post_init__(self) -> None:
        checks = {
            "samples": isinstance(self.samples, int) and 1 <= self.samples <= 10_000_000,
            "t_end": math.isfinite(self.t_end) and self.t_end > 0,
            "limit": math.isfinite(self.limit) and self.t_end <= self.limit <= MAX_T_END,
            "seed": isinstance(self.seed, int) and self.seed >= 0,
            "rotor_spread": math.isfinite(self.rotor_spread) and self.rotor_spread >= 0,
            "confidence": 0 < self.confidence < 1,
            "rtol": 1e-14 <= self.rtol < 1,
        }
        allowed = {
            "samples": "a whole number from 1 to 10⁷",
            "t_end": "a time > 0 s",
            "limit": f"a time ≥ t_end = {self.t_end!r} s and ≤ {MAX_T_END:g} s",
            "seed": "a whole number ≥ 0",
            "rotor_spread": "a number ≥ 0",
            "confidence": "between 0 and 1",
            "rtol": "from 1e-14 to below 1",
        }
        for name, ok in checks.items():
            if not ok:
                value = getattr(self, name)
                raise ValueError(f"basin option {name} = {value!r}: must be {allowed[name]}")


@dataclass(frozen=True, eq=False)
class BasinEstimate(ReadOnlyArrays):
    """The verdicts of a basin estimate's runs and P(balanced) with its interval.

    ``starts``: the initial states (runs × 2(5+n)); ``verdicts``: one code per run, an
    index into :data:`VERDICTS`; ``end_times``: how long each run went (s)."""

    case: Case
    options: BasinOptions
    starts: np.ndarray = field(repr=False)
    verdicts: np.ndarray = field(repr=False)
    end_times: np.ndarray = field(repr=False)

    @property
    def counts(self) -> dict[str, int]:
        """Runs per verdict."""
        return {v: int(np.sum(self.verdicts == k)) for k, v in enumerate(VERDICTS)}

    @property
    def p_balanced(self) -> float:
        return float(np.mean(self.verdicts == 0))

    @property
    def interval(self) -> tuple[float, float]:
        """Wilson's interval of P(balanced) at ``options.confidence``."""
        balanced = int(np.sum(self.verdicts == 0))
        return wilson_interval(balanced, len(self.verdicts), self.options.confidence)

    @property
    def status(self) -> RESULTS:
        """``successful``; ``partial`` if some runs failed to integrate, ``runs_failed``
        if all did."""
        failed = self.counts["failed"]
        if failed == 0:
            return RESULTS.successful
        return RESULTS.runs_failed if failed == len(self.verdicts) else RESULTS.partial

    @property
    def message(self) -> str:
        """What the runs ended on, and how many failed to integrate."""
        ended = ", ".join(f"{n} {v.replace('_', ' ')}" for v, n in self.counts.items() if n)
        message = f"{len(self.verdicts)} runs: {ended}"
        if self.counts["failed"]:
            message += (
                "; the integration of the failed runs stopped (blow-up, a singular mass matrix "
                "or too many steps): check the case (simulate shows one run's status)"
            )
        return message

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``ballbalancer basins``: P(balanced) and its interval are null when
        every run failed (no estimate)."""
        low, high = self.interval
        estimated = self.status is not RESULTS.runs_failed
        return {
            "status": self.status.name,
            "message": self.message,
            "p_balanced": self.p_balanced if estimated else None,
            "interval": [low, high] if estimated else None,
            "confidence": self.options.confidence,
            "runs": len(self.verdicts),
            "verdicts": self.counts,
            "samples": self.options.samples,
            "t_end": self.options.t_end,
            "limit": self.options.limit,
            "seed": self.options.seed,
            "rotor_spread": self.options.rotor_spread,
        }


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson's score interval for a binomial proportion (successes of trials)."""
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + 0.5 * confidence))
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z / (1 + z * z / trials) * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials**2))
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


def random_starts(case: Case, options: BasinOptions) -> np.ndarray:
    """The initial states of the runs (see the module docstring), from ``options.seed``."""
    rng = np.random.default_rng(options.seed)
    base = initial_state(case)
    size = case.layout.size
    starts = np.repeat(base[None, :], options.samples, axis=0)
    spread = options.rotor_spread * case.rotor.eccentricity
    bound = float(blow_up_bounds(case, state_scales(case, 1.0))[0])
    if spread >= bound:
        raise ValueError(
            f"basin option rotor_spread = {options.rotor_spread!r}: starts x_c, y_c up to "
            f"{spread:.3g} m, beyond {bound:.3g} m (1000 times the length scale), where a "
            "run counts as blown up"
        )
    for row in starts:
        row[0:2] = rng.uniform(-spread, spread, 2) if spread > 0 else 0.0
        start = 5
        for plane in case.planes:
            for _ in range(10_000):  # touching balls: redraw until none overlap
                angles = rng.uniform(0.0, 2 * math.pi, plane.balls)
                if not plane.contact or _apart(angles, plane.contact_angle):
                    break
            else:
                raise ValueError(
                    f"balancer: {plane.balls} balls of radius {plane.ball_radius!r} m hardly "
                    "fit on their track; random starts without overlap are too rare"
                )
            row[start : start + plane.balls] = angles
            start += plane.balls
    assert starts.shape[1] == 2 * size
    return starts


def _apart(angles: np.ndarray, contact_angle: float) -> bool:
    ordered = np.sort(angles)
    gaps = np.diff(np.concatenate([ordered, [ordered[0] + 2 * math.pi]]))
    return bool(gaps.min() > contact_angle)


def _verdict(case: Case, run: Trajectory, length: float) -> int | None:
    """The verdict code of ``run``, or None if it has none yet."""
    outcome = run.outcome
    if outcome is None or not run.status.success:
        return None
    if outcome.kind == "periodic":
        return VERDICTS.index("periodic")
    if outcome.kind != "equilibrium" or outcome.stability == "unstable":
        return None
    assert outcome.state is not None
    balanced = is_balanced(case, np.asarray(outcome.state), 5e-2, length)
    return VERDICTS.index("balanced" if balanced else "other_equilibrium")


def run_to_rest_or_repeat(
    case: Case, start: np.ndarray, options: BasinOptions
) -> tuple[Trajectory, float, int]:
    """Run from ``start`` in doubling pieces until the run has a verdict (module
    docstring) or ``options.limit``: the last piece (with its outcome), the time run and
    the verdict's code (an index into :data:`VERDICTS`)."""
    settings = IntegratorOptions(rtol=options.rtol, stop_on_settle=True)
    length = scales_of(case).length
    y, elapsed, piece_length = start, 0.0, options.t_end
    while True:
        # each piece twice the last: a periodic verdict needs four returns in a piece's
        # last half, so ever slower cycles are seen
        piece = min(piece_length, options.limit - elapsed)
        piece_length *= 2.0
        run = simulate(case, piece, initial=y, samples=400, options=settings)
        elapsed += float(run.t_final)
        verdict = _verdict(case, run, length)
        if verdict is not None:
            return run, elapsed, verdict
        if not run.status.success:
            return run, elapsed, VERDICTS.index("failed")
        if run.t_final <= 0 or elapsed >= options.limit - 1e-12:
            return run, elapsed, VERDICTS.index("not_settled")
        y = np.array(run.final_state)


def _run_to_verdict(case: Case, start: np.ndarray, options: BasinOptions) -> tuple[int, float]:
    """Run from ``start`` until a verdict: (its code, the time run)."""
    _, elapsed, verdict = run_to_rest_or_repeat(case, start, options)
    return verdict, elapsed


def basin_refusal(case: Case) -> str | None:
    """Why ``case`` has no basin estimate, or None: its runs must be at a constant imposed
    speed (no motor, no time-periodic layout) and end on single equilibria (no rolling
    friction)."""
    if case.motor is not None or case.layout.periodic:
        return (
            "basins: runs at a constant imposed speed only; this case has a motor or a "
            "time-periodic layout"
        )
    if any((plane.rolling_friction or 0.0) > 0 for plane in case.planes):
        return "basins: rolling friction holds the balls anywhere in a zone; set it to 0"
    return None


def basin_estimate(
    case: Case,
    options: BasinOptions | None = None,
    *,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> BasinEstimate:
    """P(balanced) of ``case`` at its own speed, from ``options.samples`` random starts.

    ``workers`` threads run the runs (a whole number >= 1; default None: all cores; the
    compiled integrator releases the GIL); ``progress(done, total)`` is called after each
    run.

    Raises ValueError for a case with a motor, a speed profile or a time-periodic layout
    (whose runs do not end on equilibria), or rolling friction (a zone of rest states,
    not one), and for ``workers`` < 1."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise ValueError(
            f"basin_estimate workers = {workers!r}: must be a whole number >= 1 (None: every core)"
        )
    options = options or BasinOptions()
    refusal = basin_refusal(case)
    if refusal is not None:
        raise ValueError(refusal)
    starts = random_starts(case, options)
    verdicts = np.empty(options.samples, dtype=np.int64)
    times = np.empty(options.samples)
    first = _run_to_verdict(case, starts[0], options)  # compiles once, before the threads
    verdicts[0], times[0] = first
    if progress:
        progress(1, options.samples)
    count = workers if workers is not None else (os.cpu_count() or 1)
    rest = range(1, options.samples)
    with ThreadPoolExecutor(max_workers=max(1, count)) as pool:
        results = pool.map(lambda k: _run_to_verdict(case, starts[k], options), rest)
        for done, (k, (code, elapsed)) in enumerate(zip(rest, results, strict=True), start=2):
            verdicts[k], times[k] = code, elapsed
            if progress:
                progress(done, options.samples)
    return BasinEstimate(case, options, starts, verdicts, times)


def basin_vector(case: Case, options: BasinOptions) -> np.ndarray:
    """The :data:`BASIN_FIELDS` of one case (one thread: a sweep's workers are processes)."""
    estimate = basin_estimate(case, options, workers=1)
    low, high = estimate.interval
    counts = estimate.counts
    return np.array(
        [estimate.p_balanced, low, high, float(options.samples)]
        + [float(counts[v]) for v in VERDICTS]
    )

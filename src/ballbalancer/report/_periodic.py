"""The report's sections on periodic motion: the cycle branches born at the Hopf points of
the continuation, what the run-up ends on, and the probability of balancing against
speed."""

from __future__ import annotations

import html
from collections.abc import Callable

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from ..analysis import BranchSet
from ..case import SPEED_UNITS, Case, format_speed
from ..plot import plot_cycle, plot_cycle_branches, plot_floquet, plot_p_balanced, plot_poincare
from ..transient import (
    BasinOptions,
    CycleBranch,
    Trajectory,
    basin_estimate,
    basin_refusal,
    hopf_family,
    measure_orbit,
    refine_outcome,
)

__all__ = ["basins_section", "cycles_section", "outcome_section"]

#: Cycles per Hopf branch in the report (:func:`~ballbalancer.transient.hopf_family`: four
#: collocated from ε = 4e-3, doubling, then shooting).
_CYCLES = 8
#: P(balanced): speeds from 0.5 to 3 ω_c, runs per speed.
_SPEEDS = 12
_SAMPLES = 16


def cycles_section(
    case: Case, branches: BranchSet, svg: Callable[[Figure], str], units: str = "rad/s"
) -> str:
    """The cycle branch of every Hopf point of ``branches`` on the bifurcation diagram,
    and the Floquet multipliers of each branch's last cycle."""
    hopfs = [b for b in branches.bifurcations if b.type == "hopf"]
    if not hopfs:
        return "<p>No Hopf point in the range: no cycle branch is born there.</p>"
    low, high = sorted((branches.start, branches.stop))
    cycles: list[CycleBranch] = [
        hopf_family(case, branches.parameter, h, low=low, high=high, points=_CYCLES) for h in hopfs
    ]
    items = "".join(
        f"<li>From the {h.criticality} Hopf point at ω = {format_speed(h.parameter, units, 8)} "
        f"(ω_H = {h.frequency:.6g} rad/s, l₁ = {h.lyapunov:.3g}): "
        f"{html.escape(c.message)}; {sum(s == 'stable' for s in c.stability)} of "
        f"{len(c)} cycles stable</li>"
        for h, c in zip(hopfs, cycles, strict=True)
    )
    last = [c.multipliers[-1] for c in cycles if len(c)]
    labels = [
        f"ω = {format_speed(c.values[-1], units, 6)}, T = {c.periods[-1]:.4g} s"
        for c in cycles
        if len(c)
    ]
    floquet = svg(plot_floquet(last, labels=labels)) if last else ""
    diagram = plot_cycle_branches(branches, cycles, scale=1 / SPEED_UNITS[units], unit=units)
    return (
        f"<ul>{items}</ul>"
        f'<div class="figure" id="fig-cycles">{svg(diagram)}</div>'
        f'<div class="figure" id="fig-floquet">{floquet}</div>'
    )


def outcome_section(run: Trajectory, svg: Callable[[Figure], str]) -> str:
    """What the run-up ended on (its outcome, a periodic one refined by shooting), with the
    orbit over one period and the run's Poincaré section when it is periodic."""
    outcome = run.outcome
    if outcome is None:
        return "<p>The run has no outcome (it did not succeed).</p>"
    refined = refine_outcome(run) if outcome.kind == "periodic" else outcome
    refined = refined or outcome
    words = f"<p>The run-up ends {html.escape(refined.kind.replace('_', ' '))}: " + (
        f"{html.escape(refined.message)}.</p>"
    )
    if refined.kind != "periodic" or refined.state is None or refined.ball_drift_rates is None:
        return words  # not periodic, or shooting did not refine it
    case = run.case.at_speed(float(run.omega[-1]))
    turns = np.round(np.asarray(refined.ball_drift_rates) * refined.period / (2 * np.pi))
    lap = measure_orbit(case, np.array(refined.state), refined.period, turns)
    return (
        words
        + f'<div class="figure" id="fig-cycle">{svg(plot_cycle(lap))}</div>'
        + f'<div class="figure" id="fig-poincare">{svg(plot_poincare(run))}</div>'
    )


def basins_section(case: Case, svg: Callable[[Figure], str], units: str = "rad/s") -> str:
    """P(balanced) against speed, 0.5 … 3 ω_c: :data:`_SAMPLES` runs from random ball
    positions at each of :data:`_SPEEDS` speeds (the same draws at every speed)."""
    refusal = basin_refusal(case)
    if refusal is not None:
        return (
            f"<p>No estimate for this case ({html.escape(refusal.removeprefix('basins: '))}).</p>"
        )
    speeds = np.linspace(0.5, 3.0, _SPEEDS) * case.critical_speed
    options = BasinOptions(samples=_SAMPLES)
    rows = []
    for speed in speeds:
        estimate = basin_estimate(case.at_speed(float(speed)), options)
        rows.append((estimate.p_balanced, *estimate.interval))
    values = np.array(rows)
    data = xr.Dataset(
        {
            name: ("operation_speed", values[:, k])
            for k, name in enumerate(("p_balanced", "p_low", "p_high"))
        },
        coords={"operation_speed": speeds},
    )
    return (
        f"<p>{_SAMPLES} runs from random ball positions at each speed, each until it rests "
        "or repeats; Wilson's 95 % interval.</p>"
        f'<div class="figure" id="fig-basins">'
        f"{svg(plot_p_balanced(data, scale=1 / SPEED_UNITS[units], unit=units))}</div>"
    )

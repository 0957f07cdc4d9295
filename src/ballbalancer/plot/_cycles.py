"""Figures of periodic motion: cycle branches on the bifurcation diagram, Floquet
multipliers against the unit circle, one orbit over its period, a run's Poincaré section,
and P(balanced) against a parameter.

As in :mod:`._figures`: each takes a result and an optional ``ax``, returns the figure, and
uses no pyplot state.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ._figures import MARGINAL_COLOUR, STABLE_COLOUR, UNSTABLE_COLOUR, new_axes, plot_bifurcation

if TYPE_CHECKING:
    import xarray as xr

    from ..analysis import BranchSet, DesignResult
    from ..transient import CycleBranch, OrbitMeasures, Trajectory

__all__ = [
    "plot_cycle",
    "plot_cycle_branches",
    "plot_floquet",
    "plot_p_balanced",
    "plot_pareto",
    "plot_poincare",
]

_CYCLE = "#2ca02c"
_LABEL_COLOURS = {"stable": STABLE_COLOUR, "unstable": UNSTABLE_COLOUR, "marginal": MARGINAL_COLOUR}


def plot_cycle_branches(
    branches: BranchSet | None,
    cycles: Sequence[CycleBranch],
    ax: Axes | None = None,
    scale: float = 1.0,
    unit: str | None = None,
) -> Figure:
    """The bifurcation diagram (the equilibria's branches, :func:`plot_bifurcation`) with
    each cycle branch's largest whirl over its period: stable cycles solid green, unstable
    dotted; folds of cycles ▲, multiplier crossings ✕.  The parameter is divided by
    ``scale`` and labelled in ``unit``."""
    fig, ax = new_axes(ax)
    if branches is not None:
        plot_bifurcation(branches, ax, scale=scale, unit=unit)
    for branch in cycles:
        branch_values = branch.values / scale
        stable = np.array([s == "stable" for s in branch.stability])
        whirl = branch.max_whirl * 1e6
        for mask, style in ((stable, "-"), (~stable, ":")):
            ax.plot(branch_values, np.where(mask, whirl, np.nan), ls=style, color=_CYCLE, lw=1.8)
        for value in branch.folds:
            k = int(np.argmin(np.abs(branch.values - value)))
            ax.plot(value / scale, whirl[k], marker="^", color=_CYCLE, ls="none")
        for value, _kind in branch.crossings:
            k = int(np.argmin(np.abs(branch.values - value)))
            ax.plot(value / scale, whirl[k], marker="x", color="k", ls="none")
    ax.plot([], [], "-", color=_CYCLE, label="cycles, largest whirl (stable)")
    ax.plot([], [], ":", color=_CYCLE, label="cycles (unstable)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("Equilibria and periodic orbits")
    return fig


def plot_floquet(
    multipliers: Sequence[np.ndarray] | np.ndarray,
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Figure:
    """Floquet multipliers in the complex plane against the unit circle, one marker set
    per orbit (``multipliers``: one array, or one per orbit, named by ``labels``; none:
    the circle alone, saying so); a multiplier outside the circle makes its orbit
    unstable."""
    fig, ax = new_axes(ax, (4.8, 4.6))
    if len(multipliers) == 0:
        sets: list[np.ndarray] = []
    else:
        sets = [np.asarray(multipliers)] if np.ndim(multipliers) == 1 else list(multipliers)
    angle = np.linspace(0.0, 2 * math.pi, 361)
    ax.plot(np.cos(angle), np.sin(angle), color="0.5", lw=1)
    markers = "o^sDv<>p"
    for k, values in enumerate(sets):
        values = np.asarray(values)
        label = labels[k] if labels is not None else f"orbit {k + 1}"
        ax.plot(
            values.real,
            values.imag,
            ls="none",
            marker=markers[k % len(markers)],
            mfc="none",
            label=label,
        )
    ax.axhline(0.0, color="0.8", lw=0.8)
    ax.axvline(0.0, color="0.8", lw=0.8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("Re μ [–]")
    ax.set_ylabel("Im μ [–]")
    if sets:
        ax.legend(fontsize=8)
    else:
        ax.text(0.0, 0.5, "no periodic orbits", ha="center", va="center")
    ax.set_title("Floquet multipliers and the unit circle")
    return fig


def plot_cycle(measures: OrbitMeasures, axes: np.ndarray | None = None) -> Figure:
    """One orbit over its period (``measures`` of :func:`~ballbalancer.transient.
    measure_orbit`): the path of the rotor centre in the rotating frame, and each ball's
    angle relative to the rotor against t/T."""
    if axes is None:
        fig = Figure(figsize=(9.6, 4.0), layout="constrained")
        axes = np.array([fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)])
    fig = axes[0].figure
    states, times = measures.states, measures.times
    path, balls = axes
    path.plot(states[:, 0] * 1e6, states[:, 1] * 1e6, color=_CYCLE)
    path.plot(states[0, 0] * 1e6, states[0, 1] * 1e6, marker="o", color="k")
    path.set_aspect("equal", adjustable="datalim")
    path.set_xlabel("x_c [µm]")
    path.set_ylabel("y_c [µm]")
    path.set_title("rotor centre, rotating frame")
    size = states.shape[1] // 2
    share = (times - times[0]) / (times[-1] - times[0])
    for i in range(5, size):
        balls.plot(share, np.degrees(states[:, i]), label=f"ball {i - 4}")
    balls.set_xlabel("t / T [–]")
    balls.set_ylabel("β [deg]")
    balls.legend(fontsize=8)
    balls.set_title("ball angles over one period")
    return fig


def plot_poincare(run: Trajectory, ax: Axes | None = None, skip: float = 0.5) -> Figure:
    """The run's returns to the Poincaré section x_c = its mean, crossed upwards, after
    the first ``skip`` share of the run: y_c against ball 1's angle (mod 360°).  A
    periodic orbit shows as one point (or a few), a torus as a closed curve, chaos as a
    cloud."""
    from ..transient import section_returns

    fig, ax = new_axes(ax)
    late = run.times >= run.times[0] + skip * (run.times[-1] - run.times[0])
    returns = section_returns(run.times[late], run.states[late])
    points = np.array([state for _, state in returns]).reshape(len(returns), -1)
    size = run.states.shape[1] // 2
    if size > 5:  # balls: y_c against ball 1's angle
        x, y = np.degrees(np.mod(points[:, 5], 2 * math.pi)), points[:, 1] * 1e6
        ax.set_xlabel("β₁ mod 360° [deg]")
        ax.set_ylabel("y_c [µm]")
    else:  # the rotor alone: y_c and its rate
        x, y = points[:, 1] * 1e6, points[:, size + 1] * 1e6
        ax.set_xlabel("y_c [µm]")
        ax.set_ylabel("ẏ_c [µm/s]")
    ax.plot(x, y, ls="none", marker=".", color=_CYCLE)
    ax.set_title(f"Poincaré section ({len(returns)} returns)")
    ax.grid(True, alpha=0.3)
    return fig


def plot_p_balanced(
    data: xr.Dataset, ax: Axes | None = None, scale: float = 1.0, unit: str = "rad/s"
) -> Figure:
    """P(balanced) against the one grid axis of a ``basins --grid`` store, with its Wilson
    confidence band; the axis divided by ``scale`` and labelled in ``unit``."""
    fig, ax = new_axes(ax)
    (dim,) = data.p_balanced.dims
    x = data[dim].values / scale
    ax.fill_between(
        x, data.p_low.values, data.p_high.values, color=STABLE_COLOUR, alpha=0.2, label="interval"
    )
    ax.plot(x, data.p_balanced.values, marker="o", color=STABLE_COLOUR, label="P(balanced)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel(f"{dim.replace('_', '.', 1)} [{unit}]")
    ax.set_ylabel("P(balanced) [–]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title("Probability of balancing")
    return fig


def plot_pareto(found: DesignResult, ax: Axes | None = None) -> Figure:
    """The Pareto front of a design run: total ball mass against the worst whirl over the
    band, every feasible design evaluated in grey, the best marked."""
    fig, ax = new_axes(ax)
    feasible = [p for p in found.pareto]
    if feasible:
        ax.plot(
            [p.ball_mass * 1e3 for p in feasible],
            [p.whirl * 1e6 for p in feasible],
            marker="o",
            color=STABLE_COLOUR,
            label="Pareto front",
        )
    if found.best is not None:
        ax.plot(
            found.best.ball_mass * 1e3,
            found.best.whirl * 1e6,
            marker="*",
            ms=12,
            color="k",
            ls="none",
            label=f"best ({found.objective_name})",
        )
    ax.set_yscale("log")
    ax.set_xlabel("total ball mass [g]")
    ax.set_ylabel("worst whirl over the band [µm]")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Design: ball mass against residual whirl")
    return fig

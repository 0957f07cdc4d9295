"""The figures of periodic motion (issue 13): cycle branches on the bifurcation diagram,
Floquet multipliers against the unit circle, one orbit over its period, a run's Poincaré
section and P(balanced) against speed — each drawn from real results, not blank, with
units on its axes; the report carries them."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from tests.helpers import labels_have_units, not_blank, render_png

from ballbalancer import reference_case
from ballbalancer.analysis import continuation
from ballbalancer.plot import (
    plot_cycle,
    plot_cycle_branches,
    plot_floquet,
    plot_p_balanced,
    plot_poincare,
)
from ballbalancer.transient import (
    BasinOptions,
    basin_estimate,
    hopf_cycle_branch,
    measure_orbit,
    shoot_orbit,
    simulate,
)


@pytest.fixture(scope="module")
def hopf_branch():
    case = reference_case()
    branches = continuation(case, "operation.speed", 90.0, 110.0)
    hopf = next(b for b in branches.bifurcations if b.type == "hopf")
    return branches, hopf_cycle_branch(case, "operation.speed", hopf, points=4, growth=3.0)


def test_cycle_branches_and_floquet(hopf_branch) -> None:
    branches, cycles = hopf_branch
    for fig in (
        plot_cycle_branches(branches, [cycles]),
        plot_floquet(list(cycles.multipliers), labels=[f"{v:.6g}" for v in cycles.values]),
    ):
        assert not_blank(render_png(fig))
    lines = plot_cycle_branches(None, [cycles]).axes[0].get_lines()
    whirl = np.concatenate([np.asarray(line.get_ydata(), dtype=float) for line in lines[:2]])
    np.testing.assert_allclose(np.nanmax(whirl), cycles.max_whirl.max() * 1e6)  # µm


def test_orbit_and_poincare_of_the_circulating_cycle() -> None:
    """The planar rotor at 0.97 ω_c: the run's Poincaré returns collapse on one point (its
    periodic end), and the orbit over one period is drawn."""
    base = reference_case().with_overrides({"balancer.tilt": 0.0})
    case = base.with_overrides({"operation.speed": 0.97 * base.critical_speed})
    run = simulate(case, 300.0, samples=30001)
    orbit = shoot_orbit(case, run.final_state, 4.3436655)
    assert orbit is not None
    cycle, section = (
        plot_cycle(measure_orbit(case, orbit.state, orbit.period, orbit.turns)),
        plot_poincare(run, skip=0.8),
    )
    for fig in (cycle, section):
        assert not_blank(render_png(fig))
        labels_have_units(fig)
    x, y = section.axes[0].get_lines()[0].get_data()
    assert len(x) > 10 and np.ptp(np.asarray(y, dtype=float)) < 1.0  # µm: one point


def test_p_balanced_against_speed() -> None:
    case = reference_case()
    speeds = np.array([0.8, 1.5, 3.0]) * case.critical_speed
    rows = []
    for speed in speeds:
        at = case.with_overrides({"operation.speed": float(speed)})
        estimate = basin_estimate(at, BasinOptions(samples=4), workers=1)
        rows.append((estimate.p_balanced, *estimate.interval))
    values = np.array(rows)
    data = xr.Dataset(
        {
            n: ("operation_speed", values[:, k])
            for k, n in enumerate(("p_balanced", "p_low", "p_high"))
        },
        coords={"operation_speed": speeds},
    )
    fig = plot_p_balanced(data)
    assert not_blank(render_png(fig))
    labels_have_units(fig)
    np.testing.assert_array_equal(fig.axes[0].get_lines()[0].get_ydata(), values[:, 0])

"""Cycle branches born at a Hopf point (issue 13): collocation from the reference case's
supercritical Hopf point at 99.895 rad/s, where the balanced state gains stability.

Checked against the normal form (Kuznetsov 2004, §3.5): the amplitude grows like
√|μ − μ_H|, the period tends to 2π/ω_H, and with l₁ < 0 the cycles are stable and lie where
the equilibrium is unstable; against an independent integrator (the compiled DOP853 flow of
shooting returns the cycle's start after one period, and gives its Floquet multipliers);
and against a long transient started near a cycle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ballbalancer import find_equilibria, reference_case
from ballbalancer.analysis import continuation
from ballbalancer.transient import (
    continue_cycle,
    hopf_cycle_branch,
    section_returns,
    shoot_orbit,
    simulate,
)


@pytest.fixture(scope="module")
def branch():
    case = reference_case()
    found = continuation(case, "operation.speed", 90.0, 110.0)
    hopf = next(b for b in found.bifurcations if b.type == "hopf")
    assert hopf.criticality == "supercritical"
    return hopf_cycle_branch(case, "operation.speed", hopf, points=7, first=4e-3, growth=2.0)


def test_amplitude_and_period_follow_the_normal_form(branch) -> None:
    """(μ_H − μ)/ε² is constant to 1 % over ε = 4e-3 … 1.6e-2, and T − 2π/ω_H ∝ ε² → 0:
    amplitude ∝ √|μ − μ_H|, period → 2π/|Im λ|."""
    assert branch.status.name == "successful" and len(branch) == 7
    hopf = branch.hopf
    shift = (hopf.parameter - branch.values) / branch.amplitudes**2
    assert np.all(shift > 0)  # below μ_H: where the balanced state is unstable
    np.testing.assert_allclose(shift[:3], shift[0], rtol=1e-2)
    excess = branch.periods - 2 * math.pi / hopf.frequency
    np.testing.assert_allclose(
        excess[:4] / branch.amplitudes[:4] ** 2, excess[0] / 16e-6, rtol=2e-2
    )
    assert abs(excess[0]) < 1e-4


def test_supercritical_cycles_are_stable_where_the_equilibrium_is_not(branch) -> None:
    """l₁ < 0: the cycles are stable, the balanced equilibrium at their speed unstable
    (its largest Re λ > 0); one multiplier is 1 to 1e-8."""
    case = reference_case()
    for k in (4, 6):
        assert branch.stability[k] == "stable"
        multipliers = branch.multipliers[k]
        assert np.abs(multipliers - 1.0).min() < 1e-8
        at = find_equilibria(case.with_overrides({"operation.speed": float(branch.values[k])}))
        balanced = min(at.equilibria, key=lambda e: e.whirl_radius)
        assert balanced.balanced and balanced.stability.max_real > 0


def test_cycles_agree_with_shooting_and_a_long_transient(branch) -> None:
    """The compiled DOP853 flow (rtol 1e-12) returns the cycle's start after its period to
    1e-10 (scaled; shooting takes no Newton step), with the same second multiplier to
    1e-5; a 150 s run from the start, perturbed, stays on the cycle: its returns to a
    Poincaré section come every T to 1e-4."""
    case = reference_case()
    k = 5
    at = case.with_overrides({"operation.speed": float(branch.values[k])})
    orbit = shoot_orbit(at, branch.states[k], float(branch.periods[k]))
    assert orbit is not None and orbit.residual < 1e-10
    assert orbit.period == pytest.approx(branch.periods[k], rel=1e-10)
    second = np.sort(np.abs(branch.multipliers[k]))[-2]
    assert np.sort(np.abs(orbit.multipliers))[-2] == pytest.approx(second, abs=1e-5)
    start = branch.states[k].copy()
    start[5] += 1e-3
    run = simulate(at, 150.0, initial=start, samples=15001)
    returns = [t for t, _ in section_returns(run.times[7500:], run.states[7500:])]
    assert np.diff(returns).mean() == pytest.approx(branch.periods[k], rel=1e-4)


def test_shooting_from_a_perturbed_start_lands_on_the_collocated_cycle(branch) -> None:
    """From the collocated cycle with one ball angle moved by 1e-3 rad, shooting (one
    exact Jacobian, then Broyden's steps) returns the collocation period to 1e-10 and one
    multiplier 1 to 1e-10.  The second multiplier, 0.9967, makes the shooting Jacobian
    near singular there: a corrector that stopped on a residual just under its tolerance
    left the period 2e-10 off (relative) and the trivial multiplier 1.3e-9 off."""
    k = 5
    at = reference_case().with_overrides({"operation.speed": float(branch.values[k])})
    start = branch.states[k].copy()
    start[5] += 1e-3
    orbit = shoot_orbit(at, start, float(branch.periods[k]))
    assert orbit is not None and orbit.residual < 1e-10
    assert orbit.period == pytest.approx(branch.periods[k], rel=1e-10)
    assert orbit.trivial_multiplier_error < 1e-10


def test_cli_cycles_follows_the_hopf_branches() -> None:
    """``cycles --param --from --to --json``: one branch per Hopf point, its cycles below
    μ_H, each with a multiplier 1 to 1e-8; --param without a range is refused with exit
    status 2."""
    import json

    from typer.testing import CliRunner

    from ballbalancer.cli import app

    runner = CliRunner()
    args = ["cycles", "examples/reference.toml", "--param", "operation.speed"]
    result = runner.invoke(app, [*args, "--from", "90", "--to", "110", "--points", "3", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    (branch,) = data["hopf_branches"]
    assert branch["hopf"]["criticality"] == "supercritical" and len(branch["cycles"]) == 3
    assert all(c["param"] < branch["hopf"]["param"] for c in branch["cycles"])
    assert {"period", "floquet_multipliers", "stability", "max_whirl"} <= set(branch["cycles"][0])
    for cycle in branch["cycles"]:  # collocated from ε = 4e-3: the trivial one is 1 to 1e-8
        multipliers = np.array([complex(*m) for m in cycle["floquet_multipliers"]])
        assert np.abs(multipliers - 1.0).min() < 1e-8
    refused = runner.invoke(app, [*args, "--from", "90"])
    assert refused.exit_code == 2 and "go together" in refused.output


@pytest.fixture(scope="module")
def circulating():
    """The orbit that every run of the planar rotor at 0.97 ω_c ends on (both balls turning
    back once per 4.3436655 s, tests/test_cycles.py), from a 400 s run and shooting."""
    base = reference_case().with_overrides({"balancer.tilt": 0.0})
    case = base.with_overrides({"operation.speed": 0.97 * base.critical_speed})
    run = simulate(case, 400.0, samples=40001)
    returns = section_returns(run.times[20000:], run.states[20000:])
    orbit = shoot_orbit(case, returns[-1][1], 4.3436655)
    assert orbit is not None and list(orbit.turns) == [-1, -1]
    return base, case, orbit


def test_shooting_closes_the_orbit_with_one_unit_multiplier(circulating) -> None:
    """Shooting with the variational equations: the flow closes the orbit to 1e-10
    (scaled), one multiplier is 1 to 1e-10, and the other multipliers agree with a
    monodromy matrix differenced from the flow alone (an independent integration) to
    1e-6."""
    from ballbalancer.transient import OrbitFlow

    _, case, orbit = circulating
    assert orbit.residual < 1e-10 and orbit.trivial_multiplier_error < 1e-10
    flow = OrbitFlow(case)
    width, h = len(orbit.state), 1e-5
    differenced = np.empty((width, width))
    for j in range(width):
        step = np.zeros(width)
        step[j] = h * flow.scale[j]
        plus = flow.end(orbit.state + step, orbit.period)
        minus = flow.end(orbit.state - step, orbit.period)
        differenced[:, j] = (plus - minus) / (2 * step[j])
    values = np.linalg.eigvals(differenced)
    values = values[np.argsort(-np.abs(values))]
    np.testing.assert_allclose(np.abs(values[:2]), np.abs(orbit.multipliers[:2]), atol=1e-6)


def test_a_circulating_cycle_is_continued_in_speed(circulating) -> None:
    """The circulating orbit continued in speed by pseudo-arclength shooting, landing on
    0.99 ω_c: every cycle is closed to 1e-10 with one multiplier 1 to 1e-9; the period
    falls with speed, the cycles stay stable; its second cycle has the period of the
    collocation continuation's (an independent method, the same first step) to 1e-10."""
    base, case, orbit = circulating
    to = 0.99 * base.critical_speed
    found = continue_cycle(
        case, "operation.speed", orbit.state, orbit.period, to=to, points=40, land=True
    )
    assert found.status.name == "successful" and len(found) > 3
    assert found.periods[0] == pytest.approx(orbit.period, rel=1e-10)
    assert found.values[-1] == pytest.approx(to, rel=1e-12)
    assert np.all(np.diff(found.values) > 0) and np.all(np.diff(found.periods) < 0)
    for k in range(len(found)):
        assert np.abs(found.multipliers[k] - 1.0).min() < 1e-9
        assert found.stability[k] == "stable"
    collocated = continue_cycle(
        case, "operation.speed", orbit.state, orbit.period, to=to, points=2, method="collocation"
    )
    assert collocated.status.name == "successful" and len(collocated) == 2
    assert collocated.values[1] == pytest.approx(found.values[1], rel=1e-12)
    assert collocated.periods[1] == pytest.approx(found.periods[1], rel=1e-10)
    at = case.with_overrides({"operation.speed": float(collocated.values[1])})
    check = shoot_orbit(at, collocated.states[1], float(collocated.periods[1]))
    assert check is not None and check.residual < 1e-10

"""Every cycle of a shooting branch passes its checks, and a branch says where it ends.

Two families of the reference rotor, continued by pseudo-arclength shooting on the Radau
map (:func:`ballbalancer.transient._cycle_shooting.shooting_branch`):

* the circulating orbit of 99.8 rad/s (T = 3.18 s, both balls one turn back a period, the
  orbit every lattice run ends on: ``tests/test_cycle_search.py``) continued in the balls'
  damping c_b from 0.01 down to 0: periods fall to 0.08 s; it loses its stability where
  a real multiplier passes −1 (a period doubling, c_b ≈ 1.07e-4) and regains it at a
  second (≈ 1.7e-5);
* the Hopf cycle of 99.893 rad/s (T = 6.045 s, oscillating balls) continued in the speed:
  the family tends to a homoclinic orbit at 99.7102 rad/s, where single shooting loses
  the trivial multiplier (Φ grows with the time near the saddle), so the branch ends there
  and says so.

Every cycle's multiplier nearest 1 is 1 to 1e-8 (the issue's check), and each cycle closes
the DOP853 flow to 1e-8 (in the corrector).  The multiplier past the period doubling is
checked against the growth of a perturbation under the DOP853 flow, period by period.

The first period doubling is switched to its period-2 orbits
(:func:`ballbalancer.transient.doubled_branch`): they are born on the primary's stable side
(subcritical), unstable, and turn back stable at a fold of cycles, so a run from the
primary past the doubling ends on one of them, far from the primary.
"""

from __future__ import annotations

import numpy as np
import pytest

from ballbalancer import reference_case
from ballbalancer.analysis import continuation
from ballbalancer.transient import (
    OrbitFlow,
    ball_lattice_states,
    doubled_branch,
    hopf_cycle_branch,
    refine_outcome,
    shoot_orbit,
    simulate,
)
from ballbalancer.transient._cycle_shooting import shooting_branch
from ballbalancer.transient._orbit import RADAU_STEPS, TRIVIAL_TOLERANCE


@pytest.fixture(scope="module")
def hopf_cycle():
    """The sixth cycle of the collocation branch from the reference rotor's Hopf point
    (as ``benchmarks/bench_cycles.py`` starts from), its case, and the cycle before."""
    case = reference_case()
    hopf = next(b for b in continuation(case, "operation.speed", 90, 110).bifurcations)
    branch = hopf_cycle_branch(case, "operation.speed", hopf, points=6, first=4e-3, growth=2.0)
    at = case.with_overrides({"operation.speed": float(branch.values[-1])})
    before = (branch.states[-2], float(branch.periods[-2]), float(branch.values[-2]))
    return at, branch.states[-1], float(branch.periods[-1]), before


@pytest.fixture(scope="module")
def damping_family():
    """The circulating orbit of 99.8 rad/s (a 400 s run from the ball lattice, refined),
    continued in c_b to 0, landing there."""
    case = reference_case().with_overrides({"operation.speed": 99.8})
    run = simulate(case, 400.0, initial=ball_lattice_states(case, 4)[0])
    orbit = refine_outcome(run)
    assert orbit is not None and orbit.period == pytest.approx(3.18396326, rel=1e-8)
    return shooting_branch(case, "balancer.ball_damping", np.array(orbit.state),
                           orbit.period, to=0.0, points=200, step=1e-2, land=True)  # fmt: skip


def _trivial_errors(branch) -> np.ndarray:
    return np.array([np.abs(m - 1.0).min() for m in branch.multipliers])


def test_the_damping_family_doubles_twice_on_its_way_to_zero_damping(damping_family) -> None:
    """Two period doublings (a real multiplier through −1: stable → unstable → stable),
    no fold, and the branch lands on c_b = 0; every cycle's trivial multiplier is 1 to
    1e-8, and the period falls all the way."""
    branch = damping_family
    assert branch.status.name == "successful"
    assert branch.values[-1] == 0.0 and np.all(np.diff(branch.values) < 0)
    assert branch.folds == ()
    kinds = [kind for _, kind in branch.crossings]
    assert kinds == ["period-doubling", "period-doubling"]
    first, second = (where for where, _ in branch.crossings)
    assert first == pytest.approx(1.070e-4, rel=0.02) and second == pytest.approx(1.74e-5, rel=0.05)
    assert np.all(_trivial_errors(branch) <= TRIVIAL_TOLERANCE)
    assert np.all(np.diff(branch.periods) < 0) and branch.periods[-1] < 0.1


def test_the_doubling_multiplier_is_the_growth_under_the_dop853_flow(damping_family) -> None:
    """Just past the first period doubling the cycle is unstable with a multiplier near
    −1.32: a small offset along its eigenvector, run period by period with the DOP853 flow
    (independent of the Radau map), flips sign each period and grows by the same factor,
    to 1e-4 (they agree to 2e-5: the offset is 1e-7 of the scales)."""
    branch = damping_family
    k = int(np.argmax(np.array([m.real.min() for m in branch.multipliers]) < -1.0))
    multiplier = branch.multipliers[k][np.argmin(branch.multipliers[k].real)]
    assert branch.stability[k] == "unstable" and -1.4 < multiplier.real < -1.0
    case = branch.case.with_overrides({"balancer.ball_damping": float(branch.values[k])})
    state, period = branch.states[k], float(branch.periods[k])
    radau = OrbitFlow(case, method="radau", period=period)
    values, vectors = np.linalg.eig(radau.variational(state, period)[1])
    vector = np.real(vectors[:, np.argmin(np.abs(values - multiplier))])
    flow = OrbitFlow(case)
    offset = 1e-7 * vector / np.abs(vector / flow.scale).max()
    y, along = state + offset, []
    for _ in range(6):
        y = flow.end(y, period)
        gap = flow.winding(state, y)[0] * flow.scale  # y − y₀, whole turns removed
        along.append(gap @ vector / (vector @ vector))
    ratios = np.array(along[1:]) / np.array(along[:-1])
    np.testing.assert_allclose(ratios, multiplier.real, rtol=1e-4)


def test_the_speed_family_ends_at_its_homoclinic_orbit(hopf_cycle) -> None:
    """Towards 80 rad/s the family's period grows from 6.05 s past 12 s as the speed
    settles on 99.7102 rad/s (the homoclinic orbit that an unchecked branch crawled
    towards, T → 16 s at 99.71020 rad/s); the branch ends ``partial`` and names it, and
    every cycle it kept has its trivial multiplier 1 to 1e-8."""
    at, state, period, before = hopf_cycle
    branch = shooting_branch(
        at, "operation.speed", state, period, to=80.0, points=200, step=1e-2, before=before
    )
    assert branch.status.name == "partial" and len(branch) < 120
    assert "towards a homoclinic orbit at ≈" in branch.message
    limit = float(branch.message.split("≈ ")[1].split(")")[0])
    assert limit == pytest.approx(99.7102, abs=3e-4)
    assert np.all(np.diff(branch.periods) > 0) and branch.periods[-1] > 12.0
    assert np.all(_trivial_errors(branch) <= TRIVIAL_TOLERANCE)


def test_a_mesh_is_coarsened_in_pairs_down_to_its_first_count(hopf_cycle) -> None:
    """:meth:`OrbitFlow.coarsen` merges the steps in pairs (the mesh's ends kept), and
    stops at :data:`RADAU_STEPS`."""
    at, _, period, _ = hopf_cycle
    flow = OrbitFlow(at, method="radau", period=period)
    flow.mesh = np.linspace(1.0, 2.0, RADAU_STEPS) / np.linspace(1.0, 2.0, RADAU_STEPS).sum()
    first = flow.mesh.copy()
    assert flow.refine() and flow.refine() and flow.radau_steps == 4 * RADAU_STEPS
    assert flow.coarsen() and flow.radau_steps == 2 * RADAU_STEPS
    assert flow.coarsen() and flow.radau_steps == RADAU_STEPS
    np.testing.assert_allclose(flow.mesh, first, rtol=1e-15)
    assert not flow.coarsen() and flow.radau_steps == RADAU_STEPS


#: A ball damping in the stable window of the period-2 orbits, past the first doubling.
_PAST = 1.07e-4


@pytest.fixture(scope="module")
def doubling(damping_family):
    """The first period doubling, switched to its period-2 orbits and continued to
    c_b = :data:`_PAST`, landing there."""
    return doubled_branch(damping_family, _PAST, to=_PAST, points=60, step=1e-2, land=True)


def test_the_first_doubling_is_subcritical_and_its_orbits_fold_back(damping_family, doubling):
    """The period-2 orbits leave the primary at μ_PD = 1.08191e-4 on its stable side
    (μ − μ_PD = a ε², a > 0: subcritical), unstable, and turn at a fold of cycles at
    1.08215e-4 to come back stable, past μ_PD, where the primary is unstable.  Checked
    from the primary's side: shooting the primary cycle at that μ_PD gives a multiplier −1
    to 1e-5 and the doubling's period to 1e-8 (the ε² law from ε = 1e-2 and 2e-2)."""
    pd = doubling
    assert pd is not None and pd.criticality == "subcritical" and pd.curvature > 0
    assert not pd.primary[0].flags.writeable  # a result's arrays are read-only
    assert pd.value == pytest.approx(1.08191e-4, rel=1e-4)
    case = damping_family.case.with_overrides({"balancer.ball_damping": pd.value})
    primary = shoot_orbit(case, pd.primary[0], pd.primary[1])
    assert primary is not None
    assert np.abs(primary.multipliers + 1.0).min() < 1e-5
    assert primary.period == pytest.approx(pd.period, rel=1e-8)
    doubled = pd.branch
    assert doubled.status.name == "successful"
    assert doubled.periods[0] == pytest.approx(2 * pd.period, rel=1e-4)
    assert doubled.values[-1] == pytest.approx(_PAST, rel=1e-12)
    (fold,) = doubled.folds
    assert fold == pytest.approx(1.08215e-4, rel=1e-4)
    before_fold = doubled.stability[: int(np.argmax(doubled.values))]
    assert "unstable" in before_fold and set(before_fold) <= {"unstable", "marginal"}
    assert doubled.stability[-1] == "stable"
    assert np.all(_trivial_errors(doubled) <= TRIVIAL_TOLERANCE)


def test_a_run_from_the_unstable_primary_ends_on_the_period_two_orbit(
    damping_family, doubling
) -> None:
    """At c_b = 1.07e-4, past the doubling, runs from the unstable primary cycle (flip
    multiplier −1.11) pushed ±1e-4 along its flip eigenvector end on the stable period-2
    orbit, far from it (period 0.896 s against the primary's 0.389 s): their Poincaré
    returns repeat every second one, and shooting from their ends gives the branch's
    period there to 1e-9."""
    case = damping_family.case.with_overrides({"balancer.ball_damping": _PAST})
    k = int(np.argmax(np.array([m.real.min() for m in damping_family.multipliers]) < -1.0))
    primary = shoot_orbit(case, damping_family.states[k], float(damping_family.periods[k]))
    assert primary is not None and primary.stability == "unstable"
    assert primary.multipliers[0].real == pytest.approx(-1.1094, abs=1e-3)
    radau = OrbitFlow(case, method="radau", period=primary.period)
    values, vectors = np.linalg.eig(radau.variational(primary.state, primary.period)[1])
    vector = np.real(vectors[:, np.argmin(values.real)])
    for size in (1e-4, -1e-4):
        push = size * vector / np.abs(vector / radau.scale).max()
        run = simulate(case, 300 * primary.period, initial=primary.state + push, samples=20001)
        assert run.outcome.kind == "periodic" and "every 2" in run.outcome.message
        refined = refine_outcome(run)
        assert refined is not None and refined.stability == "stable"
        assert refined.period == pytest.approx(doubling.branch.periods[-1], rel=1e-9)
        assert refined.period > 2.2 * primary.period


def test_cli_cycles_continues_the_runs_cycle_and_switches_its_doubling() -> None:
    """``cycles --param balancer.ball_damping --ways transients``: the cycle the lattice
    run ends on at 99.8 rad/s (the circulating one) is continued across 1e-4 … 0.0102,
    its period doubling found and switched to the period-2 orbits (subcritical, at
    1.0819e-4, folding back), all in the JSON; ``--ways nearby`` with --param is refused
    with exit status 2."""
    import json

    from typer.testing import CliRunner

    from ballbalancer.cli import app

    runner = CliRunner()
    args = ["cycles", "examples/reference.toml", "--set", "operation.speed=99.8",
            "--param", "balancer.ball_damping", "--from", "1e-4", "--to", "0.0102"]  # fmt: skip
    more = ["--ways", "transients", "--starts", "1", "--points", "80", "--json"]
    result = runner.invoke(app, [*args, *more])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["status"] == "successful" and data["hopf_branches"] == []
    (branch,) = data["cycle_branches"]
    values = [c["param"] for c in branch["cycles"]]
    assert min(values) == pytest.approx(1e-4) and max(values) == pytest.approx(0.0102)
    (crossing,) = branch["crossings"]
    assert crossing["type"] == "period-doubling"
    assert crossing["param"] == pytest.approx(1.07e-4, rel=0.02)
    (doubled,) = data["doubled_branches"]
    assert doubled["doubling"]["criticality"] == "subcritical"
    assert doubled["doubling"]["param"] == pytest.approx(1.08191e-4, rel=1e-4)
    period = doubled["doubling"]["period"]
    assert doubled["cycles"][0]["period"] == pytest.approx(2 * period, rel=1e-3)
    assert len(doubled["folds"]) == 1
    refused = runner.invoke(app, [*args, "--ways", "hopf,nearby"])
    assert refused.exit_code == 2 and "--ways" in refused.stderr


def test_doubled_branch_and_cycle_families_refuse_what_they_cannot_do(hopf_cycle) -> None:
    """A branch with no period doubling, or no ``to``/``within``, is refused by
    ``doubled_branch``; ``cycles --param --ways transients`` over a range that leaves out
    the case's own value is refused with exit status 2 before any work."""
    from typer.testing import CliRunner

    from ballbalancer.cli import app

    at, state, period, before = hopf_cycle
    branch = shooting_branch(at, "operation.speed", state, period, to=80.0, points=3,
                             step=1e-2, before=before)  # fmt: skip
    assert branch.crossings == ()
    with pytest.raises(ValueError, match="no period-doubling crossing"):
        doubled_branch(branch, 99.0, to=80.0)
    with pytest.raises(ValueError, match="to= or within="):
        doubled_branch(branch, 99.0)
    args = ["cycles", "examples/reference.toml", "--param", "balancer.ball_damping",
            "--from", "0.02", "--to", "0.03", "--ways", "transients"]  # fmt: skip
    refused = CliRunner().invoke(app, args)
    assert refused.exit_code == 2
    assert "balancer.ball_damping = 0.01 is outside 0.02 … 0.03" in refused.stderr

"""Periodic steady states of time-periodic layouts (issue 13): ``steady_states``,
``continue_steady`` and ``ballbalancer steady``.

Checked in two limits with closed forms:
- **Weak anisotropy** (the two-plane rotor of Rodrigues et al. 2008, bearing 1 with
  k_x, k_y = k(1 ± 1e-6)): each steady state lies within 1e-6 (scaled) of an equilibrium
  of the isotropic rotor, and its Floquet multipliers are e^{λT} of that equilibrium's
  eigenvalues λ (a constant system's monodromy is e^{AT}) to 1e-9.
- **The rotor alone under transverse gravity** (the same rotor without balls, a linear
  system): the steady state is the unbalance response plus the static sag δ = M g / Σk,
  which turns once per period in the rotating frame; so its mean whirl is the mean of
  |r_u + δ e^{iθ}| over θ, 2(a + b) E(4ab/(a + b)²)/π with E the complete elliptic
  integral of the second kind, and its multipliers are e^{λT} exactly (gravity does not
  enter the linearisation).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.special import ellipe
from typer.testing import CliRunner

from ballbalancer import find_equilibria, load_case
from ballbalancer.cli import app
from ballbalancer.compiled import compile_model
from ballbalancer.transient import (
    IntegratorOptions,
    SpeedProfile,
    autonomous_counterpart,
    continue_steady,
    simulate,
    state_scales,
    steady_states,
)

TWO_PLANE = load_case("examples/two-plane.toml")
G = 0.01  # m/s²: a sag of 1 cm on the 1 N/m of the two bearings


def _exponentials(case, coordinates) -> np.ndarray:
    """e^{λT} of the equilibrium's eigenvalues, largest modulus first."""
    model = compile_model(case.layout)
    matrix = model.equilibrium_state_matrix(coordinates, case.parameter_vector())
    values = np.exp(np.linalg.eigvals(matrix) * 2 * math.pi / case.operation.speed)
    return values[np.argsort(-np.abs(values))]


def test_weak_anisotropy_keeps_each_equilibrium() -> None:
    """One steady state per equilibrium of the isotropic rotor, each within 1e-6 of it,
    with the multipliers e^{λT} to 1e-9."""
    weak = TWO_PLANE.with_overrides(
        {"support.bearing[1].stiffness_x": 0.5 + 5e-7, "support.bearing[1].stiffness_y": 0.5 - 5e-7}
    )
    assert weak.layout.periodic
    isotropic = autonomous_counterpart(weak)
    assert not isotropic.layout.periodic
    equilibria = find_equilibria(isotropic).equilibria
    found = steady_states(weak, starts=0)
    assert found.status.name == "successful" and len(found.states) == len(equilibria)
    scale = state_scales(weak, weak.operation.speed)
    for state, equilibrium in zip(found.states, equilibria, strict=True):
        at_rest = np.concatenate([equilibrium.coordinates, np.zeros(weak.layout.size)])
        assert np.abs((state.state - at_rest) / scale).max() < 1e-6
        expected = _exponentials(isotropic, equilibrium.coordinates)
        np.testing.assert_allclose(np.abs(state.multipliers), np.abs(expected), atol=1e-9)
        assert state.stability == equilibrium.stability.label


@pytest.fixture(scope="module")
def hanging():
    """The two-plane rotor without its balls, horizontal: transverse gravity."""
    data = TWO_PLANE.to_dict()
    del data["balancer"]
    data["environment"] = {"gravity": G, "gravity_direction": "transverse"}
    from ballbalancer.case import Case

    return Case.from_dict(data)


def test_gravity_sag_turns_once_per_period(hanging) -> None:
    """Mean whirl 2(a + b)E(4ab/(a + b)²)/π (a = |r_u|, b = δ) to 1e-8; largest whirl
    a + b to 1e-4 (401 samples); multipliers e^{λT} to 1e-9; stable."""
    found = steady_states(hanging, starts=0)
    (state,) = found.states
    counterpart = autonomous_counterpart(hanging)
    (rest,) = find_equilibria(counterpart).equilibria
    a = rest.whirl_radius
    b = hanging.rotor.mass * G / 1.0
    mean = 2 * (a + b) * ellipe(4 * a * b / (a + b) ** 2) / math.pi
    assert state.mean_whirl == pytest.approx(mean, rel=1e-8)
    assert state.max_whirl == pytest.approx(a + b, rel=1e-4)
    expected = _exponentials(counterpart, rest.coordinates)
    np.testing.assert_allclose(np.abs(state.multipliers), np.abs(expected), atol=1e-9)
    assert state.stability == "stable"
    np.testing.assert_array_equal(state.ball_drift_rates, [])


def test_a_long_run_decays_onto_it_by_the_monodromy(hanging) -> None:
    """Independent check: 60 forcing periods of a run from the steady state pushed off by
    1 mm (the rotor is linear) leave the deviation Φ(T)⁶⁰ times the first, Φ(T) the
    monodromy of the variational equations, to 1e-8 of the push: the run decays onto the
    steady state as its multipliers (|μ| = 0.98) say."""
    from ballbalancer.transient import OrbitFlow

    (state,) = steady_states(hanging, starts=0).states
    push = np.zeros(len(state.state))
    push[0] = 1e-3
    run = simulate(
        hanging,
        60 * state.period,
        initial=state.state + push,
        profile=SpeedProfile.constant(hanging.operation.speed),
        samples=2,
        options=IntegratorOptions(rtol=1e-11),
    )
    monodromy = OrbitFlow(hanging).variational(state.state, state.period)[1]
    expected = np.linalg.matrix_power(monodromy, 60) @ push
    deviation = run.final_state - state.state
    assert np.abs(deviation - expected)[:5].max() < 1e-8 * 1e-3
    assert 0.1 < np.abs(deviation[:2]).max() / 1e-3 < 0.9  # it decayed, not vanished


def test_continued_in_speed_the_sag_stays(hanging) -> None:
    """From 3 to 4 rad/s the largest whirl follows |r_u(ω)| + δ, |r_u| from the isotropic
    rotor's equilibrium at each speed, to 1e-4 (the samples)."""
    (state,) = steady_states(hanging, starts=0).states
    branch = continue_steady(hanging, state.state, to=4.0, points=5)
    assert branch.status.name == "successful" and len(branch.speeds) == 5
    assert branch.speeds[-1] == pytest.approx(4.0)
    for speed, whirl in zip(branch.speeds, branch.max_whirl, strict=True):
        at = autonomous_counterpart(hanging.with_overrides({"operation.speed": float(speed)}))
        (rest,) = find_equilibria(at).equilibria
        assert whirl == pytest.approx(rest.whirl_radius + hanging.rotor.mass * G, rel=1e-4)


def test_steady_command(tmp_path, hanging) -> None:
    """``steady CASE --json`` gives the contract; an autonomous case is refused with exit
    status 2, and `equilibria` of a time-periodic case points to `steady`."""
    path = tmp_path / "hanging.toml"
    path.write_text(hanging.to_toml())
    runner = CliRunner()
    figure = tmp_path / "floquet.png"
    command = ["steady", str(path), "--starts", "0", "--json", "--plot", str(figure)]
    result = runner.invoke(app, command)
    assert result.exit_code == 0, result.output
    assert figure.stat().st_size > 10_000
    data = json.loads(result.stdout)
    (entry,) = data["steady_states"]
    assert {"period", "floquet_multipliers", "stability", "max_whirl", "state"} <= set(entry)
    assert data["period"] == pytest.approx(2 * math.pi / hanging.operation.speed)
    refused = runner.invoke(app, ["steady", "examples/two-plane.toml"])
    assert refused.exit_code == 2 and "autonomous" in refused.stderr
    pointed = runner.invoke(app, ["equilibria", str(path), "--json"])
    assert "steady" in json.loads(pointed.stdout)["message"]


def test_a_run_of_the_hanging_rotor_ends_on_its_steady_state(hanging) -> None:
    """``simulate`` of a time-periodic case names its outcome: a 1200 s run from rest (the
    damping is light, ζ = 0.01) ends ``periodic`` on the steady state, of the forcing
    period 2π/ω, stable; refined, with the steady state's mean whirl to 1e-6."""
    from ballbalancer.transient import refine_outcome

    (state,) = steady_states(hanging, starts=0).states
    run = simulate(hanging, 1200.0, samples=6001)
    assert run.outcome is not None and run.outcome.kind == "periodic", run.outcome
    assert run.outcome.period == pytest.approx(2 * math.pi / hanging.operation.speed)
    assert run.outcome.stability == "stable"
    refined = refine_outcome(run)
    assert refined is not None and "forced" in refined.message
    assert refined.mean_whirl == pytest.approx(state.mean_whirl, rel=1e-6)
    assert json.loads(json.dumps(refined.to_dict()))["kind"] == "periodic"


def test_continued_in_speed_a_steady_state_passes_its_fold() -> None:
    """The reference rotor under a weak transverse gravity (0.05 m/s²) keeps the folds of
    its equilibria: continued from 80 rad/s towards 90 rad/s, two of its four steady states
    meet a fold where natural steps in speed fail, and the branch goes on by
    pseudo-arclength shooting (the period forced to 2π/ω) and turns back. The turning
    speed equals the autonomous rotor's fold (83.60282 rad/s, continuation of the
    equilibria) to 1e-5, one real multiplier passes +1 there (stable on one side, unstable
    on the other), and the states after the turn are the branch's other half: at the same
    speed they whirl differently from the states before it."""
    from ballbalancer import continuation, reference_case

    weak = {"environment.gravity": 0.05, "environment.gravity_direction": '"transverse"'}
    case = reference_case().with_overrides({**weak, "operation.speed": 80.0})
    fold = next(
        b.parameter
        for b in continuation(reference_case(), "operation.speed", 80.0, 90.0).bifurcations
        if b.type == "fold"
    )
    found = steady_states(case, starts=0)
    assert len(found.states) == 4
    turned = 0
    for state in found.states:
        branch = continue_steady(case, state.state, to=90.0, points=30)
        assert branch.status.name == "successful", branch.message
        if branch.speeds[-1] == pytest.approx(90.0):
            continue
        turned += 1
        top = int(np.argmax(branch.speeds))
        assert branch.speeds[top] == pytest.approx(fold, rel=1e-5)
        assert branch.speeds[-1] < branch.speeds[top] - 1e-2  # it came back
        assert "a fold at" in branch.message and branch.folds == (branch.speeds[top],)
        assert branch.stability[0] != branch.stability[-1]
        largest = [m[np.argmin(np.abs(m - 1.0))] for m in branch.multipliers]
        assert min(abs(m - 1.0) for m in largest[top - 1 : top + 2]) < 2e-2
        back = branch.speeds[-1]
        before = int(np.argmin(np.abs(branch.speeds[:top] - back)))
        assert abs(branch.speeds[before] - back) < 0.2
        assert abs(branch.max_whirl[-1] - branch.max_whirl[before]) > 1e-6
    assert turned == 2


def test_a_fold_met_in_long_steps_is_passed_without_the_step_vanishing() -> None:
    """Tried as a new user would: ``steady`` of the horizontal reference rotor (9.81 m/s²)
    at 60 rad/s ``--to 250`` stopped on ZeroDivisionError: near the fold each failed step
    was halved four times afresh after every success, so the steps shrank towards the
    fold until two speeds were equal.  A step is now halved down to 1/16 of the first in
    all; then the branch goes on by arclength.  Of the four steady states (one stable),
    the stable one meets the fold at 83.5294 rad/s (7 steps in speed from 4.44 rad/s, none
    shorter than 1/16 of that, then arclength) and turns back unstable with a real
    multiplier through +1 (|μ − 1| = 4e-4 at the turn); the unstable one with both balls
    together meets the same fold from the other side; the other two go on to 100 rad/s."""
    from ballbalancer import reference_case

    horizontal = {"environment.gravity": 9.81, "environment.gravity_direction": '"transverse"'}
    case = reference_case().with_overrides({**horizontal, "operation.speed": 60.0})
    found = steady_states(case, starts=4)
    branches = [continue_steady(case, s.state, to=100.0, points=10) for s in found.states]
    assert [len(b.folds) for b in branches] == [1, 0, 0, 1]
    assert [s.stability for s in found.states] == ["stable", *["unstable"] * 3]
    folded, onward, together = branches[0], branches[1], branches[3]
    assert onward.speeds[-1] == pytest.approx(100.0) and onward.status.name == "successful"
    assert together.folds[0] == pytest.approx(83.5294, abs=1e-2)
    assert found.states[3].state[5] == pytest.approx(found.states[3].state[6])
    assert folded.status.name == "successful", folded.message
    assert folded.folds[0] == pytest.approx(83.5294, abs=1e-3)
    assert "7 by steps in speed" in folded.message
    assert np.diff(folded.speeds[:7]).min() > (100.0 - 60.0) / 9 / 16 - 1e-9
    top = int(np.argmax(folded.speeds))
    assert set(folded.stability[:top]) == {"stable"}
    assert set(folded.stability[top + 1 :]) == {"unstable"}
    nearest = [np.abs(m - 1.0).min() for m in folded.multipliers]
    assert nearest[top] < 1e-3 and nearest[top] == min(nearest)

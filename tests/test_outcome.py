"""What a run ended on (issue 13, part 4, first step): the equilibrium a run rests on, with
the stability the equilibrium search gives it, and never "settled" near an unstable one
without saying so."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import find_equilibria, reference_case, simulate
from ballbalancer.cli import app


def _same_state(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal rotor states and ball positions (sorted: the balls are interchangeable)."""
    turn = np.abs(np.sort(np.mod(a[5:], 2 * np.pi)) - np.sort(np.mod(b[5:], 2 * np.pi)))
    angles = np.minimum(turn, 2 * np.pi - turn).max()
    return bool(np.abs(a[:5] - b[:5]).max() < 1e-9 and angles < 1e-7)


def test_a_run_that_settles_names_the_stable_equilibrium() -> None:
    case = reference_case()
    run = simulate(case, 50.0, initial={"beta": np.radians([30.0, 75.0])})
    outcome = run.outcome
    assert outcome is not None and outcome.kind == "equilibrium"
    assert outcome.stability == "stable"
    (stable,) = find_equilibria(case).stable
    assert _same_state(outcome.state, np.array(stable.coordinates))
    assert outcome.max_real_eigenvalue == pytest.approx(stable.stability.max_real, rel=1e-8)


def test_rest_near_an_unstable_equilibrium_is_said() -> None:
    """Started on an unstable equilibrium the run rests (its departure grows from round-off):
    the outcome is that equilibrium, unstable, and the message says it will leave."""
    case = reference_case()
    unstable = next(e for e in find_equilibria(case) if e.stability.label == "unstable")
    y0 = np.concatenate([unstable.coordinates, np.zeros(7)])
    run = simulate(case, 3.0, initial=y0)
    assert run.outcome is not None and run.outcome.stability == "unstable"
    assert "UNSTABLE" in run.message
    assert run.outcome.max_real_eigenvalue == pytest.approx(unstable.stability.max_real, rel=1e-8)


def test_a_short_run_is_not_settled_and_the_json_has_the_outcome() -> None:
    runner = CliRunner()
    result = runner.invoke(app, ["simulate", "examples/reference.toml", "--t-end", "0.5", "--json"])
    assert result.exit_code == 0
    outcome = json.loads(result.stdout)["outcome"]
    assert outcome["kind"] == "not_settled"


def test_until_settled_goes_on_to_a_verdict() -> None:
    """2 s from 30°/75° is not settled; extended to at most 60 s it rests on the stable
    state, at the state a single 60 s run reaches (to 1e-9 m, 1e-7 rad), in one trajectory."""
    from ballbalancer.transient import simulate_until_settled

    case = reference_case()
    start = {"beta": np.radians([30.0, 75.0])}
    assert simulate(case, 2.0, initial=start).outcome.kind == "not_settled"  # type: ignore[union-attr]
    run = simulate_until_settled(case, 2.0, 60.0, initial=start, samples=201)
    assert run.outcome is not None and run.outcome.stability == "stable"
    assert "until settled" in run.message and 8.0 < run.t_final < 60.0
    assert np.all(np.diff(run.times) > 0) and len(run.times) == len(run.states)
    single = simulate(case, run.t_final, initial=start)
    assert _same_state(run.final_state[:7], single.final_state[:7])
    runner = CliRunner()
    args = ["simulate", "examples/reference.toml", "--t-end", "2", "--until-settled", "60"]
    result = runner.invoke(app, [*args, "--initial", "beta=30 deg,75 deg", "--json"])
    assert result.exit_code == 0
    assert json.loads(result.stdout)["outcome"]["stability"] == "stable"


def test_a_run_that_ends_circulating_is_periodic_two_ways() -> None:
    """θ = 0 at 0.97 ω_c (below the supercritical Hopf point of the balanced state, with no
    stable equilibrium): the balls circulate, one turn back per period. The Poincaré returns
    of a probe run and single shooting give the same period to 1e-8; the orbit is stable
    (the run converged to it), one Floquet multiplier is 1 to 1e-10 (the monodromy of the
    variational equations) and the others are inside the unit circle."""
    from ballbalancer.transient import refine_outcome

    planar = reference_case().with_overrides({"balancer.tilt": 0.0})
    case = planar.with_overrides({"operation.speed": 0.97 * planar.critical_speed})
    balanced = min(find_equilibria(case), key=lambda e: e.whirl_radius)
    assert balanced.stability.label == "unstable"
    y0 = np.concatenate([balanced.coordinates, np.zeros(7)])
    y0[5] += 0.01
    run = simulate(case, 1000.0, initial=y0, samples=20001)
    assert run.outcome is not None and run.outcome.kind == "periodic"
    refined = refine_outcome(run)
    assert refined is not None and refined.stability == "stable"
    assert refined.period == pytest.approx(run.outcome.period, rel=1e-8)
    moduli = np.abs(refined.multipliers)
    assert abs(moduli[0] - 1) < 1e-10 and moduli[1] < 1
    assert json.dumps(refined.to_dict())
    rates = refined.ball_drift_rates  # circulating: one turn back per period, each ball
    assert rates is not None
    np.testing.assert_allclose(rates, -2 * np.pi / refined.period, rtol=1e-12)
    assert 0 < refined.mean_whirl <= refined.max_whirl < 1e-2


def test_until_settled_needs_a_limit_past_t_end() -> None:
    result = CliRunner().invoke(
        app, ["simulate", "examples/reference.toml", "--t-end", "5", "--until-settled", "1"]
    )
    assert result.exit_code == 2 and "until-settled limit = 1.0 s" in result.stderr
    assert "Traceback" not in result.output


def test_a_motor_run_ending_on_a_limit_cycle_is_periodic_with_its_multipliers() -> None:
    """The reference rotor driven by a DC motor of free speed 95 rad/s, below its Hopf point
    (99.9 rad/s): the balanced state is unstable there, and the run ends on a limit cycle of
    z = (q, q̇, ω) where both balls circulate once a period against the rotor and the speed
    swings between 83 and 89 rad/s.  The verdict is periodic (from the run's Poincaré
    returns); refined by Newton on differences of the driven flow, the period agrees with
    the returns' to 1e-5 and one period from the orbit's state comes back to it to 1e-9 of
    the scales; the orbit is stable, the trivial multiplier 1 to 1e-5 and the others below
    1e-3; each ball drifts −2π/T."""
    from ballbalancer import Case
    from ballbalancer.transient import refine_outcome
    from ballbalancer.transient._driven import driven_flow, driven_scales, driven_state

    data = reference_case().to_dict()
    data["drive"] = {"type": "motor", "torque_at_zero_speed": 0.095, "torque_slope": 1e-3,
                     "inertia": 1e-3, "start_speed": 95.0}  # fmt: skip
    case = Case.from_dict(data)
    run = simulate(case, 300.0, initial={"beta": [0.3, 2.0]}, samples=3001)
    assert run.outcome is not None and run.outcome.kind == "periodic", run.outcome
    assert "swings between" in run.outcome.message
    refined = refine_outcome(run)
    assert refined is not None and refined.stability == "stable"
    period = refined.period
    assert 29.0 < period < 31.0 and period == pytest.approx(run.outcome.period, rel=1e-5)
    modulus = np.abs(refined.multipliers)
    assert np.abs(refined.multipliers - 1).min() < 1e-5 and np.sort(modulus)[-2] < 1e-3
    np.testing.assert_allclose(refined.ball_drift_rates, -2 * np.pi / period, rtol=1e-9)
    z = np.array(refined.state)
    lap = driven_state(driven_flow(case, run.options)(z, period, 2))
    gap = lap - z
    gap[5:7] -= 2 * np.pi * np.round(gap[5:7] / (2 * np.pi))
    assert np.abs(gap / driven_scales(case, float(z[-1]))).max() < 1e-9
    assert refined.to_dict()["floquet_multipliers"]


def test_a_horizontal_rotor_whose_balls_circulate_ends_quasi_periodic() -> None:
    """The reference rotor at 95 rad/s, horizontal (1 m/s² of transverse gravity: the
    equations depend on the spin angle): its balls circulate, so the motion has the
    forcing's period and the circulation's.  Its stroboscopic points (φ ≡ 0) repeat with no
    period up to 8·2π/ω, and the largest Lyapunov exponent is zero (|λ₁| below the 0.01 /s
    resolution of 1000 s): quasi-periodic."""
    from ballbalancer.transient import refine_outcome

    case = reference_case().with_overrides(
        {
            "operation.speed": 95.0,
            "environment.gravity": 1.0,
            "environment.gravity_direction": "transverse",
        }  # fmt: skip
    )
    run = simulate(case, 200.0, initial={"beta": [0.3, 2.0]}, samples=4001)
    assert run.outcome is not None and run.outcome.kind == "not_settled"
    assert "stroboscopic points" in run.outcome.message
    refined = refine_outcome(run)
    assert refined is not None and refined.kind == "quasi-periodic", refined.message
    assert abs(refined.lyapunov) < 0.01


def test_the_order_of_a_subharmonic_is_the_least_period_of_its_points() -> None:
    """Stroboscopic points that cycle through three states (a ball turning by 2π each
    cycle) have order 3; points that drift have none; a fixed point has order 1."""
    from ballbalancer.transient._stroboscopic import subharmonic_order

    rng = np.random.default_rng(3)
    three = rng.normal(size=(3, 14))
    points = np.concatenate([three + [[0] * 5 + [2 * np.pi * k, 0] + [0] * 7] for k in range(8)])
    scale = np.ones(14)
    assert subharmonic_order(points, scale, 7) == 3
    assert subharmonic_order(np.repeat(three[:1], 24, axis=0), scale, 7) == 1
    drifting = three[0] + np.outer(np.arange(24) * 0.1, np.ones(14))
    assert subharmonic_order(drifting, scale, 7) is None

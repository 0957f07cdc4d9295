"""``cycles_at`` / ``ballbalancer cycles CASE`` (issue 13): every periodic orbit at a
case's own parameters, found three ways — transients from a lattice of ball positions, the
cycle branch of a Hopf point continued to the speed, and the cycles of nearby speeds
continued to it.

The reference rotor at 99.8 rad/s, just below its supercritical Hopf point (99.895 rad/s):
every lattice run ends on an orbit where both balls circulate (period 3.18 s), which the
transients of 96.8 rad/s also reach, continued to 99.8 rad/s; the small stable oscillation
of the balls born at the Hopf point (period 6.79 s, no drift) is reached by none of the
lattice runs, only along its branch; and a slower unstable circulation (8.14 s, one turn
back a period) is found only from 102.8 rad/s, where runs end on it, continued down.

At 102 rad/s the fast circulating orbit is unstable (it lost its stability at a pitchfork
of cycles at 101.07 rad/s, where the two balls stop moving alike): no run ends on it, and
only the cycle that the runs at 98.94 rad/s end on, continued to 102 rad/s, finds it.  Four
of the six lattice runs end on the stable slow circulation (8.32 s), which crosses the
Poincaré section twice a period (its halves are mirror images, the balls exchanged): its
returns repeat every second one, and collocation gives its period to 1e-10.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import reference_case
from ballbalancer.cli import app
from ballbalancer.transient import (
    SpeedProfile,
    ball_lattice_states,
    continue_cycle,
    cycles_at,
    refine_outcome,
    simulate,
)


@pytest.fixture(scope="module")
def near_hopf():
    case = reference_case().with_overrides({"operation.speed": 99.8})
    return case, cycles_at(case, starts=4)


def test_three_ways_find_all_three_cycles(near_hopf) -> None:
    """Three cycles: the circulating one (by the transients and from the lower nearby
    speed), the Hopf oscillation (by its branch only), both stable, and the slow unstable
    circulation (from the upper nearby speed only); each has one multiplier 1 to 1e-8; the
    ball drift rates tell circulating (whole turns a period) from oscillating balls."""
    _, found = near_hopf
    assert found.status.name == "successful", found.message
    assert len(found.cycles) == 3 and found.runs == (6, 0, 0)
    circulating, oscillating, slow = sorted(found.cycles, key=lambda c: c.period)
    how = dict(zip((c.period for c in found.cycles), found.found_by, strict=True))
    assert set(how[circulating.period]) == {"transients", "nearby 96.806 rad/s"}
    assert how[oscillating.period] == ("hopf 99.895179 rad/s",)
    assert how[slow.period] == ("nearby 102.794 rad/s",)
    for cycle in found.cycles:
        assert np.abs(cycle.multipliers - 1.0).min() < 1e-8
    assert [c.stability for c in (circulating, oscillating, slow)] == ["stable"] * 2 + ["unstable"]
    assert abs(slow.multipliers[0]) == pytest.approx(3.9476, rel=1e-3)
    np.testing.assert_allclose(circulating.ball_drift_rates, -2 * np.pi / circulating.period)
    np.testing.assert_allclose(slow.ball_drift_rates, -2 * np.pi / slow.period)
    np.testing.assert_allclose(oscillating.ball_drift_rates, 0.0, atol=1e-12)
    assert circulating.period == pytest.approx(3.18396326, rel=1e-8)
    assert oscillating.period == pytest.approx(6.78727463, rel=1e-8)
    assert slow.period == pytest.approx(8.13637847, rel=1e-8)


def test_the_hopf_cycle_agrees_with_collocation_and_a_long_transient(near_hopf) -> None:
    """Independent checks of the cycle traced from the Hopf point by shooting: collocation
    at 99.8 rad/s from its state gives its period to 1e-8, and a 300 s run started off it
    (1e-3 rad on a ball) ends on it: the run's Poincaré return, refined, has its period to
    1e-8 — it is stable, as its multipliers say."""
    case, found = near_hopf
    pairs = zip(found.cycles, found.found_by, strict=True)
    (cycle,) = (c for c, how in pairs if how[0].startswith("hopf"))
    collocated = continue_cycle(
        case,
        "operation.speed",
        np.array(cycle.state),
        cycle.period,
        to=100.0,
        points=1,
        method="collocation",
    )
    assert collocated.status.name == "successful"
    assert collocated.periods[0] == pytest.approx(cycle.period, rel=1e-8)
    start = np.array(cycle.state)
    start[5] += 1e-3
    run = simulate(case, 300.0, initial=start, profile=SpeedProfile.constant(99.8))
    refined = refine_outcome(run)
    assert refined is not None and refined.kind == "periodic"
    assert refined.period == pytest.approx(cycle.period, rel=1e-8)


@pytest.fixture(scope="module")
def past_the_pitchfork():
    case = reference_case().with_overrides({"operation.speed": 102.0})
    return case, cycles_at(case, starts=4, window=0.0)


def test_an_unstable_cycle_is_found_from_a_nearby_speed(past_the_pitchfork) -> None:
    """Of the two cycles at 102 rad/s the fast one is unstable (a multiplier 1.91 > 1),
    found only by continuing the cycle of 98.94 rad/s; four runs end on the slow one,
    stable; each has one multiplier 1 to 1e-8."""
    _, found = past_the_pitchfork
    fast, slow = found.cycles
    assert found.found_by == (("nearby 98.94 rad/s",), ("transients",))
    assert found.runs == (0, 4) and found.other_ends == {"equilibrium": 2}
    assert fast.stability == "unstable" and slow.stability == "stable"
    for cycle in found.cycles:
        assert np.abs(cycle.multipliers - 1.0).min() < 1e-8
    assert abs(fast.multipliers[0]) == pytest.approx(1.9106, rel=1e-3)
    assert fast.period == pytest.approx(2.97068384, rel=1e-8)
    assert slow.period == pytest.approx(8.32322297, rel=1e-8)


def test_the_runs_end_on_an_orbit_crossing_the_section_twice(past_the_pitchfork) -> None:
    """The slow circulation at 102 rad/s crosses x_c = its mean upwards twice a period,
    so its returns repeat every second one; collocation from its state gives its period
    to 1e-10 (an independent method)."""
    from ballbalancer.transient import section_returns

    case, found = past_the_pitchfork
    slow = found.cycles[1]
    lap = simulate(case, 3 * slow.period, initial=np.array(slow.state), samples=30001,
                   profile=SpeedProfile.constant(102.0), outcome=False)  # fmt: skip
    returns = section_returns(np.asarray(lap.times), np.asarray(lap.states))
    assert len(returns) == 6
    assert "every 2" in simulate(case, 200.0, initial=np.array(slow.state)).outcome.message
    collocated = continue_cycle(case, "operation.speed", np.array(slow.state), slow.period,
                                to=103.0, points=1, method="collocation")  # fmt: skip
    assert collocated.periods[0] == pytest.approx(slow.period, rel=1e-10)


def test_a_run_started_near_the_unstable_cycle_leaves_it(past_the_pitchfork) -> None:
    """Independent check of its stability: a run from the cycle with ball 2 moved by
    1e-7 rad parts from a run from the cycle itself by the monodromy's growth, ten
    periods later (|Φ¹⁰δ| / |δ| = 650 for the multiplier 1.91), to 1 %."""
    from ballbalancer.transient import OrbitFlow

    case, found = past_the_pitchfork
    cycle = found.cycles[0]
    flow = OrbitFlow(case)
    start = np.array(cycle.state)
    push = np.zeros(len(start))
    push[6] = 1e-7
    on = flow.end(start, 10 * cycle.period)
    off = flow.end(start + push, 10 * cycle.period)
    monodromy = flow.variational(start, cycle.period)[1]
    predicted = np.linalg.matrix_power(monodromy, 10) @ push
    apart = (off - on) / flow.scale
    assert np.linalg.norm(apart) / np.linalg.norm(push / flow.scale) > 100
    np.testing.assert_allclose(
        np.linalg.norm(apart), np.linalg.norm(predicted / flow.scale), rtol=1e-2
    )


def test_the_ball_lattice_keeps_one_of_each_exchange() -> None:
    """k angles per track with C(k, 2) ≥ the count asked for; of two identical balls only
    the placings in increasing order, never on one spot: 4 asked, k = 4, six placings."""
    case = reference_case()
    starts = ball_lattice_states(case, 4)
    assert starts.shape == (6, 2 * case.layout.size)
    assert np.all(np.diff(starts[:, 5:7], axis=1) > 0)
    assert np.all(starts[:, :5] == 0) and np.all(starts[:, 7:] == 0)
    assert ball_lattice_states(case, 16).shape[0] == 21  # k = 7


def test_cycles_command_lists_the_ways(tmp_path) -> None:
    """``cycles CASE --ways transients --json`` gives the contract with ``found_by``; bad
    --ways, --nearby and --window values are refused with exit status 2."""
    path = tmp_path / "planar.toml"
    base = reference_case().with_overrides({"balancer.tilt": 0.0})
    path.write_text(base.with_overrides({"operation.speed": 0.97 * base.critical_speed}).to_toml())
    runner = CliRunner()
    args = ["cycles", str(path), "--starts", "2"]
    figure = tmp_path / "floquet.svg"
    result = runner.invoke(app, [*args, "--ways", "transients", "--json", "--plot", str(figure)])
    assert result.exit_code == 0, result.output
    assert "<svg" in figure.read_text()
    data = json.loads(result.stdout)
    (cycle,) = data["cycles"]
    assert cycle["found_by"] == ["transients"] and data["status"] == "successful"
    for bad in (["--ways", "hopf,guess"], ["--nearby", "0.03,x"], ["--window", "1.5"]):
        refused = runner.invoke(app, [*args, *bad])
        assert refused.exit_code == 2, bad
        assert bad[0] in refused.stderr


def test_the_circulating_branch_loses_stability_at_a_pitchfork(near_hopf) -> None:
    """The circulating cycle of 99.8 rad/s continued by shooting to 102 rad/s: stable, then
    unstable past a real multiplier through +1 at 101.07 rad/s where the speed goes on
    rising — a branch point (pitchfork of cycles), not a fold; at 102 rad/s it is the
    cycle the nearby speed found, to 1e-9 in period."""
    case, found = near_hopf
    circulating = min(found.cycles, key=lambda c: c.period)
    branch = continue_cycle(
        case,
        "operation.speed",
        np.array(circulating.state),
        circulating.period,
        to=102.0,
        points=40,
        step=1e-2,
        land=True,
    )
    assert branch.status.name == "successful" and branch.values[-1] == pytest.approx(102.0)
    assert branch.folds == ()
    ((where, kind),) = branch.crossings
    assert kind == "branch-point" and where == pytest.approx(101.07, abs=0.2)
    assert branch.stability[0] == "stable" and branch.stability[-1] == "unstable"
    assert branch.periods[-1] == pytest.approx(2.970683836, rel=1e-9)


def test_a_hopf_branch_tending_to_a_homoclinic_orbit_stops_short_of_the_speed() -> None:
    """The reference rotor's Hopf branch (oscillating balls) tends to a homoclinic orbit:
    followed for 40 cycles towards 95 rad/s it reaches only 99.7266 rad/s, the period
    6.03 → 8.58 s, and μ − μ_h = C e^{−λT} fits its last cycles with μ_h = 99.7085 rad/s,
    λ = 0.93 /s.  Traced to 95 rad/s (as ``cycles_at`` does), it stops within 10 cycles
    and names μ_h within 0.02 rad/s of that.  Traced to 99.8 rad/s, on the near side of
    μ_h, it lands there (the test above finds that cycle)."""
    from ballbalancer.analysis import continuation
    from ballbalancer.transient import hopf_cycle_branch
    from ballbalancer.transient._cycle_shooting import shooting_branch

    case = reference_case()
    hopf = next(b for b in continuation(case, "operation.speed", 90, 110).bifurcations)
    branch = hopf_cycle_branch(case, "operation.speed", hopf, points=4, first=1e-3, growth=2.0)
    at = case.with_overrides({"operation.speed": float(branch.values[-1])})
    before = (branch.states[-2], float(branch.periods[-2]), float(branch.values[-2]))
    longest = 2 * 2 * np.pi / hopf.frequency
    for to, reached in ((95.0, False), (99.8, True)):
        traced = shooting_branch(at, "operation.speed", branch.states[-1],
                                 float(branch.periods[-1]), to=to, points=40, step=1e-2,
                                 land=True, before=before, max_period=longest)  # fmt: skip
        assert bool(traced.values[-1] == pytest.approx(to, rel=1e-12)) is reached
        if not reached:
            assert len(traced) <= 10 and "towards a homoclinic orbit" in traced.message
            limit = float(traced.message.split("≈ ")[1].split(" ")[0])
            assert limit == pytest.approx(99.7085, abs=0.02)

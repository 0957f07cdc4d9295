"""The stability of a periodic orbit from perturbed transients (issue 13, part 4: what a run
with ball contact or rolling friction ends on, where the flow has no variational
equations): checked against the Floquet multipliers of shooting on a smooth case, then used
on touching balls."""

from __future__ import annotations

import numpy as np
import pytest

from ballbalancer import reference_case
from ballbalancer.analysis import continuation
from ballbalancer.transient import (
    SpeedProfile,
    hopf_cycle_branch,
    refine_outcome,
    shoot_orbit,
    simulate,
    state_scales,
)
from ballbalancer.transient._cycle_shooting import shooting_branch
from ballbalancer.transient._perturbed import perturbed_stability


def test_perturbed_runs_measure_the_floquet_multiplier_of_shooting() -> None:
    """The reference rotor's oscillating cycles near its Hopf point (99.895 rad/s): at
    99.85 and 99.8 rad/s shooting gives the largest nontrivial multiplier 0.9354 and 0.8516;
    the perturbed runs' contraction ρ a period is the same to 2 % (measured 0.1 % and
    0.5 %), and both cycles are stable."""
    case = reference_case()
    hopf = next(b for b in continuation(case, "operation.speed", 90, 110).bifurcations)
    branch = hopf_cycle_branch(case, "operation.speed", hopf, points=4, first=1e-3, growth=2.0)
    at = case.with_overrides({"operation.speed": float(branch.values[-1])})
    before = (branch.states[-2], float(branch.periods[-2]), float(branch.values[-2]))
    for speed in (99.85, 99.8):
        traced = shooting_branch(at, "operation.speed", branch.states[-1],
                                 float(branch.periods[-1]), to=speed, points=40, step=1e-2,
                                 land=True, before=before)  # fmt: skip
        here = case.with_overrides({"operation.speed": speed})
        orbit = shoot_orbit(here, traced.states[-1], float(traced.periods[-1]))
        assert orbit is not None
        second = float(np.sort(np.abs(orbit.multipliers))[-2])
        profile = SpeedProfile.constant(speed)

        def flow(z, duration, samples, here=here, profile=profile):
            run = simulate(here, duration, initial=z, profile=profile, samples=samples)
            return np.asarray(run.times), np.asarray(run.states)

        found = perturbed_stability(flow, orbit.state, orbit.period,
                                    state_scales(here, speed), 7, np.arange(14))  # fmt: skip
        assert found.stability == "stable" and 0.8 < second < 0.95
        assert found.rate == pytest.approx(second, rel=2e-2)


def test_touching_balls_that_circulate_together_end_on_a_stable_cycle() -> None:
    """Balls of 5 mm radius on the reference rotor at 95 rad/s (below its Hopf point) come
    together and circulate as a touching pair, 11.48° apart (2 asin(r/R)): the run's
    verdict is periodic (period 4.958 s), refined stable by perturbed runs, both balls
    drifting alike; the message says why there are no Floquet multipliers."""
    case = reference_case().with_overrides(
        {"operation.speed": 95.0, "balancer.ball_radius": "5 mm"}
    )
    run = simulate(case, 200.0, initial={"beta": [0.3, 2.0]}, samples=2001)
    assert run.outcome is not None and run.outcome.kind == "periodic"
    apart = np.degrees((run.states[-1, 6] - run.states[-1, 5]) % (2 * np.pi))
    assert apart == pytest.approx(np.degrees(2 * np.arcsin(0.1)), abs=1e-3)
    refined = refine_outcome(run)
    assert refined is not None and refined.stability == "stable"
    assert refined.period == pytest.approx(4.958, abs=2e-3)
    assert "no Floquet multipliers with contact" in refined.message
    drift = refined.ball_drift_rates
    assert drift is not None and drift[0] == drift[1] < 0
    assert refined.to_dict()["stability"] == "stable"

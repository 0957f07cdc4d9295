"""`find_cycles` / `ballbalancer cycles` (issue 13): the periodic orbits runs end on, each
refined by shooting, checked against the Poincaré returns of the run and its stability
against a long transient.

Planar reference rotor at 0.97 ω_c (below the supercritical Hopf point of the balanced
state): every run ends on one stable orbit where both balls circulate, one turn back per
4.3436655 s (tests/test_outcome.py; probe and shooting agree to 1e-10 there).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import reference_case, simulate
from ballbalancer.cli import app
from ballbalancer.transient import SpeedProfile, find_cycles

PERIOD = 4.3436655


@pytest.fixture(scope="module")
def planar():
    base = reference_case().with_overrides({"balancer.tilt": 0.0})
    return base.with_overrides({"operation.speed": 0.97 * base.critical_speed})


@pytest.fixture(scope="module")
def found(planar):
    return find_cycles(planar, starts=4, limit=400.0)


def test_every_run_ends_on_the_one_circulating_orbit(found) -> None:
    assert found.status.name == "successful" and len(found.cycles) == 1
    (orbit,) = found.cycles
    assert found.runs == (4,)
    assert orbit.period == pytest.approx(PERIOD, rel=1e-7)
    assert orbit.stability == "stable"
    trivial = np.min(np.abs(orbit.multipliers - 1.0))
    assert trivial < 1e-10  # (the variational equations' monodromy: 3e-12 here)
    np.testing.assert_allclose(orbit.ball_drift_rates, -2 * math.pi / orbit.period, rtol=1e-6)
    assert "attracting orbits only" in found.message


def test_the_orbit_is_a_fixed_point_of_a_long_transient(found, planar) -> None:
    """Independent check: from the orbit's state, 20 periods later the run is back on it
    (the stable orbit attracts; rotor state to 1e-9 m, balls to 1e-6 rad modulo turns)."""
    (orbit,) = found.cycles
    speed = planar.operation.speed
    later = simulate(
        planar,
        20 * orbit.period,
        initial=np.array(orbit.state),
        profile=SpeedProfile.constant(speed),
        samples=2,
        options=None,
    ).final_state
    start = np.array(orbit.state)
    assert np.abs(later[:5] - start[:5]).max() < 1e-9
    turns = (later[5:7] - start[5:7]) / (2 * math.pi)
    assert np.abs(turns - np.round(turns)).max() * 2 * math.pi < 1e-6


def test_cycles_command_json(planar, tmp_path) -> None:
    case = tmp_path / "planar.toml"
    case.write_text(planar.to_toml())
    result = CliRunner().invoke(
        app, ["cycles", str(case), "--starts", "2", "--ways", "transients,nearby", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    (cycle,) = data["cycles"]
    assert set(cycle) >= {
        "period",
        "floquet_multipliers",
        "stability",
        "max_whirl",
        "mean_whirl",
        "ball_drift_rates",
        "state",
    }
    assert cycle["period"] == pytest.approx(PERIOD, rel=1e-7)
    assert cycle["found_by"] == ["transients", "nearby 93.162982 rad/s", "nearby 98.925641 rad/s"]
    assert set(cycle["state"]) >= {"x_c", "gamma2", "beta", "beta_d", "x_c_d"}
    bad = CliRunner().invoke(app, ["cycles", str(case), "--starts", "0"])
    assert bad.exit_code == 2 and "--starts" in bad.stderr


def test_runs_ending_at_rest_are_counted_by_verdict_whatever_the_threads() -> None:
    """At 3 ω_c the balanced state is the only attractor (tests/test_basins.py): every run
    rests on it, no cycle is found, and the message counts the runs by how they ended and
    names the kind of starts.  The threads only share the runs out: one or two give the
    same ends."""
    from ballbalancer.transient import BasinOptions, random_starts
    from ballbalancer.transient._cycles import transient_cycles

    case = reference_case()
    options = BasinOptions(samples=4, limit=100.0)
    starts = random_starts(case, options)
    one = transient_cycles(case, starts, options, "random", workers=1)
    two = transient_cycles(case, starts, options, "random", workers=2)
    for found in (one, two):
        assert found.cycles == () and found.other_ends == {"equilibrium": 4}
        assert found.message == "0 periodic orbits from 4 random starts (4 ended equilibrium)"

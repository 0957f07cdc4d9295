"""Balancer design for a speed band (issue 14): ``design`` and ``ballbalancer design``.

At θ = 0 a stable balanced state exists above the critical speed iff the balls can cancel
the unbalance, n m_b R ≥ m ε (the planar balancer's capacity; Thearle 1950, Jinnouchi et
al. 1993): the lightest design that balances the reference rotor (m = 1 kg, ε = 0.5 mm,
R = 50 mm, two balls) over 1.5–3 ω_c has m_b = m ε/(n R) = 5 g.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import reference_case
from ballbalancer.analysis import DesignVariable, design
from ballbalancer.cli import app

PLANAR = reference_case().with_overrides({"balancer.tilt": 0.0})
BAND = np.linspace(1.5, 3.0, 4) * PLANAR.critical_speed


def test_the_lightest_planar_balancer_is_at_its_capacity() -> None:
    """Objective ``mass`` with a strict balance (whirl ≤ 1e-3 ε): m_b = m ε/(n R) to 1 %,
    approached from the heavy side (every lighter design leaves a whirl)."""
    capacity = PLANAR.rotor.mass * PLANAR.rotor.eccentricity / (2 * PLANAR.planes[0].track_radius)
    found = design(
        PLANAR,
        [DesignVariable("balancer.ball_mass", 1e-3, 50e-3)],
        BAND,
        objective="mass",
        limit=1e-3 * PLANAR.rotor.eccentricity,
    )
    assert found.status.name == "successful" and found.best is not None
    best = found.best.values["balancer.ball_mass"]
    assert best == pytest.approx(capacity, rel=1e-2)
    assert found.objective == pytest.approx(2 * best)
    lighter = [p for p in found.pareto if p.ball_mass < found.best.ball_mass * (1 - 1e-3)]
    assert not lighter  # the front starts at the lightest feasible design


def test_the_front_trades_ball_mass_for_whirl() -> None:
    """The skew-mounted reference, ball mass and count varied, least worst whirl: the
    Pareto front runs from light to heavy with ever less whirl, every point feasible, and
    the best design is on it (it has the least whirl)."""
    found = design(
        reference_case(),
        [
            DesignVariable("balancer.ball_mass", 5e-3, 50e-3),
            DesignVariable("balancer.balls", 2, 3, integer=True),
        ],
        BAND,
        maxiter=8,
    )
    assert found.best is not None and found.best.feasible
    front = found.pareto
    assert len(front) >= 3
    assert all(p.feasible for p in front)
    assert np.all(np.diff([p.ball_mass for p in front]) > 0)
    assert np.all(np.diff([p.whirl for p in front]) < 0)
    assert found.best.whirl == pytest.approx(front[-1].whirl)
    assert isinstance(found.best.values["balancer.balls"], int)


def test_following_the_states_across_the_band_equals_a_search_at_every_speed() -> None:
    """The design's worst whirl, from stable states followed by Newton across the band,
    equals the least whirl of a stable state that a full search finds at every band speed,
    to 1e-9, on each design of the Pareto front (skewed track: θ = 3°, so no families)."""
    from ballbalancer import find_equilibria
    from ballbalancer.analysis import station_whirl

    case = reference_case().with_overrides({"balancer.tilt": "3 deg"})
    band = np.linspace(1.5, 3.0, 4) * case.critical_speed
    variables = [
        DesignVariable("balancer.ball_mass", 5e-3, 200e-3),
        DesignVariable("balancer.balls", 2, 4, integer=True),
    ]
    found = design(case, variables, band, maxiter=4, popsize=5)
    assert len(found.pareto) >= 3
    for point in found.pareto:
        built = case.with_overrides(
            {
                "balancer.ball_mass": point.values["balancer.ball_mass"],
                "balancer.balls": int(point.values["balancer.balls"]),
            }
        )
        worst = 0.0
        for speed in band:
            at = built.at_speed(float(speed))
            stable = [e for e in find_equilibria(at).equilibria if e.stability.label == "stable"]
            worst = max(worst, min(station_whirl(at, e.coordinates) for e in stable))
        assert point.whirl == pytest.approx(worst, rel=1e-9), point.values


def test_design_command(tmp_path) -> None:
    """``design --json`` gives the contract (``best`` maps registry keys to SI values);
    bad --vary, --objective and --band values are refused with exit status 2."""
    runner = CliRunner()
    args = ["design", "examples/reference.toml", "--band", "1500 rpm:2500 rpm", "--maxiter", "3"]
    figure = tmp_path / "pareto.png"
    result = runner.invoke(
        app, [*args, "--vary", "balancer.ball_mass=5 g:50 g", "--json", "--plot", str(figure)]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) >= {"best", "objective", "pareto", "status", "message"}
    assert 5e-3 <= data["best"]["balancer.ball_mass"] <= 50e-3
    assert figure.stat().st_size > 10_000
    for bad in (
        ["--vary", "balancer.ball_mass"],
        ["--vary", "balancer.ball_mass=5 g:5 m"],
        ["--vary", "balancer.ball_mass=1..3"],
        ["--vary", "balancer.ball_mass=5 g:50 g", "--objective", "cost"],
    ):
        refused = runner.invoke(app, [*args, *bad])
        assert refused.exit_code == 2, (bad, refused.output)
        assert "Traceback" not in refused.output
    reversed_band = runner.invoke(
        app,
        [
            "design",
            "examples/reference.toml",
            "--band",
            "2500 rpm:1500 rpm",
            "--vary",
            "balancer.ball_mass=5 g:50 g",
        ],
    )
    assert reversed_band.exit_code == 2 and "--band" in reversed_band.stderr

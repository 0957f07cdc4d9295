"""Two-parameter curves of fold and Hopf points, continued on their defining systems
(``analysis._codim2``), checked against one-parameter continuation at fixed values of the
second parameter, and their codimension-two points against the spectrum there."""

from __future__ import annotations

import numpy as np
import pytest

from ballbalancer import continuation, reference_case
from ballbalancer.analysis import bifurcation_curve

SPEED = "operation.speed"


@pytest.fixture(scope="module")
def points():
    """The reference rotor's fold (83.6 rad/s) and Hopf (99.9 rad/s) points in speed."""
    found = continuation(reference_case(), SPEED, 50, 110).bifurcations
    return {b.type: b for b in found if b.type in ("fold", "hopf")}


def one_parameter(key: str, value: float, kind: str, low: float, high: float):
    case = reference_case().with_overrides({key: value})
    return [b for b in continuation(case, SPEED, low, high).bifurcations if b.type == kind]


def test_hopf_curve_passes_through_the_one_parameter_hopf_points(points) -> None:
    """The Hopf curve in (ω, c_b) passes through the Hopf points that continuation in ω
    finds at 10 values of c_b, to 1e-8 (relative; measured 5e-11), with their crossing
    frequencies and the sign of their first Lyapunov coefficient."""
    values = np.linspace(0.012, 0.03, 10)
    curve = bifurcation_curve(
        reference_case(), (SPEED, "balancer.ball_damping"), points["hopf"], to=0.03, values=values
    )
    assert curve.status.name == "successful" and curve.kind == "hopf"
    for value in values:
        k = int(np.argmin(np.abs(curve.second - value)))
        assert curve.second[k] == pytest.approx(value, rel=1e-14)
        (hopf,) = one_parameter("balancer.ball_damping", float(value), "hopf", 95, 105)
        assert curve.first[k] == pytest.approx(hopf.parameter, rel=1e-8)
        assert curve.frequency[k] == pytest.approx(hopf.frequency, rel=1e-6)
        assert np.sign(curve.lyapunov[k]) == np.sign(hopf.lyapunov) == -1


def test_fold_curve_passes_through_the_one_parameter_folds(points) -> None:
    """The fold curve in (ω, ε) passes through the folds that continuation in ω finds at
    five values of ε, to 1e-8."""
    values = np.array([0.55e-3, 0.6e-3, 0.7e-3, 0.8e-3, 0.9e-3])
    curve = bifurcation_curve(
        reference_case(), (SPEED, "rotor.eccentricity"), points["fold"], to=0.9e-3, values=values
    )
    assert curve.kind == "fold" and np.all(np.isnan(curve.frequency))
    for value in values:
        k = int(np.argmin(np.abs(curve.second - value)))
        folds = one_parameter("rotor.eccentricity", float(value), "fold", 50, 99)
        nearest = min(folds, key=lambda b: abs(b.parameter - curve.first[k]))
        assert curve.first[k] == pytest.approx(nearest.parameter, rel=1e-8)


def test_hopf_curve_ends_at_a_bogdanov_takens_point(points) -> None:
    """Towards the capacity ε = 2 m_b R / m = 1 mm the Hopf frequency falls to zero: the
    curve ends at a Bogdanov–Takens point, where the state matrix has a double zero
    eigenvalue (its two eigenvalues nearest zero within 5e-2 of the start's frequency,
    against 1.04 rad/s at the start)."""
    case = reference_case()
    curve = bifurcation_curve(case, (SPEED, "rotor.eccentricity"), points["hopf"], to=2e-3)
    (bt,) = [p for p in curve.special if p.type == "bogdanov_takens"]
    assert 0.99e-3 < bt.second < 1.0e-3
    at = case.with_overrides({SPEED: bt.first, "rotor.eccentricity": bt.second})
    from ballbalancer import compile_model

    model = compile_model(at.layout)
    values = np.linalg.eigvals(model.equilibrium_state_matrix(bt.state, at.parameter_vector()))
    nearest = np.sort(np.abs(values))[:2]
    assert nearest.max() < 5e-2 * points["hopf"].frequency


def test_generalized_hopf_point_separates_super_and_subcritical(points) -> None:
    """On the Hopf curve in (ω, c) the first Lyapunov coefficient changes sign at a
    generalized Hopf (Bautin) point: continuation in ω on either side of its support
    damping finds a supercritical and a subcritical Hopf point."""
    curve = bifurcation_curve(
        reference_case(), (SPEED, "support.damping"), points["hopf"], to=200.0
    )
    (gh,) = [p for p in curve.special if p.type == "generalized_hopf"]
    signs = []
    for damping in (0.95 * gh.second, 1.05 * gh.second):
        hopfs = one_parameter("support.damping", damping, "hopf", gh.first - 3, gh.first + 3)
        nearest = min(hopfs, key=lambda b: abs(b.parameter - gh.first))
        signs.append(np.sign(nearest.lyapunov))
    assert signs == [-1.0, 1.0]


def test_continue_second_prints_curves_and_draws_them(tmp_path) -> None:
    """``continue --second KEY=LOW:HIGH``: the JSON gains ``curves`` (each fold and Hopf
    point continued down to LOW and up to HIGH, landing on them); ``--plot`` draws them over
    a stability chart with units on both axes; malformed input is refused with exit 2 and
    nothing written."""
    import json

    from typer.testing import CliRunner

    from ballbalancer.cli import app
    from ballbalancer.plot import plot_bifurcation_curves
    from helpers import labels_have_units, not_blank, render_png

    runner = CliRunner()
    plot = tmp_path / "curves.png"
    args = ["continue", "examples/reference.toml", "--param", "operation.speed"]
    args += ["--from", "90", "--to", "110", "--second", "balancer.ball_damping=0.005:0.03"]
    result = runner.invoke(app, [*args, "--json", "--plot", str(plot), "--chart", "4"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    (low, high) = [c for c in data["curves"] if c["kind"] == "hopf"]
    assert low["second"][-1] == pytest.approx(0.005, rel=1e-12)
    assert high["second"][-1] == pytest.approx(0.03, rel=1e-12)
    assert low["keys"] == ["operation.speed", "balancer.ball_damping"]
    assert plot.stat().st_size > 10_000
    curve = bifurcation_curve(
        reference_case(), (SPEED, "balancer.ball_damping"), _hopf(), to=0.02, points=10
    )
    fig = plot_bifurcation_curves([curve])
    labels_have_units(fig)
    assert not_blank(render_png(fig))
    for bad, words in (
        (["--second", "balancer.ball_damping"], "write KEY=LOW:HIGH"),
        (["--second", "balancer.balls=1:3"], "cannot be continued"),
        (["--second", "balancer.ball_damping=0.03:0.01"], "LOW must be below HIGH"),
    ):
        refused = runner.invoke(app, [*args[:-2], *bad, "--plot", str(tmp_path / "x.png")])
        assert refused.exit_code == 2 and words in refused.output, refused.output
        assert not (tmp_path / "x.png").exists()
    alone = runner.invoke(app, [*args[:-2], "--plot", str(tmp_path / "x.png")])
    assert alone.exit_code == 2 and "give --second" in alone.output


def _hopf():
    found = continuation(reference_case(), SPEED, 90, 110).bifurcations
    return next(b for b in found if b.type == "hopf")


def test_fold_curvature_is_the_branch_curvature(points) -> None:
    """The fold's normal-form coefficient, whose zero is the cusp test: the curvature
    κ = −ψᵀE_qq(n, n)/ψᵀE_ω that a fold curve reports equals d²ω/dσ² of the one-parameter
    branch through the fold (σ along the unit null vector n of E_q in the scaled state),
    from a quadratic fit to the branch's points within |σ| < 0.05, to 1e-3 (measured
    1.4e-4, the fit's cubic term)."""
    from ballbalancer import compile_model
    from ballbalancer.analysis import scales_of

    case, fold = reference_case(), points["fold"]
    curve = bifurcation_curve(case, (SPEED, "rotor.eccentricity"), fold, to=0.6e-3, points=5)
    assert np.all(np.isnan(curve.lyapunov)) and np.all(np.isfinite(curve.curvature))
    scale = scales_of(case).variable
    at = case.with_overrides({SPEED: fold.parameter})
    jac = compile_model(case.layout).jacobian(fold.state, at.parameter_vector()) * scale
    null = np.linalg.svd(jac)[2][-1]
    branch = continuation(case, SPEED, 50, 110).branches[fold.branch]
    sigma = ((branch.states - fold.state) / scale) @ null
    near = np.abs(sigma) < 0.05
    assert near.sum() >= 8
    fitted = 2 * np.polyfit(sigma[near], branch.parameter[near] - fold.parameter, 2)[0]
    assert curve.curvature[0] == pytest.approx(fitted, rel=1e-3)
    assert curve.curvature[0] < 0  # the branch turns back below the fold's speed


def test_no_codimension_two_point_where_a_null_vector_flips_sign() -> None:
    """The fold curve from the reference rotor's 117.55 rad/s fold, continued in the track
    tilt θ to 0.5 rad, has no Bogdanov–Takens and no cusp point: its state matrix keeps one
    zero eigenvalue only (the next is 1e3 times larger at every point), and its curvature κ
    never changes sign. Before the null vectors were kept continuous along the curve, both
    were reported at (113.914 rad/s, 0.242 rad), where the bordered solve for ψ passes a
    pole and flips ψ's sign (and with it both test functions)."""
    from ballbalancer import compile_model

    case = reference_case()
    found = continuation(case, SPEED, 110, 120).bifurcations
    start = next(b for b in found if b.type == "fold")
    assert start.parameter == pytest.approx(117.5532, rel=1e-6)
    curve = bifurcation_curve(case, (SPEED, "balancer.tilt"), start, to=0.5, points=400)
    assert curve.second[-1] == pytest.approx(0.5, rel=1e-12)
    assert curve.special == ()
    assert np.all(curve.curvature > 0)
    model = compile_model(case.layout)
    for k in range(0, len(curve.first), 25):
        at = case.with_overrides({SPEED: curve.first[k], "balancer.tilt": curve.second[k]})
        values = np.sort(
            np.abs(
                np.linalg.eigvals(
                    model.equilibrium_state_matrix(curve.states[k], at.parameter_vector())
                )
            )
        )
        assert values[0] < 1e-3 * values[1], (k, values[:3])

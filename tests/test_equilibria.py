"""Every equilibrium and its stability: closed forms, invariants, completeness."""

import json
import math

import numpy as np
import pytest
import scipy.optimize
from typer.testing import CliRunner

from ballbalancer import RESULTS, Case, SearchOptions, find_equilibria, reference_case
from ballbalancer.analysis import canonical_states, cluster_roots, scaled_distances, scales_of
from ballbalancer.cli import app
from ballbalancer.compiled import compile_model
from planar_reference import balanced_max_real


def _check_every_equilibrium(found) -> None:
    assert found.status.success, found.message  # partial: some starts failed
    model = compile_model(found.case.n_balls, found.case.support.torsional_damping_frame)
    params = found.case.parameter_vector()
    scale = scales_of(found.case).residual
    for e in found:
        assert e.residual <= 1e-10
        assert np.max(np.abs(model.residual(e.coordinates, params)) / scale) <= 1e-10
        assert np.all(np.abs(e.d) <= 1e-12)  # d_i = 0 at every equilibrium, stable or not
        assert abs(e.coordinates[2]) <= 1e-15 * scales_of(found.case).length  # k z = 0


def test_reference_case() -> None:
    found = find_equilibria(reference_case())
    _check_every_equilibrium(found)
    assert [e.stability.label for e in found] == ["stable", "unstable", "unstable", "unstable"]
    stable = found.stable[0]
    # θ = 1°: a residual whirl remains (non-generic perfect balance), far below ε = 0.5 mm
    assert 1e-7 < stable.whirl_radius < 0.05 * 0.5e-3
    assert stable.balanced and not stable.degenerate
    assert stable.stability.n_unstable == 0 and stable.stability.max_real < 0


@pytest.mark.parametrize("psi", [0.0, 1.0, -2.5])
def test_planar_two_ball_closed_form(psi: float) -> None:
    """θ = 0: β = ψ + π ± arccos(mε / 2 m_b R), x = y = 0, γ = 0 — to round-off."""
    case = reference_case().with_overrides({"balancer.tilt": 0.0, "rotor.unbalance_angle": psi})
    found = find_equilibria(case)
    _check_every_equilibrium(found)
    balanced = [e for e in found if e.whirl_radius < 1e-12]
    assert len(balanced) == 1
    e = balanced[0]
    half = math.acos(1.0 * 0.5e-3 / (2 * 0.01 * 0.05))
    expected = np.sort(np.mod([psi + math.pi + half, psi + math.pi - half], 2 * math.pi))
    np.testing.assert_allclose(e.beta, expected, atol=1e-12)
    np.testing.assert_allclose(e.coordinates[:5], 0.0, atol=1e-15)
    assert e.stability.label == "stable"


def _balanced_max_real(case: Case, ratio: float) -> float:
    found = find_equilibria(case.with_overrides({"operation.speed": ratio * case.critical_speed}))
    (e,) = [e for e in found if e.whirl_radius < 1e-12]
    return e.stability.max_real


def _onset(max_real, low: float = 0.9, high: float = 3.0) -> float:
    assert max_real(low) > 0 > max_real(high)
    for _ in range(40):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if max_real(mid) > 0 else (low, mid)
    return high


@pytest.mark.parametrize(("ball_damping", "upper"), [(1e-3, 1.2), (1e-2, 1.01), (1e-1, 1.002)])
def test_planar_stability_onset(ball_damping: float, upper: float) -> None:
    """θ = 0: the balanced state turns stable just above ω_c = sqrt(k/M).

    The onset, by bisection on our eigenvalues, equals that of an independent planar
    Jeffcott + two-ball model (tests/planar_reference.py) to 1e-9; it lies above ω_c and
    approaches it as the ball damping grows (c_b = 1e-2 N m s is ζ_b = c_b/(m_b R² ω_c) ≈ 4;
    with ζ_b → 0 the onset moves up: 1.41 ω_c at c_b = 1e-4).
    """
    case = reference_case().with_overrides(
        {"balancer.tilt": 0.0, "balancer.ball_damping": ball_damping}
    )
    ours = _onset(lambda ratio: _balanced_max_real(case, ratio))
    omega_c = case.critical_speed
    reference = _onset(
        lambda ratio: balanced_max_real(
            1.0, 0.5e-3, 0.01, 0.05, 1e4, 20.0, ball_damping, ratio * omega_c
        )
    )
    assert ours == pytest.approx(reference, rel=1e-9)
    assert 1.0 < ours < upper


def test_degenerate_capacity_limit() -> None:
    """m ε = n m_b R, θ = 0: both balls together opposite G — a singular Jacobian."""
    case = reference_case().with_overrides({"balancer.tilt": 0.0, "rotor.eccentricity": 1e-3})
    found = find_equilibria(case)
    limit = [e for e in found if e.whirl_radius < 1e-9]
    assert len(limit) == 1 and limit[0].degenerate
    np.testing.assert_allclose(limit[0].beta, [math.pi, math.pi], atol=1e-5)
    assert not any(e.degenerate for e in found if e.whirl_radius > 1e-9)


@pytest.mark.parametrize("balls", [3, 4])
def test_continuum_of_balanced_states_for_planar_balls(balls: int) -> None:
    """θ = 0, n ≥ 3: Σ e^{iβ} fixed leaves an (n − 2)-parameter family, reported once and
    judged transverse to it: n − 2 zero eigenvalues set aside, every other one with
    Re λ < 0 above the critical speed, so the family is stable (not marginal, as the
    full spectrum would say)."""
    found = find_equilibria(
        reference_case().with_overrides({"balancer.tilt": 0.0, "balancer.balls": balls})
    )
    family = [e for e in found if e.whirl_radius < 1e-12]
    assert len(family) == 1
    assert family[0].degenerate and family[0].family_size > 10
    assert family[0].stability.label == "stable" and family[0].balanced
    assert family[0].stability.family_dimension == balls - 2
    assert family[0].stability.max_real < -0.1
    spectrum = family[0].stability.eigenvalues
    assert np.sum(np.abs(spectrum) <= family[0].stability.tolerance) == balls - 2
    if balls > 3:
        return
    # the tilted track breaks the continuum into isolated equilibria
    tilted = find_equilibria(reference_case().with_overrides({"balancer.balls": 3}))
    _check_every_equilibrium(tilted)
    assert not any(e.degenerate for e in tilted)


def test_relabelled_equilibria_are_equilibria_with_the_same_spectrum() -> None:
    case = reference_case().with_overrides({"balancer.balls": 3, "balancer.tilt": "3 deg"})
    model = compile_model(3, "rotating")
    params = case.parameter_vector()
    for e in find_equilibria(case):
        for order in ([0, 1, 2, 3, 4, 6, 5, 7], [0, 1, 2, 3, 4, 7, 6, 5]):
            permuted = e.coordinates[order]
            assert (
                np.max(np.abs(model.residual(permuted, params)) / scales_of(case).residual) < 1e-10
            )
            spectrum = np.linalg.eigvals(model.equilibrium_state_matrix(permuted, params))
            np.testing.assert_allclose(
                np.sort_complex(spectrum), np.sort_complex(e.stability.eigenvalues), rtol=1e-8
            )


def test_no_convergence_is_a_status_not_a_result() -> None:
    """Starts that fail are not evidence of no equilibrium (issue 15): search_failed, not
    no_equilibrium, and not a success."""
    found = find_equilibria(reference_case(), options=SearchOptions(max_iterations=1))
    assert found.status is RESULTS.search_failed and len(found) == 0
    assert not found.status.success and "did not converge" in found.message


def test_some_failed_starts_make_the_search_partial() -> None:
    """10 kg balls: about half the starts fail; what was found is reported as partial."""
    heavy = reference_case().with_overrides({"balancer.ball_mass": "10 kg"})
    found = find_equilibria(heavy)
    assert found.n_failed > 0 and len(found) > 0
    assert found.status is RESULTS.partial and found.status.success


@pytest.mark.parametrize(
    "overrides",
    [
        {"operation.speed": "1 rpm"},
        {"operation.speed": "10 rpm"},
        {"support.stiffness": 1e12, "support.torsional_stiffness": 1e10},
    ],
)
def test_low_speeds_and_stiff_supports_are_solved(overrides) -> None:
    """Far below the critical speed the ball equations shrink with the static deflection;
    scaled by it, the search finds the equilibria (every start failed before).  Each is
    a root of the steady equations, and SciPy's hybr from the same state confirms it."""
    import scipy.optimize

    case = reference_case().with_overrides(overrides)
    found = find_equilibria(case)
    assert found.status.success and len(found) >= 2
    model, params, scales = compile_model(case.layout), case.parameter_vector(), scales_of(case)
    for e in found:
        assert np.max(np.abs(model.residual(e.coordinates, params)) / scales.residual) < 1e-10

        def scaled(z: np.ndarray) -> np.ndarray:
            return model.residual(z * scales.variable, params) / scales.residual

        polished = scipy.optimize.root(scaled, e.coordinates / scales.variable, method="hybr")
        assert polished.success
        np.testing.assert_allclose(polished.x * scales.variable, e.coordinates, atol=1e-9)


def test_xarray_and_json() -> None:
    found = find_equilibria(reference_case())
    ds = found.to_xarray()
    assert ds.sizes["equilibrium"] == len(found) and ds.sizes["coordinate"] == 7
    assert list(ds["stability"].values) == [e.stability.label for e in found]
    result = CliRunner().invoke(
        app, ["equilibria", "examples/reference.toml", "--json", "--set", "balancer.tilt=5 deg"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["case"]["balancer"]["tilt"] == pytest.approx(math.radians(5))
    assert data["status"] == "successful"
    first = data["equilibria"][0]
    for key in (
        "x_c",
        "y_c",
        "z_c",
        "gamma1",
        "gamma2",
        "beta",
        "stability",
        "max_real_eigenvalue",
        "n_unstable",
        "eigenvalues",
        "whirl_radius",
        "d",
        "residual",
        "degenerate",
    ):
        assert key in first
    assert all(0 <= b < 2 * math.pi for e in data["equilibria"] for b in e["beta"])
    assert len(first["eigenvalues"][0]) == 2
    table = CliRunner().invoke(app, ["equilibria", "examples/reference.toml"])
    assert table.exit_code == 0 and "stable" in table.stdout and "rotating" in table.stdout


def _random_case(rng: np.random.Generator) -> Case:
    n = int(rng.integers(1, 5))
    base = reference_case()
    overrides = {
        "balancer.balls": n,
        "balancer.tilt": float(rng.uniform(-0.5, 0.5)),
        "operation.speed": float(rng.uniform(0.3, 5.0) * base.critical_speed),
        "rotor.eccentricity": float(rng.uniform(0.05, 1.5) * 1e-3 / n),
        "rotor.unbalance_angle": float(rng.uniform(0, 2 * math.pi)),
        "balancer.ball_damping": float(rng.uniform(0.001, 0.05)),
    }
    if rng.random() < 0.5:
        overrides["balancer.axial_offset"] = float(rng.uniform(-0.02, 0.02))
    if rng.random() < 0.3:
        overrides["support.torsional_damping_frame"] = "stationary"
    return base.with_overrides(overrides)


def _brute_force(case: Case, starts: int, rng: np.random.Generator) -> list[np.ndarray]:
    """The researcher's baseline: hybrid Powell (MINPACK hybrj) from random starts."""
    model = compile_model(case.n_balls, case.support.torsional_damping_frame)
    params = case.parameter_vector()
    scales = scales_of(case)
    roots = []
    for _ in range(starts):
        x0 = np.zeros(5 + case.n_balls)
        x0[5:] = rng.uniform(0, 2 * math.pi, case.n_balls)
        x0[:5] = rng.normal(0, 0.3, 5) * np.array([scales.length] * 3 + [0.01, 0.01])
        sol = scipy.optimize.root(
            lambda x: model.residual(x, params) / scales.residual,
            x0,
            method="hybr",
            jac=lambda x: model.jacobian(x, params) / scales.residual[:, None],
            options={"xtol": 1e-13},
        )
        residual = np.max(np.abs(model.residual(sol.x, params)) / scales.residual)
        if sol.success and residual < 1e-9 and np.all(np.abs(sol.x[3:5]) <= math.pi / 2):
            roots.append(sol.x)
    return [q for q, _ in cluster_roots(canonical_states(np.array(roots)), scales)] if roots else []


@pytest.mark.slow
def test_none_missed_against_brute_force_multistart() -> None:
    """30 random cases (n = 1..4, θ, ω, ε, offsets, both frames): brute force ⊆ ours."""
    rng = np.random.default_rng(2026)
    total = 0
    for _ in range(30):
        case = _random_case(rng)
        found = find_equilibria(case)
        brute = _brute_force(case, 400, rng)
        if not found.equilibria:  # e.g. near a critical speed the balls may never settle
            assert found.status in (RESULTS.search_failed, RESULTS.no_equilibrium) and not brute
            continue
        _check_every_equilibrium(found)
        ours = np.array([e.coordinates for e in found])
        scales = scales_of(case)
        for root in brute:
            assert scaled_distances(ours, root, scales).min() < 1e-6, (case, root)
            total += 1
    assert total >= 60  # the comparison is not vacuous


def test_no_equilibrium_exists_near_critical_speed() -> None:
    """n = 3, θ = 8°, m ε = 8.3e-5 kg m < m_b R: between ~0.9 and ~1.05 ω_c the branches of
    equilibria have folded away — there is no steady state (the balls keep moving).  The
    search must not invent one, nor claim a proof of absence from starts that failed:
    search_failed (issue 15); a brute-force search finds none either."""
    base = reference_case().with_overrides(
        {
            "balancer.balls": 3,
            "balancer.tilt": 0.14,
            "rotor.eccentricity": 8.3e-5,
            "rotor.unbalance_angle": 1.09,
            "balancer.ball_damping": 0.015,
        }
    )
    case = base.with_overrides({"operation.speed": 0.94 * base.critical_speed})
    found = find_equilibria(case)
    assert found.status is RESULTS.search_failed and len(found) == 0
    assert "may exist that the search missed" in found.message
    assert not _brute_force(case, 300, np.random.default_rng(1))
    below = find_equilibria(base.with_overrides({"operation.speed": 0.85 * base.critical_speed}))
    assert len(below) == 6


def test_the_speed_is_shown_in_the_case_files_unit() -> None:
    """washer-two-rings writes its speed in rpm: the table says 1000 rpm; --units Hz gives
    16.67 Hz (issue 14)."""
    runner = CliRunner()
    shown = runner.invoke(app, ["equilibria", "examples/washer-two-rings.toml"])
    assert shown.exit_code == 0 and "ω = 1000 rpm" in shown.stdout
    hertz = runner.invoke(app, ["equilibria", "examples/washer-two-rings.toml", "--units", "Hz"])
    assert "ω = 16.6667 Hz" in hertz.stdout

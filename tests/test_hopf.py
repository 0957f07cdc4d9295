"""The first Lyapunov coefficient (Kuznetsov 2004, eq. 3.20) against the normal form, and its
invariance under a near-identity change of coordinates (which adds quadratic terms: the
B-terms of the formula must cancel them)."""

from __future__ import annotations

import numpy as np
import pytest

from ballbalancer.analysis._hopf import crossing_pair, first_lyapunov_coefficient


def _normal_form(omega: float, a: float, b: float):
    """ẋ = −ωy + (x²+y²)(a x − b y), ẏ = ωx + (x²+y²)(a y + b x): ż = iωz + (a+ib) z|z|²."""

    def field(v: np.ndarray) -> np.ndarray:
        x, y = v
        r2 = x * x + y * y
        return np.array([-omega * y + r2 * (a * x - b * y), omega * x + r2 * (a * y + b * x)])

    return field, np.array([[0.0, -omega], [omega, 0.0]])


@pytest.mark.parametrize(("omega", "a", "b"), [(1.0, -0.5, 0.3), (2.0, 0.7, -1.0), (0.3, -2.0, 0)])
def test_normal_form(omega: float, a: float, b: float) -> None:
    """With ‖q‖ = 1 (q = (1, −i)/√2) the coordinate along q is w = (x + iy)/√2, so
    ẇ = iωw + 2(a + ib) w|w|²: c₁ = 2(a + ib) and l₁ = Re c₁ / ω = 2a/ω."""
    field, jacobian = _normal_form(omega, a, b)
    l1, frequency = first_lyapunov_coefficient(field, np.zeros(2), jacobian)
    assert frequency == pytest.approx(omega)
    assert l1 == pytest.approx(2 * a / omega, rel=1e-5)


def test_invariant_under_a_change_of_coordinates() -> None:
    """x = X + Q(X) with quadratic Q: F̃(X) = (I + DQ)⁻¹ F(X + Q(X)) has the same l₁."""
    field, jacobian = _normal_form(1.3, -0.8, 0.4)

    def full(v: np.ndarray) -> np.ndarray:
        return np.concatenate([field(v[:2]) + 0.5 * v[2] * v[:2], [-2.0 * v[2] + v[0] ** 2]])

    def quadratic(v: np.ndarray) -> np.ndarray:
        x, y, w = v
        return np.array([0.3 * x * y + 0.2 * w * w, -0.4 * x * x + 0.1 * y * w, 0.5 * x * y])

    def derivative(v: np.ndarray) -> np.ndarray:
        x, y, w = v
        return np.array(
            [[0.3 * y, 0.3 * x, 0.4 * w], [-0.8 * x, 0.1 * w, 0.1 * y], [0.5 * y, 0.5 * x, 0]]
        )

    def changed(v: np.ndarray) -> np.ndarray:
        return np.linalg.solve(np.eye(3) + derivative(v), full(v + quadratic(v)))

    matrix = np.zeros((3, 3))
    matrix[:2, :2] = jacobian
    matrix[2, 2] = -2.0
    l1_full, _ = first_lyapunov_coefficient(full, np.zeros(3), matrix)
    l1_changed, _ = first_lyapunov_coefficient(changed, np.zeros(3), matrix)
    assert l1_changed == pytest.approx(l1_full, rel=1e-4)


def test_collisions_of_real_eigenvalues_are_no_crossing() -> None:
    assert crossing_pair(np.array([0.0, 0.0, -1.0])) is None  # a double zero: no pair
    assert crossing_pair(np.array([1e-12 + 1e-9j, 1e-12 - 1e-9j, -3.0])) is None  # Im ~ 0
    assert crossing_pair(np.array([0.5 + 2j, 0.5 - 2j])) is None  # off the axis
    assert crossing_pair(np.array([1e-6 + 2j, 1e-6 - 2j, -1])) == pytest.approx(1e-6 + 2j)


def test_hopf_points_of_the_planar_balancer() -> None:
    """The onset of stability of the balanced state (θ = 0, 0.9–1.3 ω_c): one Hopf point,
    a genuine crossing (|Im λ| = ω_H ≫ 0), supercritical (l₁ < 0, the same to 1e-4 with a
    third of the difference step), listed once, and the balanced onset at it."""
    from ballbalancer import reference_case
    from ballbalancer.analysis import continuation
    from ballbalancer.compiled import compile_model

    case = reference_case().with_overrides({"balancer.tilt": 0.0})
    omega_c = case.critical_speed
    found = continuation(case, "operation.speed", 0.9 * omega_c, 1.3 * omega_c)
    hopf = [b for b in found.bifurcations if b.type == "hopf"]
    assert len(hopf) == 1
    point = hopf[0]
    assert crossing_pair(point.eigenvalues) is not None and point.frequency > 1.0
    assert point.lyapunov < 0 and point.criticality == "supercritical"
    assert found.balanced_onsets() == [pytest.approx(point.parameter)]
    model = compile_model(case.layout)
    p = case.parameter_vector()
    p[case.resolve("operation.speed").index] = point.parameter
    y = np.concatenate([point.state, np.zeros(len(point.state))])
    from ballbalancer.analysis import scales_of

    s = scales_of(case).variable
    scale = np.concatenate([s, s * point.parameter])
    fine, _ = first_lyapunov_coefficient(
        lambda x: model.rhs(x, p), y, model.state_matrix(y, p), scale, step=3e-3
    )
    assert fine == pytest.approx(point.lyapunov, rel=1e-4)
    keys = [(b.type, round(b.parameter, 6)) for b in found.bifurcations]
    assert len(keys) == len(set(keys))  # none listed twice

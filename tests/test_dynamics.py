"""The equations of motion off equilibrium: two routes, energy, symmetry, limits."""

import numpy as np
import pytest
import sympy as sp

from ballbalancer.case import PARAMETER_NAMES
from ballbalancer.model import derive, identical, symbols_for
from helpers import SEED, numeric_model, random_parameters, random_state


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


@pytest.mark.parametrize("frame", ["rotating", "stationary"])
@pytest.mark.parametrize("n_balls", [1, 2, 3, 4])
def test_routes_agree_at_random_states(n_balls: int, frame: str, rng) -> None:
    """Newton–Euler (Kane's projection) and Euler–Lagrange: same M and f, random offsets, ω̇."""
    mass_l, force_l, _ = numeric_model(n_balls, "lagrange", frame)
    mass_n, force_n, _ = numeric_model(n_balls, "newton-euler", frame)
    for _ in range(10):
        params = random_parameters(rng)
        q, u = random_state(rng, n_balls)
        omega_d = rng.normal(0, 100.0)
        m_l, m_n = mass_l(q, u, params, omega_d), mass_n(q, u, params, omega_d)
        f_l, f_n = force_l(q, u, params, omega_d), force_n(q, u, params, omega_d)
        np.testing.assert_allclose(m_n, m_l, rtol=1e-12, atol=1e-14 * np.abs(m_l).max())
        np.testing.assert_allclose(f_n, f_l, rtol=1e-10, atol=1e-12 * np.abs(f_l).max())


@pytest.mark.parametrize("n_balls", [1, 2, 3])
def test_mass_matrix_symmetric_positive_definite(n_balls: int, rng) -> None:
    mass, _, _ = numeric_model(n_balls)
    for _ in range(10):
        q, u = random_state(rng, n_balls)
        m = mass(q, u, random_parameters(rng), 0.0)
        np.testing.assert_allclose(m, m.T, atol=1e-15)
        assert np.linalg.eigvalsh(m).min() > 0


def _power_balance_functions(n_balls: int, frame: str):
    model = derive(n_balls, torsional_damping_frame=frame)
    s = model.symbols
    e = model.energies
    lagrangian = e.kinetic - e.potential
    jacobi = sp.Add(*(u * sp.diff(lagrangian, u) for u in s.u)) - lagrangian
    # h depends on ω explicitly: its total rate has ∂h/∂ω · ω̇ too
    grad = [sp.diff(jacobi, v) for v in (*s.q, *s.u)] + [sp.diff(jacobi, s.p("omega"))]
    damping = [-sp.diff(e.dissipation, u) for u in s.u]
    explicit = -sp.diff(lagrangian, s.p("omega")) * s.omega_d  # −∂L/∂t
    args = (s.q, s.u, s.params, s.omega_d)
    return (
        sp.lambdify(args, grad, cse=True),
        sp.lambdify(args, damping, cse=True),
        sp.lambdify(args, explicit, cse=True),
    )


@pytest.mark.parametrize("frame", ["rotating", "stationary"])
@pytest.mark.parametrize("n_balls", [1, 2, 3])
def test_jacobi_integral_power_balance(n_balls: int, frame: str, rng) -> None:
    """dh/dt = Σ Q_j q̇_j − ∂L/∂t with h = T₂ − T₀ + V, along the equations of motion."""
    mass, forcing, _ = numeric_model(n_balls, "lagrange", frame)
    grad, damping, explicit = _power_balance_functions(n_balls, frame)
    for omega_d in (0.0, 37.0):
        for _ in range(8):
            params = random_parameters(rng)
            q, u = random_state(rng, n_balls)
            acc = np.linalg.solve(mass(q, u, params, omega_d), forcing(q, u, params, omega_d))
            g = np.asarray(grad(q, u, params, omega_d), dtype=float)
            n = len(q)
            dh_dt = g[:n] @ u + g[n : 2 * n] @ acc + g[2 * n] * omega_d
            power = np.asarray(damping(q, u, params, omega_d), dtype=float) @ u
            expected = power + explicit(q, u, params, omega_d)
            scale = np.abs(g[:n] * u).sum() + np.abs(g[n : 2 * n] * acc).sum() + abs(power)
            assert abs(dh_dt - expected) <= 1e-11 * scale


def test_jacobi_integral_conserved_without_damping(rng) -> None:
    """With c = c_T = c_b = 0 at constant ω, dh/dt = 0 (to round-off) at random states."""
    mass, forcing, _ = numeric_model(2)
    grad, _, _ = _power_balance_functions(2, "rotating")
    index = [PARAMETER_NAMES.index(n) for n in ("c", "c_T", "c_b")]
    for _ in range(8):
        params = random_parameters(rng)
        params[index] = 0.0
        q, u = random_state(rng, 2)
        acc = np.linalg.solve(mass(q, u, params, 0.0), forcing(q, u, params, 0.0))
        g = np.asarray(grad(q, u, params, 0.0), dtype=float)
        terms = np.concatenate([g[:7] * u, g[7:14] * acc])
        assert abs(terms.sum()) <= 1e-12 * np.abs(terms).sum()


def test_ball_permutation_symmetry() -> None:
    """Relabelling the balls permutes the equations and nothing else."""
    model = derive(3)
    s = model.symbols
    b1, b2 = s.q[5], s.q[6]
    d1, d2 = s.u[5], s.u[6]
    swap = {b1: b2, b2: b1, d1: d2, d2: d1}
    order = [0, 1, 2, 3, 4, 6, 5, 7]
    eqs = model.equilibrium.equations
    for j, k in enumerate(order):
        assert sp.expand(eqs[j].xreplace(swap) - eqs[k]) == 0
    forcing = model.forcing
    for j, k in enumerate(order):
        assert sp.expand(forcing[j].xreplace(swap) - forcing[k]) == 0


def test_planar_limit_ball_equation() -> None:
    """θ = 0, no offsets, γ = 0: the ball equation is m_b R ω² (x̂ sin β − ŷ cos β) = 0."""
    s = symbols_for(2)
    eqs = derive(2).equilibrium.equations
    planar = {s.p(n): 0 for n in ("theta", "e_x", "e_y", "e_z")} | {s.q[3]: 0, s.q[4]: 0}
    x, y = s.q[0], s.q[1]
    mb_r_w2 = s.p("m_b") * s.p("R") * s.p("omega") ** 2
    for i, beta in enumerate(s.betas):
        expected = mb_r_w2 * (x * sp.sin(beta) - y * sp.cos(beta))
        assert identical(eqs[5 + i].xreplace(planar), expected)


def test_axial_equation_is_a_spring() -> None:
    """Eq. (13c): k ẑ_c = 0 for every mounting: no steady axial force (paper §3.4)."""
    s = symbols_for(2)
    assert sp.expand(derive(2).equilibrium.equations[2] - s.p("k") * s.q[2]) == 0


def test_stationary_torsional_damping_terms() -> None:
    """Frame-fixed dampers add exactly −c_T ω cos γ1 sin γ2 cos γ2 and c_T ω sin γ1 (≈ ∓c_T ω γ)."""
    s = symbols_for(1)
    rot = derive(1, torsional_damping_frame="rotating").equilibrium.equations
    sta = derive(1, torsional_damping_frame="stationary").equilibrium.equations
    c_t, w = s.p("c_T"), s.p("omega")
    g1, g2 = s.q[3], s.q[4]
    expected = [0, 0, 0, -c_t * w * sp.cos(g1) * sp.sin(g2) * sp.cos(g2), c_t * w * sp.sin(g1), 0]
    for a, b, e in zip(sta, rot, expected, strict=True):
        assert identical(a - b, e)


def test_massless_balls_give_jeffcott_rotor() -> None:
    """m_b = 0, γ = 0: the classical Jeffcott whirl (k − mω²) x − cω y = mεω² cos ψ."""
    s = symbols_for(2)
    eqs = derive(2).equilibrium.equations
    sub = {s.p("m_b"): 0, s.q[3]: 0, s.q[4]: 0}
    m, k, c, w, eps, psi = (s.p(n) for n in ("m", "k", "c", "omega", "eps", "psi"))
    x, y = s.q[0], s.q[1]
    assert identical(
        eqs[0].xreplace(sub), (k - m * w**2) * x - c * w * y - m * eps * w**2 * sp.cos(psi)
    )
    assert identical(
        eqs[1].xreplace(sub), (k - m * w**2) * y + c * w * x - m * eps * w**2 * sp.sin(psi)
    )


def test_classical_two_ball_balanced_state(rng) -> None:
    """θ = 0: β = ψ + π ± arccos(mε / 2 m_b R), x = y = z = γ = 0 solves all 7 equations."""
    _, _, equilibrium = numeric_model(2)
    for _ in range(5):
        params = random_parameters(rng, offsets=False)
        p = dict(zip(PARAMETER_NAMES, params, strict=True))
        params[PARAMETER_NAMES.index("theta")] = 0.0
        p["eps"] = params[PARAMETER_NAMES.index("eps")] = 0.6 * 2 * p["m_b"] * p["R"] / p["m"]
        half = np.arccos(p["m"] * p["eps"] / (2 * p["m_b"] * p["R"]))
        q = np.array([0, 0, 0, 0, 0, p["psi"] + np.pi + half, p["psi"] + np.pi - half])
        residual = np.asarray(equilibrium(q, params), dtype=float)
        scale = p["m"] * p["eps"] * p["omega"] ** 2
        assert np.abs(residual).max() <= 1e-14 * scale
        q[5] += 1e-3  # and it is not satisfied by a nearby state
        assert np.abs(np.asarray(equilibrium(q, params), dtype=float)).max() > 1e-6 * scale

"""The general rigid rotor: several balancer planes, couple unbalance, bearings, gravity,
rolling balls and the rotor alone — two derivations, exact reductions, energy, limits."""

from functools import cache

import numpy as np
import pytest
import sympy as sp

from ballbalancer.case import PARAMETER_NAMES, Layout
from ballbalancer.model import (
    characteristic_terms,
    derive,
    derive_lagrange,
    derive_newton_euler,
    identical,
)
from ballbalancer.model._kinematics import central_inertia
from helpers import SEED, random_layout_parameters, random_state

#: Every option on, in several combinations (both damping frames, both gravity directions,
#: isotropic and anisotropic bearings, rolling and sliding planes side by side).
EVERY_OPTION = [
    Layout(
        (2, 2),
        None,
        bearings=2,
        anisotropic=True,
        gravity="transverse",
        couple=True,
        rolling=(True, False),
    ),
    Layout((3,), "stationary", gravity="-spin", couple=True, rolling=(True,)),
    Layout((1, 2), "rotating", couple=True, rolling=(False, True)),
    Layout((2,), None, bearings=3, gravity="-spin", rolling=(True,)),
    Layout((), "rotating", couple=True, gravity="-spin"),
]
IDS = [layout.key for layout in EVERY_OPTION]


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


@cache
def _numeric(layout: Layout, route: str):
    model = derive(layout, route=route)
    s = model.symbols
    args = (s.q, s.u, s.params, s.omega_d)
    mass = sp.lambdify(args, model.mass_matrix, cse=True)
    forcing = sp.lambdify(args, model.forcing, cse=True)
    return mass, lambda *a: np.asarray(forcing(*a), dtype=float).ravel()


def test_paper_layouts_are_the_one_plane_model() -> None:
    """``Layout.single(n, frame)`` is exactly the paper's system: same names, same parameter
    vector, the same expressions."""
    for frame in ("rotating", "stationary"):
        layout = Layout.single(2, frame)
        assert layout.key == f"n2-{frame}"
        assert layout.parameter_names() == PARAMETER_NAMES
        for derivation in (derive_lagrange, derive_newton_euler):
            general, paper = derivation(layout), derivation(2, frame)
            assert general.mass_matrix == paper.mass_matrix
            assert general.forcing == paper.forcing
            assert general.equilibrium.equations == paper.equilibrium.equations


def test_options_switched_off_reduce_exactly() -> None:
    """χ = 0 and g = 0 give the one-plane model identically (exact trigonometric proof)."""
    paper = derive_lagrange(1)
    for layout, zero in (
        (Layout((1,), "rotating", couple=True), {"chi": 0, "psi_chi": 0}),
        (Layout((1,), "rotating", gravity="-spin"), {"g": 0}),
    ):
        model = derive_lagrange(layout)
        switch_off = {model.symbols.p(name): value for name, value in zero.items()}
        for general, reference in (
            (model.mass_matrix, paper.mass_matrix),
            (model.forcing, paper.forcing),
        ):
            for entry, expected in zip(general, reference, strict=True):
                assert identical(entry.xreplace(switch_off), expected)


def test_two_equal_planes_are_one_plane() -> None:
    """A second plane with the first plane's parameters is the same as those balls on the
    first plane: planes enter only through their parameters."""
    two = derive_lagrange(Layout((1, 1), "rotating"))
    one = derive_lagrange(1 + 1)
    s2, s1 = two.symbols, one.symbols
    same = {s2.p(f"{base}_2"): s2.p(base) for base in ("m_b", "R", "theta", "c_b", "e_z")}
    same |= {s2.p("e_x_2"): s2.p("e_x"), s2.p("e_y_2"): s2.p("e_y")}
    rename = dict(zip((*s2.q, *s2.u, *s2.a), (*s1.q, *s1.u, *s1.a), strict=True))
    for general, reference in ((two.mass_matrix, one.mass_matrix), (two.forcing, one.forcing)):
        difference = general.xreplace(same).xreplace(rename) - reference
        assert sp.expand(difference) == sp.zeros(*reference.shape)


@pytest.mark.parametrize("layout", EVERY_OPTION, ids=IDS)
def test_routes_agree_with_every_option(layout: Layout, rng) -> None:
    """Newton–Euler (forces, Euler's equations of the rotor and of each rolling sphere,
    Kane's projection) and Euler–Lagrange (energies): the same M and f to 1e-13."""
    mass_l, force_l = _numeric(layout, "lagrange")
    mass_n, force_n = _numeric(layout, "newton-euler")
    for _ in range(6):
        params = random_layout_parameters(rng, layout)
        q, u = random_state(rng, layout.n_balls)
        omega_d = rng.normal(0, 100.0)
        m_l, m_n = mass_l(q, u, params, omega_d), mass_n(q, u, params, omega_d)
        f_l, f_n = force_l(q, u, params, omega_d), force_n(q, u, params, omega_d)
        np.testing.assert_allclose(m_n, m_l, rtol=1e-13, atol=1e-13 * np.abs(m_l).max())
        np.testing.assert_allclose(f_n, f_l, rtol=1e-13, atol=1e-13 * np.abs(f_l).max())
        np.testing.assert_allclose(m_l, m_l.T, atol=1e-15 * np.abs(m_l).max())
        assert np.linalg.eigvalsh(m_l).min() > 0


@cache
def _power_terms(layout: Layout):
    model = derive_lagrange(layout)
    s, e = model.symbols, model.energies
    lagrangian = e.kinetic - e.potential
    jacobi = sp.Add(*(u * sp.diff(lagrangian, u) for u in s.u)) - lagrangian
    explicit = [s.p("omega")] + ([s.p("phi")] if layout.periodic else [])
    grad = [sp.diff(jacobi, v) for v in (*s.q, *s.u, *explicit)]
    damping = [-sp.diff(e.dissipation, u) for u in s.u]
    # ∂L/∂t: through ω(t) (ω̇) and, in a time-periodic layout, through φ = ω t (φ̇ = ω)
    dl_dt = sp.diff(lagrangian, s.p("omega")) * s.omega_d
    if layout.periodic:
        dl_dt += sp.diff(lagrangian, s.p("phi")) * s.p("omega")
    args = (s.q, s.u, s.params, s.omega_d)
    return tuple(sp.lambdify(args, expr, cse=True) for expr in (grad, damping, dl_dt))


@pytest.mark.parametrize("layout", EVERY_OPTION, ids=IDS)
def test_power_balance_with_every_option(layout: Layout, rng) -> None:
    """dh/dt = Σ Q_j q̇_j − ∂L/∂t along the motion; h = T₂ − T₀ + V includes gravity and the
    balls' rolling energy."""
    mass, forcing = _numeric(layout, "lagrange")
    grad, damping, dl_dt = _power_terms(layout)
    names = layout.parameter_names()
    for omega_d in (0.0, 37.0):
        for _ in range(5):
            params = random_layout_parameters(rng, layout)
            q, u = random_state(rng, layout.n_balls)
            acc = np.linalg.solve(mass(q, u, params, omega_d), forcing(q, u, params, omega_d))
            g = np.asarray(grad(q, u, params, omega_d), dtype=float)
            n = len(q)
            rates = [omega_d] + ([params[names.index("omega")]] if layout.periodic else [])
            dh_dt = g[:n] @ u + g[n : 2 * n] @ acc + g[2 * n :] @ rates
            power = np.asarray(damping(q, u, params, omega_d), dtype=float) @ u
            expected = power - dl_dt(q, u, params, omega_d)
            scale = np.abs(g[:n] * u).sum() + np.abs(g[n : 2 * n] * acc).sum() + abs(power)
            assert abs(dh_dt - expected) <= 1e-11 * scale


def test_jacobi_integral_conserved_with_gravity_and_rolling(rng) -> None:
    """Autonomous and undamped (vertical rotor on bearings, couple unbalance, rolling balls,
    every damper zero, constant ω): dh/dt = 0 to round-off."""
    layout = Layout((2, 1), None, bearings=2, gravity="-spin", couple=True, rolling=(True, True))
    mass, forcing = _numeric(layout, "lagrange")
    grad, _, _ = _power_terms(layout)
    names = layout.parameter_names()
    dampers = [i for i, name in enumerate(names) if name.startswith(("c_b", "c_brg", "c_z"))]
    for _ in range(6):
        params = random_layout_parameters(rng, layout)
        params[dampers] = 0.0
        q, u = random_state(rng, layout.n_balls)
        acc = np.linalg.solve(mass(q, u, params, 0.0), forcing(q, u, params, 0.0))
        g = np.asarray(grad(q, u, params, 0.0), dtype=float)
        n = len(q)
        terms = np.concatenate([g[:n] * u, g[n : 2 * n] * acc])
        assert abs(terms.sum()) <= 1e-12 * np.abs(terms).sum()


def test_two_bearing_small_tilt_stiffness() -> None:
    """Linearised at rest, bearings give the two-bearing rigid rotor's stiffness matrix:
    k11 = Σ k_b, k12 = Σ k_b z_b, k22 = Σ k_b z_b² (x with γ2, y with −γ1)."""
    layout = Layout((), None, bearings=2)
    model = derive_lagrange(layout)
    s = model.symbols
    assert model.energies is not None
    rest = dict.fromkeys(s.q, 0)
    hessian = sp.hessian(model.energies.potential, s.q[:5]).xreplace(rest)
    k1, k2, z1, z2 = (s.p(n) for n in ("k_brg1", "k_brg2", "z_brg1", "z_brg2"))
    k11, k12, k22 = k1 + k2, k1 * z1 + k2 * z2, k1 * z1**2 + k2 * z2**2
    expected = sp.Matrix(
        [
            [k11, 0, 0, 0, k12],
            [0, k11, 0, -k12, 0],
            [0, 0, s.p("k_z"), 0, 0],
            [0, -k12, 0, k22, 0],
            [k12, 0, 0, 0, k22],
        ]
    )
    assert sp.expand(hessian - expected) == sp.zeros(5, 5)


def test_anisotropic_bearings_are_time_periodic() -> None:
    """Different stiffnesses along X and Y make the equations depend on φ = ω t (period
    π/ω); equal ones make it drop out exactly."""
    layout = Layout((1,), None, bearings=2, anisotropic=True)
    model = derive_lagrange(layout)
    s = model.symbols
    phi = s.p("phi")
    assert any(f.has(phi) for f in model.forcing)
    isotropic = {s.p("ky_brg1"): s.p("kx_brg1"), s.p("ky_brg2"): s.p("kx_brg2")}
    for f in model.forcing:
        assert identical(sp.diff(f.xreplace(isotropic), phi), 0)
    shifted = [f.xreplace({phi: phi + sp.pi}) for f in model.forcing[:2]]
    for f, g in zip(model.forcing[:2], shifted, strict=True):
        assert identical(f, g)


def test_rolling_ball_has_seven_fifths_inertia() -> None:
    """A rolling sphere on the track: the β-β entry of M is (7/5) m_b R² at rest (½ I ω_rel²
    with ω_rel = R β̇ / r, I = 2/5 m_b r²), against m_b R² for the sliding point mass."""
    for rolling, factor in ((True, sp.Rational(7, 5)), (False, 1)):
        model = derive_lagrange(Layout((1,), "rotating", rolling=(rolling,)))
        s = model.symbols
        entry = model.mass_matrix[5, 5].xreplace(dict.fromkeys(s.q, 0))
        assert sp.simplify(entry - factor * s.p("m_b") * s.p("R") ** 2) == 0


def test_vertical_rotor_weight() -> None:
    """With g opposite to the spin, the axial force on a rotor at rest and not spinning is
    the whole weight (m + Σ m_b) g (balls on both planes), and nothing acts sideways."""
    model = derive_lagrange(Layout((2, 1), "rotating", gravity="-spin"))
    s = model.symbols
    rest = dict.fromkeys((*s.q, *s.u), 0) | {s.omega_d: 0, s.p("omega"): 0}
    force = model.forcing.xreplace(rest)
    weight = (s.p("m") + 2 * s.p("m_b") + s.p("m_b_2")) * s.p("g")
    assert sp.simplify(force[2] + weight) == 0
    assert sp.simplify(force[0]) == 0 and sp.simplify(force[1]) == 0


def test_couple_unbalance_inertia() -> None:
    """The tilted principal axes: symmetric J with eigenvalues J_T, J_T, J_p, whose polar
    axis is the body axis turned by χ about (cos ψ_χ, sin ψ_χ, 0)."""
    j_t, j_p, chi, psi = 2e-3, 3.5e-3, 0.04, 0.7
    tensor = np.array(central_inertia(j_t, j_p, sp.Float(chi), sp.Float(psi)).evalf(), float)
    values, vectors = np.linalg.eigh(tensor)
    np.testing.assert_allclose(tensor, tensor.T, atol=1e-18)
    np.testing.assert_allclose(values, [j_t, j_t, j_p], rtol=1e-12)
    polar = vectors[:, 2] * np.sign(vectors[2, 2])
    hinge = np.array([np.cos(psi), np.sin(psi), 0.0])
    assert np.isclose(np.arccos(polar[2]), chi, rtol=1e-10)
    assert abs(polar @ hinge) < 1e-12  # turned about the hinge axis, so normal to it


def test_rotor_alone_is_the_jeffcott_rotor() -> None:
    """No balancer: the steady whirl of C is m ε ω² / sqrt((k − m ω²)² + (c ω)²) (Jeffcott),
    with no tilt and no axial motion, below and above the critical speed."""
    layout = Layout((), "rotating")
    model = derive_lagrange(layout)
    s = model.symbols
    equations = sp.Matrix(model.equilibrium.equations)
    residual = sp.lambdify((s.q, s.params), list(equations))
    jacobian = sp.lambdify((s.q, s.params), equations.jacobian(s.q))
    m, eps, k, c = 1.0, 5e-4, 1e4, 20.0
    values = dict.fromkeys(PARAMETER_NAMES, 0.0) | {
        "m": m, "eps": eps, "psi": 0.3, "k": k, "c": c, "k_T": 1e3, "c_T": 1.0,
        "J_T": 2e-3, "J_p": 4e-3,
    }  # fmt: skip
    for omega in (50.0, 99.0, 150.0, 300.0):
        params = np.array([values[n] if n != "omega" else omega for n in PARAMETER_NAMES])
        q = np.zeros(5)
        for _ in range(30):  # Newton with the exact Jacobian
            q = q - np.linalg.solve(jacobian(q, params), np.asarray(residual(q, params)))
        assert np.abs(residual(q, params)).max() < 1e-9
        x, y, z, g1, g2 = q
        amplitude = m * eps * omega**2 / np.hypot(k - m * omega**2, c * omega)
        assert np.isclose(np.hypot(x, y), amplitude, rtol=1e-9)
        assert max(abs(z), abs(g1), abs(g2)) < 1e-12


@pytest.mark.parametrize(
    "layout",
    [
        Layout((2, 1), "rotating", couple=True, rolling=(True, False)),
        Layout((1, 2), None, bearings=2, couple=True),
        Layout((2, 2), "stationary", gravity="-spin", rolling=(False, True)),
    ],
    ids=lambda layout: layout.key,
)
def test_characteristic_numerator_is_the_ball_equation(layout: Layout, rng) -> None:
    """At any state, each ball's steady equation is m_b ω² Δ·(L_1 × L_2) (Eq. 33) minus, with
    gravity, the moment of its weight about its track axis, m_b Δ·(g × L_2): d_i = 0 at every
    equilibrium without gravity (several planes, offsets, couple unbalance, bearings,
    rolling), and with gravity the ball's resultant force, inertial plus weight, is normal
    to its track."""
    model = derive_lagrange(layout)
    s = model.symbols
    names = layout.parameter_names()
    from ballbalancer.case import plane_symbol
    from ballbalancer.model._kinematics import ball_position, track_axis, track_centre

    for _ in range(4):
        values = dict(zip(s.params, random_layout_parameters(rng, layout), strict=True))
        q, _ = random_state(rng, layout.n_balls)
        state = dict(zip(s.q, q, strict=True))
        omega = values[s.p("omega")]
        for i, plane in enumerate(layout.plane_of_ball()):

            def p(base: str, plane: int = plane) -> sp.Symbol:
                return s.p(plane_symbol(base, plane))

            numerator, _ = characteristic_terms(s, i)
            equation = model.equilibrium.equations[5 + i]
            expected = p("m_b") * s.p("omega") ** 2 * numerator
            if layout.gravity != "none":
                x, y, z, g1, g2 = s.q[:5]
                centre = sp.Matrix([x, y, z])
                offset = sp.Matrix([p("e_x"), p("e_y"), p("e_z")])
                ball = ball_position(centre, g1, g2, p("theta"), offset, p("R"), s.betas[i])
                delta = ball - track_centre(centre, g1, g2, offset)
                weight = sp.Matrix([0, 0, -s.p("g")])
                expected -= p("m_b") * delta.dot(weight.cross(track_axis(g1, g2, p("theta"))))
            at = values | state
            got, want = float(equation.xreplace(at)), float(expected.xreplace(at))
            assert np.isclose(got, want, rtol=1e-10, atol=1e-14 * omega**2)
    assert "g" in names or layout.gravity == "none"

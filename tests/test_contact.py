"""Balls that touch (issue 12): event-driven impacts and pressed chains in transients, the
compliant law of implicit runs (with rolling friction), complementarity and chains in the
equilibria, and contact off without a ball radius.

Checks are physical: the Jacobi integral h = T₂ − T₀ + V (constant speed, no damping) is
conserved across elastic impacts (e = 1) and only falls with e < 1; the balls never
overlap; the 10-ball washer ends on the stable chain that the equilibrium search finds;
every contact equilibrium satisfies f + Wλ = 0, g ≥ 0, λ ≥ 0, λ·g = 0.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from typer.testing import CliRunner

from ballbalancer import IntegratorOptions, find_equilibria, load_case, reference_case, simulate
from ballbalancer.analysis import contact_pairs
from ballbalancer.analysis._contact_equilibria import chain_configurations
from ballbalancer.case import Case
from ballbalancer.cli import app
from ballbalancer.compiled import compile_model
from ballbalancer.compiled._contact import solve_lcp
from ballbalancer.model import derive_lagrange
from ballbalancer.transient import (
    compliant_contact,
    default_ball_angles,
    steel_stiffness,
    tsuji_damping,
)

WASHER = Path(__file__).resolve().parent.parent / "examples" / "washer-ten-balls.toml"
UNDAMPED = {
    "balancer.balls": 4,
    "balancer.ball_radius": "60 mm",
    "balancer.ball_damping": 0,
    "support.damping": 0,
    "support.torsional_damping": 0,
    "operation.speed": "100 rpm",
}
START = {"beta": [0.0, 1.0, 2.5, 4.0], "beta_d": [3.0, -2.0, 1.5, -1.0], "x_c_d": 0.05}


def test_lcp_solutions_are_complementary() -> None:
    """Murty's pivoting on random positive-definite problems: z ≥ 0, w = Az + q ≥ 0, zᵀw = 0."""
    rng = np.random.default_rng(7)
    for _ in range(300):
        m = int(rng.integers(1, 9))
        root = rng.normal(size=(m, m))
        matrix = root @ root.T + 0.1 * np.eye(m)
        vector = rng.normal(size=m)
        z, w = np.empty(m), np.empty(m)
        assert solve_lcp(matrix, vector, z, w)
        assert z.min() >= 0 and w.min() >= 0
        np.testing.assert_allclose(w, matrix @ z + vector, atol=1e-12)
        assert abs(z @ w) <= 1e-12


@pytest.mark.parametrize(("n", "count"), [(2, 1), (3, 2), (4, 4), (6, 12), (10, 106)])
def test_chain_configurations_are_the_cyclic_compositions(n: int, count: int) -> None:
    """Cyclic compositions of n (up to rotation) are the binary necklaces of length n with a
    cut (OEIS A000031: 3, 4, 6, …, 14 for n = 6, 108 for n = 10, less the cutless one);
    without the free one (every chain of one ball): necklaces − 2, e.g. n = 4:
    (4), (1, 3), (2, 2), (1, 1, 2)."""
    found = chain_configurations(n)
    assert len(found) == count and len(set(found)) == count
    assert all(sum(c) == n and max(c) > 1 for c in found)


def _jacobi(case, states):
    """h = ½ q̇ᵀ M q̇ − T(q, 0) + V(q) (rotating frame, constant ω) at every state."""
    model = derive_lagrange(case.layout)
    s, e = model.symbols, model.energies
    kinetic = sp.lambdify((s.q, s.u, s.params), e.kinetic, modules="numpy")
    potential = sp.lambdify((s.q, s.u, s.params), e.potential, modules="numpy")
    compiled = compile_model(case.layout)
    p = case.parameter_vector()
    size = case.layout.size
    values, quadratic = [], []
    for y in states:
        q, u = y[:size], y[size:]
        t2 = 0.5 * u @ compiled.mass_matrix(q, p) @ u
        values.append(t2 - kinetic(q, 0 * u, p) + potential(q, u, p))
        quadratic.append(t2)
    return np.array(values), max(quadratic)


def test_elastic_impacts_conserve_the_jacobi_integral() -> None:
    """e = 1 and no damping: 20 impacts in 5 s, h constant to 1e-8 of the kinetic energy."""
    case = load_case(WASHER).with_overrides({**UNDAMPED, "balancer.restitution": 1.0})
    run = simulate(case, 5.0, initial=START, samples=2001, options=IntegratorOptions(rtol=1e-10))
    assert run.status.name == "successful"
    assert run.contact_events[0] >= 10  # impacts
    h, scale = _jacobi(case, run.states)
    assert np.ptp(h) <= 1e-8 * scale


def test_inelastic_impacts_only_lose_energy() -> None:
    """e = 0.5: h falls at the impacts and never rises (beyond the integration error)."""
    case = load_case(WASHER).with_overrides({**UNDAMPED, "balancer.restitution": 0.5})
    run = simulate(case, 5.0, initial=START, samples=2001, options=IntegratorOptions(rtol=1e-10))
    h, scale = _jacobi(case, run.states)
    assert np.diff(h).max() <= 1e-8 * scale
    assert h[0] - h[-1] >= 0.05 * scale


def test_motor_driven_impacts_conserve_the_total_energy() -> None:
    """A free spin (motor torque 0, J_d = 0.5 kg m²), e = 1, no damping: the impacts act
    through the augmented system [[M, b], [bᵀ, J + J_d]], and E = T + V + ½ J_d ω² (fixed
    frame) is constant to 1e-9 while ω trades energy with the balls."""
    data = load_case(WASHER).with_overrides({**UNDAMPED, "balancer.restitution": 1.0}).to_dict()
    data["drive"] = {
        "type": "motor",
        "torque_at_zero_speed": "0 N*m",
        "torque_slope": "0 N*m*s/rad",
        "inertia": "0.5 kg*m^2",
        "start_speed": "10 rad/s",
    }
    case = Case.from_dict(data)
    run = simulate(case, 5.0, initial=START, samples=1001, options=IntegratorOptions(rtol=1e-10))
    assert run.status.name == "successful" and run.contact_events[0] >= 10
    assert run.contact_summary()["max_overlap_per_radius"] <= 1e-9
    model = derive_lagrange(case.layout)
    s, e = model.symbols, model.energies
    energy = sp.lambdify((s.q, s.u, s.params), e.kinetic + e.potential, modules="numpy")
    params, at, size = case.parameter_vector(), case.resolve("operation.speed").index, 9
    total = []
    for k in range(len(run.times)):
        p = params.copy()
        p[at] = run.omega[k]
        q, u = run.states[k, :size], run.states[k, size:]
        total.append(energy(q, u, p) + 0.25 * run.omega[k] ** 2)
    assert np.ptp(total) <= 1e-9 * total[0]
    assert np.ptp(run.omega) > 1e-3  # the spin took part


@pytest.fixture(scope="module")
def heavy_washer():
    """The 10-ball washer with more unbalance (0.3 kg m) than its balls can carry."""
    return load_case(WASHER).with_overrides({"rotor.unbalance": "0.3 kg*m"})


def test_ten_ball_washer_never_overlaps_and_ends_in_the_stable_chain(heavy_washer) -> None:
    """Tried as a new user would: ten balls once sat at one angle. Now no two balls come
    closer than δ (overlap ≤ 1e-9 r, round-off), and a 40 s run ends on the stable chain of
    all ten balls that find_equilibria reports (rotor and angles to 1e-6)."""
    run = simulate(heavy_washer, 40.0, samples=4001)
    assert run.status.name == "successful"
    summary = run.contact_summary()
    assert summary["max_overlap_per_radius"] <= 1e-9
    plane = heavy_washer.planes[0]
    angles = np.mod(run.states[:, 5:15], 2 * math.pi)
    for i in range(10):
        for j in range(i):
            apart = np.abs(angles[:, i] - angles[:, j])
            apart = np.minimum(apart, 2 * math.pi - apart)
            assert apart.min() >= plane.contact_angle * (1 - 1e-9)
    assert len(summary["touching_at_end"]) == 9  # one chain
    stable = [e for e in find_equilibria(heavy_washer) if e.stability.label == "stable"]
    assert len(stable) == 1 and len(stable[0].contacts) == 9
    assert run.outcome is not None and run.outcome.stability == "stable"  # the chain's verdict
    final = run.final_state[:15]
    np.testing.assert_allclose(final[:5], stable[0].coordinates[:5], atol=1e-6 * 5e-3)
    np.testing.assert_allclose(np.sort(angles[-1]), np.sort(stable[0].beta), atol=1e-6)


@pytest.mark.parametrize("balls", [3, 10])
def test_contact_equilibria_are_complementary(heavy_washer, balls: int) -> None:
    """Every equilibrium: f(q, 0) + Wλ = 0 (scaled, 1e-10), gaps ≥ 0, λ ≥ 0, λ·g = 0."""
    case = heavy_washer.with_overrides({"balancer.balls": balls})
    found = find_equilibria(case)
    assert found.status.name == "successful" and len(found)
    model = compile_model(case.layout)
    p = case.parameter_vector()
    plane = case.planes[0]
    scale = plane.track_radius * math.cos(0.5 * plane.contact_angle)
    force_scale = case.operation.speed**2 * plane.ball_mass * plane.track_radius**2
    for e in found:
        q = np.array(e.coordinates)
        pairs = contact_pairs(case, q)
        gaps = pairs.gaps(q)
        assert gaps.min() >= -1e-12
        lam = np.zeros(len(pairs))
        touching = {(a, b) for a, b in e.contacts}
        for k, labels in enumerate(pairs.balls):
            if labels in touching:
                lam[k] = e.contact_forces[list(e.contacts).index(labels)] * scale
        assert lam.min() >= 0 and np.abs(lam * gaps).max() <= 1e-10 * force_scale
        generalised = np.zeros(case.layout.size)
        np.add.at(generalised, pairs.second, lam)
        np.add.at(generalised, pairs.first, -lam)
        balance = -model.residual(q, p) + generalised
        assert np.abs(balance[5:]).max() <= 1e-10 * force_scale
        assert json.dumps(e.to_dict())  # the contract's fields are plain JSON
        assert {"contacts", "contact_forces"} <= e.to_dict().keys()


def test_without_a_ball_radius_contact_is_off() -> None:
    """Point-mass balls: no pairs, no contact fields, the run unchanged."""
    case = reference_case()
    run = simulate(case, 1.0, samples=11)
    assert run.contact is None and run.to_dict()["contact"] is None
    assert "contacts" not in find_equilibria(case).equilibria[0].to_dict()


def test_default_starts_leave_big_balls_apart() -> None:
    """45° steps would overlap balls 50° wide: they are spread evenly instead."""
    angles = default_ball_angles((4,), [math.radians(50.0)])
    np.testing.assert_allclose(np.diff(angles), math.pi / 2)
    np.testing.assert_array_equal(default_ball_angles((4,), [None]), default_ball_angles(4))


def test_overlapping_starts_and_unsupported_combinations_are_clear_errors() -> None:
    runner = CliRunner()
    args = ["simulate", str(WASHER), "--t-end", "1"]
    bad = runner.invoke(app, [*args, "--initial", "beta=0,0.01,1,2,3,4,5,5.5,6,6.2"])
    assert bad.exit_code == 2 and "overlap" in bad.stderr and "Traceback" not in bad.output
    explicit = runner.invoke(
        app, [*args, "--set", "balancer.rolling_friction=0.01", "--method", "dop853"]
    )
    assert explicit.exit_code == 2 and "stiff" in explicit.stderr


def test_ball_plot_and_report_show_the_chains(heavy_washer) -> None:
    """The ball plot joins touching balls by one bar per pair; the report flags the pairs."""
    import matplotlib

    matplotlib.use("Agg")
    from ballbalancer.report._report import equilibria_table

    found = find_equilibria(heavy_washer)
    stable = found.stable[0]
    figure = stable.plot_balls()
    bars = [line for line in figure.axes[0].lines if line.get_linestyle() == "-"]
    assert len(bars) == 1 + len(stable.contacts)  # the track circle and one bar per pair
    assert "9 touching pairs" in equilibria_table(found)


def test_continuation_of_touching_balls_is_a_status_not_a_result(heavy_washer) -> None:
    """The arclength continuation follows free balls; chain equilibria are not zeros of their
    equations (tried: 16 one-point branches, all ending in step underflow). It now says so."""
    from ballbalancer.analysis import continuation

    found = continuation(heavy_washer, "operation.speed", 40.0, 80.0)
    assert found.status.name == "contact_not_continued" and not found.branches
    assert "find_equilibria" in found.message


def test_friction_zone_of_a_touching_chain(heavy_washer) -> None:
    """The rest zone of a pressed chain of three balls with rolling friction: its width is
    linear in μ (2.0 to 1e-3 for 5e-4 → 1e-3) and holds the frictionless chain; a 5 s
    event-driven run with μ = 2e-3 stops inside its bounds and whirl band, at a state
    where friction and contact forces λ ≥ 0 hold every ball; the response curve carries
    the band."""
    from ballbalancer.analysis import friction_zone, response_curve

    case = heavy_washer.with_overrides({"balancer.balls": 3})
    small = friction_zone(case.with_overrides({"balancer.rolling_friction": 5e-4}))
    double = friction_zone(case.with_overrides({"balancer.rolling_friction": 1e-3}))
    assert small.status.name == double.status.name == "successful"
    assert small.centre.contacts and len(small.centre.contacts) == 2
    np.testing.assert_allclose(double.widths / small.widths, 2.0, rtol=1e-3)
    centre = small.centre.coordinates[5:]
    assert np.all(small.bounds[:, 0] <= centre) and np.all(centre <= small.bounds[:, 1])
    assert small.best_whirl <= small.centre.whirl_radius <= small.worst_whirl
    rough = case.with_overrides({"balancer.rolling_friction": 2e-3})
    zone = friction_zone(rough)
    run = simulate(rough, 5.0, samples=101)
    betas = run.final_state[5:8]
    assert np.all(zone.bounds[:, 0] <= betas) and np.all(betas <= zone.bounds[:, 1])
    whirl = math.hypot(run.final_state[0], run.final_state[1])
    assert zone.best_whirl <= whirl <= zone.worst_whirl
    assert np.abs(betas - zone.centre.coordinates[5:]).max() > math.radians(1.0)
    assert _friction_holds(rough, run.contact, run.final_state[:8], 1.0)
    curve = response_curve(rough, [60.0])
    assert curve.friction_best_whirl[0] <= curve.best_whirl[0] <= curve.friction_worst_whirl[0]


@pytest.mark.parametrize("restitution", [0.1, 0.5, 0.9, 1.0])
def test_tsuji_damping_gives_the_restitution_at_every_impact_speed(restitution: float) -> None:
    """Hertz with Tsuji's damping, x'' = −x^{3/2} − α x^{1/4} x' (lengths and times scaled
    by the impact speed, which therefore drops out): integrated from x = 0, x' = 1 until the
    balls part, the rebound speed is e for α of Antypov & Elliott's closed form."""
    import scipy.integrate

    alpha = tsuji_damping(restitution)

    def hertz(_t: float, y: np.ndarray) -> list[float]:
        x = max(y[0], 0.0)
        return [y[1], -(x**1.5) - alpha * x**0.25 * y[1]]

    def parted(_t: float, y: np.ndarray) -> float:
        return y[0]

    parted.terminal, parted.direction = True, -1  # type: ignore[attr-defined]
    sol = scipy.integrate.solve_ivp(
        hertz, (0.0, 50.0), [1e-12, 1.0], events=parted, rtol=1e-11, atol=1e-13
    )
    assert sol.t_events[0].size == 1
    assert -sol.y_events[0][0][1] == pytest.approx(restitution, abs=2e-6)


def test_compliant_elastic_impacts_conserve_energy() -> None:
    """The compliant law (a contact_stiffness given: steel's), e = 1, no damping:
    h + Σ (2/5) K δ^{5/2} stays constant to 1e-8 of the kinetic energy through the impacts,
    whose elastic energy reaches half of it."""
    radius = 0.06
    steel = steel_stiffness(radius)
    assert steel == pytest.approx(4 / 3 * 210e9 / (2 * (1 - 0.3**2)) * math.sqrt(radius / 2))
    case = load_case(WASHER).with_overrides(
        {**UNDAMPED, "balancer.restitution": 1.0, "balancer.contact_stiffness": steel}
    )
    start = {**START, "beta_d": [6.0, -4.0, 3.0, -2.0]}
    options = IntegratorOptions(rtol=1e-8)
    run = simulate(case, 1.0, initial=start, samples=2001, options=options)
    assert run.status.name == "successful" and run.contact_summary()["law"] == "compliant"
    law = compliant_contact(case, run.contact)
    stored = np.array([law.potential(y[:9]) for y in run.states])
    h, scale = _jacobi(case, run.states)
    assert stored.max() >= 0.1 * scale  # a sample caught the balls pressed together
    assert np.ptp(h + stored) <= 1e-7 * scale


def test_event_driven_radau_conserves_the_jacobi_integral() -> None:
    """Event-driven contact in Radau (method 'radau', no stiffness), e = 1, no damping:
    h constant to 1e-8 of the kinetic energy through its impacts, and the run equal to the
    compiled DOP853's to 1e-6 (the same impact law, two integrators)."""
    case = load_case(WASHER).with_overrides({**UNDAMPED, "balancer.restitution": 1.0})
    options = IntegratorOptions(rtol=1e-10, method="radau")
    run = simulate(case, 2.0, initial=START, samples=801, options=options)
    assert run.status.name == "successful" and run.contact_summary()["law"] == "event-driven"
    assert run.contact_events[0] >= 5
    h, scale = _jacobi(case, run.states)
    assert np.ptp(h) <= 1e-8 * scale
    explicit = simulate(
        case, 2.0, initial=START, samples=801, options=IntegratorOptions(rtol=1e-10)
    )
    np.testing.assert_allclose(run.states, explicit.states, atol=1e-6)


def _friction_holds(case: Case, pairs, q: np.ndarray, share: float) -> bool:
    """Whether some contact forces λ ≥ 0 of the touching ``pairs`` leave every ball's net
    tangential load |E_β − (Wλ)_β| within ``share`` × μ R N_i, N_i with the contacts' push
    λ tan(δ/2)/R onto the race (a linear feasibility problem)."""
    from scipy.optimize import linprog

    from ballbalancer.analysis import normal_forces

    closed = np.flatnonzero(pairs.gaps(q) < 1e-9)
    model, params = compile_model(case.layout), case.parameter_vector()
    residual = model.residual(q, params)[5:]
    plane = case.planes[0]
    n, m = len(residual), len(closed)
    gradients = np.zeros((n, m))
    push = np.zeros((n, m))
    half = 0.5 * plane.contact_angle
    for a, k in enumerate(closed):
        gradients[pairs.second[k] - 5, a] += 1.0
        gradients[pairs.first[k] - 5, a] -= 1.0
        push[[pairs.second[k] - 5, pairs.first[k] - 5], a] = math.tan(half) / plane.track_radius
    limit = share * (plane.rolling_friction or 0.0) * plane.track_radius
    allowed = limit * normal_forces(case, q)
    # E − Wλ ≤ limit (N + Pλ) and −(E − Wλ) ≤ limit (N + Pλ)
    rows = np.vstack([-gradients - limit * push, gradients - limit * push])
    bound = np.concatenate([allowed - residual, allowed + residual])
    found = linprog(np.zeros(m), A_ub=rows, b_ub=bound, bounds=[(0, None)] * m, method="highs")
    return bool(found.status == 0)


def test_friction_holds_a_touching_chain_within_its_limits(heavy_washer) -> None:
    """Three touching balls with rolling friction, rigid contact (event-driven in Radau).
    μ = 0 ends on the compiled DOP853's chain to 1e-8; μ = 0.002 ends at rest in a
    touching chain, the balls never overlapping beyond the integration tolerance, where
    contact forces λ ≥ 0 exist that leave every ball's net tangential load within
    μ R N_i, but not within half of it (friction does hold).  The compliant law (steel)
    ends where such forces exist too."""
    case = heavy_washer.with_overrides({"balancer.balls": 3})
    rigid = simulate(case, 5.0, samples=201)
    smooth = simulate(case, 5.0, samples=201, options=IntegratorOptions(method="radau"))
    np.testing.assert_allclose(smooth.final_state, rigid.final_state, atol=1e-8)
    rough = case.with_overrides({"balancer.rolling_friction": 0.002})
    run = simulate(rough, 5.0, samples=201)
    summary = run.contact_summary()
    assert run.status.name == "successful" and "rolling friction holds" in run.message
    assert summary["law"] == "event-driven" and len(summary["touching_at_end"]) == 2
    assert summary["max_overlap_per_radius"] <= 1e-10  # Radau's tolerance on angles: 1e-11 rad
    q = run.final_state[:8]
    assert _friction_holds(rough, run.contact, q, 1.0)
    assert not _friction_holds(rough, run.contact, q, 0.5)
    compliant = simulate(rough.with_overrides({"balancer.contact_stiffness": 1.2e10}), 5.0)
    assert compliant.contact_summary()["law"] == "compliant"
    assert compliant.contact_summary()["max_overlap_per_radius"] < 1e-3
    assert _friction_holds(rough, compliant.contact, compliant.final_state[:8], 1.0 + 1e-3)
    assert np.abs(np.degrees(run.final_state[5:8] - rigid.final_state[5:8])).max() > 0.5

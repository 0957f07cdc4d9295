"""The periodic orbits' flow by Radau IIA collocation (``compiled/_radau.py``), checked
against the adaptive DOP853 with its variational equations (``compiled/_variational.py``):
its order, its monodromy matrix and parameter derivative, a forced orbit, and the
refusals of :class:`~ballbalancer.transient.OrbitFlow`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ballbalancer import reference_case
from ballbalancer.analysis import continuation
from ballbalancer.transient import OrbitFlow, hopf_cycle_branch, shoot_orbit, steady_states


@pytest.fixture(scope="module")
def hopf_cycle():
    """The reference rotor's cycle of amplitude 4e-3 born at its Hopf point (99.9 rad/s,
    T ≈ 6.05 s), by collocation and then Radau shooting."""
    case = reference_case()
    hopf = next(b for b in continuation(case, "operation.speed", 90, 110).bifurcations)
    branch = hopf_cycle_branch(case, "operation.speed", hopf, points=2, first=4e-3)
    at = case.with_overrides({"operation.speed": float(branch.values[-1])})
    orbit = shoot_orbit(at, branch.states[-1], float(branch.periods[-1]))
    assert orbit is not None
    return at, orbit


def test_the_radau_map_converges_at_its_order(hopf_cycle) -> None:
    """The end of one period from the orbit, against DOP853 at rtol 1e-13: with 10, 20
    and 40 steps the gap falls at an order between 5.5 and 8 (Radau IIA with 4 stages is
    of order 7 at the step ends), and 40 steps close it to 1e-10 (scaled)."""
    case, orbit = hopf_cycle
    reference = OrbitFlow(case)
    steps = reference.steps
    reference._state_steps = steps._replace(rtol=1e-13, atol=steps.atol[:14] * 1e-3)
    exact = reference.end(orbit.state, orbit.period)
    radau = OrbitFlow(case, method="radau", period=orbit.period)
    gaps = []
    for count in (10, 20, 40):
        radau.mesh = np.full(count, 1.0 / count)
        end = radau.end(orbit.state, orbit.period)
        gaps.append(float(np.abs((end - exact) / radau.scale).max()))
    order = math.log2(gaps[0] / gaps[2]) / 2
    assert 5.5 < order < 8, gaps
    assert gaps[2] < 1e-10


def test_the_radau_monodromy_is_the_variational_one(hopf_cycle) -> None:
    """Φ(T) of the Radau map (40 steps) and of the DOP853 variational equations (rtol
    1e-10): the two largest multipliers (1 and 0.9999946, a cycle this near its Hopf point)
    agree to 1e-10; the others (the
    damped modes, |λ| up to 712/s) are below 1e-12 both ways: the L-stable collocation keeps
    them damped."""
    case, orbit = hopf_cycle
    radau = OrbitFlow(case, method="radau", period=orbit.period)
    dop853 = OrbitFlow(case)
    moduli = []
    for flow in (radau, dop853):
        _, phi = flow.variational(orbit.state, orbit.period)
        moduli.append(np.sort(np.abs(np.linalg.eigvals(phi)))[::-1])
    np.testing.assert_allclose(moduli[0][:2], moduli[1][:2], atol=1e-10)
    assert moduli[0][1] == pytest.approx(0.9999946, abs=1e-7)
    assert moduli[0][2] < 1e-12 and moduli[1][2] < 1e-12
    # the pair at 1 and 1 − 5e-6 leaves the trivial one at 7e-9 either way
    assert orbit.trivial_multiplier_error < 1e-8 and orbit.closure < 1e-9


def test_the_speed_derivative_of_the_map_is_exact(hopf_cycle) -> None:
    """∂y(T)/∂ω of the Radau map (differences of the field at each step, carried by the
    steps' exact Jacobians) equals a central difference of the whole map, to 1e-6."""
    case, orbit = hopf_cycle
    speed = case.operation.speed
    flow = OrbitFlow(case, "operation.speed", method="radau", period=orbit.period)
    _, _, change = flow.sensitivities(orbit.state, orbit.period, speed, 1e-4)
    plus = flow.end(orbit.state, orbit.period, speed + 1e-4)
    minus = flow.end(orbit.state, orbit.period, speed - 1e-4)
    np.testing.assert_allclose(change, (plus - minus) / 2e-4, rtol=1e-6, atol=1e-9)


def test_a_forced_orbit_has_the_same_multipliers_both_ways() -> None:
    """The horizontal rotor (9.81 m/s² transverse) at 60 rad/s: the stable periodic steady
    state of the forcing period 2π/ω, by Radau shooting; its Floquet multipliers (0.99537,
    0.98510, …) are those of the DOP853 variational equations to 1e-9, also from a spin
    angle of 1 rad (the phase carried through the steps)."""
    horizontal = {"environment.gravity": 9.81, "environment.gravity_direction": '"transverse"'}
    case = reference_case().with_overrides({**horizontal, "operation.speed": 60.0})
    state = steady_states(case, starts=1).states[0]
    assert state.stability == "stable"
    period = 2 * math.pi / 60.0
    for phase in (0.0, 1.0):
        moduli = []
        for flow in (OrbitFlow(case, method="radau", period=period), OrbitFlow(case)):
            _, phi = flow.variational(np.array(state.state), period, phase0=phase)
            moduli.append(np.sort(np.abs(np.linalg.eigvals(phi)))[::-1])
        np.testing.assert_allclose(moduli[0][:4], moduli[1][:4], atol=1e-9)
    assert moduli[1][0] == pytest.approx(0.99683, abs=1e-5)


def test_the_mesh_follows_where_the_orbit_moves_fast(hopf_cycle) -> None:
    """:meth:`OrbitFlow.adapt` on samples of a period whose whirl has one sharp pulse (a
    Gaussian of width T/50 at T/2): the 40 steps still cover the period, the shortest lie
    on the pulse, and those far from it are over 5 times longer."""
    case, orbit = hopf_cycle
    flow = OrbitFlow(case, method="radau", period=orbit.period)
    times = np.linspace(0.0, orbit.period, 401)
    states = np.zeros((401, len(orbit.state)))
    pulse = (times - orbit.period / 2) / (orbit.period / 50)
    states[:, 0] = flow.scale[0] * np.exp(-(pulse**2))
    assert not flow.adapted
    flow.adapt(times, states)
    assert flow.adapted and flow.radau_steps == 40
    assert flow.mesh.sum() == pytest.approx(1.0, abs=1e-12) and np.all(flow.mesh > 0)
    middle = np.cumsum(flow.mesh) - flow.mesh / 2
    assert abs(middle[np.argmin(flow.mesh)] - 0.5) < 0.05
    assert flow.mesh[np.abs(middle - 0.5) > 0.2].min() > 5 * flow.mesh.min()


def test_an_orbit_flow_refuses_what_it_cannot_do() -> None:
    case = reference_case()
    with pytest.raises(ValueError, match="method = 'euler': must be one of dop853, radau"):
        OrbitFlow(case, method="euler")
    with pytest.raises(ValueError, match="period = None: a Radau flow needs"):
        OrbitFlow(case, method="radau")

"""Transients and run-ups: the integrator, invariants, and agreement with the equilibria."""

import json
import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import sympy as sp
import xarray as xr
from typer.testing import CliRunner

from ballbalancer import (
    RESULTS,
    IntegratorOptions,
    SpeedProfile,
    find_equilibria,
    reference_case,
    simulate,
    simulate_batch,
)
from ballbalancer.cli import app
from ballbalancer.compiled import compile_model
from ballbalancer.model import derive

CASE = reference_case()


def _canonical(q: np.ndarray) -> np.ndarray:
    out = q.copy()
    out[5:] = np.sort(np.mod(out[5:], 2 * math.pi))
    return out


def test_same_steps_and_answer_as_scipy_dop853() -> None:
    """Our compiled DOP853 against scipy.integrate.solve_ivp(method="DOP853")."""
    model = compile_model(2, "rotating")
    params = CASE.parameter_vector()
    options = IntegratorOptions(method="dop853", rtol=1e-8, first_step=1e-4)
    ours = simulate(CASE, 2.0, samples=201, options=options)
    y0 = ours.states[0]
    atol = ours.options.rtol * ours.options.atol_scale * _scales(CASE)
    theirs = scipy.integrate.solve_ivp(
        lambda t, y: model.rhs(y, params),
        (0, 2.0),
        y0,
        method="DOP853",
        rtol=1e-8,
        atol=atol,
        first_step=1e-4,
        dense_output=True,
    )
    steps = theirs.t[1:]
    assert ours.n_steps == len(steps)
    # The step sequences agree to round-off in the error estimate: err5 is a difference of
    # large stage values, so its last digits (and the step factor err^(-1/8)) differ between
    # numba's and BLAS's summation orders; the times stay within 0.1 % of a step.
    assert np.abs(ours.step_times - steps).max() < 1e-3 * np.diff(steps).min()
    np.testing.assert_allclose(ours.states[-1], theirs.y[:, -1], rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(ours.states, theirs.sol(ours.times).T, rtol=1e-8, atol=1e-12)


def _scales(case) -> np.ndarray:
    from ballbalancer.transient import state_scales

    return state_scales(case, case.operation.speed)


def _jacobi_integral():
    model = derive(2)
    s = model.symbols
    lagrangian = model.energies.kinetic - model.energies.potential
    h = sp.Add(*(u * sp.diff(lagrangian, u) for u in s.u)) - lagrangian
    return sp.lambdify((s.q, s.u, s.params), h, cse=True)


def test_jacobi_integral_conserved_without_damping() -> None:
    """c = c_T = c_b = 0, constant ω: h = T₂ − T₀ + V is constant over ~100 revolutions."""
    case = CASE.with_overrides(
        {"support.damping": 0, "support.torsional_damping": 0, "balancer.ball_damping": 0}
    )
    run = simulate(case, 2.0, samples=101, options=IntegratorOptions(rtol=1e-11))
    assert run.status is RESULTS.successful
    jacobi = _jacobi_integral()
    params = case.parameter_vector()
    h = np.array([jacobi(y[:7], y[7:], params) for y in run.states])
    kinetic_scale = case.total_mass * (case.operation.speed * 1.5e-3) ** 2
    assert np.ptp(h) < 1e-9 * kinetic_scale
    # with damping it is not conserved (dampers on absolute velocities can feed it too, from
    # the drive): the check can fail
    damped = simulate(CASE, 2.0, samples=101, options=IntegratorOptions(rtol=1e-11))
    h_damped = np.array([jacobi(y[:7], y[7:], params) for y in damped.states])
    assert np.ptp(h_damped) > 1e-3 * kinetic_scale


def test_convergence_order_is_eight() -> None:
    """Fixed steps (tolerance loose, step capped): global error ∝ h⁸."""
    t_end = 0.05
    reference = simulate(CASE, t_end, samples=2, options=IntegratorOptions(rtol=1e-13))
    errors, steps = [], []
    for h in (2e-3, 1e-3, 5e-4):
        loose = IntegratorOptions(
            method="dop853", rtol=0.5, atol_scale=1e6, max_step=h, first_step=h
        )
        run = simulate(CASE, t_end, samples=2, options=loose)
        assert run.n_rejected == 0
        errors.append(np.abs(run.states[-1] - reference.states[-1]).max())
        steps.append(h)
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 7.0 < slope < 9.5, (slope, errors)


@pytest.mark.parametrize("start", [(30, 75), (200, 10), (100, 101), (350, 180)])
def test_transient_ends_on_the_stable_equilibrium(start) -> None:
    found = find_equilibria(CASE)
    stable = found.stable[0].coordinates
    run = simulate(
        CASE,
        40.0,
        initial={"beta": np.radians(start)},
        samples=201,
        options=IntegratorOptions(rtol=1e-10),
    )
    assert run.status is RESULTS.successful and not math.isnan(run.settle_time)
    final = _canonical(run.final_state[:7])
    scale = np.array([1.47e-3] * 3 + [1.0] * 4)
    assert np.max(np.abs(final - stable) / scale) < 1e-9
    for other in found.equilibria[1:]:
        assert np.max(np.abs(final - other.coordinates) / scale) > 1e-3
    assert np.abs(run.final_state[7:]).max() < 1e-7
    # z_c is excited by the tilted track during the transient, and decays to zero (§3.4)
    z = run.states[:, 2]
    assert np.abs(z).max() > 1e-9 and abs(z[-1]) < 1e-9 * np.abs(z).max()


def test_decay_rate_equals_the_largest_real_eigenvalue() -> None:
    """A small perturbation along the slowest mode decays as exp(max Re λ · t)."""
    equilibrium = find_equilibria(CASE).stable[0]
    model = compile_model(2, "rotating")
    params = CASE.parameter_vector()
    matrix = model.equilibrium_state_matrix(equilibrium.coordinates, params)
    values, left, right = scipy.linalg.eig(matrix, left=True, right=True)
    k = int(np.argmax(values.real))
    mode = right[:, k] / np.abs(right[:, k]).max()
    # 1e-5: large enough that the integration error (rtol 1e-13 of |β| ~ 2) stays 1e-6 of
    # the perturbation over the window, small enough that nonlinear terms shift the rate by
    # only ~1e-5
    y0 = np.concatenate([equilibrium.coordinates, np.zeros(7)]) + 1e-5 * mode.real
    run = simulate(CASE, 4.0, initial=y0, samples=401, options=IntegratorOptions(rtol=1e-13))
    delta = run.states - np.concatenate([equilibrium.coordinates, np.zeros(7)])
    modal = np.abs(delta @ left[:, k].conj())
    window = run.times > 0.5
    slope = np.polyfit(run.times[window], np.log(modal[window]), 1)[0]
    assert slope == pytest.approx(values[k].real, rel=1e-4)
    assert slope == pytest.approx(equilibrium.stability.max_real, rel=1e-4)


def test_run_up_through_the_critical_speed_ends_balanced() -> None:
    """θ = 0: ramp 0.5 → 3 ω_c in 10 s, then hold: balls at ψ + π ± arccos(mε/2m_bR)."""
    case = CASE.with_overrides({"balancer.tilt": 0.0})
    omega_c = case.critical_speed
    profile = SpeedProfile.ramp(0.5 * omega_c, 3 * omega_c, 10.0)
    run = simulate(case, 40.0, profile=profile, samples=401, options=IntegratorOptions(rtol=1e-9))
    assert run.status is RESULTS.successful
    assert run.omega[0] == pytest.approx(0.5 * omega_c) and run.omega[-1] == pytest.approx(
        3 * omega_c
    )
    final = run.final_state
    assert math.hypot(final[0], final[1]) < 1e-9
    half = math.acos(1.0 * 0.5e-3 / (2 * 0.01 * 0.05))
    np.testing.assert_allclose(
        np.sort(np.mod(final[5:7], 2 * math.pi)),
        np.sort(np.mod([math.pi + half, math.pi - half], 2 * math.pi)),
        atol=1e-6,
    )
    # passing the critical speed the whirl peaks
    peak = np.argmax(np.hypot(run.states[:, 0], run.states[:, 1]))
    assert 0.6 * omega_c < run.omega[peak] < 1.6 * omega_c


def test_drive_torque_power_balance_during_a_ramp() -> None:
    """τ ω = dE/dt + dissipation, E = T + V the absolute energy (fixed frame)."""
    model = derive(2)
    s = model.symbols
    e = model.energies
    energy = sp.lambdify((s.q, s.u, s.params), e.kinetic + e.potential, cse=True)
    dissipation = sp.lambdify((s.q, s.u, s.params), 2 * e.dissipation, cse=True)
    profile = SpeedProfile.ramp(100.0, 300.0, 2.0)
    times = np.linspace(0.5, 1.5, 2001)
    run = simulate(CASE, 2.0, profile=profile, t_eval=times, options=IntegratorOptions(rtol=1e-12))
    params = np.array([CASE.parameter_vector()] * len(times))
    params[:, 13] = run.omega
    values = np.array([energy(y[:7], y[7:], p) for y, p in zip(run.states, params, strict=True)])
    losses = np.array(
        [dissipation(y[:7], y[7:], p) for y, p in zip(run.states, params, strict=True)]
    )
    rate = np.gradient(values, times, edge_order=2)
    power = run.drive_torque * run.omega
    inner = slice(10, -10)
    np.testing.assert_allclose(
        power[inner], rate[inner] + losses[inner], atol=1e-5 * np.abs(power).max()
    )
    # steady state: τ = c ω (x² + y²)
    steady = simulate(CASE, 30.0, samples=3)
    x, y = steady.final_state[:2]
    assert steady.drive_torque[-1] == pytest.approx(
        20.0 * CASE.operation.speed * (x**2 + y**2), rel=1e-6
    )


def test_stiff_fallback_and_radau_agree() -> None:
    options = IntegratorOptions(method="auto", max_steps=200, rtol=1e-9)
    mixed = simulate(CASE, 3.0, samples=31, options=options)
    assert mixed.method == "dop853+radau" and mixed.status is RESULTS.successful
    assert "Radau went on" in mixed.message
    explicit = simulate(CASE, 3.0, samples=31, options=IntegratorOptions(rtol=1e-9))
    radau = simulate(CASE, 3.0, samples=31, options=IntegratorOptions(method="radau", rtol=1e-9))
    assert radau.method == "radau"
    scale = np.abs(explicit.states).max(axis=0) + 1e-12
    assert np.max(np.abs(mixed.states - explicit.states) / scale) < 1e-5
    assert np.max(np.abs(radau.states - explicit.states) / scale) < 1e-5


def test_blow_up_is_a_status() -> None:
    """The rotor thrown over (|γ| > π/2, outside the model) is a status, not a result."""
    case = CASE.with_overrides(
        {
            "rotor.inertia_transverse": 4e-3,
            "rotor.inertia_polar": 2e-3,
            "support.torsional_stiffness": 1.0,
        }
    )
    run = simulate(case, 5.0, initial={"gamma1": 1.5, "gamma1_d": 50.0}, samples=51)
    assert run.status is RESULTS.blow_up and not run.status.success
    assert run.t_final < 5.0 and "bounds" in run.message


def test_batch_equals_serial_and_netcdf_roundtrip(tmp_path) -> None:
    starts = [{"beta": np.radians([a, a + 40])} for a in (0, 90, 180, 270)]
    batch = simulate_batch(CASE, 3.0, initials=starts, samples=31, workers=2)
    for start, run in zip(starts, batch, strict=True):
        serial = simulate(CASE, 3.0, initial=start, samples=31)
        np.testing.assert_array_equal(run.states, serial.states)
    path = batch[0].save(tmp_path / "run.nc")
    ds = xr.open_dataset(path, engine="scipy")
    assert ds.sizes == {"time": 31, "ball": 2}
    for name in (
        "x_c",
        "beta",
        "beta_d",
        "X",
        "Y",
        "Z",
        "whirl_radius",
        "tilt",
        "d",
        "omega",
        "drive_torque",
    ):
        assert name in ds
    assert ds.attrs["support.torsional_damping_frame"] == "rotating"
    assert ds.attrs["status"] == "successful" and ds.attrs["rtol"] == 1e-8
    np.testing.assert_allclose(np.hypot(ds.X, ds.Y), ds.whirl_radius, rtol=1e-12)


def test_cli_json_and_errors(tmp_path) -> None:
    runner = CliRunner()
    out = tmp_path / "run.nc"
    result = runner.invoke(
        app,
        [
            "simulate",
            "examples/reference.toml",
            "--t-end",
            "5",
            "--initial",
            "beta=30 deg,75 deg",
            "--json",
            "--out",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    for key in ("status", "message", "t_end", "final_state", "settle_time", "nfev", "wall_s"):
        assert key in data
    assert len(data["final_state"]["beta"]) == 2 and out.exists()
    ramp = runner.invoke(
        app,
        [
            "simulate",
            "examples/reference.toml",
            "--t-end",
            "2",
            "--ramp",
            "500 rpm:3000 rpm:1",
            "--json",
        ],
    )
    assert ramp.exit_code == 0 and json.loads(ramp.stdout)["status"] == "successful"
    for args, message in (
        (["--initial", "beta=1"], "need 2 values"),
        (["--initial", "spin=3"], "expected NAME=VALUE"),
        (["--initial", "x_c=3 kg"], "must be a length"),
        (["--ramp", "50:300"], "expected FROM:TO:DURATION"),
        (["--method", "euler"], "--method"),
    ):
        bad = runner.invoke(app, ["simulate", "examples/reference.toml", "--t-end", "1", *args])
        assert bad.exit_code == 2 and message in bad.stderr and "Traceback" not in bad.output


@pytest.mark.parametrize("balls", [1, 2, 8, 9, 10, 16])
def test_default_ball_angles_never_coincide(balls: int) -> None:
    """Tried as a new user would: with n >= 9 the 45° steps put ball 9 on ball 1, and the two
    stayed together for the whole run. The default start spreads them instead."""
    from ballbalancer.transient import default_ball_angles

    angles = np.sort(np.mod(default_ball_angles(balls), 2 * np.pi))
    gaps = np.diff(np.concatenate([angles, [angles[0] + 2 * np.pi]]))
    assert gaps.min() >= min(np.radians(45.0), 2 * np.pi / balls) * (1 - 1e-12)
    if balls <= 8:  # the historical start, kept
        np.testing.assert_array_equal(
            default_ball_angles(balls), np.radians(30 + 45 * np.arange(balls))
        )

r"""Run-ups with the spin free: a motor drives the rotor (``[drive] type = "motor"``).

The spin angle φ becomes a coordinate with ω = φ̇; the motor's torque T(ω) = a − b·ω (a DC
motor: Sommerfeld's model, Kononenko 1969; Ryzhik, Sperling & Duckstein, Tech. Mech. 24
(2004) 25–36 for balancers) and a bearing friction torque act on it, with the drive train's
inertia J_d.  The equations are the model's own, augmented exactly
(``motor_rhs`` in ``compiled/_dynamics.py``): ``[[M, b], [bᵀ, J + J_d]] [q̈; ω̇] =
[f₀; T − T_f − τ₀]``, so nothing is re-derived.  Integrated by the compiled DOP853.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np

from .._status import RESULTS, IntegratorStatus
from ..analysis import (
    contact_pairs,
    contact_set,
    event_counts,
    has_contact,
    has_friction,
    sample_probe,
)
from ..case import Case
from ..compiled import MotorDrive, Run, SettleControl, SpeedTable, StepControl, compile_model
from ._outcome import with_outcome
from ._profile import SpeedProfile
from ._setup import initial_vector, integrator_controls, phase_slot, sample_times, state_scales
from ._trajectory import IntegratorOptions, Trajectory

__all__ = ["FRICTION_SPEED", "motor_drive", "motor_torque", "simulate_driven"]

#: The friction torque against the spin is T_f·tanh(ω / FRICTION_SPEED): Coulomb friction,
#: regularised within this speed of rest (rad/s) so that a run can start from ω = 0.
FRICTION_SPEED = 0.01


def motor_drive(case: Case) -> MotorDrive:
    """The compiled integrator's :class:`MotorDrive` of a case driven by a motor."""
    motor = case.motor
    if motor is None:
        raise ValueError("the case has no motor: add [drive] type = 'motor'")
    points = np.array(motor.torque_curve or [], dtype=float).reshape(-1, 2)
    return MotorDrive(
        float(motor.torque_at_zero_speed or 0.0),
        float(motor.torque_slope or 0.0),
        float(motor.inertia),  # type: ignore[arg-type]
        float(motor.friction_torque or 0.0),
        np.ascontiguousarray(points[:, 0]),
        np.ascontiguousarray(points[:, 1]),
    )


def motor_torque(case: Case, omega: np.ndarray) -> np.ndarray:
    """The net torque on the spin, T(ω) − T_f·tanh(ω / FRICTION_SPEED), in N m."""
    drive = motor_drive(case)
    omega = np.asarray(omega, dtype=float)
    if drive.curve_speeds.size:
        torque = np.interp(omega, drive.curve_speeds, drive.curve_torques)
    else:
        torque = drive.torque_at_zero_speed - drive.torque_slope * omega
    return torque - drive.friction_torque * np.tanh(omega / FRICTION_SPEED)


def _extended(case: Case, y0: np.ndarray, omega0: float) -> np.ndarray:
    """(q, q̇) and ω(0) as the state (q, φ = 0, q̇, ω)."""
    size = 5 + case.n_balls
    return np.concatenate([y0[:size], [0.0], y0[size:], [omega0]])


def _controls(
    case: Case, options: IntegratorOptions, omega_scale: float
) -> tuple[StepControl, SettleControl]:
    """The prescribed-speed controls with φ (1 rad) and ω (``omega_scale``) added; neither
    counts for the settle event, and neither has a blow-up bound."""
    size = 5 + case.n_balls
    steps, settle = integrator_controls(case, options, state_scales(case, omega_scale))
    tol = options.rtol * options.atol_scale

    def add(values: np.ndarray, phi: float, omega: float) -> np.ndarray:
        return np.concatenate([values[:size], [phi], values[size:], [omega]])

    steps = steps._replace(atol=add(steps.atol, tol, tol * omega_scale))
    settle = settle._replace(
        rate_tol=add(settle.rate_tol, math.inf, math.inf),
        blow_up=add(settle.blow_up, math.inf, math.inf),
    )
    return steps, settle


def simulate_driven(
    case: Case,
    t_end: float,
    *,
    initial: Mapping[str, float | Sequence[float]] | np.ndarray | None = None,
    t_eval: np.ndarray | None = None,
    samples: int = 1001,
    options: IntegratorOptions | None = None,
    outcome: bool = True,
) -> Trajectory:
    """:func:`~ballbalancer.transient.simulate` of a case whose spin a motor drives.

    ``initial`` may give ``omega``, the speed at t = 0 (default ``drive.start_speed``, which
    defaults to 0: from rest).  The trajectory's ``omega`` and ``omega_dot`` are the
    computed spin speed and its rate, ``drive_torque`` the motor's net torque T(ω) − T_f,
    ``spin_angle`` φ(t).  ``outcome``: as :func:`~ballbalancer.transient.simulate`'s.
    """
    options = options or IntegratorOptions()
    if options.method == "radau":
        raise ValueError("method = 'radau': a motor-driven run is integrated by DOP853 only")
    if has_friction(case):  # (its regularised law is stiff: Radau, prescribed speed only)
        raise ValueError(
            "balancer.rolling_friction: not yet with a motor-driven spin (the balls' rolling "
            "friction is integrated at a prescribed speed only); leave it out, or use "
            "[drive] type = 'prescribed'"
        )
    values = dict(initial) if isinstance(initial, Mapping) else initial
    omega0 = float(case.motor.start_speed or 0.0) if case.motor else 0.0
    if isinstance(values, dict) and "omega" in values:
        omega0 = float(values.pop("omega"))  # type: ignore[arg-type]
    if not (math.isfinite(omega0) and omega0 >= 0):
        raise ValueError(f"initial omega = {omega0!r} rad/s: must be a finite speed >= 0")
    times = sample_times(t_end, t_eval, samples)
    drive = motor_drive(case)
    free_speed = drive.torque_at_zero_speed / drive.torque_slope if drive.torque_slope else 0.0
    free_speed = max(free_speed, float(drive.curve_speeds.max(initial=0.0)))
    omega_scale = max(omega0, abs(free_speed), case.critical_speed)
    y = _extended(case, initial_vector(case, values), omega0)
    started = time.perf_counter()
    model = compile_model(case.layout)
    params = case.parameter_vector()
    table = SpeedTable(np.zeros(1), np.array([omega0]), phase_slot(case))
    out = np.full((len(times), len(y)), np.nan)
    step_times = np.empty(min(options.max_steps, 100_000))
    size = 5 + case.n_balls
    pairs = contact_pairs(case, y[:size]) if has_contact(case) else None
    contact = None if pairs is None else contact_set(pairs, omega_scale, size + 1)
    controls = _controls(case, options, omega_scale)
    run = Run(y, float(t_end), times, params, table, *controls, drive, contact)
    done = model.integrate(run, out, step_times)
    kept = out[: done.samples]
    states = np.concatenate([kept[:, :size], kept[:, size + 1 : 2 * size + 1]], axis=1)
    omega = kept[:, -1]
    omega_dot = model.motor_accelerations(kept, params, drive, sample_probe(contact))
    status, message = done.status.result, done.status.message
    if done.status.stiff:
        message += " (no stiff fallback with a motor: try a smaller rtol or max_step)"
    if omega_dot is None and done.samples:
        failed = IntegratorStatus.SINGULAR_MASS_MATRIX
        status, message = failed.result, failed.message
        omega_dot = np.full(done.samples, np.nan)
    settle_time = done.settle_time if done.settle_time >= 0 else math.nan
    if status is RESULTS.successful and not math.isnan(settle_time):
        message += f"; settled at t = {settle_time:.6g} s"
    trajectory = Trajectory(
        case=case,
        profile=SpeedProfile.constant(max(omega0, 1e-300)),
        options=options,
        times=times[: done.samples],
        states=states,
        omega=omega,
        omega_dot=np.asarray(omega_dot),
        drive_torque=motor_torque(case, omega),
        status=status,
        message=message,
        t_final=float(done.t),
        settle_time=settle_time,
        nfev=int(done.nfev),
        n_steps=int(done.accepted),
        n_rejected=int(done.rejected),
        wall_time=time.perf_counter() - started,
        method="dop853",
        step_times=step_times[: min(done.accepted, len(step_times))],
        spin_angle=kept[:, size],
        contact=pairs,
        contact_events=event_counts(contact),
    )
    return with_outcome(trajectory) if outcome else trajectory

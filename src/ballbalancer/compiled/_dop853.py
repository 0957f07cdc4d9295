"""Time integration, compiled: SciPy's DOP853 with a speed profile, a settle event and
blow-up detection, and the drive torque along a run.

The stepper is SciPy's DOP853 (Dormand–Prince 8(5,3), Hairer's dense output of order 7)
transcribed step for step: the same tableau (imported from SciPy), the same initial-step
selection, error norm, step-size control (safety 0.9, factors 0.2…10, exponent −1/8) and
interpolant — so it takes the same steps and gives the same answer as
``scipy.integrate.solve_ivp(method="DOP853")`` (tested), while running inside numba with the
compiled right-hand side (:mod:`._dynamics`).  Added: a piecewise-linear speed profile ω(t)
(ω̇ enters the Euler terms; profile breakpoints are step boundaries), a settle event,
blow-up detection, and every :data:`._watch.CHECK_EVERY` steps a call to Python for
progress and Ctrl-C (:mod:`._watch`).  Outcomes are
:class:`~ballbalancer._status.IntegratorStatus`.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import ModuleType

import numba
import numpy as np

from .._status import IntegratorStatus
from ..case import PARAMETERS
from ._contact import (
    EVENT_FAILURES,
    add_contact_forces,
    close_resting,
    earliest_impact,
    open_gap_negative,
    release_contacts,
    resolve_impact,
    touching_open,
)
from ._dynamics import motor_rhs, new_workspace, rhs
from ._integration import Integration
from ._jit import jit
from ._kernels import drive_torque
from ._watch import CHECK_EVERY, watch_hook

__all__ = [
    "N_STAGES",
    "TABLEAU_A",
    "TABLEAU_B",
    "TABLEAU_C",
    "combine_stages",
    "error_norm",
    "first_step",
    "integrate",
    "step_factor",
    "speed_at",
    "spin_angle",
    "torque_samples",
    "trial_step",
]


def _scipy_tableau() -> ModuleType:
    """SciPy's DOP853 coefficients (``scipy.integrate._ivp.dop853_coefficients``), loaded
    from their file: importing the module would import all of ``scipy.integrate`` first
    (a quarter of a second at every start)."""
    scipy = importlib.util.find_spec("scipy")
    if scipy is not None and scipy.origin is not None:
        path = Path(scipy.origin).parent / "integrate" / "_ivp" / "dop853_coefficients.py"
        spec = importlib.util.spec_from_file_location("ballbalancer_dop853_tableau", path)
        if spec is not None and spec.loader is not None and path.exists():
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            return module
    from scipy.integrate._ivp import dop853_coefficients

    return dop853_coefficients


_dop853 = _scipy_tableau()
N_STAGES = _dop853.N_STAGES
TABLEAU_A = np.ascontiguousarray(_dop853.A)
TABLEAU_B = np.ascontiguousarray(_dop853.B)
TABLEAU_C = np.ascontiguousarray(_dop853.C)
_E3 = np.ascontiguousarray(_dop853.E3)
_E5 = np.ascontiguousarray(_dop853.E5)
_D = np.ascontiguousarray(_dop853.D)
_N_EXTENDED = _dop853.N_STAGES_EXTENDED
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_ERROR_EXPONENT = -1.0 / 8.0  # error estimator of order 7
_OMEGA = PARAMETERS["operation.speed"].index  # where ω is in the parameter vector


@jit(internal=True)
def speed_at(t, profile):
    """ω(t) and ω̇(t) of a piecewise-linear :class:`SpeedTable`, constant beyond its ends
    (the same arithmetic as :meth:`ballbalancer.transient.SpeedProfile.speed_and_rate`)."""
    times, speeds = profile.times, profile.speeds
    count = times.shape[0]
    if count == 1 or t <= times[0]:
        return speeds[0], 0.0
    if t >= times[count - 1]:
        return speeds[count - 1], 0.0
    k = 0  # the segment times[k] <= t < times[k + 1]
    while times[k + 1] <= t:
        k += 1
    slope = (speeds[k + 1] - speeds[k]) / (times[k + 1] - times[k])
    return speeds[k] + slope * (t - times[k]), slope


@jit(internal=True)
def spin_angle(t, profile):
    """φ(t) = ∫₀ᵗ ω dt of the profile of :func:`speed_at` (exact: ω is piecewise linear;
    the same arithmetic as :meth:`ballbalancer.transient.SpeedProfile.spin_angle`)."""
    times, speeds = profile.times, profile.speeds
    count = times.shape[0]
    angle = speeds[0] * (min(t, times[0]) if count > 1 else t)  # ω = speeds[0] before
    for k in range(count - 1):
        if t <= times[k]:
            break
        slope = (speeds[k + 1] - speeds[k]) / (times[k + 1] - times[k])
        width = min(t, times[k + 1]) - times[k]
        angle += (speeds[k] + 0.5 * slope * width) * width
    if count > 1 and t > times[count - 1]:
        angle += speeds[count - 1] * (t - times[count - 1])
    return angle


# Compile time on first use (measured, numba 0.68): the helpers below are compiled once each
# and called (`internal`: no CPython wrapper); numba's IR inlining copies and re-types a
# body at every call site, so it is kept for rhs(), inlined at the single call site in
# _fun (the hot path), and torque_samples() reuses _fun rather than inlining its own copy.
# _fun into its five call sites took 8 s to compile, for no speed gain.
@jit(internal=True)
def _fun(kernels, t, y, local, profile, out, scratch, drive, contact):
    """dy/dt at t into ``out``, with ω(t) set in ``local`` (the parameters); q, u and q̈
    are left in the first three arrays of ``scratch``, M's Cholesky factor in the last.
    With a ``drive`` (a MotorDrive; None is pruned at compile time, so the prescribed-speed
    path has no trace of it) the spin is free: :func:`._dynamics.motor_rhs`.  With a
    ``contact`` set (a ContactSet, or None, pruned alike) the closed contacts' forces are
    added (:func:`._contact.add_contact_forces`)."""
    if drive is not None:
        if profile.phase_slot >= 0:
            local[profile.phase_slot] = y[y.shape[0] // 2 - 1]  # φ
        if contact is None:
            return motor_rhs(kernels, y, local, _OMEGA, drive, out, scratch, np.empty((0, 0)))
        ok = motor_rhs(kernels, y, local, _OMEGA, drive, out, scratch, contact.factor)
        if ok:
            ok = add_contact_forces(contact, contact.factor, out[y.shape[0] // 2 :])
            if not ok:
                contact.events[EVENT_FAILURES] += 1
        return ok
    if profile.times.shape[0] == 1:  # constant speed: ω is the profile's, ω̇ = 0
        omega, omega_d = profile.speeds[0], 0.0
    else:
        omega, omega_d = speed_at(t, profile)
    local[_OMEGA] = omega
    if profile.phase_slot >= 0:  # a time-periodic layout: the spin angle too
        local[profile.phase_slot] = spin_angle(t, profile)
    ok = rhs(kernels, y, local, omega_d, out, scratch)  # one call site: rhs is inlined
    if contact is not None and ok:
        size = y.shape[0] // 2
        ok = add_contact_forces(contact, scratch[5], out[size:])
        if not ok:
            contact.events[EVENT_FAILURES] += 1
    return ok


@jit(inline=True)
def _failure(contact):
    """Why a right-hand side failed: the mass matrix, or a contact problem."""
    if contact is not None and contact.events[EVENT_FAILURES] > 0:
        return IntegratorStatus.CONTACT_FAILED
    return IntegratorStatus.SINGULAR_MASS_MATRIX


@jit(internal=True)
def _after_contact_event(kernels, t, y, f, local, profile, scratch, drive, contact, impact):
    """At the end of a step: resolve the impact at (t, y) (``impact``) or open the parted
    contacts; f = dy/dt afterwards.  False if a contact problem has no solution."""
    size = y.shape[0] // 2  # coordinates: q, or (q, φ) with a motor
    factor = scratch[5] if drive is None else contact.factor  # M's, or the augmented one's
    released = False
    if not impact:
        released = release_contacts(contact, y, size)
        impact = touching_open(contact, y, size)  # a graze, or a gap closed at a step end
    if impact:  # the rhs leaves M's factor at y in scratch (M depends on q only)
        if not _fun(kernels, t, y, local, profile, f, scratch, drive, contact):
            return False
        if not resolve_impact(contact, y, factor):
            contact.events[EVENT_FAILURES] += 1
            return False
    elif not released:
        return True
    return _fun(kernels, t, y, local, profile, f, scratch, drive, contact)


@jit(internal=True)
def combine_stages(stages, weights, h, y, out):
    """out = y + h Σ_j weights[j] stages[j] (rows contiguous).  Zero weights are skipped:
    the tableau is sparse, and an explicit stage s weighs only the stages before it, so
    rows not yet computed are never read."""
    size = y.shape[0]
    for i in range(size):
        out[i] = 0.0
    for j in range(weights.shape[0]):
        weight = weights[j]
        if weight != 0.0:
            for i in range(size):
                out[i] += weight * stages[j, i]
    for i in range(size):
        out[i] = y[i] + h * out[i]


@jit(internal=True)
def _rms(x, scale):
    total = 0.0
    for i in range(x.shape[0]):
        total += (x[i] / scale[i]) ** 2
    return np.sqrt(total / x.shape[0])


@jit(internal=True)
def trial_step(y, f, steps, span, scale, work):
    """SciPy's ``select_initial_step``, first half: the trial step h₀ (at most ``span``)
    from the norms of y and f; ``work`` receives y + h₀ f, where the caller evaluates f
    next, and ``scale`` the error weights."""
    for i in range(y.shape[0]):
        scale[i] = steps.atol[i] + abs(y[i]) * steps.rtol
    d0 = _rms(y, scale)
    d1 = _rms(f, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, span)
    for i in range(y.shape[0]):
        work[i] = y[i] + h0 * f[i]
    return h0


@jit(internal=True)
def first_step(f, f_trial, h0, steps, span, scale, work):
    """SciPy's ``select_initial_step``, second half: the first step from f, f at the trial
    point (``f_trial``) and h₀ of :func:`trial_step` (``work``: scratch)."""
    for i in range(f.shape[0]):
        work[i] = f_trial[i] - f[i]
    d1 = _rms(f, scale)
    d2 = _rms(work, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, span, steps.max_step)


@jit(inline=True)
def step_factor(norm, step_rejected):
    """SciPy's DOP853 step-size control after a step of error ``norm``: (accepted, the
    factor on the step size); after a rejection in this step an accepted step does not
    grow."""
    if norm < 1.0:
        factor = _MAX_FACTOR if norm == 0.0 else min(_MAX_FACTOR, _SAFETY * norm**_ERROR_EXPONENT)
        return True, min(1.0, factor) if step_rejected else factor
    return False, max(_MIN_FACTOR, _SAFETY * norm**_ERROR_EXPONENT)


@jit(internal=True)
def _dense_rows(h, y_old, y_new, f_new, stages, dense):
    """Hairer's DOP853 interpolant for a step of length h from its 16 stages: rows of
    ``dense``."""
    for i in range(y_old.shape[0]):
        delta = y_new[i] - y_old[i]
        dense[0, i] = delta
        dense[1, i] = h * stages[0, i] - delta
        dense[2, i] = 2.0 * delta - h * (f_new[i] + stages[0, i])
        for r in range(_D.shape[0]):
            total = 0.0
            for j in range(_N_EXTENDED):
                total += _D[r, j] * stages[j, i]
            dense[3 + r, i] = h * total


@jit(internal=True)
def _interpolate(t, t_old, h, y_old, dense, out):
    x = (t - t_old) / h
    rows = dense.shape[0]
    for i in range(y_old.shape[0]):
        value = 0.0
        for k in range(rows):
            value += dense[rows - 1 - k, i]
            value *= x if k % 2 == 0 else 1.0 - x
        out[i] = value + y_old[i]


@jit(internal=True)
def _settled(y, rate_tol):
    size = y.shape[0] // 2
    for i in range(size):
        if abs(y[size + i]) > rate_tol[size + i]:
            return False
    return True


@jit(internal=True)
def _segment_end(profile, t, t_end):
    """The next profile breakpoint after t, or t_end: steps end there (ω̇ jumps)."""
    for k in range(profile.times.shape[0]):
        if profile.times[k] > t:
            return min(t_end, profile.times[k])
    return t_end


@jit(internal=True)
def error_norm(stages, y, y_new, h_abs, steps, scale, err5, err3, first, last):
    """DOP853's combined 5th/3rd-order error estimate of the step just taken, over the
    components ``first`` … ``last − 1`` of y."""
    size = last - first
    for i in range(first, last):
        err5[i] = 0.0
        err3[i] = 0.0
    for j in range(N_STAGES + 1):
        for i in range(first, last):
            err5[i] += stages[j, i] * _E5[j]
            err3[i] += stages[j, i] * _E3[j]
    norm5 = 0.0
    norm3 = 0.0
    for i in range(first, last):
        scale[i] = steps.atol[i] + max(abs(y[i]), abs(y_new[i])) * steps.rtol
        norm5 += (err5[i] / scale[i]) ** 2
        norm3 += (err3[i] / scale[i]) ** 2
    total = (norm5 + 0.01 * norm3) * size
    if norm5 == 0.0 or total == 0.0:  # (an estimate that underflows to zero)
        return 0.0
    return h_abs * norm5 / np.sqrt(total)


@jit(internal=True, gil=True)
def _stop_requested(t):
    """:func:`._watch.watch_hook` at time ``t``, in object mode: True to stop the run."""
    with numba.objmode(stop="boolean"):
        stop = watch_hook(t)
    return stop


@jit
def integrate(
    kernels, y, t0, t_end, t_eval, p, profile, steps, settle, out_y, step_times, drive, contact
):
    """Integrate dy/dt = rhs from (t0, y) to t_end; samples at ``t_eval`` into ``out_y``.

    ``y`` holds the initial state and is updated in place: on return it is the state at
    the returned time (also after a failure, for a continuation by another method).  The
    settle event (:class:`SettleControl`): every rate below its tolerance, continuously
    for ``settle.hold`` seconds; the settle time is when that began.  The first
    ``len(step_times)`` step end times are recorded.  With ``drive`` (a MotorDrive, else
    None) the spin is free and y is (q, φ, q̇, ω).  With ``contact`` (a ContactSet, else
    None) the balls touch: a step that closes an open gap ends at the impact, which is
    resolved there (:mod:`._contact`); its ``closed`` flags are updated in place.  Returns
    an :class:`Integration`.

    One long function on purpose: numba compiles each function a caller reaches with all
    of its callees again, so the step loop keeps the right-hand side (:func:`_fun`, the
    largest) two calls deep; the first run then compiles in a few seconds instead of ten.
    """
    size = y.shape[0]
    local = p.copy()  # p with ω(t) in place
    scratch = new_workspace(size // 2 if drive is None else size // 2 - 1)
    stages = np.empty((_N_EXTENDED, size))
    dense = np.empty((3 + _D.shape[0], size))
    work = np.empty(size)
    y_new = np.empty(size)
    f = np.empty(size)
    f_new = np.empty(size)
    scale = np.empty(size)
    err5 = np.empty(size)
    err3 = np.empty(size)
    sample = 0
    n_samples = t_eval.shape[0]
    nfev = 0
    accepted = 0
    rejected = 0
    settle_time = -1.0
    settled_since = -1.0
    t = t0
    if contact is not None:  # balls that start touching: close them, or resolve the impact
        if not _after_contact_event(
            kernels, t, y, f, local, profile, scratch, drive, contact, True
        ):
            status = _failure(contact)
            return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
    if not _fun(kernels, t, y, local, profile, f, scratch, drive, contact):
        status = _failure(contact)
        return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
    nfev += 1
    while sample < n_samples and t_eval[sample] <= t0:
        for i in range(size):
            out_y[sample, i] = y[i]
        sample += 1
    segment_end = _segment_end(profile, t, t_end)
    if steps.first_step > 0.0:
        h_abs = steps.first_step
    else:  # select_initial_step of SciPy (Hairer et al., Sec. II.4)
        h0 = trial_step(y, f, steps, abs(segment_end - t), scale, work)
        _fun(kernels, t + h0, work, local, profile, f_new, scratch, drive, contact)
        nfev += 1
        h_abs = first_step(f, f_new, h0, steps, abs(segment_end - t), scale, err5)
    while t < t_end:
        if accepted >= steps.max_steps:
            status = IntegratorStatus.MAX_STEPS
            return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
        min_step = 10.0 * abs(math.nextafter(t, math.inf) - t)
        h_abs = min(max(h_abs, min_step), steps.max_step)
        step_rejected = False
        while True:  # one accepted step, with step-size control
            if h_abs < min_step:
                status = IntegratorStatus.STEP_TOO_SMALL
                return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
            t_new = t + h_abs
            if t_new > segment_end:
                t_new = segment_end
            h = t_new - t
            h_abs = abs(h)
            for i in range(size):
                stages[0, i] = f[i]
            for s in range(1, N_STAGES):
                combine_stages(stages, TABLEAU_A[s], h, y, work)
                if not _fun(
                    kernels,
                    t + TABLEAU_C[s] * h,
                    work,
                    local,
                    profile,
                    stages[s],
                    scratch,
                    drive,
                    contact,
                ):
                    status = _failure(contact)
                    return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
            combine_stages(stages, TABLEAU_B, h, y, y_new)
            if not _fun(kernels, t_new, y_new, local, profile, f_new, scratch, drive, contact):
                status = _failure(contact)
                return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
            nfev += N_STAGES
            for i in range(size):
                stages[N_STAGES, i] = f_new[i]
            norm = error_norm(stages, y, y_new, h_abs, steps, scale, err5, err3, 0, y.shape[0])
            accept, factor = step_factor(norm, step_rejected)
            h_abs *= factor
            if accept:
                break
            step_rejected = True
            rejected += 1
        if accepted < step_times.shape[0]:
            step_times[accepted] = t_new
        accepted += 1
        overlap = False  # an open gap closed within the step: find the impact
        if contact is not None:
            overlap = open_gap_negative(contact, y_new)
        impact = False
        if overlap or (sample < n_samples and t_eval[sample] <= t_new):
            for s in range(N_STAGES + 1, _N_EXTENDED):  # the interpolant's extra stages
                combine_stages(stages, TABLEAU_A[s], h, y, work)
                _fun(
                    kernels,
                    t + TABLEAU_C[s] * h,
                    work,
                    local,
                    profile,
                    stages[s],
                    scratch,
                    drive,
                    contact,
                )
            _dense_rows(h, y, y_new, f_new, stages, dense)
            nfev += _N_EXTENDED - N_STAGES - 1
            if overlap:
                x = earliest_impact(contact, y, y_new, dense)
                if x >= 0.0:  # the step ends at the impact
                    impact = True
                    t_new = t + x * h
                    _interpolate(t_new, t, h, y, dense, y_new)
            while sample < n_samples and t_eval[sample] <= t_new:
                _interpolate(t_eval[sample], t, h, y, dense, out_y[sample])
                sample += 1
        t = t_new
        for i in range(size):
            y[i] = y_new[i]
            f[i] = f_new[i]
        if contact is not None:
            if not _after_contact_event(
                kernels, t, y, f, local, profile, scratch, drive, contact, impact
            ):
                status = _failure(contact)
                return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
        for i in range(size):
            if not abs(y[i]) <= settle.blow_up[i]:  # also catches NaN
                status = IntegratorStatus.BLOW_UP
                return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
        if accepted % CHECK_EVERY == 0 and _stop_requested(t):  # progress, Ctrl-C (._watch)
            status = IntegratorStatus.INTERRUPTED
            return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
        if t >= segment_end and t < t_end:
            segment_end = _segment_end(profile, t, t_end)
        if _settled(y, settle.rate_tol):
            if settled_since < 0.0:
                settled_since = t
            if settle_time < 0.0 and t - settled_since >= settle.hold:
                settle_time = settled_since
                if settle.stop:
                    status = IntegratorStatus.SETTLED
                    return Integration(status, t, sample, nfev, accepted, rejected, settle_time)
        else:
            settled_since = -1.0
            settle_time = -1.0
    status = IntegratorStatus.REACHED_END
    return Integration(status, t, sample, nfev, accepted, rejected, settle_time)


@jit
def torque_samples(kernels, times, states, p, profile, contact, out):
    """ω, ω̇ and the drive torque (``derive_drive_torque``) at each sample into the rows of
    ``out``; False if the mass matrix is not positive definite at some sample.  With
    ``contact`` (else None) q̈ has the forces of the pairs touching at rest at each sample."""
    size = states.shape[1] // 2
    local = p.copy()
    scratch = new_workspace(size)
    q, u, acc = scratch[0], scratch[1], scratch[2]  # what _fun leaves there
    rates = np.empty(2 * size)
    tau = np.empty(1)
    for k in range(times.shape[0]):
        if contact is not None:
            for j in range(contact.closed.shape[0]):
                contact.closed[j] = False
            close_resting(contact, states[k], size)
        if not _fun(kernels, times[k], states[k], local, profile, rates, scratch, None, contact):
            return False
        omega, omega_d = speed_at(times[k], profile)
        drive_torque(kernels, q, u, acc, local, omega_d, tau)
        out[k, 0] = omega
        out[k, 1] = omega_d
        out[k, 2] = tau[0]
    return True


@jit
def contact_event(kernels, t, y, p, profile, contact, impact):
    """The contact events of another integrator's step end (the implicit path's): at
    (t, y) resolve the impact of a gap just closed (``impact``), or open the closed pairs
    that have parted and resolve any open pair that touches without parting; the rates of
    y are updated in place and ``contact.closed`` set, exactly as between two DOP853
    steps.  False if a complementarity problem has no solution."""
    local = p.copy()
    scratch = new_workspace(y.shape[0] // 2)
    rates = np.empty(y.shape[0])
    return _after_contact_event(
        kernels, t, y, rates, local, profile, scratch, None, contact, impact
    )

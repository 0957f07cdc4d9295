"""Time integration compiled with the generated kernels (never imported on its own).

:mod:`._codegen` appends the text below the marker to the generated ``transient`` module,
which imports ``rhs`` and ``accelerations`` from the ``core`` module.

The stepper is SciPy's DOP853 (Dormand–Prince 8(5,3), Hairer's dense output of order 7)
transcribed step for step: the same tableau (imported from SciPy), the same initial-step
selection, error norm, step-size control (safety 0.9, factors 0.2…10, exponent −1/8) and
interpolant — so it takes the same steps and gives the same answer as
``scipy.integrate.solve_ivp(method="DOP853")`` (tested), while running inside numba with the
compiled right-hand side.  Added: a piecewise-linear speed profile ω(t) (ω̇ enters the Euler
terms; profile breakpoints are step boundaries), a settle event, blow-up detection.

Status codes: 0 reached t_end, 1 settled (stopped early), 2 step size too small,
3 maximum number of steps, 4 blow-up, 5 mass matrix not positive definite.
"""

from typing import TYPE_CHECKING

import numba
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop853

if TYPE_CHECKING:
    from ._kernel_stubs import SIZE, _new_workspace, accelerations, drive_torque, rhs

# --- drivers: transient ---

_N_STAGES = _dop853.N_STAGES
_A = np.ascontiguousarray(_dop853.A)
_B = np.ascontiguousarray(_dop853.B)
_C = np.ascontiguousarray(_dop853.C)
_E3 = np.ascontiguousarray(_dop853.E3)
_E5 = np.ascontiguousarray(_dop853.E5)
_D = np.ascontiguousarray(_dop853.D)
_N_EXTENDED = _dop853.N_STAGES_EXTENDED
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_ERROR_EXPONENT = -1.0 / 8.0  # error estimator of order 7
_OMEGA = 13  # index of ω in the parameter vector (PARAMETER_NAMES)


@numba.njit(cache=True, nogil=True)
def speed_at(t, profile_t, profile_w):
    """ω(t) and ω̇(t) of a piecewise-linear profile, constant beyond its ends."""
    count = profile_t.shape[0]
    if count == 1 or t <= profile_t[0]:
        return profile_w[0], 0.0
    if t >= profile_t[count - 1]:
        return profile_w[count - 1], 0.0
    k = np.searchsorted(profile_t, t, side="right") - 1
    slope = (profile_w[k + 1] - profile_w[k]) / (profile_t[k + 1] - profile_t[k])
    return profile_w[k] + slope * (t - profile_t[k]), slope


# Not inlined into its five call sites: that took numba 8 s to compile, for no speed gain.
@numba.njit(cache=True, nogil=True)
def _fun(t, y, p, local, profile_t, profile_w, out, scratch):
    if profile_t.shape[0] == 1:  # constant speed: ω is the profile's, ω̇ = 0
        local[_OMEGA] = profile_w[0]
        return rhs(y, local, 0.0, out, scratch)
    omega, omega_d = speed_at(t, profile_t, profile_w)
    local[_OMEGA] = omega
    return rhs(y, local, omega_d, out, scratch)


@numba.njit(cache=True, nogil=True)
def _combine(stages, weights, count, h, y, out):
    """out = y + h Σ_j weights[j] stages[j], j < count (rows contiguous; zero weights skipped:
    the DOP853 tableau is sparse)."""
    size = y.shape[0]
    for i in range(size):
        out[i] = 0.0
    for j in range(count):
        weight = weights[j]
        if weight != 0.0:
            for i in range(size):
                out[i] += weight * stages[j, i]
    for i in range(size):
        out[i] = y[i] + h * out[i]


@numba.njit(cache=True, nogil=True)
def _rms(x, scale):
    total = 0.0
    for i in range(x.shape[0]):
        total += (x[i] / scale[i]) ** 2
    return np.sqrt(total / x.shape[0])


@numba.njit(cache=True, nogil=True)
def _dense_coefficients(t_old, h, y_old, y_new, f_new, stages, p, local, profile_t, profile_w,
                        dense, scratch, work):  # fmt: skip
    """Hairer's DOP853 interpolant for the step (t_old, t_old + h): rows of ``dense``."""
    size = y_old.shape[0]
    for s in range(_N_STAGES + 1, _N_EXTENDED):
        _combine(stages, _A[s], s, h, y_old, work)
        _fun(t_old + _C[s] * h, work, p, local, profile_t, profile_w, stages[s], scratch)
    for i in range(size):
        delta = y_new[i] - y_old[i]
        dense[0, i] = delta
        dense[1, i] = h * stages[0, i] - delta
        dense[2, i] = 2.0 * delta - h * (f_new[i] + stages[0, i])
        for r in range(_D.shape[0]):
            total = 0.0
            for j in range(_N_EXTENDED):
                total += _D[r, j] * stages[j, i]
            dense[3 + r, i] = h * total


@numba.njit(cache=True, nogil=True)
def _interpolate(t, t_old, h, y_old, dense, out):
    x = (t - t_old) / h
    rows = dense.shape[0]
    for i in range(y_old.shape[0]):
        value = 0.0
        for k in range(rows):
            value += dense[rows - 1 - k, i]
            value *= x if k % 2 == 0 else 1.0 - x
        out[i] = value + y_old[i]


@numba.njit(cache=True, nogil=True)
def _settled(y, rate_tol):
    for i in range(SIZE):
        if abs(y[SIZE + i]) > rate_tol[SIZE + i]:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def integrate(y, t0, t_end, t_eval, p, profile_t, profile_w, rtol, atol, max_step,
              first_step, max_steps, rate_tol, settle_hold, stop_on_settle, blow_up,
              out_y, step_times):  # fmt: skip
    """Integrate dy/dt = rhs from (t0, y) to t_end; samples at ``t_eval`` into ``out_y``.

    ``y`` holds the initial state and is updated in place: on return it is the state at
    the returned time (also after a failure, for a continuation by another method).

    ``atol``, ``rate_tol`` (settle tolerance of each rate) and ``blow_up`` (bound of each
    |y_i|) are per component.  The settle event: every rate below its tolerance,
    continuously for ``settle_hold`` seconds; the settle time is when that began.
    Returns (status, t, n_samples, nfev, n_accepted, n_rejected, settle_time) with
    settle_time −1 if never settled; the first ``len(step_times)`` step end times are
    recorded.
    """
    size = y.shape[0]
    local = p.copy()  # p with ω(t) in place
    scratch = _new_workspace()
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
    if not _fun(t, y, p, local, profile_t, profile_w, f, scratch):
        return 5, t, sample, nfev, accepted, rejected, settle_time
    nfev += 1
    while sample < n_samples and t_eval[sample] <= t0:
        for i in range(size):
            out_y[sample, i] = y[i]
        sample += 1
    # breakpoints of the profile end steps, like t_bound (ω̇ jumps there)
    segment_end = t_end
    for k in range(profile_t.shape[0]):
        if profile_t[k] > t:
            segment_end = min(t_end, profile_t[k])
            break
    if first_step > 0.0:
        h_abs = first_step
    else:  # select_initial_step of SciPy (Hairer et al., Sec. II.4)
        for i in range(size):
            scale[i] = atol[i] + abs(y[i]) * rtol
        d0 = _rms(y, scale)
        d1 = _rms(f, scale)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, abs(segment_end - t))
        for i in range(size):
            work[i] = y[i] + h0 * f[i]
        _fun(t + h0, work, p, local, profile_t, profile_w, f_new, scratch)
        nfev += 1
        for i in range(size):
            err5[i] = f_new[i] - f[i]
        d2 = _rms(err5, scale) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100.0 * h0, h1, abs(segment_end - t), max_step)
    while t < t_end:
        if accepted >= max_steps:
            return 3, t, sample, nfev, accepted, rejected, settle_time
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = min(max(h_abs, min_step), max_step)
        step_rejected = False
        while True:
            if h_abs < min_step:
                return 2, t, sample, nfev, accepted, rejected, settle_time
            t_new = t + h_abs
            if t_new > segment_end:
                t_new = segment_end
            h = t_new - t
            h_abs = abs(h)
            for i in range(size):
                stages[0, i] = f[i]
            for s in range(1, _N_STAGES):
                _combine(stages, _A[s], s, h, y, work)
                if not _fun(t + _C[s] * h, work, p, local, profile_t, profile_w, stages[s],
                            scratch):  # fmt: skip
                    return 5, t, sample, nfev, accepted, rejected, settle_time
            _combine(stages, _B, _N_STAGES, h, y, y_new)
            if not _fun(t_new, y_new, p, local, profile_t, profile_w, f_new, scratch):
                return 5, t, sample, nfev, accepted, rejected, settle_time
            nfev += _N_STAGES
            for i in range(size):
                stages[_N_STAGES, i] = f_new[i]
            for i in range(size):
                err5[i] = 0.0
                err3[i] = 0.0
            for j in range(_N_STAGES + 1):
                for i in range(size):
                    err5[i] += stages[j, i] * _E5[j]
                    err3[i] += stages[j, i] * _E3[j]
            norm5 = 0.0
            norm3 = 0.0
            for i in range(size):
                scale[i] = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
                norm5 += (err5[i] / scale[i]) ** 2
                norm3 += (err3[i] / scale[i]) ** 2
            if norm5 == 0.0 and norm3 == 0.0:
                error_norm = 0.0
            else:
                error_norm = h_abs * norm5 / np.sqrt((norm5 + 0.01 * norm3) * size)
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * error_norm**_ERROR_EXPONENT)
                if step_rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * error_norm**_ERROR_EXPONENT)
            step_rejected = True
            rejected += 1
        if accepted < step_times.shape[0]:
            step_times[accepted] = t_new
        accepted += 1
        if sample < n_samples and t_eval[sample] <= t_new:
            _dense_coefficients(t, h, y, y_new, f_new, stages, p, local, profile_t,
                                profile_w, dense, scratch, work)  # fmt: skip
            nfev += _N_EXTENDED - _N_STAGES - 1
            while sample < n_samples and t_eval[sample] <= t_new:
                _interpolate(t_eval[sample], t, h, y, dense, out_y[sample])
                sample += 1
        t = t_new
        for i in range(size):
            y[i] = y_new[i]
            f[i] = f_new[i]
        for i in range(size):
            if not abs(y[i]) <= blow_up[i]:  # also catches NaN
                return 4, t, sample, nfev, accepted, rejected, settle_time
        if t >= segment_end and t < t_end:
            segment_end = t_end
            for k in range(profile_t.shape[0]):
                if profile_t[k] > t:
                    segment_end = min(t_end, profile_t[k])
                    break
        if _settled(y, rate_tol):
            if settled_since < 0.0:
                settled_since = t
            if settle_time < 0.0 and t - settled_since >= settle_hold:
                settle_time = settled_since
                if stop_on_settle:
                    return 1, t, sample, nfev, accepted, rejected, settle_time
        else:
            settled_since = -1.0
            settle_time = -1.0
    return 0, t, sample, nfev, accepted, rejected, settle_time


@numba.njit(cache=True, nogil=True)
def torque_samples(times, states, p, profile_t, profile_w, out):
    """Drive torque (Eq. of ``derive_drive_torque``) and ω at each sample; False on failure."""
    local = np.empty(p.shape[0])
    q = np.empty(SIZE)
    u = np.empty(SIZE)
    acc = np.empty(SIZE)
    mass_matrix = np.empty((SIZE, SIZE))
    forcing = np.empty(SIZE)
    factor = np.empty((SIZE, SIZE))
    tau = np.empty(1)
    for k in range(times.shape[0]):
        omega, omega_d = speed_at(times[k], profile_t, profile_w)
        for i in range(p.shape[0]):
            local[i] = p[i]
        local[_OMEGA] = omega
        for i in range(SIZE):
            q[i] = states[k, i]
            u[i] = states[k, SIZE + i]
        if not accelerations(q, u, local, omega_d, acc, mass_matrix, forcing, factor):
            return False
        drive_torque(q, u, acc, local, omega_d, tau)
        out[k, 0] = omega
        out[k, 1] = omega_d
        out[k, 2] = tau[0]
    return True

"""Algorithms compiled inside every generated model module (never imported on its own).

:mod:`._codegen` appends the text below the marker to the generated kernels, so these
functions call that module's ``mass_forcing``, ``equilibrium`` … directly and numba caches
kernels and drivers together.  Status codes of :func:`newton_starts` are those of
``NEWTON_STATUS`` in :mod:`._model`.
"""

from typing import TYPE_CHECKING

import numba
import numpy as np

from ._linalg import (
    cholesky_factor,
    cholesky_solve,
    cholesky_substitute,
    lu_determinant_sign,
    lu_solve,
)

if TYPE_CHECKING:
    from ._kernel_stubs import (
        N_BALLS,
        SIZE,
        characteristic_terms,
        equilibrium,
        linearization,
        mass,
        mass_forcing,
        parameter_jacobian,
        rate_matrix,
    )

# --- drivers: core ---


# The rhs hot path inlines its Cholesky solve (2.2 -> 2.4 M evaluations/s); everything else
# calls the shared compiled one, which keeps cold compile times down.
_factor_inline = numba.njit(cache=True, nogil=True, inline="always")(cholesky_factor.py_func)
_substitute_inline = numba.njit(cache=True, nogil=True, inline="always")(
    cholesky_substitute.py_func
)


def workspace():
    """Scratch arrays for :func:`rhs`: q, u, q̈, M, f, Cholesky factor (all C-contiguous;
    views of one block would be typed non-contiguous by numba and run 1.5x slower)."""
    return (np.empty(SIZE), np.empty(SIZE), np.empty(SIZE), np.empty((SIZE, SIZE)),
            np.empty(SIZE), np.empty((SIZE, SIZE)))  # fmt: skip


@numba.njit(cache=True, nogil=True, inline="always")
def accelerations(q, u, p, omega_d, out, mass_matrix, forcing, factor):
    """q̈ = M(q)⁻¹ f(q, u) into ``out``; False if M is not positive definite."""
    mass_forcing(q, u, p, omega_d, mass_matrix, forcing)
    if not _factor_inline(mass_matrix, factor):
        return False
    _substitute_inline(factor, forcing, out)
    return True


@numba.njit(cache=True, nogil=True, inline="always")
def rhs(y, p, omega_d, dy, scratch):
    """First-order form: y = (q, u), dy/dt = (u, M⁻¹ f); ``scratch`` from :func:`workspace`."""
    q, u, acc, mass_matrix, forcing, factor = scratch
    for i in range(SIZE):
        q[i] = y[i]
        u[i] = y[SIZE + i]
    ok = accelerations(q, u, p, omega_d, acc, mass_matrix, forcing, factor)
    for i in range(SIZE):
        dy[i] = u[i]
        dy[SIZE + i] = acc[i]
    return ok


@numba.njit(cache=True, nogil=True)
def _new_workspace():
    return (np.empty(SIZE), np.empty(SIZE), np.empty(SIZE), np.empty((SIZE, SIZE)),
            np.empty(SIZE), np.empty((SIZE, SIZE)))  # fmt: skip


@numba.njit(cache=True, nogil=True)
def rhs_batch(states, p, omega_d, out):
    """``rhs`` for each row of ``states``; returns how many rows failed (M not SPD)."""
    scratch = _new_workspace()
    failed = 0
    for k in range(states.shape[0]):
        if not rhs(states[k], p, omega_d, out[k], scratch):
            failed += 1
    return failed


@numba.njit(cache=True, nogil=True)
def rhs_repeat(y, p, omega_d, count):
    """``rhs`` ``count`` times at a moving state (the compiled-loop throughput benchmark)."""
    scratch = _new_workspace()
    dy = np.empty(2 * SIZE)
    state = y.copy()
    checksum = 0.0
    for k in range(count):
        state[0] = y[0] * (1.0 + 1e-12 * k)
        rhs(state, p, omega_d, dy, scratch)
        checksum += dy[2 * SIZE - 1]
    return checksum


@numba.njit(cache=True, nogil=True)
def _scaled_norm(values, scale):
    total = 0.0
    for j in range(values.shape[0]):
        total += (values[j] / scale[j]) ** 2
    return np.sqrt(total)


@numba.njit(cache=True, nogil=True)
def _scaled_max(values, scale):
    largest = 0.0
    for j in range(values.shape[0]):
        largest = max(largest, abs(values[j] / scale[j]))
    return largest


@numba.njit(cache=True, nogil=True)
def _regularized_step(jac, values, residual_scale, variable_scale, step, work):
    """Solve (JsᵀJs + μI) s = −JsᵀEs in scaled variables (Js = D_E⁻¹ J D_x), step = D_x s."""
    size = values.shape[0]
    normal = np.empty((size, size))
    gradient = np.empty(size)
    trace = 0.0
    for i in range(size):
        total = 0.0
        for k in range(size):
            total -= jac[k, i] * variable_scale[i] * values[k] / residual_scale[k] ** 2
        gradient[i] = total
        for j in range(size):
            total = 0.0
            for k in range(size):
                total += jac[k, i] * jac[k, j] / residual_scale[k] ** 2
            normal[i, j] = total * variable_scale[i] * variable_scale[j]
        trace += normal[i, i]
    for i in range(size):
        normal[i, i] += 1e-12 * trace / size + 1e-300
    if not cholesky_solve(normal, gradient, step, work):
        return False
    for i in range(size):
        step[i] *= variable_scale[i]
    return True


@numba.njit(cache=True, nogil=True)
def _rotor_correction(x, values, jac, rotor_jac, rotor_rhs, rotor_step, rotor_work):
    """One Newton step on the five rotor equations with the balls held (in place)."""
    for i in range(5):
        rotor_rhs[i] = -values[i]
        for j in range(5):
            rotor_jac[i, j] = jac[i, j]
    if lu_solve(rotor_jac, rotor_rhs, rotor_step, rotor_work) == 0.0:
        return False
    for i in range(5):
        x[i] += rotor_step[i]
    return True


@numba.njit(cache=True, nogil=True)
def newton_solve(x, p, residual_scale, variable_scale, tol, max_iter, max_step):
    """Damped Newton with the exact Jacobian from ``x`` (updated in place).

    The rotor coordinates follow the balls almost linearly and their equations are stiff
    (k ≫ the ball moments): so the rotor is first solved with the balls held, and each
    trial point of the line search gets one rotor correction before its residual is judged
    — the merit is then, in effect, that of the ball equations on the rotor's slow manifold,
    and full Newton steps are accepted where a plain merit would backtrack.
    Returns (status, iterations, scaled max residual, smallest/largest LU pivot).
    """
    size = x.shape[0]
    values = np.empty(size)
    jac = np.empty((size, size))
    trial_values = np.empty(size)
    trial_jac = np.empty((size, size))
    scaled = np.empty((size, size))
    step = np.empty(size)
    trial = np.empty(size)
    work = np.empty((size, size))
    rotor_jac = np.empty((5, 5))
    rotor_rhs = np.empty(5)
    rotor_step = np.empty(5)
    rotor_work = np.empty((5, 5))
    for _ in range(2):
        equilibrium(x, p, values, jac)
        if not _rotor_correction(x, values, jac, rotor_jac, rotor_rhs, rotor_step, rotor_work):
            break
    equilibrium(x, p, values, jac)
    pivots = 1.0
    for iteration in range(max_iter):
        if _scaled_max(values, residual_scale) <= tol:
            return 0, iteration, _scaled_max(values, residual_scale), pivots
        # Solve in scaled variables (rows by the residual scales, columns by the variable
        # scales) so that the pivot ratio measures singularity, not units: light balls make
        # the ball rows of the raw Jacobian ~1e-9 of the rotor rows.
        for i in range(size):
            step[i] = -values[i] / residual_scale[i]
            for j in range(size):
                scaled[i, j] = jac[i, j] * variable_scale[j] / residual_scale[i]
        pivots = lu_solve(scaled, step, step, work)
        for j in range(size):
            step[j] *= variable_scale[j]
        if pivots < 1e-10:
            # Singular or nearly: a continuum of equilibria, a fold.  A Levenberg–Marquardt
            # step (almost the minimum-norm one) still converges onto the solution set.
            if not _regularized_step(jac, values, residual_scale, variable_scale, step, work):
                return 2, iteration, _scaled_max(values, residual_scale), pivots
        longest = _scaled_max(step, variable_scale)
        if longest > max_step:
            for j in range(size):
                step[j] *= max_step / longest
        current = _scaled_norm(values, residual_scale)
        alpha = 1.0
        accepted = False
        for _ in range(30):
            for j in range(size):
                trial[j] = x[j] + alpha * step[j]
            equilibrium(trial, p, trial_values, trial_jac)
            if _scaled_norm(trial_values, residual_scale) < (1.0 - 1e-4 * alpha) * current:
                accepted = True
                break
            if _rotor_correction(trial, trial_values, trial_jac, rotor_jac, rotor_rhs,
                                 rotor_step, rotor_work):  # fmt: skip
                equilibrium(trial, p, trial_values, trial_jac)
                if _scaled_norm(trial_values, residual_scale) < (1.0 - 1e-4 * alpha) * current:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            return 3, iteration, _scaled_max(values, residual_scale), pivots
        # explicit loops: numba's array-to-slice assignment pulls in seconds of compile time
        # (its shape-mismatch message machinery)
        for i in range(size):
            x[i] = trial[i]
            values[i] = trial_values[i]
            for j in range(size):
                jac[i, j] = trial_jac[i, j]
    return 1, max_iter, _scaled_max(values, residual_scale), pivots


@numba.njit(cache=True, nogil=True)
def newton_starts(starts, p, residual_scale, variable_scale, tol, max_iter, max_step,
                  states, status, iterations, residuals, pivots):  # fmt: skip
    """:func:`newton_solve` from every row of ``starts``; results in the output arrays."""
    for k in range(starts.shape[0]):
        x = starts[k].copy()
        code, count, res, piv = newton_solve(
            x, p, residual_scale, variable_scale, tol, max_iter, max_step
        )
        for j in range(x.shape[0]):
            states[k, j] = x[j]
        status[k] = code
        iterations[k] = count
        residuals[k] = res
        pivots[k] = piv


@numba.njit(cache=True, nogil=True)
def _solve_columns(mass_matrix, columns, out, work):
    """out = M⁻¹ columns (M factored once); False if M is not positive definite."""
    if not cholesky_factor(mass_matrix, work):
        return False
    column = np.empty(SIZE)
    solved = np.empty(SIZE)
    for j in range(columns.shape[1]):
        for i in range(SIZE):
            column[i] = columns[i, j]
        cholesky_substitute(work, column, solved)
        for i in range(SIZE):
            out[i, j] = solved[i]
    return True


@numba.njit(cache=True, nogil=True)
def equilibrium_state_matrix(q, p, out):
    """A = [[0, I], [−M⁻¹ ∂E/∂q, M⁻¹ G]] of the first-order system at an equilibrium q."""
    mass_matrix = np.empty((SIZE, SIZE))
    values = np.empty(SIZE)
    jac = np.empty((SIZE, SIZE))
    rates = np.empty((SIZE, SIZE))
    work = np.empty((SIZE, SIZE))
    mass(q, p, mass_matrix)
    equilibrium(q, p, values, jac)
    rate_matrix(q, p, rates)
    out[...] = 0.0
    for i in range(SIZE):
        out[i, SIZE + i] = 1.0
    ok = _solve_columns(mass_matrix, -jac, out[SIZE:, :SIZE], work)
    return ok and _solve_columns(mass_matrix, rates, out[SIZE:, SIZE:], work)


@numba.njit(cache=True, nogil=True)
def characteristic(q, p, out):
    """Eq. (32): d_i for each ball (NaN where the perpendicular to the spin axis is undefined)."""
    numerator = np.empty(N_BALLS)
    norm_sq = np.empty(N_BALLS)
    characteristic_terms(q, p, numerator, norm_sq)
    for i in range(N_BALLS):
        out[i] = numerator[i] / np.sqrt(norm_sq[i]) if norm_sq[i] > 0.0 else np.nan


@numba.njit(cache=True, nogil=True)
def describe_batch(states, p, state_matrices, values, jacobians, distances):
    """For each row q of ``states``: A (equilibrium_state_matrix), E, ∂E/∂q and d_i.

    Returns False if the mass matrix is not positive definite at some row.
    """
    ok = True
    for k in range(states.shape[0]):
        q = states[k].copy()
        ok = equilibrium_state_matrix(q, p, state_matrices[k]) and ok
        equilibrium(q, p, values[k], jacobians[k])
        characteristic(q, p, distances[k])
    return ok


@numba.njit(cache=True, nogil=True)
def _continuation_matrix(z, p, lam_index, var_scale, lam_scale, res_scale, local, values, jac,
                         pjac, matrix):  # fmt: skip
    """Scaled [∂E/∂x  ∂E/∂λ] at z = (q / var_scale, λ / lam_scale) into the top rows."""
    n = SIZE
    q = np.empty(n)
    for i in range(n):
        q[i] = z[i] * var_scale[i]
    for i in range(p.shape[0]):
        local[i] = p[i]
    local[lam_index] = z[n] * lam_scale
    equilibrium(q, local, values, jac)
    parameter_jacobian(q, local, pjac)
    for i in range(n):
        for j in range(n):
            matrix[i, j] = jac[i, j] * var_scale[j] / res_scale[i]
        matrix[i, n] = pjac[i, lam_index] * lam_scale / res_scale[i]


@numba.njit(cache=True, nogil=True)
def _continuation_scratch(p):
    """Scratch of the corrector and the tangent: p copy, E, ∂E/∂q, ∂E/∂p, the bordered
    matrix, two (5+n+1)-vectors and LU workspace."""
    n = SIZE
    return (
        np.empty(p.shape[0]),
        np.empty(n),
        np.empty((n, n)),
        np.empty((n, p.shape[0])),
        np.empty((n + 1, n + 1)),
        np.empty(n + 1),
        np.empty(n + 1),
        np.empty((n + 1, n + 1)),
    )


@numba.njit(cache=True, nogil=True)
def corrector(z, z_pred, direction, p, lam_index, var_scale, lam_scale, res_scale, tol,
              max_iter):  # fmt: skip
    """Newton on [E(z) = 0, direction·(z − z_pred) = 0] from z (in place): the
    pseudo-arclength corrector (``direction`` = e_λ fixes λ).  Returns (ok, iterations)."""
    n = SIZE
    local, values, jac, pjac, matrix, residual_vec, step, work = _continuation_scratch(p)
    for iteration in range(max_iter + 1):
        _continuation_matrix(z, p, lam_index, var_scale, lam_scale, res_scale, local, values,
                             jac, pjac, matrix)  # fmt: skip
        largest = 0.0
        constraint = 0.0
        for i in range(n):
            residual_vec[i] = -values[i] / res_scale[i]
            largest = max(largest, abs(residual_vec[i]))
        for i in range(n + 1):
            constraint += direction[i] * (z[i] - z_pred[i])
            matrix[n, i] = direction[i]
        residual_vec[n] = -constraint
        largest = max(largest, abs(constraint))
        if largest <= tol:
            return True, iteration
        if iteration == max_iter or lu_solve(matrix, residual_vec, step, work) == 0.0:
            return False, iteration
        for i in range(n + 1):
            z[i] += step[i]
    return False, max_iter


@numba.njit(cache=True, nogil=True)
def tangent(z, reference, p, lam_index, var_scale, lam_scale, res_scale, out):
    """Unit tangent of the branch at z, oriented along ``reference``; returns
    sign det [[∂E/∂x, ∂E/∂λ], [tᵀ]] (its change marks a branch point)."""
    n = SIZE
    local, values, jac, pjac, matrix, rhs_vec, _, work = _continuation_scratch(p)
    rhs_vec[:] = 0.0
    _continuation_matrix(z, p, lam_index, var_scale, lam_scale, res_scale, local, values, jac,
                         pjac, matrix)  # fmt: skip
    for i in range(n + 1):
        matrix[n, i] = reference[i]
    rhs_vec[n] = 1.0
    if lu_solve(matrix, rhs_vec, out, work) == 0.0:
        return 0.0
    norm = 0.0
    for i in range(n + 1):
        norm += out[i] ** 2
    norm = np.sqrt(norm)
    for i in range(n + 1):
        out[i] /= norm
        matrix[n, i] = out[i]
    return lu_determinant_sign(matrix, work)


@numba.njit(cache=True, nogil=True)
def trace_branch(z0, t0, p, lam_index, var_scale, lam_scale, res_scale, lam_lo, lam_hi, ds,
                 ds_min, ds_max, tol, bounds, out_z, out_t, out_det, out_ds):  # fmt: skip
    """Pseudo-arclength continuation from z0 along t0 (scaled coordinates) until λ leaves
    [lam_lo, lam_hi] (last point put on the bound), the branch closes, leaves ``bounds``
    (|x_i| ≤ bounds_i) or ``len(out_z)`` points are stored.  Adaptive step: halved on a
    failed corrector, grown 1.5x after fast convergence.  Returns (points, status): 0 left
    the range, 1 step underflow, 2 left the domain, 3 closed loop, 4 point limit."""
    n = SIZE
    z = z0.copy()
    t = t0.copy()
    z_pred = np.empty(n + 1)
    z_new = np.empty(n + 1)
    t_new = np.empty(n + 1)
    fixed = np.zeros(n + 1)
    fixed[n] = 1.0
    det = tangent(z, t, p, lam_index, var_scale, lam_scale, res_scale, t_new)
    for i in range(n + 1):
        t[i] = t_new[i]
        out_z[0, i] = z[i]
        out_t[0, i] = t[i]
    out_det[0] = det
    out_ds[0] = 0.0
    count = 1
    while count < out_z.shape[0]:
        while True:
            for i in range(n + 1):
                z_pred[i] = z[i] + ds * t[i]
                z_new[i] = z_pred[i]
            ok, iterations = corrector(z_new, z_pred, t, p, lam_index, var_scale, lam_scale,
                                       res_scale, tol, 8)  # fmt: skip
            jump = 0.0
            for i in range(n + 1):
                jump = max(jump, abs(z_new[i] - z[i]))
            if ok and jump <= 2.0 * ds:
                break
            ds *= 0.5
            if ds < ds_min:
                return count, 1
        det = tangent(z_new, t, p, lam_index, var_scale, lam_scale, res_scale, t_new)
        lam = z_new[n] * lam_scale
        if lam > lam_hi or lam < lam_lo:
            bound = lam_hi if lam > lam_hi else lam_lo
            share = (bound / lam_scale - z[n]) / (z_new[n] - z[n])
            for i in range(n + 1):
                z_pred[i] = z[i] + share * (z_new[i] - z[i])
            z_pred[n] = bound / lam_scale
            for i in range(n + 1):
                z_new[i] = z_pred[i]
            if corrector(z_new, z_pred, fixed, p, lam_index, var_scale, lam_scale, res_scale,
                         tol, 8)[0]:  # fmt: skip
                for i in range(n + 1):
                    out_z[count, i] = z_new[i]
                    out_t[count, i] = t_new[i]
                out_det[count] = det
                out_ds[count] = share * ds
                count += 1
            return count, 0
        for i in range(n):
            if abs(z_new[i] * var_scale[i]) > bounds[i]:
                return count, 2
        for i in range(n + 1):
            out_z[count, i] = z_new[i]
            out_t[count, i] = t_new[i]
        out_det[count] = det
        out_ds[count] = ds
        count += 1
        closing = 0.0
        for i in range(n + 1):
            closing = max(closing, abs(z_new[i] - out_z[0, i]))
        if count > 10 and closing < 0.5 * ds:
            return count, 3
        for i in range(n + 1):
            z[i] = z_new[i]
            t[i] = t_new[i]
        if iterations <= 2:
            ds = min(1.5 * ds, ds_max)
        elif iterations >= 5:
            ds *= 0.7
    return count, 4


@numba.njit(cache=True, nogil=True)
def branch_state_matrices(points, p, lam_index, var_scale, lam_scale, out):
    """equilibrium_state_matrix at every scaled branch point (λ set per point)."""
    n = SIZE
    local = p.copy()
    q = np.empty(n)
    ok = True
    for k in range(points.shape[0]):
        for i in range(n):
            q[i] = points[k, i] * var_scale[i]
        local[lam_index] = points[k, n] * lam_scale
        ok = equilibrium_state_matrix(q, local, out[k]) and ok
    return ok


# --- drivers: linear ---


@numba.njit(cache=True, nogil=True)
def state_matrix(y, p, omega_d, out):
    """∂(dy/dt)/∂y at any state y = (q, u): [[0, I], [M⁻¹ ∂(f − M q̈)/∂q, M⁻¹ ∂f/∂u]]."""
    q = y[:SIZE].copy()
    u = y[SIZE:].copy()
    acc = np.empty(SIZE)
    if not accelerations(q, u, p, omega_d, acc, np.empty((SIZE, SIZE)), np.empty(SIZE),
                         np.empty((SIZE, SIZE))):  # fmt: skip
        return False
    mass_matrix = np.empty((SIZE, SIZE))
    jq = np.empty((SIZE, SIZE))
    ju = np.empty((SIZE, SIZE))
    work = np.empty((SIZE, SIZE))
    mass(q, p, mass_matrix)
    linearization(q, u, acc, p, omega_d, jq, ju)
    out[...] = 0.0
    for i in range(SIZE):
        out[i, SIZE + i] = 1.0
    ok = _solve_columns(mass_matrix, jq, out[SIZE:, :SIZE], work)
    return ok and _solve_columns(mass_matrix, ju, out[SIZE:, SIZE:], work)

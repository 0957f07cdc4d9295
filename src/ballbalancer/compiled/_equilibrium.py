"""Equilibrium drivers, compiled: damped Newton from many starts, and the description of
each root (state matrix at rest, residual, Jacobian, d_i).

Drivers take the model's :class:`._kernels.KernelTable` first and group their settings
and outputs in NamedTuples; sizes come from the arrays, so each is compiled once for every
number of balls.  Status codes are :class:`~ballbalancer._status.NewtonStatus`.

Compile time shapes the layout: numba compiles a function together with everything it
calls, again for each caller, so the drivers keep their call chains short — their helpers
are inlined, and what they call compiled is the linear algebra of :mod:`._linalg`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._status import NewtonStatus
from ._jit import jit
from ._kernels import characteristic_terms, equilibrium, mass, rate_matrix
from ._linalg import cholesky_factor, cholesky_substitute, lu_solve

__all__ = [
    "Descriptions",
    "NewtonResults",
    "NewtonSettings",
    "describe_batch",
    "equilibrium_state_matrix",
    "newton_starts",
]


class NewtonSettings(NamedTuple):
    """Scales and limits of :func:`newton_starts` (residual and variable scales per
    coordinate; tolerance on the largest scaled residual; iterations; largest scaled
    step)."""

    residual_scale: np.ndarray
    variable_scale: np.ndarray
    tolerance: float
    max_iterations: int
    max_step: float


class NewtonResults(NamedTuple):
    """Per start: the final state, :class:`NewtonStatus` code, iterations, largest scaled
    residual, smallest/largest LU pivot of the last step."""

    states: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    residuals: np.ndarray
    pivots: np.ndarray


class Descriptions(NamedTuple):
    """Per root: the state matrix A at rest, E, ∂E/∂q and d_i."""

    state_matrices: np.ndarray
    values: np.ndarray
    jacobians: np.ndarray
    distances: np.ndarray


@jit
def _scaled_norms(values, scale):
    """(largest |values_j / scale_j|, ‖values / scale‖₂)."""
    largest = 0.0
    total = 0.0
    for j in range(values.shape[0]):
        ratio = values[j] / scale[j]
        largest = max(largest, abs(ratio))
        total += ratio**2
    return largest, np.sqrt(total)


@jit
def _regularized_step(jac, values, settings, step, normal, gradient, work):
    """Solve (JsᵀJs + μI) s = −JsᵀEs in scaled variables (Js = D_E⁻¹ J D_x), step = D_x s;
    False if the normal matrix is not positive definite."""
    residual_scale = settings.residual_scale
    variable_scale = settings.variable_scale
    size = values.shape[0]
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
    if not cholesky_factor(normal, work):
        return False
    cholesky_substitute(work, gradient, step)
    for i in range(size):
        step[i] *= variable_scale[i]
    return True


@jit(inline=True)
def _rotor_correction(x, values, jac, rotor):
    """One Newton step on the five rotor equations with the balls held (in place);
    ``rotor``: 5×5 and 5-vector scratch (matrix, right-hand side, step, LU work)."""
    rotor_jac, rotor_rhs, rotor_step, rotor_work = rotor
    for i in range(5):
        rotor_rhs[i] = -values[i]
        for j in range(5):
            rotor_jac[i, j] = jac[i, j]
    if lu_solve(rotor_jac, rotor_rhs, rotor_step, rotor_work) == 0.0:
        return False
    for i in range(5):
        x[i] += rotor_step[i]
    return True


@jit
def newton_starts(kernels, starts, p, settings, results):
    """Damped Newton with the exact Jacobian from every row of ``starts``, into ``results``
    (:class:`NewtonResults`).

    The rotor coordinates follow the balls almost linearly and their equations are stiff
    (k ≫ the ball moments): so the rotor is first solved with the balls held, and each
    trial point of the line search gets one rotor correction before its residual is judged
    — the merit is then, in effect, that of the ball equations on the rotor's slow manifold,
    and full Newton steps are accepted where a plain merit would backtrack.  Where the
    scaled Jacobian is singular (a continuum of equilibria, a fold) a Levenberg–Marquardt
    step, almost the minimum-norm one, still converges onto the solution set.
    """
    size = starts.shape[1]
    w = (
        np.empty(size),
        np.empty((size, size)),
        np.empty(size),
        np.empty((size, size)),
        np.empty((size, size)),
        np.empty(size),
        np.empty(size),
        np.empty((size, size)),
        np.empty(size),
        (np.empty((5, 5)), np.empty(5), np.empty(5), np.empty((5, 5))),
    )
    for k in range(starts.shape[0]):
        x = starts[k].copy()
        status, iterations, residual, pivots = _newton(kernels, x, p, settings, w)
        for j in range(size):
            results.states[k, j] = x[j]
        results.status[k] = status
        results.iterations[k] = iterations
        results.residuals[k] = residual
        results.pivots[k] = pivots


@jit(inline=True)
def _newton(kernels, x, p, settings, w):
    """Newton from ``x`` (in place): (:class:`NewtonStatus`, iterations, largest scaled
    residual, smallest/largest LU pivot of the last step)."""
    values, jac, trial_values, trial_jac, scaled, step, trial, work, gradient, rotor = w
    residual_scale = settings.residual_scale
    variable_scale = settings.variable_scale
    size = x.shape[0]
    for _ in range(2):
        equilibrium(kernels, x, p, values, jac)
        if not _rotor_correction(x, values, jac, rotor):
            break
    equilibrium(kernels, x, p, values, jac)
    pivots = 1.0
    for iteration in range(settings.max_iterations):
        largest, current = _scaled_norms(values, residual_scale)
        if largest <= settings.tolerance:
            return NewtonStatus.CONVERGED, iteration, largest, pivots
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
        if pivots < 1e-10 and not _regularized_step(
            jac, values, settings, step, scaled, gradient, work
        ):
            return NewtonStatus.SINGULAR, iteration, largest, pivots
        longest = _scaled_norms(step, variable_scale)[0]
        if longest > settings.max_step:
            for j in range(size):
                step[j] *= settings.max_step / longest
        alpha = 1.0
        accepted = False
        for _ in range(30):
            for j in range(size):
                trial[j] = x[j] + alpha * step[j]
            equilibrium(kernels, trial, p, trial_values, trial_jac)
            if _scaled_norms(trial_values, residual_scale)[1] < (1.0 - 1e-4 * alpha) * current:
                accepted = True
                break
            if _rotor_correction(trial, trial_values, trial_jac, rotor):
                equilibrium(kernels, trial, p, trial_values, trial_jac)
                norm = _scaled_norms(trial_values, residual_scale)[1]
                if norm < (1.0 - 1e-4 * alpha) * current:
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            return NewtonStatus.LINE_SEARCH_FAILED, iteration, largest, pivots
        # explicit loops: numba's array-to-slice assignment pulls in seconds of compile time
        # (its shape-mismatch message machinery)
        for i in range(size):
            x[i] = trial[i]
            values[i] = trial_values[i]
            for j in range(size):
                jac[i, j] = trial_jac[i, j]
    return (
        NewtonStatus.MAX_ITERATIONS,
        settings.max_iterations,
        _scaled_norms(values, residual_scale)[0],
        pivots,
    )


@jit(inline=True)
def _state_matrix_at_rest(kernels, q, p, out, w):
    """A = [[0, I], [−M⁻¹ ∂E/∂q, M⁻¹ G]] at an equilibrium q into ``out`` (M factored once);
    False if M is not positive definite.  ``w``: scratch (M, E, ∂E/∂q, G, factor, two
    vectors)."""
    mass_matrix, values, jac, rates, factor, column, solved = w
    size = q.shape[0]
    mass(kernels, q, p, mass_matrix)
    equilibrium(kernels, q, p, values, jac)
    rate_matrix(kernels, q, p, rates)
    for i in range(2 * size):
        for j in range(2 * size):
            out[i, j] = 0.0
    for i in range(size):
        out[i, size + i] = 1.0
    if not cholesky_factor(mass_matrix, factor):
        return False
    for j in range(size):
        for i in range(size):
            column[i] = -jac[i, j]
        cholesky_substitute(factor, column, solved)
        for i in range(size):
            out[size + i, j] = solved[i]
    for j in range(size):
        for i in range(size):
            column[i] = rates[i, j]
        cholesky_substitute(factor, column, solved)
        for i in range(size):
            out[size + i, size + j] = solved[i]
    return True


@jit(inline=True)
def _state_scratch(size):
    square = (size, size)
    return (
        np.empty(square),
        np.empty(size),
        np.empty(square),
        np.empty(square),
        np.empty(square),
        np.empty(size),
        np.empty(size),
    )


@jit
def equilibrium_state_matrix(kernels, q, p, out):
    """The state matrix A of the first-order system at an equilibrium q (see
    :func:`_state_matrix_at_rest`); False if M is not positive definite."""
    return _state_matrix_at_rest(kernels, q, p, out, _state_scratch(q.shape[0]))


@jit
def characteristic(kernels, q, p, out):
    """Eq. (32): d_i for each ball (NaN where the perpendicular to the spin axis is undefined)."""
    count = out.shape[0]
    numerator = np.empty(count)
    norm_sq = np.empty(count)
    characteristic_terms(kernels, q, p, numerator, norm_sq)
    for i in range(count):
        out[i] = numerator[i] / np.sqrt(norm_sq[i]) if norm_sq[i] > 0.0 else np.nan


@jit
def describe_batch(kernels, states, p, out):
    """For each row q of ``states``: the state matrix A at rest, E, ∂E/∂q and d_i into
    ``out`` (:class:`Descriptions`).  False if M is not positive definite at some row."""
    size = states.shape[1]
    count = out.distances.shape[1]
    numerator = np.empty(count)
    norm_sq = np.empty(count)
    w = _state_scratch(size)
    ok = True
    for k in range(states.shape[0]):
        q = states[k].copy()
        ok = _state_matrix_at_rest(kernels, q, p, out.state_matrices[k], w) and ok
        equilibrium(kernels, q, p, out.values[k], out.jacobians[k])
        characteristic_terms(kernels, q, p, numerator, norm_sq)
        for i in range(count):
            d = numerator[i] / np.sqrt(norm_sq[i]) if norm_sq[i] > 0.0 else np.nan
            out.distances[k, i] = d
    return ok

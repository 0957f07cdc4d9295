"""Pseudo-arclength continuation drivers, compiled: the bordered corrector, the tangent,
the branch-tracing loop and the state matrices along a branch.

Points are scaled, z = (q / s_q, λ / s_λ).  Drivers take the model's
:class:`._kernels.KernelTable` first and a :class:`ArclengthProblem`; sizes come from the
arrays, so each is compiled once for every number of balls.  Branch ends are
:class:`~ballbalancer._status.BranchEnd`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._status import BranchEnd
from ._equilibrium import equilibrium_state_matrix
from ._jit import jit
from ._kernels import equilibrium, parameter_jacobian
from ._linalg import lu_determinant_sign, lu_solve

__all__ = [
    "ArclengthProblem",
    "TraceControls",
    "TracedPoints",
    "branch_state_matrices",
    "corrector",
    "tangent",
    "trace_branch",
]


class ArclengthProblem(NamedTuple):
    """The equations along a branch: the case's parameters ``p``, the index of the
    continuation parameter λ in them, and the scales of the coordinates, of λ and of the
    residuals."""

    p: np.ndarray
    parameter_index: int
    variable_scale: np.ndarray
    parameter_scale: float
    residual_scale: np.ndarray


class TraceControls(NamedTuple):
    """Limits of :func:`trace_branch`: the λ range, the arclength step (initial, least,
    largest), the corrector tolerance, the domain (|q_i| ≤ bounds_i) and the most points."""

    low: float
    high: float
    step: float
    min_step: float
    max_step: float
    tolerance: float
    bounds: np.ndarray
    max_points: int


class TracedPoints(NamedTuple):
    """Outputs of :func:`trace_branch` (one row per point): z, the unit tangent, the sign of
    the bordered determinant, the arclength step into the point."""

    z: np.ndarray
    tangents: np.ndarray
    determinants: np.ndarray
    steps: np.ndarray


@jit(inline=True)
def _bordered_matrix(kernels, z, problem, local, values, jac, pjac, matrix):
    """Scaled [∂E/∂x  ∂E/∂λ] at z into the top rows of ``matrix``."""
    n = z.shape[0] - 1
    q = np.empty(n)
    for i in range(n):
        q[i] = z[i] * problem.variable_scale[i]
    for i in range(problem.p.shape[0]):
        local[i] = problem.p[i]
    local[problem.parameter_index] = z[n] * problem.parameter_scale
    equilibrium(kernels, q, local, values, jac)
    parameter_jacobian(kernels, q, local, pjac)
    for i in range(n):
        for j in range(n):
            matrix[i, j] = jac[i, j] * problem.variable_scale[j] / problem.residual_scale[i]
        matrix[i, n] = (
            pjac[i, problem.parameter_index] * problem.parameter_scale / problem.residual_scale[i]
        )


@jit(inline=True)
def _scratch(size, n_params):
    """Scratch of the corrector and the tangent: p copy, E, ∂E/∂q, ∂E/∂p, the bordered
    matrix, two (5+n+1)-vectors and LU workspace."""
    return (
        np.empty(n_params),
        np.empty(size),
        np.empty((size, size)),
        np.empty((size, n_params)),
        np.empty((size + 1, size + 1)),
        np.empty(size + 1),
        np.empty(size + 1),
        np.empty((size + 1, size + 1)),
    )


@jit
def corrector(kernels, z, z_pred, direction, problem, tol, max_iter):
    """Newton on [E(z) = 0, direction·(z − z_pred) = 0] from z (in place): the
    pseudo-arclength corrector (``direction`` = e_λ fixes λ).  Returns (ok, iterations)."""
    n = z.shape[0] - 1
    local, values, jac, pjac, matrix, residual, step, work = _scratch(n, problem.p.shape[0])
    for iteration in range(max_iter + 1):
        _bordered_matrix(kernels, z, problem, local, values, jac, pjac, matrix)
        largest = 0.0
        constraint = 0.0
        for i in range(n):
            residual[i] = -values[i] / problem.residual_scale[i]
            largest = max(largest, abs(residual[i]))
        for i in range(n + 1):
            constraint += direction[i] * (z[i] - z_pred[i])
            matrix[n, i] = direction[i]
        residual[n] = -constraint
        largest = max(largest, abs(constraint))
        if largest <= tol:
            return True, iteration
        if iteration == max_iter or lu_solve(matrix, residual, step, work) == 0.0:
            return False, iteration
        for i in range(n + 1):
            z[i] += step[i]
    return False, max_iter


@jit
def tangent(kernels, z, reference, problem, out):
    """Unit tangent of the branch at z into ``out``, oriented along ``reference``; returns
    sign det [[∂E/∂x, ∂E/∂λ], [tᵀ]] (its change marks a branch point), 0 if singular."""
    n = z.shape[0] - 1
    local, values, jac, pjac, matrix, rhs, _, work = _scratch(n, problem.p.shape[0])
    rhs[:] = 0.0
    _bordered_matrix(kernels, z, problem, local, values, jac, pjac, matrix)
    for i in range(n + 1):
        matrix[n, i] = reference[i]
    rhs[n] = 1.0
    if lu_solve(matrix, rhs, out, work) == 0.0:
        return 0.0
    norm = 0.0
    for i in range(n + 1):
        norm += out[i] ** 2
    norm = np.sqrt(norm)
    for i in range(n + 1):
        out[i] /= norm
        matrix[n, i] = out[i]
    return lu_determinant_sign(matrix, work)


@jit(inline=True)
def _store(points, count, z, t, det, ds):
    for i in range(z.shape[0]):
        points.z[count, i] = z[i]
        points.tangents[count, i] = t[i]
    points.determinants[count] = det
    points.steps[count] = ds


@jit(inline=True)
def _end_on_bound(kernels, z, z_new, problem, controls, fixed):
    """The point where the step from z to z_new crosses the nearer end of the λ range, put
    on it by the corrector; its share of the step, or −1 if the corrector failed."""
    n = z.shape[0] - 1
    lam = z_new[n] * problem.parameter_scale
    bound = controls.high if lam > controls.high else controls.low
    share = (bound / problem.parameter_scale - z[n]) / (z_new[n] - z[n])
    z_pred = np.empty(n + 1)
    for i in range(n + 1):
        z_pred[i] = z[i] + share * (z_new[i] - z[i])
    z_pred[n] = bound / problem.parameter_scale
    for i in range(n + 1):
        z_new[i] = z_pred[i]
    if corrector(kernels, z_new, z_pred, fixed, problem, controls.tolerance, 8)[0]:
        return share
    return -1.0


@jit
def trace_branch(kernels, z0, t0, problem, controls, points):
    """Pseudo-arclength continuation from z0 along t0 until λ leaves [low, high] (last point
    put on the bound), the branch closes, leaves the domain or ``points`` (a
    :class:`TracedPoints`) is full.  Adaptive step: halved on a failed corrector, grown
    1.5x after fast convergence.  Returns (points stored, :class:`BranchEnd`)."""
    n = z0.shape[0] - 1
    ds = controls.step
    z = z0.copy()
    t = t0.copy()
    z_pred = np.empty(n + 1)
    z_new = np.empty(n + 1)
    t_new = np.empty(n + 1)
    fixed = np.zeros(n + 1)
    fixed[n] = 1.0
    det = tangent(kernels, z, t, problem, t_new)
    for i in range(n + 1):
        t[i] = t_new[i]
    _store(points, 0, z, t, det, 0.0)
    count = 1
    capacity = points.z.shape[0]
    while count < capacity:
        while True:
            for i in range(n + 1):
                z_pred[i] = z[i] + ds * t[i]
                z_new[i] = z_pred[i]
            ok, iterations = corrector(kernels, z_new, z_pred, t, problem, controls.tolerance, 8)
            jump = 0.0
            for i in range(n + 1):
                jump = max(jump, abs(z_new[i] - z[i]))
            if ok and jump <= 2.0 * ds:
                break
            ds *= 0.5
            if ds < controls.min_step:
                return count, BranchEnd.STEP_UNDERFLOW
        det = tangent(kernels, z_new, t, problem, t_new)
        lam = z_new[n] * problem.parameter_scale
        if lam > controls.high or lam < controls.low:
            share = _end_on_bound(kernels, z, z_new, problem, controls, fixed)
            if share >= 0.0:
                _store(points, count, z_new, t_new, det, share * ds)
                count += 1
            return count, BranchEnd.LEFT_RANGE
        for i in range(n):
            if abs(z_new[i] * problem.variable_scale[i]) > controls.bounds[i]:
                return count, BranchEnd.LEFT_DOMAIN
        _store(points, count, z_new, t_new, det, ds)
        count += 1
        closing = 0.0
        for i in range(n + 1):
            closing = max(closing, abs(z_new[i] - points.z[0, i]))
        if count > 10 and closing < 0.5 * ds:
            return count, BranchEnd.CLOSED_LOOP
        for i in range(n + 1):
            z[i] = z_new[i]
            t[i] = t_new[i]
        if iterations <= 2:
            ds = min(1.5 * ds, controls.max_step)
        elif iterations >= 5:
            ds *= 0.7
    return count, BranchEnd.POINT_LIMIT


@jit
def branch_state_matrices(kernels, points, problem, out):
    """:func:`equilibrium_state_matrix` at every scaled branch point (λ set per point)."""
    n = points.shape[1] - 1
    local = problem.p.copy()
    q = np.empty(n)
    ok = True
    for k in range(points.shape[0]):
        for i in range(n):
            q[i] = points[k, i] * problem.variable_scale[i]
        local[problem.parameter_index] = points[k, n] * problem.parameter_scale
        ok = equilibrium_state_matrix(kernels, q, local, out[k]) and ok
    return ok

"""The equations of motion, compiled: q̈ = M(q)⁻¹ f(q, q̇), the first-order right-hand side,
and its linearisation at any state.

Drivers take the model's :class:`._kernels.KernelTable` first; sizes come from the arrays
(5+n coordinates), so each driver is compiled once for every number of balls.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from ._kernels import linearization, mass, mass_forcing
from ._linalg import cholesky_factor, cholesky_solve_columns, cholesky_substitute

__all__ = ["accelerations", "new_workspace", "rhs", "rhs_once", "rhs_repeat", "state_matrix"]

# The rhs hot path inlines its Cholesky solve (2.2 -> 2.4 M evaluations/s); everything else
# calls the shared compiled one, which keeps compile times down.
_factor_inline = jit(cholesky_factor.py_func, inline=True)
_substitute_inline = jit(cholesky_substitute.py_func, inline=True)


@jit(internal=True)
def new_workspace(size):
    """Scratch arrays for :func:`rhs`: q, u, q̈, M, f, Cholesky factor (all C-contiguous;
    views of one block would be typed non-contiguous by numba and run 1.5x slower)."""
    return (
        np.empty(size),
        np.empty(size),
        np.empty(size),
        np.empty((size, size)),
        np.empty(size),
        np.empty((size, size)),
    )


@jit(inline=True)
def accelerations(kernels, q, u, p, omega_d, out, mass_matrix, forcing, factor):
    """q̈ = M(q)⁻¹ f(q, u) into ``out``; False if M is not positive definite."""
    mass_forcing(kernels, q, u, p, omega_d, mass_matrix, forcing)
    if not _factor_inline(mass_matrix, factor):
        return False
    _substitute_inline(factor, forcing, out)
    return True


@jit(inline=True)
def rhs(kernels, y, p, omega_d, dy, scratch):
    """First-order form: y = (q, u), dy/dt = (u, M⁻¹ f); ``scratch`` from
    :func:`new_workspace`.  False if M is not positive definite."""
    q, u, acc, mass_matrix, forcing, factor = scratch
    size = q.shape[0]
    for i in range(size):
        q[i] = y[i]
        u[i] = y[size + i]
    ok = accelerations(kernels, q, u, p, omega_d, acc, mass_matrix, forcing, factor)
    for i in range(size):
        dy[i] = u[i]
        dy[size + i] = acc[i]
    return ok


@jit
def rhs_once(kernels, y, p, omega_d, dy):
    """:func:`rhs` at one state (for calls from Python)."""
    return rhs(kernels, y, p, omega_d, dy, new_workspace(y.shape[0] // 2))


@jit
def rhs_repeat(kernels, y, p, omega_d, count):
    """:func:`rhs` ``count`` times at a moving state: the throughput of the compiled loop
    (``benchmarks/bench_equilibria.py``)."""
    size = y.shape[0] // 2
    scratch = new_workspace(size)
    dy = np.empty(2 * size)
    state = y.copy()
    checksum = 0.0
    for k in range(count):
        state[0] = y[0] * (1.0 + 1e-12 * k)
        rhs(kernels, state, p, omega_d, dy, scratch)
        checksum += dy[2 * size - 1]
    return checksum


@jit
def state_matrix(kernels, y, p, omega_d, out):
    """∂(dy/dt)/∂y at any state y = (q, u): [[0, I], [M⁻¹ ∂(f − M q̈)/∂q, M⁻¹ ∂f/∂u]];
    False if M is not positive definite."""
    size = y.shape[0] // 2
    q = y[:size].copy()
    u = y[size:].copy()
    acc = np.empty(size)
    square = (size, size)
    if not accelerations(
        kernels, q, u, p, omega_d, acc, np.empty(square), np.empty(size), np.empty(square)
    ):
        return False
    mass_matrix = np.empty(square)
    jq = np.empty(square)
    ju = np.empty(square)
    work = np.empty(square)
    mass(kernels, q, p, mass_matrix)
    linearization(kernels, q, u, acc, p, omega_d, jq, ju)
    out[...] = 0.0
    for i in range(size):
        out[i, size + i] = 1.0
    ok = cholesky_solve_columns(mass_matrix, jq, out[size:, :size], work)
    return ok and cholesky_solve_columns(mass_matrix, ju, out[size:, size:], work)

"""Small dense solves inside compiled kernels.

The systems are (5+n)×(5+n), n a handful of balls.  numba's ``np.linalg.solve`` goes through
LAPACK with a per-call overhead larger than the solve itself and adds ~4 s of compile time,
so the two factorisations the kernels need are written here: Cholesky for the symmetric
positive-definite mass matrix (measured 2.1× faster per right-hand side than LAPACK from
numba), LU with partial pivoting for the (unsymmetric) equilibrium Jacobian.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit

__all__ = [
    "cholesky_factor",
    "cholesky_solve_columns",
    "cholesky_substitute",
    "lu_determinant_sign",
    "lu_factor",
    "lu_solve",
    "lu_substitute_columns",
]


@jit
def cholesky_factor(matrix: np.ndarray, work: np.ndarray) -> bool:
    """Cholesky factor of symmetric positive-definite ``matrix`` into the lower triangle of
    the n×n ``work``; False if ``matrix`` is not positive definite."""
    n = matrix.shape[0]
    for j in range(n):
        s = matrix[j, j]
        for k in range(j):
            s -= work[j, k] * work[j, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        work[j, j] = d
        for i in range(j + 1, n):
            s = matrix[i, j]
            for k in range(j):
                s -= work[i, k] * work[j, k]
            work[i, j] = s / d
    return True


@jit
def cholesky_substitute(factor: np.ndarray, rhs: np.ndarray, out: np.ndarray) -> None:
    """Solve ``L Lᵀ out = rhs`` with the factor L of :func:`cholesky_factor`."""
    n = factor.shape[0]
    for i in range(n):
        s = rhs[i]
        for k in range(i):
            s -= factor[i, k] * out[k]
        out[i] = s / factor[i, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= factor[k, i] * out[k]
        out[i] = s / factor[i, i]


@jit
def cholesky_solve_columns(
    matrix: np.ndarray, columns: np.ndarray, out: np.ndarray, work: np.ndarray
) -> bool:
    """``out = matrix⁻¹ columns`` for symmetric positive-definite ``matrix``, factored once
    (``work``: n×n scratch); False if ``matrix`` is not positive definite."""
    if not cholesky_factor(matrix, work):
        return False
    size = matrix.shape[0]
    column = np.empty(size)
    solved = np.empty(size)
    for j in range(columns.shape[1]):
        for i in range(size):
            column[i] = columns[i, j]
        cholesky_substitute(work, column, solved)
        for i in range(size):
            out[i, j] = solved[i]
    return True


@jit
def lu_factor(work: np.ndarray, order: np.ndarray) -> tuple[float, float]:
    """LU with partial pivoting of ``work`` in place (multipliers below the diagonal), the
    row order in ``order``.  Returns (smallest/largest pivot magnitude, sign of det); the
    ratio is 0.0 if a pivot is exactly zero."""
    n = work.shape[0]
    for i in range(n):
        order[i] = i
    sign = 1.0
    smallest = np.inf
    largest = 0.0
    for k in range(n):
        pivot = k
        best = abs(work[k, k])
        for i in range(k + 1, n):
            if abs(work[i, k]) > best:
                best = abs(work[i, k])
                pivot = i
        if best == 0.0:
            return 0.0, 0.0
        smallest = min(smallest, best)
        largest = max(largest, best)
        if pivot != k:
            sign = -sign
            order[k], order[pivot] = order[pivot], order[k]
            for j in range(n):
                work[k, j], work[pivot, j] = work[pivot, j], work[k, j]
        if work[k, k] < 0.0:
            sign = -sign
        for i in range(k + 1, n):
            factor = work[i, k] / work[k, k]
            work[i, k] = factor
            for j in range(k + 1, n):
                work[i, j] -= factor * work[k, j]
    return smallest / largest, sign


@jit
def lu_solve(matrix: np.ndarray, rhs: np.ndarray, out: np.ndarray, work: np.ndarray) -> float:
    """Solve ``matrix @ out = rhs`` by LU with partial pivoting (``matrix`` is not modified;
    ``out`` may be ``rhs``).

    Returns the ratio of the smallest to the largest pivot magnitude (0.0 if a pivot is
    exactly zero, when ``out`` is undefined) — a cheap singularity indicator.
    """
    n = matrix.shape[0]
    for i in range(n):
        for j in range(n):
            work[i, j] = matrix[i, j]
    order = np.empty(n, dtype=np.int64)
    ratio, _ = lu_factor(work, order)
    if ratio == 0.0:
        return 0.0
    permuted = np.empty(n)
    for i in range(n):
        permuted[i] = rhs[order[i]]
    for i in range(n):
        s = permuted[i]
        for j in range(i):
            s -= work[i, j] * out[j]
        out[i] = s
    for i in range(n - 1, -1, -1):
        s = out[i]
        for j in range(i + 1, n):
            s -= work[i, j] * out[j]
        out[i] = s / work[i, i]
    return ratio


@jit
def lu_determinant_sign(matrix: np.ndarray, work: np.ndarray) -> float:
    """Sign of det(matrix) (+1, −1, or 0 if singular) by LU with partial pivoting."""
    n = matrix.shape[0]
    for i in range(n):
        for j in range(n):
            work[i, j] = matrix[i, j]
    return lu_factor(work, np.empty(n, dtype=np.int64))[1]


@jit
def lu_substitute_columns(
    work: np.ndarray, order: np.ndarray, columns: np.ndarray, out: np.ndarray
) -> None:
    """``out = matrix⁻¹ columns`` from the factors of :func:`lu_factor` (``work``, ``order``)
    of ``matrix``; ``out`` may not be ``columns``."""
    n = work.shape[0]
    width = columns.shape[1]
    for i in range(n):
        for c in range(width):
            out[i, c] = columns[order[i], c]
    for i in range(n):
        for j in range(i):
            weight = work[i, j]
            if weight != 0.0:
                for c in range(width):
                    out[i, c] -= weight * out[j, c]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, n):
            weight = work[i, j]
            if weight != 0.0:
                for c in range(width):
                    out[i, c] -= weight * out[j, c]
        inverse = 1.0 / work[i, i]
        for c in range(width):
            out[i, c] *= inverse

"""The small dense solves of the compiled kernels against numpy/LAPACK."""

import numpy as np
import pytest

from ballbalancer.compiled._linalg import (
    cholesky_factor,
    cholesky_solve_columns,
    cholesky_substitute,
    lu_determinant_sign,
    lu_solve,
)


@pytest.mark.parametrize("size", [1, 5, 7, 12])
def test_lu_solve_and_determinant_sign(size: int) -> None:
    rng = np.random.default_rng(size)
    for _ in range(20):
        matrix = rng.normal(size=(size, size))
        rhs = rng.normal(size=size)
        out, work = np.empty(size), np.empty((size, size))
        ratio = lu_solve(matrix, rhs, out, work)
        np.testing.assert_allclose(out, np.linalg.solve(matrix, rhs), rtol=1e-9, atol=1e-12)
        assert 0 < ratio <= 1
        assert lu_determinant_sign(matrix, work) == np.sign(np.linalg.det(matrix))
        aliased = rhs.copy()
        lu_solve(matrix, aliased, aliased, work)
        np.testing.assert_allclose(aliased, out, rtol=1e-14, atol=1e-15)
    singular = np.ones((size, size))
    if size > 1:
        assert lu_solve(singular, np.ones(size), np.empty(size), np.empty((size, size))) < 1e-15


def test_cholesky_solve() -> None:
    rng = np.random.default_rng(3)
    for size in (1, 7, 9):
        factor = rng.normal(size=(size, size))
        matrix = factor @ factor.T + size * np.eye(size)
        rhs = rng.normal(size=size)
        out, work = np.empty(size), np.empty((size, size))
        assert cholesky_factor(matrix, work)
        cholesky_substitute(work, rhs, out)
        np.testing.assert_allclose(out, np.linalg.solve(matrix, rhs), rtol=1e-10)
    indefinite = np.diag([1.0, -1.0])
    assert not cholesky_factor(indefinite, np.empty((2, 2)))


def test_cholesky_factor_once_substitute_many() -> None:
    """The factor is numpy's; substituting with it column by column equals the solve of all
    columns at once bit for bit."""
    rng = np.random.default_rng(4)
    size = 9
    factor = rng.normal(size=(size, size))
    matrix = factor @ factor.T + size * np.eye(size)
    work = np.empty((size, size))
    assert cholesky_factor(matrix, work)
    np.testing.assert_allclose(np.tril(work), np.linalg.cholesky(matrix), rtol=1e-12)
    columns = rng.normal(size=(size, 3))
    together = np.empty((size, 3))
    assert cholesky_solve_columns(matrix, columns, together, np.empty((size, size)))
    for j in range(3):
        out = np.empty(size)
        cholesky_substitute(work, columns[:, j].copy(), out)
        np.testing.assert_array_equal(out, together[:, j])
    assert not cholesky_factor(-matrix, work)

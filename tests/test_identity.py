"""The exact identity checker must prove true identities and reject false ones."""

import sympy as sp

from ballbalancer.model import identical

x, y, z = sp.symbols("x y z", real=True)


def test_true_identities() -> None:
    assert identical(sp.sin(x) ** 2, 1 - sp.cos(x) ** 2)
    assert identical(sp.sin(2 * x), 2 * sp.sin(x) * sp.cos(x))
    assert identical(sp.cos(x + y) ** 2 + sp.sin(x + y) ** 2, 1)
    assert identical(sp.sin(2 * (x + y)) * z, 2 * z * sp.sin(x + y) * sp.cos(x + y))


def test_false_identities() -> None:
    assert not identical(sp.sin(2 * x), sp.sin(x) * sp.cos(x))
    assert not identical(sp.sin(x) ** 3, sp.sin(x))
    assert not identical(sp.cos(x - y), sp.cos(x + y))
    # a 1e-30 perturbation is still a different polynomial: the check is exact
    assert not identical(sp.sin(x) ** 2 + sp.Rational(1, 10**30), 1 - sp.cos(x) ** 2)

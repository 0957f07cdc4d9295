"""Exact proof that two trigonometric-polynomial expressions are identical.

``simplify(a - b) == 0`` is slow and may give up without saying so.  Here every sine and
cosine is expanded to functions of single angles, replaced by polynomial variables
``S_a, C_a``, and the difference is reduced modulo ``S_a² + C_a² − 1`` (dividing each
``S_a²`` out).  The reduced form is unique, so the difference is identically zero if and only
if it reduces to the zero polynomial — a proof, not a numerical sample.
"""

from __future__ import annotations

from collections.abc import Iterable

import sympy as sp

__all__ = ["identical", "trig_canonical"]


def _angles(expr: sp.Expr) -> set[sp.Symbol]:
    found: set[sp.Symbol] = set()
    for f in expr.atoms(sp.sin, sp.cos):
        found |= f.args[0].free_symbols
    return found


def trig_canonical(expr: sp.Expr, angles: Iterable[sp.Symbol] | None = None) -> sp.Expr:
    """Canonical polynomial form of ``expr`` in ``S_a, C_a`` with ``S_a`` of degree ≤ 1."""
    expr = sp.expand_trig(sp.sympify(expr))
    angle_set = sorted(set(angles) if angles is not None else _angles(expr), key=str)
    sines = {a: sp.Symbol(f"S_{a}") for a in angle_set}
    cosines = {a: sp.Symbol(f"C_{a}") for a in angle_set}
    replacement = {}
    for a in angle_set:
        replacement[sp.sin(a)] = sines[a]
        replacement[sp.cos(a)] = cosines[a]
    poly_expr = sp.expand(expr.xreplace(replacement))
    leftover = poly_expr.atoms(sp.sin, sp.cos)
    if leftover:
        raise ValueError(f"not a polynomial in sines and cosines of single angles: {leftover}")
    for a in angle_set:
        s, c = sines[a], cosines[a]
        poly = sp.Poly(poly_expr, s)
        reduced = sp.S.Zero
        for (power,), coeff in poly.terms():
            # S^p = S^(p mod 2) (1 − C²)^(p // 2)
            reduced += coeff * s ** (power % 2) * (1 - c**2) ** (power // 2)
        poly_expr = sp.expand(reduced)
    return poly_expr


def identical(left: sp.Expr, right: sp.Expr) -> bool:
    """True when ``left ≡ right`` for all real values of their symbols (exact)."""
    return trig_canonical(sp.sympify(left) - sp.sympify(right)) == 0

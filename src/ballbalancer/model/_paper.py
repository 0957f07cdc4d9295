r"""The paper's printed equations, transcribed term by term, for checking the derivations.

Each function returns the expressions exactly as printed (hats dropped: the equilibrium
values are the coordinates' symbols).  They are *not* used to compute anything: the model is
derived from its definitions (``_newton_euler``, ``_lagrange``) and these transcriptions
check it (tests, ``ballbalancer demo``, :func:`verify_paper`).

Errata (``ballbalancer/data/errata.md``): Eq. (25), third component, has the wrong sign: the whole
printed entry must be negated (at γ = 0 the true value is ``−m_b ω² sin θ (R cos β cos θ +
x_c)``; the printed one is its negative).  The first two components are right and (26)/(27)
are unaffected because the z''' moment of Eq. (26) uses only them.
"""

from __future__ import annotations

import sympy as sp

from ._symbols import Symbols

__all__ = [
    "appendix_13",
    "eq_12",
    "eq_18",
    "eq_24",
    "eq_25_printed",
    "eq_27",
    "eq_33_numerator",
]

sin, cos = sp.sin, sp.cos


def _common(s: Symbols) -> tuple[sp.Symbol, ...]:
    x, y, z, g1, g2 = s.q[:5]
    p = s.p
    return (
        x,
        y,
        z,
        g1,
        g2,
        p("m"),
        p("eps"),
        p("psi"),
        p("m_b"),
        p("R"),
        p("k"),
        p("c"),
        p("k_T"),
        p("J_T"),
        p("J_p"),
        p("theta"),
        p("omega"),
    )


def eq_12(s: Symbols) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Eqs. (12.1)–(12.3), tri-axial force balance in ``<xyz>_o``."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, _, _, _, th, w = _common(s)
    b = s.betas
    e1 = (
        m * w**2 * (eps * cos(psi) * cos(g2) + x)
        + m_b * w**2 * sp.Add(*(R * cos(bi) * cos(g2 + th) + x for bi in b))
        - k * x
        + c * w * y
    )
    e2 = (
        m * w**2 * (eps * sin(psi) * cos(g1) + eps * cos(psi) * sin(g1) * sin(g2) + y)
        + m_b
        * w**2
        * sp.Add(*(R * sin(bi) * cos(g1) + R * cos(bi) * sin(g1) * sin(g2 + th) + y for bi in b))
        - k * y
        - c * w * x
    )
    e3 = -k * z
    return e1, e2, e3


def eq_18(s: Symbols) -> sp.Expr:
    """Eq. (18), moment balance about x of ``<xyz>_c``."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, k_T, J_T, J_p, th, w = _common(s)
    b = s.betas
    return (
        m
        * eps**2
        * w**2
        / 2
        * (
            -sin(2 * psi) * cos(2 * g1) * sin(g2)
            + sin(2 * g1) * (sin(psi) ** 2 - cos(psi) ** 2 * sin(g2) ** 2)
        )
        + m * eps * w**2 * (sin(psi) * sin(g1) - cos(psi) * cos(g1) * sin(g2)) * y
        + w**2 * cos(g2) ** 2 * sin(g1) * cos(g1) * (J_p - J_T)
        + m_b
        * R**2
        * w**2
        / 2
        * sp.Add(
            *(
                -sin(2 * bi) * cos(2 * g1) * sin(g2 + th)
                + sin(2 * g1) * (sin(bi) ** 2 - cos(bi) ** 2 * sin(g2 + th) ** 2)
                for bi in b
            )
        )
        + m_b
        * R
        * w**2
        * sp.Add(*((sin(bi) * sin(g1) - cos(bi) * cos(g1) * sin(g2 + th)) * y for bi in b))
        + k_T * g1
    )


def eq_24(s: Symbols) -> sp.Expr:
    """Eq. (24), moment balance about y' of ``<x'y'z'>_c``."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, k_T, J_T, J_p, th, w = _common(s)
    b = s.betas
    return (
        m
        * eps**2
        * w**2
        / 4
        * (-sin(2 * psi) * sin(2 * g1) * cos(g2) + 2 * sin(2 * g2) * cos(psi) ** 2 * cos(g1) ** 2)
        + m * eps * w**2 * cos(psi) * (x * sin(g2) - y * sin(g1) * cos(g2))
        + w**2 * cos(g1) ** 2 * sin(g2) * cos(g2) * (J_p - J_T)
        + m_b
        * R**2
        * w**2
        / 4
        * sp.Add(
            *(
                -sin(2 * bi) * sin(2 * g1) * cos(g2 + th)
                + 2 * sin(2 * (g2 + th)) * cos(bi) ** 2 * cos(g1) ** 2
                for bi in b
            )
        )
        + m_b
        * R
        * w**2
        * sp.Add(*(cos(bi) * (x * sin(g2 + th) - y * sin(g1) * cos(g2 + th)) for bi in b))
        + k_T * g2
    )


def eq_25_printed(s: Symbols, i: int) -> sp.Matrix:
    """Eq. (25) as printed: ``F'''_Bi`` of ball ``i`` (0-based), including the typo."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, k_T, J_T, J_p, th, w = _common(s)
    bi = s.betas[i]
    a = g2 + th
    return (
        -m_b
        * w**2
        * sp.Matrix(
            [
                R * cos(bi) * (cos(g1) ** 2 * cos(a) ** 2 + sin(g1) ** 2)
                + R * sin(bi) * sin(g1) * cos(g1) * sin(a)
                + cos(a) * x
                + sin(g1) * sin(a) * y,
                R * cos(g1) * (sin(bi) * cos(g1) + cos(bi) * sin(g1) * sin(a)) + cos(g1) * y,
                R * sin(bi) * sin(g1) * cos(g1) * cos(a)
                - R * cos(bi) * cos(g1) ** 2 * sin(a) * cos(a)
                - sin(a) * x
                + sin(g1) * cos(a) * y,
            ]
        )
    )


def eq_27(s: Symbols, i: int) -> sp.Expr:
    """Eq. (27): moment balance of ball ``i`` (0-based) about the track axis z'''."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, k_T, J_T, J_p, th, w = _common(s)
    bi = s.betas[i]
    return m_b * R**2 * w**2 * (
        -cos(2 * bi) * sin(g1) * cos(g1) * sin(g2 + th)
        + sin(bi) * cos(bi) * (sin(g1) ** 2 - cos(g1) ** 2 * sin(g2 + th) ** 2)
    ) + m_b * R * w**2 * (
        x * sin(bi) * cos(g2 + th) - y * (cos(bi) * cos(g1) - sin(bi) * sin(g1) * sin(g2 + th))
    )


def eq_33_numerator(s: Symbols, i: int) -> sp.Expr:
    """Eq. (33): ``Δ_i · (L_1i × L_2)`` as printed."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, k_T, J_T, J_p, th, w = _common(s)
    bi = s.betas[i]
    return R**2 * (
        -cos(2 * bi) * sin(g1) * cos(g1) * sin(g2 + th)
        + sin(bi) * cos(bi) * (sin(g1) ** 2 - cos(g1) ** 2 * sin(g2 + th) ** 2)
    ) + R * (
        x * sin(bi) * cos(g2 + th) - y * (cos(bi) * cos(g1) - sin(bi) * sin(g1) * sin(g2 + th))
    )


def appendix_13(s: Symbols) -> tuple[sp.Expr, ...]:
    """Appendix Eqs. (13a)–(13f), the Euler–Lagrange equilibrium equations of Ref. [9]."""
    x, y, z, g1, g2, m, eps, psi, m_b, R, k, c, k_T, J_T, J_p, th, w = _common(s)
    b = s.betas
    big_m = m + len(b) * m_b
    a13 = (
        (k - big_m * w**2) * x
        - w * c * y
        - m * eps * w**2 * cos(psi) * cos(g2)
        - m_b * R * w**2 * cos(th + g2) * sp.Add(*(cos(bi) for bi in b))
    )
    b13 = (
        (k - big_m * w**2) * y
        + w * c * x
        - m * eps * w**2 * (sin(psi) * cos(g1) + cos(psi) * sin(g1) * sin(g2))
        - m_b
        * R
        * w**2
        * sp.Add(*(sin(bi) * cos(g1) + cos(bi) * sin(g1) * sin(th + g2) for bi in b))
    )
    c13 = k * z
    d13 = (
        m
        * eps**2
        * w**2
        / 2
        * (
            -sin(2 * psi) * cos(2 * g1) * sin(g2)
            + sin(2 * g1) * (sin(psi) ** 2 - cos(psi) ** 2 * sin(g2) ** 2)
        )
        + k_T * g1
        - m * eps * w**2 * (cos(psi) * cos(g1) * sin(g2) - sin(psi) * sin(g1)) * y
        + w**2 * cos(g2) ** 2 * sin(g1) * cos(g1) * (J_p - J_T)
        - m_b
        * R**2
        * w**2
        / 2
        * sp.Add(
            *(
                sin(2 * bi) * cos(2 * g1) * sin(th + g2)
                - sin(2 * g1) * (sin(bi) ** 2 - cos(bi) ** 2 * sin(th + g2) ** 2)
                for bi in b
            )
        )
        - m_b
        * R
        * w**2
        * sp.Add(*((cos(bi) * cos(g1) * sin(th + g2) - sin(bi) * sin(g1)) * y for bi in b))
    )
    e13 = (
        m
        * eps**2
        * w**2
        / 4
        * (-sin(2 * psi) * sin(2 * g1) * cos(g2) + 2 * sin(2 * g2) * cos(psi) ** 2 * cos(g1) ** 2)
        + m * eps * w**2 * cos(psi) * (x * sin(g2) - y * sin(g1) * cos(g2))
        + w**2 * cos(g1) ** 2 * sin(g2) * cos(g2) * (J_p - J_T)
        + m_b
        * R**2
        * w**2
        / 4
        * sp.Add(
            *(
                -sin(2 * bi) * sin(2 * g1) * cos(th + g2)
                + 2 * sin(2 * (th + g2)) * cos(bi) ** 2 * cos(g1) ** 2
                for bi in b
            )
        )
        + m_b
        * R
        * w**2
        * sp.Add(*(cos(bi) * (x * sin(th + g2) - y * sin(g1) * cos(th + g2)) for bi in b))
        + k_T * g2
    )
    f13 = tuple(
        m_b
        * R**2
        * w**2
        * (
            -cos(2 * bi) * sin(g1) * cos(g1) * sin(th + g2)
            + sin(bi) * cos(bi) * (sin(g1) ** 2 - cos(g1) ** 2 * sin(th + g2) ** 2)
        )
        + m_b
        * R
        * w**2
        * (x * sin(bi) * cos(th + g2) - y * (cos(bi) * cos(g1) - sin(bi) * sin(g1) * sin(th + g2)))
        for bi in b
    )
    return (a13, b13, c13, d13, e13, *f13)

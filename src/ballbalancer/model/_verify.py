"""The paper proved: each printed equation checked, exactly, against both derivations."""

from __future__ import annotations

import time
from dataclasses import dataclass

import sympy as sp

from ..case import PARAMETERS
from . import _kinematics as kin
from . import _paper as paper
from ._geometry import characteristic_terms
from ._identity import identical
from ._lagrange import derive_lagrange
from ._newton_euler import newton_euler_equilibrium, newton_euler_raw
from ._symbols import Symbols, symbols_for

__all__ = ["IdentityCheck", "PaperCheck", "verify_paper"]


@dataclass(frozen=True)
class IdentityCheck:
    """One exact identity between two expressions (see :mod:`._identity`)."""

    name: str
    statement: str
    holds: bool
    expected: bool = True

    @property
    def passed(self) -> bool:
        """The identity holds when it should, and fails when the paper misprints it."""
        return self.holds == self.expected


@dataclass(frozen=True)
class PaperCheck:
    """All identities for ``n_balls`` balls; ``passed`` when every one came out as expected."""

    n_balls: int
    checks: tuple[IdentityCheck, ...]
    seconds: float

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)


def _zero_offsets(s: Symbols) -> dict[sp.Symbol, sp.Expr]:
    """The paper's model: every option at its default (the track offsets zero, …)."""
    return {s.p(name): sp.nsimplify(value) for name, value in PARAMETERS.paper_values().items()}


def _true_eq_25(s: Symbols, i: int) -> sp.Matrix:
    """``F'''_Bi = T3 T2 T1 F_Bi`` from Eqs. (9), (20), (25), zero offsets."""
    p = s.p
    x, y, z, g1, g2 = s.q[:5]
    omega_c = sp.Matrix([0, 0, p("omega")])
    r = kin.ball_position(
        sp.Matrix([x, y, z]), g1, g2, p("theta"), sp.zeros(3, 1), p("R"), s.betas[i]
    )
    force = p("m_b") * omega_c.cross(omega_c.cross(r))
    return kin.T3(p("theta")) * kin.T2(g2) * kin.T1(g1) * force


def verify_paper(n_balls: int) -> PaperCheck:
    """Prove the paper's equations for ``n_balls`` balls (zero mounting offsets).

    Checks, each exact (trigonometric-polynomial reduction): route 1 ≡ route 2; the printed
    (12.1–12.3) ≡ −(13a–c), (18) ≡ (13d), (24) ≡ (13e), (27) ≡ (13f); the printed Appendix ≡
    route 2; Eq. (25) components 1–2 right and component 3 misprinted (sign); Eq. (33) ≡ the
    numerator of Eq. (32) ≡ (27)/(m_b ω²).

    Examples
    --------
    >>> verify_paper(1).passed
    True
    """
    start = time.perf_counter()
    s = symbols_for(n_balls)
    zero = _zero_offsets(s)
    lagrange = [e.xreplace(zero) for e in derive_lagrange(n_balls).equilibrium.equations]
    newton = [e.xreplace(zero) for e in newton_euler_equilibrium(n_balls).equations]
    raw = [e.xreplace(zero) for e in newton_euler_raw(s)]
    appendix = paper.appendix_13(s)
    printed_12 = paper.eq_12(s)
    names = s.names
    mb_w2 = s.p("m_b") * s.p("omega") ** 2
    checks: list[IdentityCheck] = []

    def add(name: str, statement: str, left: sp.Expr, right: sp.Expr, expected=True) -> None:
        checks.append(IdentityCheck(name, statement, identical(left, right), expected))

    for j, name in enumerate(names):
        add(
            f"routes[{name}]",
            f"Newton–Euler ≡ Euler–Lagrange, {name} equation",
            newton[j],
            lagrange[j],
        )
    for j, label in enumerate(("13a", "13b", "13c")):
        add(f"eq12.{j + 1}", f"printed (12.{j + 1}) ≡ −({label})", printed_12[j], -appendix[j])
        add(
            f"eq12.{j + 1}-derived",
            f"printed (12.{j + 1}) ≡ derived (12.{j + 1})",
            printed_12[j],
            raw[j],
        )
    add("eq18", "printed (18) ≡ (13d)", paper.eq_18(s), appendix[3])
    add("eq18-derived", "printed (18) ≡ derived from Eq. (17)", paper.eq_18(s), raw[3])
    add("eq24", "printed (24) ≡ (13e)", paper.eq_24(s), appendix[4])
    add("eq24-derived", "printed (24) ≡ derived from Eq. (23)", paper.eq_24(s), raw[4])
    for i in range(n_balls):
        b = f"β{i + 1}"
        add(f"eq27[{i + 1}]", f"printed (27) ≡ (13f), ball {b}", paper.eq_27(s, i), appendix[5 + i])
        add(
            f"eq27[{i + 1}]-derived",
            f"printed (27) ≡ derived from Eq. (26), ball {b}",
            paper.eq_27(s, i),
            raw[5 + i],
        )
    for j, name in enumerate(names):
        label = ("13a", "13b", "13c", "13d", "13e")[j] if j < 5 else "13f"
        add(
            f"appendix[{name}]",
            f"printed ({label}) ≡ Euler–Lagrange, {name} equation",
            appendix[j],
            lagrange[j],
        )
    true_25 = _true_eq_25(s, 0)
    printed_25 = paper.eq_25_printed(s, 0)
    add("eq25.1", "printed (25) component 1 ≡ T3 T2 F'_B1", printed_25[0], true_25[0])
    add("eq25.2", "printed (25) component 2 ≡ T3 T2 F'_B1", printed_25[1], true_25[1])
    add(
        "eq25.3-typo",
        "printed (25) component 3 ≡ T3 T2 F'_B1 (erratum: it is the negative)",
        printed_25[2],
        true_25[2],
        expected=False,
    )
    add("eq25.3-corrected", "−(printed (25) component 3) ≡ T3 T2 F'_B1", -printed_25[2], true_25[2])
    for i in range(n_balls):
        numerator, _ = characteristic_terms(s, i)
        numerator = numerator.xreplace(zero)
        add(
            f"eq33[{i + 1}]",
            f"printed (33) ≡ Δ·(L1×L2) from Eqs. (29)–(31), ball {i + 1}",
            paper.eq_33_numerator(s, i),
            numerator,
        )
        add(
            f"d=0[{i + 1}]",
            f"Δ·(L1×L2) ≡ (27)/(m_b ω²), ball {i + 1}",
            numerator,
            paper.eq_27(s, i) / mb_w2,
        )
    return PaperCheck(n_balls, tuple(checks), time.perf_counter() - start)

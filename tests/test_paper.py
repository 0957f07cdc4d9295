"""The paper's printed equations proved exactly against both derivations (n = 1..4).

Reference: the paper ``skew-mounted-abb-3d-dynamics`` — Eqs. (12.1–12.3), (18), (24), (25),
(27), (33) and Appendix (13a–f), transcribed term by term in ``ballbalancer.model._paper``.
"""

import pytest
import sympy as sp

from ballbalancer.case import PARAMETERS
from ballbalancer.model import _paper as paper
from ballbalancer.model import derive, identical, newton_euler_equilibrium, symbols_for
from ballbalancer.model._newton_euler import newton_euler_raw
from ballbalancer.model._verify import verify_paper


def _zero_offsets(s):
    """The paper's model: the track offsets, and every other option, at their defaults."""
    values = PARAMETERS.paper_values()
    assert {"e_x", "e_y", "e_z"} <= set(values) and set(values.values()) == {0.0}
    return {s.p(name): 0 for name in values}


@pytest.mark.parametrize("n_balls", [1, 2, 3, 4])
def test_every_printed_identity(n_balls: int) -> None:
    report = verify_paper(n_balls)
    failed = [f"{c.name}: {c.statement}" for c in report.checks if not c.passed]
    assert not failed, failed
    # 30 checks for one ball, 6 more per extra ball
    assert len(report.checks) == 24 + 6 * n_balls


@pytest.mark.parametrize("n_balls", [1, 2, 3, 4])
def test_routes_identical_with_offsets(n_balls: int) -> None:
    """Route 1 ≡ route 2 at q̇ = q̈ = 0, symbolically, even with a general track placement."""
    for frame in ("rotating", "stationary"):
        lagrange = derive(n_balls, torsional_damping_frame=frame).equilibrium.equations
        newton = newton_euler_equilibrium(n_balls, frame).equations
        for left, right in zip(newton, lagrange, strict=True):
            assert identical(left, right)


def test_sign_convention_of_eq_12() -> None:
    """(12.1–12.3) are −1 × (13a–c): equal would be wrong."""
    s = symbols_for(2)
    appendix = paper.appendix_13(s)
    for printed, app in zip(paper.eq_12(s), appendix[:3], strict=True):
        assert identical(printed, -app)
        assert not identical(printed, app)


def test_eq_25_third_component_typo_is_pinned() -> None:
    """Eq. (25) as printed: components 1 and 2 are right, component 3 has the wrong sign."""
    s = symbols_for(1)
    report = {c.name: c for c in verify_paper(1).checks}
    assert report["eq25.1"].holds and report["eq25.2"].holds
    assert not report["eq25.3-typo"].holds
    assert report["eq25.3-corrected"].holds
    # The typo does not reach (26)/(27): the z''' moment of the printed vector is still (27).
    printed = paper.eq_25_printed(s, 0)
    r_track = sp.Matrix([s.p("R") * sp.cos(s.betas[0]), s.p("R") * sp.sin(s.betas[0]), 0])
    assert identical(r_track.cross(printed)[2], paper.eq_27(s, 0))


def test_a_misprint_would_be_caught() -> None:
    """Flip one sign inside (13d): the proof must fail, so the passing tests mean something."""
    s = symbols_for(2)
    lagrange = derive(2).equilibrium.equations[3].xreplace(_zero_offsets(s))
    appendix = paper.appendix_13(s)[3]
    assert identical(appendix, lagrange)
    jt, jp = s.p("J_T"), s.p("J_p")
    tampered = appendix.xreplace({jp: jt, jt: jp})  # (J_p − J_T) → (J_T − J_p)
    assert not identical(tampered, lagrange)


def test_central_inertia_terms() -> None:
    """The m ε² ω² terms of (18)/(24) come from J being central about G, not about C."""
    s = symbols_for(1)
    raw = newton_euler_raw(s)
    eps = s.p("eps")
    for j in (3, 4):
        eq = sp.expand(raw[j].xreplace(_zero_offsets(s)))
        assert sp.Poly(eq, eps).degree() == 2
        # those terms are exactly the printed ones
        printed = (paper.eq_18(s), paper.eq_24(s))[j - 3]
        assert identical(
            sp.Poly(eq, eps).coeff_monomial(eps**2),
            sp.Poly(sp.expand(printed), eps).coeff_monomial(eps**2),
        )

"""The symbolic model: ``M(q)·q̈ = f(q, q̇)`` with ordered coordinates and parameters."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import sympy as sp

from ..case import PLANE_PARAMETERS, GravityDirection, Layout, TorsionalDampingFrame, plane_symbol
from ._symbols import Symbols, real

__all__ = [
    "Energies",
    "EquilibriumEquations",
    "Route",
    "SymbolicModel",
    "assemble",
    "ball_rolling",
    "generic_ball_layout",
    "rename_generic_ball",
    "steady",
]

Route = Literal["newton-euler", "lagrange"]


@dataclass(frozen=True)
class EquilibriumEquations:
    """The 5+n steady-state equations ``E(q) = 0``, one per coordinate, in the order of q.

    Sign convention: that of the paper's Appendix (13a–f), i.e. the Euler–Lagrange residual
    ``d/dt ∂L/∂q̇ − ∂L/∂q − Q`` at ``q̇ = q̈ = 0``.  The Newton–Euler route's raw equations
    (12.1–12.3) are the negatives of (13a–c); (18), (24), (27) equal (13d–f).
    """

    symbols: Symbols
    route: Route
    torsional_damping_frame: TorsionalDampingFrame | None
    equations: tuple[sp.Expr, ...]

    def __post_init__(self) -> None:
        if len(self.equations) != len(self.symbols.q):
            raise ValueError(
                f"equations: {len(self.equations)} given, need one per coordinate "
                f"({len(self.symbols.q)})"
            )


@dataclass(frozen=True)
class Energies:
    """T, V and the Rayleigh function D of a Lagrangian derivation (``Q_j = −∂D/∂q̇_j``)."""

    kinetic: sp.Expr
    potential: sp.Expr
    dissipation: sp.Expr


@dataclass(frozen=True)
class SymbolicModel:
    """Equations of motion in the rotating frame, ``M(q) q̈ = f(q, q̇, ω, ω̇)``.

    Attributes
    ----------
    symbols
        Ordered coordinates ``q``, rates ``u``, accelerations ``a``, parameters and ``omega_d``.
    route
        ``"lagrange"`` (Euler–Lagrange) or ``"newton-euler"`` (d'Alembert–Newton–Euler
        projected on the partial velocities).
    torsional_damping_frame
        With the paper's centroid supports: ``"rotating"`` (the paper's: c_T on the
        rotating-frame rates γ̇) or ``"stationary"`` (dampers fixed to the frame, acting on
        the absolute rate of the rotor axis); None with bearings.
    mass_matrix
        ``M(q)``, symmetric positive definite, (5+n)×(5+n).
    forcing
        ``f(q, q̇)`` including gyroscopic, centrifugal, Coriolis, Euler (∝ ω̇), spring and
        damping terms.
    equilibrium
        The steady-state equations (``q̇ = q̈ = 0``, ``ω̇ = 0``) in the Appendix's sign:
        ``E(q) = −f(q, 0)``.
    energies
        T, V, D of the Lagrangian route (None for Newton–Euler, which uses forces).
    """

    symbols: Symbols
    route: Route
    torsional_damping_frame: TorsionalDampingFrame | None
    mass_matrix: sp.ImmutableMatrix
    forcing: sp.ImmutableMatrix
    equilibrium: EquilibriumEquations
    energies: Energies | None = None

    @property
    def n_balls(self) -> int:
        return self.symbols.n_balls

    @property
    def layout(self) -> Layout:
        return self.symbols.layout


def steady(expr: sp.Expr, s: Symbols) -> sp.Expr:
    """``expr`` at ``q̇ = 0`` and ``ω̇ = 0``."""
    return expr.xreplace({**{uj: 0 for uj in s.u}, s.omega_d: 0})


GENERIC_BALL = sp.Symbol("beta", real=True)
GENERIC_BALL_RATE = sp.Symbol("beta_d", real=True)
GENERIC_BALL_ACCELERATION = sp.Symbol("beta_dd", real=True)


def generic_ball_layout(rolling: bool, gravity: GravityDirection) -> Layout:
    """A layout whose symbols include those of one generic ball of plane 1 with these
    options (its ``r``, ``g``, ``phi``)."""
    return Layout((1,), "rotating", gravity=gravity, rolling=(rolling,))


def ball_rolling(layout: Layout) -> tuple[bool, ...]:
    """Whether each ball, in coordinate order, rolls."""
    return tuple(layout.rolling[j] for j in layout.plane_of_ball())


def assemble(
    s: Symbols,
    rotor: tuple[sp.Matrix, sp.Matrix],
    balls: list[tuple[sp.Matrix, sp.Matrix]],
) -> tuple[sp.Matrix, sp.Matrix]:
    """Global ``M, f`` from the rotor's 5×5 part and each ball's generic 6×6 part.

    The generic ball's local index 5 (``beta``) maps to global 5+i; indices 0..4 (the
    rotor's coordinates) are shared by all balls.  Its plane-1 parameters become those of
    the ball's plane (:func:`rename_generic_ball`).
    """
    size = 5 + s.n_balls
    mass = sp.zeros(size, size)
    forcing = sp.zeros(size, 1)
    mass[:5, :5] = rotor[0]
    forcing[:5, 0] = rotor[1]
    for i, ball in enumerate(balls):
        rename = rename_generic_ball(s, i)
        index = [0, 1, 2, 3, 4, 5 + i]
        for a in range(6):
            forcing[index[a], 0] += ball[1][a].xreplace(rename)
            for b in range(6):
                mass[index[a], index[b]] += ball[0][a, b].xreplace(rename)
    return mass, forcing


def rename_generic_ball(s: Symbols, i: int) -> dict[sp.Symbol, sp.Symbol]:
    """Substitution taking the generic ball's symbols to ball ``i`` (0-based): its angle,
    rate and acceleration, and the parameters of its plane."""
    rename = {
        GENERIC_BALL: s.q[5 + i],
        GENERIC_BALL_RATE: s.u[5 + i],
        GENERIC_BALL_ACCELERATION: s.a[5 + i],
    }
    plane = s.layout.plane_of_ball()[i]
    if plane:
        for base in (*PLANE_PARAMETERS, "r"):
            rename[real(base)] = real(plane_symbol(base, plane))
    return rename

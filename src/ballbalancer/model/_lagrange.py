r"""Route 2 — Euler–Lagrange equations of motion in the rotating frame.

Energies (vectors in ``<xyz>_o``, which turns at ω about z; Ω_o = [0, 0, ω]ᵀ):

* absolute velocity of a point at ``r(q)``: ``v = ṙ + Ω_o × r``, ``ṙ = Σ ∂r/∂q_k q̇_k``;
* kinetic energy ``T = ½ m |v_G|² + ½ Ωᵀ J Ω + Σ_i ½ m_b |v_Bi|²`` with G from Eq. (6), the
  balls from Eq. (7) (here with the general track placement), J = diag(J_T, J_T, J_p) the
  central inertia about G and Ω the rotor's absolute angular velocity (Eq. 15 plus tilt rates);
* potential ``V = ½ k |r_oc|² + ½ k_T (γ1² + γ2²)`` (isotropic supports);
* Rayleigh function ``D = ½ c |v_C|² + D_T + Σ_i ½ c_b β̇_i²`` — the translational damper acts
  on the absolute velocity of C (giving the c·ω terms of Eq. 11), and
  ``D_T = ½ c_T (γ̇1² + γ̇2²)`` (``"rotating"``, the paper's) or ``D_T = ½ c_T |ṅ_abs|²`` with
  ``ṅ_abs = ṅ + Ω_o × n`` the absolute rate of the rotor axis n (``"stationary"``: dampers
  fixed to the frame; adds c_T·ω cross terms at steady state).

Equations: ``d/dt ∂L/∂q̇_j − ∂L/∂q_j = Q_j = −∂D/∂q̇_j`` with ``L = T − V``.  ω may vary in
time (a speed profile): ``d/dt`` then includes ``∂(∂L/∂q̇_j)/∂ω · ω̇``, the Euler terms.

Cost does not grow like a fresh derivation per n: T, V and D are sums of a rotor part and
identical per-ball parts, so the equations of one generic ball (coordinates x_c … γ2, β) are
derived once and assembled for β_1 … β_n by substitution.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ..case import TorsionalDampingFrame, check_frame
from . import _kinematics as kin
from ._symbolic import (
    GENERIC_BALL,
    GENERIC_BALL_RATE,
    Energies,
    EquilibriumEquations,
    SymbolicModel,
    assemble,
    rename_generic_ball,
    steady,
)
from ._symbols import Symbols, symbols_for

__all__ = ["derive_drive_torque", "derive_lagrange"]


def _equations_of_piece(
    energies: Energies,
    q: tuple[sp.Symbol, ...],
    u: tuple[sp.Symbol, ...],
    omega: sp.Symbol,
    omega_d: sp.Symbol,
) -> tuple[sp.Matrix, sp.Matrix]:
    """``M`` and ``f`` of ``M q̈ = f`` for one additive piece of (T, V, D)."""
    momenta = [sp.diff(energies.kinetic, uj) for uj in u]
    size = len(q)
    mass = sp.Matrix(size, size, lambda j, k: sp.diff(momenta[j], u[k]))
    lagrangian = energies.kinetic - energies.potential
    forcing = sp.Matrix(
        [
            sp.diff(lagrangian, q[j])
            - sum(sp.diff(momenta[j], qk) * uk for qk, uk in zip(q, u, strict=True))
            - sp.diff(momenta[j], omega) * omega_d
            - sp.diff(energies.dissipation, u[j])
            for j in range(size)
        ]
    )
    return mass, forcing


def _rotor_energies(s: Symbols, frame: TorsionalDampingFrame) -> Energies:
    x, y, z, g1, g2 = s.q[:5]
    _, _, _, g1d, g2d = s.u[:5]
    p = s.p
    rotor_q, rotor_u = s.q[:5], s.u[:5]
    omega = p("omega")
    centroid = sp.Matrix([x, y, z])
    v_c = kin.absolute_velocity(centroid, rotor_q, rotor_u, omega)
    r_g = kin.mass_centre_position(centroid, g1, g2, p("eps"), p("psi"))
    v_g = kin.absolute_velocity(r_g, rotor_q, rotor_u, omega)
    spin = kin.rotor_angular_velocity_body(omega, g1, g2, g1d, g2d)
    inertia = sp.diag(p("J_T"), p("J_T"), p("J_p"))
    kinetic = (p("m") * v_g.dot(v_g) + (spin.T * inertia * spin)[0, 0]) / 2
    potential = (p("k") * (x**2 + y**2 + z**2) + p("k_T") * (g1**2 + g2**2)) / 2
    if frame == "rotating":
        torsional = p("c_T") * (g1d**2 + g2d**2) / 2
    else:
        axis_rate = kin.absolute_velocity(kin.rotor_axis(g1, g2), rotor_q, rotor_u, omega)
        torsional = p("c_T") * axis_rate.dot(axis_rate) / 2
    dissipation = p("c") * v_c.dot(v_c) / 2 + torsional
    return Energies(kinetic, potential, dissipation)


def _ball_energies(s: Symbols) -> Energies:
    """Energies of the generic ball (coordinates ``x_c … γ2, beta``); it stores none."""
    p = s.p
    x, y, z, g1, g2 = s.q[:5]
    q = (*s.q[:5], GENERIC_BALL)
    u = (*s.u[:5], GENERIC_BALL_RATE)
    offset = sp.Matrix([p("e_x"), p("e_y"), p("e_z")])
    r_b = kin.ball_position(sp.Matrix([x, y, z]), g1, g2, p("theta"), offset, p("R"), GENERIC_BALL)
    v_b = kin.absolute_velocity(r_b, q, u, p("omega"))
    return Energies(
        kinetic=p("m_b") * v_b.dot(v_b) / 2,
        potential=sp.S.Zero,
        dissipation=p("c_b") * GENERIC_BALL_RATE**2 / 2,
    )


@lru_cache(maxsize=1)
def _generic_ball() -> tuple[Energies, tuple[sp.Matrix, sp.Matrix]]:
    s = symbols_for(1)
    energies = _ball_energies(s)
    q = (*s.q[:5], GENERIC_BALL)
    u = (*s.u[:5], GENERIC_BALL_RATE)
    return energies, _equations_of_piece(energies, q, u, s.p("omega"), s.omega_d)


@lru_cache(maxsize=32)
def derive_lagrange(
    n_balls: int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> SymbolicModel:
    """Derive ``M(q) q̈ = f(q, q̇)`` for ``n_balls`` balls by the Euler–Lagrange equations.

    Parameters
    ----------
    n_balls
        Number of balls n >= 1.
    torsional_damping_frame
        ``"rotating"`` (paper, default) or ``"stationary"``.

    Examples
    --------
    >>> model = derive_lagrange(2)
    >>> [str(q) for q in model.symbols.q]
    ['x_c', 'y_c', 'z_c', 'gamma1', 'gamma2', 'beta1', 'beta2']
    >>> model.mass_matrix.shape
    (7, 7)
    """
    check_frame(torsional_damping_frame)
    s = symbols_for(n_balls)
    rotor_energies = _rotor_energies(s, torsional_damping_frame)
    rotor = _equations_of_piece(rotor_energies, s.q[:5], s.u[:5], s.p("omega"), s.omega_d)
    ball_energies, ball = _generic_ball()
    mass, forcing = assemble(s, rotor, ball)

    renames = [rename_generic_ball(s, i) for i in range(n_balls)]
    energies = Energies(
        *(
            getattr(rotor_energies, name)
            + sp.Add(*(getattr(ball_energies, name).xreplace(r) for r in renames))
            for name in ("kinetic", "potential", "dissipation")
        )
    )
    equilibrium = EquilibriumEquations(
        symbols=s,
        route="lagrange",
        torsional_damping_frame=torsional_damping_frame,
        equations=tuple(-steady(fj, s) for fj in forcing),
    )
    return SymbolicModel(
        symbols=s,
        route="lagrange",
        torsional_damping_frame=torsional_damping_frame,
        mass_matrix=sp.ImmutableMatrix(mass),
        forcing=sp.ImmutableMatrix(forcing),
        equilibrium=equilibrium,
        energies=energies,
    )


@lru_cache(maxsize=32)
def derive_drive_torque(
    n_balls: int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> sp.Expr:
    """The torque about the spin axis that holds the speed profile ω(t).

    With the spin angle φ (φ̇ = ω) as a further coordinate,
    ``τ = d/dt ∂L/∂φ̇ − ∂L/∂φ − Q_φ = d/dt(∂L/∂ω) + ∂D/∂ω``: L does not depend on φ
    (isotropic supports) and ``Q_φ = −∂D/∂ω`` (dampers acting on absolute velocities).
    ``∂L/∂ω`` is the angular momentum about the spin axis.  A function of q, q̇, q̈, ω, ω̇;
    at a steady state it is ``c ω (x_c² + y_c²)`` (+ the frame-fixed tilt dampers' share),
    the power ``τ ω`` the dampers dissipate.
    """
    model = derive_lagrange(n_balls, torsional_damping_frame)
    s = model.symbols
    energies = model.energies
    assert energies is not None
    omega = s.p("omega")
    spin_momentum = sp.Matrix([sp.diff(energies.kinetic, omega)])  # V does not depend on ω
    return (
        kin.rate(spin_momentum, s.q, s.u)[0]
        + kin.rate(spin_momentum, s.u, s.a)[0]
        + sp.diff(spin_momentum[0], omega) * s.omega_d
        + sp.diff(energies.dissipation, omega)
    )

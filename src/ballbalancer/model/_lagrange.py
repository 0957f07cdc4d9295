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

from ..case import GravityDirection, Layout, TorsionalDampingFrame, check_frame
from . import _kinematics as kin
from ._symbolic import (
    GENERIC_BALL,
    GENERIC_BALL_RATE,
    Energies,
    EquilibriumEquations,
    SymbolicModel,
    assemble,
    ball_rolling,
    generic_ball_layout,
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


def _support_energies(s: Symbols) -> tuple[sp.Expr, sp.Expr]:
    """Potential and Rayleigh function of the rotor's supports."""
    layout = s.layout
    x, y, z, g1, g2 = s.q[:5]
    _, _, zd, g1d, g2d = s.u[:5]
    p = s.p
    rotor_q, rotor_u = s.q[:5], s.u[:5]
    omega = p("omega")
    centroid = sp.Matrix([x, y, z])
    if not layout.bearings:  # the paper's isotropic supports at the centroid
        v_c = kin.absolute_velocity(centroid, rotor_q, rotor_u, omega)
        potential = (p("k") * (x**2 + y**2 + z**2) + p("k_T") * (g1**2 + g2**2)) / 2
        if layout.torsional_damping_frame == "rotating":
            torsional = p("c_T") * (g1d**2 + g2d**2) / 2
        else:
            axis_rate = kin.absolute_velocity(kin.rotor_axis(g1, g2), rotor_q, rotor_u, omega)
            torsional = p("c_T") * axis_rate.dot(axis_rate) / 2
        return potential, p("c") * v_c.dot(v_c) / 2 + torsional
    potential = p("k_z") * z**2 / 2
    dissipation = p("c_z") * zd**2 / 2
    for b in range(1, layout.bearings + 1):
        point = kin.bearing_point(centroid, g1, g2, p(f"z_brg{b}"))
        dx, dy = point[0], point[1]  # from its place at rest, (0, 0, z_b)
        if layout.anisotropic:  # stiffnesses along the fixed X, Y axes
            phi = p("phi")
            fixed_x = sp.cos(phi) * dx - sp.sin(phi) * dy
            fixed_y = sp.sin(phi) * dx + sp.cos(phi) * dy
            potential += (p(f"kx_brg{b}") * fixed_x**2 + p(f"ky_brg{b}") * fixed_y**2) / 2
        else:
            potential += p(f"k_brg{b}") * (dx**2 + dy**2) / 2
        velocity = kin.absolute_velocity(point, rotor_q, rotor_u, omega)
        dissipation += p(f"c_brg{b}") * (velocity[0] ** 2 + velocity[1] ** 2) / 2
    return potential, dissipation


def _gravity_potential(s: Symbols, mass: sp.Expr, position: sp.Matrix) -> sp.Expr:
    """``−m g·r`` (zero without gravity)."""
    layout = s.layout
    if layout.gravity == "none":
        return sp.S.Zero
    phi = s.p("phi") if layout.periodic else None
    return -mass * kin.gravity_vector(layout.gravity, s.p("g"), phi).dot(position)


def _rotor_energies(s: Symbols) -> Energies:
    layout = s.layout
    x, y, z, g1, g2 = s.q[:5]
    _, _, _, g1d, g2d = s.u[:5]
    p = s.p
    rotor_q, rotor_u = s.q[:5], s.u[:5]
    omega = p("omega")
    centroid = sp.Matrix([x, y, z])
    r_g = kin.mass_centre_position(centroid, g1, g2, p("eps"), p("psi"))
    v_g = kin.absolute_velocity(r_g, rotor_q, rotor_u, omega)
    spin = kin.rotor_angular_velocity_body(omega, g1, g2, g1d, g2d)
    couple = (p("chi"), p("psi_chi")) if layout.couple else (None, None)
    inertia = kin.central_inertia(p("J_T"), p("J_p"), *couple)
    kinetic = (p("m") * v_g.dot(v_g) + (spin.T * inertia * spin)[0, 0]) / 2
    potential, dissipation = _support_energies(s)
    return Energies(kinetic, potential + _gravity_potential(s, p("m"), r_g), dissipation)


def _ball_energies(s: Symbols, rolling: bool) -> Energies:
    """Energies of the generic ball of plane 1 (coordinates ``x_c … γ2, beta``); it stores
    none.  A rolling ball (a uniform sphere of radius r, ``I = 2/5 m_b r²``, rolling without
    slip on the outer race) turns relative to the track at ``−(R/r) β̇`` about the track
    normal, and its kinetic energy has ``½ I |Ω + ω_rel|²`` with Ω the rotor's absolute
    angular velocity."""
    p = s.p
    x, y, z, g1, g2 = s.q[:5]
    q = (*s.q[:5], GENERIC_BALL)
    u = (*s.u[:5], GENERIC_BALL_RATE)
    offset = sp.Matrix([p("e_x"), p("e_y"), p("e_z")])
    r_b = kin.ball_position(sp.Matrix([x, y, z]), g1, g2, p("theta"), offset, p("R"), GENERIC_BALL)
    v_b = kin.absolute_velocity(r_b, q, u, p("omega"))
    kinetic = p("m_b") * v_b.dot(v_b) / 2
    if rolling:
        radius = p("r")
        spin = kin.rotor_angular_velocity_body(p("omega"), g1, g2, s.u[3], s.u[4])
        relative = -p("R") / radius * GENERIC_BALL_RATE * kin.track_normal_body(p("theta"))
        absolute = spin + relative
        kinetic += sp.Rational(1, 5) * p("m_b") * radius**2 * absolute.dot(absolute)
    return Energies(
        kinetic=kinetic,
        potential=_gravity_potential(s, p("m_b"), r_b),
        dissipation=p("c_b") * GENERIC_BALL_RATE**2 / 2,
    )


@lru_cache(maxsize=16)
def _generic_ball(
    rolling: bool, gravity: GravityDirection
) -> tuple[Energies, tuple[sp.Matrix, sp.Matrix]]:
    s = symbols_for(generic_ball_layout(rolling, gravity))
    energies = _ball_energies(s, rolling)
    q = (*s.q[:5], GENERIC_BALL)
    u = (*s.u[:5], GENERIC_BALL_RATE)
    return energies, _equations_of_piece(energies, q, u, s.p("omega"), s.omega_d)


@lru_cache(maxsize=32)
def derive_lagrange(
    layout: Layout | int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> SymbolicModel:
    """Derive ``M(q) q̈ = f(q, q̇)`` of a layout by the Euler–Lagrange equations.

    Parameters
    ----------
    layout
        A :class:`~ballbalancer.case.Layout`, or a number of balls n >= 1 for the paper's
        one-plane layout.
    torsional_damping_frame
        With a number of balls: ``"rotating"`` (paper, default) or ``"stationary"``.

    Examples
    --------
    >>> model = derive_lagrange(2)
    >>> [str(q) for q in model.symbols.q]
    ['x_c', 'y_c', 'z_c', 'gamma1', 'gamma2', 'beta1', 'beta2']
    >>> model.mass_matrix.shape
    (7, 7)
    """
    check_frame(torsional_damping_frame)
    s = symbols_for(layout, torsional_damping_frame)
    rotor_energies = _rotor_energies(s)
    rotor = _equations_of_piece(rotor_energies, s.q[:5], s.u[:5], s.p("omega"), s.omega_d)
    balls = [_generic_ball(rolling, s.layout.gravity) for rolling in ball_rolling(s.layout)]
    renames = [rename_generic_ball(s, i) for i in range(s.n_balls)]
    mass, forcing = assemble(s, rotor, [ball for _, ball in balls])
    energies = Energies(
        *(
            getattr(rotor_energies, name)
            + sp.Add(
                *(
                    getattr(ball_energies, name).xreplace(rename)
                    for (ball_energies, _), rename in zip(balls, renames, strict=True)
                )
            )
            for name in ("kinetic", "potential", "dissipation")
        )
    )
    equilibrium = EquilibriumEquations(
        symbols=s,
        route="lagrange",
        torsional_damping_frame=s.layout.torsional_damping_frame,
        equations=tuple(-steady(fj, s) for fj in forcing),
    )
    return SymbolicModel(
        symbols=s,
        route="lagrange",
        torsional_damping_frame=s.layout.torsional_damping_frame,
        mass_matrix=sp.ImmutableMatrix(mass),
        forcing=sp.ImmutableMatrix(forcing),
        equilibrium=equilibrium,
        energies=energies,
    )


@lru_cache(maxsize=32)
def derive_drive_torque(
    layout: Layout | int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> sp.Expr:
    """The torque about the spin axis that holds the speed profile ω(t).

    With the spin angle φ (φ̇ = ω) as a further coordinate,
    ``τ = d/dt ∂L/∂φ̇ − ∂L/∂φ − Q_φ = d/dt(∂L/∂ω) + ∂V/∂φ + ∂D/∂ω``: ``Q_φ = −∂D/∂ω``
    (dampers acting on absolute velocities), and V depends on φ only in a time-periodic
    layout (anisotropic bearings, transverse gravity).  ``∂L/∂ω`` is the angular momentum
    about the spin axis.  A function of q, q̇, q̈, ω, ω̇ (and φ); at a steady state of the
    paper's layout it is ``c ω (x_c² + y_c²)`` (+ the frame-fixed tilt dampers' share), the
    power ``τ ω`` the dampers dissipate.
    """
    model = derive_lagrange(layout, torsional_damping_frame)
    s = model.symbols
    energies = model.energies
    assert energies is not None
    omega = s.p("omega")
    spin_momentum = sp.Matrix([sp.diff(energies.kinetic, omega)])  # V does not depend on ω
    torque = (
        kin.rate(spin_momentum, s.q, s.u)[0]
        + kin.rate(spin_momentum, s.u, s.a)[0]
        + sp.diff(spin_momentum[0], omega) * s.omega_d
        + sp.diff(energies.dissipation, omega)
    )
    if s.layout.periodic:
        torque += sp.diff(energies.potential, s.p("phi"))
    return torque

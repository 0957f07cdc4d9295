r"""Route 1 — the 5+n steady-state equations by 3D Newton–Euler dynamics (paper §3.3).

At dynamic equilibrium every particle keeps its place in the rotating frame ``<xyz>_o``,
so its acceleration is the centripetal one, ``Ω_o × (Ω_o × r)``.  Built from the paper's
definitions, with the track placed by tilt θ and a general offset e (``e = 0`` is the paper):

* forces, Eqs. (8)–(11): ``F_om = m Ω_o×(Ω_o×r_om)``, ``F_obi = m_b Ω_o×(Ω_o×r_obi)``,
  ``F_k = −k r_oc``, ``F_d = −c Ω_o × r_oc``;
* force balance, Eq. (12): ``F_k + F_d − F_om − Σ F_obi = 0`` (Eqs. 12.1–12.3);
* moments about C, Eqs. (13)–(17): ``[r_m × F_m + Σ r_bi × F_bi + T1⁻¹T2⁻¹ (Ω̂ × Ĥ)]·x
  + k_T γ1 = 0`` with Ω̂ = T2 T1 Ω_c (15), Ĥ = J Ω̂ (16) — Eq. (18);
* the same about y' in ``<x'y'z'>_c``, Eqs. (19)–(23) — Eq. (24);
* each ball about the track axis z''' through the track centre, Eqs. (25)–(26):
  ``[r'''_Bi × F'''_Bi]·z''' = 0`` with ``F'''_Bi = T3 T2 T1 F_Bi`` — Eq. (27).

With dampers fixed to the frame (``torsional_damping_frame="stationary"``) the rotor axis n
precesses at ``ṅ = Ω_o × n`` and the damper's moment ``−c_T n × ṅ`` enters the two moment
balances; the paper's dampers act on the rotating-frame rates γ̇ and give nothing here.

Sign convention: the raw equations (12.1–12.3) are ``−1 ×`` (13a–c) and (18), (24), (27) are
(13d–f); :func:`newton_euler_equilibrium` returns them in the Appendix's sign (12 negated) so
the two routes are compared term for term; :func:`newton_euler_raw` gives them as printed.

Away from equilibrium (:func:`derive_newton_euler`) the same laws give the full equations of
motion: d'Alembert's principle with Newton's law for G and the balls and Euler's equations
``J α + Ω × J Ω`` about G for the rotor, each projected on the partial velocities
``∂v/∂q̇_j`` and partial angular velocities ``∂Ω/∂q̇_j`` (Kane's form).  No energy function is
used, so this is an independent route to ``M q̈ = f``.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ..case import GravityDirection, Layout, TorsionalDampingFrame, check_frame
from . import _kinematics as kin
from ._symbolic import (
    GENERIC_BALL,
    GENERIC_BALL_ACCELERATION,
    GENERIC_BALL_RATE,
    EquilibriumEquations,
    SymbolicModel,
    assemble,
    ball_rolling,
    generic_ball_layout,
    steady,
)
from ._symbols import Symbols, symbols_for

__all__ = ["derive_newton_euler", "newton_euler_equilibrium", "newton_euler_raw"]


def _centripetal(mass: sp.Expr, omega_vec: sp.Matrix, position: sp.Matrix) -> sp.Matrix:
    return mass * omega_vec.cross(omega_vec.cross(position))


def newton_euler_raw(
    s: Symbols, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> tuple[sp.Expr, ...]:
    """Eqs. (12.1–12.3), (18), (24), (27)_i in the paper's own signs, from Eqs. (8)–(26)."""
    check_frame(torsional_damping_frame)
    p = s.p
    x, y, z, g1, g2 = s.q[:5]
    omega_c = sp.Matrix([0, 0, p("omega")])  # Ω_o = Ω_c
    r_oc = sp.Matrix([x, y, z])
    offset = sp.Matrix([p("e_x"), p("e_y"), p("e_z")])
    t1, t2, t3 = kin.T1(g1), kin.T2(g2), kin.T3(p("theta"))

    r_om = kin.mass_centre_position(r_oc, g1, g2, p("eps"), p("psi"))  # Eq. (6)
    r_obi = [
        kin.ball_position(r_oc, g1, g2, p("theta"), offset, p("R"), beta)  # Eq. (7)
        for beta in s.betas
    ]
    f_m = _centripetal(p("m"), omega_c, r_om)  # Eq. (8)
    f_b = [_centripetal(p("m_b"), omega_c, r) for r in r_obi]  # Eq. (9)
    f_k = -p("k") * r_oc  # Eq. (10)
    f_d = -p("c") * omega_c.cross(r_oc)  # Eq. (11)
    force_balance = f_k + f_d - f_m - sum(f_b, sp.zeros(3, 1))  # Eq. (12)

    r_m = r_om - r_oc  # Eq. (13)
    r_b = [r - r_oc for r in r_obi]  # Eq. (14)
    spin = t2 * t1 * omega_c  # Eq. (15)
    momentum = sp.diag(p("J_T"), p("J_T"), p("J_p")) * spin  # Eq. (16)
    gyroscopic = spin.cross(momentum)

    if torsional_damping_frame == "stationary":
        axis = kin.rotor_axis(g1, g2)
        damper_moment = -p("c_T") * axis.cross(omega_c.cross(axis))
    else:
        damper_moment = sp.zeros(3, 1)

    # Eq. (17): moments about C in <xyz>_c, component along x (the γ1 axis).
    moments_c = r_m.cross(f_m) + sum(
        (rb.cross(fb) for rb, fb in zip(r_b, f_b, strict=True)), sp.zeros(3, 1)
    )
    eq18 = (moments_c + t1.T * t2.T * gyroscopic - damper_moment)[0] + p("k_T") * g1

    # Eqs. (19)–(23): the same in <x'y'z'>_c, component along y' (the γ2 axis).
    f_m1 = t1 * f_m  # Eq. (19)
    f_b1 = [t1 * fb for fb in f_b]  # Eq. (20)
    r_m1 = t1 * r_m  # Eq. (21)
    r_b1 = [t1 * rb for rb in r_b]  # Eq. (22)
    moments_1 = r_m1.cross(f_m1) + sum(
        (rb.cross(fb) for rb, fb in zip(r_b1, f_b1, strict=True)), sp.zeros(3, 1)
    )
    eq24 = (moments_1 + t2.T * gyroscopic - t1 * damper_moment)[1] + p("k_T") * g2  # Eq. (23)

    # Eqs. (25)–(26): each ball about the track axis z''' through the track centre.
    ball_equations = []
    for beta, fb1 in zip(s.betas, f_b1, strict=True):
        f_track = t3 * t2 * fb1  # Eq. (25)
        r_track = kin.ball_position_track(p("R"), beta)  # Eq. (4)
        ball_equations.append(r_track.cross(f_track)[2])  # Eq. (26) → (27)

    return (*force_balance, eq18, eq24, *ball_equations)


@lru_cache(maxsize=32)
def newton_euler_equilibrium(
    n_balls: int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> EquilibriumEquations:
    """The 5+n equilibrium equations by Newton–Euler (Eqs. 8–27), in the Appendix's sign.

    Examples
    --------
    >>> eqs = newton_euler_equilibrium(2)
    >>> len(eqs.equations)
    7
    """
    s = symbols_for(n_balls)
    raw = newton_euler_raw(s, torsional_damping_frame)
    return EquilibriumEquations(
        symbols=s,
        route="newton-euler",
        torsional_damping_frame=torsional_damping_frame,
        equations=(-raw[0], -raw[1], -raw[2], *raw[3:]),
    )


def _total_rate(
    expr: sp.Matrix,
    q: tuple[sp.Symbol, ...],
    u: tuple[sp.Symbol, ...],
    a: tuple[sp.Symbol, ...],
    s: Symbols,
) -> sp.Matrix:
    """d/dt of components, including the Euler term ∂/∂ω · ω̇ of a speed profile."""
    return kin.rate(expr, q, u) + kin.rate(expr, u, a) + sp.diff(expr, s.p("omega")) * s.omega_d


def _particle_inertia(
    mass: sp.Expr,
    position: sp.Matrix,
    q: tuple[sp.Symbol, ...],
    u: tuple[sp.Symbol, ...],
    a: tuple[sp.Symbol, ...],
    s: Symbols,
) -> list[sp.Expr]:
    """``m a · ∂v/∂q̇_j`` for each j, with ``a = dv/dt + Ω_o × v`` (components in <xyz>_o)."""
    omega = s.p("omega")
    velocity = kin.absolute_velocity(position, q, u, omega)
    acceleration = _total_rate(velocity, q, u, a, s) + sp.Matrix([0, 0, omega]).cross(velocity)
    return [mass * acceleration.dot(sp.diff(velocity, uj)) for uj in u]


def _support_forces(s: Symbols) -> sp.Expr:
    """Σ over the supports of F · ∂v/∂q̇_j, for each j of the rotor (a 5-vector)."""
    layout = s.layout
    p = s.p
    q, u = s.q[:5], s.u[:5]
    x, y, z, g1, g2 = q
    omega = p("omega")
    centroid = sp.Matrix([x, y, z])
    v_c = kin.absolute_velocity(centroid, q, u, omega)
    if not layout.bearings:
        support = -p("k") * centroid - p("c") * v_c  # Eqs. (10)-(11) off equilibrium
        if layout.torsional_damping_frame == "stationary":
            axis = kin.rotor_axis(g1, g2)
            damper = -p("c_T") * axis.cross(kin.absolute_velocity(axis, q, u, omega))
        else:
            damper = sp.zeros(3, 1)
        spin = kin.rotor_angular_velocity_body(omega, g1, g2, u[3], u[4])
        spin_rotating = kin.body_to_rotating(g1, g2) * spin
        rotating = layout.torsional_damping_frame == "rotating"
        active = []
        for j, uj in enumerate(u):
            total = support.dot(sp.diff(v_c, uj)) + damper.dot(sp.diff(spin_rotating, uj))
            if j >= 3:  # torsional spring, and the paper's damper on the rates γ̇
                total += -p("k_T") * q[j] - (p("c_T") * uj if rotating else 0)
            active.append(total)
        return sp.Matrix(active)
    axial = sp.Matrix([0, 0, -p("k_z") * z - p("c_z") * u[2]])
    active = sp.Matrix([axial.dot(sp.diff(v_c, uj)) for uj in u])
    for b in range(1, layout.bearings + 1):
        point = kin.bearing_point(centroid, g1, g2, p(f"z_brg{b}"))
        velocity = kin.absolute_velocity(point, q, u, omega)
        if layout.anisotropic:  # springs along the fixed X, Y axes, forces turned back
            phi = p("phi")
            fixed = kin.T_omega(phi).T * sp.Matrix([point[0], point[1], 0])
            spring_fixed = sp.Matrix([-p(f"kx_brg{b}") * fixed[0], -p(f"ky_brg{b}") * fixed[1], 0])
            spring = kin.T_omega(phi) * spring_fixed
        else:
            spring = -p(f"k_brg{b}") * sp.Matrix([point[0], point[1], 0])
        force = spring - p(f"c_brg{b}") * sp.Matrix([velocity[0], velocity[1], 0])
        active += sp.Matrix([force.dot(sp.diff(velocity, uj)) for uj in u])
    return active


def _gravity_force(s: Symbols, mass: sp.Expr) -> sp.Matrix:
    layout = s.layout
    if layout.gravity == "none":
        return sp.zeros(3, 1)
    phi = s.p("phi") if layout.periodic else None
    return mass * kin.gravity_vector(layout.gravity, s.p("g"), phi)


def _rotor_residual(s: Symbols) -> sp.Matrix:
    p = s.p
    q, u, a = s.q[:5], s.u[:5], s.a[:5]
    x, y, z, g1, g2 = q
    omega = p("omega")
    r_g = kin.mass_centre_position(sp.Matrix([x, y, z]), g1, g2, p("eps"), p("psi"))
    inertia = _particle_inertia(p("m"), r_g, q, u, a, s)
    spin = kin.rotor_angular_velocity_body(omega, g1, g2, u[3], u[4])  # Eq. (15) + tilt rates
    couple = (p("chi"), p("psi_chi")) if s.layout.couple else (None, None)
    tensor = kin.central_inertia(p("J_T"), p("J_p"), *couple)
    euler = tensor * _total_rate(spin, q, u, a, s) + spin.cross(tensor * spin)  # cf. Eq. (16)
    active = _support_forces(s)
    weight = _gravity_force(s, p("m"))
    v_g = kin.absolute_velocity(r_g, q, u, omega)
    residual = []
    for j, uj in enumerate(u):
        applied = active[j] + weight.dot(sp.diff(v_g, uj))
        residual.append(inertia[j] + euler.dot(sp.diff(spin, uj)) - applied)
    return sp.Matrix(residual)


def _ball_residual(s: Symbols, rolling: bool) -> sp.Matrix:
    p = s.p
    q = (*s.q[:5], GENERIC_BALL)
    u = (*s.u[:5], GENERIC_BALL_RATE)
    a = (*s.a[:5], GENERIC_BALL_ACCELERATION)
    x, y, z, g1, g2 = s.q[:5]
    omega = p("omega")
    offset = sp.Matrix([p("e_x"), p("e_y"), p("e_z")])
    r_b = kin.ball_position(sp.Matrix([x, y, z]), g1, g2, p("theta"), offset, p("R"), GENERIC_BALL)
    inertia = _particle_inertia(p("m_b"), r_b, q, u, a, s)
    inertia[5] += p("c_b") * GENERIC_BALL_RATE  # track friction acts on the relative motion only
    weight = _gravity_force(s, p("m_b"))
    v_b = kin.absolute_velocity(r_b, q, u, omega)
    for j, uj in enumerate(u):
        inertia[j] -= weight.dot(sp.diff(v_b, uj))
    if rolling:  # a uniform sphere: Euler's equations are I α, α in body components
        spin = kin.rotor_angular_velocity_body(omega, g1, g2, s.u[3], s.u[4])
        ball_spin = spin - p("R") / p("r") * GENERIC_BALL_RATE * kin.track_normal_body(p("theta"))
        alpha = _total_rate(ball_spin, q, u, a, s) + spin.cross(ball_spin)
        moment = sp.Rational(2, 5) * p("m_b") * p("r") ** 2
        for j, uj in enumerate(u):
            inertia[j] += moment * alpha.dot(sp.diff(ball_spin, uj))
    return sp.Matrix(inertia)


def _mass_and_forcing(residual: sp.Matrix, a: tuple[sp.Symbol, ...]) -> tuple[sp.Matrix, sp.Matrix]:
    mass = residual.jacobian(sp.Matrix(a))
    return mass, -residual.xreplace(dict.fromkeys(a, 0))


@lru_cache(maxsize=32)
def derive_newton_euler(
    layout: Layout | int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> SymbolicModel:
    """Full equations of motion ``M q̈ = f`` by Newton–Euler (d'Alembert, Kane's projection).

    For the paper's layouts its ``equilibrium`` is the paper's route, Eqs. (8)–(27)
    (:func:`newton_euler_equilibrium`); for the others it is ``−f`` at rest.

    Examples
    --------
    >>> model = derive_newton_euler(1)
    >>> model.route, model.mass_matrix.shape
    ('newton-euler', (6, 6))
    """
    check_frame(torsional_damping_frame)
    s = symbols_for(layout, torsional_damping_frame)
    rotor = _mass_and_forcing(_rotor_residual(s), s.a[:5])
    accelerations = (*s.a[:5], GENERIC_BALL_ACCELERATION)
    balls = [
        _generic_ball_residual(rolling, s.layout.gravity) for rolling in ball_rolling(s.layout)
    ]
    mass, forcing = assemble(s, rotor, [_mass_and_forcing(b, accelerations) for b in balls])
    frame = s.layout.torsional_damping_frame
    if s.layout.is_single and s.n_balls:
        equilibrium = newton_euler_equilibrium(s.n_balls, frame)
    else:
        steady_equations = tuple(-steady(fj, s) for fj in forcing)
        equilibrium = EquilibriumEquations(s, "newton-euler", frame, steady_equations)
    return SymbolicModel(
        symbols=s,
        route="newton-euler",
        torsional_damping_frame=frame,
        mass_matrix=sp.ImmutableMatrix(mass),
        forcing=sp.ImmutableMatrix(forcing),
        equilibrium=equilibrium,
    )


@lru_cache(maxsize=16)
def _generic_ball_residual(rolling: bool, gravity: GravityDirection) -> sp.Matrix:
    return _ball_residual(symbols_for(generic_ball_layout(rolling, gravity)), rolling)

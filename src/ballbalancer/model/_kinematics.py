r"""Frames, rotations and position vectors of the rotor–balancer system (paper §3.1, Eqs. 1–7).

Frames (all right-handed):

* ``<XYZ>_o`` — fixed; ``<xyz>_o`` rotates with the spindle about ``Z = z`` at ω; vectors in
  this module are expressed in ``<xyz>_o`` unless a suffix says otherwise.
* ``<xyz>_c`` — parallel to ``<xyz>_o``, origin at the rotor centroid C.
* ``<x'y'z'>_c = T1(γ1) <xyz>_c`` (pitch about x), ``<x''y''z''>_c = T2(γ2) <x'y'z'>_c``
  (yaw about y'), the rotor's body frame; ``<x'''y'''z'''> = T3(θ) <x''y''z''>`` is the track
  frame, tilted by θ about y''.

The T matrices are *passive* (they map the components of a fixed vector from the parent
frame into the child frame), so a body-frame vector ``r''`` has rotating-frame components
``T1ᵀ T2ᵀ r''`` (the paper's ``T1⁻¹ T2⁻¹ r''``).

The paper mounts the track centre at C.  Here the track is placed by a general rigid
placement: the tilt θ about y'' and an offset ``e = (e_x, e_y, e_z)`` of the track centre
from C in the body frame (``e_z`` along the rotor axis z'' — the axial ("vertical")
deviation of Kim and Chao; ``e_x, e_y`` in the rotor plane — the radial ("horizontal")
deviation of Bykov).  ``e = 0`` is the paper's model.
"""

from __future__ import annotations

import sympy as sp

__all__ = [
    "T1",
    "T2",
    "T3",
    "T_omega",
    "absolute_velocity",
    "axis_rotation",
    "bearing_point",
    "body_to_rotating",
    "ball_position",
    "ball_position_track",
    "central_inertia",
    "gravity_vector",
    "mass_centre_position",
    "mass_centre_position_body",
    "rate",
    "rotor_angular_velocity_body",
    "rotor_axis",
    "track_axis",
    "track_centre",
    "track_normal_body",
]


def T_omega(angle: sp.Expr) -> sp.Matrix:
    """Eq. (1): fixed ``<XYZ>_o`` → rotating ``<xyz>_o`` components, ``angle = ω t``."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def T1(gamma1: sp.Expr) -> sp.Matrix:
    """Eq. (1): ``<xyz>_c`` → ``<x'y'z'>_c``, pitch γ1 about x."""
    c, s = sp.cos(gamma1), sp.sin(gamma1)
    return sp.Matrix([[1, 0, 0], [0, c, s], [0, -s, c]])


def T2(gamma2: sp.Expr) -> sp.Matrix:
    """Eq. (1): ``<x'y'z'>_c`` → ``<x''y''z''>_c``, yaw γ2 about y'."""
    c, s = sp.cos(gamma2), sp.sin(gamma2)
    return sp.Matrix([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def T3(theta: sp.Expr) -> sp.Matrix:
    """Eq. (1): ``<x''y''z''>_c`` → track frame ``<x'''y'''z'''>``, tilt θ about y''."""
    c, s = sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def body_to_rotating(gamma1: sp.Expr, gamma2: sp.Expr) -> sp.Matrix:
    """``T1⁻¹ T2⁻¹``: body-frame components → ``<xyz>_c`` (= ``<xyz>_o``) components."""
    return T1(gamma1).T * T2(gamma2).T


def mass_centre_position_body(eps: sp.Expr, psi: sp.Expr) -> sp.Matrix:
    """Eq. (3): G relative to C in the body frame ``<x''y''z''>_c``."""
    return sp.Matrix([eps * sp.cos(psi), eps * sp.sin(psi), 0])


def ball_position_track(radius: sp.Expr, beta: sp.Expr) -> sp.Matrix:
    """Eq. (4): ball relative to the track centre, in the track frame ``<x'''y'''z'''>``."""
    return sp.Matrix([radius * sp.cos(beta), radius * sp.sin(beta), 0])


def mass_centre_position(
    centroid: sp.Matrix, gamma1: sp.Expr, gamma2: sp.Expr, eps: sp.Expr, psi: sp.Expr
) -> sp.Matrix:
    """Eq. (6): ``r_om = r_oc + T1⁻¹T2⁻¹ r''_m``."""
    return centroid + body_to_rotating(gamma1, gamma2) * mass_centre_position_body(eps, psi)


def track_centre(
    centroid: sp.Matrix, gamma1: sp.Expr, gamma2: sp.Expr, offset: sp.Matrix
) -> sp.Matrix:
    """Centre of the track: ``r_oc + T1⁻¹T2⁻¹ e`` (C itself in the paper, ``e = 0``)."""
    return centroid + body_to_rotating(gamma1, gamma2) * offset


def ball_position(
    centroid: sp.Matrix,
    gamma1: sp.Expr,
    gamma2: sp.Expr,
    theta: sp.Expr,
    offset: sp.Matrix,
    radius: sp.Expr,
    beta: sp.Expr,
) -> sp.Matrix:
    """Eqs. (5), (7): ``r_obi = r_oc + T1⁻¹T2⁻¹ (e + T3⁻¹ r'''_Bi)``."""
    in_body = offset + T3(theta).T * ball_position_track(radius, beta)
    return centroid + body_to_rotating(gamma1, gamma2) * in_body


def rotor_axis(gamma1: sp.Expr, gamma2: sp.Expr) -> sp.Matrix:
    """Unit vector of the rotor axis z'' in ``<xyz>_o``."""
    return body_to_rotating(gamma1, gamma2) * sp.Matrix([0, 0, 1])


def track_axis(gamma1: sp.Expr, gamma2: sp.Expr, theta: sp.Expr) -> sp.Matrix:
    """Eq. (30): ``L2 = T1⁻¹T2⁻¹T3⁻¹ k'''``, the track's central axis in ``<xyz>_o``."""
    return body_to_rotating(gamma1, gamma2) * T3(theta).T * sp.Matrix([0, 0, 1])


def rotor_angular_velocity_body(
    omega: sp.Expr,
    gamma1: sp.Expr,
    gamma2: sp.Expr,
    gamma1_rate: sp.Expr = 0,
    gamma2_rate: sp.Expr = 0,
) -> sp.Matrix:
    """Absolute angular velocity of the rotor in its body frame ``<x''y''z''>_c``.

    At steady state this is Eq. (15), ``Ω̂ = T2 T1 [0, 0, ω]ᵀ``; the tilt rates add
    ``T2 [γ̇1, 0, 0]ᵀ + [0, γ̇2, 0]ᵀ`` (γ1 turns about x of ``<xyz>_c``, γ2 about y').
    """
    spin = T2(gamma2) * T1(gamma1) * sp.Matrix([0, 0, omega])
    return spin + T2(gamma2) * sp.Matrix([gamma1_rate, 0, 0]) + sp.Matrix([0, gamma2_rate, 0])


def rate(expr: sp.Matrix, q: tuple[sp.Symbol, ...], u: tuple[sp.Symbol, ...]) -> sp.Matrix:
    """Time derivative of components in ``<xyz>_o``, by the chain rule ``Σ ∂/∂q_k · q̇_k``."""
    result = sp.zeros(*expr.shape)
    for qk, uk in zip(q, u, strict=True):
        result += sp.diff(expr, qk) * uk
    return result


def absolute_velocity(
    position: sp.Matrix, q: tuple[sp.Symbol, ...], u: tuple[sp.Symbol, ...], omega: sp.Expr
) -> sp.Matrix:
    """``v = ṙ + Ω_o × r``: absolute velocity, in ``<xyz>_o`` components, of a point at r(q)."""
    return rate(position, q, u) + sp.Matrix([0, 0, omega]).cross(position)


# --- beyond the paper ---------------------------------------------------------------------


def axis_rotation(axis: sp.Matrix, angle: sp.Expr) -> sp.Matrix:
    """The active rotation by ``angle`` about the unit vector ``axis`` (Rodrigues' formula:
    ``cos χ I + sin χ [a]× + (1 − cos χ) a aᵀ``)."""
    cross = sp.Matrix([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    c, s = sp.cos(angle), sp.sin(angle)
    return c * sp.eye(3) + s * cross + (1 - c) * axis * axis.T


def central_inertia(
    j_t: sp.Expr, j_p: sp.Expr, chi: sp.Expr | None = None, psi_chi: sp.Expr | None = None
) -> sp.Matrix:
    """The rotor's central inertia tensor about G in the body frame ``<x''y''z''>_c``.

    Couple unbalance: the principal axes are turned by χ about the body axis
    ``(cos ψ_χ, sin ψ_χ, 0)``, so ``J = Rot · diag(J_T, J_T, J_p) · Rotᵀ``.  Without χ it is
    the paper's ``diag(J_T, J_T, J_p)`` (Eq. 16).
    """
    principal = sp.diag(j_t, j_t, j_p)
    if chi is None:
        return principal
    turn = axis_rotation(sp.Matrix([sp.cos(psi_chi), sp.sin(psi_chi), 0]), chi)
    return turn * principal * turn.T


def track_normal_body(theta: sp.Expr) -> sp.Matrix:
    """The unit normal z''' of the track plane in the body frame, ``T3⁻¹ [0, 0, 1]ᵀ``."""
    return T3(theta).T * sp.Matrix([0, 0, 1])


def bearing_point(
    centroid: sp.Matrix, gamma1: sp.Expr, gamma2: sp.Expr, station: sp.Expr
) -> sp.Matrix:
    """The rotor point at axial station ``z_b`` on its axis: ``P_b = C + z_b n``."""
    return centroid + station * rotor_axis(gamma1, gamma2)


def gravity_vector(direction: str, g: sp.Expr, phi: sp.Expr | None) -> sp.Matrix:
    """Gravitational acceleration in ``<xyz>_o`` components.

    ``"-spin"``: ``−g k`` (opposite to the spin vector, a vertical rotor; the same in every
    frame).  ``"transverse"``: ``−g`` along the fixed Y axis, ``T_ω(φ) [0, −g, 0]ᵀ`` with
    φ = ω t: it turns backwards in the rotating frame (time-periodic).
    """
    if direction == "-spin":
        return sp.Matrix([0, 0, -g])
    if direction == "transverse" and phi is not None:
        return T_omega(phi) * sp.Matrix([0, -g, 0])
    raise ValueError(f"gravity direction {direction!r}: must be '-spin' or 'transverse' (with φ)")

r"""The flow over a period by Radau IIA collocation on a mesh, with its exact Jacobian.

Each of N steps (of lengths h, fractions of the duration) solves the collocation
equations of Radau IIA with m stages (order 2m − 1, L-stable: Hairer & Wanner, *Solving
ODEs II*, 2nd ed. 1996, §IV.5)

    Y_i = y_k + h Σ_j a_ij F(t_k + c_i h, Y_j),    i = 1 … m,    y_{k+1} = Y_m (c_m = 1),

by Newton in the stage rates U alone (y = (q, u), F = (u, q̈); the positions follow them,
Q_i = q_k + h Σ_j a_ij U_j), with the exact matrix K = I − h (a_ij Gu_j) −
h² (Σ_j a_ij a_jl Gq_j) of the gains G = ∂q̈/∂(q, u) from the ``linearization`` kernel (s
unknowns a stage, not 2s), from the collocation polynomial of the step before, extended.
The derivative of the step, P_k = ∂y_{k+1}/∂y_k, comes from the same factors of K, and
Φ_N = P_{N−1} ⋯ P_0 is the exact Jacobian of the discrete map: the monodromy matrix of the
collocation, as AUTO condenses it (Doedel, Keller & Kernévez, Int. J. Bifurcation Chaos 1
(1991) 493, §3).  L-stability keeps the fast, damped rotor modes (|λ| ≈ 700/s on
the reference rotor, stiff at h ≈ 0.1 s) damped, with multipliers near 0, where Gauss
collocation would put them near the unit circle.

This is the periodic orbits' flow (:class:`~ballbalancer.transient.OrbitFlow`): on the
reference rotor's Hopf cycle (T = 6.05 s) m = 4 and N = 40 close the orbit and give its
period and multipliers within 1e-10 of the DOP853 variational flow at rtol 1e-10
(:mod:`._variational`), in ~3.3 ms against its ~55 ms.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.polynomial import polynomial

from .._status import IntegratorStatus
from ..case import PARAMETERS
from ._jit import jit
from ._linalg import lu_factor, lu_substitute_columns
from ._variational import acceleration

__all__ = ["RADAU_STAGES", "RadauTableau", "radau_flow", "radau_tableau"]

_OMEGA = PARAMETERS["operation.speed"].index
#: The stages of the orbits' Radau IIA collocation (order 7).
RADAU_STAGES = 4
#: A step's Newton ends when its scaled correction is below this; a step that has not
#: after ``_ITERATIONS`` fails (the fixed step is too long for the orbit).
_STAGE_TOLERANCE = 1e-13
_ITERATIONS = 10


class RadauTableau:
    """Radau IIA with ``stages`` stages: the nodes ``c`` (zeros of dᵐ⁻¹/dxᵐ⁻¹ [xᵐ⁻¹(x−1)ᵐ])
    and the collocation matrix ``a`` (a_ij = ∫₀^{c_i} ℓ_j)."""

    def __init__(self, stages: int) -> None:
        base = polynomial.polymul(
            polynomial.polypow([0.0, 1.0], stages - 1), polynomial.polypow([-1.0, 1.0], stages)
        )
        c = np.sort(np.real(polynomial.polyroots(polynomial.polyder(base, stages - 1))))
        c[-1] = 1.0
        self.c = c
        self.a = np.array([[_integral(c, j, c[i]) for j in range(stages)] for i in range(stages)])


def _integral(c: np.ndarray, j: int, upper: float) -> float:
    others = np.delete(c, j)
    basis = polynomial.polyfromroots(others) / np.prod(c[j] - others)
    return float(polynomial.polyval(upper, polynomial.polyint(basis)))


@lru_cache(maxsize=4)
def radau_tableau(stages: int = RADAU_STAGES) -> RadauTableau:
    """The tableau of Radau IIA with ``stages`` stages (made once per count)."""
    return RadauTableau(stages)


@jit(internal=True)
def _extension(nodes, ratio, out):
    """The weights at 1 + c_i·``ratio`` of the polynomial through the knots 0, c_1 … c_m
    (Lagrange's): the next step's guess from the last one's rates, ``ratio`` its length
    over the last one's."""
    stages = nodes.shape[0]
    for i in range(stages):
        x = 1.0 + nodes[i] * ratio
        for j in range(stages + 1):
            knot = 0.0 if j == 0 else nodes[j - 1]
            weight = 1.0
            for other in range(stages + 1):
                if other != j:
                    at = 0.0 if other == 0 else nodes[other - 1]
                    weight *= (x - at) / (knot - at)
            out[i, j] = weight


@jit(internal=True)
def _positions(start, h, tableau_a, rates, out):
    """The stages' positions Q_i = q_k + h Σ_j a_ij U_j."""
    stages, size = rates.shape[0], rates.shape[1]
    for i in range(stages):
        for r in range(size):
            total = 0.0
            for j in range(stages):
                total += tableau_a[i, j] * rates[j, r]
            out[i, r] = start[r] + h * total


@jit(internal=True)
def _newton_matrix(h, tableau_a, gains, out):
    """K = I − h (a_il Gu_l) − h² (Σ_j a_ij a_jl Gq_j): Newton's matrix of the stage
    equations in the rates alone (the positions follow them linearly)."""
    stages, size = gains.shape[0], gains.shape[1]
    for i in range(stages):
        for n in range(stages):
            for r in range(size):
                for c in range(size):
                    value = -h * tableau_a[i, n] * gains[n, r, size + c]
                    for j in range(stages):
                        value -= h * h * tableau_a[i, j] * tableau_a[j, n] * gains[j, r, c]
                    out[i * size + r, n * size + c] = value
    for r in range(stages * size):
        out[r, r] += 1.0


@jit(internal=True)
def _step_derivative(h, tableau_a, gains, column, factors, scratch, out):
    """P = ∂(Q_m, U_m)/∂(q_k, u_k, μ) (2s × (2s + 1)) from the factors (LU, order) of K:
    K ∂U/∂q_k = h (a ⊗ I) Gq, K ∂U/∂u_k = 1 ⊗ I, K ∂U/∂μ = ``column`` (h (a ⊗ I) ∂q̈/∂μ),
    and Q_m = q_k + h Σ_l a_ml U_l."""
    matrix, order = factors
    rhs, solved = scratch
    stages, size = gains.shape[0], gains.shape[1]
    width = 2 * size
    for i in range(stages):
        for r in range(size):
            row = i * size + r
            for c in range(size):
                total = 0.0
                for j in range(stages):
                    total += tableau_a[i, j] * gains[j, r, c]
                rhs[row, c] = h * total
                rhs[row, size + c] = 1.0 if r == c else 0.0
            rhs[row, width] = column[row]
    lu_substitute_columns(matrix, order, rhs, solved)
    last = (stages - 1) * size
    for r in range(size):
        for c in range(width + 1):
            total = 0.0
            for n in range(stages):
                total += tableau_a[stages - 1, n] * solved[n * size + r, c]
            out[r, c] = (1.0 if r == c else 0.0) + h * total
            out[size + r, c] = solved[last + r, c]


@jit(internal=True)
def _parameter_column(kernels, t, h, tableau, stage, local, index, delta, omega, phase, work, out):
    """h (a ⊗ I) ∂q̈/∂μ at the stages (Q, U) = ``stage``, μ = p[index] by a central
    difference of ±``delta`` (ω also in the spin angle), into ``out``; False if M(q) is
    not positive definite there.  ``work``: the acceleration's scratch, then two (m, s)."""
    tableau_a, nodes = tableau
    positions, rates = stage
    scratch, high, low = work
    stages, size = rates.shape[0], rates.shape[1]
    centre = local[index]
    for j in range(stages):
        for side in range(2):
            shift = delta if side == 0 else -delta
            local[index] = centre + shift
            speed = omega + shift if index == _OMEGA else omega
            target = high[j] if side == 0 else low[j]
            at = t + nodes[j] * h
            if not acceleration(
                kernels,
                at,
                positions[j],
                rates[j],
                local,
                phase,
                speed,
                scratch,
                target,
                scratch[3],
                False,
            ):
                local[index] = centre
                return False
    local[index] = centre
    for i in range(stages):
        for r in range(size):
            total = 0.0
            for j in range(stages):
                total += tableau_a[i, j] * (high[j, r] - low[j, r])
            out[i * size + r] = h * total / (2.0 * delta)
    return True


@jit
def radau_flow(
    kernels,
    y,
    t_end,
    p,
    phase_slot,
    phase0,
    fractions,
    tableau_a,
    nodes,
    scale,
    index,
    delta,
    phi,
    sensitivity,
):
    """y(t_end) from y in Radau IIA steps of t_end × ``fractions`` each (module docstring;
    ``tableau_a``, ``nodes`` of :class:`RadauTableau`, ``scale`` the state's weights), the
    spin angle φ = ``phase0`` + ω t in a time-periodic layout: ``y`` is updated in place;
    ``phi``, if it has rows, receives Φ_N = ∂y_N/∂y_0, and then ``sensitivity`` receives
    ∂y_N/∂μ of the parameter p[``index``] (≥ 0; by central differences ±``delta`` of q̈ at
    each step's stages, propagated exactly).  Returns (:class:`IntegratorStatus` code,
    Newton iterations): STEP_TOO_SMALL where a step's Newton did not converge, also
    SINGULAR_MASS_MATRIX, BLOW_UP."""
    width = y.shape[0]
    size = width // 2
    stages = nodes.shape[0]
    big = stages * size
    local = p.copy()
    omega = p[_OMEGA]
    phase = (phase_slot, phase0)
    steps = fractions.shape[0]
    weights = np.empty((stages, stages + 1))
    h, t = 0.0, 0.0
    work = (
        np.empty((size, size)),
        np.empty(size),
        np.empty((size, size)),
        np.empty((size, size)),
        np.empty((size, size)),
    )
    positions, rates = np.empty((stages, size)), np.empty((stages, size))
    accelerations, gains = np.empty((stages, size)), np.empty((stages, size, width))
    matrix, order = np.empty((big, big)), np.empty(big, dtype=np.int64)
    residual, correction = np.empty((big, 1)), np.empty((big, 1))
    scratch = (np.empty((big, width + 1)), np.empty((big, width + 1)))
    derivative, product = np.empty((width, width + 1)), np.empty((width, width))
    moved, column = np.empty(width), np.zeros(big)
    differences = (work, np.empty((stages, size)), np.empty((stages, size)))
    with_phi = phi.shape[0] > 0
    with_mu = with_phi and index >= 0
    if with_phi:
        phi[:, :] = 0.0
        for i in range(width):
            phi[i, i] = 1.0
        sensitivity[:] = 0.0
    q0, u0, u_before = y[:size].copy(), y[size:].copy(), y[size:].copy()
    iterations = 0
    for k in range(steps):
        t += h
        before, h = h, t_end * fractions[k]
        if k == 0:  # the explicit Euler guess
            if not acceleration(
                kernels, t, q0, u0, local, phase, omega, work, accelerations[0], gains[0], False
            ):
                return IntegratorStatus.SINGULAR_MASS_MATRIX, iterations
            for i in range(stages):
                for r in range(size):
                    rates[i, r] = u0[r] + nodes[i] * h * accelerations[0, r]
        else:  # the last step's polynomial, extended
            _extension(nodes, h / before, weights)
            for i in range(stages):
                for r in range(size):
                    guess = weights[i, 0] * u_before[r]
                    for j in range(stages):
                        guess += weights[i, j + 1] * rates[j, r]
                    accelerations[i, r] = guess
            for i in range(stages):
                for r in range(size):
                    rates[i, r] = accelerations[i, r]
        done = False
        for _ in range(_ITERATIONS):
            iterations += 1
            _positions(q0, h, tableau_a, rates, positions)
            for i in range(stages):
                if not acceleration(
                    kernels,
                    t + nodes[i] * h,
                    positions[i],
                    rates[i],
                    local,
                    phase,
                    omega,
                    work,
                    accelerations[i],
                    gains[i],
                    True,
                ):
                    return IntegratorStatus.SINGULAR_MASS_MATRIX, iterations
            for i in range(stages):
                for r in range(size):
                    value = rates[i, r] - u0[r]
                    for j in range(stages):
                        value -= h * tableau_a[i, j] * accelerations[j, r]
                    residual[i * size + r, 0] = -value
            _newton_matrix(h, tableau_a, gains, matrix)
            if lu_factor(matrix, order)[0] == 0.0:
                return IntegratorStatus.STEP_TOO_SMALL, iterations
            lu_substitute_columns(matrix, order, residual, correction)
            largest = 0.0
            for i in range(stages):
                for r in range(size):
                    change = correction[i * size + r, 0]
                    rates[i, r] += change
                    moved_q = 0.0
                    for j in range(stages):
                        moved_q += tableau_a[i, j] * correction[j * size + r, 0]
                    largest = max(largest, abs(change) / scale[size + r])
                    largest = max(largest, h * abs(moved_q) / scale[r])
            if not math.isfinite(largest):
                return IntegratorStatus.BLOW_UP, iterations
            if largest < _STAGE_TOLERANCE:
                done = True
                break
        if not done:
            return IntegratorStatus.STEP_TOO_SMALL, iterations
        _positions(q0, h, tableau_a, rates, positions)
        if with_phi:  # P_k from the last matrix (its G a correction of ~1e-13 away)
            if with_mu and not _parameter_column(
                kernels,
                t,
                h,
                (tableau_a, nodes),
                (positions, rates),
                local,
                index,
                delta,
                omega,
                phase,
                differences,
                column,
            ):
                return IntegratorStatus.SINGULAR_MASS_MATRIX, iterations
            _step_derivative(h, tableau_a, gains, column, (matrix, order), scratch, derivative)
            for r in range(width):
                total = derivative[r, width]
                for j in range(width):
                    total += derivative[r, j] * sensitivity[j]
                moved[r] = total
                for c in range(width):
                    total = 0.0
                    for j in range(width):
                        total += derivative[r, j] * phi[j, c]
                    product[r, c] = total
            phi[:, :] = product
            sensitivity[:] = moved
        for r in range(size):
            u_before[r] = u0[r]
            q0[r] = positions[stages - 1, r]
            u0[r] = rates[stages - 1, r]
    for r in range(size):
        y[r] = q0[r]
        y[size + r] = u0[r]
    return IntegratorStatus.REACHED_END, iterations

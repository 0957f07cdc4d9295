r"""The flow and its variational equations, compiled: y(t) and Φ(t) = ∂y(t)/∂y(0).

Integrates the first-order equations of motion at a constant speed ω (in ``p``) together
with Φ̇ = A(y) Φ, Φ(0) = I, A = ∂(dy/dt)/∂y = [[0, I], [M⁻¹ ∂(f − M q̈)/∂q, M⁻¹ ∂f/∂u]]
from the exact ``linearization`` kernel (Hairer, Nørsett & Wanner, *Solving ODEs I*,
§I.14).  At the end of one period, Φ is the monodromy matrix: its eigenvalues are the
Floquet multipliers, and [Φ − I, dy/dt] is the exact Jacobian of the shooting residual.
A time-periodic layout gets its spin angle φ = ω t in ``p[phase_slot]`` (−1: none).

The stepper is the DOP853 of :mod:`._dop853` (the same tableau, step-size control and
initial step) on the augmented state z = (y, Φ row by row), with the tolerances of
``steps.atol`` (one per component of z).  The error norms of y and of Φ are taken apart,
and a step must pass both: one norm over all of z would let the 4s² entries of Φ drown
the 2s of y.  dΦ_u/dt = G Φ is one small matrix product, G = M⁻¹ [Jq, Ju] solved for all
its columns at once.
"""

from __future__ import annotations

import math

import numpy as np

from .._status import IntegratorStatus
from ..case import PARAMETERS
from ._dop853 import (
    N_STAGES,
    TABLEAU_A,
    TABLEAU_B,
    TABLEAU_C,
    combine_stages,
    error_norm,
    first_step,
    step_factor,
    trial_step,
)
from ._integration import Integration
from ._jit import jit
from ._kernels import linearization, mass_forcing
from ._linalg import cholesky_factor, cholesky_substitute

__all__ = ["acceleration", "mass_gain", "variational_flow"]

_OMEGA = PARAMETERS["operation.speed"].index  # where ω is in the parameter vector


@jit(internal=True)
def mass_gain(factor, jq, ju, gain):
    """G = M⁻¹ [Jq, Ju] with the Cholesky factor L of M: L Lᵀ G = [Jq, Ju] solved for all
    2s columns at once, row by row (the rows contiguous)."""
    size, width = gain.shape
    for i in range(size):
        for j in range(size):
            gain[i, j] = jq[i, j]
            gain[i, size + j] = ju[i, j]
        for k in range(i):
            weight = factor[i, k]
            for j in range(width):
                gain[i, j] -= weight * gain[k, j]
        inverse = 1.0 / factor[i, i]
        for j in range(width):
            gain[i, j] *= inverse
    for i in range(size - 1, -1, -1):
        for k in range(i + 1, size):
            weight = factor[k, i]
            for j in range(width):
                gain[i, j] -= weight * gain[k, j]
        inverse = 1.0 / factor[i, i]
        for j in range(width):
            gain[i, j] *= inverse


@jit(internal=True)
def acceleration(kernels, t, q, u, local, phase, omega, work, acc, gain, with_gain):
    """q̈ at (t, q, u) into ``acc`` and, ``with_gain``, G = ∂q̈/∂(q, u) = M⁻¹ [Jq, Ju] into
    ``gain`` (s × 2s); False if M(q) is not positive definite.  ``phase`` = (slot, φ₀):
    the spin angle φ₀ + ω t goes to ``local[slot]`` (slot −1: none); ``work`` = (mass,
    forcing, factor, jq, ju) scratch."""
    phase_slot, phase0 = phase
    mass, forcing, factor, jq, ju = work
    if phase_slot >= 0:
        local[phase_slot] = phase0 + omega * t
    mass_forcing(kernels, q, u, local, 0.0, mass, forcing)
    if not cholesky_factor(mass, factor):
        return False
    cholesky_substitute(factor, forcing, acc)
    if with_gain:
        linearization(kernels, q, u, acc, local, 0.0, jq, ju)
        mass_gain(factor, jq, ju, gain)
    return True


@jit(internal=True)
def _augmented_rhs(kernels, t, z, local, phase_slot, phase0, omega, dz, work):
    """dz/dt of z = (q, u, Φ); False if M(q) is not positive definite."""
    q, u, acc, mass, forcing, factor, jq, ju, gain = work
    size = q.shape[0]
    width = 2 * size
    for i in range(size):
        q[i] = z[i]
        u[i] = z[size + i]
    scratch = (mass, forcing, factor, jq, ju)
    if not acceleration(
        kernels, t, q, u, local, (phase_slot, phase0), omega, scratch, acc, gain, True
    ):
        return False
    for i in range(size):
        dz[i] = u[i]
        dz[size + i] = acc[i]
    rates = width + size * width  # Φ's rows: Φ_q (s rows), then Φ_u (s rows)
    for i in range(width, rates):  # dΦ_q = Φ_u
        dz[i] = z[size * width + i]
    phi = z[width:].reshape((width, width))
    np.dot(gain, phi, dz[rates:].reshape((size, width)))  # dΦ_u = G Φ
    return True


@jit
def variational_flow(kernels, y, t_end, p, phase_slot, phase0, steps, phi):
    """Integrate y and Φ from (0, y, I) to t_end (see the module docstring), the spin
    angle φ = ``phase0`` + ω t in a time-periodic layout: ``y`` is
    updated in place to y(t_end) and ``phi`` receives Φ(t_end).  ``steps`` is a
    :class:`StepControl` over z = (y, Φ) (its atol has 2s + 4s² entries).  Returns an
    :class:`Integration` (no samples, no settle event)."""
    width = y.shape[0]
    size = width // 2
    n = width + width * width
    local = p.copy()
    omega = p[_OMEGA]
    work = (
        np.empty(size),
        np.empty(size),
        np.empty(size),
        np.empty((size, size)),
        np.empty(size),
        np.empty((size, size)),
        np.empty((size, size)),
        np.empty((size, size)),
        np.empty((size, width)),
    )
    z = np.zeros(n)
    for i in range(width):
        z[i] = y[i]
        z[width + i * width + i] = 1.0
    stages = np.empty((N_STAGES + 1, n))
    z_new, f, f_new, work_z = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    scale, err5, err3 = np.empty(n), np.empty(n), np.empty(n)
    nfev, accepted, rejected = 0, 0, 0
    t = 0.0
    if not _augmented_rhs(kernels, t, z, local, phase_slot, phase0, omega, f, work):
        return Integration(IntegratorStatus.SINGULAR_MASS_MATRIX, t, 0, nfev, 0, 0, -1.0)
    nfev += 1
    if steps.first_step > 0.0:
        h_abs = steps.first_step
    else:  # select_initial_step of SciPy, as in _dop853.integrate
        h0 = trial_step(z, f, steps, t_end, scale, work_z)
        _augmented_rhs(kernels, h0, work_z, local, phase_slot, phase0, omega, f_new, work)
        nfev += 1
        h_abs = first_step(f, f_new, h0, steps, t_end, scale, err5)
    while t < t_end:
        if accepted >= steps.max_steps:
            return Integration(IntegratorStatus.MAX_STEPS, t, 0, nfev, accepted, rejected, -1.0)
        min_step = 10.0 * abs(math.nextafter(t, math.inf) - t)
        h_abs = min(max(h_abs, min_step), steps.max_step)
        step_rejected = False
        while True:
            if h_abs < min_step:
                status = IntegratorStatus.STEP_TOO_SMALL
                return Integration(status, t, 0, nfev, accepted, rejected, -1.0)
            t_new = min(t + h_abs, t_end)
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                stages[0, i] = f[i]
            for s in range(1, N_STAGES):
                combine_stages(stages, TABLEAU_A[s], h, z, work_z)
                if not _augmented_rhs(
                    kernels,
                    t + TABLEAU_C[s] * h,
                    work_z,
                    local,
                    phase_slot,
                    phase0,
                    omega,
                    stages[s],
                    work,
                ):
                    status = IntegratorStatus.SINGULAR_MASS_MATRIX
                    return Integration(status, t, 0, nfev, accepted, rejected, -1.0)
            combine_stages(stages, TABLEAU_B, h, z, z_new)
            if not _augmented_rhs(
                kernels, t_new, z_new, local, phase_slot, phase0, omega, f_new, work
            ):
                status = IntegratorStatus.SINGULAR_MASS_MATRIX
                return Integration(status, t, 0, nfev, accepted, rejected, -1.0)
            nfev += N_STAGES
            for i in range(n):
                stages[N_STAGES, i] = f_new[i]
            norm = max(
                error_norm(stages, z, z_new, h_abs, steps, scale, err5, err3, 0, width),
                error_norm(stages, z, z_new, h_abs, steps, scale, err5, err3, width, n),
            )
            accept, factor = step_factor(norm, step_rejected)
            h_abs *= factor
            if accept:
                break
            step_rejected = True
            rejected += 1
        accepted += 1
        t = t_new
        for i in range(n):
            z[i] = z_new[i]
            f[i] = f_new[i]
        for i in range(width):
            if not math.isfinite(z[i]):
                return Integration(IntegratorStatus.BLOW_UP, t, 0, nfev, accepted, rejected, -1.0)
    for i in range(width):
        y[i] = z[i]
        for j in range(width):
            phi[i, j] = z[width + i * width + j]
    return Integration(IntegratorStatus.REACHED_END, t, 0, nfev, accepted, rejected, -1.0)

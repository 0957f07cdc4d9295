"""The equations of motion, compiled: q̈ = M(q)⁻¹ f(q, q̇), the first-order right-hand side
(prescribed speed, or the spin free under a motor); the linearisation at any state is
:meth:`~ballbalancer.compiled.CompiledModel.state_matrix` (kernels and numpy).

Drivers take the model's :class:`._kernels.KernelTable` first; sizes come from the arrays
(5+n coordinates), so each driver is compiled once for every number of balls.
"""

from __future__ import annotations

import numpy as np

from ._contact import add_contact_forces, close_resting
from ._jit import jit
from ._kernels import drive_torque, mass_forcing
from ._linalg import cholesky_factor, cholesky_substitute

__all__ = [
    "accelerations",
    "motor_rhs",
    "motor_samples",
    "new_workspace",
    "rhs",
    "rhs_once",
    "rhs_repeat",
]

# The rhs hot path inlines its Cholesky solve (2.2 -> 2.4 M evaluations/s); everything else
# calls the shared compiled one, which keeps compile times down.
_factor_inline = jit(cholesky_factor.py_func, inline=True)
_substitute_inline = jit(cholesky_substitute.py_func, inline=True)


@jit(internal=True)
def new_workspace(size):
    """Scratch arrays for :func:`rhs`: q, u, q̈, M, f, Cholesky factor (all C-contiguous;
    views of one block would be typed non-contiguous by numba and run 1.5x slower)."""
    return (
        np.empty(size),
        np.empty(size),
        np.empty(size),
        np.empty((size, size)),
        np.empty(size),
        np.empty((size, size)),
    )


@jit(inline=True)
def accelerations(kernels, q, u, p, omega_d, out, mass_matrix, forcing, factor):
    """q̈ = M(q)⁻¹ f(q, u) into ``out``; False if M is not positive definite."""
    mass_forcing(kernels, q, u, p, omega_d, mass_matrix, forcing)
    if not _factor_inline(mass_matrix, factor):
        return False
    _substitute_inline(factor, forcing, out)
    return True


@jit(inline=True)
def rhs(kernels, y, p, omega_d, dy, scratch):
    """First-order form: y = (q, u), dy/dt = (u, M⁻¹ f); ``scratch`` from
    :func:`new_workspace`.  False if M is not positive definite."""
    q, u, acc, mass_matrix, forcing, factor = scratch
    size = q.shape[0]
    for i in range(size):
        q[i] = y[i]
        u[i] = y[size + i]
    ok = accelerations(kernels, q, u, p, omega_d, acc, mass_matrix, forcing, factor)
    for i in range(size):
        dy[i] = u[i]
        dy[size + i] = acc[i]
    return ok


@jit(internal=True)
def motor_rhs(kernels, y, p, omega_slot, drive, dy, scratch, augmented):
    """First-order form with the spin free, y = (q, φ, q̇, ω) (``MotorDrive``): ω̇ and q̈
    from the augmented system [[M, b], [bᵀ, J + J_d]] [q̈; ω̇] = [f₀; T_m − T_f − τ₀].

    The model gives it without a new derivation: f(ω̇) = f₀ − b ω̇ is affine in ω̇, and the
    torque that holds ω(t), τ(q̈, ω̇) = τ₀ + b·q̈ + J ω̇ (``derive_drive_torque``), has the
    same coupling b — the mixed entries of the symmetric mass matrix of (q, φ).  ``p`` gets
    ω in ``omega_slot``.  A non-empty ``augmented`` ((size+1)², else (0, 0)) receives the
    augmented matrix's Cholesky factor (for the contact forces of :mod:`._contact`).  False
    if M or the augmented system is not positive definite."""
    q, u, acc, mass_matrix, forcing, factor = scratch
    size = q.shape[0]
    omega = y[2 * size + 1]
    for i in range(size):
        q[i] = y[i]
        u[i] = y[size + 1 + i]
    p[omega_slot] = omega
    coupling = np.empty(size)
    mass_forcing(kernels, q, u, p, 1.0, mass_matrix, coupling)  # f₀ − b
    mass_forcing(kernels, q, u, p, 0.0, mass_matrix, forcing)  # f₀
    for i in range(size):
        coupling[i] = forcing[i] - coupling[i]  # b
    if not cholesky_factor(mass_matrix, factor):
        return False
    free = np.empty(size)
    shift = np.empty(size)
    cholesky_substitute(factor, forcing, free)  # M⁻¹ f₀
    cholesky_substitute(factor, coupling, shift)  # M⁻¹ b
    for i in range(size):
        acc[i] = 0.0
    tau = np.empty(1)
    drive_torque(kernels, q, u, acc, p, 0.0, tau)
    held = tau[0]  # τ₀
    drive_torque(kernels, q, u, acc, p, 1.0, tau)
    inertia = tau[0] - held + drive.inertia  # J + J_d
    if augmented.shape[0] > 0:
        whole = np.empty((size + 1, size + 1))
        whole[:size, :size] = mass_matrix
        whole[:size, size] = coupling
        whole[size, :size] = coupling
        whole[size, size] = inertia
        if not cholesky_factor(whole, augmented):
            return False
    load = held
    for i in range(size):
        inertia -= coupling[i] * shift[i]
        load += coupling[i] * free[i]
    if not inertia > 0.0:
        return False
    if drive.curve_speeds.shape[0] > 0:
        torque = np.interp(omega, drive.curve_speeds, drive.curve_torques)
    else:
        torque = drive.torque_at_zero_speed - drive.torque_slope * omega
    torque -= drive.friction_torque * np.tanh(omega / 0.01)
    omega_d = (torque - load) / inertia
    for i in range(size):
        acc[i] = free[i] - shift[i] * omega_d
        dy[i] = u[i]
        dy[size + 1 + i] = acc[i]
    dy[size] = omega
    dy[2 * size + 1] = omega_d
    return True


@jit
def motor_samples(kernels, states, p, omega_slot, drive, contact, out):
    """ω̇ at each motor-driven state (rows of ``states``, (q, φ, q̇, ω)) into ``out``;
    with ``contact`` (else None) the forces of the pairs touching at rest at each sample act
    (its ``closed`` flags are overwritten).  False if the system is singular at some
    sample."""
    local = p.copy()
    width = states.shape[1]
    scratch = new_workspace(width // 2 - 1)
    dy = np.empty(width)
    augmented = np.empty((0, 0)) if contact is None else contact.factor
    for k in range(states.shape[0]):
        if not motor_rhs(kernels, states[k], local, omega_slot, drive, dy, scratch, augmented):
            return False
        if contact is not None:
            for j in range(contact.closed.shape[0]):
                contact.closed[j] = False
            close_resting(contact, states[k], width // 2)
            if not add_contact_forces(contact, contact.factor, dy[width // 2 :]):
                return False
        out[k] = dy[width - 1]
    return True


@jit
def rhs_once(kernels, y, p, omega_d, dy):
    """:func:`rhs` at one state (for calls from Python)."""
    return rhs(kernels, y, p, omega_d, dy, new_workspace(y.shape[0] // 2))


@jit
def rhs_repeat(kernels, y, p, omega_d, count):
    """:func:`rhs` ``count`` times at a moving state: the throughput of the compiled loop
    (``benchmarks/bench_equilibria.py``)."""
    size = y.shape[0] // 2
    scratch = new_workspace(size)
    dy = np.empty(2 * size)
    state = y.copy()
    checksum = 0.0
    for k in range(count):
        state[0] = y[0] * (1.0 + 1e-12 * k)
        rhs(kernels, state, p, omega_d, dy, scratch)
        checksum += dy[2 * size - 1]
    return checksum

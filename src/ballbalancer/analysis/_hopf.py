r"""Hopf points: the crossing pair, its frequency, and the first Lyapunov coefficient.

At an equilibrium x₀ of ẋ = F(x) where A = ∂F/∂x has a simple pair λ = ±iω (ω > 0) and no
other eigenvalue on the imaginary axis, the first Lyapunov coefficient decides the
direction of the bifurcating cycles (Kuznetsov, *Elements of Applied Bifurcation Theory*,
3rd ed., Springer 2004, eq. (3.20)):

    l₁ = 1/(2ω) Re[ ⟨p, C(q, q, q̄)⟩ − 2⟨p, B(q, A⁻¹B(q, q̄))⟩ + ⟨p, B(q̄, (2iωI − A)⁻¹B(q, q))⟩ ],

with A q = iω q, Aᵀ p = −iω p, ⟨p, q⟩ = p̄ᵀq = 1, and B, C the second and third
derivatives of F at x₀ (symmetric multilinear forms).  l₁ < 0: supercritical (stable
cycles on the side where the equilibrium is unstable); l₁ > 0: subcritical.  B and C are
taken by central differences of F along real directions, extended to complex arguments by
multilinearity and polarisation; F is any callable, here the compiled right-hand side.  The
default step, 1e-2 of the scaled unit length, is where truncation and round-off balance for
the balancer's equations (l₁ agrees to 1e-5 between steps 1e-2 and 1e-3 there; below 3e-4
round-off dominates); the normal forms of the tests are exact for any step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["crossing_pair", "first_lyapunov_coefficient"]

Field = Callable[[np.ndarray], np.ndarray]


def crossing_pair(spectrum: np.ndarray, relative: float = 1e-3) -> complex | None:
    """The eigenvalue with Im > 0 nearest the imaginary axis, if it is a genuine crossing:
    |Im λ| above 1e-6 of the spectrum's size (not two real eigenvalues meeting) and
    |Re λ| ≤ ``relative`` |Im λ|; None otherwise."""
    spectrum = np.asarray(spectrum, dtype=complex)
    scale = max(float(np.abs(spectrum).max(initial=0.0)), 1e-300)
    upper = spectrum[spectrum.imag > 1e-6 * scale]
    if not len(upper):
        return None
    nearest = upper[np.argmin(np.abs(upper.real))]
    return complex(nearest) if abs(nearest.real) <= relative * nearest.imag else None


def _second(field: Field, x0: np.ndarray, u: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:
    """B(u, v) = ∂²F/∂s∂t (x₀ + s u + t v) by central differences (polarisation)."""
    return (
        field(x0 + h * (u + v))
        - field(x0 + h * (u - v))
        - field(x0 - h * (u - v))
        + field(x0 - h * (u + v))
    ) / (4.0 * h * h)


def _cubic(field: Field, x0: np.ndarray, w: np.ndarray, h: float) -> np.ndarray:
    """C(w, w, w) = d³F/ds³ (x₀ + s w) by central differences."""
    return (
        field(x0 + 2 * h * w)
        - 2 * field(x0 + h * w)
        + 2 * field(x0 - h * w)
        - field(x0 - 2 * h * w)
    ) / (2.0 * h**3)


def _third(field: Field, x0: np.ndarray, u: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:
    """C(u, u, v) from C(w, w, w): [C(u+v)³ − C(u−v)³ − 2 C(v)³] / 6."""
    return (
        _cubic(field, x0, u + v, h) - _cubic(field, x0, u - v, h) - 2 * _cubic(field, x0, v, h)
    ) / 6.0


def _bilinear(field: Field, x0: np.ndarray, u: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:
    """B(u, v) for complex u, v (bilinear, not sesquilinear)."""
    a, b, c, d = u.real, u.imag, v.real, v.imag
    real = _second(field, x0, a, c, h) - _second(field, x0, b, d, h)
    imag = _second(field, x0, a, d, h) + _second(field, x0, b, c, h)
    return real + 1j * imag


def first_lyapunov_coefficient(
    field: Field,
    x0: np.ndarray,
    jacobian: np.ndarray,
    scale: np.ndarray | None = None,
    step: float = 1e-2,
) -> tuple[float, float]:
    """(l₁, ω) of the Hopf point x₀ of ``field`` (see the module docstring).

    ``scale``: the natural size of each state component (default 1); q is normalised to
    unit length in the scaled state, ‖q / scale‖ = 1, so l₁ is in those units (its sign is
    what decides), and the differences take ``step`` along it.  Raises ValueError if the
    Jacobian has no purely imaginary pair."""
    values, vectors = np.linalg.eig(jacobian)
    pair = crossing_pair(values)
    if pair is None:
        raise ValueError("first_lyapunov_coefficient: no eigenvalue pair on the imaginary axis")
    omega = pair.imag
    k = int(np.argmin(np.abs(values - pair)))
    q = vectors[:, k]
    left_values, left_vectors = np.linalg.eig(jacobian.T)
    p = left_vectors[:, int(np.argmin(np.abs(left_values - np.conj(pair))))]
    scale = np.ones(len(x0)) if scale is None else np.asarray(scale, dtype=float)
    q = q / np.linalg.norm(q / scale)  # unit length in the scaled state
    p = p / np.conj(np.vdot(p, q))  # ⟨p, q⟩ = p̄ᵀq = 1
    h = step  # of the scaled unit length
    a, b = q.real, q.imag
    ccc = (  # C(q, q, q̄) = C(a,a,a) + C(a,b,b) + i (C(a,a,b) + C(b,b,b))
        _cubic(field, x0, a, h)
        + _third(field, x0, b, a, h)
        + 1j * (_third(field, x0, a, b, h) + _cubic(field, x0, b, h))
    )
    b_qqbar = _second(field, x0, a, a, h) + _second(field, x0, b, b, h)  # B(q, q̄), real
    b_qq = _bilinear(field, x0, q, q, h)
    inner = np.linalg.solve(jacobian, b_qqbar).astype(complex)
    second = np.linalg.solve(2j * omega * np.eye(len(x0)) - jacobian, b_qq)
    total = (
        np.vdot(p, ccc)
        - 2 * np.vdot(p, _bilinear(field, x0, q, inner, h))
        + np.vdot(p, _bilinear(field, x0, np.conj(q), second, h))
    )
    return float(total.real / (2 * omega)), float(omega)

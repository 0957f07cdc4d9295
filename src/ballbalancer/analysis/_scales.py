"""Natural scales of a case, for scaled residuals, step limits and de-duplication.

The equilibrium equations mix forces (N), moments (N m) and the ball moments; the scales are
the centrifugal magnitudes that each kind of equation balances:

* force: ``F = ω² (m ε + n m_b R)`` — the rotor's and the balls' unbalance forces;
* tilt moment: ``T = ω² (m ε² + n m_b R²)``;
* ball moment: ``B = ω² m_b R²``;
* length: ``L = (m ε + n m_b R) / (m + n m_b)`` — the largest shift of the mass centre the
  balls can make; angles are in radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case import Case

__all__ = ["Scales", "scales_of"]


@dataclass(frozen=True)
class Scales:
    """Residual scale per equation and variable scale per coordinate (both length 5+n)."""

    residual: np.ndarray
    variable: np.ndarray
    length: float


def scales_of(case: Case) -> Scales:
    r, b, s = case.rotor, case.balancer, case.operation
    n = b.balls
    w2 = s.speed**2
    force = w2 * (r.mass * r.eccentricity + n * b.ball_mass * b.track_radius)
    tilt = w2 * (r.mass * r.eccentricity**2 + n * b.ball_mass * b.track_radius**2)
    ball = w2 * b.ball_mass * b.track_radius**2
    length = (r.mass * r.eccentricity + n * b.ball_mass * b.track_radius) / case.total_mass
    residual = np.array([force, force, force, tilt, tilt] + [ball] * n)
    variable = np.array([length, length, length, 1.0, 1.0] + [1.0] * n)
    return Scales(residual=residual, variable=variable, length=length)

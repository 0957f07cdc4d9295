"""An independent reference: the planar Jeffcott rotor with a two-ball balancer.

Written separately from the package (its own Lagrangian, in the rotating frame, no tilt, no
track tilt) so that the package's θ = 0 results can be checked against it.  Coordinates
(x, y, β1, β2); the rotor's mass centre at ε on the x axis (ψ = 0).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import sympy as sp


@cache
def _linear_model():
    t = sp.symbols("t")
    x, y, b1, b2 = (sp.Function(n)(t) for n in ("x", "y", "b1", "b2"))
    m, e, mb, r, k, c, cb, w = sp.symbols("m e mb r k c cb w", positive=True)

    def velocity(px, py):
        return sp.diff(px, t) - w * py, sp.diff(py, t) + w * px

    kinetic = 0
    for px, py, mass in (
        (x + e, y, m),
        (x + r * sp.cos(b1), y + r * sp.sin(b1), mb),
        (x + r * sp.cos(b2), y + r * sp.sin(b2), mb),
    ):
        vx, vy = velocity(px, py)
        kinetic += mass * (vx**2 + vy**2) / 2
    vcx, vcy = velocity(x, y)
    dissipation = c * (vcx**2 + vcy**2) / 2 + cb * (sp.diff(b1, t) ** 2 + sp.diff(b2, t) ** 2) / 2
    lagrangian = kinetic - k * (x**2 + y**2) / 2
    coords = [x, y, b1, b2]
    q, u, a = sp.symbols("q0:4"), sp.symbols("u0:4"), sp.symbols("a0:4")
    rename = {sp.diff(v, t, 2): a[i] for i, v in enumerate(coords)}
    rename |= {sp.diff(v, t): u[i] for i, v in enumerate(coords)}
    equations = []
    for v in coords:
        lhs = (
            sp.diff(sp.diff(lagrangian, sp.diff(v, t)), t)
            - sp.diff(lagrangian, v)
            + sp.diff(dissipation, sp.diff(v, t))
        )
        equations.append(lhs.subs(rename).subs({v: q[i] for i, v in enumerate(coords)}))
    residual = sp.Matrix(equations)
    mass_matrix = residual.jacobian(a)
    forcing = -residual.subs(dict.fromkeys(a, 0))
    args = (q, u, (m, e, mb, r, k, c, cb, w))
    return (
        sp.lambdify(args, mass_matrix),
        sp.lambdify(args, forcing.jacobian(q)),
        sp.lambdify(args, forcing.jacobian(u)),
    )


def balanced_max_real(m, eps, m_b, radius, k, c, c_b, omega) -> float:
    """Largest real part of the eigenvalues at β = π ± arccos(mε / 2 m_b R), x = y = 0."""
    mass, dq, du = _linear_model()
    half = math.acos(m * eps / (2 * m_b * radius))
    q = (0.0, 0.0, math.pi + half, math.pi - half)
    params = (m, eps, m_b, radius, k, c, c_b, omega)
    mm = np.array(mass(q, (0, 0, 0, 0), params), dtype=float)
    a = np.block(
        [
            [np.zeros((4, 4)), np.eye(4)],
            [
                np.linalg.solve(mm, np.array(dq(q, (0, 0, 0, 0), params), dtype=float)),
                np.linalg.solve(mm, np.array(du(q, (0, 0, 0, 0), params), dtype=float)),
            ],
        ]
    )
    return float(np.linalg.eigvals(a).real.max())

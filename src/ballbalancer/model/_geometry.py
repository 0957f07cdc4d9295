r"""The spatial geometric characteristic (paper §4, Eqs. 28–33).

For ball i, ``L_1i = (r_obi × k) × k`` (Eq. 29) is the direction of the perpendicular from
the ball to the spin axis Z, through the ball; ``L_2`` (Eq. 30) is the track's central axis,
through the track centre; ``Δ_i`` (Eq. 31) goes from the track centre to the ball.  Their
shortest distance is (Eq. 28 → 32)

    d_i = Δ_i · (L_1i × L_2) / ‖L_1i × L_2‖.

Since ``Δ_i · (F × L_2)`` is the moment of a force F at the ball about the track axis and
the steady ball force ``m_b Ω×(Ω×r)`` is along ``L_1i``, the numerator is Eq. (27)/(m_b ω²)
(Eq. 33): ``d_i = 0`` at every equilibrium, stable or not, for any track placement.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np
import sympy as sp

from ..case import PARAMETER_NAMES, plane_symbol
from . import _kinematics as kin
from ._symbols import Symbols, symbols_for

__all__ = ["characteristic_distance", "characteristic_terms"]


def characteristic_terms(s: Symbols, i: int) -> tuple[sp.Expr, sp.Expr]:
    """``(Δ_i·(L_1i × L_2), ‖L_1i × L_2‖²)`` for ball ``i`` (0-based, all planes in
    coordinate order), any track placement; ``L_2`` is the axis of the ball's own track."""
    x, y, z, g1, g2 = s.q[:5]
    beta = s.betas[i]
    plane = s.layout.plane_of_ball()[i]

    def p(base: str) -> sp.Symbol:
        return s.p(plane_symbol(base, plane))

    offset = sp.Matrix([p("e_x"), p("e_y"), p("e_z")])
    centroid = sp.Matrix([x, y, z])
    r_obi = kin.ball_position(centroid, g1, g2, p("theta"), offset, p("R"), beta)
    unit_z = sp.Matrix([0, 0, 1])
    l1 = r_obi.cross(unit_z).cross(unit_z)  # Eq. (29)
    l2 = kin.track_axis(g1, g2, p("theta"))  # Eq. (30)
    delta = r_obi - kin.track_centre(centroid, g1, g2, offset)  # Eq. (31), e = 0 in the paper
    normal = l1.cross(l2)
    return delta.dot(normal), normal.dot(normal)


@lru_cache(maxsize=1)
def _compiled_terms() -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    s = symbols_for(1)
    numerator, norm_sq = characteristic_terms(s, 0)
    args = (*s.q, *s.params)
    return sp.lambdify(args, (numerator, norm_sq), modules="numpy", cse=True)


def characteristic_distance(
    rotor_coordinates: np.ndarray, ball_angles: np.ndarray, parameters: dict[str, float]
) -> np.ndarray:
    """Eq. (32): the shortest distance ``d_i`` (m) for each ball, at any state.

    Parameters
    ----------
    rotor_coordinates
        ``(x_c, y_c, z_c, γ1, γ2)``, shape ``(5,)`` or ``(5, ...)`` for many states.
    ball_angles
        ``β_i`` (rad), shape ``(n,)`` or ``(n, ...)``.
    parameters
        SI values by symbol name (:data:`PARAMETER_NAMES`), e.g. ``Case.parameter_values()``.

    Returns
    -------
    numpy.ndarray
        ``d_i`` with the shape of ``ball_angles``.  NaN where ``L_1i ∥ L_2`` or the ball lies
        on the spin axis (d is undefined there).

    Examples
    --------
    >>> import numpy as np
    >>> params = dict.fromkeys(PARAMETER_NAMES, 0.0) | {"R": 0.05, "theta": 0.1}
    >>> d = characteristic_distance(np.zeros(5), np.array([0.0, np.pi / 2]), params)
    >>> np.allclose(d, 0.0)
    True
    """
    rotor = np.asarray(rotor_coordinates, dtype=float)
    betas = np.asarray(ball_angles, dtype=float)
    values = [float(parameters[name]) for name in PARAMETER_NAMES]
    numerator, norm_sq = _compiled_terms()(*rotor, betas, *values)
    with np.errstate(invalid="ignore", divide="ignore"):
        distance = np.asarray(numerator, dtype=float) / np.sqrt(norm_sq)
    return np.where(np.asarray(norm_sq) > 0.0, distance, np.nan)

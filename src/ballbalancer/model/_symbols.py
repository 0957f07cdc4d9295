"""Symbols of the model: coordinates, rates, accelerations and parameters, in a fixed order.

The names are a contract (``ballbalancer derive --format json``): coordinates
``x_c, y_c, z_c, gamma1, gamma2, beta1..betaN``, rates with the suffix ``_d``, accelerations
with ``_dd``, and the parameters ``m, eps, psi, m_b, R, k, c, k_T, c_T, c_b, J_T, J_p, theta,
omega, e_z, e_x, e_y``.  ``omega_d`` (the spin acceleration dω/dt) is an extra input that is
zero at constant speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

__all__ = ["PARAMETER_NAMES", "Symbols", "symbols_for"]

from .._names import coordinate_names
from ..case import PARAMETER_NAMES


def _real(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


@dataclass(frozen=True)
class Symbols:
    """Ordered sympy symbols of a model with ``n_balls`` balls.

    ``q`` = (x_c, y_c, z_c, γ1, γ2, β_1..β_n), ``u`` = dq/dt, ``a`` = d²q/dt².
    """

    n_balls: int
    q: tuple[sp.Symbol, ...]
    u: tuple[sp.Symbol, ...]
    a: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    omega_d: sp.Symbol

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.q)

    @property
    def betas(self) -> tuple[sp.Symbol, ...]:
        return self.q[5:]

    def p(self, name: str) -> sp.Symbol:
        """The parameter symbol called ``name`` (one of :data:`PARAMETER_NAMES`)."""
        return self.params[PARAMETER_NAMES.index(name)]


def symbols_for(n_balls: int) -> Symbols:
    """Symbols of the model with ``n_balls`` balls (``n_balls >= 1``)."""
    if not isinstance(n_balls, int) or isinstance(n_balls, bool) or n_balls < 1:
        raise ValueError(f"n_balls = {n_balls!r}: must be a whole number >= 1")
    names = coordinate_names(n_balls)
    return Symbols(
        n_balls=n_balls,
        q=tuple(_real(s) for s in names),
        u=tuple(_real(f"{s}_d") for s in names),
        a=tuple(_real(f"{s}_dd") for s in names),
        params=tuple(_real(s) for s in PARAMETER_NAMES),
        omega_d=_real("omega_d"),
    )

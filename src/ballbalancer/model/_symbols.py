"""Symbols of the model: coordinates, rates, accelerations and parameters, in a fixed order.

The names are a contract (``ballbalancer derive --format json``): coordinates
``x_c, y_c, z_c, gamma1, gamma2`` and the ball angles (``beta1..betaN`` for one plane,
``beta<j>_<i>`` for several), rates with the suffix ``_d``, accelerations with ``_dd``, and
the parameters in the order :meth:`~ballbalancer.case.Layout.parameter_names` gives —
``m, eps, psi, m_b, R, k, c, k_T, c_T, c_b, J_T, J_p, theta, omega, e_z, e_x, e_y`` first,
then the options'.  ``omega_d`` (the spin acceleration dω/dt) is an extra input that is zero
at constant speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..case import Layout, TorsionalDampingFrame, as_layout

__all__ = ["Symbols", "real", "symbols_for"]


def real(name: str) -> sp.Symbol:
    """The model's symbol called ``name`` (every symbol of the model is real)."""
    return sp.Symbol(name, real=True)


@dataclass(frozen=True)
class Symbols:
    """Ordered sympy symbols of a model of one :class:`~ballbalancer.case.Layout`.

    ``q`` = (x_c, y_c, z_c, γ1, γ2, β…), ``u`` = dq/dt, ``a`` = d²q/dt².
    """

    layout: Layout
    q: tuple[sp.Symbol, ...]
    u: tuple[sp.Symbol, ...]
    a: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    omega_d: sp.Symbol

    @property
    def n_balls(self) -> int:
        """All balls, every plane."""
        return self.layout.n_balls

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.q)

    @property
    def betas(self) -> tuple[sp.Symbol, ...]:
        return self.q[5:]

    def p(self, name: str) -> sp.Symbol:
        """The parameter symbol called ``name`` (one of the layout's parameter names)."""
        symbol = real(name)
        if symbol not in self.params:
            raise KeyError(f"{name!r} is not a parameter of layout {self.layout.key}")
        return symbol


def symbols_for(
    layout: Layout | int, torsional_damping_frame: TorsionalDampingFrame = "rotating"
) -> Symbols:
    """Symbols of a layout (an int n: the paper's one-plane layout of n >= 1 balls)."""
    if isinstance(layout, int) and not isinstance(layout, bool) and layout < 1:
        raise ValueError(f"n_balls = {layout!r}: must be a whole number >= 1")
    layout = as_layout(layout, torsional_damping_frame)
    names = layout.coordinate_names()
    return Symbols(
        layout=layout,
        q=tuple(real(s) for s in names),
        u=tuple(real(f"{s}_d") for s in names),
        a=tuple(real(f"{s}_dd") for s in names),
        params=tuple(real(s) for s in layout.parameter_names()),
        omega_d=real("omega_d"),
    )

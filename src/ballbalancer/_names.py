"""Names of the model's coordinates and parameters, in their fixed order (no sympy here).

They are a contract: ``ballbalancer derive --format json``, the compiled kernels' argument
order, ``Case.parameter_values()`` and every result's field names use them.
"""

from __future__ import annotations

__all__ = ["PARAMETER_NAMES", "ROTOR_COORDINATE_NAMES", "coordinate_names"]

PARAMETER_NAMES: tuple[str, ...] = (
    "m", "eps", "psi", "m_b", "R", "k", "c", "k_T", "c_T", "c_b", "J_T", "J_p", "theta",
    "omega", "e_z", "e_x", "e_y",
)  # fmt: skip

ROTOR_COORDINATE_NAMES: tuple[str, ...] = ("x_c", "y_c", "z_c", "gamma1", "gamma2")


def coordinate_names(n_balls: int) -> tuple[str, ...]:
    """``(x_c, y_c, z_c, gamma1, gamma2, beta1, …, betaN)``."""
    return ROTOR_COORDINATE_NAMES + tuple(f"beta{i}" for i in range(1, n_balls + 1))

"""Names of the model's coordinates, in their fixed order, and their dimensions (no sympy).

They are a contract: ``ballbalancer derive --format json``, the compiled kernels' argument
order and every result's field names use them.  The parameters' names and order are in
the registry (:data:`ballbalancer.case.PARAMETER_NAMES`).
"""

from __future__ import annotations

__all__ = [
    "COORDINATE_DIMENSIONS",
    "ROTOR_COORDINATE_NAMES",
    "coordinate_names",
    "rate_dimension",
]

ROTOR_COORDINATE_NAMES: tuple[str, ...] = ("x_c", "y_c", "z_c", "gamma1", "gamma2")

#: Dimension of each rotor coordinate and of the ball angles (``beta``), as a key of
#: :data:`ballbalancer.case.DIMENSIONS`.
COORDINATE_DIMENSIONS: dict[str, str] = {
    "x_c": "length",
    "y_c": "length",
    "z_c": "length",
    "gamma1": "angle",
    "gamma2": "angle",
    "beta": "angle",
}


def rate_dimension(dimension: str) -> str:
    """The dimension of the rate of a coordinate of ``dimension``."""
    return {"length": "speed", "angle": "angular_speed"}[dimension]


def coordinate_names(n_balls: int) -> tuple[str, ...]:
    """``(x_c, y_c, z_c, gamma1, gamma2, beta1, …, betaN)``."""
    return ROTOR_COORDINATE_NAMES + tuple(f"beta{i}" for i in range(1, n_balls + 1))

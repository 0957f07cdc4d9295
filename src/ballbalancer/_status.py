"""Status of every analysis result: an enum whose values are human-readable messages."""

from __future__ import annotations

import enum

__all__ = ["RESULTS"]


class RESULTS(enum.Enum):
    """Outcome of an analysis (``result.status``; ``result.message`` says more)."""

    successful = "completed"
    no_equilibrium = "no start converged to an equilibrium"
    partial = "completed, but some starts failed (singular Jacobian or no convergence)"
    singular_mass_matrix = "the mass matrix is not positive definite at a state reached"
    max_steps_reached = "the maximum number of steps was reached"
    blow_up = "the solution grew without bound"
    interrupted = "interrupted by the user"

    @property
    def success(self) -> bool:
        return self in (RESULTS.successful, RESULTS.partial)

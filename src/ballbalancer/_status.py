"""Status of every result, and the status codes of the compiled drivers: defined once here.

:class:`RESULTS` is what users see (``result.status``).  The driver codes are
:class:`enum.IntEnum` s that the numba drivers return and store as they are, and that the
Python side reads back (``NewtonStatus(code)``); each member's :attr:`message` says what
it means.
"""

from __future__ import annotations

import enum

__all__ = ["RESULTS", "BranchEnd", "IntegratorStatus", "NewtonStatus"]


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


class NewtonStatus(enum.IntEnum):
    """How a damped Newton solve from one start ended (``newton_starts``)."""

    CONVERGED = 0
    MAX_ITERATIONS = 1
    SINGULAR = 2
    LINE_SEARCH_FAILED = 3

    @property
    def message(self) -> str:
        return _NEWTON_MESSAGES[self.name]


_NEWTON_MESSAGES = {
    "CONVERGED": "every scaled residual below the tolerance",
    "MAX_ITERATIONS": "the iteration limit was reached",
    "SINGULAR": "the regularised step failed (the normal equations are not positive definite)",
    "LINE_SEARCH_FAILED": "no step along the Newton direction reduced the residual",
}


class BranchEnd(enum.IntEnum):
    """Why the pseudo-arclength tracing of a branch stopped (``trace_branch``)."""

    LEFT_RANGE = 0
    STEP_UNDERFLOW = 1
    LEFT_DOMAIN = 2
    CLOSED_LOOP = 3
    POINT_LIMIT = 4

    @property
    def message(self) -> str:
        return _BRANCH_MESSAGES[self.name]


_BRANCH_MESSAGES = {
    "LEFT_RANGE": "left the range",
    "STEP_UNDERFLOW": "step underflow",
    "LEFT_DOMAIN": "left the domain",
    "CLOSED_LOOP": "closed loop",
    "POINT_LIMIT": "point limit",
}


class IntegratorStatus(enum.IntEnum):
    """How the compiled DOP853 integration ended (``integrate``)."""

    REACHED_END = 0
    SETTLED = 1
    STEP_TOO_SMALL = 2
    MAX_STEPS = 3
    BLOW_UP = 4
    SINGULAR_MASS_MATRIX = 5

    @property
    def message(self) -> str:
        return _INTEGRATOR_OUTCOMES[self.name][1]

    @property
    def result(self) -> RESULTS:
        """The user-facing status of a run that ended so."""
        return _INTEGRATOR_OUTCOMES[self.name][0]

    @property
    def stiff(self) -> bool:
        """True where an implicit method may go on (the step limit or a step underflow)."""
        return self in (IntegratorStatus.STEP_TOO_SMALL, IntegratorStatus.MAX_STEPS)


_INTEGRATOR_OUTCOMES = {
    "REACHED_END": (RESULTS.successful, "reached t_end"),
    "SETTLED": (RESULTS.successful, "settled; stopped at the settle event"),
    "STEP_TOO_SMALL": (RESULTS.max_steps_reached, "step size too small (stiff, or a singularity)"),
    "MAX_STEPS": (RESULTS.max_steps_reached, "the maximum number of steps was reached"),
    "BLOW_UP": (
        RESULTS.blow_up,
        "the solution left its bounds (|x|, |y|, |z| > 1000 L, |γ| > π/2, or not finite)",
    ),
    "SINGULAR_MASS_MATRIX": (
        RESULTS.singular_mass_matrix,
        "the mass matrix is not positive definite",
    ),
}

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
    no_equilibrium = "no equilibrium: every start converged, and none to a state inside the domain"
    partial = "completed, but some starts failed (singular Jacobian or no convergence)"
    search_failed = (
        "no equilibrium found, and starts failed (singular Jacobian or no convergence): "
        "equilibria may exist that the search missed"
    )
    incomplete = (
        "stopped at the point limit before the range was covered: parts of the branches "
        "and their bifurcations are missing"
    )
    singular_mass_matrix = "the mass matrix is not positive definite at a state reached"
    max_steps_reached = "the maximum number of steps was reached"
    blow_up = "the solution grew without bound"
    interrupted = "interrupted by the user"
    runs_failed = "every run failed to integrate (blow-up, singular mass matrix or too many steps)"
    contact_failed = "the ball contact problem had no solution at a state reached"
    contact_not_continued = (
        "not continued: the balls touch (ball_radius), and continuation follows the branches of "
        "free balls only"
    )
    time_periodic = (
        "no steady states: the equations depend on the spin angle (anisotropic bearings or "
        "transverse gravity), so the motion settles, at best, on periodic orbits"
    )

    @property
    def success(self) -> bool:
        return self in (RESULTS.successful, RESULTS.partial)


class _Code(enum.IntEnum):
    """A status code of a compiled driver; :attr:`message` says what it means."""

    @property
    def message(self) -> str:
        return _MEANINGS[type(self).__name__][self.name]


class NewtonStatus(_Code):
    """How a damped Newton solve from one start ended (``newton_starts``)."""

    CONVERGED = 0
    MAX_ITERATIONS = 1
    SINGULAR = 2
    LINE_SEARCH_FAILED = 3


class BranchEnd(_Code):
    """Why the pseudo-arclength tracing of a branch stopped (``trace_branch``)."""

    LEFT_RANGE = 0
    STEP_UNDERFLOW = 1
    LEFT_DOMAIN = 2
    CLOSED_LOOP = 3
    POINT_LIMIT = 4


class IntegratorStatus(_Code):
    """How the compiled DOP853 integration ended (``integrate``)."""

    REACHED_END = 0
    SETTLED = 1
    STEP_TOO_SMALL = 2
    MAX_STEPS = 3
    BLOW_UP = 4
    SINGULAR_MASS_MATRIX = 5
    CONTACT_FAILED = 6
    INTERRUPTED = 7

    @property
    def result(self) -> RESULTS:
        """The user-facing status of a run that ended so."""
        if self in (IntegratorStatus.REACHED_END, IntegratorStatus.SETTLED):
            return RESULTS.successful
        if self == IntegratorStatus.INTERRUPTED:
            return RESULTS.interrupted
        if self == IntegratorStatus.BLOW_UP:
            return RESULTS.blow_up
        if self == IntegratorStatus.SINGULAR_MASS_MATRIX:
            return RESULTS.singular_mass_matrix
        if self == IntegratorStatus.CONTACT_FAILED:
            return RESULTS.contact_failed
        return RESULTS.max_steps_reached

    @property
    def stiff(self) -> bool:
        """True where an implicit method may go on (the step limit or a step underflow)."""
        return self in (IntegratorStatus.STEP_TOO_SMALL, IntegratorStatus.MAX_STEPS)


_MEANINGS: dict[str, dict[str, str]] = {
    "NewtonStatus": {
        "CONVERGED": "every scaled residual below the tolerance",
        "MAX_ITERATIONS": "the iteration limit was reached",
        "SINGULAR": "the regularised step failed (the normal equations are not positive definite)",
        "LINE_SEARCH_FAILED": "no step along the Newton direction reduced the residual",
    },
    "BranchEnd": {
        "LEFT_RANGE": "left the range",
        "STEP_UNDERFLOW": "step underflow",
        "LEFT_DOMAIN": "left the domain",
        "CLOSED_LOOP": "closed loop",
        "POINT_LIMIT": "point limit",
    },
    "IntegratorStatus": {
        "REACHED_END": "reached t_end",
        "SETTLED": "settled; stopped at the settle event",
        "STEP_TOO_SMALL": "step size too small (stiff, or a singularity)",
        "MAX_STEPS": "the maximum number of steps was reached",
        "BLOW_UP": (
            "the solution left its bounds (|x|, |y|, |z| > 1000 L, |γ| > π/2, or not finite)"
        ),
        "SINGULAR_MASS_MATRIX": "the mass matrix is not positive definite",
        "INTERRUPTED": "interrupted by the user (Ctrl-C)",
        "CONTACT_FAILED": (
            "a ball contact problem (a linear complementarity problem) had no solution, or "
            "a sequence of impacts did not end"
        ),
    },
}

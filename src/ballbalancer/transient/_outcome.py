"""What a run ended on: :func:`run_outcome`, the ``outcome`` of every :func:`simulate` result.

A run whose rates stayed below the settle tolerance to its end is at rest: its final state
is polished into an exact equilibrium of the case at the final speed (Newton on the steady
equations; with touching balls, on the chains' reduced equations) and that equilibrium's
stability is the verdict.  Settling near an unstable equilibrium, whose departure is too
slow to see in the run, is reported as such, never as settled without saying so.  A run
that is not at rest at its end is ``not_settled``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._results import ReadOnlyArrays
from ..analysis import classify, contact_state_at, has_contact, scales_of
from ..case import PARAMETERS
from ..compiled import compile_model
from ._setup import state_scales

if TYPE_CHECKING:
    from ._trajectory import Trajectory

__all__ = ["Outcome", "run_outcome", "with_outcome"]

OutcomeKind = Literal["equilibrium", "periodic", "quasi-periodic", "chaotic", "not_settled"]
_OMEGA = PARAMETERS["operation.speed"].index


@dataclass(frozen=True, eq=False)
class Outcome(ReadOnlyArrays):
    """What a run ended on: ``kind``; for an equilibrium its ``stability`` label, largest
    real eigenvalue and polished ``state`` (coordinates); a sentence."""

    kind: OutcomeKind
    message: str
    stability: str | None = None
    max_real_eigenvalue: float = math.nan
    state: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        """The ``outcome`` of ``simulate --json``."""
        out: dict[str, Any] = {"kind": self.kind, "message": self.message}
        if self.kind == "equilibrium":
            out |= {"stability": self.stability, "max_real_eigenvalue": self.max_real_eigenvalue}
        return out


def with_outcome(run: Trajectory) -> Trajectory:
    """``run`` with its :func:`run_outcome`; a run at rest near an unstable equilibrium says
    so in its message."""
    outcome = run_outcome(run)
    message = run.message
    if outcome.kind == "equilibrium":
        message += f"; {outcome.message}"
    return replace(run, outcome=outcome, message=message)


def run_outcome(run: Trajectory) -> Outcome:
    """The outcome of ``run`` (see the module docstring)."""
    if not run.status.success or not _at_rest(run):
        return Outcome("not_settled", "the rates did not stay below the settle tolerance")
    case = run.case
    if case.layout.periodic:
        return Outcome("not_settled", "a time-periodic layout has no equilibrium to rest on")
    size = case.layout.size
    model = compile_model(case.layout)
    params = case.parameter_vector()
    params[_OMEGA] = float(run.omega[-1])
    scales = scales_of(case.with_overrides({"operation.speed": float(run.omega[-1])}))
    q = np.array(run.final_state[:size])
    if has_contact(case):
        state = contact_state_at(case, model, params, q, scales)
        if state is None:
            return Outcome("not_settled", "at rest, but no contact equilibrium there")
        return _verdict(state.coordinates, state.stability)
    polished = _polish(model, params, q, scales)
    if polished is None:
        return Outcome("not_settled", "at rest, but Newton found no equilibrium there")
    matrix = model.state_matrix(np.concatenate([polished, np.zeros(size)]), params)
    return _verdict(polished, classify(np.linalg.eigvals(matrix)))


def _at_rest(run: Trajectory) -> bool:
    """The settle event held to the end, or (Radau, which has no event) every sample of the
    last ``settle_hold`` seconds has every rate below ``settle_rate`` × its scale."""
    if not math.isnan(run.settle_time):
        return True
    if not len(run.times) or run.times[-1] - run.times[0] < run.options.settle_hold:
        return False
    size = run.case.layout.size
    scale = state_scales(run.case, float(np.abs(run.omega).max(initial=0.0)))[size:]
    last = run.times >= run.times[-1] - run.options.settle_hold
    return bool(np.all(np.abs(run.states[last, size:]) <= run.options.settle_rate * scale))


def _verdict(q: np.ndarray, stability: Any) -> Outcome:
    label, worst = stability.label, float(stability.max_real)
    if label == "unstable":
        message = (
            f"at rest near an UNSTABLE equilibrium (max Re λ = {worst:+.3g} /s): it leaves on "
            f"a longer run, with e-folding time {1 / worst:.3g} s"
        )
    else:
        message = f"at rest on a {label} equilibrium (max Re λ = {worst:+.3g} /s)"
    return Outcome("equilibrium", message, label, worst, q)


def _polish(model: Any, params: np.ndarray, q: np.ndarray, scales: Any) -> np.ndarray | None:
    """Newton on the steady equations from q; None unless the scaled residual is < 1e-10."""
    for _ in range(30):
        residual = model.residual(q, params)
        if np.abs(residual / scales.residual).max() < 1e-10:
            return q
        try:
            q = q - np.linalg.solve(model.jacobian(q, params), residual)
        except np.linalg.LinAlgError:
            q = q - np.linalg.lstsq(model.jacobian(q, params), residual, rcond=None)[0]
    return q if np.abs(model.residual(q, params) / scales.residual).max() < 1e-10 else None

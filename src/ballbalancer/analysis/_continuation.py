r"""Numerical continuation of every branch of equilibria in one parameter: :func:`continuation`.

Pseudo-arclength continuation (Keller) in scaled coordinates z = (q / s_q, λ / s_λ): the
predictor follows the unit tangent of ``[∂E/∂q ∂E/∂λ]`` (exact: compiled kernels, ∂E/∂λ
from the symbolic ∂E/∂p), the corrector is Newton on ``[E(z), t·(z − z_pred)] = 0``, so
turning points are passed.  The step halves on a failed corrector and grows after fast
convergence.  Branches are seeded by :func:`find_equilibria` at several parameter values, so
branches born inside the range (at folds) are found too; seeds already on a traced branch
(modulo 2π and ball relabelling) are skipped.

Along each branch: stability from the eigenvalues of the linearised equations of motion;
bifurcations between consecutive points — a **fold** where the tangent's λ-component
changes sign, a **branch point** where ``det [[∂E/∂q, ∂E/∂λ], [tᵀ]]`` does, a **Hopf**
point where a complex pair crosses the imaginary axis (the number of unstable pairs and of
unstable eigenvalues both change; the real part of the crossing pair, ranked among the
pairs, is the test function, so a Hopf point of a branch already unstable is found too) —
each located by bisection on the arclength to ``locate_tolerance`` (relative) in λ.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial

import numpy as np

from .._status import RESULTS, BranchEnd
from ..case import PARAMETERS, Case
from ..case import parameter as case_parameter
from ..compiled import ArclengthProblem, TraceControls, TracedPoints, compile_model
from ._branches import Bifurcation, Branch, BranchSet, ContinuationOptions
from ._contact import has_contact
from ._equilibria import canonical_states, find_equilibria, scaled_distances
from ._hopf import crossing_pair, first_lyapunov_coefficient
from ._scales import scales_of
from ._stability import classify

__all__ = ["continuation", "parameter_index"]


def parameter_index(key: str, case: Case | None = None) -> int:
    """Index in the case's parameter vector of a continuous case parameter
    (``"operation.speed"``, ``"balancer[2].tilt"``; without a case, in the paper's one-plane
    vector); ValueError naming the allowed keys otherwise."""
    if case is None:
        index = case_parameter(key, need="continuable").index
    else:
        index = case.resolve(key, need="continuable").index
    assert index is not None  # every continuable parameter is a model symbol
    return index


class _Tracer:
    """The compiled model and scales of one continuation problem."""

    def __init__(
        self, case: Case, key: str, start: float, stop: float, options: ContinuationOptions
    ) -> None:
        self.case = case
        self.options = options
        self.model = compile_model(case.layout)
        self.lo, self.hi = min(start, stop), max(start, stop)
        self.lam_scale = max(abs(start), abs(stop))
        scales = scales_of(case)
        if key == "operation.speed":  # the equations scale with ω²
            residual_scale = scales.residual * (self.lam_scale / case.operation.speed) ** 2
        else:
            residual_scale = scales.residual
        self.problem = ArclengthProblem(
            case.parameter_vector(),
            parameter_index(key, case),
            scales.variable,
            self.lam_scale,
            residual_scale,
        )
        self.size = 5 + case.n_balls
        bounds = np.array([1e3 * scales.length] * 3 + [np.pi / 2] * 2 + [np.inf] * case.n_balls)
        ds0 = (self.hi - self.lo) / self.lam_scale / options.points
        self.controls = TraceControls(
            self.lo,
            self.hi,
            ds0,
            1e-9 * ds0,
            4 * ds0,
            options.tolerance,
            bounds,
            options.point_limit,
        )
        self.scales = scales

    def scaled(self, q: np.ndarray, lam: float) -> np.ndarray:
        return np.concatenate([q / self.problem.variable_scale, [lam / self.lam_scale]])

    def physical(self, z: np.ndarray) -> tuple[np.ndarray, float]:
        return z[: self.size] * self.problem.variable_scale, float(z[self.size] * self.lam_scale)

    def trace(self, z0: np.ndarray, sign: float) -> tuple[TracedPoints, str]:
        reference = np.zeros(self.size + 1)
        reference[self.size] = sign
        t0, _ = self.model.tangent(z0, reference, self.problem)
        traced = self.model.trace_branch(z0, t0, self.problem, self.controls)
        return traced.points, traced.end.message

    def correct(self, z_pred: np.ndarray, direction: np.ndarray) -> np.ndarray | None:
        return self.model.correct(
            z_pred, direction, self.problem, tolerance=self.options.tolerance, max_iterations=12
        )

    def spectra(self, points: np.ndarray) -> np.ndarray:
        return np.linalg.eigvals(self.model.branch_state_matrices(points, self.problem))

    def tangent_det(self, z: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, float]:
        return self.model.tangent(z, reference, self.problem)

    def lyapunov(self, q: np.ndarray, lam: float) -> tuple[float, float]:
        """(l₁, ω) at the Hopf point (q, λ): the compiled right-hand side at rest, in the
        state's natural scales (lengths L, angles 1 rad, their rates × ω)."""
        p = self.problem.p.copy()
        p[self.problem.parameter_index] = lam
        y = np.concatenate([q, np.zeros(self.size)])
        omega = float(p[PARAMETERS["operation.speed"].index])
        scale = np.concatenate([self.scales.variable, self.scales.variable * max(omega, 1.0)])
        jacobian = self.model.state_matrix(y, p)
        return first_lyapunov_coefficient(lambda x: self.model.rhs(x, p), y, jacobian, scale)


def _upper_half(spectrum: np.ndarray) -> np.ndarray:
    """Real parts of the eigenvalues with Im > 0 (one of each complex pair), largest first."""
    scale = max(np.abs(spectrum).max(initial=0.0), 1e-300)
    return np.sort(spectrum.real[spectrum.imag > 1e-7 * scale])[::-1]


def _unstable_counts(spectrum: np.ndarray) -> tuple[int, int]:
    """(eigenvalues with Re > 0, complex pairs with Re > 0), Re counted above a relative
    1e-9 of the spectrum's size (zero eigenvalues of continua are not unstable)."""
    scale = max(np.abs(spectrum).max(initial=0.0), 1e-300)
    tol = 1e-9 * scale
    return int(np.sum(spectrum.real > tol)), int(np.sum(_upper_half(spectrum) > tol))


def _hopf_indicator(spectrum: np.ndarray, rank: int) -> float:
    """The ``rank``-th largest real part among the complex pairs (−inf if fewer): it changes
    sign where the ``rank``-th pair crosses the imaginary axis, also on a branch that other
    pairs already make unstable."""
    pairs = _upper_half(spectrum)
    return float(pairs[rank - 1]) if len(pairs) >= rank else -np.inf


def _spectrum_indicator(tracer: _Tracer, rank: int, z: np.ndarray) -> float:
    """:func:`_hopf_indicator` of the spectrum at the scaled point z."""
    return _hopf_indicator(tracer.spectra(z[None, :])[0], rank)


def _parameter_tangent(tracer: _Tracer, reference: np.ndarray, z: np.ndarray) -> float:
    """λ-component of the branch tangent at z: its sign change marks a fold."""
    return float(tracer.tangent_det(z, reference)[0][-1])


def _bordered_sign(tracer: _Tracer, reference: np.ndarray, z: np.ndarray) -> float:
    """Sign of the bordered determinant at z: its change marks a branch point."""
    return tracer.tangent_det(z, reference)[1]


def _locate(
    tracer: _Tracer,
    z: np.ndarray,
    t: np.ndarray,
    ds: float,
    indicator: Callable[[np.ndarray], float],
) -> np.ndarray | None:
    """Bisection on the arclength s ∈ (0, ds) from (z, t) for a sign change of indicator."""
    low, high = 0.0, ds
    value_low = indicator(z)
    point = None
    for _ in range(80):
        mid = 0.5 * (low + high)
        candidate = tracer.correct(z + mid * t, t)
        if candidate is None:
            return point
        point = candidate
        value = indicator(candidate)
        if np.sign(value) == np.sign(value_low):
            low, value_low = mid, value
        else:
            high = mid
        lam_span = abs(high - low) * abs(t[-1]) + (high - low) ** 2
        if lam_span * tracer.lam_scale <= tracer.options.locate_tolerance * tracer.lam_scale:
            break
    return point


def _bifurcations(
    tracer: _Tracer,
    z: np.ndarray,
    t: np.ndarray,
    det: np.ndarray,
    steps: np.ndarray,
    spectra: np.ndarray,
    branch: int,
) -> list[Bifurcation]:
    found = []
    counts = [_unstable_counts(s) for s in spectra]
    for k in range(len(z) - 1):
        step = steps[k]
        tests: list[tuple[str, Callable[[np.ndarray], float]]] = []
        if np.sign(t[k, -1]) != np.sign(t[k + 1, -1]) and t[k, -1] != 0:
            tests.append(("fold", partial(_parameter_tangent, tracer, t[k])))
        elif det[k] * det[k + 1] < 0:
            tests.append(("branch_point", partial(_bordered_sign, tracer, t[k])))
        (unstable, pairs), (unstable_next, pairs_next) = counts[k], counts[k + 1]
        # a pair crossed: the complex count changes and so does the unstable count (a real
        # pair meeting into a complex one changes the first only)
        if pairs != pairs_next and unstable != unstable_next:
            rank = max(pairs, pairs_next)
            tests.append(("hopf", partial(_spectrum_indicator, tracer, rank)))
        for kind, indicator in tests:
            point = _locate(tracer, z[k], t[k], step, indicator)
            if point is None:
                continue
            q, lam = tracer.physical(point)
            spectrum = tracer.spectra(point[None, :])[0]
            if kind != "hopf":
                found.append(Bifurcation(kind, lam, branch, q, spectrum))  # type: ignore[arg-type]
                continue
            if crossing_pair(spectrum) is None:
                continue  # real eigenvalues met or crossed there: no Hopf point
            lyapunov, frequency = tracer.lyapunov(q, lam)
            found.append(Bifurcation("hopf", lam, branch, q, spectrum, frequency, lyapunov))
    return found


def _distinct(tracer: _Tracer, found: list[Bifurcation]) -> list[Bifurcation]:
    """One of each bifurcation found on several branches (the same kind, λ to 1e-6 of its
    size and the same state to 1e-6, scaled), sorted by λ."""
    kept: list[Bifurcation] = []
    for b in sorted(found, key=lambda b: b.parameter):
        same = [
            o
            for o in kept
            if o.type == b.type
            and abs(o.parameter - b.parameter) <= 1e-6 * max(abs(b.parameter), 1e-300)
            and _nearest(
                [canonical_states(o.state[None, :], tracer.case.layout.planes)[0]],
                canonical_states(b.state[None, :], tracer.case.layout.planes)[0],
                tracer,
            )
            <= 1e-6
        ]
        if not same:
            kept.append(b)
    return kept


def _crossings(tracer: _Tracer, z: np.ndarray, lam: float) -> list[np.ndarray]:
    """States (canonical) where the traced points z cross λ = lam, refined by Newton."""
    fixed = np.zeros(tracer.size + 1)
    fixed[-1] = 1.0
    target = lam / tracer.lam_scale
    side = z[:, -1] - target
    out = []
    for k in np.nonzero(side[:-1] * side[1:] <= 0)[0]:
        share = 0.0 if side[k] == side[k + 1] else side[k] / (side[k] - side[k + 1])
        guess = z[k] + share * (z[k + 1] - z[k])
        guess[-1] = target
        point = tracer.correct(guess, fixed)
        if point is not None:
            state = tracer.physical(point)[0][None, :]
            out.append(canonical_states(state, tracer.case.layout.planes)[0])
    return out


def _nearest(known: list[np.ndarray], point: np.ndarray, tracer: _Tracer) -> float:
    return float(scaled_distances(np.array(known), point, tracer.scales).min())


def continuation(
    case: Case,
    parameter: str,
    start: float,
    stop: float,
    *,
    options: ContinuationOptions | None = None,
) -> BranchSet:
    """Follow every branch of equilibria of ``case`` as ``parameter`` goes from start to stop.

    Parameters
    ----------
    case
        The base case; ``parameter`` (``"section.key"``, e.g. ``"operation.speed"``) is varied.
    start, stop
        The range, SI: two different finite values, each giving a valid case (and so
        every value between: :meth:`Case.check_ranges`).
    options
        :class:`ContinuationOptions`.

    Raises
    ------
    ValueError
        For a key that is not a continuous parameter of this case's model
        (:meth:`Case.resolve`), or a range as above (:class:`CaseError` where an end gives
        an invalid case, naming it).

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> found = continuation(case, "operation.speed", 2 * case.critical_speed,
    ...                      4 * case.critical_speed)
    >>> found.status.name, len(found.branches) >= 4
    ('successful', True)
    """
    options = options or ContinuationOptions()
    started = time.perf_counter()
    if not (np.isfinite(start) and np.isfinite(stop)) or start == stop:
        raise ValueError(
            f"continuation start = {start!r}, stop = {stop!r}: must be two different finite values"
        )
    case.resolve(parameter, need="continuable")
    case.check_ranges(
        {parameter: (start, stop)}, f"continuation start = {start!r}, stop = {stop!r}"
    )
    if case.layout.periodic or has_contact(case):
        if case.layout.periodic:
            status = RESULTS.time_periodic
            message = f"{status.value}; layout {case.layout.key}: nothing to continue"
        else:  # chain equilibria are not zeros of the free balls' equations
            status = RESULTS.contact_not_continued
            message = (
                f"{status.value}; find_equilibria (equilibria, sweep, response_curve) finds "
                "every contact equilibrium at each parameter value"
            )
        span = (float(start), float(stop))
        return BranchSet(case, parameter, *span, (), (), status, message, 0.0, options)
    tracer = _Tracer(case, parameter, start, stop, options)
    branches: list[Branch] = []
    traced: list[np.ndarray] = []
    bifurcations: list[Bifurcation] = []
    for lam in np.linspace(tracer.lo, tracer.hi, options.seeds):
        seeds = find_equilibria(case.with_overrides({parameter: float(lam)}))
        # where the branches traced so far cross this λ; extended as branches are added
        known = [c for z in traced for c in _crossings(tracer, z, float(lam))]
        for seed in seeds.equilibria:
            if seed.degenerate:
                continue  # continua and capacity limits have no unique tangent
            if known and _nearest(known, seed.coordinates, tracer) < 1e-6:
                continue
            z0 = tracer.scaled(seed.coordinates, float(lam))
            back, back_end = tracer.trace(z0, -1.0)
            ahead, ahead_end = tracer.trace(z0, +1.0)
            z = np.concatenate([back.z[::-1], ahead.z[1:]])
            t = np.concatenate([-back.tangents[::-1], ahead.tangents[1:]])
            # the back half was traced with the opposite tangent: its determinants flip sign
            det = np.concatenate([-back.determinants[::-1], ahead.determinants[1:]])
            # steps[k]: arclength from point k to k + 1 (trace stores the step *into* a point)
            steps = np.concatenate([back.steps[1:][::-1], ahead.steps[1:], [0.0]])
            traced.append(z)
            known += _crossings(tracer, z, float(lam))
            spectra = tracer.spectra(z)
            labels = [classify(s) for s in spectra]
            index = len(branches)
            states = z[:, : tracer.size] * tracer.problem.variable_scale
            branches.append(
                Branch(
                    parameter=z[:, -1] * tracer.lam_scale,
                    states=states,
                    stability=tuple(s.label for s in labels),
                    max_real=np.array([s.max_real for s in labels]),
                    n_unstable=np.array([s.n_unstable for s in labels]),
                    end_reasons=(back_end, ahead_end),
                )
            )
            bifurcations += _bifurcations(tracer, z, t, det, steps, spectra, index)
    failed = sum(r == BranchEnd.STEP_UNDERFLOW.message for b in branches for r in b.end_reasons)
    limited = sum(r == BranchEnd.POINT_LIMIT.message for b in branches for r in b.end_reasons)
    status = RESULTS.successful if branches else RESULTS.no_equilibrium
    message = (
        f"{len(branches)} branches, {sum(len(b) for b in branches)} points, "
        f"{len(bifurcations)} bifurcations over {parameter} ∈ [{tracer.lo:.6g}, "
        f"{tracer.hi:.6g}]"
    )
    if limited:
        status = RESULTS.incomplete
        message += (
            f"; {limited} branch ends stopped at the point limit "
            f"({options.point_limit} per direction): parts of the range and their "
            "bifurcations are missing; aim at fewer --points or narrow the range"
        )
    if failed:
        message += f"; {failed} branch ends stopped by step underflow (a singular point)"
    return BranchSet(
        case,
        parameter,
        float(start),
        float(stop),
        tuple(branches),
        tuple(_distinct(tracer, bifurcations)),
        status,
        message,
        time.perf_counter() - started,
        options,
    )

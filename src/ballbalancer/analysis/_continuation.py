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
point where the largest real part of the complex eigenvalue pairs does — each located by
bisection on the arclength to ``locate_tolerance`` (relative) in λ.
"""

from __future__ import annotations

import time

import numpy as np

from .._case import _SYMBOLS, Case
from .._names import PARAMETER_NAMES
from .._status import RESULTS
from ..compiled import compile_model
from ._branches import Bifurcation, Branch, BranchSet, ContinuationOptions
from ._equilibria import _canonical, _distances, find_equilibria
from ._scales import scales_of
from ._stability import classify

__all__ = ["continuation", "parameter_index"]

_END_REASONS = ("left the range", "step underflow", "left the domain", "closed loop",
                "point limit")  # fmt: skip


def parameter_index(key: str) -> int:
    """Index in the parameter vector of a case key such as ``"operation.speed"``."""
    for symbol, (section, name) in _SYMBOLS.items():
        if f"{section}.{name}" == key:
            return PARAMETER_NAMES.index(symbol)
    allowed = ", ".join(sorted(f"{s}.{k}" for s, k in _SYMBOLS.values()))
    raise ValueError(f"parameter {key!r}: not a continuous case parameter; one of {allowed}")


class _Tracer:
    """The compiled kernels and scales of one continuation problem."""

    def __init__(self, case: Case, key: str, start: float, stop: float,
                 options: ContinuationOptions) -> None:  # fmt: skip
        self.case = case
        self.options = options
        self.model = compile_model(case.n_balls, case.support.torsional_damping_frame)
        self.index = parameter_index(key)
        self.params = case.parameter_vector()
        self.lo, self.hi = min(start, stop), max(start, stop)
        self.lam_scale = max(abs(start), abs(stop))
        scales = scales_of(case)
        self.var_scale = scales.variable
        if key == "operation.speed":  # the equations scale with ω²
            self.res_scale = scales.residual * (self.lam_scale / case.operation.speed) ** 2
        else:
            self.res_scale = scales.residual
        self.size = 5 + case.n_balls
        self.bounds = np.array(
            [1e3 * scales.length] * 3 + [np.pi / 2] * 2 + [np.inf] * case.n_balls
        )
        self.ds0 = (self.hi - self.lo) / self.lam_scale / options.points
        self.scales = scales

    def scaled(self, q: np.ndarray, lam: float) -> np.ndarray:
        return np.concatenate([q / self.var_scale, [lam / self.lam_scale]])

    def physical(self, z: np.ndarray) -> tuple[np.ndarray, float]:
        return z[: self.size] * self.var_scale, float(z[self.size] * self.lam_scale)

    def trace(
        self, z0: np.ndarray, sign: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        reference = np.zeros(self.size + 1)
        reference[self.size] = sign
        t0 = np.empty(self.size + 1)
        self.model.module.tangent(z0, reference, self.params, self.index, self.var_scale,
                                  self.lam_scale, self.res_scale, t0)  # fmt: skip
        count = self.options.max_points
        out_z = np.empty((count, self.size + 1))
        out_t = np.empty_like(out_z)
        out_det = np.empty(count)
        out_ds = np.empty(count)
        n, status = self.model.module.trace_branch(
            z0, t0, self.params, self.index, self.var_scale, self.lam_scale, self.res_scale,
            self.lo, self.hi, self.ds0, 1e-9 * self.ds0, 4 * self.ds0, self.options.tolerance,
            self.bounds, out_z, out_t, out_det, out_ds,
        )  # fmt: skip
        return out_z[:n], out_t[:n], out_det[:n], out_ds[:n], int(status)

    def correct(self, z_pred: np.ndarray, direction: np.ndarray) -> np.ndarray | None:
        z = z_pred.copy()
        ok, _ = self.model.module.corrector(z, z_pred, direction, self.params, self.index,
                                            self.var_scale, self.lam_scale, self.res_scale,
                                            self.options.tolerance, 12)  # fmt: skip
        return z if ok else None

    def spectra(self, points: np.ndarray) -> np.ndarray:
        matrices = np.empty((len(points), 2 * self.size, 2 * self.size))
        self.model.module.branch_state_matrices(points, self.params, self.index, self.var_scale,
                                                self.lam_scale, matrices)  # fmt: skip
        return np.linalg.eigvals(matrices)

    def tangent_det(self, z: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, float]:
        out = np.empty(self.size + 1)
        det = self.model.module.tangent(z, reference, self.params, self.index, self.var_scale,
                                        self.lam_scale, self.res_scale, out)  # fmt: skip
        return out, det


def _hopf_indicator(spectrum: np.ndarray) -> float:
    """Largest real part among complex-pair eigenvalues (−inf if none)."""
    scale = max(np.abs(spectrum).max(initial=0.0), 1e-300)
    pairs = spectrum[np.abs(spectrum.imag) > 1e-7 * scale]
    return float(pairs.real.max()) if pairs.size else -np.inf


def _locate(
    tracer: _Tracer, z: np.ndarray, t: np.ndarray, ds: float, indicator
) -> np.ndarray | None:  # noqa: ANN001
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
    hopf = np.array([_hopf_indicator(s) for s in spectra])
    for k in range(len(z) - 1):
        step = steps[k]
        tests = []
        if np.sign(t[k, -1]) != np.sign(t[k + 1, -1]) and t[k, -1] != 0:
            tests.append(("fold", lambda x, ref=t[k]: tracer.tangent_det(x, ref)[0][-1]))
        elif det[k] * det[k + 1] < 0:
            tests.append(("branch_point", lambda x, ref=t[k]: tracer.tangent_det(x, ref)[1]))
        if np.isfinite(hopf[k]) and np.isfinite(hopf[k + 1]) and hopf[k] * hopf[k + 1] < 0:
            tests.append(("hopf", lambda x: _hopf_indicator(tracer.spectra(x[None, :])[0])))
        for kind, indicator in tests:
            point = _locate(tracer, z[k], t[k], step, indicator)
            if point is None:
                continue
            q, lam = tracer.physical(point)
            found.append(Bifurcation(kind, lam, branch, q, tracer.spectra(point[None, :])[0]))  # type: ignore[arg-type]
    return found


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
            out.append(_canonical(tracer.physical(point)[0][None, :])[0])
    return out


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
        The range, SI.
    options
        :class:`ContinuationOptions`.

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
        raise ValueError(f"range [{start!r}, {stop!r}]: must be two different finite values")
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
            if known and _distances(np.array(known), seed.coordinates, tracer.scales).min() < 1e-6:
                continue
            z0 = tracer.scaled(seed.coordinates, float(lam))
            back = tracer.trace(z0, -1.0)
            ahead = tracer.trace(z0, +1.0)
            z = np.concatenate([back[0][::-1], ahead[0][1:]])
            t = np.concatenate([-back[1][::-1], ahead[1][1:]])
            # the back half was traced with the opposite tangent: its determinants flip sign
            det = np.concatenate([-back[2][::-1], ahead[2][1:]])
            # steps[k]: arclength from point k to k + 1 (trace stores the step *into* a point)
            steps = np.concatenate([back[3][1:][::-1], ahead[3][1:], [0.0]])
            traced.append(z)
            known += _crossings(tracer, z, float(lam))
            spectra = tracer.spectra(z)
            labels = [classify(s) for s in spectra]
            index = len(branches)
            states = z[:, : tracer.size] * tracer.var_scale
            branches.append(Branch(
                parameter=z[:, -1] * tracer.lam_scale, states=states,
                stability=tuple(s.label for s in labels),
                max_real=np.array([s.max_real for s in labels]),
                n_unstable=np.array([s.n_unstable for s in labels]),
                end_reasons=(_END_REASONS[back[4]], _END_REASONS[ahead[4]]),
            ))  # fmt: skip
            bifurcations += _bifurcations(tracer, z, t, det, steps, spectra, index)
    failed = sum(r == "step underflow" for b in branches for r in b.end_reasons)
    status = RESULTS.successful if branches else RESULTS.no_equilibrium
    message = (f"{len(branches)} branches, {sum(len(b) for b in branches)} points, "
               f"{len(bifurcations)} bifurcations over {parameter} ∈ [{tracer.lo:.6g}, "
               f"{tracer.hi:.6g}]")  # fmt: skip
    if failed:
        message += f"; {failed} branch ends stopped by step underflow (a singular point)"
    return BranchSet(case, parameter, float(start), float(stop), tuple(branches),
                     tuple(sorted(bifurcations, key=lambda b: b.parameter)), status, message,
                     time.perf_counter() - started, options)  # fmt: skip

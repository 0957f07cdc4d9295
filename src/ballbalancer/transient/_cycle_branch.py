r"""Cycle branches born at a Hopf point, by collocation: :func:`hopf_cycle_branch`.

At a Hopf point (μ_H, y_H) of the rotating-frame equations ẏ = F(y, μ), with A v = iω v,
the cycles born there are, to first order, y(t) ≈ y_H + ε Re(v e^{iωt}) (Kuznetsov,
*Elements of Applied Bifurcation Theory*, 3rd ed. 2004, §3.4–3.5).  Each cycle of the branch
is the periodic boundary-value problem in the scaled state z = y / s over τ = t / T ∈ [0, 1]:

    z′ = T F(z, μ) / s,    z(1) = z(0),
    ⟨b, z(0) − z_H⟩ = 0  (phase),    ⟨a, z(0) − z_H⟩ = ε  (amplitude),

with v = a + i b scaled and turned so that a ⊥ b, |a| = 1; the period T and the parameter μ
are unknowns.  SciPy's ``solve_bvp`` solves it (collocation with Lobatto IIIA, 4th order,
and a mesh refined on the residual: Kierzenka & Shampine, ACM TOMS 27 (2001) 299–316), with
the exact compiled Jacobian ∂F/∂y and ∂F/∂μ by central differences.  The branch is continued
in the amplitude ε from the Hopf point (μ follows, so a fold of cycles, where μ turns, is
passed and reported); each cycle's Floquet multipliers are the eigenvalues of its monodromy
matrix, the product over the collocation mesh (each interval halved) of fourth-order Magnus
steps
exp(T h/2 (A₁ + A₂) + √3 T² h²/12 [A₂, A₁]) at the Gauss points (Iserles & Nørsett, Phil.
Trans. R. Soc. A 357 (1999) 983), which is stable for the fast decaying rotor modes.

Near a supercritical Hopf point (l₁ < 0) the amplitude grows like √|μ − μ_H| on the side
where the equilibrium is unstable, the cycles are stable, and the period tends to 2π/ω.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..analysis import Bifurcation, scales_of
from ..case import Case
from ..compiled import CompiledModel, compile_model

__all__ = ["CycleBranch", "hopf_cycle_branch"]

#: solve_bvp's residual tolerance and node limit for each cycle.
_TOLERANCE = 1e-9
_MAX_NODES = 20_000
_DIFFERENCE = 1e-6  # ∂F/∂μ: central difference step, relative to |μ| (or 1)
#: Magnus steps per mesh interval: the trivial multiplier comes out 1 to ~1e-9 (one step
#: a mesh interval: ~1e-8)
_MAGNUS_SPLIT = 2


@dataclass(frozen=True, eq=False)
class CycleBranch(ReadOnlyArrays):
    """The cycles of one branch from a Hopf point, in order of amplitude.

    ``parameter`` the registry key; per cycle: ``values`` μ, ``amplitudes`` ε (scaled),
    ``periods`` T (s), ``max_whirl`` (m), ``states`` y(0) (rows), ``multipliers`` (rows,
    largest modulus first), ``stability`` labels; ``folds`` the μ where the branch turns,
    ``crossings`` (μ, kind) where a multiplier leaves or enters the unit circle
    (``period-doubling`` at −1, ``neimark-sacker`` for a complex pair, ``fold`` at +1);
    ``hopf`` the Hopf point; ``status`` and ``message``."""

    case: Case
    parameter: str
    hopf: Bifurcation
    values: np.ndarray
    amplitudes: np.ndarray
    periods: np.ndarray
    max_whirl: np.ndarray
    states: np.ndarray
    multipliers: np.ndarray
    stability: tuple[str, ...]
    folds: tuple[float, ...]
    crossings: tuple[tuple[float, str], ...]
    status: RESULTS
    message: str

    def __len__(self) -> int:
        return len(self.values)

    def to_dict(self) -> dict[str, Any]:
        return {
            "parameter": self.parameter,
            "hopf": self.hopf.to_dict(),
            "cycles": [
                {
                    "param": float(self.values[k]),
                    "amplitude": float(self.amplitudes[k]),
                    "period": float(self.periods[k]),
                    "max_whirl": float(self.max_whirl[k]),
                    "stability": self.stability[k],
                    "floquet_multipliers": [[float(m.real), float(m.imag)] for m in row],
                }
                for k, row in enumerate(self.multipliers)
            ],
            "folds": list(self.folds),
            "crossings": [{"param": p, "type": kind} for p, kind in self.crossings],
            "status": self.status.name,
            "message": self.message,
        }


class _Problem:
    """The scaled periodic boundary-value problem of one branch."""

    def __init__(self, case: Case, key: str, hopf: Bifurcation) -> None:
        self.model: CompiledModel = compile_model(case.layout)
        self.params = case.parameter_vector()
        self.index = case.resolve(key, need="continuable").index
        self.params[self.index] = hopf.parameter
        size = case.layout.size
        scales = scales_of(case.with_overrides({key: hopf.parameter}))
        omega = max(case.with_overrides({key: hopf.parameter}).operation.speed, 1.0)
        self.scale = np.concatenate([scales.variable, scales.variable * omega])
        self.centre = np.concatenate([hopf.state, np.zeros(size)]) / self.scale
        matrix = self.model.equilibrium_state_matrix(hopf.state, self.params)
        values, vectors = np.linalg.eig(matrix)
        k = int(np.argmin(np.abs(values - 1j * hopf.frequency)))
        self.frequency = float(abs(values[k].imag))
        vector = vectors[:, k] if values[k].imag > 0 else np.conj(vectors[:, k])
        vector = vector / self.scale
        # turn v so that its real and imaginary parts are orthogonal, then |Re v| = 1
        turn = 0.5 * math.atan2(
            -2 * vector.real @ vector.imag, vector.real @ vector.real - vector.imag @ vector.imag
        )
        vector = vector * np.exp(1j * turn)
        self.vector = vector / np.linalg.norm(vector.real)
        self.amplitude = 0.0

    def _local(self, mu: float) -> np.ndarray:
        p = self.params.copy()
        p[self.index] = mu
        return p

    def fun(self, tau: np.ndarray, z: np.ndarray, unknowns: np.ndarray) -> np.ndarray:
        period, mu = unknowns
        p = self._local(mu)
        out = np.empty_like(z)
        for j in range(z.shape[1]):
            out[:, j] = self.model.rhs(z[:, j] * self.scale, p) / self.scale
        return period * out

    def jacobians(
        self, tau: np.ndarray, z: np.ndarray, unknowns: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        period, mu = unknowns
        p = self._local(mu)
        step = _DIFFERENCE * max(abs(mu), 1.0)
        up, down = self._local(mu + step), self._local(mu - step)
        n, m = z.shape
        dfdz = np.empty((n, n, m))
        dfdp = np.empty((n, 2, m))
        for j in range(m):
            y = z[:, j] * self.scale
            dfdz[:, :, j] = period * self.model.state_matrix(y, p) * self.scale[None, :]
            dfdz[:, :, j] /= self.scale[:, None]
            dfdp[:, 0, j] = self.model.rhs(y, p) / self.scale
            change = self.model.rhs(y, up) - self.model.rhs(y, down)
            dfdp[:, 1, j] = period * change / (2 * step) / self.scale
        return dfdz, dfdp

    def bc(self, start: np.ndarray, end: np.ndarray, unknowns: np.ndarray) -> np.ndarray:
        offset = start - self.centre
        return np.concatenate(
            [end - start, [self.vector.imag @ offset, self.vector.real @ offset - self.amplitude]]
        )

    def guess(self, amplitude: float, nodes: int = 41) -> tuple[np.ndarray, np.ndarray]:
        tau = np.linspace(0.0, 1.0, nodes)
        wave = np.real(self.vector[:, None] * np.exp(2j * math.pi * tau)[None, :])
        return tau, self.centre[:, None] + amplitude * wave

    def monodromy(self, sol: Any) -> np.ndarray:
        """The monodromy matrix (unscaled state) by 4th-order Magnus steps on the mesh."""
        period, mu = sol.p
        p = self._local(mu)
        n = len(self.scale)
        total = np.eye(n)
        from scipy.linalg import expm

        nodes = np.linspace(sol.x[:-1], sol.x[1:], _MAGNUS_SPLIT + 1).T[:, :-1].ravel()
        nodes = np.append(nodes, sol.x[-1])
        offset = 0.5 / math.sqrt(3.0)
        for left, right in zip(nodes[:-1], nodes[1:], strict=True):
            h = right - left
            middle = 0.5 * (left + right)
            first = self._matrix(sol, middle - offset * h, p) * period
            second = self._matrix(sol, middle + offset * h, p) * period
            exponent = 0.5 * h * (first + second)
            exponent += math.sqrt(3.0) / 12.0 * h * h * (second @ first - first @ second)
            total = expm(exponent) @ total
        return total

    def _matrix(self, sol: Any, tau: float, p: np.ndarray) -> np.ndarray:
        return self.model.state_matrix(sol.sol(tau) * self.scale, p)


def _label(multipliers: np.ndarray) -> str:
    others = np.delete(multipliers, np.argmin(np.abs(multipliers - 1.0)))
    if np.all(np.abs(others) < 1 - 1e-6):
        return "stable"
    return "unstable" if np.any(np.abs(others) > 1 + 1e-6) else "marginal"


def _crossing(before: np.ndarray, after: np.ndarray) -> str | None:
    """How the multipliers outside the unit circle changed between two cycles: the kind of
    the multiplier that crossed (its value nearest the circle), or None."""

    def outside(m: np.ndarray) -> np.ndarray:
        others = np.delete(m, np.argmin(np.abs(m - 1.0)))
        return others[np.abs(others) > 1.0]

    if len(outside(before)) == len(outside(after)):
        return None
    others = np.delete(after, np.argmin(np.abs(after - 1.0)))
    nearest = others[np.argmin(np.abs(np.abs(others) - 1.0))]
    if abs(nearest.imag) > 1e-6 * max(abs(nearest), 1e-300):
        return "neimark-sacker"
    return "period-doubling" if nearest.real < 0 else "fold"


def hopf_cycle_branch(
    case: Case,
    parameter: str,
    hopf: Bifurcation,
    *,
    points: int = 30,
    first: float = 1e-3,
    growth: float = 1.25,
    largest: float = 1.0,
) -> CycleBranch:
    """The branch of cycles born at ``hopf`` (a Hopf point of the continuation in
    ``parameter``), continued in the scaled amplitude ε from ``first`` by the factor
    ``growth`` per cycle, up to ``points`` cycles or ε = ``largest`` (see the module
    docstring).  The status is ``partial`` where the collocation fails before."""
    from scipy.integrate import solve_bvp

    problem = _Problem(case, parameter, hopf)
    mesh, guess = problem.guess(first)
    unknowns = np.array([2 * math.pi / problem.frequency, hopf.parameter])
    rows: list[tuple[float, float, float, float, np.ndarray, np.ndarray]] = []
    amplitude, status, message = first, RESULTS.successful, ""
    size = case.layout.size
    while len(rows) < points and amplitude <= largest:
        problem.amplitude = amplitude
        sol = solve_bvp(
            problem.fun,
            problem.bc,
            mesh,
            guess,
            p=unknowns,
            fun_jac=problem.jacobians,
            tol=_TOLERANCE,
            max_nodes=_MAX_NODES,
        )
        if not sol.success:
            status = RESULTS.partial
            message = f"collocation failed at amplitude {amplitude:.3g}: {sol.message}"
            break
        monodromy = problem.monodromy(sol)
        multipliers = np.linalg.eigvals(monodromy)
        multipliers = multipliers[np.argsort(-np.abs(multipliers))]
        dense = sol.sol(np.linspace(0.0, 1.0, 401)) * problem.scale[:, None]
        whirl = float(np.hypot(dense[0], dense[1]).max())
        period, mu = (float(v) for v in sol.p)
        rows.append((mu, amplitude, period, whirl, sol.y[:, 0] * problem.scale, multipliers))
        mesh, guess, unknowns = sol.x, sol.y, sol.p
        amplitude *= growth
    if not rows:
        none, empty = np.empty(0), np.empty((0, 2 * size))
        reason = message or "no cycle converged"
        return CycleBranch(
            case,
            parameter,
            hopf,
            none,
            none,
            none,
            none,
            empty,
            empty.astype(complex),
            (),
            (),
            (),
            RESULTS.search_failed,
            reason,
        )
    values = np.array([r[0] for r in rows])
    turns = np.flatnonzero(np.diff(np.sign(np.diff(values))) != 0) + 1
    folds = tuple(float(values[k]) for k in turns)
    multipliers = np.array([r[5] for r in rows])
    crossings = []
    for k in range(1, len(rows)):
        kind = _crossing(multipliers[k - 1], multipliers[k])
        if kind is not None:
            crossings.append((float(0.5 * (values[k - 1] + values[k])), kind))
    summary = f"{len(rows)} cycles from the Hopf point at {hopf.parameter:.6g}"
    return CycleBranch(
        case,
        parameter,
        hopf,
        values,
        np.array([r[1] for r in rows]),
        np.array([r[2] for r in rows]),
        np.array([r[3] for r in rows]),
        np.array([r[4] for r in rows]),
        multipliers,
        tuple(_label(m) for m in multipliers),
        folds,
        tuple(crossings),
        status,
        summary + (f"; {message}" if message else ""),
    )

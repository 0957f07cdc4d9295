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
matrix Φ(T), integrated with the variational equations along the compiled DOP853 flow from
the cycle's start (:class:`~._orbit.OrbitFlow`, rtol 1e-10): the collocation's cubic
interpolant alone leaves the trivial multiplier off by its tolerance.  The flow is an
integrator independent of the collocation, so that it closes the cycle is a check of it.

Near a supercritical Hopf point (l₁ < 0) the amplitude grows like √|μ − μ_H| on the side
where the equilibrium is unstable, the cycles are stable, and the period tends to 2π/ω.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..analysis import Bifurcation, scales_of
from ..case import Case
from ..compiled import CompiledModel, compile_model
from ._orbit import OrbitFlow, floquet_label

__all__ = [
    "CycleBranch",
    "CycleProblem",
    "CycleRow",
    "assemble_branch",
    "hopf_cycle_branch",
    "parameter_scale",
]

#: solve_bvp's residual tolerance and node limit for each cycle.
_TOLERANCE = 1e-9
_MAX_NODES = 20_000
_DIFFERENCE = 1e-6  # ∂F/∂μ: central difference step, relative to |μ| (or 1)


class CycleRow(NamedTuple):
    """One computed cycle of a branch."""

    parameter: float
    amplitude: float
    period: float
    max_whirl: float
    state: np.ndarray
    multipliers: np.ndarray


def parameter_scale(value: float) -> float:
    """μ̂, the scale of a continued parameter in the branches' scaled unknowns μ/μ̂: its
    starting value's size |μ₀| (1 at μ₀ = 0), so that an arclength step Δs moves μ by
    about Δs |μ₀| whatever its units (with μ̂ = 1 a ball damping of 0.01 N m s/rad moved by
    its own size in one step of 1e-2, and the first step left its family)."""
    return abs(value) if value != 0 else 1.0


@dataclass(frozen=True, eq=False)
class CycleBranch(ReadOnlyArrays):
    """The cycles of one branch from a Hopf point, in order of amplitude.

    ``parameter`` the registry key; per cycle: ``values`` μ, ``amplitudes`` ε (scaled),
    ``periods`` T (s), ``max_whirl`` (m), ``states`` y(0) (rows), ``multipliers`` (rows,
    largest modulus first), ``stability`` labels; ``folds`` the μ where the branch turns,
    ``crossings`` (μ, kind) where a multiplier leaves or enters the unit circle
    (``period-doubling`` at −1, ``neimark-sacker`` for a complex pair, ``fold`` at +1
    where μ turns, ``branch-point`` at +1 where it goes on: a pitchfork of cycles, as where
    identical balls stop moving alike);
    ``hopf`` the Hopf point; ``status`` and ``message``."""

    case: Case
    parameter: str
    hopf: Bifurcation | None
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

    def rows(self) -> list[CycleRow]:
        """The branch's cycles, one :class:`CycleRow` each (to join branches with
        :func:`assemble_branch`)."""
        return [
            CycleRow(
                float(self.values[k]),
                float(self.amplitudes[k]),
                float(self.periods[k]),
                float(self.max_whirl[k]),
                np.array(self.states[k]),
                np.array(self.multipliers[k]),
            )
            for k in range(len(self))
        ]

    def _repr_html_(self) -> str:
        """The cycles of the branch as a table (Jupyter)."""
        from .._html import html_table

        rows = []
        for k in range(len(self)):
            others = np.delete(self.multipliers[k], np.argmin(np.abs(self.multipliers[k] - 1)))
            rows.append(
                (
                    f"{self.values[k]:.10g}",
                    f"{self.periods[k]:.8g}",
                    f"{self.max_whirl[k] * 1e6:.4g}",
                    self.stability[k],
                    f"{np.abs(others).max(initial=0.0):.6g}",
                )
            )
        notes = [f"fold of cycles at {self.parameter} = {v:.8g}" for v in self.folds]
        notes += [f"{kind} at {self.parameter} = {v:.8g}" for v, kind in self.crossings]
        notes.append(f"{self.status.name}: {self.message}")
        header = (self.parameter, "period [s]", "max whirl [µm]", "stability", "largest |μ|")
        return html_table(f"{len(self)} cycles", header, rows, notes)

    def to_dict(self) -> dict[str, Any]:
        return {
            "parameter": self.parameter,
            "hopf": None if self.hopf is None else self.hopf.to_dict(),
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


class CycleProblem:
    """The scaled periodic boundary-value problem of one cycle branch in ``key``: z′ =
    T F(z, μ)/s with z(1) − z(0) = ``winding`` (2π k/s on the ball angles: balls that
    circulate relative to the rotor), closed by ``condition`` (za, (T, μ)) → 2 values
    (a phase condition and the branch's own: an amplitude, or an arclength)."""

    def __init__(
        self,
        case: Case,
        key: str,
        mu: float,
        turns: np.ndarray | None = None,
        tolerance: float = _TOLERANCE,
    ) -> None:
        self.case, self.key, self.tolerance = case, key, tolerance
        self.model: CompiledModel = compile_model(case.layout)
        self.params = case.parameter_vector()
        self.index = case.resolve(key, need="continuable").index
        self.params[self.index] = mu
        size = case.layout.size
        at = case.with_overrides({key: mu})
        scales = scales_of(at)
        omega = max(at.operation.speed, 1.0)
        self.scale = np.concatenate([scales.variable, scales.variable * omega])
        self.winding = np.zeros(2 * size)
        if turns is not None:
            self.winding[5:size] = 2 * math.pi * np.asarray(turns) / self.scale[5:size]
        self.condition: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None

    def solve(self, mesh: np.ndarray, guess: np.ndarray, unknowns: np.ndarray) -> Any:
        """``solve_bvp`` of this problem from ``guess`` on ``mesh`` with (T, μ) =
        ``unknowns``."""
        from scipy.integrate import solve_bvp

        return solve_bvp(
            self.fun,
            self.bc,
            mesh,
            guess,
            p=unknowns,
            fun_jac=self.jacobians,
            tol=self.tolerance,
            max_nodes=_MAX_NODES,
        )

    def measure(self, sol: Any, amplitude: float) -> CycleRow:
        """One cycle of the branch: μ, ε, T, largest whirl, y(0) and the multipliers."""
        multipliers = np.linalg.eigvals(self.monodromy(sol))
        multipliers = multipliers[np.argsort(-np.abs(multipliers))]
        dense = sol.sol(np.linspace(0.0, 1.0, 401)) * self.scale[:, None]
        whirl = float(np.hypot(dense[0], dense[1]).max())
        period, mu = (float(v) for v in sol.p)
        return CycleRow(mu, amplitude, period, whirl, sol.y[:, 0] * self.scale, multipliers)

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
        assert self.condition is not None
        return np.concatenate([end - start - self.winding, self.condition(start, unknowns)])

    def monodromy(self, sol: Any) -> np.ndarray:
        """The monodromy matrix Φ(T) of the cycle, integrated with the compiled flow from
        the cycle's start (:class:`~._orbit.OrbitFlow`): more accurate than the
        collocation's interpolant (module docstring)."""
        period, mu = (float(v) for v in sol.p)
        flow = OrbitFlow(self.case.with_overrides({self.key: mu}))
        return flow.variational(sol.y[:, 0] * self.scale, period)[1]


def _crossing(before: np.ndarray, after: np.ndarray, autonomous: bool = True) -> str | None:
    """How the multipliers outside the unit circle changed between two cycles: the kind of
    the crossing, or None; an autonomous orbit's trivial multiplier (the one nearest 1) is
    left out.  The crossing multiplier is, on the side with more outside, the outside one
    nearest the circle and, on the other, the inside one nearest it: a complex pair on
    both sides is a Neimark–Sacker crossing; where either is real, it crossed at ±1 (a
    real multiplier through −1 that then meets another inside, within one step, still
    makes a complex pair on the inside: a period doubling)."""

    def nontrivial(m: np.ndarray) -> np.ndarray:
        return np.delete(m, np.argmin(np.abs(m - 1.0))) if autonomous else m

    def nearest(m: np.ndarray, out: bool) -> complex:
        others = nontrivial(m)
        side = others[(np.abs(others) > 1.0) == out]
        return complex(side[np.argmin(np.abs(np.abs(side) - 1.0))])

    def real(m: complex) -> bool:
        return abs(m.imag) <= 1e-6 * max(abs(m), 1e-300)

    count = [int(np.sum(np.abs(nontrivial(m)) > 1.0)) for m in (before, after)]
    if count[0] == count[1]:
        return None
    wider, narrower = (before, after) if count[0] > count[1] else (after, before)
    out, inside = nearest(wider, True), nearest(narrower, False)
    if not real(out) and not real(inside):
        return "neimark-sacker"
    crossed = out if real(out) else inside
    return "period-doubling" if crossed.real < 0 else "fold"


class _HopfStart:
    """The critical eigenvector of a Hopf point, scaled: z ≈ z_H + ε Re(v e^{2πiτ})."""

    def __init__(self, problem: CycleProblem, hopf: Bifurcation) -> None:
        size = len(problem.scale) // 2
        self.centre = np.concatenate([hopf.state, np.zeros(size)]) / problem.scale
        matrix = problem.model.equilibrium_state_matrix(hopf.state, problem.params)
        values, vectors = np.linalg.eig(matrix)
        k = int(np.argmin(np.abs(values - 1j * hopf.frequency)))
        self.frequency = float(abs(values[k].imag))
        vector = vectors[:, k] if values[k].imag > 0 else np.conj(vectors[:, k])
        vector = vector / problem.scale
        # turn v so that its real and imaginary parts are orthogonal, then |Re v| = 1
        turn = 0.5 * math.atan2(
            -2 * vector.real @ vector.imag, vector.real @ vector.real - vector.imag @ vector.imag
        )
        vector = vector * np.exp(1j * turn)
        self.vector = vector / np.linalg.norm(vector.real)
        self.amplitude = 0.0

    def condition(self, start: np.ndarray, unknowns: np.ndarray) -> np.ndarray:
        offset = start - self.centre
        return np.array([self.vector.imag @ offset, self.vector.real @ offset - self.amplitude])

    def guess(self, amplitude: float, nodes: int = 41) -> tuple[np.ndarray, np.ndarray]:
        tau = np.linspace(0.0, 1.0, nodes)
        wave = np.real(self.vector[:, None] * np.exp(2j * math.pi * tau)[None, :])
        return tau, self.centre[:, None] + amplitude * wave


def assemble_branch(
    case: Case,
    parameter: str,
    hopf: Bifurcation | None,
    rows: list[CycleRow],
    status: RESULTS,
    message: str,
) -> CycleBranch:
    """The :class:`CycleBranch` of ``rows``, with its folds (μ turning) and multiplier
    crossings; ``search_failed`` without rows."""
    size = case.layout.size
    if not rows:
        none, empty = np.empty(0), np.empty((0, 2 * size))
        reason = message or "no cycle converged"
        empty_rows = (none, none, none, none, empty, empty.astype(complex))
        return CycleBranch(
            case, parameter, hopf, *empty_rows, (), (), (), RESULTS.search_failed, reason
        )
    values = np.array([r.parameter for r in rows])
    turns = np.flatnonzero(np.diff(np.sign(np.diff(values))) != 0) + 1
    multipliers = np.array([r.multipliers for r in rows])
    autonomous = not case.layout.periodic
    crossings = []
    for k in range(1, len(rows)):
        kind = _crossing(multipliers[k - 1], multipliers[k], autonomous)
        if kind == "fold" and not any(k - 1 <= t <= k for t in turns):
            kind = "branch-point"  # +1 with μ going on: a pitchfork (the balls' symmetry)
        if kind is not None:
            crossings.append((float(0.5 * (values[k - 1] + values[k])), kind))
    return CycleBranch(
        case,
        parameter,
        hopf,
        values,
        np.array([r.amplitude for r in rows]),
        np.array([r.period for r in rows]),
        np.array([r.max_whirl for r in rows]),
        np.array([r.state for r in rows]),
        multipliers,
        tuple(floquet_label(m, autonomous) for m in multipliers),
        tuple(float(values[k]) for k in turns),
        tuple(crossings),
        status,
        message,
    )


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
    problem = CycleProblem(case, parameter, hopf.parameter)
    start = _HopfStart(problem, hopf)
    problem.condition = start.condition
    mesh, guess = start.guess(first)
    unknowns = np.array([2 * math.pi / start.frequency, hopf.parameter])
    rows: list[CycleRow] = []
    amplitude, status, message = first, RESULTS.successful, ""
    while len(rows) < points and amplitude <= largest:
        start.amplitude = amplitude
        sol = problem.solve(mesh, guess, unknowns)
        if not sol.success:
            status = RESULTS.partial
            message = f"collocation failed at amplitude {amplitude:.3g}: {sol.message}"
            break
        rows.append(problem.measure(sol, amplitude))
        mesh, guess, unknowns = sol.x, sol.y, sol.p
        amplitude *= growth
    summary = f"{len(rows)} cycles from the Hopf point at {hopf.parameter:.6g}"
    return assemble_branch(
        case, parameter, hopf, rows, status, summary + (f"; {message}" if message else "")
    )

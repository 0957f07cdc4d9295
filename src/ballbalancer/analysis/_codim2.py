r"""Two-parameter curves of fold and Hopf points, continued on their defining systems.

A fold (limit point) of equilibria in two registry parameters (μ₁, μ₂) solves, for
(q, μ₁, μ₂, w),

    E(q; μ) = 0,   E_q w = 0,   ⟨c, w⟩ = 1,

and a Hopf point, for (q, μ₁, μ₂, v = v_r + i v_i, β),

    E(q; μ) = 0,   A v_r + β v_i = 0,   A v_i − β v_r = 0,   c̄ᵀv = 1,

with A the state matrix of the first-order equations at the equilibrium and c the critical
vector at the start (the standard minimally augmented forms: Govaerts, *Numerical Methods
for Bifurcations of Dynamical Equilibria*, SIAM 2000, §4; Kuznetsov, *Elements of Applied
Bifurcation Theory*, 3rd ed., §10.2).  Each system has one equation fewer than unknowns: its
solutions form a curve, continued by pseudo-arclength (Keller 1977) in scaled unknowns, as
MatCont and AUTO do.

Codimension-two points are located on the way by their test functions (Kuznetsov §8, §10.2):
- ``generalized_hopf`` (Bautin): the first Lyapunov coefficient l₁ changes sign on a Hopf
  curve;
- ``bogdanov_takens``: on a fold curve, ψᵀ G w changes sign (ψ, w the left and right null
  vectors of E_q, G = ∂f/∂u the rate matrix: the zero eigenvalue of A turns double); a Hopf
  curve ends there as β → 0;
- ``cusp``: on a fold curve, the normal-form coefficient ψᵀ E_qq(w, w) changes sign.
Each is located by Brent's method along the chord between two points of the curve, the
curve's point solved on the hyperplane normal to the chord at each trial.  A fold curve
also reports the fold's normal-form curvature d²μ₁/dσ² (the cusp's test function divided
by ψᵀE_μ₁).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import scipy.optimize

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..case import PARAMETERS, Case
from ..compiled import compile_model
from ._branches import Bifurcation
from ._hopf import first_lyapunov_coefficient
from ._scales import scales_of

__all__ = ["CurveKind", "CurvePoint", "BifurcationCurve", "bifurcation_curve"]

CurveKind = Literal["fold", "hopf"]
_TOLERANCE = 1e-10  # the scaled residual of every point (its rounding floor: ~1e-12)
_NEWTON = 12
_DIFFERENCE = 1e-7  # the scaled step of the difference Jacobian
_LOCATE = 1e-12  # the share of the chord to which codimension-two points are located
_SPEED = PARAMETERS["operation.speed"].index
_BT_FREQUENCY = 1e-3  # a Hopf curve ends at a Bogdanov–Takens point below β₀ this


@dataclass(frozen=True, eq=False)
class CurvePoint(ReadOnlyArrays):
    """A codimension-two point on a curve: its ``type`` (``generalized_hopf``,
    ``bogdanov_takens`` or ``cusp``), the two parameter values and the equilibrium q."""

    type: str
    first: float
    second: float
    state: np.ndarray


@dataclass(frozen=True, eq=False)
class BifurcationCurve(ReadOnlyArrays):
    """A curve of fold or Hopf points (``kind``) in the parameters ``keys`` = (μ₁, μ₂):
    per point the values ``first`` and ``second`` (SI), the equilibrium ``states`` q; for a
    Hopf curve the crossing ``frequency`` β (rad/s) and the first Lyapunov coefficient
    ``lyapunov`` (scaled), for a fold curve the ``curvature`` d²μ₁/dσ² of the
    one-parameter branch there (σ along the unit null vector of E_q in the scaled state;
    zero at a cusp) — NaN where they do not apply; the codimension-two
    ``special`` points; ``status`` and ``message``."""

    case: Case
    kind: CurveKind
    keys: tuple[str, str]
    first: np.ndarray
    second: np.ndarray
    states: np.ndarray
    frequency: np.ndarray
    lyapunov: np.ndarray
    curvature: np.ndarray
    special: tuple[CurvePoint, ...]
    status: RESULTS
    message: str

    def __len__(self) -> int:
        return len(self.first)

    def to_dict(self) -> dict[str, Any]:
        """The curve as JSON-ready values (SI)."""
        return {
            "kind": self.kind,
            "keys": list(self.keys),
            "first": self.first.tolist(),
            "second": self.second.tolist(),
            "frequency": [None if math.isnan(f) else f for f in self.frequency],
            "lyapunov": [None if math.isnan(v) else v for v in self.lyapunov],
            "curvature": [None if math.isnan(v) else v for v in self.curvature],
            "special": [
                {"type": s.type, "first": s.first, "second": s.second} for s in self.special
            ],
            "status": self.status.name,
            "message": self.message,
        }


class _Defining:
    """The scaled defining system of one kind of curve: unknowns x = (q/s, μ₁/μ̂₁, μ₂/μ̂₂,
    critical vector[, β/β₀]), residual G(x) with one row fewer than x."""

    def __init__(self, case: Case, keys: tuple[str, str], kind: CurveKind, start: Bifurcation):
        self.case, self.kind, self.keys = case, kind, keys
        self.model = compile_model(case.layout)
        self.params = case.parameter_vector()
        index = [case.resolve(k, need="continuable").index for k in keys]
        self.index = [i for i in index if i is not None]
        assert len(self.index) == 2  # continuable: the model has both symbols
        self.size = case.layout.size
        self.q_scale = scales_of(case).variable
        self.mu_scale = np.array([max(abs(float(self.params[i])), 1e-12) for i in self.index])
        q0 = np.asarray(start.state, dtype=float)
        p0 = self._params(self.params[self.index].astype(float))
        jac = self.model.jacobian(q0, p0) * self.q_scale[None, :]
        self.row_scale = 1.0 / np.maximum(np.abs(jac).max(axis=1), 1e-300)
        if kind == "hopf":
            values, vectors = np.linalg.eig(self.model.equilibrium_state_matrix(q0, p0))
            k = int(np.argmin(np.abs(values.real) + 1e12 * (values.imag <= 0)))
            self.beta0 = float(values[k].imag)
            vector = vectors[:, k] / np.linalg.norm(vectors[:, k])
            self.critical = np.conj(vector)  # c̄ᵀv = 1 at the start
            self.start_vector = np.concatenate([vector.real, vector.imag, [1.0]])
        else:
            u, _, vt = np.linalg.svd(self.row_scale[:, None] * jac)
            self.critical = vt[-1]  # ⟨c, w⟩ = 1 at the start
            self.left = u[:, -1]  # ⟨b, ψ⟩ = 1 along the curve
            self.start_vector = vt[-1].copy()
        self.x0 = np.concatenate([q0 / self.q_scale, [1.0, 1.0], self.start_vector])

    def _params(self, mu: np.ndarray) -> np.ndarray:
        p = self.params.copy()
        p[self.index] = mu
        return p

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, p, the critical part of x)."""
        s = self.size
        return x[:s] * self.q_scale, self._params(x[s : s + 2] * self.mu_scale), x[s + 2 :]

    def residual(self, x: np.ndarray) -> np.ndarray:
        q, p, rest = self.unpack(x)
        balance = self.model.residual(q, p) * self.row_scale
        if self.kind == "fold":
            jac = self.model.jacobian(q, p) * self.q_scale[None, :] * self.row_scale[:, None]
            return np.concatenate([balance, jac @ rest, [self.critical @ rest - 1.0]])
        width = 2 * self.size
        real, imag, beta = rest[:width], rest[width : 2 * width], rest[-1] * self.beta0
        a = self.model.equilibrium_state_matrix(q, p) / self.beta0
        norm = self.critical @ (real + 1j * imag)
        return np.concatenate(
            [
                balance,
                a @ real + beta / self.beta0 * imag,
                a @ imag - beta / self.beta0 * real,
                [norm.real - 1.0, norm.imag],
            ]
        )

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """∂G/∂x by central differences (the scaled unknowns are of order one)."""
        columns = []
        for j in range(len(x)):
            step = np.zeros(len(x))
            step[j] = _DIFFERENCE
            columns.append((self.residual(x + step) - self.residual(x - step)) / (2 * _DIFFERENCE))
        return np.column_stack(columns)

    def correct(self, x: np.ndarray, row: np.ndarray, target: float) -> np.ndarray | None:
        """Newton on [G(x); row·x − target] from x; None if it does not converge."""
        for _ in range(_NEWTON):
            value = np.concatenate([self.residual(x), [row @ x - target]])
            if not np.all(np.isfinite(value)):
                return None
            if np.abs(value).max() < _TOLERANCE:
                return x
            try:
                x = x - np.linalg.solve(np.vstack([self.jacobian(x), row]), value)
            except np.linalg.LinAlgError:
                return None
        value = np.concatenate([self.residual(x), [row @ x - target]])
        return x if np.abs(value).max() < _TOLERANCE else None

    def at_second(self, x: np.ndarray, second: float) -> np.ndarray | None:
        """The curve's point at μ₂ = ``second`` (SI), from x."""
        row = np.zeros(len(x))
        row[self.size + 1] = 1.0
        return self.correct(x, row, second / self.mu_scale[1])

    def tangent(self, x: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """The unit tangent of the curve at x, on the side of ``previous``."""
        bordered = np.vstack([self.jacobian(x), previous])
        rhs = np.zeros(len(x))
        rhs[-1] = 1.0
        t = np.linalg.solve(bordered, rhs)
        return t / np.linalg.norm(t)

    def frequency(self, x: np.ndarray) -> float:
        return float(x[-1] * self.beta0) if self.kind == "hopf" else math.nan

    def lyapunov(self, x: np.ndarray) -> float:
        """l₁ at a Hopf point (scaled state, as :func:`first_lyapunov_coefficient`)."""
        if self.kind != "hopf":
            return math.nan
        q, p, _ = self.unpack(x)
        y = np.concatenate([q, np.zeros(self.size)])
        omega = max(float(p[_SPEED]), 1.0)
        scale = np.concatenate([self.q_scale, self.q_scale * omega])
        state = self.model.equilibrium_state_matrix(q, p)
        return first_lyapunov_coefficient(lambda z: self.model.rhs(z, p), y, state, scale)[0]

    def fold_tests(
        self,
        x: np.ndarray,
        reference: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[float, float, float, tuple[np.ndarray, np.ndarray]]:
        """On a fold curve: (ψᵀ G n, ψᵀ E_qq(n, n), κ, (ψ, n)), ψ and n the unit left and
        right null vectors of E_q (n in the scaled state q/s), each turned to the side of
        its ``reference`` (the last curve point's), so that they are continuous along the
        curve — a bordered solve can flip a vector's sign through a pole, and the tests'
        signs must not follow it: the Bogdanov–Takens and cusp test functions, and the
        curvature κ = d²μ₁/dσ² = −ψᵀE_qq(n, n)/ψᵀE_μ₁ of the one-parameter branch at the
        fold, σ the coordinate along n (Kuznetsov §3.3: the fold's normal form)."""
        q, p, w = self.unpack(x)
        scaled = self.model.jacobian(q, p) * self.q_scale[None, :] * self.row_scale[:, None]
        bordered = np.block([[scaled.T, self.critical[:, None]], [self.left[None, :], 0.0]])
        rhs = np.zeros(self.size + 1)
        rhs[-1] = 1.0
        psi = np.linalg.solve(bordered, rhs)[:-1] * self.row_scale
        psi, n = psi / np.linalg.norm(psi), w / np.linalg.norm(w)
        if reference is not None:
            psi = psi if psi @ reference[0] >= 0 else -psi
            n = n if n @ reference[1] >= 0 else -n
        right = n * self.q_scale
        rates = np.empty((self.size, self.size))
        self.model.kernel("rate_matrix")(q, p, rates)
        h = 1e-4
        second = (
            self.model.residual(q + h * right, p)
            - 2 * self.model.residual(q, p)
            + self.model.residual(q - h * right, p)
        ) / h**2
        step = 1e-6 * self.mu_scale[0]
        up, down = p.copy(), p.copy()
        up[self.index[0]] += step
        down[self.index[0]] -= step
        along = (self.model.residual(q, up) - self.model.residual(q, down)) / (2 * step)
        curvature = -float(psi @ second) / float(psi @ along)
        return float(psi @ rates @ right), float(psi @ second), curvature, (psi, n)


def bifurcation_curve(
    case: Case,
    keys: tuple[str, str],
    start: Bifurcation,
    *,
    to: float,
    points: int = 200,
    step: float = 1e-2,
    values: Sequence[float] = (),
) -> BifurcationCurve:
    """The curve of fold or Hopf points (``start.type``, a point of :func:`continuation`
    in ``keys[0]``) continued in the two parameters ``keys`` until ``keys[1]`` reaches
    ``to`` (SI; landed on exactly), for up to ``points`` points with scaled arclength steps
    from ``step`` (module docstring).  Each of ``values`` of ``keys[1]`` (SI) that the
    curve passes gets a point solved there exactly, as ``to`` does.  A Hopf curve ends where
    its frequency falls below 1e-3 of its start's or changes sign: a Bogdanov–Takens point,
    placed by linear interpolation of the frequency to zero (the Hopf system is singular
    there; a fold curve through it locates it exactly).

    Raises ValueError for keys that are not two continuous parameters of this case's model,
    or a ``to`` that is not finite or gives an invalid case at the start's ``keys[0]``
    (:meth:`Case.check_ranges`)."""
    kind: CurveKind
    if start.type == "hopf":
        kind = "hopf"
    elif start.type == "fold":
        kind = "fold"
    else:
        raise ValueError(f"start.type {start.type!r}: must be 'fold' or 'hopf'")
    if keys[0] == keys[1]:
        raise ValueError(f"keys {keys!r}: a curve needs two different parameters")
    if not math.isfinite(to):
        raise ValueError(f"bifurcation_curve to = {to!r}: must be a finite value of {keys[1]}")
    for key in keys:
        case.resolve(key, need="continuable")
    case.check_ranges(
        {keys[0]: (float(start.parameter),), keys[1]: (float(to),)},
        f"bifurcation_curve to = {to!r}",
    )
    at = case.with_overrides({keys[0]: float(start.parameter)})
    system = _Defining(at, keys, kind, start)
    first = system.at_second(system.x0, float(system.params[system.index[1]]))
    if first is None:
        message = "the start does not solve the defining system"
        return _curve(system, [], [], [], [], RESULTS.search_failed, message)
    direction = 1.0 if to >= system.mu_scale[1] * first[system.size + 1] else -1.0
    row = np.zeros(len(first))
    row[system.size + 1] = direction
    t = system.tangent(first, row)
    xs, size, status, message = [first], step, RESULTS.successful, ""
    target = to / system.mu_scale[1]
    while len(xs) < points:
        last = xs[-1]
        trial = system.correct(last + size * t, t, t @ last + size)
        if trial is None:
            size *= 0.5
            if size < step * 1e-3:
                status, message = RESULTS.partial, "; a step failed at its smallest"
                break
            continue
        s = system.size + 1
        xs += _landings(system, last, trial, values)
        if (trial[s] - target) * (last[s] - target) <= 0:  # passed ``to``: land on it
            landed = system.at_second(
                last + (target - last[s]) / (trial[s] - last[s]) * (trial - last), to
            )
            xs.append(landed if landed is not None else trial)
            break
        t = system.tangent(trial, t)
        xs.append(trial)
        size = min(1.3 * size, 8 * step)
        if kind == "hopf" and (abs(trial[-1]) < _BT_FREQUENCY or trial[-1] * last[-1] <= 0):
            message = "; the frequency fell to zero there: a Bogdanov–Takens point (approximate)"
            break
    lyapunov = [system.lyapunov(x) for x in xs]
    folds: list[tuple[float, float, float, tuple[np.ndarray, np.ndarray]]] = []
    for x in xs if kind == "fold" else []:
        folds.append(system.fold_tests(x, folds[-1][3] if folds else None))
    curvature = [f[2] for f in folds] if folds else [math.nan] * len(xs)
    special = _special(system, xs, lyapunov, folds)
    return _curve(system, xs, lyapunov, curvature, special, status, message)


def _landings(
    system: _Defining, last: np.ndarray, trial: np.ndarray, values: Sequence[float]
) -> list[np.ndarray]:
    """The curve's points at each of ``values`` (SI) strictly between last and trial, in
    order along the curve."""
    s, scale = system.size + 1, system.mu_scale[1]
    inside = [v / scale for v in values if (v / scale - last[s]) * (v / scale - trial[s]) < 0]
    inside.sort(key=lambda v: abs(v - last[s]))
    found = []
    for v in inside:
        guess = last + (v - last[s]) / (trial[s] - last[s]) * (trial - last)
        point = system.at_second(guess, v * scale)
        if point is not None:
            found.append(point)
    return found


def _special(
    system: _Defining,
    xs: list[np.ndarray],
    lyapunov: list[float],
    folds: list[tuple[float, float, float, tuple[np.ndarray, np.ndarray]]],
) -> list[tuple[str, np.ndarray]]:
    """The codimension-two points between consecutive points of the curve (``lyapunov``
    and ``folds``: the test functions at its points; a fold test between two points is
    taken with the null vectors turned to the side of the first's)."""
    tests: list[tuple[str, Any, list[float]]] = []
    if system.kind == "hopf":
        tests.append(("generalized_hopf", lambda x, k: system.lyapunov(x), lyapunov))
    else:
        tests.append(
            (
                "bogdanov_takens",
                lambda x, k: system.fold_tests(x, folds[k][3])[0],
                [f[0] for f in folds],
            )
        )
        tests.append(
            ("cusp", lambda x, k: system.fold_tests(x, folds[k][3])[1], [f[1] for f in folds])
        )
    found: list[tuple[str, np.ndarray]] = []
    for name, test, values in tests:
        for k in range(len(xs) - 1):
            if not np.sign(values[k]) * np.sign(values[k + 1]) < 0:
                continue
            point = _locate(system, xs[k], xs[k + 1], lambda x, k=k, t=test: t(x, k))
            known = [x for n, x in found if n == name]
            if point is not None and all(np.abs(point - x).max() > 1e-6 for x in known):
                found.append((name, point))
    if system.kind == "hopf" and len(xs) > 1 and xs[-1][-1] * xs[-2][-1] <= 0:
        a, b = xs[-2], xs[-1]  # the frequency crossed zero: at the Bogdanov–Takens point
        found.append(("bogdanov_takens", a + a[-1] / (a[-1] - b[-1]) * (b - a)))
    return found


def _locate(system: _Defining, a: np.ndarray, b: np.ndarray, test: Any) -> np.ndarray | None:
    """Brent's method along the chord from the curve's point a to b for a zero of
    ``test``: the point at share σ is solved on the hyperplane through a + σ(b − a) normal
    to the chord (so a turn of the curve in either parameter does not matter)."""
    chord = (b - a) / np.linalg.norm(b - a)
    memo: dict[float, np.ndarray] = {}

    def along(share: float) -> float:
        guess = a + share * (b - a)
        x = system.correct(guess, chord, float(chord @ guess))
        if x is None:
            raise FloatingPointError("the curve's point was not found")
        memo[share] = x
        return float(test(x))

    try:
        root = scipy.optimize.brentq(along, 0.0, 1.0, xtol=_LOCATE, rtol=4 * np.finfo(float).eps)
        along(root)
    except (ValueError, FloatingPointError):
        return None
    return memo[root]


def _curve(
    system: _Defining,
    xs: list[np.ndarray],
    lyapunov: list[float],
    curvature: list[float],
    special: list[tuple[str, np.ndarray]],
    status: RESULTS,
    message: str,
) -> BifurcationCurve:
    s = system.size
    rows = np.array([x[s : s + 2] * system.mu_scale for x in xs]).reshape(-1, 2)
    states = np.array([x[:s] * system.q_scale for x in xs]).reshape(-1, s)
    points = tuple(
        CurvePoint(
            name,
            float(x[s] * system.mu_scale[0]),
            float(x[s + 1] * system.mu_scale[1]),
            x[:s] * system.q_scale,
        )
        for name, x in special
    )
    summary = (
        f"{len(xs)} {system.kind} points continued in ({system.keys[0]}, {system.keys[1]})"
        + "".join(f"; {p.type} at {p.first:.8g}, {p.second:.8g}" for p in points)
        + message
    )
    return BifurcationCurve(
        system.case,
        system.kind,
        system.keys,
        rows[:, 0],
        rows[:, 1],
        states,
        np.array([system.frequency(x) for x in xs]),
        np.array(lyapunov),
        np.array(curvature),
        points,
        status,
        summary,
    )

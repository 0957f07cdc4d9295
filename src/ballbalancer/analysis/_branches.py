"""Results of :func:`continuation`: branches of equilibria and their bifurcations."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._names import ROTOR_COORDINATE_NAMES
from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..case import Case, flatten
from ._scales import scales_of

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["Bifurcation", "Branch", "BranchSet", "ContinuationOptions"]

BifurcationType = Literal["fold", "hopf", "branch_point"]


#: The default point limit per branch direction is this many times the aimed-at points:
#: steps shrink at folds and near singular points, and a branch may cross the range more
#: than once.
POINTS_PER_AIM = 50
#: The most points aimed at per branch, and stored per branch direction (the points of one
#: direction of one branch of n = 10 take 8 B × 16 × 10⁶ = 128 MB at the limit).
MAX_AIMED_POINTS = 20_000
MAX_STORED_POINTS = 1_000_000


@dataclass(frozen=True)
class ContinuationOptions:
    """Settings of the pseudo-arclength continuation.

    Attributes
    ----------
    points
        Aimed-at number of points along a branch over the range (sets the initial and
        largest arclength steps; steps adapt to the corrector's convergence).
    seeds
        Parameter values (evenly spaced, ends included) at which :func:`find_equilibria`
        seeds branches: those born inside the range at folds are found too.
    tolerance
        Corrector tolerance on the scaled residual.
    locate_tolerance
        Bifurcations are located by bisection on the arclength to this relative precision
        in the parameter.
    max_points
        Points stored per branch direction at most; None: ``POINTS_PER_AIM`` × ``points``
        (:attr:`point_limit`), so that finer steps do not run into the limit.  A branch
        that reaches it ends the continuation ``incomplete``.
    """

    points: int = 400
    seeds: int = 8
    tolerance: float = 1e-11
    locate_tolerance: float = 1e-10
    max_points: int | None = None

    def __post_init__(self) -> None:
        allowed = {
            "points": (10 <= self.points <= MAX_AIMED_POINTS, f"from 10 to {MAX_AIMED_POINTS}"),
            "seeds": (2 <= self.seeds <= 1000, "from 2 to 1000"),
            "tolerance": (0 < self.tolerance < 1e-4, "between 0 and 1e-4"),
            "locate_tolerance": (0 < self.locate_tolerance < 1e-3, "between 0 and 1e-3"),
            "max_points": (
                self.max_points is None or 10 <= self.max_points <= MAX_STORED_POINTS,
                f"from 10 to {MAX_STORED_POINTS}",
            ),
        }
        for name, (ok, what) in allowed.items():
            if not ok:
                raise ValueError(
                    f"continuation {name} = {getattr(self, name)!r}: must be {what} (each "
                    "branch direction stores its points: 8 bytes × (6 + n) each)"
                )

    @property
    def point_limit(self) -> int:
        """The points stored per branch direction at most."""
        return self.max_points or min(MAX_STORED_POINTS, POINTS_PER_AIM * self.points)


@dataclass(frozen=True, eq=False)
class Bifurcation(ReadOnlyArrays):
    """A fold (limit point), Hopf point or branch point on a branch, located by bisection.

    A Hopf point also has its crossing ``frequency`` |Im λ| (rad/s) and the first Lyapunov
    coefficient ``lyapunov`` l₁ (:func:`._hopf.first_lyapunov_coefficient`, in the state's
    natural scales): l₁ < 0 supercritical (a stable cycle is born where the equilibrium
    turns unstable), l₁ > 0 subcritical; NaN for the other kinds."""

    type: BifurcationType
    parameter: float
    branch: int
    state: np.ndarray
    eigenvalues: np.ndarray
    frequency: float = math.nan
    lyapunov: float = math.nan

    @property
    def criticality(self) -> str | None:
        """``"supercritical"`` or ``"subcritical"`` for a Hopf point (None otherwise, or
        l₁ = 0: degenerate)."""
        if self.type != "hopf" or not math.isfinite(self.lyapunov) or self.lyapunov == 0:
            return None
        return "supercritical" if self.lyapunov < 0 else "subcritical"

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": self.type, "param": self.parameter, "branch": self.branch}
        out["state"] = _state_dict(self.state)
        if self.type == "hopf":
            out |= {
                "frequency": self.frequency,
                "lyapunov_coefficient": self.lyapunov,
                "criticality": self.criticality,
            }
        return out


def _state_dict(q: np.ndarray) -> dict[str, Any]:
    out: dict[str, Any] = {name: float(q[k]) for k, name in enumerate(ROTOR_COORDINATE_NAMES)}
    out["beta"] = [float(b) for b in np.mod(q[5:], 2 * np.pi)]
    return out


@dataclass(frozen=True, eq=False)
class Branch(ReadOnlyArrays):
    """Equilibria along a continuous curve in (parameter, state), ordered by arclength."""

    parameter: np.ndarray
    states: np.ndarray
    stability: tuple[str, ...]
    max_real: np.ndarray
    n_unstable: np.ndarray
    end_reasons: tuple[str, str]

    def __len__(self) -> int:
        return len(self.parameter)

    @property
    def whirl_radius(self) -> np.ndarray:
        return np.hypot(self.states[:, 0], self.states[:, 1])

    @property
    def tilt(self) -> np.ndarray:
        return np.arccos(np.clip(np.cos(self.states[:, 3]) * np.cos(self.states[:, 4]), -1, 1))

    def to_dict(self) -> dict[str, Any]:
        points = []
        for k in range(len(self)):
            point = {"param": float(self.parameter[k])} | _state_dict(self.states[k])
            point |= {
                "stability": self.stability[k],
                "max_real_eigenvalue": float(self.max_real[k]),
            }
            points.append(point)
        return {"points": points, "ends": list(self.end_reasons)}


@dataclass(frozen=True, eq=False)
class BranchSet:
    """Every branch of equilibria of ``case`` over ``parameter`` ∈ [start, stop]."""

    case: Case
    parameter: str
    start: float
    stop: float
    branches: tuple[Branch, ...]
    bifurcations: tuple[Bifurcation, ...]
    status: RESULTS
    message: str
    wall_time: float
    options: ContinuationOptions

    def balanced_onsets(self) -> list[float]:
        """Where a branch of balanced states (whirl ≤ 5e-2 of the eccentricity, or of the
        length scale without one) becomes stable as the parameter increases: between two
        consecutive points of such a branch, unstable then stable, the located bifurcation
        between them if there is one, else their midpoint; sorted."""
        e = self.case.rotor.eccentricity
        limit = 5e-2 * (e if e > 0 else scales_of(self.case).length)
        onsets = []
        for index, branch in enumerate(self.branches):
            balanced = branch.whirl_radius <= limit
            for k in range(len(branch) - 1):
                if not (balanced[k] and balanced[k + 1]):
                    continue
                pair = [(branch.parameter[j], branch.stability[j]) for j in (k, k + 1)]
                (lo, lo_label), (hi, hi_label) = sorted(pair)
                if lo_label == "stable" or hi_label != "stable":
                    continue
                between = [
                    b.parameter
                    for b in self.bifurcations
                    if b.branch == index and lo <= b.parameter <= hi
                ]
                onsets.append(float(between[0]) if between else float(0.5 * (lo + hi)))
        return sorted(onsets)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract of ``ballbalancer continue --json``."""
        return {
            "parameter": self.parameter,
            "range": [self.start, self.stop],
            "torsional_damping_frame": self.case.layout.torsional_damping_frame,
            "branches": [b.to_dict() for b in self.branches],
            "bifurcations": [b.to_dict() for b in self.bifurcations],
            "balanced_onsets": self.balanced_onsets(),
            "status": self.status.name,
            "message": self.message,
        }

    def _repr_html_(self) -> str:
        """The branches and bifurcations as a table (Jupyter)."""
        from .._html import html_table

        rows: list[tuple[object, ...]] = []
        for k, b in enumerate(self.branches):
            values = np.asarray(b.parameter)
            stable = int(np.sum(np.asarray(b.stability) == "stable"))
            rows.append((k, len(b), f"{values.min():.6g} … {values.max():.6g}", stable))
        notes = [
            f"{x.type} at {self.parameter} = {x.parameter:.8g} (branch {x.branch})"
            for x in self.bifurcations
        ]
        notes.append(f"{self.status.name}: {self.message}")
        span = f"{self.start:.6g} … {self.stop:.6g}"
        title = f"{len(self.branches)} branches in {self.parameter} = {span}"
        return html_table(title, ("branch", "points", self.parameter, "stable points"), rows, notes)

    def plot(self, ax: Axes | None = None, quantity: str = "whirl") -> Figure:
        """:func:`ballbalancer.plot.plot_bifurcation` of these branches."""
        from ..plot import plot_bifurcation

        return plot_bifurcation(self, ax, quantity)

    def to_xarray(self) -> xr.Dataset:
        """Dataset with dims ``branch``, ``point`` (NaN-padded) and ``coordinate``."""
        import xarray as xr

        size = 5 + self.case.n_balls
        longest = max((len(b) for b in self.branches), default=0)
        count = len(self.branches)
        param = np.full((count, longest), np.nan)
        states = np.full((count, longest, size), np.nan)
        max_real = np.full((count, longest), np.nan)
        stable = np.zeros((count, longest), dtype=np.int8)
        for k, b in enumerate(self.branches):
            param[k, : len(b)] = b.parameter
            states[k, : len(b)] = b.states
            max_real[k, : len(b)] = b.max_real
            stable[k, : len(b)] = [s == "stable" for s in b.stability]
        attrs = flatten(self.case)
        attrs |= {
            "parameter": self.parameter,
            "status": self.status.name,
            "message": self.message,
            "bifurcations": "; ".join(
                f"{b.type} at {b.parameter:.10g} (branch {b.branch})" for b in self.bifurcations
            ),
        }
        return xr.Dataset(
            {
                "param": (("branch", "point"), param),
                "state": (("branch", "point", "coordinate"), states),
                "max_real_eigenvalue": (("branch", "point"), max_real),
                "stable": (("branch", "point"), stable),
            },
            coords={
                "branch": np.arange(count),
                "point": np.arange(longest),
                "coordinate": list(self.case.layout.coordinate_names()),
            },
            attrs=attrs,
        )

"""Results of :func:`find_equilibria`: frozen, with status, counters, JSON and xarray forms."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._names import ROTOR_COORDINATE_NAMES
from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..case import Case, Layout, flatten
from ._stability import Stability

if TYPE_CHECKING:
    import plotly.graph_objects as go
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["Equilibrium", "EquilibriumSet", "SearchOptions"]


@dataclass(frozen=True)
class SearchOptions:
    """Settings of the equilibrium search (rarely changed; all have documented defaults).

    Attributes
    ----------
    starts_per_branch
        Lattice starts on the ball-angle torus (after the reduction by ball permutations)
        per possible equilibrium: for a given rotor state each ball's equation has at most
        four roots, so a plane of n balls has up to C(n+3, 3) equilibria (4, 10, 20, 35, …
        for n = 1, 2, 3, 4; seen in strongly tilted cases); the lattice gets
        ``starts_per_branch × Π_j C(n_j+3, 3)`` points over the planes, at most
        ``max_starts``.
    max_starts
        Upper bound on the number of lattice starts.
    tolerance
        Newton stops when every scaled residual ``|E_j| / scale_j`` is below this.
    max_iterations, max_step
        Newton iteration cap; largest scaled step (radians for angles, ``L`` for lengths).
    max_tilt
        Roots with ``|γ1|`` or ``|γ2|`` above this (rad) are outside the model's domain
        (the rotor would be turned over) and are dropped and counted.
    balanced_tolerance
        ``balanced`` when the whirl radius is below this fraction of ε.
    degenerate_tolerance
        ``degenerate`` when the scaled Jacobian's singular-value ratio is below this.
    """

    starts_per_branch: int = 20
    max_starts: int = 6000
    tolerance: float = 1e-13
    max_iterations: int = 60
    max_step: float = 0.5
    max_tilt: float = math.pi / 2
    balanced_tolerance: float = 5e-2
    degenerate_tolerance: float = 1e-9

    def starts_for(self, planes: tuple[int, ...] | int) -> int:
        """How many lattice starts a case with these balls per plane (or ``n`` balls on one
        plane) gets: ``starts_per_branch × Π_j C(n_j + 3, 3)``, at most ``max_starts``."""
        planes = (planes,) if isinstance(planes, int) else planes
        bound = math.prod(math.comb(n + 3, 3) for n in planes)
        return min(self.max_starts, self.starts_per_branch * bound)

    def __post_init__(self) -> None:
        checks = {
            "starts_per_branch": self.starts_per_branch >= 1,
            "max_starts": self.max_starts >= 1,
            "tolerance": 0 < self.tolerance < 1e-6,
            "max_iterations": self.max_iterations >= 1,
            "max_step": self.max_step > 0,
            "max_tilt": 0 < self.max_tilt <= math.pi,
            "balanced_tolerance": self.balanced_tolerance > 0,
            "degenerate_tolerance": 0 < self.degenerate_tolerance < 1,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"SearchOptions.{name} = {getattr(self, name)!r} is out of range")


@dataclass(frozen=True, eq=False)
class Equilibrium(ReadOnlyArrays):
    """One steady state: coordinates, its stability and its derived quantities.

    ``coordinates`` are ``(x_c, y_c, z_c, γ1, γ2, β…)`` with β wrapped to [0, 2π) and
    sorted within each plane (ball labels of a plane are interchangeable); ``planes`` gives
    the balls per plane.  ``residual`` is the largest scaled equation residual.
    ``degenerate``: the Jacobian of the equations is singular here (a fold, a capacity
    limit, or a continuum of equilibria — ``family_size`` > 1 counts distinct points of one
    found with the same rotor state).  ``d``: the characteristic distance of every ball.
    With ball contact (a ``ball_radius``): ``contacts``, the touching neighbour pairs
    ``((plane, ball), (plane, ball))`` (1-based labels of ``coordinates``), and
    ``contact_forces``, their normal forces (N, ≥ 0); the stability is then that of the
    chains held rigid.  Both None without contact.
    """

    coordinates: np.ndarray
    stability: Stability
    whirl_radius: float
    tilt: float
    d: np.ndarray
    residual: float
    degenerate: bool
    balanced: bool
    basin_starts: int
    family_size: int = 1
    planes: tuple[int, ...] | None = None
    contacts: tuple[tuple[tuple[int, int], tuple[int, int]], ...] | None = None
    contact_forces: np.ndarray | None = None

    @property
    def beta(self) -> np.ndarray:
        """Every ball angle, plane after plane."""
        return self.coordinates[5:]

    def by_plane(self, values: np.ndarray) -> list[np.ndarray]:
        """Per-ball ``values`` (β, d) split by plane."""
        planes = self.planes if self.planes is not None else (len(values),)
        return Layout(planes).split(values) if planes else []

    def _plane_list(self, values: np.ndarray) -> list[float] | list[list[float]]:
        """JSON form: a flat list for one plane, a list per plane for several."""
        if self.planes is None or len(self.planes) == 1:
            return [float(v) for v in values]
        return [[float(v) for v in part] for part in self.by_plane(values)]

    def coordinate(self, name: str) -> float:
        return float(self.coordinates[ROTOR_COORDINATE_NAMES.index(name)])

    def plot_balls(self, ax: Axes | None = None) -> Figure:
        """:func:`ballbalancer.plot.plot_ball_positions` of this equilibrium."""
        from ..plot import plot_ball_positions

        return plot_ball_positions(self, ax)

    def plot_characteristic_3d(self, case: Case, **kwargs: Any) -> go.Figure:
        """:func:`ballbalancer.plot.plot_characteristic_3d` at this equilibrium."""
        from ..plot import plot_characteristic_3d

        return plot_characteristic_3d(case, self.coordinates, **kwargs)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract of ``ballbalancer equilibria --json`` for one equilibrium."""
        out: dict[str, Any] = {name: self.coordinate(name) for name in ROTOR_COORDINATE_NAMES}
        out |= {
            "beta": self._plane_list(self.beta),
            "stability": self.stability.label,
            "max_real_eigenvalue": self.stability.max_real,
            "n_unstable": self.stability.n_unstable,
            "family_dimension": self.stability.family_dimension,
            "eigenvalues": [[float(v.real), float(v.imag)] for v in self.stability.eigenvalues],
            "whirl_radius": self.whirl_radius,
            "tilt": self.tilt,
            "d": self._plane_list(self.d),
            "residual": self.residual,
            "degenerate": self.degenerate,
            "balanced": self.balanced,
            "family_size": self.family_size,
            "basin_starts": self.basin_starts,
        }
        if self.contacts is not None and self.contact_forces is not None:
            out["contacts"] = [[list(a), list(b)] for a, b in self.contacts]
            out["contact_forces"] = [float(f) for f in self.contact_forces]
        return out


@dataclass(frozen=True, eq=False)
class EquilibriumSet:
    """All equilibria of a case found by :func:`find_equilibria`, stable ones first.

    Attributes
    ----------
    case, options
        What was solved, and how.
    equilibria
        Distinct equilibria (modulo 2π and ball permutations), sorted: stable first, then by
        whirl radius.
    status, message
        :class:`RESULTS` member and a sentence on the outcome.
    n_starts, n_converged, n_outside_domain, n_failed, iterations, wall_time
        Counters of the search (Newton iterations summed over all starts; seconds).
    """

    case: Case
    options: SearchOptions
    equilibria: tuple[Equilibrium, ...]
    status: RESULTS
    message: str
    n_starts: int
    n_converged: int
    n_outside_domain: int
    n_failed: int
    iterations: int
    wall_time: float

    def __len__(self) -> int:
        return len(self.equilibria)

    def __iter__(self) -> Iterator[Equilibrium]:
        return iter(self.equilibria)

    @property
    def stable(self) -> tuple[Equilibrium, ...]:
        return tuple(e for e in self.equilibria if e.stability.label == "stable")

    def _repr_html_(self) -> str:
        """The equilibria as a table (Jupyter)."""
        from .._html import html_table

        rows = [
            (
                k + 1,
                f"{e.whirl_radius * 1e6:.4g}",
                f"{e.tilt * 1e3:.4g}",
                e.stability.label
                + (
                    f" (family of {e.stability.family_dimension})"
                    if e.stability.family_dimension
                    else ""
                ),
                f"{e.stability.max_real:.4g}",
                "yes" if e.balanced else "no",
                ", ".join(f"{math.degrees(b) % 360:.2f}" for b in e.beta),
            )
            for k, e in enumerate(self.equilibria)
        ]
        header = (
            "#",
            "whirl [µm]",
            "tilt [mrad]",
            "stability",
            "max Re λ [1/s]",
            "balanced",
            "β [deg]",
        )
        title = f"{len(self)} equilibria ({len(self.stable)} stable)"
        return html_table(title, header, rows, [f"{self.status.name}: {self.message}"])

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract of ``ballbalancer equilibria --json``."""
        return {
            "case": self.case.to_dict(),
            "torsional_damping_frame": self.case.layout.torsional_damping_frame,
            "equilibria": [e.to_dict() for e in self.equilibria],
            "status": self.status.name,
            "message": self.message,
            "counters": {
                "starts": self.n_starts,
                "converged": self.n_converged,
                "outside_domain": self.n_outside_domain,
                "failed": self.n_failed,
                "newton_iterations": self.iterations,
                "wall_time_s": self.wall_time,
                "drivers": "compiled",
            },
        }

    def to_xarray(self) -> xr.Dataset:
        """An ``xarray.Dataset`` with dims ``equilibrium``, ``coordinate``, ``ball``, ``mode``
        (and ``plane`` with several planes: ``beta`` and ``d`` are then (plane, ball))."""
        import xarray as xr

        n = self.case.n_balls
        count = len(self.equilibria)
        modes = 2 * (5 + n)
        eig = np.full((count, modes), np.nan + 0j)
        for k, e in enumerate(self.equilibria):
            eig[k, : len(e.stability.eigenvalues)] = e.stability.eigenvalues

        def column(attr: str) -> np.ndarray:
            return np.array([getattr(e, attr) for e in self.equilibria])

        coords = np.array([e.coordinates for e in self.equilibria]).reshape(count, 5 + n)
        distances = np.array([e.d for e in self.equilibria]).reshape(count, n)
        planes = self.case.layout.planes
        ball_dims: tuple[str, ...] = ("equilibrium", "ball")
        if len(planes) > 1:  # (plane, ball within the plane), NaN where a plane has fewer
            ball_dims = ("equilibrium", "plane", "ball")
            betas, distances = _by_plane(coords[:, 5:], planes), _by_plane(distances, planes)
        else:
            betas = coords[:, 5:]
        data = {
            "state": (("equilibrium", "coordinate"), coords),
            "beta": (ball_dims, betas),
            "d": (ball_dims, distances),
            "eigenvalues": (("equilibrium", "mode"), eig),
            "whirl_radius": ("equilibrium", column("whirl_radius")),
            "tilt": ("equilibrium", column("tilt")),
            "residual": ("equilibrium", column("residual")),
            "degenerate": ("equilibrium", column("degenerate").astype(bool)),
            "balanced": ("equilibrium", column("balanced").astype(bool)),
            "stability": ("equilibrium", np.array([e.stability.label for e in self.equilibria])),
            "max_real_eigenvalue": (
                "equilibrium",
                np.array([e.stability.max_real for e in self.equilibria]),
            ),
        }
        attrs: dict[str, Any] = flatten(self.case)
        attrs |= {
            "status": self.status.name,
            "message": self.message,
            "units": "SI; angles in rad; whirl_radius, d in m; eigenvalues in 1/s",
        }
        axes: dict[str, Any] = {
            "equilibrium": np.arange(count),
            "coordinate": list(self.case.layout.coordinate_names()),
            "ball": np.arange(1, (max(planes) if len(planes) > 1 else n) + 1),
            "mode": np.arange(modes),
        }
        if len(planes) > 1:
            axes["plane"] = np.arange(1, len(planes) + 1)
        return xr.Dataset(data, coords=axes, attrs=attrs)


def _by_plane(values: np.ndarray, planes: tuple[int, ...]) -> np.ndarray:
    """(rows, Σ n_j) per-ball values as (rows, planes, max n_j), NaN-padded."""
    out = np.full((values.shape[0], len(planes), max(planes)), np.nan)
    start = 0
    for j, n in enumerate(planes):
        out[:, j, :n] = values[:, start : start + n]
        start += n
    return out

r"""The Campbell diagram: natural frequencies and damping ratios of the linearised system, in
the fixed frame, against speed — for the rotor alone and at the balanced state.

The model lives in the frame that spins at Ω. An eigenpair (λ, v) of its state matrix at an
equilibrium moves the rotor centre as w = x + i y = a₊ e^{λt} + a₋ e^{λ̄t}, with a₊ = (v_x +
i v_y)/2 and a₋ = (v̄_x + i v̄_y)/2; seen from the fixed frame, W = e^{iΩt} w has the two
frequencies Im λ + Ω (amplitude |a₊|) and Ω − Im λ (|a₋|). The mode's fixed-frame frequency
f is the signed frequency of the larger component: f > 0 is forward whirl, f < 0 backward;
its natural frequency is |f| and its damping ratio ζ = −Re λ / √(Re² λ + f²) (|f| is the
damped natural frequency). The tilts (γ₁, γ₂) are read the same way, as γ₁ + iγ₂, weighed by
the rotor's radius of gyration √(J_T/m); the axial mode z has f = |Im λ| in both frames. A
mode is ``cylindrical``, ``conical`` or ``axial`` by where its rotor amplitude lies, and
``ball`` when most of its (scaled) eigenvector is in the ball angles. A (near-)double
eigenvalue (an isotropic rotor has them in the spinning frame, exactly for J_p = 2 J_T) is
split into its pure forward and backward whirls before it is read. The rotor alone is the
case without its balancer (:func:`~._maps.rotor_alone`: no ball mass anywhere), linearised about the
spin axis (a linear rotor's matrix does not depend on its deflection).

For the rotor alone on isotropic centroid supports these are the classical results (Genta,
*Dynamics of Rotating Systems*, Springer 2005, §4.4): the cylindrical modes stay at √(k/m)
forward and backward, the conical ones split with speed, f = (±J_p Ω + √(J_p² Ω² + 4 J_T
k_T)) / (2 J_T), and a forward mode meets the 1X line f = Ω at a critical speed — √(k/m),
and √(k_T/(J_T − J_p)) for the conical one.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..case import Case
from ..compiled import compile_model
from ._contact import has_contact
from ._equilibria import find_equilibria, follow_equilibrium, is_balanced
from ._equilibrium_set import SearchOptions
from ._maps import rotor_alone
from ._scales import scales_of

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["KINDS", "STATES", "CampbellDiagram", "ModeShapes", "campbell", "mode_shapes"]

#: The linearisations a diagram can be taken about.
STATES = ("rotor", "balanced")
#: What a mode moves most.
KINDS = ("cylindrical", "conical", "axial", "ball")
_BALL_SHARE = 0.5  # a mode with more of its scaled eigenvector in the balls is a ball mode
_DOUBLE = 1e-3  # eigenvalues this close (relative) are one double eigenvalue: circularised
_SAME_MODE = 0.3  # the least MAC between one mode's shapes at neighbouring speeds
_ON_1X = 1e-9  # a mode this close to 1X (relative) rides on it


@dataclass(frozen=True, eq=False)
class CampbellDiagram(ReadOnlyArrays):
    """Natural frequencies against speed about one state (``"rotor"`` alone, or the
    ``"balanced"`` state), per speed (rows) and mode (columns, by frequency): ``frequency``
    |f| (rad/s, fixed frame), ``whirl`` +1 forward / −1 backward / 0 axial, ``damping`` ζ,
    ``kind``
    (indices into :data:`KINDS`) and ``ball_share``; NaN where no state was found.
    ``track``: which mode a column is — one number per mode, followed across speeds by its
    shape (MAC) and frequency, so that a mode keeps its number where it crosses another or
    changes kind.  ``critical_speeds``: (Ω, kind, whirl) where one tracked cylindrical or
    conical rotor mode, forward or backward, meets 1X."""

    case: Case
    state: str
    speeds: np.ndarray
    frequency: np.ndarray
    whirl: np.ndarray
    damping: np.ndarray
    kind: np.ndarray
    ball_share: np.ndarray
    track: np.ndarray
    critical_speeds: tuple[tuple[float, str, str], ...]
    status: RESULTS
    message: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``ballbalancer campbell`` (SI: rad/s)."""
        modes = []
        for j in range(self.frequency.shape[1]):
            modes.append(
                {
                    "frequency": [_finite(v) for v in self.frequency[:, j]],
                    "whirl": [_direction(v) for v in self.whirl[:, j]],
                    "damping_ratio": [_finite(v) for v in self.damping[:, j]],
                    "kind": [_kind(v) for v in self.kind[:, j]],
                    "ball_share": [_finite(v) for v in self.ball_share[:, j]],
                    "track": [_count(v) for v in self.track[:, j]],
                }
            )
        return {
            "state": self.state,
            "speeds": [float(v) for v in self.speeds],
            "modes": modes,
            "critical_speeds": [
                {"speed": s, "mode": k, "whirl": w} for s, k, w in self.critical_speeds
            ],
            "status": self.status.name,
            "message": self.message,
        }

    def _repr_html_(self) -> str:
        """The modes at the first and last speed and the critical speeds (Jupyter)."""
        from .._html import html_table

        rows = []
        for i in sorted({0, len(self.speeds) - 1}):
            for f, w, z, k in zip(
                self.frequency[i], self.whirl[i], self.damping[i], self.kind[i], strict=True
            ):
                if math.isfinite(f):
                    sense = "axial" if w == 0 else ("forward" if w > 0 else "backward")
                    rows.append((f"{self.speeds[i]:.6g}", f"{f:.6g}", sense, _kind(k), f"{z:.3g}"))
        notes = [
            f"critical speed ({kind}, {sense} whirl): {speed:.6g} rad/s"
            for speed, kind, sense in self.critical_speeds
        ]
        notes.append(f"{self.status.name}: {self.message}")
        header = ("speed [rad/s]", "frequency [rad/s]", "whirl", "kind", "damping ratio")
        return html_table(f"Campbell diagram about the {self.state}", header, rows, notes)

    def to_xarray(self) -> xr.Dataset:
        import xarray as xr

        dims = ("operation_speed", "mode")
        coords = {
            "operation_speed": ("operation_speed", self.speeds, {"units": "rad/s"}),
            "mode": ("mode", np.arange(self.frequency.shape[1])),
        }
        return xr.Dataset(
            {
                "frequency": (dims, self.frequency, {"units": "rad/s", "frame": "fixed"}),
                "whirl": (dims, self.whirl, {"description": "+1 forward, -1 backward"}),
                "damping_ratio": (dims, self.damping, {"units": "1"}),
                "kind": (dims, self.kind, {"description": ", ".join(KINDS)}),
                "ball_share": (dims, self.ball_share, {"units": "1"}),
                "track": (dims, self.track, {"description": "the mode, followed across speeds"}),
            },
            coords=coords,
            attrs={"state": self.state, "status": self.status.name, "message": self.message},
        )

    def plot(self, ax: Axes | None = None, scale: float = 1.0, unit: str = "rad/s") -> Figure:
        """:func:`ballbalancer.plot.plot_campbell` of this diagram."""
        from ..plot import plot_campbell

        return plot_campbell(self, ax, scale, unit)


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _count(value: float) -> int | None:
    return int(value) if math.isfinite(value) else None


def _direction(value: float) -> str | None:
    if not math.isfinite(value) or value == 0:
        return None
    return "forward" if value > 0 else "backward"


def _kind(value: float) -> str | None:
    return KINDS[int(value)] if math.isfinite(value) else None


def _state_matrix(case: Case, state: str) -> tuple[np.ndarray, np.ndarray] | None:
    """The state matrix of the rotor alone (its rotor block, about the spin axis) or about
    the balanced state found by :func:`_searched_balanced`, and the coordinates kept; None
    without a balanced state."""
    if state == "rotor":
        return _rotor_matrix(case)
    q = _searched_balanced(case)
    return None if q is None else _balanced_matrix(case, q)


def _rotor_matrix(case: Case) -> tuple[np.ndarray, np.ndarray]:
    alone = rotor_alone(case)
    # the linear rotor's matrix does not depend on its deflection: about its axis
    matrix = compile_model(alone.layout).equilibrium_state_matrix(
        np.zeros(5), alone.parameter_vector()
    )
    size = case.layout.size
    return matrix, np.r_[0:5, size : size + 5]


def _balanced_matrix(case: Case, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    matrix = compile_model(case.layout).equilibrium_state_matrix(q, case.parameter_vector())
    return matrix, np.arange(2 * case.layout.size)


def _searched_balanced(case: Case) -> np.ndarray | None:
    """The coordinates of the balanced state of :func:`find_equilibria` (stable first, then
    least whirl); None without one."""
    balanced = [e for e in find_equilibria(case).equilibria if e.balanced]
    if not balanced:
        return None
    best = min(balanced, key=lambda e: (e.stability.label != "stable", e.whirl_radius))
    return np.array(best.coordinates)


def _followed_balanced(case: Case, previous: np.ndarray) -> np.ndarray | None:
    """:func:`follow_equilibrium` from ``previous`` (the balanced state at the last speed):
    the root where it is still balanced and stable; else None."""
    if has_contact(case):
        return None
    followed = follow_equilibrium(case, previous)
    if followed is None or followed[1].label != "stable":
        return None
    options, q = SearchOptions(), followed[0]
    return q if is_balanced(case, q, options.balanced_tolerance, scales_of(case).length) else None


def _linearisations(
    case: Case, grid: np.ndarray, state: str
) -> Iterator[tuple[Case, tuple[np.ndarray, np.ndarray] | None]]:
    """Per speed: the case there and its (state matrix, kept coordinates), or None. About
    the balanced state, the state of :func:`_searched_balanced` at the first speed where
    there is one, then followed by Newton from speed to speed (:func:`_followed_balanced`)
    while it stays balanced and stable, so that the diagram is one state's; searched again
    where it is lost."""
    previous: np.ndarray | None = None
    for omega in grid:
        at = case.at_speed(float(omega))
        if state == "rotor":
            yield at, _rotor_matrix(at)
            continue
        q = None if previous is None else _followed_balanced(at, previous)
        if q is None:
            q = _searched_balanced(at)
        previous = q
        yield at, None if q is None else _balanced_matrix(at, q)


def _whirl_pairs(case: Case, positions: dict[int, complex]) -> tuple[np.ndarray, np.ndarray]:
    """The centre (x, y) and the tilts (γ₁, γ₂) × √(J_T/m) of one eigenvector."""
    gyration = math.sqrt(case.rotor.inertia_transverse / case.rotor.mass)
    centre = np.array([positions.get(0, 0), positions.get(1, 0)], dtype=complex)
    tilt = gyration * np.array([positions.get(3, 0), positions.get(4, 0)], dtype=complex)
    return centre, tilt


def _circular(case: Case, keep: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Two eigenvectors of one (near-)double eigenvalue turned into the pure forward and
    the pure backward whirl of their plane (a₋ = 0 ⇔ p_x − i p_y = 0, a₊ = 0 ⇔
    p_x + i p_y = 0, on the pair p that moves most): an isotropic rotor in the spinning
    frame has such pairs (exactly so for J_p = 2 J_T), and eig returns any mix of them."""
    half = len(keep) // 2
    rows = [
        _whirl_pairs(case, {int(i): v[a] for a, i in enumerate(keep[:half])}) for v in vectors.T
    ]
    centre = np.array([r[0] for r in rows]).T  # (2, 2): components × vectors
    tilt = np.array([r[1] for r in rows]).T
    separate = _centre_and_tilt(centre, tilt)
    if separate is not None:  # a cylindrical and a conical mode at one frequency
        return vectors @ separate
    pair = centre if np.abs(centre).sum() >= np.abs(tilt).sum() else tilt
    out = []
    for sign in (-1j, 1j):  # pure forward (a₋ = 0), then pure backward (a₊ = 0)
        row = pair[0] + sign * pair[1]
        combination = np.array([row[1], -row[0]])
        if not np.any(combination):
            combination = np.array([1.0, 0.0])
        out.append(vectors @ combination)
    return np.array(out).T


def _centre_and_tilt(centre: np.ndarray, tilt: np.ndarray) -> np.ndarray | None:
    """The combinations (columns) of two eigenvectors that move the centre alone and the
    tilt alone, when their span holds both (a cylindrical and a conical mode that meet at
    one spinning-frame frequency: a coincidence, not one whirl pair); else None."""
    total = np.abs(centre).sum() + np.abs(tilt).sum()
    if min(np.abs(centre).sum(), np.abs(tilt).sum()) <= 1e-6 * total:
        return None  # one kind of motion only: a whirl pair of one plane

    def null(matrix: np.ndarray) -> np.ndarray | None:
        _, values, rows = np.linalg.svd(matrix)
        return rows[-1].conj() if values[-1] <= 1e-6 * total else None

    pure_centre, pure_tilt = null(tilt), null(centre)
    if pure_centre is None or pure_tilt is None:
        return None
    return np.column_stack([pure_centre, pure_tilt])


def _modes_and_shapes(
    case: Case, matrix: np.ndarray, keep: np.ndarray, omega: float
) -> tuple[np.ndarray, np.ndarray]:
    """Rows (|f|, whirl, ζ, kind, ball share) of every mode with Im λ ≥ 0 (whirl +1
    forward, −1 backward, 0 axial) and, per row, the mode's displacement part
    (x_c, y_c, z_c, γ₁, γ₂, β…) in the spinning frame (zeros where a coordinate is not kept),
    scaled so that its largest scaled component is 1: the eigenvector of λ or of λ̄ whose
    e^{+iΩt} component a₊ is the larger, so that a mode has one shape on both sides of 1X
    (where Im λ changes sign)."""
    scales = scales_of(case)
    weights = np.concatenate([scales.variable, scales.variable])[keep]
    half = len(keep) // 2
    values, vectors = np.linalg.eig(matrix)
    chosen = np.flatnonzero(values.imag >= -1e-12 * np.abs(values).max())
    values, vectors = values[chosen], vectors[:, chosen]
    used = np.zeros(len(values), dtype=bool)
    twin = np.zeros(len(values), dtype=bool)  # the second of a real double eigenvalue
    scale = max(float(np.abs(values).max(initial=0.0)), 1e-300)
    for a in range(len(values)):
        near = np.flatnonzero(
            np.abs(values - values[a]) <= _DOUBLE * max(abs(values[a]), scale * 1e-9)
        )
        if len(near) != 2 or used[near].any():
            continue
        along_spin = 2 in keep[:half] and np.any(
            np.abs(vectors[2, near]) > np.abs(vectors[:half, near]).max(axis=0) * (1 - 1e-9)
        )
        if along_spin:  # an axial mode at the same frequency: a coincidence, not one whirl pair
            continue
        if values[a].imag > 0:
            vectors[:, near] = _circular(case, keep, vectors[:, near])
        elif abs(values[a].imag) <= 1e-12 * scale:
            # a whirl at exactly 1X stands still in the spinning frame: its pair ±i·0 is a
            # real double eigenvalue, two real eigenvectors of one mode — count it once
            twin[near[1]] = True
        used[near] = True
    rows, shapes = [], []
    for lam, v in zip(values[~twin], vectors.T[~twin], strict=True):
        centre, tilt = _whirl_pairs(case, {int(i): v[a] for a, i in enumerate(keep[:half])})
        axial = abs(v[2]) if 2 in keep[:half] else 0.0
        (cf, cb), (tf, tb) = (
            (abs(p[0] + 1j * p[1]) / 2, abs(np.conj(p[0]) + 1j * np.conj(p[1])) / 2)
            for p in (centre, tilt)
        )
        forward = max(cf, tf) >= max(cb, tb)
        f = lam.imag + omega if forward else omega - lam.imag
        kind = "cylindrical" if max(cf, cb) >= max(tf, tb) else "conical"
        if axial > max(cf, cb, tf, tb):  # along the spin axis: the same in both frames
            kind, f = "axial", abs(lam.imag)
        scaled = np.abs(v[:half]) / weights[:half]
        share = float(np.sum(scaled[5:] ** 2) / max(np.sum(scaled**2), 1e-300))
        if share > _BALL_SHARE:
            kind = "ball"
        zeta = -lam.real / max(math.hypot(lam.real, f), 1e-300)
        whirl = 0.0 if kind == "axial" else float(np.sign(f))
        rows.append((abs(f), whirl, zeta, KINDS.index(kind), share))
        shape = np.zeros(case.layout.size, dtype=complex)
        shape[keep[:half]] = v[:half] if forward else np.conj(v[:half])
        shapes.append(shape / max(float(scaled.max(initial=0.0)), 1e-300))
    return np.array(rows), np.array(shapes).reshape(len(rows), case.layout.size)


def _mac(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """The modal assurance criterion |⟨a, b⟩|² / (|a|² |b|²) between the rows of two sets of
    complex mode shapes (scaled coordinates): 1 for one shape, 0 for orthogonal ones."""
    inner = np.abs(before.conj() @ after.T) ** 2
    norms = np.outer(np.sum(np.abs(before) ** 2, axis=1), np.sum(np.abs(after) ** 2, axis=1))
    return inner / np.maximum(norms, 1e-300)


def _track_modes(
    frequency: np.ndarray, whirl: np.ndarray, shapes: list[np.ndarray | None]
) -> np.ndarray:
    """Which mode each column is, per speed: modes are followed from one speed to the next
    by the assignment (Hungarian method, :func:`scipy.optimize.linear_sum_assignment`) that
    minimises Σ (1 − MAC) + |Δf| / (|f_a| + |f_b|) over the pairs, f the signed fixed-frame
    frequency (a forward and a backward whirl of one plane have one shape, told apart by the
    sign of f); a pair with MAC below
    ``_SAME_MODE`` is no match, and a mode without a match starts a new track. NaN where no
    mode is."""
    from scipy.optimize import linear_sum_assignment

    track = np.full(frequency.shape, np.nan)
    signed = frequency * np.where(whirl == 0, 1.0, whirl)
    previous: np.ndarray | None = None
    count = 0
    for i, current in enumerate(shapes):
        if current is None or not len(current):
            previous = None
            continue
        n = len(current)
        ids = np.full(n, -1)
        if previous is not None:
            mac = _mac(shapes[i - 1], current)  # type: ignore[arg-type]
            f0, f1 = signed[i - 1, : len(previous)], signed[i, :n]
            cost = (
                1.0
                - mac
                + np.abs(f0[:, None] - f1) / np.maximum(np.abs(f0[:, None]) + np.abs(f1), 1e-300)
            )
            for a, b in zip(*linear_sum_assignment(cost), strict=True):
                if mac[a, b] >= _SAME_MODE:
                    ids[b] = previous[a]
        for b in np.flatnonzero(ids < 0):
            ids[b], count = count, count + 1
        track[i, :n] = ids
        previous = ids
    return track


def _crossings(
    speeds: np.ndarray,
    frequency: np.ndarray,
    whirl: np.ndarray,
    kind: np.ndarray,
    track: np.ndarray,
) -> tuple[tuple[float, str, str], ...]:
    """(Ω, kind, whirl) wherever one tracked cylindrical or conical rotor mode, forward or
    backward, meets 1X (a backward whirl is not excited by unbalance, but it is a critical
    speed of the rotor all the same): its distance from 1X changes sign between two speeds
    where it is off 1X, and its kind and whirl are those at the nearer of the two; a
    crossing of a ball or axial mode is none, and a mode that changes kind below or above
    1X makes none. A sample within ``_ON_1X`` of 1X (a real eigenvalue in the spinning
    frame, such as a family's neutral direction) is skipped: a mode that rides on 1X does
    not cross it."""
    found = []
    gap = frequency - speeds[:, None]
    off = np.abs(gap) > _ON_1X * speeds[:, None]
    for t in np.unique(track[np.isfinite(track)]):
        rows, cols = np.nonzero((track == t) & off)
        samples = list(zip(rows, cols, strict=True))
        for (a, j), (b, k) in zip(samples, samples[1:], strict=False):
            if gap[a, j] * gap[b, k] >= 0:
                continue
            share = gap[a, j] / (gap[a, j] - gap[b, k])
            row, col = (a, j) if share < 0.5 else (b, k)
            if kind[row, col] >= 2:  # axial or ball
                continue
            speed = float(speeds[a] + share * (speeds[b] - speeds[a]))
            sense = "forward" if whirl[row, col] > 0 else "backward"
            found.append((speed, KINDS[int(kind[row, col])], sense))
    return tuple(sorted(found))


def campbell(
    case: Case, speeds: Sequence[float] | np.ndarray, state: str = "rotor"
) -> CampbellDiagram:
    """The Campbell diagram of ``case`` over ``speeds`` (rad/s) about ``state`` (one of
    :data:`STATES`; see the module docstring)."""
    if state not in STATES:
        raise ValueError(f"state {state!r}: must be one of {', '.join(STATES)}")
    grid = np.asarray(speeds, dtype=float)
    rows: list[np.ndarray | None] = []
    shapes: list[np.ndarray | None] = []
    weights = scales_of(case).variable
    for omega, (at, linear) in zip(grid, _linearisations(case, grid, state), strict=True):
        if linear is None:
            rows.append(None)
            shapes.append(None)
            continue
        modes, found = _modes_and_shapes(at, *linear, float(omega))
        order = np.argsort(modes[:, 0]) if len(modes) else np.arange(0)
        rows.append(modes[order])
        shapes.append(found[order] / weights)
    width = max((len(r) for r in rows if r is not None), default=0)
    shape = (len(grid), width)
    frequency, whirl, damping = (
        np.full(shape, np.nan),
        np.full(shape, np.nan),
        np.full(shape, np.nan),
    )
    kind, share = np.full(shape, np.nan), np.full(shape, np.nan)
    for i, r in enumerate(rows):
        if r is None or not len(r):
            continue
        n = len(r)
        frequency[i, :n], whirl[i, :n], damping[i, :n] = r[:, 0], r[:, 1], r[:, 2]
        kind[i, :n], share[i, :n] = r[:, 3], r[:, 4]
    missing = sum(r is None for r in rows)
    track = _track_modes(frequency, whirl, shapes)
    critical = _crossings(grid, frequency, whirl, kind, track)
    status = RESULTS.partial if missing else RESULTS.successful
    message = (
        f"{len(grid)} speeds about the {'rotor alone' if state == 'rotor' else 'balanced state'}"
    )
    if missing:
        message += (
            f"; no {'equilibrium' if state == 'rotor' else 'balanced state'} at {missing} speeds"
        )
    return CampbellDiagram(
        case, state, grid, frequency, whirl, damping, kind, share, track, critical, status, message
    )


@dataclass(frozen=True, eq=False)
class ModeShapes(ReadOnlyArrays):
    """The modes of the linearised system at one ``speed`` (rad/s) about one ``state``
    (``"rotor"`` alone, or ``"balanced"``), by frequency: ``frequency`` (rad/s, fixed
    frame), ``whirl`` (+1 forward, −1 backward, 0 axial), ``damping`` ζ, ``kind`` (indices
    into :data:`KINDS`), ``ball_share``, and ``shapes``: each mode's displacements
    (x_c, y_c, z_c, γ₁, γ₂, β₁…) in the spinning frame, complex, scaled so that the largest
    of |component| / its scale (:func:`scales_of`) is 1.  The shaft's point at axial
    position z moves by (x_c + z γ₂, y_c − z γ₁) (small tilts)."""

    case: Case
    state: str
    speed: float
    frequency: np.ndarray
    whirl: np.ndarray
    damping: np.ndarray
    kind: np.ndarray
    ball_share: np.ndarray
    shapes: np.ndarray

    def __len__(self) -> int:
        return len(self.frequency)

    def whirl_radius(self, mode: int, z: np.ndarray) -> np.ndarray:
        """The largest distance from the spin axis that the shaft's points at axial
        positions ``z`` (m) reach over one period of ``mode``: the semi-major axis
        (|p̂ + i q̂| + |p̂ − i q̂|)/2 of the ellipse traced by (p̂, q̂) = (x_c + z γ₂,
        y_c − z γ₁), in the shape's scaling."""
        x, y, _, g1, g2 = self.shapes[mode, :5]
        z = np.asarray(z, dtype=float)
        p, q = x + z * g2, y - z * g1
        return 0.5 * (np.abs(p + 1j * q) + np.abs(p - 1j * q))

    def plot(self, axes: np.ndarray | None = None, modes: int = 6) -> Figure:
        """:func:`ballbalancer.plot.plot_mode_shapes` of the lowest ``modes`` modes."""
        from ..plot import plot_mode_shapes

        return plot_mode_shapes(self, axes, modes)


def mode_shapes(case: Case, speed: float, state: str = "rotor") -> ModeShapes | None:
    """The modes and their shapes at ``speed`` (rad/s) about ``state`` (as
    :func:`campbell`); None about ``"balanced"`` where there is no balanced state."""
    if state not in STATES:
        raise ValueError(f"state {state!r}: must be one of {', '.join(STATES)}")
    at = case.at_speed(float(speed))
    linear = _state_matrix(at, state)
    if linear is None:
        return None
    rows, shapes = _modes_and_shapes(at, *linear, float(speed))
    order = np.argsort(rows[:, 0])
    rows, shapes = rows[order], shapes[order]
    return ModeShapes(
        case,
        state,
        float(speed),
        rows[:, 0],
        rows[:, 1],
        rows[:, 2],
        rows[:, 3],
        rows[:, 4],
        shapes,
    )

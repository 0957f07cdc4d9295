r"""Equilibria of balls that touch: complementarity, chains as rigid clusters, and stability on
the reduced coordinates.

With contact (``ball_radius``) an equilibrium satisfies, for every neighbouring pair k
(:mod:`._contact`), the complementarity conditions of a unilateral constraint

    f(q, 0) + W λ = 0,   g(q) ≥ 0,   λ ≥ 0,   λ_k g_k = 0

(f = −(steady residual), W the gap gradients, λ the generalised contact forces).  The pairs
with λ_k > 0 close the balls into *chains*: consecutive balls at exactly δ of each other,
moving as one rigid cluster.  Every chain configuration of a plane is a cyclic composition
of its n balls into chain sizes (s_1, …, s_c), taken up to rotation (the balls of a plane
are interchangeable); the configuration with every s = 1 is the free one, solved by the
point-mass search and kept where no two balls overlap.

For each configuration the coordinates reduce to z = (rotor, one angle θ_a per chain):
q = T z + b with β = θ_a + p δ for the p-th ball of chain a.  The reduced equations Tᵀ f = 0
(the contact forces are internal to the chains: Tᵀ W = 0) are solved by damped Newton from
a lattice of starts; the chain forces follow ball by ball, λ_p = λ_{p−1} + f_{b_p}, and a
solution is an equilibrium only with every λ ≥ 0 and every gap between chains ≥ 0.

Stability is that of the constrained linearisation (the chains held rigid):
Tᵀ M T z̈ = Tᵀ (∂f/∂q) T z + Tᵀ (∂f/∂q̇) T ż, q̈ = 0 at rest so ∂M/∂q drops out.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from ..case import Case
from ..compiled import CompiledModel
from ._scales import Scales
from ._stability import Stability, classify

__all__ = [
    "ContactState",
    "chain_configurations",
    "contact_state_at",
    "contact_states",
    "free_state_gaps",
]

_START_PHASES = 6  # rotations of the chain lattice tried per configuration
_MAX_CONFIGURATIONS = 4096  # across planes; beyond it the search says it was cut short
_FORCE_TOLERANCE = 1e-9  # |λ| below this × the ball force scale counts as zero
_GAP_TOLERANCE = 1e-9  # rad


class ContactState(NamedTuple):
    """A contact equilibrium: coordinates, how many starts found it, the touching pairs
    (``((plane, ball), (plane, ball))``, 1-based, in the order of ``coordinates``), their
    normal forces (N), the reduced stability and residual, and degeneracy."""

    coordinates: np.ndarray
    basin_starts: int
    contacts: tuple[tuple[tuple[int, int], tuple[int, int]], ...]
    contact_forces: np.ndarray
    stability: Stability
    residual: float
    degenerate: bool


def chain_configurations(n: int) -> list[tuple[int, ...]]:
    """The cyclic compositions of n balls into chain sizes, up to rotation, without the
    free one (every size 1); e.g. n = 3: (1, 2) and (3,)."""
    found: dict[tuple[int, ...], None] = {}
    for cuts in itertools.product((0, 1), repeat=n - 1):
        sizes, size = [], 1
        for cut in cuts:
            if cut:
                sizes.append(size)
                size = 1
            else:
                size += 1
        sizes.append(size)
        canon = min(tuple(sizes[i:] + sizes[:i]) for i in range(len(sizes)))
        if any(s > 1 for s in canon):
            found.setdefault(canon)
    return list(found)


def free_state_gaps(case: Case, q: np.ndarray) -> np.ndarray:
    """The gaps (rad) between neighbours, in sorted order, of every plane with contact at
    coordinates q (β sorted within each plane, as the point-mass search gives them)."""
    gaps: list[float] = []
    start = 5
    for plane in case.planes:
        angles = np.sort(np.mod(q[start : start + plane.balls], 2 * math.pi))
        start += plane.balls
        if plane.contact:
            spacing = np.diff(np.concatenate([angles, [angles[0] + 2 * math.pi]]))
            gaps.extend(spacing - plane.contact_angle)
    return np.array(gaps)


@dataclass(frozen=True)
class _Reduction:
    """q = T z + b for one chain configuration, and its chains (coordinate indices)."""

    matrix: np.ndarray
    offset: np.ndarray
    chains: tuple[tuple[int, ...], ...]
    chain_plane: tuple[int, ...]

    def coordinates(self, z: np.ndarray) -> np.ndarray:
        return self.matrix @ z + self.offset


def _reduction(case: Case, sizes_per_plane: tuple[tuple[int, ...], ...]) -> _Reduction:
    size = case.layout.size
    columns = 5 + sum(len(sizes) for sizes in sizes_per_plane)
    matrix = np.zeros((size, columns))
    matrix[:5, :5] = np.eye(5)
    offset = np.zeros(size)
    chains, chain_plane = [], []
    start, column = 5, 5
    for j, (plane, sizes) in enumerate(zip(case.planes, sizes_per_plane, strict=True)):
        delta = plane.contact_angle if plane.contact else 0.0
        ball = start
        for s in sizes:
            members = tuple(range(ball, ball + s))
            for p, index in enumerate(members):
                matrix[index, column] = 1.0
                offset[index] = p * delta
            chains.append(members)
            chain_plane.append(j)
            ball += s
            column += 1
        start += plane.balls
    return _Reduction(matrix, offset, tuple(chains), tuple(chain_plane))


def _starts(case: Case, reduction: _Reduction) -> list[np.ndarray]:
    """Chain centres spread evenly round each plane, at several rotations; rotor at rest."""
    starts = []
    for phase in range(_START_PHASES):
        z = np.zeros(reduction.matrix.shape[1])
        for j, plane in enumerate(case.planes):
            mine = [a for a, p in enumerate(reduction.chain_plane) if p == j]
            delta = plane.contact_angle if plane.contact else 0.0
            for rank, a in enumerate(mine):
                centre = 2 * math.pi * (phase / _START_PHASES + rank / len(mine)) + 0.1 * (j + 1)
                z[5 + a] = centre - 0.5 * (len(reduction.chains[a]) - 1) * delta
        starts.append(z)
    return starts


def _newton(
    model: CompiledModel,
    params: np.ndarray,
    reduction: _Reduction,
    z: np.ndarray,
    scales: Scales,
    tolerance: float,
    iterations: int,
) -> tuple[np.ndarray, float] | None:
    """Damped Newton on the reduced equations Tᵀ r(T z + b) = 0 (scaled); None if it did
    not converge."""
    t = reduction.matrix
    row_scale = np.abs(t.T) @ scales.residual / np.maximum(np.abs(t.T).sum(axis=1), 1.0)
    var_scale = np.concatenate([scales.variable[:5], np.ones(t.shape[1] - 5)])

    def scaled(z: np.ndarray) -> np.ndarray:
        return t.T @ model.residual(reduction.coordinates(z), params) / row_scale

    value = scaled(z)
    for _ in range(iterations):
        norm = float(np.abs(value).max())
        if norm <= tolerance:
            return z, norm
        jac = t.T @ model.jacobian(reduction.coordinates(z), params) @ t / row_scale[:, None]
        try:
            step = np.linalg.solve(jac, -value)
        except np.linalg.LinAlgError:
            step = np.linalg.lstsq(jac, -value, rcond=None)[0]
        largest = float(np.abs(step / var_scale).max())
        if largest > 0.5:
            step *= 0.5 / largest
        for _ in range(12):
            trial = scaled(z + step)
            if np.all(np.isfinite(trial)) and np.abs(trial).max() < norm:
                break
            step *= 0.5
        else:
            return None
        z, value = z + step, trial
    norm = float(np.abs(value).max())
    return (z, norm) if norm <= tolerance else None


def _chain_forces(residual: np.ndarray, reduction: _Reduction) -> list[np.ndarray]:
    """λ along each chain (N·m), from its first ball: λ_p = λ_{p−1} + f_{b_p}, f = −r."""
    return [np.cumsum(-residual[list(chain)])[:-1] for chain in reduction.chains]


def _reduced_stability(
    model: CompiledModel, params: np.ndarray, q: np.ndarray, t: np.ndarray
) -> Stability:
    size = len(q)
    mass = model.mass_matrix(q, params)
    stiffness = -model.jacobian(q, params)  # ∂f/∂q at rest
    damping = mass @ model.state_matrix(np.concatenate([q, np.zeros(size)]), params)[size:, size:]
    m_r, k_r, c_r = (t.T @ a @ t for a in (mass, stiffness, damping))
    width = t.shape[1]
    state = np.zeros((2 * width, 2 * width))
    state[:width, width:] = np.eye(width)
    state[width:, :width] = np.linalg.solve(m_r, k_r)
    state[width:, width:] = np.linalg.solve(m_r, c_r)
    return classify(np.linalg.eigvals(state))


def contact_states(
    case: Case,
    model: CompiledModel,
    params: np.ndarray,
    scales: Scales,
    tolerance: float,
    iterations: int,
    max_tilt: float,
) -> tuple[list[ContactState], int, bool]:
    """Every chain equilibrium found: the states, the number of starts, and whether the
    configurations were cut short (more than the limit across planes)."""
    per_plane = [
        [*chain_configurations(plane.balls), (1,) * plane.balls]
        if plane.contact
        else [(1,) * plane.balls]
        for plane in case.planes
    ]
    combos = [
        c for c in itertools.product(*per_plane) if any(any(s > 1 for s in sizes) for sizes in c)
    ]
    truncated = len(combos) > _MAX_CONFIGURATIONS
    force_scale = float(scales.residual[5]) if len(scales.residual) > 5 else 1.0
    found: list[ContactState] = []
    starts = 0
    for combo in combos[:_MAX_CONFIGURATIONS]:
        reduction = _reduction(case, combo)
        for z0 in _starts(case, reduction):
            starts += 1
            solved = _newton(model, params, reduction, z0, scales, tolerance, iterations)
            if solved is None:
                continue
            z, norm = solved
            q = reduction.coordinates(z)
            if np.any(np.abs(q[3:5]) > max_tilt):
                continue
            state = _accept(case, model, params, q, reduction, force_scale, norm)
            if state is not None:
                found = _merge(found, state, scales)
    return found, starts, truncated


def _accept(
    case: Case,
    model: CompiledModel,
    params: np.ndarray,
    q: np.ndarray,
    reduction: _Reduction,
    force_scale: float,
    norm: float,
) -> ContactState | None:
    """The contact equilibrium at q, or None if a chain pulls (λ < 0) or balls overlap."""
    residual = model.residual(q, params)
    forces = _chain_forces(residual, reduction)
    lowest = min((float(f.min()) for f in forces if len(f)), default=math.inf)
    if lowest < -_FORCE_TOLERANCE * force_scale:
        return None
    wrapped = q.copy()
    wrapped[5:] = np.mod(q[5:], 2 * math.pi)
    if free_state_gaps(case, wrapped).min(initial=math.inf) < -_GAP_TOLERANCE:
        return None
    contacts, normal = [], []
    for chain, plane_index, lam in zip(
        reduction.chains, reduction.chain_plane, forces, strict=True
    ):
        plane = case.planes[plane_index]
        first = 5 + sum(p.balls for p in case.planes[:plane_index])
        scale = plane.track_radius * math.cos(0.5 * plane.contact_angle) if plane.contact else 1
        for a, b, value in zip(chain[:-1], chain[1:], lam, strict=True):
            contacts.append(((plane_index + 1, a - first + 1), (plane_index + 1, b - first + 1)))
            normal.append(max(float(value), 0.0) / scale)
    stability = _reduced_stability(model, params, q, reduction.matrix)
    loose = lowest <= _FORCE_TOLERANCE * force_scale  # a chain held by no force
    if loose and stability.label == "stable":  # stability needs every λ > 0
        stability = replace(stability, label="marginal")
    return ContactState(
        coordinates=wrapped,
        basin_starts=1,
        contacts=tuple(contacts),
        contact_forces=np.array(normal),
        stability=stability,
        residual=norm,
        degenerate=loose,
    )


def _merge(found: list[ContactState], state: ContactState, scales: Scales) -> list[ContactState]:
    """Add ``state`` unless it is one already found: the same rotor state and the same ball
    positions to 1e-6 (sorted: the labels of a plane are interchangeable)."""
    mine = _sorted_balls(state.coordinates)
    for k, other in enumerate(found):
        rotor = np.abs(other.coordinates[:5] - state.coordinates[:5]) / scales.variable[:5]
        turn = np.abs(_sorted_balls(other.coordinates) - mine)
        angles = np.minimum(turn, 2 * math.pi - turn)
        if max(rotor.max(), angles.max(initial=0.0)) <= 1e-6:
            found[k] = other._replace(basin_starts=other.basin_starts + 1)
            return found
    return [*found, state]


def _sorted_balls(q: np.ndarray) -> np.ndarray:
    return np.sort(np.mod(q[5:], 2 * math.pi))


def contact_state_at(
    case: Case,
    model: CompiledModel,
    params: np.ndarray,
    q: np.ndarray,
    scales: Scales,
    tolerance: float = 1e-10,
) -> ContactState | None:
    """The contact equilibrium nearest coordinates q (e.g. where a transient came to rest):
    the chains are the balls touching at q (gap ≤ 1e-9 rad), polished by the reduced Newton
    solve; None if it does not converge or is no equilibrium (a chain pulls, balls
    overlap).  Balls in order of their angles within each plane."""
    sizes = []
    start = 5
    ordered = q.copy()
    for plane in case.planes:
        angles = np.mod(q[start : start + plane.balls], 2 * math.pi)
        order = np.argsort(angles, kind="stable")
        angles = angles[order]
        if plane.contact:
            gaps = (
                np.diff(np.concatenate([angles, [angles[0] + 2 * math.pi]])) - plane.contact_angle
            )
            open_after = np.flatnonzero(gaps > 1e-9)
            if len(open_after) == 0:
                return None  # a closed ring of balls
            first = (open_after[-1] + 1) % plane.balls  # a chain starts after an open gap
            order = np.roll(order, -first)
            angles = np.mod(q[start : start + plane.balls][order], 2 * math.pi)
            touching = np.mod(np.diff(angles), 2 * math.pi) - plane.contact_angle <= 1e-9
            chain_sizes, size = [], 1
            for closed in touching:
                if closed:
                    size += 1
                else:
                    chain_sizes.append(size)
                    size = 1
            chain_sizes.append(size)
            sizes.append(tuple(chain_sizes))
        else:
            sizes.append((1,) * plane.balls)
        angles = q[start : start + plane.balls][order]
        steps = np.mod(np.diff(angles), 2 * math.pi)  # counter-clockwise: no wrap inside
        ordered[start : start + plane.balls] = angles[0] + np.concatenate([[0.0], np.cumsum(steps)])
        start += plane.balls
    reduction = _reduction(case, tuple(sizes))
    z0 = np.linalg.lstsq(reduction.matrix, ordered - reduction.offset, rcond=None)[0]
    solved = _newton(model, params, reduction, z0, scales, tolerance, 50)
    if solved is None:
        return None
    z, norm = solved
    force_scale = float(scales.residual[5]) if len(scales.residual) > 5 else 1.0
    return _accept(case, model, params, reduction.coordinates(z), reduction, force_scale, norm)

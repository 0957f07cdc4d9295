r"""Every equilibrium of a case, with its stability: :func:`find_equilibria`.

The steady states solve the 5+n equations E(q) = 0 (Appendix 13a–f).  The search uses
their structure:

1. **Ball angles live on an n-torus, labels are interchangeable.**  Starts form a lattice
   on the torus reduced by ball permutations (``β_1 ≤ … ≤ β_n``: ``C(G+n−1, n)`` points for
   G per angle instead of ``Gⁿ``), deterministic, sized to the largest possible number of
   equilibria, C(n+3, 3) (:class:`SearchOptions`).
2. **The rotor follows the balls almost linearly.**  From each start the five rotor
   coordinates are first solved with the balls held (three Newton steps on the 5×5 block),
   then the whole system by damped Newton with the exact Jacobian (compiled kernels,
   backtracking on the scaled residual).
3. **De-duplication modulo 2π and ball permutations**: β wrapped to [0, 2π) and sorted.
4. **Degeneracy**: the singular-value ratio of the scaled Jacobian marks folds, capacity
   limits (both balls together at m ε = n m_b R) and continua (θ = 0, n ≥ 3: the balanced
   states form an (n−2)-dimensional family, reported once with ``family_size``).
5. **Stability**: eigenvalues of the 2(5+n) linearised equations of motion (Eqs. of
   ``model``: ``A = [[0, I], [−M⁻¹ ∂E/∂q, M⁻¹ G]]``), see :mod:`._stability`.

Completeness is checked in the tests against a brute-force multi-start hybrid-Powell
search on random cases (none missed).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import replace
from functools import lru_cache

import numpy as np

from .._status import RESULTS, NewtonStatus
from ..case import Case
from ..compiled import CompiledModel, NewtonSettings, compile_model
from ._contact import has_contact
from ._contact_equilibria import contact_states, free_state_gaps
from ._equilibrium_set import Equilibrium, EquilibriumSet, SearchOptions
from ._scales import Scales, scales_of
from ._stability import Stability, classify, classify_transverse

__all__ = [
    "balance_stations",
    "canonical_states",
    "cluster_roots",
    "find_equilibria",
    "follow_equilibrium",
    "is_balanced",
    "lattice_starts",
    "scaled_distances",
    "station_whirl",
    "tilt_angle",
]

# The lattice is shifted off the symmetric angles (0, π/2, …) where Jacobians of the
# planar limit are exactly singular; the golden-ratio fraction avoids any resonance.
_LATTICE_SHIFT = 0.5 * (math.sqrt(5.0) - 1.0)
_SAME_POINT = 1e-7  # scaled distance under which two roots are one
#: The largest scaled residual of a root that is listed as an equilibrium.
ACCEPTED_RESIDUAL = 1e-8


@lru_cache(maxsize=32)
def _lattice(planes: tuple[int, ...], max_starts: int) -> np.ndarray:
    starts = lattice_starts(planes, max_starts)
    starts.setflags(write=False)
    return starts


def lattice_starts(planes: tuple[int, ...] | int, max_starts: int) -> np.ndarray:
    """Starting states: rotor at rest, each plane's balls on a permutation-reduced torus
    lattice (balls of one plane are interchangeable; planes are not), the planes' lattices
    combined; at most ``max_starts`` rows (one row, the rotor at rest, without balls)."""
    planes = (planes,) if isinstance(planes, int) else tuple(planes)
    if not planes:
        return np.zeros((1, 5))

    def size(per_angle: int) -> int:
        return math.prod(math.comb(per_angle + n, n) for n in planes)

    per_angle = 2
    while size(per_angle) <= max_starts:
        per_angle += 1
    angles = 2.0 * math.pi * (np.arange(per_angle) + _LATTICE_SHIFT) / per_angle
    per_plane = [list(itertools.combinations_with_replacement(range(per_angle), n)) for n in planes]
    combos = np.array([sum(parts, ()) for parts in itertools.product(*per_plane)])
    starts = np.zeros((len(combos), 5 + sum(planes)))
    starts[:, 5:] = angles[combos]
    return starts


def canonical_states(states: np.ndarray, planes: tuple[int, ...] | None = None) -> np.ndarray:
    """Rows of ``states`` with the ball angles wrapped to [0, 2π) and sorted within each
    plane (``planes``: balls per plane; default one plane): one form per equilibrium."""
    out = states.copy()
    betas = np.mod(out[:, 5:], 2.0 * math.pi)
    betas[betas > 2.0 * math.pi - 1e-10] = 0.0
    start = 0
    for n in planes if planes is not None else (betas.shape[1],):
        betas[:, start : start + n] = np.sort(betas[:, start : start + n], axis=1)
        start += n
    out[:, 5:] = betas
    return out


def scaled_distances(states: np.ndarray, point: np.ndarray, scales: Scales) -> np.ndarray:
    """Scaled max-norm distance of each row of ``states`` to ``point`` (β modulo 2π)."""
    rotor = np.abs(states[:, :5] - point[:5]) / scales.variable[:5]
    turn = np.abs(states[:, 5:] - point[5:])
    angles = np.minimum(turn, 2.0 * math.pi - turn)
    return np.maximum(rotor.max(axis=1), angles.max(axis=1, initial=0.0))


def cluster_roots(states: np.ndarray, scales: Scales) -> list[tuple[np.ndarray, int]]:
    """Distinct points of ``states`` (canonical), with how many rows fell on each."""
    remaining = states
    clusters = []
    while len(remaining):
        near = scaled_distances(remaining, remaining[0], scales) <= _SAME_POINT
        clusters.append((remaining[0], int(near.sum())))
        remaining = remaining[~near]
    return clusters


def _describe_all(
    roots: list[tuple[np.ndarray, int]],
    model: CompiledModel,
    params: np.ndarray,
    case: Case,
    scales: Scales,
    options: SearchOptions,
) -> list[Equilibrium]:
    """Stability, residual, degeneracy and d_i of every root, in batched calls."""
    if not roots:
        return []
    states = np.array([q for q, _ in roots])
    described = model.describe(states, params)
    if described is None:
        raise FloatingPointError("mass matrix not positive definite at an equilibrium")
    spectra = np.linalg.eigvals(described.state_matrices)
    scaled = described.jacobians / scales.residual[None, :, None] * scales.variable[None, None, :]
    singular = np.linalg.svd(scaled, compute_uv=False)
    residuals = np.max(np.abs(described.values) / scales.residual, axis=1)
    distances = described.distances
    found = []
    for k, (q, basin) in enumerate(roots):
        whirl = float(math.hypot(q[0], q[1]))
        found.append(
            Equilibrium(
                coordinates=q,
                stability=classify(spectra[k]),
                whirl_radius=whirl,
                tilt=tilt_angle(q),
                d=distances[k],
                residual=float(residuals[k]),
                degenerate=bool(singular[k, -1] <= options.degenerate_tolerance * singular[k, 0]),
                balanced=is_balanced(case, q, options.balanced_tolerance, scales.length),
                basin_starts=basin,
                planes=case.layout.planes,
            )
        )
    return found


def _with_contact(
    found: list[Equilibrium],
    case: Case,
    model: CompiledModel,
    params: np.ndarray,
    scales: Scales,
    options: SearchOptions,
) -> tuple[list[Equilibrium], int, bool]:
    """The point-mass equilibria whose balls do not overlap (no contact force), and every
    chain equilibrium (:func:`._contact_equilibria.contact_states`)."""
    free = [
        replace(e, contacts=(), contact_forces=np.zeros(0))
        for e in found
        if free_state_gaps(case, e.coordinates).min(initial=math.inf) >= -1e-9
    ]
    states, starts, cut_short = contact_states(
        case, model, params, scales, options.tolerance, options.max_iterations, options.max_tilt
    )
    roots = [(s.coordinates, s.basin_starts) for s in states]
    chained = [
        replace(
            e,
            stability=s.stability,
            residual=s.residual,
            degenerate=s.degenerate,
            contacts=s.contacts,
            contact_forces=s.contact_forces,
        )
        for e, s in zip(
            _describe_all(roots, model, params, case, scales, options), states, strict=True
        )
    ]
    return free + _merge_families(chained, scales), starts, cut_short


def balance_stations(case: Case) -> tuple[float, ...]:
    """Axial stations (from C) whose whirl decides ``balanced``: C for the paper's layouts;
    with several planes or couple unbalance also every plane's station, so a state with the
    centre still but the axis tilted is not called balanced."""
    layout = case.layout
    if layout.is_single:
        return (0.0,)
    return (0.0, *(plane.axial_offset for plane in case.planes))


def is_balanced(case: Case, q: np.ndarray, tolerance: float, length: float) -> bool:
    """Whether coordinates q are balanced: the whirl at every :func:`balance_stations`
    station at most ``tolerance`` × ε (or × ``length``, the case's length scale, where
    ε = 0)."""
    reference = case.rotor.eccentricity if case.rotor.eccentricity > 0 else length
    return station_whirl(case, q) <= tolerance * reference


def station_whirl(case: Case, q: np.ndarray) -> float:
    """The largest whirl radius of the rotor axis over the case's
    :func:`balance_stations` at coordinates q (m)."""
    return max(_station_whirl(q, z) for z in balance_stations(case))


def tilt_angle(q: np.ndarray) -> float:
    """The angle between the rotor's axis and the spin axis at coordinates q (rad):
    arccos(cos γ₁ cos γ₂)."""
    return float(math.acos(min(1.0, math.cos(q[3]) * math.cos(q[4]))))


def _station_whirl(q: np.ndarray, station: float) -> float:
    """Whirl radius of the rotor axis at ``station``: the x, y of C + station · n."""
    x = q[0] + station * math.sin(q[4])
    y = q[1] - station * math.sin(q[3]) * math.cos(q[4])
    return math.hypot(x, y)


def _newton_settings(scales: Scales, options: SearchOptions) -> NewtonSettings:
    return NewtonSettings(
        scales.residual,
        scales.variable,
        options.tolerance,
        options.max_iterations,
        options.max_step,
    )


def _zero_modes(e: Equilibrium) -> int:
    return int(np.sum(np.abs(e.stability.eigenvalues) <= e.stability.tolerance))


def _merge_families(found: list[Equilibrium], scales: Scales) -> list[Equilibrium]:
    """Degenerate roots with one rotor state are points of one continuum: keep one."""
    kept: list[Equilibrium] = []
    for eq in sorted(found, key=lambda e: -e.basin_starts):
        if eq.degenerate:
            for k, other in enumerate(kept):
                same_rotor = (
                    np.abs(eq.coordinates[:5] - other.coordinates[:5]) / scales.variable[:5]
                )
                if other.degenerate and same_rotor.max() <= 1e-6:
                    # shown by its most generic member: the fewest zero eigenvalues (a
                    # point where balls line up has more than the family's dimension)
                    shown = eq if _zero_modes(eq) < _zero_modes(other) else other
                    kept[k] = replace(
                        shown,
                        family_size=other.family_size + 1,
                        basin_starts=other.basin_starts + eq.basin_starts,
                    )
                    break
            else:
                kept.append(eq)
        else:
            kept.append(eq)
    # a continuum (several roots, one rotor state): judged transverse to the family
    return [
        replace(e, stability=classify_transverse(e.stability.eigenvalues))
        if e.family_size > 1
        else e
        for e in kept
    ]


_ORDER = {"stable": 0, "marginal": 1, "unstable": 2}


def find_equilibria(case: Case, *, options: SearchOptions | None = None) -> EquilibriumSet:
    """Find every equilibrium of ``case`` and its stability.

    Parameters
    ----------
    case
        The rotor, supports, balancer and speed (torsional damping frame from the case).
    options
        Search settings, :class:`SearchOptions` (defaults suit any n).

    Returns
    -------
    EquilibriumSet
        Distinct equilibria, stable first; ``status``/``message`` say how the search went.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> found = find_equilibria(reference_case())
    >>> found.status.name, len(found.stable)
    ('successful', 1)
    >>> bool(found.stable[0].balanced), float(found.stable[0].residual) < 1e-10
    (True, True)
    """
    options = options or SearchOptions()
    started = time.perf_counter()
    layout = case.layout
    if layout.periodic:
        return _no_steady_states(case, options)
    model = compile_model(layout)
    params = case.parameter_vector()
    scales = scales_of(case)
    starts = _lattice(layout.planes, options.starts_for(layout.planes))
    count = len(starts)
    settings = _newton_settings(scales, options)
    results = model.newton_starts(starts, params, settings)
    states = results.states
    converged = results.status == NewtonStatus.CONVERGED
    inside = np.all(np.abs(states[:, 3:5]) <= options.max_tilt, axis=1)
    roots = canonical_states(states[converged & inside], layout.planes)
    described = _describe_all(cluster_roots(roots, scales), model, params, case, scales, options)
    # Newton can stop on its step size at a point that is no root (ill-conditioned cases:
    # 1 rad/s on supports of 4e11 N/m left a scaled residual of 1.6e-6): not an equilibrium
    found = [e for e in described if e.residual <= ACCEPTED_RESIDUAL]
    n_rejected = len(described) - len(found)
    found = _merge_families(found, scales)
    cut_short = False
    if has_contact(case):  # balls that touch: drop overlapping states, add the chains
        found, chain_starts, cut_short = _with_contact(found, case, model, params, scales, options)
        count += chain_starts
    found.sort(key=lambda e: (_ORDER[e.stability.label], e.whirl_radius, tuple(e.beta)))
    n_converged = int(converged.sum())
    n_outside = int((converged & ~inside).sum())
    n_failed = count - n_converged
    lattice_failed = len(starts) - n_converged + n_rejected  # (chains fail by design)
    if not found and lattice_failed:
        status = RESULTS.search_failed
        message = (
            f"no equilibrium found: {lattice_failed} of {len(starts)} starts did not "
            f"converge, {n_outside} converged outside |γ| ≤ {options.max_tilt:.3g} rad; "
            "equilibria may exist that the search missed (simulate to see the motion)"
        )
    elif not found:
        status = RESULTS.no_equilibrium
        message = (
            f"every one of {count} starts converged, but none to an equilibrium inside the "
            f"domain |γ| ≤ {options.max_tilt:.3g} rad (or with balls apart)"
        )
    else:
        status = RESULTS.partial if lattice_failed else RESULTS.successful
        n_stable = sum(e.stability.label == "stable" for e in found)
        message = (
            f"{len(found)} equilibria ({n_stable} stable) from {count} starts; "
            f"{n_failed} starts did not converge, {n_outside} converged outside |γ| ≤ "
            f"{options.max_tilt:.3g} rad"
        )
        if n_rejected:
            message += (
                f"; {n_rejected} Newton ends rejected (scaled residual above {ACCEPTED_RESIDUAL:g})"
            )
        if has_contact(case):
            n_chains = sum(bool(e.contacts) for e in found)
            message += f"; {n_chains} with touching balls (chains)"
        if cut_short:
            status = RESULTS.partial
            message += "; too many chain configurations: only the first were searched"
    return EquilibriumSet(
        case=case,
        options=options,
        equilibria=tuple(found),
        status=status,
        message=message,
        n_starts=count,
        n_converged=n_converged,
        n_outside_domain=n_outside,
        n_failed=n_failed,
        iterations=int(results.iterations.sum()),
        wall_time=time.perf_counter() - started,
    )


def _no_steady_states(case: Case, options: SearchOptions) -> EquilibriumSet:
    """The answer for a time-periodic layout: no equilibrium to look for."""
    return EquilibriumSet(
        case=case,
        options=options,
        equilibria=(),
        status=RESULTS.time_periodic,
        message=(
            f"{RESULTS.time_periodic.value}; layout {case.layout.key}: its periodic steady "
            "states are `steady`'s (ballbalancer.transient.steady_states), its motion "
            "`simulate`'s"
        ),
        n_starts=0,
        n_converged=0,
        n_outside_domain=0,
        n_failed=0,
        iterations=0,
        wall_time=0.0,
    )


def follow_equilibrium(
    case: Case, start: np.ndarray, *, options: SearchOptions | None = None
) -> tuple[np.ndarray, Stability] | None:
    """Newton from ``start`` (an equilibrium of a nearby case, e.g. at the last speed of a
    grid) on ``case``'s equations, with the search's settings: the root and its stability,
    or None where Newton does not converge to a root :func:`find_equilibria` would list
    (residual, tilt).  One start, so it finds that equilibrium only, not every one; not for
    cases whose balls touch (their equilibria are :func:`find_equilibria`'s chains)."""
    if has_contact(case) or case.layout.periodic:
        raise ValueError("follow_equilibrium: not for balls in contact or time-periodic cases")
    options = options or SearchOptions()
    scales = scales_of(case)
    settings = _newton_settings(scales, options)
    model, params = compile_model(case.layout), case.parameter_vector()
    result = model.newton_starts(np.asarray(start, dtype=float)[None, :], params, settings)
    q = result.states[0]
    if result.status[0] != NewtonStatus.CONVERGED or result.residuals[0] > ACCEPTED_RESIDUAL:
        return None
    if np.any(np.abs(q[3:5]) > options.max_tilt):
        return None
    return q, classify(np.linalg.eigvals(model.equilibrium_state_matrix(q, params)))

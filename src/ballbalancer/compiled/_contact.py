r"""Ball–ball contact on a track, compiled: unilateral constraints between neighbouring balls
of one plane, resolved event by event (the linear-complementarity formulation of rigid
multibody contact, Pfeiffer & Glocker, *Multibody Dynamics with Unilateral Contacts*, Wiley
1996, ch. 5–6).

Balls i and j that are neighbours on a track of radius R touch when their centres are 2r
apart, i.e. when β_j − β_i = δ = 2 arcsin(r/R).  The gap of pair k of a
:class:`~._integration.ContactSet` is the angle

    g_k = q[j_k] − q[i_k] − offset_k ≥ 0,        offset_k = δ − 2π m_k (m_k: its winding),

linear in q with the constant gradient w_k (+1 at j_k, −1 at i_k); the contact force is
W λ, λ ≥ 0 the generalised force (N·m; the normal force is λ / (R cos(δ/2))).

* **Closed contacts** (g = 0, ġ = 0) take part in every right-hand side: λ solves the
  acceleration-level problem g̈ = wᵀM⁻¹(f + Wλ) ≥ 0, λ ≥ 0, λ·g̈ = 0.  Touching balls
  therefore move as a rigid chain while pressed together and part when λ would have to
  pull.  A Runge–Kutta step keeps linear invariants, so a pressed chain keeps g = 0 to
  round-off.
* **Impacts**: when an open gap closes, Newton's law of restitution at every touching
  contact (g ≤ ``gap_tolerance``) that approaches or rests, M Δu = W Λ with
      w = u⁺ + e u⁻ ≥ 0,  Λ ≥ 0,  Λ·w = 0
  (u = Wᵀq̇ the gap rates).  With e = 1 the kinetic energy ½ q̇ᵀM q̇ is exactly conserved:
  ΔT = ½ Σ Λ_k (u⁺_k + u⁻_k) and each term vanishes.  The impact is repeated while some
  touching pair still approaches (a sequence of impacts along a chain).  An approach slower
  than ``capture_speed`` is plastic (e = 0): the pair closes, which ends the geometric
  series of ever smaller bounces of e < 1 (Zeno) in finitely many impacts.

The complementarity problems are small (one row per touching pair) with a positive-definite
matrix WᵀM⁻¹W; Murty's least-index principal pivoting solves them exactly, in finitely many
pivots for such matrices (Murty, *Linear Complementarity*, 1988, §4.2).
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from ._linalg import cholesky_factor, cholesky_substitute

__all__ = [
    "EVENT_CAPTURES",
    "EVENT_FAILURES",
    "EVENT_IMPACTS",
    "EVENT_RELEASES",
    "EVENT_SLOTS",
    "add_contact_forces",
    "close_resting",
    "closed_rows",
    "count_closed",
    "earliest_impact",
    "open_gap_negative",
    "pair_gap",
    "release_contacts",
    "resolve_impact",
    "solve_lcp",
    "touching_open",
]

#: Slots of ``ContactSet.events``: impacts resolved, pairs closed (plastic or pressed),
#: pairs released, failed complementarity solves.
EVENT_IMPACTS = 0
EVENT_CAPTURES = 1
EVENT_RELEASES = 2
EVENT_FAILURES = 3
EVENT_SLOTS = 4

_MAX_PIVOTS = 4096
_MAX_SEQUENCE = 200  # impacts along a chain within one event
_SAMPLES = 16  # gap samples per step in the search for an impact


@jit(internal=True)
def pair_gap(contact, k, q):
    """The gap g_k (rad) of pair k at coordinates ``q`` (the first len(q) entries used)."""
    return q[contact.second[k]] - q[contact.first[k]] - contact.offsets[k]


@jit(internal=True)
def _pair_rate(contact, k, y, size):
    """ġ_k in the state y = (q, q̇) of ``size`` coordinates."""
    return y[size + contact.second[k]] - y[size + contact.first[k]]


@jit(internal=True)
def count_closed(contact):
    total = 0
    for k in range(contact.closed.shape[0]):
        if contact.closed[k]:
            total += 1
    return total


@jit(internal=True)
def closed_rows(contact):
    """The indices of the closed pairs."""
    rows = np.empty(count_closed(contact), np.int64)
    m = 0
    for k in range(contact.closed.shape[0]):
        if contact.closed[k]:
            rows[m] = k
            m += 1
    return rows


@jit
def solve_lcp(matrix, vector, z, w):
    """z ≥ 0 with w = matrix·z + vector ≥ 0 and zᵀw = 0, for a P-matrix ``matrix`` (Murty's
    least-index principal pivoting).  On return z and w hold the solution, with z = 0 off
    the final basis and w = 0 on it exactly; False if a principal block was not positive
    definite or the pivot limit was reached."""
    m = vector.shape[0]
    basis = np.zeros(m, np.bool_)
    scale = 1e-300
    for i in range(m):
        scale = max(scale, abs(vector[i]))
    tolerance = 1e-13 * scale
    for _ in range(_MAX_PIVOTS):
        size = 0
        for i in range(m):
            if basis[i]:
                size += 1
        index = np.empty(size, np.int64)
        size = 0
        for i in range(m):
            z[i] = 0.0
            if basis[i]:
                index[size] = i
                size += 1
        if size:
            block = np.empty((size, size))
            factor = np.empty((size, size))
            right = np.empty(size)
            solution = np.empty(size)
            for a in range(size):
                right[a] = -vector[index[a]]
                for b in range(size):
                    block[a, b] = matrix[index[a], index[b]]
            if not cholesky_factor(block, factor):
                return False
            cholesky_substitute(factor, right, solution)
            for a in range(size):
                z[index[a]] = solution[a]
        pivot = -1
        for i in range(m):
            value = vector[i]
            for j in range(m):
                value += matrix[i, j] * z[j]
            w[i] = 0.0 if basis[i] else value
            if pivot < 0 and ((basis[i] and z[i] < -tolerance) or (w[i] < -tolerance)):
                pivot = i
        if pivot < 0:
            for i in range(m):
                z[i] = max(z[i], 0.0)
                w[i] = max(w[i], 0.0)
            return True
        basis[pivot] = not basis[pivot]
    return False


@jit(internal=True)
def _response(contact, rows, factor, columns):
    """M⁻¹ w_k for the pairs ``rows`` into the columns of ``columns``, and the Delassus
    matrix WᵀM⁻¹W of those pairs; ``factor``: M's Cholesky factor."""
    size = factor.shape[0]
    m = rows.shape[0]
    unit = np.zeros(size)
    column = np.empty(size)
    for a in range(m):
        k = rows[a]
        unit[contact.second[k]] = 1.0
        unit[contact.first[k]] = -1.0
        cholesky_substitute(factor, unit, column)
        unit[contact.second[k]] = 0.0
        unit[contact.first[k]] = 0.0
        for i in range(size):
            columns[i, a] = column[i]
    delassus = np.empty((m, m))
    for a in range(m):
        k = rows[a]
        for b in range(m):
            delassus[a, b] = columns[contact.second[k], b] - columns[contact.first[k], b]
    return delassus


@jit(internal=True)
def add_contact_forces(contact, factor, acc):
    """Add M⁻¹Wλ of the closed contacts to the accelerations ``acc`` (= M⁻¹f on entry),
    λ from the acceleration-level complementarity problem; False if it has no solution."""
    rows = closed_rows(contact)
    m = rows.shape[0]
    if m == 0:
        return True
    columns = np.empty((acc.shape[0], m))
    delassus = _response(contact, rows, factor, columns)
    free = np.empty(m)
    for a in range(m):
        free[a] = acc[contact.second[rows[a]]] - acc[contact.first[rows[a]]]
    force = np.empty(m)
    slack = np.empty(m)
    if not solve_lcp(delassus, free, force, slack):
        return False
    for a in range(m):
        for i in range(acc.shape[0]):
            acc[i] += columns[i, a] * force[a]
    return True


@jit(internal=True)
def resolve_impact(contact, y, factor):
    """Newton's impact law at the touching pairs of the state y = (q, q̇) (q̇ updated in
    place), repeated while a touching pair still approaches; then the touching pairs at
    rest relative to each other are closed, the others open.  False if a complementarity
    problem has no solution or the sequence does not end."""
    size = factor.shape[0]
    pairs = contact.closed.shape[0]
    if not _rest_closed(contact, y, factor):
        return False
    for sequence in range(_MAX_SEQUENCE):
        m = 0
        approaching = False
        for k in range(pairs):
            if pair_gap(contact, k, y) <= contact.gap_tolerance:
                rate = _pair_rate(contact, k, y, size)
                if rate < contact.capture_speed:
                    m += 1
                    approaching = approaching or rate < -contact.capture_speed
        if m == 0 or (sequence > 0 and not approaching):
            break  # the first pass also stops the slow approaches of resting pairs
        rows = np.empty(m, np.int64)
        m = 0
        for k in range(pairs):
            if pair_gap(contact, k, y) <= contact.gap_tolerance:
                if _pair_rate(contact, k, y, size) < contact.capture_speed:
                    rows[m] = k
                    m += 1
        columns = np.empty((size, m))
        delassus = _response(contact, rows, factor, columns)
        target = np.empty(m)
        for a in range(m):
            rate = _pair_rate(contact, rows[a], y, size)
            bounce = contact.restitution[rows[a]] if rate < -contact.capture_speed else 0.0
            target[a] = (1.0 + bounce) * rate
        impulse = np.empty(m)
        slack = np.empty(m)
        if not solve_lcp(delassus, target, impulse, slack):
            return False
        for a in range(m):
            for i in range(size):
                y[size + i] += columns[i, a] * impulse[a]
        if approaching:
            contact.events[EVENT_IMPACTS] += 1
    else:
        return False
    close_resting(contact, y, size)
    return _rest_closed(contact, y, factor)


@jit(internal=True)
def _rest_closed(contact, y, factor):
    """Put the closed pairs of y exactly at rest in contact: the bilateral impulse
    Λ = −(WᵀM⁻¹W)⁻¹ u and the position change M⁻¹W (WᵀM⁻¹W)⁻¹ (−g), both within the
    tolerances (|g| ≤ ``gap_tolerance``, |u| ≤ ``capture_speed``, or a capture of
    :func:`earliest_impact`, whose bounces would have ended there: their speeds shrink
    geometrically).  A pressed chain then keeps g = 0 = ġ to round-off instead of drifting
    by the residual rate.  False if the pairs' Delassus matrix is singular."""
    size = factor.shape[0]
    rows = closed_rows(contact)
    m = rows.shape[0]
    if m == 0:
        return True
    columns = np.empty((size, m))
    delassus = _response(contact, rows, factor, columns)
    factor_d = np.empty((m, m))
    if not cholesky_factor(delassus, factor_d):
        return False
    rates = np.empty(m)
    gaps = np.empty(m)
    for a in range(m):
        rates[a] = -_pair_rate(contact, rows[a], y, size)
        gaps[a] = -pair_gap(contact, rows[a], y)
    impulse = np.empty(m)
    shift = np.empty(m)
    cholesky_substitute(factor_d, rates, impulse)
    cholesky_substitute(factor_d, gaps, shift)
    for a in range(m):
        for i in range(size):
            y[size + i] += columns[i, a] * impulse[a]
            y[i] += columns[i, a] * shift[a]
    return True


@jit(internal=True)
def close_resting(contact, y, size):
    """Close exactly the pairs of state y that touch and rest relative to each other; the
    others open."""
    for k in range(contact.closed.shape[0]):
        touching = pair_gap(contact, k, y) <= contact.gap_tolerance
        resting = abs(_pair_rate(contact, k, y, size)) <= contact.capture_speed
        closed = touching and resting
        if closed and not contact.closed[k]:
            contact.events[EVENT_CAPTURES] += 1
        elif contact.closed[k] and not closed:
            contact.events[EVENT_RELEASES] += 1
        contact.closed[k] = closed


@jit(internal=True)
def touching_open(contact, y, size):
    """Whether an open pair of state y touches without parting (an impact to resolve)."""
    for k in range(contact.closed.shape[0]):
        if not contact.closed[k] and pair_gap(contact, k, y) <= contact.gap_tolerance:
            if _pair_rate(contact, k, y, size) < contact.capture_speed:
                return True
    return False


@jit(internal=True)
def open_gap_negative(contact, q):
    """Whether an open pair overlaps at coordinates q (an impact inside the step)."""
    for k in range(contact.closed.shape[0]):
        if not contact.closed[k] and pair_gap(contact, k, q) < 0.0:
            return True
    return False


@jit(internal=True)
def release_contacts(contact, y, size):
    """Open the closed pairs of state y that have parted (gap or gap rate beyond the
    tolerances); True if any did."""
    released = False
    for k in range(contact.closed.shape[0]):
        if contact.closed[k]:
            parted = pair_gap(contact, k, y) > contact.gap_tolerance
            if parted or _pair_rate(contact, k, y, size) > contact.capture_speed:
                contact.closed[k] = False
                contact.events[EVENT_RELEASES] += 1
                released = True
    return released


@jit(internal=True)
def _interpolated(x, i, y_old, dense):
    """Component i of DOP853's dense output at the step fraction x (``_interpolate``'s
    arithmetic, for one component)."""
    rows = dense.shape[0]
    value = 0.0
    for k in range(rows):
        value += dense[rows - 1 - k, i]
        value *= x if k % 2 == 0 else 1.0 - x
    return value + y_old[i]


@jit(internal=True)
def _interpolated_gap(contact, k, x, y_old, dense):
    second = _interpolated(x, contact.second[k], y_old, dense)
    return second - _interpolated(x, contact.first[k], y_old, dense) - contact.offsets[k]


@jit(internal=True)
def earliest_impact(contact, y_old, y_new, dense):
    """The step fraction x ∈ [0, 1] at which the first open gap closes in the step from
    y_old to y_new (dense output rows ``dense``); −1 if no open gap is negative at y_new.

    The gap is sampled at x = s/16 and the first crossing from > 0 to ≤ 0 found by
    bisection to round-off, on the side where the gap is ≥ 0.  A pair that touches at the
    start and only parts and returns between two samples (the ever shorter bounces of a
    ball pressed against its neighbour) is not resolved: x = 0, and the pair is flagged
    closed, a capture that :func:`resolve_impact` brings to rest."""
    first = 2.0
    for k in range(contact.closed.shape[0]):
        if contact.closed[k] or pair_gap(contact, k, y_new) >= 0.0:
            continue
        low = -1.0  # the last sample with a positive gap
        high = 1.0
        for s in range(_SAMPLES + 1):
            x = s / _SAMPLES
            if _interpolated_gap(contact, k, x, y_old, dense) > 0.0:
                low = x
            elif low >= 0.0:
                high = x
                break
        if low < 0.0:  # touching at the start and never apart in this step
            contact.closed[k] = True
            first = 0.0
            continue
        for _ in range(80):
            middle = 0.5 * (low + high)
            if middle <= low or middle >= high:
                break
            if _interpolated_gap(contact, k, middle, y_old, dense) > 0.0:
                low = middle
            else:
                high = middle
        first = min(first, low)
    return first if first <= 1.0 else -1.0

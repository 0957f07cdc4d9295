"""Which balls touch: the neighbouring pairs of each balancer plane whose balls have a radius,
their gaps, and the contact forces' scale.

Balls of radius r whose centres run on a circle of radius R touch when their angles differ
by δ = 2 arcsin(r/R) (``Balancer.contact_angle``).  Balls cannot pass each other, so their
order around the track is that of the start; pair k joins a ball and the next one
counter-clockwise (the last ball of a plane and the first close the ring):

    g_k = β_second − β_first − offset_k ≥ 0,   offset_k = δ − 2π·(winding of the pair),

an angle (rad) linear in the coordinates.  A generalised contact force λ (N·m) on the gap is
a normal force λ / (R cos(δ/2)) (N) between the balls (the chord 2R sin(Δβ/2) changes by
R cos(δ/2) per radian).  The compiled dynamics of contact are :mod:`ballbalancer.compiled`'s
``ContactSet``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._results import ReadOnlyArrays
from ..case import Case
from ..compiled import ContactSet

__all__ = [
    "CONTACT_EVENTS",
    "ContactPairs",
    "contact_pairs",
    "contact_set",
    "event_counts",
    "has_contact",
    "sample_probe",
]

#: What ``ContactSet.events`` counts, in order.
CONTACT_EVENTS: tuple[str, ...] = ("impacts", "captures", "releases", "failures")

#: Gaps this small (rad) touch: a located impact leaves ~1e-16 rad.
GAP_TOLERANCE = 1e-12
#: Approaches slower than this fraction of the rate scale (ω) are plastic.
CAPTURE_FRACTION = 1e-9


def has_contact(case: Case) -> bool:
    """Whether some plane's balls touch (a ball radius and two balls or more)."""
    return any(plane.contact for plane in case.planes)


@dataclass(frozen=True, eq=False)
class ContactPairs(ReadOnlyArrays):
    """The neighbouring ball pairs of a case, in the order of a start ``q``.

    ``first``/``second``: coordinate indices (into q) of the two balls of each pair, the
    second counter-clockwise of the first; ``balls``: the same as (plane, ball) labels,
    1-based; ``offsets``: the gap is q[second] − q[first] − offset (rad); ``plane``:
    0-based plane of each pair; ``contact_angle`` δ and ``force_scale`` R cos(δ/2) (m),
    the normal force per unit generalised force; ``restitution`` e of each pair."""

    first: np.ndarray
    second: np.ndarray
    balls: tuple[tuple[tuple[int, int], tuple[int, int]], ...]
    offsets: np.ndarray
    plane: np.ndarray
    contact_angle: np.ndarray
    force_scale: np.ndarray
    restitution: np.ndarray

    def __len__(self) -> int:
        return len(self.first)

    def gaps(self, q: np.ndarray) -> np.ndarray:
        """g_k (rad) at coordinates ``q`` (or rows of states: the last axis)."""
        q = np.asarray(q)
        return q[..., self.second] - q[..., self.first] - self.offsets

    def overlaps(self, q: np.ndarray) -> np.ndarray:
        """How far the balls of each pair overlap (m; ≤ 0 apart): 2r − the chord."""
        q = np.asarray(q)
        track = self.force_scale / np.cos(0.5 * self.contact_angle)
        half = 0.5 * (q[..., self.second] - q[..., self.first])
        return track * (np.sin(0.5 * self.contact_angle) - np.abs(np.sin(half))) * 2.0

    def gap_gradients(self, size: int) -> np.ndarray:
        """W, shape (size, pairs): column k is ∂g_k/∂q (+1 at ``second``, −1 at ``first``),
        so a generalised contact force λ acts on the coordinates as W λ."""
        columns = np.arange(len(self))
        gradients = np.zeros((size, len(self)))
        gradients[self.second, columns] += 1.0
        gradients[self.first, columns] -= 1.0
        return gradients

    @property
    def race_push(self) -> np.ndarray:
        """How hard each pair presses each of its two balls onto the race per unit
        generalised force λ: tan(δ/2)/R (1/m; the normal force λ/(R cos(δ/2)) times
        sin(δ/2))."""
        half = 0.5 * self.contact_angle
        return np.tan(half) * np.cos(half) / self.force_scale

    def normal_forces(self, generalised: np.ndarray) -> np.ndarray:
        """The normal forces (N) of generalised contact forces λ (N·m)."""
        return np.asarray(generalised) / self.force_scale


def contact_pairs(case: Case, q: np.ndarray) -> ContactPairs:
    """The neighbouring pairs of ``case`` in the ball order of coordinates ``q``.

    Raises ValueError (naming the balls) if two balls of a plane overlap at ``q``."""
    first, second, labels, offsets, planes, angles, scales, bounce = ([] for _ in range(8))
    start = 5
    for j, plane in enumerate(case.planes):
        indices = np.arange(start, start + plane.balls)
        start += plane.balls
        if not plane.contact:
            continue
        delta = plane.contact_angle
        order = indices[np.argsort(np.mod(q[indices], 2.0 * math.pi), kind="stable")]
        for a, b in zip(order, np.roll(order, -1), strict=True):
            difference = q[b] - q[a]
            gap = np.mod(difference, 2.0 * math.pi) - delta
            label = ((j + 1, int(a - indices[0] + 1)), (j + 1, int(b - indices[0] + 1)))
            if gap < -GAP_TOLERANCE:
                apart = math.degrees(np.mod(difference, 2 * math.pi))
                raise ValueError(
                    f"initial beta: balls {label[0][1]} and {label[1][1]} of plane {j + 1} "
                    f"overlap (their angles differ by {apart:.6g}°; balls of radius "
                    f"{plane.ball_radius:g} m on this track need at least "
                    f"{math.degrees(delta):.6g}°)"
                )
            first.append(int(a))
            second.append(int(b))
            labels.append(label)
            offsets.append(difference - max(gap, 0.0))
            planes.append(j)
            angles.append(delta)
            scales.append(plane.track_radius * math.cos(0.5 * delta))
            bounce.append(plane.effective_restitution)
    return ContactPairs(
        np.array(first, dtype=np.int64),
        np.array(second, dtype=np.int64),
        tuple(labels),
        np.array(offsets, dtype=float),
        np.array(planes, dtype=np.int64),
        np.array(angles, dtype=float),
        np.array(scales, dtype=float),
        np.array(bounce, dtype=float),
    )


def contact_set(pairs: ContactPairs, rate_scale: float, coordinates: int) -> ContactSet:
    """The compiled integrator's :class:`~ballbalancer.compiled.ContactSet` of ``pairs``,
    every pair open (the integrator closes the touching ones at the start);
    ``rate_scale`` (rad/s, e.g. ω) sets the capture speed; ``coordinates``: 5+n, or 6+n
    with a motor (the size of its scratch factor)."""
    return ContactSet(
        pairs.first.copy(),
        pairs.second.copy(),
        pairs.offsets.copy(),
        pairs.restitution.copy(),
        GAP_TOLERANCE,
        CAPTURE_FRACTION * max(rate_scale, 1.0),
        np.zeros(len(pairs), dtype=bool),
        np.zeros(len(CONTACT_EVENTS), dtype=np.int64),
        np.zeros((coordinates, coordinates)),
    )


def sample_probe(contact: ContactSet | None) -> ContactSet | None:
    """A copy of a run's contact set for the calls at its samples (which overwrite the
    ``closed`` flags and would count their own events), or None without contact."""
    if contact is None:
        return None
    return contact._replace(closed=contact.closed.copy(), events=contact.events.copy())


def event_counts(contact: ContactSet | None) -> np.ndarray:
    """A run's impacts, captures, releases and failures (:data:`CONTACT_EVENTS`); zeros
    without contact."""
    if contact is None:
        return np.zeros(len(CONTACT_EVENTS), dtype=np.int64)
    return contact.events.copy()

r"""Compliant ball contact for the implicit (Radau) path: Hertz's law with the damping of
Tsuji, Tanaka & Ishida (Powder Technol. 71 (1992) 239–250).

Neighbouring balls k = (i, j) of a track of radius R, their angles Δ = β_j − β_i apart
(winding removed), overlap by δ = 2R (sin(δ_c/2) − sin(Δ/2)) > 0 where they touch
(δ_c = 2 arcsin(r/R), so δ = 2r − chord).  They push apart along the chord with

    F = K δ^{3/2} + α √(m K) δ^{1/4} δ̇        (δ > 0; 0 apart),

K the contact stiffness (N/m^1.5), m the pair's effective mass along the chord,
1 / (J M⁻¹ Jᵀ) with J = ∂δ/∂q, at the current state.  With this damping the coefficient of
restitution of an impact does not depend on its speed, and

    α = √5 · (−ln e) / √(π² + ln² e)

exactly (Antypov & Elliott, EPL 94 (2011) 50004; e = 1: α = 0, elastic).  The force is
continuous: both terms vanish as δ → 0.  It acts on Δ as the generalised force
λ = F R cos(Δ/2) (N m), +λ on β_j and −λ on β_i, and presses each of the two balls
outwards onto its race by F sin(Δ/2), which adds to the ball's normal force N_i of the
rolling friction.  The potential of the elastic part is (2/5) K δ^{5/2}.

The law is the case's choice: a run is compliant when a plane with contact gives
``balancer.contact_stiffness`` (K; :func:`is_compliant`), and event-driven (rigid balls)
otherwise.  A plane of a compliant run that leaves K out takes Hertz's for two steel
spheres of radius r, K = (4/3) E* √(r/2) with E* = E / (2(1 − ν²)), E = 210 GPa, ν = 0.3
(Johnson, *Contact Mechanics*, 1985, §4.2): for r = 12.7 mm, 1.2e10 N/m^1.5.  Balls then
overlap as much as real ones do, ~1e-4 r in a brisk impact (``Trajectory.contact_summary``
reports the largest); a stiffer K brings the law closer to rigid contact at more steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._results import ReadOnlyArrays
from ..analysis import ContactPairs
from ..case import Case

__all__ = [
    "STEEL_MODULUS",
    "STEEL_POISSON",
    "CompliantContact",
    "CompliantTerms",
    "compliant_contact",
    "compliant_terms",
    "is_compliant",
    "steel_stiffness",
    "tsuji_damping",
]

#: Young's modulus (Pa) and Poisson's ratio of the default stiffness: bearing steel.
STEEL_MODULUS = 210e9
STEEL_POISSON = 0.3


def tsuji_damping(restitution: float) -> float:
    """α of the Tsuji–Tanaka–Ishida damping for a coefficient of restitution e ∈ (0, 1]
    (Antypov & Elliott 2011); e = 0 has no finite α and is taken as e = 1e-6."""
    log = math.log(max(restitution, 1e-6))
    return math.sqrt(5.0) * -log / math.sqrt(math.pi**2 + log**2)


@dataclass(frozen=True, eq=False)
class CompliantContact(ReadOnlyArrays):
    """The compliant law of each neighbouring pair: ``pairs`` (their geometry),
    ``stiffness`` K (N/m^1.5), ``damping`` α (dimensionless), ``track`` R (m) and ``size``,
    the number of coordinates (5 + n)."""

    pairs: ContactPairs
    stiffness: np.ndarray
    damping: np.ndarray
    track: np.ndarray
    size: int

    def overlaps(self, q: np.ndarray) -> np.ndarray:
        """δ (m) of each pair at ``q``, > 0 where the balls press."""
        return self.pairs.overlaps(q)

    def potential(self, q: np.ndarray) -> float:
        """The elastic energy Σ (2/5) K δ^{5/2} stored in the contacts (J)."""
        overlap = np.maximum(self.overlaps(q), 0.0)
        return float(np.sum(0.4 * self.stiffness * overlap**2.5))


def is_compliant(case: Case) -> bool:
    """Whether the case's ball contact is compliant: a plane with contact gives
    ``contact_stiffness`` (else contact is event-driven)."""
    return any(plane.contact and plane.contact_stiffness is not None for plane in case.planes)


def steel_stiffness(ball_radius: float) -> float:
    """Hertz's K (N/m^1.5) of two steel spheres of radius ``ball_radius`` (m)."""
    modulus = STEEL_MODULUS / (2.0 * (1.0 - STEEL_POISSON**2))
    return 4.0 / 3.0 * modulus * math.sqrt(0.5 * ball_radius)


def compliant_contact(case: Case, pairs: ContactPairs) -> CompliantContact:
    """The compliant law of ``pairs`` in ``case`` (steel where a plane leaves K out)."""
    stiffness, damping, track = [], [], []
    for j in pairs.plane:
        plane = case.planes[int(j)]
        if plane.contact_stiffness is not None:
            stiffness.append(plane.contact_stiffness)
        else:
            stiffness.append(steel_stiffness(float(plane.ball_radius or 0.0)))
        damping.append(tsuji_damping(plane.effective_restitution))
        track.append(plane.track_radius)
    return CompliantContact(
        pairs,
        np.array(stiffness, dtype=float),
        np.array(damping, dtype=float),
        np.array(track, dtype=float),
        5 + case.n_balls,
    )


class CompliantTerms(NamedTuple):
    """The contact forces at one state: ``force`` the generalised force on every coordinate
    (N m), ``stiffness``/``damping`` its derivatives with respect to q and q̇ (the effective
    masses held), ``pressure`` the outward push of the contacts on each ball (N)."""

    force: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    pressure: np.ndarray


def compliant_terms(
    law: CompliantContact, q: np.ndarray, u: np.ndarray, mass: np.ndarray
) -> CompliantTerms:
    """The contact forces of ``law`` at the state (q, q̇ = u), with ``mass`` M(q)."""
    pairs, size = law.pairs, law.size
    force = np.zeros(size)
    stiffness = np.zeros((size, size))
    damping = np.zeros((size, size))
    pressure = np.zeros(size - 5)
    overlap = law.overlaps(q)
    pressed = np.flatnonzero(overlap > 0.0)
    if not len(pressed):
        return CompliantTerms(force, stiffness, damping, pressure)
    first, second = pairs.first[pressed], pairs.second[pressed]
    half = 0.5 * (q[second] - q[first] - pairs.offsets[pressed] + pairs.contact_angle[pressed])
    lever = law.track[pressed] * np.cos(half)  # ∂δ/∂Δ = −R cos(Δ/2)
    gradients = np.zeros((size, len(pressed)))  # J_kᵀ = −lever·w_k
    gradients[second, np.arange(len(pressed))] = -lever
    gradients[first, np.arange(len(pressed))] += lever
    response = np.einsum("ik,ik->k", gradients, np.linalg.solve(mass, gradients))
    delta = overlap[pressed]
    rate = gradients.T @ u
    k, alpha = law.stiffness[pressed], law.damping[pressed]
    viscous = alpha * np.sqrt(k / response)  # α √(m K), m = 1 / (J M⁻¹ Jᵀ)
    normal = k * delta**1.5 + viscous * delta**0.25 * rate
    floor = np.maximum(delta, 1e-300)
    slope = 1.5 * k * np.sqrt(delta) + 0.25 * viscous * floor**-0.75 * rate
    # the force pushes the overlap open: Q = −Jᵀ F
    force -= gradients @ normal
    stiffness -= (gradients * slope) @ gradients.T
    damping -= (gradients * (viscous * delta**0.25)) @ gradients.T
    push = normal * np.sin(half)
    np.add.at(pressure, first - 5, push)
    np.add.at(pressure, second - 5, push)
    return CompliantTerms(force, stiffness, damping, pressure)

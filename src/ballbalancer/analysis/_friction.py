r"""Coulomb rolling resistance of the balls at rest: the zone of steady states and its band
of residual vibration (``balancer.rolling_friction`` μ).

With friction a ball rests wherever the tangential force on it does not exceed μ N_i, N_i
its normal force on the race (Chao, Sung & Leu, J. Tribol. 127 (2005) 845; a real rig
spreads the rest positions by σ ≈ 20°, Rodrigues et al. 2011).  At rest in the rotating
frame the tangential force is the ball's steady equation E_βi divided by its track radius
(the paper's Eq. 33 generalised: ``m_b ω² Δ·(L1 × L2)`` plus the moment of its weight), and
N_i is the outward in-plane component of its centrifugal force and weight, both from the
model and the geometry.  So the **zone** is

    Z = {β : E_rotor(q_r, β) = 0 and |E_βi(q)| ≤ μ_j N_i(q) R_j for every ball i},

the rotor coordinates q_r solved for each β.  With ball contact each neighbouring pair k
adds a force λ_k ≥ 0 (generalised, N m; W its gap gradients), nonzero only where the pair
touches (gap g_k ≥ 0, λ_k g_k = 0), which acts on the balls and presses them onto their
races (λ_k tan(δ/2)/R each, added to N_i):

    |E_βi(q) − (W λ)_i| ≤ μ_j R_j (N_i(q) + push_i(λ)),

so a pressed chain rests where friction and its contact forces balance every ball.  For
μ = 0 it is the frictionless equilibrium;
for small μ its width is linear in μ.  :func:`friction_zone` computes, around a
frictionless equilibrium, the range of each ball angle over Z and the least and the largest
whirl over Z (SciPy's SLSQP on β with the 2n inequalities): the band of residual vibration
a designer gets instead of a point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..case import Case
from ..compiled import CompiledModel, compile_model
from ._ball_geometry import ball_frames
from ._contact import contact_pairs, has_contact
from ._equilibria import find_equilibria
from ._equilibrium_set import Equilibrium

__all__ = [
    "SLIP_SPEED",
    "FrictionZone",
    "friction_forces",
    "friction_zone",
    "has_friction",
    "normal_forces",
    "rolling_resistance",
]

#: In transients the Coulomb law is regularised: the resisting torque on ball i is
#: −μ N_i R tanh(β̇_i / SLIP_SPEED), so a ball "sticks" below about this relative rate
#: (rad/s).  Stiff by design: such runs are integrated by Radau.
SLIP_SPEED = 1e-4


def normal_forces(case: Case, q: np.ndarray, omega: float | None = None) -> np.ndarray:
    """N_i ≥ 0 of each ball on its race at rest in the rotating frame (N): the outward
    in-plane component of its centrifugal force m_b ω² ρ_i (ρ_i its distance vector from
    the spin axis) and, for a vertical rotor, its weight (``-spin``: −m_b g along the spin).
    Exact at a steady state; in a transient a quasi-static estimate (the balls' own
    accelerations relative to the track left out)."""
    omega = case.operation.speed if omega is None else omega
    centres, radial, _ = ball_frames(case, q)
    masses = np.array([p.ball_mass for p in case.planes for _ in range(p.balls)], dtype=float)
    load = omega**2 * np.column_stack([centres[:, 0], centres[:, 1], np.zeros(len(centres))])
    if case.layout.gravity == "-spin" and case.environment is not None:
        load[:, 2] -= case.environment.gravity or 0.0
    return np.maximum(masses * np.einsum("ij,ij->i", load, radial), 0.0)


def has_friction(case: Case) -> bool:
    """Whether some plane has a rolling friction μ > 0 (μ = 0 is exactly no friction)."""
    return any((plane.rolling_friction or 0.0) > 0.0 for plane in case.planes)


def rolling_resistance(case: Case, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The regularised Coulomb law per unit normal force, −μ_j R_j tanh(β̇_i / SLIP_SPEED)
    (m), and its derivative with respect to β̇_i, for each ball (shape (n,)); ``u`` the
    rates q̇ (5 + n)."""
    limit = np.array(
        [(p.rolling_friction or 0.0) * p.track_radius for p in case.planes for _ in range(p.balls)]
    )
    slide = np.tanh(u[5:] / SLIP_SPEED)
    return -limit * slide, -limit / SLIP_SPEED * (1.0 - slide**2)


def friction_forces(
    case: Case,
    q: np.ndarray,
    u: np.ndarray,
    omega: float,
    pressure: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The regularised Coulomb rolling resistance as generalised forces on the ball
    coordinates, −μ_j N_i R_j tanh(β̇_i / SLIP_SPEED) (N m), and their derivatives with
    respect to β̇_i; both of shape (n,).  N_i is :func:`normal_forces`, plus ``pressure``
    (N, per ball) where touching balls press each other onto the race.  The contact force
    acts between ball and track, so it does no work on the rotor coordinates."""
    normal = normal_forces(case, q, omega)
    if pressure is not None:
        normal = normal + pressure
    resistance, slope = rolling_resistance(case, u)
    return resistance * normal, slope * normal


@dataclass(frozen=True, eq=False)
class FrictionZone(ReadOnlyArrays):
    """The zone of steady states that Coulomb rolling resistance allows around one
    frictionless equilibrium, and its band of residual whirl.

    Attributes
    ----------
    case, centre
        The case and the frictionless equilibrium the zone surrounds.
    bounds
        Least and largest angle of each ball over the zone (rad), shape (n, 2), continuous
        through ``centre``'s angles (not wrapped), within ±π of them (±π: no bound; the
        message says so).
    best_whirl, worst_whirl
        Least and largest whirl radius of C over the zone (m); ``best_state``,
        ``worst_state`` are the states (q) where they are reached.
    status, message
        ``RESULTS.successful``, or why a bound could not be computed.
    """

    case: Case
    centre: Equilibrium
    bounds: np.ndarray
    best_whirl: float
    worst_whirl: float
    best_state: np.ndarray
    worst_state: np.ndarray
    status: RESULTS
    message: str

    @property
    def widths(self) -> np.ndarray:
        """The angular width of the zone for each ball (rad)."""
        return self.bounds[:, 1] - self.bounds[:, 0]


class _Zone:
    """The rotor solved for given ball angles, and the inequalities of rest with friction.

    The variables are z = (β, λ): the ball angles and, with ball contact, a generalised
    force λ_k ≥ 0 (N m) for each neighbouring pair, nonzero only where the pair touches."""

    def __init__(self, case: Case, model: CompiledModel, centre: Equilibrium) -> None:
        self.case, self.model = case, model
        self.params = case.parameter_vector()
        self.rotor = centre.coordinates[:5].copy()
        self.n = case.n_balls
        limits = []
        for plane in case.planes:
            limits += [(plane.rolling_friction or 0.0) * plane.track_radius] * plane.balls
        self.limit = np.array(limits)  # μ_j R_j per ball
        q = centre.coordinates
        self.pairs = contact_pairs(case, q) if has_contact(case) else None
        count = 0 if self.pairs is None else len(self.pairs)
        self.gradients = np.zeros((self.n, count))  # W on the balls
        self.push = np.zeros((self.n, count))  # a pair's push onto the races per unit λ
        self.start = np.concatenate([q[5:], np.zeros(count)])
        if self.pairs is not None:
            pairs = self.pairs
            self.gradients = pairs.gap_gradients(5 + self.n)[5:]
            self.push = np.abs(self.gradients) * pairs.race_push  # both balls of each pair
            forces = () if centre.contact_forces is None else centre.contact_forces
            touching = dict(zip(centre.contacts or (), forces, strict=True))
            for k, (a, b) in enumerate(pairs.balls):
                force = touching.get((a, b), touching.get((b, a), 0.0))
                self.start[self.n + k] = force * pairs.force_scale[k]

    def state(self, betas: np.ndarray) -> np.ndarray:
        """(q_r, β) with E_rotor = 0 (Newton from the last rotor state)."""
        q = np.concatenate([self.rotor, betas[: self.n]])
        for _ in range(50):
            residual = self.model.residual(q, self.params)[:5]
            jacobian = self.model.jacobian(q, self.params)[:5, :5]
            step = np.linalg.solve(jacobian, residual)
            q[:5] -= step
            if np.abs(step).max() <= 1e-15 * (1.0 + np.abs(q[:5]).max()):
                break
        self.rotor = q[:5].copy()
        return q

    def slack(self, z: np.ndarray) -> np.ndarray:
        """μ R (N_i + push) ∓ (E_βi − (Wλ)_i): both ≥ 0 inside the zone (2n values)."""
        q = self.state(z)
        force = z[self.n :]
        ball = self.model.residual(q, self.params)[5:] - self.gradients @ force
        allowed = self.limit * (normal_forces(self.case, q) + self.push @ force)
        return np.concatenate([allowed - ball, allowed + ball])

    def contact(self, z: np.ndarray, scale: float) -> np.ndarray:
        """Every gap ≥ 0 and −λ_k g_k / scale ≥ 0 (a force only where its pair touches)."""
        if self.pairs is None:
            return np.empty(0)
        gaps = self.pairs.gaps(np.concatenate([self.rotor, z[: self.n]]))
        return np.concatenate([gaps, -z[self.n :] * gaps / scale])

    def feasible(self, z: np.ndarray, scale: float) -> bool:
        contact = self.contact(z, scale)
        return bool(self.slack(z).min() >= -1e-6 * scale and contact.min(initial=0) >= -1e-9)

    def whirl(self, z: np.ndarray) -> float:
        q = self.state(z)
        return float(math.hypot(q[0], q[1]))


def _extreme(zone: _Zone, objective, scale: float) -> np.ndarray | None:
    """z = (β, λ) minimising ``objective`` over the zone (each angle within ±π of the
    centre's, λ ≥ 0) by SLSQP from the centre; None if it ends infeasible.  The optimum is
    a vertex of the zone, where SLSQP often stops on its line search ("positive
    directional derivative") with the answer found: a feasible end point is accepted."""
    from scipy.optimize import minimize  # only here: a start-up import otherwise

    constraint = {
        "type": "ineq",
        "fun": lambda z: np.concatenate([zone.slack(z) / scale, zone.contact(z, scale)]),
    }
    box = [(b - math.pi, b + math.pi) for b in zone.start[: zone.n]]
    box += [(0.0, None)] * (len(zone.start) - zone.n)
    result = minimize(
        objective,
        zone.start,
        method="SLSQP",
        bounds=box,
        constraints=[constraint],
        options={"ftol": 1e-14, "maxiter": 200},
    )
    return np.asarray(result.x) if zone.feasible(result.x, scale) else None


def friction_zone(case: Case, centre: Equilibrium | None = None) -> FrictionZone:
    """The zone of rest states that ``balancer.rolling_friction`` allows around ``centre``
    (default: the frictionless stable equilibrium of least whirl), with each ball's angular
    bounds and the best and worst whirl over it (see the module docstring).

    With ball contact the zone holds every rest state whose balls do not overlap and
    whose touching pairs carry forces λ ≥ 0 that, with friction, balance each ball
    (chains held together by friction, or parted within it).

    Raises
    ------
    ValueError
        If no centre is given and the case has no stable equilibrium.
    """
    if centre is None:
        stable = find_equilibria(case).stable
        if not stable:
            raise ValueError("friction_zone: no stable equilibrium to take as the centre")
        centre = min(stable, key=lambda e: e.whirl_radius)
    model = compile_model(case.layout)
    zone = _Zone(case, model, centre)
    beta0 = np.array(centre.coordinates[5:])
    force_scale = max(float((zone.limit * normal_forces(case, centre.coordinates)).max()), 1e-300)
    message, status = "zone bounded", RESULTS.successful
    if not np.any(zone.limit > 0):
        q = centre.coordinates
        whirl = float(math.hypot(q[0], q[1]))
        bounds = np.column_stack([beta0, beta0])
        return FrictionZone(
            case, centre, bounds, whirl, whirl, q, q, status, "no friction: the zone is the point"
        )
    bounds = np.column_stack([beta0, beta0])
    for i in range(zone.n):
        for side, sign in ((0, 1.0), (1, -1.0)):
            found = _extreme(zone, lambda z, i=i, s=sign: s * (z[i] - beta0[i]), force_scale)
            if found is None:
                status, message = RESULTS.partial, f"ball {i + 1}: a bound did not converge"
                continue
            bounds[i, side] = found[i]
            if abs(found[i] - beta0[i]) > math.pi * (1 - 1e-6):
                message = f"ball {i + 1} can rest anywhere on its track (the zone is not bounded)"
    whirl_scale = max(centre.whirl_radius, 1e-300)
    best = _extreme(zone, lambda z: zone.whirl(z) / whirl_scale, force_scale)
    worst = _extreme(zone, lambda z: -zone.whirl(z) / whirl_scale, force_scale)
    if best is None or worst is None:
        status, message = RESULTS.partial, "the whirl band did not converge"
        best = zone.start if best is None else best
        worst = zone.start if worst is None else worst
    best_state, worst_state = zone.state(best), zone.state(worst)
    return FrictionZone(
        case,
        centre,
        bounds,
        float(math.hypot(best_state[0], best_state[1])),
        float(math.hypot(worst_state[0], worst_state[1])),
        best_state,
        worst_state,
        status,
        message,
    )

r"""The implicit path of :func:`~ballbalancer.transient.simulate`: SciPy's Radau IIA 5 with
the compiled right-hand side and its exact Jacobian, for stiff runs, the balls'
regularised rolling friction (:func:`~ballbalancer.analysis.friction_forces`) and ball
contact.

Contact takes one of two laws, as the case says:

* **event-driven** (no ``balancer.contact_stiffness``): rigid balls, as in the compiled
  DOP853 (:mod:`ballbalancer.compiled`'s contact, Pfeiffer & Glocker 1996).  The run goes
  in segments between contact events.  Within a segment the closed pairs are bilateral
  constraints g_k = 0: with W the gap gradients, the accelerations are

      q̈ = M⁻¹(f + Q_f + W λ),   Wᵀ q̈ = 0,

  where the friction Q_f of a ball grows with the push of its contacts onto the race,
  λ_k tan(δ/2)/R (:mod:`._compliant` has the geometry), so λ solves the linear system
  Wᵀ M⁻¹ (W + D) λ = −Wᵀ M⁻¹ (f + Q_f⁰) exactly (D: that push's friction; with
  Baumgarte's terms −2α ġ − α² g on the right, zero on the constraint, against drift).  A segment
  ends when an open gap closes (an impact, resolved by the compiled Newton law of
  restitution, which also captures slow approaches and puts closed pairs exactly at
  rest), or when a closed pair's λ falls through 0 (it parts).  At each segment start
  the closed pairs are those of the acceleration-level complementarity problem
  λ ≥ 0, g̈ ≥ 0, λ·g̈ = 0.  Balls therefore never overlap (to round-off).
* **compliant** (``contact_stiffness`` given): Hertz–Tsuji forces (:mod:`._compliant`)
  in one Radau run, with the exact contact Jacobian.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from ..analysis import ContactPairs, friction_forces, normal_forces, rolling_resistance
from ..case import PARAMETERS, Case
from ..compiled import CompiledModel, ContactSet, SpeedTable
from ._compliant import CompliantContact, CompliantTerms, compliant_terms
from ._profile import SpeedProfile

__all__ = ["ImplicitRun", "radau"]

_OMEGA = PARAMETERS["operation.speed"].index  # where ω is in the parameter vector
#: Segments (contact events) a run may take; beyond, it ends with a message.
MAX_SEGMENTS = 100_000
_RELEASES = 2  # ContactSet.events slot of the pairs opened
_CAPTURES = 1  # … and of the pairs closed


class ImplicitRun(NamedTuple):
    """What the implicit path reached: the samples ``y`` (rows) at ``t``, the time
    ``t_final``, whether it reached ``t_end``, its message, right-hand side evaluations
    and steps."""

    t: np.ndarray
    y: np.ndarray
    t_final: float
    success: bool
    message: str
    nfev: int
    steps: int


class _Span(NamedTuple):
    """Where a run starts (``y`` at ``t0``) and ends, its samples and tolerances."""

    y: np.ndarray
    t0: float
    t_end: float
    t_eval: np.ndarray
    rtol: float
    atol: np.ndarray


class _Forces:
    """Right-hand side and Jacobian of one Radau segment: the compiled model at the
    profile's ω(t), the friction of ``friction`` (None: none), and the closed pairs of
    ``chains`` as bilateral constraints."""

    def __init__(
        self,
        model: CompiledModel,
        params: np.ndarray,
        profile: SpeedProfile,
        phase: int,
        friction: Case | None,
        chains: _Chains | None = None,
    ) -> None:
        self.model, self.params, self.profile, self.phase = model, params, profile, phase
        self.friction, self.chains = friction, chains
        self.size = model.size
        self._memo: tuple[float, bytes, np.ndarray, np.ndarray] | None = None

    def local(self, t: float) -> tuple[np.ndarray, float]:
        """The parameter vector at t (ω, and the spin angle of a time-periodic layout)
        and ω̇."""
        omega, omega_d = self.profile.speed_and_rate(t)
        p = self.params.copy()
        p[_OMEGA] = omega
        if self.phase >= 0:
            p[self.phase] = self.profile.spin_angle(t)
        return p, omega_d

    def _loads(self, state: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Friction per unit normal force (m) and the normal forces N_i (N), zeros
        without friction."""
        n = self.size - 5
        if self.friction is None:
            return np.zeros(n), np.zeros(n)
        q, u = state[: self.size], state[self.size :]
        resistance = rolling_resistance(self.friction, u)[0]
        return resistance, normal_forces(self.friction, q, float(p[_OMEGA]))

    def evaluate(self, t: float, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """dy/dt and the closed pairs' λ (N m) at (t, state); remembered for one state."""
        key = state.tobytes()
        if self._memo is not None and self._memo[0] == t and self._memo[1] == key:
            return self._memo[2], self._memo[3]
        p, omega_d = self.local(t)
        rates = self.model.rhs(state, p, omega_d)
        closed = self.chains.closed_rows() if self.chains is not None else np.empty(0, int)
        force = np.zeros(len(closed))
        if self.friction is not None or len(closed):
            resistance, normal = self._loads(state, p)
            load = np.zeros(self.size)
            load[5:] = resistance * normal
            if len(closed):
                assert self.chains is not None
                gradients, pushed = self.chains.columns(closed, resistance)
                mass = self.model.mass_matrix(state[: self.size], p)
                solved = np.linalg.solve(mass, np.column_stack([load, pushed]))
                free = rates[self.size :] + solved[:, 0]
                target = self.chains.stabilised(closed, state, float(p[_OMEGA]))
                force = np.linalg.solve(gradients.T @ solved[:, 1:], target - gradients.T @ free)
                rates[self.size :] = free + solved[:, 1:] @ force
            else:
                mass = self.model.mass_matrix(state[: self.size], p)
                rates[self.size :] += np.linalg.solve(mass, load)
        self._memo = (t, key, rates, force)
        return rates, force

    def fun(self, t: float, state: np.ndarray) -> np.ndarray:
        return self.evaluate(t, state)[0]

    def jac(self, t: float, state: np.ndarray) -> np.ndarray:
        """The compiled Jacobian plus the friction's β̇ derivative, its acceleration rows
        projected onto the closed pairs' constraints (the projection's own derivative
        left out: Radau's Newton iteration needs no more)."""
        p, omega_d = self.local(t)
        matrix = self.model.state_matrix(state, p, omega_d)
        closed = self.chains.closed_rows() if self.chains is not None else np.empty(0, int)
        if self.friction is None and not len(closed):
            return matrix
        q, u = state[: self.size], state[self.size :]
        mass = self.model.mass_matrix(q, p)
        resistance, normal = self._loads(state, p)  # (zeros without friction)
        if self.friction is not None:
            if len(closed):
                assert self.chains is not None
                normal = normal + self.chains.pressure(closed, self.evaluate(t, state)[1])
            slope = rolling_resistance(self.friction, u)[1] * normal
            rows = np.zeros((self.size, len(slope)))
            rows[5:] = np.diag(slope)  # the friction acts on the balls only
            matrix[self.size :, self.size + 5 :] += np.linalg.solve(mass, rows)
        if len(closed):
            assert self.chains is not None
            gradients, pushed = self.chains.columns(closed, resistance)
            response = np.linalg.solve(mass, pushed)
            block = np.linalg.solve(gradients.T @ response, gradients.T)
            rows = matrix[self.size :]
            matrix[self.size :] = rows - response @ (block @ rows)
        return matrix


class _Chains:
    """The neighbouring pairs of an event-driven run: their gap gradients W, the push of a
    pair's λ onto the two races (tan(δ/2)/R per unit λ) and the compiled contact set
    whose ``closed`` flags say which pairs are closed."""

    def __init__(self, pairs: ContactPairs, contact: ContactSet, size: int) -> None:
        self.pairs, self.contact = pairs, contact
        self.gradients = pairs.gap_gradients(size)
        self.push = pairs.race_push

    def closed_rows(self) -> np.ndarray:
        return np.flatnonzero(self.contact.closed)

    def stabilised(self, rows: np.ndarray, state: np.ndarray, omega: float) -> np.ndarray:
        """g̈ of the closed pairs ``rows``: −2α ġ − α² g with α = ω/100 (at least 0.1 /s),
        which is 0 on the constraint and pulls the drift of a long segment back over ~100
        revolutions (Baumgarte, Comput. Methods Appl. Mech. Eng. 1 (1972) 1–16; without
        it a chain at rest for 40 s drifts 7e-12 rad into overlap)."""
        size = self.gradients.shape[0]
        gaps = self.pairs.gaps(state[:size])[rows]
        rates = self.gradients[:, rows].T @ state[size:]
        alpha = max(0.01 * omega, 0.1)
        return -2.0 * alpha * rates - alpha**2 * gaps

    def pressure(self, rows: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Each ball's push onto its race (N) by the forces ``force`` of pairs ``rows``."""
        push = np.zeros(self.gradients.shape[0] - 5)
        share = self.push[rows] * force
        np.add.at(push, self.pairs.first[rows] - 5, share)
        np.add.at(push, self.pairs.second[rows] - 5, share)
        return push

    def columns(self, rows: np.ndarray, resistance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """W of pairs ``rows`` and W + D, D the friction that their push adds per unit λ
        (``resistance``: the friction per unit normal force of each ball)."""
        gradients = self.gradients[:, rows]
        pushed = gradients.copy()
        for a, k in enumerate(rows):
            for ball in (self.pairs.first[k], self.pairs.second[k]):
                pushed[ball, a] += resistance[ball - 5] * self.push[k]
        return gradients, pushed


def _close_by_complementarity(forces: _Forces, chains: _Chains, t: float, y: np.ndarray) -> bool:
    """Open the closed pairs that the acceleration-level complementarity problem leaves
    without force (λ = 0, g̈ > 0); their push's friction is taken at the bilateral λ.
    False if the problem has no solution."""
    rows = chains.closed_rows()
    if not len(rows):
        return True
    force = forces.evaluate(t, y)[1]
    if force.min() >= 0.0:
        return True
    p, omega_d = forces.local(t)
    size = forces.size
    resistance, normal = forces._loads(y, p)
    load = np.zeros(size)
    load[5:] = resistance * (normal + chains.pressure(rows, np.maximum(force, 0.0)))
    mass = forces.model.mass_matrix(y[:size], p)
    gradients = chains.gradients[:, rows]
    solved = np.linalg.solve(mass, np.column_stack([load, gradients]))
    free = forces.model.rhs(y, p, omega_d)[size:] + solved[:, 0]
    answer = forces.model.solve_lcp(gradients.T @ solved[:, 1:], gradients.T @ free)
    if answer is None:
        return False
    z, w = answer
    for a, k in enumerate(rows):
        if z[a] <= 0.0 and w[a] > 0.0:
            chains.contact.closed[k] = False
            chains.contact.events[_RELEASES] += 1
    forces._memo = None
    return True


def _segment_events(
    forces: _Forces, chains: _Chains, y: np.ndarray
) -> list[Callable[[float, np.ndarray], float]]:
    """The terminal events of a segment from state ``y``: a closed pair's λ falling
    through zero, an open pair's gap falling through min(its gap at ``y``, 0).  (An
    impact located to round-off leaves its gap at ±1e-16 rad: from a gap just below 0 a
    threshold of 0 would miss the next impact.  A pair pressed together that returns at
    once fires at the segment's start: :func:`_event_driven` captures it.)"""
    events: list[Callable[[float, np.ndarray], float]] = []
    closed = chains.closed_rows()
    gaps = chains.pairs.gaps(y[: forces.size])
    for k in range(len(chains.pairs)):
        event: Callable[[float, np.ndarray], float]
        if chains.contact.closed[k]:
            slot = int(np.searchsorted(closed, k))

            def parts(t: float, y: np.ndarray, slot: int = slot) -> float:
                return float(forces.evaluate(t, y)[1][slot])

            event = parts
        else:
            level = min(float(gaps[k]), 0.0)

            def closes(t: float, y: np.ndarray, k: int = k, level: float = level) -> float:
                pairs = chains.pairs
                return float(y[pairs.second[k]] - y[pairs.first[k]] - pairs.offsets[k] - level)

            event = closes
        event.terminal, event.direction = True, -1  # type: ignore[union-attr]
        events.append(event)
    return events


def _event_driven(
    forces: _Forces,
    table: SpeedTable,
    span: _Span,
) -> ImplicitRun:
    """Radau in segments between contact events (the module docstring)."""
    import scipy.integrate  # only for the implicit path: it costs a start-up import

    chains = forces.chains
    assert chains is not None
    t0, t_end, t_eval, rtol, atol = span[1:]
    model, contact = forces.model, chains.contact
    y = np.array(span.y, dtype=float)
    t, nfev, steps = t0, 0, 0
    times: list[np.ndarray] = []
    samples: list[np.ndarray] = []
    event = "start"  # what began this segment: the start, an impact or a release
    for _ in range(MAX_SEGMENTS):
        p, _ = forces.local(t)
        forces._memo = None
        # a released pair is left open: resolving it as touching would close it again
        resolved = event == "release" or model.contact_event(
            t, y, p, table, contact, event == "impact"
        )
        if not resolved or not _close_by_complementarity(forces, chains, t, y):
            return ImplicitRun(*_joined(times, samples, y), t, False, "contact failed", nfev, steps)
        wanted = t_eval[(t_eval > t) | ((t_eval == t) & (event == "start"))]
        sol = scipy.integrate.solve_ivp(
            forces.fun,
            (t, t_end),
            y,
            method="Radau",
            jac=forces.jac,
            t_eval=wanted,
            rtol=rtol,
            atol=atol,
            events=_segment_events(forces, chains, y),
        )
        nfev, steps = nfev + sol.nfev, steps + len(sol.t)
        times.append(np.asarray(sol.t, dtype=float))  # lists when no sample fell in it
        samples.append(np.asarray(sol.y, dtype=float).reshape(len(y), -1).T)
        if sol.status != 1:  # reached t_end, or failed
            end = t_end if sol.success else (float(sol.t[-1]) if sol.t.size else t)
            message = "reached t_end" if sol.success else f"Radau: {sol.message}"
            return ImplicitRun(*_joined(times, samples, y), end, sol.success, message, nfev, steps)
        start = t
        t, k = min((float(e[0]), k) for k, e in enumerate(sol.t_events) if e.size)
        y = np.array(sol.y_events[k][0], dtype=float)
        event = "release" if contact.closed[k] else "impact"
        if event == "release":  # λ_k fell through zero: the pair parts
            contact.closed[k] = False
            contact.events[_RELEASES] += 1
        elif t == start:  # a pressed pair back at once: it closes (the impact law's rest)
            contact.closed[k] = True
            contact.events[_CAPTURES] += 1
    message = f"stopped after {MAX_SEGMENTS} contact events at t = {t:.6g} s"
    return ImplicitRun(*_joined(times, samples, y), t, False, message, nfev, steps)


def _joined(
    times: list[np.ndarray], samples: list[np.ndarray], y: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The segments' sample times and rows, joined."""
    return (
        np.concatenate(times) if times else np.empty(0),
        np.concatenate(samples) if samples else np.empty((0, len(y))),
    )


def _compliant(
    forces: _Forces,
    law: CompliantContact,
    span: _Span,
) -> ImplicitRun:
    """One Radau run with the compliant contact of ``law`` (and the friction of
    ``forces``), which also presses the touching balls onto their races."""
    import scipy.integrate

    size, model = forces.size, forces.model

    def touching(state: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, CompliantTerms, Any]:
        q, u = state[:size], state[size:]
        mass = model.mass_matrix(q, p)
        terms = compliant_terms(law, q, u, mass)
        rough = None
        if forces.friction is not None:
            rough = friction_forces(forces.friction, q, u, float(p[_OMEGA]), terms.pressure)
        return mass, terms, rough

    def fun(t: float, state: np.ndarray) -> np.ndarray:
        p, omega_d = forces.local(t)
        rates = model.rhs(state, p, omega_d)
        mass, terms, rough = touching(state, p)
        load = terms.force.copy()
        if rough is not None:
            load[5:] += rough[0]
        rates[size:] += np.linalg.solve(mass, load)
        return rates

    def jac(t: float, state: np.ndarray) -> np.ndarray:
        p, omega_d = forces.local(t)
        matrix = model.state_matrix(state, p, omega_d)
        mass, terms, rough = touching(state, p)
        damping = terms.damping.copy()
        if rough is not None:
            damping[5:, 5:] += np.diag(rough[1])
        matrix[size:] += np.linalg.solve(mass, np.hstack([terms.stiffness, damping]))
        return matrix

    y, t0, t_end, t_eval, rtol, atol = span
    sol = scipy.integrate.solve_ivp(
        fun, (t0, t_end), y, method="Radau", jac=jac, t_eval=t_eval, rtol=rtol, atol=atol
    )
    return _single(sol, t0, t_end)


def _single(sol: Any, t0: float, t_end: float) -> ImplicitRun:
    end = t_end if sol.success else (float(sol.t[-1]) if sol.t.size else t0)
    message = "reached t_end" if sol.success else f"Radau: {sol.message}"
    return ImplicitRun(sol.t, sol.y.T, end, sol.success, message, sol.nfev, len(sol.t))


def radau(
    model: CompiledModel,
    params: np.ndarray,
    profile: SpeedProfile,
    phase: int,
    y: np.ndarray,
    t_span: tuple[float, float],
    t_eval: np.ndarray,
    rtol: float,
    atol: np.ndarray,
    *,
    friction: Case | None = None,
    compliant: CompliantContact | None = None,
    rigid: tuple[ContactPairs, ContactSet, SpeedTable] | None = None,
) -> ImplicitRun:
    """Radau from ``y`` over ``t_span`` with samples at ``t_eval``: with ``friction`` (the
    case, when it has rolling friction) the balls' regularised Coulomb resistance; with
    ``compliant`` that contact law; with ``rigid`` (the pairs, the compiled contact set,
    whose flags it updates, and the speed table) event-driven contact."""
    import scipy.integrate

    t0, t_end = t_span
    span = _Span(y, t0, t_end, t_eval, rtol, atol)
    if rigid is not None:
        pairs, contact, table = rigid
        chains = _Chains(pairs, contact, model.size)
        forces = _Forces(model, params, profile, phase, friction, chains)
        return _event_driven(forces, table, span)
    forces = _Forces(model, params, profile, phase, friction)
    if compliant is not None:
        return _compliant(forces, compliant, span)
    sol = scipy.integrate.solve_ivp(
        forces.fun, t_span, y, method="Radau", jac=forces.jac, t_eval=t_eval, rtol=rtol, atol=atol
    )
    return _single(sol, t0, t_end)

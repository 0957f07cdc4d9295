"""What a run ended on: :func:`run_outcome`, the ``outcome`` of every :func:`simulate` result.

A run whose rates stayed below the settle tolerance to its end is at rest: its final state
is polished into an exact equilibrium of the case at the final speed (Newton on the steady
equations; with touching balls, on the chains' reduced equations) and that equilibrium's
stability is the verdict.  Settling near an unstable equilibrium, whose departure is too
slow to see in the run, is reported as such, never as settled without saying so.  A run
that is not at rest at its end is ``periodic`` when its returns to a Poincaré section
(x_c = its mean, crossed upwards, over the run's last half) repeat — on a probe of five
returns the last agrees with the three before to 1e-3 of the state's scales, balls modulo
whole turns; or, for an orbit that crosses the section m = 2 or 3 times a period, on a
probe of ten the last m repeat the m before (:func:`~._stroboscopic.subharmonic_order`'s
test) — else ``not_settled``.
:func:`refine_outcome` refines a periodic outcome by shooting, with Floquet multipliers
(:mod:`._orbit`; for a motor-driven run by Newton on differences of the driven flow,
:mod:`._driven`; with contact or friction by perturbed runs, :mod:`._perturbed`), and gives
a run still moving without repeating returns its verdict from the largest Lyapunov exponent
(:mod:`._lyapunov`): ``chaotic``, ``quasi-periodic``, or still converging
(``not_settled``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._results import ReadOnlyArrays
from ..analysis import classify, contact_state_at, has_contact, has_friction, scales_of
from ..case import PARAMETERS, Case
from ..compiled import compile_model
from ._driven import (
    DRIVEN_CIRCLE,
    DrivenOrbit,
    driven_flow,
    driven_measures,
    driven_orbit,
    driven_scales,
    driven_state,
)
from ._lyapunov import largest_lyapunov
from ._orbit import PeriodicOrbit, section_returns, shoot_orbit
from ._orbit_measures import OrbitMeasures, measure_orbit
from ._perturbed import perturbed_stability
from ._profile import SpeedProfile
from ._setup import state_scales
from ._stroboscopic import MAX_ORDER, stroboscopic_points, subharmonic_order

if TYPE_CHECKING:
    from ._trajectory import IntegratorOptions, Trajectory

__all__ = ["Outcome", "periodic_outcome", "refine_outcome", "run_outcome", "with_outcome"]

OutcomeKind = Literal["equilibrium", "periodic", "quasi-periodic", "chaotic", "not_settled"]
_OMEGA = PARAMETERS["operation.speed"].index


@dataclass(frozen=True, eq=False)
class Outcome(ReadOnlyArrays):
    """What a run ended on: ``kind``; for an equilibrium its ``stability`` label, largest
    real eigenvalue and polished ``state`` (coordinates); for a periodic orbit its
    ``period``, one ``state`` on it (with rates) and, once refined
    (:func:`refine_outcome`), its Floquet ``multipliers`` and stability, and its measures
    over one period: the largest and the time-mean whirl radius (m), the largest tilt (rad)
    and each ball's mean drift rate relative to the rotor (rad/s: whole turns per period,
    0 for a ball that only oscillates); a sentence."""

    kind: OutcomeKind
    message: str
    stability: str | None = None
    max_real_eigenvalue: float = math.nan
    state: np.ndarray | None = None
    period: float = math.nan
    multipliers: np.ndarray | None = None
    max_whirl: float = math.nan
    mean_whirl: float = math.nan
    max_tilt: float = math.nan
    ball_drift_rates: np.ndarray | None = None
    lyapunov: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        """The ``outcome`` of ``simulate --json``."""
        out: dict[str, Any] = {"kind": self.kind, "message": self.message}
        if math.isfinite(self.lyapunov):
            out["largest_lyapunov_exponent"] = self.lyapunov
        if self.kind == "equilibrium":
            out |= {"stability": self.stability, "max_real_eigenvalue": self.max_real_eigenvalue}
        if self.kind == "periodic":
            out |= {"stability": self.stability, "period": self.period}
            if self.multipliers is not None:
                out["floquet_multipliers"] = [
                    [float(m.real), float(m.imag)] for m in self.multipliers
                ]
            if self.ball_drift_rates is not None:
                out |= {
                    "max_whirl": self.max_whirl,
                    "mean_whirl": self.mean_whirl,
                    "max_tilt": self.max_tilt,
                    "ball_drift_rates": [float(v) for v in self.ball_drift_rates],
                }
        return out


def with_outcome(run: Trajectory) -> Trajectory:
    """``run`` with its :func:`run_outcome`; a run at rest near an unstable equilibrium says
    so in its message."""
    outcome = run_outcome(run)
    message = run.message
    if outcome.kind == "equilibrium":
        message += f"; {outcome.message}"
    return replace(run, outcome=outcome, message=message)


def run_outcome(run: Trajectory) -> Outcome:
    """The outcome of ``run`` (see the module docstring)."""
    if not run.status.success:
        return Outcome("not_settled", "the integration did not succeed")
    if not _at_rest(run):
        return _periodic(run) or _forced(run) or _subharmonic(run) or _moving(run)
    case = run.case
    if case.layout.periodic:
        return Outcome("not_settled", "a time-periodic layout has no equilibrium to rest on")
    size = case.layout.size
    model = compile_model(case.layout)
    params = case.parameter_vector()
    params[_OMEGA] = float(run.omega[-1])
    scales = scales_of(case.at_speed(float(run.omega[-1])))
    q = np.array(run.final_state[:size])
    if has_contact(case):
        state = contact_state_at(case, model, params, q, scales)
        if state is None:
            return Outcome("not_settled", "at rest, but no contact equilibrium there")
        return _held(case, q, _verdict(state.coordinates, state.stability))
    polished = _polish(model, params, q, scales)
    if polished is None:
        return Outcome("not_settled", "at rest, but Newton found no equilibrium there")
    matrix = model.state_matrix(np.concatenate([polished, np.zeros(size)]), params)
    return _held(case, q, _verdict(polished, classify(np.linalg.eigvals(matrix))))


def _held(case: Case, q: np.ndarray, outcome: Outcome) -> Outcome:
    """With rolling friction the balls rest anywhere in the friction zone around the
    (frictionless) equilibrium of the verdict: the message says how far from it."""
    if not has_friction(case) or outcome.state is None:
        return outcome
    apart = q[5:] - outcome.state[5:]
    apart -= 2 * math.pi * np.round(apart / (2 * math.pi))
    away = math.degrees(float(np.abs(apart).max(initial=0.0)))
    return replace(
        outcome,
        message=outcome.message + f"; rolling friction holds the balls up to {away:.3g}° from it",
    )


def _periodic(run: Trajectory) -> Outcome | None:
    """A periodic outcome if the run's returns to the section repeat (module docstring).
    The run's samples give the return interval roughly; a probe run of five intervals
    from its final state, 400 samples an interval, gives the returns whose last four are
    compared one by one; where they differ, one of :data:`PROBE_RETURNS` intervals gives
    returns compared every m-th (m ≤ a third of them)."""
    case = run.case
    if not _autonomous(run) or len(run.times) < 20:
        return None
    half = run.times >= 0.5 * (run.times[0] + run.times[-1])
    rough = section_returns(run.times[half], run.states[half])
    if len(rough) < 4:
        return None
    estimate = float(np.diff([t for t, _ in rough]).mean())
    speed = float(run.omega[-1])
    probe, returns = _probe_returns(run, 5 * estimate)
    if not probe.status.success or len(returns) < 4:
        return None
    size = case.layout.size
    scale = _z_scales(run, speed)
    period, every = _return_period(returns[-4:], scale, size), 1
    if period is None:  # an orbit crossing the section several times a period
        probe, returns = _probe_returns(run, PROBE_RETURNS * estimate, 400 * PROBE_RETURNS)
        every = subharmonic_order(np.array([y for _, y in returns]), scale, size) or 1
        if not probe.status.success or every == 1:
            return None
        t = [time for time, _ in returns]
        spans = np.array([t[-1] - t[-1 - every], t[-1 - every] - t[-1 - 2 * every]])
        if np.ptp(spans) > 1e-3 * spans.mean():
            return None
        period = float(spans.mean())
    message = f"on a periodic orbit of period {period:.6g} s (Poincaré returns repeat"
    message += ")" if every == 1 else f" every {every}: {every} crossings a period)"
    if run.driven:
        low, high = float(probe.omega.min()), float(probe.omega.max())
        message += f"; the motor's speed swings between {low:.6g} and {high:.6g} rad/s"
    return Outcome("periodic", message, state=returns[-1][1], period=period)


#: The returns of a periodic verdict's second probe, for an orbit of m returns a period
#: (a period-2 orbit, or halves that mirror each other): three times m, for m ≤ 3.
PROBE_RETURNS = 10


def _return_period(
    returns: list[tuple[float, np.ndarray]], scale: np.ndarray, size: int
) -> float | None:
    """The period of returns that repeat one by one (each within 1e-3 of the scales of the
    last, balls modulo whole turns, their intervals to 1e-3), or None."""
    states = [y for _, y in returns]
    for earlier in states[:-1]:
        gap = states[-1] - earlier
        gap[5:size] -= 2 * math.pi * np.round(gap[5:size] / (2 * math.pi))
        if np.abs(gap / scale).max() > 1e-3:
            return None
    periods = np.diff([t for t, _ in returns])
    return None if np.ptp(periods) > 1e-3 * periods.mean() else float(periods.mean())


def _probe_returns(
    run: Trajectory, duration: float, samples: int = 2001
) -> tuple[Trajectory, list[tuple[float, np.ndarray]]]:
    """A probe run of ``duration`` s from where ``run`` ended (:func:`_onward`), sampled
    ``samples`` times, and its returns to the section x_c = mean, in z."""
    probe = _onward(run, run.options)(_z_start(run), duration, samples)
    return probe, section_returns(probe.times, _z_states(run, probe))


def _onward(
    run: Trajectory, options: IntegratorOptions
) -> Callable[[np.ndarray, float, int], Trajectory]:
    """``flow(z, duration, samples)``: runs of ``run``'s case on from a state z, at its
    final speed or driven by its motor, their outcomes not computed.  z is the state y, or
    (y, ω) for a motor-driven run (:mod:`._driven`)."""
    if run.driven:
        return driven_flow(run.case, options)
    from ._simulate import simulate

    profile = SpeedProfile.constant(float(run.omega[-1]))

    def flow(y: np.ndarray, duration: float, samples: int) -> Trajectory:
        return simulate(
            run.case,
            duration,
            initial=y,
            profile=profile,
            samples=samples,
            options=options,
            outcome=False,
        )

    return flow


def _z_states(run: Trajectory, piece: Trajectory) -> np.ndarray:
    """The samples of ``piece`` (a run on from ``run``) in z."""
    return np.column_stack([piece.states, piece.omega]) if run.driven else np.asarray(piece.states)


def _z_start(run: Trajectory) -> np.ndarray:
    """Where ``run`` ended, in z."""
    return driven_state(run) if run.driven else np.array(run.final_state)


def _z_scales(run: Trajectory, speed: float) -> np.ndarray:
    """The scales of z at ``speed``."""
    return driven_scales(run.case, speed) if run.driven else state_scales(run.case, speed)


def _forced(run: Trajectory) -> Outcome | None:
    """A time-periodic layout's run at a constant final speed that has reached a periodic
    steady state of the forcing period T = 2π/ω: its state advanced to the next spin angle
    ≡ 0 (mod 2π), shooting from there converges (:func:`._orbit.shoot_orbit`), and the run
    is on it (to 1e-3 of the state's scales)."""
    from ._orbit import OrbitFlow

    case = run.case
    if not _forced_applies(run):
        return None
    speed = float(run.omega[-1])
    at = case.at_speed(speed)
    angle = math.fmod(run.profile.spin_angle(float(run.times[-1])), 2 * math.pi)
    try:
        start, _ = OrbitFlow(at).variational(
            np.array(run.final_state), (2 * math.pi - angle) / speed, phase0=angle
        )
    except FloatingPointError:
        return None
    period = 2 * math.pi / speed
    orbit = shoot_orbit(at, start, period)
    if orbit is None:
        return None
    size = case.layout.size
    gap = start - orbit.state
    gap[5:size] -= 2 * math.pi * np.round(gap[5:size] / (2 * math.pi))
    if np.abs(gap / state_scales(at, speed)).max() > 1e-3:
        return None
    message = (
        f"on a {orbit.stability} periodic steady state of the forcing period {period:.8g} s "
        f"(shooting; largest Floquet multiplier {np.abs(orbit.multipliers).max():.4g})"
    )
    return Outcome(
        "periodic",
        message,
        stability=orbit.stability,
        state=orbit.state,
        period=period,
        multipliers=orbit.multipliers,
    )


def _forced_applies(run: Trajectory) -> bool:
    """A time-periodic layout's run at a constant final speed, without motor, contact or
    friction: its section is stroboscopic (:mod:`._stroboscopic`)."""
    case = run.case
    if not case.layout.periodic or run.driven or has_contact(case) or has_friction(case):
        return False
    speed = float(run.omega[-1])
    return len(run.times) >= 2 and speed > 0 and np.ptp(run.omega[-len(run.omega) // 10 :]) == 0


def _subharmonic(run: Trajectory) -> Outcome | None:
    """A time-periodic layout's run on a subharmonic orbit of order 2 … 8: its stroboscopic
    points repeat every p, and shooting over p·2π/ω converges there, on the run."""
    if not _forced_applies(run):
        return None
    case, size = run.case, run.case.layout.size
    speed = float(run.omega[-1])
    scale = state_scales(case, speed)
    try:
        _, states, forcing = stroboscopic_points(run, 3 * MAX_ORDER)
    except FloatingPointError:
        return None
    order = subharmonic_order(states, scale, size)
    if order is None or order == 1:  # order 1: the forced orbit, which shooting missed
        return None
    orbit = shoot_orbit(case.at_speed(speed), states[-1], order * forcing)
    if orbit is None:
        return None
    gap = states[-1] - orbit.state
    gap[5:size] -= 2 * math.pi * np.round(gap[5:size] / (2 * math.pi))
    if np.abs(gap / scale).max() > 1e-3:
        return None
    message = (
        f"on a {orbit.stability} subharmonic orbit of order {order}: period {order}·2π/ω = "
        f"{orbit.period:.8g} s (stroboscopic points repeat; shooting, largest Floquet "
        f"multiplier {np.abs(orbit.multipliers).max():.4g})"
    )
    at = case.at_speed(speed)
    return periodic_outcome(
        orbit, measure_orbit(at, orbit.state, orbit.period, orbit.turns), message
    )


def _moving(run: Trajectory) -> Outcome:
    """The verdict of a run still moving on no orbit that repeats."""
    if run.case.layout.periodic:
        return Outcome(
            "not_settled",
            f"still moving: its stroboscopic points (φ ≡ 0) repeat with no period up to "
            f"{MAX_ORDER}·2π/ω",
        )
    return Outcome("not_settled", "still moving, with no repeating Poincaré return")


def _autonomous(run: Trajectory) -> bool:
    """Whether the periodic and Lyapunov verdicts apply: at a constant final speed, or
    driven by a motor (z = (q, q̇, ω) is then autonomous, :mod:`._driven`), with or
    without contact and friction; not yet for time-periodic layouts (:func:`_forced` has
    their periodic steady states)."""
    return not run.case.layout.periodic


#: Benettin's intervals (s) and their number for the Lyapunov verdict: 1000 s in all, so
#: an exponent is resolved to RESOLUTION / 1000 s = 0.01 /s.
LYAPUNOV_INTERVAL = 1.0
LYAPUNOV_COUNT = 1000


def refine_outcome(run: Trajectory) -> Outcome | None:
    """``run.outcome``, a periodic one refined by shooting (:func:`._orbit.shoot_orbit`):
    the exact period, its Floquet multipliers and stability; a run still moving without
    repeating returns classified by its largest Lyapunov exponent (:func:`_motion`); the
    others as they are."""
    outcome = run.outcome
    if outcome is not None and outcome.kind == "not_settled":
        verdicts = _autonomous(run) or _forced_applies(run)
        moving = run.status.success and not _at_rest(run) and verdicts
        return _motion(run, outcome) if moving else outcome
    if outcome is None or outcome.kind != "periodic" or outcome.state is None:
        return outcome
    if has_contact(run.case) or has_friction(run.case):
        return _refined_by_perturbation(run, outcome)
    if run.driven:
        return _refined_driven(run, outcome)
    case = run.case.at_speed(float(run.omega[-1]))
    orbit = shoot_orbit(case, np.array(outcome.state), outcome.period)
    if orbit is None:
        return replace(outcome, message=outcome.message + "; shooting did not converge")
    others = orbit.multipliers
    if orbit.autonomous:  # leave out the trivial multiplier, the flow's own direction
        others = np.delete(others, np.argmin(np.abs(others - 1)))
    largest = float(np.abs(others).max(initial=0.0))
    what = "periodic orbit" if orbit.autonomous else "periodic steady state (forced)"
    message = (
        f"on a {orbit.stability} {what} of period {orbit.period:.8g} s (shooting, residual "
        f"{orbit.residual:.1e}; largest {'nontrivial ' if orbit.autonomous else ''}Floquet "
        f"multiplier {largest:.4g})"
    )
    return periodic_outcome(
        orbit, measure_orbit(case, orbit.state, orbit.period, orbit.turns), message
    )


def _refined_driven(run: Trajectory, outcome: Outcome) -> Outcome:
    """A motor-driven run's periodic outcome, refined by Newton with the orbit's Floquet
    multipliers (central differences of the driven flow, :func:`._driven.driven_orbit`)
    and measures."""
    assert outcome.state is not None
    try:
        orbit = driven_orbit(run.case, np.array(outcome.state), outcome.period, run.options)
        measures, (low, high) = driven_measures(run.case, orbit.state, orbit.period, run.options)
    except FloatingPointError as exc:
        return replace(outcome, message=f"{outcome.message}; no Floquet multipliers ({exc})")
    others = np.delete(orbit.multipliers, np.argmin(np.abs(orbit.multipliers - 1.0)))
    message = (
        f"on a {orbit.stability} periodic orbit of period {orbit.period:.8g} s, driven by the "
        f"motor between {low:.6g} and {high:.6g} rad/s (Newton on differences of the flow, "
        f"closing to {orbit.closure:.1e}; largest nontrivial Floquet multiplier "
        f"{np.abs(others).max(initial=0.0):.4g}, to ±{DRIVEN_CIRCLE:g})"
    )
    return periodic_outcome(orbit, measures, message)


def _refined_by_perturbation(run: Trajectory, outcome: Outcome) -> Outcome:
    """A periodic outcome of a run with contact or friction (no variational equations):
    its stability from perturbed transients (:func:`._perturbed.perturbed_stability`) and
    its measures."""
    assert outcome.state is not None
    case, size = run.case, run.case.layout.size
    speed = float(run.omega[-1])
    options = replace(run.options, stop_on_settle=False)
    onward = _onward(run, options)

    def flow(z: np.ndarray, duration: float, samples: int) -> tuple[np.ndarray, np.ndarray]:
        piece = onward(z, duration, samples)
        if not piece.status.success:
            raise FloatingPointError(piece.message)
        return np.asarray(piece.times), _z_states(run, piece)

    z = np.array(outcome.state)
    angles = np.r_[0:5] if has_contact(case) else np.r_[0:size]  # touching balls: not moved
    moved = np.r_[angles, size : len(z)]  # every rate (and ω, when driven)
    try:
        found = perturbed_stability(flow, z, outcome.period, _z_scales(run, speed), size, moved)
        if run.driven:
            measures, _ = driven_measures(case, z, outcome.period, options)
        else:
            _, lap = flow(z, outcome.period, 2)
            turns = np.round((lap[-1, 5:size] - lap[0, 5:size]) / (2 * math.pi))
            measures = measure_orbit(case.at_speed(speed), z, outcome.period, turns)
    except FloatingPointError as exc:
        return replace(outcome, message=f"{outcome.message}; no stability ({exc})")
    why = "contact" if has_contact(case) else "friction"
    message = (
        f"on a {found.stability} periodic orbit of period {outcome.period:.6g} s ({found.how}; "
        f"no Floquet multipliers with {why}: its flow has no variational equations here)"
    )
    return replace(
        outcome,
        message=message,
        stability=found.stability,
        max_whirl=measures.max_whirl,
        mean_whirl=measures.mean_whirl,
        max_tilt=measures.max_tilt,
        ball_drift_rates=measures.ball_drift_rates,
    )


def periodic_outcome(
    orbit: PeriodicOrbit | DrivenOrbit, measures: OrbitMeasures, message: str
) -> Outcome:
    """The ``periodic`` outcome of a refined orbit, with its measures over one period
    (a motor-driven orbit's state is z = (q, q̇, ω))."""
    return Outcome(
        "periodic",
        message,
        stability=orbit.stability,
        state=orbit.state,
        period=orbit.period,
        multipliers=orbit.multipliers,
        max_whirl=measures.max_whirl,
        mean_whirl=measures.mean_whirl,
        max_tilt=measures.max_tilt,
        ball_drift_rates=measures.ball_drift_rates,
    )


def _motion(run: Trajectory, outcome: Outcome) -> Outcome:
    """The verdict of a run still moving, from its largest Lyapunov exponent over
    :data:`LYAPUNOV_COUNT` × :data:`LYAPUNOV_INTERVAL` s at the final speed (of z =
    (q, q̇, ω) for a motor-driven run)."""
    speed = float(run.omega[-1])
    onward = _onward(run, replace(run.options, stop_on_settle=False))

    def flow(z: np.ndarray, interval: float) -> np.ndarray:
        piece = onward(z, interval, 2)
        if not piece.status.success:
            raise FloatingPointError(piece.message)
        return _z_states(run, piece)[-1]

    scale, start = _z_scales(run, speed), _z_start(run)
    interval, count = LYAPUNOV_INTERVAL, LYAPUNOV_COUNT
    try:
        if run.case.layout.periodic:  # from φ ≡ 0, over whole forcing periods
            _, points, forcing = stroboscopic_points(run, 1)
            start, interval = points[0], forcing * max(1, round(LYAPUNOV_INTERVAL / forcing))
            count = math.ceil(LYAPUNOV_COUNT * LYAPUNOV_INTERVAL / interval)
        found = largest_lyapunov(flow, start, scale, interval, count)
    except FloatingPointError as exc:
        return replace(outcome, message=f"{outcome.message}; no Lyapunov estimate ({exc})")
    value, resolution = found.exponent, found.resolution
    over = f"over {found.duration:g} s, resolved to {resolution:.2g} /s"
    if found.sign > 0:
        kind: OutcomeKind = "chaotic"
        message = f"chaotic: largest Lyapunov exponent {value:.3g} /s > 0 ({over})"
    elif found.sign == 0:
        kind = "quasi-periodic"
        message = (
            f"quasi-periodic: largest Lyapunov exponent {value:.2g} /s, zero ({over}), and "
            "its section points do not repeat"
        )
    else:
        kind = "not_settled"
        message = (
            f"still converging: largest Lyapunov exponent {value:.3g} /s < 0 ({over}); "
            "a longer run (--until-settled) reaches what it converges to"
        )
    return replace(outcome, kind=kind, message=message, lyapunov=value)


def _at_rest(run: Trajectory) -> bool:
    """The settle event held to the end, or (Radau, which has no event) every sample of the
    last ``settle_hold`` seconds has every rate below ``settle_rate`` × its scale."""
    if not math.isnan(run.settle_time):
        return True
    if not len(run.times) or run.times[-1] - run.times[0] < run.options.settle_hold:
        return False
    size = run.case.layout.size
    scale = state_scales(run.case, float(np.abs(run.omega).max(initial=0.0)))[size:]
    last = run.times >= run.times[-1] - run.options.settle_hold
    return bool(np.all(np.abs(run.states[last, size:]) <= run.options.settle_rate * scale))


def _verdict(q: np.ndarray, stability: Any) -> Outcome:
    label, worst = stability.label, float(stability.max_real)
    if label == "unstable":
        message = (
            f"at rest near an UNSTABLE equilibrium (max Re λ = {worst:+.3g} /s): it leaves on "
            f"a longer run, with e-folding time {1 / worst:.3g} s"
        )
    else:
        message = f"at rest on a {label} equilibrium (max Re λ = {worst:+.3g} /s)"
    return Outcome("equilibrium", message, label, worst, q)


def _polish(model: Any, params: np.ndarray, q: np.ndarray, scales: Any) -> np.ndarray | None:
    """Newton on the steady equations from q; None unless the scaled residual is < 1e-10."""
    for _ in range(30):
        residual = model.residual(q, params)
        if np.abs(residual / scales.residual).max() < 1e-10:
            return q
        try:
            q = q - np.linalg.solve(model.jacobian(q, params), residual)
        except np.linalg.LinAlgError:
            q = q - np.linalg.lstsq(model.jacobian(q, params), residual, rcond=None)[0]
    return q if np.abs(model.residual(q, params) / scales.residual).max() < 1e-10 else None

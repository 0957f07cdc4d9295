r"""Transients and run-ups of the full nonlinear equations of motion: :func:`simulate`.

The equations are those of the symbolic model in the rotating frame, ``M(q) q̈ = f(q, q̇,
ω, ω̇)``, first-order form ``y = (q, q̇)``; a speed profile ω(t) enters through ω and the
Euler terms in ω̇ (derived, not approximated).  The integrator is the compiled DOP853 of
:mod:`ballbalancer.compiled` (SciPy's algorithm, same steps), with SciPy's Radau and the
exact compiled Jacobian as the stiff fallback.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple

import numpy as np

from .._status import RESULTS, IntegratorStatus
from ..analysis import (
    contact_pairs,
    contact_set,
    event_counts,
    has_contact,
    has_friction,
    sample_probe,
)
from ..case import PARAMETERS, Case
from ..compiled import Run, SpeedTable, compile_model, watching
from ._compliant import compliant_contact, is_compliant
from ._drive import simulate_driven
from ._implicit import radau
from ._outcome import with_outcome
from ._profile import SpeedProfile
from ._setup import initial_vector, integrator_controls, phase_slot, sample_times, state_scales
from ._trajectory import IntegratorOptions, Trajectory

__all__ = ["simulate"]

_OMEGA = PARAMETERS["operation.speed"].index  # where ω is in the parameter vector


def simulate(
    case: Case,
    t_end: float,
    *,
    initial: Mapping[str, float | Sequence[float]] | np.ndarray | None = None,
    profile: SpeedProfile | None = None,
    t_eval: np.ndarray | None = None,
    samples: int = 1001,
    options: IntegratorOptions | None = None,
    start: float = 0.0,
    progress: Callable[[float], None] | None = None,
    outcome: bool = True,
) -> Trajectory:
    """Integrate the full nonlinear equations of motion from ``initial`` at ``start`` to
    ``t_end``.

    Parameters
    ----------
    case
        The rotor, supports and balancer; its speed is used unless ``profile`` is given.
    t_end
        Final time (s), > 0.
    initial
        Named initial values (:func:`initial_state`) or a full state vector ``(q, q̇)``.
    profile
        Speed profile ω(t) (:class:`SpeedProfile`); default constant at the case's speed.
    t_eval, samples
        Output times (default ``samples`` points evenly from 0 to ``t_end``), from the
        integrator's dense output.
    options
        :class:`IntegratorOptions`.
    start
        The time (s) of ``initial``, 0 ≤ start < t_end: the profile is in absolute time,
        and only the output times after ``start`` are sampled (a resumed run:
        :func:`~ballbalancer.transient.resume_run`).  Not for a motor-driven case.
    progress
        Called with the time reached every :data:`~ballbalancer.compiled.CHECK_EVERY`
        steps of the compiled integrator.  With it, a Ctrl-C ends the run with status
        ``interrupted`` and the samples reached; without it, a Ctrl-C raises
        ``KeyboardInterrupt`` as usual.  (SciPy's Radau, the stiff path, reports no
        progress and is interrupted by ``KeyboardInterrupt`` alone.)
    outcome
        Whether to find what the run ended on (:func:`~ballbalancer.transient.run_outcome`;
        False for the probe runs of the analyses, whose outcome is not asked for).

    Returns
    -------
    Trajectory
        Samples, ω(t), drive torque, status/message and counters.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> run = simulate(reference_case(), 2.0, samples=5)
    >>> run.status.name, run.states.shape
    ('successful', (5, 14))
    """
    watch = contextlib.nullcontext() if progress is None else watching(progress)
    if case.motor is not None:  # the spin is free: its speed is computed, not imposed
        if profile is not None:
            raise ValueError("profile: a motor drives this case ([drive] type = 'motor')")
        if start != 0.0:
            raise ValueError(f"start = {start!r} s: a motor-driven run starts at t = 0")
        options = options or IntegratorOptions()
        with watch:
            return simulate_driven(
                case,
                t_end,
                initial=initial,
                t_eval=t_eval,
                samples=samples,
                options=options,
                outcome=outcome,
            )
    options = options or IntegratorOptions()
    friction = case if has_friction(case) else None
    touching = has_contact(case)
    compliant = touching and is_compliant(case)
    stiff = "rolling friction" if friction is not None else "compliant contact"
    if friction is not None or compliant:  # stiff by design: Radau
        if options.method == "dop853":
            raise ValueError(f"method 'dop853': {stiff} is stiff; use 'auto' or 'radau'")
        options = dataclasses.replace(options, method="radau")
    profile = profile or SpeedProfile.constant(case.operation.speed)
    t_eval = sample_times(t_end, t_eval, samples)
    if not (math.isfinite(start) and 0.0 <= start < t_end):
        raise ValueError(f"start = {start!r} s: must be a time >= 0 and < t_end = {t_end!r} s")
    if start > 0.0:
        t_eval = np.ascontiguousarray(t_eval[t_eval > start])
        if not len(t_eval):
            raise ValueError(f"t_eval: no output time after start = {start!r} s")
    y0 = initial_vector(case, initial)
    started = time.perf_counter()
    model = compile_model(case.layout)
    params = case.parameter_vector()
    phase = phase_slot(case)
    table = SpeedTable(*profile.arrays(), phase)
    scale = state_scales(case, max(profile.speeds))
    atol = options.rtol * options.atol_scale * scale
    out = np.full((len(t_eval), len(y0)), np.nan)
    step_times = np.empty(min(options.max_steps, 100_000))
    y = y0.copy()
    pairs = contact_pairs(case, y0[: len(y0) // 2]) if touching else None
    contact = None
    law = None
    if pairs is not None and compliant:
        law = compliant_contact(case, pairs)
    elif pairs is not None:  # event-driven, in DOP853 and in Radau alike
        contact = contact_set(pairs, max(profile.speeds), len(y0) // 2)
    part = _Part("dop853", IntegratorStatus.REACHED_END, 0.0, 0, 0, 0, 0, -1.0)
    if options.method in ("auto", "dop853"):
        controls = integrator_controls(case, options, scale)
        run = Run(y, float(t_end), t_eval, params, table, *controls, None, contact, start)
        with watch:
            done = model.integrate(run, out, step_times)
        part = _Part(
            "dop853",
            done.status,
            done.t,
            done.samples,
            done.nfev,
            done.accepted,
            done.rejected,
            done.settle_time,
        )
    status, message = part.status.result, part.status.message
    if part.status == IntegratorStatus.INTERRUPTED:
        message = f"interrupted at t = {part.t:.6g} s of {t_end:.6g} s"
    elif options.method == "radau" or (options.method == "auto" and part.status.stiff):
        method, begin = ("radau", start) if options.method == "radau" else ("dop853+radau", part.t)
        y_start = y0 if options.method == "radau" else y
        remaining = t_eval[t_eval > begin] if begin > 0 else t_eval
        implicit = radau(
            model,
            params,
            profile,
            phase,
            y_start,
            (begin, float(t_end)),
            remaining,
            options.rtol,
            atol,
            friction=friction,
            compliant=law,
            rigid=None if contact is None or pairs is None else (pairs, contact, table),
        )
        n_out = len(t_eval) - len(remaining) + len(implicit.t)
        out[len(t_eval) - len(remaining) : n_out] = implicit.y
        status = RESULTS.successful if implicit.success else RESULTS.max_steps_reached
        if implicit.message == "contact failed":
            status = IntegratorStatus.CONTACT_FAILED.result
            message = IntegratorStatus.CONTACT_FAILED.message
        else:
            message = implicit.message
        if implicit.success and part.status.stiff:
            message = (
                f"DOP853 stopped at t = {begin:.6g} s ({part.status.message}); Radau went on "
                "to t_end"
            )
        part = part._replace(
            method=method,
            t=implicit.t_final,
            samples=n_out,
            nfev=part.nfev + implicit.nfev,
            steps=part.steps + implicit.steps,
        )
    kept = slice(0, part.samples)
    torque = np.full((part.samples, 3), np.nan)
    if part.samples:
        torques = model.torque_samples(
            t_eval[kept], out[kept], params, table, sample_probe(contact)
        )
        if torques is None:
            failed = IntegratorStatus.SINGULAR_MASS_MATRIX
            status, message = failed.result, failed.message
        else:
            torque = torques
    settle_time = part.settle if part.settle >= 0 else math.nan
    if not math.isnan(settle_time):
        message += f"; settled at t = {settle_time:.6g} s"
    trajectory = Trajectory(
        case=case,
        profile=profile,
        options=options,
        times=t_eval[kept],
        states=out[kept],
        omega=torque[:, 0],
        omega_dot=torque[:, 1],
        drive_torque=torque[:, 2],
        status=status,
        message=message,
        t_final=float(part.t),
        settle_time=settle_time,
        nfev=int(part.nfev),
        n_steps=int(part.steps),
        n_rejected=int(part.rejected),
        wall_time=time.perf_counter() - started,
        method=part.method,
        step_times=step_times[: min(part.steps, len(step_times))]
        if part.method == "dop853"
        else np.empty(0),
        contact=pairs,
        contact_events=event_counts(contact),
        contact_stiffness=np.empty(0) if law is None else law.stiffness.copy(),
    )
    return with_outcome(trajectory) if outcome else trajectory


class _Part(NamedTuple):
    """How far a run got, and with which method(s)."""

    method: str
    status: IntegratorStatus
    t: float
    samples: int
    nfev: int
    steps: int
    rejected: int
    settle: float

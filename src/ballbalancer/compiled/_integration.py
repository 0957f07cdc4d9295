"""Inputs and outcome of the compiled integrator (:mod:`._dop853`), as NamedTuples.

In a module of their own so that the types are known without importing the integrator
(which imports SciPy's DOP853 tableau, and with it ``scipy.integrate``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._status import IntegratorStatus

__all__ = [
    "ContactSet",
    "FlagArray",
    "IndexArray",
    "Integration",
    "MotorDrive",
    "Run",
    "SettleControl",
    "SpeedTable",
    "StepControl",
]

#: A boolean array field of a driver's NamedTuple.
FlagArray = np.ndarray
#: An int64 array field of a driver's NamedTuple (the drivers are compiled for int64 there).
IndexArray = np.ndarray


class SpeedTable(NamedTuple):
    """ω(t) piecewise linear through (times[k], speeds[k]), constant beyond the ends.

    ``phase_slot``: where in the parameter vector the spin angle φ(t) = ∫₀ᵗ ω dt goes, for
    a time-periodic layout (its ``phi``; the fixed X axis is the rotating x axis at t = 0);
    −1 for the others.
    """

    times: np.ndarray
    speeds: np.ndarray
    phase_slot: int = -1


class MotorDrive(NamedTuple):
    """A motor that drives the spin: its torque T(ω) = ``torque_at_zero_speed`` −
    ``torque_slope``·ω (a DC motor, the Sommerfeld model) or, when ``curve_speeds`` is not
    empty, interpolated in the points (``curve_speeds``, ``curve_torques``) and constant
    beyond them; the drive train's ``inertia`` about the spin axis, and a bearing
    ``friction_torque`` against the spin, T_f·tanh(ω / 0.01 rad/s) (regularised at rest).
    The spin angle φ and ω = φ̇ are then coordinates: the state is (q, φ, q̇, ω)."""

    torque_at_zero_speed: float
    torque_slope: float
    inertia: float
    friction_torque: float
    curve_speeds: np.ndarray
    curve_torques: np.ndarray


class ContactSet(NamedTuple):
    """The neighbouring ball pairs of the balancer planes, as unilateral constraints
    (:mod:`._contact`): pair k has the gap g_k = q[second_k] − q[first_k] − offsets_k ≥ 0
    (rad), restitution coefficient ``restitution_k`` for its impacts.  ``gap_tolerance``
    (rad): gaps this small touch; ``capture_speed`` (rad/s): approaches slower than this
    are plastic.  ``closed`` (one flag per pair, updated in place) marks the pairs in
    persistent contact; ``events`` counts impacts, captures and releases (in place).
    ``factor``: scratch for a motor-driven run, the Cholesky factor of its augmented mass
    matrix ((6+n)², written by the integrator; any shape at a prescribed speed)."""

    first: IndexArray
    second: IndexArray
    offsets: np.ndarray
    restitution: np.ndarray
    gap_tolerance: float
    capture_speed: float
    closed: FlagArray
    events: IndexArray
    factor: np.ndarray


class StepControl(NamedTuple):
    """Tolerances and step limits: ``atol`` per component; ``first_step`` 0 is SciPy's
    automatic choice; ``max_steps`` accepted steps at most."""

    rtol: float
    atol: np.ndarray
    max_step: float
    first_step: float
    max_steps: int


class SettleControl(NamedTuple):
    """The settle event (every rate below its ``rate_tol`` for ``hold`` seconds; ``stop``:
    end there) and the blow-up bound of each |y_i|."""

    rate_tol: np.ndarray
    hold: float
    stop: bool
    blow_up: np.ndarray


class Integration(NamedTuple):
    """How :func:`integrate` ended: :class:`IntegratorStatus`, the time reached, samples
    written, right-hand-side evaluations, accepted and rejected steps, and the settle time
    (−1: never settled)."""

    status: IntegratorStatus
    t: float
    samples: int
    nfev: int
    accepted: int
    rejected: int
    settle_time: float


class Run(NamedTuple):
    """What :meth:`~ballbalancer.compiled.CompiledModel.integrate` integrates: from (t0, y)
    to t_end, samples at t_eval, parameters p, the speed profile (of absolute time) and the
    controls; with a ``drive`` the speed is not imposed: y is (q, φ, q̇, ω) and the profile
    only gives ω(0); with a ``contact`` set the balls touch (:mod:`._contact`)."""

    y: np.ndarray
    t_end: float
    t_eval: np.ndarray
    p: np.ndarray
    profile: SpeedTable
    steps: StepControl
    settle: SettleControl
    drive: MotorDrive | None = None
    contact: ContactSet | None = None
    t0: float = 0.0

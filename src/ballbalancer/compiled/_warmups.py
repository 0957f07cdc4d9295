"""The warm-up calls of :meth:`CompiledModel.prepare`: each task's drivers, called once
with the argument types of real calls (``t_end = 0``, empty arrays), so that numba compiles
them (or loads them from its cache) before the work starts."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from ._arclength import ArclengthProblem, TraceControls
from ._contact import EVENT_SLOTS
from ._equilibrium import NewtonSettings
from ._integration import ContactSet, MotorDrive, Run, SettleControl, SpeedTable, StepControl

if TYPE_CHECKING:
    from ._model import CompiledModel

__all__ = ["WARM_UPS"]


def _warm_equilibria(model: CompiledModel) -> None:
    size, p = model.size, np.ones(len(model.layout.parameter_names()))
    settings = NewtonSettings(np.ones(size), np.ones(size), 1e-13, 1, 0.5)
    model.newton_starts(np.zeros((0, size)), p, settings)
    model.describe(np.zeros((0, size)), p)


def _warm_continuation(model: CompiledModel) -> None:
    size, p = model.size, np.ones(len(model.layout.parameter_names()))
    problem = ArclengthProblem(p, 0, np.ones(size), 1.0, np.ones(size))
    z = np.zeros(size + 1)
    model.tangent(z, z, problem)
    model.correct(z, z, problem, tolerance=1.0, max_iterations=0)
    controls = TraceControls(0.0, 1.0, 0.1, 0.01, 0.2, 1.0, np.ones(size), 1)
    model.trace_branch(z, z, problem, controls)
    model.branch_state_matrices(np.zeros((0, size + 1)), problem)


def _empty_contact() -> ContactSet:
    empty, index = np.zeros(0), np.zeros(0, np.int64)
    events = np.zeros(EVENT_SLOTS, np.int64)
    factor = np.zeros((0, 0))
    return ContactSet(index, index, empty, empty, 0.0, 0.0, np.zeros(0, bool), events, factor)


def _warm_integrator(model: CompiledModel, motor: bool, touching: bool) -> None:
    """One integration of t_end = 0 (no step taken) and the samples' calls, with or without
    a motor and ball contact (each combination is its own compiled specialisation)."""
    width = 2 * model.size + (2 if motor else 0)
    p = np.ones(len(model.layout.parameter_names()))
    profile = SpeedTable(np.zeros(1), np.ones(1), -1)
    steps = StepControl(1e-8, np.ones(width + width * width), np.inf, 1e-3, 1)
    settle = SettleControl(np.ones(width), 1.0, False, np.full(width, np.inf))
    empty = np.zeros(0)
    drive = MotorDrive(1.0, 0.0, 1.0, 0.0, empty, empty) if motor else None
    contact = _empty_contact() if touching else None
    run = Run(np.zeros(width), 0.0, empty, p, profile, steps, settle, drive, contact)
    model.integrate(run, np.zeros((0, width)), empty)
    if drive is not None:
        model.motor_accelerations(np.zeros((0, width)), p, drive, contact)
    else:
        model.torque_samples(empty, np.zeros((0, width)), p, profile, contact)
    if contact is not None and drive is None:  # the implicit path's contact events
        model.contact_event(0.0, np.zeros(width), p, profile, contact, False)
        model.solve_lcp(np.eye(1), np.zeros(1))


def _warm_cycles(model: CompiledModel) -> None:
    width = 2 * model.size
    p = np.ones(len(model.layout.parameter_names()))
    steps = StepControl(1e-8, np.ones(width + width * width), np.inf, 1e-3, 1)
    model.variational_flow(np.zeros(width), 0.0, p, steps, -1)
    model.radau_flow(np.zeros(width), 0.0, p, np.ones(1), np.ones(width), -1)


#: Each task's warm-up: its drivers, called once with the types of real calls.
WARM_UPS: dict[str, Callable[[CompiledModel], None]] = {
    "equilibria": _warm_equilibria,
    "simulate": partial(_warm_integrator, motor=False, touching=False),
    "continue": _warm_continuation,
    "drive": partial(_warm_integrator, motor=True, touching=False),
    "contact": partial(_warm_integrator, motor=False, touching=True),
    "drive+contact": partial(_warm_integrator, motor=True, touching=True),
    "cycles": _warm_cycles,
}

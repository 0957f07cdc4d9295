"""The compiled model: one typed entry into the kernels and drivers of one model.

:func:`compile_model` gives the :class:`CompiledModel` of n balls and a torsional damping
frame.  Its methods are the only way into compiled code: each takes and returns plain
arrays (float64, C order) and NamedTuples, loads the kernel parts it needs on first use
(:mod:`._sources`, :mod:`._machine`) and calls one driver with the model's
:class:`._kernels.KernelTable`.

The drivers are numba functions compiled once per machine for every model (numba caches
them in ``<cache>/numba``); the first use of a task compiles them in the foreground, and
says so: :meth:`CompiledModel.prepare` logs to the ``ballbalancer`` logger, and
:func:`first_use_notice` tells a front end what is about to take seconds.
"""

from __future__ import annotations

import logging
import sys
import threading
import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from .._cache import writable_cache_dir
from .._status import BranchEnd, IntegratorStatus
from ..case import PARAMETERS, Layout, TorsionalDampingFrame, check_frame
from . import _arclength, _contact, _dop853, _dynamics, _equilibrium, _radau, _variational
from ._arclength import ArclengthProblem, TraceControls, TracedPoints
from ._arguments import as_floats, as_matrix, as_typed
from ._equilibrium import Descriptions, NewtonResults, NewtonSettings
from ._integration import ContactSet, Integration, MotorDrive, Run, SpeedTable, StepControl
from ._jit import clear_numba_cache
from ._kernels import KERNELS, SPECS, KernelTable
from ._machine import LoadedKernels, load_kernels, python_kernel
from ._sources import part_source, source_ready
from ._warmups import WARM_UPS
from ._watch import catching_interrupts

__all__ = ["TASKS", "CompiledModel", "compile_model", "compile_task", "first_use_notice"]

LOG = logging.getLogger("ballbalancer")

#: The kernel parts each task needs, and what ``ballbalancer compile`` can prepare.
TASKS: dict[str, tuple[str, ...]] = {
    "equilibria": ("equilibria",),
    "simulate": ("transient",),
    "continue": ("equilibria", "continuation"),
    "drive": ("transient",),
    "contact": ("transient",),
    "drive+contact": ("transient",),
    "cycles": ("transient", "linear"),
}
_DESCRIPTIONS = {
    "equilibria": "the equilibrium solver",
    "simulate": "the integrator",
    "continue": "the continuation solver",
    "drive": "the integrator with a motor",
    "contact": "the integrator with ball contact",
    "drive+contact": "the integrator with a motor and ball contact",
    "cycles": "the variational flow (periodic orbits)",
}


class Trace(NamedTuple):
    """A traced half-branch: its points and why it ended."""

    points: TracedPoints
    end: BranchEnd


class CompiledModel:
    """The compiled kernels and drivers of the model of one :class:`~ballbalancer.case.Layout`.

    Arrays are float64: ``q`` and ``u`` of length 5+n in the order of
    ``layout.coordinate_names()`` (``x_c, y_c, z_c, γ1, γ2`` and the ball angles), ``p`` in
    ``layout.parameter_names()`` order (``Case.parameter_vector()``), ``y = (q, u)``.  Made
    by :func:`compile_model` (one per layout and process; safe to share between threads).
    """

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self._loaded: dict[str, LoadedKernels] = {}
        self._addresses = dict.fromkeys(SPECS, 0)
        self._table = KernelTable(**self._addresses)
        self._prepared: set[str] = set()
        self._lock = threading.RLock()

    def __repr__(self) -> str:
        return f"CompiledModel({self.layout.key})"

    @property
    def n_balls(self) -> int:
        """All balls, every plane."""
        return self.layout.n_balls

    @property
    def torsional_damping_frame(self) -> str | None:
        return self.layout.torsional_damping_frame

    @property
    def size(self) -> int:
        """Number of coordinates, 5+n."""
        return self.layout.size

    # --- loading --------------------------------------------------------------------

    def kernels(self, *parts: str) -> KernelTable:
        """The kernel table, with ``parts`` loaded (compiled on first use)."""
        for part in parts:
            if part not in self._loaded:
                self._load(part)
        return self._table

    def _load(self, part: str) -> None:
        with self._lock:
            if part in self._loaded:
                return
            started = time.perf_counter()
            source, derived = part_source(self.layout, part)
            name = f"{self.layout.key}-{part}"
            names = tuple(spec.name for spec in KERNELS if spec.part == part)
            loaded = load_kernels(source, name, names)
            if derived or loaded.compiled:
                how = "derived with sympy and compiled" if derived else "compiled"
                LOG.info(
                    "%s the %s kernels of %s in %.2f s (first use; cached)",
                    how,
                    part,
                    _layout_words(self.layout),
                    time.perf_counter() - started,
                )
            self._addresses.update(loaded.addresses)
            self._table = KernelTable(**self._addresses)
            self._loaded[part] = loaded

    def prepare(self, task: str) -> None:
        """Load the kernels of ``task`` (:data:`TASKS`) and compile its drivers now, if this
        process has not yet: in the foreground, logged when it compiles."""
        if task in self._prepared:
            return
        with self._lock:
            if task in self._prepared:
                return
            self.kernels(*TASKS[task])
            fresh = not _ready_marker(task).exists()
            if fresh:
                LOG.info(
                    "compiling %s (first use on this machine; cached afterwards)",
                    _DESCRIPTIONS[task],
                )
            started = time.perf_counter()
            self._prepared.add(task)  # the warm-up calls come back here
            try:
                _warm_up(self, task)
            except BaseException:
                self._prepared.discard(task)
                raise
            if fresh:
                LOG.info(
                    "compiled %s in %.2f s", _DESCRIPTIONS[task], time.perf_counter() - started
                )
                _write_marker(task)

    def _ready(self, task: str) -> KernelTable:
        """The kernel table for ``task``, its drivers compiled (:meth:`prepare`)."""
        self.prepare(task)
        return self.kernels(*TASKS[task])

    # --- single evaluations (kernels called from Python) -------------------------------

    def kernel(self, name: str) -> Callable[..., None]:
        """Kernel ``name`` (:data:`._kernels.KERNELS`) as a Python function of numpy arrays
        (C-contiguous float64, outputs preallocated) — for tests and one-off evaluations."""
        spec = SPECS[name]
        address = self.kernels(spec.part)[KernelTable._fields.index(name)]
        return python_kernel(address, name, spec.args, spec.outputs)

    def mass_matrix(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """M(q)."""
        out = np.empty((self.size, self.size))
        self.kernel("mass")(as_floats(q), as_floats(params), out)
        return out

    def forcing(
        self, q: np.ndarray, u: np.ndarray, params: np.ndarray, omega_d: float = 0.0
    ) -> np.ndarray:
        """f(q, u, ω̇) of M q̈ = f."""
        mass = np.empty((self.size, self.size))
        out = np.empty(self.size)
        self.kernel("mass_forcing")(
            as_floats(q), as_floats(u), as_floats(params), omega_d, mass, out
        )
        return out

    def residual(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """E(q): the 5+n equilibrium equations in the Appendix's sign."""
        out = np.empty(self.size)
        self.kernel("residual")(as_floats(q), as_floats(params), out)
        return out

    def jacobian(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """∂E/∂q, exact."""
        values = np.empty(self.size)
        out = np.empty((self.size, self.size))
        self.kernel("equilibrium")(as_floats(q), as_floats(params), values, out)
        return out

    # --- drivers -----------------------------------------------------------------------

    def rhs(self, y: np.ndarray, params: np.ndarray, omega_d: float = 0.0) -> np.ndarray:
        """dy/dt of the first-order system; raises if M(q) is not positive definite."""
        out = np.empty(2 * self.size)
        if not _dynamics.rhs_once(
            self.kernels("transient"), as_floats(y), as_floats(params), float(omega_d), out
        ):
            raise FloatingPointError("mass matrix not positive definite at this state")
        return out

    def rhs_repeat(self, y: np.ndarray, params: np.ndarray, count: int) -> float:
        """The rhs ``count`` times in a compiled loop (a checksum): the benchmark of its
        throughput."""
        return float(
            _dynamics.rhs_repeat(
                self.kernels("transient"), as_floats(y), as_floats(params), 0.0, int(count)
            )
        )

    def characteristic_distance(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """Eq. (32): d_i (m) for each ball at state q (NaN where undefined)."""
        out = np.empty(self.n_balls)
        _equilibrium.characteristic(
            self.kernels("equilibria"), as_floats(q), as_floats(params), out
        )
        return out

    def equilibrium_state_matrix(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """The 2(5+n)×2(5+n) linearisation of dy/dt at an equilibrium q (u = 0, ω̇ = 0)."""
        out = np.empty((2 * self.size, 2 * self.size))
        if not _equilibrium.equilibrium_state_matrix(
            self.kernels("equilibria"), as_floats(q), as_floats(params), out
        ):
            raise FloatingPointError("mass matrix not positive definite at this state")
        return out

    def state_matrix(self, y: np.ndarray, params: np.ndarray, omega_d: float = 0.0) -> np.ndarray:
        """The linearisation ∂(dy/dt)/∂y at any state y = (q, u): [[0, I], [M⁻¹ ∂(f − M q̈)/∂q,
        M⁻¹ ∂f/∂u]], from the kernels and numpy (a call from Python: nothing to compile)."""
        size = self.size
        q, u, p = as_floats(np.array(y[:size])), as_floats(np.array(y[size:])), as_floats(params)
        mass, forcing = np.empty((size, size)), np.empty(size)
        self.kernel("mass_forcing")(q, u, p, float(omega_d), mass, forcing)
        try:
            np.linalg.cholesky(mass)
        except np.linalg.LinAlgError:
            raise FloatingPointError("mass matrix not positive definite at this state") from None
        acc = np.linalg.solve(mass, forcing)
        jq, ju = np.empty((size, size)), np.empty((size, size))
        self.kernel("linearization")(q, u, as_floats(acc), p, float(omega_d), jq, ju)
        out = np.zeros((2 * size, 2 * size))
        out[:size, size:] = np.eye(size)
        out[size:, :size] = np.linalg.solve(mass, jq)
        out[size:, size:] = np.linalg.solve(mass, ju)
        return out

    def newton_starts(
        self, starts: np.ndarray, params: np.ndarray, settings: NewtonSettings
    ) -> NewtonResults:
        """Damped Newton from every row of ``starts`` (:func:`._equilibrium.newton_starts`)."""
        kernels = self._ready("equilibria")
        count = starts.shape[0]
        results = NewtonResults(
            np.empty((count, self.size)),
            np.empty(count, dtype=np.int64),
            np.empty(count, dtype=np.int64),
            np.empty(count),
            np.empty(count),
        )
        _equilibrium.newton_starts(
            kernels,
            as_matrix(starts),
            as_floats(params),
            as_typed(settings),
            results,
        )
        return results

    def describe(self, states: np.ndarray, params: np.ndarray) -> Descriptions | None:
        """State matrix at rest, E, ∂E/∂q and d_i at every row of ``states``; None if the
        mass matrix is not positive definite at one of them."""
        kernels = self._ready("equilibria")
        count, size = states.shape[0], self.size
        out = Descriptions(
            np.empty((count, 2 * size, 2 * size)),
            np.empty((count, size)),
            np.empty((count, size, size)),
            np.empty((count, self.n_balls)),
        )
        ok = _equilibrium.describe_batch(kernels, as_matrix(states), as_floats(params), out)
        return out if ok else None

    def tangent(
        self, z: np.ndarray, reference: np.ndarray, problem: ArclengthProblem
    ) -> tuple[np.ndarray, float]:
        """Unit branch tangent at scaled point z, oriented along ``reference``, and the sign
        of the bordered determinant (0: singular)."""
        kernels = self._ready("continue")
        out = np.empty(self.size + 1)
        det = _arclength.tangent(
            kernels, as_floats(z), as_floats(reference), as_typed(problem), out
        )
        return out, float(det)

    def correct(
        self,
        z_pred: np.ndarray,
        direction: np.ndarray,
        problem: ArclengthProblem,
        *,
        tolerance: float,
        max_iterations: int,
    ) -> np.ndarray | None:
        """The point on the branch that the corrector reaches from ``z_pred`` (fixing
        direction·(z − z_pred) = 0), or None if it does not converge."""
        kernels = self._ready("continue")
        z = as_floats(z_pred).copy()
        limits = float(tolerance), int(max_iterations)
        args = as_floats(z_pred), as_floats(direction), as_typed(problem), *limits
        ok, _ = _arclength.corrector(kernels, z, *args)
        return z if ok else None

    def trace_branch(
        self, z0: np.ndarray, t0: np.ndarray, problem: ArclengthProblem, controls: TraceControls
    ) -> Trace:
        """Pseudo-arclength continuation from z0 along t0 (:func:`._arclength.trace_branch`),
        at most ``controls.max_points`` points."""
        kernels = self._ready("continue")
        rows, width = int(controls.max_points), self.size + 1
        points = TracedPoints(
            np.empty((rows, width)), np.empty((rows, width)), np.empty(rows), np.empty(rows)
        )
        typed = as_typed(problem), as_typed(controls)
        count, end = _arclength.trace_branch(kernels, as_floats(z0), as_floats(t0), *typed, points)
        return Trace(TracedPoints(*(a[:count] for a in points)), BranchEnd(end))

    def branch_state_matrices(self, points: np.ndarray, problem: ArclengthProblem) -> np.ndarray:
        """The state matrix at rest at every scaled branch point."""
        kernels = self._ready("continue")
        out = np.empty((points.shape[0], 2 * self.size, 2 * self.size))
        _arclength.branch_state_matrices(kernels, as_matrix(points), as_typed(problem), out)
        return out

    def integrate(self, run: Run, out: np.ndarray, step_times: np.ndarray) -> Integration:
        """DOP853 over ``run`` (:func:`._dop853.integrate`, Ctrl-C: :mod:`._watch`): ``run.y``
        is updated to the state reached, ``out`` (samples at ``run.t_eval``), ``step_times``."""
        task = "simulate" if run.drive is None else "drive"
        if run.contact is not None:
            task = "contact" if run.drive is None else "drive+contact"
        kernels = self._ready(task)
        settings = as_typed(run.profile), as_typed(run.steps), as_typed(run.settle)
        t_span = float(run.t0), float(run.t_end)
        drive = None if run.drive is None else as_typed(run.drive)
        contact = None if run.contact is None else as_typed(run.contact)
        with catching_interrupts():
            result = _dop853.integrate(
                kernels,
                run.y,
                *t_span,
                as_floats(run.t_eval),
                as_floats(run.p),
                *settings,
                out,
                step_times,
                drive,
                contact,
            )
        return Integration(*result)

    def variational_flow(
        self,
        y: np.ndarray,
        t_end: float,
        params: np.ndarray,
        steps: StepControl,
        phase_slot: int,
        phase0: float = 0.0,
    ) -> tuple[Integration, np.ndarray, np.ndarray]:
        """y(t_end) and Φ(t_end) = ∂y(t_end)/∂y(0) at constant speed, the spin angle
        starting at ``phase0`` (:func:`._variational.variational_flow`): the outcome, the
        end state, Φ."""
        kernels = self._ready("cycles")
        state = np.array(y, dtype=float)
        phi = np.empty((len(state), len(state)))
        result = _variational.variational_flow(
            kernels,
            state,
            float(t_end),
            as_floats(params),
            int(phase_slot),
            float(phase0),
            as_typed(steps),
            phi,
        )
        return Integration(*result), state, phi

    def radau_flow(
        self,
        y: np.ndarray,
        t_end: float,
        params: np.ndarray,
        fractions: np.ndarray,
        scale: np.ndarray,
        phase_slot: int,
        phase0: float = 0.0,
        monodromy: bool = True,
        index: int = -1,
        delta: float = 0.0,
    ) -> tuple[IntegratorStatus, np.ndarray, np.ndarray | None, np.ndarray | None]:
        """y(t_end) in Radau IIA steps of t_end × ``fractions`` and, with ``monodromy``, Φ of
        that discrete map and, for a parameter ``index`` ≥ 0, ∂y/∂p[index] (differences
        ±``delta``) (:func:`._radau.radau_flow`): the outcome, the end state, Φ, ∂y/∂p."""
        tableau = _radau.radau_tableau()
        state = as_floats(np.array(y, dtype=float))
        width = len(state) if monodromy else 0
        phi, sensitivity = np.empty((width, width)), np.empty(width)
        args = float(t_end), as_floats(params), int(phase_slot), float(phase0)
        mesh = as_floats(fractions), tableau.a, tableau.c, as_floats(scale)
        code, _ = _radau.radau_flow(
            self._ready("cycles"), state, *args, *mesh, int(index), float(delta), phi, sensitivity
        )
        if not monodromy:
            return IntegratorStatus(code), state, None, None
        return IntegratorStatus(code), state, phi, sensitivity if index >= 0 else None

    def contact_event(
        self,
        t: float,
        y: np.ndarray,
        params: np.ndarray,
        profile: SpeedTable,
        contact: ContactSet,
        impact: bool,
    ) -> bool:
        """The contact events at the end of an implicit step (:func:`._dop853.contact_event`):
        ``y``'s rates (updated in place, ``y`` a float64 C array) and ``contact.closed``
        become what they are after the impact (``impact``) or after the parted pairs are
        opened and touching ones resolved; False if a contact problem has no solution."""
        kernels = self._ready("contact")
        args = float(t), y, as_floats(params), as_typed(profile), as_typed(contact), bool(impact)
        return bool(_dop853.contact_event(kernels, *args))

    @staticmethod
    def solve_lcp(matrix: np.ndarray, vector: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """z ≥ 0 with w = matrix·z + vector ≥ 0 and zᵀw = 0 for a symmetric positive definite
        ``matrix`` (:func:`._contact.solve_lcp`, Murty's principal pivoting); None if it
        fails."""
        z, w = np.empty(len(vector)), np.empty(len(vector))
        return (z, w) if _contact.solve_lcp(as_matrix(matrix), as_floats(vector), z, w) else None

    def motor_accelerations(
        self,
        states: np.ndarray,
        params: np.ndarray,
        drive: MotorDrive,
        contact: ContactSet | None = None,
    ) -> np.ndarray | None:
        """ω̇ at motor-driven states (rows (q, φ, q̇, ω)): :func:`._dynamics.motor_samples`,
        with the forces of the pairs touching at rest when ``contact`` is given (its
        ``closed`` flags are overwritten); None if the system is singular at some state."""
        kernels = self._ready("drive" if contact is None else "drive+contact")
        out = np.empty(states.shape[0])
        omega = PARAMETERS["operation.speed"].index
        typed = as_typed(drive)
        touching = None if contact is None else as_typed(contact)
        args = as_matrix(states), as_floats(params), omega, typed, touching
        return out if _dynamics.motor_samples(kernels, *args, out) else None

    def torque_samples(
        self,
        times: np.ndarray,
        states: np.ndarray,
        params: np.ndarray,
        profile: SpeedTable,
        contact: ContactSet | None = None,
    ) -> np.ndarray | None:
        """Columns ω, ω̇ and the drive torque at each sample; None if the mass matrix is not
        positive definite at one of them.  With ``contact``, the forces of the pairs that
        touch at rest at a sample act there (its ``closed`` flags are overwritten)."""
        kernels = self._ready("simulate" if contact is None else "contact")
        out = np.full((times.shape[0], 3), np.nan)
        args = as_floats(times), as_matrix(states), as_floats(params), as_typed(profile)
        typed = None if contact is None else as_typed(contact)
        return out if _dop853.torque_samples(kernels, *args, typed, out) else None


def _stamp() -> str:
    import llvmlite.binding as llvm

    return (
        f"python{sys.version_info.major}.{sys.version_info.minor}-numba{numba.__version__}"
        f"-{llvm.get_host_cpu_name()}"
    )


def _warm_up(model: CompiledModel, task: str) -> None:
    """``task``'s warm-up calls, which load or compile its drivers.  numba fails on a
    damaged cache file (UnpicklingError, EOFError, …) on every later run; then its cache
    folder is cleared (logged) and the drivers compiled again, once."""
    try:
        WARM_UPS[task](model)
    except Exception as exc:  # noqa: BLE001 - whatever a damaged cache file raises
        removed = clear_numba_cache()
        if not removed:
            raise
        LOG.warning(
            "numba's cache of ballbalancer was unreadable (%s: %s): cleared %d files, "
            "compiling again",
            type(exc).__name__,
            exc,
            removed,
        )
        WARM_UPS[task](model)


def _ready_marker(task: str) -> Path:
    """Written once ``task``'s drivers are in numba's cache (only for messages: whether a
    first use will compile)."""
    return writable_cache_dir("numba") / f"prepared-{task}-{_stamp()}"


def _write_marker(task: str) -> None:
    try:
        _ready_marker(task).touch()
    except OSError:
        pass


def _layout_words(layout: Layout) -> str:
    return f"n = {layout.n_balls}" if layout.is_single else f"layout {layout.key}"


def first_use_notice(layout: Layout, task: str) -> str | None:
    """What a first use of ``task`` will spend seconds on (compiling the drivers, deriving
    kernels with sympy), as one line for a status display; None if nothing.
    """
    if layout.periodic and task not in ("simulate", "drive"):
        return None  # refused before anything is compiled (no steady states)
    needs = []
    if not _ready_marker(task).exists():
        needs.append(f"compiling {_DESCRIPTIONS[task]} (once per machine)")
    if not all(source_ready(layout, part) for part in TASKS[task]):
        needs.append(f"deriving the kernels of {_layout_words(layout)} with sympy (once)")
    return "; ".join(needs) + "…" if needs else None


def compile_task(layout: Layout, task: str) -> None:
    """Compile ``task`` (:data:`TASKS`) for a layout now — ``ballbalancer compile`` — so
    that its first use is fast (container images, cluster nodes before a sweep)."""
    if task not in TASKS:
        raise ValueError(f"task = {task!r}: must be one of {', '.join(TASKS)}")
    compile_model(layout).prepare(task)


def compile_model(
    layout: Layout | int, torsional_damping_frame: TorsionalDampingFrame | None = None
) -> CompiledModel:
    """The compiled model of a layout — or of the paper's layout of ``n`` balls with a
    damping frame (``compile_model(2, "rotating")``) — with kernels loaded, and drivers
    compiled, on first use.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> model = compile_model(case.layout)
    >>> model.residual(np.zeros(7), case.parameter_vector()).shape
    (7,)
    """
    if not isinstance(layout, Layout):
        if isinstance(layout, bool) or not isinstance(layout, int) or layout < 0:
            raise ValueError(f"n_balls = {layout!r}: must be a whole number >= 0")
        layout = Layout.single(layout, check_frame(torsional_damping_frame))
    return _compiled(layout)


@lru_cache(maxsize=32)
def _compiled(layout: Layout) -> CompiledModel:
    return CompiledModel(layout)

"""The compiled model: kernels generated from the symbolic model, compiled, cached on disk.

Engine choice (measured on the 2-core CI machine, n = 2): sympy CSE kernels compiled as LLVM
IR inside numba ``@njit`` drivers (:mod:`._kernel_ir`) with a hand-written Cholesky solve
give 2.7 M right-hand sides per second in a compiled loop (0.37 µs each);
``np.linalg.solve`` inside numba gives 1.2 M/s and 4 s more compile time; sympy
``lambdify`` + numpy gives ~13 k/s.

Generated modules (:mod:`._assemble`) live in ``$BALLBALANCER_CACHE_DIR`` (default
``~/.cache/ballbalancer``), one per (n, torsional damping frame, part) and keyed by a hash of
the model's, the generator's and the drivers' source, so editing any of them invalidates the
cache; numba caches the machine code next to them (``cache=True``).  Neither a warm start
nor a cold one for n ≤ 4 imports sympy (the kernels are shipped).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import ModuleType

import numpy as np

from .. import __version__
from .._cache import cache_dir, writable_cache_dir
from ._assemble import FRAMES, assemble_source, kernel_text, module_name
from ._tiers import Drivers, drivers

__all__ = ["CompiledModel", "compile_model", "kernel_cache_dir"]

_SOURCES = ("model", "compiled")


def kernel_cache_dir() -> Path:
    """Where generated kernels are kept (``$BALLBALANCER_CACHE_DIR`` or the user cache)."""
    return cache_dir()


@lru_cache(maxsize=1)
def _source_hash() -> str:
    """Key of the generated modules: the package version, the model, generator and drivers
    (numba's own cache only sees the generated file, not what made it)."""
    digest = hashlib.sha256(__version__.encode())
    package = Path(__file__).resolve().parent.parent
    paths = [package / "_names.py"]
    for folder in _SOURCES:
        paths += sorted((package / folder).glob("*.py"))
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _load_module(name: str, path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load generated kernels from {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@dataclass(frozen=True)
class CompiledModel:
    """Compiled kernels of the model with ``n_balls`` balls.

    Arrays are float64: ``q`` and ``u`` of length 5+n in the order
    ``(x_c, y_c, z_c, γ1, γ2, β_1..β_n)``, ``params`` in ``PARAMETER_NAMES`` order
    (``Case.parameter_values()``), ``y = (q, u)``.
    """

    n_balls: int
    torsional_damping_frame: str
    path: Path
    module: ModuleType = field(repr=False, compare=False)

    @property
    def size(self) -> int:
        """Number of coordinates, 5+n."""
        return 5 + self.n_balls

    def mass_matrix(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        out = np.empty((self.size, self.size))
        self.module.call_mass(_vec(q), _vec(params), out)
        return out

    def forcing(
        self, q: np.ndarray, u: np.ndarray, params: np.ndarray, omega_d: float = 0.0
    ) -> np.ndarray:
        mass = np.empty((self.size, self.size))
        out = np.empty(self.size)
        self.module.call_mass_forcing(_vec(q), _vec(u), _vec(params), float(omega_d), mass, out)
        return out

    def rhs(self, y: np.ndarray, params: np.ndarray, omega_d: float = 0.0) -> np.ndarray:
        """dy/dt of the first-order system; raises if M(q) is not positive definite."""
        out = np.empty(2 * self.size)
        if not self.module.rhs(_vec(y), _vec(params), float(omega_d), out,
                               self.module.workspace()):  # fmt: skip
            raise FloatingPointError("mass matrix not positive definite at this state")
        return out

    def residual(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """E(q): the 5+n equilibrium equations in the Appendix's sign."""
        out = np.empty(self.size)
        self.module.call_residual(_vec(q), _vec(params), out)
        return out

    def jacobian(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """∂E/∂q, exact."""
        values = np.empty(self.size)
        out = np.empty((self.size, self.size))
        self.module.call_equilibrium(_vec(q), _vec(params), values, out)
        return out

    @property
    def transient(self) -> ModuleType:
        """The generated time-integration module (made on first use)."""
        return _load_part(self.n_balls, self.torsional_damping_frame, "transient")[1]

    def drivers(self, task: str) -> Drivers:
        """The entry points of ``task`` (:data:`._tiers.TASKS`): compiled, or interpreted
        while they compile in the background (``$BALLBALANCER_COMPILE``)."""
        return drivers(self, task)

    def characteristic_distance(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """Eq. (32): d_i (m) for each ball at state q (NaN where undefined)."""
        out = np.empty(self.n_balls)
        self.module.characteristic(_vec(q), _vec(params), out)
        return out

    def equilibrium_state_matrix(self, q: np.ndarray, params: np.ndarray) -> np.ndarray:
        """The 2(5+n)×2(5+n) linearisation of dy/dt at an equilibrium q (u = 0, ω̇ = 0)."""
        out = np.empty((2 * self.size, 2 * self.size))
        if not self.module.equilibrium_state_matrix(_vec(q), _vec(params), out):
            raise FloatingPointError("mass matrix not positive definite at this state")
        return out

    def state_matrix(self, y: np.ndarray, params: np.ndarray, omega_d: float = 0.0) -> np.ndarray:
        """The linearisation ∂(dy/dt)/∂y at any state y = (q, u)."""
        out = np.empty((2 * self.size, 2 * self.size))
        _, linear = _load_part(self.n_balls, self.torsional_damping_frame, "linear")
        if not linear.state_matrix(_vec(y), _vec(params), float(omega_d), out):
            raise FloatingPointError("mass matrix not positive definite at this state")
        return out


def _vec(values: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=np.float64)


@lru_cache(maxsize=32)
def _load_part(n_balls: int, torsional_damping_frame: str, part: str) -> tuple[Path, ModuleType]:
    key = _source_hash()
    name = module_name(n_balls, torsional_damping_frame, key, part)
    directory = writable_cache_dir()
    if part != "core":  # the other parts import the core module by name
        _load_part(n_balls, torsional_damping_frame, "core")
    path = directory / f"{name}.py"
    if not path.exists():
        kernels = kernel_text(n_balls, torsional_damping_frame, part)
        source = assemble_source(n_balls, torsional_damping_frame, key, part, kernels)
        partial = directory / f".{name}.{os.getpid()}.tmp"
        partial.write_text(source)
        os.replace(partial, path)  # atomic: concurrent processes never see half a file
    return path, _load_module(name, path)


@lru_cache(maxsize=16)
def compile_model(n_balls: int, torsional_damping_frame: str = "rotating") -> CompiledModel:
    """Load (or generate, then load) the compiled kernels for ``n_balls`` balls.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> model = compile_model(case.n_balls)
    >>> params = np.array(list(case.parameter_values().values()))
    >>> model.residual(np.zeros(7), params).shape
    (7,)
    """
    if not isinstance(n_balls, int) or isinstance(n_balls, bool) or n_balls < 1:
        raise ValueError(f"n_balls = {n_balls!r}: must be a whole number >= 1")
    if torsional_damping_frame not in FRAMES:
        raise ValueError(
            f"torsional_damping_frame = {torsional_damping_frame!r}: must be one of {FRAMES}"
        )
    path, module = _load_part(n_balls, torsional_damping_frame, "core")
    return CompiledModel(n_balls, torsional_damping_frame, path, module)

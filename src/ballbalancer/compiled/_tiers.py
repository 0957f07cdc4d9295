"""Drivers run as plain Python until their machine code is cached: a fast first run.

numba needs ~4 s on a 2-core machine to compile the equilibrium drivers (Newton, LU,
descriptions) the first time; the kernels, emitted as LLVM IR (:mod:`._kernel_ir`), take a
fraction of a second.  So a task whose drivers are not yet compiled runs them *interpreted*
— the very same source, executed by Python, calling the compiled kernels — while a detached
background process compiles them into the cache (:mod:`._warmup`); once it has written its
``.ready`` marker, later calls and later processes use the compiled drivers.  Interpreted and
compiled drivers do the same IEEE operations in the same order, so results are identical
(tested bit for bit); only the time differs (~0.15 s instead of ~1 ms for the reference case).

``$BALLBALANCER_COMPILE`` chooses the policy:

``background`` (default)
    as above;
``foreground``
    compile on first use and wait (what the warm-up process, the tests and the benchmarks
    do);
``interpreted``
    never compile the drivers — for stepping through them with a Python debugger.
"""

from __future__ import annotations

import builtins
import functools
import os
import subprocess
import sys
import time
import types
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._assemble import KERNEL_MARK

if TYPE_CHECKING:
    from ._model import CompiledModel

__all__ = ["POLICIES", "TASKS", "Drivers", "compile_policy", "drivers", "interpreted"]

POLICIES = ("background", "foreground", "interpreted")
#: The entry points of each task, compiled together by the warm-up process.
TASKS: Mapping[str, tuple[str, ...]] = {"equilibria": ("newton_starts", "describe_batch")}
_STALE_LOCK_SECONDS = 600.0


@dataclass(frozen=True)
class Drivers:
    """The entry points of a task and how they run: ``compiled`` or ``interpreted``."""

    engine: str
    functions: Mapping[str, Callable[..., Any]]

    def __getattr__(self, name: str) -> Callable[..., Any]:
        try:
            return self.functions[name]
        except KeyError:
            raise AttributeError(name) from None


def compile_policy() -> str:
    """``$BALLBALANCER_COMPILE``, checked (default ``background``)."""
    policy = os.environ.get("BALLBALANCER_COMPILE", "background").strip() or "background"
    if policy not in POLICIES:
        raise ValueError(f"BALLBALANCER_COMPILE = {policy!r}: must be one of {', '.join(POLICIES)}")
    return policy


def marker_path(model: CompiledModel, task: str) -> Path:
    """Written by the warm-up process once the task's drivers are in numba's cache."""
    return model.path.with_name(f"{model.path.stem}.{task}.ready")


def _runtime_stamp() -> str:
    import numba

    return f"python {sys.version.split()[0]}, numba {numba.__version__}"


def is_ready(model: CompiledModel, task: str) -> bool:
    """True if the task's compiled drivers are cached for this Python and numba."""
    marker = marker_path(model, task)
    try:
        return marker.read_text().strip() == _runtime_stamp()
    except OSError:
        return False


def mark_ready(model: CompiledModel, task: str) -> None:
    marker = marker_path(model, task)
    partial = marker.with_name(f".{marker.name}.{os.getpid()}")
    partial.write_text(_runtime_stamp() + "\n")
    os.replace(partial, marker)


def _take_lock(lock: Path) -> bool:
    for _ in range(2):
        try:
            handle = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                if time.time() - lock.stat().st_mtime < _STALE_LOCK_SECONDS:
                    return False
                lock.unlink()  # a warm-up that died: take over
            except FileNotFoundError:
                pass
            continue
        os.write(handle, str(os.getpid()).encode())
        os.close(handle)
        return True
    return False


def start_background_compile(model: CompiledModel, task: str) -> bool:
    """Start the warm-up process for ``task`` unless one is running; True if started."""
    lock = marker_path(model, task).with_suffix(".lock")
    if not _take_lock(lock):
        return False
    log = marker_path(model, task).with_suffix(".log")
    command = [sys.executable, "-m", "ballbalancer.compiled._warmup", str(model.n_balls),
               model.torsional_damping_frame, task, str(lock)]  # fmt: skip
    try:
        with open(log, "w") as output:
            subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=output, stderr=output,
                             start_new_session=True, close_fds=True)  # fmt: skip
    except OSError:  # no usable interpreter to start (embedded Python): stay interpreted
        lock.unlink(missing_ok=True)
        return False
    return True


def _global_names(code: types.CodeType) -> set[str]:
    names = set(code.co_names)
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            names |= _global_names(constant)
    return names


def interpreted(function: Callable[..., Any]) -> Callable[..., Any]:
    """A jitted driver as a plain Python function: the same code, with the jitted functions
    it calls replaced the same way and each kernel intrinsic by its compiled ``call_`` entry.
    """
    from numba.core.dispatcher import Dispatcher

    namespaces: dict[int, dict[str, Any]] = {}
    converted: dict[int, types.FunctionType] = {}

    def convert(dispatcher: Dispatcher) -> types.FunctionType:
        source = dispatcher.py_func
        if id(source) in converted:
            return converted[id(source)]
        original = source.__globals__
        namespace = namespaces.setdefault(id(original), {"__builtins__": builtins})
        plain = types.FunctionType(source.__code__, namespace, source.__name__,
                                   source.__defaults__, source.__closure__)  # fmt: skip
        converted[id(source)] = plain
        for name in _global_names(source.__code__):
            if name in namespace or name not in original:
                continue
            value = original[name]
            if hasattr(value, KERNEL_MARK):  # the kernel stays compiled: its call_ entry
                plain_kernel = getattr(value, KERNEL_MARK)
                home = sys.modules[plain_kernel.__module__]  # where it is defined
                value = getattr(home, "call_" + plain_kernel.__name__.removesuffix("_py"))
            elif isinstance(value, Dispatcher):
                value = convert(value)
            namespace[name] = value
        return plain

    if not isinstance(function, Dispatcher):
        raise TypeError(f"{function!r} is not a jitted function")
    return convert(function)


_COMPILED: dict[tuple[int, str], Drivers] = {}


def drivers(model: CompiledModel, task: str) -> Drivers:
    """The entry points of ``task`` on ``model``, compiled or interpreted by the policy."""
    names = TASKS[task]
    policy = compile_policy()
    key = (id(model.module), task)
    if key in _COMPILED and policy != "interpreted":
        return _COMPILED[key]
    if policy == "foreground" or (policy == "background" and is_ready(model, task)):
        found = Drivers("compiled", {name: getattr(model.module, name) for name in names})
        _COMPILED[key] = found
        return found
    if policy == "background":
        start_background_compile(model, task)
    return Drivers("interpreted", {name: _quiet(interpreted(getattr(model.module, name)))
                                   for name in names})  # fmt: skip


def _quiet(function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` with numpy's floating-point warnings off, as in compiled code (a Newton
    start that diverges overflows to inf there silently)."""

    @functools.wraps(function)
    def call(*args: Any) -> Any:
        with np.errstate(all="ignore"):
            return function(*args)

    return call

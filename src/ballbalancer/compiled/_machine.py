"""Kernels to machine code with llvmlite: optimise, emit an object file, cache it, load it.

The target machine is the one numba compiles for (the host CPU, or ``NUMBA_CPU_NAME`` /
``NUMBA_CPU_FEATURES``), with numba's relocation model and vectorisation settings, and no
fast-math: the kernels compute exactly what numba would compile from their Python source.
Object files are cached in ``<cache>/kernels``, keyed by everything that determines their
bytes (the kernels' text, llvmlite's version, the target), and written atomically, so
concurrent processes never read half a file.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path

import llvmlite
import llvmlite.binding as llvm
import numpy as np
from numba.core import config as numba_config

from .._cache import writable_cache_dir
from ._kernel_ir import emit_kernels, kernel_symbol
from ._kernels import ARGUMENT_RANKS, SCALAR_ARGUMENTS

__all__ = ["LoadedKernels", "load_kernels", "python_kernel"]

#: Version of the IR emitter and of this build; part of every object file's key.
EMITTER_VERSION = "1"


@dataclass(frozen=True, eq=False)
class LoadedKernels:
    """Kernels in memory: their addresses, and the engine that owns the code (kept alive
    as long as this object is)."""

    addresses: dict[str, int]
    engine: llvm.ExecutionEngine
    compiled: bool  # False: loaded from the object cache


@dataclass(frozen=True)
class _Target:
    """What numba compiles for: the CPU (``NUMBA_CPU_NAME`` / ``NUMBA_CPU_FEATURES`` or the
    host's), its relocation model, and whether it vectorises loops and straight-line code."""

    cpu: str
    features: str
    reloc: str
    loop_vectorize: bool
    slp_vectorize: bool

    def key(self) -> tuple[str, ...]:
        return (
            self.cpu,
            self.features,
            self.reloc,
            str(self.loop_vectorize),
            str(self.slp_vectorize),
        )


@lru_cache(maxsize=1)
def _target() -> _Target:
    llvm.initialize_native_target()
    llvm.initialize_native_asmprinter()
    name = llvm.Target.from_default_triple().name
    if name.startswith("x86"):  # numba's choice for its JIT
        reloc = "static"
    elif name.startswith("ppc"):
        reloc = "pic"
    else:
        reloc = "default"
    features = getattr(numba_config, "CPU_FEATURES", None)
    return _Target(
        cpu=getattr(numba_config, "CPU_NAME", None) or llvm.get_host_cpu_name(),
        features=llvm.get_host_cpu_features().flatten() if features is None else features,
        reloc=reloc,
        loop_vectorize=bool(getattr(numba_config, "LOOP_VECTORIZE", True)),
        slp_vectorize=bool(getattr(numba_config, "SLP_VECTORIZE", True)),
    )


def _new_target_machine() -> llvm.TargetMachine:
    target = _target()
    return llvm.Target.from_default_triple().create_target_machine(
        cpu=target.cpu,
        features=target.features,
        opt=3,
        reloc=target.reloc,
        codemodel="jitdefault",
    )


@lru_cache(maxsize=1)
def _target_machine() -> llvm.TargetMachine:
    """The machine that compiles (each engine owns a machine of its own)."""
    return _new_target_machine()


def _object_code(source: str, name: str) -> bytes:
    machine = _target_machine()
    module = llvm.parse_assembly(str(emit_kernels(source, name)))
    module.triple = machine.triple
    module.data_layout = str(machine.target_data)
    module.verify()
    tuning = llvm.create_pipeline_tuning_options(speed_level=3)
    tuning.loop_vectorization = _target().loop_vectorize
    tuning.slp_vectorization = _target().slp_vectorize
    builder = llvm.create_pass_builder(machine, tuning)
    builder.getModulePassManager().run(module, builder)
    return machine.emit_object(module)


def _object_path(source: str, name: str) -> Path:
    machine = _target_machine()
    digest = hashlib.sha256()
    parts = (
        EMITTER_VERSION,
        llvmlite.__version__,
        machine.triple,
        str(machine.target_data),
        *_target().key(),
        source,
    )
    for part in parts:
        digest.update(part.encode())
        digest.update(b"\0")
    return writable_cache_dir("kernels") / f"{name}-{digest.hexdigest()[:20]}.o"


def _read_object(path: Path) -> bytes | None:
    """A cached object file's code, if the file is there and intact (it starts with the
    SHA-256 of the code)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    digest, code = data[:32], data[32:]
    return code if code and hashlib.sha256(code).digest() == digest else None


def load_kernels(source: str, name: str, kernels: tuple[str, ...]) -> LoadedKernels:
    """Machine code of the kernels in ``source`` (a part's text): from the object cache, or
    compiled now and cached; ``name`` labels the cache file."""
    path = _object_path(source, name)
    code = _read_object(path)
    compiled = code is None
    if code is None:
        code = _object_code(source, name)
        partial = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            partial.write_bytes(hashlib.sha256(code).digest() + code)
            os.replace(partial, path)
        except OSError:  # a read-only cache: compile again next time
            partial.unlink(missing_ok=True)
    # The engine takes ownership of its target machine: it gets one of its own.
    engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), _new_target_machine())
    engine.add_object_file(llvm.ObjectFileRef.from_data(code))
    engine.finalize_object()
    addresses = {k: engine.get_function_address(kernel_symbol(k)) for k in kernels}
    missing = [k for k, address in addresses.items() if not address]
    if missing:
        raise RuntimeError(f"kernels {missing} not found in the machine code of {name}")
    return LoadedKernels(addresses, engine, compiled)


@cache
def _c_type(args: tuple[str, ...]) -> type:
    arguments: list[type] = []
    for name in args:
        if name in SCALAR_ARGUMENTS:
            arguments.append(ctypes.c_double)
        else:
            arguments += [ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64]
    return ctypes.CFUNCTYPE(None, *arguments)


def python_kernel(
    address: int, name: str, args: Sequence[str], outputs: Sequence[str] = ()
) -> Callable[..., None]:
    """The kernel at ``address`` (arguments ``args``, of which ``outputs`` are written) as a
    Python function of numpy arrays — C-contiguous float64 of the argument's rank (any rank
    for names :data:`._kernels.ARGUMENT_RANKS` does not know) — and numbers, checked."""
    function = _c_type(tuple(args))(address)

    def call(*values: object) -> None:
        if len(values) != len(args):
            raise TypeError(f"kernel {name} takes {len(args)} arguments: {', '.join(args)}")
        flat: list[object] = []
        for arg, value in zip(args, values, strict=True):
            if arg in SCALAR_ARGUMENTS:
                flat.append(float(value))  # type: ignore[arg-type]
                continue
            rank = ARGUMENT_RANKS.get(arg)
            if not (
                isinstance(value, np.ndarray)
                and value.dtype == np.float64
                and value.flags.c_contiguous
                and value.ndim in ((rank,) if rank else (1, 2))
                and (value.flags.writeable or arg not in outputs)
            ):
                writable = " (writable)" if arg in outputs else ""
                raise TypeError(
                    f"kernel {name}: {arg} must be a C-contiguous float64 "
                    f"{rank or 'vector or matrix'}{'-d array' if rank else ''}{writable}"
                )
            flat += [value.ctypes.data, value.size, value.shape[1] if value.ndim == 2 else 1]
        function(*flat)

    return call

"""Kernels from the symbolic model: sympy CSE → plain Python functions of straight-line math.

Three parts per (n balls, torsional damping frame): ``core`` (everything the analyses use),
``linear`` (the general-state linearisation, whose symbolic Jacobians cost seconds to build)
and ``transient`` (the drive torque).  Each kernel fills preallocated output arrays.  The
kernels of the common cases (:data:`._assemble.SHIPPED_BALLS`, both frames, every part) are
shipped in ``_generated/`` — ``python -m ballbalancer.compiled._codegen`` rewrites them — so a
first run does not wait for sympy; :mod:`._assemble` makes a module of them and the drivers,
and :mod:`._kernel_ir` compiles each kernel to LLVM IR inside the drivers.

Kernels (q: coordinates, u: rates, p: parameters in ``PARAMETER_NAMES`` order):

``mass_forcing(q, u, p, omega_d, M, f)``
    ``M(q)`` and ``f(q, u, ω̇)`` of ``M q̈ = f``.
``residual(q, p, E)`` / ``equilibrium(q, p, E, J)``
    the 5+n equilibrium equations (Appendix sign) and their exact Jacobian ``∂E/∂q``.
``parameter_jacobian(q, p, Jp)``
    ``∂E/∂p`` for all parameters: the exact derivative along a continuation parameter.
``mass(q, p, M)``, ``rate_matrix(q, p, G)``
    ``M(q)`` and ``G = ∂f/∂u`` at ``u = 0`` (gyroscopic + damping): with ``−∂E/∂q`` they give
    the linearisation at an equilibrium.
``characteristic_terms(q, p, numerator, norm_sq)``
    Eq. (32) for each ball: ``Δ_i·(L_1i × L_2)`` and ``‖L_1i × L_2‖²``.
``linearization(q, u, a, p, omega_d, Jq, Ju)``
    ``∂(f − M a)/∂q`` and ``∂f/∂u`` at any state (a = q̈): the general linearisation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..model import SymbolicModel, characteristic_terms, derive
from ..model._symbolic import steady
from ._assemble import (
    CODEGEN_VERSION,
    FRAMES,
    MODEL_KEY_LINE,
    PARTS,
    SHIPPED_BALLS,
    SHIPPED_DIR,
    model_key,
    shipped_path,
)

__all__ = ["KERNELS", "kernel_sources", "write_shipped"]


@dataclass(frozen=True)
class Kernel:
    """A generated function: its arguments and the matrices it fills (or returns)."""

    name: str
    args: tuple[str, ...]
    doc: str
    outputs: Callable[[SymbolicModel], list[tuple[str, sp.Matrix]]]
    returns_scalar: bool = False


def _mass_forcing(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    return [("M", sp.Matrix(model.mass_matrix)), ("f", sp.Matrix(model.forcing))]


def _equations(model: SymbolicModel) -> sp.Matrix:
    return sp.Matrix(model.equilibrium.equations)


def _equilibrium(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    equations = _equations(model)
    return [("E", equations), ("J", equations.jacobian(sp.Matrix(model.symbols.q)))]


def _parameter_jacobian(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    return [("Jp", _equations(model).jacobian(sp.Matrix(model.symbols.params)))]


def _rate_matrix(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    s = model.symbols
    if model.energies is None:
        jac = sp.Matrix(model.forcing).jacobian(sp.Matrix(s.u))
        return [("G", jac.applyfunc(lambda e: steady(e, s)))]
    # From the Lagrangian, 5x cheaper than differentiating f: with p0 = ∂T/∂u at u = 0,
    # G_jk = ∂p0_k/∂q_j − ∂p0_j/∂q_k (gyroscopic, skew) − ∂²D/∂u_j∂u_k (damping).
    at_rest = dict.fromkeys(s.u, 0)
    p0 = [sp.diff(model.energies.kinetic, u).xreplace(at_rest) for u in s.u]
    dissipation = model.energies.dissipation
    size = len(s.u)
    return [
        (
            "G",
            sp.Matrix(
                size,
                size,
                lambda j, k: (
                    sp.diff(p0[k], s.q[j])
                    - sp.diff(p0[j], s.q[k])
                    - sp.diff(dissipation, s.u[j], s.u[k]).xreplace(at_rest)
                ),
            ),
        )
    ]


def _characteristic(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    terms = [characteristic_terms(model.symbols, i) for i in range(model.n_balls)]
    return [
        ("numerator", sp.Matrix([t[0] for t in terms])),
        ("norm_sq", sp.Matrix([t[1] for t in terms])),
    ]


def _linearization(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    s = model.symbols
    residual = sp.Matrix(model.forcing) - sp.Matrix(model.mass_matrix) * sp.Matrix(s.a)
    return [
        ("Jq", residual.jacobian(sp.Matrix(s.q))),
        ("Ju", sp.Matrix(model.forcing).jacobian(sp.Matrix(s.u))),
    ]


KERNELS: tuple[Kernel, ...] = (
    Kernel("mass_forcing", ("q", "u", "p", "omega_d", "M", "f"), "M(q) and f(q, u).",
           _mass_forcing),
    Kernel("residual", ("q", "p", "E"), "Equilibrium equations E(q) (Appendix 13a-f sign).",
           lambda m: [("E", _equations(m))]),
    Kernel("equilibrium", ("q", "p", "E", "J"), "E(q) and its exact Jacobian dE/dq.",
           _equilibrium),
    Kernel("parameter_jacobian", ("q", "p", "Jp"), "dE/dp for every parameter (continuation).",
           _parameter_jacobian),
    Kernel("mass", ("q", "p", "M"), "Mass matrix M(q).",
           lambda m: [("M", sp.Matrix(m.mass_matrix))]),
    Kernel("rate_matrix", ("q", "p", "G"), "G = df/du at u = 0 (gyroscopic and damping).",
           _rate_matrix),
    Kernel("characteristic_terms", ("q", "p", "numerator", "norm_sq"),
           "Eq. (32): numerator and squared denominator of d_i for each ball.", _characteristic),
)  # fmt: skip

LINEAR_KERNELS: tuple[Kernel, ...] = (
    Kernel("linearization", ("q", "u", "a", "p", "omega_d", "Jq", "Ju"),
           "Jq = d(f - M a)/dq and Ju = df/du at any state.", _linearization),
)  # fmt: skip


def _drive_torque(model: SymbolicModel) -> list[tuple[str, sp.Matrix]]:
    from ..model._lagrange import derive_drive_torque

    torque = derive_drive_torque(model.n_balls, model.torsional_damping_frame)
    return [("tau", sp.Matrix([torque]))]


TRANSIENT_KERNELS: tuple[Kernel, ...] = (
    Kernel("drive_torque", ("q", "u", "a", "p", "omega_d", "tau"),
           "Torque about the spin axis that holds omega(t) (derive_drive_torque).",
           _drive_torque),
)  # fmt: skip
_PART_KERNELS = {"core": KERNELS, "linear": LINEAR_KERNELS, "transient": TRANSIENT_KERNELS}


class _Printer(PythonCodePrinter):
    """Python source for numba: ``math`` functions, symbols by their contract names."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "standard": "python3"})


def _unpack_lines(model: SymbolicModel, args: Sequence[str]) -> list[str]:
    s = model.symbols
    groups = {"q": s.q, "u": s.u, "a": s.a, "p": s.params}
    lines = []
    for arg in args:
        for i, sym in enumerate(groups.get(arg, ())):
            lines.append(f"    {sym.name} = {arg}[{i}]")
    return lines


def _kernel_source(model: SymbolicModel, kernel: Kernel, printer: _Printer) -> str:
    outputs = kernel.outputs(model)
    targets: list[str] = []
    expressions: list[sp.Expr] = []
    for name, matrix in outputs:
        vector = matrix.cols == 1
        for i in range(matrix.rows):
            for j in range(matrix.cols):
                if matrix[i, j] != 0:
                    targets.append(f"{name}[{i}]" if vector else f"{name}[{i}, {j}]")
                    expressions.append(matrix[i, j])
    # The hot kernel gets sympy's extra CSE optimisations: 18 % fewer operations for 1.4 s
    # more generation time (once per n and frame); the others are not worth it.
    optimizations = "basic" if kernel.name == "mass_forcing" else None
    replacements, reduced = sp.cse(expressions, symbols=sp.numbered_symbols("cse"), order="none",
                                   optimizations=optimizations)  # fmt: skip
    names = ", ".join(s.name for s in model.symbols.q)
    lines = [
        f"def {kernel.name}_py({', '.join(kernel.args)}):",
        f'    """{kernel.doc} q = ({names})."""',
    ]
    used = set().union(*(e.free_symbols for e in expressions)) if expressions else set()
    used |= {sym for _, e in replacements for sym in e.free_symbols}
    lines += [ln for ln in _unpack_lines(model, kernel.args) if ln.split(" = ")[0].strip() in
              {s.name for s in used}]  # fmt: skip
    for name, matrix in outputs:
        lines.append(f"    {name}[...] = 0.0" if matrix.cols > 1 else f"    {name}[:] = 0.0")
    for sym, expr in replacements:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    for target, expr in zip(targets, reduced, strict=True):
        lines.append(f"    {target} = {printer.doprint(expr)}")
    return "\n".join(lines)


def kernel_sources(n_balls: int, torsional_damping_frame: str, part: str) -> str:
    """The kernels of one part for ``n_balls`` balls, as plain Python functions ``<name>_py``.

    Headed by the model key (:func:`._assemble.model_key`) they were derived from, the form
    in which they are shipped in ``_generated/`` and assembled into a module
    (:func:`._assemble.assemble_source`).
    """
    if part not in PARTS:
        raise ValueError(f"part = {part!r}: must be one of {PARTS}")
    model = derive(n_balls, torsional_damping_frame=torsional_damping_frame)  # type: ignore[arg-type]
    printer = _Printer()
    header = (
        f"# Kernels of ballbalancer's model (codegen {CODEGEN_VERSION}): n = {n_balls}, "
        f"torsional damping frame = {torsional_damping_frame}, part {part}.\n"
        f"# Generated by `python -m ballbalancer.compiled._codegen`; do not edit.\n"
        f"{MODEL_KEY_LINE}{model_key()}\n\nimport math\n"
    )
    kernels = [_kernel_source(model, k, printer) for k in _PART_KERNELS[part]]
    return header + "\n\n" + "\n\n\n".join(kernels) + "\n"


def write_shipped(n_balls: range = SHIPPED_BALLS) -> list[Path]:
    """Regenerate the shipped kernels (every part, both frames, ``n_balls``)."""
    SHIPPED_DIR.mkdir(exist_ok=True)
    written = []
    for n in n_balls:
        for frame in FRAMES:
            for part in PARTS:
                path = shipped_path(n, frame, part)
                path.write_text(kernel_sources(n, frame, part))
                written.append(path)
    return written


if __name__ == "__main__":
    for written in write_shipped():
        print(written)

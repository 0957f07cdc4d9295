"""The generated kernels: what each computes, how drivers call them, and their addresses.

A kernel is straight-line arithmetic generated from the symbolic model for one number of
balls and one torsional damping frame (:mod:`._codegen`), compiled to machine code by
:mod:`._machine`.  Its C ABI: a ``double`` for each scalar argument (``omega_d``), and
``(double *data, int64 items, int64 columns)`` for each array argument (``columns`` = 1
for vectors); it returns nothing and fills its output arrays.

The drivers — numba functions compiled once for every model (:mod:`._equilibrium`,
:mod:`._arclength`, :mod:`._dop853`) — receive a :class:`KernelTable` of the kernels'
addresses and call them through the intrinsics below (``equilibrium(kernels, q, p, E, J)``
…), which check every argument's type when the driver is compiled.

Kernels, by part (a part is generated and compiled as one unit, when first needed):

``equilibria``
    ``residual(q, p, E)``: the 5+n equilibrium equations E(q) (Appendix 13a–f sign);
    ``equilibrium(q, p, E, J)``: E and its exact Jacobian ∂E/∂q; ``mass(q, p, M)``: M(q);
    ``rate_matrix(q, p, G)``: G = ∂f/∂u at u = 0 (gyroscopic and damping);
    ``characteristic_terms(q, p, numerator, norm_sq)``: Eq. (32) for each ball.
``transient``
    ``mass_forcing(q, u, p, omega_d, M, f)``: M(q) and f(q, u, ω̇) of M q̈ = f;
    ``drive_torque(q, u, a, p, omega_d, tau)``: the torque that holds ω(t).
``continuation``
    ``parameter_jacobian(q, p, Jp)``: ∂E/∂p for every parameter.
``linear``
    ``linearization(q, u, a, p, omega_d, Jq, Ju)``: ∂(f − M a)/∂q and ∂f/∂u at any state.

q: coordinates, u: rates, a: accelerations (5+n each), p: parameters in
:data:`~ballbalancer.case.PARAMETER_NAMES` order.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any, NamedTuple

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.errors import TypingError
from numba.extending import intrinsic

__all__ = [
    "ARGUMENT_RANKS",
    "KERNELS",
    "KERNEL_VERSION",
    "PARTS",
    "SCALAR_ARGUMENTS",
    "KernelSpec",
    "KernelTable",
    "characteristic_terms",
    "drive_torque",
    "equilibrium",
    "linearization",
    "mass",
    "mass_forcing",
    "parameter_jacobian",
    "rate_matrix",
    "residual",
]

#: Version of what the kernels compute.  Bump it with any change to the symbolic model
#: (``model/``), the coordinate or parameter order, or the code generator that changes a
#: kernel's text: shipped kernels of another version are not used, and
#: ``tests/test_compiled.py`` regenerates the n = 1 kernels and compares them with the
#: shipped ones, so a forgotten bump fails there.
KERNEL_VERSION = "3"

PARTS: tuple[str, ...] = ("equilibria", "transient", "continuation", "linear")
#: The only scalar arguments; every other argument is a float64 array.
SCALAR_ARGUMENTS = frozenset({"omega_d"})
#: Rank of each array argument: vectors (q, u, a, p, E, f, numerator, norm_sq, tau) and
#: matrices (M, J, G, Jp, Jq, Ju).
ARGUMENT_RANKS = {
    **dict.fromkeys(("q", "u", "a", "p", "E", "f", "numerator", "norm_sq", "tau"), 1),
    **dict.fromkeys(("M", "J", "G", "Jp", "Jq", "Ju"), 2),
}


@dataclass(frozen=True)
class KernelSpec:
    """A kernel's name, part, arguments (inputs first, then outputs) and what it computes."""

    name: str
    part: str
    args: tuple[str, ...]
    doc: str

    @property
    def outputs(self) -> tuple[str, ...]:
        inputs = {"q", "u", "a", "p", "omega_d"}
        return tuple(a for a in self.args if a not in inputs)


KERNELS: tuple[KernelSpec, ...] = (
    KernelSpec(
        "residual",
        "equilibria",
        ("q", "p", "E"),
        "Equilibrium equations E(q) (Appendix 13a-f sign).",
    ),
    KernelSpec(
        "equilibrium", "equilibria", ("q", "p", "E", "J"), "E(q) and its exact Jacobian dE/dq."
    ),
    KernelSpec("mass", "equilibria", ("q", "p", "M"), "Mass matrix M(q)."),
    KernelSpec(
        "rate_matrix", "equilibria", ("q", "p", "G"), "G = df/du at u = 0 (gyroscopic and damping)."
    ),
    KernelSpec(
        "characteristic_terms",
        "equilibria",
        ("q", "p", "numerator", "norm_sq"),
        "Eq. (32): numerator and squared denominator of d_i for each ball.",
    ),
    KernelSpec(
        "mass_forcing", "transient", ("q", "u", "p", "omega_d", "M", "f"), "M(q) and f(q, u)."
    ),
    KernelSpec(
        "drive_torque",
        "transient",
        ("q", "u", "a", "p", "omega_d", "tau"),
        "Torque about the spin axis that holds omega(t) (derive_drive_torque).",
    ),
    KernelSpec(
        "parameter_jacobian",
        "continuation",
        ("q", "p", "Jp"),
        "dE/dp for every parameter (continuation).",
    ),
    KernelSpec(
        "linearization",
        "linear",
        ("q", "u", "a", "p", "omega_d", "Jq", "Ju"),
        "Jq = d(f - M a)/dq and Ju = df/du at any state.",
    ),
)
SPECS = {spec.name: spec for spec in KERNELS}


class KernelTable(NamedTuple):
    """Machine-code addresses of one model's kernels (0: that part is not loaded)."""

    residual: int
    equilibrium: int
    mass: int
    rate_matrix: int
    characteristic_terms: int
    mass_forcing: int
    drive_torque: int
    parameter_jacobian: int
    linearization: int


if KernelTable._fields != tuple(SPECS):
    raise RuntimeError("KernelTable's fields must be the kernels, in the order of KERNELS")
if {a for spec in KERNELS for a in spec.args} != SCALAR_ARGUMENTS | ARGUMENT_RANKS.keys():
    raise RuntimeError("every kernel argument must be a scalar or have a rank")

_DOUBLE = ir.DoubleType()
_INT64 = ir.IntType(64)


def _check_argument(spec: KernelSpec, name: str, given: types.Type) -> None:
    if name in SCALAR_ARGUMENTS:
        if not isinstance(given, types.Float | types.Integer):
            raise TypingError(f"kernel {spec.name}: {name} must be a number, got {given}")
        return
    rank = ARGUMENT_RANKS[name]
    ok = (
        isinstance(given, types.Array)
        and given.dtype == types.float64
        and given.ndim == rank
        and given.layout == "C"
        and (given.mutable or name not in spec.outputs)
    )
    if not ok:
        writable = " (writable)" if name in spec.outputs else ""
        raise TypingError(
            f"kernel {spec.name}: {name} must be a C-contiguous float64 {rank}-d array"
            f"{writable}, got {given}"
        )


def _caller(spec: KernelSpec) -> Any:
    """The intrinsic ``<name>(kernels, *args)`` that calls kernel ``spec`` from a driver."""
    field = KernelTable._fields.index(spec.name)

    def definition(typingctx, kernels, *arg_types):  # noqa: ARG001 - numba's protocol
        if not (
            isinstance(kernels, types.BaseNamedTuple)
            and getattr(kernels, "instance_class", None) is KernelTable
        ):
            raise TypingError(f"kernel {spec.name}: the first argument must be a KernelTable")
        if len(arg_types) != len(spec.args):
            raise TypingError(
                f"kernel {spec.name} takes {len(spec.args)} arguments, got {len(arg_types)}"
            )
        for name, given in zip(spec.args, arg_types, strict=True):
            _check_argument(spec, name, given)

        def codegen(context, builder, signature, args):
            address = builder.extract_value(args[0], field)
            values: list[ir.Value] = []
            for given, value in zip(signature.args[1:], args[1:], strict=True):
                if isinstance(given, types.Array):
                    array = context.make_array(given)(context, builder, value)
                    shape = cgutils.unpack_tuple(builder, array.shape, given.ndim)
                    columns = shape[-1] if given.ndim == 2 else ir.Constant(_INT64, 1)
                    values += [array.data, array.nitems, columns]
                else:
                    values.append(context.cast(builder, value, given, types.float64))
            function_type = ir.FunctionType(ir.VoidType(), [v.type for v in values])
            builder.call(builder.inttoptr(address, function_type.as_pointer()), values)
            return context.get_dummy_value()

        return types.void(kernels, *arg_types), codegen

    parameters = [
        inspect.Parameter(name, inspect.Parameter.POSITIONAL_OR_KEYWORD)
        for name in ("typingctx", "kernels", *spec.args)
    ]
    definition.__signature__ = inspect.Signature(parameters)  # type: ignore[attr-defined]
    definition.__name__ = definition.__qualname__ = spec.name
    definition.__doc__ = f"Call kernel ``{spec.name}``: {spec.doc}"
    return intrinsic(definition)


residual = _caller(SPECS["residual"])
equilibrium = _caller(SPECS["equilibrium"])
mass = _caller(SPECS["mass"])
rate_matrix = _caller(SPECS["rate_matrix"])
characteristic_terms = _caller(SPECS["characteristic_terms"])
mass_forcing = _caller(SPECS["mass_forcing"])
drive_torque = _caller(SPECS["drive_torque"])
parameter_jacobian = _caller(SPECS["parameter_jacobian"])
linearization = _caller(SPECS["linearization"])

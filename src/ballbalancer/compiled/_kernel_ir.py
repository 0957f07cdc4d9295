"""Generated kernels as LLVM IR, emitted straight into the numba drivers that call them.

A kernel is straight-line arithmetic (sympy CSE output, see :mod:`._codegen`): loads of the
coordinates and parameters, a few thousand ``+ − × ÷``, integer powers, ``sin``/``cos``, and
stores into the output arrays.  Numba's front end types and lowers such code at about a
millisecond a statement and then recompiles it in every function that links it, which made
the cold start take ~10 s.  Here each kernel is written as a plain Python function (readable,
and runnable as a pure-Python reference), parsed once with :mod:`ast`, and turned by
:func:`kernel` into a numba ``@intrinsic`` whose code generation emits the LLVM IR directly,
once per LLVM module that calls it (~15× faster to compile: 0.04 s instead of 0.67 s for
E and ∂E/∂q of n = 2).  The numeric operations are the ones numba would emit — IEEE, no
fast-math, ``x**k`` as repeated products, ``math.sin`` as ``llvm.sin.f64`` — so the results
are bit-for-bit those of the numba-compiled Python function (tested).

Only what the generator prints is accepted; anything else is a :class:`KernelSyntaxError`
naming the kernel and the line.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.errors import TypingError
from numba.extending import intrinsic

from ._assemble import KERNEL_MARK

__all__ = ["KernelSyntaxError", "kernel", "parse_kernel"]

_DOUBLE = ir.DoubleType()
_INT64 = ir.IntType(64)
_UNARY_FUNCTIONS = {  # math.<name>: LLVM intrinsic, as numba lowers them
    "sin": "llvm.sin.f64",
    "cos": "llvm.cos.f64",
    "sqrt": "llvm.sqrt.f64",
    "exp": "llvm.exp.f64",
    "log": "llvm.log.f64",
    "fabs": "llvm.fabs.f64",
}
_CONSTANTS = {"pi": 3.141592653589793, "e": 2.718281828459045}


class KernelSyntaxError(ValueError):
    """A kernel uses a construct the IR emitter does not translate."""


@dataclass(frozen=True)
class ParsedKernel:
    """A kernel's name, arguments and body, and each argument's role found from its use:
    ``arrays`` (name → index rank; 0 if only ever filled whole), ``scalars``; arguments in
    neither are unused (accepted, not passed on)."""

    name: str
    args: tuple[str, ...]
    arrays: Mapping[str, int]
    scalars: frozenset[str]
    outputs: frozenset[str]
    body: tuple[ast.stmt, ...]


def _fail(name: str, node: ast.AST, why: str) -> KernelSyntaxError:
    return KernelSyntaxError(f"kernel {name}, line {getattr(node, 'lineno', '?')}: {why}")


def parse_kernel(source: str) -> ParsedKernel:
    """Parse a kernel's source (one ``def``) and find each argument's role from its use."""
    tree = ast.parse(textwrap.dedent(source))
    if len(tree.body) != 1 or not isinstance(tree.body[0], ast.FunctionDef):
        raise KernelSyntaxError("a kernel's source must be exactly one function definition")
    func = tree.body[0]
    name = func.name.removesuffix("_py")
    args = tuple(a.arg for a in func.args.args)
    arrays: dict[str, int] = {}
    outputs: set[str] = set()
    body = [
        s
        for s in func.body
        if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))  # docstring
    ]
    array_names: set[int] = set()
    nodes = list(ast.walk(ast.Module(body=body, type_ignores=[])))
    for node in nodes:
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name):
            array = node.value.id
            array_names.add(id(node.value))
            if array not in args:
                raise _fail(name, node, f"{array!r} is not an argument")
            rank = 0 if _is_fill_target(node.slice) else (
                len(node.slice.elts) if isinstance(node.slice, ast.Tuple) else 1)  # fmt: skip
            known = arrays.get(array, 0)
            if rank and known and rank != known:
                raise _fail(name, node, f"{array!r} indexed with {rank} and {known} indices")
            arrays[array] = rank or known
            if isinstance(node.ctx, ast.Store):
                outputs.add(array)
    scalars = {
        node.id
        for node in nodes
        if isinstance(node, ast.Name) and node.id in args and id(node) not in array_names
    }
    if scalars & arrays.keys():
        raise _fail(name, func, f"{sorted(scalars & arrays.keys())} used as arrays and numbers")
    return ParsedKernel(name, args, arrays, frozenset(scalars), frozenset(outputs), tuple(body))


def _is_fill_target(index: ast.expr) -> bool:
    """``a[:]`` or ``a[...]``: the whole array."""
    return isinstance(index, ast.Slice) or (
        isinstance(index, ast.Constant) and index.value is Ellipsis
    )


class _Emitter:
    """Emits one kernel's body into an LLVM function of (data, items[, row]) per array."""

    def __init__(self, parsed: ParsedKernel, function: ir.Function) -> None:
        self.parsed = parsed
        self.module = function.module
        self.builder = ir.IRBuilder(function.append_basic_block("entry"))
        self.values: dict[str, ir.Value] = {}
        self.arrays: dict[str, tuple[ir.Value, ir.Value, ir.Value | None]] = {}
        params = iter(function.args)
        for name in parsed.args:
            if name in parsed.scalars:
                self.values[name] = next(params)
            elif name in parsed.arrays:
                data, items = next(params), next(params)
                row = next(params) if parsed.arrays[name] == 2 else None
                self.arrays[name] = (data, items, row)

    def emit(self) -> None:
        for statement in self.parsed.body:
            self._statement(statement)
        self.builder.ret_void()

    def _statement(self, node: ast.stmt) -> None:
        if not (isinstance(node, ast.Assign) and len(node.targets) == 1):
            raise _fail(self.parsed.name, node, "only single assignments are allowed")
        target = node.targets[0]
        if isinstance(target, ast.Name):
            self.values[target.id] = self._expr(node.value)
        elif isinstance(target, ast.Subscript) and _is_fill_target(target.slice):
            data, items, _ = self.arrays[target.value.id]  # type: ignore[union-attr]
            if not (isinstance(node.value, ast.Constant) and node.value.value == 0):
                raise _fail(self.parsed.name, node, "whole arrays can only be set to 0")
            size = self.builder.mul(items, ir.Constant(_INT64, 8))
            cgutils.memset(self.builder, data, size, 0)
        elif isinstance(target, ast.Subscript):
            self.builder.store(self._expr(node.value), self._address(target))
        else:
            raise _fail(self.parsed.name, node, "unsupported assignment target")

    def _address(self, node: ast.Subscript) -> ir.Value:
        data, _, row = self.arrays[node.value.id]  # type: ignore[union-attr]
        index = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
        offsets = []
        for item in index:
            if not (isinstance(item, ast.Constant) and isinstance(item.value, int)):
                raise _fail(self.parsed.name, node, "indices must be integer literals")
            offsets.append(item.value)
        flat: ir.Value = ir.Constant(_INT64, offsets[-1])
        if len(offsets) == 2:
            flat = self.builder.add(self.builder.mul(ir.Constant(_INT64, offsets[0]), row), flat)
        return self.builder.gep(data, [flat])

    def _function(self, name: str, arity: int = 1) -> ir.Function:
        existing = self.module.globals.get(name)
        if existing is not None:
            return existing
        return ir.Function(self.module, ir.FunctionType(_DOUBLE, [_DOUBLE] * arity), name)

    def _expr(self, node: ast.expr) -> ir.Value:
        b = self.builder
        if isinstance(node, ast.Name):
            if node.id not in self.values:
                raise _fail(self.parsed.name, node, f"{node.id!r} used before it is assigned")
            return self.values[node.id]
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return ir.Constant(_DOUBLE, float(node.value))
        if isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Load):
            return b.load(self._address(node))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return b.fneg(self._expr(node.operand))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.UAdd):
            return self._expr(node.operand)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            return self._power(node)
        if isinstance(node, ast.BinOp):
            operation = {ast.Add: b.fadd, ast.Sub: b.fsub, ast.Mult: b.fmul, ast.Div: b.fdiv}
            emit = operation.get(type(node.op))
            if emit is None:
                raise _fail(self.parsed.name, node, f"operator {type(node.op).__name__}")
            return emit(self._expr(node.left), self._expr(node.right))
        if _is_math(node) and node.attr in _CONSTANTS:  # type: ignore[union-attr]
            return ir.Constant(_DOUBLE, _CONSTANTS[node.attr])  # type: ignore[union-attr]
        if isinstance(node, ast.Call) and _is_math(node.func):
            name = node.func.attr  # type: ignore[union-attr]
            arguments = [self._expr(a) for a in node.args]
            if name in _UNARY_FUNCTIONS and len(arguments) == 1:
                return b.call(self._function(_UNARY_FUNCTIONS[name]), arguments)
            if name == "atan2" and len(arguments) == 2:
                return b.call(self._function("atan2", 2), arguments)
            raise _fail(self.parsed.name, node, f"math.{name} is not supported")
        raise _fail(self.parsed.name, node, f"unsupported expression {ast.dump(node)[:60]}")

    def _power(self, node: ast.BinOp) -> ir.Value:
        base = self._expr(node.left)
        exponent = node.right
        sign = 1
        if isinstance(exponent, ast.UnaryOp) and isinstance(exponent.op, ast.USub):
            sign, exponent = -1, exponent.operand
        if isinstance(exponent, ast.Constant) and isinstance(exponent.value, int):
            # numba's float ** int: repeated squaring, then 1/x for negative powers
            return self._integer_power(base, sign * exponent.value)
        power = self._function("llvm.pow.f64", 2)
        return self.builder.call(power, [base, self._expr(node.right)])

    def _integer_power(self, base: ir.Value, exponent: int) -> ir.Value:
        b = self.builder
        result: ir.Value | None = None
        factor, remaining = base, abs(exponent)
        while remaining:
            if remaining & 1:
                result = factor if result is None else b.fmul(result, factor)
            remaining >>= 1
            if remaining:
                factor = b.fmul(factor, factor)
        one = ir.Constant(_DOUBLE, 1.0)
        if result is None:
            return one
        return b.fdiv(one, result) if exponent < 0 else result


def _is_math(node: ast.expr) -> bool:
    """``math.<attribute>``."""
    return (
        isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Name)
        and node.value.id == "math"
    )


def _llvm_parameters(parsed: ParsedKernel) -> list[ir.Type]:
    params: list[ir.Type] = []
    for name in parsed.args:
        if name in parsed.scalars:
            params.append(_DOUBLE)
        elif name in parsed.arrays:
            params += [_DOUBLE.as_pointer(), _INT64]
            params += [_INT64] if parsed.arrays[name] == 2 else []
    return params


def _check_types(parsed: ParsedKernel, arg_types: tuple[types.Type, ...]) -> None:
    if len(arg_types) != len(parsed.args):
        raise TypingError(
            f"kernel {parsed.name} takes {len(parsed.args)} arguments, got {len(arg_types)}"
        )
    for name, given in zip(parsed.args, arg_types, strict=True):
        if name in parsed.scalars and not isinstance(given, types.Float | types.Integer):
            raise TypingError(f"kernel {parsed.name}: {name} must be a number, got {given}")
        if name not in parsed.arrays:
            continue
        rank = parsed.arrays[name]
        ok = (
            isinstance(given, types.Array)
            and given.dtype == types.float64
            and (given.ndim == rank or rank == 0)
            and given.layout == "C"
            and (given.mutable or name not in parsed.outputs)
        )
        if not ok:
            shape = f"{rank}-d " if rank else ""
            raise TypingError(
                f"kernel {parsed.name}: {name} must be a C-contiguous float64 {shape}array"
                f"{' (writable)' if name in parsed.outputs else ''}, got {given}"
            )


def kernel(py_func: Callable[..., None]) -> Callable[..., None]:
    """The numba intrinsic of a generated kernel (callable from jitted code only).

    ``py_func`` stays a plain Python function: the same kernel, uncompiled.  Its source is
    parsed when a jitted caller is first compiled, not on import (warm starts load machine
    code and never need it).
    """
    names = tuple(inspect.signature(py_func).parameters)
    name = py_func.__name__.removesuffix("_py")
    symbol = f"ballbalancer_kernel_{name}"

    @lru_cache(maxsize=1)
    def parsed_kernel() -> ParsedKernel:
        return parse_kernel(inspect.getsource(py_func))

    def definition(typingctx, *arg_types):  # noqa: ARG001 - numba's intrinsic protocol
        parsed = parsed_kernel()
        _check_types(parsed, arg_types)

        def codegen(context, builder, signature, args):
            module = builder.module
            function = module.globals.get(symbol)
            if function is None:
                function = ir.Function(
                    module, ir.FunctionType(ir.VoidType(), _llvm_parameters(parsed)), symbol
                )
                function.linkage = "internal"
                _Emitter(parsed, function).emit()
            call_args: list[ir.Value] = []
            for name, given, value in zip(parsed.args, signature.args, args, strict=True):
                if name in parsed.arrays:
                    array = context.make_array(given)(context, builder, value)
                    call_args += [array.data, array.nitems]
                    if parsed.arrays[name] == 2:
                        call_args.append(cgutils.unpack_tuple(builder, array.shape, 2)[1])
                elif name in parsed.scalars:
                    call_args.append(context.cast(builder, value, given, types.float64))
            builder.call(function, call_args)
            return context.get_dummy_value()

        return types.void(*arg_types), codegen

    parameters = [inspect.Parameter("typingctx", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    parameters += [inspect.Parameter(a, inspect.Parameter.POSITIONAL_OR_KEYWORD) for a in names]
    definition.__signature__ = inspect.Signature(parameters)  # type: ignore[attr-defined]
    definition.__name__ = definition.__qualname__ = name
    definition.__doc__ = py_func.__doc__
    compiled = intrinsic(definition)
    setattr(compiled, KERNEL_MARK, py_func)
    return compiled

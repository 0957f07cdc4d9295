"""Generated kernels as LLVM IR: plain Python functions of straight-line arithmetic in,
C-ABI LLVM functions out.

A kernel is sympy CSE output (:mod:`._codegen`): loads of the coordinates and parameters, a
few thousand ``+ − × ÷``, integer powers, ``sin``/``cos``, and stores into the output
arrays.  Each is written as a plain Python function (readable, and runnable as a
pure-Python reference), parsed with :mod:`ast`, and emitted by :func:`emit_kernels` as an
LLVM function with the ABI of :mod:`._kernels` — far faster to compile than numba's front
end would be (it types and lowers such code at about a millisecond a statement).  The
operations are the ones numba emits for the same Python — IEEE, no fast-math, ``x**k`` as
repeated products, ``math.sin`` as ``llvm.sin.f64`` — so the results are bit for bit those
of the numba-compiled Python function (tested).

Only what the generator prints is accepted; anything else is a :class:`KernelSyntaxError`
naming the kernel and the line.
"""

from __future__ import annotations

import ast
import textwrap
from collections.abc import Mapping
from dataclasses import dataclass

from llvmlite import ir
from numba.core import cgutils

from ._kernels import SCALAR_ARGUMENTS

__all__ = ["KernelSyntaxError", "emit_kernels", "kernel_symbol", "parse_kernel", "split_kernels"]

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
    name = func.name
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
            if _is_fill_target(node.slice):
                rank = 0
            else:
                rank = len(node.slice.elts) if isinstance(node.slice, ast.Tuple) else 1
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
    misused = (scalars - SCALAR_ARGUMENTS) | (arrays.keys() & SCALAR_ARGUMENTS)
    if misused:
        raise _fail(name, func, f"{sorted(misused)}: only {sorted(SCALAR_ARGUMENTS)} are numbers")
    return ParsedKernel(name, args, arrays, frozenset(scalars), frozenset(outputs), tuple(body))


def _is_fill_target(index: ast.expr) -> bool:
    """``a[:]`` or ``a[...]``: the whole array."""
    return isinstance(index, ast.Slice) or (
        isinstance(index, ast.Constant) and index.value is Ellipsis
    )


class _Emitter:
    """Emits one kernel's body into an LLVM function of (data, items, columns) per array."""

    def __init__(self, parsed: ParsedKernel, function: ir.Function) -> None:
        self.parsed = parsed
        self.module = function.module
        self.builder = ir.IRBuilder(function.append_basic_block("entry"))
        self.values: dict[str, ir.Value] = {}
        self.arrays: dict[str, tuple[ir.Value, ir.Value, ir.Value]] = {}
        params = iter(function.args)
        for name in parsed.args:
            if name in SCALAR_ARGUMENTS:
                self.values[name] = next(params)
            else:
                self.arrays[name] = (next(params), next(params), next(params))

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
            data, items, _ = self.arrays[_array_name(target)]
            if not (isinstance(node.value, ast.Constant) and node.value.value == 0):
                raise _fail(self.parsed.name, node, "whole arrays can only be set to 0")
            size = self.builder.mul(items, ir.Constant(_INT64, 8))
            cgutils.memset(self.builder, data, size, 0)
        elif isinstance(target, ast.Subscript):
            self.builder.store(self._expr(node.value), self._address(target))
        else:
            raise _fail(self.parsed.name, node, "unsupported assignment target")

    def _address(self, node: ast.Subscript) -> ir.Value:
        data, _, row = self.arrays[_array_name(node)]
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
        if isinstance(node, ast.Attribute) and _is_math(node) and node.attr in _CONSTANTS:
            return ir.Constant(_DOUBLE, _CONSTANTS[node.attr])
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and _is_math(node.func)
        ):
            name = node.func.attr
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


def _array_name(node: ast.Subscript) -> str:
    """The array of a subscript; every subscript is of an argument (checked when parsed)."""
    assert isinstance(node.value, ast.Name)
    return node.value.id


def _is_math(node: ast.expr) -> bool:
    """``math.<attribute>``."""
    return (
        isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Name)
        and node.value.id == "math"
    )


def kernel_symbol(name: str) -> str:
    """The machine-code symbol of kernel ``name``."""
    return f"ballbalancer_kernel_{name}"


def _llvm_parameters(parsed: ParsedKernel) -> list[ir.Type]:
    """The ABI of :mod:`._kernels`: a double per scalar, (data, items, columns) per array."""
    params: list[ir.Type] = []
    for name in parsed.args:
        if name in SCALAR_ARGUMENTS:
            params.append(_DOUBLE)
        else:
            params += [_DOUBLE.as_pointer(), _INT64, _INT64]
    return params


def split_kernels(source: str) -> dict[str, str]:
    """The source of each kernel function in a part's text, by kernel name."""
    tree = ast.parse(source)
    return {
        node.name: ast.get_source_segment(source, node) or ""
        for node in tree.body
        if isinstance(node, ast.FunctionDef)
    }


def emit_kernels(source: str, module_name: str) -> ir.Module:
    """An LLVM module with one external function per kernel of ``source`` (a part's text),
    named :func:`kernel_symbol`."""
    module = ir.Module(name=module_name)
    for text in split_kernels(source).values():
        parsed = parse_kernel(text)
        function = ir.Function(
            module,
            ir.FunctionType(ir.VoidType(), _llvm_parameters(parsed)),
            kernel_symbol(parsed.name),
        )
        _Emitter(parsed, function).emit()
    return module

"""Kernels emitted as LLVM IR (compiled._kernel_ir) against the same Python compiled by numba."""

import linecache
import math
import textwrap

import numba
import numpy as np
import pytest
from numba.core.errors import TypingError

from ballbalancer.compiled._assemble import KERNEL_MARK
from ballbalancer.compiled._kernel_ir import KernelSyntaxError, kernel, parse_kernel
from ballbalancer.compiled._model import _load_part
from helpers import SEED, kernel_arguments


def _kernels(module) -> list[str]:
    """The kernels defined in ``module`` (not those it imports from the core module)."""
    found = vars(module)
    return sorted(n for n, v in found.items() if hasattr(v, KERNEL_MARK) and f"{n}_py" in found)


@pytest.mark.parametrize(("n_balls", "frame", "part"), [(2, "rotating", "core"),
                         (2, "rotating", "linear"), (2, "rotating", "transient"),
                         (3, "stationary", "transient")])  # fmt: skip
def test_ir_kernels_equal_numba_compiled_python_bit_for_bit(n_balls, frame, part) -> None:
    """The IR emitter does what numba does with the kernel's Python: identical results."""
    _, module = _load_part(n_balls, frame, part)
    rng = np.random.default_rng(SEED)
    names = _kernels(module)
    assert names, "no kernels in the module"
    for name in names:
        python = getattr(module, f"{name}_py")
        reference = numba.njit(error_model="numpy")(python)
        for _ in range(3):
            args, ir_args, inputs = kernel_arguments(python, n_balls, rng)
            numba_args = [v.copy() if isinstance(v, np.ndarray) else v for v in ir_args]
            python_args = [v.copy() if isinstance(v, np.ndarray) else v for v in ir_args]
            getattr(module, f"call_{name}")(*ir_args)
            reference(*numba_args)
            python(*python_args)
            for a, ours, theirs, plain in zip(args, ir_args, numba_args, python_args, strict=True):
                if a in inputs:
                    continue
                assert np.isfinite(ours).all(), f"{name}: {a} has unset entries"
                np.testing.assert_array_equal(ours, theirs, err_msg=f"{name}: {a}")
                # CPython's float ** int is one pow() call, numba's is repeated products
                tolerance = 1e-13 * np.abs(plain).max()
                np.testing.assert_allclose(ours, plain, rtol=1e-13, atol=tolerance, err_msg=name)


def _compile(source: str):
    """The intrinsic of a kernel given as text (registered with linecache for inspect)."""
    text = textwrap.dedent(source)
    filename = f"<kernel {len(linecache.cache)}>"
    linecache.cache[filename] = (len(text), None, text.splitlines(True), filename)
    namespace: dict = {"math": math}
    exec(compile(text, filename, "exec"), namespace)
    return kernel(next(v for k, v in namespace.items() if k.endswith("_py")))


def test_integer_powers_constants_and_functions() -> None:
    source = """
    def demo_py(q, p, out):
        x = q[0]
        y = q[1]
        out[:] = 0.0
        out[0] = x**3 + x**(-2) - (1/2)*y
        out[1] = math.sqrt(y) + math.exp(x) + math.log(y) + math.atan2(x, y) + math.pi
        out[2] = x**0.5 + (+x) - (-y)
    """
    demo = _compile(source)

    @numba.njit
    def run(q, p, out):
        demo(q, p, out)

    q = np.array([1.7, 0.3])
    out = np.full(4, np.nan)
    run(q, np.zeros(1), out)
    x, y = q
    np.testing.assert_allclose(out[:3], [x**3 + x**-2 - y / 2,
                               np.sqrt(y) + np.exp(x) + np.log(y) + np.arctan2(x, y) + np.pi,
                               np.sqrt(x) + x + y], rtol=1e-15)  # fmt: skip
    assert out[3] == 0.0  # the whole-array fill


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("out[0] = math.tanh(q[0])", "math.tanh is not supported"),
        ("out[0] = q[0] % 2.0", "operator Mod"),
        ("out[0] = w", "'w' used before it is assigned"),
        ("out[0], out[1] = 1.0, 2.0", "unsupported assignment target"),
        ("out[:] = 1.0", "whole arrays can only be set to 0"),
        ("out[0] = other[0]", "'other' is not an argument"),
        ("out[0] = q[0 + 1]", "indices must be integer literals"),
        ("out[0] += 1.0", "only single assignments are allowed"),
    ],
)
def test_unsupported_constructs_are_named(body: str, message: str) -> None:
    source = f"def bad_py(q, out):\n    {body}\n"
    demo = _compile(source)

    @numba.njit
    def run(q, out):
        demo(q, out)

    with pytest.raises((KernelSyntaxError, TypingError), match=message) as raised:
        parse_kernel(source)
        run(np.zeros(2), np.zeros(2))
    assert "kernel bad" in str(raised.value)


def test_argument_types_are_checked() -> None:
    _, module = _load_part(2, "rotating", "core")
    q = np.zeros(7)
    p = np.ones(17)
    with pytest.raises(TypingError, match="J must be a C-contiguous float64 2-d array"):
        module.call_equilibrium(q, p, np.empty(7), np.empty((7, 7), order="F"))
    with pytest.raises(TypingError, match="E must be a C-contiguous float64 1-d array"):
        module.call_equilibrium(q, p, np.empty(7, dtype=np.float32), np.empty((7, 7)))
    read_only = np.empty(7)
    read_only.setflags(write=False)
    with pytest.raises(TypingError, match=r"E must be .* \(writable\)"):
        module.call_residual(q, p, read_only)

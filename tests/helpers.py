"""Numeric forms of the symbolic models and random physical states, shared by the tests;
figure checks; and :func:`refused`, the check of a command line refused as bad input."""

from __future__ import annotations

import io
from functools import cache
from pathlib import Path

import numpy as np
import sympy as sp
from matplotlib.figure import Figure
from PIL import Image
from typer.testing import CliRunner

from ballbalancer.case import PARAMETER_NAMES
from ballbalancer.cli import app
from ballbalancer.model import derive

SEED = 20261213
#: The shipped reference case file.
REFERENCE = str(Path(__file__).resolve().parent.parent / "examples" / "reference.toml")


def refused(args: list[str], *words: str) -> str:
    """The stderr of ``ballbalancer args``, after asserting that it exited with status 2,
    without a traceback, and that stderr holds each of ``words``."""
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, (args, result.output)
    assert "Traceback" not in result.output
    for word in words:
        assert word in result.stderr, (args, result.stderr)
    return result.stderr


@cache
def numeric_model(n_balls: int, route: str = "lagrange", frame: str = "rotating"):
    """``(M, f, E)`` as numpy functions: ``M(q, u, params, omega_d)``, ``f(...)``, ``E(q, p)``."""
    model = derive(n_balls, route=route, torsional_damping_frame=frame)
    s = model.symbols
    args = (s.q, s.u, s.params, s.omega_d)
    mass = sp.lambdify(args, model.mass_matrix, cse=True)
    forcing_matrix = sp.lambdify(args, model.forcing, cse=True)
    equilibrium = sp.lambdify((s.q, s.params), list(model.equilibrium.equations), cse=True)

    def forcing(q, u, params, omega_d):
        return np.asarray(forcing_matrix(q, u, params, omega_d), dtype=float).ravel()

    return mass, forcing, equilibrium


def random_parameters(rng: np.random.Generator, *, offsets: bool = True) -> np.ndarray:
    """Physically plausible random parameters in the order of PARAMETER_NAMES."""
    values = {
        "m": rng.uniform(0.5, 3.0),
        "eps": rng.uniform(1e-4, 2e-3),
        "psi": rng.uniform(-np.pi, np.pi),
        "m_b": rng.uniform(5e-3, 5e-2),
        "R": rng.uniform(0.02, 0.1),
        "k": rng.uniform(1e3, 1e5),
        "c": rng.uniform(0.0, 50.0),
        "k_T": rng.uniform(1e2, 1e4),
        "c_T": rng.uniform(0.0, 2.0),
        "c_b": rng.uniform(0.0, 0.05),
        "J_T": rng.uniform(1e-3, 5e-3),
        "J_p": rng.uniform(1e-3, 5e-3),
        "theta": rng.uniform(-0.3, 0.3),
        "omega": rng.uniform(50.0, 500.0),
        "e_z": rng.uniform(-0.02, 0.02) if offsets else 0.0,
        "e_x": rng.uniform(-0.01, 0.01) if offsets else 0.0,
        "e_y": rng.uniform(-0.01, 0.01) if offsets else 0.0,
    }
    return np.array([values[name] for name in PARAMETER_NAMES])


def random_state(rng: np.random.Generator, n_balls: int) -> tuple[np.ndarray, np.ndarray]:
    """A generic (q, q̇): millimetre whirl, tenths-of-a-radian tilts, any ball angles."""
    q = np.concatenate(
        [rng.normal(0, 1e-3, 3), rng.normal(0, 0.2, 2), rng.uniform(0, 2 * np.pi, n_balls)]
    )
    u = np.concatenate([rng.normal(0, 0.1, 3), rng.normal(0, 5.0, 2), rng.normal(0, 50, n_balls)])
    return q, u


def kernel_arguments(function, n_balls: int, rng: np.random.Generator) -> tuple[list, list, set]:
    """Arguments for a generated kernel (its Python function or its machine code): random inputs
    (q, u, a, p, ω̇) and NaN-filled outputs (a kernel must set every entry, zeros too).
    Returns (argument names, values, names of the inputs)."""
    size = 5 + n_balls
    q, u = random_state(rng, n_balls)
    inputs = {"q": q, "u": u, "a": rng.normal(0, 100, size), "p": random_parameters(rng),
              "omega_d": float(rng.normal(0, 50))}  # fmt: skip
    square = (size, size)
    outputs = {"M": square, "f": (size,), "E": (size,), "J": square, "G": square,
               "Jp": (size, len(PARAMETER_NAMES)), "numerator": (n_balls,),
               "norm_sq": (n_balls,), "Jq": square, "Ju": square, "tau": (1,)}  # fmt: skip
    names = list(function.__code__.co_varnames[: function.__code__.co_argcount])
    values = [inputs[a] if a in inputs else np.full(outputs[a], np.nan) for a in names]
    return names, values, set(inputs)


def random_layout_parameters(rng: np.random.Generator, layout) -> np.ndarray:
    """Random physical values of every parameter of a layout, in its order: those of
    :func:`random_parameters`, each further plane like plane 1, couple unbalance of a few
    hundredths of a radian, 3–8 mm balls, bearings 50–200 mm either side of C, g, φ."""
    base = dict(zip(PARAMETER_NAMES, random_parameters(rng), strict=True))
    values = {}
    for name in layout.parameter_names():
        if name in base:
            values[name] = base[name]
        elif name == "chi":
            values[name] = rng.uniform(-0.05, 0.05)
        elif name in ("psi_chi", "phi"):
            values[name] = rng.uniform(-np.pi, np.pi)
        elif name == "r" or name.startswith("r_"):
            values[name] = rng.uniform(3e-3, 8e-3)
        elif name.startswith("z_brg"):
            side = -1.0 if int(name[5:]) % 2 else 1.0
            values[name] = side * rng.uniform(0.05, 0.2)
        elif name.startswith(("k_brg", "kx_brg", "ky_brg")) or name == "k_z":
            values[name] = rng.uniform(1e3, 1e5)
        elif name.startswith("c_brg") or name == "c_z":
            values[name] = rng.uniform(0.0, 50.0)
        elif name == "g":
            values[name] = 9.80665
        else:  # a further plane's copy of a plane-1 parameter: "theta_2" -> like theta
            plane_base = name.rsplit("_", 1)[0]
            values[name] = dict(zip(PARAMETER_NAMES, random_parameters(rng), strict=True))[
                plane_base
            ]
    return np.array([values[name] for name in layout.parameter_names()])


def random_layout_state(rng: np.random.Generator, layout) -> tuple[np.ndarray, np.ndarray]:
    """A generic (q, q̇) of a layout (see :func:`random_state`)."""
    return random_state(rng, layout.n_balls)


def not_blank(png: bytes, minimum_std: float = 8.0) -> bool:
    """Whether a rendered figure shows something: grey levels that vary, some dark ink."""
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    return pixels.std() > minimum_std and (pixels < 200).mean() > 0.005


def render_png(fig: Figure) -> bytes:
    """The figure as PNG bytes (80 dpi)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=80)
    return buffer.getvalue()


def labels_have_units(fig: Figure) -> None:
    """Every axis label of the figure names its unit in brackets."""
    for ax in fig.axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            if label:
                assert "[" in label and "]" in label, label

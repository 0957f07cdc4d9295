"""The public names of the package, loaded on first use."""

import subprocess
import sys
from pathlib import Path

import pytest

import ballbalancer


def test_every_public_name_resolves() -> None:
    for name in ballbalancer.__all__:
        assert getattr(ballbalancer, name) is not None, name
    assert set(ballbalancer.__all__) <= set(dir(ballbalancer))
    with pytest.raises(AttributeError, match="module 'ballbalancer' has no attribute 'nope'"):
        ballbalancer.nope  # noqa: B018


def test_simulate_is_the_function_whatever_was_imported_first() -> None:
    code = (
        "import ballbalancer.simulate._simulate, ballbalancer as bb; "
        "from ballbalancer import simulate; "
        "assert callable(simulate) and simulate is bb.simulate "
        "and simulate.__module__ == 'ballbalancer.simulate._simulate'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_reading_a_case_does_not_import_sympy_or_the_integrators() -> None:
    code = (
        "import sys, ballbalancer as bb; bb.load_case('examples/reference.toml'); "
        "heavy = {'sympy', 'scipy.integrate', 'numba'} & set(sys.modules); "
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[1])

"""The public names of the package, loaded on first use, and the layering rules of src."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import ballbalancer

SRC = Path(ballbalancer.__file__).parent


def test_every_public_name_resolves() -> None:
    for name in ballbalancer.__all__:
        assert getattr(ballbalancer, name) is not None, name
    assert set(ballbalancer.__all__) <= set(dir(ballbalancer))
    with pytest.raises(AttributeError, match="nope"):
        ballbalancer.nope  # noqa: B018


def test_simulate_is_the_function_whatever_was_imported_first() -> None:
    code = (
        "import ballbalancer.transient._simulate, ballbalancer as bb; "
        "from ballbalancer import simulate; "
        "assert callable(simulate) and simulate is bb.simulate "
        "and simulate.__module__ == 'ballbalancer.transient._simulate'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_reading_a_case_does_not_import_sympy_or_the_integrators() -> None:
    code = (
        "import sys, ballbalancer as bb; bb.load_case('examples/reference.toml'); "
        "heavy = {'sympy', 'scipy.integrate', 'numba'} & set(sys.modules); "
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[1])


def test_finding_equilibria_does_not_import_sympy_or_the_integrators() -> None:
    code = (
        "import sys, ballbalancer as bb; bb.find_equilibria(bb.reference_case()); "
        "heavy = {'sympy', 'scipy.integrate'} & set(sys.modules); "
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def _sources() -> list[Path]:
    return [p for p in SRC.rglob("*.py") if "_generated" not in p.parts]


def test_no_private_name_is_imported_across_modules() -> None:
    """``from x import _name`` only for sibling modules of one package (``from . import
    _kinematics``); a private function, class or constant is promoted instead."""
    found = []
    for path in _sources():
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom):
                continue
            for alias in node.names:
                sibling_module = node.level == 1 and node.module is None
                dunder = alias.name.startswith("__")
                if alias.name.startswith("_") and not (sibling_module or dunder):
                    found.append(f"{path.relative_to(SRC)}: from {node.module} import {alias.name}")
    assert not found, found


def test_the_formatter_owns_the_layout() -> None:
    skipped = [str(p.relative_to(SRC)) for p in _sources() if "fmt: skip" in p.read_text()]
    assert not skipped, skipped


def test_modules_stay_small() -> None:
    large = {
        str(p.relative_to(SRC)): n
        for p in _sources()
        if (n := len(p.read_text().splitlines())) > 600
    }
    assert not large, large

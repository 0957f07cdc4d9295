"""First runs: drivers interpreted while they compile in the background (compiled._tiers)."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ballbalancer import find_equilibria, reference_case
from ballbalancer.compiled import compile_model
from ballbalancer.compiled._tiers import (
    compile_policy,
    interpreted,
    is_ready,
    mark_ready,
    marker_path,
    start_background_compile,
)

REFERENCE = Path(__file__).resolve().parents[1] / "examples" / "reference.toml"


def _without_timing(found) -> dict:
    result = found.to_dict()
    result["counters"].pop("wall_time_s")
    result["counters"].pop("drivers")
    return result


@pytest.mark.parametrize(
    "overrides",
    [
        {},
        {"balancer.balls": "1", "balancer.tilt": "10 deg", "operation.speed": "150 rad/s"},
        {"balancer.balls": "3", "balancer.tilt": "0.3 rad", "balancer.axial_offset": "5 mm",
         "support.torsional_damping_frame": "stationary"},
        {"balancer.tilt": "0 deg"},  # the classical planar balancer
        {"rotor.eccentricity": "1 mm"},  # the capacity limit m ε = n m_b R: singular Jacobians
    ],
)  # fmt: skip
def test_interpreted_drivers_find_the_same_equilibria_bit_for_bit(overrides, monkeypatch) -> None:
    case = reference_case().with_overrides(overrides)
    monkeypatch.setenv("BALLBALANCER_COMPILE", "foreground")
    compiled = find_equilibria(case)
    monkeypatch.setenv("BALLBALANCER_COMPILE", "interpreted")
    plain = find_equilibria(case)
    assert (compiled.drivers, plain.drivers) == ("compiled", "interpreted")
    assert _without_timing(plain) == _without_timing(compiled)
    assert len(compiled.equilibria) >= 1


def test_policy_is_validated(monkeypatch) -> None:
    monkeypatch.setenv("BALLBALANCER_COMPILE", "lazy")
    with pytest.raises(ValueError, match="BALLBALANCER_COMPILE = 'lazy': must be one of"):
        compile_policy()
    monkeypatch.setenv("BALLBALANCER_COMPILE", "")
    assert compile_policy() == "background"


def test_interpreted_needs_a_jitted_function() -> None:
    with pytest.raises(TypeError, match="is not a jitted function"):
        interpreted(len)


def test_interpreted_driver_calls_no_compiled_driver() -> None:
    """Every jitted function the driver reaches is converted; only kernels stay compiled."""
    module = compile_model(2).module
    plain = interpreted(module.newton_starts)
    names = plain.__globals__
    assert not hasattr(names["newton_solve"], "py_func")  # a plain function
    assert not hasattr(names["newton_solve"].__globals__["lu_solve"], "py_func")
    lu_names = names["newton_solve"].__globals__["lu_solve"].__globals__
    assert not hasattr(lu_names["_lu_factor"], "py_func")
    assert hasattr(names["equilibrium"], "py_func")  # the compiled call_equilibrium entry


class _Model:
    """Enough of a CompiledModel for the marker and lock functions."""

    def __init__(self, folder: Path) -> None:
        self.path = folder / "kernels_demo.py"
        self.n_balls = 2
        self.torsional_damping_frame = "rotating"


def test_one_background_compile_at_a_time_and_stale_locks(tmp_path, monkeypatch) -> None:
    started: list[list[str]] = []
    monkeypatch.setattr(subprocess, "Popen", lambda command, **_: started.append(command))
    model = _Model(tmp_path)
    assert start_background_compile(model, "equilibria")
    assert not start_background_compile(model, "equilibria")  # the lock is held
    assert len(started) == 1 and started[0][-2] == "equilibria"
    lock = Path(started[0][-1])
    old = time.time() - 3600
    os.utime(lock, (old, old))  # a warm-up that died an hour ago
    assert start_background_compile(model, "equilibria")
    assert len(started) == 2
    assert not is_ready(model, "equilibria")
    mark_ready(model, "equilibria")
    assert is_ready(model, "equilibria")
    marker_path(model, "equilibria").write_text("python 2.7, numba 0.1\n")
    assert not is_ready(model, "equilibria")  # compiled by another runtime: not usable


def _cli_json(env: dict) -> dict:
    done = subprocess.run(
        [sys.executable, "-m", "ballbalancer", "equilibria", str(REFERENCE), "--json"],
        capture_output=True, text=True, env=env, check=True, timeout=300,
    )  # fmt: skip
    return json.loads(done.stdout)


def test_first_cli_run_is_interpreted_then_compiled(tmp_path) -> None:
    """A cold cache: the first run interprets the drivers and starts the warm-up process;
    after its marker appears, the next run uses compiled drivers; both answers identical."""
    env = {k: v for k, v in os.environ.items() if k != "BALLBALANCER_COMPILE"}
    env["BALLBALANCER_CACHE_DIR"] = str(tmp_path)
    first = _cli_json(env)
    assert first["counters"]["drivers"] == "interpreted"
    deadline = time.monotonic() + 240
    while not list(tmp_path.glob("*.equilibria.ready")):
        logs = [log.read_text() for log in tmp_path.glob("*.equilibria.log")]
        assert time.monotonic() < deadline, f"no warm-up marker; logs: {logs}"
        time.sleep(0.5)
    assert not list(tmp_path.glob("*.equilibria.lock"))
    second = _cli_json(env)
    assert second["counters"]["drivers"] == "compiled"
    for result in (first, second):
        result["counters"].pop("wall_time_s")
        result["counters"].pop("drivers")
    assert first == second
    assert np.isfinite(first["equilibria"][0]["whirl_radius"])


def test_no_interpreter_to_start_leaves_no_lock(tmp_path, monkeypatch) -> None:
    def fail(*_, **__):
        raise FileNotFoundError("no python here")

    monkeypatch.setattr(subprocess, "Popen", fail)
    model = _Model(tmp_path)
    assert not start_background_compile(model, "equilibria")
    assert not list(tmp_path.glob("*.lock"))


def test_kernels_imported_from_the_core_module_keep_their_compiled_entry() -> None:
    """The linear part's state matrix calls ``mass``, defined in the core module."""
    from ballbalancer.compiled._model import _load_part

    _, linear = _load_part(2, "rotating", "linear")
    plain = interpreted(linear.state_matrix)
    assert plain.__globals__["mass"] is compile_model(2).module.call_mass
    case = reference_case()
    y = np.concatenate([np.zeros(5), [0.4, 2.1], np.full(7, 0.01)])
    params = case.parameter_vector()
    compiled_out, plain_out = np.empty((14, 14)), np.empty((14, 14))
    assert linear.state_matrix(y, params, 0.0, compiled_out)
    assert plain(y, params, 0.0, plain_out)
    np.testing.assert_array_equal(plain_out, compiled_out)


def test_diverging_starts_end_the_same_and_silently_when_interpreted(monkeypatch) -> None:
    """Starts far outside the physical range overflow; compiled code is silent about it and
    so must the interpreted drivers be (warnings are errors in this test suite)."""
    from ballbalancer.analysis._scales import scales_of
    from ballbalancer.compiled._tiers import drivers

    case = reference_case()
    model = compile_model(2)
    scales = scales_of(case)
    starts = np.array([[1e200, -1e200, 1e200, 1e3, -1e3, 0.3, 2.0],
                       [0.0, 0.0, 0.0, 0.0, 0.0, 1.9, 4.4]])  # fmt: skip
    results = {}
    for policy in ("foreground", "interpreted"):
        monkeypatch.setenv("BALLBALANCER_COMPILE", policy)
        states = np.empty_like(starts)
        codes, iterations = np.empty(2, dtype=np.int64), np.empty(2, dtype=np.int64)
        residuals, pivots = np.empty(2), np.empty(2)
        drivers(model, "equilibria").newton_starts(
            starts, case.parameter_vector(), scales.residual, scales.variable, 1e-12, 60, 0.5,
            states, codes, iterations, residuals, pivots,
        )  # fmt: skip
        results[policy] = (states, codes, iterations)
    for compiled, plain in zip(results["foreground"], results["interpreted"], strict=True):
        np.testing.assert_array_equal(plain, compiled)
    assert results["foreground"][1][1] == 0  # the ordinary start converges

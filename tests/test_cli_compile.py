"""``ballbalancer compile``: solvers compiled ahead of use; first runs then use them."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "examples" / "reference.toml"


def _run(args: list[str], cache: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "BALLBALANCER_COMPILE"}
    env["BALLBALANCER_CACHE_DIR"] = str(cache)
    return subprocess.run([sys.executable, "-m", "ballbalancer", *args], capture_output=True,
                          text=True, env=env, timeout=600)  # fmt: skip


def test_compiled_ahead_then_the_first_run_is_compiled(tmp_path) -> None:
    done = _run(["compile", "--balls", "1", "--task", "equilibria"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "equilibria" in done.stdout
    assert list(tmp_path.glob("*n1_rotating_core*.equilibria.ready"))
    found = _run(["equilibria", str(REFERENCE), "--set", "balancer.balls=1", "--json"], tmp_path)
    assert found.returncode == 0, found.stderr
    assert json.loads(found.stdout)["counters"]["drivers"] == "compiled"
    assert not list(tmp_path.glob("*.lock"))  # no background warm-up was needed


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--balls", "0"], "--balls 0: must be a whole number >= 1"),
        (["--task", "fly"], "--task 'fly': must be one of equilibria, simulate, continue"),
        (["--frame", "up"], "--frame 'up': must be one of rotating, stationary, both"),
    ],
)
def test_bad_options_are_named(args, message, tmp_path) -> None:
    done = _run(["compile", *args], tmp_path)
    assert done.returncode == 2
    assert f"error: {message}" in done.stderr


def test_compile_task_leaves_the_callers_policy(monkeypatch) -> None:
    from ballbalancer.compiled._warmup import compile_task

    monkeypatch.setenv("BALLBALANCER_COMPILE", "interpreted")
    compile_task(2, "rotating", "equilibria")
    assert os.environ["BALLBALANCER_COMPILE"] == "interpreted"
    with pytest.raises(ValueError, match="task = 'fly': must be one of"):
        compile_task(2, "rotating", "fly")

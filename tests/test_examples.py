"""Every example script in ``examples/`` runs as written and reaches its design answers
(each asserts its own conclusions: a failed one exits non-zero)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))


def test_every_example_case_has_a_script_or_is_the_reference() -> None:
    """The issue's four examples each have their case file and script."""
    names = {p.stem for p in SCRIPTS}
    assert {"optical_drive", "grinder", "washer_drum", "two_plane"} <= names
    for case in ("optical-drive", "grinder", "washer-two-rings", "two-plane"):
        assert (EXAMPLES / f"{case}.toml").exists()


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_script_runs(script: Path) -> None:
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.strip()  # it prints its answers

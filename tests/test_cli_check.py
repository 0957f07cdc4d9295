"""Tests for ``ballbalancer check``: output, overrides, and clean errors with exit code 2."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from _invalid_corpus import EXAMPLES_REFERENCE, INVALID_DIR, Expectation, invalid_case_params
from ballbalancer import Case
from ballbalancer.cli import EXIT_INVALID, app, load_case_or_exit

runner = CliRunner()


def test_check_reference_prints_parameters_and_derived_values() -> None:
    result = runner.invoke(app, ["check", str(EXAMPLES_REFERENCE)])
    assert result.exit_code == 0, result.output
    out = result.stdout
    for text in ("rotor", "inertia_polar", "torsional_damping_frame", "rotating", "N m s/rad"):
        assert text in out
    assert "297.0442629" in out  # speed in rad/s
    assert "1.02" in out  # total mass
    assert "99.0147543" in out  # sqrt(k/M) in rad/s
    assert "945.5212551" in out  # ... and in rpm
    assert "rpm" in out
    assert result.stderr == ""


def test_check_with_overrides() -> None:
    result = runner.invoke(
        app,
        [
            "check",
            str(EXAMPLES_REFERENCE),
            "--set",
            "balancer.balls=3",
            "--set",
            "operation.speed=3000 rpm",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "1.03" in result.stdout  # M = 1 + 3 * 0.01
    assert "314.1592654" in result.stdout


@pytest.mark.parametrize("expect", invalid_case_params())
def test_check_invalid_case_exits_2(expect: Expectation) -> None:
    result = runner.invoke(app, ["check", str(expect.path)])
    assert result.exit_code == EXIT_INVALID == 2
    assert result.stderr.startswith("error: ")
    assert expect.substring in result.stderr
    assert "Traceback" not in result.output
    assert result.stdout == ""


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (["--set", "balancer.tilt=95 deg"], "[balancer] tilt = '95 deg': must be strictly between"),
        (["--set", "balancer.tilt"], "expected SECTION.KEY=VALUE"),
        (["--set", "=3"], "expected SECTION.KEY=VALUE"),
        (["--set", "rotor.masss=2"], "did you mean 'mass'"),
        (["--set", "tilt=1 deg"], "section.key"),
    ],
)
def test_check_bad_overrides_exit_2(args: list[str], text: str) -> None:
    result = runner.invoke(app, ["check", str(EXAMPLES_REFERENCE), *args])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: ") and text in result.stderr
    assert "Traceback" not in result.output


def test_check_missing_file(tmp_path: Path) -> None:
    result = runner.invoke(app, ["check", str(tmp_path / "absent.toml")])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: case file not found")


def test_check_directory(tmp_path: Path) -> None:
    result = runner.invoke(app, ["check", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: case file") and "is a folder" in result.stderr


def testload_case_or_exit() -> None:
    case = load_case_or_exit(EXAMPLES_REFERENCE, ["balancer.tilt=2 deg"])
    assert isinstance(case, Case)
    assert case.balancer.tilt == pytest.approx(0.03490658503988659)
    assert load_case_or_exit(str(EXAMPLES_REFERENCE), {"balancer.balls": "4"}).n_balls == 4
    with pytest.raises(typer.Exit) as info:
        load_case_or_exit(INVALID_DIR / "zero_mass.toml", None)
    assert info.value.exit_code == 2


def test_version() -> None:
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.stdout.startswith("ballbalancer ")


def _run_module(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONWARNINGS": "error"}
    return subprocess.run(
        [sys.executable, "-m", "ballbalancer", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )


def test_python_m_ballbalancer_check() -> None:
    ok = _run_module("check", str(EXAMPLES_REFERENCE))
    assert ok.returncode == 0, ok.stderr
    assert "Critical speeds" in ok.stdout
    bad = _run_module("check", str(INVALID_DIR / "speed_hz.toml"))
    assert bad.returncode == 2
    assert bad.stderr.startswith("error: [operation] speed = '50 Hz'")
    assert "ambiguous" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_check_lists_the_critical_speeds_with_their_masses() -> None:
    """Issue 14: ``check`` lists every 1X crossing of the rotor alone's Campbell diagram
    and says which masses each figure uses. The washer drum without damping or
    eccentricity has the closed forms (Genta 2005, §4.4): √(k/m) forward and backward, and
    the conical pair at (J_T ∓ J_p) Ω² = k_T, k_T = 1200 N m/rad, J_T = 1.2, J_p = 0.6
    kg m²: √2000 and √(2000/3) rad/s. The paper's ω_c = √(k/M) is labelled with the
    balls' mass. The reference rotor (J_p = 2 J_T) has no forward conical crossing."""
    import re

    from typer.testing import CliRunner

    from ballbalancer.cli import app

    washer = EXAMPLES_REFERENCE.parent / "washer-ten-balls.toml"
    undamped = ["--set", "support.damping=0", "--set", "support.torsional_damping=0"]
    undamped += ["--set", "rotor.eccentricity=0"]
    result = CliRunner().invoke(app, ["check", str(washer), *undamped], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "mass M with the balls" in result.stdout and "22.11509155" in result.stdout
    words = " ".join(result.stdout.split())  # (rich wraps a title to the table's width)
    assert "rotor alone (mass m, inertias J_p, J_T; no balls)" in words
    rows = re.findall(
        r"│ (cylindrical|conical) +│ (forward|backward) +│ +([0-9.]+) │", result.stdout
    )
    found = {(kind, sense): float(value) for kind, sense, value in rows}
    assert len(rows) == len(found) == 4
    expected = {
        ("cylindrical", "forward"): math.sqrt(500.0),  # the rotor alone: k/m = 500 s^-2
        ("cylindrical", "backward"): math.sqrt(500.0),
        ("conical", "forward"): math.sqrt(2000.0),
        ("conical", "backward"): math.sqrt(2000.0 / 3.0),
    }
    for key, value in expected.items():
        assert found[key] == pytest.approx(value, rel=1e-6), key
    reference = CliRunner().invoke(app, ["check", str(EXAMPLES_REFERENCE)], env={"COLUMNS": "200"})
    assert reference.exit_code == 0
    assert "conical     │ forward" not in reference.stdout
    assert "conical     │ backward" in reference.stdout

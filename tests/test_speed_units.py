"""``--units rpm|rad/s|Hz`` on the commands that print a speed (issue 14): the speeds shown
in the unit asked for (or the case file's rpm), the JSON in SI naming the unit shown, and an
unknown unit refused with exit status 2 naming --units."""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

from ballbalancer import load_case
from ballbalancer.cli import app

runner = CliRunner(env={"COLUMNS": "200"})
REFERENCE = "examples/reference.toml"
RPM = 60.0 / (2.0 * math.pi)


def test_simulate_shows_its_final_speed_and_profile_in_the_unit_asked_for() -> None:
    speed = load_case(REFERENCE).operation.speed
    shown = runner.invoke(app, ["simulate", REFERENCE, "--t-end", "0.2", "--units", "rpm"])
    assert shown.exit_code == 0, shown.output
    assert f"{speed * RPM:.6g} rpm" in shown.stdout  # the final speed and the title
    assert "rad/s" not in shown.stdout.split("final speed")[1].splitlines()[0]
    hz = runner.invoke(app, ["simulate", REFERENCE, "--t-end", "0.2", "--units", "Hz", "--json"])
    data = json.loads(hz.stdout)
    assert data["display_units"] == "Hz" and data["status"] == "successful"


def test_cycles_design_and_bad_units() -> None:
    speed = load_case(REFERENCE).operation.speed
    found = runner.invoke(
        app,
        ["cycles", REFERENCE, "--ways", "transients", "--starts", "1", "--limit", "20"]
        + ["--units", "rpm"],
    )
    assert found.exit_code == 0, found.output
    assert f"Periodic orbits at {speed * RPM:.8g} rpm" in found.stdout
    band = ["--band", "1500 rpm:3000 rpm", "--band-points", "2", "--maxiter", "1"]
    args = ["design", REFERENCE, "--vary", "balancer.ball_mass=5 g:200 g", *band]
    designed = runner.invoke(app, [*args, "--popsize", "2", "--units", "rpm"])
    assert designed.exit_code == 0, designed.output
    assert "speed band: 1500 rpm to 3000 rpm, 2 speeds" in designed.stdout
    for command in (["simulate", REFERENCE, "--t-end", "0.1"], ["cycles", REFERENCE]):
        refused = runner.invoke(app, [*command, "--units", "furlong"])
        assert refused.exit_code == 2 and "--units 'furlong'" in refused.stderr


@pytest.mark.parametrize("unit", ["rpm", "Hz"])
def test_the_cycle_branch_table_is_in_the_unit_asked_for(unit) -> None:
    args = ["cycles", REFERENCE, "--param", "operation.speed", "--from", "90", "--to", "110"]
    result = runner.invoke(app, [*args, "--points", "2", "--units", unit])
    assert result.exit_code == 0, result.output
    assert f"operation.speed [{unit}]" in result.stdout
    assert "Hopf point at operation.speed = " in result.stdout and unit in result.stdout


def test_the_bifurcation_diagrams_are_drawn_in_the_unit_asked_for() -> None:
    """``plot_bifurcation`` and ``plot_cycle_branches`` divide the parameter by ``scale``
    and label it with ``unit`` (the report passes its ``units``); without, the registry's
    unit names the axis (never "[SI]")."""
    import numpy as np

    from ballbalancer import continuation, reference_case
    from ballbalancer.plot import plot_bifurcation, plot_cycle_branches

    found = continuation(reference_case(), "operation.speed", 90.0, 110.0)
    plain = plot_bifurcation(found).axes[0]
    assert plain.get_xlabel() == "operation.speed [rad/s]"
    for figure in (
        plot_bifurcation(found, scale=1 / RPM, unit="rpm"),
        plot_cycle_branches(found, [], scale=1 / RPM, unit="rpm"),
    ):
        ax = figure.axes[0]
        assert ax.get_xlabel() == "operation.speed [rpm]"
        drawn = np.concatenate([line.get_xdata() for line in ax.lines if len(line.get_xdata())])
        assert drawn.max() == pytest.approx(110.0 * RPM, rel=1e-9)
    damping = continuation(reference_case(), "support.damping", 10.0, 30.0)
    assert plot_bifurcation(damping).axes[0].get_xlabel() == "support.damping [N s/m]"

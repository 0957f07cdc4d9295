"""``ballbalancer response`` (issue 14): response with and without the balancer, the
suppression ratio, and where the rotor is balanced, as a table, JSON, CSV, NetCDF and plot.

The ideal planar balancer (θ = 0, three balls) has a one-parameter family of balanced states;
judged transverse to the family it is stable above the critical speed, so the curve has a
value there (it had NaN while the family counted as marginal).
"""

from __future__ import annotations

import csv
import json
import math

from typer.testing import CliRunner

from ballbalancer.cli import app

IDEAL = ["--set", "balancer.tilt=0", "--set", "balancer.balls=3"]


def test_the_ideal_balancer_is_balanced_above_the_critical_speed(tmp_path) -> None:
    runner = CliRunner()
    table = tmp_path / "curve.csv"
    args = ["response", "examples/reference.toml", *IDEAL, "--from", "150", "--to", "400"]
    result = runner.invoke(
        app,
        [*args, "--points", "6", "--balanced-below", "1 um", "--json", "--csv", str(table)],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["display_units"] == "rad/s" and "1e-06 m" in data["balanced_rule"]
    for point in data["points"]:
        assert point["balanced"] and point["best_whirl"] < 1e-6
        assert 0 <= point["suppression"] < 1e-6
        # the rotor alone, closed form: ε r² / √((1 − r²)² + (2ζr)²), r = ω/√(k/m), ζ = 0.1
        r = point["speed"] / 100.0
        alone = 0.5e-3 * r**2 / math.sqrt((1 - r**2) ** 2 + (0.2 * r) ** 2)
        assert math.isclose(point["whirl_without_balancer"], alone, rel_tol=1e-6)
    with table.open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 6 and rows[0]["balanced"] == "1"
    assert float(rows[-1]["speed_rad_per_s"]) == 400.0


def test_bad_response_options_are_refused_by_name() -> None:
    runner = CliRunner()
    args = ["response", "examples/reference.toml", "--from", "150", "--to", "400"]
    for extra, words in (
        (["--balanced-below", "1 kg"], "--balanced-below"),
        (["--points", "1"], "--points"),
    ):
        result = runner.invoke(app, [*args, *extra])
        assert result.exit_code == 2 and words in result.output
    reversed_range = runner.invoke(
        app, ["response", "examples/reference.toml", "--from", "400", "--to", "150"]
    )
    assert reversed_range.exit_code == 2

"""Before long work the CLI says what it will cost, and refuses what cannot fit: a run
estimated over an hour without --allow-long, output larger than half the free memory, a
sweep store larger than the free disk (issue 15).  Exit status 2, the option named, and
nothing written."""

from __future__ import annotations

import shutil
from collections import namedtuple

import pytest
from typer.testing import CliRunner

from ballbalancer import reference_case
from ballbalancer.cli import app
from ballbalancer.transient import PROBE_SECONDS, estimate_run

runner = CliRunner()
CASE = "examples/reference.toml"


def test_estimate_of_a_run_counts_its_samples_and_probes_briefly() -> None:
    """The memory is the samples' (states and rates, times, ω and torque, float64), and
    the probe never longer than the run or than PROBE_SECONDS."""
    case = reference_case()
    cost = estimate_run(case, 50.0, samples=1001)
    width = 2 * case.layout.size
    assert cost.memory == 1001 * (width + 2) * 16
    assert cost.probe == PROBE_SECONDS and cost.wall_time > 0
    assert estimate_run(case, 0.05).probe == 0.05


def test_a_run_estimated_over_an_hour_is_refused_before_it_starts() -> None:
    result = runner.invoke(app, ["simulate", CASE, "--t-end", "1e9"])
    assert result.exit_code == 2, result.output
    assert "--t-end" in result.output and "--allow-long" in result.output
    assert "Traceback" not in result.output


def test_output_larger_than_the_free_memory_is_refused(monkeypatch) -> None:
    monkeypatch.setattr("ballbalancer.cli._estimate.available_memory", lambda: 1e3)
    result = runner.invoke(app, ["simulate", CASE, "--t-end", "2"])
    assert result.exit_code == 2 and "memory" in result.output, result.output


def test_a_long_sweep_is_refused_and_writes_no_store(tmp_path) -> None:
    out = tmp_path / "big.zarr"
    grid = ["--grid", "operation.speed=50:500:3000", "--grid", "balancer.tilt=0:0.1:3000"]
    result = runner.invoke(app, ["sweep", CASE, *grid, "--out", str(out)])
    assert result.exit_code == 2 and "--grid" in result.output, result.output
    assert "--allow-long" in result.output and not out.exists()


def test_a_store_larger_than_the_free_disk_is_refused(tmp_path, monkeypatch) -> None:
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(0, 0, 100))
    out = tmp_path / "grid.zarr"
    grid = ["--grid", "operation.speed=50:500:40", "--grid", "balancer.tilt=0:0.1:25"]
    result = runner.invoke(app, ["sweep", CASE, *grid, "--out", str(out)])
    assert result.exit_code == 2 and "free" in result.output, result.output
    assert not out.exists()


@pytest.mark.parametrize("command", ["simulate", "sweep"])
def test_long_work_is_announced_with_its_estimate(tmp_path, monkeypatch, command) -> None:
    """Past ANNOUNCE_SECONDS the estimate is printed before the work (here the threshold
    is set to zero, so a short run shows it)."""
    monkeypatch.setattr("ballbalancer.cli._estimate.ANNOUNCE_SECONDS", 0.0)
    if command == "simulate":
        args = ["simulate", CASE, "--t-end", "2"]
    else:
        grid = ["--grid", "operation.speed=50:500:40", "--grid", "balancer.tilt=0:0.1:25"]
        args = ["sweep", CASE, *grid, "--out", str(tmp_path / "g.zarr"), "--workers", "0"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "estimated" in result.output


def test_a_design_run_estimated_over_an_hour_is_refused_before_it_starts() -> None:
    """``design`` times the box's middle design first: with --maxiter 100000 (at most
    10 · 1 · 100001 designs) it is refused with exit 2, naming the options and
    --allow-long; the estimate is the evaluation's time × popsize · D · (maxiter + 1)."""
    from ballbalancer.analysis import DesignVariable, design_cost

    case = reference_case()
    band = [150.0, 300.0]
    variables = [DesignVariable("balancer.ball_mass", 5e-3, 200e-3)]
    cost = design_cost(case, variables, band, maxiter=7, popsize=3)
    assert cost.designs == 3 * 1 * 8
    assert cost.seconds == pytest.approx(cost.each * cost.designs, rel=1e-12)
    assert 0 < cost.each < 5.0
    args = ["design", "examples/reference.toml", "--vary", "balancer.ball_mass=5 g:200 g"]
    refused = runner.invoke(app, [*args, "--band", "150:300", "--maxiter", "100000"])
    assert refused.exit_code == 2, refused.output
    assert "--maxiter/--popsize: estimated" in refused.stderr
    assert "--allow-long" in refused.stderr and "Traceback" not in refused.output


def test_a_basin_estimate_estimated_over_an_hour_is_refused_before_it_starts(tmp_path) -> None:
    """``basins`` times one run first (with 50 runs or more in all): 10⁷ runs at one point,
    or 10⁵ runs at each of 200 grid points, are refused with exit 2 naming the options and
    --allow-long, and the grid's store is not written."""
    args = ["basins", "examples/reference.toml", "--t-end", "5", "--limit", "20"]
    refused = runner.invoke(app, [*args, "--samples", "10000000"])
    assert refused.exit_code == 2, refused.output
    assert "--samples: estimated" in refused.stderr and "--allow-long" in refused.stderr
    store = tmp_path / "basins.zarr"
    grid = ["--grid", "operation.speed=100:300:200", "--out", str(store)]
    refused = runner.invoke(app, [*args, "--samples", "100000", *grid])
    assert refused.exit_code == 2, refused.output
    assert "--samples/--grid: estimated" in refused.stderr
    assert not store.exists()
    assert "Traceback" not in refused.output


def test_a_cycle_search_estimated_over_an_hour_is_refused_before_it_starts() -> None:
    """``cycles`` bounds its transients' cost by a probe of one run: 10000 starts of up to
    10⁵ s each (and as many at each nearby speed) are refused with exit 2 naming
    --starts/--limit and --allow-long."""
    args = ["cycles", "examples/reference.toml", "--starts", "10000", "--limit", "100000"]
    refused = runner.invoke(app, args)
    assert refused.exit_code == 2, refused.output
    assert "--starts/--limit: estimated" in refused.stderr and "--allow-long" in refused.stderr
    assert "Traceback" not in refused.output

"""P(balanced) from random starts (issue 13, part 5): Wilson's interval, the verdicts of
the runs against the equilibrium search, and the resumable Dask/Zarr sweep of it.

Reference case (ω_c = 99.0 rad/s): at 300 rad/s the balanced state is the only stable
equilibrium, so every run ends on it (P = 1, the interval's lower end N/(N + z²)); at
80 rad/s the only stable equilibrium is not balanced, and every run ends on it.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import find_equilibria, reference_case
from ballbalancer.cli import app
from ballbalancer.sweep import basin_analysis, parse_grid, run_sweep, sweep_dataset
from ballbalancer.transient import (
    VERDICTS,
    BasinOptions,
    basin_estimate,
    basin_vector,
    wilson_interval,
)

Z95 = 1.959963984540054


def test_wilson_interval_limits_and_symmetry() -> None:
    """k = N: [N/(N + z²), 1]; k = 0: [0, z²/(N + z²)]; k ↔ N − k mirrors the interval;
    the centre is (k + z²/2)/(N + z²)."""
    assert wilson_interval(40, 40) == (pytest.approx(40 / (40 + Z95**2), rel=1e-12), 1.0)
    assert wilson_interval(0, 40) == (0.0, pytest.approx(Z95**2 / (40 + Z95**2), rel=1e-12))
    for k in (3, 17, 29):
        low, high = wilson_interval(k, 40)
        mirror = wilson_interval(40 - k, 40)
        assert low == pytest.approx(1 - mirror[1], abs=1e-14)
        assert 0.5 * (low + high) == pytest.approx((k + Z95**2 / 2) / (40 + Z95**2), rel=1e-12)
    assert wilson_interval(20, 40, 0.99)[0] < wilson_interval(20, 40, 0.95)[0]


def test_only_attractor_balanced_gives_p_one() -> None:
    """300 rad/s: find_equilibria has one stable state, balanced; every one of 30 random
    starts (rotor spread over ±ε too) ends on it, P = 1 with [30/(30 + z²), 1]."""
    case = reference_case().with_overrides({"operation.speed": 300.0})
    stable = find_equilibria(case).stable
    assert len(stable) == 1 and stable[0].balanced
    estimate = basin_estimate(case, BasinOptions(samples=30, rotor_spread=1.0), workers=2)
    assert estimate.counts["balanced"] == 30 and estimate.p_balanced == 1.0
    assert estimate.interval == (pytest.approx(30 / (30 + Z95**2)), 1.0)
    assert np.ptp(estimate.starts[:, 0]) > 0  # the rotor starts were spread
    assert np.all(estimate.end_times < estimate.options.limit)


def test_below_the_critical_speed_every_run_ends_on_the_unbalanced_state() -> None:
    """80 rad/s: the one stable equilibrium is not balanced; every run ends on it, at rest,
    in 40–60 s, so P = 0 with [0, z²/(N + z²)]."""
    case = reference_case().with_overrides({"operation.speed": 80.0})
    stable = find_equilibria(case).stable
    assert len(stable) == 1 and not stable[0].balanced
    estimate = basin_estimate(case, BasinOptions(samples=12), workers=2)
    assert estimate.counts["other_equilibrium"] == 12 and estimate.p_balanced == 0.0
    assert estimate.interval == (0.0, pytest.approx(Z95**2 / (12 + Z95**2)))
    assert np.all(estimate.end_times < 100.0)


def test_the_same_seed_gives_the_same_starts_and_verdicts() -> None:
    """Common random numbers: one seed, one set of starts at every speed; runs on one thread
    or two give the same verdicts."""
    options = BasinOptions(samples=6, seed=3)
    one = basin_estimate(reference_case(), options, workers=1)
    two = basin_estimate(reference_case().with_overrides({"operation.speed": 200.0}), options)
    np.testing.assert_array_equal(one.starts, two.starts)
    again = basin_estimate(reference_case(), options, workers=2)
    np.testing.assert_array_equal(one.verdicts, again.verdicts)
    vector = basin_vector(reference_case(), options)
    assert vector[0] == one.p_balanced and vector[3] == 6


def test_basin_sweep_resumes_and_checks_its_settings(tmp_path) -> None:
    """A serial grid sweep of P(balanced) into Zarr: the same numbers as basin_vector at each
    point; a resume with other settings is refused, naming them."""
    case = reference_case()
    options = BasinOptions(samples=4)
    axes = [parse_grid("operation.speed=100,300", case)]
    store = tmp_path / "basins.zarr"
    result = run_sweep(
        case, axes, store, workers=0, progress=False, analysis=basin_analysis(options)
    )
    assert result.status.name == "successful" and result.n_computed == 2
    data = sweep_dataset(store)
    assert data.attrs["analysis"] == "basins" and data.attrs["analysis_settings"]["samples"] == 4
    for k, speed in enumerate((100.0, 300.0)):
        point = basin_vector(case.with_overrides({"operation.speed": speed}), options)
        assert float(data.p_balanced[k]) == point[0]
        assert sum(float(data[f"{v}_runs"][k]) for v in VERDICTS) == 4
    with pytest.raises(ValueError, match="settings"):
        run_sweep(
            case,
            axes,
            store,
            resume=True,
            workers=0,
            progress=False,
            analysis=basin_analysis(BasinOptions(samples=5)),
        )
    with pytest.raises(ValueError, match="basins sweep"):
        run_sweep(case, axes, store, resume=True, workers=0, progress=False)


def test_basins_command(tmp_path) -> None:
    runner = CliRunner()
    case = str(reference_case_file())
    done = runner.invoke(app, ["basins", case, "--samples", "5", "--json"])
    assert done.exit_code == 0, done.output
    result = json.loads(done.stdout)
    assert result["runs"] == 5 and math.isclose(sum(result["verdicts"].values()), 5)
    bad = runner.invoke(app, ["basins", case, "--samples", "0"])
    assert bad.exit_code == 2 and "--samples" in bad.stderr and "Traceback" not in bad.output
    lonely = runner.invoke(app, ["basins", case, "--grid", "operation.speed=100,300"])
    assert lonely.exit_code == 2 and "--out" in lonely.stderr
    alone = runner.invoke(app, ["basins", case, "--samples", "5", "--plot", "p.png"])
    assert alone.exit_code == 2 and "--grid" in alone.stderr


def test_basins_grid_plots_p_balanced(tmp_path) -> None:
    """``basins --grid … --plot``: P(balanced) against speed drawn from the store; a plot
    path in a missing folder is refused before any run."""
    runner = CliRunner()
    case = str(reference_case_file())
    args = ["basins", case, "--samples", "3", "--grid", "operation.speed=100,300", "--workers", "0"]
    missing = tmp_path / "nowhere" / "p.png"
    refused = runner.invoke(app, [*args, "--out", str(tmp_path / "a.zarr"), "--plot", str(missing)])
    assert refused.exit_code == 2 and "does not exist" in refused.stderr
    assert not (tmp_path / "a.zarr").exists()
    figure = tmp_path / "p.png"
    done = runner.invoke(app, [*args, "--out", str(tmp_path / "b.zarr"), "--plot", str(figure)])
    assert done.exit_code == 0, done.output
    assert figure.stat().st_size > 10_000


def reference_case_file():
    from pathlib import Path

    return Path(__file__).resolve().parent.parent / "examples" / "reference.toml"


def test_runs_that_fail_to_integrate_are_a_status_not_an_estimate() -> None:
    """Tried as a new user would: at 10⁷ rad/s every run blows up at once, and was counted
    ``not_settled`` with P(balanced) = 0 and exit status 0.  A failed run is its own
    verdict, ``failed``; with some failed the estimate is ``partial``, with all
    ``runs_failed``: no P(balanced) (null in the JSON), exit status 1."""
    from ballbalancer._status import RESULTS

    case = reference_case().with_overrides({"operation.speed": 1e7})
    estimate = basin_estimate(case, BasinOptions(samples=3), workers=1)
    assert estimate.counts["failed"] == 3 and estimate.status is RESULTS.runs_failed
    assert estimate.to_dict()["p_balanced"] is None and "3 failed" in estimate.message
    args = ["basins", str(reference_case_file()), "--samples", "3"]
    result = CliRunner().invoke(app, [*args, "--set", "operation.speed=1e7", "--json"])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert json.loads(result.stdout)["status"] == "runs_failed"
    fine = basin_estimate(reference_case(), BasinOptions(samples=2), workers=1)
    assert fine.status is RESULTS.successful and fine.counts["failed"] == 0

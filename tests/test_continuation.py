"""Continuation, bifurcations, response curves and stability maps."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import (
    RESULTS,
    ContinuationOptions,
    bifurcation_curves,
    continuation,
    find_equilibria,
    reference_case,
    response_curve,
    stability_map,
)
from ballbalancer.analysis import (
    parameter_index,
    point_summary,
    scaled_distances,
    scales_of,
    whirl_without_balancer,
)
from ballbalancer.analysis._continuation import _crossings, _Tracer
from ballbalancer.cli import app

CASE = reference_case()
PLANAR = CASE.with_overrides({"balancer.tilt": 0.0})


def test_fold_at_the_capacity_limit() -> None:
    """θ = 0: the balanced branch ε = (2 m_b R / m) cos((β1 − β2)/2) folds at ε* = 2 m_b R/m."""
    found = continuation(PLANAR, "rotor.eccentricity", 0.3e-3, 1.5e-3)
    folds = [b for b in found.bifurcations if b.type == "fold"]
    assert len(folds) == 1
    assert folds[0].parameter == pytest.approx(2 * 0.01 * 0.05 / 1.0, rel=1e-8)
    np.testing.assert_allclose(np.mod(folds[0].state[5:], 2 * math.pi), [math.pi] * 2, atol=1e-4)


def _balanced_max_real(ratio: float) -> float:
    found = find_equilibria(
        PLANAR.with_overrides({"operation.speed": ratio * PLANAR.critical_speed})
    )
    (e,) = [e for e in found if e.whirl_radius < 1e-12]
    return e.stability.max_real


def test_stability_onset_by_continuation_equals_bisection_on_eigenvalues() -> None:
    omega_c = PLANAR.critical_speed
    found = continuation(PLANAR, "operation.speed", 0.9 * omega_c, 1.3 * omega_c)
    low, high = 0.9, 1.3
    for _ in range(45):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if _balanced_max_real(mid) > 0 else (low, mid)
    hopf = [
        b
        for b in found.bifurcations
        if b.type == "hopf" and abs(b.parameter / omega_c - high) < 1e-3
    ]
    assert len(hopf) == 1
    assert hopf[0].parameter / omega_c == pytest.approx(high, rel=1e-8)
    # the onset is a Hopf point: a complex pair crosses, |Im λ| ≫ 0
    crossing = hopf[0].eigenvalues[np.argmin(np.abs(hopf[0].eigenvalues.real))]
    assert abs(crossing.imag) > 1.0


def test_branches_pass_through_every_equilibrium_at_sample_points() -> None:
    omega_c = CASE.critical_speed
    found = continuation(CASE, "operation.speed", 0.5 * omega_c, 5 * omega_c)
    assert found.status is RESULTS.successful and len(found.branches) >= 4
    tracer = _Tracer(CASE, "operation.speed", 0.5 * omega_c, 5 * omega_c, ContinuationOptions())
    scales = scales_of(CASE)
    for ratio in (0.63, 0.97, 1.41, 2.2, 3.7, 4.9):
        speed = ratio * omega_c
        crossings = []
        for b in found.branches:
            z = np.column_stack(
                [b.states / tracer.problem.variable_scale, b.parameter / tracer.lam_scale]
            )
            crossings += _crossings(tracer, z, speed)
        reference = find_equilibria(CASE.with_overrides({"operation.speed": speed}))
        for e in reference:
            assert scaled_distances(np.array(crossings), e.coordinates, scales).min() < 1e-7, (
                ratio,
                e,
            )


def test_stability_along_branches_matches_the_equilibria() -> None:
    omega_c = CASE.critical_speed
    found = continuation(CASE, "operation.speed", 2 * omega_c, 4 * omega_c)
    stable = [b for b in found.branches if "stable" in b.stability]
    assert len(stable) == 1 and all(s == "stable" for s in stable[0].stability)
    eq = find_equilibria(CASE).stable[0]
    k = np.argmin(np.abs(stable[0].parameter - CASE.operation.speed))
    assert stable[0].max_real[k] == pytest.approx(eq.stability.max_real, rel=1e-2)


def test_parameter_names() -> None:
    assert parameter_index("operation.speed") == 13 and parameter_index("balancer.tilt") == 12
    with pytest.raises(ValueError, match="'rotor.colour': not a continuous case parameter"):
        parameter_index("rotor.colour")


def test_response_curve_and_the_rotor_without_balancer() -> None:
    omega_c = CASE.critical_speed
    speeds = np.linspace(1.5, 5, 8) * omega_c
    curve = response_curve(CASE, speeds)
    assert list(curve.sizes) == ["operation_speed"]
    assert np.all(curve.suppression.values < 0.05)  # above the critical speed the ABB works
    np.testing.assert_allclose(
        curve.best_whirl.values[3],
        point_summary(CASE.with_overrides({"operation.speed": speeds[3]}))["best_whirl"],
    )
    # the closed form is the model's own Jeffcott limit (balls of negligible mass)
    light = CASE.with_overrides({"balancer.ball_mass": 1e-9})
    whirl = find_equilibria(light).equilibria[0].whirl_radius
    assert whirl == pytest.approx(whirl_without_balancer(light), rel=1e-5)


def test_stability_map() -> None:
    omega_c = CASE.critical_speed
    speeds = np.array([0.8, 1.5, 3.0]) * omega_c
    tilts = np.radians([0.0, 2.0])
    data = stability_map(CASE, ("operation.speed", speeds), ("balancer.tilt", tilts))
    assert dict(data.sizes) == {"balancer_tilt": 2, "operation_speed": 3}
    assert data.balanced_stable_exists.sel(operation_speed=speeds[2], balancer_tilt=0.0) == 1
    assert data.stable_exists.sel(operation_speed=speeds[0]).max() == 1  # below ω_c: not balanced
    assert data.balanced_stable_exists.sel(operation_speed=speeds[0]).max() == 0
    direct = point_summary(
        CASE.with_overrides({"operation.speed": speeds[1], "balancer.tilt": tilts[1]})
    )
    assert data.best_whirl.values[1, 1] == direct["best_whirl"]


def test_bifurcation_curves_follow_the_ball_damping() -> None:
    omega_c = PLANAR.critical_speed
    curves = bifurcation_curves(
        PLANAR,
        "operation.speed",
        0.9 * omega_c,
        1.5 * omega_c,
        ("balancer.ball_damping", [0.003, 0.01, 0.03]),
    )
    onset = {}
    for kind, damping, speed in zip(
        curves.type.values,
        curves.balancer_ball_damping.values,
        curves.operation_speed.values,
        strict=True,
    ):
        if kind == "hopf" and speed > omega_c:
            onset[float(damping)] = speed / omega_c
    assert onset[0.003] > onset[0.01] > onset[0.03] > 1.0  # heavier ball damping, earlier onset


def test_cli_continue_json(tmp_path) -> None:
    out = tmp_path / "branches.nc"
    result = CliRunner().invoke(
        app,
        [
            "continue",
            "examples/reference.toml",
            "--param",
            "operation.speed",
            "--from",
            "1500 rpm",
            "--to",
            "3000 rpm",
            "--json",
            "--out",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    point = data["branches"][0]["points"][0]
    for key in ("param", "x_c", "y_c", "z_c", "gamma1", "gamma2", "beta", "stability"):
        assert key in point
    for b in data["bifurcations"]:
        assert b["type"] in ("fold", "hopf", "branch_point") and "state" in b
    assert out.exists()
    bad = CliRunner().invoke(
        app, ["continue", "examples/reference.toml", "--param", "x", "--from", "1", "--to", "2"]
    )
    assert bad.exit_code == 2 and "not a continuous case parameter" in bad.stderr


def test_a_branch_stopped_by_the_point_limit_makes_the_result_incomplete() -> None:
    """Issue 15: 8 fragmented branches ending on the point limit were called successful.
    A limit too small for the range now ends `incomplete`, saying what is missing."""
    found = continuation(
        reference_case(),
        "operation.speed",
        52.36,
        418.88,
        options=ContinuationOptions(max_points=60),
    )
    assert found.status is RESULTS.incomplete and not found.status.success
    assert "point limit" in found.message and "missing" in found.message


def test_finer_steps_find_the_same_bifurcations_once_each() -> None:
    """The point limit grows with --points (50 per aimed point): 400 and 4000 points give
    the same two folds and one Hopf point, to 1e-7 in ω, each listed once."""
    coarse, fine = (
        continuation(
            reference_case(),
            "operation.speed",
            52.36,
            418.88,
            options=ContinuationOptions(points=p),
        )
        for p in (400, 4000)
    )
    assert fine.options.point_limit == 200_000
    assert [b.type for b in coarse.bifurcations] == [b.type for b in fine.bifurcations]
    assert sorted(b.type for b in fine.bifurcations) == ["fold", "fold", "hopf"]
    np.testing.assert_allclose(
        [b.parameter for b in coarse.bifurcations],
        [b.parameter for b in fine.bifurcations],
        rtol=1e-7,
    )
    assert coarse.status.name == fine.status.name == "successful"


def test_more_points_than_fit_are_refused_by_name() -> None:
    result = CliRunner().invoke(
        app,
        [
            "continue",
            "examples/reference.toml",
            "--param",
            "operation.speed",
            "--from",
            "500 rpm",
            "--to",
            "4000 rpm",
            "--points",
            "10000000",
        ],
    )
    assert result.exit_code == 2 and "--points 10000000: must be from 10" in result.stderr
    assert "Traceback" not in result.output


def test_speeds_are_shown_in_the_case_files_unit_or_the_chosen_one(tmp_path) -> None:
    """Issue 14: speeds were shown in rad/s only.  A case written in rpm shows rpm; --units
    chooses; the JSON stays SI and names the unit shown."""
    text = Path("examples/reference.toml").read_text()
    in_rpm = tmp_path / "rpm.toml"
    in_rpm.write_text(text.replace('speed = "297.0442628930023 rad/s"', 'speed = "2836.5 rpm"'))
    args = ["--param", "operation.speed", "--from", "500 rpm", "--to", "4000 rpm"]
    runner = CliRunner()
    shown = runner.invoke(app, ["continue", str(in_rpm), *args])
    assert shown.exit_code == 0 and "hopf at operation.speed = 953.9" in shown.stdout
    assert " rpm (branch" in shown.stdout
    hertz = runner.invoke(app, ["continue", "examples/reference.toml", *args, "--units", "Hz"])
    assert "hopf at operation.speed = 15.89" in hertz.stdout and " Hz (branch" in hertz.stdout
    data = json.loads(runner.invoke(app, ["continue", str(in_rpm), *args, "--json"]).stdout)
    assert data["display_units"] == "rpm"
    hopf = next(b for b in data["bifurcations"] if b["type"] == "hopf")
    assert hopf["param"] == pytest.approx(99.8951794, rel=1e-8)  # SI
    bad = runner.invoke(app, ["continue", str(in_rpm), *args, "--units", "furlongs"])
    assert bad.exit_code == 2 and "--units" in bad.stderr

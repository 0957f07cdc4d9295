"""Library calls that the command line guards, refused by the library itself: each raises
ValueError (CaseError for a case) naming the argument, the value and what is allowed,
before any work; and the library's statuses for a case with no equilibria."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from ballbalancer import Case, CaseError, reference_case
from ballbalancer.analysis import (
    DesignVariable,
    check_design,
    continuation,
    find_equilibria,
    response_curve,
)
from ballbalancer.transient import (
    BasinOptions,
    SpeedProfile,
    basin_estimate,
    continue_steady,
    simulate,
    steady_states,
)

HORIZONTAL = {"environment.gravity": 9.81, "environment.gravity_direction": '"transverse"'}


def test_output_times_that_cannot_be_sampled_are_refused() -> None:
    """``t_eval=[nan, …]`` gave a run of 0 samples and ``t_eval=[]`` an IndexError."""
    case = reference_case()
    for t_eval, words in (
        ([math.nan, 0.5, 1.0], "t_eval[0] = nan s: every time must be finite"),
        ([], "t_eval: 0 times"),
        ([0.5, 0.2], "t_eval[1] = 0.2 s follows t_eval[0] = 0.5 s"),
        ([0.5, 2.0], "t_eval[1] = 2.0 s: every time must be finite and within [0, t_end"),
        ([-0.1, 0.5], "t_eval[0] = -0.1 s"),
        ([[0.1, 0.2]], "t_eval: 2 times of shape (1, 2): give a 1-D sequence"),
    ):
        with pytest.raises(ValueError, match=r"^" + re.escape(words)):
            simulate(case, 1.0, t_eval=t_eval)


def test_a_start_that_is_not_finite_is_refused() -> None:
    """A state vector holding nan ended in the status singular_mass_matrix."""
    case = reference_case()
    start = np.zeros(2 * (5 + case.n_balls))
    start[6] = math.nan
    with pytest.raises(ValueError, match=r"initial\[6\] = nan: every value .* must be finite"):
        simulate(case, 0.1, initial=start)
    with pytest.raises(ValueError, match="every value must be finite"):
        simulate(case, 0.1, initial={"x_c": math.nan})


def test_an_override_of_none_is_refused_naming_the_key() -> None:
    """``with_overrides({"rotor.mass": None})`` gave a case whose mass was None."""
    case = reference_case()
    with pytest.raises(CaseError, match=r"\[rotor\] mass = None: must be a mass"):
        case.with_overrides({"rotor.mass": None})
    with pytest.raises(CaseError, match=r"\[balancer\] tilt = None: must be an angle"):
        case.with_overrides({"balancer.tilt": None})
    with pytest.raises(CaseError, match="a boolean is not a number"):
        case.with_overrides({"rotor.mass": True})
    data = case.to_dict()
    data["rotor"]["mass"] = None  # (None is "left out" in a table: a required key is missing)
    with pytest.raises(CaseError, match=r"\[rotor\] mass: missing required key"):
        Case.from_dict(data)


def test_a_section_that_is_not_a_table_comes_before_a_missing_one() -> None:
    with pytest.raises(CaseError, match=r"^\[rotor\] = 5: must be a table") as raised:
        Case.from_dict({"rotor": 5, "operation": {"speed": 100.0}})
    assert raised.value.section == "rotor"


def test_a_response_curve_needs_finite_speeds() -> None:
    """``response_curve(case, [])`` raised IndexError."""
    case = reference_case()
    with pytest.raises(ValueError, match=r"response_curve speeds = \[\]: give .* at least one"):
        response_curve(case, [])
    with pytest.raises(ValueError, match=r"response_curve speeds\[1\] = nan: every speed"):
        response_curve(case, [200.0, math.nan])
    with pytest.raises(ValueError, match=r"speeds\[0\] = -1.0: .* > 0 rad/s"):
        response_curve(case, [-1.0])


def test_a_response_curve_of_a_time_periodic_case_carries_the_status() -> None:
    case = reference_case().with_overrides(HORIZONTAL)
    curve = response_curve(case, [200.0, 300.0])
    assert curve.attrs["status"] == "time_periodic"
    assert curve.attrs["message"] == find_equilibria(case).message
    assert bool(np.isnan(curve.best_whirl.values).all())
    assert "status" not in response_curve(reference_case(), [300.0]).attrs


def test_a_sweep_of_the_equilibria_of_a_time_periodic_case_computes_nothing(tmp_path) -> None:
    from ballbalancer.sweep import GridAxis, run_sweep

    case = reference_case().with_overrides(HORIZONTAL)
    store = tmp_path / "s.zarr"
    axes = [GridAxis("operation.speed", [100.0, 200.0])]
    result = run_sweep(case, axes, store, workers=0, progress=False)
    assert result.status.name == "time_periodic" and not result.status.success
    assert result.message == find_equilibria(case).message
    assert result.n_computed == 0 and not store.exists()


def test_sweep_settings_are_named_with_their_values(tmp_path) -> None:
    from ballbalancer.sweep import GridAxis, run_sweep

    axes = [GridAxis("operation.speed", [100.0, 200.0])]
    store = tmp_path / "s.zarr"
    with pytest.raises(ValueError, match=r"^workers = -1: must be a whole number >= 0"):
        run_sweep(reference_case(), axes, store, workers=-1, progress=False)
    with pytest.raises(ValueError, match=r"^chunk_points = 0: must be a whole number >= 1"):
        run_sweep(reference_case(), axes, store, workers=0, chunk_points=0, progress=False)
    store.mkdir()
    with pytest.raises(FileExistsError, match="pass resume=True") as raised:
        run_sweep(reference_case(), axes, store, workers=0, progress=False)
    assert "--resume" not in str(raised.value)


def test_a_continuation_range_is_checked_at_its_ends() -> None:
    """The range's message named ``range [100.0, 100.0]``; an end beyond J_p ≤ 2 J_T
    stopped at an inner value of the seeding grid."""
    case = reference_case()
    with pytest.raises(ValueError, match=r"continuation start = 100.0, stop = 100.0: must be"):
        continuation(case, "operation.speed", 100.0, 100.0)
    with pytest.raises(CaseError) as raised:
        continuation(case, "rotor.inertia_transverse", 1e-3, 1e-2)
    message = str(raised.value)
    assert message.startswith("continuation start = 0.001, stop = 0.01: at ")
    assert "rotor.inertia_transverse = 0.001 (SI) the case is invalid" in message
    assert "must be <= 2 * inertia_transverse = 0.002 kg m^2" in message
    alone = case.with_overrides({"balancer.balls": 0})
    with pytest.raises(ValueError, match="the case has no balls"):
        continuation(alone, "balancer.tilt", 0.0, 0.1)


def test_the_corners_of_parameter_ranges_are_checked_as_cases() -> None:
    case = reference_case()
    case.check_ranges({"rotor.inertia_polar": (1e-3, 4e-3)}, "fine")
    ranges = {"rotor.inertia_transverse": (1e-3, 3e-3), "rotor.inertia_polar": (1e-3, 3e-3)}
    with pytest.raises(CaseError, match=r"^two: at rotor.inertia_transverse = 0.001, "):
        case.check_ranges(ranges, "two")


def test_the_speed_is_not_a_design_variable() -> None:
    variables = [DesignVariable("operation.speed", 100.0, 200.0)]
    with pytest.raises(ValueError, match=r"design variable operation.speed = 100.0:200.0: .*band"):
        check_design(reference_case(), variables)


def test_transient_settings_are_refused_by_name() -> None:
    case = reference_case()
    with pytest.raises(ValueError, match=r"ramp at = -1 s: must be a finite time >= 0"):
        SpeedProfile.ramp(100.0, 200.0, 1.0, at=-1)
    assert SpeedProfile.ramp(100.0, 200.0, 1.0, at=2.0).times == (2.0, 3.0)
    for workers in (-1, 0, 1.5):
        with pytest.raises(ValueError, match=re.escape(f"basin_estimate workers = {workers}:")):
            basin_estimate(case, BasinOptions(samples=2), workers=workers)  # type: ignore[arg-type]
    state = np.zeros(2 * (5 + case.n_balls))
    for points in (0, 1, 1001):
        with pytest.raises(ValueError, match=rf"continue_steady points = {points}: .* 2 to 1000"):
            continue_steady(case, state, to=200.0, points=points)
    with pytest.raises(ValueError, match="continue_steady to = nan"):
        continue_steady(case, state, to=math.nan)
    for settings, words in (
        ({"relax": 0}, "steady relax = 0: must be a whole number of forcing periods from 1"),
        ({"relax": -3}, "steady relax = -3"),
        ({"starts": 10_000}, "steady starts = 10000: must be a whole number from 0 to 1000"),
        ({"starts": 1000, "relax": 10_000}, "steady starts × relax = 1000 × 10000"),
    ):
        with pytest.raises(ValueError, match=re.escape(words)):
            steady_states(case, **settings)


def test_the_3d_view_bounds_its_exaggeration() -> None:
    """``exaggerate=1e300`` overflowed in the drawing."""
    from ballbalancer.plot import MAX_EXAGGERATION, plot_characteristic_3d

    case = reference_case()
    q = np.zeros(5 + case.n_balls)
    for name in ("exaggerate", "tilt_exaggerate"):
        for value in (1e300, 0.0, math.nan):
            with pytest.raises(ValueError, match=re.escape(f"{name} = {value!r}: must be a fac")):
                plot_characteristic_3d(case, q, **{name: value})
    plot_characteristic_3d(case, q, exaggerate=MAX_EXAGGERATION)

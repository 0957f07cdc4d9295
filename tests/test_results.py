"""Results are frozen, compare by identity, hold read-only arrays and change by replace()."""

import dataclasses

import numpy as np
import pytest

from ballbalancer import continuation, find_equilibria, reference_case, simulate

CASE = reference_case()


@pytest.fixture(scope="module")
def results() -> dict:
    found = find_equilibria(CASE)
    branches = continuation(
        CASE, "operation.speed", 2.5 * CASE.critical_speed, 3 * CASE.critical_speed
    )
    return {
        "equilibrium": found.equilibria[0],
        "stability": found.equilibria[0].stability,
        "branch": branches.branches[0],
        "trajectory": simulate(CASE, 0.5, samples=11),
    }


@pytest.mark.parametrize("name", ["equilibrium", "stability", "branch", "trajectory"])
def test_results_are_frozen_with_read_only_arrays(results, name) -> None:
    result = results[name]
    arrays = [
        f.name
        for f in dataclasses.fields(result)
        if isinstance(getattr(result, f.name), np.ndarray)
    ]
    assert arrays, f"{name} holds no array"
    for field in arrays:
        array = getattr(result, field)
        assert not array.flags.writeable, f"{name}.{field} is writable"
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(result, field, array)
    assert result == result and result != dataclasses.replace(result)  # identity, no raise


def test_replace_makes_a_changed_copy(results) -> None:
    equilibrium = results["equilibrium"]
    merged = dataclasses.replace(equilibrium, family_size=3)
    assert (merged.family_size, equilibrium.family_size) == (3, 1)
    assert np.array_equal(merged.coordinates, equilibrium.coordinates)
    assert not merged.coordinates.flags.writeable


def test_a_result_does_not_share_the_callers_array() -> None:
    from ballbalancer.analysis import classify

    eigenvalues = np.array([-1.0 + 2j, -1.0 - 2j])
    stability = classify(eigenvalues)
    eigenvalues[0] = 5.0
    assert stability.label == "stable" and stability.eigenvalues.real.max() == -1.0

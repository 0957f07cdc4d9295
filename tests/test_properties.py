"""Properties that hold for every valid input (hypothesis): the case file round trip, unit
conversions, and the invariance of the model under relabelling the balls."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ballbalancer.case import PARAMETERS, Case, CaseError, reference_case, to_si
from ballbalancer.compiled import compile_model

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _value(entry) -> st.SearchStrategy:
    """A valid SI value of one registry entry."""
    if entry.kind == "choice":
        return st.sampled_from(entry.choices)
    if entry.kind == "count":
        return st.integers(min_value=int(entry.bounds.low), max_value=6)
    low = entry.bounds.low if entry.bounds.low is not None else -1e3
    high = entry.bounds.high if entry.bounds.high is not None else 1e3
    finite = st.floats(min_value=low, max_value=high, allow_nan=False, allow_infinity=False)
    return finite.filter(entry.bounds.contains)


@st.composite
def cases(draw) -> dict:
    data: dict = {}
    for entry in PARAMETERS.values():
        data.setdefault(entry.section, {})[entry.name] = draw(_value(entry))
    rotor = data["rotor"]
    rotor["inertia_polar"] = min(rotor["inertia_polar"], 2 * rotor["inertia_transverse"])
    return data


@SETTINGS
@given(cases())
def test_toml_round_trip_is_exact(tmp_path_factory, data: dict) -> None:
    case = Case.from_dict(data)
    path = Path(tmp_path_factory.mktemp("case")) / "case.toml"
    path.write_text(case.to_toml(), encoding="utf-8")
    again = Case.from_toml(path)
    assert again == case  # every float read back bit for bit (repr is exact)
    assert again.to_toml() == case.to_toml()
    np.testing.assert_array_equal(again.parameter_vector(), case.parameter_vector())


@SETTINGS
@given(cases(), st.sampled_from(list(PARAMETERS)))
def test_a_missing_required_key_is_named(data: dict, key: str) -> None:
    entry = PARAMETERS[key]
    del data[entry.section][entry.name]
    if not entry.required:
        assert Case.from_dict(data) is not None
        return
    with pytest.raises(CaseError) as info:
        Case.from_dict(data)
    assert (info.value.section, info.value.key) == (entry.section, entry.name)
    assert "missing required key" in str(info.value)


magnitudes = st.floats(min_value=1e-6, max_value=1e6, allow_nan=False)


@SETTINGS
@given(magnitudes)
def test_unit_conversions(x: float) -> None:
    def si(text: str, dimension: str) -> float:
        return to_si(text, dimension=dimension, section="s", key="k")

    rel = 1e-14
    assert si(f"{x!r} mm", "length") == pytest.approx(x * 1e-3, rel=rel)
    assert si(f"{x!r} g", "mass") == pytest.approx(x * 1e-3, rel=rel)
    assert si(f"{x!r} rpm", "angular_speed") == pytest.approx(x * 2 * math.pi / 60, rel=rel)
    assert si(f"{x!r} rev/s", "angular_speed") == pytest.approx(x * 2 * math.pi, rel=rel)
    assert si(f"{x!r} deg", "angle") == pytest.approx(math.radians(x), rel=rel)
    assert si(f"{x!r} N/mm", "stiffness") == pytest.approx(x * 1e3, rel=rel)
    assert si(f"{x!r} kg*cm^2", "inertia") == pytest.approx(x * 1e-4, rel=rel)
    assert si(f"{x!r} N*m/deg", "torsional_stiffness") == pytest.approx(x * 180 / math.pi, rel=rel)
    assert si(repr(x), "length") == x  # a bare number is SI
    assert si(f"{x!r} m", "length") == x  # SI units are not converted


@SETTINGS
@given(
    st.integers(min_value=2, max_value=4),
    st.randoms(use_true_random=False),
    st.floats(min_value=-0.3, max_value=0.3),
)
def test_relabelling_the_balls_permutes_the_equations(n_balls, random, tilt) -> None:
    """The balls are identical: permuting their angles permutes the ball equations and
    leaves the rotor's equations alone (to the rounding of a reordered sum)."""
    case = reference_case().with_overrides({"balancer.balls": n_balls, "balancer.tilt": tilt})
    model = compile_model(n_balls, case.support.torsional_damping_frame)
    params = case.parameter_vector()
    rng = np.random.default_rng(random.randrange(2**32))
    q = np.concatenate(
        [rng.normal(0, 1e-4, 3), rng.normal(0, 0.05, 2), rng.uniform(0, 6.3, n_balls)]
    )
    balls = list(range(5, 5 + n_balls))
    random.shuffle(balls)
    order = [0, 1, 2, 3, 4, *balls]
    reference = model.residual(q, params)
    scale = np.abs(reference).max()
    np.testing.assert_allclose(
        model.residual(q[order], params), reference[order], rtol=1e-12, atol=1e-13 * scale
    )
    mass = model.mass_matrix(q, params)
    np.testing.assert_allclose(
        model.mass_matrix(q[order], params), mass[np.ix_(order, order)], rtol=1e-12, atol=1e-18
    )

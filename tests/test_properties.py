"""Properties that hold for every valid input (hypothesis): the case file round trip, unit
conversions, and the invariance of the model under relabelling the balls."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ballbalancer.case import PARAMETERS, Case, CaseError, magnitude_problem, reference_case, to_si
from ballbalancer.compiled import compile_model

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _value(entry) -> st.SearchStrategy:
    """A valid SI value of one registry entry."""
    if entry.kind == "choice":
        return st.sampled_from(entry.choices)
    if entry.kind == "count":
        return st.integers(min_value=int(entry.bounds.low), max_value=6)
    if entry.kind == "curve":  # increasing first column: cumulative positive steps
        steps = st.lists(st.floats(1e-3, 1e3), min_size=2, max_size=5)
        values = st.lists(st.floats(-1e3, 1e3), min_size=5, max_size=5)
        return st.tuples(steps, values).map(
            lambda sv: [[float(x), y] for x, y in zip(np.cumsum(sv[0]), sv[1], strict=False)]
        )
    low = entry.bounds.low if entry.bounds.low is not None else -1e3
    high = entry.bounds.high if entry.bounds.high is not None else 1e3
    finite = st.floats(min_value=low, max_value=high, allow_nan=False, allow_infinity=False)
    inside = entry.bounds.contains
    return finite.filter(lambda v: inside(v) and magnitude_problem(v, entry.dimension) is None)


def _table(draw, section: str, skip: tuple[str, ...] = ()) -> dict:
    """Valid values of every key of ``section`` (the registry's), but ``skip``."""
    entries = [e for e in PARAMETERS.values() if e.section == section and e.name not in skip]
    return {e.name: draw(_value(e)) for e in entries}


_OPTIONS = ("unbalance", "couple_unbalance", "couple_unbalance_angle")
_CENTROID = ("stiffness", "damping", "torsional_stiffness", "torsional_damping")
_AXIAL = ("axial_stiffness", "axial_damping")
_STIFFNESS_XY = ("stiffness_x", "stiffness_y")
_MOTOR = ("torque_at_zero_speed", "torque_slope", "inertia", "friction_torque", "start_speed")
_CURVE = ("torque_curve",)


@st.composite
def cases(draw) -> dict:
    """Valid case data of every form: the static unbalance as eccentricity or unbalance, a
    couple unbalance or none, centroid supports or 2–3 (an)isotropic bearings, 0–3 planes
    (sliding or rolling balls), gravity or none."""
    rotor = _table(draw, "rotor", _OPTIONS)
    unbalance = rotor["eccentricity"] * rotor["mass"]
    if draw(st.booleans()) and magnitude_problem(unbalance, "unbalance") is None:
        rotor["unbalance"] = unbalance
        del rotor["eccentricity"]
    if draw(st.booleans()):
        rotor["couple_unbalance"] = draw(st.floats(-1.5, 1.5))
        if draw(st.booleans()):
            rotor["couple_unbalance_angle"] = draw(st.floats(-1e3, 1e3))
    rotor["inertia_polar"] = min(rotor["inertia_polar"], 2 * rotor["inertia_transverse"])
    data: dict = {"rotor": rotor}
    if draw(st.booleans()):
        data["support"] = _table(draw, "support", _AXIAL)
    else:
        data["support"] = _table(draw, "support", (*_CENTROID, "torsional_damping_frame"))
        count = draw(st.integers(2, 3))
        lengths = st.floats(-1e3, 1e3).filter(lambda v: magnitude_problem(v, "length") is None)
        positions = draw(st.lists(lengths, min_size=count, max_size=count))
        bearings = []
        for z in positions:
            both = draw(st.booleans())
            bearing = _table(draw, "support.bearing", ("stiffness",) if both else _STIFFNESS_XY)
            bearing["axial_position"] = z
            bearings.append(bearing)
        bearings[0]["axial_position"] = positions[-1] + 1.0  # two different stations
        data["support"]["bearing"] = bearings
    planes = []
    for _ in range(draw(st.integers(0, 3))):
        plane = _table(draw, "balancer", ("ball_radius",))
        plane["balls"] = max(plane["balls"], 1)
        if draw(st.booleans()):
            n = plane["balls"]
            fit = plane["track_radius"] * (math.sin(math.pi / n) if n > 1 else 1.0)
            radius = fit * draw(st.floats(0.01, 0.99))
            if 0 < radius < fit and magnitude_problem(radius, "length") is None:
                plane["ball_radius"] = radius
        if "ball_radius" not in plane:  # only balls with a radius touch
            del plane["restitution"], plane["contact_stiffness"]
        planes.append(plane)
    if len(planes) == 1:
        data["balancer"] = planes[0]
    elif planes:
        data["balancer"] = planes
    data["operation"] = _table(draw, "operation")
    if draw(st.booleans()):
        data["environment"] = _table(draw, "environment")
    if draw(st.booleans()):  # a motor (every key), or the prescribed drive said explicitly
        motor = draw(st.booleans())
        by_curve = draw(st.booleans())
        skip = (_MOTOR[:2] if by_curve else _CURVE) if motor else (*_MOTOR, *_CURVE)
        drive = _table(draw, "drive", skip)
        drive["type"] = "motor" if motor else "prescribed"
        data["drive"] = drive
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
    assert Case.from_dict(case.to_dict()) == case
    np.testing.assert_array_equal(again.parameter_vector(), case.parameter_vector())
    assert list(case.parameter_values()) == list(case.layout.parameter_names())


def _present_keys(data: dict) -> list[tuple[dict, str, str]]:
    """(table, label, key) of every key given in ``data``."""
    found = []
    for section, table in data.items():
        tables = table if isinstance(table, list) else [table]
        for j, entries in enumerate(tables, start=1):
            label = f"{section}[{j}]" if isinstance(table, list) else section
            for key in entries:
                if key != "bearing":
                    found.append((entries, label, key))
            for b, bearing in enumerate(entries.get("bearing", []), start=1):
                found += [(bearing, f"support.bearing[{b}]", key) for key in bearing]
    return found


@SETTINGS
@given(cases(), st.data())
def test_a_missing_required_key_is_named(data: dict, pick) -> None:
    table, label, key = pick.draw(st.sampled_from(_present_keys(data)))
    del table[key]
    section = label.partition("[")[0]
    entry = PARAMETERS[f"{section}.{key}"]
    expect = (label, key)
    if key == "unbalance":
        expect = (label, "eccentricity")
    if key == "couple_unbalance" and "couple_unbalance_angle" in table:
        expect = (label, "couple_unbalance_angle")  # an angle without its couple
    paired = key in (*_STIFFNESS_XY, *_AXIAL, "gravity", "gravity_direction", "stiffness")
    paired = paired or (label == "drive" and key in (*_MOTOR[:3], *_CURVE))
    if key == "ball_radius":  # the contact keys need it
        expect = (label, next(k for k in ("restitution", "contact_stiffness") if k in table))
    if label == "drive" and key == "torque_curve":  # the line is required instead
        expect = (label, "torque_at_zero_speed")
    if label == "drive" and key == "type" and table:  # motor keys left: now 'prescribed'
        order = ("torque_at_zero_speed", "torque_slope", "inertia", "friction_torque")
        expect = (label, next(k for k in (*order, *_CURVE, "start_speed") if k in table))
    if not (entry.required or paired or expect[1] != key):
        assert Case.from_dict(data) is not None
        return
    with pytest.raises(CaseError) as info:
        Case.from_dict(data)
    assert (info.value.section, info.value.key) == expect, str(info.value)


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

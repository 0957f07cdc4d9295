"""Tests for case parameters: units, validation, TOML I/O, overrides and the reference case."""

from __future__ import annotations

import dataclasses
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

from _invalid_corpus import (
    EXAMPLES_REFERENCE,
    INVALID_CASES,
    PACKAGED_REFERENCE,
    Expectation,
    invalid_case_params,
)
from ballbalancer import (
    Balancer,
    Case,
    CaseError,
    Operation,
    Rotor,
    Support,
    load_case,
    reference_case,
)
from ballbalancer.case import DIMENSIONS, flatten, to_si

SYMBOLS = "m eps psi m_b R k c k_T c_T c_b J_T J_p theta omega e_z e_x e_y".split()


def _to_si(value: object, dimension: str) -> float:
    return to_si(value, dimension=dimension, section="s", key="k")


# --- units ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "dimension", "expected"),
    [
        ("3000 rpm", "angular_speed", 100 * math.pi),
        ("1 rev/s", "angular_speed", 2 * math.pi),
        ("10 rad/s", "angular_speed", 10.0),
        ("42.8 mm", "length", 0.0428),
        ("5 g", "mass", 0.005),
        ("1 deg", "angle", math.pi / 180),
        ("0.5", "angle", 0.5),
        ("0.25 turn", "angle", math.pi / 2),
        ("2e-3 kg*m^2", "inertia", 2e-3),
        ("200 kg*cm^2", "inertia", 0.02),
        ("10 N/mm", "stiffness", 1e4),
        ("20 N*s/m", "damping", 20.0),
        ("1 N*m/deg", "torsional_stiffness", 180 / math.pi),
        ("0.01 N*m*s/rad", "torsional_damping", 0.01),
        ("0.01 N*m*s/rad", "ball_damping", 0.01),
        (3, "mass", 3.0),
        (-0.5, "length", -0.5),
        (np.float64(1.5), "length", 1.5),
    ],
)
def test_to_si_converts(value: object, dimension: str, expected: float) -> None:
    result = _to_si(value, dimension)
    assert type(result) is float
    assert result == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("value", "dimension", "detail"),
    [
        ("50 Hz", "angular_speed", "ambiguous"),
        ("50 hertz", "angular_speed", "use 'rpm', 'rev/s' or 'rad/s'"),
        ("3 kg", "angle", "'3 kg' has dimension [mass]"),
        ("2 m/mm", "angle", "not in angle units"),
        ("3 kg", "length", "has dimension [mass]"),
        ("1 deg", "length", "has dimension dimensionless"),
        ("5 foo", "mass", "unknown unit 'foo'"),
        ("", "mass", "empty"),
        ("1 kg (", "mass", "cannot parse"),
        (True, "mass", "boolean"),
        (math.nan, "mass", "not finite"),
        (-math.inf, "length", "not finite"),
        ("inf m", "length", "not finite"),
        (None, "mass", "got NoneType"),
        ([1.0], "mass", "got list"),
    ],
)
def test_to_si_rejects(value: object, dimension: str, detail: str) -> None:
    with pytest.raises(CaseError) as info:
        to_si(value, dimension=dimension, section="sec", key="key")
    err = info.value
    assert (err.section, err.key, err.value) == ("sec", "key", value) or math.isnan(err.value)
    assert detail in str(err)
    assert err.allowed.startswith(f"must be {DIMENSIONS[dimension].noun}")


def test_to_si_unknown_dimension_is_a_programming_error() -> None:
    with pytest.raises(ValueError, match="unknown dimension"):
        to_si(1.0, dimension="temperature", section=None, key=None)


# --- the invalid-case corpus ----------------------------------------------------------------


def test_invalid_corpus_is_large_enough() -> None:
    assert len(INVALID_CASES) >= 24


@pytest.mark.parametrize("expect", invalid_case_params())
def test_invalid_case_is_rejected(expect: Expectation) -> None:
    with pytest.raises(CaseError) as info:
        load_case(expect.path)
    err = info.value
    message = str(err)
    assert (err.section, err.key) == (expect.section, expect.key), message
    assert expect.substring in message
    assert err.allowed and err.allowed in message
    if err.has_value:
        assert repr(err.value) in message
    if err.section is None:
        assert expect.path.name in message  # syntax errors name the file
    assert err.source == str(expect.path)


def test_message_form() -> None:
    data = reference_case().to_dict()
    data["balancer"]["tilt"] = "95 deg"
    with pytest.raises(CaseError) as info:
        Case.from_dict(data)
    assert str(info.value) == (
        "[balancer] tilt = '95 deg': must be strictly between -90 deg and 90 deg"
    )
    assert info.value.value == "95 deg"
    data["balancer"]["tilt"] = 0.0
    data["rotor"]["eccentricity"] = "3 kg"
    with pytest.raises(CaseError) as info:
        Case.from_dict(data)
    assert str(info.value) == (
        "[rotor] eccentricity = '3 kg': must be a length (e.g. '0.5 mm' or a number in m); "
        "'3 kg' has dimension [mass]"
    )


def test_case_error_pickles() -> None:
    err = CaseError("rotor", "mass", -1.0, "must be > 0 kg", source="x.toml")
    copy = pickle.loads(pickle.dumps(err))
    assert (copy.section, copy.key, copy.value, copy.allowed, copy.source) == (
        "rotor",
        "mass",
        -1.0,
        "must be > 0 kg",
        "x.toml",
    )
    assert str(copy) == str(err) == "[rotor] mass = -1.0: must be > 0 kg"


# --- dataclasses ----------------------------------------------------------------------------


def test_sections_validate_directly() -> None:
    with pytest.raises(CaseError, match=r"\[rotor\] mass = -1: must be > 0 kg"):
        Rotor(-1, 0.0, 0.0, 1e-3, 1e-3)
    with pytest.raises(CaseError, match="must be a whole number between 0 and 32"):
        Balancer(2.0, 0.01, 0.05, 0.0, 0.0)  # type: ignore[arg-type]
    with pytest.raises(CaseError, match="boolean"):
        Balancer(True, 0.01, 0.05, 0.0, 0.0)
    with pytest.raises(CaseError, match=r"\[operation\] speed = 0: must be > 0 rad/s"):
        Operation(0)
    with pytest.raises(CaseError, match="must be a Rotor"):
        ref = reference_case()
        Case(ref.support, ref.support, ref.balancer, ref.operation)  # type: ignore[arg-type]


def test_sections_store_si_floats() -> None:
    rotor = Rotor(1, "0.5 mm", "90 deg", "2000 kg*mm^2", 4e-3)  # type: ignore[arg-type]
    given = [getattr(rotor, f.name) for f in dataclasses.fields(rotor)]
    assert all(type(v) is float for v in given if v is not None)
    assert given.count(None) == 3  # unbalance, couple_unbalance, couple_unbalance_angle
    assert rotor.eccentricity == pytest.approx(5e-4)
    assert rotor.unbalance_angle == pytest.approx(math.pi / 2)
    assert rotor.inertia_transverse == pytest.approx(2e-3)
    balancer = Balancer(np.int64(3), 0.01, 0.05, 0.0, 0.0)  # type: ignore[arg-type]
    assert type(balancer.balls) is int and balancer.balls == 3
    assert (balancer.axial_offset, balancer.radial_offset_x, balancer.radial_offset_y) == (0, 0, 0)
    assert Support(1e4, 0, 1e3, 0, "stationary").torsional_damping_frame == "stationary"
    with pytest.raises(TypeError, match="torsional_damping_frame"):
        Support(1e4, 0, 1e3, 0)  # type: ignore[call-arg]  # no silent default frame


def test_polar_inertia_triangle_inequality() -> None:
    Rotor(1.0, 0.0, 0.0, 2e-3, 4e-3)  # thin disc: J_p = 2 J_T exactly
    Rotor(1.0, 0.0, 0.0, 2e-3, 4e-3 * (1 + 1e-10))  # rounding slack
    with pytest.raises(CaseError) as info:
        Rotor(1.0, 0.0, 0.0, 2e-3, 4e-3 * (1 + 1e-6))
    assert info.value.key == "inertia_polar"


def test_frozen() -> None:
    case = reference_case()
    with pytest.raises(dataclasses.FrozenInstanceError):
        case.rotor = case.rotor  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        case.rotor.mass = 2.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        case.balancer.balls = 3  # type: ignore[misc]


# --- the reference case and derived quantities ----------------------------------------------


def test_reference_case_values() -> None:
    case = reference_case()
    values = case.parameter_values()
    assert list(values) == SYMBOLS
    assert all(type(v) is float for v in values.values())
    assert values["m_b"] == 0.01 and values["R"] == 0.05
    assert values["theta"] == pytest.approx(math.radians(1.0), rel=1e-15)
    assert case.n_balls == 2
    assert case.support.torsional_damping_frame == "rotating"
    assert case.total_mass == pytest.approx(1.02, rel=1e-15)
    assert case.critical_speed == pytest.approx(math.sqrt(1e4 / 1.02), rel=1e-15)
    assert case.operation.speed == pytest.approx(3 * case.critical_speed, rel=1e-15)


@pytest.mark.parametrize("path", [PACKAGED_REFERENCE, EXAMPLES_REFERENCE], ids=["data", "examples"])
def test_reference_toml_matches_reference_case(path: Path) -> None:
    loaded = load_case(path)
    expected = reference_case()
    assert loaded.n_balls == expected.n_balls
    assert loaded.support.torsional_damping_frame == expected.support.torsional_damping_frame
    for symbol, value in expected.parameter_values().items():
        assert math.isclose(loaded.parameter_values()[symbol], value, rel_tol=1e-12), symbol


def test_examples_copy_is_identical() -> None:
    assert EXAMPLES_REFERENCE.read_bytes() == PACKAGED_REFERENCE.read_bytes()


# --- round trips ----------------------------------------------------------------------------


def test_dict_round_trip() -> None:
    case = reference_case().with_overrides({"support.torsional_damping_frame": "stationary"})
    data = case.to_dict()
    assert list(data) == ["rotor", "support", "balancer", "operation"]
    assert Case.from_dict(data) == case


def test_toml_round_trip(tmp_path: Path) -> None:
    case = reference_case().with_overrides(
        {"rotor.unbalance_angle": "30 deg", "balancer.axial_offset": "-2 mm"}
    )
    path = tmp_path / "case.toml"
    path.write_text(case.to_toml(), encoding="utf-8")
    assert Case.from_toml(path) == case
    assert "# m [kg]" in case.to_toml()


def test_optional_keys_default() -> None:
    data = reference_case().to_dict()
    for key in ("axial_offset", "radial_offset_x", "radial_offset_y"):
        del data["balancer"][key]
    case = Case.from_dict(data)
    assert case.parameter_values()["e_z"] == 0.0
    assert case.balancer == reference_case().balancer


def test_the_damping_frame_is_never_assumed() -> None:
    """Which tilt rates c_T acts on changes stability verdicts: a case must say."""
    data = reference_case().to_dict()
    del data["support"]["torsional_damping_frame"]
    with pytest.raises(CaseError) as info:
        Case.from_dict(data)
    err = info.value
    assert (err.section, err.key) == ("support", "torsional_damping_frame")
    assert "missing required key; it must be 'rotating' or 'stationary'" in str(err)
    assert "c_T·ω" in str(err)  # the message says what the choice means


# --- overrides ------------------------------------------------------------------------------


def test_with_overrides() -> None:
    base = reference_case()
    case = base.with_overrides(
        {
            "balancer.tilt": "5 deg",
            "balancer.balls": "3",
            "operation.speed": 100,
            "support.torsional_damping_frame": '"stationary"',
        }
    )
    assert case.balancer.tilt == pytest.approx(math.radians(5))
    assert case.n_balls == 3
    assert case.operation.speed == 100.0
    assert case.support.torsional_damping_frame == "stationary"
    assert case.rotor == base.rotor
    assert base.n_balls == 2  # the original is untouched
    assert base.with_overrides({}) == base
    plain = base.with_overrides({"support.torsional_damping_frame": "stationary"})
    assert plain.support.torsional_damping_frame == "stationary"


@pytest.mark.parametrize(
    ("overrides", "section", "key", "text"),
    [
        ({"balancer.tilt": "95 deg"}, "balancer", "tilt", "strictly between"),
        ({"balancer.balls": "2.5"}, "balancer", "balls", "whole number"),
        ({"balancer.tilt_angle": "1 deg"}, "balancer", "tilt_angle", "did you mean 'tilt'"),
        ({"rotr.mass": 1}, "rotr", None, "did you mean 'rotor'"),
        ({"mass": 1}, None, "mass", "section.key"),
        ({"rotor.mass.x": 1}, None, "rotor.mass.x", "section.key"),
    ],
)
def test_bad_overrides(
    overrides: dict[str, object], section: str | None, key: str | None, text: str
) -> None:
    with pytest.raises(CaseError) as info:
        reference_case().with_overrides(overrides)  # type: ignore[arg-type]
    assert (info.value.section, info.value.key) == (section, key)
    assert text in str(info.value)


def test_from_dict_rejects_non_mapping() -> None:
    with pytest.raises(CaseError, match="mapping of sections"):
        Case.from_dict([1, 2])  # type: ignore[arg-type]


def test_from_toml_missing_file(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        load_case(tmp_path / "absent.toml")


# --- the general rotor: planes, bearings, options (issue 11) --------------------------------

EXAMPLES = Path(__file__).parent.parent / "examples"


def _two_plane() -> Case:
    return load_case(EXAMPLES / "two-plane.toml")


def test_one_plane_array_equals_the_single_table() -> None:
    data = reference_case().to_dict()
    data["balancer"] = [data["balancer"]]
    case = Case.from_dict(data)
    assert case == reference_case() and case.layout == reference_case().layout
    assert isinstance(case.to_dict()["balancer"], dict)  # written back as [balancer]


@pytest.mark.parametrize("form", ["balls = 0", "no [balancer]"])
def test_the_rotor_alone(form: str) -> None:
    data = reference_case().to_dict()
    if form == "balls = 0":
        data["balancer"] = {"balls": 0}
    else:
        del data["balancer"]
    case = Case.from_dict(data)
    assert case.planes == () and case.balancer is None and case.n_balls == 0
    assert case.layout.planes == () and case.total_mass == case.rotor.mass
    assert Case.from_dict(case.to_dict()) == case
    values = case.parameter_values()
    assert values["m_b"] == values["R"] == 0.0  # unused slots


def test_two_plane_case() -> None:
    case = _two_plane()
    assert case.layout.key == "n2x2-brg2"
    assert case.layout.torsional_damping_frame is None
    assert case.total_mass == pytest.approx(1.1)  # M + 4 m
    assert case.critical_speed == pytest.approx(math.sqrt(1.0 / 1.1))
    values = case.parameter_values()
    assert list(values) == list(case.layout.parameter_names())
    assert (values["e_z"], values["e_z_2"], values["z_brg2"], values["k_brg1"]) == (-2, 2, 3, 0.5)
    assert values["k"] == values["c_T"] == 0.0  # the centroid supports are not used
    flat = flatten(case)
    assert flat["balancer[2].axial_offset"] == 2.0 and flat["support.bearing[1].stiffness"] == 0.5


def test_resolve_names_planes_and_bearings() -> None:
    case = _two_plane()
    tilt2 = case.resolve("balancer[2].tilt", need="continuable")
    assert (tilt2.symbol, tilt2.entry.key) == ("theta_2", "balancer.tilt")
    assert case.parameter_vector()[tilt2.index] == 0.0
    assert case.resolve("balancer.tilt").symbol == "theta"  # plane 1
    stiffness = case.resolve("support.bearing[2].stiffness")
    assert stiffness.symbol == "k_brg2" and case.parameter_vector()[stiffness.index] == 0.5
    with pytest.raises(ValueError, match="the case has 2 plane"):
        case.resolve("balancer[3].tilt")
    with pytest.raises(ValueError, match="not a parameter of this case's model"):
        case.resolve("support.stiffness", need="continuable")  # bearings, not centroid
    assert reference_case().resolve("operation.speed").index == 13


def test_overrides_of_planes_and_bearings() -> None:
    case = _two_plane().with_overrides(
        {"balancer[2].tilt": "2 deg", "support.bearing[1].stiffness": 0.75, "balancer.balls": 3}
    )
    assert case.planes[1].tilt == pytest.approx(math.radians(2))
    assert case.planes[0].tilt == 0.0 and case.planes[0].balls == 3
    assert case.bearings[0].stiffness == 0.75 and case.bearings[1].stiffness == 0.5
    with pytest.raises(CaseError) as info:
        _two_plane().with_overrides({"balancer[3].tilt": 0.1})
    assert info.value.section == "balancer[3]" and "no such plane" in str(info.value)
    with pytest.raises(CaseError) as info:
        reference_case().with_overrides({"support.bearing[1].stiffness": 1.0})
    assert "no such bearing" in str(info.value)


def test_unbalance_is_the_alternative_to_eccentricity() -> None:
    data = reference_case().to_dict()
    del data["rotor"]["eccentricity"]
    data["rotor"]["unbalance"] = "0.5 g*m"
    case = Case.from_dict(data)
    assert case.rotor.eccentricity == pytest.approx(5e-4, rel=1e-12)
    assert case.to_dict()["rotor"]["unbalance"] == pytest.approx(5e-4)
    assert "eccentricity" not in case.to_dict()["rotor"]
    again = case.with_overrides({"rotor.eccentricity": "1 mm"})  # replaces the other form
    assert again.rotor.eccentricity == 1e-3 and again.rotor.unbalance is None
    data["rotor"].pop("unbalance")
    with pytest.raises(CaseError) as info:
        Case.from_dict(data)
    assert info.value.key == "eccentricity" and "or give unbalance" in str(info.value)


def test_options_select_the_layout() -> None:
    base = reference_case()
    couple = base.with_overrides({"rotor.couple_unbalance": "0.2 deg"})
    assert couple.layout.couple and couple.parameter_values()["psi_chi"] == 0.0
    rolling = base.with_overrides({"balancer.ball_radius": "5 mm"})
    assert rolling.layout.rolling == (True,) and rolling.parameter_values()["r"] == 0.005
    data = base.to_dict() | {"environment": {"gravity": "1 g0", "gravity_direction": "-spin"}}
    vertical = Case.from_dict(data)
    assert vertical.layout.gravity == "-spin" and not vertical.layout.periodic
    assert vertical.parameter_values()["g"] == pytest.approx(9.80665)
    aniso = _two_plane().with_overrides(
        {"support.bearing[1].stiffness_x": 0.4, "support.bearing[1].stiffness_y": 0.6}
    )
    assert aniso.layout.anisotropic and aniso.layout.periodic
    assert aniso.parameter_values()["kx_brg2"] == 0.5  # an isotropic bearing of the layout
    equal = _two_plane().with_overrides(
        {"support.bearing[1].stiffness_x": 0.5, "support.bearing[1].stiffness_y": 0.5}
    )
    assert not equal.layout.anisotropic and equal.parameter_values()["k_brg1"] == 0.5


@pytest.mark.parametrize(("balls", "radius", "fits"), [(1, 0.049, True), (2, 0.049, True),
                                                       (6, 0.0249, True), (6, 0.0251, False),
                                                       (1, 0.05, False)])  # fmt: skip
def test_rolling_balls_must_fit_on_the_track(balls: int, radius: float, fits: bool) -> None:
    """n balls of radius r fit side by side on a circle of radius R iff r < R sin(π/n)."""
    overrides = {"balancer.balls": balls, "balancer.ball_radius": radius}
    if fits:
        reference_case().with_overrides(overrides)
        return
    with pytest.raises(CaseError) as info:
        reference_case().with_overrides(overrides)
    assert info.value.key == "ball_radius" and "do not fit" in str(info.value)


def test_at_speed_equals_the_override_of_the_speed() -> None:
    """``Case.at_speed`` is ``with_overrides({"operation.speed": ...})``: the same case
    (its table and parameter vector) on every example, and the same refusal of a bad
    speed."""
    for path in sorted(EXAMPLES_REFERENCE.parent.glob("*.toml")):
        case = load_case(path)
        fast, slow = case.at_speed(123.25), case.with_overrides({"operation.speed": 123.25})
        assert fast.to_dict() == slow.to_dict(), path
        np.testing.assert_array_equal(fast.parameter_vector(), slow.parameter_vector())
    with pytest.raises(CaseError, match="speed"):
        reference_case().at_speed(-1.0)

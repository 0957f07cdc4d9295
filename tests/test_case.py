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
from ballbalancer.case import DIMENSIONS, to_si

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
    with pytest.raises(CaseError, match="must be a whole number >= 1"):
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
    assert all(type(getattr(rotor, f.name)) is float for f in dataclasses.fields(rotor))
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

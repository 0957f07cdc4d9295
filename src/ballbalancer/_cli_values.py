"""Parsing of command-line values that are not case parameters (initial states, ramps)."""

from __future__ import annotations

from dataclasses import fields
from typing import TYPE_CHECKING

from ._names import ROTOR_COORDINATE_NAMES
from ._sections import SECTIONS
from ._units import to_si

if TYPE_CHECKING:
    from .simulate import SpeedProfile

__all__ = ["parse_initial", "parse_parameter_value", "parse_ramp"]

_DIMENSION = {"x_c": "length", "y_c": "length", "z_c": "length", "gamma1": "angle",
              "gamma2": "angle", "beta": "angle", "x_c_d": "speed", "y_c_d": "speed",
              "z_c_d": "speed", "gamma1_d": "angular_speed", "gamma2_d": "angular_speed",
              "beta_d": "angular_speed"}  # fmt: skip


def parse_initial(items: list[str]) -> dict[str, float | list[float]]:
    """``["beta=30 deg,75 deg", "x_c=0.1 mm"]`` → ``{"beta": [0.5236, 1.309], "x_c": 1e-4}``.

    Numbers are SI (angles in rad) unless a unit is given.  Raises ``ValueError`` naming the
    item, the value and what is allowed.
    """
    values: dict[str, float | list[float]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or name not in _DIMENSION:
            allowed = ", ".join(_DIMENSION)
            raise ValueError(f"--initial {item!r}: expected NAME=VALUE with NAME one of {allowed}")
        parts = [p.strip() for p in text.split(",")]
        converted = [to_si(p, dimension=_DIMENSION[name], section=None, key=f"--initial {name}")
                     for p in parts]  # fmt: skip
        if name in ("beta", "beta_d"):
            values[name] = converted
        elif len(converted) != 1:
            raise ValueError(f"--initial {item!r}: {name} takes one value")
        else:
            values[name] = converted[0]
    return values


def parse_ramp(text: str) -> SpeedProfile:
    """``"FROM:TO:DURATION"`` (e.g. ``"500 rpm:3000 rpm:10 s"``) → a linear ramp from t = 0."""
    parts = text.split(":")
    if len(parts) != 3:
        raise ValueError(f"--ramp {text!r}: expected FROM:TO:DURATION, e.g. '50:300:10'")
    start = to_si(parts[0].strip(), dimension="angular_speed", section=None, key="--ramp FROM")
    end = to_si(parts[1].strip(), dimension="angular_speed", section=None, key="--ramp TO")
    duration = to_si(parts[2].strip(), dimension="time", section=None, key="--ramp DURATION")
    if start <= 0 or end <= 0 or duration <= 0:
        raise ValueError(f"--ramp {text!r}: speeds and duration must be > 0")
    from .simulate import SpeedProfile

    return SpeedProfile.ramp(start, end, duration)


assert set(ROTOR_COORDINATE_NAMES) <= set(_DIMENSION)


def parse_parameter_value(key: str, text: str) -> float:
    """A value of the case parameter ``key`` ("section.key") given on the command line,
    e.g. ``("operation.speed", "3000 rpm")`` → 314.159…, in SI."""
    section, _, name = key.partition(".")
    cls = SECTIONS.get(section)
    field = next((f for f in fields(cls) if f.name == name), None) if cls else None
    dimension = field.metadata.get("dimension") if field else None
    if dimension is None:
        valid = [f"{s}.{f.name}" for s, c in SECTIONS.items() for f in fields(c)
                 if f.metadata.get("dimension")]  # fmt: skip
        raise ValueError(f"parameter {key!r}: not a continuous case parameter; one of "
                         f"{', '.join(valid)}")  # fmt: skip
    return to_si(text, dimension=dimension, section=section, key=name)

"""Command-line values that are not whole cases: initial states, ramps, parameter values.

Each is a number in SI units or a string with units; a bad one raises ``ValueError`` or
:class:`~ballbalancer.case.CaseError` naming the option, the value and what is allowed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._names import COORDINATE_DIMENSIONS, rate_dimension
from ..case import CaseError, magnitude_problem, parameter, to_si

if TYPE_CHECKING:
    from ..transient import SpeedProfile

__all__ = [
    "INITIAL_DIMENSIONS",
    "parse_bounds",
    "parse_initial",
    "parse_parameter_value",
    "parse_positive",
    "parse_ramp",
    "parse_speed_grid",
]

#: The names ``--initial`` takes (coordinates, ``beta`` one angle per ball, and their rates
#: with the suffix ``_d``; ``omega``, the starting speed of a motor-driven case) and the
#: dimension of each.
INITIAL_DIMENSIONS: dict[str, str] = {
    **COORDINATE_DIMENSIONS,
    **{f"{name}_d": rate_dimension(dim) for name, dim in COORDINATE_DIMENSIONS.items()},
    "omega": "angular_speed",
}
_PER_BALL = ("beta", "beta_d")


def parse_initial(items: list[str]) -> dict[str, float | list[float]]:
    """``["beta=30 deg,75 deg", "x_c=0.1 mm"]`` → ``{"beta": [0.5236, 1.309], "x_c": 1e-4}``.

    Numbers are SI (angles in rad) unless a unit is given.
    """
    values: dict[str, float | list[float]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or name not in INITIAL_DIMENSIONS:
            allowed = ", ".join(INITIAL_DIMENSIONS)
            raise ValueError(f"--initial {item!r}: expected NAME=VALUE with NAME one of {allowed}")
        dimension = INITIAL_DIMENSIONS[name]
        converted = [_value(p, dimension, f"--initial {name}") for p in text.split(",")]
        if name in _PER_BALL:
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
    start = _value(parts[0], "angular_speed", "--ramp FROM", zero_allowed=False)
    end = _value(parts[1], "angular_speed", "--ramp TO", zero_allowed=False)
    duration = _value(parts[2], "time", "--ramp DURATION", zero_allowed=False)
    if start <= 0 or end <= 0 or duration <= 0:
        raise ValueError(f"--ramp {text!r}: speeds and duration must be > 0")
    from ..transient import SpeedProfile

    return SpeedProfile.ramp(start, end, duration)


def parse_parameter_value(key: str, text: str, option: str) -> float:
    """A value of the continuous case parameter ``key`` given on the command line as
    ``option``, e.g. ``("operation.speed", "3000 rpm", "--from")`` → 314.159…, in SI;
    CaseError naming the option and the value as typed if it is out of the key's range."""
    entry = parameter(key, need="continuable")
    value = _value(text, entry.dimension or "", option)
    try:
        entry.check_bounds(value, text)
    except CaseError as exc:
        raise CaseError(None, option, text, f"{key} {exc.allowed}") from None
    return value


def parse_bounds(key: str, span: str, option: str) -> tuple[float, float]:
    """``LOW:HIGH`` of the continuous parameter ``key`` (each SI or with units) → (low,
    high) in SI, each checked as :func:`parse_parameter_value` does."""
    low_text, _, high_text = span.partition(":")
    return (
        parse_parameter_value(key, low_text, option),
        parse_parameter_value(key, high_text, option),
    )


def parse_speed_grid(start: str, stop: str, points: int) -> np.ndarray:
    """``points`` speeds (rad/s) evenly from ``--from`` to ``--to`` (SI or with units);
    CaseError or ValueError naming the options when a value or the range is bad."""
    low = parse_parameter_value("operation.speed", start, "--from")
    high = parse_parameter_value("operation.speed", stop, "--to")
    if not low < high:
        raise ValueError(f"--from {start} --to {stop}: need from < to")
    return np.linspace(low, high, points)


def parse_positive(text: str, dimension: str, option: str) -> float:
    """A positive quantity of ``dimension`` (``"length"``, …) given as ``option``, in SI;
    CaseError naming the option and the value as typed otherwise."""
    value = _value(text, dimension, option)
    if not value > 0:
        raise CaseError(None, option, text.strip(), "must be > 0")
    return value


def _value(text: str, dimension: str, option: str, zero_allowed: bool = True) -> float:
    """``text`` in SI, inside the physically meaningful magnitudes of ``dimension`` (0
    too, where ``zero_allowed``)."""
    value = to_si(text.strip(), dimension=dimension, section=None, key=option)
    problem = magnitude_problem(value, dimension, zero_allowed)
    if problem is not None:
        raise CaseError(None, option, text.strip(), problem)
    return value

"""Unit handling: one pint registry and conversion of user values to SI floats."""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from numbers import Real

import pint

from .._cache import writable_cache_dir
from ._errors import CaseError

__all__ = [
    "DIMENSIONS",
    "MAGNITUDES",
    "SPEED_UNITS",
    "Dimension",
    "format_speed",
    "magnitude_problem",
    "to_si",
    "ureg",
]


def _registry() -> pint.UnitRegistry:
    # pint parses its definition files in ~0.15 s; from its cache folder it loads them in
    # 0.03 s.  The cache is written without a rename, so a process starting while another
    # writes it can read half a file: then parse afresh (the cache only saves time).
    try:
        return pint.UnitRegistry(cache_folder=writable_cache_dir("pint"))
    except Exception:  # noqa: BLE001 - any failure to read the cache
        return pint.UnitRegistry()


ureg = _registry()

#: The units a speed can be shown in, and the factor from rad/s.
SPEED_UNITS: dict[str, float] = {"rad/s": 1.0, "rpm": 60.0 / (2.0 * math.pi), "Hz": 0.5 / math.pi}


def format_speed(value: float, units: str = "rad/s", digits: int = 10) -> str:
    """A speed (rad/s) shown in ``units`` (one of :data:`SPEED_UNITS`), with the unit:
    ``"2866.4 rpm"``."""
    return f"{value * SPEED_UNITS[units]:.{digits}g} {units}"


# pint knows "turn"/"revolution"/"cycle" but not the common abbreviation "rev" ("rev/s").
ureg.define("@alias turn = rev")


@dataclass(frozen=True)
class Dimension:
    """A physical dimension a case parameter can have.

    Parameters
    ----------
    noun : str
        Phrase used in messages, with its article (``"a length"``).
    si_unit : str
        The SI unit that values are converted to and that bare numbers are taken to be in, as
        pint spells it.
    label : str
        The SI unit as shown to users (``"N m s/rad"``).
    example : str
        A typical value with units, shown in error messages.
    """

    noun: str
    si_unit: str
    label: str
    example: str


#: Dimensions of all case parameters, by name (the ``dimension`` argument of :func:`to_si`).
DIMENSIONS: dict[str, Dimension] = {
    "mass": Dimension("a mass", "kg", "kg", "5 g"),
    "length": Dimension("a length", "m", "m", "0.5 mm"),
    "angle": Dimension("an angle", "rad", "rad", "1 deg"),
    "inertia": Dimension("a moment of inertia", "kg*m**2", "kg m^2", "2e-3 kg*m^2"),
    "stiffness": Dimension("a stiffness", "N/m", "N/m", "1e4 N/m"),
    "damping": Dimension("a damping coefficient", "N*s/m", "N s/m", "20 N*s/m"),
    "torsional_stiffness": Dimension("a torsional stiffness", "N*m/rad", "N m/rad", "1e3 N*m/rad"),
    "torsional_damping": Dimension(
        "a torsional damping coefficient", "N*m*s/rad", "N m s/rad", "1 N*m*s/rad"
    ),
    "ball_damping": Dimension(
        "a ball damping coefficient", "N*m*s/rad", "N m s/rad", "0.01 N*m*s/rad"
    ),
    "angular_speed": Dimension("an angular speed", "rad/s", "rad/s", "3000 rpm"),
    "unbalance": Dimension("an unbalance (mass times length)", "kg*m", "kg m", "75 g*m"),
    "acceleration": Dimension("an acceleration", "m/s**2", "m/s^2", "9.81 m/s^2"),
    "torque": Dimension("a torque", "N*m", "N m", "2 N*m"),
    "ratio": Dimension("a dimensionless number", "m/m", "", "0.01"),  # "m/m": pint, 1
    "contact_stiffness": Dimension(
        "a Hertz contact stiffness (force per length^1.5)", "N/m**1.5", "N/m^1.5", "1e10 N/m^1.5"
    ),
    "torque_slope": Dimension(
        "a torque per angular speed", "N*m*s/rad", "N m s/rad", "0.002 N*m*s/rad"
    ),
    # for command-line values (initial states, ramps), not case parameters
    "time": Dimension("a time", "s", "s", "10 s"),
    "speed": Dimension("a speed", "m/s", "m/s", "0.1 m/s"),
}

#: The magnitudes (SI) that are physically meaningful for a value of each dimension: the
#: smallest nonzero and the largest.  They span every rotor from a micro-spindle (a
#: milligram, a micrometre) to a turbine-generator (10⁶ kg) with decades to spare, and keep
#: products such as m ε ω² far inside floating point: outside them the scales of the
#: solvers overflow or divide by zero (a mass of 1e-300 kg, a speed of 1e300 rad/s).
MAGNITUDES: dict[str, tuple[float, float]] = {
    "mass": (1e-9, 1e9),
    "length": (1e-9, 1e4),
    "angle": (0.0, 1e4),
    "inertia": (1e-18, 1e12),
    "stiffness": (1e-6, 1e15),
    "damping": (1e-12, 1e12),
    "torsional_stiffness": (1e-9, 1e15),
    "torsional_damping": (1e-15, 1e12),
    "ball_damping": (1e-15, 1e9),
    "angular_speed": (1e-6, 1e7),
    "unbalance": (1e-15, 1e9),
    "acceleration": (1e-6, 1e6),
    "torque": (1e-12, 1e12),
    "ratio": (0.0, 1e6),
    "contact_stiffness": (1e-3, 1e25),
    "torque_slope": (1e-15, 1e12),
    "time": (1e-9, 1e9),
    "speed": (1e-12, 1e6),
}


def magnitude_problem(value: float, dimension: str, zero_allowed: bool = True) -> str | None:
    """Why ``value`` (SI) lies outside the :data:`MAGNITUDES` of ``dimension`` (a message's
    "must be …" part), or None where it is inside (0 is inside where allowed)."""
    tiny, huge = MAGNITUDES.get(dimension, (0.0, math.inf))
    if (value == 0 and zero_allowed) or tiny <= abs(value) <= huge:
        return None
    label = DIMENSIONS[dimension].label if dimension in DIMENSIONS else ""
    unit = f" {label}" if label else ""
    return (
        f"must be of magnitude {tiny:g}{unit} to {huge:g}{unit}"
        + (" (or 0)" if zero_allowed else "")
        + ": beyond that no rotor is meant and the solvers' scales overflow"
    )


#: The longest string a value with units may be (pint's parser is not for megabytes).
MAX_TEXT = 200
#: Something that reads as a number (digits, or NaN / inf, refused later as not finite).
_NUMBER_WORD = re.compile(r"\d|\b(nan|inf|infinity)\b", re.IGNORECASE)
#: A number raised to a power (``10**3``, ``2^8``): pint evaluates it exactly.
_NUMBER_POWER = re.compile(r"[\d.)]\s*(\*\*|\^)")

_RADIAN = ureg.radian
_RADIAN_PER_SECOND = ureg.radian / ureg.second
# Builds the CaseError for the value being converted, given an optional detail.
_Fail = Callable[[str | None], CaseError]

_AMBIGUOUS_SPEED = (
    "frequency units such as 'Hz' or '1/s' are ambiguous (rev/s or rad/s?); "
    "use 'rpm', 'rev/s' or 'rad/s'"
)


def allowed_text(dimension: str) -> str:
    """Describe what a parameter of ``dimension`` accepts, e.g. for error messages.

    Parameters
    ----------
    dimension : str
        A key of :data:`DIMENSIONS`.

    Returns
    -------
    str
        For example ``"must be a length (e.g. '0.5 mm' or a number in m)"``.
    """
    dim = DIMENSIONS[dimension]
    if not dim.label:  # a pure number
        return f"must be {dim.noun} (e.g. {dim.example!r} or '1 %')"
    return f"must be {dim.noun} (e.g. {dim.example!r} or a number in {dim.label})"


def to_si(value: object, *, dimension: str, section: str | None, key: str | None) -> float:
    """Convert a user-supplied parameter value to an SI float.

    Parameters
    ----------
    value : int, float, str or pint.Quantity
        A number (taken to be SI already) or a string with units parsed by pint, such as
        ``"3000 rpm"``, ``"42.8 mm"`` or ``"0.01 N*m*s/rad"``. A string without units
        (``"0.5"``) is a number in SI. Booleans are rejected.
    dimension : str
        A key of :data:`DIMENSIONS`: ``"mass"``, ``"length"``, ``"angle"``, ``"inertia"``,
        ``"stiffness"``, ``"damping"``, ``"torsional_stiffness"``, ``"torsional_damping"``,
        ``"ball_damping"``, ``"angular_speed"``, ``"unbalance"`` (kg m) or
        ``"acceleration"`` (m/s^2; pint's ``"1 g0"`` is standard gravity).
    section, key : str or None
        Where the value comes from, for the error message.

    Returns
    -------
    float
        The finite value in the SI unit of ``dimension``.

    Raises
    ------
    CaseError
        For a wrong type, an unparsable string, an unknown unit, a wrong dimension, a frequency
        unit without an angle for a speed (``"50 Hz"``), or a non-finite value.

    Examples
    --------
    >>> round(to_si("3000 rpm", dimension="angular_speed", section="operation", key="speed"), 6)
    314.159265
    >>> to_si("42.8 mm", dimension="length", section="balancer", key="track_radius")
    0.0428
    """
    if dimension not in DIMENSIONS:
        raise ValueError(f"unknown dimension {dimension!r}; expected one of {list(DIMENSIONS)}")
    allowed = allowed_text(dimension)

    def fail(detail: str | None) -> CaseError:
        return CaseError(section, key, value, allowed, detail=detail)

    if isinstance(value, bool):
        # bool is an int subclass; `true` for a length is a mistake, never 1 m.
        raise fail("a boolean is not a number")
    if isinstance(value, Real):
        try:
            result = float(value)
        except OverflowError:
            raise fail("the number is too large to be a float") from None
    elif isinstance(value, str | ureg.Quantity):
        shown = repr(value) if isinstance(value, str) else repr(f"{value:~}")
        try:
            result = _quantity_to_si(_parse(value, fail), shown, dimension, fail)
        except OverflowError:
            raise fail("the number is too large to be a float") from None
    else:
        raise fail(f"got {type(value).__name__}, expected a number or a string with units")
    if not math.isfinite(result):
        raise fail("the value is not finite")
    return result


#: What a value with units may contain: pint also reads "2,5" as 25, "2 3" as 6 and "2=3" as
#: 6, so a decimal comma or a second number would silently give another value.
_UNIT_TEXT = re.compile(r"[\w\s.+\-*/^()%°µμ·⁻]*")
_LEADING_NUMBER = re.compile(
    r"\s*[+-]?((\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|nan|inf|infinity)", re.IGNORECASE
)
_NUMBER = re.compile(r"\d+(\.\d+)?([eE][+-]?\d+)?")


def _not_one_number(value: str) -> str | None:
    """Why ``value`` is not one number followed by units (whose numbers are exponents
    only), or None."""
    if not _UNIT_TEXT.fullmatch(value):
        odd = sorted({c for c in value if not _UNIT_TEXT.fullmatch(c)})
        hint = " (write decimals with a point: 0.5 mm)" if "," in odd else ""
        return f"{' '.join(repr(c) for c in odd)} is not part of a number with units{hint}"
    leading = _LEADING_NUMBER.match(value)
    if leading is None:
        return "it does not start with a number (write e.g. '0.5 mm')"
    rest = value[leading.end() :]
    for number in _NUMBER.finditer(rest):
        before = rest[: number.start()]
        if before[-1:].isalpha() or before.endswith("_"):
            continue  # part of a unit's name: g0
        if number.group() == "1" and rest[number.end() :].lstrip().startswith("/"):
            continue  # a reciprocal unit: 1/s
        before = before.rstrip().removesuffix("-").rstrip()
        if not (before.endswith("^") or before.endswith("**")):
            return "it has more than one number; give one number and its units, e.g. '0.5 mm'"
    return None


def _parse(value: str | pint.Quantity, fail: _Fail) -> pint.Quantity:
    if isinstance(value, ureg.Quantity):
        return value
    if not value.strip():
        raise fail("the string is empty")
    if len(value) > MAX_TEXT:
        raise fail(
            f"the string has {len(value)} characters; a value with units has at most {MAX_TEXT}"
        )
    if not _NUMBER_WORD.search(value):
        # pint reads a bare word as a unit of magnitude 1: 'a' is the annum (a year)
        raise fail("there is no number in it (a bare word is read as a unit)")
    if _NUMBER_POWER.search(value):
        # pint would evaluate 10**10**10 exactly, which never ends
        raise fail("a power of a number is not accepted: write 1e10, not 10**10")
    problem = _not_one_number(value)
    if problem is not None:
        raise fail(problem)
    try:
        quantity: pint.Quantity = ureg.Quantity(value)
    except pint.UndefinedUnitError as exc:
        names = ", ".join(repr(n) for n in exc.unit_names)
        raise fail(f"unknown unit {names}") from None
    except Exception as exc:
        # pint's expression parser raises assorted exception types (AssertionError,
        # tokenize.TokenError, offset-unit errors); all mean "not a quantity".
        reason = str(exc).strip()
        detail = "cannot parse it as a number with units"
        raise fail(f"{detail} ({reason})" if reason else detail) from None
    if not isinstance(quantity.magnitude, Real) or isinstance(quantity.magnitude, bool):
        raise fail("the magnitude is not a real number")
    return quantity


def _quantity_to_si(quantity: pint.Quantity, shown: str, dimension: str, fail: _Fail) -> float:
    dim = DIMENSIONS[dimension]
    if not dict(quantity.unit_items()):
        return float(quantity.magnitude)
    root_units = ureg.get_root_units(quantity.units)[1]
    if dimension == "angle":
        # pint treats radians as dimensionless, so "3 m/mm" or "50 %" would pass as angles;
        # only genuine angle units (whose root unit is the radian) are accepted.
        if root_units != _RADIAN:
            raise fail(_dimension_detail(quantity, shown, "is not in angle units"))
    elif dimension == "angular_speed":
        # Hz and rad/s have the same pint dimension (1/[time]); which the user means is a
        # factor 2 pi apart, so insist on an explicit angle.
        if root_units != _RADIAN_PER_SECOND:
            if quantity.dimensionality == ureg.get_dimensionality("1/s"):
                raise fail(_AMBIGUOUS_SPEED)
            raise fail(_dimension_detail(quantity, shown))
    elif quantity.dimensionality != ureg.get_dimensionality(dim.si_unit):
        raise fail(_dimension_detail(quantity, shown))
    return float(quantity.to(dim.si_unit).magnitude)


def _dimension_detail(quantity: pint.Quantity, shown: str, what: str | None = None) -> str:
    if what is not None and quantity.dimensionless:
        return f"{shown} {what}"
    return f"{shown} has dimension {quantity.dimensionality}"

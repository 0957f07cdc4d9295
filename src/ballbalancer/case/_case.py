"""A complete case, and reading and writing it: nested dicts, TOML files, overrides.

The TOML format has one table per section (:data:`SECTIONS`), every key required unless its
registry entry has a default::

    [rotor]      mass, eccentricity, unbalance_angle, inertia_transverse, inertia_polar
    [support]    stiffness, damping, torsional_stiffness, torsional_damping,
                 torsional_damping_frame ("rotating" or "stationary")
    [balancer]   balls, ball_mass, track_radius, tilt, ball_damping,
                 axial_offset, radial_offset_x, radial_offset_y (the offsets default to 0)
    [operation]  speed

Values are numbers in SI units or strings with units parsed by pint (``"3000 rpm"``).
Physical constants never get defaults: a forgotten key is an error, not a silent guess.
"""

from __future__ import annotations

import difflib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import CaseError
from ._registry import PARAMETER_NAMES
from ._sections import FRAME_EXPLANATION, PARAMETERS, SECTIONS, Balancer, Operation, Rotor, Support

__all__ = [
    "Case",
    "apply_overrides",
    "flatten",
    "load_case",
    "parse_override_value",
    "reference_case",
]

_TOML_ALLOWED = "the file must be valid UTF-8 TOML"


@dataclass(frozen=True)
class Case:
    """A complete, validated case: rotor, support, balancer and operating point.

    Parameters
    ----------
    rotor : Rotor
    support : Support
    balancer : Balancer
    operation : Operation

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> case.n_balls, round(case.total_mass, 6)
    (2, 1.02)
    >>> sorted(case.with_overrides({"balancer.tilt": "5 deg"}).parameter_values())[:3]
    ['J_T', 'J_p', 'R']
    """

    rotor: Rotor
    support: Support
    balancer: Balancer
    operation: Operation

    def __post_init__(self) -> None:
        for name, cls in SECTIONS.items():
            value = getattr(self, name)
            if not isinstance(value, cls):
                raise CaseError(name, None, value, f"must be a {cls.__name__}")

    # --- construction -----------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> Case:
        """Build a case from nested mappings, as read from a TOML file.

        Parameters
        ----------
        data : Mapping
            ``{"rotor": {...}, "support": {...}, "balancer": {...}, "operation": {...}}``
            with values as SI numbers or strings with units.
        source : str, optional
            Where the data came from; stored in :attr:`CaseError.source` of any error.

        Raises
        ------
        CaseError
            For an unknown or missing section or key, or an invalid value.
        """
        try:
            return cls(**_sections_from_dict(data))
        except CaseError as exc:
            raise (exc.with_source(source) if source is not None else exc) from None

    @classmethod
    def from_toml(cls, path: str | PathLike[str]) -> Case:
        """Read and validate a TOML case file.

        Raises
        ------
        CaseError
            For invalid TOML or an invalid case.
        OSError
            If the file cannot be read (e.g. :class:`FileNotFoundError`).
        """
        return cls.from_dict(_read_toml(path), source=str(path))

    def with_overrides(self, overrides: Mapping[str, str | float | int]) -> Case:
        """Return a validated copy with some parameters replaced.

        Parameters
        ----------
        overrides : Mapping
            ``"section.key"`` -> new value. Numbers are SI. A string is first read as a TOML
            value (so ``"3"`` is the integer 3 and ``'"rotating"'`` a string); if it is not
            valid TOML it is taken as a plain string, usually a number with units (``"5 deg"``).

        Raises
        ------
        CaseError
            For a malformed or unknown key, or an invalid value.

        Examples
        --------
        >>> from ballbalancer import reference_case
        >>> case = reference_case().with_overrides({"balancer.balls": "3", "balancer.tilt": "5deg"})
        >>> case.n_balls, round(case.balancer.tilt, 6)
        (3, 0.087266)
        """
        return Case.from_dict(apply_overrides(self.to_dict(), overrides))

    # --- export -----------------------------------------------------------------------

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The case as nested dicts of SI values (accepted by :meth:`from_dict`)."""
        return {
            name: {e.name: getattr(getattr(self, name), e.name) for e in cls.parameters()}
            for name, cls in SECTIONS.items()
        }

    def to_toml(self) -> str:
        """The case as TOML text with SI values (symbol and unit of each key in a comment)."""
        lines = ["# ballbalancer case; all numbers in SI units"]
        for name, table in self.to_dict().items():
            lines += ["", f"[{name}]"]
            for key, value in table.items():
                entry = PARAMETERS[f"{name}.{key}"]
                comment = f"{entry.symbol} [{entry.unit}]" if entry.symbol else entry.description
                lines.append(f"{key} = {_toml_value(value)}  # {comment}")
        return "\n".join(lines) + "\n"

    def parameter_values(self) -> dict[str, float]:
        """The SI value of every model parameter, by symbol, in :data:`PARAMETER_NAMES`
        order (``m, eps, psi, m_b, R, k, c, k_T, c_T, c_b, J_T, J_p, theta, omega, e_z, e_x,
        e_y``; ``e_z`` is the axial and ``e_x``, ``e_y`` the radial offsets of the track
        centre).  The ball count is :attr:`n_balls`."""
        out: dict[str, float] = {}
        for symbol in PARAMETER_NAMES:
            entry = PARAMETERS.by_symbol(symbol)
            out[symbol] = getattr(getattr(self, entry.section), entry.name)
        return out

    def parameter_vector(self) -> np.ndarray:
        """The parameters as a float64 array in :data:`PARAMETER_NAMES` order (the kernels'
        input)."""
        values = self.parameter_values()
        return np.array([values[name] for name in PARAMETER_NAMES], dtype=np.float64)

    @property
    def n_balls(self) -> int:
        """Number of balls ``n``."""
        return self.balancer.balls

    @property
    def total_mass(self) -> float:
        """Total mass ``M = m + n m_b`` in kg."""
        return self.rotor.mass + self.n_balls * self.balancer.ball_mass

    @property
    def critical_speed(self) -> float:
        """Translational critical speed ``sqrt(k / M)`` of the rotor with its balls, in rad/s."""
        return math.sqrt(self.support.stiffness / self.total_mass)


def load_case(path: str | PathLike[str]) -> Case:
    """Read and validate a TOML case file (same as :meth:`Case.from_toml`)."""
    return Case.from_toml(path)


def reference_case() -> Case:
    """The reference case: a 1 kg rotor with a two-ball balancer tilted by 1 deg.

    Read from the case file packaged with the code (``ballbalancer/case/reference.toml``,
    which ``examples/reference.toml`` links to): ``m`` = 1 kg, ``eps`` = 0.5 mm, ``psi`` = 0,
    ``J_T`` = 2e-3 kg m^2, ``J_p`` = 4e-3 kg m^2 (a thin disc, the limit ``J_p = 2 J_T``),
    ``k`` = 1e4 N/m, ``c`` = 20 N s/m, ``k_T`` = 1e3 N m/rad, ``c_T`` = 1 N m s/rad acting
    in the rotating frame (the paper's choice), ``n`` = 2, ``m_b`` = 10 g, ``R`` = 50 mm,
    ``theta`` = 1 deg, ``c_b`` = 0.01 N m s/rad, no track offsets, and ``omega`` three
    times the translational critical speed ``sqrt(k / (m + n m_b))``: well in the
    supercritical range where an automatic ball balancer can work.

    Examples
    --------
    >>> case = reference_case()
    >>> round(case.operation.speed, 4), case.support.torsional_damping_frame
    (297.0443, 'rotating')
    >>> round(case.operation.speed / case.critical_speed, 12)
    3.0
    """
    return _reference()


@lru_cache(maxsize=1)
def _reference() -> Case:
    return Case.from_toml(reference_path())  # a frozen case: one copy serves every caller


def reference_path() -> Path:
    """Where the packaged reference case file is."""
    return Path(str(files("ballbalancer.case") / "reference.toml"))


def flatten(case: Case) -> dict[str, Any]:
    """``{"section.key": SI value}`` of every parameter: the attributes of every result."""
    return {
        f"{section}.{key}": value
        for section, table in case.to_dict().items()
        for key, value in table.items()
    }


# --- reading ------------------------------------------------------------------------------


def _read_toml(path: str | PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file, turning syntax and encoding errors into :class:`CaseError`."""
    path = Path(path)
    with path.open("rb") as fh:
        raw = fh.read()
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise CaseError(
            None,
            None,
            allowed=_TOML_ALLOWED,
            detail=str(exc),
            message=f"{path}: invalid TOML: {exc}; {_TOML_ALLOWED}",
            source=str(path),
        ) from None


def _sections_from_dict(data: Mapping[str, Any]) -> dict[str, Any]:
    if not isinstance(data, Mapping):
        raise CaseError(
            None, None, data, f"a case must be a mapping of sections {', '.join(SECTIONS)}"
        )
    for name in data:
        if name not in SECTIONS:
            raise CaseError(
                str(name),
                None,
                allowed=f"unknown section{_did_you_mean(name, SECTIONS)}",
                detail=f"valid sections are {', '.join(SECTIONS)}",
            )
    for name, cls in SECTIONS.items():
        if name not in data:
            keys = ", ".join(e.name for e in cls.parameters())
            raise CaseError(name, None, allowed="missing required section", detail=f"keys: {keys}")
    return {name: _section_from_dict(name, data[name]) for name in SECTIONS}


def _section_from_dict(name: str, table: object) -> Any:
    cls = SECTIONS[name]
    if not isinstance(table, Mapping):
        raise CaseError(name, None, table, f"must be a table: write [{name}] and key = value lines")
    entries = {e.name: e for e in cls.parameters()}
    for key, value in table.items():
        if key not in entries:
            raise CaseError(
                name,
                str(key),
                value,
                f"unknown key{_did_you_mean(key, entries)}",
                detail=f"valid keys of [{name}] are {', '.join(entries)}",
            )
    for key, entry in entries.items():
        if key not in table and entry.required:
            detail = FRAME_EXPLANATION if entry.kind == "choice" else None
            raise CaseError(
                name, key, allowed=f"missing required key; it {entry.allowed()}", detail=detail
            )
    return cls(**table)


def _did_you_mean(word: object, valid: Mapping[str, Any]) -> str:
    match = difflib.get_close_matches(str(word), list(valid), n=1, cutoff=0.5)
    return f" (did you mean {match[0]!r}?)" if match else ""


# --- overrides ----------------------------------------------------------------------------


def parse_override_value(text: str) -> Any:
    """Read an override value the way TOML would, falling back to the plain string.

    >>> parse_override_value("3"), parse_override_value("5 deg"), parse_override_value('"x"')
    (3, '5 deg', 'x')
    """
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        return text
    # Text such as "1\nw = 2" parses but is not a single value.
    return parsed["v"] if list(parsed) == ["v"] else text


def apply_overrides(
    data: dict[str, dict[str, Any]], overrides: Mapping[str, str | float | int]
) -> dict[str, dict[str, Any]]:
    """A copy of ``data`` with ``"section.key"`` overrides applied (not yet validated).

    Unknown sections and keys are left for :meth:`Case.from_dict` to report, with
    suggestions.
    """
    out = {name: dict(table) for name, table in data.items()}
    for dotted, value in overrides.items():
        section, _, key = str(dotted).partition(".")
        if not section or not key or "." in key:
            raise CaseError(
                None,
                str(dotted),
                value,
                "override keys must have the form 'section.key'",
                detail="e.g. 'balancer.tilt'",
            )
        out.setdefault(section, {})[key] = (
            parse_override_value(value) if isinstance(value, str) else value
        )
    return out


# --- writing ------------------------------------------------------------------------------


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        # repr is the shortest string that reads back to the same float, and valid TOML.
        return repr(value)
    if isinstance(value, str):
        # JSON string escapes are a subset of TOML basic-string escapes.
        return json.dumps(value)
    raise TypeError(f"cannot write {type(value).__name__} as a TOML value")

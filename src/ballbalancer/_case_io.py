"""Reading and writing cases: nested dicts, TOML files and ``section.key`` overrides.

The TOML format has four tables, every key required unless marked optional::

    [rotor]      mass, eccentricity, unbalance_angle, inertia_transverse, inertia_polar
    [support]    stiffness, damping, torsional_stiffness, torsional_damping,
                 torsional_damping_frame (optional, "rotating" or "stationary"; default "rotating")
    [balancer]   balls, ball_mass, track_radius, tilt, ball_damping,
                 axial_offset, radial_offset_x, radial_offset_y (the offsets optional; default 0)
    [operation]  speed

Values are numbers in SI units or strings with units parsed by pint (``"3000 rpm"``). Physical
constants never get defaults: a forgotten key is an error, not a silent guess.
"""

from __future__ import annotations

import difflib
import json
import tomllib
from collections.abc import Mapping
from dataclasses import MISSING, fields
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from ._errors import CaseError
from ._sections import SECTIONS
from ._units import DIMENSIONS, allowed_text

if TYPE_CHECKING:
    from ._case import Case

__all__ = ["apply_overrides", "case_from_dict", "dict_to_toml", "parse_override_value", "read_toml"]

_C = TypeVar("_C", bound="Case")
_TOML_ALLOWED = "the file must be valid UTF-8 TOML"


def read_toml(path: str | PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file, turning syntax and encoding errors into :class:`CaseError`.

    Raises
    ------
    CaseError
        If the file is not valid UTF-8 TOML (``section`` and ``key`` are None).
    OSError
        If the file cannot be read.
    """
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


def case_from_dict(case_cls: type[_C], data: Mapping[str, Any]) -> _C:
    """Validate nested section mappings and build ``case_cls`` from them."""
    if not isinstance(data, Mapping):
        raise CaseError(
            None, None, data, f"a case must be a mapping of sections {_names(SECTIONS)}"
        )
    for name in data:
        if name not in SECTIONS:
            raise CaseError(
                str(name),
                None,
                allowed=f"unknown section{_did_you_mean(name, SECTIONS)}",
                detail=f"valid sections are {_names(SECTIONS)}",
            )
    for name in SECTIONS:
        if name not in data:
            keys = ", ".join(f.name for f in fields(SECTIONS[name]))
            raise CaseError(name, None, allowed="missing required section", detail=f"keys: {keys}")
    sections = {name: _section_from_dict(name, data[name]) for name in SECTIONS}
    return case_cls(**sections)


def _section_from_dict(name: str, table: object) -> Any:
    cls = SECTIONS[name]
    if not isinstance(table, Mapping):
        raise CaseError(name, None, table, f"must be a table: write [{name}] and key = value lines")
    spec = {f.name: f for f in fields(cls)}
    for key, value in table.items():
        if key not in spec:
            raise CaseError(
                name,
                str(key),
                value,
                f"unknown key{_did_you_mean(key, spec)}",
                detail=f"valid keys of [{name}] are {_names(spec)}",
            )
    for key, f in spec.items():
        if key not in table and f.default is MISSING:
            raise CaseError(name, key, allowed=f"missing required key; it {_describe(f)}")
    return cls(**table)


def _describe(f: Any) -> str:
    if "dimension" in f.metadata:
        return allowed_text(f.metadata["dimension"])
    return f.metadata["allowed"]


def _did_you_mean(word: object, valid: Mapping[str, Any]) -> str:
    match = difflib.get_close_matches(str(word), list(valid), n=1, cutoff=0.5)
    return f" (did you mean {match[0]!r}?)" if match else ""


def _names(valid: Mapping[str, Any]) -> str:
    return ", ".join(valid)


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
    """Return a copy of ``data`` with ``"section.key"`` overrides applied (not yet validated).

    Unknown sections and keys are left for :func:`case_from_dict` to report, with suggestions.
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


def dict_to_toml(data: Mapping[str, Mapping[str, Any]]) -> str:
    """Write a case dict of SI values as TOML, with each key's symbol and unit in a comment."""
    lines = ["# ballbalancer case; all numbers in SI units"]
    for name, table in data.items():
        meta = {f.name: f.metadata for f in fields(SECTIONS[name])}
        lines += ["", f"[{name}]"]
        for key, value in table.items():
            lines.append(f"{key} = {_toml_value(value)}  # {_comment(meta[key])}")
    return "\n".join(lines) + "\n"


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


def _comment(meta: Mapping[str, Any]) -> str:
    if "dimension" in meta:
        return f"{meta['symbol']} [{DIMENSIONS[meta['dimension']].label}]"
    return meta["comment"]

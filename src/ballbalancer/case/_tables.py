"""Case data as nested tables: reading TOML, validating tables into sections, overrides,
writing TOML.

:func:`sections_from_dict` turns ``{"rotor": {...}, "support": {...}, ...}`` into the
validated section objects a :class:`~._case.Case` is made of; :func:`apply_overrides`
edits such tables by key (``balancer[2].tilt``); :func:`toml_lines` writes them back.
"""

from __future__ import annotations

import copy
import difflib
import json
import re
import tomllib
from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Any

from ._errors import CaseError
from ._sections import (
    PARAMETERS,
    SECTIONS,
    Balancer,
    Bearing,
    Drive,
    Environment,
    Operation,
    Rotor,
    Support,
    split_key,
)

__all__ = [
    "apply_overrides",
    "parse_override_value",
    "plane_label",
    "read_toml",
    "sections_from_dict",
    "toml_lines",
]

_TOML_ALLOWED = "the file must be valid UTF-8 TOML"
_REQUIRED_SECTIONS = ("rotor", "support", "operation")


def plane_label(plane: int, planes: int) -> str:
    """``"balancer"`` for a single plane, ``"balancer[2]"`` among several."""
    return "balancer" if planes <= 1 else f"balancer[{plane}]"


def toml_lines(section: str, table: Mapping[str, Any]) -> list[str]:
    lines = []
    for key, value in table.items():
        if key == "bearing" and section == "support":
            continue
        entry = PARAMETERS[f"{section}.{key}"]
        comment = f"{entry.symbol} [{entry.unit}]" if entry.symbol else entry.description
        lines.append(f"{key} = {toml_value(value)}  # {comment}")
    return lines


# --- reading ------------------------------------------------------------------------------


def read_toml(path: str | PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file, turning syntax and encoding errors into :class:`CaseError`."""
    path = Path(path)
    with path.open("rb") as fh:
        raw = fh.read()
    try:
        return tomllib.loads(raw.decode("utf-8-sig"))  # (a byte-order mark is allowed)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, ValueError) as exc:
        # (ValueError: an integer beyond Python's 4300 digits)
        raise CaseError(
            None,
            None,
            allowed=_TOML_ALLOWED,
            detail=str(exc),
            message=f"{path}: invalid TOML: {exc}; {_TOML_ALLOWED}",
            source=str(path),
        ) from None


def sections_from_dict(data: Mapping[str, Any]) -> dict[str, Any]:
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
    for name, table in data.items():  # a section that is no table, before one missing
        if not isinstance(table, Mapping) and not (name == "balancer" and isinstance(table, list)):
            raise _not_a_table(str(name), table)
    for name in _REQUIRED_SECTIONS:
        if name not in data:
            keys = ", ".join(e.name for e in SECTIONS[name].parameters())
            raise CaseError(name, None, allowed="missing required section", detail=f"keys: {keys}")
    support = data["support"]
    bearings = support.get("bearing") if isinstance(support, Mapping) else None
    out: dict[str, Any] = {
        "rotor": _section_from_dict(Rotor, data["rotor"]),
        "support": _support_from_dict(support, bearings),
        "planes": _planes_from_dict(data.get("balancer", {"balls": 0})),
        "operation": _section_from_dict(Operation, data["operation"]),
    }
    if "environment" in data:
        out["environment"] = _section_from_dict(Environment, data["environment"])
    if "drive" in data:
        out["drive"] = _section_from_dict(Drive, data["drive"])
    return out


def _support_from_dict(table: object, bearings: object) -> Support:
    if bearings is None or not isinstance(table, Mapping):
        return _section_from_dict(Support, table)
    if not isinstance(bearings, list) or not bearings:
        raise CaseError(
            "support.bearing",
            None,
            bearings,
            "must be an array of tables: write [[support.bearing]] once per bearing",
        )
    entries = tuple(
        _section_from_dict(Bearing, entry, label=f"support.bearing[{b}]")
        for b, entry in enumerate(bearings, start=1)
    )
    rest = {k: v for k, v in table.items() if k != "bearing"}
    centroid = {"stiffness", "damping", "torsional_stiffness", "torsional_damping"}
    return _section_from_dict(
        Support, rest, absent=centroid | {"torsional_damping_frame"}, bearings=entries
    )


def _planes_from_dict(tables: object) -> tuple[Balancer, ...]:
    if isinstance(tables, list):
        if not tables:
            raise CaseError("balancer", None, tables, "must have one [[balancer]] table per plane")
        return tuple(
            _section_from_dict(Balancer, t, label=plane_label(j, len(tables)))
            for j, t in enumerate(tables, start=1)
        )
    balls = tables.get("balls") if isinstance(tables, Mapping) else None
    absent = set() if balls != 0 else {"ball_mass", "track_radius", "tilt", "ball_damping"}
    return (_section_from_dict(Balancer, tables, absent=absent),)


def _section_from_dict(
    cls: type[Any],
    table: object,
    *,
    label: str | None = None,
    absent: set[str] | frozenset[str] = frozenset(),
    **extra: Any,
) -> Any:
    """Validate one table as ``cls``; ``label`` names it in errors (``"balancer[2]"``),
    ``absent`` are required keys that may be left out here (passed as None)."""
    name = label or cls.section
    if not isinstance(table, Mapping):
        raise _not_a_table(name, table)
    entries = {e.name: e for e in cls.parameters()}
    for key, value in table.items():
        if key not in entries:
            raise CaseError(
                name,
                str(key),
                value,
                f"unknown key{_did_you_mean(key, entries)}",
                detail=f"valid keys of [{cls.section}] are {', '.join(entries)}",
            )
    values = dict(table)
    for key, entry in entries.items():
        if table.get(key) is not None or not entry.required:  # (None: left out)
            continue
        if key in absent or any(table.get(alt) is not None for alt in entry.alternatives):
            values[key] = None
            continue
        instead = " or ".join(entry.alternatives)
        raise CaseError(
            name,
            key,
            allowed=f"missing required key; it {entry.allowed()}",
            detail=entry.note or (f"or give {instead}" if instead else None),
        )
    try:
        return cls(**values, **extra)
    except CaseError as exc:
        raise (exc.in_section(name) if exc.section == cls.section else exc) from None


def _not_a_table(name: str, value: object) -> CaseError:
    """The error for a section ``name`` given as ``value``, not as a table."""
    return CaseError(name, None, value, f"must be a table: write [{name}] and key = value lines")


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


_OVERRIDE_KEY = re.compile(
    r"^(?P<section>\w+)(?:\[(?P<plane>\d+)\])?"
    r"(?:\.bearing(?:\[(?P<bearing>\d+)\])?)?\.(?P<key>\w+)$"
)


def apply_overrides(
    data: dict[str, Any], overrides: Mapping[str, str | float | int]
) -> dict[str, Any]:
    """A copy of ``data`` with ``"section.key"`` overrides applied (not yet validated).

    ``balancer.key`` is plane 1's, ``balancer[j].key`` plane j's, ``support.bearing[b].key``
    bearing b's (``support.bearing.key``: bearing 1).  Giving one form of a key with
    alternatives replaces the other (``rotor.eccentricity`` drops ``rotor.unbalance``).
    Unknown sections and keys are left for :meth:`Case.from_dict` to report, with
    suggestions.  A value of None is refused (CaseError naming the key): to leave a key
    out, do not override it.
    """
    out = copy.deepcopy(data)
    for dotted, value in overrides.items():
        match = _OVERRIDE_KEY.match(str(dotted))
        if match is None or (match["plane"] and match["section"] != "balancer"):
            raise CaseError(
                None,
                str(dotted),
                value,
                "override keys must have the form 'section.key'",
                detail="e.g. 'balancer.tilt', 'balancer[2].tilt', 'support.bearing[1].stiffness'",
            )
        table = _override_table(out, match, value)
        key = match["key"]
        entry = PARAMETERS.get(f"{split_key(str(dotted))[0].rsplit('.', 1)[0]}.{key}")
        if value is None:  # (None means "left out" inside a section: never a new value)
            section = str(dotted).rpartition(".")[0]
            allowed = entry.allowed() if entry is not None else "must be a value"
            raise CaseError(
                section, key, None, allowed, detail="None is not a value; give a number or text"
            )
        for alternative in entry.alternatives if entry else ():
            table.pop(alternative, None)
        table[key] = parse_override_value(value) if isinstance(value, str) else value
    return out


def _override_table(data: dict[str, Any], match: re.Match[str], value: object) -> dict[str, Any]:
    """The table an override key names, inside ``data``."""
    section, key = match["section"], match["key"]
    if match[0].count(".") == 2 and section == "support":
        bearings = data.setdefault("support", {}).get("bearing") or []
        number = int(match["bearing"] or 1)
        if not 1 <= number <= len(bearings):
            raise CaseError(
                f"support.bearing[{number}]",
                key,
                value,
                f"no such bearing: the case has {len(bearings)} [[support.bearing]] entries",
            )
        return bearings[number - 1]
    if match[0].count(".") == 2:
        raise CaseError(None, match[0], value, "override keys must have the form 'section.key'")
    tables = data.setdefault(section, {})
    if not isinstance(tables, list):
        if int(match["plane"] or 1) != 1:
            raise CaseError(
                f"{section}[{match['plane']}]", key, value, "no such plane: the case has one"
            )
        return tables
    number = int(match["plane"] or 1)
    if not 1 <= number <= len(tables):
        raise CaseError(
            f"{section}[{number}]", key, value, f"no such plane: the case has {len(tables)}"
        )
    return tables[number - 1]


# --- writing ------------------------------------------------------------------------------


def toml_value(value: Any) -> str:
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
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as a TOML value")

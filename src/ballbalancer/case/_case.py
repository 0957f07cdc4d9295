"""A complete case, and reading and writing it: nested dicts, TOML files, overrides.

The TOML format has one table per section (:data:`SECTIONS`), every key required unless its
registry entry has a default or is an option::

    [rotor]      mass, eccentricity (or unbalance = m ε), unbalance_angle,
                 inertia_transverse, inertia_polar; options couple_unbalance,
                 couple_unbalance_angle
    [support]    stiffness, damping, torsional_stiffness, torsional_damping,
                 torsional_damping_frame ("rotating" or "stationary"); or, with bearings,
                 axial_stiffness, axial_damping and
    [[support.bearing]]  axial_position, stiffness (or stiffness_x, stiffness_y), damping
    [balancer]   balls, ball_mass, track_radius, tilt, ball_damping,
                 axial_offset, radial_offset_x, radial_offset_y (the offsets default to 0),
                 option ball_radius; one table per plane as [[balancer]]; balls = 0 or no
                 [balancer] at all: the rotor alone
    [operation]  speed
    [environment]  gravity, gravity_direction ("-spin" or "transverse"), optional

Keys name plane 1 and bearing 1; ``balancer[2].tilt`` and ``support.bearing[1].stiffness``
name the others (overrides, sweeps, continuation, :func:`flatten`).

Values are numbers in SI units or strings with units parsed by pint (``"3000 rpm"``).
Physical constants never get defaults: a forgotten key is an error, not a silent guess.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache
from importlib.resources import files
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import CaseError
from ._layout import Layout, plane_symbol
from ._registry import Parameter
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
    parameter,
    split_key,
)
from ._tables import (
    apply_overrides,
    parse_override_value,
    plane_label,
    read_toml,
    sections_from_dict,
    toml_lines,
)

__all__ = [
    "Case",
    "ResolvedParameter",
    "apply_overrides",
    "flatten",
    "load_case",
    "parse_override_value",
    "reference_case",
]


@dataclass(frozen=True)
class ResolvedParameter:
    """A parameter key resolved in one case: its registry entry, its symbol in the case's
    model (``theta_2`` for ``balancer[2].tilt``) and that symbol's index in
    :meth:`Case.parameter_vector` (None: not a model parameter of this layout)."""

    key: str
    entry: Parameter
    symbol: str | None
    index: int | None


@dataclass(frozen=True)
class Case:
    """A complete, validated case: rotor, support, balancer planes, operating point and
    environment.

    Parameters
    ----------
    rotor : Rotor
    support : Support
    planes : tuple of Balancer
        One per balancer plane; a single :class:`Balancer` is taken as one plane, and one
        plane of ``balls = 0`` as none (the rotor alone).
    operation : Operation
    environment : Environment, optional
        Gravity; None: none.
    drive : Drive, optional
        What drives the spin; None: the speed is prescribed.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> case.n_balls, round(case.total_mass, 6), case.layout.key
    (2, 1.02, 'n2-rotating')
    >>> sorted(case.with_overrides({"balancer.tilt": "5 deg"}).parameter_values())[:3]
    ['J_T', 'J_p', 'R']
    """

    rotor: Rotor
    support: Support
    planes: tuple[Balancer, ...]
    operation: Operation
    environment: Environment | None = None
    drive: Drive | None = None

    def __post_init__(self) -> None:
        planes = (self.planes,) if isinstance(self.planes, Balancer) else self.planes
        if not isinstance(planes, tuple | list):
            raise CaseError("balancer", None, planes, "must be a Balancer or a tuple of them")
        planes = tuple(planes)
        if len(planes) == 1 and isinstance(planes[0], Balancer) and planes[0].balls == 0:
            planes = ()
        object.__setattr__(self, "planes", planes)
        expected = {"rotor": Rotor, "support": Support, "operation": Operation}
        for name, cls in expected.items():
            if not isinstance(getattr(self, name), cls):
                raise CaseError(name, None, getattr(self, name), f"must be a {cls.__name__}")
        for j, plane in enumerate(planes, start=1):
            label = plane_label(j, len(planes))
            if not isinstance(plane, Balancer):
                raise CaseError(label, None, plane, "must be a Balancer")
            if plane.balls == 0:
                raise CaseError(label, "balls", 0, "must be >= 1 when there are several planes")
        if self.environment is not None and not isinstance(self.environment, Environment):
            raise CaseError("environment", None, self.environment, "must be an Environment")
        if self.drive is not None and not isinstance(self.drive, Drive):
            raise CaseError("drive", None, self.drive, "must be a Drive")

    # --- construction -----------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> Case:
        """Build a case from nested mappings, as read from a TOML file.

        Parameters
        ----------
        data : Mapping
            ``{"rotor": {...}, "support": {...}, "balancer": {...} or [{...}, ...],
            "operation": {...}, "environment": {...}}`` with values as SI numbers or
            strings with units; ``support`` may hold ``"bearing": [{...}, ...]``.
        source : str, optional
            Where the data came from; stored in :attr:`CaseError.source` of any error.

        Raises
        ------
        CaseError
            For an unknown or missing section or key, or an invalid value.
        """
        try:
            return cls(**sections_from_dict(data))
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
        return cls.from_dict(read_toml(path), source=str(path))

    def with_overrides(self, overrides: Mapping[str, str | float | int]) -> Case:
        """Return a validated copy with some parameters replaced.

        Parameters
        ----------
        overrides : Mapping
            ``"section.key"`` (``"balancer[2].tilt"``, ``"support.bearing[1].stiffness"``)
            -> new value. Numbers are SI. A string is first read as a TOML value (so
            ``"3"`` is the integer 3 and ``'"rotating"'`` a string); if it is not valid TOML
            it is taken as a plain string, usually a number with units (``"5 deg"``).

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

    def check_ranges(self, ranges: Mapping[str, Sequence[float]], label: str) -> None:
        """Check that every corner of a box of parameter ranges gives a valid case.

        ``ranges`` maps ``"section.key"`` to the values that bound its range (its two
        ends, or one value); each combination of them, one per key, is substituted into
        the case with :meth:`with_overrides`.  The constraints between parameters
        (``inertia_polar <= 2 inertia_transverse``, balls that fit their track) are
        monotone in each parameter, so where every corner is valid so is every point of
        the box — a sweep, a continuation or a curve over it meets no invalid case.

        Parameters
        ----------
        ranges : Mapping
            Key -> SI values (the ends of its range).
        label : str
            How the ranges were given, as the user wrote them (``"--from 1e-3 --to 1e-2"``,
            ``"continuation start = 0.001, stop = 0.01"``): the message starts with it.

        Raises
        ------
        CaseError
            ``<label>: at key = value, ... (SI) the case is invalid: <the case's message>``
            for the first invalid corner, the ends in the order given.

        Examples
        --------
        >>> from ballbalancer import reference_case
        >>> try:
        ...     reference_case().check_ranges({"rotor.inertia_polar": (1e-3, 1e-2)}, "J_p")
        ... except CaseError as exc:
        ...     print(str(exc).partition(": must")[0])
        J_p: at rotor.inertia_polar = 0.01 (SI) the case is invalid: [rotor] inertia_polar = 0.01
        """
        keys = list(ranges)
        for corner in itertools.product(*(tuple(ranges[k]) for k in keys)):
            overrides = dict(zip(keys, corner, strict=True))
            try:
                self.with_overrides(overrides)
            except CaseError as exc:
                shown = ", ".join(f"{k} = {v!r}" for k, v in overrides.items())
                raise CaseError(
                    None, None, message=f"{label}: at {shown} (SI) the case is invalid: {exc}"
                ) from None

    def at_speed(self, speed: float) -> Case:
        """A validated copy at another operating speed ``speed`` (rad/s): equal to
        ``with_overrides({"operation.speed": speed})``, without re-reading the other
        sections (no other section's checks involve the speed).

        >>> from ballbalancer import reference_case
        >>> reference_case().at_speed(120.0).operation.speed
        120.0
        """
        return dataclasses.replace(self, operation=Operation(speed=speed))

    # --- export -----------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The case as nested dicts of SI values (accepted by :meth:`from_dict`); keys left
        out are not written, and ``balancer`` is a list of tables for several planes."""
        data: dict[str, Any] = {
            "rotor": self.rotor.table(),
            "support": self.support.table(),
        }
        if self.bearings:
            data["support"]["bearing"] = [b.table() for b in self.bearings]
        if len(self.planes) == 1:
            data["balancer"] = self.planes[0].table()
        else:
            data["balancer"] = [p.table() for p in self.planes] if self.planes else {"balls": 0}
        data["operation"] = self.operation.table()
        if self.environment is not None:
            data["environment"] = self.environment.table()
        if self.drive is not None:
            data["drive"] = self.drive.table()
        return data

    def to_toml(self) -> str:
        """The case as TOML text with SI values (symbol and unit of each key in a comment)."""
        lines = ["# ballbalancer case; all numbers in SI units"]
        for name, table in self.to_dict().items():
            if isinstance(table, list):
                for entry in table:
                    lines += ["", f"[[{name}]]", *toml_lines(name, entry)]
                continue
            lines += ["", f"[{name}]", *toml_lines(name, table)]
            for entry in table.get("bearing", []) if name == "support" else []:
                lines += ["", "[[support.bearing]]", *toml_lines("support.bearing", entry)]
        return "\n".join(lines) + "\n"

    # --- the model ------------------------------------------------------------------------

    @cached_property
    def layout(self) -> Layout:
        """What selects this case's equations (planes, supports, options)."""
        return Layout(
            tuple(plane.balls for plane in self.planes),
            None if self.bearings else self.support.torsional_damping_frame,
            bearings=len(self.bearings),
            anisotropic=self.support.anisotropic,
            gravity=self.environment.direction if self.environment else "none",
            couple=self.rotor.couple,
            rolling=tuple(plane.ball_radius is not None for plane in self.planes),
        )

    def parameter_values(self) -> dict[str, float]:
        """The SI value of every model parameter, by symbol, in the order of
        ``layout.parameter_names()``: first :data:`PARAMETER_NAMES` (``m, eps, psi, m_b, R,
        k, c, k_T, c_T, c_b, J_T, J_p, theta, omega, e_z, e_x, e_y``; plane 1), then the
        options' (see :class:`Layout`).  Slots this layout does not use are 0 (the
        centroid supports of a case with bearings, the balls of the rotor alone), and so is
        the spin angle ``phi``, which the integrator sets.  The ball counts are
        :attr:`layout`'s."""
        values = self._symbol_values()
        return {name: float(values.get(name) or 0.0) for name in self.layout.parameter_names()}

    def _symbol_values(self) -> dict[str, float | None]:
        values: dict[str, float | None] = {}
        for section in ("rotor", "support", "operation"):
            for entry in SECTIONS[section].parameters():
                if entry.symbol:
                    values[entry.symbol] = getattr(getattr(self, section), entry.name)
        for j, plane in enumerate(self.planes):
            for entry in Balancer.parameters():
                if entry.symbol:
                    values[plane_symbol(entry.symbol, j)] = getattr(plane, entry.name)
        for b, bearing in enumerate(self.bearings, start=1):
            for entry in Bearing.parameters():
                values[f"{entry.symbol}{b}"] = getattr(bearing, entry.name)
            values[f"k_brg{b}"] = bearing.mean_stiffness
            for axis in "xy":
                given = getattr(bearing, f"stiffness_{axis}")
                values[f"k{axis}_brg{b}"] = bearing.stiffness if given is None else given
        if self.environment is not None:
            values["g"] = self.environment.gravity
        return values

    def parameter_vector(self) -> np.ndarray:
        """The parameters as a float64 array in ``layout.parameter_names()`` order (the
        kernels' input)."""
        return np.array(list(self.parameter_values().values()), dtype=np.float64)

    def continued_value(self, key: str) -> float:
        """The value of the continuable parameter ``key`` in this case (its entry of
        :meth:`parameter_vector`); raises ValueError as :meth:`resolve` does."""
        index = self.resolve(key, need="continuable").index
        assert index is not None  # continuable: the case's model has its symbol
        return float(self.parameter_vector()[index])

    def resolve(self, key: str, *, need: str | None = None) -> ResolvedParameter:
        """The entry, symbol and vector index of ``key`` in this case.

        ``balancer.tilt`` is plane 1's (``theta``), ``balancer[2].tilt`` plane 2's
        (``theta_2``); ``support.bearing[1].stiffness`` is ``k_brg1``.  With ``need`` the
        entry must allow it (:meth:`Registry.lookup`), and ``need="continuable"`` also needs
        a symbol this case's model has.

        Raises
        ------
        ValueError
            For an unknown key, a plane or bearing the case does not have (any balancer
            key but ``balls`` of the rotor alone), or a key that does not allow ``need``.
        """
        base, index = split_key(key)
        entry = PARAMETERS.lookup(base, need=need, shown=key)
        symbol = entry.symbol
        if entry.section in ("balancer", "support.bearing") and entry.kind != "count":
            count = len(self.planes) if entry.section == "balancer" else len(self.bearings)
            number = 1 if index is None else index
            what = "plane" if entry.section == "balancer" else "bearing"
            if count == 0 and entry.section == "balancer":
                raise ValueError(
                    f"parameter {key!r}: the case has no balls (balancer.balls = 0: the rotor "
                    "alone), so no balancer plane to vary; give balls first"
                )
            if not 1 <= number <= count:
                raise ValueError(
                    f"parameter {key!r}: the case has {count} {what}(s); {what}s are counted from 1"
                )
            if symbol is not None:
                symbol = (
                    plane_symbol(symbol, number - 1)
                    if entry.section == "balancer"
                    else f"{symbol}{number}"
                )
        names = self.layout.parameter_names()
        given = self._value_of(entry, index) is not None  # e.g. no centroid k with bearings
        position = names.index(symbol) if symbol in names and given else None
        if need == "continuable" and position is None:
            raise ValueError(
                f"parameter {key!r}: not a parameter of this case's model (layout "
                f"{self.layout.key})"
            )
        return ResolvedParameter(key, entry, symbol, position)

    def _value_of(self, entry: Parameter, number: int | None) -> Any:
        """This case's value of ``entry`` (plane or bearing ``number``, from 1); None where
        the key is left out or the section absent."""
        if entry.section == "balancer":
            owner: Any = self.planes[(number or 1) - 1] if self.planes else None
        elif entry.section == "support.bearing":
            owner = self.bearings[(number or 1) - 1] if self.bearings else None
        else:
            owner = getattr(self, entry.section)
        return None if owner is None else getattr(owner, entry.name)

    # --- derived quantities -----------------------------------------------------------

    @property
    def balancer(self) -> Balancer | None:
        """Plane 1 (the paper's balancer); None for the rotor alone."""
        return self.planes[0] if self.planes else None

    @property
    def motor(self) -> Drive | None:
        """The motor that drives the spin, if any (None: the speed is prescribed)."""
        return self.drive if self.drive is not None and self.drive.motor else None

    @property
    def bearings(self) -> tuple[Bearing, ...]:
        """The bearings (``()``: the paper's centroid supports)."""
        return self.support.bearings

    @property
    def n_balls(self) -> int:
        """Number of balls ``n``, all planes."""
        return sum(plane.balls for plane in self.planes)

    @property
    def total_mass(self) -> float:
        """Total mass ``M = m + Σ_j n_j m_bj`` in kg."""
        total = self.rotor.mass
        for plane in self.planes:
            total = total + plane.balls * plane.ball_mass
        return total

    def _repr_html_(self) -> str:
        """The case's parameters with their units (Jupyter)."""
        from .._html import html_table

        rows = [
            (key, f"{value:.6g}" if isinstance(value, float) else value, parameter(key).unit)
            for key, value in flatten(self).items()
        ]
        title = f"Case: layout {self.layout.key}, {self.n_balls} balls"
        notes = [f"critical speed sqrt(k/M) = {self.critical_speed:.6g} rad/s"]
        return html_table(title, ("parameter", "value", "unit"), rows, notes)

    @property
    def critical_speed(self) -> float:
        """Translational critical speed ``sqrt(k / M)`` of the rotor with its balls, in
        rad/s; with bearings ``k`` is the sum of their (mean) stiffnesses."""
        return math.sqrt(self.support.radial_stiffness / self.total_mass)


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
    """``{"section.key": SI value}`` of every given parameter: the attributes of every
    result.  Planes among several are ``balancer[j].key``, bearings
    ``support.bearing[b].key`` (counted from 1)."""
    out: dict[str, Any] = {}
    for section, table in case.to_dict().items():
        tables = table if isinstance(table, list) else [table]
        for j, entries in enumerate(tables, start=1):
            label = (
                section if len(tables) == 1 and not isinstance(table, list) else f"{section}[{j}]"
            )
            for key, value in entries.items():
                if key == "bearing" and section == "support":
                    for b, bearing in enumerate(value, start=1):
                        out.update({f"support.bearing[{b}].{k}": v for k, v in bearing.items()})
                elif isinstance(value, tuple):  # a curve: JSON text (attributes are scalars)
                    out[f"{label}.{key}"] = json.dumps([list(point) for point in value])
                else:
                    out[f"{label}.{key}"] = value
    return out

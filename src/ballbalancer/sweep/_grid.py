"""Grid axes of a parameter sweep: which ``section.key`` is varied, over which SI values.

A grid is written on the command line as ``KEY=SPEC``:

* ``KEY=START:STOP:COUNT`` — ``COUNT`` evenly spaced values from ``START`` to ``STOP``, both
  included (``numpy.linspace``), e.g. ``operation.speed=500 rpm:3000 rpm:100``;
* ``KEY=V1,V2,...`` — the listed values, strictly increasing, e.g. ``balancer.balls=2,3,4``
  (one value is allowed: ``balancer.tilt=2 deg``).

Each bound or value is a number in SI units or a string with units, converted with
:func:`ballbalancer.to_si` for the dimension of ``KEY`` (so a bare ``5`` for an angle is
5 rad, not 5 degrees). Every physical field of a case section can be swept, and the integer
``balancer.balls``; the string ``support.torsional_damping_frame`` cannot.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..case import PARAMETERS, Case, CaseError, Parameter, parameter

__all__ = ["SWEEPABLE_KEYS", "GridAxis", "check_axes", "parse_grid"]

_FORMS = (
    "expected KEY=START:STOP:COUNT or KEY=V1,V2,... "
    "(e.g. 'operation.speed=500 rpm:3000 rpm:100' or 'balancer.balls=2,3,4')"
)
#: The most points of a grid (all axes together): its store then holds ~1 GB of results,
#: and at 1–5 ms a point the sweep takes hours on a few cores; a larger map is a cluster's
#: work in several stores.
MAX_GRID_POINTS = 10_000_000
#: Values of an axis that are checked as whole cases (the others against the registry).
_CASES_PER_AXIS = 256
_COUNT_ALLOWED = (
    f"COUNT must be a whole number from 1 to {MAX_GRID_POINTS} (the number of values, both "
    "bounds included)"
)
_WHOLE = re.compile(r"[+-]?\d+")


#: The keys that can be swept (the registry's sweepable entries), in file order.
SWEEPABLE_KEYS: tuple[str, ...] = PARAMETERS.keys_where("sweepable")


def _entry(key: str) -> Parameter:
    """The registry entry of a sweepable ``key``; ValueError naming the allowed keys."""
    return parameter(key, need="sweepable")


@dataclass(frozen=True, eq=False)
class GridAxis:
    """One axis of a sweep grid.

    Parameters
    ----------
    key : str
        The swept parameter, ``"section.key"`` (see :data:`SWEEPABLE_KEYS`).
    values : array_like
        The values in SI units: finite, at least one, strictly increasing. Stored as a
        read-only float64 array, or int64 for an integer key (whose values must be whole).
    spec : str, optional
        How the axis was written (``"balancer.tilt=0 deg:5 deg:50"``); recorded in the
        store for the reader. Not part of equality: two axes are equal when their keys and
        values are.

    Raises
    ------
    ValueError
        For an unknown or non-numeric key, or invalid values.

    Examples
    --------
    >>> axis = GridAxis("operation.speed", [100.0, 200.0, 300.0])
    >>> axis.dim, len(axis)
    ('operation_speed', 3)
    """

    key: str
    values: np.ndarray
    spec: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        entry = _entry(str(self.key))
        values = np.array(self.values, dtype=np.float64, ndmin=1)
        where = f"grid axis {self.key}"
        if values.ndim != 1 or values.size == 0:
            raise ValueError(f"{where}: needs a 1-D sequence of at least one value")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{where}: values must be finite, got {values.tolist()}")
        steps = np.diff(values)
        if np.any(steps <= 0):
            k = int(np.argmax(steps <= 0))
            raise ValueError(
                f"{where}: values must be strictly increasing, but value {k + 1} "
                f"({values[k]!r}) is followed by {values[k + 1]!r}"
            )
        if entry.kind == "count":
            if not np.all(values == np.round(values)):
                raise ValueError(f"{where}: values must be whole numbers, got {values.tolist()}")
            values = values.astype(np.int64)
        values.setflags(write=False)
        object.__setattr__(self, "values", values)

    @property
    def dim(self) -> str:
        """Dimension name in the dataset: the key with ``.`` replaced by ``_`` and a plane or
        bearing number kept without brackets (``balancer[2].tilt`` → ``balancer2_tilt``)."""
        return self.key.replace(".", "_").replace("[", "").replace("]", "")

    @property
    def units(self) -> str:
        """SI unit of the values as shown to users (``"1"`` for an integer key)."""
        return _entry(self.key).unit or "1"

    @property
    def description(self) -> str:
        """The spec as given, or an SI list of the values."""
        if self.spec is not None:
            return self.spec
        return f"{self.key}=" + ",".join(repr(v) for v in self.values.tolist())

    def __len__(self) -> int:
        return int(self.values.size)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridAxis):
            return NotImplemented
        return (
            self.key == other.key
            and self.values.dtype == other.values.dtype
            and np.array_equal(self.values, other.values)
        )

    def __hash__(self) -> int:
        return hash((self.key, self.values.dtype.str, self.values.tobytes()))


def parse_grid(spec: str, case: Case) -> GridAxis:
    """Parse ``KEY=START:STOP:COUNT`` or ``KEY=V1,V2,...`` into a :class:`GridAxis`.

    Parameters
    ----------
    spec : str
        The grid, e.g. ``"operation.speed=50:500:200"`` (SI), ``"balancer.tilt=0 deg:5 deg:50"``
        (units per bound), ``"balancer.balls=2,3,4"`` (a list).
    case : Case
        The base case; every value of the axis must give a valid case when substituted into
        it (e.g. ``operation.speed`` > 0), so that no point of the sweep fails later.

    Returns
    -------
    GridAxis

    Raises
    ------
    ValueError
        Naming the spec, the offending value and what is allowed.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> axis = parse_grid("balancer.tilt=0 deg:4 deg:3", reference_case())
    >>> axis.key, [round(v, 6) for v in axis.values.tolist()]
    ('balancer.tilt', [0.0, 0.034907, 0.069813])
    >>> parse_grid("balancer.balls=2,3,4", reference_case()).values.tolist()
    [2, 3, 4]
    """
    key, sep, body = spec.partition("=")
    key, body = key.strip(), body.strip()
    if not sep or not key or not body:
        raise ValueError(f"grid {spec!r}: {_FORMS}")
    try:
        entry = _entry(key)
    except ValueError as exc:
        raise ValueError(f"grid {spec!r}: {exc}") from None
    if ":" in body:
        values = _parse_range(spec, entry, body)
    else:
        listed = [_parse_value(spec, entry, item) for item in body.split(",")]
        for k in range(len(listed) - 1):
            if listed[k + 1] <= listed[k]:
                raise ValueError(
                    f"grid {spec!r}: listed values must be strictly increasing, but "
                    f"{listed[k + 1]!r} follows {listed[k]!r} (SI)"
                )
        values = np.array(listed)
    try:
        axis = GridAxis(key, np.asarray(values), spec=spec.strip())
    except ValueError as exc:
        raise ValueError(f"grid {spec!r}: {exc}") from None
    check_axes(case, [axis])
    return axis


def _parse_range(spec: str, entry: Parameter, body: str) -> np.ndarray:
    key = entry.key
    parts = body.split(":")
    if len(parts) != 3:
        raise ValueError(f"grid {spec!r}: START:STOP:COUNT needs 3 parts, got {len(parts)}")
    start, stop = (_parse_value(spec, entry, part) for part in parts[:2])
    count_text = parts[2].strip()
    if not _WHOLE.fullmatch(count_text) or not 1 <= int(count_text) <= MAX_GRID_POINTS:
        raise ValueError(f"grid {spec!r}: COUNT {count_text!r}: {_COUNT_ALLOWED}")
    count = int(count_text)
    if stop < start:
        raise ValueError(
            f"grid {spec!r}: START {parts[0].strip()!r} is above STOP {parts[1].strip()!r} "
            f"({start!r} > {stop!r} in SI); axes must increase, write the smaller bound first"
        )
    if count == 1 and start != stop:
        # linspace would silently drop STOP; a single value is written KEY=VALUE.
        raise ValueError(
            f"grid {spec!r}: COUNT 1 with START != STOP is ambiguous; "
            f"for a single value write {key}=VALUE"
        )
    if count > 1 and start == stop:
        raise ValueError(f"grid {spec!r}: START == STOP repeats one value {count} times")
    values = np.linspace(start, stop, count)
    if entry.kind == "count":
        rounded = np.round(values)
        if not np.allclose(values, rounded, rtol=0.0, atol=1e-9):
            raise ValueError(
                f"grid {spec!r}: {key} must be a whole number, but {count} values from "
                f"{start!r} to {stop!r} include {float(values[np.argmax(values != rounded)])!r}"
            )
        values = rounded
    return values


def _parse_value(spec: str, entry: Parameter, text: str) -> float:
    text = text.strip()
    if entry.kind == "count":
        if not _WHOLE.fullmatch(text):
            raise ValueError(f"grid {spec!r}: value {text!r}: {entry.key} must be a whole number")
        return float(int(text))
    try:
        return entry.to_si(text)
    except CaseError as exc:
        raise ValueError(f"grid {spec!r}: {exc}") from None


def check_axes(case: Case, axes: Sequence[GridAxis]) -> None:
    """Check that the grid gives valid cases, before any point is computed.

    Each key must name a parameter the case has (:meth:`Case.resolve`: no balancer key
    but ``balls`` for the rotor alone, no plane or bearing beyond the case's).  Every value
    of every axis is checked against its registry entry (bounds and magnitudes); up to
    ``_CASES_PER_AXIS`` of them (all of a short axis; else both ends and evenly spaced
    ones), the two ends first, are also substituted into ``case`` as whole cases, and then
    every corner of the grid (lowest or highest value of each axis) at once
    (:meth:`Case.check_ranges`): the constraints between parameters (``inertia_polar <= 2
    inertia_transverse``, balls that fit their track) are monotone in each, so if the
    corners are valid every point is.  (Building a case for each of 10⁶ values took minutes
    before the sweep said anything.)

    Raises
    ------
    ValueError
        Naming the axis (its spec) and the value, with the case's own message.
    """
    total = math.prod(len(axis) for axis in axes)
    if total > MAX_GRID_POINTS:
        raise ValueError(
            f"the grid has {total} points ({' × '.join(str(len(a)) for a in axes)}); at most "
            f"{MAX_GRID_POINTS} fit one sweep store: use fewer values or several sweeps"
        )
    for axis in axes:
        entry = _entry(axis.key)
        try:
            case.resolve(axis.key)
        except ValueError as exc:
            raise ValueError(f"grid {axis.description!r}: {exc}") from None
        values = axis.values.tolist()
        for value in values if entry.kind == "quantity" else ():  # (counts: few, as cases)
            try:
                entry.check_bounds(value, value)
            except CaseError as exc:
                raise ValueError(
                    f"grid {axis.description!r}: at {axis.key} = {value!r} (SI) the case is "
                    f"invalid: {exc}"
                ) from None
        count = len(values) if entry.kind != "quantity" else min(len(values), _CASES_PER_AXIS)
        picked = np.unique(np.linspace(0, len(values) - 1, count).round().astype(int))
        ends_first = [int(picked[0]), int(picked[-1]), *picked[1:-1].tolist()]
        for index in dict.fromkeys(ends_first):
            case.check_ranges({axis.key: (values[index],)}, f"grid {axis.description!r}")
    if len(axes) > 1:
        where = " and ".join(axis.description for axis in axes)
        ends = {axis.key: (axis.values[0].item(), axis.values[-1].item()) for axis in axes}
        case.check_ranges(ends, f"grid {where!r}")

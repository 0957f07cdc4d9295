"""Response versus speed, two-parameter maps and bifurcation curves.

* :func:`response_curve` — the curve a balancer designer looks at first: the steady whirl
  and tilt of the least-vibrating stable state over a speed range, beside the rotor alone
  (closed form) and the suppression ratio.
* :func:`stability_map` — every equilibrium and its stability on a grid over any two case
  parameters, reduced to :data:`MAP_FIELDS` (where a stable, balanced state exists; the
  residual vibration there).
* :func:`bifurcation_curves` — fold and Hopf points in two parameters, by one-parameter
  continuation (:func:`continuation`) in the first parameter at each value of the second.
  (Not a two-parameter continuation of the fold/Hopf conditions: the curves are as fine as
  the second parameter's grid; each point is located to the continuation's tolerance.)
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING

import numpy as np

from ..case import Case, flatten
from ._branches import ContinuationOptions
from ._continuation import continuation
from ._equilibria import find_equilibria
from ._friction import friction_zone, has_friction
from ._maps import MAP_FIELDS, summary_vector

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["bifurcation_curves", "response_curve", "stability_map"]


def _dim(key: str) -> str:
    return key.replace(".", "_")


def _grid_values(
    case: Case, keys: Sequence[str], grids: Sequence[np.ndarray], workers: int | None
) -> np.ndarray:
    mesh = np.meshgrid(*grids, indexing="ij")
    points = [
        dict(zip(keys, (float(m.flat[i]) for m in mesh), strict=True)) for i in range(mesh[0].size)
    ]

    def evaluate(overrides: dict[str, float]) -> np.ndarray:
        return summary_vector(case.with_overrides(overrides))

    evaluate(points[0])  # compile or load the kernels before the threads start
    with ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1) as pool:
        values = list(pool.map(evaluate, points))
    return np.array(values).reshape(*mesh[0].shape, len(MAP_FIELDS))


def _dataset(
    case: Case, keys: Sequence[str], grids: Sequence[np.ndarray], values: np.ndarray
) -> xr.Dataset:
    import xarray as xr

    dims = [_dim(k) for k in keys]
    data = {
        f.name: (dims, values[..., i], {"units": f.units, "description": f.description})
        for i, f in enumerate(MAP_FIELDS)
    }
    attrs = flatten(case)
    attrs["torsional_damping_frame"] = case.layout.torsional_damping_frame
    return xr.Dataset(data, coords=dict(zip(dims, grids, strict=True)), attrs=attrs)


def response_curve(
    case: Case, speeds: Sequence[float] | np.ndarray, *, workers: int | None = None
) -> xr.Dataset:
    """Steady response over ``speeds`` (rad/s): an ``xarray.Dataset`` over ``operation_speed``
    with the :data:`MAP_FIELDS` — ``best_whirl`` / ``best_tilt`` (least-vibrating stable
    state), ``whirl_without_balancer`` (the rotor alone), ``suppression`` — and more.  With
    rolling friction also ``friction_best_whirl`` and ``friction_worst_whirl``: the band of
    residual whirl over the friction zone of that stable state (:func:`friction_zone`,
    about 0.5 s a speed).

    ``speeds``: at least one, each finite and > 0 (ValueError naming the first that is
    not).  A time-periodic case (anisotropic bearings, transverse gravity) has no
    equilibria: every value is NaN, and ``attrs["status"]`` is ``"time_periodic"`` with
    :func:`find_equilibria`'s ``attrs["message"]`` (its steady states are
    :func:`~ballbalancer.transient.steady_states`'); other curves have no ``status``.

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> curve = response_curve(case, [2 * case.critical_speed, 3 * case.critical_speed])
    >>> bool((curve.suppression < 0.05).all())
    True
    """
    grid = np.asarray(speeds, dtype=float)
    if grid.ndim != 1 or grid.size == 0:
        raise ValueError(
            f"response_curve speeds = {speeds!r}: give a sequence of at least one speed (rad/s)"
        )
    bad = ~(np.isfinite(grid) & (grid > 0))
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"response_curve speeds[{k}] = {float(grid[k])!r}: every speed must be finite and "
            "> 0 rad/s"
        )
    values = _grid_values(case, ["operation.speed"], [grid], workers)
    curve = _dataset(case, ["operation.speed"], [grid], values)
    if case.layout.periodic:  # no equilibria to find: equilibria's status and message
        found = find_equilibria(case)
        curve.attrs.update(status=found.status.name, message=found.message)
    if has_friction(case):
        band = np.array([_friction_band(case.at_speed(w)) for w in grid])
        for k, name in enumerate(("friction_best_whirl", "friction_worst_whirl")):
            what = "least" if k == 0 else "largest"
            description = f"{what} whirl over the friction zone of the stable state"
            curve[name] = (
                "operation_speed",
                band[:, k],
                {"units": "m", "description": description},
            )
    return curve


def _friction_band(case: Case) -> tuple[float, float]:
    """(best, worst) whirl over the friction zone at one speed; NaN without a stable state."""
    try:
        zone = friction_zone(case)
    except ValueError:
        return math.nan, math.nan
    return zone.best_whirl, zone.worst_whirl


def stability_map(
    case: Case,
    x: tuple[str, Sequence[float]],
    y: tuple[str, Sequence[float]],
    *,
    workers: int | None = None,
) -> xr.Dataset:
    """Every equilibrium and its stability on the grid ``y × x`` (``("section.key",
    values)`` each, SI), as an ``xarray.Dataset`` of :data:`MAP_FIELDS` with dims named
    after the keys (``balancer_tilt``, ``operation_speed``, …), computed on all cores."""
    keys = [y[0], x[0]]
    grids = [np.asarray(y[1], dtype=float), np.asarray(x[1], dtype=float)]
    return _dataset(case, keys, grids, _grid_values(case, keys, grids, workers))


def bifurcation_curves(
    case: Case,
    parameter: str,
    start: float,
    stop: float,
    second: tuple[str, Sequence[float]],
    *,
    options: ContinuationOptions | None = None,
) -> xr.Dataset:
    """Fold, Hopf and branch points in (``second``, ``parameter``): an ``xarray.Dataset``
    with one row per point found (``type``, ``second`` value, ``parameter`` value,
    ``branch``), from :func:`continuation` over [start, stop] at each ``second`` value."""
    import xarray as xr

    rows: list[tuple[str, float, float, int]] = []
    for value in np.asarray(second[1], dtype=float):
        found = continuation(
            case.with_overrides({second[0]: float(value)}), parameter, start, stop, options=options
        )
        rows += [(b.type, float(value), b.parameter, b.branch) for b in found.bifurcations]
    return xr.Dataset(
        {
            "type": ("point", np.array([r[0] for r in rows], dtype=str)),
            _dim(second[0]): ("point", np.array([r[1] for r in rows])),
            _dim(parameter): ("point", np.array([r[2] for r in rows])),
            "branch": ("point", np.array([r[3] for r in rows], dtype=int)),
        },
        attrs={
            "parameter": parameter,
            "second": second[0],
            "method": "one-parameter continuation at each value of the second parameter",
        },
    )

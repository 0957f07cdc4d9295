"""``ballbalancer continue --second``: the two-parameter curves of the fold and Hopf points
of a one-parameter run, and their figure."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..case import PARAMETERS, CaseError, parameter
from ._common import SPEED_UNITS, fail
from ._values import parse_bounds

if TYPE_CHECKING:
    from ..analysis import BifurcationCurve, BranchSet
    from ..case import Case

__all__ = ["draw_curves", "parse_span", "two_parameter_curves"]


def parse_span(text: str, option: str) -> tuple[str, float, float]:
    """``KEY=LOW:HIGH`` (values with units or SI) → (key, low, high); exit 2 if malformed,
    or KEY is not a continuous parameter (the message lists those that are)."""
    key, _, span = text.partition("=")
    key = key.strip()
    if ":" not in span:
        fail(f"{option} {text!r}: write KEY=LOW:HIGH, e.g. balancer.ball_damping=0.005:0.03")
    try:
        entry = parameter(key)
    except ValueError:
        entry = None  # unknown: the registry's message below lists the continuous keys
    if entry is not None and not entry.continuable:
        listed = ", ".join(PARAMETERS.keys_where("continuable"))
        fail(f"{option} {text!r}: {key} cannot be continued; continuous parameters: {listed}")
    try:
        parameter(key, need="continuable")
        low, high = parse_bounds(key, span, option)
    except (CaseError, ValueError) as exc:
        fail(f"{option} {text!r}: {exc}")
    if not low < high:
        fail(f"{option} {text!r}: LOW must be below HIGH")
    return key, low, high


def two_parameter_curves(
    found: BranchSet, first: str, span: tuple[str, float, float]
) -> list[BifurcationCurve]:
    """Each fold and Hopf point of ``found`` continued in (``first``, key) down to LOW and
    up to HIGH (two curves a point; a point outside [LOW, HIGH] is continued into it)."""
    from ..analysis import bifurcation_curve

    key, low, high = span
    curves = []
    for point in found.bifurcations:
        if point.type not in ("fold", "hopf"):
            continue
        for to in (low, high):
            try:
                curves.append(bifurcation_curve(found.case, (first, key), point, to=to))
            except (CaseError, ValueError) as exc:
                fail(f"--second {key}: {exc}")
    return curves


def draw_curves(
    case: Case,
    curves: list[BifurcationCurve],
    first: tuple[str, float, float],
    span: tuple[str, float, float] | None,
    chart: int,
    path: Path,
    speed_unit: str | None,
) -> None:
    """The curves' figure at ``path``, over a ``chart`` × ``chart`` stability chart of the
    ranges of the two parameters (``first`` and ``span``: key, low, high) when ``chart`` > 0;
    a speed on the first axis shown in ``speed_unit``."""
    from ..analysis import stability_map
    from ..plot import plot_bifurcation_curves

    assert span is not None
    key, low, high = span
    data = None
    if chart:
        data = stability_map(
            case,
            (first[0], np.linspace(first[1], first[2], chart).tolist()),
            (key, np.linspace(low, high, chart).tolist()),
        )
    scale = SPEED_UNITS[speed_unit] if speed_unit else 1.0
    try:
        plot_bifurcation_curves(curves, data, scale=scale, unit=speed_unit).savefig(path)
    except OSError as exc:
        fail(f"--plot {path}: writing failed ({exc.strerror or exc})")

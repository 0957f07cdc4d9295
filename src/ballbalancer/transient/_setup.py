"""What a transient starts from and is measured by: initial states, the natural scale of
each state component, output times, the integrator's controls."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np

from .._names import COORDINATE_DIMENSIONS, ROTOR_COORDINATE_NAMES
from ..analysis import scales_of
from ..case import Case
from ..compiled import SettleControl, StepControl
from ._trajectory import IntegratorOptions

__all__ = [
    "INITIAL_NAMES",
    "blow_up_bounds",
    "default_ball_angles",
    "initial_state",
    "initial_vector",
    "integrator_controls",
    "phase_slot",
    "sample_times",
    "state_scales",
]
#: Names of the initial values :func:`initial_state` takes: the coordinates (``beta``: one
#: angle per ball) and their rates (suffix ``_d``).
INITIAL_NAMES: tuple[str, ...] = (
    *COORDINATE_DIMENSIONS,
    *(f"{c}_d" for c in COORDINATE_DIMENSIONS),
)


def default_ball_angles(
    n_balls: int | tuple[int, ...], contact_angles: Sequence[float | None] | None = None
) -> np.ndarray:
    """β_i = 30° + (i − 1)·Δ on each plane, Δ = 45° for up to 8 balls (for two balls 30°
    and 75°, the benchmark's start) and 360°/n for more, so that no two balls ever start at
    the same place (45° steps would put ball 9 on ball 1); ``n_balls``: the balls of one
    plane, or the balls per plane.  Balls that touch at an angle δ of each other
    (``contact_angles``, one per plane, None for point masses) are spread evenly, Δ =
    360°/n, when 45° steps would not leave them apart (Δ ≤ δ)."""
    planes = (n_balls,) if isinstance(n_balls, int) else n_balls
    touching = list(contact_angles) if contact_angles is not None else [None] * len(planes)
    steps = []
    for n, delta in zip(planes, touching, strict=True):
        spread = n > 8 or (delta is not None and n > 1 and math.radians(45.0) <= delta)
        steps.append(360.0 / n if spread else 45.0)
    angles = [np.radians(30.0 + step * np.arange(n)) for n, step in zip(planes, steps, strict=True)]
    return np.concatenate(angles) if angles else np.zeros(0)


def initial_state(
    case: Case, values: Mapping[str, float | Sequence[float]] | None = None
) -> np.ndarray:
    """``y0 = (q, q̇)`` from named values; anything not given is zero (rotor at rest at the
    origin of the rotating frame), the balls at :func:`default_ball_angles` unless given.

    Names: ``x_c, y_c, z_c, gamma1, gamma2`` and ``beta`` (one angle per ball: a flat list
    of every ball, plane after plane, or a list per plane), their rates with the suffix
    ``_d`` (``beta_d``: one per ball).
    """
    n = case.n_balls
    planes = case.layout.planes
    y = np.zeros(2 * (5 + n))
    deltas = [plane.contact_angle if plane.contact else None for plane in case.planes]
    y[5 : 5 + n] = default_ball_angles(planes, deltas)
    for name, value in (values or {}).items():
        if name == "omega":
            raise ValueError(
                "initial 'omega': only a motor-driven case ([drive] type = 'motor') starts "
                "from a chosen speed; here the speed is the profile's"
            )
        if name not in INITIAL_NAMES:
            raise ValueError(f"initial {name!r}: unknown; allowed: {', '.join(INITIAL_NAMES)}")
        if name in ("beta", "beta_d"):
            vector = _ball_values(name, value, planes)
            start = 5 if name == "beta" else 10 + n
            y[start : start + n] = vector
            continue
        base = name.removesuffix("_d")
        index = ROTOR_COORDINATE_NAMES.index(base) + (5 + n if name.endswith("_d") else 0)
        y[index] = float(value)  # type: ignore[arg-type]
    if not np.all(np.isfinite(y)):
        raise ValueError(f"initial state {values!r}: every value must be finite")
    bounds = blow_up_bounds(case, state_scales(case, 1.0))
    for k, name in enumerate(ROTOR_COORDINATE_NAMES):
        if abs(y[k]) >= bounds[k]:
            unit = "rad (a tilt under 90°)" if k >= 3 else "m (1000 times the length scale)"
            raise ValueError(
                f"initial {name} = {float(y[k])!r}: must be within ±{bounds[k]:.6g} {unit}; a run "
                "beyond it counts as blown up"
            )
    return y


def _ball_values(name: str, value: object, planes: tuple[int, ...]) -> np.ndarray:
    """One value per ball, from a flat list or a list per plane."""
    n = sum(planes)
    nested = isinstance(value, (list, tuple)) and any(isinstance(v, (list, tuple)) for v in value)
    if nested:
        parts = [np.atleast_1d(np.asarray(v, dtype=float)) for v in cast("Sequence[Any]", value)]
        if [len(p) for p in parts] != list(planes):
            raise ValueError(
                f"initial {name} = {value!r}: need a list per plane of {list(planes)} values"
            )
        return np.concatenate(parts)
    vector = np.atleast_1d(np.asarray(value, dtype=float))
    if vector.shape != (n,):
        raise ValueError(f"initial {name} = {value!r}: need {n} values (one per ball)")
    return vector


def state_scales(case: Case, omega: float) -> np.ndarray:
    """Natural scale of each state component at speed ω: L for positions, 1 rad for angles,
    L ω and ω for their rates (L: :func:`ballbalancer.analysis.scales_of`)."""
    n = case.n_balls
    length = scales_of(case).length
    return np.array([length] * 3 + [1.0] * (2 + n) + [length * omega] * 3 + [omega] * (2 + n))


def blow_up_bounds(case: Case, scale: np.ndarray) -> np.ndarray:
    """|y_i| beyond which a run has blown up: 1000 L for positions, 90° for the tilts."""
    n = case.n_balls
    bounds = np.full(2 * (5 + n), np.inf)
    bounds[:3] = 1e3 * scale[:3]
    bounds[3:5] = math.pi / 2
    return bounds


def phase_slot(case: Case) -> int:
    """Where the spin angle φ goes in the case's parameter vector (−1: not periodic)."""
    layout = case.layout
    return layout.parameter_names().index("phi") if layout.periodic else -1


#: The most output samples of one run: 10⁶ states of n = 10 take 240 MB (and the dense
#: output gives any finer view of a part of a run).
MAX_SAMPLES = 1_000_000
#: The longest run (s): about 30 years; beyond it time loses its resolution in float64.
MAX_T_END = 1e9


def sample_times(
    t_end: float, t_eval: Sequence[float] | np.ndarray | None, samples: int
) -> np.ndarray:
    """The output times of a run to ``t_end`` s: ``t_eval`` as given (1 to
    :data:`MAX_SAMPLES` finite times, strictly increasing, within [0, t_end]) or, without
    it, ``samples`` (2 to :data:`MAX_SAMPLES`) evenly from 0 to t_end; ValueError naming
    the argument, the value and what is allowed otherwise."""
    if not (math.isfinite(t_end) and 0 < t_end <= MAX_T_END):
        raise ValueError(f"t_end = {t_end!r} s: must be a time > 0 and <= {MAX_T_END:g} s")
    if t_eval is None:
        if not 2 <= samples <= MAX_SAMPLES:
            raise ValueError(f"samples = {samples!r}: must be from 2 to {MAX_SAMPLES}")
        return np.linspace(0.0, t_end, samples)
    times = np.ascontiguousarray(t_eval, dtype=float)
    if times.ndim != 1 or not 1 <= times.size <= MAX_SAMPLES:
        raise ValueError(
            f"t_eval: {times.size} times of shape {times.shape}: give a 1-D sequence of 1 to "
            f"{MAX_SAMPLES} times"
        )
    outside = ~((times >= 0) & (times <= t_end))  # (nan too)
    if outside.any():
        k = int(np.argmax(outside))
        raise ValueError(
            f"t_eval[{k}] = {float(times[k])!r} s: every time must be finite and within "
            f"[0, t_end = {t_end!r}] s"
        )
    back = np.diff(times) <= 0
    if back.any():
        k = int(np.argmax(back))
        raise ValueError(
            f"t_eval[{k + 1}] = {float(times[k + 1])!r} s follows t_eval[{k}] = "
            f"{float(times[k])!r} s: the times must be strictly increasing"
        )
    return times


def initial_vector(
    case: Case, initial: Mapping[str, float | Sequence[float]] | np.ndarray | None
) -> np.ndarray:
    """The start y0 of a run: :func:`initial_state` of named values, or a whole state
    vector of ``2 (5 + n)`` finite values; ValueError naming the problem otherwise."""
    if not isinstance(initial, np.ndarray):
        return initial_state(case, initial)
    y0 = np.array(initial, dtype=float)
    if y0.shape != (2 * (5 + case.n_balls),):
        raise ValueError(
            f"initial: state vector of shape {y0.shape}, need ({2 * (5 + case.n_balls)},)"
        )
    bad = np.flatnonzero(~np.isfinite(y0))
    if bad.size:
        raise ValueError(
            f"initial[{int(bad[0])}] = {float(y0[bad[0]])!r}: every value of the state vector "
            "must be finite"
        )
    return y0


def integrator_controls(
    case: Case, options: IntegratorOptions, scale: np.ndarray
) -> tuple[StepControl, SettleControl]:
    """The integrator's step control and settle event, from the options and the scales."""
    size = 5 + case.n_balls
    atol = options.rtol * options.atol_scale * scale
    rate_tol = np.concatenate([np.full(size, np.inf), options.settle_rate * scale[size:]])
    steps = StepControl(options.rtol, atol, options.max_step, options.first_step, options.max_steps)
    settle = SettleControl(
        rate_tol, options.settle_hold, options.stop_on_settle, blow_up_bounds(case, scale)
    )
    return steps, settle


def named_state(size: int, y: np.ndarray) -> dict[str, float | list[float]]:
    """A state y = (q, q̇) of ``size`` coordinates by name: ``x_c`` … ``gamma2``, ``beta``
    (one angle per ball) and the rates with the suffix ``_d`` — the names of ``--initial``
    and of the equilibria's JSON."""
    values: dict[str, float | list[float]] = {
        name: float(y[k]) for k, name in enumerate(ROTOR_COORDINATE_NAMES)
    }
    values |= {f"{n}_d": float(y[size + k]) for k, n in enumerate(ROTOR_COORDINATE_NAMES)}
    values["beta"] = [float(v) for v in y[5:size]]
    values["beta_d"] = [float(v) for v in y[size + 5 : 2 * size]]
    return values

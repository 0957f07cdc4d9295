"""Speed profiles ω(t): constant, linear ramp, or a table of (t, ω), piecewise linear."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..case import format_speed

__all__ = ["SpeedProfile"]


@dataclass(frozen=True)
class SpeedProfile:
    """ω(t) piecewise linear through ``(times[k], speeds[k])``, constant beyond the ends.

    ω̇ is the slope of the current segment; it enters the equations of motion through the
    Euler terms of the symbolic model (``omega_d``), and breakpoints end integration steps.

    Examples
    --------
    >>> SpeedProfile.ramp(50.0, 300.0, 10.0).speed_at(5.0)
    175.0
    """

    times: tuple[float, ...]
    speeds: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.times) != len(self.speeds) or not self.times:
            raise ValueError(
                f"SpeedProfile: {len(self.times)} times and {len(self.speeds)} speeds given; "
                "need the same number, at least one"
            )
        for k, (t, w) in enumerate(zip(self.times, self.speeds, strict=True)):
            if not (math.isfinite(t) and math.isfinite(w)):
                raise ValueError(f"SpeedProfile point {k} = ({t!r}, {w!r}): must be finite")
            if w <= 0:
                raise ValueError(f"SpeedProfile speed {k} = {w!r} rad/s: must be > 0")
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError(f"SpeedProfile times = {self.times!r}: must be strictly increasing")

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        return cls((0.0,), (float(speed),))

    @classmethod
    def ramp(cls, start: float, end: float, duration: float, *, at: float = 0.0) -> SpeedProfile:
        """From ``start`` to ``end`` rad/s linearly over ``duration`` s (> 0) beginning at
        ``at`` s (a finite time >= 0; runs start at t = 0); ValueError otherwise."""
        if not duration > 0:
            raise ValueError(f"ramp duration = {duration!r} s: must be > 0")
        if not (math.isfinite(at) and at >= 0):
            raise ValueError(f"ramp at = {at!r} s: must be a finite time >= 0 (runs start at 0)")
        return cls((float(at), float(at + duration)), (float(start), float(end)))

    @classmethod
    def table(cls, times: Sequence[float], speeds: Sequence[float]) -> SpeedProfile:
        return cls(tuple(float(t) for t in times), tuple(float(w) for w in speeds))

    @property
    def is_constant(self) -> bool:
        return len(set(self.speeds)) == 1

    def speed_at(self, t: float | np.ndarray) -> float | np.ndarray:
        value = np.interp(t, self.times, self.speeds)
        return float(value) if np.ndim(value) == 0 else value

    def angle_at(self, t: np.ndarray) -> np.ndarray:
        """φ(t) = ∫₀ᵗ ω dt, exact for the piecewise-linear profile (φ(0) = 0)."""
        t = np.asarray(t, dtype=float)
        knots = np.array(sorted({0.0, *self.times, *t.ravel().tolist()}))
        speeds = np.interp(knots, self.times, self.speeds)
        cumulative = np.concatenate(
            [[0.0], np.cumsum(np.diff(knots) * (speeds[1:] + speeds[:-1]) / 2)]
        )
        return np.interp(t, knots, cumulative - np.interp(0.0, knots, cumulative))

    def speed_and_rate(self, t: float) -> tuple[float, float]:
        """ω(t) and ω̇(t): the arithmetic of the compiled integrator (``speed_at`` in
        :mod:`ballbalancer.compiled`), so the Radau fallback sees the same profile."""
        times, speeds = self.times, self.speeds
        if len(times) == 1 or t <= times[0]:
            return speeds[0], 0.0
        if t >= times[-1]:
            return speeds[-1], 0.0
        k = 0  # the segment times[k] <= t < times[k + 1]
        while times[k + 1] <= t:
            k += 1
        slope = (speeds[k + 1] - speeds[k]) / (times[k + 1] - times[k])
        return speeds[k] + slope * (t - times[k]), slope

    def spin_angle(self, t: float) -> float:
        """φ(t) = ∫₀ᵗ ω dt at one time (:meth:`angle_at`), for the Radau fallback."""
        return float(self.angle_at(np.array(t)))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.times, dtype=float), np.array(self.speeds, dtype=float)

    def describe(self, units: str = "rad/s") -> str:
        """``constant 300 rad/s`` or ``piecewise linear (0 s, 50 rad/s), …``, the speeds in
        ``units`` (one of :data:`~ballbalancer.case.SPEED_UNITS`)."""
        if self.is_constant:
            return f"constant {format_speed(self.speeds[0], units, 6)}"
        return "piecewise linear " + ", ".join(
            f"({t:.6g} s, {format_speed(w, units, 6)})"
            for t, w in zip(self.times, self.speeds, strict=True)
        )

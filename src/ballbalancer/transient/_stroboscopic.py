r"""The stroboscopic map of a time-periodic layout: :func:`stroboscopic_points`,
:func:`subharmonic_order`.

Anisotropic bearings and transverse gravity make the rotating-frame equations depend on
the spin angle φ, with the period T_f = 2π/ω at a constant speed.  The section of such a
flow is stroboscopic: the states at the times where φ ≡ 0 (mod 2π).  A run on a periodic
steady state of the forcing returns to one point every T_f; on a subharmonic orbit of order
p it visits p points in turn (period p T_f); on a torus (the balls circulating at a rate
incommensurate with the spin, the quasi-periodic response of a horizontal rotor near its
critical speed) its points never repeat, and the Lyapunov exponent tells a torus from chaos
(Parker & Chua, *Practical Numerical Algorithms for Chaotic Systems*, 1989, §6).
"""

from __future__ import annotations

import math

import numpy as np

from ._trajectory import Trajectory

__all__ = ["MAX_ORDER", "stroboscopic_points", "subharmonic_order"]

#: The largest subharmonic order looked for.
MAX_ORDER = 8
_SAME = 1e-3  # stroboscopic points this close (scaled) are one


def stroboscopic_points(run: Trajectory, count: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``count`` stroboscopic points after the end of ``run`` (a time-periodic layout at a
    constant final speed): their times, states, and T_f.  The run goes on from its end on
    its own profile, so the spin angle carries on."""
    from ._simulate import simulate

    speed = float(run.omega[-1])
    forcing = 2 * math.pi / speed
    end = float(run.times[-1])  # where the final state is
    angle = float(run.profile.spin_angle(end)) % (2 * math.pi)
    first = end + (2 * math.pi - angle) / speed
    times = first + forcing * np.arange(count)
    probe = simulate(
        run.case,
        float(times[-1]),
        initial=np.array(run.final_state),
        profile=run.profile,
        t_eval=times,
        options=run.options,
        start=end,
        outcome=False,
    )
    if not probe.status.success or len(probe.times) < count:
        raise FloatingPointError(f"the stroboscopic probe failed: {probe.message}")
    return np.asarray(probe.times), np.asarray(probe.states), forcing


def subharmonic_order(states: np.ndarray, scale: np.ndarray, size: int) -> int | None:
    """The least p ≤ :data:`MAX_ORDER` with the last points repeating every p (each of the
    last p points within 1e-3 of the scales of the one p before, balls modulo whole
    turns); None if there is none."""
    for order in range(1, MAX_ORDER + 1):
        if len(states) < 3 * order:
            return None
        gap = states[-order:] - states[-2 * order : -order]
        gap[:, 5:size] -= 2 * math.pi * np.round(gap[:, 5:size] / (2 * math.pi))
        if np.abs(gap / scale).max() < _SAME:
            return order
    return None

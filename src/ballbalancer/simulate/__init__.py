"""Transients and run-ups of the full equations of motion (private modules; names loaded
on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
    from ._batch import simulate_batch as simulate_batch
    from ._profile import SpeedProfile as SpeedProfile
    from ._simulate import default_ball_angles as default_ball_angles
    from ._simulate import initial_state as initial_state
    from ._simulate import simulate as simulate
    from ._trajectory import IntegratorOptions as IntegratorOptions
    from ._trajectory import Trajectory as Trajectory

_EXPORTS = {
    "simulate_batch": "._batch",
    "SpeedProfile": "._profile",
    "default_ball_angles": "._simulate",
    "initial_state": "._simulate",
    "simulate": "._simulate",
    "IntegratorOptions": "._trajectory",
    "Trajectory": "._trajectory",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

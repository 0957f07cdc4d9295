"""Runs extended until they have a verdict: :func:`simulate_until_settled`."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..case import Case
from ._profile import SpeedProfile
from ._setup import named_state
from ._simulate import simulate
from ._trajectory import IntegratorOptions, Trajectory

__all__ = ["check_until_settled", "simulate_until_settled"]


def _settled(run: Trajectory) -> bool:
    """A verdict: at rest on an equilibrium that is not unstable."""
    outcome = run.outcome
    return outcome is not None and outcome.kind == "equilibrium" and outcome.stability != "unstable"


def _named_state(run: Trajectory) -> dict[str, Any]:
    """The final state as named initial values (with ω for a motor-driven run)."""
    values: dict[str, Any] = named_state(run.case.layout.size, run.final_state)
    if run.driven:
        values["omega"] = float(run.omega[-1])
    return values


def check_until_settled(t_end: float, limit: float) -> None:
    """ValueError unless the longest run in all, ``limit``, is at least one piece,
    ``t_end``."""
    if not limit >= t_end:
        raise ValueError(
            f"until-settled limit = {limit!r} s: must be a time >= t_end = {t_end!r} s"
        )


def simulate_until_settled(
    case: Case,
    t_end: float,
    limit: float,
    *,
    initial: Mapping[str, float | Sequence[float]] | np.ndarray | None = None,
    profile: SpeedProfile | None = None,
    samples: int = 1001,
    options: IntegratorOptions | None = None,
) -> Trajectory:
    """:func:`simulate` to ``t_end``, then on in pieces of ``t_end`` seconds (at the final
    speed) while the run has no verdict — not at rest, or at rest near an unstable
    equilibrium, which it leaves in time — up to ``limit`` seconds in all.  One trajectory
    of every piece, ``samples`` per piece; its message says how far it went."""
    check_until_settled(t_end, limit)
    pieces = [
        simulate(case, t_end, initial=initial, profile=profile, samples=samples, options=options)
    ]
    reached = pieces[0].t_final
    while not _settled(pieces[-1]) and pieces[-1].status.success and reached < limit - 1e-9:
        last = pieces[-1]
        speed = None if last.driven else SpeedProfile.constant(float(last.omega[-1]))
        more = min(t_end, limit - reached)
        pieces.append(
            simulate(
                case,
                more,
                initial=_named_state(last),
                profile=speed,
                samples=samples,
                options=options,
            )
        )
        reached += pieces[-1].t_final
    return _joined(pieces)


def _joined(pieces: list[Trajectory]) -> Trajectory:
    """One trajectory of consecutive runs (each starting where the last ended)."""
    first, last = pieces[0], pieces[-1]
    if len(pieces) == 1:
        return first
    offsets = np.cumsum([0.0] + [p.t_final for p in pieces[:-1]])
    keep = [slice(None)] + [slice(1, None)] * (len(pieces) - 1)  # the joints once

    def joined(name: str, shift: bool = False) -> np.ndarray:
        parts = [
            getattr(p, name)[k] + (offset if shift else 0.0)
            for p, k, offset in zip(pieces, keep, offsets, strict=True)
        ]
        return np.concatenate(parts)

    spins = np.cumsum([0.0] + [p.spin_angle[-1] if p.driven else 0.0 for p in pieces[:-1]])
    spin = (
        np.concatenate([p.spin_angle[k] + s for p, k, s in zip(pieces, keep, spins, strict=True)])
        if first.driven
        else first.spin_angle
    )
    message = (
        f"{last.message}; extended to t = {offsets[-1] + last.t_final:.6g} s in {len(pieces)} "
        "pieces (until settled)"
    )
    return dataclasses.replace(
        last,
        profile=first.profile,
        times=joined("times", shift=True),
        states=np.concatenate([p.states[k] for p, k in zip(pieces, keep, strict=True)]),
        omega=joined("omega"),
        omega_dot=joined("omega_dot"),
        drive_torque=joined("drive_torque"),
        t_final=float(offsets[-1] + last.t_final),
        settle_time=float(last.settle_time + offsets[-1]),
        nfev=sum(p.nfev for p in pieces),
        n_steps=sum(p.n_steps for p in pieces),
        n_rejected=sum(p.n_rejected for p in pieces),
        wall_time=sum(p.wall_time for p in pieces),
        step_times=np.concatenate([p.step_times + o for p, o in zip(pieces, offsets, strict=True)]),
        spin_angle=spin,
        contact_events=np.sum([p.contact_events for p in pieces], axis=0),
        contact_stiffness=pieces[-1].contact_stiffness,
        message=message,
    )

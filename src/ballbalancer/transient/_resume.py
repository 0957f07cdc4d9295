"""An interrupted run, read back and finished: :func:`read_run`, :func:`resume_run`.

A run stopped by Ctrl-C (:func:`~ballbalancer.transient.simulate` with ``progress``) keeps
its samples up to the time it reached, status ``interrupted``; :meth:`Trajectory.save`
writes them with the case, the speed profile and the integrator settings as attributes.
:func:`resume_run` starts again from the last sample (its time and full state), on the
same sample grid and profile (in absolute time), and joins the two parts: nothing computed
is lost, and the part after the last sample is computed once more.

What differs from a run never interrupted: DOP853 chooses its first step again at the
resume time, so the samples after it agree with those of an uninterrupted run to the
integration tolerance, not bit for bit; and the settle event's hold restarts there.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .._names import ROTOR_COORDINATE_NAMES
from .._status import RESULTS
from ..case import Case, flatten
from ._outcome import run_outcome
from ._profile import SpeedProfile
from ._setup import sample_times
from ._simulate import simulate
from ._trajectory import IntegratorOptions, Trajectory

__all__ = ["read_run", "resume_run"]

_SETTINGS = ("rtol", "atol_scale", "settle_rate", "settle_hold")


def read_run(
    path: str | Path, case: Case, profile: SpeedProfile, options: IntegratorOptions
) -> Trajectory:
    """The run that :meth:`Trajectory.save` wrote to ``path``, for ``case`` under
    ``profile`` and ``options``; raises ValueError naming the file and the first thing
    that differs (a parameter, the profile, a setting), or what makes it unreadable."""
    import xarray as xr

    path = Path(path)
    try:
        with xr.open_dataset(path, engine="scipy") as data:
            data.load()
    except (OSError, ValueError, TypeError) as exc:
        reason = str(exc).splitlines()[0].removeprefix("Error: ")  # not xarray's netCDF4 hint
        raise ValueError(f"{path}: not a run written by simulate --out ({reason})") from None
    if "t_final" not in data.attrs or "beta" not in data:
        raise ValueError(f"{path}: not a run written by simulate --out (no t_final or beta)")
    try:
        return _run_of(path, data, case, profile, options)
    except KeyError as exc:
        raise ValueError(f"{path}: not a run written by simulate --out (no {exc})") from None
    except (TypeError, ValueError) as exc:
        if str(exc).startswith(str(path)):
            raise  # a refusal of _check_same's
        raise ValueError(f"{path}: not a run written by simulate --out ({exc})") from None


def _run_of(
    path: Path, data: Any, case: Case, profile: SpeedProfile, options: IntegratorOptions
) -> Trajectory:
    """The run in the loaded dataset ``data`` of ``path`` (see :func:`read_run`)."""
    attrs = data.attrs
    _check_same(path, attrs, case, profile, options)
    if case.motor is not None:
        raise ValueError(f"{path}: a motor-driven run cannot be resumed; run it again")
    rotor = [np.asarray(data[name], dtype=float) for name in ROTOR_COORDINATE_NAMES]
    rates = [np.asarray(data[f"{name}_d"], dtype=float) for name in ROTOR_COORDINATE_NAMES]
    beta = np.asarray(data["beta"], dtype=float).reshape(len(data["time"]), -1)
    beta_d = np.asarray(data["beta_d"], dtype=float).reshape(beta.shape)
    states = np.column_stack([*rotor, beta, *rates, beta_d])
    return Trajectory(
        case=case,
        profile=profile,
        options=options,
        times=np.asarray(data["time"], dtype=float),
        states=states,
        omega=np.asarray(data["omega"], dtype=float),
        omega_dot=np.asarray(data["omega_dot"], dtype=float),
        drive_torque=np.asarray(data["drive_torque"], dtype=float),
        status=RESULTS[str(attrs["status"])],
        message=str(attrs["message"]),
        t_final=float(attrs["t_final"]),
        settle_time=float(attrs["settle_time"]),
        nfev=int(attrs["nfev"]),
        n_steps=int(attrs["n_steps"]),
        n_rejected=int(attrs["n_rejected"]),
        wall_time=float(attrs.get("wall_time", 0.0)),
        method=str(attrs["method"]),
    )


def _check_same(
    path: Path, attrs: dict[str, Any], case: Case, profile: SpeedProfile, options: IntegratorOptions
) -> None:
    """ValueError unless the file's case, profile and settings are these."""
    given = flatten(case)
    for key, value in given.items():
        stored = attrs.get(key)
        if stored is None or not _equal(stored, value):
            raise ValueError(
                f"{path}: written for {key} = {_plain(stored)!r}, not {value!r}: resume with "
                "the case and --set options of the interrupted run"
            )
    for key in attrs:  # the case's attributes are "section.key"; the others have no dot
        if "." in key and key not in given:
            raise ValueError(
                f"{path}: written for {key} = {_plain(attrs[key])!r}, which this case leaves out: "
                "resume with the case and --set options of the interrupted run"
            )
    for name, values in (("times", profile.times), ("speeds", profile.speeds)):
        stored = np.atleast_1d(np.asarray(attrs.get(f"profile_{name}", []), dtype=float))
        if stored.shape != np.shape(values) or not np.array_equal(stored, values):
            raise ValueError(
                f"{path}: written for the speed profile {attrs.get('speed_profile')!r}, not "
                f"{profile.describe()!r}: resume with the --ramp of the interrupted run"
            )
    for name in _SETTINGS:
        if float(attrs[name]) != float(getattr(options, name)):
            raise ValueError(
                f"{path}: written with {name} = {_plain(attrs[name])!r}, not "
                f"{getattr(options, name)!r}: resume with the options of the interrupted run"
            )


def _plain(value: Any) -> Any:
    """An attribute as written in a message: a NumPy scalar as its Python value."""
    return value.item() if isinstance(value, np.generic) else value


def _equal(stored: Any, value: Any) -> bool:
    if isinstance(value, bool | str):
        return bool(stored == value) if isinstance(value, str) else bool(stored) == value
    return bool(np.array_equal(np.asarray(stored, dtype=float), np.asarray(value, dtype=float)))


def resume_run(
    partial: Trajectory,
    t_end: float,
    *,
    samples: int = 1001,
    progress: Callable[[float], None] | None = None,
) -> Trajectory:
    """``partial`` (an interrupted run on the grid of ``samples`` times over [0, t_end])
    finished to ``t_end`` (module docstring).  Raises ValueError if it was not
    interrupted, or its samples are not that grid's first."""
    if partial.status is not RESULTS.interrupted:
        raise ValueError(
            f"the run's status is {partial.status.name}, not interrupted: nothing to resume"
        )
    if partial.driven:
        raise ValueError("a motor-driven run cannot be resumed; run it again")
    grid = sample_times(float(t_end), None, samples)
    done = len(partial.times)
    if done < 1 or done >= len(grid) or not np.allclose(partial.times, grid[:done], atol=0):
        raise ValueError(
            f"the run's {done} samples are not the first of {samples} over [0, {t_end:g}] s: "
            "resume with the --t-end and --samples of the interrupted run"
        )
    rest = simulate(
        partial.case,
        float(t_end),
        initial=partial.states[-1],
        profile=partial.profile,
        samples=samples,
        options=partial.options,
        start=float(partial.times[-1]),
        progress=progress,
        outcome=False,
    )
    return _joined(partial, rest)


def _joined(partial: Trajectory, rest: Trajectory) -> Trajectory:
    """The two parts as one run, with the outcome of the whole.  A run settled before the
    resume time and from the first sample after it on keeps its settle time."""
    message = rest.message
    settle = rest.settle_time
    if not math.isnan(partial.settle_time) and settle <= rest.times[0]:
        message = message.replace(
            f"settled at t = {settle:.6g} s", f"settled at t = {partial.settle_time:.6g} s"
        )
        settle = partial.settle_time
    whole = dataclasses.replace(
        rest,
        times=np.concatenate([partial.times, rest.times]),
        states=np.concatenate([partial.states, rest.states]),
        omega=np.concatenate([partial.omega, rest.omega]),
        omega_dot=np.concatenate([partial.omega_dot, rest.omega_dot]),
        drive_torque=np.concatenate([partial.drive_torque, rest.drive_torque]),
        nfev=partial.nfev + rest.nfev,
        n_steps=partial.n_steps + rest.n_steps,
        n_rejected=partial.n_rejected + rest.n_rejected,
        wall_time=partial.wall_time + rest.wall_time,
        step_times=rest.step_times,
        settle_time=settle,
        message=f"{message}; resumed at t = {partial.times[-1]:.6g} s",
        outcome=None,
    )
    outcome = run_outcome(whole)
    message = whole.message + (f"; {outcome.message}" if outcome.kind == "equilibrium" else "")
    return dataclasses.replace(whole, outcome=outcome, message=message)

"""Result of :func:`simulate`: a frozen trajectory with status, counters and xarray form."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._names import ROTOR_COORDINATE_NAMES
from .._results import ReadOnlyArrays
from .._status import RESULTS
from ..analysis import CONTACT_EVENTS, ContactPairs
from ..case import PARAMETERS, Case, Layout, flatten, format_speed
from ._profile import SpeedProfile

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ._outcome import Outcome

__all__ = ["IntegratorOptions", "Trajectory"]

METHODS = ("auto", "dop853", "radau")
_OMEGA = PARAMETERS["operation.speed"].index  # where ω is in the parameter vector


@dataclass(frozen=True)
class IntegratorOptions:
    """Settings of the time integration.

    Attributes
    ----------
    method
        ``"dop853"`` (compiled Dormand–Prince 8(5,3), SciPy's algorithm), ``"radau"`` (SciPy's
        implicit Radau IIA 5 with the exact compiled Jacobian, for stiff cases) or
        ``"auto"``: DOP853, continued by Radau from where it stopped if it hits the step
        limit or a step-size underflow (stiffness).
    rtol, atol_scale
        Relative tolerance; absolute tolerance of each component is
        ``rtol × atol_scale × (its natural scale)`` — the length scale L for positions,
        1 rad for angles, L ω and ω for the rates.
    max_step, first_step
        Step bounds in s (``first_step = 0``: SciPy's automatic choice).
    max_steps
        Accepted-step limit of the explicit method.
    settle_rate
        Settle event: every rate below ``settle_rate ×`` its scale (L ω for translations,
        ω for angles) …
    settle_hold
        … continuously for this many seconds; the settle time is when that began.
    stop_on_settle
        End the integration at the settle event instead of at ``t_end``.
    """

    method: str = "auto"
    rtol: float = 1e-8
    atol_scale: float = 1e-3
    max_step: float = math.inf
    first_step: float = 0.0
    max_steps: int = 5_000_000
    settle_rate: float = 1e-6
    settle_hold: float = 1.0
    stop_on_settle: bool = False

    def __post_init__(self) -> None:
        checks = {
            "method": self.method in METHODS,
            "rtol": 1e-14 <= self.rtol < 1,
            "atol_scale": self.atol_scale > 0,
            "max_step": self.max_step > 0,
            "first_step": self.first_step >= 0,
            "max_steps": self.max_steps >= 1,
            "settle_rate": self.settle_rate > 0,
            "settle_hold": self.settle_hold >= 0,
        }
        allowed = {
            "method": f"one of {METHODS}",
            "rtol": "in [1e-14, 1)",
            "atol_scale": "> 0",
            "max_step": "> 0",
            "first_step": ">= 0",
            "max_steps": ">= 1",
            "settle_rate": "> 0",
            "settle_hold": ">= 0",
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(
                    f"IntegratorOptions.{name} = {getattr(self, name)!r}: must be {allowed[name]}"
                )


@dataclass(frozen=True, eq=False)
class Trajectory(ReadOnlyArrays):
    """A transient of the full nonlinear equations of motion in the rotating frame.

    Attributes
    ----------
    case, profile, options
        What was integrated, under which speed profile ω(t), and how.
    times, states
        Sample times (s) and states ``y = (q, q̇)`` at them, shape (len(times), 2(5+n)).
    omega, omega_dot, drive_torque
        ω(t) (rad/s), ω̇(t) (rad/s²) and the torque about the spin axis that holds the
        profile (N m) at each sample.
    status, message
        :class:`RESULTS` member and a sentence.
    t_final, settle_time
        Where the integration ended; when the settle event began (NaN if never).
    nfev, n_steps, n_rejected, wall_time
        Right-hand-side evaluations, accepted and rejected steps, seconds.
    method
        The method(s) that produced the result (``"dop853"``, ``"radau"``,
        ``"dop853+radau"``).
    spin_angle
        φ(t) (rad) of a motor-driven run, whose ω is computed, not imposed (``omega``,
        ``omega_dot`` then the computed speed and its rate, ``drive_torque`` the motor's
        net torque); empty for a prescribed speed (φ is then the profile's integral).
    contact, contact_events
        With touching balls (a ``ball_radius``): the neighbouring pairs
        (:class:`~ballbalancer.analysis.ContactPairs`) and how many impacts, captures,
        releases (and failed contact solves) the run had; None and zeros otherwise.
    contact_stiffness
        The stiffness K (N/m^1.5) of each pair where the contact was compliant (a Radau
        run: :mod:`ballbalancer.transient._compliant`, which counts no events); empty where
        impacts were resolved event by event.
    outcome
        What the run ended on (:func:`~ballbalancer.transient.run_outcome`): at rest on an
        equilibrium (with its stability) or not settled.
    """

    case: Case
    profile: SpeedProfile
    options: IntegratorOptions
    times: np.ndarray
    states: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    drive_torque: np.ndarray
    status: RESULTS
    message: str
    t_final: float
    settle_time: float
    nfev: int
    n_steps: int
    n_rejected: int
    wall_time: float
    method: str
    step_times: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    spin_angle: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    contact: ContactPairs | None = field(default=None, repr=False)
    contact_events: np.ndarray = field(
        default_factory=lambda: np.zeros(len(CONTACT_EVENTS), dtype=np.int64), repr=False
    )
    contact_stiffness: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    outcome: Outcome | None = field(default=None, repr=False)

    @property
    def n_balls(self) -> int:
        return self.case.n_balls

    @property
    def final_state(self) -> np.ndarray:
        return self.states[-1]

    @property
    def driven(self) -> bool:
        """Whether a motor drove the spin (ω computed, not imposed)."""
        return self.spin_angle.size > 0

    def gaps(self) -> np.ndarray:
        """The gap (rad) of every neighbouring pair at every sample, shape (samples, pairs);
        no columns without contact."""
        if self.contact is None:
            return np.empty((len(self.times), 0))
        return self.contact.gaps(self.states[:, : 5 + self.n_balls])

    def contact_summary(self) -> dict[str, Any] | None:
        """JSON form of the contacts of this run: the pairs (``[[plane, ball], [plane,
        ball]]``), the event counts, the least gap and the largest overlap over the samples
        (m, relative to r too), and the pairs touching at the end."""
        if self.contact is None:
            return None
        pairs = self.contact
        q = self.states[:, : 5 + self.n_balls]
        overlap = pairs.overlaps(q) if len(q) else np.zeros((0, len(pairs)))
        radius = np.array([self.case.planes[j].ball_radius for j in pairs.plane], dtype=float)
        end = pairs.gaps(q[-1]) if len(q) else np.zeros(len(pairs))
        return {
            "pairs": [[list(a), list(b)] for a, b in pairs.balls],
            "law": "compliant" if self.contact_stiffness.size else "event-driven",
            "stiffness_N_per_m1.5": [float(k) for k in self.contact_stiffness],
            "events": {
                name: int(v) for name, v in zip(CONTACT_EVENTS, self.contact_events, strict=True)
            },
            "min_gap_rad": float(self.gaps().min(initial=math.inf)),
            "max_overlap_m": float(overlap.max(initial=0.0)),
            "max_overlap_per_radius": float((overlap / radius).max(initial=0.0)),
            "touching_at_end": [
                [list(a), list(b)] for (a, b), g in zip(pairs.balls, end, strict=True) if g < 1e-9
            ],
            "restitution": [float(e) for e in pairs.restitution],
        }

    def describe_drive(self, units: str = "rad/s") -> str:
        """The speed profile, or the motor and the speed it started from, the speeds in
        ``units`` (one of :data:`~ballbalancer.case.SPEED_UNITS`)."""
        if not self.driven:
            return self.profile.describe(units)
        motor = self.case.motor
        assert motor is not None
        if motor.torque_curve:
            return (
                f"motor torque curve of {len(motor.torque_curve)} points from "
                f"ω = {format_speed(self.omega[0], units, 4)}"
            )
        return (
            f"motor T = {motor.torque_at_zero_speed:.4g} − {motor.torque_slope:.4g}·ω N m "
            f"from ω = {format_speed(self.omega[0], units, 4)}"
        )

    def _repr_html_(self) -> str:
        """The run's end and verdict as a table (Jupyter)."""
        from .._html import html_table

        final = self.final_state if len(self.states) else np.full(2 * (5 + self.n_balls), np.nan)
        rows = [
            ("status", self.status.name),
            ("message", self.message),
            ("drive", self.describe_drive()),
            ("reached t", f"{self.t_final:.6g} s"),
            ("method", self.method),
            ("steps / evaluations", f"{self.n_steps} / {self.nfev}"),
            ("final whirl of C", f"{math.hypot(final[0], final[1]) * 1e6:.4g} µm"),
            ("wall time", f"{self.wall_time:.3g} s"),
        ]
        if self.outcome is not None:
            rows.insert(2, ("outcome", f"{self.outcome.kind}: {self.outcome.message}"))
        return html_table(f"Run of {len(self.times)} samples", ("", ""), rows)

    def to_dict(self) -> dict[str, Any]:
        """The JSON contract of ``ballbalancer simulate --json``."""
        n = self.n_balls
        final = self.final_state
        state: dict[str, Any] = {
            name: float(final[k]) for k, name in enumerate(ROTOR_COORDINATE_NAMES)
        }
        state["beta"] = _per_plane(np.mod(final[5 : 5 + n], 2 * math.pi), self.case.layout.planes)
        state |= {
            f"{name}_d": float(final[5 + n + k]) for k, name in enumerate(ROTOR_COORDINATE_NAMES)
        }
        state["beta_d"] = _per_plane(final[10 + n :], self.case.layout.planes)
        if self.driven:
            state["omega"] = float(self.omega[-1])
            state["omega_d"] = float(self.omega_dot[-1])
        return {
            "status": self.status.name,
            "message": self.message,
            "t_end": float(self.t_final),
            "final_state": state,
            "settle_time": None if math.isnan(self.settle_time) else float(self.settle_time),
            "nfev": int(self.nfev),
            "steps": int(self.n_steps),
            "rejected_steps": int(self.n_rejected),
            "method": self.method,
            "wall_s": float(self.wall_time),
            "torsional_damping_frame": self.case.layout.torsional_damping_frame,
            "drive": "motor" if self.driven else "prescribed",
            "drive_torque": float(self.drive_torque[-1]) if len(self.drive_torque) else None,
            "contact": self.contact_summary(),
            "outcome": None if self.outcome is None else self.outcome.to_dict(),
        }

    def to_xarray(self) -> xr.Dataset:
        """``xarray.Dataset`` with dims ``time`` and ``ball``: coordinates, rates, fixed-frame
        displacement X, Y, Z of C, whirl radius, tilt, d_i, ω, drive torque; every parameter
        (with units), the solver settings and the status as attributes."""
        import xarray as xr

        from ..compiled import compile_model

        n = self.n_balls
        size = 5 + n
        q, u = self.states[:, :size], self.states[:, size:]
        phi = self.spin_angle if self.driven else self.profile.angle_at(self.times)
        cos_phi, sin_phi = np.cos(phi), np.sin(phi)
        model = compile_model(self.case.layout)
        params = self.case.parameter_vector()
        distances = np.empty((len(self.times), n))
        for k in range(len(self.times)):
            local = params.copy()
            local[_OMEGA] = self.omega[k]
            distances[k] = model.characteristic_distance(q[k], local)
        planes = self.case.layout.planes
        plane_of_ball = np.array(self.case.layout.plane_of_ball(), dtype=int) + 1
        data: dict[str, Any] = {}
        units = {"x_c": "m", "y_c": "m", "z_c": "m", "gamma1": "rad", "gamma2": "rad"}
        for k, name in enumerate(ROTOR_COORDINATE_NAMES):
            data[name] = ("time", q[:, k], {"units": units[name]})
            data[f"{name}_d"] = ("time", u[:, k], {"units": units[name] + "/s"})
        data["beta"] = (("time", "ball"), q[:, 5:], {"units": "rad"})
        data["beta_d"] = (("time", "ball"), u[:, 5:], {"units": "rad/s"})
        data["X"] = (
            "time",
            q[:, 0] * cos_phi - q[:, 1] * sin_phi,
            {"units": "m", "long_name": "fixed-frame displacement of C"},
        )
        data["Y"] = ("time", q[:, 0] * sin_phi + q[:, 1] * cos_phi, {"units": "m"})
        data["Z"] = ("time", q[:, 2], {"units": "m"})
        data["whirl_radius"] = ("time", np.hypot(q[:, 0], q[:, 1]), {"units": "m"})
        tilt = np.arccos(np.clip(np.cos(q[:, 3]) * np.cos(q[:, 4]), -1, 1))
        data["tilt"] = ("time", tilt, {"units": "rad", "long_name": "rotor axis to spin axis"})
        data["d"] = (("time", "ball"), distances, {"units": "m", "long_name": "Eq. (32) d_i"})
        data["omega"] = ("time", self.omega, {"units": "rad/s"})
        data["omega_dot"] = ("time", self.omega_dot, {"units": "rad/s^2"})
        data["drive_torque"] = ("time", self.drive_torque, {"units": "N m"})
        data["spin_angle"] = ("time", phi, {"units": "rad", "long_name": "spin angle φ"})
        attrs: dict[str, Any] = flatten(self.case)
        attrs |= {
            "units": "SI (kg, m, s, rad, N); case attributes in SI",
            "speed_profile": self.describe_drive(),
            "profile_times": np.asarray(self.profile.times, dtype=float),
            "profile_speeds": np.asarray(self.profile.speeds, dtype=float),
            "method": self.method,
            "rtol": self.options.rtol,
            "atol_scale": self.options.atol_scale,
            "settle_rate": self.options.settle_rate,
            "settle_hold": self.options.settle_hold,
            "status": self.status.name,
            "message": self.message,
            "t_final": self.t_final,
            "wall_time": self.wall_time,
            "settle_time": self.settle_time,
            "nfev": self.nfev,
            "n_steps": self.n_steps,
            "n_rejected": self.n_rejected,
        }
        coords: dict[str, Any] = {"time": self.times, "ball": np.arange(1, n + 1)}
        if len(planes) > 1:  # every ball variable also knows its plane
            coords["plane"] = ("ball", plane_of_ball)
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot_time_history(self, axes: Any = None) -> Figure:
        """:func:`ballbalancer.plot.plot_time_history` of this run."""
        from ..plot import plot_time_history

        return plot_time_history(self, axes)

    def plot_orbit(self, ax: Axes | None = None) -> Figure:
        """:func:`ballbalancer.plot.plot_orbit` of this run."""
        from ..plot import plot_orbit

        return plot_orbit(self, ax)

    def save(self, path: str | Path) -> Path:
        """Write :meth:`to_xarray` as NetCDF (NetCDF-3 64-bit via SciPy: no extra library)."""
        path = Path(path)
        self.to_xarray().to_netcdf(path, engine="scipy")
        return path


def _per_plane(values: np.ndarray, planes: tuple[int, ...]) -> list[float] | list[list[float]]:
    """JSON form of per-ball values: a flat list for one plane, a list per plane otherwise."""
    if len(planes) == 1:
        return [float(v) for v in values]
    return [[float(v) for v in part] for part in Layout(planes).split(values)]

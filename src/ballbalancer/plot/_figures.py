"""Publication-quality matplotlib figures of the results (PNG and SVG via ``fig.savefig``).

Each function takes a result and an optional ``ax`` (or axes) and returns the figure; no
pyplot state is used (``matplotlib.figure.Figure`` directly), so they work headless.
Axes carry their quantities with units.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.projections.polar import PolarAxes

    from ..analysis import BifurcationCurve, BranchSet, CampbellDiagram, Equilibrium, ModeShapes
    from ..transient import Trajectory

__all__ = [
    "MARGINAL_COLOUR",
    "STABLE_COLOUR",
    "UNSTABLE_COLOUR",
    "axis_label",
    "new_axes",
    "plot_ball_positions",
    "plot_bifurcation",
    "plot_bifurcation_curves",
    "plot_campbell",
    "plot_mode_shapes",
    "plot_orbit",
    "plot_response",
    "plot_run_up",
    "plot_stability_map",
    "plot_time_history",
]

STABLE_COLOUR = "#1f77b4"
UNSTABLE_COLOUR = "#d62728"
MARGINAL_COLOUR = "#ff7f0e"


def new_axes(
    ax: Axes | None, size: tuple[float, float] = (6.4, 4.2), **kw: Any
) -> tuple[Figure, Axes]:
    """``ax`` and its figure, or a new figure of ``size`` (inches) with one subplot."""
    if ax is not None:
        return ax.figure, ax  # type: ignore[return-value]
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot(**kw)


def plot_response(
    curve: xr.Dataset, ax: Axes | None = None, scale: float = 1.0, unit: str = "rad/s"
) -> Figure:
    """Steady whirl vs speed with the balancer (least-vibrating stable state) and without
    (the rotor alone, closed form), and the suppression ratio on a second axis; speeds
    divided by ``scale`` and labelled in ``unit``."""
    fig, ax = new_axes(ax)
    speed = curve["operation_speed"].values / scale
    ax.semilogy(
        speed,
        curve.whirl_without_balancer.values * 1e6,
        color="0.4",
        ls="--",
        label="rotor alone",
    )
    ax.semilogy(
        speed,
        curve.best_whirl.values * 1e6,
        color=STABLE_COLOUR,
        lw=2,
        label="with ABB, stable state",
    )
    if "friction_worst_whirl" in curve:  # rolling friction: a band, not a point
        ax.fill_between(
            speed,
            np.maximum(curve.friction_best_whirl.values, 1e-12) * 1e6,
            curve.friction_worst_whirl.values * 1e6,
            color=STABLE_COLOUR,
            alpha=0.2,
            label="with friction: the balls rest anywhere in the band",
        )
    ax.set_xlabel(f"spin speed ω [{unit}]")
    ax.set_ylabel("whirl radius of C [µm]")
    ratio = ax.twinx()
    ratio.semilogy(speed, curve.suppression.values, color="#2ca02c", lw=1, alpha=0.8)
    ratio.set_ylabel("suppression ratio (with / without) [–]", color="#2ca02c")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Response versus speed")
    return fig


def plot_bifurcation(
    branches: BranchSet,
    ax: Axes | None = None,
    quantity: str = "whirl",
    scale: float = 1.0,
    unit: str | None = None,
) -> Figure:
    """Bifurcation diagram: whirl radius (or ``quantity="tilt"``) along every branch, stable
    solid, unstable dashed; folds ▲, Hopf points ●, branch points ◆.  The parameter is
    divided by ``scale`` and labelled in ``unit`` (default: the registry's, SI)."""
    fig, ax = new_axes(ax)
    along = 1.0 / scale
    scale, label = (1e6, "whirl radius [µm]") if quantity == "whirl" else (1e3, "tilt [mrad]")
    for branch in branches.branches:
        values = (branch.whirl_radius if quantity == "whirl" else branch.tilt) * scale
        stable = np.array([s == "stable" for s in branch.stability])
        for mask, style, colour in ((stable, "-", STABLE_COLOUR), (~stable, "--", UNSTABLE_COLOUR)):
            shown = np.where(mask, values, np.nan)
            ax.plot(branch.parameter * along, shown, ls=style, color=colour, lw=1.6)
    markers = {"fold": ("^", "k"), "hopf": ("o", "#9467bd"), "branch_point": ("D", "#8c564b")}
    for kind, (marker, colour) in markers.items():
        points = [b for b in branches.bifurcations if b.type == kind]
        if points:
            q = np.array([p.state for p in points])
            y = (
                np.hypot(q[:, 0], q[:, 1])
                if quantity == "whirl"
                else np.arccos(np.cos(q[:, 3]) * np.cos(q[:, 4]))
            ) * scale
            ax.plot(
                [p.parameter * along for p in points],
                y,
                ls="none",
                marker=marker,
                color=colour,
                label=kind.replace("_", " "),
            )
    ax.plot([], [], "-", color=STABLE_COLOUR, label="stable")
    ax.plot([], [], "--", color=UNSTABLE_COLOUR, label="unstable")
    ax.set_yscale("log")
    ax.set_xlabel(axis_label(branches.parameter, scale, unit))
    ax.set_ylabel(label)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Branches of equilibria")
    return fig


def plot_stability_map(
    data: xr.Dataset, field: str = "best_whirl", ax: Axes | None = None
) -> Figure:
    """A two-parameter map of ``field`` (default: least stable whirl) with the boundary of the
    region where a stable balanced state exists."""
    fig, ax = new_axes(ax)
    y_dim, x_dim = data[field].dims
    values = data[field].values
    scale = 1e6 if data[field].attrs.get("units") == "m" else 1.0
    unit = "µm" if scale == 1e6 else data[field].attrs.get("units", "")
    mesh = ax.pcolormesh(
        data[x_dim].values, data[y_dim].values, values * scale, shading="auto", cmap="viridis"
    )
    fig.colorbar(mesh, ax=ax, label=f"{field} [{unit}]")
    balanced = data["balanced_stable_exists"].values
    if 0 < balanced.sum() < balanced.size:
        ax.contour(
            data[x_dim].values,
            data[y_dim].values,
            balanced,
            levels=[0.5],
            colors="w",
            linewidths=1.5,
        )
    ax.set_xlabel(axis_label(str(x_dim).replace("_", ".", 1)))
    ax.set_ylabel(axis_label(str(y_dim).replace("_", ".", 1)))
    ax.set_title("Stable balanced state: inside the white line")
    return fig


def axis_label(key: str, scale: float = 1.0, unit: str | None = None) -> str:
    """``key [unit]``: the registry's unit of the parameter ``key`` (values in SI), or
    ``unit`` for values shown multiplied by ``scale``."""
    from ..case import parameter

    shown = unit if unit is not None else parameter(key).unit
    return f"{key} [{shown}]" if shown else key


_CHART_COLOUR = "#c7e9c0"
_CURVE_STYLES = {"hopf": ("-", "#d62728", "Hopf"), "fold": ("--", "#1f77b4", "fold")}
_POINT_MARKERS = {"generalized_hopf": "s", "bogdanov_takens": "D", "cusp": "^"}


def plot_bifurcation_curves(
    curves: Sequence[BifurcationCurve],
    chart: xr.Dataset | None = None,
    ax: Axes | None = None,
    scale: float = 1.0,
    unit: str | None = None,
) -> Figure:
    """Fold and Hopf curves in their two parameters (x: the first, shown × ``scale`` in
    ``unit``; y: the second), their codimension-two points marked, over an optional
    stability chart (:func:`~ballbalancer.analysis.stability_map` on the same two
    parameters, y × x): shaded where a stable balanced state exists."""
    fig, ax = new_axes(ax)
    if chart is not None:
        y_dim, x_dim = chart["balanced_stable_exists"].dims
        ax.pcolormesh(
            chart[x_dim].values * scale,
            chart[y_dim].values,
            chart["balanced_stable_exists"].values,
            shading="auto",
            cmap=ListedColormap(["white", _CHART_COLOUR]),
            vmin=0.0,
            vmax=1.0,
        )
        ax.plot([], [], "s", color=_CHART_COLOUR, label="a stable balanced state exists")
    for kind in ("hopf", "fold"):
        style, colour, name = _CURVE_STYLES[kind]
        for k, curve in enumerate(c for c in curves if c.kind == kind):
            label = f"{name} curve" if k == 0 else None
            ax.plot(curve.first * scale, curve.second, ls=style, color=colour, label=label)
    marked: set[str] = set()
    for curve in curves:
        for point in curve.special:
            label = None if point.type in marked else point.type.replace("_", "–")
            marked.add(point.type)
            marker = _POINT_MARKERS.get(point.type, "o")
            ax.plot(point.first * scale, point.second, marker, color="k", ls="none", label=label)
    if curves:
        keys = curves[0].keys
        ax.set_xlabel(axis_label(keys[0], scale, unit))
        ax.set_ylabel(axis_label(keys[1]))
    ax.legend(loc="best", fontsize="small")
    ax.set_title("Two-parameter bifurcation curves")
    return fig


def plot_time_history(run: Trajectory, axes: np.ndarray | None = None) -> Figure:
    """Whirl radius, tilt, axial displacement z_c and ball angles against time (4 panels)."""
    if axes is None:
        fig = Figure(figsize=(7.0, 7.0), layout="constrained")
        axes = fig.subplots(4, 1, sharex=True)
    else:
        fig = axes[0].figure
    q = run.states
    n = run.n_balls
    axes[0].plot(run.times, np.hypot(q[:, 0], q[:, 1]) * 1e6, color=STABLE_COLOUR)
    axes[0].set_ylabel("whirl [µm]")
    axes[1].plot(
        run.times,
        np.arccos(np.clip(np.cos(q[:, 3]) * np.cos(q[:, 4]), -1, 1)) * 1e3,
        color=UNSTABLE_COLOUR,
    )
    axes[1].set_ylabel("tilt [mrad]")
    axes[2].plot(run.times, q[:, 2] * 1e6, color="0.3")
    axes[2].set_ylabel("z_c [µm]")
    for i in range(n):
        axes[3].plot(run.times, np.degrees(np.mod(q[:, 5 + i], 2 * math.pi)), label=f"β{i + 1}")
    axes[3].set_ylabel("ball angle [deg]")
    axes[3].set_xlabel("time [s]")
    if n:
        axes[3].legend(fontsize=8, ncol=n)
    else:
        axes[3].text(0.5, 0.5, "no balls", ha="center", va="center", transform=axes[3].transAxes)
    if run.driven or not run.profile.is_constant:
        speed = axes[0].twinx()
        speed.plot(run.times, run.omega, color="0.6", lw=0.8)
        speed.set_ylabel("ω [rad/s]", color="0.5")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_title(f"Transient ({run.describe_drive()})")
    return fig


def plot_run_up(
    runs: Sequence[Trajectory], labels: Sequence[str] | None = None, axes: np.ndarray | None = None
) -> Figure:
    """Run-ups side by side: spin speed ω(t) against the translational critical speed
    sqrt(k/M) (top: Sommerfeld capture or passage), the whirl radius, and the balls' speed
    relative to the rotor, β̇ (bottom: balls that stall lag at about −ω)."""
    if axes is None:
        fig = Figure(figsize=(7.0, 7.0), layout="constrained")
        axes = fig.subplots(3, 1, sharex=True)
    else:
        fig = axes[0].figure
    labels = labels or [run.describe_drive() for run in runs]
    for run, label in zip(runs, labels, strict=True):
        (line,) = axes[0].plot(run.times, run.omega, label=label)
        whirl = np.hypot(run.states[:, 0], run.states[:, 1]) * 1e3
        axes[1].plot(run.times, whirl, color=line.get_color(), lw=0.8)
        size = run.states.shape[1] // 2
        rates = run.states[:, size + 5 :]
        axes[2].plot(run.times, rates, color=line.get_color(), lw=0.6, alpha=0.8)
    if runs:
        axes[0].axhline(runs[0].case.critical_speed, color="0.4", ls="--", lw=0.8)
        axes[0].annotate("critical speed", (0.0, runs[0].case.critical_speed), fontsize=8)
    axes[0].set_ylabel("ω [rad/s]")
    axes[1].set_ylabel("whirl [mm]")
    axes[2].set_ylabel("ball speed β̇ [rad/s]")
    axes[2].set_xlabel("time [s]")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].set_title("Run-up with a limited drive")
    return fig


def plot_orbit(run: Trajectory, ax: Axes | None = None) -> Figure:
    """The centre C's orbit in the fixed frame (X, Y), in µm."""
    fig, ax = new_axes(ax, (5.0, 5.0))
    data = run.to_xarray()
    ax.plot(data.X.values * 1e6, data.Y.values * 1e6, lw=0.6, color=STABLE_COLOUR)
    ax.plot(
        data.X.values[-1] * 1e6, data.Y.values[-1] * 1e6, "o", color=UNSTABLE_COLOUR, label="end"
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [µm]")
    ax.set_ylabel("Y [µm]")
    ax.set_title("Orbit of C, fixed frame")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return fig


def plot_ball_positions(equilibrium: Equilibrium, ax: Axes | None = None) -> Figure:
    """Balls on the track (polar, angle β_i from the track axis x'''); touching balls (a contact
    equilibrium) joined by a bar labelled with their normal force."""
    fig, ax = new_axes(ax, (4.5, 4.5), projection="polar")
    colour = {"stable": STABLE_COLOUR, "unstable": UNSTABLE_COLOUR}.get(
        equilibrium.stability.label, MARGINAL_COLOUR
    )
    planes = equilibrium.by_plane(np.asarray(equilibrium.beta))
    for j, betas in enumerate(planes, start=1):  # several planes: plane j on the ring r = j
        ax.plot(np.linspace(0, 2 * math.pi, 200), np.full(200, j), color="0.6", lw=1)
        label = "balls" if len(planes) == 1 else f"plane {j}"
        marker = "osD^v"[(j - 1) % 5]
        ax.plot(betas, np.full(len(betas), j), marker, ms=12, color=colour, label=label)
    forces = np.asarray(
        equilibrium.contact_forces if equilibrium.contact_forces is not None else []
    )
    for (first, second), force in zip(equilibrium.contacts or (), forces, strict=True):
        a, b = planes[first[0] - 1][first[1] - 1], planes[second[0] - 1][second[1] - 1]
        middle = a + 0.5 * math.remainder(b - a, 2 * math.pi)  # touching: a bar, the force
        ax.plot([a, b], [first[0], second[0]], "-", color="k", lw=3, alpha=0.6)
        ax.annotate(f"{force:.3g} N", (middle, first[0] + 0.12), fontsize=6, ha="center")
    polar = cast("PolarAxes", ax)
    polar.set_rticks([])
    polar.set_rlim(0, len(planes) + 0.2)
    if len(planes) > 1:
        ax.legend(loc="lower right", fontsize=7)
    ax.set_title(f"Ball positions on the track [deg] ({equilibrium.stability.label})", fontsize=9)
    return fig


def _mode_marks(
    ax: Axes, diagram: CampbellDiagram, values: np.ndarray, speeds: np.ndarray
) -> np.ndarray:
    """Each mode's ``values`` (per speed and mode) against ``speeds``: forward whirl ▲,
    backward ▼, axial ■ (first and hollow: it often shares √(k/m) with the others), ball
    modes grey dots; the ball modes' mask."""
    grid = np.broadcast_to(speeds[:, None], values.shape)
    ball = diagram.kind == 3  # KINDS.index("ball")
    for marker, sign, label in (("s", 0, "axial"), ("^", 1, "forward"), ("v", -1, "backward")):
        rotor = (diagram.whirl == sign) & ~ball
        if rotor.any():
            style = {"mfc": "none", "ms": 6} if sign == 0 else {"ms": 3}
            ax.plot(grid[rotor], values[rotor], marker, ls="", label=label, **style)
    if ball.any():
        ax.plot(grid[ball], values[ball], ".", color="0.6", ms=2, label="balls")
    return ball


def plot_campbell(
    diagram: CampbellDiagram, ax: Axes | None = None, scale: float = 1.0, unit: str = "rad/s"
) -> Figure:
    """Natural frequencies (fixed frame) against speed: forward whirl ▲, backward ▼, axial
    ■, ball modes grey; the 1X line and the critical speeds (forward solid, backward
    dotted).  Speeds and frequencies are divided by ``scale`` and labelled in ``unit``."""
    fig, ax = new_axes(ax)
    speeds = diagram.speeds / scale
    ball = _mode_marks(ax, diagram, diagram.frequency / scale, speeds)
    ax.plot(speeds, speeds, "k--", lw=0.8, label="1X")
    for value, kind, sense in diagram.critical_speeds:
        line = "-" if sense == "forward" else ":"
        ax.axvline(value / scale, color=UNSTABLE_COLOUR, lw=0.6, ls=line)
        words = f"{kind} {sense[0].upper()} {value / scale:.4g}"
        ax.annotate(words, (value / scale, 0), fontsize=7, rotation=90)
    rotor_values = diagram.frequency[~ball & np.isfinite(diagram.frequency)]
    top = max(float(rotor_values.max(initial=0.0)) / scale, float(speeds.max(initial=0.0)))
    ax.set_ylim(0.0, 1.1 * top)
    ax.set_xlabel(f"rotor speed [{unit}]")
    ax.set_ylabel(f"natural frequency, fixed frame [{unit}]")
    state = "rotor alone" if diagram.state == "rotor" else "balanced state"
    ax.set_title(f"Campbell diagram, {state}")
    ax.legend(fontsize=7)
    return fig


def plot_damping_ratios(
    diagram: CampbellDiagram, ax: Axes | None = None, scale: float = 1.0, unit: str = "rad/s"
) -> Figure:
    """The damping ratio ζ of every mode against speed, the companion of
    :func:`plot_campbell`: forward whirl ▲, backward ▼, axial ■, ball modes grey; ζ < 0 (an
    unstable mode) below the dotted zero line; the critical speeds marked.  Speeds are
    divided by ``scale`` and labelled in ``unit``."""
    fig, ax = new_axes(ax)
    _mode_marks(ax, diagram, diagram.damping, diagram.speeds / scale)
    ax.axhline(0.0, color="k", lw=0.6, ls=":")
    for value, _kind, sense in diagram.critical_speeds:
        ax.axvline(
            value / scale, color=UNSTABLE_COLOUR, lw=0.6, ls="-" if sense == "forward" else ":"
        )
    ax.set_xlabel(f"rotor speed [{unit}]")
    ax.set_ylabel("damping ratio ζ [1]")
    state = "rotor alone" if diagram.state == "rotor" else "balanced state"
    ax.set_title(f"Damping ratios, {state}")
    ax.legend(fontsize=7)
    return fig


def plot_mode_shapes(shapes: ModeShapes, axes: np.ndarray | None = None, modes: int = 6) -> Figure:
    """The lowest ``modes`` modes of :func:`~ballbalancer.analysis.mode_shapes`, one panel
    each: the whirl radius of the shaft's points along the axis
    (:meth:`~ballbalancer.analysis.ModeShapes.whirl_radius`, relative to its largest) over
    the rotor's span (its bearings, balancer planes and ±2 radii of gyration), with the
    mode's frequency, kind, whirl, damping and the balls' share."""
    from ..analysis import KINDS

    count = min(modes, len(shapes))
    if axes is None:
        columns = min(3, max(count, 1))
        rows = max(1, math.ceil(count / columns))
        fig = Figure(figsize=(3.6 * columns, 2.8 * rows), layout="constrained")
        axes = np.atleast_1d(fig.subplots(rows, columns, squeeze=False).ravel())
    else:
        axes = np.atleast_1d(axes).ravel()
        fig = cast(Figure, axes[0].figure)
    case = shapes.case
    radius = math.sqrt(case.rotor.inertia_transverse / case.rotor.mass)
    reach = [2 * radius] + [abs(b.axial_position) for b in case.bearings]
    reach += [abs(p.axial_offset) for p in case.planes]
    z = np.linspace(-max(reach), max(reach), 101)
    for k, ax in enumerate(axes):
        if k >= count:
            ax.set_axis_off()
            continue
        amplitude = shapes.whirl_radius(k, z)
        peak = max(float(amplitude.max()), 1e-300)
        ax.plot(z, amplitude / peak, color=STABLE_COLOUR)
        ax.axhline(0.0, color="0.6", lw=0.8)
        sense = {1.0: " forward", -1.0: " backward"}.get(float(shapes.whirl[k]), "")
        ax.set_title(
            f"{shapes.frequency[k]:.4g} rad/s: {KINDS[int(shapes.kind[k])]}{sense}\n"
            f"ζ = {shapes.damping[k]:.3g}, balls {shapes.ball_share[k]:.0%}",
            fontsize="small",
        )
        ax.set_xlabel("axial position z [m]")
        ax.set_ylabel("whirl amplitude [1]")
        ax.set_ylim(-0.05, 1.1)
    return fig

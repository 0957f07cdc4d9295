"""Interactive 3D view of the spatial geometric characteristic (the paper's Figs. 3–5).

At an equilibrium: the rotor plane (disc), every balancer plane's tilted track, its balls,
the spin axis Z, each track's central axis L2 and, from each ball, the perpendicular to the
spin axis L1i — which meets L2 (d_i = 0, Eqs. 28–33).  Positions are in the rotating
frame ``<xyz>_o`` in mm; ``exaggerate`` multiplies the whirl offset of C (micrometres
otherwise invisible) and ``tilt_exaggerate`` the tilts; by default both are drawn true.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..analysis import rotation_x, rotation_y

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from ..case import Case

__all__ = ["MAX_EXAGGERATION", "characteristic_geometry", "plot_characteristic_3d"]

#: The largest factor on the whirl or the tilts of the 3D view: a whirl of 1 µm drawn 1 m
#: wide, a tilt of 1 µrad drawn as 1 rad; beyond it the drawing overflows, or turns the
#: rotor through whole turns.
MAX_EXAGGERATION = 1e6


def characteristic_geometry(case: Case, q: np.ndarray, plane: int = 0) -> dict[str, np.ndarray]:
    """Points and directions of Eqs. (29)–(31) at state q for balancer plane ``plane``
    (0-based), with the intersections of each perpendicular L1i with the track axis L2
    (closest points, and their distance d_i)."""
    b = case.planes[plane]
    start = 5 + sum(case.layout.planes[:plane])
    centroid, g1, g2 = np.asarray(q[:3]), q[3], q[4]
    body = rotation_x(g1) @ rotation_y(g2)
    track = body @ rotation_y(b.tilt)
    centre = centroid + body @ np.array([b.radial_offset_x, b.radial_offset_y, b.axial_offset])
    axis = track @ np.array([0.0, 0.0, 1.0])
    balls, feet, meets, distances = [], [], [], []
    for beta in q[start : start + b.balls]:
        ball = centre + track @ (b.track_radius * np.array([np.cos(beta), np.sin(beta), 0.0]))
        foot = np.array([0.0, 0.0, ball[2]])  # perpendicular to the spin axis Z
        direction = foot - ball
        # closest points of the lines ball + s·direction and centre + t·axis
        matrix = np.array(
            [[direction @ direction, -direction @ axis], [direction @ axis, -axis @ axis]]
        )
        rhs = np.array([(centre - ball) @ direction, (centre - ball) @ axis])
        s, t = np.linalg.solve(matrix, rhs)
        on_l1, on_l2 = ball + s * direction, centre + t * axis
        balls.append(ball)
        feet.append(foot)
        meets.append(on_l1)
        distances.append(np.linalg.norm(on_l1 - on_l2))
    return {
        "centre": centre,
        "axis": axis,
        "body": body,
        "track": track,
        "balls": np.array(balls),
        "feet": np.array(feet),
        "meets": np.array(meets),
        "distances": np.array(distances),
    }


def plot_characteristic_3d(
    case: Case,
    q: np.ndarray,
    *,
    exaggerate: float = 1.0,
    tilt_exaggerate: float = 1.0,
    title: str | None = None,
) -> go.Figure:
    """Plotly figure (rotate, zoom) of the geometric characteristic at the state ``q``, with
    every balancer plane (the rotor alone: its disc and the spin axis).

    ``exaggerate`` multiplies the whirl offset of C, ``tilt_exaggerate`` the tilts γ₁, γ₂
    (the drawing is then of the exaggerated state, where d_i need not vanish; the legend
    gives d_i of the true state); each a finite factor > 0 and at most
    :data:`MAX_EXAGGERATION` (ValueError naming it otherwise). The scene's axes are fitted to
    everything drawn, with a margin, and the figure resizes with its container."""
    import plotly.graph_objects as go

    for name, value in (("exaggerate", exaggerate), ("tilt_exaggerate", tilt_exaggerate)):
        if not 0 < value <= MAX_EXAGGERATION:  # (False for nan too)
            raise ValueError(
                f"{name} = {value!r}: must be a factor > 0 and <= {MAX_EXAGGERATION:g}"
            )

    shown = np.array(q, dtype=float)
    shown[:2] *= exaggerate
    shown[3:5] *= tilt_exaggerate
    mm = 1e3
    radius = max((plane.track_radius for plane in case.planes), default=0.0) or _rotor_size(shown)
    angles = np.linspace(0, 2 * np.pi, 120)
    ring = np.array([np.cos(angles), np.sin(angles), 0 * angles])
    body = rotation_x(shown[3]) @ rotation_y(shown[4])
    fig = go.Figure()
    u, v = np.meshgrid(np.linspace(0, 1.15 * radius, 8), angles)
    disc = np.stack([u * np.cos(v), u * np.sin(v), 0 * u], axis=-1) @ body.T + shown[:3]
    fig.add_trace(
        go.Surface(
            x=disc[..., 0] * mm,
            y=disc[..., 1] * mm,
            z=disc[..., 2] * mm,
            showscale=False,
            opacity=0.25,
            colorscale=[[0, "#8fb3d9"], [1, "#8fb3d9"]],
            name="rotor plane",
        )
    )
    _line(fig, (body @ (1.15 * radius * ring)).T + shown[:3], "rotor rim", "#1f4e79", 3)
    span = 1.4 * radius + max((abs(p.axial_offset) for p in case.planes), default=0.0)
    _line(fig, np.array([[0, 0, -span], [0, 0, span]]), "spin axis Z", "black", 4)
    for j, plane in enumerate(case.planes):
        true = characteristic_geometry(case, np.asarray(q, dtype=float), j)["distances"]
        _draw_plane(fig, case, shown, j, ring * plane.track_radius, 1.4 * plane.track_radius, true)
    drawn = f" (whirl ×{exaggerate:g}, tilt ×{tilt_exaggerate:g})"
    fig.update_layout(
        title=title
        or "Spatial geometric characteristic: each ball's perpendicular to the "
        "spin axis meets the track axis"
        + (drawn if (exaggerate, tilt_exaggerate) != (1.0, 1.0) else ""),
        scene=_fitted_scene(fig),
        legend={"font": {"size": 10}},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        height=560,
        autosize=True,
    )
    return fig


def _fitted_scene(fig: go.Figure) -> dict[str, object]:
    """Axis ranges around every point drawn (mm), 8 % of the largest extent on each side,
    in true proportion (``aspectmode="data"``), seen from a camera far enough out for the
    whole box to stay in the frame."""
    points = []
    for trace in fig.data:
        xyz = [np.asarray(getattr(trace, name), dtype=float).ravel() for name in "xyz"]
        points.append(np.column_stack(xyz))
    cloud = np.concatenate(points)
    cloud = cloud[np.all(np.isfinite(cloud), axis=1)]
    low, high = cloud.min(axis=0), cloud.max(axis=0)
    pad = 0.08 * float(np.max(high - low)) or 1.0
    ranges = [[float(a - pad), float(b + pad)] for a, b in zip(low, high, strict=True)]
    scene: dict[str, object] = {
        "aspectmode": "data",
        "camera": {"eye": {"x": 1.6, "y": 1.6, "z": 1.0}},
    }
    for name, span in zip("xyz", ranges, strict=True):
        scene[f"{name}axis"] = {"title": f"{name} [mm]", "range": span}
    return scene


def _rotor_size(q: np.ndarray) -> float:
    """A drawing scale for the rotor alone (no track radius): 10× its offset, at least 1 cm."""
    return max(10.0 * float(np.linalg.norm(q[:3])), 0.01)


def _line(
    fig: go.Figure, points: np.ndarray, name: str, color: str, width: int, **kw: object
) -> None:
    """Add a 3D polyline through ``points`` (m, shape (k, 3)), drawn in mm."""
    import plotly.graph_objects as go

    mm = 1e3
    line = {"color": color, "width": width, **kw}
    fig.add_trace(
        go.Scatter3d(
            x=points[:, 0] * mm,
            y=points[:, 1] * mm,
            z=points[:, 2] * mm,
            mode="lines",
            line=line,
            name=name,
        )
    )


def _draw_plane(
    fig: go.Figure,
    case: Case,
    q: np.ndarray,
    plane: int,
    ring: np.ndarray,
    span: float,
    distances: np.ndarray,
) -> None:
    """Plane ``plane``'s track, track axis L2, balls, and the perpendiculars L1i, labelled
    with ``distances`` d_i."""
    import plotly.graph_objects as go

    mm = 1e3
    geo = characteristic_geometry(case, q, plane)
    label = "" if len(case.planes) == 1 else f" (plane {plane + 1})"
    _line(fig, (geo["track"] @ ring).T + geo["centre"], f"ball track{label}", "#c0392b", 5)
    ends = np.array([geo["centre"] - span * geo["axis"], geo["centre"] + span * geo["axis"]])
    _line(fig, ends, f"track axis L2{label}", "#27ae60", 4, dash="dash")
    balls = geo["balls"]
    fig.add_trace(
        go.Scatter3d(
            x=balls[:, 0] * mm,
            y=balls[:, 1] * mm,
            z=balls[:, 2] * mm,
            mode="markers",
            marker={"size": 7, "color": "#e67e22"},
            name=f"balls{label}",
        )
    )
    for k, (ball, foot) in enumerate(zip(balls, geo["feet"], strict=True)):
        name = f"perpendicular L1,{k + 1}{label} (d = {distances[k]:.0e} m)"
        _line(fig, np.array([ball, foot]), name, "#8e44ad", 3)
    fig.add_trace(
        go.Scatter3d(
            x=geo["meets"][:, 0] * mm,
            y=geo["meets"][:, 1] * mm,
            z=geo["meets"][:, 2] * mm,
            mode="markers",
            marker={"size": 4, "color": "#27ae60", "symbol": "diamond"},
            name=f"L1 meets L2{label}",
        )
    )

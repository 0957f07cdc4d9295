"""Interactive 3D view of the spatial geometric characteristic (the paper's Figs. 3–5).

At an equilibrium: the rotor plane (disc), the tilted track, the balls, the spin axis Z, the
track's central axis L2 and, from each ball, the perpendicular to the spin axis L1i — which
meets L2 (d_i = 0, Eqs. 28–33).  Positions are in the rotating frame ``<xyz>_o`` in mm;
``exaggerate`` multiplies the whirl offset of C (micrometres otherwise invisible) — the
angles are drawn true.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from ..case import Case

__all__ = ["characteristic_geometry", "plot_characteristic_3d"]


def _rot_x(a: float) -> np.ndarray:  # active rotation about x (= T1ᵀ)
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:  # active rotation about y (= T2ᵀ, T3ᵀ)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def characteristic_geometry(case: Case, q: np.ndarray) -> dict[str, np.ndarray]:
    """Points and directions of Eqs. (29)–(31) at state q, with the intersections of each
    perpendicular L1i with the track axis L2 (closest points, and their distance d_i)."""
    b = case.balancer
    centroid, g1, g2 = np.asarray(q[:3]), q[3], q[4]
    body = _rot_x(g1) @ _rot_y(g2)
    track = body @ _rot_y(b.tilt)
    centre = centroid + body @ np.array([b.radial_offset_x, b.radial_offset_y, b.axial_offset])
    axis = track @ np.array([0.0, 0.0, 1.0])
    balls, feet, meets, distances = [], [], [], []
    for beta in q[5:]:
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
    case: Case, q: np.ndarray, *, exaggerate: float = 1.0, title: str | None = None
) -> go.Figure:
    """Plotly figure (rotate, zoom) of the geometric characteristic at the state ``q``."""
    import plotly.graph_objects as go

    shown = np.array(q, dtype=float)
    shown[:2] *= exaggerate
    geo = characteristic_geometry(case, shown)
    mm = 1e3
    radius = case.balancer.track_radius
    angles = np.linspace(0, 2 * np.pi, 120)
    ring = np.array([radius * np.cos(angles), radius * np.sin(angles), 0 * angles])
    rotor = (geo["body"] @ (1.15 * ring)).T + shown[:3]
    track = (geo["track"] @ ring).T + geo["centre"]
    fig = go.Figure()
    u, v = np.meshgrid(np.linspace(0, 1.15 * radius, 8), angles)
    disc = np.stack([u * np.cos(v), u * np.sin(v), 0 * u], axis=-1) @ geo["body"].T + shown[:3]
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
    fig.add_trace(
        go.Scatter3d(
            x=rotor[:, 0] * mm,
            y=rotor[:, 1] * mm,
            z=rotor[:, 2] * mm,
            mode="lines",
            line={"color": "#1f4e79", "width": 3},
            name="rotor rim",
        )
    )
    fig.add_trace(
        go.Scatter3d(
            x=track[:, 0] * mm,
            y=track[:, 1] * mm,
            z=track[:, 2] * mm,
            mode="lines",
            line={"color": "#c0392b", "width": 5},
            name="ball track (tilted)",
        )
    )
    span = 1.4 * radius
    fig.add_trace(
        go.Scatter3d(
            x=[0, 0],
            y=[0, 0],
            z=[-span * mm, span * mm],
            mode="lines",
            line={"color": "black", "width": 4},
            name="spin axis Z",
        )
    )
    ends = np.array([geo["centre"] - span * geo["axis"], geo["centre"] + span * geo["axis"]])
    fig.add_trace(
        go.Scatter3d(
            x=ends[:, 0] * mm,
            y=ends[:, 1] * mm,
            z=ends[:, 2] * mm,
            mode="lines",
            line={"color": "#27ae60", "width": 4, "dash": "dash"},
            name="track axis L2",
        )
    )
    fig.add_trace(
        go.Scatter3d(
            x=geo["balls"][:, 0] * mm,
            y=geo["balls"][:, 1] * mm,
            z=geo["balls"][:, 2] * mm,
            mode="markers",
            marker={"size": 7, "color": "#e67e22"},
            name="balls",
        )
    )
    for k, (ball, foot) in enumerate(zip(geo["balls"], geo["feet"], strict=True)):
        fig.add_trace(
            go.Scatter3d(
                x=[ball[0] * mm, foot[0] * mm],
                y=[ball[1] * mm, foot[1] * mm],
                z=[ball[2] * mm, foot[2] * mm],
                mode="lines",
                line={"color": "#8e44ad", "width": 3},
                name=f"perpendicular L1,{k + 1} (d = {geo['distances'][k]:.0e} m)",
            )
        )
    fig.add_trace(
        go.Scatter3d(
            x=geo["meets"][:, 0] * mm,
            y=geo["meets"][:, 1] * mm,
            z=geo["meets"][:, 2] * mm,
            mode="markers",
            marker={"size": 4, "color": "#27ae60", "symbol": "diamond"},
            name="L1 meets L2",
        )
    )
    fig.update_layout(
        title=title
        or "Spatial geometric characteristic: each ball's perpendicular to the "
        "spin axis meets the track axis",
        scene={
            "xaxis_title": "x [mm]",
            "yaxis_title": "y [mm]",
            "zaxis_title": "z [mm]",
            "aspectmode": "data",
        },
        legend={"font": {"size": 10}},
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        height=560,
    )
    return fig

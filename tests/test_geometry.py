"""The geometric characteristic d_i (Eqs. 28–33) for any state and track placement."""

import numpy as np
import pytest

from ballbalancer.case import PARAMETER_NAMES
from ballbalancer.model import (
    characteristic_distance,
    characteristic_terms,
    derive,
    identical,
    symbols_for,
)
from helpers import SEED, random_parameters, random_state


def _rot_x(a: float) -> np.ndarray:  # active rotation about x
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _distance_by_line_geometry(q: np.ndarray, p: dict[str, float]) -> np.ndarray:
    """Independent computation: the common perpendicular of two 3D lines, from the figure."""
    centroid, g1, g2 = q[:3], q[3], q[4]
    body = _rot_x(g1) @ _rot_y(g2)  # pitch about x, then yaw about the new y'
    track = body @ _rot_y(p["theta"])
    centre = centroid + body @ np.array([p["e_x"], p["e_y"], p["e_z"]])
    axis = track @ np.array([0.0, 0.0, 1.0])
    result = []
    for beta in q[5:]:
        ball = centre + track @ (p["R"] * np.array([np.cos(beta), np.sin(beta), 0.0]))
        towards_spin_axis = -np.array([ball[0], ball[1], 0.0])
        normal = np.cross(towards_spin_axis, axis)
        result.append((ball - centre) @ normal / np.linalg.norm(normal))
    return np.array(result)


def test_matches_line_geometry_at_random_states() -> None:
    rng = np.random.default_rng(SEED)
    for n_balls in (1, 2, 4):
        for _ in range(20):
            params = dict(zip(PARAMETER_NAMES, random_parameters(rng), strict=True))
            q, _ = random_state(rng, n_balls)
            d = characteristic_distance(q[:5], q[5:], params)
            np.testing.assert_allclose(d, _distance_by_line_geometry(q, params), atol=1e-15)
            assert np.abs(d).max() > 1e-9  # a generic state is not an equilibrium


@pytest.mark.parametrize("frame", ["rotating", "stationary"])
def test_numerator_is_the_ball_equation_for_any_mounting(frame: str) -> None:
    """Δ_i·(L_1i × L_2) ≡ E_βi / (m_b ω²) with offsets too: d_i = 0 at every equilibrium."""
    model = derive(2, torsional_damping_frame=frame)
    s = model.symbols
    for i in range(2):
        numerator, _ = characteristic_terms(s, i)
        ball_equation = model.equilibrium.equations[5 + i]
        assert identical(numerator * s.p("m_b") * s.p("omega") ** 2, ball_equation)


def test_planar_rotor_distances() -> None:
    """θ = 0, γ = 0, whirl (x, y): d = R (x sin β − y cos β) / |r_B|, the planar lever arm."""
    s = symbols_for(1)
    assert s.n_balls == 1
    params = dict.fromkeys(PARAMETER_NAMES, 0.0) | {"R": 0.05}
    q = np.array([1e-3, 2e-3, 0, 0, 0])
    betas = np.array([0.0, 0.7, 2.0])
    ball_radius = np.hypot(1e-3 + 0.05 * np.cos(betas), 2e-3 + 0.05 * np.sin(betas))
    expected = 0.05 * (1e-3 * np.sin(betas) - 2e-3 * np.cos(betas)) / ball_radius
    np.testing.assert_allclose(characteristic_distance(q, betas, params), expected, atol=1e-18)


def test_undefined_on_the_spin_axis() -> None:
    """A ball on the spin axis has no perpendicular: d is NaN, not a number made up."""
    params = dict.fromkeys(PARAMETER_NAMES, 0.0) | {"R": 0.05}
    q = np.array([-0.05, 0.0, 0.0, 0.0, 0.0])
    d = characteristic_distance(q, np.array([0.0, 1.0]), params)
    assert np.isnan(d[0]) and np.isfinite(d[1])

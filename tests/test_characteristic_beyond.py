"""The geometric characteristic d_i = 0 (Eqs. 28–33) beyond the paper, at the equilibria the
compiled solver finds, checked with the plain-numpy geometry of the 3D view: it holds with
several planes, track offsets, couple unbalance, bearings and rolling balls; with gravity
along a tilted track it fails, and the generalised statement holds instead — the ball's
steady resultant force, inertial plus weight, is normal to its track
(``docs/geometric-characteristic.md``; the symbolic identity behind both is
``tests/test_general_rotor.py::test_characteristic_numerator_is_the_ball_equation``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ballbalancer import Case, load_case, reference_case
from ballbalancer.analysis import find_equilibria
from ballbalancer.plot import characteristic_geometry

TWO_PLANE = load_case(Path(__file__).parent.parent / "examples" / "two-plane.toml")


def _tilted_two_plane() -> Case:
    return TWO_PLANE.with_overrides(
        {
            "balancer[1].tilt": "4 deg",
            "balancer[2].tilt": "-7 deg",
            "balancer[2].radial_offset_x": 0.01,
        }
    )


CASES = {
    "two planes, tilts, offsets": _tilted_two_plane(),
    "couple unbalance on bearings": _tilted_two_plane().with_overrides(
        {"rotor.couple_unbalance": "0.3 deg", "rotor.couple_unbalance_angle": "40 deg"}
    ),
    "rolling balls": reference_case().with_overrides(
        {"balancer.ball_radius": "6 mm", "balancer.tilt": "8 deg", "balancer.balls": 3}
    ),
}


def _vertical(tilt: str) -> Case:
    data = reference_case().with_overrides({"balancer.tilt": tilt}).to_dict()
    data["environment"] = {"gravity": "9.81 m/s^2", "gravity_direction": "-spin"}
    return Case.from_dict(data)


@pytest.mark.parametrize("name", list(CASES))
def test_characteristic_holds_without_gravity(name: str) -> None:
    case = CASES[name]
    found = find_equilibria(case)
    assert len(found) >= 2
    radius = max(plane.track_radius for plane in case.planes)
    checked = 0
    for eq in found.equilibria:
        # d_i = 0 comes from ball i's own steady equation: a ball pressed by a touching
        # neighbour (a chain of rolling balls) carries a contact force there instead
        if eq.contacts:
            continue
        checked += 1
        assert np.abs(eq.d).max() < 1e-9 * radius  # the solver's d_i
        for j in range(len(case.planes)):  # and the 3D view's, from numpy geometry
            distances = characteristic_geometry(case, eq.coordinates, j)["distances"]
            assert np.abs(distances).max() < 1e-9 * radius
    assert checked >= 2


def _tangential_share(case: Case, q: np.ndarray) -> np.ndarray:
    """|t·(ω² ρ + g)| / |ω² ρ + g| of each ball: the share of its steady resultant (per unit
    mass, in the rotating frame: centrifugal plus weight) along the track."""
    omega, g = case.operation.speed, case.environment.gravity
    geo = characteristic_geometry(case, q)
    shares = []
    for ball, beta in zip(geo["balls"], q[5:], strict=True):
        tangent = geo["track"] @ np.array([-np.sin(beta), np.cos(beta), 0.0])
        force = omega**2 * np.array([ball[0], ball[1], 0.0]) + np.array([0.0, 0.0, -g])
        shares.append(abs(tangent @ force) / np.linalg.norm(force))
    return np.array(shares)


@pytest.mark.parametrize("speed", [150.0, 297.0])
def test_gravity_along_a_tilted_track_generalises_the_characteristic(speed: float) -> None:
    """Vertical rotor, track tilted 5°: d_i ≠ 0 (of order g sin θ / ω²), while the
    resultant force on each ball is normal to the track to rounding."""
    case = _vertical("5 deg").with_overrides({"operation.speed": speed})
    found = find_equilibria(case)
    assert found.equilibria
    scale = 9.81 * np.sin(np.radians(5)) / speed**2
    for eq in found.equilibria:
        assert np.abs(eq.d).max() > 1e-3 * scale
        assert _tangential_share(case, eq.coordinates).max() < 1e-9


def test_gravity_on_an_untilted_track_nearly_keeps_the_characteristic() -> None:
    """θ = 0: the weight lies along the track axis but for the rotor's own small tilt γ, so
    d_i is only of order γ g / ω² — below 1 % of a 5° track's g sin 5° / ω² — and the
    resultant is normal to the track."""
    case = _vertical("0 deg")
    found = find_equilibria(case)
    tilted = 9.81 * np.sin(np.radians(5)) / case.operation.speed**2
    for eq in found.equilibria:
        assert np.abs(eq.d).max() < 1e-2 * tilted
        assert _tangential_share(case, eq.coordinates).max() < 1e-9

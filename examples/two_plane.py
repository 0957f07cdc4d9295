"""The two-plane rotor of ``two-plane.toml`` (Rodrigues, Champneys, Friswell & Wilson,
Int. J. Non-Linear Mech. 43 (2008) 527): how heavy must the balls be?

Their result: with two balls in each of two planes, a balanced state exists iff the ball
mass is at least ε/4 (here 2.5 g a ball, for ε = 10 mm on a 1 kg rotor, R = 1 m).  Its
existence is not its stability: just above the threshold it is stable, while with balls ten
times heavier it is not (at this speed).

Run:  python examples/two_plane.py   (CI runs it: tests/test_examples.py)
"""

from __future__ import annotations

from pathlib import Path

from ballbalancer import Case, find_equilibria, load_case


def with_ball_mass(case: Case, mass: float) -> Case:
    """``case`` with every ball of ``mass`` (kg)."""
    data = case.to_dict()
    for plane in data["balancer"]:
        plane["ball_mass"] = mass
    return Case.from_dict(data)


def main() -> None:
    case = load_case(Path(__file__).with_name("two-plane.toml"))
    threshold = case.rotor.eccentricity / 4  # kg, with M = 1 kg and R = 1 m
    print(f"threshold ε/4 = {threshold * 1e3:.2f} g a ball")
    for share in (0.9, 1.1, 10.0):
        found = find_equilibria(with_ball_mass(case, share * threshold))
        balanced = [e for e in found if e.balanced]
        stable = [e for e in balanced if e.stability.label != "unstable"]
        print(
            f"  m_b = {share:4.1f} × ε/4: {len(balanced)} balanced states, "
            f"{len(stable)} of them stable"
        )
        assert bool(balanced) == (share > 1)


if __name__ == "__main__":
    main()

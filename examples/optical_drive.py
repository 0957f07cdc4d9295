"""The optical-disc drive of ``optical-drive.toml``: its design questions, answered.

Run:  python examples/optical_drive.py   (CI runs it: tests/test_examples.py)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ballbalancer import find_equilibria, load_case, response_curve
from ballbalancer.analysis import campbell

RPM = 60 / (2 * np.pi)  # rpm per rad/s


def main() -> None:
    case = load_case(Path(__file__).with_name("optical-drive.toml"))
    speed = case.operation.speed

    # 1. The critical speeds of the rotor alone: where a rotor mode meets 1X.
    diagram = campbell(case, np.linspace(10.0, 1.2 * speed, 240))
    print("critical speeds (rotor alone, fixed frame):")
    for omega, mode, whirl in diagram.critical_speeds:
        print(f"  {omega * RPM:7.0f} rpm  {mode:11s} {whirl}")
    highest = max(omega for omega, _, _ in diagram.critical_speeds)
    assert speed > 2 * highest, "the drive must run well above its critical speeds"

    # 2. At the operating speed: the stable balanced state and what it leaves.
    found = find_equilibria(case)
    balanced = [e for e in found if e.balanced and e.stability.label != "unstable"]
    assert balanced, "no stable balanced state at the operating speed"
    best = min(balanced, key=lambda e: e.whirl_radius)
    curve = response_curve(case, [speed])
    alone = float(curve["whirl_without_balancer"][0])
    print(
        f"at {speed * RPM:.0f} rpm: balanced state {best.stability.label} "
        f"(largest Re λ {best.stability.max_real:.3g} /s), whirl {best.whirl_radius * 1e6:.2f} µm "
        f"against {alone * 1e6:.1f} µm without the balancer "
        f"({best.whirl_radius / alone:.1%} left), tilt {best.tilt * 1e3:.2f} mrad"
    )
    assert best.whirl_radius < 0.1 * alone

    # 3. The balancing capacity against the disc's unbalance.
    plane = case.planes[0]
    capacity = plane.balls * plane.ball_mass * plane.track_radius
    need = case.rotor.mass * case.rotor.eccentricity
    print(f"capacity n m_b R = {capacity * 1e5:.2f} g cm for {need * 1e5:.2f} g cm of unbalance")
    assert capacity > need


if __name__ == "__main__":
    main()

"""The angle grinder of ``grinder.toml``: its design questions, answered.

Run:  python examples/grinder.py   (CI runs it: tests/test_examples.py)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ballbalancer import continuation, find_equilibria, load_case, response_curve
from ballbalancer.analysis import campbell

RPM = 60 / (2 * np.pi)  # rpm per rad/s


def main() -> None:
    case = load_case(Path(__file__).with_name("grinder.toml"))
    speed = case.operation.speed

    # 1. The critical speeds: the hand-arm support puts them far below the operating speed.
    diagram = campbell(case, np.linspace(5.0, 300.0, 300))
    print("critical speeds (rotor alone, fixed frame):")
    for omega, mode, whirl in diagram.critical_speeds:
        print(f"  {omega * RPM:6.0f} rpm  {mode:11s} {whirl}")
    print(f"operating speed {speed * RPM:.0f} rpm")

    # 2. At the operating speed, with the track in the plane of the mass centre: three balls
    # on a planar track (θ = 0) balance on a one-parameter family of states, stable across it.
    found = find_equilibria(case)
    balanced = [e for e in found if e.balanced and e.stability.label != "unstable"]
    assert balanced, "no stable balanced state at the operating speed"
    best = min(balanced, key=lambda e: e.whirl_radius)
    alone = float(response_curve(case, [speed])["whirl_without_balancer"][0])
    print(
        f"track in the plane of G: balanced ({best.stability.label}, a family of "
        f"dimension {best.stability.family_dimension}), whirl {best.whirl_radius * 1e9:.1f} nm "
        f"against {alone * 1e6:.1f} µm without the balancer"
    )
    assert best.stability.family_dimension == 1 and best.whirl_radius < 1e-3 * alone

    # 3. The track offset from that plane: the balanced state turns unstable (a real
    # eigenvalue: the balls creep off it), the faster the larger the offset.
    offsets = continuation(case, "balancer.axial_offset", 0.0, 0.02)
    branch = min(offsets.branches, key=lambda b: float(np.nanmin(b.whirl_radius)))
    print("track offset from the plane of G -> growth rate of the balanced state:")
    rates = []
    for offset in (0.002, 0.005, 0.01, 0.02):
        rate = float(np.interp(offset, branch.parameter, branch.max_real))
        rates.append(rate)
        print(f"  {offset * 1e3:4.0f} mm: largest Re λ {rate:7.3f} /s")
    assert rates[0] > 0 and np.all(np.diff(rates) > 0)


if __name__ == "__main__":
    main()

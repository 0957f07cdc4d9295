"""The washer drum of ``washer-two-rings.toml``: one ball ring or two?

Run:  python examples/washer_drum.py   (CI runs it: tests/test_examples.py)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ballbalancer import Case, find_equilibria, load_case
from ballbalancer.analysis import rotor_alone

RPM = 60 / (2 * np.pi)  # rpm per rad/s


def best_state(case: Case) -> tuple[float, float, str]:
    """The least-whirling stable equilibrium: (whirl at G in m, tilt in rad, stability)."""
    stable = [e for e in find_equilibria(case) if e.stability.label != "unstable"]
    best = min(stable, key=lambda e: e.whirl_radius)
    return best.whirl_radius, best.tilt, best.stability.label


def main() -> None:
    two = load_case(Path(__file__).with_name("washer-two-rings.toml"))
    data = two.to_dict()
    data["balancer"] = data["balancer"][1:]  # the front ring alone
    one = Case.from_dict(data)
    alone = rotor_alone(two)
    print(f"spin at {two.operation.speed * RPM:.0f} rpm; static and couple unbalance")
    rows = {}
    for name, case in (("no ring", alone), ("front ring", one), ("two rings", two)):
        whirl, tilt, label = best_state(case)
        rows[name] = (whirl, tilt)
        print(f"  {name:10s}: whirl {whirl * 1e3:6.3f} mm, tilt {tilt * 1e3:6.2f} mrad ({label})")
    # One ring cannot cancel a couple: it leaves a tilt; two rings cancel both.
    assert rows["front ring"][1] > 0.5 * rows["no ring"][1]
    assert rows["two rings"][0] < 1e-3 * rows["no ring"][0]
    assert rows["two rings"][1] < 1e-3 * rows["no ring"][1]


if __name__ == "__main__":
    main()

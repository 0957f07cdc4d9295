"""Built-in example cases."""

from __future__ import annotations

import math

from ._case import Balancer, Case, Operation, Rotor, Support

__all__ = ["reference_case"]


def reference_case() -> Case:
    """Return the reference case: a 1 kg rotor with a two-ball balancer tilted by 1 deg.

    The rotor runs at three times the translational critical speed ``sqrt(k / M)``, well in
    the supercritical range where an automatic ball balancer can work. The same case ships as
    ``ballbalancer/data/reference.toml``.

    Returns
    -------
    Case
        ``m`` = 1 kg, ``eps`` = 0.5 mm, ``psi`` = 0, ``J_T`` = 2e-3 kg m^2,
        ``J_p`` = 4e-3 kg m^2 (a thin disc, the limit ``J_p = 2 J_T``), ``k`` = 1e4 N/m,
        ``c`` = 20 N s/m, ``k_T`` = 1e3 N m/rad, ``c_T`` = 1 N m s/rad (rotating frame),
        ``n`` = 2, ``m_b`` = 10 g, ``R`` = 50 mm, ``theta`` = 1 deg, ``c_b`` = 0.01 N m s/rad,
        no track offsets, and ``omega = 3 sqrt(k / (m + n m_b))`` rad/s.

    Examples
    --------
    >>> case = reference_case()
    >>> round(case.operation.speed, 4)
    297.0443
    >>> round(case.operation.speed / case.critical_speed, 12)
    3.0
    """
    rotor = Rotor(
        mass=1.0,
        eccentricity=0.5e-3,
        unbalance_angle=0.0,
        inertia_transverse=2e-3,
        inertia_polar=4e-3,
    )
    support = Support(
        stiffness=1e4,
        damping=20.0,
        torsional_stiffness=1e3,
        torsional_damping=1.0,
        torsional_damping_frame="rotating",
    )
    balancer = Balancer(
        balls=2,
        ball_mass=10e-3,
        track_radius=50e-3,
        tilt=math.radians(1.0),
        ball_damping=0.01,
    )
    total_mass = rotor.mass + balancer.balls * balancer.ball_mass
    operation = Operation(speed=3.0 * math.sqrt(support.stiffness / total_mass))
    return Case(rotor=rotor, support=support, balancer=balancer, operation=operation)

"""The sections of a case as frozen, validated dataclasses with SI float fields.

``[rotor]``, ``[support]`` (with its ``[[support.bearing]]`` entries), ``[balancer]`` (one
table, or an array of tables: one per plane), ``[operation]`` and the optional
``[environment]``.  Each field is a registry entry (:mod:`._registry`): its symbol,
dimension, bounds, description and whether it may be swept or continued are declared here,
once, and
:data:`PARAMETERS` collects them.  Validation is :class:`._section.Section`'s.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, ClassVar

from ._errors import CaseError
from ._registry import (
    NON_NEGATIVE,
    POSITIVE,
    Bounds,
    Parameter,
    Registry,
    choice,
    count,
    curve,
    quantity,
)
from ._section import (
    DRIVE_TYPES,
    FRAME_EXPLANATION,
    FRAMES,
    GRAVITY_CHOICES,
    DriveType,
    GravityDirection,
    Section,
    TorsionalDampingFrame,
)

__all__ = [
    "DEFAULT_RESTITUTION",
    "PARAMETERS",
    "SECTIONS",
    "Balancer",
    "Bearing",
    "Drive",
    "Environment",
    "Operation",
    "Rotor",
    "Support",
    "parameter",
    "split_key",
]

_LINEAR_MOTOR = ("torque_at_zero_speed", "torque_slope")
# Rounding in user-given inertias (e.g. a thin disc with J_p = 2 J_T exactly) must not fail.
_INERTIA_SLACK = 1e-9
_TILT_DESCRIPTION = "tilt θ of the track plane against the plane normal to the shaft"
_TILT = Bounds(
    -math.pi / 2, math.pi / 2, low_open=True, high_open=True, display=("-90 deg", "90 deg")
)


def _offset(symbol: str, description: str) -> Any:
    """A displacement of the track from its place in the paper (0: the paper's placement;
    radial offsets in the rotating frame)."""
    return quantity(symbol, "length", f"{description} (0: the paper)", default=0.0)


@dataclass(frozen=True)
class Rotor(Section):
    """The rigid rotor: mass, unbalance and central inertia (SI floats after construction;
    unit strings such as ``"5 g"`` are accepted and converted).

    The static unbalance is given as ``eccentricity`` or as ``unbalance`` (m ε), never both;
    after construction :attr:`eccentricity` holds ε either way.  ``couple_unbalance`` χ
    tilts the principal axes about the body axis (cos ψ_χ, sin ψ_χ, 0); None: no couple."""

    section: ClassVar[str] = "rotor"

    mass: float = quantity("m", "mass", "rotor mass m without the balls", bounds=POSITIVE)
    eccentricity: float = quantity(
        "eps",
        "length",
        "distance ε of the mass centre G from the shaft axis",
        bounds=NON_NEGATIVE,
        alternatives=("unbalance",),
    )
    unbalance_angle: float = quantity(
        "psi", "angle", "angular position ψ of the unbalance in the rotating frame"
    )
    inertia_transverse: float = quantity(
        "J_T", "inertia", "central transverse moment of inertia J_T about G", bounds=POSITIVE
    )
    inertia_polar: float = quantity(
        "J_p",
        "inertia",
        "central polar moment of inertia J_p about the shaft axis; "
        "J_p <= 2 J_T (a rigid body's principal moments)",
        bounds=POSITIVE,
    )
    unbalance: float | None = quantity(
        None,
        "unbalance",
        "static unbalance m ε, instead of eccentricity (ε = unbalance / mass)",
        bounds=NON_NEGATIVE,
        default=None,
        alternatives=("eccentricity",),
    )
    couple_unbalance: float | None = quantity(
        "chi",
        "angle",
        "couple unbalance: tilt χ of the principal axes against the shaft axis",
        bounds=_TILT,
        default=None,
    )
    couple_unbalance_angle: float | None = quantity(
        "psi_chi",
        "angle",
        "direction ψ_χ in the rotating frame of the axis the principal axes tilt about; "
        "only with couple_unbalance (default 0)",
        default=None,
    )

    def __post_init__(self) -> None:
        raw = self._validate()
        if raw["eccentricity"] is not None and raw["unbalance"] is not None:
            raise CaseError(
                self.section,
                "unbalance",
                raw["unbalance"],
                "give eccentricity or unbalance, not both",
            )
        if raw["unbalance"] is None:
            self._require(("eccentricity",), "or give unbalance (mass times eccentricity)")
        else:
            assert self.unbalance is not None
            object.__setattr__(self, "eccentricity", self.unbalance / self.mass)
        if raw["couple_unbalance"] is None:
            self._forbid(raw, ("couple_unbalance_angle",), "without couple_unbalance")
        limit = 2.0 * self.inertia_transverse
        if self.inertia_polar > limit * (1.0 + _INERTIA_SLACK):
            raise CaseError(
                self.section,
                "inertia_polar",
                raw["inertia_polar"],
                f"must be <= 2 * inertia_transverse = {limit:g} kg m^2",
                detail="the principal moments of inertia of a rigid body obey J_p <= J_T + J_T",
            )

    def table(self) -> dict[str, Any]:
        """As :meth:`Section.table`, with the static unbalance in the form it was given."""
        values = super().table()
        if self.unbalance is not None:
            del values["eccentricity"]
        return values

    @property
    def couple(self) -> bool:
        """Whether the rotor has a couple unbalance."""
        return self.couple_unbalance is not None


@dataclass(frozen=True)
class Bearing(Section):
    """A bearing at an axial station: a spring on the x, y displacement of the rotor point
    P_b = C + z_b·(rotor axis) in the rotating frame (or along the fixed X, Y axes with
    ``stiffness_x`` ≠ ``stiffness_y``), a damper on its absolute velocity."""

    section: ClassVar[str] = "support.bearing"

    axial_position: float = quantity(
        "z_brg", "length", "axial position z_b of the bearing, from G along the rotor axis"
    )
    damping: float = quantity(
        "c_brg",
        "damping",
        "viscous damping of the bearing (absolute velocity)",
        bounds=NON_NEGATIVE,
    )
    stiffness: float | None = quantity(
        "k_brg",
        "stiffness",
        "radial stiffness of the bearing (isotropic)",
        bounds=POSITIVE,
        default=None,
        alternatives=("stiffness_x", "stiffness_y"),
    )
    stiffness_x: float | None = quantity(
        "kx_brg",
        "stiffness",
        "stiffness along the fixed X axis (anisotropic bearing, with stiffness_y)",
        bounds=POSITIVE,
        default=None,
        alternatives=("stiffness",),
    )
    stiffness_y: float | None = quantity(
        "ky_brg",
        "stiffness",
        "stiffness along the fixed Y axis (anisotropic bearing, with stiffness_x)",
        bounds=POSITIVE,
        default=None,
        alternatives=("stiffness",),
    )

    def __post_init__(self) -> None:
        raw = self._validate()
        if raw["stiffness"] is not None:
            self._forbid(raw, ("stiffness_x", "stiffness_y"), "with stiffness (isotropic)")
        elif raw["stiffness_x"] is None and raw["stiffness_y"] is None:
            self._require(("stiffness",), "or give stiffness_x and stiffness_y (anisotropic)")
        else:
            self._require(("stiffness_x", "stiffness_y"), "or give stiffness (isotropic)")

    @property
    def anisotropic(self) -> bool:
        """Whether the stiffnesses along X and Y differ."""
        return self.stiffness is None and self.stiffness_x != self.stiffness_y

    @property
    def mean_stiffness(self) -> float:
        """The stiffness (the mean of X and Y for an anisotropic bearing)."""
        if self.stiffness is not None:
            return self.stiffness
        return 0.5 * (self.stiffness_x + self.stiffness_y)  # type: ignore[operator]


_CENTROID_KEYS = (
    "stiffness",
    "damping",
    "torsional_stiffness",
    "torsional_damping",
    "torsional_damping_frame",
)
_AXIAL_KEYS = ("axial_stiffness", "axial_damping")


@dataclass(frozen=True)
class Support(Section):
    """How the rotor is held: the paper's isotropic supports at the centroid (the same
    stiffness in x, y and z; k, c, k_T, c_T), or ``bearings`` at axial stations with an
    axial spring and damper on z_c (then the centroid keys are left out, None)."""

    section: ClassVar[str] = "support"

    stiffness: float | None = quantity(
        "k", "stiffness", "translational stiffness k", bounds=POSITIVE
    )
    damping: float | None = quantity(
        "c", "damping", "translational viscous damping c", bounds=NON_NEGATIVE
    )
    torsional_stiffness: float | None = quantity(
        "k_T", "torsional_stiffness", "tilting stiffness k_T (both axes)", bounds=POSITIVE
    )
    torsional_damping: float | None = quantity(
        "c_T", "torsional_damping", "tilting viscous damping c_T", bounds=NON_NEGATIVE
    )
    torsional_damping_frame: TorsionalDampingFrame | None = choice(
        "which tilt rates c_T acts on: 'rotating' (the paper's rotating-frame rates) or "
        "'stationary' (dampers fixed to the frame); required, never assumed",
        FRAMES,
        note=FRAME_EXPLANATION,
    )
    axial_stiffness: float | None = quantity(
        "k_z", "stiffness", "axial stiffness on z_c (with bearings)", bounds=POSITIVE, default=None
    )
    axial_damping: float | None = quantity(
        "c_z", "damping", "axial damping on z_c (with bearings)", bounds=NON_NEGATIVE, default=None
    )
    bearings: tuple[Bearing, ...] = ()

    def __post_init__(self) -> None:
        raw = self._validate()
        bearings = tuple(self.bearings)
        object.__setattr__(self, "bearings", bearings)
        for b, bearing in enumerate(bearings, start=1):
            if not isinstance(bearing, Bearing):
                raise CaseError(f"support.bearing[{b}]", None, bearing, "must be a Bearing")
        if not bearings:
            self._require(_CENTROID_KEYS, "")
            self._forbid(raw, _AXIAL_KEYS, "without [[support.bearing]] entries")
            return
        self._forbid(raw, _CENTROID_KEYS, "with [[support.bearing]] entries (use their keys)")
        self._require(_AXIAL_KEYS, "bearings hold the rotor radially only")
        positions = {bearing.axial_position for bearing in bearings}
        if len(positions) < 2:
            raise CaseError(
                "support.bearing",
                "axial_position",
                sorted(positions)[0],
                "needs bearings at two or more different axial positions",
                detail="bearings at one station leave the rotor free to tilt",
            )

    @property
    def anisotropic(self) -> bool:
        """Whether some bearing's stiffness differs along X and Y (time-periodic)."""
        return any(bearing.anisotropic for bearing in self.bearings)

    @property
    def radial_stiffness(self) -> float:
        """k, or with bearings the sum of their (mean) stiffnesses."""
        if not self.bearings:
            return self.stiffness  # type: ignore[return-value]
        return sum(bearing.mean_stiffness for bearing in self.bearings)


#: The most balls on one plane: the equilibrium search of n = 24 takes 23 s from an empty
#: cache on a 2-core machine (sympy derives it in 3 s; its 2925 starts take the rest), and
#: its cost grows with the starts and the (5+n)² Jacobians; real balancers carry 2–16.
MAX_BALLS = 32

#: The coefficient of restitution of ball–ball impacts when ``balancer.restitution`` is left
#: out: steel balls meeting at a few cm/s in the damping oil of a balancer race lose much of
#: their relative speed (wet impacts rebound far less than dry ones).
DEFAULT_RESTITUTION = 0.5


@dataclass(frozen=True)
class Balancer(Section):
    """One plane of the automatic ball balancer, with its tilted ("skew-mounted") track.

    ``balls = 0`` (the rotor alone) needs no other key.  With ``ball_radius`` the balls are
    uniform spheres rolling without slip on the track; None: point masses that slide."""

    section: ClassVar[str] = "balancer"

    balls: int = count(
        "number of balls n (0: the rotor alone)", bounds=Bounds(low=0, high=MAX_BALLS)
    )
    ball_mass: float = quantity("m_b", "mass", "mass m_b of each ball", bounds=POSITIVE)
    track_radius: float = quantity(
        "R", "length", "radius R of the circle of the ball centres", bounds=POSITIVE
    )
    tilt: float = quantity("theta", "angle", _TILT_DESCRIPTION, bounds=_TILT)
    ball_damping: float = quantity(
        "c_b",
        "ball_damping",
        "viscous damping c_b of a ball relative to the track (torque per relative angular "
        "speed; a linear damper of c N s/m at the track radius R gives c_b = c R^2)",
        bounds=NON_NEGATIVE,
    )
    axial_offset: float = _offset("e_z", "axial offset e_z of the track centre from G")
    radial_offset_x: float = _offset("e_x", "radial offset e_x of the track centre, rotating frame")
    radial_offset_y: float = _offset("e_y", "radial offset e_y of the track centre, rotating frame")
    ball_radius: float | None = quantity(
        "r",
        "length",
        "radius r of each ball, rolling without slip (I = 2/5 m_b r^2); left out: sliding "
        "point masses",
        bounds=POSITIVE,
        default=None,
    )

    rolling_friction: float | None = quantity(
        None,
        "ratio",
        "Coulomb rolling resistance mu of the balls: a resisting tangential force up to "
        "mu N_i, N_i the ball's normal force on the race; left out: none",
        bounds=NON_NEGATIVE,
        default=None,
    )
    restitution: float | None = quantity(
        None,
        "ratio",
        "coefficient of restitution e of the impacts between neighbouring balls (contact is "
        f"on whenever ball_radius is given; 1: elastic, 0: plastic); left out: "
        f"{DEFAULT_RESTITUTION:g}",
        bounds=Bounds(low=0.0, high=1.0),
        default=None,
    )
    contact_stiffness: float | None = quantity(
        None,
        "contact_stiffness",
        "Hertz stiffness K of the ball-ball contact, F = K delta^1.5: given, transients use "
        "the compliant Hertz-Tsuji law (Radau); left out, rigid balls and event-driven "
        "impacts (steel: (4/3) E/(2(1-nu^2)) sqrt(r/2), E = 210 GPa, nu = 0.3)",
        bounds=POSITIVE,
        default=None,
    )

    @property
    def contact(self) -> bool:
        """Whether the balls of this plane touch (they have a radius, and neighbours)."""
        return self.ball_radius is not None and self.balls >= 2

    @property
    def contact_angle(self) -> float:
        """δ = 2 arcsin(r/R) (rad): the angle between the centres of two touching balls."""
        if self.ball_radius is None:
            raise ValueError("balancer.ball_radius: point-mass balls do not touch")
        return 2.0 * math.asin(self.ball_radius / self.track_radius)

    @property
    def effective_restitution(self) -> float:
        """``restitution``, or :data:`DEFAULT_RESTITUTION` when left out."""
        return DEFAULT_RESTITUTION if self.restitution is None else self.restitution

    def __post_init__(self) -> None:
        raw = self._validate()
        if self.balls == 0:
            return
        self._require(("ball_mass", "track_radius", "tilt", "ball_damping"), "")
        if self.ball_radius is None:
            for name in ("restitution", "contact_stiffness"):
                if getattr(self, name) is not None:
                    raise CaseError(
                        self.section,
                        name,
                        raw[name],
                        "needs ball_radius: only balls with a radius touch",
                        detail="give ball_radius, or leave this out for point-mass balls",
                    )
            return
        fit = self.track_radius * (math.sin(math.pi / self.balls) if self.balls > 1 else 1.0)
        if not self.ball_radius < fit:
            raise CaseError(
                self.section,
                "ball_radius",
                raw["ball_radius"],
                f"must be < {'R sin(pi/n)' if self.balls > 1 else 'R'} = {fit:g} m",
                detail=f"{self.balls} balls of this radius do not fit side by side on the track",
            )


@dataclass(frozen=True)
class Operation(Section):
    """The operating point."""

    section: ClassVar[str] = "operation"

    speed: float = quantity(
        "omega", "angular_speed", "constant spin speed ω of the rotor", bounds=POSITIVE
    )

    def __post_init__(self) -> None:
        self._validate()


@dataclass(frozen=True)
class Environment(Section):
    """Gravity: its magnitude and direction, both given or both left out."""

    section: ClassVar[str] = "environment"

    gravity: float | None = quantity(
        "g", "acceleration", "gravitational acceleration g", bounds=NON_NEGATIVE, default=None
    )
    gravity_direction: GravityDirection | None = choice(
        "'-spin' (a vertical rotor, g opposite to the spin vector: autonomous) or "
        "'transverse' (a horizontal rotor, g along the fixed -Y axis: time-periodic)",
        GRAVITY_CHOICES,
        default=None,
    )

    def __post_init__(self) -> None:
        raw = self._validate()
        if raw["gravity"] is not None or raw["gravity_direction"] is not None:
            self._require(("gravity", "gravity_direction"), "give gravity and its direction")

    @property
    def direction(self) -> GravityDirection:
        """The layout's gravity: ``"none"`` when left out."""
        return self.gravity_direction or "none"


@dataclass(frozen=True)
class Drive(Section):
    """What drives the spin: ``prescribed`` (the default: the speed is imposed —
    ``operation.speed`` or a speed profile) or a ``motor`` with the torque characteristic
    T(ω) = a − b·ω (a DC motor: the Sommerfeld model) or a ``torque_curve`` of (ω, T) points
    (an induction motor's characteristic, interpolated linearly, constant beyond its ends),
    the drive train's inertia about the spin axis and a bearing friction torque; then φ is a
    degree of freedom with ω = φ̇, and a transient starts from ``start_speed`` (default 0:
    from rest).  The steady-state analyses
    still take ``operation.speed``."""

    section: ClassVar[str] = "drive"

    type: DriveType = choice(
        "'prescribed' (the speed is imposed) or 'motor' (the speed follows the motor's torque)",
        DRIVE_TYPES,
        default="prescribed",
    )
    torque_at_zero_speed: float | None = quantity(
        None, "torque", "motor torque a at zero speed (T = a - b omega)", default=None
    )
    torque_slope: float | None = quantity(
        None,
        "torque_slope",
        "slope b of the motor characteristic (T = a - b omega)",
        bounds=NON_NEGATIVE,
        default=None,
    )
    inertia: float | None = quantity(
        None,
        "inertia",
        "moment of inertia of the drive train (motor rotor, pulley) about the spin axis",
        bounds=NON_NEGATIVE,
        default=None,
    )
    friction_torque: float | None = quantity(
        None,
        "torque",
        "bearing friction torque against the spin (T_f tanh(omega / 0.01 rad/s); default 0)",
        bounds=NON_NEGATIVE,
        default=None,
    )
    torque_curve: tuple[tuple[float, float], ...] | None = curve(
        "motor torque against speed, [[speed, torque], ...] (an induction motor), instead of "
        "torque_at_zero_speed and torque_slope",
        ("angular_speed", "torque"),
    )
    start_speed: float | None = quantity(
        None,
        "angular_speed",
        "spin speed a motor-driven transient starts from (default 0: from rest)",
        bounds=NON_NEGATIVE,
        default=None,
    )

    def __post_init__(self) -> None:
        raw = self._validate()
        if self.type == "motor":
            self._require(("inertia",), "a motor drives the drive train's inertia too")
            if raw["torque_curve"] is not None:
                self._forbid(raw, _LINEAR_MOTOR, "with a torque_curve")
            else:
                self._require(_LINEAR_MOTOR, "or give a torque_curve")
        else:
            others = (*_LINEAR_MOTOR, "inertia", "friction_torque", "torque_curve", "start_speed")
            self._forbid(raw, others, "with type = 'prescribed'")

    @property
    def motor(self) -> bool:
        """Whether a motor drives the spin (ω a degree of freedom)."""
        return self.type == "motor"


#: Section name -> dataclass, in file order (``environment`` and ``drive`` are optional;
#: bearings are entries of ``support``).
SECTIONS: dict[str, type[Section]] = {
    cls.section: cls for cls in (Rotor, Support, Balancer, Operation, Environment, Drive)
}

#: Every parameter of a case, by key (``"section.name"``, ``"support.bearing.stiffness"``),
#: in file order.  A key names plane 1 and bearing 1; :func:`split_key` reads the indexed
#: forms ``balancer[2].tilt`` and ``support.bearing[1].stiffness``.
_FILE_ORDER = (Rotor, Support, Bearing, Balancer, Operation, Environment, Drive)
PARAMETERS = Registry(tuple(e for cls in _FILE_ORDER for e in cls.parameters()))

_INDEXED = re.compile(r"^(balancer|support\.bearing)\[(\d+)\]\.(\w+)$")


def split_key(key: str) -> tuple[str, int | None]:
    """``("balancer.tilt", 2)`` for ``"balancer[2].tilt"``; ``(key, None)`` for a key
    without an index (plane 1, bearing 1)."""
    match = _INDEXED.match(key)
    if match is None:
        return key, None
    return f"{match[1]}.{match[3]}", int(match[2])


def parameter(key: str, *, need: str | None = None) -> Parameter:
    """The registry entry of ``key`` (see :meth:`Registry.lookup`), which may name a plane
    or a bearing (``"balancer[2].tilt"``: the entry of ``balancer.tilt``; its symbol in a
    case is :meth:`Case.resolve`'s).

    Examples
    --------
    >>> entry = parameter("balancer.tilt")
    >>> entry.symbol, entry.unit, entry.index
    ('theta', 'rad', 12)
    >>> parameter("balancer[2].tilt").key
    'balancer.tilt'

    """
    base, _ = split_key(key)
    return PARAMETERS.lookup(base, need=need, shown=key)


def _document(cls: type[Section]) -> None:
    """Append the parameters, from the registry, to the section's docstring."""
    lines = ["", "", "Parameters", "----------"]
    for entry in cls.parameters():
        unit = f" [{entry.unit}]" if entry.unit else ""
        lines += [f"{entry.name}{unit}", f"    {entry.description}; {entry.allowed()}."]
    cls.__doc__ = (cls.__doc__ or "") + "\n".join(lines)


for _cls in _FILE_ORDER:
    _document(_cls)

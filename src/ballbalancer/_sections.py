"""The four sections of a case as frozen, validated dataclasses with SI float fields.

Field metadata (``dimension``, ``symbol``) are the single source of the TOML schema, the unit
conversion and the parameter symbols used by the model.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from numbers import Integral
from typing import Any, ClassVar, Literal, get_args

from ._errors import CaseError
from ._units import DIMENSIONS, to_si

__all__ = [
    "FRAMES",
    "SECTIONS",
    "Balancer",
    "Operation",
    "Rotor",
    "Support",
    "TorsionalDampingFrame",
]

TorsionalDampingFrame = Literal["rotating", "stationary"]
#: Allowed values of :attr:`Support.torsional_damping_frame`.
FRAMES: tuple[str, ...] = get_args(TorsionalDampingFrame)

_BALLS_ALLOWED = "must be a whole number >= 1"
_FRAME_ALLOWED = "must be 'rotating' or 'stationary'"
_TILT_ALLOWED = "must be strictly between -90 deg and 90 deg"
# Rounding in user-given inertias (e.g. a thin disc with J_p = 2 J_T exactly) must not fail.
_INERTIA_SLACK = 1e-9


def _param(dimension: str, symbol: str, default: float | None = None) -> Any:
    """A physical dataclass field; the metadata drive unit conversion and the TOML schema."""
    metadata = {"dimension": dimension, "symbol": symbol}
    if default is None:
        return field(metadata=metadata)
    return field(default=default, metadata=metadata)


class _Section:
    """Shared validation for the four case sections (each a frozen dataclass)."""

    section: ClassVar[str]

    def _convert(self) -> dict[str, Any]:
        """Convert every physical field to an SI float in place; return the values as given."""
        raw: dict[str, Any] = {}
        for f in fields(self):  # type: ignore[arg-type]
            raw[f.name] = value = getattr(self, f.name)
            dimension = f.metadata.get("dimension")
            if dimension is not None:
                si = to_si(value, dimension=dimension, section=self.section, key=f.name)
                object.__setattr__(self, f.name, si)
        return raw

    def _check_sign(self, raw: Mapping[str, Any], key: str, *, strict: bool) -> None:
        value = getattr(self, key)
        if value > 0 or (not strict and value == 0):
            return
        label = DIMENSIONS[_field_meta(type(self), key)["dimension"]].label
        raise CaseError(self.section, key, raw[key], f"must be {'>' if strict else '>='} 0 {label}")


def _field_meta(cls: type, key: str) -> Mapping[str, Any]:
    return next(f.metadata for f in fields(cls) if f.name == key)


@dataclass(frozen=True)
class Rotor(_Section):
    """The rigid rotor: mass, unbalance and central inertia.

    Parameters
    ----------
    mass : float
        Rotor mass ``m`` in kg (without the balls); > 0.
    eccentricity : float
        Distance ``eps`` of the mass centre G from the shaft axis, in m; >= 0.
    unbalance_angle : float
        Angular position ``psi`` of the unbalance in the rotating frame, in rad; any finite value.
    inertia_transverse : float
        Transverse moment of inertia ``J_T`` about an axis through G perpendicular to the shaft,
        in kg m^2; > 0.
    inertia_polar : float
        Polar moment of inertia ``J_p`` about the shaft axis through G, in kg m^2; > 0 and at
        most ``2 * J_T`` (triangle inequality of the principal moments of a rigid body).

    Notes
    -----
    Fields are SI floats after construction. Unit strings such as ``"5 g"`` are also accepted
    and converted; :meth:`Case.from_dict` relies on this.
    """

    section: ClassVar[str] = "rotor"

    mass: float = _param("mass", "m")
    eccentricity: float = _param("length", "eps")
    unbalance_angle: float = _param("angle", "psi")
    inertia_transverse: float = _param("inertia", "J_T")
    inertia_polar: float = _param("inertia", "J_p")

    def __post_init__(self) -> None:
        raw = self._convert()
        self._check_sign(raw, "mass", strict=True)
        self._check_sign(raw, "eccentricity", strict=False)
        self._check_sign(raw, "inertia_transverse", strict=True)
        self._check_sign(raw, "inertia_polar", strict=True)
        limit = 2.0 * self.inertia_transverse
        if self.inertia_polar > limit * (1.0 + _INERTIA_SLACK):
            raise CaseError(
                self.section,
                "inertia_polar",
                raw["inertia_polar"],
                f"must be <= 2 * inertia_transverse = {limit:g} kg m^2",
                detail="the principal moments of inertia of a rigid body obey J_p <= J_T + J_T",
            )


@dataclass(frozen=True)
class Support(_Section):
    """Isotropic elastic support of the rotor.

    Parameters
    ----------
    stiffness : float
        Translational stiffness ``k`` in N/m, the same in x, y and z; > 0.
    damping : float
        Translational viscous damping ``c`` in N s/m; >= 0.
    torsional_stiffness : float
        Tilting stiffness ``k_T`` in N m/rad, about both transverse axes; > 0.
    torsional_damping : float
        Tilting viscous damping ``c_T`` in N m s/rad; >= 0.
    torsional_damping_frame : {"rotating", "stationary"}, default "rotating"
        Which tilt rates the tilting dampers act on: ``"rotating"`` (as in the paper: the
        rates of the rotating-frame tilt angles) or ``"stationary"`` (dampers fixed to the
        frame, acting on the absolute tilt rates).
    """

    section: ClassVar[str] = "support"

    stiffness: float = _param("stiffness", "k")
    damping: float = _param("damping", "c")
    torsional_stiffness: float = _param("torsional_stiffness", "k_T")
    torsional_damping: float = _param("torsional_damping", "c_T")
    torsional_damping_frame: TorsionalDampingFrame = field(
        default="rotating",
        metadata={"allowed": _FRAME_ALLOWED, "comment": '"rotating" or "stationary"'},
    )

    def __post_init__(self) -> None:
        raw = self._convert()
        self._check_sign(raw, "stiffness", strict=True)
        self._check_sign(raw, "damping", strict=False)
        self._check_sign(raw, "torsional_stiffness", strict=True)
        self._check_sign(raw, "torsional_damping", strict=False)
        frame = self.torsional_damping_frame
        if not isinstance(frame, str) or frame not in FRAMES:
            raise CaseError(
                self.section, "torsional_damping_frame", frame, _FRAME_ALLOWED, detail=_hint(frame)
            )


@dataclass(frozen=True)
class Balancer(_Section):
    """The automatic ball balancer with its tilted ("skew-mounted") track.

    Parameters
    ----------
    balls : int
        Number of balls ``n``; a whole number >= 1 (``2.0`` and ``True`` are rejected).
    ball_mass : float
        Mass ``m_b`` of each ball in kg; > 0.
    track_radius : float
        Radius ``R`` of the circle travelled by the ball centres, in m; > 0.
    tilt : float
        Tilt ``theta`` of the track plane against the plane normal to the shaft, in rad;
        strictly between -pi/2 and pi/2.
    ball_damping : float
        Viscous damping ``c_b`` of a ball's motion relative to the track, as torque per
        relative angular speed, in N m s/rad; >= 0.
    axial_offset : float, default 0
        Axial offset ``e_z`` of the track centre from the mass centre G, in m.
    radial_offset_x, radial_offset_y : float, default 0
        Radial offsets ``e_x``, ``e_y`` of the track centre in the rotating frame, in m.
    """

    section: ClassVar[str] = "balancer"

    balls: int = field(metadata={"allowed": _BALLS_ALLOWED, "comment": "n, number of balls"})
    ball_mass: float = _param("mass", "m_b")
    track_radius: float = _param("length", "R")
    tilt: float = _param("angle", "theta")
    ball_damping: float = _param("ball_damping", "c_b")
    axial_offset: float = _param("length", "e_z", 0.0)
    radial_offset_x: float = _param("length", "e_x", 0.0)
    radial_offset_y: float = _param("length", "e_y", 0.0)

    def __post_init__(self) -> None:
        n = self.balls
        if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
            raise CaseError(self.section, "balls", n, _BALLS_ALLOWED, detail=_balls_hint(n))
        object.__setattr__(self, "balls", int(n))
        raw = self._convert()
        self._check_sign(raw, "ball_mass", strict=True)
        self._check_sign(raw, "track_radius", strict=True)
        if not -math.pi / 2 < self.tilt < math.pi / 2:
            # At +-90 deg the track plane contains the shaft axis and the balls cannot balance.
            raise CaseError(self.section, "tilt", raw["tilt"], _TILT_ALLOWED)
        self._check_sign(raw, "ball_damping", strict=False)


@dataclass(frozen=True)
class Operation(_Section):
    """The operating point.

    Parameters
    ----------
    speed : float
        Constant spin speed ``omega`` of the rotor in rad/s; > 0.
    """

    section: ClassVar[str] = "operation"

    speed: float = _param("angular_speed", "omega")

    def __post_init__(self) -> None:
        raw = self._convert()
        self._check_sign(raw, "speed", strict=True)


def _hint(value: object) -> str | None:
    if isinstance(value, str):
        match = difflib.get_close_matches(value.lower(), FRAMES, n=1)
        if match:
            return f"did you mean {match[0]!r}?"
    return None


def _balls_hint(value: object) -> str | None:
    if isinstance(value, bool):
        return "a boolean is not a number"
    if isinstance(value, float) and value.is_integer() and value >= 1:
        return f"write {int(value)} without a decimal point"
    return None


#: Section name -> dataclass, in file order.
SECTIONS: dict[str, type[Rotor | Support | Balancer | Operation]] = {
    cls.section: cls for cls in (Rotor, Support, Balancer, Operation)
}

"""The four sections of a case as frozen, validated dataclasses with SI float fields.

Each field is a registry entry (:mod:`._registry`): its symbol, dimension, bounds,
description and whether it may be swept or continued are declared here, once, and
:data:`PARAMETERS` collects them.  A section validates in a fixed order, so that a file
with several mistakes always reports the same one first: whole counts, then every quantity
converted to SI, then their bounds, then the choices, then rules between fields.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from numbers import Integral
from typing import Any, ClassVar, Literal, get_args

from ._errors import CaseError
from ._registry import (
    NON_NEGATIVE,
    POSITIVE,
    Bounds,
    Parameter,
    Registry,
    choice,
    count,
    quantity,
    section_parameters,
)

__all__ = [
    "FRAMES",
    "PARAMETERS",
    "SECTIONS",
    "Balancer",
    "Operation",
    "Rotor",
    "Section",
    "Support",
    "TorsionalDampingFrame",
    "check_frame",
    "parameter",
]

TorsionalDampingFrame = Literal["rotating", "stationary"]
#: Allowed values of :attr:`Support.torsional_damping_frame`.
FRAMES: tuple[str, ...] = get_args(TorsionalDampingFrame)


def check_frame(value: object, label: str | None = None) -> TorsionalDampingFrame:
    """``value`` if it is one of :data:`FRAMES`, else ValueError ``"<label>: must be one of
    rotating, stationary"`` (``label`` defaults to ``torsional_damping_frame = <value>``)."""
    if isinstance(value, str) and value in FRAMES:
        return value  # type: ignore[return-value]
    label = label or f"torsional_damping_frame = {value!r}"
    raise ValueError(f"{label}: must be one of {', '.join(FRAMES)}")


#: What the two damping frames mean (``ballbalancer check`` prints it).
FRAME_EXPLANATION = (
    "torsional_damping_frame: 'rotating' puts the tilt dampers c_T on the rotating-frame "
    "tilt rates (the paper's model: c_T is absent from its steady equations); 'stationary' "
    "fixes them to the frame, acting on the absolute tilt rate, which adds c_T·ω terms at "
    "steady state. The choice can change which equilibria are stable, so every case names it."
)

# Rounding in user-given inertias (e.g. a thin disc with J_p = 2 J_T exactly) must not fail.
_INERTIA_SLACK = 1e-9
_TILT_DESCRIPTION = "tilt θ of the track plane against the plane normal to the shaft"
_TILT = Bounds(
    -math.pi / 2, math.pi / 2, low_open=True, high_open=True, display=("-90 deg", "90 deg")
)


_ENTRIES: dict[type, tuple[Parameter, ...]] = {}


class Section:
    """Validation shared by the case sections (each a frozen dataclass of registry fields)."""

    section: ClassVar[str]

    @classmethod
    def parameters(cls) -> tuple[Parameter, ...]:
        """The registry entries of this section's fields, in order."""
        cached = _ENTRIES.get(cls)
        if cached is None:
            cached = _ENTRIES[cls] = section_parameters(cls.section, cls)
        return cached

    def _validate(self) -> dict[str, Any]:
        """Check and convert every field in place; return the values as given."""
        entries = self.parameters()
        raw = {e.name: getattr(self, e.name) for e in entries}
        for entry in entries:
            if entry.kind == "count":
                self._check_count(entry, raw[entry.name])
        for entry in entries:
            if entry.kind == "quantity":
                object.__setattr__(self, entry.name, entry.to_si(raw[entry.name]))
        for entry in entries:
            if entry.kind == "quantity":
                entry.check_bounds(getattr(self, entry.name), raw[entry.name])
        for entry in entries:
            if entry.kind == "choice":
                _check_choice(entry, raw[entry.name])
        return raw

    def _check_count(self, entry: Parameter, value: object) -> None:
        whole = isinstance(value, Integral) and not isinstance(value, bool)
        if not whole or not entry.bounds.contains(value):  # type: ignore[arg-type]
            raise CaseError(
                self.section, entry.name, value, entry.allowed(), detail=_count_hint(value)
            )
        object.__setattr__(self, entry.name, int(value))  # type: ignore[call-overload]


def _offset(symbol: str, description: str) -> Any:
    """A displacement of the track from its place in the paper (0: the paper's placement;
    radial offsets in the rotating frame)."""
    return quantity(symbol, "length", f"{description} (0: the paper)", default=0.0)


def _check_choice(entry: Parameter, value: object) -> None:
    if isinstance(value, str) and value in entry.choices:
        return
    hint = None
    if isinstance(value, str):
        match = difflib.get_close_matches(value.lower(), entry.choices, n=1)
        hint = f"did you mean {match[0]!r}?" if match else None
    raise CaseError(entry.section, entry.name, value, entry.allowed(), detail=hint)


def _count_hint(value: object) -> str | None:
    if isinstance(value, bool):
        return "a boolean is not a number"
    if isinstance(value, float) and value.is_integer() and value >= 1:
        return f"write {int(value)} without a decimal point"
    return None


@dataclass(frozen=True)
class Rotor(Section):
    """The rigid rotor: mass, unbalance and central inertia (SI floats after construction;
    unit strings such as ``"5 g"`` are accepted and converted)."""

    section: ClassVar[str] = "rotor"

    mass: float = quantity("m", "mass", "rotor mass m without the balls", bounds=POSITIVE)
    eccentricity: float = quantity(
        "eps",
        "length",
        "distance ε of the mass centre G from the shaft axis",
        bounds=NON_NEGATIVE,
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

    def __post_init__(self) -> None:
        raw = self._validate()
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
class Support(Section):
    """Isotropic elastic support of the rotor (the same stiffness in x, y and z)."""

    section: ClassVar[str] = "support"

    stiffness: float = quantity("k", "stiffness", "translational stiffness k", bounds=POSITIVE)
    damping: float = quantity(
        "c", "damping", "translational viscous damping c", bounds=NON_NEGATIVE
    )
    torsional_stiffness: float = quantity(
        "k_T", "torsional_stiffness", "tilting stiffness k_T (both axes)", bounds=POSITIVE
    )
    torsional_damping: float = quantity(
        "c_T", "torsional_damping", "tilting viscous damping c_T", bounds=NON_NEGATIVE
    )
    torsional_damping_frame: TorsionalDampingFrame = choice(
        "which tilt rates c_T acts on: 'rotating' (the paper's rotating-frame rates) or "
        "'stationary' (dampers fixed to the frame); required, never assumed",
        FRAMES,
    )

    def __post_init__(self) -> None:
        self._validate()


@dataclass(frozen=True)
class Balancer(Section):
    """The automatic ball balancer with its tilted ("skew-mounted") track."""

    section: ClassVar[str] = "balancer"

    balls: int = count("number of balls n", bounds=Bounds(low=1))
    ball_mass: float = quantity("m_b", "mass", "mass m_b of each ball", bounds=POSITIVE)
    track_radius: float = quantity(
        "R", "length", "radius R of the circle of the ball centres", bounds=POSITIVE
    )
    tilt: float = quantity("theta", "angle", _TILT_DESCRIPTION, bounds=_TILT)
    ball_damping: float = quantity(
        "c_b",
        "ball_damping",
        "viscous damping c_b of a ball relative to the track (torque per relative angular speed)",
        bounds=NON_NEGATIVE,
    )
    axial_offset: float = _offset("e_z", "axial offset e_z of the track centre from G")
    radial_offset_x: float = _offset("e_x", "radial offset e_x of the track centre, rotating frame")
    radial_offset_y: float = _offset("e_y", "radial offset e_y of the track centre, rotating frame")

    def __post_init__(self) -> None:
        self._validate()


@dataclass(frozen=True)
class Operation(Section):
    """The operating point."""

    section: ClassVar[str] = "operation"

    speed: float = quantity(
        "omega", "angular_speed", "constant spin speed ω of the rotor", bounds=POSITIVE
    )

    def __post_init__(self) -> None:
        self._validate()


#: Section name -> dataclass, in file order.
SECTIONS: dict[str, type[Rotor | Support | Balancer | Operation]] = {
    cls.section: cls for cls in (Rotor, Support, Balancer, Operation)
}

#: Every parameter of a case, by key (``"section.name"``), in file order.
PARAMETERS = Registry(tuple(e for cls in SECTIONS.values() for e in cls.parameters()))


def parameter(key: str, *, need: str | None = None) -> Parameter:
    """The registry entry of ``key`` (see :meth:`Registry.lookup`).

    Examples
    --------
    >>> entry = parameter("balancer.tilt")
    >>> entry.symbol, entry.unit, entry.index
    ('theta', 'rad', 12)
    """
    return PARAMETERS.lookup(key, need=need)


def _document(cls: type[Section]) -> None:
    """Append the parameters, from the registry, to the section's docstring."""
    lines = ["", "", "Parameters", "----------"]
    for entry in cls.parameters():
        unit = f" [{entry.unit}]" if entry.unit else ""
        lines += [f"{entry.name}{unit}", f"    {entry.description}; {entry.allowed()}."]
    cls.__doc__ = (cls.__doc__ or "") + "\n".join(lines)


for _cls in SECTIONS.values():
    _document(_cls)

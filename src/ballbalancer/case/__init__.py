"""Cases: the parameter registry, the validated case sections, TOML files and units.

:data:`PARAMETERS` holds one entry per parameter (:class:`Parameter`); everything that
needs to know about a parameter — validation, ``--set``, sweeps, continuation, symbols,
result attributes, ``ballbalancer check`` — asks it.
"""

from ._case import Case as Case
from ._case import apply_overrides as apply_overrides
from ._case import flatten as flatten
from ._case import load_case as load_case
from ._case import parse_override_value as parse_override_value
from ._case import reference_case as reference_case
from ._case import reference_path as reference_path
from ._errors import CaseError as CaseError
from ._layout import GRAVITY_DIRECTIONS as GRAVITY_DIRECTIONS
from ._layout import PLANE_PARAMETERS as PLANE_PARAMETERS
from ._layout import GravityDirection as GravityDirection
from ._layout import Layout as Layout
from ._layout import as_layout as as_layout
from ._layout import plane_symbol as plane_symbol
from ._registry import PARAMETER_NAMES as PARAMETER_NAMES
from ._registry import Bounds as Bounds
from ._registry import Parameter as Parameter
from ._section import DRIVE_TYPES as DRIVE_TYPES
from ._section import FRAME_EXPLANATION as FRAME_EXPLANATION
from ._section import FRAMES as FRAMES
from ._section import TorsionalDampingFrame as TorsionalDampingFrame
from ._section import check_frame as check_frame
from ._sections import DEFAULT_RESTITUTION as DEFAULT_RESTITUTION
from ._sections import MAX_BALLS as MAX_BALLS
from ._sections import PARAMETERS as PARAMETERS
from ._sections import SECTIONS as SECTIONS
from ._sections import Balancer as Balancer
from ._sections import Bearing as Bearing
from ._sections import Drive as Drive
from ._sections import Environment as Environment
from ._sections import Operation as Operation
from ._sections import Rotor as Rotor
from ._sections import Support as Support
from ._sections import parameter as parameter
from ._tables import read_toml as read_toml
from ._units import DIMENSIONS as DIMENSIONS
from ._units import MAGNITUDES as MAGNITUDES
from ._units import SPEED_UNITS as SPEED_UNITS
from ._units import format_speed as format_speed
from ._units import magnitude_problem as magnitude_problem
from ._units import to_si as to_si
from ._units import ureg as ureg

__all__ = [
    "DEFAULT_RESTITUTION",
    "MAGNITUDES",
    "SPEED_UNITS",
    "MAX_BALLS",
    "DIMENSIONS",
    "FRAMES",
    "FRAME_EXPLANATION",
    "GRAVITY_DIRECTIONS",
    "PLANE_PARAMETERS",
    "PARAMETERS",
    "PARAMETER_NAMES",
    "SECTIONS",
    "Balancer",
    "Bearing",
    "DRIVE_TYPES",
    "Drive",
    "Environment",
    "Bounds",
    "Case",
    "CaseError",
    "GravityDirection",
    "Layout",
    "Operation",
    "Parameter",
    "Rotor",
    "Support",
    "TorsionalDampingFrame",
    "apply_overrides",
    "as_layout",
    "check_frame",
    "flatten",
    "format_speed",
    "load_case",
    "magnitude_problem",
    "parameter",
    "parse_override_value",
    "plane_symbol",
    "read_toml",
    "reference_case",
    "reference_path",
    "to_si",
    "ureg",
]

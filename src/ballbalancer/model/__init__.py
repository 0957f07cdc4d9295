"""Symbolic model: kinematics (Eqs. 1–7), Newton–Euler (Eqs. 8–27), Euler–Lagrange (13a–f).

Public names are re-exported by :mod:`ballbalancer`; the modules here are private.
"""

from ._export import ROUTES as ROUTES
from ._export import derive as derive
from ._export import model_to_json as model_to_json
from ._export import model_to_latex as model_to_latex
from ._export import model_to_text as model_to_text
from ._geometry import characteristic_distance as characteristic_distance
from ._geometry import characteristic_terms as characteristic_terms
from ._identity import identical as identical
from ._lagrange import derive_drive_torque as derive_drive_torque
from ._lagrange import derive_lagrange as derive_lagrange
from ._newton_euler import derive_newton_euler as derive_newton_euler
from ._newton_euler import newton_euler_equilibrium as newton_euler_equilibrium
from ._paper import appendix_13 as appendix_13
from ._symbolic import EquilibriumEquations as EquilibriumEquations
from ._symbolic import SymbolicModel as SymbolicModel
from ._symbolic import steady as steady
from ._symbols import Symbols as Symbols
from ._symbols import symbols_for as symbols_for
from ._verify import PaperCheck as PaperCheck
from ._verify import verify_paper as verify_paper

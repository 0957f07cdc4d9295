"""Rigid eccentric rotors with skew-mounted automatic ball balancers."""

__version__ = "0.1.0"

from ._case import Balancer as Balancer
from ._case import Case as Case
from ._case import Operation as Operation
from ._case import Rotor as Rotor
from ._case import Support as Support
from ._case import TorsionalDampingFrame as TorsionalDampingFrame
from ._case import load_case as load_case
from ._errors import CaseError as CaseError
from ._status import RESULTS as RESULTS
from ._units import to_si as to_si
from ._units import ureg as ureg
from .analysis import BranchSet as BranchSet
from .analysis import ContinuationOptions as ContinuationOptions
from .analysis import Equilibrium as Equilibrium
from .analysis import EquilibriumSet as EquilibriumSet
from .analysis import SearchOptions as SearchOptions
from .analysis import bifurcation_curves as bifurcation_curves
from .analysis import continuation as continuation
from .analysis import find_equilibria as find_equilibria
from .analysis import response_curve as response_curve
from .analysis import stability_map as stability_map
from .compiled import CompiledModel as CompiledModel
from .compiled import compile_model as compile_model
from .examples import reference_case as reference_case
from .model import PaperCheck as PaperCheck
from .model import SymbolicModel as SymbolicModel
from .model import characteristic_distance as characteristic_distance
from .model import derive as derive
from .model import model_to_json as model_to_json
from .model import verify_paper as verify_paper
from .simulate import IntegratorOptions as IntegratorOptions
from .simulate import SpeedProfile as SpeedProfile
from .simulate import Trajectory as Trajectory
from .simulate import simulate as simulate
from .simulate import simulate_batch as simulate_batch

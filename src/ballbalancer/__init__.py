"""Rigid eccentric rotors with skew-mounted automatic ball balancers.

The names below are loaded on first use (PEP 562), so that ``import ballbalancer`` — and the
command line — pay only for what they touch: sympy, SciPy's integrators and the analyses
are not imported to read a case file.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from ._lazy import lazy_exports

__version__ = "0.1.0"

if TYPE_CHECKING:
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

_EXPORTS = {
    "Balancer": "._case",
    "Case": "._case",
    "Operation": "._case",
    "Rotor": "._case",
    "Support": "._case",
    "TorsionalDampingFrame": "._case",
    "load_case": "._case",
    "CaseError": "._errors",
    "RESULTS": "._status",
    "to_si": "._units",
    "ureg": "._units",
    "BranchSet": ".analysis",
    "ContinuationOptions": ".analysis",
    "Equilibrium": ".analysis",
    "EquilibriumSet": ".analysis",
    "SearchOptions": ".analysis",
    "bifurcation_curves": ".analysis",
    "continuation": ".analysis",
    "find_equilibria": ".analysis",
    "response_curve": ".analysis",
    "stability_map": ".analysis",
    "CompiledModel": ".compiled",
    "compile_model": ".compiled",
    "reference_case": ".examples",
    "PaperCheck": ".model",
    "SymbolicModel": ".model",
    "characteristic_distance": ".model",
    "derive": ".model",
    "model_to_json": ".model",
    "verify_paper": ".model",
    "IntegratorOptions": ".simulate",
    "SpeedProfile": ".simulate",
    "Trajectory": ".simulate",
    "simulate": ".simulate",
    "simulate_batch": ".simulate",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

# ``simulate`` names both a subpackage and the function.  Import the (lazy, cheap) subpackage
# now, so that no later import of it rebinds ``ballbalancer.simulate`` to the module, and
# drop the name: the function is then loaded on first use like the others.
importlib.import_module(".simulate", __name__)
del simulate  # type: ignore[name-defined]  # noqa: F821 - bound by the import system

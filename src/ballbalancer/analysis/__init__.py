"""Analyses on the compiled model: equilibria and their stability (private modules)."""

from ._branches import Bifurcation as Bifurcation
from ._branches import Branch as Branch
from ._branches import BranchSet as BranchSet
from ._branches import ContinuationOptions as ContinuationOptions
from ._continuation import continuation as continuation
from ._equilibria import find_equilibria as find_equilibria
from ._equilibrium_set import Equilibrium as Equilibrium
from ._equilibrium_set import EquilibriumSet as EquilibriumSet
from ._equilibrium_set import SearchOptions as SearchOptions
from ._maps import MAP_FIELDS as MAP_FIELDS
from ._maps import point_summary as point_summary
from ._maps import summarize as summarize
from ._maps import summary_vector as summary_vector
from ._maps import whirl_without_balancer as whirl_without_balancer
from ._response import bifurcation_curves as bifurcation_curves
from ._response import response_curve as response_curve
from ._response import stability_map as stability_map
from ._stability import Stability as Stability
from ._stability import classify as classify

"""Analyses on the compiled model: equilibria, stability, continuation, maps (private
modules; names loaded on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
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

_EXPORTS = {
    "Bifurcation": "._branches",
    "Branch": "._branches",
    "BranchSet": "._branches",
    "ContinuationOptions": "._branches",
    "continuation": "._continuation",
    "find_equilibria": "._equilibria",
    "Equilibrium": "._equilibrium_set",
    "EquilibriumSet": "._equilibrium_set",
    "SearchOptions": "._equilibrium_set",
    "MAP_FIELDS": "._maps",
    "point_summary": "._maps",
    "summarize": "._maps",
    "summary_vector": "._maps",
    "whirl_without_balancer": "._maps",
    "bifurcation_curves": "._response",
    "response_curve": "._response",
    "stability_map": "._response",
    "Stability": "._stability",
    "classify": "._stability",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

"""Analyses on the compiled model: equilibria and their stability (private modules)."""

from ._equilibria import find_equilibria as find_equilibria
from ._equilibrium_set import Equilibrium as Equilibrium
from ._equilibrium_set import EquilibriumSet as EquilibriumSet
from ._equilibrium_set import SearchOptions as SearchOptions
from ._stability import Stability as Stability
from ._stability import classify as classify

"""Linear stability from the eigenvalues of the first-order system's state matrix."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._results import ReadOnlyArrays

__all__ = ["MARGINAL_TOLERANCE", "Stability", "classify", "classify_transverse"]

StabilityLabel = Literal["stable", "unstable", "marginal"]

#: Real parts within ``MARGINAL_TOLERANCE × max|λ|`` of zero count as zero: round-off of an
#: eigen-solve of a 2(5+n) matrix is ~1e-13 max|λ|, a genuine zero eigenvalue (a continuum
#: of equilibria) comes out at ~1e-10 max|λ|.
MARGINAL_TOLERANCE = 1e-8


@dataclass(frozen=True, eq=False)
class Stability(ReadOnlyArrays):
    """Eigen-analysis of the linearised equations of motion at a steady state.

    ``stable``: every eigenvalue has Re λ < −tol; ``unstable``: some Re λ > tol;
    ``marginal``: none above tol but some within ±tol (tol = MARGINAL_TOLERANCE · max|λ|).
    For a member of a continuum of equilibria (:func:`classify_transverse`),
    ``family_dimension`` d > 0 eigenvalues |λ| ≤ tol lie along the family and are set
    aside: the label, ``max_real`` and ``n_unstable`` are those transverse to it.
    """

    label: StabilityLabel
    eigenvalues: np.ndarray
    max_real: float
    n_unstable: int
    tolerance: float
    family_dimension: int = 0


def classify(eigenvalues: np.ndarray, relative_tolerance: float = MARGINAL_TOLERANCE) -> Stability:
    """Label a spectrum; eigenvalues sorted by decreasing real part."""
    values = np.asarray(eigenvalues, dtype=complex)
    values = values[np.lexsort((-values.imag, -values.real))]
    tol = relative_tolerance * max(float(np.abs(values).max(initial=0.0)), 1e-300)
    real = values.real
    n_unstable = int(np.count_nonzero(real > tol))
    if n_unstable:
        label: StabilityLabel = "unstable"
    elif np.any(real >= -tol):
        label = "marginal"
    else:
        label = "stable"
    return Stability(label, values, float(real.max(initial=-np.inf)), n_unstable, tol)


def classify_transverse(eigenvalues: np.ndarray) -> Stability:
    """The stability of a member of a continuum of equilibria, transverse to it: the
    eigenvalues with |λ| ≤ tol (one per direction along the family: the linearisation
    maps a tangent vector (t, 0) to 0) are set aside and the others classified
    (:class:`Stability`).  A point where the family is stable in every transverse
    direction is ``stable``: a nearby start settles on a nearby member."""
    full = classify(eigenvalues)
    along = np.abs(full.eigenvalues) <= full.tolerance
    dimension = int(along.sum())
    if dimension == 0:
        return full
    rest = full.eigenvalues[~along]
    real = rest.real
    n_unstable = int(np.count_nonzero(real > full.tolerance))
    label: StabilityLabel = "unstable" if n_unstable else "stable"
    if not n_unstable and np.any(real >= -full.tolerance):
        label = "marginal"
    max_real = float(real.max(initial=-np.inf))
    return Stability(label, full.eigenvalues, max_real, n_unstable, full.tolerance, dimension)

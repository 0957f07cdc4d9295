"""Linear stability from the eigenvalues of the first-order system's state matrix."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._results import ReadOnlyArrays

__all__ = ["MARGINAL_TOLERANCE", "Stability", "classify"]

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
    """

    label: StabilityLabel
    eigenvalues: np.ndarray
    max_real: float
    n_unstable: int
    tolerance: float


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

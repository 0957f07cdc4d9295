"""Signatures of the generated kernels, for readers and linters of :mod:`._drivers`.

Never imported at run time: the generated module defines the real functions (see
:mod:`._codegen`) and :mod:`._drivers` is compiled inside it.
"""

import numpy as np

N_BALLS: int = 0
SIZE: int = 0  # 5 + n


def mass_forcing(q: np.ndarray, u: np.ndarray, p: np.ndarray, omega_d: float,
                 M: np.ndarray, f: np.ndarray) -> None: ...  # fmt: skip
def residual(q: np.ndarray, p: np.ndarray, E: np.ndarray) -> None: ...
def equilibrium(q: np.ndarray, p: np.ndarray, E: np.ndarray, J: np.ndarray) -> None: ...
def mass(q: np.ndarray, p: np.ndarray, M: np.ndarray) -> None: ...
def rate_matrix(q: np.ndarray, p: np.ndarray, G: np.ndarray) -> None: ...
def linearization(q: np.ndarray, u: np.ndarray, a: np.ndarray, p: np.ndarray, omega_d: float,
                  Jq: np.ndarray, Ju: np.ndarray) -> None: ...  # fmt: skip
def characteristic_terms(q: np.ndarray, p: np.ndarray, numerator: np.ndarray,
                         norm_sq: np.ndarray) -> None: ...  # fmt: skip

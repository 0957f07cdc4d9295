"""Signatures of the generated kernels, for readers and linters of :mod:`._drivers`.

Never imported at run time: the generated module defines the real functions (see
:mod:`._codegen`) and :mod:`._drivers` is compiled inside it.
"""

import numpy as np

N_BALLS: int = 0
SIZE: int = 0  # 5 + n


def mass_forcing(
    q: np.ndarray, u: np.ndarray, p: np.ndarray, omega_d: float, M: np.ndarray, f: np.ndarray
) -> None: ...
def residual(q: np.ndarray, p: np.ndarray, E: np.ndarray) -> None: ...
def equilibrium(q: np.ndarray, p: np.ndarray, E: np.ndarray, J: np.ndarray) -> None: ...
def mass(q: np.ndarray, p: np.ndarray, M: np.ndarray) -> None: ...
def rate_matrix(q: np.ndarray, p: np.ndarray, G: np.ndarray) -> None: ...
def linearization(
    q: np.ndarray,
    u: np.ndarray,
    a: np.ndarray,
    p: np.ndarray,
    omega_d: float,
    Jq: np.ndarray,
    Ju: np.ndarray,
) -> None: ...
def characteristic_terms(
    q: np.ndarray, p: np.ndarray, numerator: np.ndarray, norm_sq: np.ndarray
) -> None: ...
def drive_torque(
    q: np.ndarray, u: np.ndarray, a: np.ndarray, p: np.ndarray, omega_d: float, tau: np.ndarray
) -> None: ...
def accelerations(
    q: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    omega_d: float,
    out: np.ndarray,
    mass_matrix: np.ndarray,
    forcing: np.ndarray,
    factor: np.ndarray,
) -> bool: ...
def rhs(y: np.ndarray, p: np.ndarray, omega_d: float, dy: np.ndarray, scratch: tuple) -> bool: ...
def _new_workspace() -> tuple: ...
def parameter_jacobian(q: np.ndarray, p: np.ndarray, Jp: np.ndarray) -> None: ...

"""Case parameters: rotor, support, balancer and operating point, validated and in SI units.

A *case* is everything needed to set up the equations of motion of an eccentric rigid rotor on
elastic supports carrying an automatic ball balancer whose track is tilted by ``theta``. Cases
are usually read from TOML files (see :mod:`ballbalancer._case_io` for the format); every value
is a number in SI units or a string with units, such as ``"3000 rpm"`` or ``"42.8 mm"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from os import PathLike
from typing import Any

import numpy as np

from ._case_io import apply_overrides, case_from_dict, dict_to_toml, read_toml
from ._errors import CaseError
from ._names import PARAMETER_NAMES
from ._sections import (
    FRAMES,
    SECTIONS,
    Balancer,
    Operation,
    Rotor,
    Support,
    TorsionalDampingFrame,
)

__all__ = [
    "FRAMES",
    "Balancer",
    "Case",
    "Operation",
    "Rotor",
    "Support",
    "TorsionalDampingFrame",
    "load_case",
]

# Symbol of each SI parameter -> (section, key); the order is the one documented for
# Case.parameter_values.
_SYMBOLS: dict[str, tuple[str, str]] = {
    f.metadata["symbol"]: (name, f.name)
    for name, cls in SECTIONS.items()
    for f in fields(cls)
    if "symbol" in f.metadata
}
assert set(PARAMETER_NAMES) == set(_SYMBOLS)


@dataclass(frozen=True)
class Case:
    """A complete, validated case: rotor, support, balancer and operating point.

    Parameters
    ----------
    rotor : Rotor
    support : Support
    balancer : Balancer
    operation : Operation

    Examples
    --------
    >>> from ballbalancer import reference_case
    >>> case = reference_case()
    >>> case.n_balls, round(case.total_mass, 6)
    (2, 1.02)
    >>> sorted(case.with_overrides({"balancer.tilt": "5 deg"}).parameter_values())[:3]
    ['J_T', 'J_p', 'R']
    """

    rotor: Rotor
    support: Support
    balancer: Balancer
    operation: Operation

    def __post_init__(self) -> None:
        for name, cls in SECTIONS.items():
            value = getattr(self, name)
            if not isinstance(value, cls):
                raise CaseError(name, None, value, f"must be a {cls.__name__}")

    # --- construction -----------------------------------------------------------------

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> Case:
        """Build a case from nested mappings, as read from a TOML file.

        Parameters
        ----------
        data : Mapping
            ``{"rotor": {...}, "support": {...}, "balancer": {...}, "operation": {...}}``
            with values as SI numbers or strings with units.
        source : str, optional
            Where the data came from; stored in :attr:`CaseError.source` of any error.

        Returns
        -------
        Case

        Raises
        ------
        CaseError
            For an unknown or missing section or key, or an invalid value.
        """
        try:
            return case_from_dict(cls, data)
        except CaseError as exc:
            raise (exc.with_source(source) if source is not None else exc) from None

    @classmethod
    def from_toml(cls, path: str | PathLike[str]) -> Case:
        """Read and validate a TOML case file.

        Parameters
        ----------
        path : str or path-like
            The case file.

        Returns
        -------
        Case

        Raises
        ------
        CaseError
            For invalid TOML or an invalid case.
        OSError
            If the file cannot be read (e.g. :class:`FileNotFoundError`).
        """
        return cls.from_dict(read_toml(path), source=str(path))

    def with_overrides(self, overrides: Mapping[str, str | float | int]) -> Case:
        """Return a validated copy with some parameters replaced.

        Parameters
        ----------
        overrides : Mapping
            ``"section.key"`` -> new value. Numbers are SI. A string is first read as a TOML
            value (so ``"3"`` is the integer 3 and ``'"rotating"'`` a string); if it is not
            valid TOML it is taken as a plain string, usually a number with units (``"5 deg"``).

        Returns
        -------
        Case

        Raises
        ------
        CaseError
            For a malformed or unknown key, or an invalid value.

        Examples
        --------
        >>> from ballbalancer import reference_case
        >>> case = reference_case().with_overrides({"balancer.balls": "3", "balancer.tilt": "5deg"})
        >>> case.n_balls, round(case.balancer.tilt, 6)
        (3, 0.087266)
        """
        return Case.from_dict(apply_overrides(self.to_dict(), overrides))

    # --- export -----------------------------------------------------------------------

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Return the case as nested dicts of SI values (accepted by :meth:`from_dict`)."""
        return {
            name: {f.name: getattr(getattr(self, name), f.name) for f in fields(cls)}
            for name, cls in SECTIONS.items()
        }

    def to_toml(self) -> str:
        """Return the case as TOML text with SI values (units in comments)."""
        return dict_to_toml(self.to_dict())

    def parameter_values(self) -> dict[str, float]:
        """Return the SI value of every model parameter, by symbol name.

        Returns
        -------
        dict of str to float
            Keys, in this order: ``m, eps, psi, m_b, R, k, c, k_T, c_T, c_b, J_T, J_p, theta,
            omega, e_z, e_x, e_y`` (``e_z`` is the axial and ``e_x``, ``e_y`` the radial offsets
            of the track centre). The ball count is :attr:`n_balls`.
        """
        out: dict[str, float] = {}
        for symbol in PARAMETER_NAMES:
            section, key = _SYMBOLS[symbol]
            out[symbol] = getattr(getattr(self, section), key)
        return out

    def parameter_vector(self) -> np.ndarray:
        """The parameters as a float64 array in ``PARAMETER_NAMES`` order (kernel input)."""
        values = self.parameter_values()
        return np.array([values[name] for name in PARAMETER_NAMES], dtype=np.float64)

    @property
    def n_balls(self) -> int:
        """Number of balls ``n``."""
        return self.balancer.balls

    @property
    def total_mass(self) -> float:
        """Total mass ``M = m + n m_b`` in kg."""
        return self.rotor.mass + self.n_balls * self.balancer.ball_mass

    @property
    def critical_speed(self) -> float:
        """Translational critical speed ``sqrt(k / M)`` of the rotor with its balls, in rad/s."""
        return math.sqrt(self.support.stiffness / self.total_mass)


def load_case(path: str | PathLike[str]) -> Case:
    """Read and validate a TOML case file (same as :meth:`Case.from_toml`).

    Parameters
    ----------
    path : str or path-like
        The case file.

    Returns
    -------
    Case
    """
    return Case.from_toml(path)

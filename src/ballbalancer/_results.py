"""What every result dataclass shares: read-only arrays.

Results are ``@dataclass(frozen=True, eq=False)`` subclasses of :class:`ReadOnlyArrays`:
their fields cannot be reassigned, their numpy arrays cannot be written, and a changed
result is made with :func:`dataclasses.replace`.  ``eq=False``: results compare by
identity (numpy arrays have no single truth value to compare by).
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

__all__ = ["ReadOnlyArrays", "readonly"]


def readonly(array: np.ndarray) -> np.ndarray:
    """``array`` as a read-only array that nothing else can write (a copy unless it is one
    already)."""
    if not array.flags.writeable and array.base is None:
        return array
    out = np.array(array, copy=True)
    out.setflags(write=False)
    return out


class ReadOnlyArrays:
    """Base of the result dataclasses: stores every numpy array field as :func:`readonly`."""

    def __post_init__(self) -> None:
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                object.__setattr__(self, f.name, readonly(value))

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
    out = array.copy()
    out.flags.writeable = False
    return out


class ReadOnlyArrays:
    """Base of the result dataclasses: stores every numpy array field as :func:`readonly`."""

    def __post_init__(self) -> None:
        for name in _array_fields(type(self)):
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                object.__setattr__(self, name, readonly(value))


_ARRAY_FIELDS: dict[type, tuple[str, ...]] = {}


def _array_fields(kind: type) -> tuple[str, ...]:
    """The fields declared as arrays (``np.ndarray`` annotations), found once per class."""
    found = _ARRAY_FIELDS.get(kind)
    if found is None:
        names = tuple(f.name for f in fields(kind) if "ndarray" in str(f.type))
        found = _ARRAY_FIELDS[kind] = names
    return found

"""The arguments of the compiled drivers, in the one type each is compiled for.

numba compiles a driver for the types of its first call; an argument of another type (a
read-only or non-contiguous array, an int where a float was) would compile it again.
:class:`~._model.CompiledModel` passes every argument through these.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any, TypeVar

import numpy as np

__all__ = ["as_floats", "as_matrix", "as_typed"]


def as_floats(values: object) -> np.ndarray:
    """``values`` as a writable C-contiguous float64 array (copied only if need be): the
    one array type the drivers are compiled for — a read-only one would compile them
    again."""
    if isinstance(values, np.ndarray) and values.dtype == np.float64:
        flags = values.flags
        if flags.c_contiguous and flags.writeable:
            return values
    return np.require(values, dtype=np.float64, requirements=["C", "W"])


def as_matrix(values: np.ndarray) -> np.ndarray:
    """``values`` as :func:`as_floats` gives them, in their own shape."""
    return as_floats(values).reshape(values.shape)


_CASTS: dict[str, Callable[[Any], Any]] = {
    "np.ndarray": as_floats,
    "IndexArray": lambda values: np.require(values, dtype=np.int64, requirements=["C", "W"]),
    "FlagArray": lambda values: np.require(values, dtype=np.bool_, requirements=["C", "W"]),
    "float": float,
    "int": int,
    "bool": bool,
}
T = TypeVar("T", bound=tuple)


def as_typed(values: T) -> T:
    """A driver's NamedTuple argument with every field of the type its annotation names:
    the drivers are compiled for exactly these types."""
    casts = _casts(type(values))
    return type(values)(*(cast(v) for cast, v in zip(casts, values, strict=True)))


@cache
def _casts(kind: type) -> tuple[Callable[[Any], Any], ...]:
    hints = kind.__annotations__  # strings or ForwardRefs of them: "np.ndarray", …
    return tuple(_CASTS[str(getattr(hint, "__forward_arg__", hint))] for hint in hints.values())

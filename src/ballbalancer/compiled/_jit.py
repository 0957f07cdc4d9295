"""The one decorator of every compiled driver: numba's ``njit``, cached in ballbalancer's
cache folder.

``jit(function)`` is ``numba.njit(cache=True, nogil=True)`` whose cache lives in
``<cache>/numba`` (``$BALLBALANCER_CACHE_DIR``, see :mod:`ballbalancer._cache`) rather than
beside the installed sources, so one folder holds everything ballbalancer compiles.  numba
reads its cache folder when a function is decorated; it is set for ballbalancer's
functions only, and numba's setting for everyone else is left as it was.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba.core import config as numba_config

from .._cache import writable_cache_dir

__all__ = ["clear_numba_cache", "jit"]

F = TypeVar("F", bound=Callable[..., Any])


@lru_cache(maxsize=1)
def _folder() -> str:
    return str(writable_cache_dir("numba"))


@contextmanager
def _cache_folder() -> Iterator[None]:
    previous = numba_config.CACHE_DIR
    numba_config.CACHE_DIR = _folder()
    try:
        yield
    finally:
        numba_config.CACHE_DIR = previous


def clear_numba_cache() -> int:
    """Delete numba's cache files (``*.nbi`` indexes, ``*.nbc`` code) of ballbalancer's
    functions; return how many.  numba then compiles them again on their next call."""
    removed = 0
    for path in Path(_folder()).rglob("*.nb[ic]"):
        try:
            path.unlink()
            removed += 1
        except OSError:
            pass
    return removed


def jit(
    function: F | None = None, *, inline: bool = False, internal: bool = False, gil: bool = False
) -> Any:
    """Compile ``function`` with numba (nopython, cached, releasing the GIL).

    ``inline`` inlines it into its callers at numba's IR level.  ``internal`` marks a
    function called only from compiled code: numba builds no CPython wrapper for it (less
    to compile on first use), and calling it from Python raises numba's error.  ``gil``
    keeps the GIL: for a function whose body is an object-mode block (which takes the GIL
    itself; numba warns where such a block sits in a ``nogil`` function).
    """

    def decorate(func: F) -> Any:
        with _cache_folder():
            return numba.njit(
                cache=True,
                nogil=not gil,
                inline="always" if inline else "never",
                no_cpython_wrapper=internal,
            )(func)

    return decorate if function is None else decorate(function)

"""Before long work: say what it will cost, and refuse what cannot fit (exit status 2)."""

from __future__ import annotations

import math
import os
import shutil
import sys
from pathlib import Path

from ._common import fail

__all__ = [
    "ANNOUNCE_SECONDS",
    "LONG_SECONDS",
    "announce",
    "available_memory",
    "check_fits",
    "duration",
]

#: Work estimated longer than this is announced on stderr before it starts.
ANNOUNCE_SECONDS = 10.0
#: Work estimated longer than this is refused unless asked for (``--allow-long``).
LONG_SECONDS = 3600.0


def duration(seconds: float) -> str:
    """``42 s``, ``3.5 min``, ``2.1 h``, ``4.0 days``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    if seconds < 172800:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def announce(what: str, seconds: float, note: str = "") -> None:
    """``what``: estimated ``seconds`` on stderr, if that is long."""
    if seconds >= ANNOUNCE_SECONDS:
        print(f"{what}: estimated {duration(seconds)}{note}", file=sys.stderr, flush=True)


def available_memory() -> float:
    """The physical memory free now (bytes; inf where the system does not say)."""
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def check_fits(
    option: str,
    seconds: float,
    allow_long: bool,
    memory: float = 0.0,
    disk: float = 0.0,
    folder: Path | None = None,
) -> None:
    """Exit 2 naming ``option`` if the work needs more ``memory`` than is free, more
    ``disk`` than ``folder``'s file system has, or more than :data:`LONG_SECONDS` without
    ``allow_long``."""
    free = available_memory()
    if memory > 0.5 * free:
        fail(
            f"{option}: the output needs about {memory / 2**30:.2f} GiB of memory, more than "
            f"half of the {free / 2**30:.2f} GiB free; ask for fewer samples or points"
        )
    if folder is not None and disk > 0:
        room = shutil.disk_usage(folder).free
        if disk > room:
            fail(
                f"{option}: the store needs up to {disk / 2**30:.2f} GiB, and {folder} has "
                f"{room / 2**30:.2f} GiB free; ask for fewer points or another place"
            )
    if seconds > LONG_SECONDS and not allow_long:
        fail(
            f"{option}: estimated {duration(seconds)} of computing (more than "
            f"{duration(LONG_SECONDS)}); ask for less, or give --allow-long to run it"
        )

"""Where ballbalancer keeps what it makes once per machine: compiled kernels, pint's parsed
unit definitions."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["cache_dir", "writable_cache_dir"]


def cache_dir() -> Path:
    """``$BALLBALANCER_CACHE_DIR``, else ``$XDG_CACHE_HOME/ballbalancer`` or
    ``~/.cache/ballbalancer``."""
    configured = os.environ.get("BALLBALANCER_CACHE_DIR")
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "ballbalancer"


def writable_cache_dir(subfolder: str = "") -> Path:
    """:func:`cache_dir` (or a ``subfolder`` of it), created; a temporary folder if that is
    not writable (read-only home directories in containers)."""
    directory = cache_dir() / subfolder
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = directory / f".write-probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return directory
    except OSError:
        fallback = Path(tempfile.gettempdir()) / "ballbalancer-cache" / subfolder
        fallback.mkdir(parents=True, exist_ok=True)
        return fallback

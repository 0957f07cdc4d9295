"""Progress and interruption of a long compiled integration.

The compiled DOP853 (:func:`._dop853.integrate`) calls :func:`watch_hook` every
:data:`CHECK_EVERY` accepted steps, in numba's object mode: the only place where Python
runs during a compiled call.  :func:`catching_interrupts` puts, for the call, a SIGINT
handler that only notes the Ctrl-C (a ``KeyboardInterrupt`` raised inside numba's
object-mode machinery would come out as a ``SystemError``); the hook then tells the
integrator to stop, and it returns the state and the samples reached with
``IntegratorStatus.INTERRUPTED``.

Inside :func:`watching` (a progress callback given) the caller receives that status and
keeps what was computed; elsewhere :func:`catching_interrupts` raises
``KeyboardInterrupt``, so plain Python code is interrupted as usual, only sooner than at
the end of the compiled call.  Only Python's default SIGINT handler, in the main thread,
is replaced (a Dask worker that ignores SIGINT, or an application's own handler, is left
alone).  Nothing is started and no thread is kept.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType

__all__ = ["CHECK_EVERY", "catching_interrupts", "watch_hook", "watched", "watching"]

#: Accepted steps between two calls of the hook: ~25 ms of a 14-state run, ~10 µs a call.
CHECK_EVERY = 2048

_watchers: list[Callable[[float], None]] = []
_pending: list[bool] = [False]  # a Ctrl-C came during the current compiled call
_failures: list[BaseException] = []  # what a progress callback raised


def watch_hook(t: float) -> bool:
    """Report the time ``t`` reached to the innermost watcher; True to stop the run (a
    Ctrl-C came, or the watcher raised: :func:`catching_interrupts` re-raises that)."""
    if _watchers and not _failures:
        try:
            _watchers[-1](t)
        except KeyboardInterrupt:  # the watcher's way to stop the run
            _pending[0] = True
        except Exception as exc:  # noqa: BLE001 - re-raised after the compiled call
            _failures.append(exc)
    return _pending[0] or bool(_failures)


def watched() -> bool:
    """True inside :func:`watching`: an interrupted integration returns, not raises."""
    return bool(_watchers)


@contextmanager
def watching(progress: Callable[[float], None]) -> Iterator[None]:
    """Within this block every compiled integration reports its time to ``progress``
    every :data:`CHECK_EVERY` steps, and an interrupted one returns its status."""
    _watchers.append(progress)
    try:
        yield
    finally:
        _watchers.pop()


def _note(signum: int, frame: FrameType | None) -> None:  # noqa: ARG001 - signal's protocol
    _pending[0] = True


@contextmanager
def catching_interrupts() -> Iterator[None]:
    """Around one compiled call: a Ctrl-C is noted, not raised, and stops the run at the
    next check (``IntegratorStatus.INTERRUPTED``).  On leaving, the default handler is
    back; a progress callback's exception is raised, and so is ``KeyboardInterrupt`` if a
    Ctrl-C came and nobody is :func:`watching` (also where the run ended before the next
    check: inside :func:`watching` that run is simply finished)."""
    ours = (
        threading.current_thread() is threading.main_thread()
        and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    )
    _pending[0] = False
    _failures.clear()
    if ours:
        signal.signal(signal.SIGINT, _note)
    try:
        yield
    finally:
        if ours:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        came, _pending[0] = _pending[0], False
        if _failures:
            raise _failures.pop()
        if came and not watched():
            raise KeyboardInterrupt

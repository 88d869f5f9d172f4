"""Time and memory bounds for computations that untrusted input can make expensive.

:func:`time_budget` interrupts pure-Python work (sympy is pure Python) after a
wall-clock budget by raising :class:`ResourceLimitError` from a SIGALRM
handler. It works in the main thread of a process, which is where the
command line and the grading workers run; elsewhere it cannot interrupt and
says so through :func:`can_interrupt`, and callers fall back to cheaper work.
:func:`memory_limit` caps the address space of the current process
(used in grading worker processes, never in the parent).
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from typing import Iterator

from .errors import ResourceLimitError

__all__ = ["can_interrupt", "memory_limit", "time_budget"]


def can_interrupt() -> bool:
    """Whether :func:`time_budget` can interrupt work here (main thread, POSIX)."""
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def time_budget(seconds: float | None, what: str = "computation") -> Iterator[None]:
    """Raise ResourceLimitError if the block runs longer than ``seconds`` (wall clock).

    Budgets nest: an inner budget never extends an outer one. With
    ``seconds=None``, or where interruption is impossible, the block runs unbounded.
    """
    if seconds is None or not can_interrupt():
        yield
        return
    outer_remaining, _ = signal.getitimer(signal.ITIMER_REAL)
    if 0 < outer_remaining <= seconds:
        yield  # the outer budget ends first and will interrupt the block
        return
    previous_handler = signal.getsignal(signal.SIGALRM)

    def on_alarm(signum, frame):
        # keep firing until this budget's block is left: code inside that catches the error
        # (to give up on some optional work) cannot swallow the budget itself
        signal.setitimer(signal.ITIMER_REAL, 0.05)
        raise ResourceLimitError(f"{what} took longer than {seconds:g} s")

    signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, max(seconds, 1e-6))
    started = time.monotonic()
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous_handler)
        if outer_remaining > 0:
            left = outer_remaining - (time.monotonic() - started)
            signal.setitimer(signal.ITIMER_REAL, max(left, 1e-6))


def memory_limit(max_bytes: int | None) -> None:
    """Cap this process's address space at ``max_bytes`` (no-op where unsupported)."""
    if max_bytes is None:
        return
    try:
        import resource
    except ImportError:  # pragma: no cover - non-POSIX
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    limit = max_bytes if hard == resource.RLIM_INFINITY else min(max_bytes, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))

"""Time and memory bounds for computations that untrusted input can make expensive.

What is computed never depends on the clock. Optional work (a likely mistake to
recognise, a reference entry split into terms, a readable form) is attempted or
skipped by its *size*, counted before it starts (:func:`expanded_terms`,
``sympy.count_ops``, the work units of :mod:`robograde.decide`), so the same
input takes the same branch on every machine under any load.

:func:`time_budget` is only a safety net: it interrupts pure-Python work
(sympy is pure Python) after a wall-clock budget by raising
:class:`ResourceLimitError` from a SIGALRM handler, and that error is reported
(a stated timeout), never turned into a different verdict or answer key. The
safety nets inside robograde are at least :data:`SAFETY_NET_SECONDS`, far above
what the work limits allow; a user's own limit (``grade --time-limit``) may be
shorter and is reported the same way. The alarm works in the main thread of a
process, which is where the command line and the grading workers run;
elsewhere it cannot interrupt and says so through :func:`can_interrupt`.
:func:`memory_limit` caps the address space of the current process (used in
grading worker processes, never in the parent).
"""

from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
from collections.abc import Iterator

from .errors import ResourceLimitError

__all__ = ["SAFETY_NET_SECONDS", "can_interrupt", "expanded_terms", "memory_limit", "time_budget"]

#: The shortest wall-clock safety net robograde sets on its own work, in seconds. Budgets that
#: decide anything are counted in work; a safety net this long trips only on a machine far
#: slower or busier than any the work limits were sized for, and its tripping is a stated timeout.
SAFETY_NET_SECONDS = 60.0


def can_interrupt() -> bool:
    """Whether :func:`time_budget` can interrupt work here (main thread, POSIX)."""
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


def _arm(seconds: float) -> None:
    """Start a budget's real-time alarm (the one place a budget's length reaches the clock: tests
    replace it to make budgets fire early)."""
    signal.setitimer(signal.ITIMER_REAL, seconds)


@contextlib.contextmanager
def time_budget(seconds: float | None, what: str = "computation") -> Iterator[None]:
    """Raise ResourceLimitError if the block runs longer than ``seconds`` (wall clock).

    A safety net, never a decision: callers let the error through (or report it), so a
    budget that trips gives a stated timeout. Budgets nest: an inner budget never extends
    an outer one. With ``seconds=None``, or where interruption is impossible, the block
    runs unbounded.
    """
    if seconds is None or not can_interrupt():
        yield
        return
    outer_remaining, _ = signal.getitimer(signal.ITIMER_REAL)
    if 0 < outer_remaining <= seconds:
        yield  # the outer budget ends first and will interrupt the block
        return
    previous_handler = signal.getsignal(signal.SIGALRM)
    leaving = False

    def on_alarm(signum, frame):
        if leaving:  # the block is being left: its budget no longer applies
            return
        # keep firing until this budget's block is left: code inside that catches the error
        # (to give up on some optional work) cannot swallow the budget itself
        signal.setitimer(signal.ITIMER_REAL, 0.05)
        raise ResourceLimitError(f"{what} took longer than {seconds:g} s")

    started = time.monotonic()
    try:  # armed inside the try: an alarm that fires at once is still cleaned up below
        signal.signal(signal.SIGALRM, on_alarm)
        _arm(max(seconds, 1e-6))
        yield
    finally:
        leaving = True
        while True:  # an alarm that lands in the clean-up must not leave the timer armed: clean up again
            try:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, previous_handler)
                if outer_remaining > 0:
                    left = outer_remaining - (time.monotonic() - started)
                    signal.setitimer(signal.ITIMER_REAL, max(left, 1e-6))
                break
            except ResourceLimitError:  # the outer budget's alarm: it is re-armed above and fires again
                continue


def expanded_terms(expr, cap: int = 1_000_000) -> int:
    """An upper bound on the number of terms of ``sympy.expand(expr)``, counted without expanding.

    A sum has at most as many terms as its parts together, a product at most the product of
    its factors' counts, ``b**n`` (n a positive integer) at most the C(n + k - 1, n) monomials
    of degree n in the k terms of ``b``; anything else (a symbol, a number, ``sin(...)``, a
    negative power) is one term. The count stops at ``cap + 1`` (anything above ``cap`` is
    "too big"), and each distinct subexpression is counted once, so the cost is linear in the
    size of ``expr``. Used to decide, before starting, whether an expansion is affordable.
    """
    import sympy as sp  # here, not at import: the command line starts without sympy where it can

    memo: dict = {}
    over = cap + 1
    stack = [(expr, False)]
    while stack:  # post-order without recursion: reference entries can nest deeply
        e, ready = stack.pop()
        if e in memo:
            continue
        args = e.args if isinstance(e, sp.Basic) and (e.is_Add or e.is_Mul or e.is_Pow) else ()
        if args and not ready:
            stack.append((e, True))
            stack.extend((a, False) for a in args if a not in memo)
            continue
        if not args:
            n = 1
        elif e.is_Add:
            n = min(over, sum(memo[a] for a in args))
        elif e.is_Mul:
            n = 1
            for a in args:
                n = min(over, n * memo[a])
        elif e.exp.is_Integer and e.exp > 0:
            k, p = memo[e.base], int(e.exp)
            n = 1 if k == 1 else (over if p > over else min(over, math.comb(p + k - 1, p)))
        else:
            n = 1
        memo[e] = n
    return memo[expr]


def memory_limit(max_bytes: int | None) -> None:
    """Cap this process's address space at ``max_bytes`` (no-op where unsupported)."""
    if max_bytes is None:
        return
    try:
        import resource
    except ImportError:  # pragma: no cover - non-POSIX
        return
    _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    limit = max_bytes if hard == resource.RLIM_INFINITY else min(max_bytes, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


#: Allocations between collections of the youngest generation in a grading worker (CPython's default is 700).
GRADING_GC_THRESHOLD = 20_000


def tune_collector_for_grading() -> None:
    """Tune Python's cyclic garbage collector for a process that grades many submissions.

    What exists when grading starts (imported modules, the references, their compiled kernels:
    some 400,000 objects) lives as long as the process, yet every full collection would walk it
    again; ``gc.freeze`` leaves it out of all later collections. The youngest generation is then
    collected every :data:`GRADING_GC_THRESHOLD` allocations rather than 700: a submission's
    short-lived objects are freed by reference counting, and cycles are still collected, only in
    larger batches. Verdicts do not depend on it (nothing graded reads the collector's state);
    grading is faster per core (``make bench``, the reader section, grades the same way)."""
    import gc

    gc.freeze()
    gc.set_threshold(GRADING_GC_THRESHOLD, 10, 10)  # the older generations as often, relative to it, as by default

"""Independent computations in forked processes, with the parent as the fallback.

:func:`fork_map` computes a list of calls (functions of no arguments) in up to ``jobs``
forked processes and returns their results in order. The calls and what they read are
inherited by the processes at the fork, never pickled; only each call's index goes to a
process and its result (pickled) comes back. Whatever goes wrong in a process (the call
raises, the result cannot be pickled, the process is killed) only means that call is made
again in the parent, after the others: the outcome is always that of making the calls one
after the other in the parent (the same values, or the same exception raised here).

The processes ignore Ctrl-C (the parent decides), and die with the parent, even when it is
killed with ``kill -9`` (:func:`die_with_parent`).
"""

from __future__ import annotations

import collections
import gc
import multiprocessing
import os
import signal
import sys
import threading
import time
from multiprocessing.connection import wait
from typing import Callable, Sequence, TypeVar

__all__ = ["die_with_parent", "fork_map"]

T = TypeVar("T")
U = TypeVar("U")

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int) -> None:
    """Make this (forked) process die when the parent does, even by ``kill -9``: on Linux the kernel
    sends SIGKILL when the parent exits (``prctl(PR_SET_PDEATHSIG)``); everywhere a watcher
    thread exits once the parent pid is gone (the process is re-parented)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError, ValueError):
            pass
    if os.getppid() != parent:  # the parent died before the line above took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _can_fork() -> bool:
    return "fork" in multiprocessing.get_all_start_methods()


def _serve(conn, calls: Sequence[Callable[[], object]], parent: int) -> None:
    """A forked process: make the calls whose indices it is sent, send back ``(index, ok, value)``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(parent)
    while True:
        try:
            index = conn.recv()
        except (EOFError, OSError):
            return
        if index is None:
            return
        try:
            reply = (index, True, calls[index]())
        except BaseException:  # noqa: BLE001 - the parent makes the call again and sees what happens
            reply = (index, False, None)
        try:
            conn.send(reply)
        except (OSError, ValueError):
            return
        except Exception:  # noqa: BLE001 - a result that cannot be pickled: the parent makes the call
            conn.send((index, False, None))


def fork_map(calls: Sequence[Callable[[], T]], jobs: int, *, meanwhile: Callable[[], U] | None = None) -> tuple[list[T], U | None]:
    """``([call() for call in calls], meanwhile())``, the calls made by up to ``jobs`` forked
    processes (see the module docstring) while the parent makes ``meanwhile`` (None: nothing);
    with one job, one call, or no ``fork`` on this system, all in the parent."""
    calls = list(calls)
    if jobs <= 1 or len(calls) <= 1 or not _can_fork():
        return [call() for call in calls], (meanwhile() if meanwhile else None)
    ctx = multiprocessing.get_context("fork")
    parent = os.getpid()
    workers = []
    results: dict[int, T] = {}
    here, receiver = None, None
    try:
        gc.freeze()  # the parent's objects: never scanned by the processes' collector (nor copied for it)
        try:
            for _ in range(min(jobs, len(calls))):
                near, far = ctx.Pipe()
                proc = ctx.Process(target=_serve, args=(far, calls, parent), daemon=True)
                proc.start()
                far.close()
                workers.append({"proc": proc, "conn": near, "task": None})
        finally:
            gc.unfreeze()
        # the processes are sent their calls and their results taken by a thread, so that none of them
        # waits while the parent makes ``meanwhile``
        receiver = threading.Thread(target=_dispatch, args=(workers, len(calls), results), name="fork-map", daemon=True)
        receiver.start()
        if meanwhile:
            here = meanwhile()
        receiver.join()
    finally:
        for w in workers:
            w["proc"].kill()
        if receiver is not None:
            receiver.join(5)  # it sees the processes gone and stops
        for w in workers:
            w["proc"].join(5)
            w["conn"].close()
    for index in range(len(calls)):  # what no process returned, in order: as if made here all along
        if index not in results:
            results[index] = calls[index]()
    return [results[index] for index in range(len(calls))], here


def _dispatch(workers: list[dict], count: int, results: dict) -> None:
    """Hand the calls ``0 .. count - 1`` to the worker processes as each one is free, and keep their
    results; a call whose worker is gone (or failed) is left out of ``results``."""
    pending = collections.deque(range(count))
    try:
        for w in workers:
            _hand_on(w, pending)
        while any(w["task"] is not None for w in workers):
            busy = [w for w in workers if w["task"] is not None]
            ready = wait([w["conn"] for w in busy] + [w["proc"].sentinel for w in busy])
            for w in busy:
                if w["conn"] not in ready and w["proc"].sentinel not in ready:
                    continue
                try:
                    reply = w["conn"].recv() if w["conn"].poll() else None
                except (EOFError, OSError):
                    reply = None
                w["task"] = None
                if reply is None:  # the process is gone: its call is made in the parent
                    continue
                index, ok, value = reply
                if ok:
                    results[index] = value
                _hand_on(w, pending)
    except Exception:  # noqa: BLE001 - the parent makes whatever is not in results
        return


def _hand_on(w: dict, pending: collections.deque) -> None:
    """Send worker ``w`` the next call's index (a worker that cannot be reached gets none)."""
    if not pending or not w["proc"].is_alive():
        return
    index = pending.popleft()
    try:
        w["conn"].send(index)
        w["task"] = index
    except (OSError, ValueError):
        pending.appendleft(index)

"""Sample points of a comparison: one pool per question, a seeded choice from it per answer.

Every question has a pool of :data:`POOL` random points, drawn once from a seed that depends
only on the problem and the question. An answer is compared at ``count`` consecutive points of
that pool (a window), whose start is chosen by a seed that comes from the answer itself
(compare.py), so a verdict depends on nothing but the problem, the question and the answer.
The pool's points are independent draws, so for an honest answer the points of its window are
independent draws too; a window is a view of the pool, not a copy. Against an answer crafted to
agree at one window (there are only ``POOL - count + 1`` windows, and the pool can be computed
from the problem file) the defence is the exact decision, and where it cannot decide, a 40-digit
test at points outside the window (:func:`audit`).

What is computed from the points alone (the reference's values, a diagnosis' alternative
answers and reference terms) is computed at each point of the pool once, the first time an
answer is compared there, and looked up for every later answer (:func:`at`). These functions
work point by point (elementwise numpy, one matrix at a time), so a point gets the same number
whichever other points it is computed with: the outcome is the one evaluating at the chosen
points would give. A per-student version of a problem has its own reference and pool, and
computes only the points its answers use.

A :class:`Sample` is the chosen points as a read-only mapping ``name -> values``; a copy
(``dict(sample)``) is a plain dict that is evaluated directly, which is how a diagnosis that
changes some values (a number typed for a symbol) gets its own.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable

import numpy as np

__all__ = ["POOL", "Pool", "Sample", "at", "audit", "choose", "sample"]

#: Points in a question's pool.
POOL = 1024


class Sample(dict):
    """Values at points chosen from a :class:`Pool`: ``name -> array``, read-only.

    ``pool`` is the pool and ``index`` the chosen window of it (a ``slice``)."""

    __slots__ = ("pool", "index")

    def _refuse(self, *args, **kwargs):
        raise TypeError("sample points are shared read-only; copy them with dict(...) to change values")

    __setitem__ = __delitem__ = __ior__ = update = pop = popitem = setdefault = clear = _refuse  # type: ignore[assignment]

    def __reduce__(self):  # pickled (sent to a worker) as the plain values
        return (dict, (dict(self),))


class Pool:
    """A question's :data:`POOL` points (``values``: name -> read-only array) and what was computed there."""

    def __init__(self, values: dict[str, np.ndarray]):
        self.names = tuple(values)
        self.table = np.array([values[n] for n in self.names], dtype=float).reshape(len(self.names), -1)
        self.table.flags.writeable = False
        self.values = dict(zip(self.names, self.table))  # rows of the read-only table
        self.size = self.table.shape[1]
        self._computed: dict[Callable, list] = {}  # fn -> [values at the pool's points, which are computed]

    def of(self, fn: Callable[[dict], np.ndarray], index: slice) -> np.ndarray:
        """``fn`` (a function of sample values) at the pool's points in the window ``index``, read-only:
        each point computed once, the first time some answer is compared there, and kept."""
        found = self._computed.get(fn)
        if found is None:
            found = self._computed[fn] = [None, np.zeros(self.size, dtype=bool)]
        kept, done = found
        window = done[index]
        if not window.all():
            missing = np.flatnonzero(~window) + index.start if type(index) is slice else index[~window]
            out = np.asarray(fn(dict(zip(self.names, self.table[:, missing]))))
            if kept is None:
                kept = found[0] = np.empty((self.size, *out.shape[1:]), dtype=out.dtype)
            if out.shape[1:] != kept.shape[1:] or out.dtype != kept.dtype:  # not point by point: never kept
                return np.asarray(fn(dict(zip(self.names, self.table[:, index]))))
            kept[missing] = out
            done[missing] = True
        view = kept[index]
        view.flags.writeable = False  # the pool's own values, shared by every answer
        return view

    def choose(self, index: slice | np.ndarray) -> Sample:
        out = Sample()
        values = self.table[:, index]  # a window: a view of the read-only table, read-only too
        values.flags.writeable = False  # (positions: a copy, made read-only as well)
        dict.update(out, zip(self.names, values))
        out.pool, out.index = self, index
        return out


def choose(seed: int, count: int, size: int = POOL) -> slice:
    """A window of ``count`` consecutive positions in ``range(size)``, starting where SHAKE-256 of
    the seed says (its first 8 bytes, little-endian, modulo the ``size - count + 1`` starts): the
    same on every machine."""
    if not 0 < count <= size:
        raise ValueError(f"cannot choose {count} distinct points of {size}")
    start = int.from_bytes(hashlib.shake_256(seed.to_bytes(8, "little")).digest(8), "little") % (size - count + 1)
    return slice(start, start + count)


def audit(values: Sample, qref, seed: int, count: int = 8) -> tuple[Sample, np.ndarray]:
    """``count`` points of the pool outside the window of ``values`` (a :class:`Sample`), and the
    reference's values there: where an entry agrees at its window and the exact decision cannot
    settle it, the 40-digit test looks at these. A window has only ``POOL - count + 1`` possible
    starts, so an answer crafted to agree at one window could be varied until its own seed picks
    that window; these points come from 16-bit words of SHAKE-256 of another reading of the seed
    (each position kept the first time it appears), like a random subset of the rest of the pool,
    which no such variation can aim at."""
    p, window = values.pool, values.index
    stream = hashlib.shake_256(b"audit\x00" + seed.to_bytes(8, "little"))
    chosen: list[int] = []
    words = 4 * count
    while len(chosen) < count:
        chosen.clear()
        for v in np.frombuffer(stream.digest(2 * words), dtype="<u2") % p.size:
            v = int(v)
            if not window.start <= v < window.stop and v not in chosen:
                chosen.append(v)
                if len(chosen) == count:
                    break
        words *= 2
    index = np.array(chosen, dtype=np.intp)
    return p.choose(index), p.of(qref.evaluate, index)


def pool(qref) -> Pool:
    """The pool of ``qref`` (a reference.QuestionReference): POOL points drawn from the problem and the
    question, made when first asked for and kept with the reference."""
    found = getattr(qref, "_points_pool", None)
    if found is None:
        pr = qref.problem_ref
        text = f"pool\x00{pr.problem.digest or pr.problem.id}\x00{qref.question.id}"
        seed = int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")
        found = Pool(pr.draw(seed, POOL))
        qref._points_pool = found
    return found


def sample(qref, seed: int, count: int) -> tuple[Sample, np.ndarray]:
    """``count`` points of the pool of ``qref`` chosen by ``seed``, and the reference's values there:
    (values, R of shape (count, rows, cols))."""
    p = pool(qref)
    index = choose(seed, count, p.size)
    return p.choose(index), p.of(qref.evaluate, index)


def at(fn: Callable[[dict], np.ndarray], values: dict) -> np.ndarray:
    """``fn(values)``: from the pool when ``values`` is a :class:`Sample`, else computed."""
    if type(values) is Sample:
        return values.pool.of(fn, values.index)
    return fn(values)

"""Remembered proof outcomes: exact decisions kept in the cache folder, for every later check and worker.

A :class:`~robograde.decide.Decision` (``equal``, ``different``, or ``unknown`` when not settled
within its work limit) is a pure function of the entry as read, the reference entry, the
positive joint variables, the problem's symbols, the work limit and robograde's code. The
:class:`ProofStore` keeps the decisions that cost at least :data:`MIN_STORED_WORK` units of work,
and every decision that ran out of work (``unknown``, "not settled within N units"), one small
signed file each (a :class:`~robograde.memo.SignedStore` entry of kind ``proofs``),
keyed by a digest of all of these, so a Puma mass-matrix entry whose proof runs out of work is
not tried again by the next ``check`` or by another ``grade --jobs`` worker. A remembered
decision is the decision recomputation gives, field for field (its work count too): the
verdicts are byte-identical with or without the store.
"""

from __future__ import annotations

import hashlib
import json
from typing import Mapping
from weakref import WeakKeyDictionary

import sympy as sp

from .decide import Decision
from .memo import SignedStore, digest_text
from .serial import SerialError, dump_exprs, load_exprs
from .signing import code_digest

__all__ = ["MIN_STORED_WORK", "ProofStore"]

#: Decisions cheaper than this (in work units) are decided again rather than read from a file.
MIN_STORED_WORK = 10_000


def expr_digest(expr: sp.Basic, symbols: Mapping[str, sp.Symbol]) -> str:
    """sha256 of an expression's serial form (its exact structure, symbols by name)."""
    nodes, roots = dump_exprs([expr], symbols)
    return hashlib.sha256(json.dumps([nodes, roots], separators=(",", ":")).encode()).hexdigest()


class ProofStore:
    """Decisions on disk (see the module docstring); ``store.hits`` counts those read back.

    ``min_work``: the least work (units) a decision must have cost to be kept (default
    :data:`MIN_STORED_WORK`, read when the store is made).
    """

    KIND = "proofs"

    def __init__(self, store: SignedStore, min_work: int | None = None):
        self.store = store
        self.min_work = MIN_STORED_WORK if min_work is None else min_work
        self._references: WeakKeyDictionary = WeakKeyDictionary()  # question reference -> {(r, c): digest}

    @property
    def usable(self) -> bool:
        return self.store.folder is not None

    def key(self, qref, r: int, c: int, text: str, symbols: Mapping[str, sp.Symbol], positive, work_limit: int) -> str | None:
        """The decision's key, or None when the reference entry has no serial form."""
        digests = self._references.get(qref)
        if digests is None:
            digests = self._references[qref] = {}
        if (r, c) not in digests:
            try:
                digests[(r, c)] = expr_digest(qref.exact[r, c], symbols)
            except SerialError:
                digests[(r, c)] = None
        if digests[(r, c)] is None:
            return None
        if "symbols" not in digests:  # the symbols' names and assumptions
            digests["symbols"] = digest_text(*(f"{n}:{sp.srepr(s)}" for n, s in sorted(symbols.items())))
        return digest_text("proof", code_digest(), text, digests[(r, c)], ",".join(sorted(positive)), str(work_limit),
                           digests["symbols"])

    def get(self, key: str | None, symbols: Mapping[str, sp.Symbol]) -> Decision | None:
        if key is None:
            return None
        data = self.store.get(self.KIND, key)
        if data is None:
            return None
        try:
            exprs = data["exprs"]
            difference, relative = (load_exprs(exprs["nodes"], [r], symbols)[0] if r is not None else None
                                    for r in exprs["roots"])
            return Decision(_text(data["outcome"]), _int(data["work"]), _int(data["limit"]), _text(data["reason"]),
                            _text(data["detail"]), difference, relative,
                            None if data["digits"] is None else _int(data["digits"]))
        except (SerialError, KeyError, TypeError, ValueError):
            return None

    def put(self, key: str | None, decision: Decision, symbols: Mapping[str, sp.Symbol]) -> bool:
        """Keep ``decision`` when it cost at least ``min_work`` units or ran out of work (and can be written exactly)."""
        if key is None or (decision.work < self.min_work and decision.reason != "work_limit"):
            return False
        parts = [decision.difference, decision.relative]
        if not all(p is None or isinstance(p, sp.Basic) for p in parts):
            return False
        try:
            nodes, roots = dump_exprs([p for p in parts if p is not None], symbols)
        except SerialError:
            return False
        it = iter(roots)
        data = {"outcome": decision.outcome, "work": decision.work, "limit": decision.limit, "reason": decision.reason,
                "detail": decision.detail, "digits": decision.approximation_digits,
                "exprs": {"nodes": nodes, "roots": [next(it) if p is not None else None for p in parts]}}
        return self.store.put(self.KIND, key, data)


def _text(value) -> str:
    if not isinstance(value, str):
        raise TypeError("expected text")
    return value


def _int(value) -> int:
    if type(value) is not int:
        raise TypeError("expected an integer")
    return value

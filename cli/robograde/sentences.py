"""Feedback sentences that hold expressions: plain for machines, readable for people.

A :class:`Sentence` is a ``str``: the sentence as the JSON report writes it, every expression
in it in plain sympy syntax (``Expected: l1*l2*m2*cos(theta2) + l2**2*m2.``). It also keeps
the parts it was made of (text, sympy expressions, parsed formulas), so that a report for
people can write the same sentence with each expression in a readable form
(``Expected: c₂⋅l₁⋅l₂⋅m₂ + l₂²⋅m₂.``, see :func:`robograde.readable.one_line`). Being a
``str``, it passes unchanged through everything that handles feedback as text; equality and
hashing are the plain text's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

__all__ = ["EntryAsRead", "Sentence"]


@dataclass(frozen=True)
class EntryAsRead:
    """How an entry written with implicit products was read, inside a sentence: the entry's 0-based
    ``index`` (row, column) and the canonical text of the parsed formula (``2*m2*l1``), which is
    what the plain sentence writes."""

    index: tuple[int, int]
    text: str

    def __str__(self) -> str:
        return self.text


def _plain(part) -> str:
    if isinstance(part, str):
        return part
    if type(part) is sp.Symbol:
        return part.name  # what sp.sstr prints for a symbol, without setting up a printer
    if isinstance(part, sp.Basic):
        return sp.sstr(part)
    return str(part)  # a parsed Formula: its canonical text


class Sentence(str):
    """A feedback sentence (its plain text) that remembers its parts; build with :meth:`of`."""

    parts: tuple

    def __new__(cls, parts: tuple):
        self = super().__new__(cls, "".join(_plain(p) for p in parts))
        object.__setattr__(self, "parts", tuple(parts))
        return self

    @classmethod
    def of(cls, *parts) -> Sentence:
        """The sentence made of ``parts``: strings, sympy expressions and parsed formulas, in order."""
        return cls(tuple(parts))

    def __setattr__(self, name, value):
        raise AttributeError("a Sentence is immutable")

    __delattr__ = __setattr__

    def __reduce__(self):
        return (Sentence, (self.parts,))

    def readable(self, show: Callable[[object], str]) -> str:
        """The sentence with each part that is not text written by ``show`` (text parts as they are)."""
        return "".join(p if isinstance(p, str) else show(p) for p in self.parts)

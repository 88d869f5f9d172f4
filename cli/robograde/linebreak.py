"""Where a long entry is broken into lines: between the top-level terms of a sum, never inside one.

One layout for every printed format (text, LaTeX, MathML); each format measures and draws
it. :func:`break_sum` fills rows with whole terms of ``expr``; every row after the first
starts with its operator (``+ term`` or ``- term``). A term too wide for a row of its own is
broken at its own top-level factors: its widest sum factor (``θ̇₁⋅θ̇₂⋅(...)``) opened, broken
the same way inside the parentheses and closed; or, for a product without a sum, between its
factors (the next row starting with ``⋅``). A factor that is still too wide is one piece
``"flat"``: the format prints it in one-line form on a row of its own. Nothing here changes an
expression: only where rows end.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

__all__ = ["Measure", "Piece", "Row", "break_sum", "ordered_terms", "signed", "split_factor"]

#: Sums inside sums are opened at most this deep.
MAX_DEPTH = 3


@dataclass(frozen=True)
class Piece:
    """One thing a row draws.

    ``kind``: ``"term"`` (``expr`` a term of a sum, drawn after its sign), ``"open"`` (``expr``
    the factor before an opening parenthesis, 1 for none, drawn after its sign), ``"close"`` (a
    closing parenthesis), ``"factor"`` (``expr`` one factor of a broken product) or ``"flat"``
    (``expr`` a factor to print in one-line form). ``sign``: ``"+"``, ``"-"`` or ``"⋅"`` (a factor
    after the first). ``lead``: the first of its sum (drawn with no operator, or a bare minus).
    """

    kind: str
    sign: str = "+"
    lead: bool = False
    expr: sp.Expr | None = None


@dataclass(frozen=True)
class Row:
    """One output line: where it starts (``start``, in the measure's units; the first row starts after
    the label) and how deep in opened parentheses (``depth``), and its pieces."""

    start: float
    depth: int
    pieces: tuple[Piece, ...]


@dataclass(frozen=True)
class Measure:
    """How wide things are drawn by one format, in one unit (columns, pt, characters).

    ``term(expr)``: a term's body (or a factor); ``op(sign, lead, row_start)``: the operator
    before it; ``open(expr)``: the factor before a parenthesis and the parenthesis; ``close``:
    the closing parenthesis; ``hang(depth, column)``: where a continuation row starts at
    ``depth`` when the enclosing parenthesis opened at ``column`` (``column`` is None at depth 0).
    """

    term: Callable[[sp.Expr], float]
    op: Callable[[str, bool, bool], float]
    open: Callable[[sp.Expr], float]
    close: float
    hang: Callable[[int, float | None], float]


def ordered_terms(expr: sp.Expr) -> list[sp.Expr]:
    """The terms of a sum in the order sympy prints them (the expression itself if not a sum)."""
    return list(expr.as_ordered_terms()) if expr.is_Add else [expr]


def signed(term: sp.Expr) -> tuple[str, sp.Expr]:
    """``term`` as (sign, body): ``-a⋅b`` is ("-", a⋅b)."""
    return ("-", -term) if term.could_extract_minus_sign() else ("+", term)


def split_factor(term: sp.Expr):
    """term = outer ⋅ (inner sum): the widest sum among the factors of its numerator, or None."""
    if not term.is_Mul:
        return None
    num, den = sp.fraction(term)
    factors = list(sp.Mul.make_args(num))
    sums = [f for f in factors if f.is_Add]
    if not sums:
        return None
    inner = max(sums, key=lambda f: len(str(f)))
    rest = list(factors)
    rest.remove(inner)
    return sp.Mul(*rest) / den, inner


class _Rows:
    """The rows made so far, and how to measure a piece."""

    def __init__(self, m: Measure):
        self.m = m
        self.rows: list[Row] = []

    def piece_width(self, p: Piece, row_start: bool) -> float:
        if p.kind == "close":
            return self.m.close
        if p.kind == "open":
            return self.m.op(p.sign, p.lead, row_start) + self.m.open(p.expr)
        return self.m.op(p.sign, p.lead, row_start) + self.m.term(p.expr)


def break_sum(expr: sp.Expr, m: Measure, width: float, first: float = 0.0) -> list[Row]:
    """``expr`` in rows no wider than ``width`` where that can be helped; the first row starts at ``first``."""
    state = _Rows(m)
    current, _, start, depth = _sum(state, expr, 0, None, [], first, first, width)
    state.rows.append(Row(start, depth, tuple(current)))
    return state.rows


def _sum(state: _Rows, expr, depth, column, current, start, used, width, row_depth=0):
    """Append the terms of ``expr`` to the row being filled (``current``, ``used`` wide, starting at
    ``start``, at ``row_depth``); return the row being filled then, its width, start and depth."""
    m = state.m
    broken = False  # the term before was broken over rows: the next starts a row of its own
    for k, term in enumerate(ordered_terms(expr)):
        sign, body = signed(term)
        lead = k == 0
        piece = Piece("term", sign, lead, body)
        w = state.piece_width(piece, not current)
        if used + w <= width and not broken:
            current, used = current + [piece], used + w
            continue
        broken = False
        if current and (not lead or current[-1].kind == "open"):  # the term goes on a row of its own
            state.rows.append(Row(start, row_depth, tuple(current)))
            start, row_depth = m.hang(depth, column), depth
            current, used = [], start
            w = state.piece_width(piece, True)
            if used + w <= width:
                current, used = [piece], used + w
                continue
        rows = len(state.rows)
        current, used, start, row_depth = _term(state, sign, lead, body, depth, column, current, start, used,
                                                width, row_depth)
        broken = len(state.rows) > rows
    return current, used, start, row_depth


def _term(state: _Rows, sign, lead, body, depth, column, current, start, used, width, row_depth):
    """A term too wide for a row of its own, broken at its top-level factors."""
    m = state.m
    split = split_factor(body) if depth < MAX_DEPTH else None
    if split is not None:
        outer, inner = split
        opening = Piece("open", sign, lead, outer)
        used += state.piece_width(opening, not current)
        current = current + [opening]
        current, used, start, row_depth = _sum(state, inner, depth + 1, used, current, start, used,
                                               width - m.close, row_depth)
        return current + [Piece("close")], used + m.close, start, row_depth
    factors = list(sp.Mul.make_args(body)) if body.is_Mul else [body]
    for i, f in enumerate(factors):
        piece = Piece("factor", sign if i == 0 else "⋅", lead and i == 0, f)
        w = state.piece_width(piece, not current)
        if used + w > width and current:
            state.rows.append(Row(start, row_depth, tuple(current)))
            start, row_depth = m.hang(depth, column), depth
            current, used = [], start
            w = state.piece_width(piece, True)
        if used + w > width:
            piece = Piece("flat", piece.sign, piece.lead, f)
        current, used = current + [piece], used + w
    return current, used, start, row_depth

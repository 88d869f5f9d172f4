"""Unicode matrices and entries laid out within a width (the text answer key).

:func:`render_answer` prints a matrix as sympy's 2-D picture when it fits the
width; otherwise one entry per block (``M[1,2] = M[2,1] = ...`` for a
symmetric matrix), each entry broken only between whole terms into lines that fit
(:func:`robograde.linebreak.break_sum`: a term too wide for a line of its own is
broken at its own factors, ``θ̈₁⋅(...)`` inside plain parentheses), each line
one 2-D picture of its own, so no bracket, fraction or power is ever cut.
Nothing here changes an expression: only where lines end.
:func:`terminal_width` is the width to use: ``COLUMNS``, else the terminal's
width, else 100 when the output is not a terminal.
"""

from __future__ import annotations

import os
import shutil
import sys
import unicodedata

import sympy as sp
from sympy.printing.pretty.pretty import PrettyPrinter
from sympy.printing.pretty.stringpict import prettyForm, stringPict

from .linebreak import Measure, Row, break_sum

__all__ = ["DEFAULT_WIDTH", "MIN_WIDTH", "render_answer", "render_entry", "terminal_width"]

#: The width when the output is not a terminal (a file, a pipe, a test).
DEFAULT_WIDTH = 100
#: Narrower terminals are treated as this wide.
MIN_WIDTH = 40

_INDENT = "  "
_CONTINUE = "      "  # continuation lines of an entry


def terminal_width(stream=None) -> int:
    """``COLUMNS`` if set, the terminal's width if ``stream`` (stdout) is one, else :data:`DEFAULT_WIDTH`."""
    env = os.environ.get("COLUMNS", "")
    if env.isdigit() and int(env) > 0:
        return max(MIN_WIDTH, int(env))
    stream = sys.stdout if stream is None else stream
    try:
        if stream.isatty():
            return max(MIN_WIDTH, shutil.get_terminal_size((DEFAULT_WIDTH, 24)).columns)
    except (AttributeError, ValueError, OSError):
        pass
    return DEFAULT_WIDTH


def _printer(order: str | None = None) -> PrettyPrinter:
    return PrettyPrinter({"use_unicode": True, "wrap_line": False, "order": order})


def _pic(expr: sp.Expr, order: str | None = None) -> prettyForm:
    return _printer(order)._print(expr)


def _lines(pic: stringPict) -> list[str]:
    return [line.rstrip() for line in pic.render(wrap_line=False).split("\n")]


def _join(*pics) -> prettyForm:
    return prettyForm(*stringPict.next(*[prettyForm(p) if isinstance(p, str) else p for p in pics]))


def columns(line: str) -> int:
    """A line's width on a terminal: combining marks (the dot of θ̇) take no column."""
    return sum(1 for ch in line if not unicodedata.combining(ch))


def _outer(outer: sp.Expr) -> list:
    """What goes before the parenthesis of a broken factor: ``θ̈₁⋅``, or ``1/(den)⋅`` for a fraction (on one baseline)."""
    if outer == 1:
        return []
    num, den = sp.fraction(outer)
    if den == 1:
        return [_pic(outer), "⋅"]
    under = _pic(den)
    if den.is_Add or den.is_Mul:
        under = prettyForm(*under.parens())
    return ([_pic(num), "/"] if num != 1 else ["1/"]) + [under, "⋅"]


def _used(parts: list) -> int:
    return sum(len(p) if isinstance(p, str) else p.width() for p in parts)


def _op(sign: str, lead: bool, row_start: bool) -> str:
    if sign == "⋅":
        return "⋅"
    if lead:
        return "-" if sign == "-" else ""
    return f"{sign} " if row_start else f" {sign} "


def _factor_pic(f: sp.Expr) -> prettyForm:
    pic = _pic(f)
    return prettyForm(*pic.parens()) if f.is_Add else pic


def _one_line(f: sp.Expr) -> str:
    """A factor in one-line form (no 2-D box to cut): sympy's plain text."""
    return sp.sstr(f)


def _measure(width: int) -> Measure:
    base = len(_INDENT + _CONTINUE)

    def hang(depth: int, column):
        if column is None:
            return base
        return column if column <= width - 30 else base + 2 * depth

    def open_width(outer: sp.Expr) -> int:
        return _used(_outer(outer)) + 1

    return Measure(term=lambda e: _factor_pic(e).width(), op=lambda s, l, r: len(_op(s, l, r)),
                   open=open_width, close=1, hang=hang)


def _row_parts(row: Row, row_start: bool) -> list:
    parts: list = []
    for k, p in enumerate(row.pieces):
        first = row_start and k == 0
        if p.kind == "close":
            parts.append(")")
        elif p.kind == "open":
            parts += [_op(p.sign, p.lead, first), *_outer(p.expr), "("]
        elif p.kind == "flat":
            parts += [_op(p.sign, p.lead, first), _one_line(p.expr)]
        else:
            parts += [_op(p.sign, p.lead, first), _factor_pic(p.expr) if p.kind == "factor" else _pic(p.expr)]
    return [q for q in parts if not (isinstance(q, str) and q == "")]


def render_entry(expr: sp.Expr, label: str, width: int) -> list[str]:
    """``label = expr`` within ``width`` columns, broken only between whole terms (see :mod:`robograde.linebreak`).

    Each row is one 2-D picture of its own; a box (a bracket, a fraction, a power) is never cut.
    """
    head = f"{_INDENT}{label} = "
    pic = _join(head, _pic(expr))
    if pic.width() <= width:
        return _lines(pic)
    out: list[str] = []
    for i, row in enumerate(break_sum(expr, _measure(width), width, first=len(head))):
        lead = head if i == 0 else " " * int(row.start)
        out += _lines(_join(lead, *_row_parts(row, i > 0)) if row.pieces else _join(lead))
    return out


def render_answer(matrix: sp.MatrixBase, labels, width: int, symmetric: bool = False) -> list[str]:
    """A matrix as a 2-D picture when it fits ``width``, else one block per entry.

    ``labels(r, c)`` names an entry (``M[1,2]``). ``symmetric``: one block per entry of the
    upper triangle, named for both (``M[1,2] = M[2,1]``).
    """
    rows, cols = matrix.shape
    if (rows, cols) == (1, 1):
        whole = _pic(matrix[0, 0])
    else:
        whole = _pic(sp.Matrix(matrix))
    if len(_INDENT) + whole.width() <= width:
        return [_INDENT + line if line else line for line in _lines(whole)]
    out: list[str] = []
    for r in range(rows):
        for c in range(cols):
            if symmetric and c < r:
                continue
            label = labels(r, c)
            if symmetric and c != r:
                label = f"{label} = {labels(c, r)}"
            if out:
                out.append("")
            out += render_entry(matrix[r, c], label, width)
    return out

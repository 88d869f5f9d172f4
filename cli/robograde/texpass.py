"""The state of one translation pass of the LaTeX reader, and the helpers every part of it uses.

The translation reads the tokens (:mod:`robograde.textokens`) once, left to right, with an
explicit stack of open brackets instead of recursion, so that nothing grows with the input but
that stack, bounded by ``Limits.max_depth``. It emits pieces (:class:`_Piece`): operands, function
names, brackets, signs and operators, each with the column of the LaTeX it came from, which
:func:`robograde.textranslate._join` joins into the plain text of :mod:`robograde.safeexpr`.

:class:`_Pass` holds what the pass knows (the tokens, the pieces emitted, the stack, which of
e, E, d and D the problem has as symbols, the hints noted for messages) and the helpers that look
at a token, emit a piece and open a bracket. The grammar builds on it in layers, each a subclass of
the one before and each in its own module: :mod:`robograde.texoperands` (symbols and numbers),
:mod:`robograde.texrates` (time derivatives read as rates), :mod:`robograde.texfunctions`
(function calls) and :mod:`robograde.textranslate` (the core grammar, which runs the pass).
"""

from __future__ import annotations

from typing import NamedTuple

from .safeexpr import Limits
from .textokens import _fail, _tight, _Tok


class _Piece(NamedTuple):
    text: str
    kind: str  # x (operand), f (function name), ( ) +- neg op ,
    col: int


class _Ctx:
    """An open bracket of the translation: what closes it and what closing it emits."""

    __slots__ = ("closer", "col", "extra", "kind", "mark", "ops", "prev", "starts", "sums")

    def __init__(self, kind: str, col: int, closer: str, mark: int, prev=None, extra=None):
        self.kind, self.col, self.closer, self.mark = kind, col, closer, mark
        self.starts, self.ops, self.sums = 0, False, False
        self.prev, self.extra = prev, extra


#: What an open bracket of each kind (_Ctx.kind) is called in messages.
_WHAT = {"paren": "parentheses", "call": "the parentheses of the call", "arg": "the braces of the argument",
         "brace": "the braces", "sup": "the exponent", "exp": "the exponent", "frac1": "the numerator",
         "frac2": "the denominator", "sqrt": "\\sqrt{...}", "root": "\\sqrt[n]{...}"}


class _Pass:
    """What one pass over tokens[start:stop] (tokens[stop] ends it) knows, and its helpers."""

    def __init__(self, tokens: list[_Tok], start: int, stop: int, src: str, limits: Limits,
                 letters: frozenset = frozenset()):
        self.t = tokens
        self.k = start
        self.stop = stop
        self.src = src
        self.limits = limits
        self.out: list[_Piece] = []
        self.stack: list[_Ctx] = []
        self.sup_end = -1  # len(out) right after a superscript was emitted
        self.euler = "e" not in letters  # e^{...} is the exponential (the problem has no symbol e)
        self.capital_e = "E" in letters  # E is the problem's symbol; otherwise it is refused, not Euler's number
        #: (first column, last column, message): what to say instead when the names of that
        #: stretch of text cannot be resolved (a derivative, 1.5e3, a bare e)
        self.hints: list[tuple[int, int, str]] = []
        #: (column, as written, as \\dot): the time derivatives read as rates, explained where that
        #: rate is not a symbol of the problem
        self.derivatives: list[tuple[int, str, str]] = []
        #: the problem's symbol d (or D, which a d is read as): d\theta_1/dt may be a product with it
        self.d_symbol = "d" if "d" in letters else "D" if "D" in letters else None
        last = tokens[stop]  # the end, or the '&' or row break after a cell of a matrix
        self.end = last if last.kind == "end" else _Tok("end", "", last.col, last.col - 1, last.space)

    def tok(self, k: int) -> _Tok:
        return self.t[k] if k < self.stop else self.end

    def emit(self, text: str, kind: str, col: int) -> None:
        self.out.append(_Piece(text, kind, col))

    def ends_operand(self) -> bool:
        return bool(self.out) and self.out[-1].kind in ("x", ")")

    def operand_start(self) -> None:
        if self.stack and self.stack[-1].kind == "brace":
            self.stack[-1].starts += 1

    def operator(self, sums: bool) -> None:
        if self.stack and self.stack[-1].kind == "brace":
            self.stack[-1].ops = True
            self.stack[-1].sums = self.stack[-1].sums or sums

    def push(self, kind: str, col: int, closer: str, prev=None, extra=None) -> None:
        if len(self.stack) >= self.limits.max_depth:
            raise _fail(f"braces and parentheses are nested more than {self.limits.max_depth} deep", col)
        self.stack.append(_Ctx(kind, col, closer, len(self.out), prev, extra))

    def source(self, k: int, j: int) -> str:
        """The text of tokens[k:j] as written."""
        if j <= k:
            return ""
        return _tight(self.src[self.t[k].col - 1:self.tok(j - 1).end])

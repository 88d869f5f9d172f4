"""Expressions on one line, written as the text answer key writes them.

The key (:func:`robograde.report.solution_text`) prints sympy's unicode pictures: names as
Craig writes them (l₁, θ̇₁, I_zz as Izz₂, c₁₂ for cos(θ₁ + θ₂) after
:func:`robograde.report.display_form`) and ``⋅`` for products. Feedback sentences need the
same expressions inside a line of prose, so :func:`one_line` writes them linearly: the key's
names and ``⋅``, powers as superscripts (l₂²), square roots as √(…), quotients with ``/``, the
terms in the key's order. The printer only writes; it changes nothing in the expression.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.printing.precedence import PRECEDENCE, precedence
from sympy.printing.pretty.pretty import PrettyPrinter
from sympy.printing.str import StrPrinter

__all__ = ["one_line"]

_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


@lru_cache(maxsize=4096)
def _name(name: str) -> str:
    """A symbol's name as the key prints it (θ̇₁, l₁, Izz₂)."""
    text = PrettyPrinter({"use_unicode": True, "wrap_line": False}).doprint(sp.Symbol(name))
    return text if "\n" not in text else name


class _OneLine(StrPrinter):
    """sympy's plain printer with the key's names, ``⋅`` for products and superscript powers."""

    def _print_Symbol(self, expr):
        return _name(expr.name)

    _print_Dummy = _print_Symbol

    def _print_Mul(self, expr):
        return super()._print_Mul(expr).replace("*", "⋅")  # every other part is printed without '*'

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.base, expr.exp
        if exp == sp.S.Half:
            inner = self._print(base)
            return f"√{inner}" if base.is_Atom and (not base.is_Number or base.is_Integer) else f"√({inner})"
        if exp.is_Integer and exp < 0:
            positive = base if exp == -1 else sp.Pow(base, -exp, evaluate=False)
            return "1/" + self.parenthesize(positive, PRECEDENCE["Mul"] + 1)
        base_text = self.parenthesize(base, PRECEDENCE["Pow"], strict=False)
        if base.is_Number and base.is_negative or base.is_Rational and not base.is_Integer:
            base_text = f"({self._print(base)})"
        if exp.is_Integer:
            return base_text + str(exp).translate(_SUPERSCRIPT)
        exp_text = self._print(exp)
        return f"{base_text}^{exp_text if exp.is_Atom and precedence(exp) >= PRECEDENCE['Atom'] else f'({exp_text})'}"


#: A parenthesised group at most this long is kept on one line when a sentence is wrapped.
KEEP_TOGETHER = 30
_NBSP = "\u00a0"


def one_line(expr: sp.Basic, *, keep_groups: bool = False) -> str:
    """``expr`` on one line as the key writes it: ``c₂⋅l₁⋅l₂⋅m₂ + l₂²⋅m₂``.

    ``keep_groups``: the spaces inside each short parenthesised group (``(m₁ + m₂)``, at most
    :data:`KEEP_TOGETHER` characters) are no-break spaces, so that prose wrapped around the
    expression breaks it between its terms, not inside a factor.
    """
    text = _OneLine({"full_prec": False}).doprint(expr)
    if not keep_groups or "(" not in text:
        return text
    chars, opened = list(text), []
    for k, ch in enumerate(chars):
        if ch == "(":
            opened.append(k)
        elif ch == ")" and opened:
            start = opened.pop()
            if k - start <= KEEP_TOGETHER:
                chars[start:k] = [_NBSP if c == " " else c for c in chars[start:k]]
    return "".join(chars)

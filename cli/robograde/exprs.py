"""Numbers and sympy objects made into sympy expressions, without sympify.

``sympy.sympify`` also parses strings (through ``eval``), so robograde never calls it: the few
places that take "a sympy object or a plain number" (a problem's parsed values, the engine's own
results, integer coefficients) call :func:`as_expr`, which accepts exactly those and refuses
everything else, text included.
"""

from __future__ import annotations

import numbers
from fractions import Fraction

import sympy as sp

__all__ = ["as_expr"]


def as_expr(value) -> sp.Basic:
    """``value`` as a sympy object: sympy objects unchanged; int, Fraction and float as exact
    Integer, Rational and Float; any other type (a str above all) is a TypeError."""
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool):
        raise TypeError("a truth value is not an expression")
    if isinstance(value, numbers.Integral):
        return sp.Integer(int(value))
    if isinstance(value, Fraction):
        return sp.Rational(value.numerator, value.denominator)
    if isinstance(value, numbers.Real):
        return sp.Float(float(value))
    raise TypeError(f"expected a sympy object or a number, got {type(value).__name__}")

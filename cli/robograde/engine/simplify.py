"""Exact normal forms and readable simplification of dynamics expressions.

Dynamics entries are polynomials (or ratios of polynomials) in the sines and
cosines of joint angles, the rates and the parameters. Replacing sin(x) and
cos(x) by placeholders S and C and reducing modulo S**2 + C**2 - 1 (keeping
S to at most the first power) gives a *canonical* form: two such expressions
are equal exactly when their normal forms are. :func:`trig_normal_form`
computes it; :func:`is_zero` uses it as an exact zero test.

:func:`tidy` makes an answer-key entry readable: the normal form, terms
grouped by their trigonometric factor, sums of angles contracted
(c1 c2 - s1 s2 -> cos(theta1 + theta2)), choosing the shortest candidate.
Every step is an identity, and each entry has a time budget after which the
exact unsimplified expression is kept.
"""

from __future__ import annotations

from typing import Iterable

import sympy as sp
from sympy.simplify.fu import TR10i

from ..errors import ResourceLimitError
from ..limits import time_budget

__all__ = ["equal_parts", "is_zero", "normal_parts", "tidy", "tidy_matrix", "trig_normal_form"]

_TRIG_REWRITES = (sp.tan, sp.cot, sp.sec, sp.csc)

#: Entries with more operations than this are kept as they are by :func:`tidy`.
MAX_TIDY_OPS = 20_000


def as_expr(value) -> sp.Basic:
    """A sympy object for an engine value (a sympy expression or a Python number); never parses text."""
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"expected a sympy expression or a number, got {type(value).__name__}")
    return sp.Integer(value) if isinstance(value, int) else sp.Float(value)


_PLACEHOLDERS: dict[sp.Expr, tuple[sp.Dummy, sp.Dummy]] = {}


def _pair(arg: sp.Expr) -> tuple[sp.Dummy, sp.Dummy]:
    """The placeholders (S, C) for sin(arg), cos(arg): the same ones every time, so normal forms compare."""
    pair = _PLACEHOLDERS.get(arg)
    if pair is None:
        if len(_PLACEHOLDERS) > 10_000:
            _PLACEHOLDERS.clear()
        pair = _PLACEHOLDERS[arg] = (sp.Dummy("S"), sp.Dummy("C"))
    return pair


def _placeholders(expr: sp.Expr) -> tuple[sp.Expr, dict, list]:
    """Replace sin(x), cos(x) by placeholder symbols; return (expr, back-map, pairs)."""
    if expr.has(*_TRIG_REWRITES):
        expr = expr.rewrite(sp.cos)
    expr = sp.expand_trig(expr)
    forward, back, pairs = {}, {}, []
    for arg in {f.args[0] for f in expr.atoms(sp.sin, sp.cos)}:
        s, c = _pair(arg)
        forward[sp.sin(arg)], forward[sp.cos(arg)] = s, c
        back[s], back[c] = sp.sin(arg), sp.cos(arg)
        pairs.append((s, c))
    return expr.xreplace(forward), back, pairs


def _reduce(poly_expr: sp.Expr, pairs: Iterable[tuple[sp.Symbol, sp.Symbol]]) -> sp.Expr:
    """Reduce a polynomial in the placeholders modulo S**2 + C**2 - 1: S**n -> S**(n % 2) (1 - C**2)**(n // 2)."""
    out = sp.expand(poly_expr)
    cosine = dict(pairs)
    powers = {}
    for p in out.atoms(sp.Pow):
        if p.base in cosine and p.exp.is_Integer and p.exp >= 2:
            n = int(p.exp)
            powers[p] = p.base ** (n % 2) * (1 - cosine[p.base] ** 2) ** (n // 2)
    return sp.expand(out.xreplace(powers)) if powers else out


def normal_parts(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr, list]:
    """(numerator, denominator, placeholder pairs) of the normal form, still in placeholders."""
    placed, _, pairs = _placeholders(as_expr(expr))
    if any(p.exp.is_negative for p in placed.atoms(sp.Pow)):
        num, den = sp.fraction(sp.together(placed))
    else:
        num, den = placed, sp.Integer(1)
    return _reduce(num, pairs), _reduce(den, pairs), pairs


def trig_normal_form(expr: sp.Expr) -> sp.Expr:
    """The canonical form of ``expr`` modulo sin**2 + cos**2 = 1 (a ratio of reduced polynomials)."""
    expr = as_expr(expr)
    if not expr.has(sp.sin, sp.cos, *_TRIG_REWRITES):
        return sp.cancel(expr) if expr.is_Add or expr.is_Mul or expr.is_Pow else expr
    placed, back, pairs = _placeholders(expr)
    num, den = sp.fraction(sp.together(placed))
    num, den = _reduce(num, pairs), _reduce(den, pairs)
    if den == 1:
        return num.xreplace(back)
    num, den = sp.fraction(sp.cancel(num / den))
    return (_reduce(num, pairs) / _reduce(den, pairs)).xreplace(back)


def equal_parts(a: tuple, b: tuple) -> bool:
    """Whether two :func:`normal_parts` results are the same expression."""
    (na, da, pa), (nb, db, pb) = a, b
    if da == 1 and db == 1:
        return sp.expand(na - nb) == 0
    return _reduce(na * db - nb * da, pa + pb) == 0


def is_zero(expr: sp.Expr, budget: float | None = 2.0) -> bool | None:
    """True or False if ``expr`` is identically zero, None if that is not settled within ``budget`` s."""
    try:
        with time_budget(budget, "symbolic zero test"):
            return normal_parts(expr)[0] == 0
    except ResourceLimitError:
        return None
    except (sp.PolynomialError, TypeError, ValueError, ZeroDivisionError):
        return None


def _grouped(expr: sp.Expr) -> sp.Expr:
    """Group an expanded sum by its trigonometric factors, pulling common factors out of each group."""
    if not expr.is_Add:
        return sp.factor_terms(expr)
    groups: dict[sp.Expr, list] = {}
    for term in expr.args:
        trig, rest = [], []
        for factor in sp.Mul.make_args(term):
            (trig if factor.has(sp.sin, sp.cos) else rest).append(factor)
        groups.setdefault(sp.Mul(*trig), []).append(sp.Mul(*rest))
    parts = [sp.factor_terms(sp.Add(*coeffs)) * trig for trig, coeffs in groups.items()]
    return sp.Add(*parts)


def _contracted(expr: sp.Expr) -> sp.Expr:
    """The shorter of the trig-grouped form and its angle-sum contraction (c1 c2 - s1 s2 -> c12)."""
    grouped = _grouped(expr)
    if not expr.has(sp.sin, sp.cos):
        return grouped
    contracted = _grouped(sp.expand(TR10i(expr)))
    return min((grouped, contracted), key=_cost)


def _by_rates(expr: sp.Expr, rates: frozenset) -> sp.Expr:
    """Group an expanded sum by its products of rates (the M qdd, V, G layout), each coefficient tidied."""
    groups: dict[sp.Expr, list] = {}
    for term in sp.Add.make_args(expr):
        rate_part, rest = [], []
        for factor in sp.Mul.make_args(term):
            (rate_part if factor.free_symbols & rates else rest).append(factor)
        groups.setdefault(sp.Mul(*rate_part), []).append(sp.Mul(*rest))
    return sp.Add(*(_contracted(sp.Add(*coeffs)) * rate for rate, coeffs in groups.items()))


def _cost(expr: sp.Expr) -> tuple[int, int]:
    return (sp.count_ops(expr), len(str(expr)))


def tidy(expr: sp.Expr, budget: float | None = 5.0, rates: tuple = ()) -> sp.Expr:
    """A readable exact form of ``expr``: the shortest of several identities, within ``budget`` s.

    ``rates`` (the joint rates and accelerations) are grouped on, so that
    joint torques read as M qdd + V + G does.
    """
    expr = as_expr(expr)
    if expr.is_Atom:
        return expr
    best, best_cost = expr, _cost(expr)
    if best_cost[0] > MAX_TIDY_OPS:
        return expr  # far too large to expand within any budget: keep the exact form
    try:
        with time_budget(budget, "simplification"):
            normal = trig_normal_form(expr)
            num, den = sp.fraction(normal)
            candidates = [normal]
            if den != 1:
                den_forms = [sp.factor(den)]
                if den.has(sp.sin, sp.cos) and sp.count_ops(den) < 60:
                    den_forms.append(sp.trigsimp(den_forms[0]))
                candidates.append(_contracted(sp.expand(num)) / min(den_forms, key=_cost))
            elif not normal.has(sp.sin, sp.cos):
                candidates.append(sp.factor(normal))
            else:
                candidates.append(_contracted(normal))
            present = frozenset(rates) & normal.free_symbols
            if present and den == 1:
                # the M qdd + V + G layout reads best for dynamics, even when a little longer
                return _by_rates(normal, present)
            for cand in candidates:
                cost = _cost(cand)
                if cost < best_cost:
                    best, best_cost = cand, cost
    except ResourceLimitError:
        pass
    return best


def tidy_matrix(matrix: sp.MatrixBase, budget: float | None = 5.0, rates: tuple = ()) -> sp.ImmutableMatrix:
    """:func:`tidy` applied to every entry, each with its own budget."""
    return sp.ImmutableMatrix(matrix.shape[0], matrix.shape[1], [tidy(e, budget, rates) for e in matrix])

"""Double-precision evaluation of a recheck program, with a bound on its error.

:mod:`robograde.recheck` compiles an answer and a reference entry into
straight-line programs and runs them in 40-digit arithmetic. Most of the
entries it is asked about are grossly wrong (a sign, a missing term), and for
those 40 digits cannot change the outcome. :func:`evaluate` runs the same
program in plain Python floats and keeps, along the way, a first-order bound
on how far the result is from the exact value of the expression at the point:
every input and every operation rounds by at most ``u*|result| + eta``
(u = 2**-53, eta = 2**-1074 covers gradual underflow; the library functions
are given four times that), and each operation propagates the errors of its
operands by its derivative, ``|d f| <= |f'(x)| * e_x`` (with a factor 2 where
the derivative varies within the error, and no bound at all where the error is
not small against the operand). The caller multiplies the bound by a wide
safety factor before it trusts it.

Where the value could stop being real and finite within the error, there is no
bound: every quantity that must stay away from 0 (a denominator, the argument
of a log or of sign, the cosine under tan and sec, the sine under cot and csc,
``1 - x**2`` under asin and acos, the base of a power, atan2's radius and its
branch cut) is returned as a guard (its value, its error bound), and a
square root or a power of a number that is not positive, a float overflow,
a nan or an infinity anywhere, an unknown instruction, a symbol without a
value: all make :func:`evaluate` return None.

Nothing here evaluates text: the programs are tuples made by recheck.py, and
the functions called are Python's ``math`` ones.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import sympy as sp

__all__ = ["ETA", "U", "evaluate", "prepare"]

#: The unit roundoff of a double (round to nearest) ...
U = 2.0**-53
#: ... and the absolute rounding of gradual underflow (the smallest subnormal).
ETA = 2.0**-1074
#: What a library function (math.sin, math.exp, ...) may add: four times an operation's rounding.
_F = 4.0

_INF = math.inf

#: sympy function -> (math function, kind of error propagation and guard).
_MATH = {
    sp.sin: (math.sin, "lip1"), sp.cos: (math.cos, "lip1"), sp.atan: (math.atan, "lip1"),
    sp.tanh: (math.tanh, "lip1"),
    sp.tan: (math.tan, "tan"),
    sp.cot: (lambda x: 1.0 / math.tan(x), "cot"),
    sp.sec: (lambda x: 1.0 / math.cos(x), "sec"),
    sp.csc: (lambda x: 1.0 / math.sin(x), "csc"),
    sp.asin: (math.asin, "arc"), sp.acos: (math.acos, "arc"),
    sp.sinh: (math.sinh, "exp"), sp.cosh: (math.cosh, "exp"), sp.exp: (math.exp, "exp"),
    sp.log: (math.log, "log"),
    sp.Abs: (abs, "abs"),
    sp.sign: (lambda x: float((x > 0) - (x < 0)), "sign"),
}


def _constant(x) -> tuple[float, float]:
    """A program's constant as (double, error bound); raises OverflowError when it does not fit.

    Constants are what recheck.py puts in "num" instructions: (p, q) for p/q, "pi", "E", or a
    sympy number."""
    if type(x) is tuple:
        v = x[0] / x[1]  # int / int: correctly rounded, OverflowError when too large
    elif type(x) is str:
        v = math.pi if x == "pi" else math.e
    elif x is sp.pi or x is sp.E:
        v = math.pi if x is sp.pi else math.e
    else:
        v = float(x)
    if not math.isfinite(v):
        raise OverflowError("a constant too large for a double")
    return v, U * abs(v) + ETA


def prepare(program: tuple) -> tuple | None:
    """The program with its constants converted to doubles once (for programs run often, the
    reference entries'); None when a constant does not fit in a double."""
    code, symbols, result = program
    try:
        out = tuple(("numf", None, _constant(c)) if kind == "num" else (kind, arg, c) for kind, arg, c in code)
    except (OverflowError, TypeError, ValueError):
        return None
    return out, symbols, result


def evaluate(program: tuple, point: Mapping, guards: list) -> tuple[float, float] | None:
    """(the value of ``program`` at ``point`` (symbol -> double), a bound on its distance from the
    exact value at ``point``'s decimal reading), appending to ``guards`` (value, error bound) of
    every quantity that must stay away from 0; None when anything is not real and finite, or
    the program holds something this evaluation does not know.

    The instructions are recheck.py's: "sym", "num", "add"/"mul" (n-ary), "addf"/"mulf" (with
    minus/inverse flags), "numf" (a prepared constant), "neg", "sqrt", "powi", "pow", "f", "atan2"."""
    try:
        return _evaluate(program, point, guards)
    except (ArithmeticError, ValueError, KeyError, TypeError):  # overflow, x/0, log(-1), no value...
        return None


def _evaluate(program: tuple, point: Mapping, guards: list) -> tuple[float, float] | None:
    code, _, result = program
    vals: list = []
    errs: list = []
    put, keep, guard = vals.append, errs.append, guards.append
    u, eta = U, ETA
    for kind, arg, const in code:
        if kind == "mul" or kind == "mulf":
            v = vals[arg[0]]
            e = errs[arg[0]]
            fv = abs(v)
            if kind == "mul":
                for j in arg[1:]:
                    w = vals[j]
                    fw, ew, before = abs(w), errs[j], fv
                    v = v * w
                    fv = abs(v)
                    e = before * ew + fw * e + e * ew + u * fv + eta
            else:
                for j, inverse in zip(arg[1:], const):
                    w = vals[j]
                    fw, ew, before = abs(w), errs[j], fv
                    if inverse:
                        v = v / w
                        fv = abs(v)
                        guard((fw, ew))
                        e = (e + fv * ew) / (fw - ew) + u * fv + eta if fw > ew else _INF
                    else:
                        v = v * w
                        fv = abs(v)
                        e = before * ew + fw * e + e * ew + u * fv + eta
            put(v)
            keep(e)
        elif kind == "add" or kind == "addf":
            v = vals[arg[0]]
            if kind == "add":
                for j in arg[1:]:
                    v = v + vals[j]
            else:
                for j, minus in zip(arg[1:], const):
                    v = v - vals[j] if minus else v + vals[j]
            put(v)
            keep(sum([errs[j] for j in arg]) + len(arg) * (u * sum([abs(vals[j]) for j in arg]) + eta))
        elif kind == "sym":
            v = point[arg]
            put(v)
            keep(u * abs(v))
        elif kind == "numf":
            put(const[0])
            keep(const[1])
        elif kind == "num":
            v, e = _constant(const)
            put(v)
            keep(e)
        elif kind == "f":
            x, ex = vals[arg], errs[arg]
            func, how = _MATH[const]
            v = func(x)
            fv = abs(v)
            rnd = _F * (u * fv + eta)
            if how == "lip1":  # |f'| <= 1
                e = ex + rnd
            elif how == "abs":
                e = ex
            elif how == "sign":
                guard((x, ex))
                e = 0.0
            elif how == "tan" or how == "cot":  # |f'| = 1 + f**2; pole where cos (sin) is 0
                guard(((math.cos if how == "tan" else math.sin)(x), ex + 2 * u))
                e = 2 * ex * (1.0 + fv * fv) + rnd
            elif how == "sec" or how == "csc":  # |f'| = |f * tan| <= f**2
                guard(((math.cos if how == "sec" else math.sin)(x), ex + 2 * u))
                e = 2 * ex * fv * fv + rnd
            elif how == "arc":  # |f'| = 1/sqrt(1 - x**2)
                d = 1.0 - x * x
                guard((d, 2 * abs(x) * ex + ex * ex + 4 * u))
                e = 2 * ex / math.sqrt(d) + rnd if d > 0 else _INF
            elif how == "exp":  # |f'| <= |f| + 1
                e = 2 * ex * (fv + 1.0) + rnd if ex < 0.5 else _INF
            else:  # log: |f'| = 1/|x|
                guard((x, ex))
                e = 2 * ex / abs(x) + rnd
            put(v)
            keep(e)
        elif kind == "powi":
            x, ex, n = vals[arg], errs[arg], abs(const)
            if const < 0:
                guard((x, ex))
            v = x**const  # int exponent: ZeroDivisionError at 0, OverflowError when too large
            if type(v) is not float:
                return None
            fx, fv = abs(x), abs(v)
            if n == 0:
                e = 0.0
            elif fx == 0.0:
                e = ex**n if const > 0 else _INF
            else:
                rel = n * ex / fx
                e = fv * 2 * rel + (2 * n.bit_length() + 2) * (u * fv + eta) if rel < 0.5 else _INF
            put(v)
            keep(e)
        elif kind == "neg":
            put(-vals[arg])
            keep(errs[arg])
        elif kind == "pow":
            x, y = vals[arg[0]], vals[arg[1]]
            ex, ey = errs[arg[0]], errs[arg[1]]
            if not x > 0.0:
                return None  # sympy's value of a power of a base that is not positive may be complex
            guard((x, ex))
            v = x**y
            fv = abs(v)
            rel = abs(y) * ex / x + abs(math.log(x)) * ey
            e = fv * 2 * rel + 4 * (u * fv + eta) if rel < 0.5 else _INF
            put(v)
            keep(e)
        elif kind == "sqrt":
            x, ex = vals[arg], errs[arg]
            if not x > 0.0:
                return None
            guard((x, ex))
            v = math.sqrt(x)
            put(v)
            keep(ex / v + _F * (u * v + eta))
        elif kind == "atan2":  # the branch cut along x < 0, y = 0, and the origin
            y, x = vals[arg[0]], vals[arg[1]]
            ey, ex = errs[arg[0]], errs[arg[1]]
            v = math.atan2(y, x)
            r = math.hypot(x, y)
            guard((r, ex + ey))
            guard((y, ey))
            if x <= 0:
                guard((x, ex))
            put(v)
            keep(2 * (ex + ey) / r + _F * (u * (abs(v) + 1.0) + eta) if r else _INF)
        else:
            return None
    value, bound = vals[result], errs[result]
    # an infinity or a nan anywhere (a float overflow) makes its error infinite or nan, and that
    # reaches the sum; so does every unbounded step, even one the result does not depend on
    if not (math.isfinite(value) and sum(errs) < _INF):
        return None
    return value, bound

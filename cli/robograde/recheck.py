"""A second look at a numeric mismatch, in higher precision, before it is final.

Double precision can reject an exactly right answer when its terms cancel:
``g*m3*l3*c123 + 1e12*(sin(theta1)^2 + cos(theta1)^2 - 1)`` is the right
value plus an exact zero, but the zero is computed as 1e12 times a rounding
error. :func:`agrees_precisely` evaluates both sides at the mismatching
sample points with 40 significant digits (mpmath, through sympy's evalf) and
says whether they agree there. The work is bounded by counts, never by time:
at most :data:`MAX_POINTS` points, and only for expressions of at most
:data:`MAX_ANSWER_OPS` / :data:`MAX_REFERENCE_OPS` operations.

The 40-digit values are those of ``sp.N(expr.xreplace(point), 40)``
(:func:`_value`), but substituting into a sympy expression rebuilds it node
by node, which costs milliseconds per point. So each expression is first
compiled once (:func:`_compile`; the reference's entries are remembered) into
a straight-line program over mpmath's floating-point numbers, run at sympy's
precision of 40 digits (136 bits) and again at :data:`_HIGH` bits. The
difference of the two runs bounds, with a wide safety factor, how far any
40-digit evaluation of the expression (sympy's included) is from the true
value; where that cannot change the outcome at a point (the comparison is
far from its threshold, no argument is near a pole or a branch point of its
function, every value is real and finite), the outcome is the fast one.
Anything else (a function the program does not know, an imaginary value, a
near-tie) is decided at that point by :func:`_value` itself, so an outcome
is always the one the sympy evaluation gives.

Most entries asked about are grossly wrong (a sign, a missing term), and
there 40 digits cannot change the outcome. So at each point the same
programs are first run in double precision (:mod:`robograde.floatbound`) with
a running error bound, trusted under the same conditions and safety factor;
only when that cannot tell do the 40-digit runs follow. :data:`DECIDED`
counts how each point was decided.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import mpmath.libmp as mp
import numpy as np
import sympy as sp

from . import floatbound

__all__ = ["MAX_POINTS", "MAX_ANSWER_OPS", "MAX_REFERENCE_OPS", "MAX_ROUNDING_OPS", "agrees_precisely", "lost_to_rounding"]

MAX_POINTS = 8
MAX_ANSWER_OPS = 4_000
MAX_REFERENCE_OPS = 8_000
DIGITS = 40

#: sympy's precision for 40 digits (``mpmath.libmp.dps_to_prec(40)``), and a higher one.
_LOW = mp.dps_to_prec(DIGITS)
_HIGH = _LOW + 64
#: A fast outcome stands only when the quantity it depends on is farther from the threshold (or a
#: pole, or a branch point) than this many times its error bound ...
_SAFETY = 2.0**10
#: ... plus this fraction of the magnitudes involved (covers rounding to doubles, 2**-53).
_RELATIVE = 2.0**-40
_RND = mp.round_nearest

#: How many points each evaluation decided (in double precision, with the compiled 40-digit
#: programs, or by sympy itself): a record for tests and benchmarks, never read by a verdict.
DECIDED = {"double": 0, "40 digits": 0, "sympy": 0}


def _value(expr: sp.Expr, point: Mapping[sp.Symbol, sp.Float], digits: int = DIGITS) -> complex | None:
    try:
        v = sp.N(expr.xreplace(point), digits)
    except (TypeError, ValueError, ZeroDivisionError, ArithmeticError):
        return None
    if not v.is_number or v.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        return None
    try:
        return complex(v)
    except (TypeError, ValueError):
        return None


# -- straight-line programs over mpmath numbers ------------------------------------------------


class _Unsupported(Exception):
    """An expression (or a value) the fast evaluation does not handle: sympy decides."""


def _wrap1(f):
    return lambda x, prec: f(x, prec, _RND)


#: sympy function -> (mpmath function of (x, prec), what must stay away from 0 for the value
#: to be continuous there: "x" the argument, "cos"/"sin" of the argument, "1-x2" for 1 - x**2).
_UNARY = {
    sp.sin: (_wrap1(mp.mpf_sin), None), sp.cos: (_wrap1(mp.mpf_cos), None),
    sp.tan: (_wrap1(mp.mpf_tan), "cos"),
    sp.sec: (lambda x, p: mp.mpf_div(mp.fone, mp.mpf_cos(x, p + 10, _RND), p, _RND), "cos"),
    sp.csc: (lambda x, p: mp.mpf_div(mp.fone, mp.mpf_sin(x, p + 10, _RND), p, _RND), "sin"),
    sp.cot: (lambda x, p: mp.mpf_div(mp.fone, mp.mpf_tan(x, p + 10, _RND), p, _RND), "sin"),
    sp.asin: (_wrap1(mp.mpf_asin), "1-x2"), sp.acos: (_wrap1(mp.mpf_acos), "1-x2"),
    sp.atan: (_wrap1(mp.mpf_atan), None),
    sp.sinh: (_wrap1(mp.mpf_sinh), None), sp.cosh: (_wrap1(mp.mpf_cosh), None),
    sp.tanh: (_wrap1(mp.mpf_tanh), None),
    sp.exp: (_wrap1(mp.mpf_exp), None), sp.log: (_wrap1(mp.mpf_log), "x"),
    sp.Abs: (lambda x, p: mp.mpf_abs(x), None),
    sp.sign: (lambda x, p: mp.from_int(mp.mpf_sign(x)), "x"),
}


def _compile(expr: sp.Basic) -> tuple:
    """A straight-line program computing ``expr``: (instructions, symbols, result register).

    Instructions are (kind, register(s), constant): "sym" (a symbol's value), "num" (a sympy
    number, converted at the run's precision), "add"/"mul" (n-ary, in sympy's argument order),
    "pow", "powi" (an integer power), "f" (a function of one argument), "atan2". A subexpression
    that occurs more than once is computed once. Raises _Unsupported for anything else."""
    code: list = []
    regs: dict = {}
    symbols: list = []
    stack: list = [(expr, False)]
    while stack:
        node, ready = stack.pop()
        if node in regs:
            continue
        args = node.args
        if not ready and args and not node.is_Number:
            stack.append((node, True))
            stack.extend((a, False) for a in reversed(args) if a not in regs)
            continue
        if node.is_Symbol:
            ins = ("sym", node, None)
            symbols.append(node)
        elif node.is_Rational or node.is_Float or node is sp.pi or node is sp.E:
            ins = ("num", None, node)
        elif node.is_Add or node.is_Mul:
            ins = ("add" if node.is_Add else "mul", tuple(regs[a] for a in args), None)
        elif node.is_Pow:
            base, exponent = args
            if exponent.is_Integer:
                ins = ("powi", regs[base], int(exponent))
            else:
                ins = ("pow", (regs[base], regs[exponent]), None)
        elif node.func in _UNARY and len(args) == 1:
            ins = ("f", regs[args[0]], node.func)
        elif node.func is sp.atan2 and len(args) == 2:
            ins = ("atan2", (regs[args[0]], regs[args[1]]), None)
        else:
            raise _Unsupported(type(node).__name__)
        regs[node] = len(code)
        code.append(ins)
    return tuple(code), tuple(dict.fromkeys(symbols)), regs[expr]


def _compile_formula(formula, symbols: Mapping[str, sp.Symbol]) -> tuple:
    """The straight-line program of a parsed answer (a :class:`robograde.safeexpr.Formula`),
    read from its postfix instructions as :meth:`Formula.to_sympy` reads them (decimals exact;
    the value of ``to_sympy(symbols)``, which sympy may have rearranged, is then evaluated
    by a different but equal sequence of operations: the two runs' difference bounds both)."""
    from .program import _FUNCTIONS
    code: list = []
    stack: list = []
    leaves: list = []
    missing = object()  # a name that is not a symbol of the problem: never given a value
    for op, arg, _ in formula._code:
        if op == "num":
            p, q = (arg.mant * 10**arg.exp, 1) if arg.exp >= 0 else (arg.mant, 10**-arg.exp)
            if arg.degrees:
                code.append(("num", None, (p, q * 180)))
                code.append(("num", None, "pi"))
                code.append(("mul", (len(code) - 2, len(code) - 1), None))
            else:
                code.append(("num", None, (p, q)))
        elif op == "const":
            code.append(("num", None, arg))
        elif op == "name":
            symbol = symbols.get(arg, missing)
            leaves.append(symbol)
            code.append(("sym", symbol, None))
        elif op == "neg":
            code.append(("neg", stack.pop(), None))
        elif op == "pow":
            exponent, base = stack.pop(), stack.pop()
            k = code[exponent]
            if k[0] == "num" and type(k[2]) is tuple and k[2][1] == 1:
                code.append(("powi", base, k[2][0]))
            else:
                code.append(("pow", (base, exponent), None))
        elif op == "call":
            func = _FUNCTIONS[arg][1]
            if arg == "atan2":
                x = stack.pop()
                code.append(("atan2", (stack.pop(), x), None))
            elif arg == "sqrt":
                code.append(("sqrt", stack.pop(), None))
            elif func in _UNARY:
                code.append(("f", stack.pop(), func))
            else:
                raise _Unsupported(arg)
        else:  # add, mul
            count = len(arg) + 1
            terms = tuple(stack[len(stack) - count:])
            del stack[len(stack) - count:]
            code.append(("addf" if op == "add" else "mulf", terms, arg))
        stack.append(len(code) - 1)
    return tuple(code), tuple(leaves), stack[0]


def _number(x, prec: int) -> tuple:
    if type(x) is tuple:  # p/q, from a formula's literal
        return mp.from_rational(x[0], x[1], prec, _RND)
    if x == "pi" or x == "E":
        return mp.mpf_pi(prec, _RND) if x == "pi" else mp.mpf_e(prec, _RND)
    if x.is_Float:
        return x._mpf_
    if x.is_Integer:
        return mp.from_int(int(x.p))
    if x.is_Rational:
        return mp.from_rational(int(x.p), int(x.q), prec, _RND)
    return mp.mpf_pi(prec, _RND) if x is sp.pi else mp.mpf_e(prec, _RND)


def _run(program: tuple, point: Mapping, prec: int, guards: list | None) -> tuple:
    """The program's value at ``point`` (symbol -> mpf) with ``prec`` bits, and (when ``guards`` is a
    list) a bound on how far an evaluation with that precision may be from the exact value, found
    by running error analysis: every operation rounds by at most ``2**-prec`` relative (the inputs
    too), and errors propagate by the derivatives. The quantities that must stay away from 0 (a
    denominator, the argument of a log, ...) are appended to ``guards`` with their bounds. Raises
    for anything that is not real and finite."""
    code, _, result = program
    regs: list = []
    put = regs.append
    add, mul, div = mp.mpf_add, mp.mpf_mul, mp.mpf_div
    track = guards is not None
    u = 2.0**-prec
    errs: list = []
    keep = errs.append
    flt = mp.to_float
    for kind, arg, const in code:
        if kind == "sym":
            v = point[arg]
            put(v)
            if track:
                keep(abs(flt(v)) * u)
            continue
        if kind == "num":
            v = _number(const, prec)
            put(v)
            if track:
                keep(abs(flt(v)) * u)
            continue
        if kind in ("add", "addf"):
            v = regs[arg[0]]
            if kind == "add":
                for j in arg[1:]:
                    v = add(v, regs[j], prec, _RND)
            else:
                for j, minus in zip(arg[1:], const):
                    v = (mp.mpf_sub if minus else add)(v, regs[j], prec, _RND)
            put(v)
            if track:
                keep(sum(errs[j] for j in arg) + len(arg) * u * sum(abs(flt(regs[j])) for j in arg))
            continue
        if kind in ("mul", "mulf"):
            v = regs[arg[0]]
            e = errs[arg[0]] if track else 0.0
            fv = abs(flt(v)) if track else 0.0
            flags = const if kind == "mulf" else (False,) * (len(arg) - 1)
            for j, inverse in zip(arg[1:], flags):
                w = regs[j]
                if inverse:
                    v = div(v, w, prec, _RND)
                else:
                    v = mul(v, w, prec, _RND)
                if track:
                    fw, ew, before, fv = abs(flt(w)), errs[j], fv, abs(flt(v))
                    if inverse:
                        guards.append((fw, ew))
                        e = (e + fv * ew) / (fw - ew) + u * fv if fw > ew else math.inf
                    else:
                        e = before * ew + fw * e + e * ew + u * fv
            put(v)
            if track:
                keep(e)
            continue
        if kind == "neg":
            put(mp.mpf_neg(regs[arg]))
            if track:
                keep(errs[arg])
            continue
        if kind == "sqrt":
            x = regs[arg]
            if mp.mpf_sign(x) < 0:
                raise _Unsupported("the square root of a negative number")
            v = mp.mpf_sqrt(x, prec, _RND)
            put(v)
            if track:
                fx, ex = flt(x), errs[arg]
                guards.append((fx, ex))
                keep(ex / math.sqrt(fx) + u * abs(flt(v)) if fx > 0 else math.inf)
            continue
        if kind == "powi":
            x = regs[arg]
            v = mp.mpf_pow_int(x, const, prec, _RND)
            put(v)
            if track:
                fx, ex, fv, n = abs(flt(x)), errs[arg], abs(flt(v)), abs(const)
                if const < 0:
                    guards.append((fx, ex))
                if n == 0:
                    keep(0.0)
                elif fx == 0.0:
                    keep(ex**n if const > 0 else math.inf)
                else:
                    rel = n * ex / fx
                    keep(fv * 2 * rel + (2 * n.bit_length() + 2) * u * fv if rel < 0.5 else math.inf)
            continue
        if kind == "pow":
            x, y = regs[arg[0]], regs[arg[1]]
            if mp.mpf_sign(x) <= 0:
                raise _Unsupported("a power of a base that is not positive")
            v = mp.mpf_pow(x, y, prec, _RND)
            put(v)
            if track:
                fx, ex, fy, ey, fv = flt(x), errs[arg[0]], abs(flt(y)), errs[arg[1]], abs(flt(v))
                guards.append((fx, ex))
                rel = (fy * ex / fx + abs(math.log(fx)) * ey) if fx > 0 else math.inf
                keep(fv * 2 * rel + 4 * u * fv if rel < 0.5 else math.inf)
            continue
        if kind == "f":
            x = regs[arg]
            func, guard = _UNARY[const]
            v = func(x, prec)
            put(v)
            if not track:
                continue
            fx, ex, fv = flt(x), errs[arg], abs(flt(v))
            rnd = u * (fv + 1.0)
            name = const.__name__
            if guard == "x":
                guards.append((fx, ex))
            elif guard == "cos":
                guards.append((flt(mp.mpf_cos(x, prec, _RND)), ex + u))
            elif guard == "sin":
                guards.append((flt(mp.mpf_sin(x, prec, _RND)), ex + u))
            elif guard == "1-x2":
                guards.append((1.0 - fx * fx, 2 * abs(fx) * ex + ex * ex + 4 * u))
            if name in ("sin", "cos", "atan", "tanh", "Abs"):
                e = ex + rnd
            elif name == "sign":
                e = 0.0
            elif name in ("tan", "cot"):
                e = 2 * ex * (1.0 + fv * fv) + rnd
            elif name in ("sec", "csc"):
                e = 2 * ex * fv * fv + rnd
            elif name in ("asin", "acos"):
                d = 1.0 - fx * fx
                e = 2 * ex / math.sqrt(d) + rnd if d > 0 else math.inf
            elif name in ("sinh", "cosh", "exp"):
                e = 2 * ex * (fv + 1.0) + rnd if ex < 0.5 else math.inf
            else:  # log
                e = 2 * ex / abs(fx) + rnd if fx else math.inf
            keep(e)
            continue
        # atan2(y, x): the branch cut along x < 0, y = 0, and the origin
        y, x = regs[arg[0]], regs[arg[1]]
        v = mp.mpf_atan2(y, x, prec, _RND)
        put(v)
        if track:
            fy, fx, e = flt(y), flt(x), errs[arg[0]] + errs[arg[1]]
            guards.append((math.hypot(fx, fy), e))
            guards.append((fy, errs[arg[0]]))
            if fx <= 0:
                guards.append((fx, errs[arg[1]]))
            r = math.hypot(fx, fy)
            keep(2 * e / r + u * (abs(flt(v)) + 1.0) if r else math.inf)
    value = regs[result]
    if value in (mp.finf, mp.fninf, mp.fnan):
        raise _Unsupported("not finite")
    return value, (errs[result] if track else 0.0)


def _fast(program: tuple, low: Mapping, high: Mapping) -> tuple[float, float] | None:
    """(the value as a double, a bound on the distance of a 40-digit evaluation from it); None
    when the fast evaluation cannot say (a guard too close to 0 for its bound, anything not
    real and finite). The bound is :data:`_SAFETY` times the running error bound of the 40-digit
    run plus the difference of the two runs."""
    guards: list = []
    try:
        v_low, bound = _run(program, low, _LOW, guards)
        v_high, _ = _run(program, high, _HIGH, None)
    except (_Unsupported, ArithmeticError, ValueError, KeyError, OverflowError):
        return None
    for size, err in guards:
        if not (abs(size) > _SAFETY * err) or size == 0.0:  # (also when either is nan)
            return None
    value = mp.to_float(v_high)
    spread = bound + abs(mp.to_float(mp.mpf_sub(v_low, v_high, 53, _RND)))
    if not math.isfinite(spread) or not math.isfinite(value):
        return None
    return value, _SAFETY * spread


#: The programs of reference entries (and of answers), by expression; bounded, emptied when full.
_PROGRAMS: dict = {}
_PROGRAMS_KEPT = 4096
#: Sample values read as sympy reads them (``Float(repr(x), 40)``), at both precisions.
_VALUES: dict = {}
_VALUES_KEPT = 8192


def _program(expr: sp.Basic, remember: bool) -> tuple:
    """(the program of ``expr`` or None, the same with its constants as doubles or None, the
    names of its free symbols)."""
    found = _PROGRAMS.get(expr) if remember else None
    if found is None:
        try:
            program = _compile(expr)
        except _Unsupported:
            program = None
        prepared = floatbound.prepare(program) if program is not None else None
        found = (program, prepared, frozenset(s.name for s in expr.free_symbols))
        if remember:
            if len(_PROGRAMS) >= _PROGRAMS_KEPT:
                _PROGRAMS.clear()
            _PROGRAMS[expr] = found
    return found


def _double(program: tuple | None, point: Mapping) -> tuple[float, float] | None:
    """As :func:`_fast`, from one evaluation in double precision (:mod:`robograde.floatbound`):
    (the value, :data:`_SAFETY` times its error bound), or None when a guard is too close to 0
    for its bound or anything is not real and finite."""
    if program is None:
        return None
    guards: list = []
    found = floatbound.evaluate(program, point, guards)
    if found is None:
        return None
    for size, err in guards:
        if not (abs(size) > _SAFETY * err) or size == 0.0:  # (also when either is nan)
            return None
    value, bound = found
    return value, _SAFETY * bound


def _read(x: float) -> tuple:
    found = _VALUES.get(x)
    if found is None:
        text = repr(x)
        found = (mp.from_str(text, _LOW, _RND), mp.from_str(text, _HIGH, _RND))
        if len(_VALUES) >= _VALUES_KEPT:
            _VALUES.clear()
        _VALUES[x] = found
    return found


#: What :func:`agrees_precisely` returns when the values move with the precision they are computed
#: in (terms cancel beyond 40 digits): no evidence either way, from numbers that cannot be trusted.
CANCELS = "cancels"


def agrees_precisely(
    answer: sp.Expr,
    reference: sp.Expr,
    symbols: Mapping[str, sp.Symbol],
    values: Mapping[str, np.ndarray],
    points: Sequence[int],
    scale: float,
    *,
    answer_ops: int,
    reference_ops: int,
    rtol: float = 1e-12,
) -> bool | None:
    """Whether ``answer`` (a sympy expression, or a parsed Formula read as ``to_sympy(symbols)``)
    and ``reference`` agree to ``rtol`` (relative to ``scale``) at the first
    MAX_POINTS of ``points`` (indices into the sample ``values``) when evaluated with 40 digits.
    False when they differ there; None when the expressions are too large to re-evaluate or
    cannot be evaluated at some point (no evidence either way); :data:`CANCELS` when sympy's
    values at 40 and at 80 digits differ by more than a quarter of the threshold (terms cancel
    beyond 40 digits: no evidence either way, and the double-precision numbers are none either)."""
    if not len(points) or answer_ops > MAX_ANSWER_OPS or reference_ops > MAX_REFERENCE_OPS:
        return None
    fast_b, double_b, names = _program(reference, True)
    if isinstance(answer, sp.Basic):
        fast_a, double_a, answer_names = _program(answer, False)
        formula = None
    else:  # a parsed answer: its sympy expression is built only if sympy has to decide
        formula, answer, answer_names = answer, None, answer.names
        try:
            fast_a = double_a = _compile_formula(formula, symbols)
        except _Unsupported:
            fast_a = double_a = None
    given = [n for n in sorted(names | answer_names) if n in symbols and n in values]
    for i in list(points)[:MAX_POINTS]:
        floats = {n: float(values[n][i]) for n in given}
        outcome = None
        if double_a is not None and double_b is not None:  # first in double precision
            at = {symbols[n]: x for n, x in floats.items()}
            outcome = _decide(_double(double_a, at), _double(double_b, at), scale, rtol)
            if outcome is not None:
                DECIDED["double"] += 1
        if outcome is None and fast_a is not None and fast_b is not None:
            low, high = {}, {}
            for n, x in floats.items():
                low[symbols[n]], high[symbols[n]] = _read(x)
            outcome = _decide(_fast(fast_a, low, high), _fast(fast_b, low, high), scale, rtol)
            if outcome is not None:
                DECIDED["40 digits"] += 1
        if outcome is None:  # the fast evaluations cannot tell: as sympy evaluates it, at two precisions
            DECIDED["sympy"] += 1
            if answer is None:
                answer = formula.to_sympy(symbols)
            found = []
            for digits in (DIGITS, 2 * DIGITS):
                point = {symbols[n]: sp.Float(repr(x), digits) for n, x in floats.items()}
                a, b = _value(answer, point, digits), _value(reference, point, digits)
                if a is None or b is None or abs(a.imag) > 1e-30 or abs(b.imag) > 1e-30:
                    return None  # cannot be evaluated there: no evidence either way
                found.append((a.real, b.real))
            (a40, b40), (a80, b80) = found
            threshold = rtol * max(scale, abs(b80), 1.0)
            if abs(a40 - a80) > threshold / 4 or abs(b40 - b80) > threshold / 4:
                return CANCELS  # the value moves with the precision (terms cancel beyond it): no evidence
            outcome = abs(a80 - b80) > threshold
        if outcome:
            return False
    return True


def _decide(a: tuple | None, b: tuple | None, scale: float, rtol: float) -> bool | None:
    """Whether the values differ (by more than the threshold), when the bounds leave no doubt."""
    if a is None or b is None:
        return None
    (va, ea), (vb, eb) = a, b
    gap = abs(va - vb)
    threshold = rtol * max(scale, abs(vb), 1.0)
    if abs(gap - threshold) <= ea + eb + _RELATIVE * (abs(va) + abs(vb) + threshold):
        return None
    return gap > threshold


#: How large an answer may be for :func:`lost_to_rounding` (one double-precision run per point,
#: linear in its size: cheap next to parsing it), and the reference.
MAX_ROUNDING_OPS = 200_000


def lost_to_rounding(formula, reference: sp.Expr, symbols: Mapping[str, sp.Symbol], values: Mapping[str, np.ndarray],
                     points: Sequence[int], scale: float, *, reference_ops: int, rtol: float = 1e-12) -> bool:
    """Whether a parsed answer too large for the 40-digit recheck mismatches the reference only
    within the rounding error of double precision at every one of ``points`` (the first
    :data:`MAX_POINTS`): its running error bound (:mod:`robograde.floatbound`, times the same
    safety factor) covers the gap, so the numbers are no evidence that it is wrong. False when
    at some point the gap is beyond the bounds (really wrong), when no bound can be had (an
    unsupported function, a value that is not real and finite), or when either side is larger
    than :data:`MAX_ROUNDING_OPS` operations (bounded work, decided before anything is built)."""
    if not len(points) or formula.op_count > MAX_ROUNDING_OPS or reference_ops > MAX_ROUNDING_OPS:
        return False
    _, double_b, names = _program(reference, True)
    try:
        double_a = _compile_formula(formula, symbols)
    except _Unsupported:
        return False
    if double_b is None:
        return False
    given = [n for n in sorted(names | formula.names) if n in symbols and n in values]
    for i in list(points)[:MAX_POINTS]:
        at = {symbols[n]: float(values[n][i]) for n in given}
        a, b = _double(double_a, at), _double(double_b, at)
        if a is None or b is None or _decide(a, b, scale, rtol):
            return False
    return True

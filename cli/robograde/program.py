"""The checked compilation of a formula's postfix program for numpy (see :mod:`robograde.safeexpr`).

:func:`_build` checks a program's numbers and nesting and compiles it into
registers and numpy steps. The exact check (:func:`_build_checked`) follows
the size of every number sympy may build; most formulas are far from every
limit, and :func:`_build_fast` shows that with an upper bound and compiles the
same program at a fraction of the cost, leaving everything else (and every
refusal, with its message) to the exact check.

Nothing here evaluates text: a program is a tuple of instructions made by the
parser, and the functions called are the whitelisted numpy ones.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable

import numpy as np
import sympy

from .errors import FormulaError
from .tokens import _Number

if TYPE_CHECKING:
    from .safeexpr import Limits

#: Function name -> (arity, sympy function, numpy function).
_FUNCTIONS: dict[str, tuple[int, Callable, Callable]] = {
    "sin": (1, sympy.sin, np.sin), "cos": (1, sympy.cos, np.cos), "tan": (1, sympy.tan, np.tan),
    "sec": (1, sympy.sec, lambda x: 1.0 / np.cos(x)),
    "csc": (1, sympy.csc, lambda x: 1.0 / np.sin(x)),
    "cot": (1, sympy.cot, lambda x: 1.0 / np.tan(x)),
    "asin": (1, sympy.asin, np.arcsin), "acos": (1, sympy.acos, np.arccos),
    "atan": (1, sympy.atan, np.arctan), "sinh": (1, sympy.sinh, np.sinh),
    "cosh": (1, sympy.cosh, np.cosh), "tanh": (1, sympy.tanh, np.tanh),
    "exp": (1, sympy.exp, np.exp), "log": (1, sympy.log, np.log),
    "sqrt": (1, sympy.sqrt, np.sqrt), "Abs": (1, sympy.Abs, np.abs),
    "sign": (1, sympy.sign, np.sign), "atan2": (2, sympy.atan2, np.arctan2),
}
_CONSTANTS = {"pi": (sympy.pi, math.pi), "E": (sympy.E, math.e)}

#: Sympy may not build numbers with more digits than this (nor tiny ones with
#: that many digits in the denominator); see ``_build``.
_MAX_DIGITS = 10_000


# -- checking and compiling -------------------------------------------------


def _arity(op: str, arg: object) -> int:
    """Return how many operands an instruction takes from the stack."""
    if op in ("num", "const", "name"):
        return 0
    if op in ("neg", "pow"):
        return 1 if op == "neg" else 2
    return _FUNCTIONS[arg][0] if op == "call" else len(arg) + 1


def _pop(stack: list, count: int) -> list:
    """Remove and return the top count items of a stack."""
    items = stack[len(stack) - count:]
    del stack[len(stack) - count:]
    return items


_LG2, _LG5 = math.log10(2), math.log10(5)
_ZERO_SIZE = (0.0, 0.0, 0, 0, 0.0, None)


def _log10(n: int) -> float:
    return math.log10(n) if n > 1 else 0.0


def _factor_2_5(n: int) -> tuple[int, int, int]:
    """``n`` as 2**a * 5**b * r: (a, b, r)."""
    a = b = 0
    while n and n % 2 == 0:
        n //= 2
        a += 1
    while n and n % 5 == 0:
        n //= 5
        b += 1
    return a, b, n


def _literal_size(num: _Number) -> tuple:
    """The size of a number literal, counted by all the digits of the exact rational it is.

    A size is (n, dx, a2, a5, inner, p): numbers of up to 10**n over the
    denominator 2**a2 * 5**a5 * (a number of dx digits), besides numbers of
    up to ``inner`` digits inside function calls and exponents; ``p`` is the
    exact numerator of a bare literal (None otherwise). 1.000000000000000000000000000001
    is (10**30 + 1)/10**30: 60 digits, not the 0 its float value suggests.
    """
    if not num.mant:
        return _ZERO_SIZE
    if num.exp >= 0:
        a2 = a5 = 0
        n = _log10(num.mant) + num.exp
        p = num.mant * 10**num.exp if num.exp <= 400 else None
        rest = 1
    else:
        places = -num.exp
        v2, v5, _ = _factor_2_5(num.mant)
        c2, c5 = min(v2, places), min(v5, places)
        p = num.mant // (2**c2 * 5**c5)
        n, a2, a5, rest = _log10(p), places - c2, places - c5, 1
    if num.degrees:  # times pi/180 = pi/(2**2 * 3**2 * 5)
        a2, a5, rest = a2 + 2, a5 + 1, 9
    return (n, _log10(rest), a2, a5, 0.0, p if not num.degrees else None)


def _den(size: tuple) -> float:
    return size[1] + size[2] * _LG2 + size[3] * _LG5


def _total(size: tuple) -> float:
    """Roughly how many decimal digits the largest number sympy may build for an operand has."""
    return max(size[0] + _den(size), size[4])


def _reciprocal(size: tuple) -> tuple:
    """The size of 1/x: its denominator becomes the numerator and its numerator a denominator
    (exactly, 2s and 5s apart, for a bare literal: 1/5000 is 2**-3 * 5**-4)."""
    if size is _ZERO_SIZE:
        return size
    n, _, _, _, inner, p = size
    if p is not None:
        a2, a5, rest = _factor_2_5(p)
        return (_den(size), _log10(rest), a2, a5, inner, None)
    return (_den(size), n, 0, 0, inner, None)


def _sum_size(sizes: list[tuple]) -> tuple:
    """The size of a sum: over the common denominator (2s and 5s to the largest power, the other
    denominators multiplied), which is what sympy builds when it adds rationals (1/p + 1/q)."""
    a2 = max(s[2] for s in sizes)
    a5 = max(s[3] for s in sizes)
    dx = sum(s[1] for s in sizes)
    den = dx + a2 * _LG2 + a5 * _LG5
    n = max(s[0] + den - _den(s) for s in sizes) + math.log10(len(sizes))
    return (n, dx, a2, a5, sum(s[4] for s in sizes), None)


def _product_size(sizes: list[tuple]) -> tuple:
    """The size of a product: numerators and denominators multiplied."""
    n = dx = inner = 0.0
    a2 = a5 = 0
    for s in sizes:
        if s is not _ZERO_SIZE:
            n, dx, a2, a5, inner = n + s[0], dx + s[1], a2 + s[2], a5 + s[3], inner + s[4]
    return (n, dx, a2, a5, inner, None)


def _power_size(base: tuple, exponent: tuple, power: float | None) -> tuple:
    """The size of base**exponent. A constant exponent multiplies the base's size by its
    magnitude, but never by less than 1: sympy builds the base before it raises it, so
    ``(huge)**0`` still costs the huge number. A power with a variable exponent is an atom."""
    if power is None:
        return (0.0, 0.0, 0, 0, _total(base) + _total(exponent), None)
    scaled = base if power >= 0 else _reciprocal(base)
    m = max(1.0, abs(power))
    return (scaled[0] * m, scaled[1] * m, math.ceil(scaled[2] * m), math.ceil(scaled[3] * m),
            scaled[4] * m + _total(exponent), None)


def _build(code: tuple, limits: Limits) -> tuple:
    """Check a program's numbers and nesting, and compile it for numpy (see :func:`_build_checked`).

    Most formulas are far from every limit, and that can be seen without following the size of
    every operand: :func:`_build_fast` compiles the program while it adds up a bound on all
    sizes, and when the bound is within the limits its program is the one ``_build_checked``
    compiles. Otherwise (or when anything is refused) ``_build_checked`` decides, and its
    error is the one reported.
    """
    try:
        fast = _build_fast(code, limits)
    except _Overflow:
        fast = None
    return fast or _build_checked(code, limits)


#: The numpy functions of the arithmetic instructions: (no flag, flag) -> ufunc.
_UFUNCS = {"add": (np.add, np.subtract), "mul": (np.multiply, np.divide)}


class _Overflow(Exception):
    """A constant that folds beyond float range (the checked compilation reports it)."""


#: The ufuncs whose float64 result is the IEEE operation Python's floats do (without numpy's
#: error state, which costs more than the operation): ufunc -> the float operation.
_PLAIN = {np.add: float.__add__, np.subtract: float.__sub__, np.multiply: float.__mul__,
          np.divide: float.__truediv__}


def _fold(func: Callable, *args: np.float64) -> np.float64:
    """A constant subexpression computed now, as :func:`_build_checked` computes it."""
    plain = _PLAIN.get(func)
    if plain is not None and len(args) == 2:
        a, b = float(args[0]), float(args[1])
        if b != 0.0 or plain is not float.__truediv__:
            value = plain(a, b)
            if math.isinf(value) and math.isfinite(a) and math.isfinite(b):
                raise _Overflow  # numpy's overflow, which errstate(over="raise") raises
            return np.float64(value)
    try:
        with np.errstate(over="raise", divide="ignore", invalid="ignore"):
            return func(*args)
    except FloatingPointError:
        raise _Overflow from None


def _build_fast(code: tuple, limits: Limits) -> tuple | None:
    """Compile a program as :func:`_build_checked` does when the program's sizes are surely within
    the limits; None when that is not sure (then nothing here is refused: the caller decides).

    The bound, per operand, of :func:`_total` of its size (see :func:`_literal_size`): a
    literal's is its digits plus its exponent plus 3 (for degrees), a name's or a constant's 0;
    a sum's is at most twice the sum of its operands' plus their count (the numerator over the
    common denominator, and that denominator), a product's, a negation's or a call's the sum of
    its operands', a power with a constant exponent p at most max(1, |p|) times its base's plus
    1 plus its exponent's, with a variable exponent the sum of both. Nesting of powers and calls
    is at most their number.
    """
    regs: list = []
    slots: dict[str, int] = {}
    steps: list[tuple] = []
    functions: set[str] = set()
    stack: list[int] = []
    bounds: list[float] = []  # per operand on the stack, the bound of its size
    op_count = nested = 0
    max_exponent = limits.max_exponent
    push, bound, step = stack.append, bounds.append, steps.append
    for op, arg, _ in code:
        if op == "name":
            reg = slots.get(arg)
            if reg is None:
                reg = slots[arg] = len(regs)
                regs.append(None)
            push(reg)
            bound(0.0)
            continue
        if op == "num":
            value = arg.base * math.pi / 180 if arg.degrees else arg.base
            push(len(regs))
            bound(len(str(arg.mant)) + abs(arg.exp) + 3.0)
            regs.append(np.float64(value))
            continue
        if op == "const":
            push(len(regs))
            bound(0.0)
            regs.append(np.float64(_CONSTANTS[arg][1]))
            continue
        if op == "add" or op == "mul":
            count = len(arg) + 1
            op_count += count - 1
            plus, minus = _UFUNCS[op]
            terms = stack[len(stack) - count:]
            del stack[len(stack) - count:]
            size = sum(bounds[len(bounds) - count:])
            del bounds[len(bounds) - count:]
            size = 2 * size + count if op == "add" else size
            reg = terms[0]
            out = len(regs)
            for term, inverse in zip(terms[1:], arg):
                left, right = regs[reg], regs[term]
                if left is None or right is None:
                    step((minus if inverse else plus, reg, term, out))
                    regs.append(None)
                else:
                    regs.append(_fold(minus if inverse else plus, left, right))
                reg = out
                out += 1
            push(reg)
        elif op == "neg":
            op_count += 1
            a = stack.pop()
            size = bounds.pop()
            if regs[a] is not None:
                regs.append(np.negative(regs[a]))
            else:
                step((np.negative, a, -1, len(regs)))
                regs.append(None)
            push(len(regs) - 1)
        elif op == "pow":
            op_count += 1
            nested += 1
            b, a = stack.pop(), stack.pop()
            exponent, base = bounds.pop(), bounds.pop()
            power = regs[b]
            if power is not None:
                power = float(power)
                if not math.isfinite(power) or abs(power) > max_exponent:
                    return None
                size = max(1.0, abs(power)) * base + 1 + exponent
            else:
                size = base + exponent
            if regs[a] is not None and power is not None:
                regs.append(_fold(np.power, regs[a], regs[b]))
            else:
                step((np.power, a, b, len(regs)))
                regs.append(None)
            push(len(regs) - 1)
        else:  # call
            functions.add(arg)
            nested += 1
            arity, _, func = _FUNCTIONS[arg]
            op_count += max(arity - 1, 1)
            if arity == 1:
                a, b = stack.pop(), -1
                size = bounds.pop()
                known = regs[a] is not None
            else:
                b, a = stack.pop(), stack.pop()
                size = bounds.pop() + bounds.pop()
                known = regs[a] is not None and regs[b] is not None
            if known:
                regs.append(_fold(func, regs[a]) if b < 0 else _fold(func, regs[a], regs[b]))
            else:
                step((func, a, b, len(regs)))
                regs.append(None)
            push(len(regs) - 1)
        if size > _MAX_DIGITS:
            return None
        bound(size)
    if nested > limits.max_depth:
        return None
    program = (tuple(regs), tuple(slots.items()), tuple(steps), stack[0])
    return frozenset(slots), frozenset(functions), op_count, program


def _build_checked(code: tuple, limits: Limits) -> tuple:
    """Check a program's numbers and nesting, and compile it for numpy.

    Three parallel stacks hold, per operand, its register, the size of the
    numbers sympy may build for it (see :func:`_literal_size`: literals count
    all the digits of their exact value, products add sizes, sums add the
    denominators, constant powers multiply sizes) and its nesting of powers
    and calls (which sympy handles recursively). Sizes never shrink when a
    constant folds (``0*(huge)``, ``(huge)**0``): sympy builds what is
    written. Constant subexpressions are folded here, under
    errstate(over='raise'), so a constant that overflows is refused. The
    compiled program is a register template (constants filled in), the
    register of each name, steps (ufunc, in1, in2 or -1, out) and the
    result register.

    Returns (names, functions, op_count, program).
    """
    regs: list = []
    slots: dict[str, int] = {}
    steps: list[tuple] = []
    functions: set[str] = set()
    op_count = 0
    stack: list[int] = []
    sizes: list[tuple] = []
    nests: list[int] = []

    def new(value: object = None) -> int:
        regs.append(value)
        return len(regs) - 1

    def apply(func: Callable, a: int, b: int = -1) -> int:
        if regs[a] is not None and (b < 0 or regs[b] is not None):
            return new(func(regs[a]) if b < 0 else func(regs[a], regs[b]))
        steps.append((func, a, b, len(regs)))
        return new()

    col = None
    try:
        with np.errstate(over="raise", divide="ignore", invalid="ignore"):
            for op, arg, col in code:
                count = _arity(op, arg)
                if count:
                    args, parts = _pop(stack, count), _pop(sizes, count)
                    nesting = max(_pop(nests, count))
                    op_count += max(count - 1, 1)
                if op == "name":
                    if arg not in slots:
                        slots[arg] = new()
                    stack.append(slots[arg])
                    sizes.append(_ZERO_SIZE)
                    nests.append(0)
                    continue
                if op in ("num", "const"):
                    value = _CONSTANTS[arg][1] if op == "const" else arg.base
                    if op == "num" and arg.degrees:
                        value = value * math.pi / 180
                    size = _literal_size(arg) if op == "num" else _ZERO_SIZE
                    reg, nesting = new(np.float64(value)), 0
                elif op == "neg":
                    reg, size = apply(np.negative, args[0]), parts[0]
                elif op == "pow":
                    power = None
                    if regs[args[1]] is not None:
                        power = float(regs[args[1]])
                        _check_exponent(power, limits, col)
                    reg, size, nesting = apply(np.power, *args), _power_size(*parts, power), nesting + 1
                elif op == "call":
                    functions.add(arg)
                    reg = apply(_FUNCTIONS[arg][2], *args)
                    size = (0.0, 0.0, 0, 0, sum(map(_total, parts)), None)
                    nesting += 1
                else:
                    plus, minus = (np.add, np.subtract) if op == "add" else (np.multiply, np.divide)
                    if op == "add":
                        size = _sum_size(parts)
                    else:
                        size = _product_size([parts[0], *(_reciprocal(t) if inverse else t
                                                          for t, inverse in zip(parts[1:], arg))])
                    reg = args[0]
                    for term, inverse in zip(args[1:], arg):
                        reg = apply(minus if inverse else plus, reg, term)
                if _total(size) > _MAX_DIGITS:
                    raise FormulaError(f"numbers in this formula would grow to more than "
                                       f"{_MAX_DIGITS} digits", column=col)
                if nesting > limits.max_depth:
                    raise FormulaError(f"powers and function calls are nested more than "
                                       f"{limits.max_depth} deep", column=col)
                stack.append(reg)
                sizes.append(size)
                nests.append(nesting)
    except FloatingPointError:
        raise FormulaError("a constant in this formula is too large (beyond 1.8e308)",
                           column=col) from None
    program = (tuple(regs), tuple(slots.items()), tuple(steps), stack[0])
    return frozenset(slots), frozenset(functions), op_count, program


def _check_exponent(power: float, limits: Limits, col: int | None) -> None:
    """Refuse a constant exponent that is not finite or too large in size."""
    shown = f"{power:.0f}" if power.is_integer() else repr(power)
    if not math.isfinite(power):
        raise FormulaError(f"exponent {shown} is not a finite number", column=col)
    if abs(power) > limits.max_exponent:
        limit = limits.max_exponent if power > 0 else -limits.max_exponent
        size = "larger" if power > 0 else "smaller"
        raise FormulaError(f"exponent {shown} is {size} than the limit {limit}", column=col)

"""Read math expressions that students type, without ever running them as code.

A formula is split into tokens by one compiled regular expression in a single
pass (:mod:`robograde.tokens`) and parsed by an operator precedence
(shunting-yard) parser with explicit stacks, so no Python recursion grows with
the input. The result is an immutable :class:`Formula` holding a postfix
program: a tuple of ``(op, arg, column)`` instructions in which chains of
``+ -`` and ``* /`` are flattened into single n-ary ``add``/``mul``
instructions. Converting to sympy, printing and numeric evaluation are stack
machines over that program.

Most formulas are plain (ASCII, operators of the grammar, whitelisted calls,
far from every limit), and :func:`parse_formula` reads those on a fast path
(:mod:`robograde.fastread`): the pieces of the text are parsed without building
tokens, straight into the postfix program and its compiled numpy program, with
the size of its numbers bounded from above for the whole formula instead of
followed exactly. Whatever the fast path does not handle, in particular anything
that is refused, is read by the general tokenizer and parser (:func:`_tokenize`,
:func:`_parse`) and checked exactly (:func:`robograde.program._build`), so every
message is theirs.

Only a whitelist of functions and the constants ``pi`` and ``E`` are known;
everything else is a symbol name. With ``implicit=True`` (the way answers are
read) a product may be written without ``*``, as Craig prints it: ``2 m2 l1``,
``2m2``, ``2(l1 + l2)``, ``(a)(b)``; :attr:`Formula.implicit` then tells that
the canonical ``str(formula)`` differs from what was written. MATLAB's
element-wise ``.* ./ .^`` are the plain operators, and ``parse_matrix`` reads
``[a, b; c, d]``. Sizes are bounded by :class:`Limits`, and
numbers are kept from growing huge: constant exponents are bounded, constant
subexpressions must stay within float range, and no formula may make sympy
build numbers of more than ``program._MAX_DIGITS`` digits (:mod:`robograde.program`).
"""

from __future__ import annotations

import builtins
import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
import sympy

from .errors import FormulaError
from .fastread import read as _read_fast
from .program import _CONSTANTS, _FUNCTIONS, _arity, _build, _pop
from .tokens import _bad_char, _Number, _Token
from .tokens import tokenize as _tokenize

__all__ = ["Limits", "Formula", "parse_formula", "parse_matrix"]


@dataclass(frozen=True)
class Limits:
    """Bound how large a formula may be and how large its numbers may get.

    ``max_int_digits`` bounds the digits before the decimal point of a
    number, and also the significant digits after it.
    """

    max_chars: int = 200_000
    max_tokens: int = 100_000
    max_depth: int = 100
    max_int_digits: int = 30
    max_exponent: int = 64


_BUILTIN_NAMES = {name for name in dir(builtins) if not name.startswith("_")} | {
    "exit", "quit", "help", "copyright", "credits", "license"}
#: MATLAB's trigonometric functions in degrees -> (what they are, our function).
_DEGREE_FUNCTIONS = {
    f"{name}d": (what, name) for name, what in (
        ("sin", "sine"), ("cos", "cosine"), ("tan", "tangent"), ("sec", "secant"),
        ("csc", "cosecant"), ("cot", "cotangent"), ("asin", "inverse sine"),
        ("acos", "inverse cosine"), ("atan", "inverse tangent"), ("atan2", "atan2"))}
#: Other spellings of whitelisted functions -> the function.
_FUNCTION_SPELLINGS = {"ln": "log", "arcsin": "asin", "arccos": "acos", "arctan": "atan",
                       "arctan2": "atan2", "sgn": "sign"}
#: Names read as a call even with a space before the '(' (others are then a product).
_CALLS = frozenset(_FUNCTIONS) | frozenset(_DEGREE_FUNCTIONS) | frozenset(_FUNCTION_SPELLINGS)
_OPERAND = "expected a number, a name or '('"
#: Operator symbol -> (instruction, inverse flag, precedence). Unary minus
#: has precedence 3: tighter than '*', looser than '**'. MATLAB's element-wise
#: operators are the plain ones on scalars; " " stands for an implicit product.
_BINARY = {"+": ("add", False, 1), "-": ("add", True, 1), "*": ("mul", False, 2),
           "/": ("mul", True, 2), "**": ("pow", False, 4), "^": ("pow", False, 4),
           ".*": ("mul", False, 2), "./": ("mul", True, 2), ".^": ("pow", False, 4),
           " ": ("mul", False, 2)}
_PRECEDENCE = {symbol: prec for symbol, (_, _, prec) in _BINARY.items()}
_NARY = frozenset(("add", "mul"))
#: What the fast path (:mod:`robograde.fastread`) needs to know of names.
_NAME_TABLES = (frozenset(_BUILTIN_NAMES), _CALLS)
_NEG_PREC = 3
# Printing precedences.
_ADD, _MUL, _NEG, _POW, _ATOM = 1, 2, 3, 4, 5


# -- parsing ----------------------------------------------------------------


def _parse(tokens: list[_Token], start: int, stop: int,
           resolve: Callable[[str], str | Formula] | None, limits: Limits,
           implicit: bool = False, degrees: bool = False) -> tuple[tuple, bool]:
    """Parse tokens[start:stop] into a postfix program.

    tokens[stop] is whatever ends the expression (the end, or a ',' or ']'
    in a matrix). ``out`` is the program being built; ``roots`` holds, for
    each finished operand, the index in ``out`` of its last instruction, so
    that ``a + b + c`` can be merged into one n-ary ``add`` (the old
    instruction is replaced by None and dropped at the end).

    With implicit=True an operand that follows an operand is multiplied by
    it, with the precedence of '*'. A name glued to '(' is a call; a name
    then a space then '(' is a product, unless the name is a function.
    Returns the program and whether any product was implicit.
    """
    out: list = []
    roots: list[int] = []
    ops: list[list] = []  # [kind, symbol, column, argument count, precedence]; kind: bin, neg, (, call
    meanings: dict[str, tuple] = {}  # name -> what it resolved to in this formula (asked once)
    depth = 0
    max_depth = limits.max_depth
    want_operand = True
    used_implicit = False
    k = start
    while True:
        tok = tokens[k]
        kind, text, col, value, space = tok
        if text == ";" and k != stop:
            raise _bad_char(";", col, tokens[max(start, k - 2):k],
                            last=tokens[k + 1].kind == "end")
        if want_operand:
            if kind == "num":
                roots.append(len(out))
                out.append(("num", value, col))
                want_operand = False
            elif kind == "name":
                after = tokens[k + 1]
                if after[1] == "(" and not (implicit and after[4] and value not in _CALLS):
                    _check_function(value, col)
                    ops.append(["call", value, col, 1, 0])
                    depth += 1
                    k += 1
                else:
                    if value in _FUNCTIONS or value in _BUILTIN_NAMES:
                        raise _not_a_symbol(tokens, k)
                    meaning = meanings.get(value)
                    if meaning is None:
                        meaning = meanings[value] = _resolve(value, col, resolve)
                    if len(meaning) == 1:
                        out.append((meaning[0][0], meaning[0][1], col))
                    else:
                        out.extend([(op, arg, col) for op, arg in meaning])
                    roots.append(len(out) - 1)
                    want_operand = False
            elif text == "(":
                ops.append(["(", "(", col, 0, 0])
                depth += 1
            elif text == "-":
                ops.append(["neg", "-", col, 0, _NEG_PREC])
            elif text != "+":
                raise _unexpected(tokens, k, start, ops)
            if depth > max_depth:
                raise FormulaError(f"parentheses are nested more than {max_depth} deep",
                                   column=col)
        elif k == stop:
            break
        elif text in _PRECEDENCE:  # reduce what binds at least as tightly (** is right-associative)
            prec = _PRECEDENCE[text]
            while ops:
                above = ops[-1][4]  # 0 for '(' and calls
                if above < prec or above == prec == 4:
                    break
                _reduce(ops.pop(), out, roots)
            ops.append(["bin", text, col, 0, prec])
            want_operand = True
        elif text == ")" or text == ",":
            while ops and ops[-1][4]:  # a binary operator or a negation
                _reduce(ops.pop(), out, roots)
            if text == "," and not (ops and ops[-1][0] == "call"):
                raise FormulaError("unexpected ',': commas only separate the arguments of a "
                                   "function", column=col)
            if not ops:
                raise FormulaError("unexpected ')': it has no matching '('", column=col)
            if text == ",":
                ops[-1][3] += 1
                want_operand = True
            else:
                opener, name, at, count, _ = ops.pop()
                depth -= 1
                if opener == "call":
                    if count != _FUNCTIONS[name][0]:
                        raise _arity_error(name, count, at)
                    out.append(("call", name, at))
                    del roots[len(roots) - count:]
                    roots.append(len(out) - 1)
        elif kind == "num" or kind == "name" or text == "(":
            if not implicit or kind == "num":
                raise _missing_operator(tokens, k, implicit)
            if degrees and value == "deg" and tokens[k - 1].kind == "num":
                raise FormulaError(f"write {tokens[k - 1].text}deg without a space for an angle "
                                   "in degrees", column=tokens[k - 1].col)
            while ops:  # as for '*'
                above = ops[-1][4]
                if above < 2:
                    break
                _reduce(ops.pop(), out, roots)
            ops.append(["bin", " ", col, 0, 2])
            used_implicit = want_operand = True
            continue  # read tok again, as the right operand
        elif text == "[":
            raise FormulaError(f"unexpected '[' after {tokens[k - 1].text!r}: subscripts like "
                               "x[0] are not allowed", column=col)
        else:
            raise FormulaError(f"unexpected {text!r} after {tokens[k - 1].text!r}; "
                               "expected an operator", column=col)
        k += 1
    while ops:
        if ops[-1][0] in ("(", "call"):
            raise FormulaError(f"'(' at column {ops[-1][2]} is never closed; expected ')' at "
                               "the end", column=tok.col)
        _reduce(ops.pop(), out, roots)
    code = tuple([ins if ins[0] not in _NARY else (ins[0], tuple(ins[1]), ins[2])
                  for ins in out if ins is not None])
    return code, used_implicit


def _missing_operator(tokens: list[_Token], k: int, implicit: bool) -> FormulaError:
    """Make the error for two operands written side by side where that is not a product."""
    tok, prev = tokens[k], tokens[k - 1].text
    left = "(...)" if prev == ")" else prev
    right = "(...)" if tok.text == "(" else tok.text
    why = ("; a number is multiplied without '*' only from the left, as in 2 l1"
           if implicit else "")
    return FormulaError(f"missing operator between {prev!r} and {tok.text!r}; "
                        f"write {left}*{right}{why}", column=tok.col)


def _not_a_symbol(tokens: list[_Token], k: int) -> FormulaError:
    """Make the error for a function or built-in name used where a symbol is expected."""
    tok, after = tokens[k], tokens[k + 1]
    if tok.value in _FUNCTIONS:
        if after.kind in ("num", "name"):
            return FormulaError(f"'{tok.value}' is a function and its argument needs parentheses: "
                                f"write {tok.value}({after.text}), not '{tok.value} {after.text}'",
                                column=tok.col)
        if after.text in ("**", "^", ".^"):
            return FormulaError(f"'{tok.value}' is a function: write the power after the call, "
                                f"like {tok.value}(x)**2 (not {tok.value}^2(x))", column=tok.col)
    what = "a function" if tok.value in _FUNCTIONS else "a Python built-in name"
    return FormulaError(f"{tok.value!r} is {what} and cannot be used as a symbol; "
                        "expected a symbol name or a function call", column=tok.col)


def _reduce(entry: list, out: list, roots: list[int]) -> None:
    """Emit the instruction for an operator whose operands are complete."""
    kind, symbol, col = entry[0], entry[1], entry[2]
    if kind == "neg":
        out.append(("neg", None, col))
    else:
        op, flag, _ = _BINARY[symbol]
        del roots[-1]
        left = out[roots[-1]]
        if op == "pow":
            flags = None
        elif left[0] == op:  # extend the chain a + b + ... in place
            out[roots[-1]] = None
            flags = left[1] if isinstance(left[1], list) else list(left[1])  # a spliced Formula's
            flags.append(flag)
        else:
            flags = [flag]
        out.append((op, flags, col))
    roots[-1] = len(out) - 1


def _unexpected(tokens: list[_Token], k: int, start: int, ops: list[list]) -> FormulaError:
    """Make the error for a token found where an operand was expected."""
    tok = tokens[k]
    if k == start and tok.kind == "end":
        return FormulaError(f"the formula is empty; {_OPERAND}", column=tok.col)
    if tok.text == ")" and ops and ops[-1][0] == "call" and tokens[k - 1].text == "(":
        return _arity_error(ops[-1][1], 0, ops[-1][2])
    found = "end of the formula" if tok.kind == "end" else repr(tok.text)
    where = f"after {tokens[k - 1].text!r}" if k > 0 else "at the start"
    if tok.text == "[":
        return FormulaError(f"unexpected '[' {where}: lists are only allowed where a matrix is "
                            f"expected; {_OPERAND}", column=tok.col)
    return FormulaError(f"unexpected {found} {where}; {_OPERAND}", column=tok.col)


def _arity_error(name: str, count: int, col: int) -> FormulaError:
    """Make the error for a call with the wrong number of arguments."""
    arity = _FUNCTIONS[name][0]
    return FormulaError(f"{name}() takes {arity} argument{'s' * (arity > 1)}, found {count}",
                        column=col)


def _check_function(name: str, col: int) -> None:
    """Refuse a call of anything but a whitelisted function."""
    if name in _FUNCTIONS:
        return
    if name in _CONSTANTS:
        raise FormulaError(f"{name!r} is a constant, not a function; write {name}*(...)",
                           column=col)
    if name in _DEGREE_FUNCTIONS:
        what, ours = _DEGREE_FUNCTIONS[name]
        if ours.startswith("a"):
            how = f"write {ours}(...), whose result is in radians"
        else:
            how = f"write {ours}(...) with the angle in radians, or 30deg"
        raise FormulaError(f"unknown function {name!r}: {name} is MATLAB's {what} in degrees; "
                           f"{how}", column=col)
    if name in _FUNCTION_SPELLINGS and name.lower() != _FUNCTION_SPELLINGS[name].lower():
        raise FormulaError(f"unknown function {name!r}; write {_FUNCTION_SPELLINGS[name]}(...)",
                           column=col)
    similar = [f" (did you mean {f!r}?)" for f in _FUNCTIONS if f.lower() == name.lower()]
    multiply = "" if name in _BUILTIN_NAMES else f"; to multiply write {name}*(...)"
    raise FormulaError(f"unknown function {name!r}{''.join(similar)}; allowed functions are "
                       f"{', '.join(_FUNCTIONS)}{multiply}", column=col)


def _resolve(name: str, col: int, resolve: Callable[[str], str | Formula] | None) -> tuple:
    """Return the (op, arg) instructions a name (at column ``col``) stands for, asking the resolver first."""
    result = name
    if resolve is not None:
        try:
            result = resolve(name)
        except FormulaError as err:
            if err.column is None:
                err.column = col
            raise
    return meaning(result, name)


def meaning(result: str | Formula, name: str) -> tuple:
    """The (op, arg) instructions a resolver's answer ``result`` for ``name`` stands for."""
    if isinstance(result, Formula):
        return tuple((op, arg) for op, arg, _ in result._code)
    if not isinstance(result, str) or not result.isidentifier() or result.startswith("_"):
        raise TypeError(f"the resolver answered {result!r} for {name!r}; "
                        "expected a Formula or a symbol name")
    return (("const" if result in _CONSTANTS else "name", result),)


# -- formulas ---------------------------------------------------------------


class Formula:
    """An immutable parsed expression: a checked postfix program.

    Build formulas with :func:`parse_formula`, :func:`parse_matrix` or
    :meth:`substitute`. ``names`` are the symbol names used (after
    resolution), ``functions`` the function names called and ``op_count``
    the number of operations. ``implicit`` is True when a product was
    written without '*' (``2 m2 l1``); ``str(formula)`` is then the explicit
    reading to show (``2*m2*l1``).
    """

    __slots__ = ("_code", "_limits", "_program", "names", "functions", "op_count", "implicit", "_text")
    names: frozenset[str]
    functions: frozenset[str]
    op_count: int
    implicit: bool

    def __init__(self, code: tuple, limits: Limits, implicit: bool = False) -> None:
        names, functions, op_count, program = _build(code, limits)
        init = object.__setattr__
        init(self, "_code", code)
        init(self, "_limits", limits)
        init(self, "_program", program)
        init(self, "names", names)
        init(self, "functions", functions)
        init(self, "op_count", op_count)
        init(self, "implicit", bool(implicit))
        init(self, "_text", None)  # str(self), made when first asked for

    def __setattr__(self, name: str, value: object = None) -> None:
        raise AttributeError("a Formula is immutable")

    __delattr__ = __setattr__

    def __reduce__(self) -> tuple:
        return (Formula, (self._code, self._limits, self.implicit))

    def __repr__(self) -> str:
        return f"Formula({str(self)!r})"

    def is_constant(self) -> bool:
        """Tell whether the formula uses no names."""
        return not self.names

    def numbers(self) -> tuple[float, ...]:
        """The number literals written in the formula, as floats (degrees converted), in order."""
        return tuple(arg.base * (math.pi / 180 if arg.degrees else 1.0)
                     for op, arg, _ in self._code if op == "num")

    def to_sympy(self, symbols: Mapping[str, sympy.Basic] | None = None, *,
                 exact: bool = True) -> sympy.Expr:
        """Build the sympy expression.

        ``symbols`` maps names to sympy objects; other names become
        ``sympy.Symbol(name)``. With exact=True decimals become exact
        rationals, otherwise sympy Floats; integers are always Integers.
        """
        symbols = symbols or {}
        stack: list = []
        for op, arg, _ in self._code:
            args = _pop(stack, _arity(op, arg))
            if op == "num":
                if arg.decimal and not exact:
                    value = sympy.Float(arg.base)
                elif arg.exp >= 0:
                    value = sympy.Integer(arg.mant * 10**arg.exp)
                else:
                    value = sympy.Rational(arg.mant, 10**-arg.exp)
                value = value * sympy.pi / 180 if arg.degrees else value
            elif op == "const":
                value = _CONSTANTS[arg][0]
            elif op == "name":
                value = symbols.get(arg)
                value = sympy.Symbol(arg) if value is None else value
            elif op == "neg":
                value = -args[0]
            elif op == "pow":
                if args[0] is sympy.E:  # E^u is exp(u)
                    _refuse_hidden_power(args[1], self._limits)
                elif isinstance(args[0], sympy.exp):  # exp(k)^u (also E^2, sqrt(E)) is exp(k*u)
                    _refuse_hidden_power(sympy.Mul(args[0].args[0], args[1]), self._limits)
                value = sympy.Pow(*args)
            elif op == "call":
                if arg == "exp":
                    _refuse_hidden_power(args[0], self._limits)
                value = _FUNCTIONS[arg][1](*args)
            elif op == "add":
                value = sympy.Add(args[0], *(-t if minus else t for t, minus in zip(args[1:], arg)))
            else:
                value = sympy.Mul(args[0], *(sympy.Pow(t, -1) if inverse else t
                                             for t, inverse in zip(args[1:], arg)))
            stack.append(value)
        return stack[0]

    def evaluate(self, values: Mapping[str, float | np.ndarray]) -> np.ndarray:
        """Evaluate in float64 with numpy, broadcasting over array values.

        Undefined results are nan or inf, never exceptions or warnings. The
        result has the broadcast shape of all the given values, even when the
        formula uses none of them. A missing name raises FormulaError.
        """
        template, slots, steps, result = self._program
        regs = list(template)
        for name, reg in slots:
            if name not in values:
                raise FormulaError(f"no value given for {name!r}; the formula uses "
                                   f"{', '.join(sorted(self.names))}")
            regs[reg] = np.asarray(values[name], dtype=np.float64)
        with np.errstate(all="ignore"):
            for func, a, b, out in steps:
                regs[out] = func(regs[a]) if b < 0 else func(regs[a], regs[b])
        value = np.asarray(regs[result])
        if not steps:  # the result may be a caller's array or a shared constant
            value = value.copy()
        shapes = {v.shape if type(v) is np.ndarray else np.shape(v) for v in values.values()}
        shape = shapes.pop() if len(shapes) == 1 else np.broadcast_shapes(*shapes)
        return value if value.shape == shape else np.broadcast_to(value, shape).copy()

    def evaluate_unbroadcast(self, values: Mapping[str, np.ndarray]) -> np.ndarray | float:
        """As :meth:`evaluate`, for a caller that evaluates many formulas at the same points under
        its own ``np.errstate(all="ignore")``: ``values`` are float64 arrays already, and the result
        is not broadcast to their shape (a formula that uses none of them gives its constant; the
        caller assigns it into an array of that shape). A missing name raises FormulaError."""
        template, slots, steps, result = self._program
        regs = list(template)
        try:
            for name, reg in slots:
                regs[reg] = values[name]
        except KeyError:
            missing = next(n for n, _ in slots if n not in values)
            raise FormulaError(f"no value given for {missing!r}; the formula uses "
                               f"{', '.join(sorted(self.names))}") from None
        for func, a, b, out in steps:
            regs[out] = func(regs[a]) if b < 0 else func(regs[a], regs[b])
        return regs[result]

    def substitute(self, mapping: Mapping[str, Formula]) -> Formula:
        """Return the formula with each name in mapping replaced by its formula."""
        code: list = []
        for instruction in self._code:
            if instruction[0] == "name" and instruction[1] in mapping:
                replacement = mapping[instruction[1]]
                if not isinstance(replacement, Formula):
                    raise TypeError(f"substitute for {instruction[1]!r} must be a Formula")
                code.extend((op, arg, None) for op, arg, _ in replacement._code)
            else:
                code.append(instruction)
        return Formula(tuple(code), self._limits, self.implicit)

    def __str__(self) -> str:
        """Print the canonical form, parenthesised where needed, readable by sympy."""
        if self._text is None:
            object.__setattr__(self, "_text", self._print())
        return self._text

    def _print(self) -> str:
        """The canonical text: a stack machine over the program with the text of each operand
        and its printing precedence (a parenthesis where an operand binds looser than its
        place needs)."""
        texts: list[str] = []
        precs: list[int] = []
        for op, arg, _ in self._code:
            if op == "name" or op == "const":
                texts.append(arg)
                precs.append(_ATOM)
            elif op == "num":
                text, prec = _number_text(arg)
                texts.append(text)
                precs.append(prec)
            elif op == "add" or op == "mul":
                # minimum precedences: of the first operand, of the others
                plus, minus, prec, first, rest = ((" + ", " - ", _ADD, _ADD, _MUL) if op == "add"
                                                  else ("*", "/", _MUL, _NEG, _POW))
                count = len(arg) + 1
                items, levels = texts[-count:], precs[-count:]
                del texts[-count:], precs[-count:]
                text = items[0]
                parts = [text if levels[0] >= first else f"({text})"]
                for text, level, inverse in zip(items[1:], levels[1:], arg):
                    parts.append(minus if inverse else plus)
                    parts.append(text if level >= rest else f"({text})")
                texts.append("".join(parts))
                precs.append(prec)
            elif op == "neg":
                text = texts[-1]
                texts[-1] = "-" + text if precs[-1] >= _POW else f"-({text})"
                precs[-1] = _NEG
            elif op == "pow":
                exponent, base = texts.pop(), texts[-1]
                if precs.pop() < _POW:
                    exponent = f"({exponent})"
                texts[-1] = f"{base}**{exponent}" if precs[-1] >= _ATOM else f"({base})**{exponent}"
                precs[-1] = _POW
            else:  # call
                count = _FUNCTIONS[arg][0]
                if count == 1:
                    texts[-1] = f"{arg}({texts[-1]})"
                else:
                    items = texts[-count:]
                    del texts[-count:], precs[-count + 1:]
                    texts.append(f"{arg}({', '.join(items)})")
                precs[-1] = _ATOM
        return texts[0]


class _Compiled:
    """A :class:`Formula` being filled in by the fast path of :func:`parse_formula`, whose program
    is compiled already (as ``_build(code, limits)`` compiles it): the same slots without the
    guard against setting them, so that they are set as plain attributes; once they are all
    set, its class becomes Formula (the layouts are the same)."""

    __slots__ = Formula.__slots__

    def __init__(self, code: tuple, limits: Limits, implicit: bool, names: frozenset,
                 functions: frozenset, op_count: int, program: tuple) -> None:
        self._code = code
        self._limits = limits
        self._program = program
        self.names = names
        self.functions = functions
        self.op_count = op_count
        self.implicit = implicit
        self._text = None
        self.__class__ = Formula


def _refuse_hidden_power(u: sympy.Expr, limits: Limits) -> None:
    """Refuse an exponent ``u`` that sympy would turn into a power beyond the exponent limit.

    sympy rewrites ``exp(c*log(x))`` (a term of ``u`` that is a number times one logarithm) as
    ``x**c`` when it builds it; with ``c = 10**10`` and ``x = 1 + 1e-10`` that is a rational with
    ten billion digits, computed at once (the numbers alone, 2.718..., look harmless). The parser
    limits written exponents to ``limits.max_exponent``; this keeps the same limit for these."""
    for term in sympy.Add.make_args(u):
        factors = sympy.Mul.make_args(term)
        logs = [f for f in factors if isinstance(f, sympy.log)]
        rest = [f for f in factors if not isinstance(f, sympy.log)]
        if len(logs) != 1 or not all(f.is_comparable for f in rest):
            continue
        try:
            c = abs(float(sympy.Mul(*rest))) if rest else 1.0
        except (OverflowError, TypeError, ValueError):
            c = math.inf
        if not c <= limits.max_exponent:
            raise FormulaError(f"exp(c*log(x)) is the power x^c, and here c = {c:.6g}: an exponent may be at most "
                               f"{limits.max_exponent}, however it is written")


def _hidden_powers_checked(formula: Formula) -> Formula:
    """``formula``, once building its sympy form is known to be safe (see :func:`_refuse_hidden_power`):
    checked only when it calls both exp and log, or raises E to a power with a logarithm."""
    if "log" in formula.functions and ("exp" in formula.functions or "E" in str(formula)):
        formula.to_sympy()
    return formula


def _number_text(num: _Number) -> tuple[str, int]:
    """Print a number literal exactly, with its printing precedence."""
    if not num.decimal:
        text = str(num.mant)
    elif 0 <= num.exp <= 30:
        text = f"{num.mant * 10**num.exp}.0"
    elif -40 <= num.exp < 0:
        digits = str(num.mant).rjust(1 - num.exp, "0")
        text = f"{digits[:num.exp]}.{digits[num.exp:]}"
    else:
        text = f"{num.mant}e{num.exp}"
    return (f"{text}*pi/180", _MUL) if num.degrees else (text, _ATOM)


# -- entry points -----------------------------------------------------------


def parse_formula(text: str, *, resolve: Callable[[str], str | Formula] | None = None,
                  limits: Limits = Limits(), degrees: bool = False,
                  implicit: bool = False, meanings: Mapping[str, tuple] | None = None) -> Formula:
    """Parse one formula, refusing anything outside the grammar with a FormulaError.

    ``resolve`` is called for every name that is not a function call and
    returns a symbol name or a Formula to splice in ('pi' and 'E' mean the
    constants); it may raise FormulaError to refuse a name. With
    degrees=True, '90deg' means 90*pi/180. With implicit=True a product may
    be written without '*' (``2 m2 l1``, ``2(a + b)``, ``(a)(b)``); the
    result's ``implicit`` attribute tells whether one was. ``meanings`` may hold, for names whose
    answer the caller knows already (and whose resolving has no side effect), the instructions
    :func:`meaning` makes of that answer; ``resolve`` is then not asked about them.
    """
    fast = _read_fast(text, resolve, limits, implicit, degrees, meanings, meaning, _NAME_TABLES)
    if fast is not None:
        code, program, names, functions, op_count, used = fast
        if program is None:  # compiled by the checked path
            return _hidden_powers_checked(Formula(code, limits, used))
        return _hidden_powers_checked(_Compiled(code, limits, used, names, functions, op_count, program))
    tokens = _tokenize(text, limits, degrees)
    code, used = _parse(tokens, 0, len(tokens) - 1, resolve, limits, implicit, degrees)
    return _hidden_powers_checked(Formula(code, limits, used))


def _spaced_product(prev: _Token, tok: _Token) -> bool:
    """Tell whether tok starts an operand that follows the operand ending in prev after a space."""
    return (tok.space and (prev.kind in ("num", "name") or prev.text == ")")
            and (tok.kind in ("num", "name") or tok.text == "(")
            and not (prev.kind == "name" and prev.value in _FUNCTIONS))


def parse_matrix(text: str, *, resolve: Callable[[str], str | Formula] | None = None,
                 limits: Limits = Limits(), degrees: bool = False,
                 implicit: bool = False) -> list[list[Formula]]:
    """Parse a matrix as a list of rows of formulas.

    Accepted: 'Matrix([[a, b], [c, d]])', '[[a, b], [c, d]]', a flat list
    '[a, b, c]' or 'Matrix([a, b, c])' (a column), MATLAB's '[a, b; c, d]'
    (';' ends a row) and a plain formula (a 1x1 matrix). Rows must have
    equal lengths. Commas separate entries, never spaces: MATLAB's
    '[a b; c d]' (or a one-entry '[a b c]') is refused, since a space
    between operands is a product. ``degrees`` and ``implicit`` are as for
    :func:`parse_formula`, for every entry.
    """
    tokens = _tokenize(text, limits, degrees, semicolons=True)
    stop = len(tokens) - 1

    def found(k: int) -> str:
        return "the end" if k == stop else repr(tokens[k].text)

    def formula(k: int, j: int) -> Formula:
        code, used = _parse(tokens, k, j, resolve, limits, implicit, degrees)
        return _hidden_powers_checked(Formula(code, limits, used))

    def entry(k: int, ends: tuple = (",", "]")) -> tuple[int | None, int, Callable[[], Formula]]:
        """Find the end of the entry starting at tokens[k]. Return the index of the token
        that starts its first product written with a space outside parentheses (None if
        none), where it ends, and a function that parses it."""
        j, depth, spaced = k, 0, None
        while j < stop and not (depth == 0 and tokens[j].text in ends):
            if (depth == 0 and spaced is None and j > k
                    and _spaced_product(tokens[j - 1], tokens[j])):
                spaced = j
            depth += {"(": 1, ")": -1}.get(tokens[j].text, 0)
            j += 1
        return spaced, j, lambda: formula(k, j)

    def spaces_error(j: int) -> FormulaError:
        left, right = (tokens[j - 1].text, tokens[j].text)
        left, right = ("(...)" if left == ")" else left), ("(...)" if right == "(" else right)
        reading = ("is not a product" if tokens[j].kind == "num"
                   else f"would be the product {left}*{right}")
        return FormulaError(f"spaces do not separate the entries of a matrix: '{left} {right}' "
                            f"{reading} here, while MATLAB reads two "
                            "entries; separate entries with ',' and rows with ';' as in "
                            "[a, b; c, d], write products with '*', or use the YAML list form "
                            "[[a, b], [c, d]]", column=tokens[j].col)

    def cell(k: int) -> tuple[Formula, int]:
        _, j, make = entry(k)
        return make(), j

    def listing(k: int, item: Callable[[int], tuple]) -> tuple[list, int]:
        items = []  # tokens[k] is the opening '['
        while True:
            value, k = item(k + 1)
            items.append(value)
            if tokens[k].text != ",":
                break
        if tokens[k].text != "]":
            rows = "; rows of the list form are separated by ',': [[a, b], [c, d]]"
            raise FormulaError(f"expected ',' or ']' in the matrix, found {found(k)}"
                               f"{rows if tokens[k].text == ';' else ''}", column=tokens[k].col)
        return items, k + 1

    def row(k: int) -> tuple[tuple[list[Formula], int], int]:
        if tokens[k].text != "[":
            raise FormulaError(f"expected '[' to start a row, found {found(k)}",
                               column=tokens[k].col)
        cells, end = listing(k, cell)
        return (cells, tokens[k].col), end

    def flat(k: int) -> tuple[list[tuple[list[Formula], int]], int]:
        """Read '[a, b, c]' (one row of a column) or '[a, b; c, d]'; tokens[k] is the '['.

        A row (or a list without ';') that is one entry with a product written with a
        space, like [a b; c d] or [a b c], is MATLAB's space-separated form: refused."""
        rows: list[tuple[list[Formula], int]] = []
        while True:
            row: list[tuple] = []  # (spaced, make) of each entry of this row
            col = tokens[k + 1].col
            while True:
                spaced, k, make = entry(k + 1, (",", ";", "]"))
                row.append((spaced, make))
                if tokens[k].text != ",":
                    break
            if tokens[k].text not in (";", "]"):
                raise FormulaError(f"expected ',', ';' or ']' in the matrix, found {found(k)}",
                                   column=tokens[k].col)
            if len(row) == 1 and row[0][0] is not None:
                raise spaces_error(row[0][0])
            rows.append(([make() for _, make in row], col))
            if tokens[k].text == "]":
                return rows, k + 1

    k = 0
    if tokens[0].text == "Matrix" and tokens[1].text == "(":
        if tokens[stop - 1].text != ")" or tokens[2].text != "[":
            raise FormulaError("expected Matrix([...]) with a list inside, like "
                               "Matrix([[a, b], [c, d]])", column=tokens[0].col)
        k, stop = 2, stop - 1
    if tokens[k].text != "[":
        _, k, make = entry(k)
        parsed = [([make()], tokens[0].col)]
    elif tokens[k + 1].text != "[":
        parsed, k = flat(k)
        if len(parsed) == 1:  # a flat list is a column
            parsed = [([one], parsed[0][1]) for one in parsed[0][0]]
    else:
        parsed, k = listing(k, row)
    rows = [cells for cells, _ in parsed]
    for number, (cells, col) in enumerate(parsed, 1):
        if len(cells) != len(rows[0]):
            raise FormulaError(f"row {number} has {len(cells)} entries but row 1 has "
                               f"{len(rows[0])}; all rows must be equally long", column=col)
    if k != stop and tokens[k].text == ";" and tokens[k + 1].kind == "end":
        raise _bad_char(";", tokens[k].col, tokens[k - 2:k], last=True)
    if k != stop:
        raise FormulaError(f"unexpected {found(k)} after the matrix; expected the end",
                           column=tokens[k].col)
    return rows

"""The reader as it was before the faster tokenizer (robograde 382265a), kept for the benchmark and the
equivalence test only; never used for grading.

Read math expressions that students type, without ever running them as code.

A formula is tokenised by a regular expression and parsed by an operator
precedence (shunting-yard) parser with explicit stacks, so no Python
recursion grows with the input. The result is an immutable :class:`Formula`
holding a postfix program: a tuple of ``(op, arg, column)`` instructions in
which chains of ``+ -`` and ``* /`` are flattened into single n-ary
``add``/``mul`` instructions. Converting to sympy, printing and numeric
evaluation are stack machines over that program.

Only a whitelist of functions and the constants ``pi`` and ``E`` are known;
everything else is a symbol name. With ``implicit=True`` (the way answers are
read) a product may be written without ``*``, as Craig prints it: ``2 m2 l1``,
``2m2``, ``2(l1 + l2)``, ``(a)(b)``; :attr:`Formula.implicit` then tells that
the canonical ``str(formula)`` differs from what was written. MATLAB's
element-wise ``.* ./ .^`` are the plain operators, and ``parse_matrix`` reads
``[a, b; c, d]``. Sizes are bounded by :class:`Limits`, and
numbers are kept from growing huge: constant exponents are bounded, constant
subexpressions must stay within float range, and no formula may make sympy
build numbers of more than ``_MAX_DIGITS`` digits.
"""

from __future__ import annotations

import builtins
import keyword
import math
import re
import unicodedata
from dataclasses import dataclass
from typing import Callable, Mapping, NamedTuple

import numpy as np
import sympy

from robograde.errors import FormulaError
from robograde.yamlio import DateText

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

_BUILTIN_NAMES = {name for name in dir(builtins) if not name.startswith("_")} | {
    "exit", "quit", "help", "copyright", "credits", "license"}
_KEYWORD_HINTS = dict.fromkeys(keyword.kwlist, "it is a Python keyword") | {
    word: hint for words, hint in (
        (["lambda"], "lambdas are not allowed"),
        (["for", "in"], "comprehensions and loops are not allowed"),
        (["if", "else"], "conditional expressions are not allowed"),
        (["and", "or", "not", "is"], "logical operators and comparisons are not allowed"),
        (["import", "from"], "imports are not allowed"),
    ) for word in words}
_CHAR_HINTS = {char: hint for chars, hint in (  # a string stands for its characters
    (".", "attribute access with '.' is not allowed"),
    (";", "write a single expression, without ';'"),
    ("=", "write only the expression, without '=' or an assignment"),
    ("%", "'%' (remainder) is not allowed"),
    (["//"], "'//' (floor division) is not allowed; use '/'"),
    ("@", "'@' is not allowed; use '*'"),
    ("!", "'!' is not allowed"),
    (":", "':' is not allowed (no lambdas, slices or dictionaries)"),
    ("'\"", "strings are not allowed"),
    (["==", "!=", "<", ">", "<=", ">="], "comparisons are not allowed"),
    ("&|~", "bitwise operators are not allowed"),
    ("{}", "braces are not allowed; use '(' and ')'"),
    ("\u2212", "use the ASCII minus sign '-'"),
    ("\u00d7\u00b7\u22c5", "use '*' to multiply"),
    ("\u00f7", "use '/' to divide"),
    ("\u00b2\u00b3", "write powers with '**', like x**2"),
    ("\u2032\u2033", "primes are not allowed; write a rate as theta1_dot or theta1_ddot"),
) for char in chars}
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
_SUBSCRIPTS = {0x2080 + i: str(i) for i in range(10)}

# A name is a run of characters that are not ASCII punctuation, controls or
# whitespace (and not a digit at the start); non-ASCII characters in it are
# checked one by one in ``_name``.
_NAME_RE = re.compile(
    r"[^\x00-\x40\x5b-\x5e\x60\x7b-\x7f\s][^\x00-\x2f\x3a-\x40\x5b-\x5e\x60\x7b-\x7f\s]*"
)
_TOKEN_RE = re.compile(
    r"\s*(?:(?P<num>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"
    rf"|(?P<name>{_NAME_RE.pattern})"
    r"|(?P<op>\*\*|//|==|!=|<=|>=|\.[*/^]|[-+*/^(),\[\]])"
    r"|(?P<bad>\S))"
)
_OPERAND = "expected a number, a name or '('"
#: Operator symbol -> (instruction, inverse flag, precedence). Unary minus
#: has precedence 3: tighter than '*', looser than '**'. MATLAB's element-wise
#: operators are the plain ones on scalars; " " stands for an implicit product.
_BINARY = {"+": ("add", False, 1), "-": ("add", True, 1), "*": ("mul", False, 2),
           "/": ("mul", True, 2), "**": ("pow", False, 4), "^": ("pow", False, 4),
           ".*": ("mul", False, 2), "./": ("mul", True, 2), ".^": ("pow", False, 4),
           " ": ("mul", False, 2)}
_NEG_PREC = 3
# Printing precedences.
_ADD, _MUL, _NEG, _POW, _ATOM = 1, 2, 3, 4, 5


class _Number(NamedTuple):
    """A number literal: exactly ``mant * 10**exp``, as a float ``base``."""

    mant: int
    exp: int
    decimal: bool  # written with a '.' or an exponent
    degrees: bool  # written with a 'deg' suffix
    base: float


class _Token(NamedTuple):
    """One token with its 1-based column."""

    kind: str  # "num", "name", "op" or "end"
    text: str
    col: int
    value: object = None  # _Number for "num", the identifier for "name"
    space: bool = False  # whitespace comes right before it


# -- tokens -----------------------------------------------------------------


def _tokenize(text: str, limits: Limits, degrees: bool, semicolons: bool = False) -> list[_Token]:
    """Split text into tokens, refusing anything that is not part of the grammar.

    The length is checked before anything else, the token count while
    scanning. The list ends with an "end" token. With semicolons=True (a
    matrix) ';' is a token; the parser refuses it outside a matrix's rows.
    """
    if not isinstance(text, str):
        raise TypeError(f"a formula must be a str, not {type(text).__name__}")
    if isinstance(text, DateText):  # text YAML would have read as a date
        raise FormulaError(f"{text[:40]} is a date or a time to YAML, not a formula "
                           f"(quote it, '{text[:40]}', to mean the arithmetic)")
    for normalised in (False, True):
        if len(text) > limits.max_chars:
            raise FormulaError(f"the formula is {len(text)} characters long; "
                               f"at most {limits.max_chars} are allowed")
        if not normalised:
            text = unicodedata.normalize("NFC", text)
    tokens: list[_Token] = []
    pos, scan, max_tokens = 0, _TOKEN_RE.match, limits.max_tokens
    while (match := scan(text, pos)) is not None:
        kind = match.lastgroup
        word, col, pos = match.group(kind), match.start(kind) + 1, match.end()
        space = col - 1 > match.start()
        if len(tokens) >= max_tokens:
            raise FormulaError(f"the formula has more than {max_tokens} tokens; simplify it",
                               column=col)
        if kind == "num":
            suffix = _NAME_RE.match(text, pos)
            is_deg = suffix is not None and suffix.group() == "deg"
            if is_deg:
                if not degrees:
                    raise FormulaError(f"degrees are not allowed here: found '{word}deg'; "
                                       "write the angle in radians", column=col)
                pos = suffix.end()
            value = _number(word, is_deg, col, limits)
            tokens.append(_Token("num", word + "deg" * is_deg, col, value, space))
        elif kind == "name":
            tokens.append(_Token("name", word, col, _name(word, col, tokens), space))
        elif (kind == "op" and word not in _CHAR_HINTS) or (word == ";" and semicolons):
            tokens.append(_Token("op", word, col, None, space))
        else:
            raise _bad_char(word, col, tokens, space, not text[pos:].strip())
    tokens.append(_Token("end", "", len(text) + 1))
    return tokens


def _bad_char(word: str, col: int, tokens: list[_Token], space: bool = False,
              last: bool = False) -> FormulaError:
    """Make the error for a character or operator that is not allowed.

    ``tokens`` are those before it, ``space`` tells whether whitespace comes
    right before it and ``last`` whether only whitespace follows it.
    """
    hint = _CHAR_HINTS.get(word, "this character is not allowed in a formula")
    after_name = len(tokens) > 1 and tokens[-1].kind == "name"
    if word == "=" and after_name and tokens[-2].text in ("(", ","):
        hint = "keyword arguments like f(x=1) are not allowed; pass only the value"
    elif word == "'" and tokens and not space and (
            tokens[-1].kind in ("num", "name") or tokens[-1].text in (")", "]")):
        rate = f"{tokens[-1].value}_dot" if tokens[-1].kind == "name" else "theta1_dot"
        hint = ("' is MATLAB's transpose / a prime; write the entries of the matrix itself, "
                f"and rates as {rate}")
    elif word == ";" and last and tokens:
        hint = ("a ';' at the end (MATLAB's output suppression) is not needed; remove it, "
                "and write a single expression")
    shown = repr(word) if word.isascii() else f"{word!r} (U+{ord(word[0]):04X})"
    return FormulaError(f"unexpected {shown}: {hint}", column=col)


def _number(word: str, degrees: bool, col: int, limits: Limits) -> _Number:
    """Read a number literal exactly, refusing too many digits or a huge exponent."""
    if word.isdigit() and len(word) <= limits.max_int_digits:
        return _Number(int(word), 0, False, degrees, float(word))
    mantissa, _, exponent = word.lower().partition("e")
    whole, point, frac = mantissa.partition(".")
    whole, frac = whole.lstrip("0"), frac.rstrip("0")
    for part, where in ((whole, "before"), (frac, "after")):
        if len(part) > limits.max_int_digits:
            raise FormulaError(f"number {word} has {len(part)} digits {where} the decimal point; "
                               f"at most {limits.max_int_digits} are allowed", column=col)
    sign, digits = ("-", exponent[1:]) if exponent.startswith("-") else ("", exponent.lstrip("+"))
    digits = digits.lstrip("0") or "0"
    if len(digits) > 3 or int(digits) > 308:
        raise FormulaError(f"number {word} has an exponent beyond the limit of e\u00b1308",
                           column=col)
    mant = int(whole + frac or "0")
    exp = int(sign + digits) - len(frac) if mant else 0
    base = float(f"{mant}e{exp}")
    if math.isinf(base):
        raise FormulaError(f"number {word} is too large; the limit is about 1.8e308", column=col)
    return _Number(mant, exp, bool(point or exponent), degrees, base)


def _name(word: str, col: int, tokens: list[_Token]) -> str:
    """Check an identifier and return it with subscript digits made ASCII."""
    if not word.isascii():
        for offset, char in enumerate(word):
            category = unicodedata.category(char)
            later = offset and (category[0] == "M" or ord(char) in _SUBSCRIPTS)
            if not (char.isascii() or category[0] == "L" or later):
                raise _bad_char(char, col + offset, tokens)
        word = word.translate(_SUBSCRIPTS)
    if word.startswith("_") or "__" in word:
        raise FormulaError(f"names starting with '_' or containing '__' are not allowed: "
                           f"found {word!r}", column=col)
    if word in _KEYWORD_HINTS:
        raise FormulaError(f"unexpected {word!r}: {_KEYWORD_HINTS[word]}", column=col)
    return word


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
    ops: list[list] = []  # [kind, symbol, column, argument count]; kind: bin, neg, (, call
    depth = 0
    want_operand = True
    used_implicit = False
    k = start
    while True:
        tok = tokens[k]
        if tok.text == ";" and k != stop:
            raise _bad_char(";", tok.col, tokens[max(start, k - 2):k],
                            last=tokens[k + 1].kind == "end")
        if want_operand:
            if tok.kind == "num":
                out.append(("num", tok.value, tok.col))
                roots.append(len(out) - 1)
                want_operand = False
            elif tok.kind == "name" and tokens[k + 1].text == "(" and not (
                    implicit and tokens[k + 1].space and tok.value not in _CALLS):
                _check_function(tok.value, tok.col)
                ops.append(["call", tok.value, tok.col, 1])
                depth += 1
                k += 1
            elif tok.kind == "name":
                if tok.value in _FUNCTIONS or tok.value in _BUILTIN_NAMES:
                    raise _not_a_symbol(tokens, k)
                out.extend(_resolve(tok, resolve))
                roots.append(len(out) - 1)
                want_operand = False
            elif tok.text == "(":
                ops.append(["(", "(", tok.col, 0])
                depth += 1
            elif tok.text == "-":
                ops.append(["neg", "-", tok.col, 0])
            elif tok.text != "+":
                raise _unexpected(tokens, k, start, ops)
            if depth > limits.max_depth:
                raise FormulaError(f"parentheses are nested more than {limits.max_depth} deep",
                                   column=tok.col)
        elif k == stop:
            break
        elif tok.text in _BINARY:
            _push_binary(tok.text, tok.col, ops, out, roots)
            want_operand = True
        elif tok.text in (")", ","):
            while ops and ops[-1][0] in ("bin", "neg"):
                _reduce(ops.pop(), out, roots)
            if tok.text == "," and not (ops and ops[-1][0] == "call"):
                raise FormulaError("unexpected ',': commas only separate the arguments of a "
                                   "function", column=tok.col)
            if not ops:
                raise FormulaError("unexpected ')': it has no matching '('", column=tok.col)
            if tok.text == ",":
                ops[-1][3] += 1
                want_operand = True
            else:
                kind, name, col, count = ops.pop()
                depth -= 1
                if kind == "call":
                    if count != _FUNCTIONS[name][0]:
                        raise _arity_error(name, count, col)
                    out.append(("call", name, col))
                    del roots[len(roots) - count:]
                    roots.append(len(out) - 1)
        elif tok.kind in ("num", "name") or tok.text == "(":
            if not implicit or tok.kind == "num":
                raise _missing_operator(tokens, k, implicit)
            if degrees and tok.value == "deg" and tokens[k - 1].kind == "num":
                raise FormulaError(f"write {tokens[k - 1].text}deg without a space for an angle "
                                   "in degrees", column=tokens[k - 1].col)
            _push_binary(" ", tok.col, ops, out, roots)
            used_implicit = want_operand = True
            continue  # read tok again, as the right operand
        elif tok.text == "[":
            raise FormulaError(f"unexpected '[' after {tokens[k - 1].text!r}: subscripts like "
                               "x[0] are not allowed", column=tok.col)
        else:
            raise FormulaError(f"unexpected {tok.text!r} after {tokens[k - 1].text!r}; "
                               "expected an operator", column=tok.col)
        k += 1
    while ops:
        if ops[-1][0] in ("(", "call"):
            raise FormulaError(f"'(' at column {ops[-1][2]} is never closed; expected ')' at "
                               "the end", column=tok.col)
        _reduce(ops.pop(), out, roots)
    code = tuple((op, tuple(arg) if op in ("add", "mul") else arg, col)
                 for op, arg, col in filter(None, out))
    return code, used_implicit


def _push_binary(symbol: str, col: int, ops: list[list], out: list, roots: list[int]) -> None:
    """Reduce the operators that bind at least as tightly, then push a binary operator."""
    prec = _BINARY[symbol][2]
    while ops and ops[-1][0] in ("bin", "neg"):
        top = _BINARY[ops[-1][1]][2] if ops[-1][0] == "bin" else _NEG_PREC
        if top < prec or (top == prec == 4):
            break
        _reduce(ops.pop(), out, roots)
    ops.append(["bin", symbol, col, 0])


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
    kind, symbol, col, _ = entry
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
            flags = left[1] if isinstance(left[1], list) else list(left[1])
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


def _resolve(tok: _Token, resolve: Callable[[str], str | Formula] | None) -> list:
    """Return the instructions a name stands for, asking the resolver first."""
    result = tok.value
    if resolve is not None:
        try:
            result = resolve(tok.value)
        except FormulaError as err:
            if err.column is None:
                err.column = tok.col
            raise
    if hasattr(result, "_code"):  # (bench copy) a Formula of this module or of robograde.safeexpr
        return [(op, arg, tok.col) for op, arg, _ in result._code]
    if not isinstance(result, str) or not result.isidentifier() or result.startswith("_"):
        raise TypeError(f"the resolver answered {result!r} for {tok.value!r}; "
                        "expected a Formula or a symbol name")
    return [("const" if result in _CONSTANTS else "name", result, tok.col)]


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

    __slots__ = ("_code", "_limits", "_program", "names", "functions", "op_count", "implicit")
    names: frozenset[str]
    functions: frozenset[str]
    op_count: int
    implicit: bool

    def __init__(self, code: tuple, limits: Limits, implicit: bool = False) -> None:
        names, functions, op_count, program = _build(code, limits)
        for slot, value in (("_code", code), ("_limits", limits), ("_program", program),
                            ("names", names), ("functions", functions), ("op_count", op_count),
                            ("implicit", bool(implicit))):
            object.__setattr__(self, slot, value)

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
                value = sympy.Pow(*args)
            elif op == "call":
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
        shapes = {np.shape(v) for v in values.values()}
        shape = shapes.pop() if len(shapes) == 1 else np.broadcast_shapes(*shapes)
        return value if value.shape == shape else np.broadcast_to(value, shape).copy()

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

        def wrap(item: tuple[str, int], minimum: int) -> str:
            return item[0] if item[1] >= minimum else f"({item[0]})"

        stack: list[tuple[str, int]] = []
        for op, arg, _ in self._code:
            args = _pop(stack, _arity(op, arg))
            if op == "num":
                stack.append(_number_text(arg))
            elif op in ("const", "name"):
                stack.append((arg, _ATOM))
            elif op == "neg":
                stack.append(("-" + wrap(args[0], _POW), _NEG))
            elif op == "pow":
                stack.append((f"{wrap(args[0], _ATOM)}**{wrap(args[1], _POW)}", _POW))
            elif op == "call":
                stack.append((f"{arg}({', '.join(text for text, _ in args)})", _ATOM))
            else:
                # minimum precedences: of the first operand, of the others
                plus, minus, prec, first, rest = ((" + ", " - ", _ADD, _ADD, _MUL) if op == "add"
                                                  else ("*", "/", _MUL, _NEG, _POW))
                parts = [wrap(args[0], first)]
                parts += [(minus if inverse else plus) + wrap(item, rest)
                          for item, inverse in zip(args[1:], arg)]
                stack.append(("".join(parts), prec))
        return stack[0][0]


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
                  implicit: bool = False) -> Formula:
    """Parse one formula, refusing anything outside the grammar with a FormulaError.

    ``resolve`` is called for every name that is not a function call and
    returns a symbol name or a Formula to splice in ('pi' and 'E' mean the
    constants); it may raise FormulaError to refuse a name. With
    degrees=True, '90deg' means 90*pi/180. With implicit=True a product may
    be written without '*' (``2 m2 l1``, ``2(a + b)``, ``(a)(b)``); the
    result's ``implicit`` attribute tells whether one was.
    """
    tokens = _tokenize(text, limits, degrees)
    code, used = _parse(tokens, 0, len(tokens) - 1, resolve, limits, implicit, degrees)
    return Formula(code, limits, used)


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
        return Formula(code, limits, used)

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

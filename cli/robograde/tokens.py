"""The lexical layer of :mod:`robograde.safeexpr`: a formula's text split into tokens.

One compiled regular expression splits the whole text in a single pass
(``findall``, in C): each piece is the whitespace before a token and the
token, which is a number, a name, an operator, or any other character (which
is refused with a hint saying why). Number and name checks are remembered
for texts seen before (bounded memos; what is remembered is only what a
check accepted, never an error), so the common tokens of a class's entries
(``m2``, ``2``, ``theta1_dot``) cost a dictionary look-up.

Nothing here evaluates anything: a token is a tuple of strings and numbers.
"""

from __future__ import annotations

import keyword
import math
import re
import unicodedata
from typing import NamedTuple

from .errors import FormulaError
from .yamlio import DateText

__all__ = ["tokenize"]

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
_SUBSCRIPTS = {0x2080 + i: str(i) for i in range(10)}

# A name is a run of characters that are not ASCII punctuation, controls or
# whitespace (and not a digit at the start); non-ASCII characters in it are
# checked one by one in ``_name``.
_NAME_RE = re.compile(
    r"[^\x00-\x40\x5b-\x5e\x60\x7b-\x7f\s][^\x00-\x2f\x3a-\x40\x5b-\x5e\x60\x7b-\x7f\s]*"
)
#: One piece of a formula: (whitespace before, number, name, operator, any other character).
#: Every character but trailing whitespace belongs to exactly one piece, so ``findall`` reads
#: the text in one pass. The operators that are refused ('//', '==', ...) are matched whole,
#: for their hints.
_PIECES_RE = re.compile(
    r"(\s*)(?:((?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"
    rf"|({_NAME_RE.pattern})"
    r"|(\*\*|//|==|!=|<=|>=|\.[*/^]|[-+*/^(),\[\]])"
    r"|(\S))"
)
#: The operators of the grammar (the operator pieces without a hint).
_OPERATORS = frozenset(["**", ".*", "./", ".^", "-", "+", "*", "/", "^", "(", ")", ",", "[", "]"])
#: Memos of accepted names and numbers (bounded: emptied when full; never an error).
_MEMO_SIZE = 4096
_MEMO_TEXT = 40
_NAMES: dict[str, str] = {}
_NUMBERS: dict[tuple, _Number] = {}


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


def tokenize(text: str, limits, degrees: bool, semicolons: bool = False) -> list[_Token]:
    """Split text into tokens, refusing anything that is not part of the grammar.

    The length is checked before anything else, the token count while
    scanning; the first problem in reading order is the one reported. The
    list ends with an "end" token. With semicolons=True (a matrix) ';' is a
    token; the parser refuses it outside a matrix's rows. ``limits`` is a
    :class:`robograde.safeexpr.Limits`.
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
        if not normalised and not text.isascii():  # ASCII text is its own NFC form
            text = unicodedata.normalize("NFC", text)
    pieces = _PIECES_RE.findall(text)
    count = len(pieces)
    max_tokens, digits = limits.max_tokens, limits.max_int_digits
    tokens: list[_Token] = []
    append, make = tokens.append, tuple.__new__
    names, numbers = _NAMES, _NUMBERS
    pos = 0  # where the current piece starts
    skip = False
    for i in range(count):
        if skip:  # the 'deg' of the number before
            skip = False
            pos += 3
            continue
        space, num, name, op, bad = pieces[i]
        col = pos + len(space) + 1
        if len(tokens) >= max_tokens:
            raise FormulaError(f"the formula has more than {max_tokens} tokens; simplify it",
                               column=col)
        if op:
            pos = col - 1 + len(op)
            if op not in _OPERATORS:
                raise _bad_char(op, col, tokens, bool(space), i == count - 1)
            append(make(_Token, ("op", op, col, None, bool(space))))
        elif name:
            pos = col - 1 + len(name)
            value = names.get(name)
            if value is None:
                value = _remember(names, name, _name(name, col, tokens))
            append(make(_Token, ("name", name, col, value, bool(space))))
        elif num:
            pos = col - 1 + len(num)
            is_deg = i + 1 < count and pieces[i + 1][2] == "deg" and not pieces[i + 1][0]
            if is_deg:
                if not degrees:
                    raise FormulaError(f"degrees are not allowed here: found '{num}deg'; "
                                       "write the angle in radians", column=col)
                skip = True
            key = (num, is_deg, digits)
            value = numbers.get(key)
            if value is None:
                value = _remember(numbers, key, _number(num, is_deg, col, limits))
            append(make(_Token, ("num", num + "deg" if is_deg else num, col, value, bool(space))))
        else:
            pos = col
            if bad == ";" and semicolons:
                append(make(_Token, ("op", bad, col, None, bool(space))))
            else:
                raise _bad_char(bad, col, tokens, bool(space), i == count - 1)
    tokens.append(_Token("end", "", len(text) + 1))
    return tokens


def _remember(memo: dict, key, value):
    """Keep an accepted name or number in its memo (short texts only; emptied when full)."""
    if len(key if type(key) is str else key[0]) <= _MEMO_TEXT:
        if len(memo) >= _MEMO_SIZE:
            memo.clear()
        memo[key] = value
    return value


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


def _number(word: str, degrees: bool, col: int, limits) -> _Number:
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

"""LaTeX answers: a front end that translates LaTeX math into the plain syntax of safeexpr.

An answer entry may be written in LaTeX, as students copy it from their notes:
``m_2 l_1 l_2 \\sin\\theta_2 \\dot\\theta_1^2``, ``\\frac{1}{2} m_1 l_1^2``, or a whole
matrix ``\\begin{bmatrix} a & b \\\\ c & d \\end{bmatrix}``. Nothing here runs TeX or
any LaTeX parser: a regular expression splits the text into tokens, and one
left-to-right pass with an explicit stack (no recursion grows with the input)
translates them into the plain syntax of :mod:`robograde.safeexpr`
(``m2 l1 l2 sin(theta2) theta1_dot^2``), which the whitelist parser then reads
against the problem's names (:class:`robograde.names.NameResolver`), exactly as it
reads a plain entry. The translation only ever emits numbers, names, the
whitelisted functions, ``+ - * / ^ ( ) ,`` and ``deg``; every command it does not
know is refused by name, and so is everything whose reading is ambiguous (the
argument of ``\\sin`` without parentheses, ``x_12``, braces that would group what
the typeset formula shows ungrouped, ...). Errors give the 1-based column in the
text as written.

Every entry read from LaTeX is echoed back ("read '\\cos\\theta_1' as
'cos(theta1)'"): its Formula reports ``implicit`` when its reading differs from
what was written.

This module holds the entry points (:data:`FORMATS`, :func:`is_latex`, :func:`translate`,
:func:`read_latex_entry`, :func:`read_latex_answer`): an entry may be wrapped as a whole in
``$...$``, ``$$...$$``, ``\\(...\\)`` or ``\\[...\\]``, and when the translated text names what the
problem does not have, the error says what the translation noted for that stretch of text instead.
The reader is in sibling modules, each importing only those before it in this list, and each
docstring states the rules it implements (docs/submission-format.md, "LaTeX answers", has the
table):

- :mod:`robograde.texcommands`: the commands read (functions, Greek letters, text commands,
  fractions, sizes) and the hint each refused one gets;
- :mod:`robograde.textokens`: the tokenizer (its bounds, LaTeX mangled by YAML escapes, spaces) and
  how LaTeX is quoted in messages;
- :mod:`robograde.texpass`: the state of the one translation pass and its helpers;
- :mod:`robograde.texoperands`: symbols (subscripts, dots, ``\\mathrm{...}``) and numbers with their
  degree sign;
- :mod:`robograde.texrates`: time derivatives of one symbol, read as its rate;
- :mod:`robograde.texfunctions`: function calls, and where a bare argument ends;
- :mod:`robograde.textranslate`: the core grammar (operators, brackets, fractions, powers, roots,
  Euler's e), which runs the pass, and the translated text with its column map and hints;
- :mod:`robograde.texmatrix`: a matrix environment, split into its cells.
"""

from __future__ import annotations

from typing import Any

from .errors import FormulaError
from .names import ENTRY_LIMITS, NameResolver
from .safeexpr import Formula, Limits
from .texcommands import _KNOWN
from .texmatrix import _matrix
from .textokens import _YAML_ESCAPES, _YAML_MANGLED, _fail, _is, _Tok, _tokenize
from .textranslate import _translate
from .yamlio import DateText

__all__ = ["FORMATS", "is_latex", "read_latex_answer", "read_latex_entry", "translate"]

#: Values of a submission's top-level ``format:``.
FORMATS = ("plain", "latex")


def _short(text: str) -> str:
    return text if len(text) <= 200 else text[:197] + "..."


def is_latex(text: Any, fmt: str | None = None) -> bool:
    """Whether an entry's text is read as LaTeX: always with ``format: latex``, never with
    ``format: plain``, otherwise when it holds a backslash, a '$' or a brace (which the plain
    syntax refuses anyway), or a command whose backslash a double-quoted YAML string ate."""
    if fmt == "plain" or not isinstance(text, str) or isinstance(text, DateText):
        return False  # (a date YAML read is refused by the plain reader, with its own message)
    if fmt == "latex" or "\\" in text or "$" in text or "{" in text or "}" in text:
        return True
    if text.isprintable():  # no control character, so no escape a double-quoted YAML string made
        return False
    return any(_YAML_ESCAPES[m.group(1)] + m.group(2) in _KNOWN for m in _YAML_MANGLED.finditer(text))


def _unwrap(tokens: list[_Tok]) -> tuple[int, int]:
    """The token range inside $...$, $$...$$, \\(...\\) or \\[...\\] (or all of it)."""
    start, stop = 0, len(tokens) - 1
    first = tokens[0]
    if _is(first, "op", "$"):
        n = 2 if stop >= 4 and _is(tokens[1], "op", "$") else 1  # '$$' alone is an empty $...$
        if stop - n < n or not all(_is(tokens[stop - 1 - i], "op", "$") for i in range(n)):
            raise _fail(f"'{'$' * n}' at column 1 is never closed", tokens[stop].col)
        return n, stop - n
    pairs = {"\\(": "\\)", "\\[": "\\]"}
    if first.kind == "sym" and first.text in pairs:
        if stop < 2 or not _is(tokens[stop - 1], "sym", pairs[first.text]):
            raise _fail(f"'{first.text}' at column 1 is never closed by '{pairs[first.text]}'", tokens[stop].col)
        return 1, stop - 1
    return start, stop


def _echoed(formula: Formula) -> Formula:
    """The same formula, reporting ``implicit`` so that its reading is shown."""
    cls, args = formula.__reduce__()
    return cls(*args[:-1], True)


def _read(tokens: list[_Tok], start: int, stop: int, src: str, resolver: NameResolver, hits: set,
          limits: Limits) -> Formula:
    letters = frozenset(n for n in ("e", "E") if resolver.lookup(n) is not None)
    if resolver.lookup("d") is not None:
        letters |= {"d"}
    elif "D" in resolver.symbols:
        letters |= {"D"}  # a d is read as the problem's D (a case mistake): d\theta_1/dt may be a product too
    cell = _translate(tokens, start, stop, src, limits, letters)
    try:
        formula = resolver.parse(cell.plain, hits)
    except FormulaError as exc:
        col = cell.column(exc.column)
        message, col = cell.hint(col, resolver) or (exc.message, col)
        raise _fail(message, col) from None
    written = src[tokens[start].col - 1:tokens[stop - 1].end]
    return _echoed(formula) if str(formula) != written.strip() else formula


def translate(text: str, *, limits: Limits = ENTRY_LIMITS, letters: frozenset = frozenset()) -> str:
    """The plain-syntax text a LaTeX formula is read as (``\\cos\\theta_1`` -> ``cos(theta1)``),
    before names are resolved; refuses with a FormulaError what it cannot read. ``letters`` are
    those of e, E, d and D that the problem has as names: ``e^{x}`` is ``exp(x)`` unless e is one,
    ``E`` is refused (it is not Euler's number in LaTeX) unless it is one, and a time derivative
    (``\\frac{d\\theta_1}{dt}``, read as ``theta1_dot``) is refused as ambiguous if d (or D) is one."""
    tokens = _tokenize(text, limits)
    start, stop = _unwrap(tokens)
    return _translate(tokens, start, stop, text, limits, letters).plain


def read_latex_entry(text: str, resolver: NameResolver, hits: set, *, limits: Limits = ENTRY_LIMITS) -> Formula:
    """Read one entry written in LaTeX against a problem's names (as ``resolver.parse`` reads plain text)."""
    tokens = _tokenize(text, limits)
    start, stop = _unwrap(tokens)
    return _read(tokens, start, stop, text, resolver, hits, limits)


def read_latex_answer(text: str, resolver: NameResolver, hits: set, *,
                      limits: Limits = ENTRY_LIMITS) -> tuple[list[list[Formula]], list[list[str]]]:
    """Read an answer that is one LaTeX string: a matrix environment, or a single formula.

    Returns the rows and each entry's text as written (for "read ... as ..."). As for a plain
    matrix string, an entry that cannot be read makes the whole answer unreadable: the
    FormulaError names its row and entry and gives the column in the whole string.
    """
    tokens = _tokenize(text, limits)
    start, stop = _unwrap(tokens)
    cells = _matrix(tokens, start, stop)
    if cells is None:
        return [[_read(tokens, start, stop, text, resolver, hits, limits)]], [[_short(text)]]
    rows, texts = [], []
    for r, row in enumerate(cells, 1):
        rows.append([])
        texts.append([])
        for c, (begin, end, sep) in enumerate(row, 1):
            where = f"row {r}, entry {c}" if len(row) > 1 else f"row {r}"
            if end == begin:
                raise _fail(f"{where} of the matrix is empty; write 0 where it is zero", sep)
            try:
                rows[-1].append(_read(tokens, begin, end, text, resolver, hits, limits))
            except FormulaError as exc:
                raise _fail(f"{where}: {exc.message}", exc.column) from None
            texts[-1].append(_short(text[tokens[begin].col - 1:tokens[end - 1].end].strip()))
    return rows, texts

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

Rules, in short (docs/submission-format.md, "LaTeX answers", has the table):

- a subscript is joined to its symbol, commas and inner ``_`` dropped:
  ``m_2`` -> ``m2``, ``I_{zz,2}`` -> ``Izz2``, ``\\theta_{1}`` -> ``theta1``; TeX's
  one-token subscripts are kept honest: ``c_12`` (TeX prints c₁2) is refused;
- ``\\dot``/``\\ddot`` make the rate names: ``\\dot\\theta_1``, ``\\dot{\\theta}_1``,
  ``\\dot{\\theta_1}`` -> ``theta1_dot``; so do time derivatives of one symbol, read as the same
  name: ``\\frac{d\\theta_1}{dt}``, ``d\\theta_1/dt``, ``\\frac{d}{dt}\\theta_1`` -> ``theta1_dot``,
  ``\\frac{d^2\\theta_1}{dt^2}`` -> ``theta1_ddot`` (also with ``\\mathrm{d}``, ``dq_1``, ``\\theta_1(t)``);
  a d with a subscript (``d_2``) is a symbol, never a differential; where the problem has a
  symbol d (or D), every such derivative is refused as ambiguous (write ``\\dot\\theta_1``), and so
  is ``\\frac{d}{dt}`` before a product or a power (``\\frac{d}{dt}\\theta_1 l_1``); the derivative
  of anything but one symbol is not evaluated;
- a function's argument is ``(...)``, ``\\left(...\\right)``, ``{...}`` or exactly one
  atom (a symbol with its subscript and dots, or a number); an atom followed by
  another operand is ambiguous and refused (``\\sin\\theta_1\\theta_2``), as is a
  number argument followed by an operand (``\\sin 2\\theta``) and a power right after
  a bare argument (``\\sin\\theta^2``); another function ends the argument
  (``\\cos\\theta_1\\cos\\theta_2``), and so do a rate after a symbol (a rate, dotted or a time
  derivative, is never part of an angle: ``\\sin\\theta_2\\dot\\theta_1^2``,
  ``\\sin\\theta_2\\frac{d\\theta_1}{dt}``) and a gap TeX prints (``\\sin\\theta_1\\,\\theta_2``);
  ``\\sin^2\\theta`` is (sin θ)²;
- a degree sign (``^\\circ``, ``^{\\circ}``, ``\\degree``, ``°``) belongs to the number before it, also as a
  bare argument: ``\\sin 30^\\circ`` is ``sin(30deg)``; an operand after it is ambiguous as after any
  number argument (``\\sin 30^\\circ \\theta_1``), and a degree sign after a symbol is refused
  (``\\sin 2\\theta^\\circ``: degrees follow a number);
- plain spaces, which TeX ignores in math mode, do not decide where an argument ends
  (``\\sin\\theta_1 \\theta_2`` is refused exactly as ``\\sin\\theta_1\\theta_2``), and
  messages quote the formula without them; only inside a run of letters and digits do
  they still count, as in the plain syntax (``gl_1`` is one name, ``g l_1`` a product);
- ``e^{x}`` is ``exp(x)`` unless the problem has a symbol ``e``; a bare ``e`` and ``E`` are
  not Euler's number;
- where names cannot be resolved, five spellings get their own explanation instead:
  a derivative ``\\frac{d}{d\\theta_1}`` (not evaluated), a time derivative read as a rate
  the problem does not have (``\\frac{dl_1}{dt}``: the message lists its rates), a ``dt`` under
  what is no differential (``d_1\\theta_2/dt``), the computer notation ``1.5e3`` (write
  ``1.5 \\times 10^{3}``) and a bare ``e`` (write ``\\exp(x)`` or ``e^{x}``);
- juxtaposed operands are products, read by safeexpr's implicit-product rules.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from typing import Any, NamedTuple

from .errors import FormulaError
from .names import ENTRY_LIMITS, NameResolver
from .safeexpr import Formula, Limits
from .yamlio import DateText

__all__ = ["FORMATS", "is_latex", "read_latex_answer", "read_latex_entry", "translate"]

#: Values of a submission's top-level ``format:``.
FORMATS = ("plain", "latex")

#: LaTeX function commands -> the whitelisted function.
_FUNCS = {
    "sin": "sin", "cos": "cos", "tan": "tan", "sec": "sec", "csc": "csc", "cot": "cot",
    "arcsin": "asin", "arccos": "acos", "arctan": "atan", "sinh": "sinh", "cosh": "cosh",
    "tanh": "tanh", "exp": "exp", "ln": "log",
}
#: Words accepted inside \operatorname{...} / \mathrm{...} as a function.
_FUNC_WORDS = {
    **{f: f for f in ("sin", "cos", "tan", "sec", "csc", "cot", "asin", "acos", "atan", "sinh",
                      "cosh", "tanh", "exp", "sqrt", "Abs", "sign", "atan2")},
    "arcsin": "asin", "arccos": "acos", "arctan": "atan", "arctan2": "atan2", "ln": "log",
    "sgn": "sign", "abs": "Abs",
}
_GREEK = {
    **{g: g for g in ("alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota",
                      "kappa", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi",
                      "chi", "psi", "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi",
                      "Sigma", "Upsilon", "Phi", "Psi", "Omega")},
    "varepsilon": "epsilon", "vartheta": "theta", "varrho": "rho", "varsigma": "sigma",
    "varphi": "phi", "ell": "l",
    "lambda": "\u03bb",  # 'lambda' is a Python keyword; the resolver spells λ out itself
}
_TEXT_CMDS = frozenset({"mathrm", "text", "textrm", "mathit", "mathsf", "operatorname", "rm"})
_FRACS = frozenset({"frac", "tfrac", "dfrac", "cfrac"})
_SIZES = frozenset(f"{size}{side}" for size in ("big", "Big", "bigg", "Bigg") for side in ("", "l", "r", "m"))
_TIMES = {"cdot": "*", "times": "*", "ast": "*", "div": "/"}
_NOOPS = frozenset({"displaystyle", "textstyle", "scriptstyle"})
_MATRICES = frozenset({"matrix", "bmatrix", "pmatrix", "Bmatrix", "smallmatrix", "array"})
_OPENERS = {"(": ")", "[": "]", "\\{": "\\}"}
_CLOSERS = frozenset(_OPENERS.values())

_HINTS = {cmd: hint for cmds, hint in (
    (("log", "lg"), "it is ambiguous (base 10 or e); write \\ln for the natural logarithm"),
    (("int", "iint", "iiint", "oint", "sum", "prod", "lim", "partial", "nabla", "infty",
      "max", "min", "sup", "inf", "det"),
     "integrals, sums, limits and derivatives are not evaluated; write the result as an expression"),
    (("input", "include", "def", "edef", "gdef", "xdef", "let", "newcommand", "renewcommand",
      "providecommand", "DeclareMathOperator", "csname", "endcsname", "catcode", "write", "read",
      "openin", "openout", "immediate", "usepackage", "documentclass", "makeatletter", "expandafter",
      "futurelet", "special", "directlua", "write18", "jobname", "loop", "repeat", "if", "else", "fi"),
     "commands that define macros or read or write files are never run; an answer is a formula"),
    (("pm", "mp"), "\u00b1 stands for two answers; write + or -"),
    (("hat", "bar", "vec", "tilde", "mathbf", "boldsymbol", "bm", "overline", "underline", "widehat",
      "dddot", "prime"),
     "decorated symbols are not names of the problem; write the plain symbol (rates as \\dot\\theta_1)"),
    (("ldots", "cdots", "dots", "vdots", "ddots"), "'...' is not a value; write every term"),
    (("eq", "ne", "neq", "le", "leq", "ge", "geq", "approx", "equiv", "sim", "to", "rightarrow",
      "Rightarrow"), "write only the expression, without '=' or a comparison"),
    (("mid", "vert", "lvert", "rvert", "Vert", "lVert", "rVert"),
     "absolute values and norms: write \\operatorname{Abs}(x)"),
    (("circ", "degree"), "degrees follow a number, as in 30^\\circ"),
    (("begin", "end"), ("a matrix must be the whole answer, one string: \\begin{bmatrix} a & b \\\\ c & d "
                        "\\end{bmatrix}")),
) for cmd in cmds}
#: Every command this module knows (for spotting LaTeX mangled by YAML's double-quoted escapes).
_KNOWN = (frozenset(_FUNCS) | frozenset(_GREEK) | _TEXT_CMDS | _FRACS | _SIZES | frozenset(_TIMES)
          | _NOOPS | frozenset(_HINTS) | {"sqrt", "dot", "ddot", "left", "right", "quad", "qquad"})
#: YAML double-quoted escapes that eat the first letter of a command: "\theta" is a TAB + "heta".
_YAML_ESCAPES = {"\t": "t", "\r": "r", "\x07": "a", "\x08": "b", "\x0b": "v", "\x0c": "f", "\x1b": "e"}
_YAML_MANGLED = re.compile("([\t\r\x07\x08\x0b\x0c\x1b])([A-Za-z]+)")

_SPACE = r"(?:\s|~|\\[,;:!> \s]|\\q?quad(?![A-Za-z]))+"
#: A spacing command that prints a gap (all of them but the negative \!); TeX ignores plain spaces.
_VISIBLE_SPACE = re.compile(r"~|\\[^!]")
_TOKEN_RE = re.compile(
    rf"(?P<space>{_SPACE})"
    r"|(?P<rows>\\\\)"
    r"|(?P<cmd>\\[A-Za-z]+)"
    r"|(?P<sym>\\.)"
    r"|(?P<num>[0-9]+(?:\.[0-9]*)?|\.[0-9]+)"
    r"|(?P<name>[^\W\d_](?:[^\W_]|[\u0300-\u036f])*)"
    r"|(?P<op>[-+*/^_{}()\[\],'&$=<>|!.:;\"@#%?`])"
    r"|(?P<deg>\u00b0)"
    r"|(?P<bad>.)",
    re.DOTALL,
)


class _Tok(NamedTuple):
    kind: str  # cmd (text without the backslash), sym, rows, num, name, op, deg (the sign °), bad, end
    text: str
    col: int  # 1-based column of its first character
    end: int  # offset just after it
    space: bool  # a gap TeX prints (\, \; \quad ~ ...) comes right before it; plain spaces print nothing


class _Piece(NamedTuple):
    text: str
    kind: str  # x (operand), f (function name), ( ) +- neg op
    col: int


_PLAIN_SPACE = re.compile(r"(\\[A-Za-z]+)\s+(?=[A-Za-z])|(\\\s)|\s+")


def _tight(text: str) -> str:
    """LaTeX as quoted in a message: without the plain spaces TeX ignores (one stays after a
    command name before a letter, as in \\dot x; a control space stays), so that a formula is
    quoted alike however it was spaced."""
    return _PLAIN_SPACE.sub(lambda m: m.group(1) + " " if m.group(1) else m.group(2) or "", text)


def _glue(first: str, second: str) -> str:
    """Two pieces of LaTeX quoted one after the other, with a space where a command name or a
    one-character subscript would otherwise take in what follows (30^\\circ and l_1: 30^\\circ l_1,
    not 30^\\circl_1; \\theta_1 and 30: \\theta_1 30, not \\theta_130)."""
    if (re.search(r"\\[A-Za-z]+$", first) and second[:1].isalpha()) or (
            re.search(r"_[^{}\s]$", first) and second[:1].isalnum()):
        return f"{first} {second}"
    return first + second


_DOTS = re.compile(r"\\(d?dot)(?![A-Za-z])\s*")


def _dotted(dots: int, variable: str) -> str:
    """LaTeX for a symbol (as written, without its dots) with that many dots: \\dot\\theta_1, \\ddot q_1."""
    if not dots:
        return variable
    return "\\" + ("dot", "ddot")[dots - 1] + ("" if variable[:1] in "\\{" else " ") + variable


def _undotted(variable: str) -> tuple[str, int]:
    """A symbol as written without the dots in front of it, and how many there were."""
    dots = 0
    while m := _DOTS.match(variable):
        dots += 1 if m.group(1) == "dot" else 2
        variable = variable[m.end():]
    return variable, dots


def _fail(message: str, col: int | None) -> FormulaError:
    return FormulaError(message, column=col)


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


# -- tokens -----------------------------------------------------------------------


def _tokenize(text: str, limits: Limits) -> list[_Tok]:
    """Split LaTeX into tokens, bounded in length and count; the list ends with an "end" token."""
    if len(text) > limits.max_chars:
        raise _fail(f"the formula is {len(text)} characters long; at most {limits.max_chars} are allowed", None)
    for m in _YAML_MANGLED.finditer(text):
        letter, word = _YAML_ESCAPES[m.group(1)], m.group(2)
        if letter + word in _KNOWN:
            raise _fail(f"this looks like \\{letter + word} in a double-quoted YAML string, where \\{letter} is an "
                        f"escape (it became {m.group(1)!r}): write LaTeX in single quotes, like '\\{letter + word}'",
                        m.start() + 1)
    tokens: list[_Tok] = []
    pos, space, scan = 0, False, _TOKEN_RE.match
    while pos < len(text):
        m = scan(text, pos)
        kind, word = m.lastgroup, m.group()
        col, pos = m.start() + 1, m.end()
        if kind == "space":
            space = space or _VISIBLE_SPACE.search(word) is not None
            continue
        if len(tokens) >= limits.max_tokens:
            raise _fail(f"the formula has more than {limits.max_tokens} tokens; simplify it", col)
        if kind == "cmd":
            word = word[1:]
        elif kind == "bad":
            shown = repr(word) if word.isascii() else f"{word!r} (U+{ord(word):04X})"
            raise _fail(f"unexpected {shown}: this character is not read in a LaTeX formula", col)
        tokens.append(_Tok(kind, word, col, pos, space))
        space = False
    tokens.append(_Tok("end", "", len(text) + 1, len(text), space))
    return tokens


def _is(tok: _Tok, kind: str, *texts: str) -> bool:
    return tok.kind == kind and (not texts or tok.text in texts)


def _shown(tok: _Tok) -> str:
    if tok.kind == "end":
        return "the end"
    text = "\\" + tok.text if tok.kind == "cmd" else tok.text
    return f"'{text[:40]}'" + ("..." if len(text) > 40 else "")


# -- translation --------------------------------------------------------------------


class _Ctx:
    """An open bracket of the translation: what closes it and what closing it emits."""

    __slots__ = ("closer", "col", "extra", "kind", "mark", "ops", "prev", "starts", "sums")

    def __init__(self, kind: str, col: int, closer: str, mark: int, prev=None, extra=None):
        self.kind, self.col, self.closer, self.mark = kind, col, closer, mark
        self.starts, self.ops, self.sums = 0, False, False
        self.prev, self.extra = prev, extra


_WHAT = {"paren": "parentheses", "call": "the parentheses of the call", "arg": "the braces of the argument",
         "brace": "the braces", "sup": "the exponent", "exp": "the exponent", "frac1": "the numerator",
         "frac2": "the denominator", "sqrt": "\\sqrt{...}", "root": "\\sqrt[n]{...}"}
_BARE_E = "'e' is not a symbol of this problem: write the exponential function as \\exp(x) or e^{x}"
_CAPITAL_E = ("'E' is not a symbol of this problem, and in LaTeX it is not Euler's number either: write the "
              "exponential function as \\exp(x) or e^{x}")


class _Translator:
    """One pass over tokens[start:stop] (tokens[stop] ends it), emitting plain pieces."""

    def __init__(self, tokens: list[_Tok], start: int, stop: int, src: str, limits: Limits,
                 letters: frozenset = frozenset()):
        self.t = tokens
        self.k = start
        self.stop = stop
        self.src = src
        self.limits = limits
        self.out: list[_Piece] = []
        self.stack: list[_Ctx] = []
        self.sup_end = -1  # len(out) right after a superscript was emitted
        self.euler = "e" not in letters  # e^{...} is the exponential (the problem has no symbol e)
        self.capital_e = "E" in letters  # E is the problem's symbol; otherwise it is refused, not Euler's number
        #: (first column, last column, message): what to say instead when the names of that
        #: stretch of text cannot be resolved (a derivative, 1.5e3, a bare e)
        self.hints: list[tuple[int, int, str]] = []
        #: (column, as written, as \\dot): the time derivatives read as rates, explained where that
        #: rate is not a symbol of the problem
        self.derivatives: list[tuple[int, str, str]] = []
        #: the problem's symbol d (or D, which a d is read as): d\theta_1/dt may be a product with it
        self.d_symbol = "d" if "d" in letters else "D" if "D" in letters else None
        last = tokens[stop]  # the end, or the '&' or row break after a cell of a matrix
        self.end = last if last.kind == "end" else _Tok("end", "", last.col, last.col - 1, last.space)

    # - helpers -

    def tok(self, k: int) -> _Tok:
        return self.t[k] if k < self.stop else self.end

    def emit(self, text: str, kind: str, col: int) -> None:
        self.out.append(_Piece(text, kind, col))

    def ends_operand(self) -> bool:
        return bool(self.out) and self.out[-1].kind in ("x", ")")

    def operand_start(self) -> None:
        if self.stack and self.stack[-1].kind == "brace":
            self.stack[-1].starts += 1

    def operator(self, sums: bool) -> None:
        if self.stack and self.stack[-1].kind == "brace":
            self.stack[-1].ops = True
            self.stack[-1].sums = self.stack[-1].sums or sums

    def push(self, kind: str, col: int, closer: str, prev=None, extra=None) -> None:
        if len(self.stack) >= self.limits.max_depth:
            raise _fail(f"braces and parentheses are nested more than {self.limits.max_depth} deep", col)
        self.stack.append(_Ctx(kind, col, closer, len(self.out), prev, extra))

    def source(self, k: int, j: int) -> str:
        """The text of tokens[k:j] as written."""
        if j <= k:
            return ""
        return _tight(self.src[self.t[k].col - 1:self.tok(j - 1).end])

    # - the pass -

    def run(self) -> list[_Piece]:
        while True:
            t = self.tok(self.k)
            if t.kind == "end":
                break
            self.k = self.step(t)
        if self.stack:
            ctx = self.stack[-1]
            raise _fail(f"{_WHAT[ctx.kind]} opened at column {ctx.col} {'are' if ctx.kind in ('paren', 'brace') else 'is'} "
                        f"never closed", self.tok(self.k).col)
        if not self.out:
            raise _fail("this entry is empty; every entry needs a value (0 where it is zero)", self.tok(self.k).col)
        return self.out

    def step(self, t: _Tok) -> int:
        k = self.k
        kind, text = t.kind, t.text
        if kind == "num":
            self.operand_start()
            self.emit(text, "x", t.col)
            if _is(self.tok(k + 1), "op", "_"):
                raise _fail("a number has no subscript", self.tok(k + 1).col)
            self.e_notation(k)
            return k + 1
        if kind == "name" and (text == "d" or self.d_word(k)):
            after = self.derivative(k, False, t.col)  # d\theta_1/dt
            if after is not None:
                return after
            self.differential_hint(k)
        if kind == "name" and text == "e" and not _is(self.tok(k + 1), "op", "_"):
            self.operand_start()
            after = self.exponential(k + 1, t.col) if self.euler and _is(self.tok(k + 1), "op", "^") else None
            if after is not None:
                return after
            self.hints.append((t.col, t.col, _BARE_E))
            return self.atom(k)
        if kind == "name" and text == "E" and not self.capital_e and not _is(self.tok(k + 1), "op", "_"):
            hint = self.hints[-1] if self.hints and self.hints[-1][0] < t.col <= self.hints[-1][1] else None
            raise _fail(hint[2], hint[0]) if hint else _fail(_CAPITAL_E, t.col)
        if kind == "name" or (kind == "cmd" and (text in _GREEK or text in ("dot", "ddot"))):
            self.operand_start()
            return self.atom(k)
        if kind == "cmd":
            return self.command(t)
        if kind == "op":
            return self.op(t)
        if kind == "sym":
            if text in _OPENERS:
                return self.open(k + 1, t, text)
            if text in _CLOSERS:
                return self.close(k + 1, t, text)
            if text in ("\\(", "\\)", "\\[", "\\]"):
                raise _fail(f"{text} may only wrap the whole entry", t.col)
            raise _fail(f"unexpected {text!r} in a LaTeX formula", t.col)
        if kind == "deg":
            return self.degrees(t, k + 1)
        if kind == "rows":
            raise _fail("'\\\\' ends a row of a matrix: write the matrix as the whole answer, one string: "
                        "\\begin{bmatrix} a & b \\\\ c & d \\end{bmatrix}", t.col)
        raise _fail(f"unexpected {_shown(t)}", t.col)

    def op(self, t: _Tok) -> int:
        k, text, col = self.k, t.text, t.col
        if text in "+-":
            if self.ends_operand():
                self.emit(text, "+-", col)
            else:
                self.emit(text, "neg", col)
            self.operator(True)
            return k + 1
        if text in "*/":
            if self.out and self.out[-1].text in ("*", "/") and self.out[-1].kind == "op":
                raise _fail(f"unexpected '{text}' after '{self.out[-1].text}'; write powers with ^ in LaTeX", col)
            if text == "/":
                self.dt_hint(k + 1)  # d_1\theta_2/dt
            self.emit(text, "op", col)
            self.operator(False)
            return k + 1
        if text in "([":
            return self.open(k + 1, t, text)
        if text in ")]":
            return self.close(k + 1, t, text)
        if text == "{":
            if _is(self.tok(k + 1), "op", "}"):
                return k + 2  # {} prints nothing
            prev = (self.out[-1].kind, self.out[-1].text) if self.out else (None, None)
            self.operand_start()
            self.emit("(", "(", col)
            self.push("brace", col, "}", prev)
            return k + 1
        if text == "}":
            return self.close(k + 1, t, "}")
        if text == "^":
            return self.superscript(k)
        if text == ",":
            self.emit(",", ",", col)
            return k + 1
        if text == "_":
            if self.sup_end == len(self.out):
                raise _fail("write the subscript before the exponent, as in x_1^2", col)
            raise _fail("a subscript must follow a symbol, as in m_2", col)
        if text == "'":
            raise _fail("primes are not read in LaTeX answers: write a rate as \\dot\\theta_1", col)
        if text in "=<>":
            raise _fail("write only the expression, without '=' or a comparison", col)
        if text == "|":
            raise _fail("absolute values |x| are not read: write \\operatorname{Abs}(x)", col)
        if text == "&":
            raise _fail("'&' separates the entries of a matrix: write the matrix as the whole answer, one string: "
                        "\\begin{bmatrix} a & b \\\\ c & d \\end{bmatrix}", col)
        if text == "$":
            raise _fail("unexpected '$': a LaTeX entry may be wrapped in $...$ as a whole, with no other '$'", col)
        if text == "!":
            raise _fail("'!' (factorial) is not allowed", col)
        raise _fail(f"unexpected {text!r} in a LaTeX formula", col)

    def command(self, t: _Tok) -> int:
        k, name, col = self.k, t.text, t.col
        if name in _FUNCS:
            return self.function(k + 1, _FUNCS[name], "\\" + name, col)
        if name in _TIMES:
            self.emit(_TIMES[name], "op", col)
            self.operator(False)
            return k + 1
        if name in _FRACS:
            j = k + 1
            if not _is(self.tok(j), "op", "{"):
                raise _fail(f"\\{name} needs its numerator and denominator in braces, as in \\{name}{{a}}{{b}}", col)
            after = self.derivative(j, True, col)  # \frac{d\theta_1}{dt}, \frac{d}{dt}\theta_1
            if after is not None:
                return after
            self.operand_start()
            self.emit("(", "(", col)
            self.emit("(", "(", col)
            self.push("frac1", col, "}", prev=j + 1, extra=name)
            return j + 1
        if name == "sqrt":
            return self.sqrt(k + 1, col)
        if name in ("left", "right") or name in _SIZES:
            delim = self.tok(k + 1)
            text = delim.text if delim.kind in ("op", "sym") else ""
            if name != "right" and text in _OPENERS:
                return self.open(k + 2, t, text)
            if name != "left" and text in _CLOSERS:
                return self.close(k + 2, t, text)
            if text in ("|", "\\|") or (delim.kind == "cmd" and delim.text in ("vert", "Vert", "lvert", "rvert")):
                raise _fail("absolute values |x| are not read: write \\operatorname{Abs}(x)", delim.col)
            raise _fail(f"\\{name} must be followed by {'an opening' if name == 'left' else 'a closing' if name == 'right' else 'a'} "
                        f"bracket ( [ \\{{ or ) ] \\}}, found {_shown(delim)}", delim.col)
        if name in _TEXT_CMDS:
            after = self.derivative(k, False, col) if self.lone_d(k) is not None else None
            if after is not None:  # \mathrm{d}\theta_1/\mathrm{d}t
                return after
            word, j = self.word(k + 1, name, col)
            if word in _FUNC_WORDS or word in ("log", "lg"):
                if word in ("log", "lg"):
                    raise _fail("\\log is ambiguous (base 10 or e): write \\ln for the natural logarithm", col)
                return self.function(j, _FUNC_WORDS[word], self.source(k, j), col)
            self.operand_start()
            if word == "e" and self.euler and _is(self.tok(j), "op", "^"):  # \mathrm{e}^{x}, the upright e
                after = self.exponential(j, col)
                if after is not None:
                    return after
            if word == "e" and not _is(self.tok(j), "op", "_"):
                self.hints.append((col, col, _BARE_E))
            elif word == "E" and not self.capital_e and not _is(self.tok(j), "op", "_"):
                raise _fail(_CAPITAL_E, col)
            return self.atom(k)
        if name in _NOOPS:
            return k + 1
        if name == "degree":
            return self.degrees(t, k + 1)
        if name in _HINTS:
            raise _fail(f"\\{name} is not read: {_HINTS[name]}", col)
        shown = name if len(name) <= 40 else name[:40] + "..."
        raise _fail(f"unknown LaTeX command \\{shown}: only arithmetic, \\frac, \\sqrt, \\dot, \\ddot, functions "
                    "(\\sin, \\cos, ...) and Greek letters are read", col)

    def word(self, k: int, cmd: str, col: int) -> tuple[str, int]:
        """The letters and digits of \\mathrm{...} (tokens[k] is its '{'); returns (word, after)."""
        if not _is(self.tok(k), "op", "{"):
            raise _fail(f"\\{cmd} needs braces, as in \\{cmd}{{x}}", col)
        j, parts = k + 1, []
        while self.tok(j).kind in ("name", "num"):
            parts.append(self.tok(j).text)
            j += 1
        if not _is(self.tok(j), "op", "}") or not parts:
            raise _fail(f"\\{cmd}{{...}} may hold only letters and digits, found {_shown(self.tok(j))}", self.tok(j).col)
        return "".join(parts), j + 1

    def open(self, k: int, t: _Tok, opener: str) -> int:
        self.operand_start()
        self.emit("(", "(", t.col)
        self.push("paren", t.col, _OPENERS[opener])
        return k

    def close(self, k: int, t: _Tok, closer: str) -> int:
        if not self.stack:
            raise _fail(f"unexpected {closer!r}: it closes nothing", t.col)
        ctx = self.stack[-1]
        if ctx.closer != closer:
            raise _fail(f"unexpected {closer!r}: {_WHAT[ctx.kind]} opened at column {ctx.col} "
                        f"{'are' if ctx.kind in ('paren', 'brace') else 'is'} closed by {ctx.closer!r}", t.col)
        self.stack.pop()
        if len(self.out) == ctx.mark:
            raise _fail(f"{_WHAT[ctx.kind]} opened at column {ctx.col} hold nothing"
                        if ctx.kind in ("paren", "brace") else f"{_WHAT[ctx.kind]} opened at column {ctx.col} is empty",
                        t.col)
        col = t.col
        if ctx.kind == "frac1":
            nxt = self.tok(k)
            if not _is(nxt, "op", "{"):
                raise _fail(f"\\{ctx.extra} needs a denominator in braces after the numerator, as in "
                            f"\\{ctx.extra}{{a}}{{b}}; found {_shown(nxt)}", nxt.col)
            self.emit(")", ")", col)
            self.emit("/", "op", nxt.col)
            self.emit("(", "(", nxt.col)
            derivative = self.differential(ctx.prev, False) and self.differential(k + 1, True)
            if not derivative:
                self.dt_hint(k + 1)  # \frac{d_1\theta_2}{dt}
            self.push("frac2", nxt.col, "}", prev=(self.t[ctx.prev - 2].col, derivative))
            return k + 1
        self.emit(")", ")", col)
        if ctx.kind == "frac2":
            self.emit(")", ")", col)
            first, derivative = ctx.prev
            if derivative:
                written = _tight(self.src[first - 1:t.end])
                shown = written if len(written) <= 40 else written[:37] + "..."
                self.hints.append((first, col, f"'{shown}' is a derivative: {_HINTS['partial']}"))
        elif ctx.kind in ("call", "arg") and ctx.extra:
            self.emit("^", "op", col)
            self.emit(ctx.extra, "x", col)
        elif ctx.kind == "root":
            for text, kind in (("^", "op"), ("(", "("), ("1", "x"), ("/", "op"), (ctx.extra, "x"), (")", ")")):
                self.emit(text, kind, col)
        elif ctx.kind in ("sup", "exp"):
            self.sup_end = len(self.out)
        elif ctx.kind == "brace":
            self.check_braces(ctx, k)
        return k

    def check_braces(self, ctx: _Ctx, k: int) -> None:
        """Braces do not print: a bare {...} reads as parentheses only where that is what the
        typeset formula shows (one operand inside, or a group standing alone between + and -)."""
        if ctx.starts == 1 and not ctx.ops:
            return
        nxt = self.tok(k)
        after = (nxt.kind in ("end", "rows") or (nxt.kind == "op" and nxt.text in ")]}+-,&")
                 or nxt.text in ("\\}", "right") and nxt.kind in ("sym", "cmd"))
        kind, text = ctx.prev
        before = kind in (None, "(", ",") or (kind == "+-" and (text == "+" or not ctx.sums))
        if not (before and after):
            raise _fail("braces do not print, so this {...} would group terms the typeset formula shows ungrouped: "
                        "write ( ) to group them", ctx.col)

    def superscript(self, k: int) -> int:
        t = self.tok(k)
        if not self.ends_operand():
            raise _fail("'^' needs something before it to raise to a power", t.col)
        if self.sup_end == len(self.out):
            raise _fail("two exponents in a row: write (x^a)^b or x^{a b}", t.col)
        n = self.tok(k + 1)
        if _is(n, "op", "{") and _is(self.tok(k + 2), "cmd", "circ") and _is(self.tok(k + 3), "op", "}"):
            return self.degrees(n, k + 4)
        if _is(n, "cmd", "circ"):
            return self.degrees(n, k + 2)
        if _is(n, "op", "{"):
            self.emit("^", "op", t.col)
            self.emit("(", "(", n.col)
            self.push("sup", n.col, "}")
            return k + 2
        if n.kind in ("num", "name") and len(n.text) > 1:
            raise _fail(f"TeX raises only the first character after '^' (x^{n.text} prints as x^{n.text[0]} "
                        f"followed by {n.text[1:]}): write x^{{{n.text}}}", n.col)
        if n.kind in ("num", "name") or (n.kind == "cmd" and n.text in _GREEK):
            self.emit("^", "op", t.col)
            self.emit(_GREEK[n.text] if n.kind == "cmd" else n.text, "x", n.col)
            self.sup_end = len(self.out)
            return k + 2
        if _is(n, "op", "-", "+"):
            raise _fail(f"TeX puts only the '{n.text}' in the exponent: write x^{{{n.text}1}}", n.col)
        raise _fail(f"put the exponent in braces, as in x^{{...}}; found {_shown(n)}", n.col)

    def degrees(self, t: _Tok, k: int) -> int:
        """A degree sign (t) after a number: 30^\\circ is the plain 30deg; tokens[k] follows the sign."""
        last = self.out[-1] if self.out else None
        if last is None or last.kind != "x" or not (last.text[0].isdigit() or last.text[0] == "."):
            raise _fail("degrees follow a number, as in 30^\\circ", t.col)
        if last.text.endswith("deg"):
            raise _fail("one degree sign is enough, as in 30^\\circ", t.col)
        if self.tok(k).kind == "num" and _is(self.tok(k + 1), "op", "'"):
            raise _fail("minutes of arc (') are not read: write the angle in degrees with a decimal point, as in "
                        "30.5^\\circ", self.tok(k + 1).col)
        self.out[-1] = last._replace(text=last.text + "deg")
        self.sup_end = len(self.out)
        return k

    def degree_sign(self, k: int) -> int | None:
        """Where a degree sign starting at tokens[k] ends: ^\\circ, ^{\\circ}, \\degree or \u00b0, also
        after an empty {} (30{}^\\circ); None if there is none."""
        if _is(self.tok(k), "op", "{") and _is(self.tok(k + 1), "op", "}"):
            k += 2
        t = self.tok(k)
        if t.kind == "deg" or _is(t, "cmd", "degree"):
            return k + 1
        if not _is(t, "op", "^"):
            return None
        if _is(self.tok(k + 1), "cmd", "circ"):
            return k + 2
        if _is(self.tok(k + 1), "op", "{") and _is(self.tok(k + 2), "cmd", "circ") and _is(self.tok(k + 3), "op", "}"):
            return k + 4
        return None

    def sqrt(self, k: int, col: int) -> int:
        index = None
        if _is(self.tok(k), "op", "["):
            n = self.tok(k + 1)
            if not (n.kind == "num" and n.text.isdigit() and int(n.text) >= 2 and len(n.text) <= 3
                    and _is(self.tok(k + 2), "op", "]")):
                raise _fail("the index of \\sqrt[n]{...} must be a whole number from 2 to 999, as in \\sqrt[3]{x}",
                            n.col)
            index, k = n.text, k + 3
        if not _is(self.tok(k), "op", "{"):
            raise _fail("\\sqrt needs braces, as in \\sqrt{x}", self.tok(k).col)
        self.operand_start()
        if index is None:
            self.emit("sqrt", "f", col)
            self.emit("(", "(", col)
            self.push("sqrt", col, "}")
        else:
            self.emit("(", "(", col)
            self.push("root", col, "}", extra=index)
        return k + 1

    def exponential(self, k: int, col: int) -> int | None:
        """e^{x} (or e^x, one character) as exp(x); tokens[k] is the '^' after the e. None when
        what follows is not an exponent (e^\\circ, e^23: the symbol e, refused as such)."""
        n = self.tok(k + 1)
        if _is(n, "op", "{") and not _is(self.tok(k + 2), "cmd", "circ"):
            self.emit("exp", "f", col)
            self.emit("(", "(", n.col)
            self.push("exp", n.col, "}")
            return k + 2
        if (n.kind in ("num", "name") and len(n.text) == 1) or (n.kind == "cmd" and n.text in _GREEK):
            self.emit("exp", "f", col)
            self.emit("(", "(", n.col)
            self.emit(_GREEK[n.text] if n.kind == "cmd" else n.text, "x", n.col)
            self.emit(")", ")", n.col)
            self.sup_end = len(self.out)
            return k + 2
        return None

    def e_notation(self, k: int) -> None:
        """Note a number written as 1.5e3 or 2E-4 (tokens[k] is its mantissa): TeX prints it as a
        product with a letter e, so it is explained where that e cannot be resolved."""
        t, n = self.tok(k), self.tok(k + 1)
        if n.kind != "name" or n.text[0] not in "eE":
            return
        if n.text[1:].isdigit() and n.text[1:].isascii():
            sign, power, last = "", n.text[1:], n
        elif len(n.text) == 1 and _is(self.tok(k + 2), "op", "-", "+") and self.tok(k + 3).kind == "num" \
                and self.tok(k + 3).text.isdigit():
            sign, power, last = self.tok(k + 2).text.replace("+", ""), self.tok(k + 3).text, self.tok(k + 3)
        else:
            return
        written = _tight(self.src[t.col - 1:last.end])
        self.hints.append((t.col, last.end, (f"'{written}' is computer notation for a power of ten, which TeX prints "
                                             f"as a product with the letter {n.text[0]}: write {t.text} \\times "
                                             f"10^{{{sign}{power}}}")))

    def differential(self, k: int, variable: bool) -> bool:
        """Whether tokens[k] starts a differential: d (or \\mathrm{d}) followed, when ``variable``, by
        the variable, as in d\\theta_1, dt, \\mathrm{d}t; or dt, dx... written as one word."""
        t = self.tok(k)
        if t.kind == "name" and t.text[0] == "d" and len(t.text) > 1 and t.text[1:].isalpha():
            return True
        if t.kind == "name" and t.text == "d":
            j = k + 1
        elif (t.kind == "cmd" and t.text in _TEXT_CMDS and _is(self.tok(k + 1), "op", "{")
              and _is(self.tok(k + 2), "name", "d") and _is(self.tok(k + 3), "op", "}")):
            j = k + 4
        else:
            return False
        n = self.tok(j)
        if _is(n, "op", "_"):
            return False  # d_1: a symbol
        return not variable or n.kind == "name" or (n.kind == "cmd" and (n.text in _GREEK or n.text in ("dot", "ddot")
                                                                          or n.text in _TEXT_CMDS))

    # - time derivatives: d\theta_1/dt, \frac{d\theta_1}{dt}, \frac{d}{dt}\theta_1 -

    def lone_d(self, k: int) -> int | None:
        """Where a differential's d at tokens[k] ends (d or \\mathrm{d}; not d_1, which is a symbol)."""
        t = self.tok(k)
        if _is(t, "name", "d"):
            j = k + 1
        elif (t.kind == "cmd" and t.text in _TEXT_CMDS and _is(self.tok(k + 1), "op", "{")
              and _is(self.tok(k + 2), "name", "d") and _is(self.tok(k + 3), "op", "}")):
            j = k + 4
        else:
            return None
        return None if _is(self.tok(j), "op", "_") else j

    def order(self, j: int) -> tuple[int, int] | None:
        """The order written at tokens[j], after a d or a dt: 1 without '^', n for ^n or ^{n};
        returns (order, after), None for another exponent."""
        if not _is(self.tok(j), "op", "^"):
            return 1, j
        n = self.tok(j + 1)
        if n.kind == "num" and n.text.isdigit() and len(n.text) == 1:
            return int(n.text), j + 2
        n = self.tok(j + 2)
        if _is(self.tok(j + 1), "op", "{") and n.kind == "num" and n.text.isdigit() and _is(self.tok(j + 3), "op", "}"):
            return int(n.text), j + 4
        return None

    def time_differential(self, k: int) -> tuple[int, int] | None:
        """dt, d t or \\mathrm{d}t at tokens[k], with its order (dt^2): (order, after), or None."""
        if _is(self.tok(k), "name", "dt"):
            j = k + 1
        else:
            j = self.lone_d(k)
            if j is None or not _is(self.tok(j), "name", "t"):
                return None
            j += 1
        if _is(self.tok(j), "op", "_"):
            return None
        return self.order(j)

    def differential_hint(self, k: int) -> None:
        """Note a differential d\\theta_1 (tokens[k] is its d) that no dt divides, explained where
        that d cannot be resolved: it is no rate."""
        word = self.d_word(k)
        var = k if word else self.lone_d(k)
        if var is None or not (word or self.starts_symbol(var)):
            return
        end = self.skip_variable(var, word)
        written = self.source(k, end)
        symbol, dots = _undotted(written[1:] if word else self.source(var, end))
        if dots < 2:
            self.hints.append((self.tok(k).col, self.tok(k).col, (
                f"'{written}' is a differential, not a rate: write {_dotted(dots + 1, symbol)} for the "
                f"{('rate', 'acceleration')[dots]} (or {written}/dt)")))

    def dt_hint(self, k: int) -> None:
        """Note a dt at tokens[k] that divides what is not the differential of one symbol (d_1\\theta_2/dt:
        d_1 is a symbol), explained where that dt cannot be resolved."""
        dt = self.time_differential(k)
        if dt is not None:
            written = self.source(k, dt[1])
            self.hints.append((self.tok(k).col, self.tok(dt[1] - 1).col, (
                f"'{written}' is a time differential, not a symbol of this problem: a time derivative is read only "
                "as the rate of one symbol, as in \\frac{d\\theta_1}{dt} or \\dot\\theta_1 (a d with a subscript, "
                "like d_1, is a symbol, never a differential); the derivative of anything else is not evaluated, "
                "write it worked out")))

    def d_word(self, k: int) -> bool:
        """Whether tokens[k] is a differential written as one word, d and one letter: dx, dq (of dq_1)."""
        t = self.tok(k)
        return t.kind == "name" and len(t.text) == 2 and t.text[0] == "d" and t.text[1].isalpha() and t.text != "dt"

    def starts_symbol(self, k: int) -> bool:
        t = self.tok(k)
        return t.kind == "name" or (t.kind == "cmd" and (t.text in _GREEK or t.text in ("dot", "ddot") or (
            t.text in _TEXT_CMDS and not self.is_function(k))))

    def variable(self, k: int, more: int, word: bool) -> int:
        """Emits the symbol at tokens[k] with ``more`` dots than are written (d\\theta_1 over dt is
        theta1_dot); with ``word``, tokens[k] is one word: the d and the symbol's letter (dq_1).
        Returns where the symbol ends; a (t) after it (the symbol as a function of time) is read over."""
        t = self.tok(k)
        if word:
            sub, j = self.subscript(k + 1)
            if sub is not None and _is(self.tok(j), "op", "_"):
                raise _fail("a symbol has one subscript: write all of it in braces, as in I_{zz2}", self.tok(j).col)
            self.emit(t.text[1:] + (sub or "") + ("", "_dot", "_ddot")[more], "x", t.col)
        else:
            j = self.atom(k, more)
        return j + 3 if self.of_time(j) else j

    def of_time(self, j: int) -> bool:
        return _is(self.tok(j), "op", "(") and _is(self.tok(j + 1), "name", "t") and _is(self.tok(j + 2), "op", ")")

    def skip_variable(self, k: int, word: bool) -> int:
        """Where the symbol at tokens[k] ends (with its (t), if any), reading nothing."""
        mark = len(self.out)
        j = self.variable(k, 0, word)
        del self.out[mark:]
        return j

    def derivative_shape(self, k: int, frac: bool) -> tuple[int, int | None, bool, int, int] | None:
        """The time derivative starting at tokens[k] (the d; with ``frac``, the '{' of a \\frac's
        numerator): d\\theta_1/dt, d^2\\theta_1/dt^2, d/dt, \\frac{d\\theta_1}{dt}, \\frac{d}{dt}. Returns
        (the order of the d, where its symbol starts or None for the operator d/dt alone, whether the
        d and the symbol's letter are one word, the order of the dt, where it ends); None if it is
        none of these (nothing is read)."""
        j = k + 1 if frac else k
        word = self.d_word(j)
        if word:
            order, var = (1, j + 1), j
        else:
            after = self.lone_d(j)
            order = self.order(after) if after is not None else None
            if order is None:
                return None
            var = order[1] if self.starts_symbol(order[1]) else None
        j = self.skip_variable(var, word) if var is not None else order[1]
        if frac:
            if not (_is(self.tok(j), "op", "}") and _is(self.tok(j + 1), "op", "{")):
                return None
        elif not _is(self.tok(j), "op", "/"):
            return None
        dt = self.time_differential(j + 1 + frac)
        if dt is None or (frac and not _is(self.tok(dt[1]), "op", "}")):
            return None
        return order[0], var, word, dt[0], dt[1] + frac

    def derivative(self, k: int, frac: bool, col: int) -> int | None:
        """A time derivative starting at tokens[k] (see derivative_shape), read as the rate of its
        symbol: \\frac{d\\theta_1}{dt}, d\\theta_1/dt and \\frac{d}{dt}\\theta_1 are theta1_dot, as
        \\dot\\theta_1 is, and with d^2 and dt^2 theta1_ddot. Returns where it ends; None (nothing
        read) if there is none. ``col`` is the column where it starts (of the \\frac or the d)."""
        shape = self.derivative_shape(k, frac)
        if shape is None:
            return None
        order, var, word, dt_order, j = shape
        operator = self.source(k - frac, j)  # as written: \frac{d}{dt}, d\theta_1/dt, ...
        bare = applied = var is None  # the operator d/dt alone: what it differentiates follows it
        if applied:
            var, j, bare = self.operand_of(j, operator, col)
        written = self.source(k - frac, j)
        shown = written if len(written) <= 40 else written[:37] + "..."
        end = self.skip_variable(var, word)
        symbol, dots = _undotted(self.source(var, end - 3 if self.of_time(end - 3) else end)[1 if word else 0:])
        if order != dt_order:
            raise _fail(f"the orders of d and dt differ in '{shown}': write {_dotted(1, symbol)} for the rate or "
                        f"{_dotted(2, symbol)} for the second derivative", col)
        if order + dots > 2:
            raise _fail(f"'{shown}' is a derivative of order {order + dots}: only rates ({_dotted(1, symbol)}) and "
                        f"accelerations ({_dotted(2, symbol)}) are read", col)
        rate = _dotted(order + dots, symbol)
        if self.d_symbol:
            raise _fail(f"'{shown}' is ambiguous, as this problem has a symbol {self.d_symbol} (a derivative or a "
                        f"product?): write {rate} for the time derivative, or \\cdot after d for the product", col)
        if (applied or not frac) and self.out and self.out[-1].kind == "op" and self.out[-1].text == "/":
            raise _fail(f"'{shown}' after '/' is ambiguous: write {rate}, or put the derivative in parentheses", col)
        if bare:
            self.after_operand(j, operator, _dotted(dots, symbol), rate)
        self.operand_start()
        first = len(self.out)
        self.variable(var, order, word)
        self.out[first] = self.out[first]._replace(col=col)  # an unknown name is reported at the derivative
        self.derivatives.append((col, shown, rate))
        return j

    def operand_of(self, j: int, operator: str, col: int) -> tuple[int, int, bool]:
        """What the operator d/dt before tokens[j] differentiates: one symbol, bare or in (...),
        {...} or \\left(...\\right). Returns (where the symbol starts, where the operand ends, whether
        it is bare); refuses anything else (the derivative of an expression is not evaluated)."""
        t = self.tok(j)
        close, start = None, j
        if _is(t, "op", "(", "{"):
            close, start = ("op", ")" if t.text == "(" else "}"), j + 1
        elif _is(t, "cmd", "left") and _is(self.tok(j + 1), "op", "("):
            close, start = ("cmd", "right"), j + 2
        unevaluated = _fail(f"'{operator}' is a derivative: {_HINTS['partial']}", col)
        if not self.starts_symbol(start):
            if close is None and not self.starts_operand(t):
                raise _fail(f"'{operator}' needs what it differentiates after it, as in {operator}\\theta_1 "
                            "(or write \\dot\\theta_1)", t.col)
            raise unevaluated
        k = self.skip_variable(start, False)
        if close is None:
            return start, k, True
        if not _is(self.tok(k), *close):
            raise unevaluated
        if close[0] == "cmd":
            if not _is(self.tok(k + 1), "op", ")"):
                raise unevaluated
            k += 1
        return start, k + 1, False

    def after_operand(self, j: int, operator: str, variable: str, rate: str) -> None:
        """After d/dt and a bare symbol (tokens[j] follows it), an operator must come: d/dt of a
        product or a power is ambiguous (which part is differentiated?) and not evaluated."""
        t = self.tok(j)
        if _is(t, "op", "^"):
            raise _fail(f"'{_glue(operator, variable)}^...' is ambiguous: write {rate}^2 for the square of the rate; "
                        "the derivative of a power is not evaluated, write it worked out", t.col)
        if self.starts_operand(t) or self.is_function(j):
            raise _fail(f"is {operator} applied to {variable} alone, or to the product after it? Write {rate} for the "
                        f"rate of {variable} alone; the derivative of a product is not evaluated, write it worked out",
                        t.col)

    # - functions and atoms -

    def function(self, k: int, name: str, tex: str, col: int) -> int:
        """A function call; tokens[k] follows the function's command."""
        self.operand_start()
        power = None
        if _is(self.tok(k), "op", "^"):
            power, k = self.function_power(k + 1, tex)
        t = self.tok(k)
        if _is(t, "op", "_"):
            raise _fail(f"{tex} takes no subscript", t.col)
        opener = t.text if t.kind in ("op", "sym") and t.text in _OPENERS else None
        after = k + 1
        if t.kind == "cmd" and (t.text == "left" or t.text in _SIZES):
            d = self.tok(k + 1)
            opener = d.text if d.kind in ("op", "sym") and d.text in _OPENERS else None
            after = k + 2
        if opener:
            self.emit(name, "f", col)
            self.emit("(", "(", t.col)
            self.push("call", t.col, _OPENERS[opener], extra=power)
            return after
        if _is(t, "op", "{"):
            self.emit(name, "f", col)
            self.emit("(", "(", t.col)
            self.push("arg", t.col, "}", extra=power)
            return k + 1
        if name == "atan2":
            raise _fail(f"{tex} takes two arguments: write {tex}(y, x)", t.col)
        number = t.kind == "num"
        if not (number or t.kind == "name" or (t.kind == "cmd" and (t.text in _GREEK or t.text in ("dot", "ddot")
                                                                    or t.text in _TEXT_CMDS))):
            raise _fail(f"the argument of {tex} needs parentheses here: write {tex}(...)"
                        if t.kind != "end" else f"{tex} needs an argument", t.col)
        self.emit(name, "f", col)
        self.emit("(", "(", t.col)
        degrees = False
        if number:
            self.emit(t.text, "x", t.col)
            j = k + 1
            after = self.degree_sign(j)
            if after is not None:  # the degree sign is part of the number: \sin 30^\circ is sin(30deg)
                j, degrees = self.degrees(self.tok(after - 1), after), True
        else:
            j = self.atom(k)
            if self.degree_sign(j) is not None:
                arg = self.source(k, j)
                raise _fail(f"degrees follow a number, as in {tex} 30^\\circ; {arg} is a symbol, not a number of "
                            f"degrees: write {tex}{arg}", self.tok(j).col)
        self.emit(")", ")", self.tok(j - 1).col)
        if power:
            self.emit("^", "op", col)
            self.emit(power, "x", col)
        nxt = self.tok(j)
        arg = self.source(k, j)
        gap = " " if number else ""  # \sin^2 30, not \sin^230
        if _is(nxt, "op", "^"):
            if degrees:
                raise _fail(f"'{tex} {arg}^...' has two exponents, which TeX refuses: write {tex}^2 {arg} for "
                            f"({tex} {arg})^2", nxt.col)
            raise _fail(f"'{tex}{gap}{arg}^...' is ambiguous: write {tex}^2{gap}{arg} for ({tex}{gap}{arg})^2, "
                        f"or {tex}({arg}^2)", nxt.col)
        # another function ends a bare argument, and so does a rate after a symbol: a rate is never
        # part of an angle, so \sin\theta_2\dot\theta_1^2 (Craig's s2 qd1^2) is sin(theta2) theta1_dot^2
        rate = not number and self.is_rate(j)
        if self.starts_operand(nxt) and not self.is_function(j) and not rate and (number or not nxt.space):
            end = self.atom_end(j)
            rest = self.source(j, end) or "..."
            both = _glue(arg, rest)
            if end > j and self.degree_sign(end) is not None:  # \sin 2\theta^\circ
                raise _fail(f"degrees follow a number, as in {tex} 30^\\circ; {rest} is a symbol, not a number of "
                            f"degrees: write {tex}({both})", self.tok(end).col)
            raise _fail(f"is the argument of {tex} {arg} or {both}? Write {tex}({arg}){rest} or "
                        f"{tex}({both})", nxt.col)
        return j

    def function_power(self, k: int, tex: str) -> tuple[str, int]:
        t = self.tok(k)
        if t.kind == "num" and t.text.isdigit() and len(t.text) == 1:
            return t.text, k + 1
        if _is(t, "op", "{"):
            sign, j = "", k + 1
            if _is(self.tok(j), "op", "-"):
                sign, j = "-", j + 1
            n = self.tok(j)
            if n.kind == "num" and n.text.isdigit() and len(n.text) <= 2 and _is(self.tok(j + 1), "op", "}"):
                if sign:
                    inverse = {"\\sin": "\\arcsin", "\\cos": "\\arccos", "\\tan": "\\arctan"}.get(tex, "the inverse")
                    raise _fail(f"{tex}^{{-{n.text}}} is ambiguous: write {inverse} for the inverse function, or "
                                f"1/{tex}(x) for the reciprocal", t.col)
                return n.text, j + 2
        raise _fail(f"a power of {tex} must be a whole number, as in {tex}^2\\theta; otherwise write ({tex}(x))^{{...}}",
                    t.col)

    def is_rate(self, k: int) -> bool:
        """Whether tokens[k] starts a rate: \\dot, \\ddot, or a time derivative (\\frac{d\\theta_1}{dt},
        d\\theta_1/dt, \\frac{d}{dt}\\theta_1), which is never part of an angle before it."""
        t = self.tok(k)
        if t.kind == "cmd" and t.text in ("dot", "ddot"):
            return True
        if t.kind == "cmd" and t.text in _FRACS and _is(self.tok(k + 1), "op", "{"):
            return self.derivative_shape(k + 1, True) is not None
        if _is(t, "name", "d") or self.d_word(k) or (t.kind == "cmd" and self.lone_d(k) is not None):
            return self.derivative_shape(k, False) is not None
        return False

    def is_function(self, k: int) -> bool:
        """Whether tokens[k] starts a function call (which ends a bare argument before it)."""
        t = self.tok(k)
        if t.kind != "cmd":
            return False
        if t.text in _FUNCS or t.text == "sqrt":
            return True
        if t.text in _TEXT_CMDS and _is(self.tok(k + 1), "op", "{") and _is(self.tok(k + 3), "op", "}"):
            return self.tok(k + 2).text in _FUNC_WORDS
        return False

    @staticmethod
    def starts_operand(t: _Tok) -> bool:
        if t.kind in ("num", "name"):
            return True
        if t.kind == "op":
            return t.text in "([{"
        if t.kind == "sym":
            return t.text == "\\{"
        return t.kind == "cmd" and (t.text in _GREEK or t.text in _FUNCS or t.text in _FRACS or t.text in _TEXT_CMDS
                                    or t.text in ("sqrt", "dot", "ddot", "left") or t.text in _SIZES)

    def atom_end(self, k: int) -> int:
        """Where the atom starting at tokens[k] ends, without reading it (for messages)."""
        t = self.tok(k)
        if t.kind == "num":
            return self.degree_sign(k + 1) or k + 1
        j = k
        while _is(self.tok(j), "cmd", "dot", "ddot"):
            j += 1
        t = self.tok(j)
        if t.kind == "name" or (t.kind == "cmd" and t.text in _GREEK):
            j += 1
            if _is(self.tok(j), "op", "_"):
                j += 1
                if _is(self.tok(j), "op", "{"):
                    depth = 0
                    while self.tok(j).kind != "end":
                        depth += {"{": 1, "}": -1}.get(self.tok(j).text, 0) if self.tok(j).kind == "op" else 0
                        j += 1
                        if depth == 0:
                            break
                elif self.tok(j).kind != "end":
                    j += 1
            return j
        return k  # not a simple atom: the message shows "..."

    def atom(self, k: int, more: int = 0) -> int:
        """A symbol: dots, a base (letters, a Greek letter, \\mathrm{...}), a subscript; emits its name,
        with ``more`` dots than are written (the order of a time derivative around it, which checks
        that it is at most an acceleration)."""
        start, col = k, self.tok(k).col
        dots = opened = 0
        while True:
            t = self.tok(k)
            if _is(t, "cmd", "dot", "ddot"):
                dots += 1 if t.text == "dot" else 2
                if dots > 2:
                    raise _fail("at most two dots (\\ddot) are read: a rate or an acceleration", col)
                k += 1
            elif _is(t, "op", "{") and opened < dots:  # \dot{...}, \dot{\dot{...}}
                opened += 1
                k += 1
            else:
                break
        t = self.tok(k)
        if t.kind == "name":
            base, k = t.text, k + 1
        elif t.kind == "cmd" and t.text in _GREEK:
            base, k = _GREEK[t.text], k + 1
        elif t.kind == "cmd" and t.text in _TEXT_CMDS:
            base, k = self.word(k + 1, t.text, t.col)
        else:
            raise _fail(f"\\dot and \\ddot apply to one symbol, as in \\dot\\theta_1; found {_shown(t)}", t.col)
        sub, k = self.subscript(k)
        while opened:
            t = self.tok(k)
            if not _is(t, "op", "}"):
                raise _fail(f"\\dot{{...}} holds one symbol, as in \\dot{{\\theta}}_1; found {_shown(t)}", t.col)
            opened -= 1
            k += 1
            if sub is None:
                sub, k = self.subscript(k)
        if sub is not None and _is(self.tok(k), "op", "_"):
            raise _fail("a symbol has one subscript: write all of it in braces, as in I_{zz2}", self.tok(k).col)
        name = base + (sub or "") + ("", "_dot", "_ddot")[dots + more]
        self.emit(name, "x", col)
        if _is(self.tok(k), "op", "'"):
            raise _fail(f"primes are not read in LaTeX answers: write a rate as \\dot{{{self.source(start, k)}}}",
                        self.tok(k).col)
        return k

    def subscript(self, k: int) -> tuple[str | None, int]:
        """A subscript's text, joined (commas and inner '_' dropped), if tokens[k] is '_'."""
        if not _is(self.tok(k), "op", "_"):
            return None, k
        t = self.tok(k + 1)
        if t.kind in ("num", "name"):
            if len(t.text) > 1:
                raise _fail(f"TeX subscripts only the first character after '_' (x_{t.text} prints as "
                            f"x_{t.text[0]} followed by {t.text[1:]}): write x_{{{t.text}}}", t.col)
            return t.text, k + 2
        if t.kind == "cmd" and t.text in _GREEK:
            return _GREEK[t.text], k + 2
        if not _is(t, "op", "{"):
            raise _fail(f"a subscript is a letter, a digit or {{...}}, as in m_2 or I_{{zz2}}; found {_shown(t)}", t.col)
        j, depth, parts = k + 2, 1, []
        while True:
            t = self.tok(j)
            if t.kind in ("num", "name"):
                parts.append(t.text)
            elif t.kind == "cmd" and t.text in _GREEK:
                parts.append(_GREEK[t.text])
            elif _is(t, "op", "{"):
                depth += 1
                if depth > self.limits.max_depth:
                    raise _fail(f"braces are nested more than {self.limits.max_depth} deep", t.col)
            elif _is(t, "op", "}"):
                depth -= 1
                if depth == 0:
                    break
            elif not (_is(t, "op", ",", "_") or (t.kind == "cmd" and t.text in _TEXT_CMDS)):
                if t.kind == "end":
                    raise _fail(f"the subscript opened at column {self.tok(k + 1).col} is never closed", t.col)
                raise _fail(f"a subscript holds only letters, digits and commas, as in I_{{zz,2}}; found {_shown(t)}",
                            t.col)
            j += 1
        if not parts:
            raise _fail("the subscript is empty", self.tok(k + 1).col)
        return "".join(parts), j + 1


def _join(pieces: list[_Piece]) -> tuple[str, list[int], list[int]]:
    """The plain text of the pieces, with the offset and source column of each piece."""
    text: list[str] = []
    offsets: list[int] = []
    cols: list[int] = []
    size = 0
    prev = None
    for piece in pieces:
        if prev is not None:
            if prev.kind in ("x", ")") and piece.kind in ("x", "f", "("):
                sep = " "  # a product written without an operator
            elif piece.kind == "+-" or prev.kind in ("+-", ","):
                sep = " "
            else:
                sep = ""
            text.append(sep)
            size += len(sep)
        offsets.append(size)
        cols.append(piece.col)
        text.append(piece.text)
        size += len(piece.text)
        prev = piece
    return "".join(text), offsets, cols


class _Cell(NamedTuple):
    plain: str
    offsets: list[int]
    cols: list[int]
    end_col: int
    hints: tuple[tuple[int, int, str], ...] = ()
    derivatives: tuple[tuple[int, str, str], ...] = ()

    def hint(self, col: int | None, resolver: NameResolver) -> tuple[str, int] | None:
        """The message and column that explain an unresolved name at this column as written, if any
        (of the outermost stretch: the derivative \\frac{d\\theta_1}{d\\theta_2} rather than its d\\theta_1)."""
        found = min(((first, message) for first, last, message in self.hints if col is not None and first <= col <= last),
                    default=None, key=lambda hint: hint[0])
        if found is not None:
            return found[1], found[0]
        for at, shown, rate in self.derivatives:
            if at == col:
                rates = sorted(name for name in resolver.symbols if name.endswith("_dot"))
                return (f"'{shown}' reads as {rate}, which is not a symbol of this problem (its rates: "
                        f"{', '.join(rates) or 'none'}): the time derivative of anything else is not evaluated; "
                        "write the result as an expression"), col
        return None

    def column(self, col: int | None) -> int | None:
        """The column as written for a column of the plain text."""
        if col is None:
            return None
        if col > len(self.plain):
            return self.end_col
        return self.cols[max(0, bisect_right(self.offsets, col - 1) - 1)]


def _translate(tokens: list[_Tok], start: int, stop: int, src: str, limits: Limits,
               letters: frozenset = frozenset()) -> _Cell:
    translator = _Translator(tokens, start, stop, src, limits, letters)
    pieces = translator.run()
    plain, offsets, cols = _join(pieces)
    return _Cell(plain, offsets, cols, tokens[stop].col, tuple(translator.hints), tuple(translator.derivatives))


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


def _environment(tokens: list[_Tok], k: int, cmd: str) -> tuple[str, int]:
    """The environment name after \\begin or \\end at tokens[k-1]; returns (name, after)."""
    if not (_is(tokens[k], "op", "{") and tokens[k + 1].kind == "name" and _is(tokens[k + 2], "op", "}")):
        raise _fail(f"expected \\{cmd}{{bmatrix}}", tokens[k - 1].col)
    return tokens[k + 1].text, k + 3


def _matrix(tokens: list[_Tok], start: int, stop: int) -> list[list[tuple[int, int, int]]] | None:
    """The cells (start, stop, column of the separator after it) of a matrix environment that is the
    whole of tokens[start:stop], row by row; None if it is not a matrix."""
    k, close = start, None
    if tokens[k].kind == "cmd" and tokens[k].text in ("left", *_SIZES) and tokens[k + 1].text in ("(", "["):
        close, k = {"(": ")", "[": "]"}[tokens[k + 1].text], k + 2
    if not _is(tokens[k], "cmd", "begin"):
        return None
    begin = tokens[k]
    env, k = _environment(tokens, k + 1, "begin")
    if env in ("vmatrix", "Vmatrix"):
        raise _fail(f"{{{env}}} is a determinant, not a matrix: use bmatrix or pmatrix", begin.col)
    if env not in _MATRICES:
        raise _fail(f"unknown environment {{{env[:40]}}}: a matrix is written as \\begin{{bmatrix}} ... "
                    "\\end{bmatrix} (or pmatrix, matrix)", begin.col)
    if env == "array":  # its column specification, like {cc} or {l|r}
        if not _is(tokens[k], "op", "{"):
            raise _fail("\\begin{array} needs its columns, as in \\begin{array}{cc}", tokens[k].col)
        k += 1
        while tokens[k].kind == "name" or _is(tokens[k], "op", "|"):
            k += 1
        if not _is(tokens[k], "op", "}"):
            raise _fail(f"unexpected {_shown(tokens[k])} in the columns of \\begin{{array}}", tokens[k].col)
        k += 1
    rows: list[list[tuple[int, int, int]]] = [[]]
    cell = k
    while True:
        t = tokens[k]
        if k >= stop:
            raise _fail(f"\\begin{{{env}}} at column {begin.col} is never closed by \\end{{{env}}}", t.col)
        if _is(t, "cmd", "begin"):
            raise _fail("a matrix inside a matrix is not read", t.col)
        if _is(t, "cmd", "end"):
            name, after = _environment(tokens, k + 1, "end")
            if name != env:
                raise _fail(f"\\begin{{{env}}} at column {begin.col} is closed by \\end{{{name[:40]}}}", t.col)
            rows[-1].append((cell, k, t.col))
            k = after
            break
        if _is(t, "op", "&"):
            rows[-1].append((cell, k, t.col))
            cell = k + 1
        elif t.kind == "rows":
            rows[-1].append((cell, k, t.col))
            rows.append([])
            cell = k + 1
        k += 1
    if close is not None:
        if not (tokens[k].kind == "cmd" and tokens[k].text in ("right", *_SIZES) and _is(tokens[k + 1], "op", close)):
            raise _fail(f"expected \\right{close} after \\end{{{env}}}", tokens[k].col)
        k += 2
    if k != stop:
        raise _fail(f"unexpected {_shown(tokens[k])} after \\end{{{env}}}: a matrix is the whole answer", tokens[k].col)
    if len(rows) > 1 and len(rows[-1]) == 1 and rows[-1][0][0] == rows[-1][0][1]:
        rows.pop()  # a '\\' right before \end
    for number, row in enumerate(rows, 1):
        if len(row) != len(rows[0]):
            raise _fail(f"row {number} has {len(row)} entries but row 1 has {len(rows[0])}; all rows must be "
                        "equally long", tokens[row[0][0]].col if row[0][0] < stop else tokens[stop].col)
    return rows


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

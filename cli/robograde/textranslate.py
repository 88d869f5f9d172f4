"""The core grammar of the LaTeX reader: one pass that translates tokens into the plain syntax.

:class:`_Translator` completes the pass, whose parts build on each other in this order:
:mod:`robograde.texpass` (state and helpers), :mod:`robograde.texoperands` (symbols, numbers and
degrees), :mod:`robograde.texrates` (time derivatives), :mod:`robograde.texfunctions` (function
calls), and here the dispatch over tokens (:meth:`_Translator.step`) and the rest of the grammar:
signs and operators (``\\cdot``, ``\\times`` are ``*``), brackets (``( [ \\{``, with ``\\left`` and
``\\right`` or a ``\\big`` size), fractions, powers, roots and Euler's e; every command it does not
know is refused by name (with the hint of :data:`robograde.texcommands._HINTS` where it has one).
:func:`_join` joins the pieces into plain text, and :class:`_Cell` keeps, with that text, the map
back to the columns as written and what to say when a name does not resolve.

Rules:

- braces do not print: a bare ``{...}`` reads as parentheses only where that is what the typeset
  formula shows (one operand inside, or a group standing alone between + and -);
- ``\\frac{a}{b}`` is ``((a)/(b))`` and ``\\sqrt[3]{x}`` is ``(x)^(1/3)``; TeX raises only the
  character after ``^`` (``x^12`` is refused: write ``x^{12}``), and two exponents in a row or a
  subscript after the exponent are refused;
- ``e^{x}`` is ``exp(x)`` unless the problem has a symbol ``e``; a bare ``e`` and ``E`` are not
  Euler's number;
- juxtaposed operands are products, read by safeexpr's implicit-product rules;
- where names cannot be resolved, five spellings get their own explanation instead:
  a derivative ``\\frac{d}{d\\theta_1}`` (not evaluated), a time derivative read as a rate
  the problem does not have (``\\frac{dl_1}{dt}``: the message lists its rates), a ``dt`` under
  what is no differential (``d_1\\theta_2/dt``), the computer notation ``1.5e3`` (write
  ``1.5 \\times 10^{3}``) and a bare ``e`` (write ``\\exp(x)`` or ``e^{x}``).
"""

from __future__ import annotations

from bisect import bisect_right
from typing import NamedTuple

from .names import NameResolver
from .safeexpr import Limits
from .texcommands import (
    _CLOSERS,
    _FRACS,
    _FUNC_WORDS,
    _FUNCS,
    _GREEK,
    _HINTS,
    _NOOPS,
    _OPENERS,
    _SIZES,
    _TEXT_CMDS,
    _TIMES,
)
from .texfunctions import _Functions
from .texpass import _WHAT, _Ctx, _Piece
from .textokens import _fail, _is, _shown, _tight, _Tok

_BARE_E = "'e' is not a symbol of this problem: write the exponential function as \\exp(x) or e^{x}"
_CAPITAL_E = ("'E' is not a symbol of this problem, and in LaTeX it is not Euler's number either: write the "
              "exponential function as \\exp(x) or e^{x}")


class _Translator(_Functions):
    """One pass over tokens[start:stop] (tokens[stop] ends it), emitting plain pieces."""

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

    # - brackets -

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

    # - powers, roots and Euler's e -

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
    """One entry translated (the whole text, or a cell of a matrix): its plain text, where each piece
    of it stands in the plain text and in the LaTeX as written, and the stretches noted for messages."""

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

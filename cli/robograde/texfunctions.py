"""Function calls in the LaTeX reader: ``\\cos\\theta_1`` is ``cos(theta1)``, ``\\sin^2\\theta`` is
``sin(theta)^2``.

Rules:

- a function's argument is ``(...)``, ``\\left(...\\right)`` (or a ``\\big`` size), ``{...}`` or
  exactly one atom (a symbol with its subscript and dots, or a number); an atom followed by
  another operand is ambiguous and refused (``\\sin\\theta_1\\theta_2``), as is a number argument
  followed by an operand (``\\sin 2\\theta``) and a power right after a bare argument
  (``\\sin\\theta^2``); another function ends the argument (``\\cos\\theta_1\\cos\\theta_2``), and so
  do a rate after a symbol (a rate, dotted or a time derivative, is never part of an angle:
  ``\\sin\\theta_2\\dot\\theta_1^2``, ``\\sin\\theta_2\\frac{d\\theta_1}{dt}``) and a gap TeX prints
  (``\\sin\\theta_1\\,\\theta_2``);
- a degree sign after a number argument is part of it: ``\\sin 30^\\circ`` is ``sin(30deg)``; an
  operand after it is ambiguous as after any number argument (``\\sin 30^\\circ \\theta_1``), and a
  degree sign after a symbol is refused (``\\sin 2\\theta^\\circ``: degrees follow a number);
- ``\\sin^2\\theta`` is (sin θ)²: a function's power is a whole number, written before its argument
  (``\\sin^{-1}`` is refused: the inverse or the reciprocal?); a function takes no subscript, and
  ``atan2`` its two arguments in parentheses.
"""

from __future__ import annotations

from .texcommands import _GREEK, _OPENERS, _SIZES, _TEXT_CMDS
from .texrates import _Rates
from .errors import FormulaError
from .textokens import _fail, _glue, _is


class _Functions(_Rates):
    """The pass, reading function calls (:meth:`function`)."""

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
        rate = not number and (self.is_rate(j) or self.bracketed_rate(j))
        if self.starts_operand(nxt) and not self.is_function(j) and not rate and (number or not nxt.space):
            end = self.group_end(j) if _is(nxt, "op", "(") else self.atom_end(j)
            rest = self.source(j, end) or "..."
            both = _glue(arg, rest)
            if end > j and self.degree_sign(end) is not None:  # \sin 2\theta^\circ
                raise _fail(f"degrees follow a number, as in {tex} 30^\\circ; {rest} is a symbol, not a number of "
                            f"degrees: write {tex}({both})", self.tok(end).col)
            raise _fail(f"is the argument of {tex} {arg} or {both}? Write {tex}({arg}){rest} or "
                        f"{tex}({both})", nxt.col)
        return j

    def bracketed_rate(self, j: int) -> bool:
        """Whether tokens[j] opens a parenthesis that holds one rate and nothing else, as in
        \\sin\\theta_2 (\\dot\\theta_2)^2: a rate, bracketed or not, is never part of an angle."""
        if not _is(self.tok(j), "op", "(") or not _is(self.tok(j + 1), "cmd", "dot", "ddot"):
            return False
        try:
            end = self.skip_variable(j + 1, False)
        except FormulaError:
            return False
        return _is(self.tok(end), "op", ")")

    def group_end(self, j: int) -> int:
        """Where the parenthesis opened at tokens[j] closes (after its ')'), for messages; the end of
        the formula when it never does."""
        depth, k = 0, j
        while self.tok(k).kind != "end":
            if _is(self.tok(k), "op", "("):
                depth += 1
            elif _is(self.tok(k), "op", ")"):
                depth -= 1
                if depth == 0:
                    return k + 1
            k += 1
        return k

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

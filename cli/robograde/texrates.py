"""Time derivatives in the LaTeX reader, read as rates: ``\\frac{d\\theta_1}{dt}`` is ``theta1_dot``.

Rules:

- the time derivative of one symbol is read as its rate, the name ``\\dot`` makes:
  ``\\frac{d\\theta_1}{dt}``, ``d\\theta_1/dt``, ``\\frac{d}{dt}\\theta_1`` -> ``theta1_dot``,
  ``\\frac{d^2\\theta_1}{dt^2}`` -> ``theta1_ddot`` (also with ``\\mathrm{d}``, ``dq_1``,
  ``\\theta_1(t)``, and ``\\frac{d}{dt}`` before ``(\\theta_1)``); the orders of d and dt must agree,
  and what it reads is at most an acceleration (``\\frac{d}{dt}\\dot\\theta_1`` is ``theta1_ddot``);
- a d with a subscript (``d_2``) is a symbol, never a differential; where the problem has a
  symbol d (or D), every such derivative is refused as ambiguous (write ``\\dot\\theta_1``), and so
  is ``\\frac{d}{dt}`` before a product or a power (``\\frac{d}{dt}\\theta_1 l_1``), and a derivative
  written with '/' or the operator d/dt right after a '/'; the derivative of anything but one
  symbol is not evaluated;
- a rate, dotted or a time derivative, is never part of an angle: :meth:`_Rates.is_rate` ends a
  function's bare argument (:mod:`robograde.texfunctions`);
- what looks like part of a time derivative but is none is noted, to be explained should its names
  not resolve: a differential that no dt divides (``d\\theta_1``: no rate) and a ``dt`` under what is
  no differential (``d_1\\theta_2/dt``). A derivative is explained by the reading of the fraction
  (:mod:`robograde.textranslate`), and a rate the problem does not have by
  :meth:`robograde.textranslate._Cell.hint`, which lists the problem's rates.
"""

from __future__ import annotations

import re

from .texcommands import _FRACS, _GREEK, _HINTS, _TEXT_CMDS
from .texoperands import _Operands
from .textokens import _fail, _glue, _is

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


class _Rates(_Operands):
    """The pass, reading time derivatives as rates (:meth:`derivative`)."""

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
        elif applied and _is(self.tok(j), "op", "^"):  # d/dt (theta_1)^2 reads as the derivative of the square
            raise _fail(f"'{shown}^...' is ambiguous: write {rate}^2 for the square of the rate; the derivative of a "
                        "power is not evaluated, write it worked out", self.tok(j).col)
        self.operand_start()
        first = len(self.out)
        self.variable(var, order, word)
        self.out[first] = self.out[first]._replace(col=col)  # an unknown name is reported at the derivative
        self.derivatives.append((col, shown, rate))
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

    def starts_symbol(self, k: int) -> bool:
        t = self.tok(k)
        return t.kind == "name" or (t.kind == "cmd" and (t.text in _GREEK or t.text in ("dot", "ddot") or (
            t.text in _TEXT_CMDS and not self.is_function(k))))

    # - the parts of a derivative: d, d\theta_1, dq_1, dt, orders -

    def d_word(self, k: int) -> bool:
        """Whether tokens[k] is a differential written as one word, d and one letter: dx, dq (of dq_1)."""
        t = self.tok(k)
        return t.kind == "name" and len(t.text) == 2 and t.text[0] == "d" and t.text[1].isalpha() and t.text != "dt"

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

    def differential(self, k: int, variable: bool) -> bool:
        """Whether tokens[k] starts a differential: d (or \\mathrm{d}) followed, when ``variable``, by
        the variable, as in d\\theta_1, dt, \\mathrm{d}t; or dt, dx... written as one word."""
        t = self.tok(k)
        if t.kind == "name" and t.text[0] == "d" and len(t.text) > 1 and t.text[1:].isalpha():
            return True
        j = self.lone_d(k)
        if j is None:
            return False  # no d, or d_1: a symbol
        n = self.tok(j)
        return not variable or n.kind == "name" or (n.kind == "cmd" and (n.text in _GREEK or n.text in ("dot", "ddot")
                                                                          or n.text in _TEXT_CMDS))

    # - what looks like part of a derivative but is none, noted for messages -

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

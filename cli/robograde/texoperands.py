"""The operands of the LaTeX reader: symbols with their subscripts and dots, and numbers with
their degree sign.

Rules:

- a subscript is joined to its symbol, commas and inner ``_`` dropped: ``m_2`` -> ``m2``,
  ``I_{zz,2}`` -> ``Izz2``, ``\\theta_{1}`` -> ``theta1``; TeX's one-token subscripts are kept
  honest: ``c_12`` (TeX prints c₁2) is refused; a symbol has one subscript;
- ``\\dot``/``\\ddot`` make the rate names: ``\\dot\\theta_1``, ``\\dot{\\theta}_1``,
  ``\\dot{\\theta_1}`` -> ``theta1_dot``; at most two dots; primes are refused (write a rate with
  ``\\dot``);
- ``\\mathrm{...}`` (and the other text commands) holds only letters and digits: ``\\mathrm{m}_2``
  is ``m2``;
- a degree sign (``^\\circ``, ``^{\\circ}``, ``\\degree``, ``°``) belongs to the number before it:
  ``30^\\circ`` is the plain ``30deg``; after anything but a number it is refused (degrees follow
  a number), and so are a second one and minutes of arc (``30^\\circ 15'``).

The look-ahead helpers the other parts use to decide where an operand or a bare argument ends
(:meth:`_Operands.starts_operand`, :meth:`_Operands.is_function`, :meth:`_Operands.atom_end`) are
here too; they read nothing.
"""

from __future__ import annotations

from .texcommands import _FRACS, _FUNC_WORDS, _FUNCS, _GREEK, _SIZES, _TEXT_CMDS
from .texpass import _Pass
from .textokens import _fail, _is, _shown, _Tok


class _Operands(_Pass):
    """The pass, reading symbols (:meth:`atom`) and numbers' degree signs (:meth:`degrees`)."""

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
        digit = self.tok(k)
        if (sub is None and digit.kind == "num" and digit.text.isdigit() and not digit.space
                and self.tok(k - 1).kind == "cmd" and self.tok(k - 1).text in _GREEK and base != "pi"):
            greek = self.tok(k - 1).text  # \theta1 prints as θ1: a subscript meant, or a product?
            raise _fail(f"'\\{greek}{digit.text}' is ambiguous: write \\{greek}_{digit.text} for the symbol "
                        f"{base}{digit.text}, or {digit.text}\\{greek} for the product", digit.col)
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

    # - degrees: 30^\circ, 30\degree, 30° -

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

    # - looking ahead: where an operand starts and ends -

    @staticmethod
    def starts_operand(t: _Tok) -> bool:
        """Whether the token t can start an operand (a number, a symbol, a bracket, a function, a
        fraction, a root): after a bare argument, it would be part of a product."""
        if t.kind in ("num", "name"):
            return True
        if t.kind == "op":
            return t.text in "([{"
        if t.kind == "sym":
            return t.text == "\\{"
        return t.kind == "cmd" and (t.text in _GREEK or t.text in _FUNCS or t.text in _FRACS or t.text in _TEXT_CMDS
                                    or t.text in ("sqrt", "dot", "ddot", "left") or t.text in _SIZES)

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

    def atom_end(self, k: int) -> int:
        """Where the atom starting at tokens[k] ends, without reading it (for messages)."""
        t = self.tok(k)
        if t.kind == "num":
            return self.degree_sign(k + 1) or k + 1
        j = k
        while _is(self.tok(j), "cmd", "dot", "ddot"):
            j += 1
        t = self.tok(j)
        braced = t.kind == "cmd" and t.text in _TEXT_CMDS and _is(self.tok(j + 1), "op", "{")
        if t.kind == "name" or (t.kind == "cmd" and t.text in _GREEK) or braced:
            j += 1
            if braced:  # \mathrm{m}: through its closing brace
                while self.tok(j).kind != "end" and not _is(self.tok(j), "op", "}"):
                    j += 1
                j += self.tok(j).kind != "end"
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

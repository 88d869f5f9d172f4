"""The lexical layer of the LaTeX reader (:mod:`robograde.texinput`): LaTeX split into tokens,
and LaTeX quoted in messages.

One regular expression splits the text, left to right, into commands (``\\frac``, kept without
the backslash), control symbols (``\\{``), the row break ``\\\\``, numbers, names (a letter and the
letters and digits after it), operators, the degree sign ``°``, and any other character, which is
refused by name. Each token carries the 1-based column where it starts in the text as written,
which every error message gives. Rules it implements:

- the text is bounded in length and in tokens (:class:`robograde.safeexpr.Limits`), before
  anything is translated;
- a command whose backslash a double-quoted YAML string ate (``"\\theta"`` is a TAB and ``heta``)
  is refused with the advice to quote LaTeX in single quotes;
- plain spaces, which TeX ignores in math mode, make no token and do not decide where an argument
  ends (``\\sin\\theta_1 \\theta_2`` is refused exactly as ``\\sin\\theta_1\\theta_2``); a token only
  records whether a gap TeX prints (``\\,``, ``\\;``, ``\\quad``, ``~``; not the negative ``\\!``)
  comes right before it; only inside a run of letters and digits do spaces still count, as in the
  plain syntax (``gl_1`` is one name, ``g l_1`` a product);
- messages quote the formula without the spaces TeX ignores (:func:`_tight`), and put a space
  between two quoted pieces only where the first would otherwise take in the second
  (:func:`_glue`).
"""

from __future__ import annotations

import re
from typing import NamedTuple

from .errors import FormulaError
from .safeexpr import Limits
from .texcommands import _KNOWN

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


def _fail(message: str, col: int | None) -> FormulaError:
    return FormulaError(message, column=col)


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

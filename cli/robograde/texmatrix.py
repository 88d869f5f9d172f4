"""Matrix answers in LaTeX: a matrix environment that is the whole answer, split into its cells.

Rules:

- a matrix is ``\\begin{bmatrix} a & b \\\\ c & d \\end{bmatrix}`` (or ``pmatrix``, ``Bmatrix``,
  ``matrix``, ``smallmatrix``, or ``array`` with its column specification such as ``{cc}``), alone
  or inside ``\\left(``/``\\left[`` ... ``\\right)``/``\\right]``, and it is the whole answer: nothing
  may stand after its ``\\end``, and a matrix inside a matrix is not read;
- ``vmatrix`` and ``Vmatrix`` are determinants and refused; so is any other environment;
- ``&`` separates the entries of a row and ``\\\\`` the rows (one ``\\\\`` right before ``\\end`` is
  allowed); all rows must be equally long.

Only the layout is read here: each cell is translated on its own by
:func:`robograde.texinput.read_latex_answer`, whose errors name the row and the entry.
"""

from __future__ import annotations

from .texcommands import _MATRICES, _SIZES
from .textokens import _fail, _is, _shown, _Tok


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

"""The problem sheet: what students receive, as Markdown, HTML or LaTeX (``robograde sheet``).

A sheet has the problem's title and description, the DH table (with Craig's column names:
alpha_{i-1}, a_{i-1}, d_i, theta_i for the modified convention, alpha_i, a_i, d_i, theta_i
for the standard one), the parameters (descriptions, sample ranges, the values the drawing
uses), the links' masses, centres of mass and inertias, gravity, the tool point, a
drawing of the arm (:mod:`robograde.draw`) and the numbered questions with their answer
keys, shapes and points. Joints, links, frames and questions are numbered from 1 (frames
from {0}), as in Craig.

The sheet is built once as format-neutral blocks of inline pieces (:class:`Text` is prose
that is escaped for the format, :class:`Math` an expression, :class:`Code` an identifier,
:class:`Raw` our own markup per format), then written by one renderer per format. Every
string that comes from the problem file goes through a :class:`Text` or :class:`Code`
piece, so it is escaped for the format it lands in:

- Markdown: a backslash before each character Markdown would read as markup where it stands
  (:func:`robograde.escape.markdown`: ``<``, ``[``, ``$``... anywhere, ``# x`` only opening a
  line), nothing else, so ``craig-6.7`` reads as written; the picture is a PNG
  written beside the sheet (``-o sheet.md`` writes ``sheet.png``) and linked.
- HTML: :func:`html.escape`; the picture is embedded as a PNG data URI, so the file
  is self-contained.
- LaTeX: a complete document (amsmath, graphicx, booktabs) in plain ASCII: TeX's special
  characters become their commands (``\\$``, ``\\textbackslash{}``), Greek letters and common
  symbols their math forms, accented letters TeX accents, and any other character its
  code point in brackets, so every problem compiles with pdflatex. The picture is a PDF
  written beside it (``-o sheet.tex`` writes ``sheet-arm.pdf``) and included.
"""

from __future__ import annotations

import base64
import html
import os
import re
import unicodedata
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Sequence
from urllib.parse import quote

import sympy as sp

from .draw import DrawingValues, drawing_bytes, drawing_values, joint_value_text, number_text, save_drawing
from .engine import expected_shape
from .errors import OutputError
from .escape import code_span, markdown, printable
from .exprs import as_expr
from .report import decimals, describe, entry_text
from .solving import written_decimals
from .spec import ProblemSpec

if TYPE_CHECKING:
    from .variants import Variant

__all__ = ["SHEET_FORMATS", "Sheet", "make_sheet", "render_sheet", "sheet_blocks", "latex_text", "markdown_text"]

#: Formats of ``robograde sheet``, and the file extensions that choose them.
SHEET_FORMATS = ("md", "html", "latex")
_BY_SUFFIX = {".md": "md", ".markdown": "md", ".html": "html", ".htm": "html", ".tex": "latex"}


# --------------------------------------------------------------------------- inline pieces and blocks


@dataclass(frozen=True)
class Text:
    """Prose (from the problem file or ours), escaped for the format."""

    text: str


@dataclass(frozen=True)
class Code:
    """An identifier shown literally in a monospace font (a question id), escaped for the format."""

    text: str


@dataclass(frozen=True)
class Math:
    """An expression; ``angle`` writes its multiples of pi as degrees (``theta2 - 90°``)."""

    expr: sp.Basic
    angle: bool = False


@dataclass(frozen=True)
class Raw:
    """Markup of our own, one version per format (never text from the problem file)."""

    md: str
    html: str
    latex: str


def _pieces(parts) -> tuple:
    return tuple(Text(p) if isinstance(p, str) else p for p in parts)


def raw(md: str, latex: str, html_text: str | None = None) -> Raw:
    return Raw(md, md if html_text is None else html_text, latex)


@dataclass(frozen=True)
class Heading:
    level: int
    inline: tuple


@dataclass(frozen=True)
class Para:
    inline: tuple


@dataclass(frozen=True)
class Table:
    headers: tuple
    rows: tuple
    latex_columns: str


@dataclass(frozen=True)
class Figure:
    caption: tuple
    alt: str


@dataclass(frozen=True)
class Numbered:
    items: tuple


# --------------------------------------------------------------------------- the content


def _sub(base: str, sub: str, latex: str) -> Raw:
    """A symbol with a subscript: α_{i−1} in each format."""
    return raw(f"{base}<sub>{sub}</sub>", f"${latex}$")


def _frame(i) -> Raw:
    return raw(f"{{{i}}}", f"$\\{{{i}\\}}$")


def _points(value: float) -> str:
    return f"{value:g} point{'' if value == 1 else 's'}"


def _value_origin(problem: ProblemSpec, name: str, origin: str, *, short: bool = False) -> str:
    if origin == "--pose":
        return "given"
    if short:
        return "sample midpoint" if origin == "sample midpoint" else origin
    if origin == "sample midpoint":
        lo, hi = next(p.sample for p in problem.robot.parameters if p.name == name)
        return f"midpoint of its sample range [{number_text(lo)}, {number_text(hi)}]"
    if origin.startswith("varies per student"):
        lo, hi = next(p.vary.span() for p in problem.robot.parameters if p.name == name)
        return f"varies per student, from {number_text(lo)} to {number_text(hi)}: the middle"
    return f"no sample range: {origin.rsplit(' ', 1)[-1]}"


def _shown(text: str) -> sp.Symbol:
    """A number already written as text (``30°``, ``0.15``), carried as a symbol so that it prints as it is."""
    return sp.Symbol(text)


def _vector(exprs: Sequence) -> sp.Basic:
    return sp.Tuple(*exprs)


def _inertia(matrix: sp.ImmutableMatrix):
    if all(e == 0 for e in matrix):
        return (Math(sp.Integer(0)), " (point mass)")
    if all(matrix[r, c] == 0 for r in range(3) for c in range(3) if r != c):
        diag = sp.Function("diag")(*(matrix[k, k] for k in range(3)))
        return (Math(diag),)
    return (Math(sp.Matrix(matrix)),)


def sheet_blocks(problem: ProblemSpec, values: DrawingValues, version: Variant | None = None) -> list:
    """The sheet's content as format-neutral blocks (``version``: whose version of a varied problem it is)."""
    robot = problem.robot
    n = robot.dof
    modified = robot.convention == "modified"
    blocks: list = [Heading(1, _pieces([problem.title or problem.id]))]
    blocks.append(Para(_pieces(["Problem ", Code(problem.id), "."])))
    if version is not None and version.values:
        shown = []
        for k, (name, text) in enumerate(version.shown):
            shown += [", " if k else "", Math(sp.Eq(sp.Symbol(name), _shown(text)))]
        blocks.append(Para(_pieces([f"The version of student {version.student}: ", *shown, "."])))
    for paragraph in re.split(r"\n\s*\n", problem.description.strip()):
        if paragraph.strip():
            blocks.append(Para(_pieces([" ".join(line.strip() for line in paragraph.splitlines())])))

    # the DH table
    blocks.append(Heading(2, _pieces(["The manipulator"])))
    if modified:
        blocks.append(Para(_pieces([
            f"A serial arm of {n} joint{'s' if n != 1 else ''} in Craig's modified DH convention: row i gives ",
            _sub("α", "i−1", r"\alpha_{i-1}"), ", ", _sub("a", "i−1", "a_{i-1}"), ", ",
            _sub("d", "i", "d_i"), ", ", _sub("θ", "i", r"\theta_i"), " and ",
            raw("<sup>i−1</sup>T<sub>i</sub> = R<sub>X</sub>(α<sub>i−1</sub>) D<sub>X</sub>(a<sub>i−1</sub>) "
                "R<sub>Z</sub>(θ<sub>i</sub>) D<sub>Z</sub>(d<sub>i</sub>)",
                r"${}^{i-1}T_i = R_X(\alpha_{i-1})\, D_X(a_{i-1})\, R_Z(\theta_i)\, D_Z(d_i)$"),
            " (Craig eq. 3.6). Joint i turns about (or slides along) ", _sub("Z", "i", "Z_i"),
            "; frame {i} is attached to link i, {0} is the base frame.",
        ])))
        headers = (_pieces(["i"]), (_sub("α", "i−1", r"\alpha_{i-1}"),), (_sub("a", "i−1", "a_{i-1}"),),
                   (_sub("d", "i", "d_i"),), (_sub("θ", "i", r"\theta_i"),), _pieces(["joint"]))
    else:
        blocks.append(Para(_pieces([
            f"A serial arm of {n} joint{'s' if n != 1 else ''} in the standard DH convention: row i gives ",
            _sub("α", "i", r"\alpha_i"), ", ", _sub("a", "i", "a_i"), ", ", _sub("d", "i", "d_i"), ", ",
            _sub("θ", "i", r"\theta_i"), " and ",
            raw("<sup>i−1</sup>T<sub>i</sub> = R<sub>Z</sub>(θ<sub>i</sub>) D<sub>Z</sub>(d<sub>i</sub>) "
                "D<sub>X</sub>(a<sub>i</sub>) R<sub>X</sub>(α<sub>i</sub>)",
                r"${}^{i-1}T_i = R_Z(\theta_i)\, D_Z(d_i)\, D_X(a_i)\, R_X(\alpha_i)$"),
            ". Joint i turns about (or slides along) ", _sub("Z", "i−1", "Z_{i-1}"),
            "; frame {i} sits at the far end of link i, {0} is the base frame.",
        ])))
        headers = (_pieces(["i"]), (_sub("α", "i", r"\alpha_i"),), (_sub("a", "i", "a_i"),),
                   (_sub("d", "i", "d_i"),), (_sub("θ", "i", r"\theta_i"),), _pieces(["joint"]))
    rows = []
    for j in robot.joints:
        rows.append((
            _pieces([str(j.index)]), (Math(j.alpha, angle=True),), (Math(j.a),), (Math(j.d),),
            (Math(j.theta, angle=True),), _pieces([f"{j.type} (", Math(j.q), ")"]),
        ))
    blocks.append(Table(headers, tuple(rows), "cccccl"))

    # parameters
    drawn = {name: (value, origin) for name, value, origin in values.parameters}
    if robot.parameters:
        blocks.append(Heading(2, _pieces(["Parameters"])))
        rows = []
        for p in robot.parameters:
            if p.vary is not None:  # a number of each student's own (their sheet: --student ID)
                low, high = p.vary.span()
                sample = f"varies per student: {number_text(low)} to {number_text(high)}"
            else:
                sample = f"[{number_text(p.sample[0])}, {number_text(p.sample[1])}]" if p.sample else "—"
            if p.name in drawn:
                value, origin = drawn[p.name]
                used = _pieces([Math(_shown(number_text(value))), f" ({_value_origin(problem, p.name, origin, short=True)})"])
            else:
                used = _pieces(["—"])
            rows.append((
                (Math(p.symbol),), _pieces([p.description or "—"]), _pieces(["positive" if p.positive else "real"]),
                _pieces([sample]), used,
            ))
        headers = tuple(_pieces([h]) for h in ("symbol", "description", "sign", "sample range", "value in the drawing"))
        blocks.append(Table(headers, tuple(rows), "lp{3.3cm}lll"))

    # links
    blocks.append(Heading(2, _pieces(["Links"])))
    blocks.append(Para(_pieces([
        "Link i has mass ", _sub("m", "i", "m_i"), ", its centre of mass at ",
        raw("<sup>i</sup>P<sub>C<sub>i</sub></sub>", r"${}^{i}P_{C_i}$"),
        " in frame {i} and the inertia tensor ",
        raw("<sup>C<sub>i</sub></sup>I<sub>i</sub>", r"${}^{C_i}I_i$"),
        " about its centre of mass, with axes parallel to frame {i}.",
    ])))
    rows = []
    for link in robot.links:
        rows.append((_pieces([str(link.index)]), (Math(link.mass),), (Math(_vector(link.com)),), _pieces(_inertia(link.inertia))))
    blocks.append(Table(
        (_pieces(["i"]), (_sub("m", "i", "m_i"),), (raw("<sup>i</sup>P<sub>C<sub>i</sub></sub>", r"${}^{i}P_{C_i}$"),),
         (raw("<sup>C<sub>i</sub></sup>I<sub>i</sub>", r"${}^{C_i}I_i$"),)),
        tuple(rows), "clll",
    ))
    if any(g != 0 for g in robot.gravity):
        blocks.append(Para(_pieces(["Gravity in frame {0}: ", raw("<sup>0</sup>g", "${}^{0}g$"), " = ",
                                    Math(_vector(robot.gravity)), "."])))
    else:
        blocks.append(Para(_pieces(["No gravity."])))
    if any(c != 0 for c in robot.tool):
        blocks.append(Para(_pieces([
            "Tool point in frame ", _frame(n), ": ",
            raw(f"<sup>{n}</sup>P<sub>T</sub>", f"${{}}^{{{n}}}P_T$"), " = ", Math(_vector(robot.tool)), ".",
        ])))
    else:
        blocks.append(Para(_pieces(["Tool point: the origin of frame ", _frame(n), "."])))
    for name, expr in robot.trajectory:
        blocks.append(Para(_pieces(["Prescribed motion: ", Math(sp.Eq(sp.Function(name)(sp.Symbol("t")), expr)), "."])))

    # the drawing
    pose = []
    for k, (name, value, revolute) in enumerate(values.joints):
        pose += [", " if k else "", Math(sp.Eq(sp.Symbol(name), _shown(joint_value_text(value, revolute))))]
    caption = ["The arm at ", *pose, " (the zero pose)" if values.zero_pose else ""]
    if values.parameters:
        caption.append(", drawn with ")
        for k, (name, value, origin) in enumerate(values.parameters):
            caption += [", " if k else "", Math(sp.Eq(sp.Symbol(name), _shown(number_text(value)))),
                        f" ({_value_origin(problem, name, origin)})"]
    caption.append(f". Frames {{0}} to {{{n}}} are drawn with their X axes (red) and Z axes (blue); links join "
                   "successive frame origins, dashed lines are revolute joint axes, dotted lines prismatic "
                   "ones, and the star is the tool point.")
    blocks.append(Heading(2, _pieces(["Drawing"])))
    blocks.append(Figure(_pieces(caption), "drawing of the arm with its frames"))

    # the questions
    blocks.append(Heading(2, _pieces(["Questions"])))
    items = []
    for q in problem.questions:
        r, c = expected_shape(robot, q)
        items.append(_pieces([describe(q), raw(" — ", " --- "), "answer ", Code(q.id), " ",
                              raw(f"({r}×{c})", f"(${r}\\times {c}$)"), f", {_points(q.points)}."]))
    blocks.append(Numbered(tuple(items)))
    total = sum(q.points for q in problem.questions)
    blocks.append(Para(_pieces([f"Total: {_points(total)}."])))
    return blocks


# --------------------------------------------------------------------------- expressions


def _split_angle(expr: sp.Basic) -> tuple[sp.Basic, sp.Basic | None]:
    """expr -> (the part with symbols, its constant offset in degrees, or None when not a multiple of pi)."""
    expr = as_expr(expr)
    const = sp.Add(*(t for t in sp.Add.make_args(expr) if t.is_number))
    rest = sp.expand(expr - const) if const != 0 else expr
    if const == 0:
        return expr, None
    ratio = sp.nsimplify(const / sp.pi) if const.has(sp.pi) else None
    if ratio is None or not ratio.is_Rational:
        return expr, None
    return rest, ratio * 180


def _degrees_text(deg: sp.Basic) -> str:
    value = float(abs(deg))
    return number_text(value)


def _plain(expr: sp.Basic, written: frozenset = frozenset()) -> str:
    """An expression as plain text; a problem written with decimals (``written``,
    :func:`~robograde.solving.written_decimals`) shows its numbers as decimals (0.35, not 7/20)."""
    if isinstance(expr, sp.Tuple):
        return "(" + ", ".join(_plain(e, written) for e in expr) + ")"
    if isinstance(expr, sp.MatrixBase):
        return "[" + ", ".join("[" + ", ".join(_plain(e, written) for e in expr.row(r)) + "]" for r in range(expr.rows)) + "]"
    if isinstance(expr, sp.Eq):
        return f"{_plain(expr.lhs, written)} = {_plain(expr.rhs, written)}"
    if isinstance(expr, sp.Symbol):
        return expr.name
    if isinstance(expr, sp.Function) and expr.func.__name__ == "diag":
        return "diag(" + ", ".join(_plain(a, written) for a in expr.args) + ")"
    return entry_text(expr, written).replace("**", "^")


def _plain_angle(expr: sp.Basic, written: frozenset = frozenset()) -> str:
    rest, deg = _split_angle(expr)
    if deg is None:
        return _plain(expr, written)
    if rest == 0:
        return f"{'-' if deg < 0 else ''}{_degrees_text(deg)}°"
    return f"{_plain(rest, written)} {'-' if deg < 0 else '+'} {_degrees_text(deg)}°"


def _latex(expr: sp.Basic, written: frozenset = frozenset()) -> str:
    if isinstance(expr, sp.Tuple):
        return r"\left(" + ", ".join(_latex(e, written) for e in expr) + r"\right)"
    if isinstance(expr, sp.Eq):
        return f"{_latex(expr.lhs, written)} = {_latex(expr.rhs, written)}"
    if isinstance(expr, sp.Symbol) and not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", expr.name):
        return _latex_value(expr.name)  # a number with a unit written as a symbol (30°)
    if isinstance(expr, sp.Function) and expr.func.__name__ == "diag":
        return r"\operatorname{diag}\left(" + ", ".join(_latex(a, written) for a in expr.args) + r"\right)"
    return sp.latex(decimals(expr, written))


def _latex_value(text: str) -> str:
    return text.replace("°", r"^\circ")


def _latex_angle(expr: sp.Basic, written: frozenset = frozenset()) -> str:
    rest, deg = _split_angle(expr)
    if deg is None:
        return _latex(expr, written)
    if rest == 0:
        return f"{'-' if deg < 0 else ''}{_degrees_text(deg)}^\\circ"
    return f"{_latex(rest, written)} {'-' if deg < 0 else '+'} {_degrees_text(deg)}^\\circ"


# --------------------------------------------------------------------------- escaping


def markdown_text(text: str, *, line_start: bool = True) -> str:
    """Problem text for Markdown: :func:`robograde.escape.markdown` (``line_start``: the text may
    open a line, a list item or a table cell, where ``# x`` or ``- x`` would be read as markup)."""
    return markdown(text, line_start=line_start)


_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "&": r"\&", "#": r"\#", "_": r"\_",
    "%": r"\%", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "<": r"\textless{}", ">": r"\textgreater{}",
    "|": r"\textbar{}", "[": "{[}", "]": "{]}", "\t": " ", "\n": " ",
}
_GREEK = {
    "α": "alpha", "β": "beta", "γ": "gamma", "δ": "delta", "ε": "epsilon", "ζ": "zeta", "η": "eta", "θ": "theta",
    "ι": "iota", "κ": "kappa", "λ": "lambda", "μ": "mu", "ν": "nu", "ξ": "xi", "π": "pi", "ρ": "rho", "σ": "sigma",
    "ς": "varsigma", "τ": "tau", "υ": "upsilon", "φ": "phi", "χ": "chi", "ψ": "psi", "ω": "omega",
    "Γ": "Gamma", "Δ": "Delta", "Θ": "Theta", "Λ": "Lambda", "Ξ": "Xi", "Π": "Pi", "Σ": "Sigma", "Υ": "Upsilon",
    "Φ": "Phi", "Ψ": "Psi", "Ω": "Omega",
}
_LATEX_UNICODE = {
    **{ch: f"\\ensuremath{{\\{name}}}" for ch, name in _GREEK.items()},
    "°": r"\ensuremath{^\circ}", "×": r"\ensuremath{\times}", "·": r"\ensuremath{\cdot}", "−": r"\ensuremath{-}",
    "±": r"\ensuremath{\pm}", "¹": r"\ensuremath{^1}", "²": r"\ensuremath{^2}", "³": r"\ensuremath{^3}",
    "→": r"\ensuremath{\rightarrow}", "←": r"\ensuremath{\leftarrow}", "≤": r"\ensuremath{\leq}", "≥": r"\ensuremath{\geq}",
    "≈": r"\ensuremath{\approx}", "≠": r"\ensuremath{\neq}", "∞": r"\ensuremath{\infty}", "√": r"\ensuremath{\surd}",
    "–": "--", "—": "---", "‘": "`", "’": "'", "“": "``", "”": "''", "…": r"\ldots{}", "\u00a0": "~",
    "ß": r"\ss{}", "æ": r"\ae{}", "Æ": r"\AE{}", "ø": r"\o{}", "Ø": r"\O{}", "œ": r"\oe{}", "Œ": r"\OE{}",
    "ł": r"\l{}", "Ł": r"\L{}", "ı": r"\i{}", "§": r"\S{}", "¶": r"\P{}", "©": r"\copyright{}", "£": r"\pounds{}",
}
#: TeX accents (all available in the default OT1 encoding) for the combining marks of decomposed letters.
_ACCENTS = {"\u0301": "'", "\u0300": "`", "\u0302": "^", "\u0308": '"', "\u0303": "~", "\u0327": "c",
            "\u030c": "v", "\u030a": "r", "\u0304": "=", "\u0306": "u", "\u030b": "H", "\u0307": "."}


def _latex_char(ch: str) -> str:
    if ch in _LATEX_SPECIAL:
        return _LATEX_SPECIAL[ch]
    if " " <= ch <= "~":
        return ch
    if ch in _LATEX_UNICODE:
        return _LATEX_UNICODE[ch]
    parts = unicodedata.normalize("NFD", ch)
    if len(parts) >= 2 and parts[0].isascii() and parts[0].isalpha() and all(m in _ACCENTS for m in parts[1:]):
        out = "\\i" if parts[0] == "i" else parts[0]
        for mark in parts[1:]:
            cmd = _ACCENTS[mark]
            out = f"\\{cmd}{{{out}}}" if cmd.isalpha() else f"{{\\{cmd}{{{out}}}}}"
        return out
    return f"\\texttt{{[U+{ord(ch):04X}]}}"  # no glyph in pdflatex's default fonts: show the code point


def latex_text(text: str) -> str:
    """Any text as LaTeX that typesets it literally: plain ASCII, every special character escaped."""
    return "".join(_latex_char(ch) for ch in str(text))


# --------------------------------------------------------------------------- renderers


class _Renderer:
    """A renderer's numbers: ``written``, the decimals the problem is written with (its numbers print as decimals)."""

    def __init__(self, written: frozenset = frozenset()):
        self.written = written

    def plain(self, p: Math) -> str:
        return _plain_angle(p.expr, self.written) if p.angle else _plain(p.expr, self.written)


class _Markdown(_Renderer):
    def inline(self, pieces) -> str:
        out = []
        for p in pieces:
            if isinstance(p, Text):
                out.append(markdown_text(p.text, line_start=not out))  # only the first piece can open a block
            elif isinstance(p, Code):
                out.append(_code_md(p.text))
            elif isinstance(p, Math):
                out.append(_code_md(self.plain(p)))
            else:
                out.append(p.md)
        return "".join(out)

    def render(self, blocks, picture: str) -> str:
        lines: list[str] = []
        for b in blocks:
            if isinstance(b, Heading):
                lines += ["#" * b.level + " " + self.inline(b.inline), ""]
            elif isinstance(b, Para):
                lines += [self.inline(b.inline), ""]
            elif isinstance(b, Table):
                lines.append("| " + " | ".join(self.inline(h) for h in b.headers) + " |")
                lines.append("|" + "|".join(" --- " for _ in b.headers) + "|")
                lines += ["| " + " | ".join(self.inline(c) for c in row) + " |" for row in b.rows]
                lines.append("")
            elif isinstance(b, Figure):
                lines += [f"![{markdown_text(b.alt)}]({quote(picture)})", "", self.inline(b.caption), ""]
            elif isinstance(b, Numbered):
                lines += [f"{k}. {self.inline(item)}" for k, item in enumerate(b.items, start=1)]
                lines.append("")
        return "\n".join(lines).rstrip("\n") + "\n"


def _code_md(text: str) -> str:
    return code_span(text)


class _Html(_Renderer):
    def inline(self, pieces) -> str:
        out = []
        for p in pieces:
            if isinstance(p, Text):
                out.append(html.escape(printable(p.text)))
            elif isinstance(p, Code):
                out.append(f"<code>{html.escape(printable(p.text))}</code>")
            elif isinstance(p, Math):
                out.append(f"<code>{html.escape(self.plain(p))}</code>")
            else:
                out.append(p.html)
        return "".join(out)

    def render(self, blocks, picture: str, title: str) -> str:
        body: list[str] = []
        for b in blocks:
            if isinstance(b, Heading):
                body.append(f"<h{b.level}>{self.inline(b.inline)}</h{b.level}>")
            elif isinstance(b, Para):
                body.append(f"<p>{self.inline(b.inline)}</p>")
            elif isinstance(b, Table):
                body.append("<table>")
                body.append("<thead><tr>" + "".join(f"<th>{self.inline(h)}</th>" for h in b.headers) + "</tr></thead>")
                body.append("<tbody>")
                body += ["<tr>" + "".join(f"<td>{self.inline(c)}</td>" for c in row) + "</tr>" for row in b.rows]
                body.append("</tbody></table>")
            elif isinstance(b, Figure):
                body.append(f'<figure><img src="{picture}" alt="{html.escape(b.alt)}">'
                            f"<figcaption>{self.inline(b.caption)}</figcaption></figure>")
            elif isinstance(b, Numbered):
                body.append("<ol>" + "".join(f"<li>{self.inline(item)}</li>" for item in b.items) + "</ol>")
        head = (
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(printable(title))}</title>\n<style>\n"
            "body { font-family: sans-serif; max-width: 52em; margin: 2em auto; padding: 0 1em; line-height: 1.45; }\n"
            "table { border-collapse: collapse; margin: 1em 0; }\n"
            "th, td { border-bottom: 1px solid #bbb; padding: 0.3em 0.8em; text-align: left; vertical-align: top; }\n"
            "figure { margin: 1em 0; } figure img { max-width: 100%; }\n"
            "figcaption { font-size: 0.9em; color: #333; }\n</style>\n</head>\n<body>\n"
        )
        return head + "\n".join(body) + "\n</body>\n</html>\n"


class _Latex(_Renderer):
    def inline(self, pieces) -> str:
        out = []
        for p in pieces:
            if isinstance(p, Text):
                out.append(latex_text(p.text))
            elif isinstance(p, Code):
                out.append(f"\\texttt{{{latex_text(p.text)}}}")
            elif isinstance(p, Math):
                out.append(f"${_latex_angle(p.expr, self.written) if p.angle else _latex(p.expr, self.written)}$")
            else:
                out.append(p.latex)
        return "".join(out)

    def render(self, blocks, picture: str) -> str:
        title, body = "", []
        for b in blocks:
            if isinstance(b, Heading):
                if b.level == 1 and not title:
                    title = self.inline(b.inline)
                else:
                    body += [f"\\section*{{{self.inline(b.inline)}}}", ""]
            elif isinstance(b, Para):
                body += [self.inline(b.inline), ""]
            elif isinstance(b, Table):
                body += ["\\begin{center}", "\\small", "\\setlength{\\tabcolsep}{4pt}", f"\\begin{{tabular}}{{{b.latex_columns}}}", "\\toprule",
                         " & ".join(self.inline(h) for h in b.headers) + " \\\\", "\\midrule"]
                body += [" & ".join(self.inline(c) for c in row) + " \\\\" for row in b.rows]
                body += ["\\bottomrule", "\\end{tabular}", "\\end{center}", ""]
            elif isinstance(b, Figure):
                body += ["\\begin{figure}[htbp]", "\\centering", f"\\includegraphics[width=0.9\\linewidth]{{{picture}}}",
                         f"\\caption{{{self.inline(b.caption)}}}", "\\end{figure}", ""]
            elif isinstance(b, Numbered):
                body += ["\\begin{enumerate}"] + [f"\\item {self.inline(item)}" for item in b.items] + ["\\end{enumerate}", ""]
        preamble = [
            "% A problem sheet written by robograde sheet; compile with pdflatex.",
            "\\documentclass[11pt]{article}",
            "\\usepackage{amsmath}",
            "\\usepackage{graphicx}",
            "\\usepackage{booktabs}",
            f"\\title{{{title}}}",
            "\\date{}",
            "\\begin{document}",
            "\\maketitle",
            "",
        ]
        return "\n".join(preamble + body + ["\\end{document}"]) + "\n"


def render_sheet(problem: ProblemSpec, fmt: str, values: DrawingValues, picture: str, version: Variant | None = None) -> str:
    """The sheet in ``fmt`` (md, html, latex); ``picture`` is the picture's file name (md, latex) or its data URI (html).

    ``version``: the student's version of a varied problem ``problem`` is (its values are listed)."""
    blocks = sheet_blocks(problem, values, version)
    written = written_decimals(problem)  # a problem written with decimals shows them: 0.35, not 7/20
    if fmt == "md":
        return _Markdown(written).render(blocks, picture)
    if fmt == "html":
        return _Html(written).render(blocks, picture, problem.title or problem.id)
    if fmt == "latex":
        return _Latex(written).render(blocks, picture)
    raise OutputError(f"unknown sheet format {fmt!r}; use one of {', '.join(SHEET_FORMATS)}")


# --------------------------------------------------------------------------- writing


@dataclass(frozen=True)
class Sheet:
    """A rendered sheet: its text, and the files written (the sheet, then its picture)."""

    text: str
    files: tuple[Path, ...] = ()


def _picture_path(output: Path, fmt: str) -> Path:
    if fmt == "md":
        picture = output.with_name(output.stem + ".png")
        return picture if picture != output else output.with_name(output.stem + "-arm.png")
    stem = re.sub(r"[^A-Za-z0-9-]", "-", output.stem) or "sheet"  # a name \includegraphics reads as it is
    return output.with_name(stem + "-arm.pdf")


def _write_text(path: Path, text: str) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write the sheet: {exc.strerror or exc}") from None


def make_sheet(
    problem: ProblemSpec, fmt: str | None = None, pose: Iterable[str] = (), output: str | os.PathLike | None = None,
    *, version: Variant | None = None,
) -> Sheet:
    """``robograde sheet``: render ``problem`` in ``fmt`` with the arm drawn at ``pose`` (``NAME=VALUE`` items).

    ``version`` (:func:`robograde.variants.variant`): a student's version of ``problem``; the sheet
    is then that version's, with the student's values of the varied parameters (and says whose).

    ``fmt`` defaults to the one ``output``'s extension names (.md, .html, .tex), else md.
    With ``output`` the sheet (and, for md and latex, its picture beside it) is written there;
    without it only HTML can be made, as it embeds its picture.
    """
    out = Path(output) if output is not None else None
    fmt = fmt or (_BY_SUFFIX.get(out.suffix.lower(), "md") if out is not None else "md")
    if fmt not in SHEET_FORMATS:
        raise OutputError(f"unknown sheet format {fmt!r}; use one of {', '.join(SHEET_FORMATS)}")
    if version is not None:
        problem = version.problem
    values = drawing_values(problem, pose)
    if fmt == "html":
        uri = "data:image/png;base64," + base64.b64encode(drawing_bytes(problem, values, "png")).decode("ascii")
        text = render_sheet(problem, fmt, values, uri, version)
        if out is None:
            return Sheet(text)
        _write_text(out, text)
        return Sheet(text, (out,))
    if out is None:
        kind = "Markdown" if fmt == "md" else "LaTeX"
        raise OutputError(f"a {kind} sheet needs -o FILE: its picture is written beside it "
                          f"(or use --format html for a self-contained sheet on standard output)")
    picture = _picture_path(out, fmt)
    try:
        picture.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{picture.parent}: cannot create the folder: {exc.strerror or exc}") from None
    save_drawing(problem, values, picture)
    text = render_sheet(problem, fmt, values, picture.name, version)
    _write_text(out, text)
    return Sheet(text, (out, picture))

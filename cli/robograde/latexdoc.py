"""LaTeX for answer keys: symbol names as Craig writes them, widths estimated, long entries broken.

- :func:`latex_names`: ``Izz1`` as ``I_{zz,1}``, ``x2c`` as ``x_{2c}``, ``theta1_dot`` as
  ``\\dot{\\theta}_{1}`` (the dot over the letter, not over the subscript), Craig's ``c12`` as ``c_{12}``.
- :func:`tex_width`: the typeset width (pt, 11pt type) of a math formula, estimated from its LaTeX.
- :func:`matrix_block`: a matrix as one ``bmatrix`` when it fits the text width, otherwise its
  entries one per line in ``align*`` (``M_{12} = M_{21} &= ...`` for a symmetric matrix), each
  entry broken only between whole terms into lines that fit, a long factor of a term broken the
  same way between ``\\bigl(`` and ``\\bigr)`` (the layout of :mod:`robograde.linebreak`, shared
  with the text and HTML keys).
- :func:`document`: a complete document (``article``, ``amsmath``, a title, no date).

Nothing here changes an expression: only how it is named and where lines end.
"""

from __future__ import annotations

import re

import sympy as sp

from .linebreak import Measure, break_sum

__all__ = ["TEXT_WIDTH_PT", "document", "latex_names", "matrix_block", "tex_escape", "tex_width"]

#: \textwidth of :func:`document` (a4paper, 2 cm margins): 170 mm.
TEXT_WIDTH_PT = 483.7
#: Lines are filled to this much of the text width (the estimate is rough; the rest is margin).
_FILL = 0.92

_GREEK = {
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu",
    "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega",
}
_GREEK_UPPER = {"Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Upsilon", "Phi", "Psi", "Omega"}


def _letters(base: str) -> str | None:
    """LaTeX for a name's letters: Greek by name, one letter as itself; None for other words."""
    if base in _GREEK or base in _GREEK_UPPER:
        return "\\" + base
    if len(base) == 1:
        return base
    return None


def latex_name(name: str) -> str:
    """A symbol name as LaTeX: m1 -> m_{1}, Izz1 -> I_{zz,1}, x2c -> x_{2c}, alpha0 -> \\alpha_{0}, g -> g."""
    m = re.fullmatch(r"([A-Za-z]+)_?(\d*)_?([A-Za-z0-9]*)", name)
    if m is None:
        return sp.latex(sp.Symbol(name))
    base, digits, tail = m.groups()
    letters = _letters(base)
    subscript: list[str] = []
    if letters is None:
        # Izz -> I with zz below (an inertia's axes); another word is written as a word
        if re.fullmatch(r"[A-Za-z][xyz]{1,3}", base):
            letters, subscript = base[0], [base[1:]]
        else:
            letters = f"\\mathit{{{base}}}"
    index = digits + tail
    if index:
        subscript.append(index)
    return letters + (f"_{{{','.join(subscript)}}}" if subscript else "")


def latex_names(problem, labels: dict | None = None) -> dict:
    """symbol_names for sympy's LaTeX printer: every symbol of the problem, rates dotted, Craig's labels.

    ``labels`` maps the Craig shorthand symbols of :func:`robograde.report._craig_labels` (c12).
    """
    robot = problem.robot
    names = {s: latex_name(n) for n, s in robot.symbols().items()}
    for j in robot.joints:
        base = latex_name(j.variable)
        m = re.fullmatch(r"(.*?)(_\{[^{}]*\})?", base)
        letter, sub = m.group(1), m.group(2) or ""
        names[j.q] = base
        names[j.qd] = f"\\dot{{{letter}}}{sub}"
        names[j.qdd] = f"\\ddot{{{letter}}}{sub}"
    for label in (labels or {}).values():
        text = label.name
        names[label] = f"{text[0]}_{{{text[1:]}}}"
    return names


# --------------------------------------------------------------------------- text

_TEX = {"\\": r"\textbackslash{}", "^": r"\textasciicircum{}", "~": r"\textasciitilde{}"}
_TEX.update({ch: "\\" + ch for ch in "&%$#_{}"})
_UNICODE_GREEK = {
    "α": "alpha", "β": "beta", "γ": "gamma", "δ": "delta", "ε": "epsilon", "ζ": "zeta", "η": "eta", "θ": "theta",
    "ι": "iota", "κ": "kappa", "λ": "lambda", "μ": "mu", "ν": "nu", "ξ": "xi", "π": "pi", "ρ": "rho", "σ": "sigma",
    "τ": "tau", "υ": "upsilon", "φ": "phi", "χ": "chi", "ψ": "psi", "ω": "omega", "Γ": "Gamma", "Δ": "Delta",
    "Θ": "Theta", "Λ": "Lambda", "Ξ": "Xi", "Π": "Pi", "Σ": "Sigma", "Φ": "Phi", "Ψ": "Psi", "Ω": "Omega",
}
#: Characters pdflatex sets as text with its default fonts (no font generation): accented
#: Latin letters and typographic punctuation. A few symbols go through math.
_TEXT_OK = set("–—‘’“”…ÀÁÂÃÄÅÆÇÈÉÊËÌÍÎÏÑÒÓÔÕÖØÙÚÛÜÝßàáâãäåæçèéêëìíîïñòóôõöøùúûüýÿ")
_TEXT_MATH = {"×": "\\times", "÷": "\\div", "±": "\\pm", "°": "^{\\circ}", "·": "\\cdot", "−": "-", "→": "\\to"}


def tex_escape(text: str) -> str:
    """Plain text made safe for LaTeX: specials escaped, Greek letters in math, other symbols as ?."""
    out = []
    for ch in text:
        if ch in _TEX:
            out.append(_TEX[ch])
        elif ch in _UNICODE_GREEK:
            out.append(f"\\ensuremath{{\\{_UNICODE_GREEK[ch]}}}")
        elif ch in _TEXT_MATH:
            out.append(f"\\ensuremath{{{_TEXT_MATH[ch]}}}")
        elif ch < "\x20" or ch == "\x7f":
            out.append(" ")
        elif ord(ch) < 128 or ch in _TEXT_OK:
            out.append(ch)
        else:
            out.append("?")
    return "".join(out)


# --------------------------------------------------------------------------- widths

_TOKEN = re.compile(r"\\[A-Za-z]+|\\.|[{}^_]|[^\\{}^_]")
_CMD_WIDTH = {
    "\\cdot": 8.6, "\\,": 1.8, "\\;": 3.1, "\\:": 2.4, "\\!": -1.8, "\\quad": 11.0, "\\qquad": 22.0, "\\ ": 3.7,
    "\\cos": 17.0, "\\sin": 14.0, "\\tan": 16.0, "\\cot": 16.0, "\\sec": 16.0, "\\csc": 16.0, "\\log": 15.0,
    "\\exp": 17.0, "\\pi": 6.5, "\\operatorname": 0.0, "\\ldots": 14.0, "\\dots": 14.0, "&": 0.0, "\\\\": 0.0,
    "\\infty": 11.0, "\\times": 8.6 + 4.9, "\\left": 0.0, "\\right": 0.0, "\\bigl": 1.0, "\\bigr": 1.0,
}
_CHAR_WIDTH = {"+": 13.5, "-": 13.5, "=": 14.8, "(": 4.3, ")": 4.3, "[": 3.4, "]": 3.4, ",": 3.1, ".": 3.1,
               " ": 0.0, "|": 3.4, "/": 5.5, "<": 14.8, ">": 14.8}
_LETTER, _DIGIT = 6.2, 5.5


def _group(tokens: list[str], i: int) -> tuple[list[str], int]:
    """The tokens of the group starting at tokens[i] ({...} or one token), and the index after it."""
    if i >= len(tokens):
        return [], i
    if tokens[i] != "{":
        return [tokens[i]], i + 1
    depth, j = 0, i
    while j < len(tokens):
        if tokens[j] == "{":
            depth += 1
        elif tokens[j] == "}":
            depth -= 1
            if depth == 0:
                return tokens[i + 1:j], j + 1
        j += 1
    return tokens[i + 1:], len(tokens)


def _width_of(tokens: list[str]) -> float:
    total, i = 0.0, 0
    while i < len(tokens):
        tok = tokens[i]
        if tok == "\\frac":
            a, i = _group(tokens, i + 1)
            b, i = _group(tokens, i)
            total += max(_width_of(a), _width_of(b)) + 2.4
        elif tok in ("^", "_"):
            g, i = _group(tokens, i + 1)
            total += 0.72 * _width_of(g)
        elif tok in ("\\dot", "\\ddot", "\\mathrm", "\\mathit", "\\text", "\\operatorname", "\\ensuremath", "\\hat"):
            g, i = _group(tokens, i + 1)
            total += _width_of(g) * (1.0 if tok != "\\mathrm" else 0.95)
        elif tok == "\\sqrt":
            g, i = _group(tokens, i + 1)
            total += _width_of(g) + 9.5
        elif tok in ("\\left", "\\right", "\\bigl", "\\bigr", "\\Bigl", "\\Bigr"):
            i += 1
            total += 5.0 if (i < len(tokens) and tokens[i] != ".") else 0.0
            i += 1
        elif tok == "{":
            g, i = _group(tokens, i)
            total += _width_of(g)
        elif tok in _CMD_WIDTH:
            total += _CMD_WIDTH[tok]
            i += 1
        elif tok.startswith("\\"):
            total += 6.8  # a Greek letter or another symbol
            i += 1
        elif tok in _CHAR_WIDTH:
            total += _CHAR_WIDTH[tok]
            i += 1
        else:
            total += _DIGIT if tok.isdigit() else _LETTER
            i += 1
    return total


def tex_width(latex: str) -> float:
    """The estimated width in pt of inline/display math ``latex`` at 11pt (deliberately a little generous)."""
    return _width_of(_TOKEN.findall(latex))


# --------------------------------------------------------------------------- layout


def _tex(expr: sp.Expr, names: dict) -> str:
    """sympy's LaTeX with the problem's names (a WrittenDecimal prints its own digits)."""
    return sp.latex(expr, symbol_names=names)


def _op(sign: str, lead: bool, row_start: bool) -> str:
    if sign == "⋅":
        return r" \cdot "
    if lead:
        return "- " if sign == "-" else ""
    return f"{sign} " if row_start else f" {sign} "


def _factor(f: sp.Expr, names: dict) -> str:
    text = _tex(f, names)
    return r"\left(" + text + r"\right)" if f.is_Add else text


def _opening(outer: sp.Expr, names: dict) -> str:
    return ("" if outer == 1 else _tex(outer, names) + " ") + r"\bigl("


def _pack(expr: sp.Expr, names: dict, first: float, width: float) -> list[str]:
    """Lines of the right-hand side ``expr`` (:func:`robograde.linebreak.break_sum`): the first starts
    at ``first`` pt, the others one quad further in per opened parenthesis; none past ``width`` pt
    where that can be helped. Every line after the first begins with its operator (``+ ...``); a term
    too wide for a line of its own has its widest sum broken the same way between ``\\bigl(`` and
    ``\\bigr)``."""
    measure = Measure(
        term=lambda e: tex_width(_factor(e, names)),
        op=lambda s, lead, start: tex_width(_op(s, lead, start)),
        open=lambda outer: tex_width(_opening(outer, names)),
        close=5.0,
        hang=lambda depth, column: 11.0 * (depth + 1),
    )
    lines = []
    for i, row in enumerate(break_sum(expr, measure, width, first=first)):
        text = []
        for k, p in enumerate(row.pieces):
            op = _op(p.sign, p.lead, i > 0 and k == 0)
            if p.kind == "close":
                text.append(r"\bigr)")
            elif p.kind == "open":
                text.append(op + _opening(p.expr, names))
            elif p.kind == "term":
                text.append(op + _tex(p.expr, names))
            else:
                text.append(op + _factor(p.expr, names))
        lines.append(r"\quad " * row.depth + "".join(text))
    return lines


def _symbol(qid: str) -> str:
    """A question id as the letter of its entries: M, \\tau, M_{x} (Mx), J_{0} (J0), else \\mathrm{R01}."""
    if qid in _GREEK or qid in _GREEK_UPPER:
        return "\\" + qid
    if re.fullmatch(r"[A-Za-z]", qid):
        return qid
    m = re.fullmatch(r"([A-Z])([a-z0-9]{1,2})", qid)
    if m:
        return f"{m.group(1)}_{{{m.group(2)}}}"
    return f"\\mathrm{{{tex_escape(qid)}}}"


def _entry_label(qid: str, r: int, c: int, shape: tuple[int, int]) -> str:
    sym = _symbol(qid)
    if shape == (1, 1):
        return sym
    index = f"{r + 1}" if shape[1] == 1 else (f"{r + 1}{c + 1}" if max(shape) <= 9 else f"{r + 1},{c + 1}")
    m = re.fullmatch(r"(.*)_\{(.*)\}", sym)
    if m:  # M_{x} -> M_{x,11}
        return f"{m.group(1)}_{{{m.group(2)},{index}}}"
    return f"{sym}_{{{index}}}"


def matrix_block(qid: str, matrix: sp.MatrixBase, names: dict, symmetric: bool = False) -> list[str]:
    """The display of one answer: ``\\[ M = bmatrix \\]`` when it fits, else its entries in ``align*``."""
    rows, cols = matrix.shape
    target = TEXT_WIDTH_PT * _FILL
    texts = [[_tex(matrix[r, c], names) for c in range(cols)] for r in range(rows)]
    sym = _symbol(qid)
    if (rows, cols) == (1, 1):
        whole = texts[0][0]
        if tex_width(f"{sym} = {whole}") <= target:
            return [r"\[", f"  {sym} = {whole}", r"\]"]
    else:
        widths = [max(tex_width(texts[r][c]) for r in range(rows)) for c in range(cols)]
        total = tex_width(f"{sym} = ") + sum(widths) + 10.0 * (cols - 1) + 14.0
        if total <= target:
            body = " \\\\\n".join("    " + " & ".join(row) for row in texts)
            return [r"\[", f"  {sym} = \\begin{{bmatrix}}", body, r"  \end{bmatrix}", r"\]"]
    entries = []
    for r in range(rows):
        for c in range(cols):
            if symmetric and c < r:
                continue
            label = _entry_label(qid, r, c, (rows, cols))
            if symmetric and c != r:
                label += " = " + _entry_label(qid, c, r, (rows, cols))
            entries.append((label, matrix[r, c]))
    label_width = max(tex_width(label) for label, _ in entries) + tex_width(" = ")
    out = [r"\begin{align*}"]
    for k, (label, expr) in enumerate(entries):
        # every line of the right-hand column starts after the widest label
        lines = _pack(expr, names, 0.0, target - label_width) if expr != 0 else ["0"]
        end = "" if k == len(entries) - 1 else r" \\"
        out.append(f"  {label} &= {lines[0]}" + (r" \\" if len(lines) > 1 else end))
        for i, line in enumerate(lines[1:], 1):
            out.append(f"  &\\quad {line}" + (end if i == len(lines) - 1 else r" \\"))
    out.append(r"\end{align*}")
    return out


def document(title: str, body: list[str]) -> str:
    """A complete LaTeX document around ``body`` (lines): article, amsmath, a title, no date."""
    head = [
        r"\documentclass[11pt]{article}",
        r"\usepackage[a4paper,margin=2cm]{geometry}",
        r"\usepackage{amsmath}",
        r"\allowdisplaybreaks",
        r"\setlength{\parindent}{0pt}",
        f"\\title{{{title}}}",
        r"\author{}",
        r"\date{}",
        r"\begin{document}",
        r"\maketitle",
        "",
    ]
    return "\n".join(head + body + ["", r"\end{document}"]) + "\n"

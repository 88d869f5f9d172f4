"""HTML pages with rendered mathematics: answer keys, check reports and feedback.

Every page is self-contained: one file, its CSS inline, no JavaScript, nothing fetched
from the network. The mathematics is presentation MathML, which browsers render
natively (MathML Core); it is written by sympy's presentation printer with Craig's
shorthand substituted as :func:`robograde.report.display_form` does (c₁₂ for
cos(θ₁ + θ₂), s₂, dotted rates θ̇₁, θ̈₁) and symbol names typeset (m₂, l₁, I_zz,1).

Two layers:

- :func:`rendered_entries` turns a graded submission into plain data: per question its
  title and, per entry (``M[1,2]``), the student's entry as read, as MathML built from the
  parsed formula (:meth:`robograde.safeexpr.Formula.to_sympy`: a student's text is never
  given to sympy's own parser), what was written when that differs or could not be read,
  and, where answers are revealed, the expected entry. ``robograde grade`` computes it in
  the worker that graded the student and keeps it in the record.
- the page builders (:func:`solution_page`, :func:`result_page`, :func:`feedback_page`)
  read that data. Every string from a submission or a record is escaped
  (:func:`robograde.escape.html_text`), and every MathML fragment is parsed and written
  again through an allowlist of MathML elements and attributes (:func:`safe_math`), so a
  record from elsewhere (a shard folder given to ``merge``) cannot smuggle markup in.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence

import sympy as sp
from sympy.printing.mathml import MathMLPresentationPrinter
from sympy.printing.pretty.pretty_symbology import greek_unicode

from .errors import ResourceLimitError
from .escape import html_text
from .linebreak import Measure, break_sum
from .parse import NotRead, Unreadable, entry_label
from .report import decimals, describe, display_form

__all__ = [
    "math_fragment",
    "safe_math",
    "expression_parts",
    "parts_html",
    "expression_html",
    "matrix_html",
    "rendered_entries",
    "problem_section",
    "page",
    "solution_page",
    "result_page",
    "feedback_page",
]

#: A formula with more operations than this is shown as written, not rendered (it would be
#: unreadable as mathematics anyway, and its MathML large).
MAX_RENDERED_OPS = 1500
#: Entries longer than this (characters of their plain text) are broken over rows: on the answer
#: key's page, in a table cell of a check page (its own column, or beside the expected entry).
KEY_CHARS = 96
CELL_CHARS = 56
REVEAL_CELL_CHARS = 32
#: A matrix wider than this (characters of its widest row), or with an entry longer than
#: ENTRY_CHARS, is shown entry by entry.
MATRIX_CHARS = 72
ENTRY_CHARS = 60

_DOT = {"dot": "\u02d9", "ddot": "\u00a8"}
_NAME = re.compile(r"(?P<base>[A-Za-z]+?)(?P<acc>ddot|dot)?_?(?P<idx>\d+)?(?:_(?P<acc2>ddot|dot))?")


class _Printer(MathMLPresentationPrinter):
    """sympy's presentation printer, with symbol names typeset as Craig writes them: a dotted
    rate θ̇₁ (``theta1_dot``, ``thetadot_1``), indices as subscripts (m₂, c₁₂), inertias I_zz,1."""

    def _print_Symbol(self, sym, style="plain"):
        element = _symbol(self.dom, sym.name)
        return element if element is not None else super()._print_Symbol(sym, style=style)

    _print_Dummy = _print_Symbol


def _symbol(dom, name: str):
    m = _NAME.fullmatch(name)
    if m is None:
        return None
    base, accent, index = m["base"], m["acc"] or m["acc2"], m["idx"]
    inertia = re.fullmatch(r"I([xyz]{2})", base)
    if len(base) > 1 and base not in greek_unicode and not inertia:
        return None

    def node(tag, text=None, **attrs):
        el = dom.createElement(tag)
        for k, v in attrs.items():
            el.setAttribute(k, v)
        if text is not None:
            el.appendChild(dom.createTextNode(text))
        return el

    x = node("mi", "I" if inertia else greek_unicode.get(base, base))
    if accent:
        over = node("mover", accent="true")
        over.appendChild(x)
        over.appendChild(node("mo", _DOT[accent]))
        x = over
    parts = []
    if inertia:
        parts += [node("mi", ch) for ch in inertia.group(1)]
        if index:
            parts.append(node("mo", ","))
    if index:
        parts.append(node("mn", index))
    if not parts:
        return x
    sub = parts[0] if len(parts) == 1 else node("mrow")
    if len(parts) > 1:
        for p in parts:
            sub.appendChild(p)
    msub = node("msub")
    msub.appendChild(x)
    msub.appendChild(sub)
    return msub


#: The named entities sympy's printer writes, as the characters they stand for.
_ENTITIES = {"InvisibleTimes": "\u2062", "ApplyFunction": "\u2061", "ExponentialE": "\u2147", "ImaginaryI": "\u2148",
             "dd": "\u2146", "int": "\u222b", "pi": "\u03c0"}


def math_fragment(expr: sp.Basic) -> str:
    """``expr`` as presentation MathML (the content of a ``<math>`` element), checked by :func:`safe_math`."""
    text = _Printer({"order": None}).doprint(expr)
    text = re.sub(r"&([A-Za-z]+);", lambda m: _ENTITIES.get(m.group(1), m.group(0)), text)
    try:
        root = ET.fromstring(f"<mrow>{text}</mrow>")
    except ET.ParseError as exc:
        raise UnsafeMath(f"not well-formed MathML: {exc}") from None
    _typeset(root)
    return safe_math("".join(ET.tostring(child, encoding="unicode") for child in root))


def _typeset(root: ET.Element) -> None:
    """What sympy's printer writes, as a mathematician would set it: x₁² (not (x₁)²), a minus sign
    (not a hyphen), parentheses at text size (as TeX sets them) unless they hold a fraction or a
    matrix (a browser's stretched parentheses leave gaps inside)."""
    for el in root.iter():
        fences = [c for c in el if c.tag == "mo" and c.text in ("(", ")", "[", "]")]
        if fences and not any(d.tag in ("mfrac", "mtable", "msqrt", "mroot", "munderover") for d in el.iter()):
            for mo in fences:
                mo.set("stretchy", "false")
        if el.tag == "msup" and len(el) == 2 and el[0].tag == "msub" and len(el[0]) == 2:
            base, sub = list(el[0])
            sup = el[1]
            el.tag = "msubsup"
            for child in list(el):
                el.remove(child)
            el.extend([base, sub, sup])
        elif el.tag == "mo" and el.text == "-":
            el.text = "\u2212"
        elif el.tag == "mn" and el.text and el.text.startswith("-") and len(el) == 0:
            digits = el.text[1:]
            el.tag, el.text = "mrow", None
            minus, number = ET.SubElement(el, "mo"), ET.SubElement(el, "mn")
            minus.text, number.text = "\u2212", digits


#: MathML Core's presentation elements (and the attributes we let through, with safe values).
_MATH_TAGS = frozenset("""mrow mi mn mo ms mtext mspace msub msup msubsup mfrac msqrt mroot mover munder munderover
    mtable mtr mtd mstyle mpadded mphantom merror semantics""".split())
_MATH_ATTRS = frozenset("""mathvariant accent accentunder linethickness form stretchy fence separator lspace rspace
    columnalign rowalign columnspacing rowspacing width displaystyle scriptlevel largeop movablelimits symmetric""".split())
_SAFE_VALUE = re.compile(r"[A-Za-z0-9 .%+\-]{0,40}")


class UnsafeMath(ValueError):
    """A MathML fragment with an element or attribute outside the allowlist."""


def safe_math(fragment: str) -> str:
    """A MathML fragment parsed and written again: only MathML Core's presentation elements and
    a few of their attributes (with plain values) pass; text is escaped on the way out. Raises
    :class:`UnsafeMath` for anything else (a ``<script>``, an event attribute, a link, a comment
    is dropped)."""
    try:
        root = ET.fromstring(f"<mrow>{fragment}</mrow>")
    except ET.ParseError as exc:
        raise UnsafeMath(f"not well-formed MathML: {exc}") from None
    for el in root.iter():
        if not isinstance(el.tag, str) or el.tag not in _MATH_TAGS:
            raise UnsafeMath(f"element {el.tag!r} is not allowed")
        for name, value in el.attrib.items():
            if name not in _MATH_ATTRS or not _SAFE_VALUE.fullmatch(value):
                raise UnsafeMath(f"attribute {name}={value!r} is not allowed")
    inner = (html_text(root.text) if root.text else "") + "".join(ET.tostring(child, encoding="unicode") for child in root)
    return inner


def _math(fragment: str) -> str:
    return f'<math displaystyle="true">{fragment}</math>'


def _plain_length(expr: sp.Basic) -> int:
    """About how wide ``expr`` renders, in characters: its plain text without the ``*`` signs
    (products and powers are typeset without them)."""
    return len(sp.sstr(expr).replace("*", ""))


_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


def _shown_length(expr: sp.Basic) -> int:
    """About how wide ``expr`` renders, in characters, counting each symbol as it is typeset (θ̇₂ and c₁₂
    as two letters, I_zz,1 as three, a subscript as 0.7 of a letter): what the rows are filled by."""

    def shown(m) -> str:
        name = m.group(0)
        parts = _NAME.fullmatch(name)
        if parts is None or name in ("sin", "cos", "tan", "sqrt", "exp", "log"):
            return name
        base, index = parts["base"], parts["idx"] or ""
        letters = 1 if (base in greek_unicode or len(base) == 1) else (2.4 if re.fullmatch(r"I[xyz]{2}", base) else len(base))
        return "x" * round(letters + 0.7 * len(index) + 0.49)

    return len(_IDENTIFIER.sub(shown, sp.sstr(expr)).replace("*", ""))


def _op_mathml(sign: str, lead: bool, row_start: bool) -> str:
    if sign == "\u22c5":
        return "<mo>\u22c5</mo>"
    if lead:
        return "<mo form=\"prefix\">\u2212</mo>" if sign == "-" else ""
    return '<mo form="infix">' + ("\u2212" if sign == "-" else "+") + "</mo>"


def _factor_mathml(f: sp.Basic) -> str:
    inner = math_fragment(f)
    if f.is_Add:
        return f'<mrow><mo stretchy="false">(</mo>{inner}<mo stretchy="false">)</mo></mrow>'
    return inner


def _rows_mathml(expr: sp.Basic, width: int) -> str:
    """A long entry as an ``<mtable>``, one left-aligned row per line of :func:`robograde.linebreak.break_sum`
    (widths estimated from the plain length), each line after the first indented and starting with its
    operator; a term too wide for a row of its own broken inside its parentheses."""
    measure = Measure(
        term=lambda e: _shown_length(e) + (2 if e.is_Add else 0),
        op=lambda s, lead, start: (1 if lead and s == "-" else 0) if lead else (2 if start else 3),
        open=lambda outer: (0 if outer == 1 else _shown_length(outer)) + 1,
        close=1,
        hang=lambda depth, column: 2 * (depth + 1),
    )
    rows = []
    for i, row in enumerate(break_sum(expr, measure, width)):
        cells = [f'<mspace width="{row.depth + 1}em"></mspace>'] if i else []
        for k, p in enumerate(row.pieces):
            op = _op_mathml(p.sign, p.lead, i > 0 and k == 0)
            if p.kind == "close":
                cells.append('<mo stretchy="false">)</mo>')
            elif p.kind == "open":
                cells.append(op + ("" if p.expr == 1 else math_fragment(p.expr)) + '<mo stretchy="false">(</mo>')
            elif p.kind == "term":
                cells.append(op + math_fragment(p.expr))
            else:
                cells.append(op + _factor_mathml(p.expr))
        rows.append(f'<mtr><mtd columnalign="left"><mrow>{"".join(cells)}</mrow></mtd></mtr>')
    return f'<mtable columnalign="left" rowspacing="0.4em">{"".join(rows)}</mtable>'


def expression_parts(expr: sp.Basic, width: int = KEY_CHARS) -> list[str]:
    """One expression (already in display form) as MathML fragments, each to be its own ``<math>``
    element (see :func:`parts_html`): the expression, or, when its plain text is longer than
    ``width`` characters, its lines as rows of one ``<mtable>`` (broken only between whole terms,
    :mod:`robograde.linebreak`, as the text and LaTeX keys are)."""
    if isinstance(expr, sp.Expr) and _shown_length(expr) > width:
        return [_rows_mathml(expr, width)]
    return [math_fragment(expr)]


def parts_html(parts: Sequence[str]) -> str:
    """MathML fragments as HTML, each checked again (:func:`safe_math`): one ``<math>`` element (a block
    of its own for an entry broken over rows), or several side by side, which the browser lays out like
    words and breaks between."""
    safe = [safe_math(p) for p in parts]
    if len(safe) == 1 and safe[0].startswith("<mtable"):
        return f'<div class="rows">{_math(safe[0])}</div>'
    safe = [_math(p) for p in safe]
    return safe[0] if len(safe) == 1 else '<span class="terms">' + "<wbr>".join(safe) + "</span>"


def expression_html(expr: sp.Basic, width: int = KEY_CHARS) -> str:
    """One expression (already in display form) as HTML (:func:`expression_parts`, :func:`parts_html`)."""
    return parts_html(expression_parts(expr, width))


def _label_html(label: str) -> str:
    return f'<span class="label">{html_text(label)}</span>'


def matrix_html(qid: str, matrix: sp.MatrixBase, *, symmetric: bool = False) -> str:
    """A whole answer (display form): a bracketed matrix when it fits the page, else entry by entry
    (``M[1,1] = ...``), each entry in a block of its own.

    ``symmetric`` (a square matrix with M[i,j] = M[j,i], such as a mass matrix): entry by entry, only
    the upper triangle is shown, each off-diagonal entry once and named for both places
    (``M[1,2] = M[2,1] = ...``), as the text and LaTeX keys write it."""
    rows, cols = matrix.shape
    symmetric = symmetric and rows == cols
    width = max(sum(_plain_length(matrix[r, c]) + 3 for c in range(cols)) for r in range(rows))
    if (rows, cols) == (1, 1):
        return f'<div class="expr">{expression_html(matrix[0, 0])}</div>'
    if width <= MATRIX_CHARS and all(_plain_length(e) <= ENTRY_CHARS for e in matrix):
        return f'<div class="expr">{_math(math_fragment(sp.Matrix(matrix)))}</div>'
    blocks = []
    equals = " <math><mo>=</mo></math> "
    for r in range(rows):
        for c in range(cols):
            if symmetric and c < r:
                continue  # shown as M[c,r] = M[r,c]
            labels = [entry_label(qid, (r, c), (rows, cols))]
            if symmetric and c != r:
                labels.append(entry_label(qid, (c, r), (rows, cols)))
            used = sum(len(label) + 3 for label in labels)
            blocks.append(f'<div class="expr entry">{equals.join(_label_html(label) for label in labels)}{equals}'
                          f"{expression_html(matrix[r, c], KEY_CHARS - used)}</div>")
    return '<div class="entries-list">' + "\n".join(blocks) + "</div>"


# --------------------------------------------------------------------------- the data a record keeps


def _student_expr(problem, formula) -> sp.Basic:
    expr = formula.to_sympy(problem.robot.symbols(), exact=False)
    return display_form(problem, expr)


def _render(make, width: int = CELL_CHARS) -> list[str] | None:
    """The MathML fragments of one entry, or None when it cannot be rendered (it is then shown as written)."""
    try:
        return expression_parts(make(), width)
    except (MemoryError, ResourceLimitError):  # a safety net that fired is a stated timeout, never a silent omission
        raise
    except Exception:  # noqa: BLE001 -- a rendering problem never changes a grade: the entry is shown as written
        return None


def rendered_entries(result, *, reference=None, reveal: bool = False) -> dict:
    """What an HTML page shows of a graded submission beyond its check data: the problem's title,
    and per question its title and, per entry label, ``read`` (the student's entry as read,
    rendered), ``written`` (as written, when it was read otherwise or could not be read) and, when
    ``reveal`` (and the problem allows it) and ``reference`` is given, ``expected`` for each entry
    that is not right."""
    problem = result.problem
    reveal = reveal and problem.reveal and reference is not None
    answers = {a.question_id: a for a in result.answers}
    cell = REVEAL_CELL_CHARS if reveal else CELL_CHARS  # the width of a table cell, in characters
    questions = {}
    for r in result.results:
        q, v = r.question, r.verdict
        entries = {}
        answer = answers.get(q.id)
        grid = _graded_grid(answer, v.expected_shape)
        for e in v.entries:
            label = entry_label(q.id, e.index, v.expected_shape)
            item: dict = {}
            formula = grid[e.index[0]][e.index[1]] if grid is not None else None
            if isinstance(formula, Unreadable):
                item["written"] = formula.text
            elif formula is not None and not isinstance(formula, NotRead):
                if formula.op_count <= MAX_RENDERED_OPS:
                    item["read"] = _render(lambda f=formula: _student_expr(problem, f), cell)
                if e.read_as is not None:
                    item["written"] = e.read_as[0]
            if reveal and e.verdict != "correct":
                qref = reference.question(q.id)
                item["expected"] = _render(lambda i=e.index, qr=qref: display_form(problem, decimals(qr.readable(*i))),
                                           cell)
            entries[label] = {k: val for k, val in item.items() if val is not None}
        questions[q.id] = {"title": describe(q), "entries": entries,
                           "feedback": _feedback_lines(problem, v, answer, entries)}
        if answer is not None and answer.rows is not None and not v.entries and answer.text:
            questions[q.id]["written"] = answer.text  # a wrong shape: nothing was read entry by entry
    return {"title": problem.title or problem.id, "questions": questions}


def _feedback_lines(problem, verdict, answer, entries: Mapping) -> list[str]:
    """A question's feedback for the page, without what its table of entries already renders: an
    entry's reading (``read ... as ...``) when the table shows it rendered, and the expected entry
    (``Expected: ...``) when the table shows that; the rest (diagnoses, counterexamples, hints,
    notes) with its names and expressions written as the text report writes them (l₁, θ̇₁, c₁₂)."""
    from .report import feedback_line
    from .sentences import EntryAsRead, Sentence
    from .solving import written_decimals

    shape = verdict.expected_shape
    out = []
    written = None  # the problem's written decimals (9.81), found once when a sentence needs them
    for text in verdict.feedback:
        if verdict.status == "correct" and text == "Correct.":
            continue
        if isinstance(text, Sentence):
            written = written_decimals(problem) if written is None else written
            parts = text.parts
            read = [p for p in parts if isinstance(p, EntryAsRead)]
            if read and all(entries.get(entry_label(verdict.question_id, p.index, shape), {}).get("read") for p in read):
                continue
            shown = [label for label, item in entries.items() if item.get("expected")]
            if len(parts) >= 4 and parts[-3] == " Expected: " and parts[-1] == "." and parts[0] in {f"{x}: " for x in shown}:
                text = Sentence(parts[:-3])
        out.append(feedback_line(problem, text, answer, shape, written))
    for m in verdict.mistakes:  # a diagnosis no feedback line states (as the text report adds them)
        if m.code != "unreadable" and not any(m.message in f for f in verdict.feedback):
            out.append(m.message)
    return out


def _graded_grid(answer, shape):
    """The answer's entries laid out as they were graded (a row given for a column read as the column)."""
    if answer is None or answer.rows is None or shape is None:
        return None
    rows = [list(r) for r in answer.rows]
    got = (len(rows), len(rows[0]) if rows else 0)
    if got == shape:
        return rows
    if got == shape[::-1] and 1 in shape:
        return [list(r) for r in zip(*rows)]
    return None


# --------------------------------------------------------------------------- pages


_CSS = """
:root { color-scheme: light; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; line-height: 1.45;
       max-width: 64rem; margin: 1.5rem auto; padding: 0 1rem; color: #1d1d1f; background: #fff; }
h1 { font-size: 1.5rem; margin: 0 0 .4rem; overflow-wrap: anywhere; }
h2 { font-size: 1.2rem; margin: 1.6rem 0 .4rem; border-bottom: 2px solid #e3e3e3; padding-bottom: .2rem; overflow-wrap: anywhere; }
h3 { font-size: 1.05rem; margin: 1.2rem 0 .3rem; overflow-wrap: anywhere; }
p, li { overflow-wrap: anywhere; }
math { font-size: 1.1em; font-family: "Latin Modern Math", "STIX Two Math", "Cambria Math", "DejaVu Math TeX Gyre", math; }
.expr { overflow-x: auto; overflow-y: hidden; max-width: 100%; padding: .2em 0; }
.entries-list .entry { margin: .25em 0 .55em; }
.expr .rows { margin: .15em 0 .15em 1em; }
mtable[columnalign="left"] > mtr > mtd { text-align: left; }
.label { font-family: "DejaVu Sans Mono", ui-monospace, monospace; font-size: .9em; white-space: nowrap; }
code { font-family: "DejaVu Sans Mono", ui-monospace, monospace; font-size: .88em; background: #f4f4f4;
       padding: 0 .2em; border-radius: .2em; overflow-wrap: anywhere; white-space: pre-wrap; }
table { border-collapse: collapse; width: 100%; table-layout: fixed; margin: .4rem 0 .8rem; }
th, td { border-bottom: 1px solid #e3e3e3; padding: .35em .5em; text-align: left; vertical-align: top; overflow-wrap: anywhere; }
th { font-weight: 600; background: #fafafa; }
col.c-label { width: 6.5rem; } col.c-verdict { width: 9rem; }
.badge { display: inline-block; padding: 0 .45em; border-radius: .3em; font-size: .85em; font-weight: 600; white-space: nowrap; }
.badge.correct { background: #e3f4e6; color: #17692b; }
.badge.partial { background: #fff2cc; color: #7a5a00; }
.badge.incorrect { background: #fde2e1; color: #a0211b; }
.badge.invalid { background: #efe3f7; color: #6a2c91; }
.badge.missing { background: #ececec; color: #555; }
.score { float: right; font-weight: 600; margin-left: 1em; }
.note, .written { color: #555; font-size: .92em; }
.feedback { margin: .3rem 0 .5rem; padding-left: 1.2rem; }
.total { font-size: 1.1rem; font-weight: 600; }
figure { margin: .6rem 0 1rem; }
figure img { max-width: 100%; height: auto; display: block; }
figcaption { color: #555; font-size: .9em; }
"""


def page(title: str, body: str, *, css: str = "") -> str:
    """A complete, self-contained HTML page: ``title`` (plain text, escaped here) and ``body`` (HTML)."""
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        "<meta name=\"generator\" content=\"robograde\">\n"
        f"<title>{html_text(title)}</title>\n<style>{_CSS}{css}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n"
    )


def _fmt(x) -> str:
    return format(round(float(x), 4), "g")


_MARKS = {"correct": "\u2714", "partial": "\u25d0", "incorrect": "\u2718", "invalid": "!", "missing": "\u2013"}


def _badge(status: str) -> str:
    status = status if status in _MARKS else "invalid"
    return f'<span class="badge {status}">{_MARKS[status]} {status}</span>'


def _stored_math(parts) -> str | None:
    """Rendered math kept in a record (a list of MathML fragments), checked again element by element
    before it reaches a page; None when there is none or it does not pass."""
    if not parts or not isinstance(parts, list) or not all(isinstance(p, str) for p in parts):
        return None
    try:
        return parts_html(parts)
    except UnsafeMath:
        return None


def problem_section(data: Mapping, rendered: Mapping | None, *, level: int = 2) -> str:
    """One graded problem as HTML, from its check data (:func:`robograde.report.result_data`) and
    what :func:`rendered_entries` made of it (None for a record without it: no rendered math)."""
    rendered = rendered if isinstance(rendered, Mapping) else {}
    titles = rendered.get("questions", {}) if isinstance(rendered.get("questions"), Mapping) else {}
    h = f"h{level}"
    out = []
    for q in data.get("questions", []):
        extra = titles.get(q["id"], {}) if isinstance(titles.get(q["id"]), Mapping) else {}
        title = extra.get("title")
        entries_math = extra.get("entries", {}) if isinstance(extra.get("entries"), Mapping) else {}
        verdict = q["verdict"]
        head = f"{q['id']}: {title}" if isinstance(title, str) else str(q["id"])
        how = f" ({q['method']})" if verdict == "correct" else ""
        out.append(f'<section class="question {verdict if verdict in _MARKS else "invalid"}">')
        out.append(f'<{h}><span class="score">{_fmt(q["score"])} / {_fmt(q["max_score"])}</span>'
                   f"{html_text(head)} {_badge(verdict)}<span class=\"note\">{html_text(how)}</span></{h}>")
        if q.get("score_explanation"):
            out.append(f'<p class="note">score: {html_text(q["score_explanation"])}</p>')
        feedback = extra.get("feedback")  # what the table does not show, readable (rendered_entries)
        if not (isinstance(feedback, list) and all(isinstance(f, str) for f in feedback)):
            feedback = [f for f in q.get("feedback", []) if not (verdict == "correct" and f == "Correct.")]
        if feedback:
            out.append('<ul class="feedback">' + "".join(f"<li>{html_text(f)}</li>" for f in feedback) + "</ul>")
        if isinstance(extra.get("written"), str):
            out.append(f'<p class="written">written: <code>{html_text(extra["written"])}</code></p>')
        entries = q.get("entries", [])
        if entries:
            reveal = any(isinstance(m, Mapping) and m.get("expected") for m in entries_math.values())
            out.append('<table class="entries"><colgroup><col class="c-label"><col class="c-verdict"><col>'
                       + ("<col>" if reveal else "") + "</colgroup>")
            out.append("<thead><tr><th>entry</th><th>verdict</th><th>your entry, as read</th>"
                       + ("<th>expected</th>" if reveal else "") + "</tr></thead><tbody>")
            for e in entries:
                m = entries_math.get(e["entry"], {})
                m = m if isinstance(m, Mapping) else {}
                status = e["verdict"] if e["verdict"] in _MARKS else "invalid"
                codes = ", ".join(c for c in e.get("mistakes", []) if c != "unreadable")
                cell = [_badge(status)] + ([f'<div class="note">{html_text(codes)}</div>'] if codes else [])
                read = _stored_math(m.get("read"))
                shown = []
                if read:
                    shown.append(f'<div class="expr">{read}</div>')
                if e.get("error"):
                    shown.append(f'<div class="note">could not be read: {html_text(e["error"])}</div>')
                if isinstance(m.get("written"), str):
                    shown.append(f'<div class="written">written: <code>{html_text(m["written"])}</code></div>')
                elif not read and e.get("written"):
                    shown.append(f'<div class="written">written: <code>{html_text(e["written"])}</code></div>')
                row = (f'<tr class="{status}"><td>{_label_html(e["entry"])}</td><td>{"".join(cell)}</td>'
                       f'<td>{"".join(shown) or "&#8212;"}</td>')
                if reveal:
                    expected = _stored_math(m.get("expected"))
                    row += f'<td>{f"<div class=expr>{expected}</div>" if expected else ""}</td>'
                out.append(row + "</tr>")
            out.append("</tbody></table>")
        out.append("</section>")
    return "\n".join(out)


def solution_page(solution) -> str:
    """``robograde solve --format html``: the answer key, each answer rendered (a symmetric matrix,
    ``SYMMETRIC_ASKS``, shown entry by entry from its upper triangle: ``M[1,2] = M[2,1] = ...``)."""
    from .engine.answers import SYMMETRIC_ASKS

    problem = solution.problem
    title = problem.title or problem.id
    body = [f"<h1>{html_text(title)}</h1>", f'<p class="note">answer key of <code>{html_text(problem.id)}</code></p>']
    if solution.values:
        body.append("<p>at " + ", ".join(f"<code>{html_text(k)} = {html_text(sp.sstr(v))}</code>" for k, v in solution.values) + "</p>")
    shown = [(qid, display_form(problem, decimals(m))) for qid, m in solution.answers]
    if any(d != decimals(m) for (_, d), (_, m) in zip(shown, solution.answers)):
        body.append('<p class="note">notation: c<sub>1</sub> = cos θ<sub>1</sub>, s<sub>12</sub> = sin(θ<sub>1</sub> + '
                    "θ<sub>2</sub>), …; dots are time derivatives</p>")
    for qid, matrix in shown:
        q = problem.question(qid)
        pts = f"{q.points:g} point{'s' if q.points != 1 else ''}"
        body.append(f'<section class="question"><h2><span class="score">{html_text(pts)}</span>{html_text(qid)}: '
                    f"{html_text(describe(q))}</h2>")
        body.append(matrix_html(qid, matrix, symmetric=q.ask in SYMMETRIC_ASKS) + "</section>")
    return page(f"{title}: answer key", "\n".join(body))


def result_page(result, *, reference=None, reveal: bool = False) -> str:
    """``robograde check --format html``: the graded submission, each entry rendered as read."""
    from .report import result_data

    problem = result.problem
    data = result_data(result)
    rendered = rendered_entries(result, reference=reference, reveal=reveal)
    title = problem.title or problem.id
    body = [f"<h1>{html_text(title)}</h1>"]
    who = [f"submission: <code>{html_text(result.source)}</code>"] if result.source else []
    if result.student:
        who.append(f"student: <code>{html_text(result.student)}</code>")
    body.append(f'<p class="note">{html_text(problem.id)}' + ("; " + "; ".join(who) if who else "") + "</p>")
    variant = getattr(result, "variant", None)
    if variant is not None and getattr(variant, "label", ""):  # as the text report says it: whose numbers
        body.append(f'<p class="note">the version of student <code>{html_text(variant.student)}</code>: '
                    f'<code>{html_text(variant.label)}</code></p>')
    body.append(problem_section(data, rendered))
    for note in result.notes:
        body.append(f'<p class="note">note: {html_text(note)}</p>')
    body.append(f'<p class="total">score: {_fmt(result.score)} / {_fmt(result.max_score)}</p>')
    return page(f"{title}: check", "\n".join(body))


def feedback_page(record: Mapping, problems: Mapping[str, Sequence], not_graded: Iterable[Mapping] = (), *,
                  total: float, max_total: float) -> str:
    """``feedback/<student>.html``: one student's feedback of a batch run, from the student's record
    (each problem's check data and rendered entries), with the files that could not be used."""
    student = record["student"]
    body = [f"<h1>Feedback for {html_text(student)}</h1>", f'<p class="total">Total: {_fmt(total)} / {_fmt(max_total)}</p>']
    notes = []
    at_problems = {record["problems"][pid].get("reason") for pid in problems}
    for e in record.get("errors", []):
        notes.append(f"could not use <code>{html_text(e['file'])}</code>: {html_text(e['reason'])}")
    for s in record.get("skipped", []):
        if s["reason"] not in at_problems:
            notes.append(f"not graded: <code>{html_text(s['file'])}</code>: {html_text(s['reason'])}")
    for e in not_graded:
        files = f" ({e['files']} file{'s' if e['files'] != 1 else ''})" if "files" in e else ""
        notes.append(f"not graded: <code>{html_text(e['file'])}</code>{html_text(files)}: {html_text(e['reason'])}")
    for c in record.get("identity", []):
        notes.append(f"<code>{html_text(c['file'])}</code> says <code>student: {html_text(c['claimed'])}</code>; "
                     f"it is graded as {html_text(student)}")
    if notes:
        body.append('<ul class="feedback">' + "".join(f"<li>{n}</li>" for n in notes) + "</ul>")
    for pid in problems:
        entry = record["problems"][pid]
        rendered = entry.get("rendered") if isinstance(entry.get("rendered"), Mapping) else {}
        title = rendered.get("title") if isinstance(rendered.get("title"), str) else None
        score = entry["result"]["score"]
        max_score = entry["result"]["max_score"]
        body.append(f'<section class="problem"><h2><span class="score">{_fmt(score)} / {_fmt(max_score)}</span>'
                    f"{html_text(title or pid)}" + (f' <span class="note">({html_text(pid)})</span>' if title else "") + "</h2>")
        if entry["status"] != "graded" and entry.get("reason"):
            body.append(f"<p>Not graded: {html_text(entry['reason'])}</p>")
        variant = entry.get("variant")
        if isinstance(variant, Mapping) and isinstance(variant.get("label"), str) and variant["label"]:
            body.append(f'<p class="note">your version of the problem: <code>{html_text(variant["label"])}</code></p>')
        body.append(problem_section(entry["result"], rendered, level=3))
        for note in entry["result"].get("notes", []):
            body.append(f'<p class="note">note: {html_text(note)}</p>')
        body.append("</section>")
    return page(f"Feedback for {student}", "\n".join(body))

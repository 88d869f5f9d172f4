"""Rendering results for people and machines: text, LaTeX, JSON, YAML.

Nothing here computes an answer; it only formats :class:`~robograde.solving.Solution`
and grading results. Text output may use Craig's shorthand (c1 = cos(theta1),
s12 = sin(theta1 + theta2)); machine formats always write plain expressions
that sympy can parse (``sin``, ``cos``, ``**``, the problem's own symbol names).
"""

from __future__ import annotations

import json
import re
import textwrap

import sympy as sp
import yaml

from .engine import expected_shape
from .escape import json_text, printable
from .verdicts import entry_label
from .solving import Solution
from .spec import ProblemSpec, Question

__all__ = ["solution_text", "solution_latex", "solution_json", "solution_yaml", "entry_text", "display_form"]

_ASK_TITLES = {
    "mass_matrix": "mass matrix M(q)",
    "velocity_terms": "velocity terms V(q, qd)",
    "gravity_terms": "gravity terms G(q)",
    "joint_torques": "joint torques tau",
    "transform": "transform {to}T{frm}",
    "rotation": "rotation {to}R{frm}",
    "position": "position {to}P{frm} ORG",
    "angular_velocity": "angular velocity of link {link} in frame {{{frame}}}",
    "angular_acceleration": "angular acceleration of link {link} in frame {{{frame}}}",
    "linear_velocity": "linear velocity of the origin of frame {{{link}}}, in frame {{{frame}}}",
    "linear_acceleration": "linear acceleration of the origin of frame {{{link}}}, in frame {{{frame}}}",
    "com_velocity": "velocity of the centre of mass of link {link}, in frame {{{frame}}}",
    "com_acceleration": "acceleration of the centre of mass of link {link}, in frame {{{frame}}}",
    "jacobian": "Jacobian in frame {{{frame}}}",
    "jacobian_derivative": "time derivative of the Jacobian in frame {{{frame}}}",
    "cartesian_mass_matrix": "Cartesian mass matrix M_x in frame {{{frame}}}",
    "cartesian_velocity_terms": "Cartesian velocity terms V_x in frame {{{frame}}}",
    "cartesian_gravity_terms": "Cartesian gravity terms G_x in frame {{{frame}}}",
}


#: The six rows of a Jacobian (or of a Cartesian quantity), named as Craig writes them: linear then angular.
_ROW_NAMES = ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z")


def describe(question: Question) -> str:
    """A one-line description of what a question asks."""
    if question.title:
        return question.title + _pose(question)
    text = _ASK_TITLES[question.ask].format(
        to=question.to_frame, frm=question.from_frame, link=question.link, frame=question.frame
    )
    if question.rows:
        text += f", rows {', '.join(_ROW_NAMES[r] for r in question.rows)}"
    return text + _pose(question)


def _pose(question: Question) -> str:
    """' at theta1 = 30deg, ...' for a numeric question (empty otherwise)."""
    return f" at {question.pose_text()}" if getattr(question, "at", None) is not None else ""


class WrittenDecimal(sp.Symbol):
    """A terminating decimal kept exactly as written (9.81): a symbol, so nothing re-evaluates it.

    Only :func:`decimals` makes these, just before printing; every printer writes the digits
    (plain text and LaTeX as they are, MathML as a number).
    """

    @classmethod
    def class_key(cls):
        return 1, 0, "Number"  # ordered with the numbers: 9.81*g*m, not g*m*9.81

    def _sympystr(self, printer):
        return self.name

    def _pretty(self, printer):
        from sympy.printing.pretty.stringpict import prettyForm

        return prettyForm(self.name)

    def _latex(self, printer):
        return self.name

    def _mathml_presentation(self, printer):
        node = printer.dom.createElement("mn")
        node.appendChild(printer.dom.createTextNode(self.name))
        return node

    def _mathml_content(self, printer):
        node = printer.dom.createElement("cn")
        node.appendChild(printer.dom.createTextNode(self.name))
        return node


def _decimal_text(r: sp.Rational) -> str | None:
    """The exact decimal digits of a positive rational whose denominator is 2^a 5^b, else None."""
    q, places = int(r.q), 0
    twos = fives = 0
    while q % 2 == 0:
        q //= 2
        twos += 1
    while q % 5 == 0:
        q //= 5
        fives += 1
    if q != 1:
        return None
    places = max(twos, fives)
    digits = str(int(r.p) * 10**places // int(r.q)).rjust(places + 1, "0")
    return f"{digits[:-places]}.{digits[-places:]}" if places else digits


def decimals(expr: sp.Basic, written: frozenset = frozenset()) -> sp.Basic:
    """Exact decimal fractions written as the decimals they came from, exactly: 2159/5000 as 0.4318.

    A non-integer rational with a terminating decimal expansion is written so in a problem
    written with decimals (``written``, the exact values of the decimals in the problem file and
    the values: 981/100 is 9.81, 9.81*0.5 is 4.905, 0.5**2 is 0.25), and otherwise when its
    denominator is 1000 or more (2159/5000 is 0.4318); 1/2 and 3/4 of a symbolic problem stay
    fractions, and so do multiples of pi (pi/2). Exponents (x**(1/2)) are never touched. Apply this last, just before printing:
    the result is for reading, not for more algebra.
    """
    memo: dict = {}

    def number(r: sp.Rational) -> sp.Basic:
        if r.is_Integer:
            return r
        size = abs(r)
        if not (written or r.q >= 1000):
            return r
        text = _decimal_text(size)
        if text is None:
            return r
        value = WrittenDecimal(text)
        return -value if r < 0 else value

    def walk(node: sp.Basic) -> sp.Basic:
        if node in memo:
            return memo[node]
        if isinstance(node, sp.Rational):
            out = number(node)
        elif not node.args:
            out = node
        elif node.is_Pow:
            out = node.func(walk(node.args[0]), node.args[1])
        elif node.is_Mul and sp.pi in node.args:  # pi/2 stays pi/2 unless 0.5 was written
            out = node.func(*(a if a.is_Rational and abs(a) not in written else walk(a) for a in node.args))
        else:
            args = tuple(walk(a) for a in node.args)
            out = node if args == node.args else node.func(*args)
        memo[node] = out
        return out

    if isinstance(expr, sp.MatrixBase):
        return sp.ImmutableMatrix(expr.shape[0], expr.shape[1], [walk(e) for e in expr])
    if not expr.has(sp.Rational) or not any(not r.is_Integer for r in expr.atoms(sp.Rational)):
        return expr
    return walk(expr)


def entry_text(expr: sp.Expr, written: frozenset = frozenset()) -> str:
    """One entry as plain text sympy can parse (exact decimal fractions as decimals)."""
    expr = decimals(expr, written)
    return sp.sstr(expr, order="none") if expr.is_Add else sp.sstr(expr)


def _craig_labels(problem: ProblemSpec, expr: sp.Basic) -> dict:
    """cos/sin of sums of revolute angles -> Craig's c1, s12 symbols (none if a label would collide)."""
    robot = problem.robot
    index = {j.q: j.index for j in robot.joints if j.is_revolute}
    if not index or robot.dof > 9:
        return {}
    names = set(robot.symbols())
    mapping = {}
    for f in expr.atoms(sp.sin, sp.cos):
        terms = sp.Add.make_args(f.args[0])
        if not all(t in index for t in terms):
            continue
        label = ("c" if f.func is sp.cos else "s") + "".join(str(index[t]) for t in sorted(terms, key=index.get))
        if label in names:
            return {}  # the shorthand would collide with a real symbol: keep cos/sin
        mapping[f] = sp.Symbol(label)
    return mapping


def _heading(problem: ProblemSpec) -> str:
    """The problem's title and id, or its id alone when it has no title."""
    return f"{problem.title} ({problem.id})" if problem.title else problem.id


def _notation_examples(used: dict) -> str:
    """Two of the shorthand labels a key uses, as what they stand for: the first of one angle and the
    first of a sum (``c1 = cos(theta1), s12 = sin(theta1 + theta2)``), or the first two there are."""
    ordered = sorted(used.items(), key=lambda item: (len(item[1].name), item[1].name[0] != "c", item[1].name))
    single = [item for item in ordered if len(item[1].name) == 2]
    summed = [item for item in ordered if len(item[1].name) > 2]
    chosen = (single[:1] + summed[:1]) if single and summed else ordered[:2]
    return ", ".join(f"{label} = {sp.sstr(f)}" for f, label in chosen)


def display_form(problem: ProblemSpec, expr: sp.Basic) -> sp.Basic:
    """For text display only: Craig's c1, s12 for cos/sin of sums of revolute angles, dotted rates."""
    rename = {}
    for j in problem.robot.joints:
        m = re.fullmatch(r"([A-Za-z]+?)_?(\d+)", j.variable)
        base, idx = (m.group(1), m.group(2)) if m else (j.variable, "")
        sub = f"_{idx}" if idx else ""
        rename[j.qd] = sp.Symbol(f"{base}dot{sub}")
        rename[j.qdd] = sp.Symbol(f"{base}ddot{sub}")
    return expr.xreplace(_craig_labels(problem, expr)).xreplace(rename)


def _headline(problem: ProblemSpec, question: Question) -> str:
    pts = f"{question.points:g} point{'s' if question.points != 1 else ''}"
    return f"{question.id}: {describe(question)} [{pts}]"


def _values_line(solution: Solution) -> str:
    return ", ".join(f"{k} = {sp.sstr(decimals(v, solution.decimals))}" for k, v in solution.values)


def solution_text(solution: Solution, *, shorthand: bool = True, width: int | None = None) -> str:
    """The answer key as readable text with unicode matrices, within ``width`` columns.

    ``width`` defaults to :func:`~robograde.textmatrix.terminal_width` (the terminal's, or 100
    when stdout is not a terminal). A matrix wider than that is printed one entry per block
    (``M[1,2] = M[2,1] = ...`` once for a symmetric matrix), each entry broken at its top-level
    + and −.
    """
    from .engine.answers import SYMMETRIC_ASKS
    from .textmatrix import render_answer, terminal_width

    width = terminal_width() if width is None else width

    def prose(text: str) -> list[str]:  # a sentence wrapped at the width, continued with an indent
        return textwrap.wrap(text, width, subsequent_indent="    ", break_on_hyphens=False) or [""]

    problem = solution.problem
    lines = prose(_heading(problem))
    if solution.values:
        lines += prose("at " + _values_line(solution))
    used = {} if not shorthand else {k: v for _, m in solution.answers for k, v in _craig_labels(problem, m).items()}
    if used:
        lines += prose(f"notation: {_notation_examples(used)}, ...; dots are time derivatives")
    for qid, matrix in solution.answers:
        q = problem.question(qid)
        shown = display_form(problem, matrix) if shorthand else matrix
        shown = decimals(shown, solution.decimals)
        shape = matrix.shape
        lines += ["", *prose(_headline(problem, q))]
        lines += render_answer(shown, lambda r, c: entry_label(qid, (r, c), shape), width,
                               symmetric=q.ask in SYMMETRIC_ASKS)
    for note in getattr(solution, "notes", ()):
        lines += ["", *prose(f"note: {note}")]
    return "\n".join(lines) + "\n"


def _pretty(matrix: sp.MatrixBase, width: int | None = None) -> str:
    """A matrix (or a 1x1 entry) as indented unicode lines within ``width`` columns (see :func:`solution_text`)."""
    from .textmatrix import render_answer, terminal_width

    width = terminal_width() if width is None else width
    shape = matrix.shape
    return "\n".join(render_answer(matrix, lambda r, c: entry_label("", (r, c), shape).lstrip() or "entry", width))


def solution_latex(solution: Solution, *, fragment: bool = False) -> str:
    """The answer key as a complete LaTeX document (``fragment``: only its body, to \\input elsewhere).

    Names as Craig writes them (``I_{zz,1}``, ``\\dot{\\theta}_{1}``, ``c_{12}``); a matrix as one
    ``bmatrix`` when it fits the text width, otherwise its entries one per line in ``align*``,
    long entries broken at their top-level + and −. Compiles with pdflatex (amsmath, geometry).
    """
    from .engine.answers import SYMMETRIC_ASKS
    from .latexdoc import document, latex_names, matrix_block, tex_escape

    problem = solution.problem
    labels: dict = {}
    shown = []
    for qid, matrix in solution.answers:
        mapping = _craig_labels(problem, matrix)
        labels.update(mapping)
        shown.append((qid, decimals(matrix.xreplace(mapping), solution.decimals)))
    names = latex_names(problem, labels)
    title = tex_escape(problem.title or problem.id)
    body = [f"% robograde answer key for {problem.id}"]
    if fragment:
        body.append(rf"\subsection*{{{title}}}")
    if solution.values:
        symbols = problem.robot.symbols()
        values = ", ".join(f"${sp.latex(symbols.get(k, sp.Symbol(k)), symbol_names=names)}"
                           f" = {sp.latex(decimals(v, solution.decimals), symbol_names=names)}$" for k, v in solution.values)
        body += ["", f"At {values}.", ""]
    if labels:
        body += ["", r"Notation: $c_{1} = \cos\theta_{1}$, $s_{12} = \sin(\theta_{1} + \theta_{2})$, \ldots;"
                 r" a dot is a time derivative ($\dot{\theta}_{1}$, $\ddot{\theta}_{1}$).", ""]
    for qid, matrix in shown:
        q = problem.question(qid)
        points = f"{q.points:g} point{'' if q.points == 1 else 's'}"
        body += [
            "",
            f"% question {qid}",
            rf"\paragraph{{{tex_escape(qid)}}} {tex_escape(describe(q))} ({points})",
            *matrix_block(qid, matrix, names, symmetric=q.ask in SYMMETRIC_ASKS),
        ]
    for note in getattr(solution, "notes", ()):
        body += ["", rf"\paragraph{{Note}} {tex_escape(note)}"]
    if fragment:
        return "\n".join(body) + "\n"
    return document(f"Answer key: {title}", body)


def _tex_escape(text: str) -> str:
    """Plain text made safe for LaTeX (see :func:`robograde.latexdoc.tex_escape`)."""
    from .latexdoc import tex_escape

    return tex_escape(text)


def solution_data(solution: Solution, student: str | None = None) -> dict:
    """The JSON/YAML contract: {"problem": id, "answers": {qid: [[entry, ...], ...]}} (and "at", "notes" when there are;
    "student" for the key of one student's version, so that the key is that student's complete submission)."""
    written = getattr(solution, "decimals", frozenset())
    answers = {}
    for qid, matrix in solution.answers:
        answers[qid] = [[entry_text(matrix[r, c], written) for c in range(matrix.shape[1])] for r in range(matrix.shape[0])]
    data = {"problem": solution.problem.id, **({"student": student} if student else {}), "answers": answers}
    if solution.values:
        data["at"] = {k: entry_text(v, written) for k, v in solution.values}
    if getattr(solution, "notes", ()):
        data["notes"] = list(solution.notes)
    return data


def solution_json(solution: Solution, student: str | None = None) -> str:
    return json.dumps(solution_data(solution, student), indent=2, ensure_ascii=False) + "\n"


def solution_yaml(solution: Solution, student: str | None = None) -> str:
    return yaml.safe_dump(solution_data(solution, student), sort_keys=False, allow_unicode=True, width=1000)


# --------------------------------------------------------------------------- grading results

_MARKS = {"correct": "✔", "partial": "◐", "incorrect": "✘", "invalid": "!", "missing": "–"}
_COLOURS = {"correct": "32", "partial": "33", "incorrect": "31", "invalid": "35", "missing": "90"}


def _paint(text: str, status: str, color: bool) -> str:
    return f"\x1b[{_COLOURS[status]}m{text}\x1b[0m" if color else text


def result_text(result, *, color: bool = False, width: int | None = None) -> str:
    """A friendly per-question report of a graded submission, within ``width`` columns.

    Every line is wrapped at ``width`` (default :func:`~robograde.textmatrix.terminal_width`: the
    terminal's, or 100 when stdout is not a terminal), continued with a hanging indent. Expressions
    in feedback are written as the answer key writes them, on one line (:func:`feedback_line`):
    ``Expected: c₂⋅l₁⋅l₂⋅m₂ + l₂²⋅m₂.`` where the JSON report has ``l1*l2*m2*cos(theta2) + l2**2*m2``.
    Every string that can come from a submission (its file name, ``student:`` key, echoed
    answers and messages quoting them) is one line with its control characters shown
    escaped (:func:`~robograde.escape.printable`): only robograde's own colours reach a terminal.
    """
    from .sentences import Sentence
    from .solving import written_decimals
    from .textmatrix import terminal_width

    width = terminal_width() if width is None else width
    problem = result.problem
    esc = printable
    answers = {a.question_id: a for a in getattr(result, "answers", ())}
    lines: list[str] = []
    written: list[frozenset] = []  # the problem's written decimals, found once when a sentence needs them

    def say(text: str, indent: str = "", hanging: str = "    ") -> None:
        lines.extend(textwrap.wrap(text, width, initial_indent=indent, subsequent_indent=hanging,
                                   break_on_hyphens=False) or [indent.rstrip()])

    say(esc(_heading(problem)))
    if result.source:
        who = [f"submission: {esc(result.source)}"] + ([f"student: {esc(result.student)}"] if result.student else [])
        for text in ["  ".join(who)] if len("  ".join(who)) <= width else who:  # the id never split from its name
            say(text)
    if getattr(result, "variant", None) is not None:
        say(f"the version of student {esc(result.variant.student)}: {esc(result.variant.label)}")
    lines.append("")
    for r in result.results:
        v = r.verdict

        def feedback(text: str, prefix: str = "", q=r.question, v=v) -> None:
            if isinstance(text, Sentence) and not written:
                written.append(written_decimals(problem))
            line = feedback_line(problem, text, answers.get(q.id), v.expected_shape, written[0] if written else None)
            say(prefix + esc(line), "    ", "      ")

        mark = _MARKS[v.status]
        how = f" ({v.method})" if v.status == "correct" else ""
        first = len(lines)
        say(f"{mark} {esc(r.question.id)}: {esc(describe(r.question))}: {v.status}{how}, {r.score:g}/{r.max_score:g}")
        lines[first] = _paint(mark, v.status, color) + lines[first][len(mark):]
        if r.explanation:
            say(f"score: {esc(r.explanation)}", "    ", "      ")
        if v.status != "correct":
            for text in v.feedback:
                feedback(text)
            for m in v.mistakes:
                if m.code == "unreadable":  # each unreadable entry has its own line already
                    continue
                if m.message not in v.feedback and not any(m.message in f for f in v.feedback):
                    feedback(m.message, f"[{m.code}] ")
        else:
            for text in v.feedback:
                if text != "Correct.":
                    feedback(text, "note: ")
            for m in v.mistakes:
                feedback(m.message, f"note [{m.code}] ")
    for note in result.notes:
        say(f"note: {esc(note)}")
    lines += [""]
    say(f"score: {result.score:g} / {result.max_score:g}")
    return "\n".join(lines) + "\n"


#: A student's entry with more operations than this is echoed as its plain reading, not rewritten.
MAX_READABLE_OPS = 1500


def feedback_line(problem: ProblemSpec, text: str, answer=None, shape=None, written: frozenset | None = None) -> str:
    """One feedback sentence for people: a :class:`~robograde.sentences.Sentence` with its names and
    expressions written as the key writes them, on one line (Craig's c₁₂, θ̇₁, l₂², see
    :func:`~robograde.readable.one_line`; ``written``: the problem's written decimals,
    :func:`~robograde.solving.written_decimals`, found when not given); an entry read with implicit
    products (``answer``: the question's parsed answer, graded at ``shape``) as its formula reads in
    that form; any other text as it is."""
    from .readable import one_line
    from .sentences import EntryAsRead, Sentence
    from .solving import written_decimals

    if not isinstance(text, Sentence):
        return text
    symbols = problem.robot.symbols()
    written = written_decimals(problem) if written is None else written

    def show(part) -> str:
        if isinstance(part, EntryAsRead):
            formula = _entry_formula(answer, shape, part.index)
            if formula is None or formula.op_count > MAX_READABLE_OPS:
                return part.text
            try:
                return one_line(display_form(problem, formula.to_sympy(symbols, exact=False)), keep_groups=True)
            except (MemoryError, RecursionError):
                raise
            except Exception:  # noqa: BLE001 -- an echo that cannot be rewritten is shown as read, never dropped
                return part.text
        if isinstance(part, sp.Symbol):
            part = symbols.get(part.name, part)
        if isinstance(part, sp.Basic):
            return one_line(display_form(problem, decimals(part, written)), keep_groups=True)
        return str(part)

    return text.readable(show)


def _entry_formula(answer, shape, index):
    """The parsed formula of one entry of ``answer`` as it was graded at ``shape`` (a row given for
    a column read as the column), or None."""
    from .safeexpr import Formula

    rows = getattr(answer, "rows", None)
    if rows is None or shape is None:
        return None
    got = (len(rows), len(rows[0]) if rows else 0)
    r, c = index
    if got == shape:
        cell = rows[r][c]
    elif got == shape[::-1] and 1 in shape:
        cell = rows[c][r]
    else:
        return None
    return cell if isinstance(cell, Formula) else None


def result_data(result) -> dict:
    """The JSON contract of ``robograde check --format json``."""
    questions = []
    for r in result.results:
        v = r.verdict
        questions.append(
            {
                "id": r.question.id,
                "verdict": v.status,
                "score": r.score,
                "max_score": r.max_score,
                "method": v.method,
                "entries": [_entry_data(r.question.id, v, e) for e in v.entries],
                "mistakes": list(v.mistake_codes),
                "feedback": list(v.feedback),
            }
        )
        if r.explanation:
            questions[-1]["score_explanation"] = r.explanation
        if v.rules:
            questions[-1]["feedback_rules"] = [{"rule": m.rule + 1, "message": m.message, "score": m.score} for m in v.rules]
    data = {"problem": result.problem.id, "score": result.score, "max_score": result.max_score, "questions": questions}
    if result.student:
        data["student"] = result.student
    if getattr(result, "variant", None) is not None:
        data["variant"] = result.variant.info()
    if result.notes:
        data["notes"] = list(result.notes)
    if result.keys:
        data["keys"] = [{"question": q, "key": k, "read": read} for q, k, read in sorted(result.keys)]
    return data


def _entry_data(qid: str, verdict, e) -> dict:
    """One entry in the JSON contract: ``entry`` is its name in Craig's 1-based numbering (M[1,2]),
    ``row``/``column`` the same numbers; ``constant`` marks entries whose correct value is a constant."""
    data = {"entry": entry_label(qid, e.index, verdict.expected_shape), "row": e.index[0] + 1, "column": e.index[1] + 1,
            "verdict": e.verdict, "method": e.method, "constant": e.constant}
    if e.mistakes:
        data["mistakes"] = list(e.mistakes)
    if e.message is not None:
        data["error"] = e.message
    if e.read_as is not None:
        data["written"], data["read_as"] = e.read_as
    if e.counterexample:
        data["counterexample"] = {"at": dict(e.counterexample), "answer": None if e.got != e.got else e.got}
    if e.detail:
        data["detail"] = e.detail
    return data


def result_json(result) -> str:
    return json_text(json.dumps(result_data(result), indent=2, ensure_ascii=False)) + "\n"


def template_yaml(problem: ProblemSpec, *, student: str | None = None, notes: tuple[str, ...] = ()) -> str:
    """A blank submission for ``problem``: every question with its shape, the symbols allowed
    (``student``: written as the ``student:`` key; ``notes``: more comment lines, such as whose
    version of a varied problem this is)."""
    robot = problem.robot
    symbols = sorted(robot.symbols())
    lines = [
        f"# robograde submission for {problem.id}: {problem.title}".rstrip(": "),
        *(f"# {note}" for note in notes),
        "# Replace every ~ with an expression: + - * / ** (or ^), numbers, sin cos tan atan2 sqrt exp log ...",
        f"# Symbols: {', '.join(symbols)}",
    ]
    revolute = [j for j in robot.joints if j.is_revolute]
    if revolute:
        first = revolute[0]
        text = f"# Shorthand: c{first.index} = cos({first.variable}), s{first.index} = sin({first.variable})"
        if len(revolute) > 1:
            a, b = revolute[0], revolute[1]
            text += f", c{a.index}{b.index} = cos({a.variable} + {b.variable})"
        lines.append(text)
    if problem.aliases:
        lines.append("# Also accepted: " + ", ".join(f"{a} for {t}" for a, t in problem.aliases))
    lines += [f"problem: {problem.id}", f"student: {json.dumps(student) if student else 'your-id'}", "answers:"]
    for q in problem.questions:
        rows, cols = expected_shape(robot, q)
        numbers = f"; numbers, {q.tolerance.describe()}" if getattr(q, "at", None) is not None else ""
        lines.append(f"  # {q.id}: {describe(q)} ({rows}x{cols}, {q.points:g} point{'' if q.points == 1 else 's'}{numbers})")
        if cols == 1:
            body = "[" + ", ".join(["~"] * rows) + "]"
        else:
            body = "[" + ", ".join("[" + ", ".join(["~"] * cols) + "]" for _ in range(rows)) + "]"
        lines.append(f"  {json.dumps(q.id)}: {body}")  # quoted: YAML would read 01 or true as numbers and booleans
    return "\n".join(lines) + "\n"

"""Safe reading of submissions: YAML answer files into matrices of parsed formulas.

A submission is untrusted text. It is read with the bounded safe YAML loader
of :mod:`robograde.yamlio`, and every answer entry with the whitelist parser
of :mod:`robograde.safeexpr`; nothing in it is ever evaluated as code.

Names are resolved against the problem by :class:`robograde.names.NameResolver`.

An answer that cannot be read makes only its own question invalid; a file
that cannot be used at all raises :class:`~robograde.errors.SubmissionError`.
"""

from __future__ import annotations

import difflib
import hashlib
import os
from dataclasses import dataclass, replace
from typing import Any

from .engine import expected_shape
from .errors import FormulaError, SubmissionError
from .names import ENTRY_LIMITS, NameResolver
from .safeexpr import Formula, parse_formula, parse_matrix
from .spec import ProblemSpec
from .texinput import FORMATS, is_latex, read_latex_answer, read_latex_entry
from .verdicts import entry_label  # noqa: F401 (named here too, where answers are read)
from .yamlio import DateText, YamlLimits, load_yaml_documents, read_text

__all__ = ["Answer", "NOT_READ", "NotRead", "Submission", "Unreadable", "NameResolver", "entry_label", "read_submissions", "parse_submission"]

_SUBMISSION_KEYS = frozenset({"problem", "student", "answers", "notes", "format"})
_LIMITS = ENTRY_LIMITS


@dataclass(frozen=True)
class Unreadable:
    """An answer entry that could not be read: what was written and why it could not be used
    (``message`` does not name the entry; :func:`entry_label` does)."""

    text: str
    message: str
    names: frozenset = frozenset()

    @property
    def implicit(self) -> bool:
        return False

    def __str__(self) -> str:
        return self.text


class NotRead:
    """An entry left unread: its answer has the wrong shape, so none of its entries is parsed
    (the answer is graded ``shape_mismatch`` all the same). One instance, shared."""

    names: frozenset = frozenset()
    implicit = False
    text = ""

    def __str__(self) -> str:
        return ""

    def __repr__(self) -> str:
        return "NOT_READ"


NOT_READ = NotRead()


@dataclass(frozen=True)
class Answer:
    """One submitted answer: its entries (rows of formulas, an :class:`Unreadable` for each entry that
    could not be read, :data:`NOT_READ` for every entry of an answer of the wrong shape) or, when even
    its layout cannot be read, why (``rows`` None, ``error``)."""

    question_id: str
    rows: tuple[tuple[Formula | Unreadable, ...], ...] | None
    error: str | None = None
    case_corrections: tuple[tuple[str, str], ...] = ()
    text: str = ""
    texts: tuple[tuple[str, ...], ...] = ()  # each entry as written (for "read ... as ...")
    key_note: str | None = None  # e.g. the answer was given under 'm' and read as question 'M'
    key: str | None = None  # the key it was given under, when that is not the question id

    @property
    def shape(self) -> tuple[int, int] | None:
        if self.rows is None:
            return None
        return (len(self.rows), len(self.rows[0]) if self.rows else 0)

    @property
    def unreadable(self) -> tuple[tuple[tuple[int, int], Unreadable], ...]:
        """Every entry that could not be read, with its (row, column), in reading order."""
        if self.rows is None:
            return ()
        return tuple(((r, c), e) for r, row in enumerate(self.rows) for c, e in enumerate(row) if isinstance(e, Unreadable))


@dataclass(frozen=True)
class Submission:
    """A student's answers to one problem."""

    problem_id: str
    student: str | None
    answers: tuple[Answer, ...]
    source: str | None = None
    digest: str = ""
    unknown_questions: tuple[str, ...] = ()
    #: (question id, answer key): an answer under an unknown key was probably meant for that question
    misplaced: tuple[tuple[str, str], ...] = ()

    def answer(self, qid: str) -> Answer | None:
        for a in self.answers:
            if a.question_id == qid:
                return a
        return None

    def misplaced_note(self, qid: str) -> str | None:
        """For an unanswered question: "an answer was given under 'Jacobian'; did you mean 'J'?" (or None)."""
        key = dict(self.misplaced).get(qid)
        return None if key is None else f"An answer was given under {key!r}; did you mean {qid!r}?"


def _entry_text(value: Any) -> str:
    if value is None:
        raise FormulaError("this entry is empty; every entry needs a value (0 where it is zero)")
    if isinstance(value, bool):
        raise FormulaError(f"expected a number or an expression, got {str(value).lower()}")
    if isinstance(value, (int, float)):
        return repr(value) if isinstance(value, float) else str(value)
    if isinstance(value, DateText):  # not the memo's text: a quoted "2024-01-01" is a formula
        parse_formula(value)  # raises the message for a date
    if isinstance(value, str):
        return value
    raise FormulaError(f"expected a number or an expression, got a {type(value).__name__}")


def _written(value: Any) -> str:
    try:
        return _short(_entry_text(value))
    except FormulaError:
        return "~" if value is None else _short(value)


#: At most this many characters of entries are parsed per answer (a formula's tokens are fewer).
MAX_ANSWER_CHARS = ENTRY_LIMITS.max_chars


def _fits(got: tuple[int, int], expected: tuple[int, int] | None) -> bool:
    """Whether an answer laid out as ``got`` is read for a question of shape ``expected``:
    the same shape, or a row given for a column (graded as the column)."""
    return expected is None or got == expected or (got == expected[::-1] and 1 in expected)


def _unread(qid: str, value: Any, shape: tuple[int, int]) -> Answer:
    """An answer of the wrong shape: its layout, without parsing a single entry."""
    row = (NOT_READ,) * shape[1]
    return Answer(qid, (row,) * shape[0], None, (), _short(value), (("",) * shape[1],) * shape[0])


def _read_answer(qid: str, value: Any, resolver: NameResolver, expected: tuple[int, int] | None = None,
                 fmt: str | None = None) -> Answer:
    """Parse one answer. An entry that cannot be read becomes :class:`Unreadable` (its message names the
    entry, M[1,2]) and the other entries are still read; an answer whose layout cannot be read is invalid.

    The layout comes first: an answer given as YAML lists whose shape is not ``expected`` (nor the row
    for an expected column) is not parsed at all; of an answer's entries at most
    :data:`MAX_ANSWER_CHARS` characters are read in all, in reading order (an entry that would go
    beyond is unreadable, the others are read); a string is bounded by the same number of characters.
    """
    hits: set = set()

    def resolve(name: str):
        return resolver(name, hits)

    def entry(v: Any, index: tuple[int, int], shape: tuple[int, int]) -> Formula | Unreadable:
        try:
            text = _entry_text(v)  # LaTeX (a backslash, '$', a brace, or format: latex) goes through texinput
            return read_latex_entry(text, resolver, hits) if is_latex(text, fmt) else resolver.parse(text, hits)
        except FormulaError as exc:
            return Unreadable(_written(v), str(exc))

    try:
        if isinstance(value, str):
            try:
                if is_latex(value, fmt):
                    rows, texts = read_latex_answer(value, resolver, hits)
                else:
                    rows = parse_matrix(value, resolve=resolve, limits=_LIMITS, degrees=True, implicit=True)
                    texts = [[str(f) for f in row] for row in rows]
            except FormulaError as exc:
                # the layout may still be readable: then only the entries that cannot be read are lost
                grid = None if is_latex(value, fmt) or len(value) > MAX_ANSWER_CHARS else split_matrix_text(value)
                if grid is None:
                    raise FormulaError(f"answers.{qid}: {exc}") from None
                shape = (len(grid), len(grid[0]))
                rows = [[entry(v, (i, j), shape) for j, v in enumerate(r)] for i, r in enumerate(grid)]
                texts = [[_short(v) for v in r] for r in grid]
        elif isinstance(value, list):
            if not value:
                raise FormulaError(f"answers.{qid}: an empty list is not an answer")
            if all(isinstance(r, list) for r in value):
                widths = {len(r) for r in value}
                if len(widths) != 1 or 0 in widths:
                    raise FormulaError(f"answers.{qid}: rows have {sorted(widths)} entries; a matrix needs rows of equal length")
                shape = (len(value), len(value[0]))
                grid = value
            elif any(isinstance(r, (list, dict)) for r in value):
                raise FormulaError(
                    f"answers.{qid}: mixes rows and entries; write a list of rows [[a, b], [c, d]] or a flat column [a, b]"
                )
            else:
                shape = (len(value), 1)
                grid = [[v] for v in value]
            if not _fits(shape, expected):
                return _unread(qid, value, shape)
            # at most MAX_ANSWER_CHARS characters of entries are read per answer, in reading order: an
            # entry that would go beyond is not read (and loses only itself), the others are
            budget = MAX_ANSWER_CHARS
            rows = []
            for i, r in enumerate(grid):
                row = []
                for j, v in enumerate(r):
                    size = len(v) if isinstance(v, str) else 8
                    if size > budget:
                        row.append(Unreadable(_written(v), f"the entries of {qid} hold more than "
                                              f"{MAX_ANSWER_CHARS:,} characters in all, and this one ({size:,}) goes "
                                              "beyond them, so it is not read; simplify it"))
                        continue
                    budget -= size
                    row.append(entry(v, (i, j), shape))
                rows.append(row)
            texts = [[_written(v) for v in r] for r in grid]
        else:
            rows = [[entry(value, (0, 0), (1, 1))]]
            texts = [[_written(value)]]
    except FormulaError as exc:
        return Answer(qid, None, error=str(exc), text=_short(value))
    return Answer(
        qid, tuple(tuple(r) for r in rows), None, tuple(sorted(hits)), _short(value), tuple(tuple(t) for t in texts)
    )


def split_matrix_text(text: str) -> list[list[str]] | None:
    """The entries of a matrix written as one string, by its brackets, commas and semicolons alone
    (no entry is parsed): ``[[a, b], [c, d]]``, ``Matrix([[a, b], [c, d]])``, ``[a, b; c, d]``,
    ``[a, b, c]`` (a column). None when the layout itself is not one of these, or not rectangular."""
    t = text.strip()
    if t.startswith("Matrix(") and t.endswith(")"):
        t = t[len("Matrix("):-1].strip()
    if not (t.startswith("[") and t.endswith("]")):
        return None
    inner = t[1:-1]
    depth, parts, start = 0, [], 0
    items: list[str] = []
    for i, ch in enumerate(inner):  # top-level items of the outer list
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
            if depth < 0:
                return None
        elif depth == 0 and ch in ",;":
            items.append(inner[start:i])
            parts.append(ch)
            start = i + 1
    if depth != 0:
        return None
    items.append(inner[start:])
    items = [x.strip() for x in items]
    if not items or any(not x for x in items):
        return None
    if all(x.startswith("[") and x.endswith("]") for x in items) and ";" not in parts:
        grid = [split_matrix_text(x) for x in items]
        if any(g is None or any(len(r) != 1 for r in g) for g in grid):
            return None
        rows = [[r[0] for r in g] for g in grid]  # each inner list is a row
    elif ";" in parts:
        rows, row = [], [items[0]]
        for sep, x in zip(parts, items[1:]):
            if sep == ";":
                rows.append(row)
                row = [x]
            else:
                row.append(x)
        rows.append(row)
    else:
        rows = [[x] for x in items]  # a flat list is a column
    if len({len(r) for r in rows}) != 1:
        return None
    return rows


def _blank(value: Any) -> bool:
    """An answer left as the template wrote it (null entries only) counts as not given."""
    if value is None:
        return True
    if isinstance(value, list):
        return bool(value) and all(_blank(v) for v in value)
    return False


def _short(value: Any) -> str:
    text = value if isinstance(value, str) else repr(value)
    return text if len(text) <= 200 else text[:197] + "..."


def parse_submission(
    data: Any, problem: ProblemSpec, *, source: str | None = None, digest: str = "", resolver: NameResolver | None = None
) -> Submission:
    """Validate one submission document for ``problem``; unreadable answers become invalid answers."""
    if not isinstance(data, dict):
        raise SubmissionError.at(source, (), f"expected a mapping with 'problem' and 'answers', got {type(data).__name__}")
    unknown = [k for k in data if k not in _SUBMISSION_KEYS]
    if unknown:
        raise SubmissionError.at(
            source, (str(unknown[0]),), f"unknown key{_did_you_mean(str(unknown[0]), sorted(_SUBMISSION_KEYS))} "
            f"(allowed: {', '.join(sorted(_SUBMISSION_KEYS))})"
        )
    pid = data.get("problem", problem.id)
    if not isinstance(pid, str):
        raise SubmissionError.at(source, ("problem",), f"expected the problem id as text, got {pid!r}")
    if pid != problem.id:
        raise SubmissionError.at(source, ("problem",), f"this submission is for {pid!r}, not for {problem.id!r}")
    from .yamlio import as_written  # an id is text as written: 0012345 is not the octal number 5349

    student = as_written(data, "student")
    if student is not None and not isinstance(student, (str, int)):
        raise SubmissionError.at(source, ("student",), f"expected a student id as text, got {student!r}")
    answers = data.get("answers")
    if not isinstance(answers, dict):
        raise SubmissionError.at(source, ("answers",), "expected a mapping from question ids to answers")
    fmt = data.get("format")
    if fmt is not None and fmt not in FORMATS:
        raise SubmissionError.at(source, ("format",), f"expected {' or '.join(FORMATS)}, got {fmt!r}")
    resolver = resolver or NameResolver(problem)
    keys = _match_question_keys(problem, [str(k) for k in answers])
    parsed = []
    for key, value in answers.items():
        qid, note = keys.get(str(key), (None, None))
        if qid is not None and not _blank(value):
            answer = _read_answer(qid, value, resolver, expected_shape(problem.robot, problem.question(qid)), fmt)
            parsed.append(replace(answer, key_note=note, key=str(key)) if note else answer)
    extra = tuple(sorted(str(k) for k in answers if str(k) not in keys))
    misplaced = _misplaced(problem, extra, {a.question_id for a in parsed})
    return Submission(pid, None if student is None else str(student), tuple(parsed), source, digest, extra, misplaced)


#: Words students use as answer keys for what a kind of question asks.
_ASK_WORDS = {
    "mass_matrix": ("mass", "massmatrix", "inertia", "m_q", "mq"),
    "velocity_terms": ("velocity", "velocityterms", "coriolis", "centrifugal", "v_q", "vq", "c"),
    "gravity_terms": ("gravity", "gravityterms", "g_q", "gq"),
    "joint_torques": ("tau", "torque", "torques", "jointtorques", "t"),
    "jacobian": ("jacobian", "j"),
    "jacobian_derivative": ("jdot", "jd", "jacobianderivative", "jacobian_dot"),
    "transform": ("transform", "t", "h"),
    "rotation": ("rotation", "r"),
    "position": ("position", "p"),
    "cartesian_mass_matrix": ("mx", "m_x", "cartesianmass"),
    "cartesian_velocity_terms": ("vx", "v_x", "cartesianvelocity"),
    "cartesian_gravity_terms": ("gx", "g_x", "cartesiangravity"),
}


def _squash(key: str) -> str:
    return "".join(ch for ch in key.lower() if ch.isalnum())


def _did_you_mean(key: str, allowed: list[str]) -> str:
    """'; did you mean 'answers'?' for a near miss of an allowed key (answer, Answers), else ''."""
    folded = {a.casefold(): a for a in allowed}
    close = difflib.get_close_matches(key.strip().casefold(), list(folded), n=1, cutoff=0.75)
    return f"; did you mean {folded[close[0]]!r}?" if close else ""


def _match_question_keys(problem: ProblemSpec, keys: list[str]) -> dict[str, tuple[str, str | None]]:
    """Answer key -> (question id, note). An exact id wins; otherwise a key equal to exactly one unanswered
    question's id up to letter case and the spaces around it is read as that question, with a note saying so."""
    ids = [q.id for q in problem.questions]
    out = {k: (k, None) for k in keys if k in ids}
    taken = {qid for qid, _ in out.values()}
    for k in keys:
        if k in out:
            continue
        near = k.strip().lower()
        same = [q for q in ids if q.lower() == near and q not in taken]
        if len(same) == 1 and sum(1 for other in keys if other.strip().lower() == near and other not in ids) == 1:
            why = "question ids are case-sensitive" if k.strip() == k else "without the spaces around it"
            out[k] = (same[0], f"the answer was given under {k!r} and read as question {same[0]!r} ({why})")
            taken.add(same[0])
    return out


def _misplaced(problem: ProblemSpec, extra: tuple[str, ...], answered: set[str]) -> tuple[tuple[str, str], ...]:
    """For each unanswered question, the unknown key that was probably meant for it (never graded as it)."""
    notes = []
    unanswered = [q for q in problem.questions if q.id not in answered]
    for q in unanswered:
        words = {_squash(q.id), *(_ASK_WORDS.get(q.ask, ()))}
        if q.title:
            words.add(_squash(q.title))
        hits = [k for k in extra if _squash(k) in words]
        if not hits:
            close = difflib.get_close_matches(q.id, list(extra), n=1, cutoff=0.75)
            only_close = close and difflib.get_close_matches(close[0], [u.id for u in problem.questions], n=1, cutoff=0.75) == [q.id]
            hits = close if only_close else []
        if hits:
            notes.append((q.id, hits[0]))
    return tuple(notes)


def _not_a_submission(doc: Any) -> str | None:
    """Why a document is no submission at all (None when it is one, or was probably meant as one:
    it has ``answers:`` or ``problem:``, or a key spelled nearly so, such as ``Answer:``)."""
    if isinstance(doc, dict):
        keys = [str(k) for k in doc]
        if any(difflib.get_close_matches(_squash(k), ["answers", "problem"], n=1, cutoff=0.8) for k in keys):
            return None
        shown = ", ".join(keys[:5]) + (", ..." if len(keys) > 5 else "")
        return f"not a submission: it has no 'answers:' (its keys: {shown})"
    what = "a list" if isinstance(doc, list) else "text" if isinstance(doc, str) else "a single value"
    return f"not a submission: it holds {what}, not a mapping with 'answers:'"


def read_submissions(
    path: str | os.PathLike,
    problems: dict[str, ProblemSpec],
    limits: YamlLimits = YamlLimits(),
    *,
    others: str = "refuse",
    resolvers: dict[str, NameResolver] | None = None,
    name: str | None = None,
    skipped: list | None = None,
    strays: list | None = None,
    no_links: bool = False,
) -> list[Submission]:
    """Every submission document in a file, each matched to its problem by id.

    With a single problem, a document without ``problem:`` is taken to be for
    it. A document for a problem not in ``problems`` is refused, or skipped
    with ``others="skip"`` (a student's file holding several problems); each
    skipped document's (source, problem id) is appended to ``skipped`` when given.
    When ``strays`` is given, a document that is no submission at all (a
    student's ``notes.yaml``, an editor's ``.yaml`` settings: no ``answers:``
    nor ``problem:``) is skipped too, its (source, reason) appended to ``strays``.

    A ``.json`` file is read by the same safe YAML loader (JSON is YAML). A
    file whose one document is a list of mappings holds one submission per
    item, like documents separated by ``---``. ``name`` is how messages and
    sources name the file (default: its path).
    """
    source = name or os.fspath(path)
    try:
        text = read_text(os.fspath(path), error=SubmissionError, max_bytes=limits.max_bytes, no_links=no_links)
    except SubmissionError as exc:  # named as the caller names the file
        from .errors import Complaint

        raise SubmissionError([Complaint(source, c.path, c.message) for c in exc.complaints]) from None
    if os.fspath(path).casefold().endswith(".json"):
        text = text.replace("\t", " ")  # tabs are only whitespace in valid JSON; YAML refuses them as indentation
    documents = load_yaml_documents(text, source=source, error=SubmissionError, limits=limits)
    if len(documents) == 1 and isinstance(documents[0], list) and documents[0] and all(isinstance(d, dict) for d in documents[0]):
        documents = documents[0]
    if not documents:
        raise SubmissionError.at(source, (), "the file holds no answers")
    out = []
    for k, doc in enumerate(documents):
        doc_source = source if len(documents) == 1 else f"{source} (document {k + 1})"
        stray = _not_a_submission(doc) if strays is not None else None
        if stray is not None:
            strays.append((doc_source, stray))
            continue
        pid = doc.get("problem") if isinstance(doc, dict) else None
        if pid is not None and not isinstance(pid, str):
            raise SubmissionError.at(doc_source, ("problem",), f"expected the problem id as text, got {pid!r}")
        if pid is None and len(problems) == 1:
            problem = next(iter(problems.values()))
        elif pid in problems:
            problem = problems[pid]
        elif others == "skip" and isinstance(pid, str):
            if skipped is not None:
                skipped.append((doc_source, pid))
            continue
        else:
            known = ", ".join(sorted(problems))
            if pid is None:  # several problems are graded: the document must say which it answers
                raise SubmissionError.at(doc_source, ("problem",), f"missing: say which problem this answers, one of: {known}")
            raise SubmissionError.at(doc_source, ("problem",), f"unknown problem {pid!r}; expected one of: {known}")
        digest = hashlib.sha256(repr(doc).encode()).hexdigest()
        resolver = (resolvers or {}).get(problem.id)
        out.append(parse_submission(doc, problem, source=doc_source, digest=digest, resolver=resolver))
    return out

"""Grading: a submission's verdicts turned into scored, immutable results.

:func:`grade_submission` compares every question of a problem with the
submitted answer and returns a :class:`SubmissionResult`. Scores are
computed by the results themselves from the question's points and scoring
policy (``scoring:`` in the problem file, per question or for all):

- ``per_entry`` (the default): credit follows the work. Entries whose
  correct value is a constant (the zeros of a Jacobian, the 1 in the corner
  of a transform) earn nothing by themselves but cost when wrong. With n
  non-constant entries, of which k are right, and w constant entries wrong
  (or unreadable), of m constant entries, the score is
  points x max(0, k/n - w/(n + m)): each right non-constant entry earns its share, each wrong
  constant entry costs one entry's worth of the whole answer. A question whose
  correct answer is entirely constant (G = 0) is graded as a whole: all
  right or nothing.
- ``every_entry``: points x (share of all entries right), every entry
  counting the same, constants included.
- ``all_or_nothing``: the points only when every entry is right.

Whatever the policy, work must be shown: constant-valued questions earn their
points only when some entry whose value is not a constant earned credit
somewhere in the submission, so a blank, all-zero or zero-filled submission
scores 0. Each result says how its score came about (:attr:`QuestionResult.explanation`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .compare import ProblemReference, Verdict, compare
from .errors import SubmissionError
from .parse import Submission, Unreadable, read_submissions
from .spec import ProblemSpec, Question
from .variants import TEMPLATE_STUDENT, Variant, require_secret, variant

__all__ = ["QuestionResult", "SubmissionResult", "check_file", "grade_submission"]


def _share(points: float, k: int, n: int) -> str:
    return f"{k}/{n} of {points:g}"


@dataclass(frozen=True)
class QuestionResult:
    """One question's verdict and the points it is worth.

    ``work_shown`` is False when every entry the submission gives anywhere is a constant; then a
    question whose correct answer is constant earns nothing (see the module docstring).
    """

    question: Question
    verdict: Verdict
    work_shown: bool = True

    @property
    def max_score(self) -> float:
        return self.question.points

    @property
    def _counts(self) -> tuple[int, int, int, int]:
        """(non-constant entries, of them right, constant entries, of them wrong or unreadable)."""
        entries = self.verdict.entries
        varying = [e for e in entries if not e.constant]
        constant = [e for e in entries if e.constant]
        return (len(varying), sum(e.verdict == "correct" for e in varying),
                len(constant), sum(e.verdict != "correct" for e in constant))

    @property
    def rule(self):
        """The instructor's feedback rule that gives this question a score (the first matching one
        with points or credit), or None."""
        return next((m for m in self.verdict.rules if m.score is not None), None)

    @property
    def rule_score(self) -> float | None:
        """What the matching rule gives (between 0 and the question's points), or None."""
        rule = self.rule
        return None if rule is None else round(min(max(rule.score, 0.0), self.max_score), 6)

    @property
    def score(self) -> float:
        """The comparison's score (:attr:`graded_score`), raised to what a matching feedback rule
        gives when that is more. A rule is how an anticipated wrong answer earns partial credit; it
        never lowers a score, since the comparison has already priced each wrong entry (a rule below
        it would charge the same slip twice)."""
        given = self.rule_score
        graded = self.graded_score
        return graded if given is None else max(given, graded)

    @property
    def graded_score(self) -> float:
        """The score the comparison gives, before any feedback rule sets it."""
        status = self.verdict.status
        if status in ("invalid", "missing") and not self.verdict.entries:
            return 0.0
        scoring = self.question.scoring
        if scoring == "all_or_nothing" or (scoring == "per_entry" and self.verdict.constant_valued):
            if status == "correct" and (self.work_shown or not self.verdict.constant_valued):
                return self.max_score
            return 0.0
        if scoring == "every_entry":
            return round(self.max_score * self.verdict.fraction_correct, 6)
        n, k, m, w = self._counts
        if n == 0:  # no entries could be compared (a wrong shape)
            return 0.0
        return round(self.max_score * max(0.0, k / n - w / (n + m)), 6)

    @property
    def explanation(self) -> str | None:
        """One sentence saying how the score came about, when it is not simply full marks or nothing given."""
        rule = self.rule
        if rule is not None:
            graded, given, pts = self.graded_score, self.rule_score, self.max_score
            named = f"The instructor's feedback rule {rule.rule + 1} for question {self.question.id} matches this answer"
            if given > graded:
                return f"{named} and gives it {given:g} of {pts:g} (graded entry by entry it would score {graded:g})."
            if given == graded:
                return f"{named}; it gives the same score, {given:g} of {pts:g}."
            return (f"{named}; it gives {given:g} of {pts:g}, less than the {graded:g} of {pts:g} the answer earns entry "
                    "by entry, which stands (a rule raises a score, never lowers it).")
        return self._graded_explanation

    @property
    def _graded_explanation(self) -> str | None:
        v, pts = self.verdict, self.max_score
        if not v.entries or v.status == "missing":
            return None
        scoring = self.question.scoring
        if v.constant_valued and scoring != "every_entry":
            if v.status == "correct" and not self.work_shown:
                return ("No credit: a question whose correct answer is constant earns its points only alongside "
                        "credited work elsewhere (some right entry whose value is not a constant).")
            if scoring == "per_entry" and v.status != "correct":
                return f"The correct answer is all constants, so this question is graded as a whole: 0 of {pts:g}."
            return None
        if v.status == "correct" or scoring == "all_or_nothing":
            return None if v.status == "correct" else f"All or nothing: 0 of {pts:g}."
        if scoring == "every_entry":
            right = sum(e.verdict == "correct" for e in v.entries)
            return f"{right} of {len(v.entries)} entries right: {_share(pts, right, len(v.entries))} = {self.score:g}."
        n, k, m, w = self._counts
        text = f"{k} of {n} entries with a non-constant value right"
        if w:
            text += (f", {w} of {m} constant entries (0 or a number) wrong or unreadable, each costing one entry's worth "
                     f"(1/{n + m} of the points): ({k}/{n} - {w}/{n + m}) of {pts:g} = {self.score:g}.")
            return text
        if m:
            text += " (constant entries, 0 or a number, earn nothing by themselves)"
        return text + f": {k}/{n} of {pts:g} = {self.score:g}."


@dataclass(frozen=True)
class SubmissionResult:
    """The graded submission: one result per question of the problem, in the problem's order."""

    problem: ProblemSpec
    student: str | None
    results: tuple[QuestionResult, ...]
    source: str | None = None
    notes: tuple[str, ...] = ()
    #: (question id, key written, read as that question?): answers given under a key that is not the
    #: question's id, read as it (another letter case) or only pointed out (``Jacobian`` for ``J``)
    keys: tuple[tuple[str, str, bool], ...] = ()
    #: the submission's answers as read (:class:`~robograde.parse.Answer`), for reports that render them (HTML)
    answers: tuple = field(default=(), compare=False, repr=False)
    #: the student's version of a varied problem that was graded (a :class:`robograde.variants.Variant`)
    variant: Variant | None = field(default=None, compare=False)

    @property
    def score(self) -> float:
        return round(sum(r.score for r in self.results), 6)

    @property
    def max_score(self) -> float:
        return round(sum(r.max_score for r in self.results), 6)

    @property
    def all_correct(self) -> bool:
        return all(r.verdict.status == "correct" for r in self.results)


def _shows_work(submission: Submission, problem: ProblemSpec | None = None) -> bool:
    """Whether some entry of some answer uses a symbol (is not a constant such as 0 or 1), or is a
    number other than 0 answering a numeric question (which asks for numbers)."""
    numeric = {q.id for q in problem.questions if q.at is not None} if problem is not None else set()

    def work(a, f) -> bool:
        if isinstance(f, Unreadable) or not hasattr(f, "names") or not hasattr(f, "evaluate"):
            return False  # unreadable, or not read at all (an answer of the wrong shape: NotRead)
        if f.names:
            return True
        if a.question_id in numeric:
            with np.errstate(all="ignore"):
                value = np.asarray(f.evaluate({}), dtype=float)
            return bool(np.all(np.isfinite(value)) and np.any(value != 0))
        return False

    return any(work(a, f) for a in submission.answers if a.rows is not None for row in a.rows for f in row)


def grade_submission(
    submission: Submission,
    reference: ProblemReference,
    *,
    symbolic_budget: float | None = 1.0,
    reveal: bool = False,
    variant: Variant | None = None,
) -> SubmissionResult:
    """Grade every question of the reference's problem against ``submission`` (``variant``: the
    student's version of a varied problem that the reference is of, reported with the result)."""
    problem = reference.problem
    reveal = reveal and problem.reveal
    verdicts = []
    for question in problem.questions:
        answer = submission.answer(question.id)
        verdict = compare(
            answer,
            reference.question(question.id),
            seed_text=_answer_seed(answer),
            symbolic_budget=symbolic_budget,
            reveal=reveal,
        )
        notes = [n for n in (answer.key_note if answer else submission.misplaced_note(question.id),) if n]
        if notes:
            verdict = replace(verdict, feedback=(*verdict.feedback, *notes))
        verdicts.append((question, verdict))
    # work is shown when some entry whose value is not a constant earned credit (or a numeric
    # question, which asks for numbers, was answered right with a number other than 0)
    work = _shows_work(submission, problem) and any(
        any(e.verdict == "correct" and not e.constant for e in v.entries) or (q.at is not None and v.status == "correct")
        for q, v in verdicts
    )
    results = [QuestionResult(q, v, work) for q, v in verdicts]
    misplaced = {key for _, key in submission.misplaced}
    notes = tuple(f"answer to unknown question {q!r} ignored" for q in submission.unknown_questions if q not in misplaced)
    keys = tuple((a.question_id, a.key, True) for a in submission.answers if a.key is not None)
    keys += tuple((qid, key, False) for qid, key in submission.misplaced)
    return SubmissionResult(problem, submission.student, tuple(results), submission.source, notes, keys,
                            answers=submission.answers, variant=variant if variant is not None and variant.values else None)


def _answer_seed(answer) -> str:
    """What a question's sample points are drawn from besides the problem: that answer's own entries
    as written (an answer written as one string: its entries as read) with their white space
    taken out, so no other answer of the document, nor the answer's spacing, moves them."""
    if answer is None:
        return ""
    if answer.rows is None:
        return answer.text
    texts = answer.texts or tuple(tuple(str(f) for f in row) for row in answer.rows)
    return "\x00".join("\x01".join("".join(t.split()) for t in row) for row in texts)


def _one_submission(problem: ProblemSpec, path, ref: ProblemReference) -> tuple[Submission, tuple[str, ...]]:
    """The file's document for ``problem``, and a note for each of its documents for other problems
    (not checked here, and said so: no document of the file passes unmentioned)."""
    skipped: list = []
    submissions = read_submissions(path, {problem.id: problem}, others="skip", resolvers={problem.id: ref.resolver},
                                   skipped=skipped)
    if not submissions:
        read_submissions(path, {problem.id: problem})  # raises the error naming the problem the file is for
    if len(submissions) != 1:
        raise SubmissionError.at(
            str(path), ("problem",), f"expected one submission for {problem.id!r}, found {len(submissions)}"
        )
    notes = tuple(f"{source} answers problem {pid!r}, not {problem.id!r}: not checked here (check it against "
                  f"{pid}'s problem file)" for source, pid in skipped)
    return submissions[0], notes


def _with_notes(result: SubmissionResult, notes: tuple[str, ...]) -> SubmissionResult:
    return replace(result, notes=(*result.notes, *notes)) if notes else result


def check_file(
    problem: ProblemSpec,
    path,
    *,
    reveal: bool = False,
    symbolic_budget: float | None = 1.0,
    reference: ProblemReference | None = None,
    student: str | None = None,
    secret: bytes | None = None,
) -> SubmissionResult:
    """Read a submission file and grade its document for ``problem`` (``robograde check``).

    A varied problem is graded in one student's version: ``student``'s, else that of the
    submission's ``student:`` key (the result's ``variant`` says which); without a course
    ``secret``, or without a student, it is refused.
    """
    if problem.variation:
        require_secret(problem, secret)
        if student is None:  # whose version: the submission says (read against the problem as it is)
            student = _one_submission(problem, path, ProblemReference(problem, exact={}))[0].student
            if student is None or not str(student).strip() or str(student).strip() == TEMPLATE_STUDENT:
                said = "has no student: key" if student is None or not str(student).strip() else \
                    f"has student: {TEMPLATE_STUDENT}, as the template writes it"
                raise SubmissionError.at(str(path), ("student",), (
                    f"{problem.id} varies per student, and this file {said}: write your student id there "
                    "(the one your version was made for), or give --student ID"))
        version = variant(problem, secret, student)
        ref = (reference or ProblemReference(problem)).specialise(version.problem, version.values)
        sub, notes = _one_submission(version.problem, path, ref)
        return _with_notes(grade_submission(sub, ref, symbolic_budget=symbolic_budget, reveal=reveal, variant=version), notes)
    ref = reference or ProblemReference(problem)
    sub, notes = _one_submission(problem, path, ref)
    return _with_notes(grade_submission(sub, ref, symbolic_budget=symbolic_budget, reveal=reveal), notes)

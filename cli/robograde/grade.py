"""Grading: a submission's verdicts turned into scored, immutable results.

:func:`grade_submission` compares every question of a problem with the
submitted answer and returns a :class:`SubmissionResult`. Scores are
computed by the results themselves from the question's points and scoring
policy:

- ``per_entry``: points x (share of entries correct);
- ``all_or_nothing``: the points only when every entry is correct.
"""

from __future__ import annotations

from dataclasses import dataclass

from .compare import ProblemReference, Verdict, compare
from .errors import SubmissionError
from .parse import Submission, read_submissions
from .spec import ProblemSpec, Question

__all__ = ["QuestionResult", "SubmissionResult", "check_file", "grade_submission"]


@dataclass(frozen=True)
class QuestionResult:
    """One question's verdict and the points it is worth."""

    question: Question
    verdict: Verdict

    @property
    def max_score(self) -> float:
        return self.question.points

    @property
    def score(self) -> float:
        if self.verdict.status in ("invalid", "missing"):
            return 0.0
        if self.question.scoring == "all_or_nothing":
            return self.max_score if self.verdict.status == "correct" else 0.0
        return round(self.max_score * self.verdict.fraction_correct, 6)


@dataclass(frozen=True)
class SubmissionResult:
    """The graded submission: one result per question of the problem, in the problem's order."""

    problem: ProblemSpec
    student: str | None
    results: tuple[QuestionResult, ...]
    source: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def score(self) -> float:
        return round(sum(r.score for r in self.results), 6)

    @property
    def max_score(self) -> float:
        return round(sum(r.max_score for r in self.results), 6)

    @property
    def all_correct(self) -> bool:
        return all(r.verdict.status == "correct" for r in self.results)


def grade_submission(
    submission: Submission,
    reference: ProblemReference,
    *,
    symbolic_budget: float | None = 1.0,
    reveal: bool = False,
) -> SubmissionResult:
    """Grade every question of the reference's problem against ``submission``."""
    problem = reference.problem
    reveal = reveal and problem.reveal
    results = []
    for question in problem.questions:
        verdict = compare(
            submission.answer(question.id),
            reference.question(question.id),
            seed_text=submission.digest,
            symbolic_budget=symbolic_budget,
            reveal=reveal,
        )
        results.append(QuestionResult(question, verdict))
    notes = tuple(f"answer to unknown question {q!r} ignored" for q in submission.unknown_questions)
    return SubmissionResult(problem, submission.student, tuple(results), submission.source, notes)


def check_file(
    problem: ProblemSpec,
    path,
    *,
    reveal: bool = False,
    symbolic_budget: float | None = 1.0,
    reference: ProblemReference | None = None,
) -> SubmissionResult:
    """Read a submission file and grade its document for ``problem`` (``robograde check``)."""
    ref = reference or ProblemReference(problem)
    submissions = read_submissions(path, {problem.id: problem}, others="skip", resolvers={problem.id: ref.resolver})
    if not submissions:
        read_submissions(path, {problem.id: problem})  # raises the error naming the problem the file is for
    if len(submissions) != 1:
        raise SubmissionError.at(
            str(path), ("problem",), f"expected one submission for {problem.id!r}, found {len(submissions)}"
        )
    return grade_submission(submissions[0], ref, symbolic_budget=symbolic_budget, reveal=reveal)

"""Instructor feedback rules: messages (and scores) for anticipated answers.

A question's ``feedback:`` rules are read and validated with the problem
(:class:`robograde.spec.FeedbackRule`: unknown mistake codes, entries outside
the answer and expressions in unknown symbols are refused there, with their
YAML path). This module matches them after the comparison, in the order
written, each independently:

- ``when: {mistake: CODE}`` matches when the verdict found that mistake (with
  ``entry:``, when that entry's verdict did);
- ``when: {answer: EXPR}`` (or ``equals:``) matches when the answer, or with
  ``entry:`` that entry, equals the instructor's expression, decided as
  grading decides: at the comparison's own sample points first (a numeric
  question: within its tolerance), then exactly (:func:`robograde.decide.decide`),
  never by comparing text. An entry that agrees at every sample point and is not
  proven different matches.

Every matching rule's message is appended to the question's feedback; the
first matching rule with a score (``points:`` or ``credit:``) raises the
question's score to it when the comparison gives less, and never lowers it
(see :attr:`robograde.grade.QuestionResult.score`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from .decide import DEFAULT_WORK_LIMIT, WorkBudget, decide
from .diagnose import close
from .errors import FormulaError
from .reference import QuestionReference
from .spec import FeedbackRule
from .verdicts import RuleMatch, Verdict

__all__ = ["apply_rules", "rule_matches"]

def apply_rules(verdict: Verdict, qref: QuestionReference, context: dict[str, Any]) -> Verdict:
    """The verdict with the messages of the question's matching rules (and which rules matched)."""
    question = qref.question
    if not question.feedback or verdict.status == "missing":
        return verdict
    hits = []
    for rule in question.feedback:
        if rule_matches(rule, verdict, qref, context):
            hits.append(RuleMatch(rule.index, rule.say, rule.score(question.points)))
    if not hits:
        return verdict
    return replace(verdict, feedback=(*verdict.feedback, *(h.message for h in hits)), rules=tuple(hits))


def rule_matches(rule: FeedbackRule, verdict: Verdict, qref: QuestionReference, context: dict[str, Any]) -> bool:
    """Whether one rule matches (see the module docstring)."""
    if rule.mistake is not None:
        if rule.entry is not None:
            return any(e.index == rule.entry and rule.mistake in e.mistakes for e in verdict.entries)
        return rule.mistake in verdict.mistake_codes or any(rule.mistake in e.mistakes for e in verdict.entries)
    rows = context.get("rows")
    if rows is None:
        return False
    if rule.entry is not None:
        targets = [(rule.entry, rule.answer[0][0])]
    else:
        targets = [((r, c), f) for r, row in enumerate(rule.answer) for c, f in enumerate(row)]
    return all(_entry_matches(rows[r][c], expected, (r, c), rule, qref, context) for (r, c), expected in targets)


def _entry_matches(formula, expected, index, rule: FeedbackRule, qref: QuestionReference, context: dict) -> bool:
    if not hasattr(formula, "evaluate") or not hasattr(formula, "op_count"):  # unreadable or not read
        return False
    r, c = index
    if context.get("numeric"):  # a numeric question: the numbers, within its tolerance
        try:
            a = float(np.asarray(formula.evaluate({})))
            b = float(np.asarray(expected.evaluate({})))
        except FormulaError:
            return False
        if not (np.isfinite(a) and np.isfinite(b)):
            return False
        return bool(abs(a - b) <= float(qref.question.tolerance.bound(np.array([b]), context["floor"])[0]))
    values, A, scale, k = context["values"], context["A"], context["scale"], context["k"]
    try:
        with np.errstate(all="ignore"):
            b = np.broadcast_to(np.asarray(expected.evaluate(values), dtype=float), A[:, r, c].shape)
    except FormulaError:
        return False
    a = A[:, r, c]
    usable = np.flatnonzero(np.isfinite(a) & np.isfinite(b))[:k]
    if len(usable) < k // 2 or not np.all(close(a[usable], b[usable], scale)):
        return False
    memo = qref.__dict__.setdefault("_rule_decisions", {})
    key = (rule.path, r, c, str(formula), str(expected))
    if key not in memo:
        pr = qref.problem_ref
        positive = tuple(j.variable for j in pr.robot.joints if j.range is not None and j.range[0] > 0)
        try:
            outcome = decide(formula.to_sympy(pr.symbols), expected.to_sympy(pr.symbols), positive=positive,
                             budget=WorkBudget(DEFAULT_WORK_LIMIT)).outcome
        except (FormulaError, ValueError, TypeError, ZeroDivisionError, OverflowError):
            outcome = "unknown"
        memo[key] = outcome
    return memo[key] != "different"

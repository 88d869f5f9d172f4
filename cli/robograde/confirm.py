"""Symbolic confirmation of entries that agree numerically: proven equal, proven different, or unknown.

Each entry is decided by :func:`robograde.decide.decide` with a fresh
:class:`~robograde.decide.WorkBudget` of its own: the outcome depends only on
that entry's answer and reference, never on the other entries, on the order
they are checked in, or on how busy the machine is. Decisions are
remembered per (entry, answer text, work limit), so a class writing the same
answer pays for one decision; costly ones are also kept on disk for later runs
and other workers when the reference came from a cache folder
(:func:`remember_proofs`, :mod:`robograde.proofs`).

A wall-clock limit remains only as an outer safety net (:data:`CONFIRM_TIMEOUT`
seconds for a whole question, far above what the work limits allow): if it
is ever reached, :class:`~robograde.errors.ResourceLimitError` is raised and
the check is a stated timeout; it never turns an entry's outcome into
``unknown``.
"""

from __future__ import annotations

from weakref import WeakKeyDictionary

from .decide import DEFAULT_WORK_LIMIT, Decision, WorkBudget, decide
from .errors import FormulaError
from .limits import time_budget
from .reference import ProblemReference, QuestionReference

__all__ = ["CONFIRM_TIMEOUT", "confirm", "confirm_entries", "remember_proofs"]

#: Seconds the confirmation of one question may take before the check is a stated timeout (a safety net only).
CONFIRM_TIMEOUT = 120.0

#: The decision memo keeps answer texts of at most this many characters, and at most MEMO_CHARS
#: characters per question in all (then it starts again): what a worker keeps cannot grow with
#: the students it graded before.
MEMO_TEXT_LIMIT = 2_000
MEMO_CHARS = 1_000_000

_DECISIONS: WeakKeyDictionary[QuestionReference, dict] = WeakKeyDictionary()
#: Where decisions about a problem's entries are kept across processes (see :func:`remember_proofs`).
_STORES: WeakKeyDictionary[ProblemReference, object] = WeakKeyDictionary()


def remember_proofs(reference: ProblemReference, store) -> None:
    """Keep the decisions about ``reference``'s entries, and its variants', in ``store`` (a
    :class:`robograde.proofs.ProofStore`, shared by every process that opens its folder and by
    the workers forked after this call); ``None`` stops. Decisions read back are the decisions
    recomputation gives, so this changes how long a check takes, never what it says."""
    if store is None:
        _STORES.pop(reference, None)
    else:
        _STORES[reference] = store


def confirm_entries(
    rows,
    qref: QuestionReference,
    pr: ProblemReference,
    agree,
    *,
    work_limit: int = DEFAULT_WORK_LIMIT,
    timeout: float | None = CONFIRM_TIMEOUT,
) -> dict[tuple[int, int], Decision]:
    """The :class:`~robograde.decide.Decision` of every entry that agrees numerically, by (row, column).

    Every entry is decided with its own budget of ``work_limit`` units.
    Raises ResourceLimitError if the whole question takes longer than
    ``timeout`` seconds (an outer safety net; ``None``: no wall-clock limit).
    """
    memo = _DECISIONS.get(qref)
    if memo is None:
        memo = _DECISIONS[qref] = {}
    out: dict[tuple[int, int], Decision] = {}
    with time_budget(timeout, "symbolic confirmation"):
        for r, row in enumerate(rows):
            for c, formula in enumerate(row):
                if not agree[r, c]:
                    continue
                text = str(formula)
                key = (r, c, text, work_limit)
                decision = memo.get(key)
                if decision is None:
                    decision = _remembered(formula, qref, pr, r, c, text, work_limit)
                    if len(text) <= MEMO_TEXT_LIMIT:  # long answers are decided again rather than kept
                        if memo.setdefault("_chars", 0) + len(text) > MEMO_CHARS:
                            memo.clear()
                            memo["_chars"] = 0
                        memo[key] = decision
                        memo["_chars"] += len(text)
                    if work_limit == DEFAULT_WORK_LIMIT and len(text) <= MEMO_TEXT_LIMIT:
                        if len(qref.proofs) >= 50_000:
                            qref.proofs.clear()
                        qref.proofs[(r, c, text)] = decision.outcome
                out[(r, c)] = decision
    return out


def _remembered(formula, qref: QuestionReference, pr: ProblemReference, r: int, c: int, text: str, work_limit: int) -> Decision:
    """The entry's decision: read from the problem's proof store when it holds it, else decided (and kept there)."""
    store = _STORES.get(pr)
    if store is None and pr.base is not None:  # a student's version: its problem's store
        store = _STORES.get(pr.base)
    if store is None:
        return _decide_entry(formula, qref, pr, r, c, work_limit)
    key = store.key(qref, r, c, text, pr.symbols, _positive(pr), work_limit)
    decision = store.get(key, pr.symbols)
    if decision is None:
        decision = _decide_entry(formula, qref, pr, r, c, work_limit)
        store.put(key, decision, pr.symbols)
    return decision


def _positive(pr: ProblemReference) -> tuple[str, ...]:
    """The joint variables whose declared range is positive: positive for the decision too (sqrt(d2^2) = d2)."""
    return tuple(j.variable for j in pr.robot.joints if j.range is not None and j.range[0] > 0)


def _decide_entry(formula, qref: QuestionReference, pr: ProblemReference, r: int, c: int, work_limit: int) -> Decision:
    try:
        answer = formula.to_sympy(pr.symbols)
    except (FormulaError, ValueError, TypeError, ZeroDivisionError, OverflowError) as exc:
        return Decision("unknown", 0, work_limit, "unsupported", f"the answer could not be built exactly: {exc}")
    return decide(answer, qref.exact[r, c], positive=_positive(pr), budget=WorkBudget(work_limit))


def confirm(rows, qref: QuestionReference, pr: ProblemReference, budget: float | None, agree) -> tuple[set, set]:
    """Symbolic check of the entries that agree numerically: (proven equal, proven different).

    A thin wrapper of :func:`confirm_entries`. ``budget`` is kept for the
    callers' signature: a falsy value means no confirmation (the caller's
    choice, honoured here too); any other value gives the same deterministic
    work limits, since the outcome must not depend on time.
    """
    if not budget:
        return set(), set()
    decisions = confirm_entries(rows, qref, pr, agree)
    proven = {k for k, d in decisions.items() if d.outcome == "equal"}
    disproven = {k for k, d in decisions.items() if d.outcome == "different"}
    return proven, disproven

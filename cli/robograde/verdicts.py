"""Verdicts: the immutable outcome of comparing one answer with its reference.

:class:`Verdict` is one question's outcome, :class:`EntryVerdict` one
entry's, :class:`Mistake` a recognised mistake with its stable code from
:data:`MISTAKES`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["MISTAKES", "Mistake", "EntryVerdict", "RuleMatch", "Verdict", "entry_label"]


def entry_label(qid: str, index: tuple[int, int], shape: tuple[int, int] | None) -> str:
    """An entry's name as students read it, in Craig's 1-based numbering: ``M[1,2]``, ``G[2]``, ``tau``."""
    r, c = index
    if shape == (1, 1):
        return qid
    if shape is not None and shape[1] == 1:
        return f"{qid}[{r + 1}]"
    return f"{qid}[{r + 1},{c + 1}]"

#: Every mistake code with the sentence that explains it.
MISTAKES: dict[str, str] = {
    "shape_mismatch": "The answer has the wrong shape.",
    "sign_flipped": "The sign is flipped: the answer is the negative of the correct one.",
    "constant_factor": "The answer is off by a constant factor.",
    "missing_term": "A term is missing.",
    "wrong_term_sign": "One term has the wrong sign.",
    "duplicated_term": "A term is counted twice.",
    "zero_given": "The answer is 0, but this entry is not zero.",
    "nonzero_given": "This entry is zero, but the answer is not.",
    "transposed": "The answer is the transpose of the correct matrix.",
    "entries_swapped": "The right entries are in the wrong places (rows or entries swapped).",
    "wrong_frame": "This is the right quantity expressed in the wrong frame.",
    "gravity_missing": "Gravity is missing.",
    "gravity_sign": "Gravity has the wrong sign.",
    "gravity_direction": "Gravity acts in the wrong direction.",
    "gravity_in_acceleration": (
        "The acceleration includes the Newton-Euler gravity trick (the base accelerating at -g); "
        "the true kinematic acceleration does not."
    ),
    "contains_accelerations": "V(q, qd) must not contain joint accelerations.",
    "contains_velocities": "G(q) must not contain joint velocities or accelerations.",
    "contains_rates": "M(q) depends on the joint positions only, not on their rates.",
    "not_symmetric": "A mass matrix is always symmetric; this one is not.",
    "not_positive_definite": "A mass matrix is always positive definite; this one is not.",
    "prismatic_rotates": "A prismatic joint adds no angular velocity: its column of J_w is zero.",
    "not_in_time": "The answer should be a function of t: substitute the prescribed trajectory.",
    "symbol_case": "A symbol is written in the wrong letter case.",
    "undefined": "The answer is undefined where the correct value is defined (a division by zero, the root or logarithm of a negative number, or a number too large to compute).",
    "number_for_symbol": "A number is typed where the answer should keep a symbol.",
    "close_but_wrong": (
        "The answer is close to the correct value, but not equal to it: at 40 significant digits it differs."
    ),
    "proven_different": "The sample points cannot tell it from the correct value, but it is proven different exactly.",
    "decimal_approximation": (
        "A decimal approximates an exact number (such as sqrt(3)/2 or pi/6); a decimal is the exact number it "
        "writes, so the answer is not exactly right. Keep the exact form."
    ),
    "unreadable": "This entry could not be read, so it earns nothing; fix it as the message says.",
    "outside_tolerance": "The number is close to the correct value, but not within the tolerance (rounded too early?).",
    "number_expected": "This question asks for a number (the value at the given pose), not an expression.",
}


@dataclass(frozen=True)
class Mistake:
    """A recognised mistake: stable ``code`` and a sentence for the student."""

    code: str
    message: str


@dataclass(frozen=True)
class EntryVerdict:
    """The verdict on one entry (row, column) of a matrix answer."""

    index: tuple[int, int]  # 0-based (row, column); people see entry_label's 1-based M[1,2]
    verdict: str  # correct | incorrect | invalid
    method: str = "numeric"  # numeric | symbolic
    mistakes: tuple[str, ...] = ()
    counterexample: tuple[tuple[str, float], ...] | None = None
    got: float | None = None
    expected: float | None = None
    #: the correct value of this entry is a constant (0, or the 1 in a transform's corner): it earns
    #: nothing by itself, and costs when wrong (see robograde.grade)
    constant: bool = False
    #: why the entry could not be read (verdict invalid, mistake unreadable)
    message: str | None = None
    #: how an entry written with implicit products was read: (as written, as read)
    read_as: tuple[str, str] | None = None
    #: what a mistake's sentence needs beyond the code (number_for_symbol: "9.81 for g")
    detail: str | None = None


@dataclass(frozen=True)
class RuleMatch:
    """An instructor's feedback rule that matched the answer: its position in the question's
    ``feedback:`` list (0-based), its message, and the score it sets (None: the score stands)."""

    rule: int
    message: str
    score: float | None = None


@dataclass(frozen=True)
class Verdict:
    """The verdict on one question: status, per-entry verdicts, mistakes and feedback."""

    question_id: str
    status: str  # correct | partial | incorrect | invalid | missing
    entries: tuple[EntryVerdict, ...] = ()
    method: str = "numeric"
    mistakes: tuple[Mistake, ...] = ()
    feedback: tuple[str, ...] = ()
    expected_shape: tuple[int, int] | None = None
    #: the instructor's feedback rules that matched (their messages are in ``feedback`` too)
    rules: tuple[RuleMatch, ...] = ()

    @property
    def fraction_correct(self) -> float:
        """Share of entries judged correct, every entry counting the same (0 when nothing could be compared)."""
        if not self.entries:
            return 1.0 if self.status == "correct" else 0.0
        return sum(e.verdict == "correct" for e in self.entries) / len(self.entries)

    @property
    def constant_valued(self) -> bool:
        """Whether every entry of the correct answer is a constant (G = 0, V_x = 0, ...)."""
        return bool(self.entries) and all(e.constant for e in self.entries)

    @property
    def mistake_codes(self) -> tuple[str, ...]:
        return tuple(m.code for m in self.mistakes)

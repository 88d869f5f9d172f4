"""An answer whose terms cancel far beyond double precision is judged by the exact decision, never
by its rounding noise.

Ground truth is algebra: a term minus its own expansion is zero, so the hand-derived Puma arm3 M[3,3]
plus (m2 + m3 + a2 + d3 + z3c)^12 minus sympy's expansion of it is exactly right. Its terms reach
1e17 (the masses are 10-25 kg), so in double precision the cancellation leaves an error of order 10,
and the entry is too large (13,000 operations) for the 40-digit recheck. Before, the numbers called
it wrong (with a false "not positive definite"); now the gap is recognised as rounding
(recheck.lost_to_rounding) and the exact decision settles it. Without the exact decision the
entry gets no credit, with the reason, never a guess.
"""

from __future__ import annotations

import pytest
import sympy as sp
import yaml
from conftest import PROBLEMS, SOLUTIONS

from robograde.compare import LOST_TO_ROUNDING, ProblemReference, compare
from robograde.parse import parse_submission
from robograde.spec import ProblemSpec

ARM3 = PROBLEMS / "puma560-arm3.yaml"
HEAVY = ("m2", "m3", "a2", "d3", "z3c")


@pytest.fixture(scope="module")
def arm3():
    spec = ProblemSpec.from_file(ARM3)
    doc = yaml.safe_load((SOLUTIONS / "puma560-arm3" / "correct-hand-derived.yaml").read_text())
    expanded = str(sp.expand(sum(sp.symbols(" ".join(HEAVY))) ** 12)).replace("**", "^")
    return spec, ProblemReference(spec), doc["answers"]["M"], f" + ({' + '.join(HEAVY)})^12 - ({expanded})"


def _m_verdict(arm3, extra: str, **options):
    spec, ref, M, costly = arm3
    M = [list(row) for row in M]
    M[2][2] = f"{M[2][2]}{costly}{extra}"
    doc = {"problem": spec.id, "student": "s", "answers": {"M": M}}
    answer = parse_submission(doc, spec, resolver=ref.resolver).answers[0]
    return compare(answer, ref.question("M"), seed_text="rounding", **options)


def test_a_right_entry_lost_to_rounding_is_proven_right(arm3):
    verdict = _m_verdict(arm3, "")
    entry = next(e for e in verdict.entries if e.index == (2, 2))
    assert entry.verdict == "correct" and entry.method == "symbolic"
    assert verdict.status == "correct"
    assert not any(m.code == "not_positive_definite" for m in verdict.mistakes)


def test_a_wrong_entry_lost_to_rounding_is_still_wrong(arm3):
    verdict = _m_verdict(arm3, " + m3*a2^2")  # a real mistake of the size of the entry itself
    entry = next(e for e in verdict.entries if e.index == (2, 2))
    assert entry.verdict == "incorrect"
    assert verdict.status != "correct"


def test_without_the_exact_decision_an_entry_lost_to_rounding_gets_no_credit_and_the_reason(arm3):
    verdict = _m_verdict(arm3, "", symbolic_budget=None)
    entry = next(e for e in verdict.entries if e.index == (2, 2))
    assert entry.verdict == "invalid" and entry.message == LOST_TO_ROUNDING
    assert verdict.status != "correct"
    assert any(line.startswith("M[3,3]: could not be compared: its terms cancel") for line in verdict.feedback)

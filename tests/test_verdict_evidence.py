"""Numeric verdicts over the true domain, with evidence: undefined answers are wrong, a prismatic
joint moves both ways, double-precision cancellation gets a second look, a typed number for a
symbol is named. Expected values are derived by hand in each test.
"""

from __future__ import annotations

import math

import pytest

from conftest import load
from robograde.compare import ProblemReference
from robograde.grade import grade_submission
from robograde.parse import parse_submission
from robograde.report import result_data
from robograde.spec import ProblemSpec

G1 = "m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)"
G2 = "m2*l2*g*cos(theta1 + theta2)"

# R then P: joint 2 slides along Z2 = Y1 (alpha1 = -90deg), so by hand
# 0P2 = RotZ(theta1) (0, d2, 0) = (-d2 sin(theta1), d2 cos(theta1), 0).
RP = """
id: rp-slide
parameters:
  m2: {positive: true}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: prismatic, variable: d2, alpha: -90deg, a: 0, d: d2, theta: 0}
links:
  - {mass: 0, com: [0, 0, 0], inertia: 0}
  - {mass: m2, com: [0, 0, 0], inertia: 0}
gravity: [0, 0, 0]
questions:
  - {id: P02, ask: position, from: 2, to: 0, points: 3}
"""


def verdict(problem: ProblemSpec, qid: str, answer):
    sub = parse_submission({"problem": problem.id, "answers": {qid: answer}}, problem, digest="evidence")
    result = grade_submission(sub, ProblemReference(problem))
    (r,) = [r for r in result.results if r.question.id == qid]
    return r, result


def test_position_of_a_slide_written_by_hand_is_correct():
    problem = ProblemSpec.from_text(RP, source="rp.yaml")
    r, _ = verdict(problem, "P02", ["-d2*sin(theta1)", "d2*cos(theta1)", 0])
    assert r.verdict.status == "correct"


@pytest.mark.parametrize("written", ["Abs(d2)", "sqrt(d2^2)"])
def test_abs_of_a_prismatic_variable_is_wrong_for_negative_displacement(written):
    problem = ProblemSpec.from_text(RP, source="rp.yaml")
    r, _ = verdict(problem, "P02", [f"-{written}*sin(theta1)", f"{written}*cos(theta1)", 0])
    wrong = [e for e in r.verdict.entries if e.verdict != "correct"]
    assert [e.index for e in wrong] == [(0, 0), (1, 0)]
    for e in wrong:
        assert dict(e.counterexample)["d2"] < 0  # wrong exactly where the slide is retracted


def test_an_answer_undefined_where_the_correct_value_is_defined_is_wrong_at_a_named_point():
    problem = load("craig-6.7-planar-rr")
    r, result = verdict(problem, "G", [f"({G1})*sqrt(theta1)/sqrt(Abs(theta1))", G2])
    (e,) = [e for e in r.verdict.entries if e.verdict != "correct"]
    assert e.index == (0, 0) and e.verdict == "incorrect" and "undefined" in e.mistakes
    assert dict(e.counterexample)["theta1"] < 0  # sqrt of a negative angle
    assert any(line.startswith("G[1]:") and "it is undefined" in line for line in r.verdict.feedback)
    data = result_data(result)
    (g,) = [q for q in data["questions"] if q["id"] == "G"]
    assert g["entries"][0]["counterexample"]["answer"] is None


def test_an_exact_answer_lost_to_float_cancellation_is_not_rejected():
    # 1e12*(sin^2 + cos^2 - 1) is exactly 0, but in double precision 1e12 times a rounding error
    problem = load("craig-6.7-planar-rr")
    r, _ = verdict(problem, "G", [G1, f"{G2} + 1e12*(sin(theta1)^2 + cos(theta1)^2 - 1)"])
    assert r.verdict.status == "correct", r.verdict.feedback


def test_a_small_real_difference_is_still_rejected_after_the_second_look():
    problem = load("craig-6.7-planar-rr")
    r, _ = verdict(problem, "G", [G1, f"{G2} + 1e-3*g"])
    assert r.verdict.status == "partial"


def test_a_number_typed_for_g_is_named_as_its_own_mistake():
    problem = load("craig-6.7-planar-rr")
    r, _ = verdict(problem, "G", [G1, "m2*l2*9.81*cos(theta1 + theta2)"])
    (e,) = [e for e in r.verdict.entries if e.verdict != "correct"]
    assert e.mistakes == ("number_for_symbol",) and e.detail == "9.81 for g"
    line = next(f for f in r.verdict.feedback if f.startswith("G[2]:"))
    assert "The number 9.81 is typed for the symbol g" in line


def test_json_entries_carry_their_method_and_counterexample():
    problem = load("craig-6.7-planar-rr")
    _, result = verdict(problem, "G", [G1, f"-({G2})"])
    (g,) = [q for q in result_data(result)["questions"] if q["id"] == "G"]
    first, second = g["entries"]
    assert first["method"] in ("symbolic", "numeric") and first["verdict"] == "correct"
    assert second["verdict"] == "incorrect" and second["mistakes"] == ["sign_flipped"]
    at = second["counterexample"]["at"]
    assert set(at) == {"g", "l2", "m2", "theta1", "theta2"}  # what the entry depends on, nothing else
    expected = -at["m2"] * at["l2"] * at["g"] * math.cos(at["theta1"] + at["theta2"])  # the answer's own value
    assert second["counterexample"]["answer"] == pytest.approx(expected)


def test_a_declared_joint_range_is_the_sampling_domain_and_the_decisions_domain():
    # the slide declared to extend only (0.1 to 1): there Abs(d2) is d2, so the answer is right
    text = RP.replace("{type: prismatic, variable: d2, alpha: -90deg, a: 0, d: d2, theta: 0}",
                      "{type: prismatic, variable: d2, alpha: -90deg, a: 0, d: d2, theta: 0, range: [0.1, 1]}")
    problem = ProblemSpec.from_text(text, source="rp-range.yaml")
    assert problem.robot.joints[1].range == (0.1, 1.0)
    r, _ = verdict(problem, "P02", ["-Abs(d2)*sin(theta1)", "Abs(d2)*cos(theta1)", 0])
    assert r.verdict.status == "correct"
    assert {e.method for e in r.verdict.entries if not e.constant} == {"symbolic"}
    ref = ProblemReference(problem)
    names, lows, highs = ref.ranges
    assert (lows[names.index("d2")][0], highs[names.index("d2")][0]) == (0.1, 1.0)


def test_a_revolute_range_may_be_given_in_degrees_and_a_parameter_range_is_its_sample():
    text = RP.replace("{type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}",
                      "{type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1, range: [-90deg, 90deg]}")
    text = text.replace("m2: {positive: true}", "m2: {positive: true, range: [1, 3]}")
    problem = ProblemSpec.from_text(text, source="rp-range.yaml")
    assert problem.robot.joints[0].range == pytest.approx((-math.pi / 2, math.pi / 2))
    (m2,) = [p for p in problem.robot.parameters if p.name == "m2"]
    assert m2.sample_range() == (1.0, 3.0)


@pytest.mark.parametrize(("row", "message"), [
    ("range: [1, 0.1]", "expected a range [low, high] of two numbers with low < high"),
    ("range: [0, l9]", "expected a range [low, high] of two numbers with low < high"),
    ("range: 5", "expected a range [low, high] of two numbers with low < high"),
])
def test_a_bad_joint_range_is_a_located_error(row, message):
    from robograde.errors import SpecError

    text = RP.replace("d: d2, theta: 0}", f"d: d2, theta: 0, {row}}}")
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_text(text, source="rp-bad.yaml")
    assert "joints[2].range (joint 2)" in str(info.value) and message in str(info.value)


def test_the_feedback_lists_the_entries_in_the_answers_order():
    """G[1] wrong (its sign, by hand against eq. 6.60) and G[2] unreadable: G[1]'s line comes first."""
    problem = load("craig-6.7-planar-rr")
    r, _ = verdict(problem, "G", [f"-({G1})", "m2*l2*g*cos(theta1 +"])
    lines = [f for f in r.verdict.feedback if f.startswith(("G[1]:", "G[2]:"))]
    assert [f[:5] for f in lines] == ["G[1]:", "G[2]:"]
    assert "could not be read" in lines[1]

"""Verdicts that cannot depend on luck: the cases that used to slip through as `correct (numeric)`,
each graded end to end and labelled by hand.

The problems are one-link pendulums whose gravity torque is derived by hand from the potential
energy: the centre of mass at distance lc along X1, gravity along -Y0, so P = m1 g lc sin(phi)
with phi the link's angle from X0 and G1 = dP/dtheta1 = m1 g lc cos(phi).
"""

from __future__ import annotations

import pytest

from conftest import load
from robograde.compare import ProblemReference
from robograde.grade import grade_submission
from robograde.parse import parse_submission
from robograde.report import result_data
from robograde.spec import ProblemSpec

PENDULUM = """
id: pendulum{suffix}
parameters:
  m1: {{positive: true}}
  lc: {{positive: true}}
  g: {{positive: true, sample: [9, 10]}}
{extra}
joints:
  - {{type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: {theta}}}
links:
  - {{mass: m1, com: [lc, 0, 0], inertia: 0}}
gravity: [0, -g, 0]
{trajectory}
questions:
  - {{id: G, ask: gravity_terms, points: 2}}
"""


def pendulum(theta="theta1", extra="", trajectory="", suffix="") -> ProblemSpec:
    return ProblemSpec.from_text(PENDULUM.format(theta=theta, extra=extra, trajectory=trajectory, suffix=suffix),
                                 source="pendulum.yaml")


OFFSET = dict(theta="theta1 + 30deg", suffix="-offset")  # phi = theta1 + pi/6
SWING = dict(extra="  A: {positive: true}\n  omega: {positive: true}",
             trajectory='trajectory:\n  theta1: "A*sin(omega*t)"', suffix="-swing")  # phi = A sin(omega t)


def entry(problem: ProblemSpec, qid: str, answer, ref: ProblemReference | None = None):
    sub = parse_submission({"problem": problem.id, "answers": {qid: answer}}, problem, digest="trust")
    result = grade_submission(sub, ref or ProblemReference(problem))
    (r,) = [r for r in result.results if r.question.id == qid]
    return r


@pytest.mark.parametrize(("kwargs", "answer", "status", "code"), [
    # an offset of pi/6 (a DH table with theta1 + 30deg)
    (OFFSET, "m1*g*lc*cos(theta1 + pi/6)", "correct", None),
    (OFFSET, "m1*g*lc*(sqrt(3)/2*cos(theta1) - sin(theta1)/2)", "correct", None),  # the addition theorem
    (OFFSET, "m1*g*lc*cos(theta1 + pi/6) + 1e-9", "incorrect", "proven_different"),
    (OFFSET, "1.0000001*m1*g*lc*cos(theta1 + pi/6)", "incorrect", "proven_different"),
    (OFFSET, "m1*g*lc*cos(theta1 + 0.5235988)", "incorrect", "decimal_approximation"),
    (OFFSET, "m1*g*lc*(0.8660254*cos(theta1) - sin(theta1)/2)", "incorrect", "decimal_approximation"),
    # half angles: cos(theta1) = 1 - 2 sin^2(theta1/2)
    ({}, "m1*g*lc*(1 - 2*sin(theta1/2)^2)", "correct", None),
    ({}, "1.0000001*m1*g*lc*(1 - 2*sin(theta1/2)^2)", "incorrect", "proven_different"),
    # tan: cos = sin/tan
    ({}, "m1*g*lc*sin(theta1)/tan(theta1)", "correct", None),
    ({}, "1.0000001*m1*g*lc*sin(theta1)/tan(theta1)", "incorrect", "proven_different"),
    # a prescribed trajectory theta1 = A sin(omega t)
    (SWING, "m1*g*lc*cos(A*sin(omega*t))", "correct", None),
    (SWING, "1.0000001*m1*g*lc*cos(A*sin(omega*t))", "incorrect", "proven_different"),
])
def test_near_misses_are_decided_exactly(kwargs, answer, status, code):
    G = entry(pendulum(**kwargs), "G", [answer])
    assert G.verdict.status == status, (answer, G.verdict.feedback)
    (e,) = G.verdict.entries
    if status == "correct":
        assert e.method == "symbolic", answer  # proven, not sampled
    else:
        assert code in e.mistakes and e.method == "symbolic", (answer, e.mistakes)
        assert G.score == 0


def test_a_sqrt3_factor_off_by_one_part_in_ten_million_is_rejected():
    # tilted gravity: g along (-1/2, -sqrt(3)/2) in the X0Y0 plane, theta1 = 0 measured as usual:
    # P = m1 g lc (cos(t)/2 + sqrt(3)/2 sin(t)), so G1 = m1 g lc (sqrt(3)/2 cos(t) - sin(t)/2)
    text = PENDULUM.format(theta="theta1", extra="", trajectory="", suffix="-tilted").replace(
        "gravity: [0, -g, 0]", "gravity: [-g/2, -sqrt(3)*g/2, 0]")
    problem = ProblemSpec.from_text(text, source="tilted.yaml")
    ref = ProblemReference(problem)
    right = "m1*g*lc*(sqrt(3)*cos(theta1) - sin(theta1))/2"
    assert entry(problem, "G", [right], ref).verdict.status == "correct"
    G = entry(problem, "G", [f"1.0000001*{right}"], ref)
    assert G.verdict.status == "incorrect"
    line = G.verdict.feedback[0]
    assert "proven different" in line or "exactly" in line, line


def test_the_exact_difference_is_shown_when_the_proof_finds_it():
    G = entry(pendulum(**OFFSET), "G", ["m1*g*lc*cos(theta1 + pi/6) + 1e-10"])
    (e,) = G.verdict.entries
    assert e.detail == "the correct value + 1/10000000000"
    assert "exactly it is the correct value + 1/10000000000" in G.verdict.feedback[0]


def test_a_heavy_correct_entry_does_not_spare_a_later_wrong_one():
    # Craig 6.7: M11 right but multiplied by (sin^2 + cos^2)^5; M22 off by one part in ten million
    problem = load("craig-6.7-planar-rr")
    m11 = "(m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1 + m2)*l1^2)*(sin(theta1)^2 + cos(theta1)^2)^5"
    m12 = "m2*l2^2 + m2*l1*l2*cos(theta2)"
    M = entry(problem, "M", [[m11, m12], [m12, "1.0000001*m2*l2^2"]])
    verdicts = {e.index: (e.verdict, e.method) for e in M.verdict.entries}
    assert verdicts[(0, 0)] == ("correct", "symbolic")
    assert verdicts[(1, 1)] == ("incorrect", "symbolic")


def test_json_entries_say_which_right_entries_were_proven():
    problem = load("craig-6.7-planar-rr")
    sub = parse_submission({"problem": problem.id, "answers": {"G": [
        "m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)", "1.0000001*m2*l2*g*cos(theta1 + theta2)"]}},
        problem, digest="json")
    data = result_data(grade_submission(sub, ProblemReference(problem)))
    (G,) = [q for q in data["questions"] if q["id"] == "G"]
    assert [(e["entry"], e["verdict"], e["method"]) for e in G["entries"]] == [
        ("G[1]", "correct", "symbolic"), ("G[2]", "incorrect", "symbolic")]
    assert G["entries"][1]["mistakes"] == ["proven_different"]


@pytest.mark.parametrize("answer", [
    "1.0000001*m1*g*lc*cos(Abs(theta1))",       # Abs puts it outside the exact class
    "m1*g*lc*cos(theta1) + 1e-9*exp(theta1)",   # so does exp
    "m1*g*lc^1.0000001*cos(theta1)",            # and a non-integer power of a parameter
    "m1*g*lc*cos(theta1 + 1e-9*theta1)",
])
def test_near_misses_outside_the_exact_class_fail_the_40_digit_test(answer):
    G = entry(pendulum(), "G", [answer])
    assert G.verdict.status == "incorrect", G.verdict.feedback
    assert G.verdict.entries[0].mistakes == ("close_but_wrong",)


@pytest.mark.parametrize("answer", [
    "m1*g*lc*cos(Abs(theta1))",                        # cos is even: right, though not proven
    "m1*g*lc*exp(log(cos(theta1) + 2)) - 2*m1*g*lc",    # right wherever defined
])
def test_right_answers_outside_the_exact_class_pass_the_40_digit_test(answer):
    G = entry(pendulum(), "G", [answer])
    assert G.verdict.status == "correct", G.verdict.feedback


def test_a_numeric_verdict_does_not_depend_on_the_other_answers_of_the_document():
    # the review's case: G wrong only for theta1 > 2.9; its points must not move with M's spelling
    problem = load("craig-6.7-planar-rr")
    ref = ProblemReference(problem)
    g = ["m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1) + (Abs(theta1 - 2.9) + theta1 - 2.9)",
         "m2*l2*g*cos(theta1 + theta2)"]
    outcomes = set()
    for m11 in ("m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1 + m2)*l1^2", "(m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2)"):
        m12 = "m2*l2^2 + m2*l1*l2*cos(theta2)"
        sub = parse_submission({"problem": problem.id, "answers": {"M": [[m11, m12], [m12, "m2*l2^2"]], "G": g}},
                               problem, digest="whole-document")
        result = grade_submission(sub, ref)
        outcomes.add(next(r for r in result.results if r.question.id == "G").verdict.entries[0].verdict)
    assert len(outcomes) == 1

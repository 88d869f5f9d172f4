"""The decision procedure (robograde.decide) and its use in symbolic confirmation (robograde.confirm).

Every expectation here is stated by hand: the two expressions are written out with sympy
or as answer text, and the label (equal, or different and why) follows from a textbook
identity or from the size of the error, never from robograde's own answer key.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from conftest import PROBLEMS
from helpers import calls_and_depth
from robograde import decide as decide_module
from robograde.compare import ProblemReference
from robograde.confirm import confirm, confirm_entries
from robograde.decide import DECIMAL_RULE, Decision, WorkBudget, decide
from robograde.errors import ResourceLimitError
from robograde.safeexpr import parse_formula
from robograde.spec import ProblemSpec

m1, m2, m3, g, l1, l2, l3, lc, A, omega, Izz3 = sp.symbols("m1 m2 m3 g l1 l2 l3 lc A omega Izz3", positive=True)
th, th1, th2, th3, t, x = sp.symbols("theta theta1 theta2 theta3 t x", real=True)
Q = sp.Rational
ONE_PLUS_1E7 = Q(10_000_001, 10_000_000)  # the student wrote 1.0000001: exact decimals


# ------------------------------------------------------------------------------- the exact class


def test_half_angle_identity_is_proven_equal():
    # cos(theta) = 1 - 2 sin^2(theta/2): every angle of theta is rewritten in theta/2
    d = decide(1 - 2 * sp.sin(th / 2) ** 2, sp.cos(th))
    assert d.outcome == "equal"


def test_half_and_double_angles_of_one_variable_share_a_base_angle():
    # sin(2t) cos(t/2) with sin(2t) = 2 sin t cos t and cos t = 2 cos^2(t/2) - 1, sin t = 2 sin(t/2) cos(t/2)
    s, c = sp.sin(th / 2), sp.cos(th / 2)
    hand = 2 * (2 * s * c) * (2 * c**2 - 1) * c
    assert decide(hand, sp.sin(2 * th) * sp.cos(th / 2)).equal
    assert decide(hand * ONE_PLUS_1E7, sp.sin(2 * th) * sp.cos(th / 2)).different


def test_triple_angle_formula_is_equal():
    assert decide(3 * sp.sin(th) - 4 * sp.sin(th) ** 3, sp.sin(3 * th)).equal


def test_half_angle_answer_with_relative_error_is_proven_different():
    # 1.0000001*g*l1*(1 - 2 sin^2(theta1/2)) = (1 + 1e-7) g l1 cos(theta1): wrong by exactly 1e-7 of the value
    answer = ONE_PLUS_1E7 * g * l1 * (1 - 2 * sp.sin(th1 / 2) ** 2)
    d = decide(answer, g * l1 * sp.cos(th1))
    assert d.outcome == "different"
    assert d.relative == Q(1, 10_000_000)


def test_relative_error_of_1e_minus_7_with_sqrt3_is_proven_different():
    reference = sp.sqrt(3) * g * (m1 + m2) / 2
    d = decide(ONE_PLUS_1E7 * sp.sqrt(3) * g * (m1 + m2) / 2, reference)
    assert d.outcome == "different"
    assert d.relative == Q(1, 10_000_000)
    assert sp.simplify(d.difference - reference / 10_000_000) == 0
    assert d.approximation_digits is None  # the factor is wrong, not a rounded constant


def test_sqrt3_written_other_ways_is_equal():
    # sqrt(3)/2 = 3/(2 sqrt(3)) = sqrt(12)/4 = sqrt(3/4)
    reference = sp.sqrt(3) * g * (m1 + m2) / 2
    for answer in (3 / (2 * sp.sqrt(3)) * g * (m1 + m2), sp.sqrt(12) / 4 * g * (m1 + m2), sp.sqrt(Q(3, 4)) * g * (m1 + m2)):
        assert decide(answer, reference).equal, answer


def test_rational_powers_of_integers_are_decided_exactly():
    # 12^(1/3) = 2^(2/3) 3^(1/3); 2^(1/2) 2^(1/3) = 2^(5/6)
    twelve = sp.Pow(12, Q(1, 3), evaluate=False)
    assert decide(twelve * m1, sp.Integer(2) ** Q(2, 3) * sp.Integer(3) ** Q(1, 3) * m1).equal
    assert decide(sp.sqrt(2) * sp.Integer(2) ** Q(1, 3) * l1, sp.Integer(2) ** Q(5, 6) * l1).equal
    assert decide(sp.sqrt(2) * sp.Integer(2) ** Q(1, 3) * l1, sp.Integer(2) ** Q(5, 6) * l1 * ONE_PLUS_1E7).different


def test_offset_of_pi_over_6_added_1e_minus_9_is_proven_different():
    reference = m2 * g * l2 * sp.cos(th2 + sp.pi / 6)
    d = decide(reference + Q(1, 10**9), reference)
    assert d.outcome == "different"
    assert d.difference == Q(1, 10**9)


def test_offset_of_pi_over_6_multiplied_out_is_equal():
    # cos(x + pi/6) = (sqrt(3)/2) cos x - (1/2) sin x; 30 degrees is pi/6
    answer = m2 * g * l2 * (sp.sqrt(3) / 2 * sp.cos(th2) - sp.sin(th2) / 2)
    assert decide(answer, m2 * g * l2 * sp.cos(th2 + sp.pi / 6)).equal
    assert decide(answer, m2 * g * l2 * sp.cos(th2 + 30 * sp.pi / 180)).equal
    assert decide(answer, m2 * g * l2 * sp.cos(th2 - sp.pi / 6)).different  # the other sign of the offset


def test_constant_offset_in_radians_is_decided():
    # sin(t + 1) = sin t cos 1 + cos t sin 1; adding 1e-12 is detected (the constants are checked to 60 digits)
    expanded = sp.sin(th) * sp.cos(1) + sp.cos(th) * sp.sin(1)
    assert decide(expanded, sp.sin(th + 1)).equal
    assert decide(expanded + Q(1, 10**12), sp.sin(th + 1)).different


def test_tan_written_as_sin_over_cos_is_equal():
    assert decide(l1 * sp.tan(th1), l1 * sp.sin(th1) / sp.cos(th1)).equal
    assert decide(sp.sec(th) ** 2 - sp.tan(th) ** 2, sp.Integer(1)).equal
    assert decide(sp.cot(th) * sp.sin(th), sp.cos(th)).equal
    assert decide(m1 * sp.csc(th2) ** 2, m1 / (1 - sp.cos(th2) ** 2)).equal


def test_ratio_with_error_is_different_by_cross_multiplication():
    # p/q vs r/s: p*s - r*q != 0 with q, s not identically zero
    assert decide(ONE_PLUS_1E7 * m1 / sp.sin(th2) ** 2, m1 * sp.csc(th2) ** 2).different
    assert decide(m1 * sp.cos(th1 + th2) ** 2 / (1 - sp.cos(th2) ** 2), m1 * sp.cos(th1 + th2) ** 2 * sp.csc(th2) ** 2).equal


def test_abs_of_a_two_signed_variable_is_different_from_the_variable():
    # Abs(x) = -x for x < 0, and a real symbol takes both signs
    d = decide(sp.Abs(x) * m1, x * m1)
    assert d.outcome == "different"
    assert d.reason == "sign"
    assert decide(sp.Abs(sp.sin(th)), sp.sin(th)).reason == "sign"


def test_abs_where_the_sign_is_known_is_resolved():
    assert decide(sp.Abs(m1 * l1), m1 * l1).equal          # positive parameters
    assert decide(sp.Abs(x) ** 2, x**2).equal              # |x|^2 = x^2 whatever the sign
    assert decide(sp.Abs(-x), sp.Abs(x)).equal
    assert decide(sp.Abs(x) * sp.sign(x), x).equal


def test_sqrt_of_square_of_positive_parameter_is_the_parameter():
    assert decide(sp.sqrt(m1**2), m1).equal
    assert decide(sp.sqrt(l1**2 + 2 * l1 * l2 + l2**2), l1 + l2).equal   # (l1 + l2)^2 with l1, l2 > 0
    # the same for a two-signed variable is |x|, not x
    assert decide(sp.sqrt(sp.Symbol("y", real=True) ** 2), sp.Symbol("y", real=True)).reason == "sign"


def test_sqrt_of_a_non_square_is_decided_by_its_norm():
    # law of cosines: r = sqrt(l1^2 + l2^2 + 2 l1 l2 cos theta2); r*(1 + 1e-7) != r since r != 0
    r = sp.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * sp.cos(th2))
    assert decide(r * r, l1**2 + l2**2 + 2 * l1 * l2 * sp.cos(th2)).equal
    assert decide(m1 * r, m1 * r).equal
    assert decide(ONE_PLUS_1E7 * r, r).different


def test_trajectory_composition_with_factor_error_is_different():
    # theta1 = A sin(omega t): a one-link torque (I + m lc^2) theta1_ddot + m g lc cos(theta1), hand-substituted
    inertia = Izz3 + m1 * lc**2
    theta = A * sp.sin(omega * t)
    theta_ddot = -A * omega**2 * sp.sin(omega * t)
    reference = inertia * theta_ddot + m1 * g * lc * sp.cos(theta)
    answer = inertia * theta_ddot + ONE_PLUS_1E7 * m1 * g * lc * sp.cos(theta)
    d = decide(answer, reference)
    assert d.outcome == "different"
    assert sp.simplify(d.difference - m1 * g * lc * sp.cos(theta) / 10_000_000) == 0


def test_trajectory_composition_rewritten_is_equal():
    # cos(A sin(wt)) = 1 - 2 sin^2(A sin(wt)/2); sin(2wt) = 2 sin(wt) cos(wt)
    theta = A * sp.sin(omega * t)
    assert decide(1 - 2 * sp.sin(theta / 2) ** 2, sp.cos(theta)).equal
    assert decide(A * omega * sp.sin(2 * omega * t), 2 * A * omega * sp.sin(omega * t) * sp.cos(omega * t)).equal


def test_issue_reference_cases_are_all_settled():
    # the reproduced cases of issue 8, none of them "unknown" any more
    cases = [
        (ONE_PLUS_1E7 * sp.sqrt(3) * g * (m1 + m2) / 2, sp.sqrt(3) * g * (m1 + m2) / 2, "different"),
        (m2 * g * l2 * sp.cos(th2 + sp.pi / 6) + Q(1, 10**9), m2 * g * l2 * sp.cos(th2 + sp.pi / 6), "different"),
        (ONE_PLUS_1E7 * g * l1 * (1 - 2 * sp.sin(th1 / 2) ** 2), g * l1 * sp.cos(th1), "different"),
        (ONE_PLUS_1E7 * (Izz3 + m3 * l3**2), Izz3 + m3 * l3**2, "different"),
        ((sp.sin(th1) ** 2 + sp.cos(th1) ** 2) ** 5 * m1 * l1**2, m1 * l1**2, "equal"),
    ]
    for answer, reference, outcome in cases:
        assert decide(answer, reference).outcome == outcome, answer


# ------------------------------------------------------------------------------- decimals


def test_decimal_rule_is_stated_in_the_module_documentation():
    assert "0.866 is 433/500" in DECIMAL_RULE
    if decide_module.__doc__:  # not under python -OO
        assert " ".join(DECIMAL_RULE.split()[:12]) in " ".join(decide_module.__doc__.split())


def test_decimal_approximation_of_sqrt3_over_2_is_different_with_its_digits():
    reference = sp.sqrt(3) / 2 * g * (m1 + m2)  # sqrt(3)/2 = 0.8660254037...
    three = decide(Q(866, 1000) * g * (m1 + m2), reference)
    seven = decide(Q(8660254, 10**7) * g * (m1 + m2), reference)
    assert (three.outcome, three.reason, three.approximation_digits) == ("different", "decimal_approximation", 3)
    assert (seven.outcome, seven.reason, seven.approximation_digits) == ("different", "decimal_approximation", 7)


def test_decimal_approximation_of_a_phase_is_judged_like_a_factor():
    # pi/6 = 0.5235987...: 0.5236 agrees to 4 significant figures
    d = decide(m2 * g * l2 * sp.cos(th2 + Q(5236, 10000)), m2 * g * l2 * sp.cos(th2 + sp.pi / 6))
    assert (d.outcome, d.approximation_digits) == ("different", 4)


def test_decimal_approximation_of_a_fraction_is_an_approximation():
    d = decide(Q(333, 1000) * m1 * l1**2, m1 * l1**2 / 3)
    assert (d.outcome, d.approximation_digits) == ("different", 3)


def test_exact_decimal_is_equal_and_a_far_decimal_is_just_wrong():
    assert decide(Q(5, 10) * m1 * l1**2, m1 * l1**2 / 2).equal            # 0.5 is exactly 1/2
    d = decide(Q(8, 10) * g * (m1 + m2), sp.sqrt(3) / 2 * g * (m1 + m2))  # 0.8: one figure, not an approximation
    assert d.outcome == "different" and d.approximation_digits is None
    d = decide(Q(8661, 10000) * g * (m1 + m2), sp.sqrt(3) / 2 * g * (m1 + m2))  # misrounded, agrees to 3 figures
    assert d.approximation_digits == 3


# ------------------------------------------------------------------------------- bounded, deterministic work


def _heavy():
    # (x0 + ... + x7)^12 has C(19, 7) = 50388 terms: far beyond a small budget
    return sp.Add(*sp.symbols("x0:8", real=True)) ** 12


def test_same_input_gives_same_outcome_under_a_small_budget():
    runs = [decide(_heavy(), _heavy() + 1, budget=WorkBudget(20_000)) for _ in range(3)]
    assert runs[0].outcome == "unknown" and runs[0].reason == "work_limit"
    assert runs[0].work <= 20_000
    assert len(set(runs)) == 1, runs  # identical decisions, work count included


def test_budget_is_checked_before_a_large_expansion():
    # the estimate refuses the next multiplication before it is done, so the work done stays within the
    # allowance: nothing is charged past it (a step done first and charged after would be)
    answer, reference, budget = _heavy(), _heavy() + 1, WorkBudget(1_000)
    work = calls_and_depth(decide, answer, reference, budget=budget, max_calls=5_000)
    assert work.error is None, work.error
    assert work.outcome.outcome == "unknown" and work.outcome.reason == "work_limit"
    assert budget.used <= budget.limit, budget
    # and in Python calls: at most 5,000 (900 to 1,100 read the inputs and do the products allowed); doing the
    # refused product first (1,296 term pairs, each a monomial product) takes about 9,000 more, and the
    # whole expansion 30 million
    assert work.calls <= 5_000, work.calls


def test_work_counts_do_not_depend_on_hash_seed_or_history():
    script = (
        "import sympy as sp\n"
        "from robograde.decide import decide, WorkBudget\n"
        "a, b = sp.symbols('a b', positive=True); x, y, w = sp.symbols('x y w', real=True)\n"
        "import sys\n"
        "if sys.argv[1] == 'warm':\n"
        "    for e in (sp.sin(y/3)*sp.Abs(x), sp.sqrt(b + x**2), sp.cos(5*x + 2*y)*sp.exp(w)): decide(e, e + 1)\n"
        "cases = [((sp.sin(x)**2 + sp.cos(x)**2)**5*(a + b)*sp.cos(x + y/2) + sp.tan(y/2)*sp.sqrt(a**2*sp.cos(x)**2), b*sp.cos(x)),\n"
        "         (sp.cos(a*sp.sin(w*y) + x/3)**3*sp.Abs(x - a), sp.cos(a*sp.sin(w*y))),\n"
        "         (sp.sqrt(a**2 + b**2 + 2*a*b*sp.cos(y))*sp.sin(x + sp.pi/6), sp.Rational(866, 1000)*a)]\n"
        "for limit in (10**9, 300, 120):\n"
        "    print([(d.outcome, d.work) for d in (decide(p, q, budget=WorkBudget(limit)) for p, q in cases)])\n"
    )
    outs = set()
    for seed, mode in (("0", "cold"), ("4242", "cold"), ("17", "warm")):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run([sys.executable, "-c", script, mode], check=False, capture_output=True, text=True, env=env, timeout=120)
        assert out.returncode == 0, out.stderr
        outs.add(out.stdout)
    assert len(outs) == 1, outs


@pytest.fixture(scope="module")
def craig():
    return ProblemReference(ProblemSpec.from_file(PROBLEMS / "craig-6.7-planar-rr.yaml"))


#: Craig eq. 6.60: M11 = l2^2 m2 + 2 l1 l2 m2 c2 + l1^2 (m1 + m2), M12 = M21 = l2^2 m2 + l1 l2 m2 c2, M22 = l2^2 m2
CRAIG_M = [["l2^2*m2 + 2*l1*l2*m2*cos(theta2) + l1^2*(m1 + m2)", "l2^2*m2 + l1*l2*m2*cos(theta2)"],
           ["l2^2*m2 + l1*l2*m2*cos(theta2)", "l2^2*m2"]]


def _heavy_but_correct(entry: str, pr: ProblemReference, n: int = 8) -> str:
    """The entry plus (m1 + m2 + l1 + l2 + g)^n minus its expansion: correct, and expensive to prove."""
    s = pr.symbols
    expanded = str(sp.expand((s["m1"] + s["m2"] + s["l1"] + s["l2"] + s["g"]) ** n)).replace("**", "^")
    return f"{entry} + (m1 + m2 + l1 + l2 + g)^{n} - ({expanded})"


def _rows(texts):
    return [[parse_formula(t) for t in row] for row in texts]


def test_heavy_entry_does_not_consume_the_budget_of_the_next(craig):
    qref = craig.question("M")
    texts = [[_heavy_but_correct(CRAIG_M[0][0], craig), CRAIG_M[0][1]], [CRAIG_M[1][0], "1.0000001*l2^2*m2"]]
    rows = _rows(texts)
    heavy = rows[0][0].to_sympy(craig.symbols)
    off = rows[1][1].to_sympy(craig.symbols)
    w_heavy = decide(heavy, qref.exact[0, 0]).work
    limit = w_heavy + 20  # enough for either entry alone, not for both from one shared budget
    assert decide(heavy, qref.exact[0, 0], budget=WorkBudget(limit)).equal
    shared = WorkBudget(limit)
    decide(heavy, qref.exact[0, 0], budget=shared)
    assert decide(off, qref.exact[1, 1], budget=shared).outcome == "unknown"  # what sharing would do
    agree = np.ones((2, 2), dtype=bool)
    decisions = confirm_entries(rows, qref, craig, agree, work_limit=limit)
    assert decisions[0, 0].outcome == "equal"
    assert decisions[1, 1].outcome == "different" and decisions[1, 1].relative == Q(1, 10_000_000)
    assert decisions[0, 1].equal and decisions[1, 0].equal
    # the same decisions, entry by entry, whatever else is in the matrix or in which order it is checked
    alone = {}
    for r in range(2):
        for c in range(2):
            mask = np.zeros((2, 2), dtype=bool)
            mask[r, c] = True
            alone[r, c] = confirm_entries(rows, qref, craig, mask, work_limit=limit)[r, c]
    assert alone == decisions


def test_confirm_keeps_its_signature_and_results(craig):
    qref = craig.question("M")
    rows = _rows([[CRAIG_M[0][0], CRAIG_M[0][1]], [CRAIG_M[1][0], "1.0000001*l2^2*m2"]])
    agree = np.ones((2, 2), dtype=bool)
    proven, disproven = confirm(rows, qref, craig, 1.0, agree)
    assert proven == {(0, 0), (0, 1), (1, 0)} and disproven == {(1, 1)}
    assert qref.proofs[(1, 1, str(rows[1][1]))] == "different"
    assert confirm(rows, qref, craig, None, agree) == (set(), set())  # no symbolic check asked for


def test_outer_time_limit_raises_instead_of_giving_unknown(craig):
    qref = craig.question("M")
    rows = _rows([[_heavy_but_correct(CRAIG_M[0][0], craig, n=10), CRAIG_M[0][1]], [CRAIG_M[1][0], CRAIG_M[1][1]]])
    agree = np.ones((2, 2), dtype=bool)
    with pytest.raises(ResourceLimitError, match="longer than"):
        confirm_entries(rows, qref, craig, agree, work_limit=10**9, timeout=0.001)


def test_decision_is_a_frozen_record():
    d = decide(sp.sin(2 * th), 2 * sp.sin(th) * sp.cos(th))
    assert isinstance(d, Decision) and d.work > 0 and d.limit > 0
    with pytest.raises(AttributeError):
        d.outcome = "different"  # type: ignore[misc]


def test_outside_the_class_equal_is_still_proven_and_different_is_never_guessed():
    # exp is not in the decided class: identical uses cancel, a real difference is left "unknown"
    assert decide(m1 * sp.exp(th) * sp.cos(th) ** 2, m1 * sp.exp(th) * (1 - sp.sin(th) ** 2)).equal
    assert decide(m1 * sp.exp(th), 2 * m1 * sp.exp(th)).outcome == "unknown"


# ------------------------------------------------------------------------------- under load

#: A planar RRR arm: point masses m_i at the link ends, link 3 also with Izz3 about its mass; gravity along -Y0.
RRR_PROBLEM = """\
id: planar-rrr-test
title: planar RRR arm with point masses
parameters:
  m1: {positive: true}
  m2: {positive: true}
  m3: {positive: true}
  l1: {positive: true}
  l2: {positive: true}
  l3: {positive: true}
  Izz3: {positive: true}
  g: {positive: true, sample: [9, 10]}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
  - {type: revolute, variable: theta3, alpha: 0, a: l2, d: 0, theta: theta3}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
  - {mass: m3, com: [l3, 0, 0], inertia: [0, 0, Izz3]}
gravity: [0, -g, 0]
questions:
  - {id: M, ask: mass_matrix, points: 4}
  - {id: G, ask: gravity_terms, points: 3}
"""

# By hand: p1 = l1 e(q1), p2 = p1 + l2 e(q12), p3 = p2 + l3 e(q123); M = sum m_i J_i^T J_i + Izz3 [1 1 1]^T [1 1 1];
# G = dU/dq with U = g (m1 y1 + m2 y2 + m3 y3). c23 = cos(theta2 + theta3), c123 = cos(theta1 + theta2 + theta3).
_M11 = ("m1*l1^2 + m2*(l1^2 + l2^2 + 2*l1*l2*cos(theta2)) + m3*(l1^2 + l2^2 + l3^2 + 2*l1*l2*cos(theta2)"
        " + 2*l2*l3*cos(theta3) + 2*l1*l3*cos(theta2 + theta3)) + Izz3")
_M12 = ("m2*(l2^2 + l1*l2*cos(theta2)) + m3*(l2^2 + l3^2 + 2*l2*l3*cos(theta3) + l1*l2*cos(theta2)"
        " + l1*l3*cos(theta2 + theta3)) + Izz3")
_M13 = "m3*(l3^2 + l2*l3*cos(theta3) + l1*l3*cos(theta2 + theta3)) + Izz3"
_M22 = "m2*l2^2 + m3*(l2^2 + l3^2 + 2*l2*l3*cos(theta3)) + Izz3"
_M23 = "m3*(l3^2 + l2*l3*cos(theta3)) + Izz3"
_G1 = "g*((m1 + m2 + m3)*l1*cos(theta1) + (m2 + m3)*l2*cos(theta1 + theta2) + m3*l3*cos(theta1 + theta2 + theta3))"
_G2 = "g*((m2 + m3)*l2*cos(theta1 + theta2) + m3*l3*cos(theta1 + theta2 + theta3))"
_G3 = "g*m3*l3*cos(theta1 + theta2 + theta3)"


def _busy(cpu, stop) -> None:  # pragma: no cover - runs in a child process
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})
    while not stop.is_set():
        sum(i * i for i in range(10_000))


def _contended_submission() -> dict:
    """M11 and G1 correct but slow to prove the old way (a power of sin^2 + cos^2 + sin^2 + cos^2 - 1 = 1);
    M33 and G3 wrong by a factor 1.0000001, which only the symbolic check can see."""
    one = "(sin(theta1)^2 + cos(theta1)^2 + sin(theta2)^2 + cos(theta2)^2 - 1)"
    M = [[f"({_M11})*{one}^4", _M12, _M13],
         [_M12, _M22, _M23],
         [_M13, _M23, "1.0000001*(Izz3 + m3*l3^2)"]]
    G = [f"({_G1})*{one}^3", _G2, f"1.0000001*{_G3}"]
    return {"problem": "planar-rrr-test", "student": "s", "answers": {"M": M, "G": G}}


@pytest.mark.slow
def test_verdict_is_identical_under_cpu_contention(tmp_path):
    # on an idle machine the old shared 1 s budget just sufficed to reject M33; with two busy processes on the
    # same CPU it ran out first and M33 was accepted. Work budgets do not care.
    problem = tmp_path / "rrr.yaml"
    problem.write_text(RRR_PROBLEM)
    submission = tmp_path / "student.yaml"
    submission.write_text(json.dumps(_contended_submission()))
    cmd = [sys.executable, "-m", "robograde", "check", str(problem), str(submission), "--format", "json"]
    cpu = min(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None

    def run() -> subprocess.CompletedProcess:
        pin = (lambda: os.sched_setaffinity(0, {cpu})) if cpu is not None else None
        return subprocess.run(cmd, check=False, capture_output=True, timeout=600, preexec_fn=pin)

    idle = run()
    fork = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else multiprocessing
    stop = fork.Event()
    hogs = [fork.Process(target=_busy, args=(cpu, stop), daemon=True) for _ in range(2)]
    for h in hogs:
        h.start()
    try:
        busy = run()
    finally:
        stop.set()
        for h in hogs:
            h.join(10)
    assert idle.returncode == busy.returncode == 1, (idle.stderr, busy.stderr)
    assert idle.stdout, idle.stderr
    assert idle.stdout == busy.stdout  # byte-identical verdicts
    verdict = {q["id"]: q for q in json.loads(idle.stdout)["questions"]}
    entries = {(q, e["row"], e["column"]): (e["verdict"], e["method"]) for q in verdict for e in verdict[q]["entries"]}
    assert entries["M", 1, 1] == ("correct", "symbolic")
    assert entries["M", 3, 3] == ("incorrect", "symbolic")
    assert entries["G", 1, 1] == ("correct", "symbolic")
    assert entries["G", 3, 1] == ("incorrect", "symbolic")
    assert verdict["M"]["verdict"] == verdict["G"]["verdict"] == "partial"

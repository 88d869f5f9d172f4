"""The 40-digit recheck decides first in double precision, and still as sympy's evaluation does.

``recheck.agrees_precisely`` runs its programs at each point in plain doubles with a running error
bound (``robograde.floatbound``) before any 40-digit arithmetic. The ground truth here is sympy
alone, written in this file: substitute the sample values read as 40-digit Floats, ``sp.N(..., 40)``,
compare as the recheck's contract says. On Craig 6.7 entries written as students write them (right
and grossly wrong, from the benchmark's generator) and on entries built to defeat a double
evaluation (exact zeros times 1e12, huge coefficients, near cancellations, near poles, large
exponents, underflow, decimals for pi), the recheck's outcome is the oracle's, and the double
pre-decision is the one that decides the gross mismatches.
"""

from __future__ import annotations

import importlib
import random
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from helpers import recheck_oracle
from robograde import floatbound, recheck
from robograde.names import NameResolver
from robograde.recheck import MAX_POINTS, agrees_precisely
from robograde.reference import ProblemReference
from robograde.safeexpr import parse_formula
from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parents[1]
CRAIG = ProblemSpec.from_file(ROOT / "problems" / "craig-6.7-planar-rr.yaml")


def _bench_reader():
    sys.path.insert(0, str(ROOT / "bench"))
    try:
        return importlib.import_module("bench_reader")
    finally:
        sys.path.remove(str(ROOT / "bench"))


# -- the oracle: sympy alone ------------------------------------------------------------------


def _oracle(answer, reference, symbols, values, points, scale, rtol):
    return recheck_oracle(answer, reference, symbols, values, points, scale, rtol, MAX_POINTS)


# -- the corpus ---------------------------------------------------------------------------------


def _setup():
    pr = ProblemReference(CRAIG)
    symbols = pr.symbols
    rng = np.random.default_rng(67)
    values = {name: rng.uniform(0.2, 3.0, 24) for name in symbols}
    resolver = NameResolver(CRAIG)
    hits: set = set()

    def read(text):
        return parse_formula(text, resolve=lambda n: resolver(n, hits), degrees=True, implicit=True)

    return pr, symbols, values, read


def _craig_entries(n_submissions):
    """(question, r, c, text) for every entry of ``n_submissions`` generated submissions (half of them wrong)."""
    br = _bench_reader()
    out = []
    for sub in br.distinct_submissions(n_submissions, seed=5, wrong=0.5):
        for qid, value in sub["answers"].items():
            for r, row in enumerate(value):
                for c, text in enumerate(row if isinstance(row, list) else [row]):
                    out.append((qid, r, c, text))
    return out


def _right_texts():
    """Craig's closed forms (eqs. 6.58-6.60) by question and entry, as a student writes them."""
    return {
        ("M", 0, 0): "l2^2*m2 + 2*l1*l2*m2*cos(theta2) + l1^2*(m1 + m2)",
        ("M", 0, 1): "l2^2*m2 + l1*l2*m2*cos(theta2)",
        ("V", 0, 0): "-m2*l1*l2*sin(theta2)*theta2_dot^2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot",
        ("V", 1, 0): "m2*l1*l2*sin(theta2)*theta1_dot^2",
        ("G", 0, 0): "m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)",
        ("G", 1, 0): "m2*l2*g*cos(theta1 + theta2)",
    }


#: Answers built to defeat a double evaluation, from a right entry {e}; {t} is a number within
#: 1e-15 of theta1's value at the first point, {x} exactly that value as written by repr.
HARD = [
    "({e}) + 1e12*(sin(theta1)^2 + cos(theta1)^2 - 1)",
    "({e}) + 10^40*(sin(theta2)^2 + cos(theta2)^2 - 1)",
    "1e200*({e}) - 1e200*({e}) + ({e})",
    "({e})*1e300*1e300/1e300/1e300",
    "({e}) + 1e-300*1e-300*1e300*1e300",
    "({e}) + (theta1 + 1e-13) - theta1",
    "({e}) + (theta1 + 1e-11) - theta1",
    "({e}) + (theta1 + 1e-9) - theta1",
    "({e}) + 1e-20/(cos(theta1) - cos({t}))",
    "({e}) + 1e-30/(cos(theta1) - cos({x}))",
    "({e}) + 1e-3/(theta1 - {x})",
    "({e})^64/({e})^63",
    "({e})^41/({e})^40",
    "exp(theta1)^60*exp(-60*theta1)*({e})",
    "({e})*theta1^(40*m1)/theta1^(40*m1)",
    "({e})*(theta1 + 1e-6)^(60*m1)/theta1^(60*m1)",
    "exp(64*log(1 + 1e-10*m1))*({e})/(1 + 1e-10*m1)^64",  # (a hidden power beyond 64 is refused when read)
    "({e}) + 3.14159265358979 - pi",
    "({e})*3.14159265358979/pi",
    "({e})*3.141592653589793238462643383279/pi",
    "({e}) + 0.1 + 0.2 - 0.3",
    "sqrt(({e})^2)",
    "log(exp({e}))",
    "({e})*tan(theta1)/tan(theta1)",
    "({e}) + sign(theta1 - {x})",
    "({e}) + asin(sin(theta2)) - asin(sin(theta2))*(1 + 1e-14)",
    "({e})*atan2(sin(theta1), cos(theta1))/theta1",
    "1e16*({e}) - 1e16*({e}) + ({e})",
]
#: Gross mistakes of a right entry {e}: the double evaluation settles them.
GROSS = ["-({e})", "({e}) + theta1", "2*({e})", "({e}) - m1*g", "1e200*(({e}) + 1)", "({e})*cos(theta1)"]


def _run(answer, reference, symbols, values, points, scale, rtol):
    before = dict(recheck.DECIDED)
    got = agrees_precisely(answer, reference, symbols, values, points, scale,
                           answer_ops=1, reference_ops=1, rtol=rtol)
    return got, {k: recheck.DECIDED[k] - before[k] for k in before}


def test_recheck_decides_as_sympy_on_craig_entries_and_the_double_evaluation_settles_the_wrong_ones():
    """Craig 6.7 M, V, G entries as students write them, about half wrong (a sign, a dropped term,
    a coefficient): the recheck's outcome is sympy's, and each wrong entry is settled at its first
    point in double precision, without any 40-digit evaluation."""
    pr, symbols, values, read = _setup()
    checked = settled = wrong_entries = 0
    for qid, r, c, text in _craig_entries(20):
        formula = read(text)
        answer = formula.to_sympy(symbols)
        reference = pr.question(qid).exact[r, c]
        points = [3, 7, 11]
        want = _oracle(answer, reference, symbols, values, points, 1.0, 1e-12)
        for given in (formula, answer):
            got, decided = _run(given, reference, symbols, values, points, 1.0, 1e-12)
            assert got == want, (qid, r, c, text, type(given).__name__)
            checked += 1
            if want is False:
                assert decided == {"double": 1, "40 digits": 0, "sympy": 0}, (text, decided)
                settled += 1
        wrong_entries += want is False
    assert wrong_entries > 30 and settled == 2 * wrong_entries
    assert checked > 150


def test_recheck_decides_as_sympy_where_double_precision_fails():
    """Exact zeros times 1e12, huge coefficients, near cancellations and poles, large exponents,
    underflow, decimals for pi: the outcome is the oracle's at two tolerances, from a formula and
    from its sympy expression; where doubles cannot tell, the 40-digit path decides."""
    pr, symbols, values, read = _setup()
    x0 = float(values["theta1"][0])
    t0 = repr(x0 + 4e-15)
    outcomes = {True: 0, False: 0, None: 0, "cancels": 0}
    for (qid, r, c), e in _right_texts().items():
        reference = pr.question(qid).exact[r, c]
        for wrap in HARD + GROSS:
            text = wrap.format(e=e, t=t0, x=repr(x0))
            formula = read(text)
            answer = formula.to_sympy(symbols)
            for rtol in (1e-12, 1e-20):
                points = [0, 1, 2]
                want = _oracle(answer, reference, symbols, values, points, 1.0, rtol)
                outcomes[want] += 1
                for given in (formula, answer):
                    got, decided = _run(given, reference, symbols, values, points, 1.0, rtol)
                    assert got == want, (text, rtol, type(given).__name__)
                    if wrap in GROSS:
                        assert decided["double"] == 1 and decided["40 digits"] == decided["sympy"] == 0, (text, decided)
    assert min(outcomes.values()) > 0, outcomes  # the corpus reaches every outcome


def test_a_cancellation_doubles_cannot_see_through_is_left_to_40_digits():
    """A right entry plus 1e12*(sin^2 + cos^2 - 1) differs from the right value in doubles by
    ~1e-4; the double bound says it cannot tell, and the 40-digit evaluation finds agreement."""
    pr, symbols, values, read = _setup()
    e = _right_texts()[("G", 0, 0)]
    formula = read(f"{e} + 1e12*(sin(theta1)^2 + cos(theta1)^2 - 1)")
    reference = pr.question("G").exact[0, 0]
    points = [0, 1, 2, 3]
    got, decided = _run(formula, reference, symbols, values, points, 1.0, 1e-12)
    assert got is True and decided["double"] == 0 and decided["40 digits"] + decided["sympy"] == len(points)


def test_double_error_bound_contains_the_exact_value():
    """floatbound's bound (without the recheck's safety factor) is at least the distance of its
    double result from the exact value at the point's decimal reading (sympy, 60 digits)."""
    _, symbols, values, read = _setup()
    x0 = float(values["theta1"][0])
    texts = [t.format(e=e, t=repr(x0 + 4e-15), x=repr(x0)) for e in _right_texts().values() for t in HARD + GROSS]
    texts += [t for _, _, _, t in _craig_entries(4)]
    rng = random.Random(1)
    compared = 0
    for text in texts:
        formula = read(text)
        program = recheck._compile_formula(formula, symbols)
        expr = formula.to_sympy(symbols)
        for i in rng.sample(range(24), 3):
            point = {symbols[n]: float(values[n][i]) for n in symbols}
            found = floatbound.evaluate(program, point, [])
            if found is None:
                continue
            value, bound = found
            exact = sp.N(expr.xreplace({s: sp.Float(repr(v), 60) for s, v in point.items()}), 60)
            if not exact.is_real or not exact.is_finite:
                continue
            assert abs(sp.Float(value, 60) - exact) <= sp.Float(bound, 60), (text, i, value, bound)
            compared += 1
    assert compared > 100


@pytest.mark.parametrize("text", ["sqrt(theta1 - 4)", "log(theta1 - 4)", "(theta1 - 4)^(1/3)",
                                  "1/(theta1 - theta1)", "exp(1e4*theta1)", "(theta1*1e300)*(theta1*1e300)", "nosuchname"])
def test_double_evaluation_gives_no_value_where_sympys_may_not_be_real_and_finite(text):
    _, symbols, values, _ = _setup()
    formula = parse_formula(text)
    program = recheck._compile_formula(formula, symbols)
    point = {symbols[n]: float(values[n][0]) for n in symbols}  # theta1 < 3 there
    assert floatbound.evaluate(program, point, []) is None

"""``robograde solve --at`` with only some values: numbers are computed, symbols kept.

Ground truth is Craig's Example 6.7 closed form (planar RR arm, point masses at the link ends),
written out here: M11 = m2 l2^2 + 2 m2 l1 l2 c2 + (m1 + m2) l1^2, M12 = m2 l2^2 + m2 l1 l2 c2,
M22 = m2 l2^2; G1 = m2 l2 g c12 + (m1 + m2) l1 g c1, G2 = m2 l2 g c12; and cos(0.5) from Python's
math module.
"""

from __future__ import annotations

import math
import random

import sympy as sp
from click.testing import CliRunner

from conftest import PROBLEMS
from robograde.commands import cli
from robograde.solving import parse_values, solve
from robograde.spec import ProblemSpec

CRAIG = PROBLEMS / "craig-6.7-planar-rr.yaml"


def craig_m(m1, m2, l1, l2, th2):
    c2 = math.cos(th2)
    return [[m2 * l2**2 + 2 * m2 * l1 * l2 * c2 + (m1 + m2) * l1**2, m2 * l2**2 + m2 * l1 * l2 * c2],
            [m2 * l2**2 + m2 * l1 * l2 * c2, m2 * l2**2]]


def craig_g(m1, m2, l1, l2, g, th1, th2):
    return [m2 * l2 * g * math.cos(th1 + th2) + (m1 + m2) * l1 * g * math.cos(th1), m2 * l2 * g * math.cos(th1 + th2)]


def numbers_in(expr: sp.Basic) -> list[sp.Basic]:
    """The parts of ``expr`` that are numbers but not plain integers or decimals (sin(1/2), 1/4, pi)."""
    found = []
    for node in sp.preorder_traversal(expr):
        if node.is_number and not (node.is_Integer or node.is_Float):
            found.append(node)
    return found


def test_some_values_given_computes_every_term_they_determine():
    problem = ProblemSpec.from_file(CRAIG)
    values = parse_values(problem, {"theta2": "0.5", "l1": "0.5"})
    answers = dict(solve(problem, ["M", "G"], at=values).answers)
    sym = problem.robot.symbols()
    rng = random.Random(67)
    for M, G in [(answers["M"], answers["G"])]:
        for entry in [*M, *G]:
            assert not numbers_in(entry), (entry, numbers_in(entry))  # sin(1/2) computed, 1/4 written 0.25
            assert entry.free_symbols <= {sym[n] for n in ("m1", "m2", "l2", "g", "theta1")}
        for _ in range(5):  # and the answer is Craig's, at random values of the symbols still free
            m1, m2, l2, g, th1 = (rng.uniform(0.5, 2) for _ in range(5))
            at = {sym["m1"]: m1, sym["m2"]: m2, sym["l2"]: l2, sym["g"]: g, sym["theta1"]: th1}
            want_m, want_g = craig_m(m1, m2, 0.5, l2, 0.5), craig_g(m1, m2, 0.5, l2, g, th1, 0.5)
            for r in range(2):
                assert math.isclose(float(G[r].xreplace(at)), want_g[r], rel_tol=1e-12, abs_tol=1e-12)
                for c in range(2):
                    assert math.isclose(float(M[r, c].xreplace(at)), want_m[r][c], rel_tol=1e-12)


def test_solve_prints_decimals_where_values_are_given_and_symbols_where_not():
    result = CliRunner().invoke(cli, ["solve", str(CRAIG), "-q", "M", "-q", "J", "--at", "theta2=0.5", "--at", "l1=0.5"])
    assert result.exit_code == 0, result.output
    out = result.output
    assert "sin(0.5)" not in out and "cos(0.5)" not in out and "/" not in out.split("\n", 2)[2]
    assert f"{math.cos(0.5):.15g}" in out and f"{math.sin(0.5):.15g}" in out  # computed, to 15 digits
    assert "0.25⋅m₁" in out  # (m1 + m2) l1^2 with l1 = 0.5: 0.25, not 1/4
    assert "l₂" in out and "θ̈" not in out  # what was not given stays a symbol


def test_values_given_as_exact_numbers_are_computed_too():
    problem = ProblemSpec.from_file(CRAIG)
    values = parse_values(problem, {"theta2": "pi/3", "l1": "1/2"})
    M = dict(solve(problem, ["M"], at=values).answers)["M"]
    assert all(not numbers_in(e) for e in M)
    m2, l2 = problem.robot.symbols()["m2"], problem.robot.symbols()["l2"]
    # M22 - M12 = -m2 l1 l2 c2 = -m2 l2 / 4 at l1 = 1/2, theta2 = 60 degrees
    assert math.isclose(float((M[1, 1] - M[0, 1]).xreplace({m2: 1, l2: 1})), -0.25, rel_tol=1e-12)

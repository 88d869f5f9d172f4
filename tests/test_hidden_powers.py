"""A power hidden in exp(c*log(x)) is held to the exponent limit, as a written power is.

sympy builds exp(c*log(x)) as x**c; with c = 10**10 and x = 1 + 1e-10 that is an exact rational of
ten billion digits (its value, about 2.718, looks harmless), so reading such an answer exactly
would never finish. Found by an adversarial review; the texts below are the attack and its cousins.
"""

from __future__ import annotations

import pytest
import sympy as sp

from robograde.errors import FormulaError
from robograde.safeexpr import parse_formula


@pytest.mark.parametrize("text", [
    "exp(10^10*log(1 + 1e-10))",
    "exp(10^10*log(theta1))",
    "exp(1 + 10^10*log(theta1)/3)",
    "exp(-(10^5)*log(2 + theta1))",
    "2*exp(pi*10^9*log(1 + 1e-12))",
    "exp(2)^(10000000000*log(1.0000000001))",  # exp(k)^u is exp(k*u): the same power
    "sqrt(E)^(10000000000*log(1.0000000001))",
    "(E*E)^(10000000000*log(1.0000000001))",
    "exp(64)^(64*log(theta1))",  # 64 * 64 = 4096 > 64
])
def test_exp_of_a_huge_multiple_of_a_log_is_refused(text):
    with pytest.raises(FormulaError, match=r"exp\(c\*log\(x\)\) is the power x\^c"):
        parse_formula(text)


def test_the_latex_exponential_to_a_huge_multiple_of_a_log_is_refused():
    from robograde.names import NameResolver
    from robograde.spec import ProblemSpec
    from robograde.texinput import read_latex_entry
    from conftest import PROBLEMS

    resolver = NameResolver(ProblemSpec.from_file(PROBLEMS / "craig-6.7-planar-rr.yaml"))
    for text in (r"(e^{2})^{10000000000\ln(1.0000000001)}", r"e^{10^{10}\ln(1 + 10^{-10})}"):
        with pytest.raises(FormulaError):
            read_latex_entry(text, resolver, set())


def test_e_to_a_huge_multiple_of_a_log_is_refused():
    with pytest.raises(FormulaError):
        parse_formula("E^(10^10*log(theta1))")


@pytest.mark.parametrize("text, expected", [
    ("exp(2*log(theta1))", sp.Symbol("theta1") ** 2),
    ("exp(theta1*log(2))", sp.exp(sp.Symbol("theta1") * sp.log(2))),
    ("exp(1 + 3*log(2))", 8 * sp.E),
    ("exp(2)^(3*log(theta1))", sp.Symbol("theta1") ** 6),
    ("log(theta1) + exp(theta1)", sp.log(sp.Symbol("theta1")) + sp.exp(sp.Symbol("theta1"))),
])
def test_exp_and_log_within_the_limit_read_as_written(text, expected):
    assert parse_formula(text).to_sympy() == expected

"""robograde.exprs.as_expr: numbers and sympy objects become expressions; text never does."""

from fractions import Fraction

import pytest
import sympy as sp

from robograde.exprs import as_expr


def test_numbers_become_exact_sympy_numbers_and_sympy_objects_pass_through():
    x = sp.Symbol("x")
    assert as_expr(3) == sp.Integer(3) and isinstance(as_expr(3), sp.Integer)
    assert as_expr(Fraction(1, 3)) == sp.Rational(1, 3)
    assert as_expr(0.5) == sp.Float(0.5)
    assert as_expr(x + 1) is not None and as_expr(x + 1) == x + 1


@pytest.mark.parametrize("value", ["x + 1", "__import__('os').system('true')", b"1", True, None, [1]])
def test_text_and_other_types_are_refused(value):
    with pytest.raises(TypeError):
        as_expr(value)

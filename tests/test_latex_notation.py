r"""LaTeX notation that a student meets beyond the basics (cli/robograde/texinput.py):

- spacing: TeX ignores plain spaces in math mode, so they never change the reading
  (``\sin\theta_1 \theta_2`` prints, and is read, exactly as ``\sin\theta_1\theta_2``);
  a gap TeX prints (``\,``) does end a function's bare argument;
- derivatives (``\frac{d}{d\theta_1}``) are not evaluated, and say so (a time derivative of one
  symbol, ``\frac{d\theta_1}{dt}``, is that symbol's rate: tests/test_latex_degrees_rates.py);
- powers of ten are ``1.5 \times 10^{3}``; the computer notation ``1.5e3`` is explained;
- ``e^{x}`` is the exponential unless the problem has a symbol e; a bare e, and E, are not
  Euler's number.

Every expected value is a sympy expression built by hand here, or a message written out.
"""

from __future__ import annotations

import re
from functools import cache

import pytest
import sympy
from conftest import PROBLEMS
from helpers import problem_resolver as resolver
from helpers import read_latex as read
from helpers import refused_latex as refused
from robograde.errors import FormulaError
from robograde.names import NameResolver
from robograde.spec import ProblemSpec
from robograde.texinput import read_latex_answer, translate

CRAIG = "craig-6.7-planar-rr"


@cache
def resolver_with_e() -> NameResolver:
    """Q-1's one-link problem with its constant c renamed e (and its alias C renamed E)."""
    text = (PROBLEMS / "seed-q1-one-link.yaml").read_text(encoding="utf-8")
    text = text.replace("  c: {description", "  e: {description").replace("C: c}", "E: e}")
    text = text.replace("c*t**2", "e*t**2")
    return NameResolver(ProblemSpec.from_text(text))


S = resolver().symbols
m1, l1, l2 = S["m1"], S["l1"], S["l2"]
t1, t2, t1d, t2d = S["theta1"], S["theta2"], S["theta1_dot"], S["theta2_dot"]
sin, cos, exp = sympy.sin, sympy.cos, sympy.exp


def meaning(formula, symbols=S) -> sympy.Expr:
    return formula.to_sympy(symbols)


def outcome(text: str):
    """What reading ``text`` gives: ("read", its sympy expression) or ("refused", the message)."""
    try:
        return "read", meaning(read(text))
    except FormulaError as exc:
        return "refused", exc.message


# -- plain spaces print nothing, so they change nothing ----------------------------------------

AMBIGUOUS = "is the argument of {f} {a} or {a}{b}? Write {f}({a}){b} or {f}({a}{b})"

SAME_PRINT = [  # (without spaces, with spaces): TeX prints both alike
    (r"\sin\theta_1\theta_2", r"\sin\theta_1 \theta_2"),
    (r"\sin\theta_1\theta_2", r"\sin \theta_1  \theta_2"),
    (r"\cos\theta_1\dot\theta_2", r"\cos\theta_1 \dot\theta_2"),
    (r"\tan\theta_1(l_1+l_2)", r"\tan\theta_1 (l_1+l_2)"),
    (r"\sin^2\theta_1\theta_2", r"\sin^2\theta_1 \theta_2"),
    (r"\exp\theta_1 l_1", r"\exp\theta_1  l_1"),
    (r"\operatorname{sgn}\theta_1\theta_2", r"\operatorname{sgn} \theta_1 \theta_2"),
    (r"m_1\sin\theta_2\dot\theta_1^2", r"m_1 \sin\theta_2 \dot\theta_1^2"),
    (r"\sin\theta_1\cos\theta_2", r"\sin\theta_1 \cos\theta_2"),
    (r"\sin(\theta_1)\theta_2", r"\sin(\theta_1) \theta_2"),
    (r"\cos\theta_1+\theta_2", r"\cos\theta_1 + \theta_2"),
    (r"\sin\theta_1\sqrt{l_1}", r"\sin\theta_1 \sqrt{l_1}"),
    (r"l_1\cos\theta_1", r"l_1 \cos \theta_1"),
]


@pytest.mark.parametrize("glued, spaced", SAME_PRINT, ids=[s for s, _ in SAME_PRINT])
def test_plain_spaces_never_change_the_reading_or_the_error(glued, spaced):
    assert outcome(glued) == outcome(spaced)


def spaced_out(text: str) -> str:
    """The same formula with a space before every backslash and after every command name."""
    return re.sub(r"(\\[A-Za-z]+)", r" \1 ", text)


@pytest.mark.parametrize("text", [
    r"-m_2 l_1 l_2\sin\theta_2\,\dot\theta_2^2 - 2m_2 l_1 l_2\sin(\theta_2)\dot\theta_1\dot\theta_2",
    r"m_2 l_2 g\cos(\theta_1+\theta_2) + (m_1+m_2) l_1 g\cos\theta_1",
    r"\frac{1}{2}m_1 l_1^2\dot\theta_1^2", r"\sin\theta_2\dot\theta_1^2", r"\cos\theta_1 l_1",
    r"\sin 2\theta_1", r"e^{\theta_1} m_1",
])
def test_spacing_out_a_whole_answer_keeps_its_reading(text):
    assert outcome(text) == outcome(spaced_out(text))


def test_a_bare_argument_followed_by_a_factor_is_ambiguous_however_it_is_spaced():
    message = AMBIGUOUS.format(f=r"\sin", a=r"\theta_1", b=r"\theta_2")
    for text, column in ((r"\sin\theta_1\theta_2", 13), (r"\sin\theta_1 \theta_2", 14),
                         (r"\sin\theta_1\!\theta_2", 15)):  # \! prints no gap: it pulls closer
        err = refused(text)
        assert (err.message, err.column) == (message, column), text


@pytest.mark.parametrize("text", [r"m_2 \sin\theta_2 \dot\theta_1^2", r"m_2\sin\theta_2\dot\theta_1^2",
                                  r"m_2 \sin \theta_2 \dot{\theta}_1^2"])
def test_a_rate_after_a_bare_angle_ends_the_argument_however_it_is_spaced(text):
    # Craig's m2 s2 qd1^2: a rate is never part of an angle, so the reading is the textbook's
    assert meaning(read(text)) == S["m2"] * sin(t2) * t1d**2


def test_a_number_argument_followed_by_a_rate_is_still_ambiguous():
    refused(r"\sin 2\dot\theta_1")


@pytest.mark.parametrize("text", [r"\sin\theta_1\,\theta_2", r"\sin\theta_1\;\theta_2", r"\sin\theta_1\:\theta_2",
                                  r"\sin\theta_1~\theta_2", r"\sin\theta_1\ \theta_2", r"\sin\theta_1\quad\theta_2"])
def test_a_gap_that_tex_prints_ends_the_bare_argument(text):
    assert meaning(read(text)) == sin(t1) * t2


def test_a_new_function_or_parentheses_keep_a_product_readable():
    assert meaning(read(r"\sin\theta_1 \cos\theta_2")) == sin(t1) * cos(t2)
    assert meaning(read(r"\sin(\theta_1) \theta_2")) == sin(t1) * t2
    assert meaning(read(r"\theta_2 \sin\theta_1")) == t2 * sin(t1)
    assert meaning(read(r"m_2 l_1 l_2 \dot\theta_1^2 \sin\theta_2")) == S["m2"] * l1 * l2 * t1d**2 * sin(t2)


def test_the_plain_reader_also_never_guesses_where_an_argument_ends():
    # the same rule in spirit: plain text needs parentheses around every argument
    with pytest.raises(FormulaError) as err:
        resolver().parse("sin theta1 theta2", set())
    assert "its argument needs parentheses" in err.value.message
    assert resolver().parse("sin(theta1) theta2", set()).to_sympy(S) == sin(t1) * t2


# -- derivatives are not evaluated --------------------------------------------------------------

NOT_EVALUATED = ("is a derivative: integrals, sums, limits and derivatives are not evaluated; write the result as "
                 "an expression")


@pytest.mark.parametrize("text, shown, column", [
    (r"\frac{d}{d\theta_1}", r"\frac{d}{d\theta_1}", 1),
    (r"\frac{d}{dt}\left(m_1 l_1^2 \dot\theta_1\right)", r"\frac{d}{dt}", 1),
    (r"m_1 + \dfrac{d^2}{dt^2}(l_1 \theta_1)", r"\dfrac{d^2}{dt^2}", 7),
    (r"\frac{d\theta_1}{d\theta_2}", r"\frac{d\theta_1}{d\theta_2}", 1),
    (r"\frac{\mathrm{d}}{\mathrm{d}t} \cos\theta_1", r"\frac{\mathrm{d}}{\mathrm{d}t}", 1),
    (r"\tfrac{d}{d t}(l_1 + l_2)", r"\tfrac{d}{dt}", 1),
])
def test_a_derivative_operator_is_refused_as_not_evaluated_at_its_column(text, shown, column):
    err = refused(text)
    assert (err.message, err.column) == (f"'{shown}' {NOT_EVALUATED}", column)


def test_a_derivative_in_a_matrix_names_its_entry():
    with pytest.raises(FormulaError) as err:
        read_latex_answer(r"\begin{bmatrix} m_1 & \frac{d}{dt}(m_1 l_1) \end{bmatrix}", resolver(), set())
    assert err.value.message == rf"row 1, entry 2: '\frac{{d}}{{dt}}' {NOT_EVALUATED}"
    assert err.value.column == 23


def test_a_fraction_of_subscripted_ds_is_a_fraction_of_symbols():
    names = resolver("seed-q2-pr")
    d1, l1_ = names.symbols["d1"], names.symbols["l1"]
    assert meaning(read(r"\frac{d_1}{l_1}", names), names.symbols) == d1 / l1_


# -- powers of ten --------------------------------------------------------------------------------

@pytest.mark.parametrize("text, written, letter, latex, column", [
    ("1.5e3", "1.5e3", "e", r"1.5 \times 10^{3}", 1),
    ("m_1 + 2E-4", "2E-4", "E", r"2 \times 10^{-4}", 7),
    ("2.5e+3 l_1", "2.5e+3", "e", r"2.5 \times 10^{3}", 1),
    ("3E12", "3E12", "E", r"3 \times 10^{12}", 1),
    ("1.5 e - 3", "1.5e-3", "e", r"1.5 \times 10^{-3}", 1),  # spaced as TeX prints it: the same message
])
def test_computer_notation_for_a_power_of_ten_is_explained_with_its_latex_spelling(text, written, letter, latex,
                                                                                   column):
    err = refused(text)
    assert err.message == (f"'{written}' is computer notation for a power of ten, which TeX prints as a product "
                           f"with the letter {letter}: write {latex}")
    assert err.column == column


def test_a_power_of_ten_written_as_tex_prints_it_is_read():
    assert meaning(read(r"1.5 \times 10^{3}")) == 1500
    assert meaning(read(r"2 \cdot 10^{-3} m_1")) == sympy.Rational(2, 1000) * m1
    assert resolver().parse("1.5e3", set()).to_sympy(S) == 1500  # the plain syntax keeps its e-notation


# -- e^{x} ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    (r"e^{\theta_1}", exp(t1)),
    (r"e^\theta", None),
    (r"e^{-\theta_1} + 1", exp(-t1) + 1),
    (r"e^2 m_1", exp(2) * m1),
    (r"m_1 e^{\frac{\theta_1}{2}}", m1 * exp(t1 / 2)),
    (r"\mathrm{e}^{\theta_1}", exp(t1)),
    (r"{e^{\theta_1}}^2", exp(t1) ** 2),
    (r"\sin\theta_1 \, e^{\theta_2}", sin(t1) * exp(t2)),
])
def test_e_to_a_power_is_the_exponential_when_the_problem_has_no_symbol_e(text, expected):
    if expected is None:  # theta is not one of Craig 6.7's names: only the translation is checked
        assert translate(text) == "exp(theta)"
        return
    formula = read(text)
    assert meaning(formula) == expected
    assert formula.implicit is True  # so that "read 'e^{...}' as 'exp(...)'" is shown


def test_the_exponential_is_echoed_as_exp():
    assert str(read(r"e^{\theta_1}")) == "exp(theta1)"
    assert translate(r"2e^{x}") == "2 exp(x)"


def test_e_to_a_power_is_the_problems_symbol_when_it_has_one():
    names = resolver_with_e()
    e, t, th = names.symbols["e"], names.symbols["t"], names.symbols["theta1"]
    assert meaning(read(r"e^{2}", names), names.symbols) == e**2
    assert meaning(read(r"e^{\theta_1} t", names), names.symbols) == e**th * t
    assert meaning(read(r"2 e t", names), names.symbols) == 2 * e * t  # a bare e is that symbol too
    assert meaning(read(r"E t^2", names), names.symbols) == e * t**2  # E, the problem's alias of e
    assert translate(r"e^{x}", letters=frozenset({"e"})) == "e^(x)"


@pytest.mark.parametrize("text, column", [("e", 1), ("2e", 2), (r"m_1 + e", 7), (r"e \theta_1", 1), ("e - 3", 1)])
def test_a_bare_e_gets_the_exponential_hint(text, column):
    err = refused(text)
    assert err.message == r"'e' is not a symbol of this problem: write the exponential function as \exp(x) or e^{x}"
    assert err.column == column


def test_an_upright_e_is_the_same_letter_e():
    assert meaning(read(r"\mathrm{e}^{\theta_1}")) == exp(t1)
    err = refused(r"m_1 \mathrm{e}")
    assert err.message == r"'e' is not a symbol of this problem: write the exponential function as \exp(x) or e^{x}"
    assert err.column == 5


def test_capital_e_is_not_eulers_number_in_latex():
    err = refused(r"m_1 E")
    assert err.message == (r"'E' is not a symbol of this problem, and in LaTeX it is not Euler's number either: "
                           r"write the exponential function as \exp(x) or e^{x}")
    assert err.column == 5


@pytest.mark.parametrize("text, column, message", [
    (r"e^{\theta_1}^2", 13, "two exponents in a row: write (x^a)^b or x^{a b}"),
    (r"e^{}", 4, "the exponent opened at column 3 is empty"),
    (r"e^{\theta_1", 12, "the exponent opened at column 3 is never closed"),
    (r"e^23", 3, "TeX raises only the first character after '^' (x^23 prints as x^2 followed by 3): write x^{23}"),
])
def test_a_malformed_exponential_is_refused_like_any_power(text, column, message):
    err = refused(text)
    assert (err.message, err.column) == (message, column)


def test_a_subscripted_or_dotted_e_is_a_symbol_not_the_exponential():
    assert translate(r"e_1^{2}") == "e1^(2)"
    assert translate(r"\dot e^{2}") == "e_dot^(2)"


def test_sympys_latex_of_an_exponential_reads_back():
    expected = m1 * exp(-t1) + l1 * exp(t2 / 2) * t1d
    text = sympy.latex(expected)  # sympy prints exp(x) as e^{x}
    assert "e^{" in text
    assert sympy.simplify(meaning(read(text)) - expected) == 0


@pytest.mark.parametrize("text, symbol", [
    (r"\sin\theta_1\mathrm{m}_2", r"\mathrm{m}_2"),
    (r"\sin\theta_1 \mathrm{m}", r"\mathrm{m}"),
    (r"\sin\theta_1\mathrm{m_2}", r"\mathrm{m_2}"),
])
def test_a_glued_argument_written_with_mathrm_is_quoted_whole_in_the_question_asked(text, symbol):
    message = str(refused(text))
    # the two readings, each spelled out: never a bare "..." standing for the symbol
    assert f"Write \\sin(\\theta_1){symbol} or \\sin(\\theta_1{symbol})" in message
    assert "..." not in message

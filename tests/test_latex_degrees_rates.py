r"""Two LaTeX spellings students type all the time (cli/robograde/texinput.py):

- degrees after a number, also as a function's bare argument: ``\sin 30^\circ`` is the sine of
  30 degrees, because the degree sign belongs to the number; an operand after it is as ambiguous
  as after any number argument, and a degree sign after a symbol is refused;
- time derivatives of one symbol, read as that symbol's rate (Craig's \dot\theta_1):
  ``\frac{d\theta_1}{dt}``, ``d\theta_1/dt``, ``\frac{d}{dt}\theta_1`` and with d^2/dt^2 the
  acceleration; never where d could be a symbol of the problem (``d_2``, or a problem with d).

Expected values come from outside the LaTeX reader: the math module (sin 30° = 1/2), sympy
expressions built by hand from the problem's own symbols (theta1_dot is the symbol the problem
declares for the rate of theta1), and the plain reading of the equivalent plain text.
"""

from __future__ import annotations

import math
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
PR = "seed-q2-pr"  # a prismatic joint d1 (a DH offset named d): d_1 is a symbol, never a differential


@cache
def resolver_with(letter: str) -> NameResolver:
    """Q-1's one-link problem (symbols b, c, t) with its constant b renamed ``letter``."""
    text = (PROBLEMS / "seed-q1-one-link.yaml").read_text(encoding="utf-8")
    text = text.replace("  b: {description", f"  {letter}: {{description").replace("{B: b, C: c}", "{C: c}")
    text = text.replace("b*t", f"{letter}*t")
    names = NameResolver(ProblemSpec.from_text(text))
    assert letter in names.symbols
    return names


def value(text: str, names: NameResolver | None = None, **values: float) -> float:
    return float(read(text, names).evaluate(values))


S = resolver().symbols
l1, l2, m2 = S["l1"], S["l2"], S["m2"]
t1, t2 = S["theta1"], S["theta2"]
t1d, t2d, t1dd, t2dd = S["theta1_dot"], S["theta2_dot"], S["theta1_ddot"], S["theta2_ddot"]


def meaning(formula, symbols=S) -> sympy.Expr:
    return formula.to_sympy(symbols)


# -- degrees ----------------------------------------------------------------------------------------

SINE_OF_30_DEGREES = [r"\sin 30^\circ", r"\sin 30^{\circ}", "\\sin 30\u00b0", r"\sin(30^\circ)", r"\sin{30^\circ}",
                      r"\sin 30\degree", r"\sin 30{}^\circ", r"\sin 30 ^ \circ", r"\sin\left(30^\circ\right)"]


@pytest.mark.parametrize("text", SINE_OF_30_DEGREES)
def test_sine_of_degrees_written_with_circ_is_read_as_degrees(text):
    assert value(text) == pytest.approx(0.5)  # sin 30° = 1/2
    assert meaning(read(text)) == sympy.Rational(1, 2)


@pytest.mark.parametrize("text", SINE_OF_30_DEGREES)
def test_sine_of_degrees_reads_as_the_plain_sin_of_30deg(text):
    plain = resolver().parse("sin(30deg)", set())
    assert str(read(text)) == str(plain)


@pytest.mark.parametrize("text, expected", [
    (r"\cos 45^{\circ}", math.sqrt(2) / 2),
    (r"\tan 60^\circ", math.sqrt(3)),
    (r"\cos 90^\circ", 0.0),
    (r"\sin 1.5^\circ", math.sin(1.5 * math.pi / 180)),
    (r"\sin^2 30^\circ", 0.25),
    (r"\cos 45^\circ + \sin 30^\circ", math.sqrt(2) / 2 + 0.5),
    (r"\cos 60^\circ \cos 60^\circ", 0.25),  # another function ends the argument, as ever
    (r"\sin 30^\circ \cdot 4", 2.0),
    (r"2\sin 30^\circ", 1.0),
    ("\\tan 45\u00b0", 1.0),
])
def test_trigonometric_functions_of_degrees_have_their_textbook_values(text, expected):
    assert value(text) == pytest.approx(expected, abs=1e-15)


def test_a_degree_argument_then_a_symbol_after_an_operator_is_a_product():
    assert meaning(read(r"\sin 30^\circ \cdot l_1")) == l1 / 2
    assert meaning(read(r"l_1 \sin 30^\circ")) == l1 / 2
    assert meaning(read(r"\sin 30^\circ \cos\theta_1")) == sympy.cos(t1) / 2
    assert meaning(read(r"m_2 g l_2 \cos(\theta_1 + 30^\circ)")) == m2 * S["g"] * l2 * sympy.cos(t1 + sympy.pi / 6)


def test_the_degree_sign_alone_after_a_number_is_degrees():
    assert meaning(read("30\u00b0")) == sympy.pi / 6
    assert meaning(read(r"\theta_1 + 90^\circ")) == t1 + sympy.pi / 2


AMBIGUOUS = "is the argument of {f} {a} or {b}? Write {f}({a}){r} or {f}({b})"


@pytest.mark.parametrize("text, rest, column", [
    (r"\sin 30^\circ \theta_1", r"\theta_1", 15),
    (r"\sin 30^\circ\,\theta_1", r"\theta_1", 16),  # a gap does not end a number argument either
    (r"\sin 30^\circ \dot\theta_1", r"\dot\theta_1", 15),
    (r"\sin 30^\circ (l_1 + l_2)", "(l_1+l_2)", 15),  # the parenthesis is quoted whole
])
def test_an_operand_after_a_degree_argument_is_ambiguous_as_after_any_number(text, rest, column):
    # sin 30° θ1 prints like sin 2θ: is the argument 30° or 30°·θ1 (an angle like 30°·t)?
    err = refused(text)
    both = r"30^\circ" + rest
    assert (err.message, err.column) == (AMBIGUOUS.format(f=r"\sin", a=r"30^\circ", b=both, r=rest), column)


def test_a_refused_degree_argument_quotes_a_letter_apart_from_the_circ():
    err = refused(r"\sin 30^\circ l_1")
    assert err.message == r"is the argument of \sin 30^\circ or 30^\circ l_1? Write \sin(30^\circ)l_1 or " \
                          r"\sin(30^\circ l_1)"  # not \circl_1, a command TeX does not know


def test_the_spellings_a_degree_refusal_suggests_read_and_mean_different_things():
    err = refused(r"\sin 30^\circ \theta_1")
    first, second = re.findall(r"Write (.+) or (.+)$", err.message)[0]
    assert meaning(read(first)) == t1 / 2
    assert meaning(read(second)) == sympy.sin(sympy.pi / 6 * t1)


@pytest.mark.parametrize("text, column, message", [
    (r"\sin 2\theta^\circ", 13, (r"degrees follow a number, as in \sin 30^\circ; \theta is a symbol, not a number of "
                                r"degrees: write \sin(2\theta)")),
    (r"\sin 2\theta_1^\circ", 15, (r"degrees follow a number, as in \sin 30^\circ; \theta_1 is a symbol, not a number "
                                  r"of degrees: write \sin(2\theta_1)")),
    (r"\sin\theta_1^\circ", 13, (r"degrees follow a number, as in \sin 30^\circ; \theta_1 is a symbol, not a number of "
                                r"degrees: write \sin\theta_1")),
    ("\\cos\\theta_1\u00b0", 13, (r"degrees follow a number, as in \cos 30^\circ; \theta_1 is a symbol, not a number "
                                 r"of degrees: write \cos\theta_1")),
    (r"\theta_1^\circ", 10, r"degrees follow a number, as in 30^\circ"),
    (r"\sin 30^\circ^2", 14, (r"'\sin 30^\circ^...' has two exponents, which TeX refuses: write \sin^2 30^\circ for "
                             r"(\sin 30^\circ)^2")),
    ("30\u00b0\u00b0", 4, r"one degree sign is enough, as in 30^\circ"),
    (r"\sin 30^\circ 15'", 17, (r"minutes of arc (') are not read: write the angle in degrees with a decimal point, as "
                               r"in 30.5^\circ")),
])
def test_a_degree_sign_that_does_not_follow_a_number_is_refused_with_what_to_write(text, column, message):
    err = refused(text)
    assert (err.message, err.column) == (message, column)


@pytest.mark.parametrize("text, suggestion, expected", [
    (r"\sin 2\theta_1^\circ", r"\sin(2\theta_1)", sympy.sin(2 * t1)),
    (r"\sin\theta_1^\circ", r"\sin\theta_1", sympy.sin(t1)),
    (r"\sin 30^\circ^2", r"\sin^2 30^\circ", sympy.Rational(1, 4)),
])
def test_what_a_degree_refusal_suggests_reads(text, suggestion, expected):
    assert suggestion in refused(text).message
    assert meaning(read(suggestion)) == expected


def test_a_number_power_refusal_spells_the_function_power_apart_from_the_number():
    err = refused(r"\sin 30^2")
    assert err.message == r"'\sin 30^...' is ambiguous: write \sin^2 30 for (\sin 30)^2, or \sin(30^2)"
    assert value(r"\sin^2 30") == pytest.approx(math.sin(30) ** 2)


def test_a_bare_angle_still_ends_at_a_rate():
    assert meaning(read(r"\sin\theta_2 \dot\theta_1^2")) == sympy.sin(t2) * t1d**2
    assert meaning(read(r"\sin\theta_2 \frac{d\theta_1}{dt}")) == sympy.sin(t2) * t1d


# -- time derivatives -----------------------------------------------------------------------------

RATE_OF_THETA1 = [
    r"\frac{d\theta_1}{dt}", r"d\theta_1/dt", r"\frac{d}{dt}\theta_1", r"\dfrac{d\theta_1}{dt}",
    r"\tfrac{d\theta_1}{dt}",
    r"\frac{\mathrm{d}\theta_1}{\mathrm{d}t}", r"\mathrm{d}\theta_1/\mathrm{d}t", r"\frac{d \theta_1}{d t}",
    r"d\theta_1 / dt", r"\frac{d\theta_{1}}{dt}", r"\frac{d\theta_1(t)}{dt}", r"\frac{d}{dt}\theta_1(t)",
    r"\frac{d}{dt}(\theta_1)", r"\frac{d}{dt}\left(\theta_1\right)", r"\frac{d}{dt}{\theta_1}", r"d/dt\,\theta_1",
    r"\frac{dq_1}{dt}", r"dq_1/dt", r"\frac{d q_1}{dt}",
]


@pytest.mark.parametrize("text", RATE_OF_THETA1)
def test_a_time_derivative_of_a_joint_angle_is_its_rate(text):
    formula = read(text)
    assert meaning(formula) == t1d  # the problem's own symbol for the rate of theta1
    assert str(formula) == str(read(r"\dot\theta_1"))


@pytest.mark.parametrize("text", RATE_OF_THETA1)
def test_a_time_derivative_read_as_a_rate_is_echoed(text):
    assert read(text).implicit is True  # so that "read '...' as 'theta1_dot'" is shown


@pytest.mark.parametrize("text", [
    r"\frac{d^2\theta_2}{dt^2}", r"\frac{d^{2}\theta_2}{dt^{2}}", r"d^2\theta_2/dt^2", r"\frac{d^2}{dt^2}\theta_2",
    r"\frac{\mathrm{d}^2\theta_2}{\mathrm{d}t^2}", r"\frac{d\dot\theta_2}{dt}", r"\frac{d}{dt}\dot\theta_2",
    r"\frac{d}{dt}\dot{\theta}_2", r"\frac{d\dot{\theta_2}}{dt}",
])
def test_a_second_time_derivative_or_the_derivative_of_a_rate_is_the_acceleration(text):
    assert meaning(read(text)) == t2dd


def test_a_prismatic_joint_named_d_has_its_rate_read_too():
    names = resolver(PR)
    d1, d1d, d1dd = (names.symbols[n] for n in ("d1", "d1_dot", "d1_ddot"))
    assert meaning(read(r"\frac{dd_1}{dt}", names), names.symbols) == d1d
    assert meaning(read(r"\frac{d\,d_1}{dt}", names), names.symbols) == d1d
    assert meaning(read(r"\frac{d^2 d_1}{dt^2}", names), names.symbols) == d1dd
    assert meaning(read(r"m_2 d_1 \frac{d\theta_2}{dt}", names), names.symbols) == (
        names.symbols["m2"] * d1 * names.symbols["theta2_dot"])


NOT_A_DIFFERENTIAL = (r"'dt' is a time differential, not a symbol of this problem: a time derivative is read only as "
                      r"the rate of one symbol, as in \frac{d\theta_1}{dt} or \dot\theta_1 (a d with a subscript, like "
                      "d_1, is a symbol, never a differential); the derivative of anything else is not evaluated, "
                      "write it worked out")


def test_a_subscripted_d_is_a_symbol_and_never_a_differential():
    names = resolver(PR)
    d1, l1_, t2_, t2d_ = (names.symbols[n] for n in ("d1", "l1", "theta2", "theta2_dot"))
    assert meaning(read(r"\frac{d_1}{l_1}", names), names.symbols) == d1 / l1_
    assert meaning(read(r"d_1 \dot\theta_2", names), names.symbols) == d1 * t2d_
    assert meaning(read(r"\frac{d_1\theta_2}{l_1}", names), names.symbols) == d1 * t2_ / l1_
    for text, column in ((r"d_1\theta_2/dt", 13), (r"\frac{d_1\theta_2}{dt}", 20)):  # refused, never a rate
        err = refused(text, names)
        assert (err.message, err.column) == (NOT_A_DIFFERENTIAL, column), text


def test_craigs_centrifugal_and_coriolis_terms_read_in_derivative_notation():
    # Craig (6.60): V1 = -m2 l1 l2 s2 qd2^2 - 2 m2 l1 l2 s2 qd1 qd2
    text = (r"-m_2 l_1 l_2 \left(\frac{d\theta_2}{dt}\right)^2 \sin\theta_2 "
            r"- 2 m_2 l_1 l_2 \sin\theta_2 \frac{d\theta_1}{dt}\frac{d\theta_2}{dt}")
    expected = -m2 * l1 * l2 * sympy.sin(t2) * t2d**2 - 2 * m2 * l1 * l2 * sympy.sin(t2) * t1d * t2d
    assert sympy.expand(meaning(read(text)) - expected) == 0
    spaced = r"m_2 l_1 l_2 \sin\theta_2 \, d\theta_1/dt \, d\theta_1/dt"
    assert meaning(read(spaced)) == m2 * l1 * l2 * sympy.sin(t2) * t1d**2


def test_a_power_of_a_fraction_derivative_is_the_power_of_the_rate():
    assert meaning(read(r"\frac{d\theta_1}{dt}^2")) == t1d**2
    assert meaning(read(r"\left(\frac{d\theta_1}{dt}\right)^2")) == t1d**2


def test_time_derivatives_are_read_entry_by_entry_in_a_matrix():
    rows, texts = read_latex_answer(r"\begin{bmatrix} \frac{d\theta_1}{dt} \\ d\theta_2/dt \end{bmatrix}",
                                    resolver(), set())
    assert [[meaning(f) for f in row] for row in rows] == [[t1d], [t2d]]
    assert texts == [[r"\frac{d\theta_1}{dt}"], [r"d\theta_2/dt"]]


def test_a_time_derivative_follows_the_other_terms_like_any_operand():
    assert meaning(read(r"\frac{d}{dt}\theta_1 + l_1")) == t1d + l1
    assert meaning(read(r"2\frac{d\theta_1}{dt}")) == 2 * t1d
    assert meaning(read(r"d\theta_1/dt\, l_1")) == t1d * l1
    assert meaning(read(r"\frac{d}{dt}\left(\theta_1\right) l_1")) == t1d * l1
    assert meaning(read(r"\frac{d\theta_1}{dt} + \frac{d^2\theta_2}{dt^2}")) == t1d + t2dd


AMBIGUOUS_WITH_D = ("'{shown}' is ambiguous, as this problem has a symbol {d} (a derivative or a product?): write "
                    r"{rate} for the time derivative, or \cdot after d for the product")


@pytest.mark.parametrize("text, rate", [
    (r"\frac{d\theta_1}{dt}", r"\dot\theta_1"), (r"d\theta_1/dt", r"\dot\theta_1"),
    (r"\frac{d}{dt}\theta_1", r"\dot\theta_1"), (r"\frac{d^2\theta_1}{dt^2}", r"\ddot\theta_1"),
    (r"\frac{d}{d t}\theta_1", r"\dot\theta_1"),
])
@pytest.mark.parametrize("letter", ["d", "D"])  # a d is read as a problem's D (a case mistake)
def test_a_time_derivative_is_ambiguous_where_the_problem_has_a_symbol_d(text, rate, letter):
    names = resolver_with(letter)
    err = refused(text, names)
    shown = text.replace("d t", "dt")
    assert (err.message, err.column) == (AMBIGUOUS_WITH_D.format(shown=shown, d=letter, rate=rate), 1)


def test_where_the_problem_has_a_symbol_d_products_with_it_and_dotted_rates_read():
    names = resolver_with("d")
    d, t, th, thd = (names.symbols[n] for n in ("d", "t", "theta1", "theta1_dot"))
    assert meaning(read(r"\frac{d \cdot \theta_1}{d \cdot t}", names), names.symbols) == th / t
    assert meaning(read(r"\frac{d\theta_1}{t}", names), names.symbols) == d * th / t
    assert meaning(read(r"\dot\theta_1", names), names.symbols) == thd


def test_translate_refuses_a_time_derivative_when_told_the_problem_has_d():
    assert translate(r"\frac{d\theta_1}{dt}") == "theta1_dot"
    with pytest.raises(FormulaError):
        translate(r"\frac{d\theta_1}{dt}", letters=frozenset({"d"}))


NOT_EVALUATED = "integrals, sums, limits and derivatives are not evaluated; write the result as an expression"


@pytest.mark.parametrize("text, column, message", [
    (r"\frac{d^2\theta_1}{dt}", 1, (r"the orders of d and dt differ in '\frac{d^2\theta_1}{dt}': write \dot\theta_1 for "
                                   r"the rate or \ddot\theta_1 for the second derivative")),
    (r"d\theta_1/dt^2", 1, (r"the orders of d and dt differ in 'd\theta_1/dt^2': write \dot\theta_1 for the rate or "
                           r"\ddot\theta_1 for the second derivative")),
    (r"\frac{d^3\theta_1}{dt^3}", 1, (r"'\frac{d^3\theta_1}{dt^3}' is a derivative of order 3: only rates (\dot\theta_1) "
                                     r"and accelerations (\ddot\theta_1) are read")),
    (r"\frac{d^2\dot\theta_1}{dt^2}", 1, (r"'\frac{d^2\dot\theta_1}{dt^2}' is a derivative of order 3: only rates "
                                         r"(\dot\theta_1) and accelerations (\ddot\theta_1) are read")),
    (r"\frac{d}{dt}\theta_1 l_1", 22, (r"is \frac{d}{dt} applied to \theta_1 alone, or to the product after it? Write "
                                      r"\dot\theta_1 for the rate of \theta_1 alone; the derivative of a product is not "
                                      "evaluated, write it worked out")),
    (r"\frac{d}{dt}\theta_1\cos\theta_2", 21, (r"is \frac{d}{dt} applied to \theta_1 alone, or to the product after it? "
                                              r"Write \dot\theta_1 for the rate of \theta_1 alone; the derivative of a "
                                              "product is not evaluated, write it worked out")),
    (r"\frac{d}{dt}\theta_1^2", 21, (r"'\frac{d}{dt}\theta_1^...' is ambiguous: write \dot\theta_1^2 for the square of "
                                    "the rate; the derivative of a power is not evaluated, write it worked out")),
    (r"\frac{d}{dt}(m_1\theta_1)", 1, rf"'\frac{{d}}{{dt}}' is a derivative: {NOT_EVALUATED}"),
    (r"\frac{d}{dt}\sin\theta_1", 1, rf"'\frac{{d}}{{dt}}' is a derivative: {NOT_EVALUATED}"),
    (r"\frac{d}{dt}", 13, (r"'\frac{d}{dt}' needs what it differentiates after it, as in \frac{d}{dt}\theta_1 (or write "
                          r"\dot\theta_1)")),
    (r"l_1/d\theta_1/dt", 5, (r"'d\theta_1/dt' after '/' is ambiguous: write \dot\theta_1, or put the derivative in "
                             "parentheses")),
])
def test_a_time_derivative_that_is_not_one_rate_is_refused_with_what_to_write(text, column, message):
    err = refused(text)
    assert (err.message, err.column) == (message, column)


@pytest.mark.parametrize("text, rate, column", [
    (r"\frac{dl_1}{dt}", r"\dot l_1", 1),
    (r"m_2 + \frac{d\theta_3}{dt}", r"\dot\theta_3", 7),
    (r"\frac{d}{dt}(l_2)", r"\dot l_2", 1),
])
def test_the_time_derivative_of_a_symbol_without_a_rate_says_which_rates_there_are(text, rate, column):
    err = refused(text)
    shown = text[column - 1:]
    assert err.message == (f"'{shown}' reads as {rate}, which is not a symbol of this problem (its rates: theta1_dot, "
                           f"theta2_dot): the time derivative of anything else is not evaluated; write the result as "
                           "an expression")
    assert err.column == column


def test_a_time_differential_under_anything_but_one_symbols_differential_is_explained():
    err = refused(r"\frac{m_1 l_1}{dt}")
    assert (err.message, err.column) == (NOT_A_DIFFERENTIAL, 16)  # the d of dt


def test_a_derivative_with_respect_to_anything_but_time_is_still_not_evaluated():
    err = refused(r"\frac{d}{d\theta_1}")
    assert err.message == rf"'\frac{{d}}{{d\theta_1}}' is a derivative: {NOT_EVALUATED}"


# -- plain spaces, which TeX ignores, change none of this ----------------------------------------

def spaced_out(text: str) -> str:
    """The same formula with a space before every backslash and after every command name."""
    return re.sub(r"(\\[A-Za-z]+)", r" \1 ", text)


def outcome(text: str):
    try:
        return "read", meaning(read(text))
    except FormulaError as exc:
        return "refused", exc.message


@pytest.mark.parametrize("text", [
    r"\sin 30^\circ", r"\cos 45^{\circ}", r"\sin^2 30^\circ", r"\sin 30^\circ \cos\theta_1", r"\sin 30^\circ \theta_1",
    r"\sin 2\theta_1^\circ", r"\frac{d\theta_1}{dt}", r"\frac{d^2\theta_2}{dt^2}", r"d\theta_1/dt", r"\frac{d}{dt}\theta_1",
    r"\frac{d}{dt}\theta_1 l_1", r"\sin\theta_2\frac{d\theta_1}{dt}", r"\frac{\mathrm{d}\theta_1}{\mathrm{d}t}",
])
def test_spacing_out_a_degree_or_derivative_answer_keeps_its_reading(text):
    assert outcome(text) == outcome(spaced_out(text))


def test_a_number_of_degrees_after_a_bare_angle_is_quoted_whole_in_the_refusal():
    err = refused(r"\cos\theta_1 30^\circ")
    assert err.message == (r"is the argument of \cos \theta_1 or \theta_1 30^\circ? Write \cos(\theta_1)30^\circ or "
                           r"\cos(\theta_1 30^\circ)")


@pytest.mark.parametrize("text, column, message", [
    (r"d\theta_1", 1, r"'d\theta_1' is a differential, not a rate: write \dot\theta_1 for the rate (or d\theta_1/dt)"),
    (r"m_1 d\theta_1", 5, r"'d\theta_1' is a differential, not a rate: write \dot\theta_1 for the rate (or d\theta_1/dt)"),
    (r"d\dot\theta_1", 1, (r"'d\dot\theta_1' is a differential, not a rate: write \ddot\theta_1 for the acceleration "
                           r"(or d\dot\theta_1/dt)")),
])
def test_a_differential_that_no_dt_divides_is_explained_as_no_rate(text, column, message):
    err = refused(text)
    assert (err.message, err.column) == (message, column)
    rate = re.search(r"write (\S+) for", message).group(1)
    assert meaning(read(rate)) in (t1d, t1dd)


@pytest.mark.parametrize("text", [
    r"\frac{d}{dt}(\theta_1)^2", r"\frac{d}{dt}{\theta_1}^2", r"\frac{d}{dt}\left(\theta_1\right)^2",
    r"d/dt(\theta_1)^2", r"\frac{d^2}{dt^2}(\theta_1)^2", r"\frac{d}{dt}{\dot\theta_1}^2", r"\frac{d}{dt}(\theta_1)^{-1}",
])
def test_a_power_after_a_delimited_operand_of_d_dt_is_ambiguous(text):
    # TeX shows d/dt (theta_1)^2, which is read as the derivative of theta_1^2 (2 theta_1 thetadot_1), not as
    # thetadot_1^2: the same refusal as for the bare d/dt theta_1^2 (braces do not even show)
    assert "is ambiguous: write" in str(refused(text))


@pytest.mark.parametrize("text, power", [
    (r"\frac{d}{dt}(\theta_1)", 1),
    (r"\left(\frac{d\theta_1}{dt}\right)^2", 2),
    (r"\frac{d\theta_1}{dt}^2", 2),
])
def test_the_square_of_a_rate_written_around_the_derivative_is_read(text, power):
    assert meaning(read(text)) == S["theta1_dot"] ** power

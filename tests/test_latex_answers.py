r"""LaTeX answers, read back (issue 12, item 6): cli/robograde/texinput.py.

Every expectation is written by hand: the plain text a LaTeX formula translates to, or
the sympy expression it means. LaTeX goes through a token-level translator into the
whitelist syntax of safeexpr; nothing is run and no LaTeX parser is used.
"""

from __future__ import annotations

import re
from functools import cache

import pytest
import sympy

from conftest import PROBLEMS
from helpers import calls_and_depth, linear_work
from robograde.errors import FormulaError, SubmissionError
from robograde.grade import check_file
from robograde.names import NameResolver
from robograde.parse import Unreadable, parse_submission
from robograde.spec import ProblemSpec
from robograde.texinput import is_latex, read_latex_answer, read_latex_entry, translate
from robograde.yamlio import DateText
from test_safeexpr import REFUSAL_DEPTH, assert_refused_with_bounded_work, refuse

CRAIG = "craig-6.7-planar-rr"


@cache
def problem(problem_id: str) -> ProblemSpec:
    return ProblemSpec.from_file(PROBLEMS / f"{problem_id}.yaml")


@cache
def resolver(problem_id: str = CRAIG) -> NameResolver:
    return NameResolver(problem(problem_id))


def read(text: str, problem_id: str = CRAIG):
    """Read one LaTeX entry against a bundled problem."""
    return read_latex_entry(text, resolver(problem_id), set())


def refused(parse, text: str) -> FormulaError:
    with pytest.raises(FormulaError) as err:
        parse(text)
    return err.value


S = resolver().symbols
m1, m2, l1, l2, g = (S[n] for n in ("m1", "m2", "l1", "l2", "g"))
t1, t2 = S["theta1"], S["theta2"]
t1d, t2d, t2dd = S["theta1_dot"], S["theta2_dot"], S["theta2_ddot"]
cos, sin = sympy.cos, sympy.sin


def meaning(formula) -> sympy.Expr:
    return formula.to_sympy(S)


# -- what LaTeX is translated to (the plain syntax, before names are resolved) -----------------

TRANSLATIONS = [
    (r"\cos\theta_1", "cos(theta1)"),
    (r"\cos(\theta_1+\theta_2)", "cos(theta1 + theta2)"),
    (r"\cos{\theta_1}", "cos(theta1)"),
    (r"\cos\left(\theta_1\right)", "cos(theta1)"),
    (r"c_{12}", "c12"),
    (r"s_2", "s2"),
    (r"\sin^2\theta_2", "sin(theta2)^2"),
    (r"\sin^{2}{\left(\theta_{2} \right)}", "sin((theta2))^2"),  # sympy.latex's way
    (r"\cos^2(\theta_1)", "cos(theta1)^2"),
    (r"\dot{\theta}_1", "theta1_dot"),
    (r"\dot\theta_1", "theta1_dot"),
    (r"\dot{\theta_1}", "theta1_dot"),
    (r"\ddot\theta_2", "theta2_ddot"),
    (r"\dot{\dot\theta_2}", "theta2_ddot"),
    (r"\dot{\dot{\theta}}_2", "theta2_ddot"),
    (r"\dot\theta_1^2", "theta1_dot^2"),
    (r"\dot d_1", "d1_dot"),
    (r"\frac{1}{2}", "((1)/(2))"),
    (r"\tfrac{1}{2} m_1 l_1^2", "((1)/(2)) m1 l1^2"),
    (r"\dfrac{m_1}{m_2}", "((m1)/(m2))"),
    (r"\sqrt{x}", "sqrt(x)"),
    (r"\sqrt[3]{x}", "(x)^(1/3)"),
    (r"\left( a + b \right) c", "(a + b) c"),
    (r"\left[ a + b \right] c", "(a + b) c"),
    (r"\left\{ a + b \right\} c", "(a + b) c"),
    (r"\Big( a \Big)", "(a)"),
    (r"a \cdot b", "a*b"),
    (r"a \times b", "a*b"),
    (r"a \div b", "a/b"),
    (r"a\,b\;c\!d\quad e\qquad f~g\ h", "a b c d e f g h"),
    (r"{m_1} l_1", "(m1) l1"),
    (r"{\dot\theta_1}^2", "(theta1_dot)^2"),
    (r"l_1^{2}", "l1^(2)"),
    (r"x^{-1}", "x^(-1)"),
    (r"2 m_2 l_1", "2 m2 l1"),
    (r"2(l_1+l_2)", "2 (l1 + l2)"),
    (r"m_2(l_1 + l_2)", "m2 (l1 + l2)"),
    (r"m_2l_1", "m2 l1"),
    (r"m_2", "m2"),
    (r"l_{1}", "l1"),
    (r"I_{zz2}", "Izz2"),
    (r"I_{zz,2}", "Izz2"),
    (r"I_{zz_2}", "Izz2"),
    (r"I_{\mathrm{zz}2}", "Izz2"),
    (r"\theta \alpha \omega \tau", "theta alpha omega tau"),
    (r"\pi", "pi"),
    (r"\varphi_1 + \ell_2", "phi1 + l2"),
    (r"g", "g"),
    (r"30^\circ", "30deg"),
    (r"\sin(30^{\circ})", "sin(30deg)"),
    (r"\ln l_1 + \exp(x)", "log(l1) + exp(x)"),
    (r"\arctan\theta", "atan(theta)"),
    (r"\operatorname{atan2}(y, x)", "atan2(y, x)"),
    (r"\mathrm{sgn}(x)", "sign(x)"),
    (r"\cos\theta_1\cos\theta_2", "cos(theta1) cos(theta2)"),
    (r"\sin\theta_2\,\dot\theta_1^2", "sin(theta2) theta1_dot^2"),
    (r"\sin\theta_2 (\dot\theta_2)^2", "sin(theta2) (theta2_dot)^2"),  # a bracketed rate is no part of an angle
    (r"\sin\theta_2(\ddot{\theta}_1)", "sin(theta2) (theta1_ddot)"),
    (r"\sin\theta_1\,\theta_2", "sin(theta1) theta2"),
    (r"-{l_1}", "-(l1)"),
    (r"{m_1 + m_2}", "(m1 + m2)"),
    (r"a + {b + c} + d", "a + (b + c) + d"),
    (r"\displaystyle \frac{a}{b}", "((a)/(b))"),
    (r"$m_1 + m_2$", "m1 + m2"),
    (r"$$m_1$$", "m1"),
    (r"\(m_1\)", "m1"),
    (r"\[m_1\]", "m1"),
    (r"x{}", "x"),
    ("\u03b8_1 + \u03b8\u2082", "\u03b81 + \u03b8\u2082"),  # Unicode letters are left to the resolver
]


@pytest.mark.parametrize("latex, plain", TRANSLATIONS, ids=[t for t, _ in TRANSLATIONS])
def test_latex_is_translated_to_the_plain_syntax(latex, plain):
    assert translate(latex) == plain


# -- what it means, against the Craig 6.7 problem's names ----------------------------------------

MEANINGS = [
    (r"\cos\theta_1", cos(t1)),
    (r"\cos(\theta_1+\theta_2)", cos(t1 + t2)),
    (r"\cos{\theta_1}", cos(t1)),
    (r"c_{12}", cos(t1 + t2)),
    (r"c_1", cos(t1)),
    (r"s_2", sin(t2)),
    (r"s_{12}", sin(t1 + t2)),
    (r"\sin^2\theta_2", sin(t2) ** 2),
    (r"\dot{\theta}_1", t1d),
    (r"\dot\theta_1", t1d),
    (r"\dot{\theta_1}", t1d),
    (r"\ddot\theta_2", t2dd),
    (r"\dot\theta_1^2", t1d**2),
    (r"\dot{q}_1 + \ddot q_2", t1d + t2dd),
    (r"\frac{1}{2}", sympy.Rational(1, 2)),
    (r"\tfrac{1}{2} m_1 l_1^2", m1 * l1**2 / 2),
    (r"\dfrac{m_1 l_1}{m_2}", m1 * l1 / m2),
    (r"\frac{\pi}{2}", sympy.pi / 2),
    (r"\sqrt{l_1}", sympy.sqrt(l1)),
    (r"\sqrt[3]{l_1}", l1 ** sympy.Rational(1, 3)),
    (r"\left( l_1 + l_2 \right)^2", (l1 + l2) ** 2),
    (r"\left[ l_1 + l_2 \right] m_1", (l1 + l2) * m1),
    (r"m_1 \cdot g", m1 * g),
    (r"m_1 \times g", m1 * g),
    (r"m_1\, l_1\; g", m1 * l1 * g),
    (r"2 m_2 l_1", 2 * m2 * l1),
    (r"2(l_1+l_2)", 2 * (l1 + l2)),
    (r"m_2 l_2^2", m2 * l2**2),
    (r"l_{1}^{2}", l1**2),
    (r"\theta_1 + \theta_{2}", t1 + t2),
    (r"2\pi", 2 * sympy.pi),
    (r"g", g),
    (r"\sin(90^\circ) l_1", l1),
    (r"-\frac{1}{2} m_2 l_2 \sin\theta_2\,\dot\theta_2^2", -m2 * l2 * sin(t2) * t2d**2 / 2),
    (r"$m_1 + m_2$", m1 + m2),
]


@pytest.mark.parametrize("latex, expected", MEANINGS, ids=[t for t, _ in MEANINGS])
def test_latex_entry_means_the_hand_written_expression(latex, expected):
    assert sympy.simplify(meaning(read(latex)) - expected) == 0


@pytest.mark.parametrize("latex", [r"I_{zz2}", r"I_{zz,2}", r"I_{zz_2}", r"I_{zz, 2}", r"I_{zz2} + 0"])
def test_inertia_subscripts_are_joined_to_the_problems_name(latex):
    formula = read(latex, "seed-q2-pr")
    assert formula.names == frozenset({"Izz2"})


def test_plain_izz_underscore_stays_unreadable_while_its_latex_reading_is_izz2():
    sub = parse_submission({"answers": {"M": [["m1 + m2", 0], [0, "Izz_2"]]}}, problem("seed-q2-pr"))
    assert isinstance(sub.answer("M").rows[1][1], Unreadable)  # plain text: the corpus file stays invalid
    sub = parse_submission({"format": "latex", "answers": {"M": [["m_1 + m_2", 0], [0, "I_{zz_2}"]]}},
                           problem("seed-q2-pr"))
    assert str(sub.answer("M").rows[1][1]) == "Izz2"


def test_greek_letters_are_spelled_out_and_pi_is_the_constant():
    assert translate(r"\alpha + \omega_1 \tau") == "alpha + omega1 tau"
    assert meaning(read(r"\pi")) == sympy.pi
    assert "'omega1' is not a symbol of this problem; if you mean the rate of theta1, write theta1_dot" \
        in refused(read, r"\omega_1").message


def test_sympys_own_latex_of_the_reference_reads_back():
    M = sympy.Matrix([[m2 * l2**2 + 2 * m2 * l1 * l2 * cos(t2) + (m1 + m2) * l1**2, m2 * l2**2 + m2 * l1 * l2 * cos(t2)],
                      [m2 * l2**2 + m2 * l1 * l2 * cos(t2), m2 * l2**2]])
    rows, texts = read_latex_answer(sympy.latex(M), resolver(), set())  # \left[\begin{matrix} ... \right]
    assert sympy.Matrix([[meaning(f) for f in row] for row in rows]) == M
    assert texts[1][1] == "l_{2}^{2} m_{2}"
    V1 = -m2 * l1 * l2 * sin(t2) * t2d**2 - 2 * m2 * l1 * l2 * sin(t2) * t1d * t2d
    (only,), _ = read_latex_answer(sympy.latex(V1), resolver(), set())  # theta_{1 dot}: a rate spelling
    assert sympy.expand(meaning(only[0]) - V1) == 0


def test_a_latex_entry_reports_implicit_so_that_its_reading_is_echoed():
    assert read(r"\cos\theta_1").implicit is True
    assert str(read(r"\cos\theta_1")) == "cos(theta1)"
    assert read("g").implicit is False  # read as written: nothing to echo
    assert read("0").implicit is False


def test_errors_give_the_column_as_written():
    err = refused(read, r"m_1 + \theta_3")
    assert err.column == 7
    assert err.message.startswith("'theta3' is not a symbol of this problem")
    err = refused(read, r"\frac{m_1}{l_1} + 2 \dot x_1")
    assert err.column == 21 and err.message.startswith("'x1_dot' is not a symbol of this problem")
    err = refused(read, r"\theta_1 2")
    assert err.column == 10 and "missing operator between 'theta1' and '2'" in err.message


# -- what is refused, and why ---------------------------------------------------------------------

REFUSALS = [
    (r"\sin\theta_1\theta_2", 13,
     r"is the argument of \sin \theta_1 or \theta_1\theta_2? Write \sin(\theta_1)\theta_2 or "
     r"\sin(\theta_1\theta_2)"),
    (r"\sin 2\theta", 7, r"is the argument of \sin 2 or 2\theta? Write \sin(2)\theta or \sin(2\theta)"),
    (r"\sin 2 \theta", 8, r"is the argument of \sin 2 or 2\theta? Write \sin(2)\theta or \sin(2\theta)"),
    (r"\sin\theta_2^2", 13,
     r"'\sin\theta_2^...' is ambiguous: write \sin^2\theta_2 for (\sin\theta_2)^2, or \sin(\theta_2^2)"),
    (r"\sin^{-1} x", 6,
     r"\sin^{-1} is ambiguous: write \arcsin for the inverse function, or 1/\sin(x) for the reciprocal"),
    (r"\sin + x", 6, r"the argument of \sin needs parentheses here: write \sin(...)"),
    (r"\sin", 5, r"\sin needs an argument"),
    (r"\log x", 1, r"\log is not read: it is ambiguous (base 10 or e); write \ln for the natural logarithm"),
    (r"\int x", 1, r"\int is not read: integrals, sums, limits and derivatives are not evaluated; write the "
                   "result as an expression"),
    (r"\sum_i x_i", 1, r"\sum is not read: integrals, sums, limits and derivatives are not evaluated; write "
                       "the result as an expression"),
    (r"\input{/etc/passwd}", 1, r"\input is not read: commands that define macros or read or write files are "
                                "never run; an answer is a formula"),
    (r"\def\x{1}", 1, r"\def is not read: commands that define macros or read or write files are never run; "
                      "an answer is a formula"),
    (r"\foo x", 1, r"unknown LaTeX command \foo: only arithmetic, \frac, \sqrt, \dot, \ddot, functions (\sin, "
                   r"\cos, ...) and Greek letters are read"),
    (r"\frac12", 1, r"\frac needs its numerator and denominator in braces, as in \frac{a}{b}"),
    (r"\frac{1}2", 9, r"\frac needs a denominator in braces after the numerator, as in \frac{a}{b}; found '2'"),
    (r"\frac{}{2}", 7, "the numerator opened at column 1 is empty"),
    (r"\frac{1}{2", 11, "the denominator opened at column 9 is never closed"),
    (r"\sqrt x", 7, r"\sqrt needs braces, as in \sqrt{x}"),
    (r"\sqrt[n]{x}", 7, r"the index of \sqrt[n]{...} must be a whole number from 2 to 999, as in \sqrt[3]{x}"),
    (r"c_12", 3, "TeX subscripts only the first character after '_' (x_12 prints as x_1 followed by 2): "
                 "write x_{12}"),
    (r"x^23", 3, "TeX raises only the first character after '^' (x^23 prints as x^2 followed by 3): "
                 "write x^{23}"),
    (r"x^-1", 3, "TeX puts only the '-' in the exponent: write x^{-1}"),
    (r"x^2^3", 4, "two exponents in a row: write (x^a)^b or x^{a b}"),
    (r"x^2_1", 4, "write the subscript before the exponent, as in x_1^2"),
    (r"x_1_2", 4, "a symbol has one subscript: write all of it in braces, as in I_{zz2}"),
    (r"x_{i+1}", 5, "a subscript holds only letters, digits and commas, as in I_{zz,2}; found '+'"),
    (r"x_{}", 3, "the subscript is empty"),
    (r"\dot{(a+b)}", 6, r"\dot and \ddot apply to one symbol, as in \dot\theta_1; found '('"),
    (r"\dot\dot\dot x", 1, r"at most two dots (\ddot) are read: a rate or an acceleration"),
    (r"\theta_1'", 9, r"primes are not read in LaTeX answers: write a rate as \dot{\theta_1}"),
    (r"{m_1 + m_2} l_1", 1, "braces do not print, so this {...} would group terms the typeset formula shows "
                            "ungrouped: write ( ) to group them"),
    (r"a - {b + c}", 5, "braces do not print, so this {...} would group terms the typeset formula shows "
                        "ungrouped: write ( ) to group them"),
    (r"(a + b", 7, "parentheses opened at column 1 are never closed"),
    (r"a + b)", 6, "unexpected ')': it closes nothing"),
    (r"\left( a \right]", 10, "unexpected ']': parentheses opened at column 1 are closed by ')'"),
    (r"\left| x \right|", 6, r"absolute values |x| are not read: write \operatorname{Abs}(x)"),
    (r"a = b", 3, "write only the expression, without '=' or a comparison"),
    (r"a \pm b", 3, r"\pm is not read: ± stands for two answers; write + or -"),
    (r"a & b", 3, r"'&' separates the entries of a matrix: write the matrix as the whole answer, one string: "
                  r"\begin{bmatrix} a & b \\ c & d \end{bmatrix}"),
    (r"a \\ b", 3, r"'\\' ends a row of a matrix: write the matrix as the whole answer, one string: "
                   r"\begin{bmatrix} a & b \\ c & d \end{bmatrix}"),
    (r"$a", 3, "'$' at column 1 is never closed"),
    (r"a $ b", 3, "unexpected '$': a LaTeX entry may be wrapped in $...$ as a whole, with no other '$'"),
    (r"a**2", 3, "unexpected '*' after '*'; write powers with ^ in LaTeX"),
    (r"\operatorname{atan2} x", 22, r"\operatorname{atan2} takes two arguments: write \operatorname{atan2}(y, x)"),
    (r"\circ", 1, r"\circ is not read: degrees follow a number, as in 30^\circ"),
    (r"x^\circ", 3, r"degrees follow a number, as in 30^\circ"),
    ("", 1, "this entry is empty; every entry needs a value (0 where it is zero)"),
    ("$$", 2, "this entry is empty; every entry needs a value (0 where it is zero)"),
    ("a \u2212 b", 3, "unexpected '\u2212' (U+2212): this character is not read in a LaTeX formula"),
]


@pytest.mark.parametrize("latex, column, message", REFUSALS, ids=[t or "empty" for t, _, _ in REFUSALS])
def test_ambiguous_or_unknown_latex_is_refused_with_the_reason_and_column(latex, column, message):
    err = refused(translate, latex)
    assert (err.message, err.column) == (message, column)


def test_a_printed_gap_after_a_bare_argument_ends_it():
    assert meaning(read(r"\sin\theta_1\,\theta_2")) == sin(t1) * t2
    assert meaning(read(r"\sin\theta_1\;\dot\theta_2")) == sin(t1) * t2d
    assert meaning(read(r"\sin\theta_1~\theta_2")) == sin(t1) * t2
    assert meaning(read(r"\sin\theta_1 \quad \theta_2")) == sin(t1) * t2


def test_latex_in_a_double_quoted_yaml_string_is_explained():
    err = refused(translate, "m_1 \theta_1")  # YAML "m_1 \theta_1": \t is a TAB
    assert err.column == 5
    assert err.message == (r"this looks like \theta in a double-quoted YAML string, where \t is an escape (it became "
                           r"'\t'): write LaTeX in single quotes, like '\theta'")
    assert "\\frac" in refused(translate, "\x0crac{1}{2}").message  # \f is a form feed
    assert is_latex("\x0crac{1}{2}") and is_latex("m_1 \theta_1")


# -- detection and format: -------------------------------------------------------------------------

@pytest.mark.parametrize("text, fmt, latex", [
    (r"\cos\theta_1", None, True),
    ("$m_1$", None, True),
    ("c_{12}", None, True),  # braces: the plain syntax refuses them anyway
    ("m_2 l_2^2", None, False),
    ("m2*l2^2", None, False),
    ("m_2 l_2^2", "latex", True),
    (r"\cos\theta_1", "plain", False),
    ("m2*l1\x1b[31m", None, False),  # a control character that is no mangled command stays plain
])
def test_which_entries_are_read_as_latex(text, fmt, latex):
    assert is_latex(text, fmt) is latex


def test_format_latex_and_plain_in_a_submission():
    p = problem(CRAIG)
    sub = parse_submission({"format": "latex", "answers": {"G": ["m_2 l_2 g c_{12} + (m_1 + m_2) l_1 g c_1",
                                                                 "m_2 l_2 g c_{12}"]}}, p)
    assert [str(r[0]) for r in sub.answer("G").rows] == [
        "m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)", "m2*l2*g*cos(theta1 + theta2)"]
    sub = parse_submission({"answers": {"G": ["m_2 l_2 g c_{12}", "m_2 l_2 g"]}}, p)  # no format: detected
    assert str(sub.answer("G").rows[0][0]) == "m2*l2*g*cos(theta1 + theta2)"
    assert isinstance(sub.answer("G").rows[1][0], Unreadable)  # plain 'm_2' is no name of the problem
    sub = parse_submission({"format": "plain", "answers": {"G": [r"\cos\theta_1", "0"]}}, p)
    assert "unexpected '\\\\'" in sub.answer("G").rows[0][0].message
    sub = parse_submission({"format": "latex", "answers": {"tau": DateText("2024-01-01")}}, p)
    assert "is a date or a time to YAML, not a formula" in sub.answer("tau").error
    with pytest.raises(SubmissionError, match=r"format: expected plain or latex, got 'tex'"):
        parse_submission({"format": "tex", "answers": {"G": [0, 0]}}, p)


# -- matrices ----------------------------------------------------------------------------------

def matrix(text: str):
    rows, texts = read_latex_answer(text, resolver(), set())
    return sympy.Matrix([[meaning(f) for f in row] for row in rows]), texts


@pytest.mark.parametrize("text", [
    r"\begin{bmatrix} m_1 & l_1 \\ c_2 & \dot\theta_1 \end{bmatrix}",
    r"\begin{pmatrix} m_1 & l_1 \\ c_2 & \dot\theta_1 \\ \end{pmatrix}",
    r"$\begin{bmatrix} m_1 & l_1 \\ c_2 & \dot\theta_1 \end{bmatrix}$",
    r"\left[\begin{matrix} m_1 & l_1 \\ c_2 & \dot\theta_1 \end{matrix}\right]",
    r"\left[\begin{array}{cc} m_1 & l_1 \\ c_2 & \dot\theta_1 \end{array}\right]",
])
def test_a_latex_matrix_is_read_entry_by_entry(text):
    M, texts = matrix(text)
    assert M == sympy.Matrix([[m1, l1], [cos(t2), t1d]])
    assert texts == [["m_1", "l_1"], ["c_2", r"\dot\theta_1"]]


def test_a_latex_column():
    M, texts = matrix(r"\begin{bmatrix} m_2 l_2 g c_{12} \\ 0 \end{bmatrix}")
    assert M == sympy.Matrix([m2 * l2 * g * cos(t1 + t2), 0])
    assert texts == [["m_2 l_2 g c_{12}"], ["0"]]


@pytest.mark.parametrize("text, column, message", [
    (r"\begin{bmatrix} a & b \\ c \end{bmatrix}", 26, "row 2 has 1 entries but row 1 has 2; all rows must be equally long"),
    (r"\begin{bmatrix} m_1 & \\ 0 & 0 \end{bmatrix}", 23, "row 1, entry 2 of the matrix is empty; write 0 where it is zero"),
    (r"\begin{bmatrix} m_1 & \sin\theta_1\theta_2 \end{bmatrix}", 35,
     r"row 1, entry 2: is the argument of \sin \theta_1 or \theta_1\theta_2? Write \sin(\theta_1)\theta_2 or "
     r"\sin(\theta_1\theta_2)"),
    (r"\begin{bmatrix} m_1 \\ x \end{bmatrix}", 24, "row 2: 'x' is not a symbol of this problem"),
    (r"\begin{vmatrix} a \end{vmatrix}", 1, "{vmatrix} is a determinant, not a matrix: use bmatrix or pmatrix"),
    (r"\begin{tabular} a \end{tabular}", 1,
     r"unknown environment {tabular}: a matrix is written as \begin{bmatrix} ... \end{bmatrix} (or pmatrix, matrix)"),
    (r"\begin{bmatrix} a \\ b", 23, r"\begin{bmatrix} at column 1 is never closed by \end{bmatrix}"),
    (r"\begin{bmatrix} a \end{pmatrix}", 19, r"\begin{bmatrix} at column 1 is closed by \end{pmatrix}"),
    (r"\begin{bmatrix} a \end{bmatrix} + 1", 33, r"unexpected '+' after \end{bmatrix}: a matrix is the whole answer"),
    (r"\begin{bmatrix} \begin{bmatrix} a \end{bmatrix} \end{bmatrix}", 17, "a matrix inside a matrix is not read"),
])
def test_latex_matrix_errors(text, column, message):
    err = refused(lambda t: read_latex_answer(t, resolver(), set()), text)
    assert err.column == column
    assert err.message.startswith(message)


def test_a_matrix_inside_an_entry_is_refused():
    err = refused(read, r"2 \begin{bmatrix} a \end{bmatrix}")
    assert err.column == 3 and "a matrix must be the whole answer, one string" in err.message


# -- end to end: Craig Example 6.7 in LaTeX, graded ---------------------------------------------------

M11 = r"m_2 l_2^2 + 2 m_2 l_1 l_2 c_2 + (m_1 + m_2) l_1^2"
M12 = r"m_2 l_2^2 + m_2 l_1 l_2 \cos\theta_2"
M22 = r"m_2 l_2^2"
V1 = r"-m_2 l_1 l_2 \sin\theta_2\,\dot\theta_2^2 - 2 m_2 l_1 l_2 \sin(\theta_2) \dot\theta_1 \dot\theta_2"
V2 = r"m_2 l_1 l_2 \dot\theta_1^2 \sin\theta_2"
G1 = r"m_2 l_2 g \cos(\theta_1+\theta_2) + (m_1+m_2) l_1 g \cos\theta_1"
G2 = r"m_2 l_2 g c_{12}"

READ_AS = {
    "M": [f"M[1,1]: read '{M11}' as 'm2*l2**2 + 2*m2*l1*l2*cos(theta2) + (m1 + m2)*l1**2'.",
          f"M[1,2]: read '{M12}' as 'm2*l2**2 + m2*l1*l2*cos(theta2)'.",
          f"M[2,1]: read '{M12}' as 'm2*l2**2 + m2*l1*l2*cos(theta2)'.",
          f"M[2,2]: read '{M22}' as 'm2*l2**2'."],
    "V": [f"V[1]: read '{V1}' as '-m2*l1*l2*sin(theta2)*theta2_dot**2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot'.",
          f"V[2]: read '{V2}' as 'm2*l1*l2*theta1_dot**2*sin(theta2)'."],
    "G": [f"G[1]: read '{G1}' as 'm2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)'.",
          f"G[2]: read '{G2}' as 'm2*l2*g*cos(theta1 + theta2)'."],
}


def quoted(text: str) -> str:
    return "'" + text.replace("'", "''") + "'"  # a YAML single-quoted string: backslashes as written


def grade(tmp_path, body: str):
    path = tmp_path / "latex.yaml"
    path.write_text(f"problem: {CRAIG}\nstudent: latex\n{body}", encoding="utf-8")
    return {r.question.id: r.verdict for r in check_file(problem(CRAIG), path).results}


def test_craig_6_7_written_in_latex_lists_is_graded_correct_and_echoed(tmp_path):
    verdicts = grade(tmp_path, f"""format: latex
answers:
  M: [[{quoted(M11)}, {quoted(M12)}], [{quoted(M12)}, {quoted(M22)}]]
  V: [{quoted(V1)}, {quoted(V2)}]
  G: [{quoted(G1)}, {quoted(G2)}]
""")
    for qid in "MVG":
        assert verdicts[qid].status == "correct", verdicts[qid].feedback
        assert list(verdicts[qid].feedback) == ["Correct.", *READ_AS[qid]]


def test_craig_6_7_as_latex_matrices_without_a_format_key(tmp_path):
    def bmatrix(rows, env="bmatrix"):
        return quoted(rf"\begin{{{env}}} " + r" \\ ".join(" & ".join(r) for r in rows) + rf" \end{{{env}}}")

    verdicts = grade(tmp_path, f"""answers:
  M: {bmatrix([[M11, M12], [M12, M22]])}
  V: {bmatrix([[V1], [V2]], "pmatrix")}
  G: {quoted("$" + bmatrix([[G1], [G2]])[1:-1] + "$")}
""")
    for qid in "MVG":
        assert verdicts[qid].status == "correct", verdicts[qid].feedback
        assert list(verdicts[qid].feedback) == ["Correct.", *READ_AS[qid]]


def test_craig_6_7_entries_wrapped_in_dollars_are_detected(tmp_path):
    verdicts = grade(tmp_path, f"""answers:
  M: [['${M11}$', '${M12}$'], ['${M12}$', '${M22}$']]
""")
    assert verdicts["M"].status == "correct"
    assert verdicts["M"].feedback[-1] == f"M[2,2]: read '${M22}$' as 'm2*l2**2'."


def test_a_wrong_latex_answer_is_graded_wrong_and_an_unreadable_one_invalid(tmp_path):
    wrong_sign, ambiguous = quoted(V1.replace("- 2", "+ 2")), quoted(r"m_2 l_2 g \cos\theta_1\theta_2")
    bad_matrix = quoted(rf"\begin{{bmatrix}} {M11} & \frac{{1}}2 \\ 0 & 0 \end{{bmatrix}}")
    verdicts = grade(tmp_path, f"""format: latex
answers:
  V: [{wrong_sign}, {quoted(V2)}]
  G: [{ambiguous}, {quoted(G2)}]
  M: {bad_matrix}
""")
    assert verdicts["V"].status == "partial"
    assert verdicts["V"].entries[0].verdict == "incorrect"
    assert verdicts["G"].entries[0].verdict == "invalid"
    assert verdicts["G"].feedback[0] == (r"G[1]: could not be read: is the argument of \cos \theta_1 or "
                                         r"\theta_1\theta_2? Write \cos(\theta_1)\theta_2 or \cos(\theta_1\theta_2) "
                                         "(column 23)")
    assert verdicts["M"].status == "invalid"
    assert verdicts["M"].feedback[0].startswith(r"Could not read the answer: answers.M: row 1, entry 2: \frac needs a "
                                                r"denominator in braces")


def test_case_corrections_still_apply_to_latex_names(tmp_path):
    verdicts = grade(tmp_path, "answers:\n  G: ['$M_2 l_2 g c_{12} + (m_1 + m_2) l_1 g c_1$', '$m_2 l_2 g c_{12}$']\n")
    assert verdicts["G"].status == "correct"
    assert [(m.code, m.message) for m in verdicts["G"].mistakes] == [
        ("symbol_case", "Symbols are case-sensitive: read 'M2' as 'm2'.")]


# -- safety: nothing is run, nothing recurses, everything is bounded -------------------------------

LATEX_INJECTIONS = [
    r"\input{/etc/passwd}", r"\include{x}", r"\def\x{\x}\x", r"\let\a=\b", r"\csname x\endcsname",
    r"\catcode`\^=11", r"\immediate\write18{rm -rf /}", r"\write18{echo hi}", r"\newcommand{\x}{1}",
    r"\usepackage{shellesc}", r"\directlua{os.execute('echo hi')}", r"\openin1=/etc/passwd",
    r"\expandafter\x", r"\makeatletter", r"\special{ps: x}", r"$\input{x}$",
    r"\begin{bmatrix} \input{x} \end{bmatrix}", r"\mathrm{__import__}", r"__import__",
    r"\operatorname{eval}(x)", r"\text{os.system}", r"\sin(\mathrm{exec})", r"\frac{\input x}{2}",
    "{" * 150, "\\left(" * 150, "\\frac{" * 150, "x_{" + "{" * 150, "\\sqrt{" * 150, "x" + "^{x" * 150,
    "\\dot" * 5000 + "x", "{" * 150_000, "(" * 100_000, "x_{" + "{" * 60_000, "\\frac{" * 30_000,
    "m_1 " * 60_000, " + ".join(["l_1"] * 40_000), "\\" + "a" * 199_000, "$" * 100_000,
    r"\begin{bmatrix}" + r"\\" * 60_000 + r"\end{bmatrix}",
]


@pytest.mark.parametrize("text", LATEX_INJECTIONS, ids=lambda s: s[:40])
def test_latex_injections_are_refused_with_linear_work_and_without_recursion(text, capfd):
    for parse in (read, lambda t: read_latex_answer(t, resolver(), set())):
        err, work = refuse(parse, text)  # eval, exec, compile, __import__, os.system booby-trapped
        # at most 50 calls a character (plus 5,000) and 50 frames deep: see test_safeexpr.REFUSAL_CALLS_PER_CHAR
        assert_refused_with_bounded_work(work, text)
        assert isinstance(err, FormulaError), f"accepted {text[:40]!r}"
    assert "hi" not in capfd.readouterr().out


def _kinetic_sum(terms: int) -> str:
    """terms times one half m_1 theta_1-dot squared, in LaTeX."""
    return " + ".join(r"\frac{1}{2} m_1 \dot\theta_1^2" for _ in range(terms))


def test_long_latex_within_the_limits_is_read_in_linear_work_without_recursion():
    # work counted in calls at 300 and at 1200 terms (1200 is 39,600 characters): linear work makes
    # about 4 times as many calls at 4 times the size (measured: 4.0), a quadratic step 16 times as many
    # (the smaller run is stopped past 100 calls a character, 3 times what it makes, so a quadratic step fails fast)
    large = linear_work(read, _kinetic_sum(300), _kinetic_sum(1200))
    assert large.depth <= REFUSAL_DEPTH, large.depth  # a flat sum: no frame per term
    assert sympy.expand(meaning(large.outcome) - 600 * m1 * t1d**2) == 0
    nested = calls_and_depth(read, "{" * 99 + "m_1" + "}" * 99)  # 99 deep: within the limit of 100
    assert nested.depth <= REFUSAL_DEPTH, nested.depth  # a recursive reader would be 99 frames deep or more
    assert meaning(nested.outcome) == m1


# -- the tables of docs/submission-format.md are real output ------------------------------------------

DOCS = PROBLEMS.parent / "docs" / "submission-format.md"
_ROW = re.compile(r"^\| `(?P<written>(?:[^`]|``)+)`(?: \((?P<problem>[\w.-]+)\))? \| `(?P<shown>.+)` \|$")


def _latex_section_tables() -> list[list[re.Match]]:
    """The rows of each table of the "LaTeX answers" section, table by table."""
    text = DOCS.read_text(encoding="utf-8")
    section = text[text.index("## LaTeX answers"):]
    section = section[:section.index("\n## ", 1)]
    tables: list[list[re.Match]] = []
    inside = False
    for line in section.splitlines():
        if line.startswith("| written |"):
            tables.append([])
            inside = True
        elif inside and (m := _ROW.match(line)):
            tables[-1].append(m)
        elif not line.startswith("|"):
            inside = False
    return tables


def _shortened(message: str) -> str:
    if "(symbols: " in message:
        i = message.index("(symbols: ")
        message = message[:i] + "(symbols: ...)" + message[message.index(")", i) + 1:]
    return message


def test_the_latex_tables_of_the_docs_are_real_output():
    accepted, refused_, matrices = _latex_section_tables()
    assert len(accepted) > 40 and len(refused_) > 30 and len(matrices) >= 5
    for m in accepted:
        written = m["written"].replace("\\|", "|")
        assert str(read(written, m["problem"] or CRAIG)) == m["shown"].replace("\\|", "|"), written
    for m in refused_:
        written = m["written"].replace("\\|", "|").replace("<TAB>", "\t")
        err = refused(read, written)
        assert _shortened(str(err)) == m["shown"].replace("\\|", "|"), written
    for m in matrices:
        err = refused(lambda t: read_latex_answer(t, resolver(), set()), m["written"])
        assert str(err) == m["shown"], m["written"]

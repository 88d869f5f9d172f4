"""Reading answers as students write them (issue 7): products without '*', q-notation,
MATLAB habits and degrees, with the messages that explain what cannot be read.

Answers are read with ``implicit=True`` and ``degrees=True`` (:meth:`NameResolver.parse`
and the matrix strings of :mod:`robograde.parse`); problem files and every other caller
keep the strict grammar, which tests/test_safeexpr.py covers.
"""

from __future__ import annotations

import pickle
from functools import lru_cache

import pytest
import sympy

from conftest import PROBLEMS
from helpers import calls_and_depth, linear_work
from robograde.errors import FormulaError, RobogradeError
from robograde.names import ENTRY_LIMITS, NameResolver
from robograde.parse import parse_submission
from robograde.safeexpr import Formula, Limits, parse_formula, parse_matrix
from robograde.spec import ProblemSpec
from test_safeexpr import INJECTIONS, assert_refused_with_bounded_work, refuse

a, b, c, d, x, y, z = sympy.symbols("a b c d x y z")
BIG = Limits(max_chars=2_000_000, max_tokens=1_000_000)


def read(text: str, **options) -> Formula:
    """Parse as answers are parsed, without a problem's names."""
    return parse_formula(text, implicit=True, degrees=True, **options)


def refused(parse, text: str) -> FormulaError:
    with pytest.raises(FormulaError) as err:
        parse(text)
    return err.value


@lru_cache(maxsize=None)
def resolver(problem_id: str) -> NameResolver:
    return NameResolver(ProblemSpec.from_file(PROBLEMS / f"{problem_id}.yaml"))


def entry(problem_id: str, text: str) -> Formula:
    """Read one answer entry against a bundled problem."""
    return resolver(problem_id).parse(text, set())


def craig(text: str) -> Formula:
    return entry("craig-6.7-planar-rr", text)


def craig_symbols() -> dict[str, sympy.Symbol]:
    return resolver("craig-6.7-planar-rr").symbols


def craig_error(text: str) -> FormulaError:
    return refused(craig, text)


def problem_from_text(tmp_path, text: str) -> ProblemSpec:
    path = tmp_path / "problem.yaml"
    path.write_text(text, encoding="utf-8")
    return ProblemSpec.from_file(path)


def craig_with(tmp_path, old: str, new: str) -> NameResolver:
    """The Craig 6.7 problem with one piece of its text replaced."""
    text = (PROBLEMS / "craig-6.7-planar-rr.yaml").read_text(encoding="utf-8")
    assert old in text
    return NameResolver(problem_from_text(tmp_path, text.replace(old, new, 1)))


# -- products written without '*' ---------------------------------------------


def test_space_separated_product_is_read_as_multiplication():
    formula = read("2 m2 l1")
    assert str(formula) == "2*m2*l1"
    assert formula.implicit is True
    assert formula.to_sympy() == 2 * sympy.Symbol("m2") * sympy.Symbol("l1")


@pytest.mark.parametrize("text, shown", [
    ("l1^2 (m1 + m2)", "l1**2*(m1 + m2)"),
    ("m2 l2 g c12", "m2*l2*g*c12"),
    ("s2 theta2_dot^2", "s2*theta2_dot**2"),
    ("2m2", "2*m2"),
    ("2(l1+l2)", "2*(l1 + l2)"),
    ("(a)(b)", "a*b"),
    ("(a)b", "a*b"),
    ("(a) (b)", "a*b"),
    ("sin(x) y", "sin(x)*y"),
    ("2 sin(x)", "2*sin(x)"),
    ("2.5x", "2.5*x"),
    ("1e-3x", "0.001*x"),
])
def test_juxtaposed_operands_are_read_as_a_product(text, shown):
    formula = read(text)
    assert str(formula) == shown
    assert formula.implicit is True


@pytest.mark.parametrize("text, explicit, want", [
    ("1/2 m1 l1^2", "1/2*m1*l1^2",
     sympy.Rational(1, 2) * sympy.Symbol("m1") * sympy.Symbol("l1") ** 2),
    ("-m2 l1", "-m2*l1", -(sympy.Symbol("m2") * sympy.Symbol("l1"))),
    ("a^2 b", "a^2*b", a**2 * b),
    ("a/b c", "a/b*c", a * c / b),
    ("x^-2 y", "x^-2*y", x**-2 * y),
    ("a b + c d", "a*b + c*d", a * b + c * d),
    ("a - b c", "a - b*c", a - b * c),
    ("-2 x^2 y", "-2*x^2*y", -2 * x**2 * y),
])
def test_implicit_product_has_the_precedence_and_associativity_of_star(text, explicit, want):
    formula = read(text)
    assert formula.to_sympy() == want
    assert str(formula) == str(parse_formula(explicit))


def test_products_written_with_star_are_not_marked_implicit():
    assert read("2*m2*l1").implicit is False
    assert read("a - b").implicit is False  # a space before '-' is subtraction
    assert read("sin (x)").implicit is False  # a function with a space before '(' is a call
    assert str(read("sin (x)")) == "sin(x)"
    assert read("x.^2 ./ y .* z").implicit is False


def test_canonical_reading_reparses_with_the_strict_grammar():
    formula = read("2 m2 l1 l2 c2 + (m1 + m2) l1^2")
    again = parse_formula(str(formula))
    assert str(again) == str(formula) == "2*m2*l1*l2*c2 + (m1 + m2)*l1**2"
    assert again.implicit is False


def test_strict_grammar_without_implicit_still_refuses_juxtaposition():
    err = refused(parse_formula, "2 m2")
    assert err.column == 3
    assert "missing operator between '2' and 'm2'; write 2*m2" in err.message


def test_implicit_formula_is_immutable_and_picklable():
    formula = read("2 m2 l1")
    with pytest.raises(AttributeError):
        formula.implicit = False
    copy = pickle.loads(pickle.dumps(formula))
    assert copy.implicit is True and str(copy) == "2*m2*l1"
    assert formula.substitute({"m2": parse_formula("m")}).implicit is True
    assert pickle.loads(pickle.dumps(parse_formula("a*b"))).implicit is False


def test_name_glued_to_a_parenthesis_stays_a_call():
    err = refused(read, "m2(l1)")
    assert err.column == 1
    assert err.message.startswith("unknown function 'm2'; allowed functions are sin, cos")
    assert err.message.endswith("to multiply write m2*(...)")
    assert refused(read, "2 m2(l1)").column == 3


def test_name_then_a_space_then_a_parenthesis_is_a_product():
    formula = read("m2 (l1 + l2)")
    assert str(formula) == "m2*(l1 + l2)" and formula.implicit


def test_function_followed_by_a_space_and_an_operand_asks_for_parentheses():
    err = refused(read, "sin theta1")
    assert err.column == 1
    assert err.message == "'sin' is a function and its argument needs parentheses: " \
                          "write sin(theta1), not 'sin theta1'"
    assert refused(read, "2 m2 cos theta2").column == 6
    err = refused(read, "sin^2(x)")
    assert "'sin' is a function: write the power after the call, like sin(x)**2" in err.message


@pytest.mark.parametrize("text, column, shown", [
    ("x 2", 3, "write x*2"),
    ("(a)2", 4, "write (...)*2"),
    ("2 3", 3, "write 2*3"),
])
def test_number_after_an_operand_is_not_a_product(text, column, shown):
    err = refused(read, text)
    assert err.column == column
    assert shown in err.message
    assert "a number is multiplied without '*' only from the left, as in 2 l1" in err.message


def test_space_before_deg_is_refused_with_the_fix():
    err = refused(read, "30 deg")
    assert err.column == 1
    assert err.message == "write 30deg without a space for an angle in degrees"


# -- Craig's closed forms (Example 6.7) ----------------------------------------


def _craig_expected():
    s = craig_symbols()
    m1, m2, l1, l2, g = (s[n] for n in ("m1", "m2", "l1", "l2", "g"))
    t1, t2, t1d, t2d = (s[n] for n in ("theta1", "theta2", "theta1_dot", "theta2_dot"))
    c1, c2, c12, s2 = sympy.cos(t1), sympy.cos(t2), sympy.cos(t1 + t2), sympy.sin(t2)
    return {
        "M11": m2 * l2**2 + 2 * m2 * l1 * l2 * c2 + (m1 + m2) * l1**2,
        "V1": -m2 * l1 * l2 * s2 * t2d**2 - 2 * m2 * l1 * l2 * s2 * t1d * t2d,
        "G1": m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1,
    }


@pytest.mark.parametrize("key, text", [
    ("M11", "m2 l2^2 + 2 m2 l1 l2 c2 + (m1 + m2) l1^2"),
    ("V1", "-m2 l1 l2 s2 theta2_dot^2 - 2 m2 l1 l2 s2 theta1_dot theta2_dot"),
    ("G1", "m2 l2 g c12 + (m1 + m2) l1 g c1"),
])
def test_craig_example_6_7_closed_forms_written_with_spaces(key, text):
    formula = craig(text)
    assert formula.implicit
    assert sympy.expand(formula.to_sympy(craig_symbols()) - _craig_expected()[key]) == 0


@pytest.mark.parametrize("key, text", [
    ("M11", "m2 l2^2 + 2 m2 l1 l2 cos(q2) + (m1 + m2) l1^2"),
    ("V1", "-m2 l1 l2 sin(q2) qd2^2 - 2 m2 l1 l2 sin(q2) qd1 qd2"),
    ("G1", "m2 l2 g cos(q1 + q2) + (m1 + m2) l1 g cos(q1)"),
])
def test_craig_example_6_7_closed_forms_in_q_notation(key, text):
    formula = craig(text)
    assert formula.names <= set(craig_symbols())
    assert sympy.expand(formula.to_sympy(craig_symbols()) - _craig_expected()[key]) == 0


def test_canonical_reading_of_craig_closed_form_is_explicit():
    formula = craig("m2 l2 g c12 + (m1 + m2) l1 g c1")
    assert str(formula) == "m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)"


# -- glued names ---------------------------------------------------------------


@pytest.mark.parametrize("text, column, split", [
    ("m2l1", 1, "m2*l1"),
    ("m1 + m2l1", 6, "m2*l1"),
    ("l1c2", 1, "l1*c2"),
    ("s2theta2_dot", 1, "s2*theta2_dot"),
    ("m2l1l2c12", 1, "m2*l1*l2*c12"),
    ("m2_l1", 1, "m2*l1"),
    ("theta1dotc2", 1, "theta1dot*c2"),
    ("l1qd1", 1, "l1*qd1"),
])
def test_glued_symbols_are_refused_with_the_split(text, column, split):
    err = craig_error(text)
    assert err.column == column
    name = text.split()[-1]
    assert err.message.startswith(f"'{name}' is not a symbol of this problem; did you mean {split}?")
    assert "(symbols: g, l1, l2, m1, m2, theta1," in err.message


def test_split_prefers_the_fewest_pieces(tmp_path):
    names = craig_with(tmp_path, "questions:", "aliases: {m: m1, ml1: m2}\nquestions:")
    with pytest.raises(FormulaError, match=r"'ml1l2' is not a symbol of this problem; did you "
                                           r"mean ml1\*l2\?"):
        names.parse("ml1l2", set())


def test_function_glued_to_its_argument_is_refused_with_the_call():
    err = craig_error("2 sintheta1")
    assert err.column == 3
    assert "'sintheta1' is not a symbol of this problem; did you mean sin(theta1)?" in err.message


def test_unsplittable_unknown_name_keeps_the_closest_symbol_hint():
    assert "'thet2' is not a symbol of this problem; did you mean 'theta2'?" in craig_error("thet2").message


# -- q-notation ----------------------------------------------------------------

Q_SPELLINGS = [
    ("q1", "theta1"), ("q_1", "theta1"), ("q2", "theta2"),
    *[(s, "theta1_dot") for s in ("qd1", "qdot1", "q1_dot", "q1dot", "dq1", "q_1_dot", "qd_1",
                                  "qdot_1", "q_dot_1", "dq_1", "q\u03071")],
    *[(s, "theta2_ddot") for s in ("qdd2", "qddot2", "q2_ddot", "q2ddot", "ddq2", "q_2_ddot",
                                   "q\u03082")],
]


@pytest.mark.parametrize("text, name", Q_SPELLINGS)
def test_q_notation_means_the_joint_variable_and_its_rates(text, name):
    formula = craig(text)
    assert formula.names == frozenset({name})
    assert str(formula) == name


def test_q_notation_counts_prismatic_joints():
    # seed-q2-pr: joint 1 is prismatic (d1), joint 2 revolute (theta2)
    assert str(entry("seed-q2-pr", "q1 + qd1 qdd2")) == "d1 + d1_dot*theta2_ddot"


def test_declared_symbol_or_alias_wins_over_q_notation(tmp_path):
    names = craig_with(tmp_path, "questions:", "aliases: {q2: l2}\nquestions:")
    assert str(names.parse("q2 + qd2", set())) == "l2 + theta2_dot"
    spec = PROBLEMS / "craig-6.7-planar-rr.yaml"
    text = spec.read_text(encoding="utf-8")
    swapped = text.replace("theta1", "QA").replace("theta2", "q1").replace("QA", "q2")
    names = NameResolver(problem_from_text(tmp_path, swapped))
    assert str(names.parse("q1", set())) == "q1"  # joint 2's own variable, not joint 1's
    assert str(names.parse("qd1", set())) == "q1_dot"


def test_q_beyond_the_joints_is_not_a_symbol():
    assert craig_error("q3").message.startswith("'q3' is not a symbol of this problem")


@pytest.mark.parametrize("text, hint", [
    ("w1", "if you mean the rate of theta1, write theta1_dot"),
    ("omega1", "if you mean the rate of theta1, write theta1_dot"),
    ("omega_2", "if you mean the rate of theta2, write theta2_dot"),
    ("\u03c92", "if you mean the rate of theta2, write theta2_dot"),
    ("w1_dot", "if you mean the acceleration of theta1, write theta1_ddot"),
    ("omegadot2", "if you mean the acceleration of theta2, write theta2_ddot"),
])
def test_omega_for_a_joint_rate_is_refused_with_the_rate_name(text, hint):
    err = craig_error(f"m2 {text}")
    assert err.column == 4
    assert err.message.startswith(f"'{text}' is not a symbol of this problem; {hint}")


def test_omega_of_a_prismatic_joint_gets_no_rate_hint():
    err = refused(lambda t: entry("seed-q2-pr", t), "omega1")
    assert "rate of" not in err.message


# -- MATLAB habits -------------------------------------------------------------


def test_matlab_elementwise_operators_are_the_plain_operators():
    for parse in (parse_formula, read):
        formula = parse("x.^2 ./ y .* z + x.^y.^2")
        assert formula.to_sympy() == x**2 / y * z + x ** (y**2)
        assert str(formula) == "x**2/y*z + x**y**2"
    assert str(read("2.*x")) == "2.0*x"


@pytest.mark.parametrize("text, column, rate", [
    ("theta1'", 7, "theta1_dot"),
    ("m2 l1 theta1'", 13, "theta1_dot"),
    ("(a + b)'", 8, "theta1_dot"),
])
def test_matlab_transpose_or_prime_is_refused_naming_both(text, column, rate):
    err = refused(read, text)
    assert err.column == column
    assert err.message == ("unexpected \"'\": ' is MATLAB's transpose / a prime; write the entries "
                           f"of the matrix itself, and rates as {rate}")


def test_quote_that_starts_a_string_still_says_strings():
    assert refused(read, "x + 'a'").message == "unexpected \"'\": strings are not allowed"


def test_unicode_prime_is_refused_with_the_rate_spelling():
    err = refused(read, "theta1\u2032")
    assert err.column == 7 and "write a rate as theta1_dot" in err.message


@pytest.mark.parametrize("text, message", [
    ("cosd(30)", "unknown function 'cosd': cosd is MATLAB's cosine in degrees; write cos(...) "
                 "with the angle in radians, or 30deg"),
    ("2 sind (theta1)", "unknown function 'sind': sind is MATLAB's sine in degrees; write sin(...) "
                        "with the angle in radians, or 30deg"),
    ("tand(x)", "unknown function 'tand': tand is MATLAB's tangent in degrees; write tan(...) "
                "with the angle in radians, or 30deg"),
    ("atand(x)", "unknown function 'atand': atand is MATLAB's inverse tangent in degrees; write "
                 "atan(...), whose result is in radians"),
    ("ln(x)", "unknown function 'ln'; write log(...)"),
])
def test_matlab_degree_functions_are_refused_with_the_fix(text, message):
    err = refused(read, text)
    assert err.message == message
    assert err.column == text.index(text.split("(")[0].split()[-1]) + 1


def test_semicolon_in_a_plain_formula_keeps_its_hint():
    for parse in (read, lambda t: parse_matrix(t, implicit=True)):
        err = refused(parse, "x; y")
        assert err.column == 2
        assert err.message == "unexpected ';': write a single expression, without ';'"
        err = refused(parse, "m1 l1^2;")
        assert err.column == 8
        assert "a ';' at the end (MATLAB's output suppression) is not needed; remove it" in err.message
    err = refused(lambda t: parse_matrix(t, implicit=True), "[a, b; c, d];")
    assert err.column == 13 and "MATLAB's output suppression" in err.message


def as_sympy(rows) -> sympy.Matrix:
    return sympy.Matrix([[f.to_sympy() for f in row] for row in rows])


@pytest.mark.parametrize("text, want", [
    ("[a, b; c, d]", sympy.Matrix([[a, b], [c, d]])),
    ("[a; b; c]", sympy.Matrix([a, b, c])),
    ("[a, b, c; 1, 2, 3]", sympy.Matrix([[a, b, c], [1, 2, 3]])),
    ("Matrix([a, b; c, d])", sympy.Matrix([[a, b], [c, d]])),
    ("[2*a, (b c); atan2(y, x), d]", sympy.Matrix([[2 * a, b * c], [sympy.atan2(y, x), d]])),
])
def test_matlab_matrix_with_commas_and_semicolons_is_accepted(text, want):
    for implicit in (False, True):
        if implicit or "b c" not in text:
            assert as_sympy(parse_matrix(text, implicit=implicit)) == want


@pytest.mark.parametrize("text, column, product", [
    ("[a b; c d]", 4, "'a b' would be the product a*b"),
    ("[l1 0; 0 l2]", 5, "'l1 0' is not a product"),
    ("[a, b; c d]", 10, "'c d' would be the product c*d"),
    ("[a b c]", 4, "'a b' would be the product a*b"),
    ("Matrix([m1 (l1)])", 12, "'m1 (...)' would be the product m1*(...)"),
])
def test_matlab_matrix_with_spaces_is_refused_showing_the_list_form(text, column, product):
    for implicit in (False, True):
        err = refused(lambda t: parse_matrix(t, implicit=implicit), text)
        assert err.column == column
        assert err.message.startswith(f"spaces do not separate the entries of a matrix: {product}")
        assert err.message.endswith("separate entries with ',' and rows with ';' as in [a, b; c, d], "
                                    "write products with '*', or use the YAML list form [[a, b], [c, d]]")


def test_spaces_multiply_in_a_matlab_matrix_whose_rows_use_commas():
    rows = parse_matrix("[2 m1, 0; 0, m2 l1]", implicit=True)
    assert [[str(f) for f in row] for row in rows] == [["2*m1", "0"], ["0", "m2*l1"]]
    assert [[f.implicit for f in row] for row in rows] == [[True, False], [False, True]]
    assert str(parse_matrix("[(2 m1); m2]", implicit=True)[0][0]) == "2*m1"


def test_spaces_multiply_in_lists_with_commas():
    rows = parse_matrix("[[2 a, b], [c, d c]]", implicit=True)
    assert as_sympy(rows) == sympy.Matrix([[2 * a, b], [c, c * d]])
    assert [[f.implicit for f in row] for row in rows] == [[True, False], [False, True]]
    assert as_sympy(parse_matrix("[a b, c]", implicit=True)) == sympy.Matrix([a * b, c])


@pytest.mark.parametrize("text, column, part", [
    ("[a, b; c]", 8, "row 2 has 1 entries but row 1 has 2"),
    ("[a, b;]", 7, "unexpected ']' after ';'"),
    ("[[a, b]; [c, d]]", 8, "found ';'; rows of the list form are separated by ',': [[a, b], [c, d]]"),
    ("[a, b", 6, "expected ',', ';' or ']' in the matrix, found the end"),
    ("[(a; b)]", 4, "write a single expression, without ';'"),
])
def test_matlab_matrix_errors(text, column, part):
    err = refused(lambda t: parse_matrix(t, implicit=True), text)
    assert err.column == column
    assert part in err.message


# -- degrees in answers ----------------------------------------------------------


def test_degrees_are_accepted_in_answer_entries():
    assert craig("sin(30deg)").to_sympy() == sympy.Rational(1, 2)
    assert craig("l1 cos(theta1 - 90deg)").to_sympy(craig_symbols()) == \
        craig_symbols()["l1"] * sympy.sin(craig_symbols()["theta1"])


def test_submission_reads_implicit_products_and_degrees():
    problem = ProblemSpec.from_file(PROBLEMS / "craig-6.7-planar-rr.yaml")
    data = {"answers": {
        "G": ["m2 l2 g c12 + (m1 + m2) l1 g c1", "m2*l2*g*cos(theta1 + theta2)"],
        "J": "[[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2*cos(theta1 + theta2 + 0deg)]]",
        "tau": "[2m2*l1; 90deg]",
    }}
    sub = parse_submission(data, problem)
    g_rows = sub.answer("G").rows
    assert [row[0].implicit for row in g_rows] == [True, False]
    assert str(g_rows[0][0]) == "m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)"
    j_rows = sub.answer("J").rows
    assert str(j_rows[0][0]) == "-l1*sin(theta1) - l2*sin(theta1 + theta2)"
    assert [[f.implicit for f in row] for row in j_rows] == [[True, True], [True, False]]
    tau = sub.answer("tau")
    assert tau.rows is not None and str(tau.rows[0][0]) == "2*m2*l1" and tau.rows[0][0].implicit
    assert tau.rows[1][0].to_sympy() == sympy.pi / 2


def test_problem_files_keep_the_strict_grammar(tmp_path):
    text = (PROBLEMS / "craig-6.7-planar-rr.yaml").read_text(encoding="utf-8")
    path = tmp_path / "p.yaml"
    path.write_text(text.replace("tool: {position: [l2, 0, 0]}", "tool: {position: [2 l2, 0, 0]}"))
    with pytest.raises(RobogradeError, match="missing operator between '2' and 'l2'"):
        ProblemSpec.from_file(path)


# -- safety and limits -------------------------------------------------------------

SPACED_INJECTIONS = [
    "__import__ ('os')", "__import__ ('os').system ('echo hi')", "os .system", "os. system",
    "x (1)", "eval ('1')", "eval (x)", "exec (x)", "open ('/etc/passwd')", "getattr (x, y)",
    "globals ()", "Symbol ('x')", "factorial (10**8)", "lambda x: x", "x .real", "x (1) (2)",
    "print (x)", "max (a, b)", "2 ** 9 ** 9 ** 9", "[x for x in y]", "x y z",
    "(a) (b) [0]", "sin (x) .real", "2x", "2(x)", "(a)(b)",
]


@pytest.mark.parametrize("text", INJECTIONS + SPACED_INJECTIONS, ids=lambda s: s[:40])
def test_injections_are_refused_when_reading_answers_with_linear_work_and_no_recursion(text, capfd):
    names = resolver("craig-6.7-planar-rr")

    def matrix(t):
        return parse_matrix(t, resolve=names, limits=ENTRY_LIMITS, degrees=True, implicit=True)

    for parse in (lambda t: names.parse(t, set()), matrix):
        err, work = refuse(parse, text)
        assert_refused_with_bounded_work(work, text)  # linear in the text, no recursion (see test_safeexpr)
        assert isinstance(err, RobogradeError), f"accepted {text[:40]!r}"
    assert "hi" not in capfd.readouterr().out


@pytest.mark.parametrize("text", SPACED_INJECTIONS, ids=lambda s: s[:40])
def test_spaced_injections_are_at_most_harmless_products(text):
    """Without a problem's names, whatever is accepted is arithmetic on plain names."""
    err, _ = refuse(read, text)
    if err is None:
        formula = read(text)
        assert formula.functions <= {"sin", "cos"}
        assert all(name.isidentifier() and not name.startswith("_") for name in formula.names)
        assert formula.names <= {"x", "y", "z", "a", "b", "Symbol", "factorial"}


def test_constant_then_a_space_then_a_parenthesis_is_a_product():
    assert read("pi (2)").to_sympy() == 2 * sympy.pi
    assert "'pi' is a constant, not a function" in refused(read, "pi(2)").message


def test_long_implicit_products_need_no_recursion():
    product = read(" ".join(["x"] * 20_000), limits=BIG)
    assert product.to_sympy() == x**20_000
    assert str(product).count("*") == 19_999
    glued = read("2" + "(x)" * 20_000, limits=BIG)
    assert glued.to_sympy() == 2 * x**20_000


def _read_and_convert(text: str):
    formula = read(text)
    return formula, formula.to_sympy()


def test_5000_term_sum_of_implicit_products_is_read_in_linear_work():
    def implicit_sum(terms: int) -> str:
        return " + ".join(f"{1 + k % 4} x{k % 50} y" for k in range(terms))

    # work counted in calls at 1250 and at 5000 terms: linear work makes about 4 times as many calls
    # at 4 times the size (measured: 3.7), a quadratic step 16 times as many
    # (the smaller run is stopped past 100 calls a character, 4 times what it makes, so a quadratic step fails fast)
    large = linear_work(_read_and_convert, implicit_sum(1250), implicit_sum(5000))
    formula, expr = large.outcome
    assert len(expr.args) == 50 and formula.implicit


def test_token_limit_counts_implicit_products():
    with pytest.raises(FormulaError, match="more than 10 tokens") as err:
        read("x " * 11, limits=Limits(max_tokens=10))
    assert err.value.column == 21


def test_ambiguous_rate_spellings_of_a_d_variable_are_refused_with_both_readings():
    # for a prismatic d1, "ddot1" and "dd1" read as d-dot 1 and as a double dot: never guessed
    from robograde.names import NameResolver

    resolver = NameResolver(ProblemSpec.from_file(PROBLEMS / "seed-q2-pr.yaml"))
    for written in ("ddot1", "dd1"):
        with pytest.raises(FormulaError, match="ambiguous .*write d1_dot for the rate or d1_ddot for the acceleration"):
            resolver(written)
    assert resolver("d1dot") == "d1_dot" and resolver("ddd1") == "d1_ddot" and resolver("dddot1") == "d1_ddot"

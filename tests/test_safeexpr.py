"""Tests for robograde.safeexpr: parsing, sympy conversion, evaluation and refusals."""

from __future__ import annotations

import builtins
import os
import pickle
import re
from contextlib import ExitStack
from pathlib import Path
from unittest.mock import patch

import numpy as np
import pytest
import sympy

from helpers import TooMuchWork, Work, calls_and_depth, linear_work
from robograde.errors import FormulaError, RobogradeError
from robograde.safeexpr import Formula, Limits, parse_formula, parse_matrix

x, y, z, a, b, c, t = sympy.symbols("x y z a b c t")
m1, m2, l1, l2, theta1, theta2 = sympy.symbols("m1 m2 l1 l2 theta1 theta2")
BIG = Limits(max_chars=2_000_000, max_tokens=1_000_000)


def same(got: sympy.Expr, want: sympy.Expr) -> bool:
    """Tell whether two sympy expressions are mathematically equal."""
    return got == want or sympy.simplify(got - want) == 0


# -- round trips ------------------------------------------------------------

ROUND_TRIPS = [
    ("x + y", x + y),
    ("x - y - z", x - y - z),
    ("a - (b - c)", a - b + c),
    ("a/b/c", a / (b * c)),
    ("a/(b/c)", a * c / b),
    ("a*b/c*x", a * b * x / c),
    ("-x**2", -(x**2)),
    ("(-x)**2", x**2),
    ("2**3**2", sympy.Integer(512)),
    ("2**-1", sympy.Rational(1, 2)),
    ("x**y**z", x ** (y**z)),
    ("2**-x**2", 2 ** (-(x**2))),
    ("x^2 + x^y^z", x**2 + x ** (y**z)),
    ("--x", x),
    ("-+-x", x),
    ("+x", x),
    ("- - -x", -x),
    ("a*-b", -a * b),
    ("-a*b + c", -a * b + c),
    ("2*x/3", sympy.Rational(2, 3) * x),
    ("1/x", 1 / x),
    ("(a + b)*(a - b)", a**2 - b**2),
    ("((x))", x),
    ("pi/2 + E", sympy.pi / 2 + sympy.E),
    ("sin(x)**2 + cos(x)**2", sympy.Integer(1)),
    ("tan(x) + sec(x) + csc(x) + cot(x)",
     sympy.tan(x) + sympy.sec(x) + sympy.csc(x) + sympy.cot(x)),
    ("asin(x) + acos(x) + atan(x)", sympy.asin(x) + sympy.acos(x) + sympy.atan(x)),
    ("sinh(x) + cosh(x) + tanh(x)", sympy.sinh(x) + sympy.cosh(x) + sympy.tanh(x)),
    ("exp(x)*log(y)*sqrt(z)", sympy.exp(x) * sympy.log(y) * sympy.sqrt(z)),
    ("Abs(x) + sign(y)", sympy.Abs(x) + sympy.sign(y)),
    ("atan2(y, x)", sympy.atan2(y, x)),
    ("atan2(sin(x), cos(x) + 1)", sympy.atan2(sympy.sin(x), sympy.cos(x) + 1)),
    ("m2*l2**2 + 2*m2*l1*l2*cos(theta2) + (m1 + m2)*l1**2",
     m2 * l2**2 + 2 * m2 * l1 * l2 * sympy.cos(theta2) + (m1 + m2) * l1**2),
    ("0.5*x", x / 2),
    ("1e3 + 2.5E+4 + .5 + 5. + 1e-3", sympy.Rational(26005501, 1000)),
    ("007 + 0.250", sympy.Rational(29, 4)),
    ("\u03b8\u0307\u2082 + x\u2081",
     sympy.Symbol("\u03b8\u0307" "2") + sympy.Symbol("x1")),
]


@pytest.mark.parametrize("text, want", ROUND_TRIPS)
def test_to_sympy_matches_direct_construction(text, want):
    assert same(parse_formula(text).to_sympy(), want)


@pytest.mark.parametrize("text, want", ROUND_TRIPS)
def test_str_is_canonical_and_reparses(text, want):
    formula = parse_formula(text)
    assert same(parse_formula(str(formula)).to_sympy(), want)
    assert str(parse_formula(str(formula))) == str(formula)
    if "\u0307" not in text:  # sympy's tokenizer refuses combining marks in names
        assert same(sympy.sympify(str(formula), rational=True), want)


def test_str_parenthesises_where_needed():
    assert str(parse_formula("a - (b - c)")) == "a - (b - c)"
    assert str(parse_formula("a/(b*c)")) == "a/(b*c)"
    assert str(parse_formula("(-x)**2")) == "(-x)**2"
    assert str(parse_formula("(x**y)**z")) == "(x**y)**z"
    assert str(parse_formula("x^y^z")) == "x**y**z"
    assert str(parse_formula("2**-x")) == "2**(-x)"
    assert str(parse_formula("sin( x )*( y+z )")) == "sin(x)*(y + z)"
    assert str(parse_formula("1e-3 + 2.5E+4")) == "0.001 + 25000.0"


def test_caret_is_power():
    assert parse_formula("x^y^2").to_sympy() == parse_formula("x**y**2").to_sympy() == x ** (y**2)


def test_precedence():
    assert parse_formula("-x**2").to_sympy() == -(x**2)
    assert parse_formula("2**3**2").to_sympy() == 512
    assert parse_formula("a/b/c").to_sympy() == a / (b * c)
    assert parse_formula("a-b-c").to_sympy() == a - b - c
    assert parse_formula("a+b*c**2").to_sympy() == a + b * c**2
    assert parse_formula("-2**2").to_sympy() == -4


def test_chains_are_flattened_into_one_operation():
    formula = parse_formula("a + b - c + x - y")
    assert formula.op_count == 4
    assert len(formula.to_sympy().args) == 5
    assert parse_formula("a*b/c*x/y").op_count == 4


def test_decimals_exact_and_float():
    assert parse_formula("0.5").to_sympy() == sympy.Rational(1, 2)
    assert parse_formula("1e-3").to_sympy() == sympy.Rational(1, 1000)
    assert isinstance(parse_formula("0.1").to_sympy(), sympy.Rational)
    inexact = parse_formula("0.5*x + 2").to_sympy(exact=False)
    assert inexact.coeff(x) == sympy.Float(0.5) and isinstance(inexact.coeff(x), sympy.Float)
    assert isinstance(parse_formula("12").to_sympy(exact=False), sympy.Integer)
    assert isinstance(parse_formula("1e3").to_sympy(exact=False), sympy.Float)


def test_degrees():
    assert parse_formula("90deg", degrees=True).to_sympy() == sympy.pi / 2
    assert parse_formula("-90deg", degrees=True).to_sympy() == -sympy.pi / 2
    assert parse_formula("12.5deg", degrees=True).to_sympy() == 5 * sympy.pi / 72
    assert parse_formula("sin(30deg)", degrees=True).to_sympy() == sympy.Rational(1, 2)
    value = parse_formula("theta + 45deg", degrees=True).evaluate({"theta": 0.0})
    assert value == pytest.approx(np.pi / 4)
    with pytest.raises(FormulaError, match=r"degrees are not allowed.*90deg") as err:
        parse_formula("x + 90deg")
    assert err.value.column == 5


def test_symbols_mapping_and_defaults():
    real = sympy.Symbol("x", real=True)
    got = parse_formula("x + y").to_sympy({"x": real})
    assert got == real + sympy.Symbol("y")


def test_names_functions_and_constantness():
    formula = parse_formula("m*g*l*sin(q) + atan2(y, x) + pi")
    assert formula.names == frozenset({"m", "g", "l", "q", "y", "x"})
    assert formula.functions == frozenset({"sin", "atan2"})
    assert not formula.is_constant()
    assert parse_formula("2*pi + E + sqrt(2)").is_constant()


def test_formula_is_immutable_and_picklable():
    formula = parse_formula("a*x + b")
    with pytest.raises(AttributeError):
        formula.names = frozenset()
    copy = pickle.loads(pickle.dumps(formula))
    assert str(copy) == str(formula) and copy.names == formula.names


# -- evaluation -------------------------------------------------------------

NUMERIC = [
    "m2*l2**2 + 2*m2*l1*l2*cos(theta2) + (m1 + m2)*l1**2",
    "sin(x)*cos(y) - tan(z)/3 + sec(x) - csc(y) + cot(z)",
    "asin(x) + acos(y) + atan(z) + atan2(y, x - 1)",
    "sinh(x) + cosh(y)*tanh(z) + exp(-x**2)",
    "log(x) + sqrt(y) + Abs(z - 0.5) + sign(x - y)",
    "x**y**z - x**-2 + 2**-x + (x + y)**0.5",
    "-x/y/z + pi*E - 1.5e-1*x",
]


@pytest.mark.parametrize("text", NUMERIC)
def test_evaluate_matches_sympy_at_random_points(text):
    formula = parse_formula(text)
    expr = formula.to_sympy()
    rng = np.random.default_rng(7)
    points = {name: rng.uniform(0.1, 0.9, size=16) for name in sorted(formula.names)}
    got = formula.evaluate(points)
    assert got.shape == (16,) and got.dtype == np.float64
    for k in range(16):
        subs = {sympy.Symbol(name): float(points[name][k]) for name in points}
        assert got[k] == pytest.approx(float(expr.evalf(subs=subs)), rel=1e-9, abs=1e-12)


def test_evaluate_scalars_and_broadcasting():
    formula = parse_formula("x*y + 1")
    assert formula.evaluate({"x": 2, "y": 3.0}) == 7.0
    out = formula.evaluate({"x": np.arange(3.0).reshape(3, 1), "y": np.arange(4.0)})
    assert out.shape == (3, 4)
    assert out[2, 3] == 7.0


def test_evaluate_constant_takes_the_shape_of_the_values():
    assert parse_formula("2*pi").evaluate({"q": np.zeros(5)}).shape == (5,)
    assert parse_formula("2*pi").evaluate({}) == pytest.approx(2 * np.pi)
    assert parse_formula("x").evaluate({"x": 1.0, "q": np.zeros(3)}).shape == (3,)


def test_evaluate_does_not_alias_its_input():
    values = np.ones(4)
    out = parse_formula("x").evaluate({"x": values})
    out[0] = 99.0
    assert values[0] == 1.0


def test_undefined_values_are_nan_or_inf_without_warnings():
    # pytest runs with -W error, so any numpy warning would fail here
    values = {"x": np.array([-1.0, 0.0, 1.0])}
    assert np.isnan(parse_formula("sqrt(x)").evaluate(values)[0])
    assert parse_formula("log(x)").evaluate(values)[1] == -np.inf
    assert parse_formula("1/x").evaluate(values)[1] == np.inf
    assert np.isnan(parse_formula("0/x").evaluate(values)[1])
    assert np.isnan(parse_formula("asin(x + 1)").evaluate(values)[2])
    assert np.isnan(parse_formula("sqrt(-1)").evaluate({}))
    assert parse_formula("log(0)").evaluate({}) == -np.inf
    assert parse_formula("1/0").evaluate({}) == np.inf
    assert parse_formula("cot(x)").evaluate({"x": 0.0}) == np.inf


def test_evaluate_missing_value():
    with pytest.raises(FormulaError, match="no value given for 'y'"):
        parse_formula("x + y").evaluate({"x": 1.0})


# -- size -------------------------------------------------------------------


def _signed_sum(terms: int) -> str:
    """terms terms over x0..x49: -1*x0 + 2*x1 + 3*x2 + -4*x3 + ..."""
    return " + ".join(f"{'-' if k % 3 == 0 else ''}{1 + k % 4}*x{k % 50}" for k in range(terms))


def _read_convert_evaluate(text: str):
    formula = parse_formula(text)
    return formula.to_sympy(), formula.evaluate({f"x{k}": np.ones(8) for k in range(50)})


def test_5000_term_sum_is_read_converted_and_evaluated_in_linear_work():
    # work counted in calls at 1250 and at 5000 terms: linear work makes about 4 times as many calls
    # at 4 times the size (measured: 3.4, the sympy sum collects into 50 terms), a quadratic step 16
    # (the smaller run is stopped past 100 calls a character, 4 times what it makes, so a quadratic step fails fast)
    large = linear_work(_read_convert_evaluate, _signed_sum(1250), _signed_sum(5000))
    expr, value = large.outcome
    assert len(expr.args) == 50
    assert value[0] == float(expr.subs({sympy.Symbol(f"x{k}"): 1 for k in range(50)}))


def test_50000_term_sum():
    text = " + ".join(f"x{k}" for k in range(50_000))
    formula = parse_formula(text, limits=BIG)
    assert formula.op_count == 49_999
    assert len(formula.to_sympy().args) == 50_000
    assert formula.evaluate({f"x{k}": 1.0 for k in range(50_000)}) == 50_000.0


def test_long_chains_without_recursion():
    negations = parse_formula("-" * 50_001 + "x", limits=BIG)
    assert negations.to_sympy() == -x
    assert negations.evaluate({"x": 2.0}) == -2.0
    product = parse_formula("*".join(["x"] * 20_000), limits=BIG)
    assert product.to_sympy() == x**20_000
    assert str(product).count("*") == 19_999


def test_nesting_depth():
    assert parse_formula("(" * 90 + "x" + ")" * 90).to_sympy() == x
    assert parse_formula("sin(" * 90 + "x" + ")" * 90).evaluate({"x": 0.0}) == 0.0
    assert parse_formula("**".join(["x"] * 90)).op_count == 89
    with pytest.raises(FormulaError, match="nested more than 100 deep"):
        parse_formula("(" * 200 + "x" + ")" * 200)
    with pytest.raises(FormulaError, match="nested more than 100 deep"):
        parse_formula("**".join(["x"] * 102))
    with pytest.raises(FormulaError, match="nested more than 10 deep"):
        parse_formula("sin(" * 11 + "x" + ")" * 11, limits=Limits(max_depth=10))


def test_length_and_token_limits():
    with pytest.raises(FormulaError, match="characters"):
        parse_formula("x" * 11, limits=Limits(max_chars=10))
    with pytest.raises(FormulaError, match="more than 10 tokens") as err:
        parse_formula("x+" * 5 + "x", limits=Limits(max_tokens=10))
    assert err.value.column == 11


def test_number_limits():
    assert parse_formula("1" * 30).to_sympy() == int("1" * 30)
    with pytest.raises(FormulaError, match="31 digits before"):
        parse_formula("1" * 31)
    with pytest.raises(FormulaError, match="digits after"):
        parse_formula("0." + "3" * 31)
    with pytest.raises(FormulaError, match="e.308"):
        parse_formula("1e-400")
    with pytest.raises(FormulaError, match="too large"):
        parse_formula("9e308")
    assert parse_formula("1e308").to_sympy() == sympy.Integer(10) ** 308


def test_exponent_limits():
    assert parse_formula("x**64 + 2**-64 + x**y + 2**x").op_count == 8
    with pytest.raises(FormulaError, match="exponent 65 is larger than the limit 64"):
        parse_formula("x**65")
    with pytest.raises(FormulaError, match="exponent -65 is smaller than the limit -64"):
        parse_formula("x**(-65)")
    with pytest.raises(FormulaError, match="exponent 387420489 is larger than the limit 64") as err:
        parse_formula("9**9**9**9")
    assert err.value.column == 5
    with pytest.raises(FormulaError, match="exponent inf is not a finite number"):
        parse_formula("x**(1/0)")
    with pytest.raises(FormulaError, match="too large"):
        parse_formula("(10**30)**64")
    with pytest.raises(FormulaError, match="more than 10000 digits"):
        parse_formula("((x*10**30)**64)**64")
    with pytest.raises(FormulaError, match="more than 10000 digits"):
        parse_formula("*".join(["x*1e30"] * 400))


# -- refusals ---------------------------------------------------------------

INJECTIONS = [
    "__import__('os').system('echo hi')",
    "().__class__.__bases__[0].__subclasses__()",
    "lambda: 1",
    "[x for x in y]",
    "x.real",
    "eval('1')",
    "open('/etc/passwd')",
    "factorial(10**8)",
    "9**9**9**9",
    "10**10**10",
    "2**1000",
    '"abc"',
    "x; y",
    "x=1",
    "sin(x=1)",
    "a if b else c",
    "1 < 2",
    "1" * 10_000_000,
    "x[0]",
    "Symbol('x')",
    "exec",
    "_x",
    "x__",
    "globals()",
    "1e999999",
    "os.system",
    "getattr(x, y)",
    "abs(x)",
    "x % 2",
    "x // 2",
    "x @ y",
    "a & b | ~c",
    "{1: 2}",
    "2x",
    "x y",
    "(a)(b)",
    "2(x)",
    "sin",
    "sin(x, y)",
    "x(1)",
    "pi(2)",
    "import os",
    "x**2 if x else 0",
]


#: Refusing a text, by any reader (plain, LaTeX, students' notation), costs at most
#: REFUSAL_CALLS_PER_CHAR function calls per character it may read, plus REFUSAL_CALLS_FIXED. The readers
#: make about 10 per character on the largest refused texts (20 on nested ones such as x^{x^{...),
#: plus at most 1,300 to start; a reader that went back over the text for each token would make
#: about n**2 / 2 calls, 5 billion for the 100,000 '(' of the LaTeX corpus against a bound of 5 million.
#: Text past the character limit is refused unread: its length does not count.
REFUSAL_CALLS_PER_CHAR = 50
REFUSAL_CALLS_FIXED = 5_000
#: The deepest Python call nesting a refusal may reach (the readers reach about 10 to 20, and do not
#: recurse into brackets): one that recursed once per bracket would pass 100 frames before its
#: nesting limit of 100 refused the text.
REFUSAL_DEPTH = 50


def refusal_calls(text: str, limits: Limits = Limits()) -> int:
    """The most calls the refusal of ``text`` may make: linear in the characters a reader may read."""
    return REFUSAL_CALLS_PER_CHAR * min(len(text), limits.max_chars) + REFUSAL_CALLS_FIXED


def refuse(parse, text: str) -> tuple[FormulaError | None, Work]:
    """Parse text with eval, exec, compile, __import__ and os.system booby-trapped: the error it was
    refused with (None when it was read, or when it ran past the work bound) and the work it took,
    counted in calls and call depth (tests.helpers.calls_and_depth), never timed. The count stops
    soon after passing :func:`refusal_calls` so that a runaway reader fails the test quickly."""

    def forbidden(*args, **kwargs):
        raise AssertionError("code was executed")

    with ExitStack() as traps:
        for name in ("eval", "exec", "compile", "__import__"):
            traps.enter_context(patch.object(builtins, name, forbidden))
        traps.enter_context(patch.object(os, "system", forbidden))
        work = calls_and_depth(parse, text, max_calls=refusal_calls(text))
    if isinstance(work.outcome, FormulaError):
        return work.outcome, work
    if isinstance(work.outcome, BaseException) and not isinstance(work.outcome, TooMuchWork):
        raise work.outcome
    return None, work


def assert_refused_with_bounded_work(work: Work, text: str) -> None:
    """The refusal stayed within the linear call bound and the depth bound (see REFUSAL_CALLS_PER_CHAR)."""
    assert work.calls <= refusal_calls(text), (text[:40], len(text), work.calls, refusal_calls(text))
    assert work.depth <= REFUSAL_DEPTH, (text[:40], work.depth)


@pytest.mark.parametrize("text", INJECTIONS, ids=lambda s: s[:40])
def test_injection_corpus_is_refused_with_linear_work_and_no_recursion(text, capfd):
    for parse in (parse_formula, parse_matrix):
        err, work = refuse(parse, text)
        assert_refused_with_bounded_work(work, text)
        assert isinstance(err, RobogradeError), f"{parse.__name__} accepted {text[:40]!r}"
    assert "hi" not in capfd.readouterr().out


def test_module_source_never_evaluates():
    source = (Path(__file__).parents[1] / "cli" / "robograde" / "safeexpr.py").read_text()
    assert not re.search(r"(?<![\w.])(eval|exec|compile|__import__)\s*\(", source)
    assert not re.search(r"sympify|parse_expr|lambdify|\bast\b|getattr", source)


# -- error messages ---------------------------------------------------------

MESSAGES = [
    ("1 + )", 5, ["')'", "'+'", "expected a number, a name or '('"]),
    ("2x", 2, ["missing operator", "'2'", "'x'", "write 2*x"]),
    ("x y", 3, ["missing operator", "write x*y"]),
    ("(a)(b)", 4, ["missing operator", "')'", "'('"]),
    ("x.real", 2, ["'.'", "attribute"]),
    ("x[0]", 2, ["'['", "subscripts"]),
    ("foo(x)", 1, ["unknown function 'foo'", "sin, cos", "atan2"]),
    ("abs(x)", 1, ["unknown function 'abs'", "did you mean 'Abs'"]),
    ("atan2(x)", 1, ["atan2() takes 2 arguments, found 1"]),
    ("sin(x, y)", 1, ["sin() takes 1 argument, found 2"]),
    ("cos()", 1, ["cos() takes 1 argument, found 0"]),
    ("pi(2)", 1, ["'pi' is a constant, not a function"]),
    ("sin(x=1)", 6, ["'='", "keyword arguments"]),
    ("x = 1", 3, ["'='", "assignment"]),
    ("x + 'a'", 5, ["\"'\"", "strings"]),
    ("x; y", 2, ["';'"]),
    ("1 <= 2", 3, ["'<='", "comparisons"]),
    ("x // 2", 3, ["'//'", "floor division"]),
    ("x % 2", 3, ["'%'"]),
    ("lambda: 1", 1, ["'lambda'", "lambdas are not allowed"]),
    ("y + _x", 5, ["'_x'", "'_'"]),
    ("x__y", 1, ["'x__y'", "'__'"]),
    ("exec", 1, ["'exec'", "built-in"]),
    ("2*cos", 3, ["'cos' is a function"]),
    ("x\u00b2", 2, ["U+00B2", "x**2"]),
    ("a \u2212 b", 3, ["U+2212", "'-'"]),
    ("(x + 1", 7, ["'(' at column 1 is never closed"]),
    ("x + 1)", 6, ["')'", "no matching '('"]),
    ("a, b", 2, ["','", "arguments of a function"]),
    ("", 1, ["empty"]),
    ("x +", 4, ["end of the formula", "'+'"]),
    ("x ** ** 2", 6, ["'**'", "after '**'"]),
]


@pytest.mark.parametrize("text, column, parts", MESSAGES)
def test_error_messages_name_token_and_column(text, column, parts):
    with pytest.raises(FormulaError) as err:
        parse_formula(text)
    assert err.value.column == column
    assert f"(column {column})" in str(err.value)
    for part in parts:
        assert part in err.value.message


# -- matrices ---------------------------------------------------------------


def test_parse_matrix_forms():
    def as_sympy(rows):
        return sympy.Matrix([[entry.to_sympy() for entry in row] for row in rows])

    square = sympy.Matrix([[a, b], [c, sympy.atan2(y, x)]])
    assert as_sympy(parse_matrix("Matrix([[a, b], [c, atan2(y, x)]])")) == square
    assert as_sympy(parse_matrix("[[a, b], [c, atan2(y, x)]]")) == square
    assert as_sympy(parse_matrix("[a, b + 1, c]")) == sympy.Matrix([a, b + 1, c])
    assert as_sympy(parse_matrix("Matrix([a, (b)])")) == sympy.Matrix([[a], [b]])
    assert as_sympy(parse_matrix("[[a, b, c]]")) == sympy.Matrix([[a, b, c]])
    assert as_sympy(parse_matrix("a*b")) == sympy.Matrix([[a * b]])
    rows = parse_matrix("[[90deg]]", degrees=True)
    assert rows[0][0].to_sympy() == sympy.pi / 2


@pytest.mark.parametrize("text, column, part", [
    ("[[a, b], [c]]", 10, "row 2 has 1 entries but row 1 has 2"),
    ("[[a], b]", 7, "expected '[' to start a row, found 'b'"),
    ("[a, b", 6, "found the end"),
    ("[]", 2, "unexpected ']'"),
    ("[a,, b]", 4, "unexpected ','"),
    ("[a[0]]", 3, "subscripts"),
    ("[a][b]", 4, "after the matrix"),
    ("Matrix(a)", 1, "Matrix([...])"),
    ("[a + ]", 6, "unexpected ']' after '+'"),
])
def test_parse_matrix_errors(text, column, part):
    with pytest.raises(FormulaError) as err:
        parse_matrix(text)
    assert part in err.value.message
    assert err.value.column == column


# -- resolver and substitution ----------------------------------------------


def test_resolver_splices_formulas_and_renames():
    c1 = parse_formula("cos(theta1)")
    seen = []

    def resolve(name: str) -> str | Formula:
        seen.append(name)
        if name == "c1":
            return c1
        if name == "th":
            return "theta"
        if name in ("m", "pi"):
            return name
        raise FormulaError(f"unknown name {name!r}; expected c1, th or m")

    formula = parse_formula("m*c1**2 + sin(th) + pi", resolve=resolve)
    assert formula.names == frozenset({"m", "theta1", "theta"})
    assert formula.functions == frozenset({"cos", "sin"})
    assert same(formula.to_sympy(),
                sympy.Symbol("m") * sympy.cos(theta1) ** 2 + sympy.sin(sympy.Symbol("theta")) + sympy.pi)
    assert seen == ["m", "c1", "th", "pi"]  # never asked about the function 'sin'
    with pytest.raises(FormulaError, match="unknown name 'bogus'") as err:
        parse_formula("m + bogus", resolve=resolve)
    assert err.value.column == 5


def test_resolver_error_keeps_its_own_column():
    def resolve(name: str) -> str:
        raise FormulaError("refused", column=42)

    with pytest.raises(FormulaError) as err:
        parse_formula("x", resolve=resolve)
    assert err.value.column == 42


def test_resolver_constants_are_checked_in_context():
    resolve = {"g": parse_formula("9.81"), "n": parse_formula("100"), "x": "x"}.get
    assert parse_formula("x**g", resolve=resolve).to_sympy() == x ** sympy.Rational(981, 100)
    with pytest.raises(FormulaError, match="exponent 100") as err:
        parse_formula("x + x**n", resolve=resolve)
    assert err.value.column == 6


def test_substitute():
    formula = parse_formula("a*x + b")
    result = formula.substitute({"x": parse_formula("sin(t) - 1")})
    assert result.names == frozenset({"a", "b", "t"})
    assert result.functions == frozenset({"sin"})
    assert same(result.to_sympy(), a * (sympy.sin(t) - 1) + b)
    assert result.evaluate({"a": 2.0, "b": 1.0, "t": 0.0}) == -1.0
    assert str(formula) == "a*x + b"  # unchanged
    with pytest.raises(FormulaError, match="exponent 100"):
        parse_formula("y**n").substitute({"n": parse_formula("100")})

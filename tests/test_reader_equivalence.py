"""The faster reader reads every text exactly as the previous reader did.

The previous tokenizer and parser are kept, unchanged but for their imports, in
``bench/baseline_safeexpr.py`` (the benchmark's baseline). On a generated corpus of valid and
invalid texts (fragments of formulas, hostile characters, numbers at their limits, Craig's
notation resolved against a problem) both readers must give the same program (hence the same
values, printing and sympy form) or the same error message at the same column.
"""

from __future__ import annotations

import importlib.util
import pickle
import random
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from robograde.errors import FormulaError
from robograde.names import NameResolver
from robograde.safeexpr import Limits, parse_formula, parse_matrix
from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parents[1]


def _baseline():
    spec = importlib.util.spec_from_file_location("baseline_safeexpr", ROOT / "bench" / "baseline_safeexpr.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("baseline_safeexpr", module)  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


OLD = _baseline()

FRAGMENTS = [
    "x", "y", "m2", "l1", "theta1", "theta2_dot", "2", "3.5", "1e3", ".5", "5.", "007", "30deg", "deg", "2deg",
    "(", ")", "(", ")", "+", "-", "*", "/", "**", "^", ".*", "./", ".^", " ", " ", "  ", "\t",
    "sin", "cos(", "atan2(", "sqrt(", ",", "[", "]", ";", "=", "'", '"', "θ", "₂", "θ̇", "x₁", "__x", "_a",
    "lambda", "import", "for", ".", "..", "//", "%", "!", "@", ":", "<", ">=", "==", "&", "{", "}",
    "2.5.3", "1e999", "1e-400", "9" * 31, "0." + "1" * 31, "1.000000000000000000000000000001", "pi", "E",
    "Matrix(", "c2", "s12", "q1", "qd1", "sind(", "ln(", "arcsin(", "Sin(", "print", "exit", "\u2212", "\u00d7",
    "\u00b2", "\u2032", "x\u0307", "1e308", "10", "64", "65", "-1", "exp(", "Abs(", "sign(", "2e", "e5",
]


ATOMS = ["x", "y", "m2", "l1", "theta1", "theta2_dot", "2", "3.5", "1e3", ".5", "30deg", "pi", "E", "0", "1", "c2", "q1"]
CALLS = ["sin", "cos", "sqrt", "exp", "Abs", "atan2", "log", "sind", "ln", "f", "Matrix", "print"]
BINARY = ["+", "-", "*", "/", "**", "^", ".*", "./", ".^", " ", " + ", " - ", " * "]


def _formula(rng: random.Random, depth: int = 0) -> str:
    """A formula of the grammar (or nearly: calls of unknown functions, wrong arities)."""
    parts = []
    for i in range(rng.randint(1, 4 if depth < 3 else 1)):
        if i:
            parts.append(rng.choice(BINARY))
        if rng.random() < 0.2:
            parts.append(rng.choice(["-", "+", "- ", "--"]))
        roll = rng.random()
        if roll < 0.6 or depth >= 3:
            parts.append(rng.choice(ATOMS))
        elif roll < 0.8:
            parts.append(f"({_formula(rng, depth + 1)})")
        else:
            args = ", ".join(_formula(rng, depth + 1) for _ in range(rng.choice([1, 1, 1, 2, 0])))
            parts.append(f"{rng.choice(CALLS)}{rng.choice(['', '', ' '])}({args})")
    return "".join(parts)


def _mutated(rng: random.Random, text: str) -> str:
    """A formula with one piece inserted, deleted or replaced (mostly invalid, near valid)."""
    i = rng.randrange(len(text) + 1)
    piece = rng.choice(FRAGMENTS + BINARY + ["(", ")", ",", "[", "]"])
    roll = rng.random()
    if roll < 0.4:
        return text[:i] + piece + text[i:]
    if roll < 0.7:
        return text[:i] + text[i + 1:]
    return text[:i] + piece + text[i + 1:]


def _texts(n: int, seed: int) -> list[str]:
    """A third fragments at random (mostly refused by the tokenizer), a third formulas of the
    grammar, a third those formulas mutated."""
    rng = random.Random(seed)
    out = []
    for _ in range(n // 3):
        out.append("".join(rng.choice(FRAGMENTS) for _ in range(rng.randint(1, 14))))
        out.append(_formula(rng))
        out.append(_mutated(rng, _formula(rng)))
    return out


def _outcome(parse, text, **kwargs):
    try:
        result = parse(text, **kwargs)
    except FormulaError as exc:
        return ("error", exc.message, exc.column)
    except TypeError as exc:
        return ("type", str(exc))
    formulas = [result] if not isinstance(result, list) else [f for row in result for f in row]
    shape = None if not isinstance(result, list) else [len(row) for row in result]
    return ("ok", shape, [(f._code, f.names, f.functions, f.op_count, f.implicit, str(f)) for f in formulas],
            [f._program[1:] for f in formulas], [f._program[0] for f in formulas])


def _same(a, b) -> bool:
    """The same outcome; register templates compared as numbers (nan equal to nan)."""
    if a[0] != "ok" or b[0] != "ok":
        return a == b
    if a[:3] != b[:3] or len(a[3]) != len(b[3]):
        return False
    for (slots_a, steps_a, res_a), (slots_b, steps_b, res_b) in zip(a[3], b[3]):
        if slots_a != slots_b or res_a != res_b or [s[1:] for s in steps_a] != [s[1:] for s in steps_b]:
            return False
        if [s[0].__name__ for s in steps_a] != [s[0].__name__ for s in steps_b]:
            return False
    for ta, tb in zip(a[4], b[4]):
        if len(ta) != len(tb) or any((x is None) != (y is None) for x, y in zip(ta, tb)):
            return False
        if not all(x is None or np.array_equal(x, y, equal_nan=True) for x, y in zip(ta, tb)):
            return False
    return True


CRAIG = ProblemSpec.from_file(ROOT / "problems" / "craig-6.7-planar-rr.yaml")


@pytest.mark.parametrize("implicit, degrees", [(False, False), (True, True), (True, False)])
def test_new_reader_gives_the_old_readers_formula_or_message(implicit, degrees):
    mismatches = []
    for text in _texts(3000, seed=17 + 2 * implicit + degrees):
        for parse_new, parse_old in ((parse_formula, OLD.parse_formula), (parse_matrix, OLD.parse_matrix)):
            new = _outcome(parse_new, text, implicit=implicit, degrees=degrees)
            old = _outcome(parse_old, text, implicit=implicit, degrees=degrees)
            if not _same(new, old):
                mismatches.append((parse_new.__name__, text, new[:3], old[:3]))
    assert not mismatches, mismatches[:5]


def test_new_reader_resolves_names_as_the_old_reader_did():
    """Against a problem's names (q-notation, Craig's c2/s12, case corrections, glued names)."""
    resolver = NameResolver(CRAIG)
    fragments = FRAGMENTS + ["m1", "M2", "l2", "g", "theta1_dot", "thetadot2", "qdd2", "c12", "s1", "m2l1", "w1",
                             "dd2", "ddtheta1", "sintheta2", "Theta1", "θ1", "θ̇2"]
    rng = random.Random(5)
    mismatches = []
    for _ in range(3000):
        text = "".join(rng.choice(fragments) for _ in range(rng.randint(1, 10)))
        if rng.random() < 0.5:  # a formula of the grammar with the problem's names
            text = _formula(rng).replace("x", rng.choice(fragments)).replace("y", rng.choice(fragments))
        hits_new, hits_old = set(), set()
        new = _outcome(parse_formula, text, resolve=lambda n, hits=hits_new: resolver(n, hits), degrees=True, implicit=True)
        old = _outcome(OLD.parse_formula, text, resolve=lambda n, hits=hits_old: resolver(n, hits), degrees=True, implicit=True)
        if not _same(new, old) or hits_new != hits_old:
            mismatches.append((text, new[:3], old[:3], hits_new, hits_old))
    assert not mismatches, mismatches[:5]


def test_new_reader_keeps_the_limits_of_the_old_one():
    """Token counts, lengths, digits, exponents, nesting and number sizes at and beyond their limits."""
    small = Limits(max_chars=60, max_tokens=12, max_depth=4, max_int_digits=6, max_exponent=5)
    texts = ["x+" * 5 + "x", "x+" * 6 + "x", "x+" * 7 + "x", "(" * 4 + "x" + ")" * 4, "(" * 5 + "x" + ")" * 5,
             "sin(" * 5 + "x" + ")" * 5, "x^x^x^x^x", "x^x^x^x^x^x", "1234567", "123456", "0.1234567", "x**6", "x**5",
             "x**-6", "2**5**5", "x" * 61, "1e308*10", "(10**5)**5", "0.000001**5 * 3", "x;", "[1, 2;3, 4]"]
    mismatches = []
    for text in texts:
        for limits in (small, Limits()):
            for parse_new, parse_old in ((parse_formula, OLD.parse_formula), (parse_matrix, OLD.parse_matrix)):
                new = _outcome(parse_new, text, limits=limits, degrees=True, implicit=True)
                old = _outcome(parse_old, text, limits=OLD.Limits(**limits.__dict__), degrees=True, implicit=True)
                if not _same(new, old):
                    mismatches.append((text, limits, new[:3], old[:3]))
    digits = ["(1/3)**64 * (1/7)**64 * " * k + "x" for k in (1, 5, 12, 20)]
    digits += ["1.000000000000000000000000000001**64" + " * 1.000000000000000000000000000003**64" * k for k in (1, 3, 6)]
    for text in digits:
        new, old = _outcome(parse_formula, text), _outcome(OLD.parse_formula, text)
        if not _same(new, old):
            mismatches.append((text, new[:3], old[:3]))
    assert not mismatches, mismatches[:5]


def test_formulas_still_pickle_and_evaluate_as_written():
    f = parse_formula("2 m2 l1 cos(theta2) + 30deg", implicit=True, degrees=True)
    g = pickle.loads(pickle.dumps(f))
    values = {"m2": np.array([1.0, 2.0]), "l1": np.array([0.5, 3.0]), "theta2": np.array([0.0, np.pi])}
    want = 2 * values["m2"] * values["l1"] * np.cos(values["theta2"]) + np.pi / 6
    assert np.allclose(g.evaluate(values), want) and str(g) == str(f) == "2*m2*l1*cos(theta2) + 30*pi/180"


def test_names_standing_for_formulas_splice_as_they_did():
    """A resolver may answer a Formula (Craig's c12 is cos(theta1 + theta2)) or a constant: a
    spliced sum or product joins the chain around it exactly as before."""
    meanings = {"s": parse_formula("a + b"), "p": parse_formula("a*b"), "d": parse_formula("a - b/c"),
                "c": parse_formula("cos(x)"), "k": "pi", "z": "E", "n": parse_formula("-a")}
    rng = random.Random(11)
    atoms = [*meanings, "x", "y", "2"]
    texts = ["s + x", "x + s", "p*x", "x*p*y", "2 s", "-s", "s^2", "c*c", "k/2", "x - s - p", "p/p", "(s)(s)", "n*n"]
    texts += ["".join(rng.choice(atoms + BINARY) for _ in range(rng.randint(1, 9))) for _ in range(1500)]
    mismatches = []
    for text in texts:
        new = _outcome(parse_formula, text, resolve=lambda n: meanings.get(n, n), implicit=True)
        old = _outcome(OLD.parse_formula, text, resolve=lambda n: meanings.get(n, n), implicit=True)
        if not _same(new, old):
            mismatches.append((text, new[:3], old[:3]))
    assert not mismatches, mismatches[:5]


@pytest.mark.parametrize("module", ["tokens.py", "program.py", "fastread.py"])
def test_the_readers_new_modules_never_evaluate_either(module):
    """What tests/test_safeexpr.py asks of safeexpr.py holds for the modules it was split into."""
    source = (ROOT / "cli" / "robograde" / module).read_text()
    assert not re.search(r"(?<![\w.])(eval|exec|compile|__import__)\s*\(", source)
    assert not re.search(r"sympify|parse_expr|lambdify|\bast\b|getattr", source)


def test_names_told_in_advance_read_as_when_the_resolver_is_asked():
    """A NameResolver tells the parser the meanings of names it resolved before (no case
    correction): each entry reads as with a fresh resolver that is asked about every name."""
    problem = ProblemSpec.from_file(ROOT / "problems" / "craig-6.7-planar-rr.yaml")
    warm = NameResolver(problem)
    texts = ["m2*l1*l2*c2 + m2 L2^2", "c12*g m2 l2 + thetadot1^2", "qd1 qd2 s2 m2 l1 l2", "M2*l1 + c1", "2(m1 + m2) l1^2"]
    for text in texts * 2:
        fresh, hits_fresh, hits_warm = NameResolver(problem), set(), set()
        a = fresh.parse(text, hits_fresh)
        warm._memo.clear()  # the parse memo aside: only the names are remembered
        b = warm.parse(text, hits_warm)
        assert (a._code, a.implicit, str(a)) == (b._code, b.implicit, str(b))
        assert hits_fresh == hits_warm


def test_constants_fold_to_the_float_numpy_computes_and_refuse_overflow_alike():
    """A constant folded by plain float arithmetic is numpy's float64 result under errstate(over='raise')."""
    from robograde.program import _fold, _Overflow

    def numpy_fold(func, a, b):
        try:
            with np.errstate(over="raise", divide="ignore", invalid="ignore"):
                return func(a, b)
        except FloatingPointError:
            return "overflow"

    rng = random.Random(7)
    values = [0.0, -0.0, 1.0, -1.5, 1e308, -1e308, 1.7e308, 5e-324, np.inf, -np.inf, np.nan, 0.1, 2 / 3, 1e-300]
    values += [rng.uniform(-1e3, 1e3) for _ in range(8)]
    for func in (np.add, np.subtract, np.multiply, np.divide):
        for a in values:
            for b in values:
                x, y = np.float64(a), np.float64(b)
                want = numpy_fold(func, x, y)
                try:
                    got = _fold(func, x, y)
                except _Overflow:
                    got = "overflow"
                if isinstance(want, str) or isinstance(got, str):
                    assert got == want, (func, a, b)
                else:
                    assert type(got) is type(want) and np.signbit(got) == np.signbit(want), (func, a, b)
                    assert got == want or (np.isnan(got) and np.isnan(want)), (func, a, b)


def _sympy_agrees(answer, reference, symbols, values, points, scale, rtol):
    """The 40-digit test as sympy alone decides it (tests/helpers.recheck_oracle)."""
    from helpers import recheck_oracle
    from robograde.recheck import MAX_POINTS

    return recheck_oracle(answer, reference, symbols, values, points, scale, rtol, MAX_POINTS)


def test_the_compiled_40_digit_recheck_decides_as_sympys_evaluation():
    """The 40-digit recheck runs compiled programs, but its outcome (agree, differ, no evidence) is
    the one sympy's own 40-digit evaluation gives, for answers given as formulas or as sympy
    expressions: near cancellations of every size, poles, branch points, undefined points."""
    import sympy as sp
    from robograde.recheck import agrees_precisely

    x, y, z = sp.symbols("x y z", real=True)
    symbols = {"x": x, "y": y, "z": z}
    rng = np.random.default_rng(3)
    values = {"x": rng.uniform(-3, 3, 16), "y": rng.uniform(-3, 3, 16), "z": rng.uniform(0.1, 2, 16)}
    values["x"][3], values["y"][4], values["x"][6], values["y"][7] = 0.0, 1.0, 1.0, 0.0
    values["x"][5] = values["y"][5]
    references = ["x*y + z", "cos(x + y)*z^3", "9.81*z*cos(x)", "30deg*x", "1/(x - y)", "sqrt(x)", "log(Abs(x))",
                  "asin(y/3)", "atan2(y, x)", "sec(x) - cot(z)", "x^-2", "z^y*E^x*pi", "sign(x)*sinh(z)"]
    wraps = ["{e}", "{e} + 1e12*(sin(x)^2 + cos(x)^2 - 1)", "{e} + 10^40*(sin(y)^2 + cos(y)^2 - 1)",
             "({e})*(1 + 1e-15)", "({e})*(1 + 1e-22)", "-({e})", "{e} + x - x*(1 + 1e-30)",
             "{e} + sqrt(sin(x)^2 + cos(x)^2 - 1)", "({e})*x/x", "(({e})^3)^(1/3)", "({e}) + (x + 1e30) - 1e30"]
    checked = 0
    for ref_text in references:
        reference = parse_formula(ref_text, degrees=True).to_sympy(symbols)
        for wrap in wraps:
            formula = parse_formula(wrap.format(e=ref_text), degrees=True)
            answer = formula.to_sympy(symbols)
            for rtol in (1e-12, 1e-20):
                for start in (0, 4, 8):
                    points = list(range(start, start + 8))
                    want = _sympy_agrees(answer, reference, symbols, values, points, 1.0, rtol)
                    for given in (formula, answer):
                        got = agrees_precisely(given, reference, symbols, values, points, 1.0,
                                               answer_ops=1, reference_ops=1, rtol=rtol)
                        assert got == want, (wrap.format(e=ref_text), rtol, points, type(given).__name__)
                        checked += 1
    assert checked == len(references) * len(wraps) * 12

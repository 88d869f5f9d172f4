"""The fast path of parse_formula (robograde.fastread) reads every text as the general reader does.

The general reader is the tokenizer and the shunting-yard parser of robograde.safeexpr followed
by the checked compilation of robograde.program (``Formula(code, limits)``). For every text
``parse_formula`` must give the general reader's formula (the same postfix program, compiled
program, names, functions, operation count, implicit flag and printed text) or the general
reader's error, and ask the resolver what the general reader asks.
"""

from __future__ import annotations

import pickle
import random

import numpy as np
import pytest
from robograde import fastread
from robograde.errors import FormulaError
from robograde.safeexpr import (
    _NAME_TABLES,
    Formula,
    Limits,
    _parse,
    meaning,
    parse_formula,
)
from robograde.tokens import tokenize

ATOMS = ["x", "y", "m2", "l1", "theta1", "theta2_dot", "2", "3.5", "1e3", ".5", "5.", "007", "30deg", "pi", "E",
         "0", "1", "c2", "q1", "2.5e-3", "1E+2", "x1_y", "Matrix"]
ODD_ATOMS = ["_x", "a__b", "print", "lambda", "deg", "sin", "9" * 31, "1e999", "2deg"]
CALLS = ["sin", "cos", "sqrt", "exp", "Abs", "atan2", "log", "tan"]
ODD_CALLS = ["sind", "ln", "f", "Matrix", "print", "deg", "Sin"]
BINARY = ["+", "-", "*", "/", "**", "^", ".*", "./", ".^", " ", " + ", " - ", " * ", " ** ", "  ", "\t", "*\n"]
NOISE = ["(", ")", ",", "[", "]", ";", "=", "==", "//", "'", "%", "@", ".", "..", " (", "( ", "θ", "\u2212", "!", "<="]


def _formula(rng: random.Random, depth: int = 0) -> str:
    parts = []
    for i in range(rng.randint(1, 4 if depth < 3 else 1)):
        if i:
            parts.append(rng.choice(BINARY))
        if rng.random() < 0.2:
            parts.append(rng.choice(["-", "+", "- ", "--", "-+"]))
        roll = rng.random()
        if roll < 0.55 or depth >= 3:
            parts.append(rng.choice(ATOMS if rng.random() < 0.95 else ODD_ATOMS))
        elif roll < 0.75:
            parts.append(f"({_formula(rng, depth + 1)})")
        else:
            args = ", ".join(_formula(rng, depth + 1) for _ in range(rng.choice([1, 1, 1, 2, 0])))
            name = rng.choice(CALLS if rng.random() < 0.9 else ODD_CALLS)
            parts.append(f"{name}{rng.choice(['', '', ' ', '  '])}({args})")
    return "".join(parts)


def _texts(n: int, seed: int) -> list[str]:
    """Formulas of the grammar (and near it), and the same with a piece inserted or deleted."""
    rng = random.Random(seed)
    out = []
    for _ in range(n // 2):
        text = _formula(rng)
        out.append(text)
        i = rng.randrange(len(text) + 1)
        if rng.random() < 0.5:
            out.append(text[:i] + rng.choice(NOISE + BINARY + ATOMS + ODD_ATOMS) + text[i:])
        else:
            out.append(text[:i] + text[i + 1:])
    return out


DEFAULT = Limits()


def _general(text, *, resolve=None, limits=DEFAULT, degrees=False, implicit=False):
    """What the general reader makes of a text (parse_formula without its fast path)."""
    tokens = tokenize(text, limits, degrees)
    code, used = _parse(tokens, 0, len(tokens) - 1, resolve, limits, implicit, degrees)
    return Formula(code, limits, used)


def _outcome(parse, text, **kwargs):
    try:
        f = parse(text, **kwargs)
    except FormulaError as exc:
        return ("error", exc.message, exc.column)
    except TypeError as exc:
        return ("type", str(exc))
    regs, slots, steps, result = f._program
    template = tuple((type(r).__name__, None if r is None else float(r)) for r in regs)
    return ("ok", type(f), f._code, f.names, f.functions, f.op_count, f.implicit, str(f), slots,
            tuple((s[0].__name__, *s[1:]) for s in steps), result, template)


def _same(a, b) -> bool:
    """Equal outcomes, nan registers equal to nan."""
    if a[0] != "ok" or b[0] != "ok":
        return a == b
    return a[:-1] == b[:-1] and all(
        x == y or (x[1] is not None and y[1] is not None and np.isnan(x[1]) and np.isnan(y[1]))
        for x, y in zip(a[-1], b[-1])) and len(a[-1]) == len(b[-1])


def _fast_reads(text, **kwargs) -> bool:
    """Whether the fast path reads the text itself (rather than leaving it to the general reader)."""
    return fastread.read(text, kwargs.get("resolve"), kwargs.get("limits", Limits()), kwargs.get("implicit", False),
                         kwargs.get("degrees", False), None, meaning, _NAME_TABLES) is not None


@pytest.mark.parametrize("implicit, degrees", [(False, False), (True, True), (True, False), (False, True)])
def test_parse_formula_gives_the_general_readers_formula_or_message(implicit, degrees):
    mismatches, fast = [], 0
    texts = _texts(3000, seed=3 + 2 * implicit + degrees)
    for text in texts:
        got = _outcome(parse_formula, text, implicit=implicit, degrees=degrees)
        want = _outcome(_general, text, implicit=implicit, degrees=degrees)
        if not _same(got, want):
            mismatches.append((text, got[:3], want[:3]))
        fast += _fast_reads(text, implicit=implicit, degrees=degrees)
    assert not mismatches, mismatches[:5]
    assert fast > len(texts) // 5  # the comparison is of the fast path, not only of its fallback


def test_the_fast_path_gives_up_on_every_text_the_general_reader_refuses():
    """Refused texts are left to the general reader, so every message is its own."""
    refused = []
    for text in _texts(3000, seed=41):
        for implicit in (False, True):
            if _outcome(_general, text, implicit=implicit, degrees=True)[0] != "ok":
                refused.append((text, implicit))
                assert not _fast_reads(text, implicit=implicit, degrees=True), text
    assert len(refused) > 500


def test_names_are_resolved_as_the_general_reader_resolves_them():
    """A resolver answering symbol names (renamed or not), constants, formulas to splice (Craig's
    c12 is cos(theta1 + theta2)), formulas ending in a chain, wrong answers and refusals; it is asked
    the same names in the same order."""
    answers = {"c12": parse_formula("cos(theta1 + theta2)"), "s2": parse_formula("sin(theta2)"),
               "k": "pi", "z": "E", "M2": "m2", "sq": parse_formula("x^2"), "h": parse_formula("1/2"),
               "s": parse_formula("a + b"), "p": parse_formula("a*b"), "n": parse_formula("-a"),
               "w": parse_formula("2^(1/2)*x"), "bad": "no good", "num": 7}

    def resolver(asked):
        def resolve(name):
            asked.append(name)
            if name == "nope":
                raise FormulaError("'nope' is not a symbol of this problem")
            return answers.get(name, name)
        return resolve

    rng = random.Random(13)
    atoms = [*answers, "nope", "x", "m2", "2", "theta1"]
    texts = [f"{a}{op}{b}" for a in atoms for b in atoms for op in ("*", " + ", "^", " ")]
    texts += ["".join(rng.choice(atoms + BINARY + ["(", ")"]) for _ in range(rng.randint(1, 9))) for _ in range(2000)]
    mismatches, fast = [], 0
    for text in texts:
        asked_new, asked_old = [], []
        got = _outcome(parse_formula, text, resolve=resolver(asked_new), implicit=True)
        want = _outcome(_general, text, resolve=resolver(asked_old), implicit=True)
        if not _same(got, want):
            mismatches.append((text, got[:3], want[:3]))
        if _fast_reads(text, resolve=resolver([]), implicit=True):
            fast += 1
            if asked_new != asked_old:
                mismatches.append((text, asked_new, asked_old))
        elif set(asked_new) != set(asked_old):
            mismatches.append((text, asked_new, asked_old))
    assert not mismatches, mismatches[:5]
    assert fast > len(texts) // 8  # the comparison is of the fast path, not only of its fallback


def test_known_meanings_read_as_when_the_resolver_is_asked():
    """``meanings`` (the instructions a resolver's answers stand for) replaces asking it."""
    answers = {"c2": parse_formula("cos(theta2)"), "k": "pi", "M2": "m2", "s": parse_formula("a + b")}
    known = {name: meaning(value, name) for name, value in answers.items()}
    texts = ["m2 l1 c2 + k", "M2*c2^2 - c2/k", "2(c2 + M2) s", "c2 (c2 + k)", "c2(c2)", "-c2**2*k*M2*x", "s*s + 1"]
    fast = 0
    for text in texts:
        asked: list[str] = []
        resolve = lambda n, asked=asked: asked.append(n) or answers.get(n, n)
        got = _outcome(parse_formula, text, resolve=resolve, implicit=True, meanings=known)
        want = _outcome(_general, text, resolve=lambda n: answers.get(n, n), implicit=True)
        assert _same(got, want), (text, got[:3], want[:3])
        if fastread.read(text, resolve, Limits(), True, False, known, meaning, _NAME_TABLES) is not None:
            fast += 1
            assert not set(asked) & set(known), (text, asked)
    assert fast >= 4


def test_limits_and_number_sizes_are_kept_as_the_general_reader_keeps_them():
    """Text length, token count, nesting, digits, exponents, float range and the size of the
    numbers sympy would build, each at and beyond its limit, with small and default limits."""
    small = Limits(max_chars=60, max_tokens=12, max_depth=4, max_int_digits=6, max_exponent=5)
    texts = ["x+" * 5 + "x", "x+" * 6 + "x", "(" * 4 + "x" + ")" * 4, "(" * 5 + "x" + ")" * 5, "sin(" * 5 + "x" + ")" * 5,
             "x^x^x^x^x", "x^x^x^x^x^x", "1234567", "123456", "0.1234567", "x**6", "x**5", "x**-6", "2**5**5",
             "x" * 61, "1e308*10", "1e308 + 1e308", "-1e308 - 1e308", "(10**5)**5", "0.000001**5 * 3", "x**(1/0)",
             "x**(0/0)", "2**0.5", "x^(2^3)", "(1/3)**64 * (1/7)**64 * x", "1.000000000000000000000000000001**64",
             " + ".join(f"({k} + x)*(y + {k})" for k in range(1, 12)), "(((1 + x)*2 + 3)*4 + 5)*6 + 7",
             "*".join(["(x + 1)"] * 14) + " + 123456789", "30deg^3", "sqrt(2)^2", "atan2(1, 0)*2"]
    texts += [("(1/3)**64 * (1/7)**64 * " * k) + "x" for k in (1, 5, 12, 20)]
    mismatches = []
    for text in texts:
        for limits in (small, Limits()):
            for implicit in (False, True):
                got = _outcome(parse_formula, text, limits=limits, degrees=True, implicit=implicit)
                want = _outcome(_general, text, limits=limits, degrees=True, implicit=implicit)
                if not _same(got, want):
                    mismatches.append((text, limits.max_depth, got[:3], want[:3]))
    assert not mismatches, mismatches[:5]


def test_more_distinct_pieces_than_the_memo_holds_still_read_right():
    texts = [f"a{k}*b{k % 7} + {k}.5*c{k}" for k in range(6000)]
    for text in texts[::7] + texts[-50:]:
        assert _same(_outcome(parse_formula, text), _outcome(_general, text)), text
    for text in texts:
        parse_formula(text)
    assert _same(_outcome(parse_formula, texts[0]), _outcome(_general, texts[0]))


def test_a_formula_read_on_the_fast_path_is_a_plain_immutable_formula():
    f = parse_formula("2 m2 l1 cos(theta2) + 30deg", implicit=True, degrees=True)
    assert _fast_reads("2 m2 l1 cos(theta2) + 30deg", implicit=True, degrees=True)
    assert type(f) is Formula and isinstance(f, Formula)
    with pytest.raises(AttributeError):
        f.names = frozenset()
    g = pickle.loads(pickle.dumps(f))
    assert _same(_outcome(lambda text: g, ""), _outcome(lambda text: f, ""))
    values = {"m2": np.array([1.0, 2.0]), "l1": np.array([0.5, 3.0]), "theta2": np.array([0.0, np.pi])}
    assert np.allclose(f.evaluate(values), 2 * values["m2"] * values["l1"] * np.cos(values["theta2"]) + np.pi / 6)
    assert str(f) == "2*m2*l1*cos(theta2) + 30*pi/180"

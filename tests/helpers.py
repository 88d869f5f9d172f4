"""Test helpers: exact identity checks, random evaluation points, work counted in calls, LaTeX entries read."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from robograde.engine import is_zero
from robograde.errors import FormulaError
from robograde.names import NameResolver
from robograde.spec import ProblemSpec
from robograde.texinput import read_latex_entry

PROBLEMS = Path(__file__).resolve().parent.parent / "problems"


def assert_identical(actual, expected, what: str = "matrix") -> None:
    """Every entry of actual - expected is identically zero (exact trigonometric normal form)."""
    actual, expected = sp.Matrix(actual), sp.Matrix(expected)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    for idx in range(len(actual)):
        diff = actual[idx] - expected[idx]
        assert is_zero(diff, budget=None) is True, f"{what}[{idx}]: {actual[idx]} != {expected[idx]}"


def random_point(robot, rng: np.random.Generator) -> dict:
    """Values for every symbol of ``robot``: parameters in their ranges, angles, rates, accelerations."""
    point = {}
    for p in robot.parameters:
        lo, hi = p.sample_range()
        point[p.symbol] = float(rng.uniform(lo, hi))
    for j in robot.joints:
        point[j.q] = float(rng.uniform(-np.pi, np.pi))
        point[j.qd] = float(rng.uniform(-2, 2))
        point[j.qdd] = float(rng.uniform(-2, 2))
    return point


def numeric(matrix, point) -> np.ndarray:
    """Evaluate a sympy matrix at a point to a float array."""
    return np.array(sp.Matrix(matrix).xreplace({k: sp.Float(v, 30) for k, v in point.items()}).evalf(30), dtype=float)


def output_files(out: Path) -> dict[str, bytes]:
    """Every file of an output folder by its path inside it (to compare two runs byte for byte)."""
    found = {}
    for root, _, names in os.walk(out):
        for name in names:
            path = Path(root) / name
            found[path.relative_to(out).as_posix()] = path.read_bytes()
    return found


class TooMuchWork(BaseException):
    """Raised inside the call measured by :func:`calls_and_depth` once it passes ``max_calls``
    (a BaseException, so that the code under test cannot catch it with ``except Exception``)."""


@dataclass(frozen=True)
class Work:
    """What one call did, counted rather than timed: the same on any machine and under any load.

    ``outcome`` is the return value, or the exception raised (a :class:`TooMuchWork` when the
    count passed its cap); ``calls`` counts every Python and C function called on the way;
    ``depth`` is the deepest nesting of Python calls below the caller (1 for a function that
    calls no Python function; a recursive descent through n nested brackets reaches at least n).
    Work done inside one C call (a big-integer power, a string copy) is not seen: this counts
    algorithms written in Python, and complements the size limits that bound the C calls.
    """

    outcome: object
    calls: int
    depth: int

    @property
    def error(self) -> BaseException | None:
        return self.outcome if isinstance(self.outcome, BaseException) else None


def calls_and_depth(fn, *args, max_calls: int | None = None, **kwargs) -> Work:
    """Call ``fn(*args, **kwargs)`` under ``sys.setprofile``, counting calls and the deepest nesting.

    An exception becomes the outcome, except a failed assertion inside ``fn`` (a booby trap that
    went off), which is re-raised. With ``max_calls`` the call is stopped once it makes more
    calls than that (so a test of a linear bound fails quickly on a quadratic algorithm instead
    of running it to the end under the profiler). A profiler installed before (coverage's, say)
    is put back afterwards.
    """
    calls = depth = deepest = 0

    def profile(frame, event, arg):
        nonlocal calls, depth, deepest
        if event == "call":
            calls += 1
            depth += 1
            if depth > deepest:
                deepest = depth
        elif event == "return":
            depth -= 1
        elif event == "c_call":
            calls += 1
        else:
            return
        if max_calls is not None and calls > max_calls:
            raise TooMuchWork(f"more than {max_calls:,} calls")

    outer = sys.getprofile()
    sys.setprofile(profile)
    try:
        outcome = fn(*args, **kwargs)
    except AssertionError:
        raise
    except (Exception, TooMuchWork) as exc:  # noqa: BLE001 - the caller looks at what was raised
        outcome = exc
    finally:
        sys.setprofile(outer)
    return Work(outcome, calls, deepest)


def linear_work(fn, small_input, large_input, *, per_char: int = 100, ratio: float = 6.0) -> Work:
    """``fn`` run on two inputs, the large one 4 times the small one: the large run's Work, after
    asserting that both succeed and the large one makes at most ``ratio`` times the small one's calls
    (linear work makes about 4 times as many, a quadratic step 16 times). The small run is stopped past
    ``per_char`` calls a character and the large one past ``ratio`` times the small one's, so a
    quadratic step fails fast instead of running for minutes under the profiler."""
    small = calls_and_depth(fn, small_input, max_calls=per_char * len(small_input))
    assert small.error is None, small.error
    large = calls_and_depth(fn, large_input, max_calls=int(ratio * small.calls))
    assert large.calls <= ratio * small.calls, (small.calls, large.calls)
    assert large.error is None, large.error
    return large


@cache
def problem_resolver(problem_id: str = "craig-6.7-planar-rr") -> NameResolver:
    """The names of a bundled problem, as a submission's entries are read against them."""
    return NameResolver(ProblemSpec.from_file(PROBLEMS / f"{problem_id}.yaml"))


def read_latex(text: str, names: NameResolver | None = None):
    """One LaTeX answer entry read against ``names`` (default: Craig 6.7's)."""
    return read_latex_entry(text, names or problem_resolver(), set())


def refused_latex(text: str, names: NameResolver | None = None) -> FormulaError:
    """The refusal of a LaTeX answer entry (the test fails if it is read)."""
    with pytest.raises(FormulaError) as err:
        read_latex(text, names)
    return err.value


def sympy_value(expr, point, digits: int = 40):
    """sympy's value of ``expr`` at ``point`` (to ``digits`` digits) as a complex number, or None when it has none."""
    try:
        v = sp.N(expr.xreplace(point), digits)
    except (TypeError, ValueError, ZeroDivisionError, ArithmeticError):
        return None
    if not v.is_number or v.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        return None
    try:
        return complex(v)
    except (TypeError, ValueError):
        return None


def recheck_oracle(answer, reference, symbols, values, points, scale, rtol, max_points: int):
    """The 40-digit recheck's contract, by sympy alone, written out for tests: at each of the first
    ``max_points`` points in turn, None when either side has no real value; "cancels" when a side's
    values at 40 and at 80 digits differ by more than a quarter of the threshold
    rtol*max(scale, |b|, 1) (the numbers cannot be trusted); False when they differ by more than
    the threshold; True when no point says otherwise."""
    names = {s.name for s in answer.free_symbols | reference.free_symbols}
    for i in list(points)[:max_points]:
        found = []
        for digits in (40, 80):
            point = {symbols[n]: sp.Float(repr(float(values[n][i])), digits) for n in names if n in symbols and n in values}
            a, b = sympy_value(answer, point, digits), sympy_value(reference, point, digits)
            if a is None or b is None or abs(a.imag) > 1e-30 or abs(b.imag) > 1e-30:
                return None
            found.append((a.real, b.real))
        (a40, b40), (a, b) = found
        threshold = rtol * max(scale, abs(b), 1.0)
        if abs(a40 - a) > threshold / 4 or abs(b40 - b) > threshold / 4:
            return "cancels"
        if abs(a - b) > threshold:
            return False
    return True

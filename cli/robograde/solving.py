"""Solve a problem for its answer key, optionally at given values (``robograde solve``).

:func:`solve` returns a :class:`Solution`: every asked question's reference
answer, simplified for reading within deterministic work budgets (the same
key on every machine), with ``at`` values substituted. When every symbol of a
dynamics answer (M, V, G, tau) has a value, that answer is computed by the
numeric path (:mod:`robograde.engine.numeric`) instead of by substituting
into symbolic expressions. Numbers are cleaned for reading: floating-point
noise far below an answer's scale is 0, symmetric matrices are symmetric to
the last digit, and the decimals the problem and the values were written with
are recorded so that they print as written (9.81, not 981/100).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import sympy as sp
import yaml

from .engine import answer_key
from .engine.answers import SYMMETRIC_ASKS, combination_angles
from .engine.numeric import compile_robot
from .engine.numeric_kinematics import KINEMATIC_ASKS, needed_symbols, numeric_answer
from .engine.readable_dynamics import readable_dynamics
from .engine.simplify import symmetric_from_upper, tidy_matrix
from .limits import time_budget

#: Seconds allowed to solve one question (a huge symbolic inverse must not hang the command).
REFERENCE_BUDGET = 300.0
from .errors import EngineError, FormulaError, SpecError
from .safeexpr import parse_formula
from .spec import ProblemSpec, nearest

__all__ = ["Solution", "Values", "evaluated", "solve", "parse_values", "written_decimals"]

_NUMERIC_ASKS = ("mass_matrix", "velocity_terms", "gravity_terms", "joint_torques")
#: Readable dynamics keys from one shared M, V, G (False: each question derived and simplified alone, as before).
READABLE_PARTS = True

#: Floating-point results smaller than this fraction of their scale (the largest magnitude in the
#: same answer, or in the key's other numeric answers) are rounding noise and print as 0.
NOISE = 1e-12

_DECIMAL = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")


@dataclass(frozen=True)
class Solution:
    """The answers to some questions of a problem, in question order.

    ``decimals``: the exact values of the decimals written in the problem file and the ``at``
    values (981/100 for 9.81), which the report prints as written. ``notes``: where the
    wall-clock safety net stopped a simplification (normally none).
    """

    problem: ProblemSpec
    answers: tuple[tuple[str, sp.ImmutableMatrix], ...]
    values: tuple[tuple[str, sp.Expr], ...] = ()
    decimals: frozenset = frozenset()
    notes: tuple[str, ...] = ()


def written_decimals(problem: ProblemSpec, values: Mapping[str, sp.Expr] = ()) -> frozenset:
    """The decimals written in the problem's robot (9.81, 0.4318) and in ``values``, as exact rationals.

    Read from the problem's own data (:attr:`ProblemSpec.document`), so that a student's version of
    a varied problem (``l1: 0.55`` substituted for ``l1``) counts the decimals it was given.

    Only the parts that make the answers count: joints, links, gravity, tool and trajectory (a
    title's "Example 6.7" or a parameter's sampling range does not make a symbolic key decimal).
    """
    out: set = set()
    data = problem.document  # the data this problem was read from (a student's version: its own numbers)
    if not isinstance(data, dict) and problem.source:
        try:
            data = yaml.safe_load(Path(problem.source).read_text(encoding="utf-8", errors="replace"))
        except (OSError, yaml.YAMLError):
            data = None

    def walk(node) -> None:
        if isinstance(node, bool) or node is None:
            return
        if isinstance(node, float):
            if math.isfinite(node):
                out.add(abs(sp.Rational(repr(node))))
        elif isinstance(node, str):
            for match in _DECIMAL.finditer(node):
                try:
                    out.add(abs(sp.Rational(match.group().lstrip("+"))))
                except (TypeError, ValueError):
                    continue
        elif isinstance(node, dict):
            for value in node.values():
                walk(value)
        elif isinstance(node, (list, tuple)):
            for value in node:
                walk(value)

    if isinstance(data, dict):
        for key in ("joints", "links", "gravity", "tool", "trajectory"):
            walk(data.get(key))
    out |= set(getattr(values, "decimals", ()))
    return frozenset(r for r in out if not r.is_Integer)


class Values(dict):
    """``NAME -> value`` as :func:`parse_values` read them; ``decimals``: the decimals written in them."""

    decimals: frozenset = frozenset()


def denoised(matrix: sp.MatrixBase, scale: float = 0.0) -> sp.ImmutableMatrix:
    """Floats below :data:`NOISE` times the scale (the largest magnitude here, or ``scale``) as exact 0."""
    floats = [abs(float(e)) for e in matrix if e.is_Float and e.is_finite]
    top = max(floats + [scale], default=0.0)
    if top == 0:
        return sp.ImmutableMatrix(matrix)
    return sp.ImmutableMatrix(matrix.shape[0], matrix.shape[1],
                              [sp.Integer(0) if e.is_Float and abs(float(e)) <= NOISE * top else e for e in matrix])


def parse_values(problem: ProblemSpec, assignments: Mapping[str, str]) -> dict[str, sp.Expr]:
    """Read ``NAME=VALUE`` assignments: VALUE is a number or an expression of constants (``pi/2``, ``90deg``).

    The result is a :class:`Values` dict that also remembers the decimals written (9.81), for printing.
    """
    symbols = problem.robot.symbols()
    prescribed = {s.name for s in problem.robot.trajectory_substitution()}
    out = Values()
    written = set()
    for text in assignments.values():
        for match in _DECIMAL.finditer(text):
            try:
                written.add(abs(sp.Rational(match.group().lstrip("+"))))
            except (TypeError, ValueError):
                continue
    out.decimals = frozenset(written)
    for name, text in assignments.items():
        if name not in symbols:
            hint = nearest(name, symbols)
            raise SpecError.at(
                problem.source,
                ("--at", name),
                f"not a symbol of this problem{f'; did you mean {hint!r}' if hint else ''}; "
                f"known: {', '.join(sorted(symbols))}",
            )
        try:
            formula = parse_formula(text, degrees=True)
        except FormulaError as exc:
            raise SpecError.at(problem.source, ("--at", name), f"expected a number or expression: {exc}") from None
        unknown = formula.names - set(symbols)
        if unknown:
            raise SpecError.at(problem.source, ("--at", name), f"unknown names in the value: {', '.join(sorted(unknown))}")
        value = formula.to_sympy(symbols)
        if formula.is_constant() and not (value.is_finite and value.is_real):
            raise SpecError.at(problem.source, ("--at", name), f"expected a finite real number, got {text!r} = {value}")
        if name in prescribed:
            raise SpecError.at(problem.source, ("--at", name), f"{name} follows the prescribed trajectory; give a value of t instead")
        out[name] = value
    return out


def _undefined_at(robot, q, given: dict) -> EngineError:
    """The error for a kinematic or Cartesian question undefined at the given values: located in the
    problem file (its rows) when it is undefined at 8 other joint configurations too (seeded, the same
    every time; the Jacobian then very likely never has full rank), else a singular configuration."""
    from .engine.answers import QuestionError

    rng = np.random.default_rng(0)
    for _ in range(8):
        moved = dict(given)
        for j in robot.joints:
            moved[j.variable] = float(rng.uniform(-math.pi, math.pi)) if j.is_revolute else float(rng.uniform(0.1, 1.0))
        try:
            numeric_answer(robot, q, moved)
            break
        except EngineError:
            continue
    else:
        return QuestionError(q.index, "rows" if q.rows is not None else "ask",
                             f"question {q.id} ({q.ask}) is undefined at these values and at 8 other joint "
                             "configurations: the rows chosen very likely never have full rank; choose other rows")
    return EngineError(f"question {q.id} is undefined at these values (a singular configuration?)")


def solve(
    problem: ProblemSpec,
    question_ids: list[str] | None = None,
    at: Mapping[str, sp.Expr] | None = None,
    budget: float | None = None,
) -> Solution:
    """The answer key of ``problem`` (some or all questions), with ``at`` substituted.

    Simplification is bounded by work (:data:`~robograde.engine.simplify.TIDY_WORK` per entry);
    ``budget`` is only the wall-clock safety net per entry in seconds (default
    :data:`~robograde.engine.simplify.SAFETY_SECONDS`). Should it fire, the entry stays exact
    and :attr:`Solution.notes` says so.
    """
    written = written_decimals(problem, at or {})
    at = dict(at or {})
    robot = problem.robot
    symbols = robot.symbols()
    questions = [problem.question(q) for q in question_ids] if question_ids else list(problem.questions)
    subs = {symbols[name]: value for name, value in at.items()}
    # values may refer to each other (l1=l2 with l2=1): substitute until nothing changes
    for _ in range(len(subs)):
        resolved = {k: v.xreplace(subs) for k, v in subs.items()}
        if resolved == subs:
            break
        subs = resolved
    cyclic = [k.name for k, v in subs.items() if k in v.free_symbols]
    if cyclic:
        raise SpecError.at(problem.source, ("--at", cyclic[0]), "the values refer to each other in a circle")
    numeric_values = {k: v for k, v in subs.items() if not v.free_symbols}
    answers = []
    notes: list[str] = []
    numeric_robot = None
    rates = robot.qd + robot.qdd
    angles = combination_angles(robot)
    for q in questions:
        symmetric = q.ask in SYMMETRIC_ASKS
        if q.at is None and q.ask in _NUMERIC_ASKS and not robot.trajectory and _needed(robot, q.ask) <= numeric_values.keys():
            if numeric_robot is None:
                numeric_robot = compile_robot(robot, {s.name: float(v) for s, v in numeric_values.items()})
            answer = _numeric_answer(numeric_robot, robot, q.ask, numeric_values)
            answers.append((q.id, symmetric_from_upper(answer) if symmetric else answer))
            continue
        if q.at is None and q.ask in KINEMATIC_ASKS and not robot.trajectory and needed_symbols(robot, q) <= numeric_values.keys():
            # every value given: kinematic and Cartesian answers by numpy (engine.numeric_kinematics)
            given = {s.name: float(v) for s, v in numeric_values.items()}
            try:
                result = numeric_answer(robot, q, given)
            except EngineError:
                raise _undefined_at(robot, q, given) from None
            if result is not None:
                answer = sp.ImmutableMatrix(result.shape[0], result.shape[1], [_shown(x) for x in result.ravel()])
                answers.append((q.id, symmetric_from_upper(answer) if symmetric else answer))
                continue
        if not subs and q.at is None and q.ask in _NUMERIC_ASKS and not robot.trajectory and READABLE_PARTS:
            # one readable M, V, G per robot, and tau = M qdd + V + G from them (engine.readable_dynamics)
            with time_budget(REFERENCE_BUDGET, f"solving question {q.id}"):
                answer, answer_notes = readable_dynamics(robot, q.ask, angles, budget)
            notes += answer_notes
            answers.append((q.id, answer))
            continue
        with time_budget(REFERENCE_BUDGET, f"solving question {q.id}"):
            # substituting first keeps most expressions small; the Cartesian ones are built compactly first
            compact = not subs or q.ask.startswith("cartesian_")
            key = answer_key(problem, [q.id], budget=budget, simplify=compact)
            exact = key[q.id]
            notes += key.notes
            if subs:
                exact = exact.xreplace(subs)
                if exact.free_symbols:
                    exact = tidy_matrix(exact, budget, rates, angles=angles, symmetric=symmetric, notes=notes)
                    # what has no symbol left is a number: sin(1/2) as 0.479426, 1/4 as 0.25 (after the exact
                    # tidy, so that sin(1/2)**2 + cos(1/2)**2 has become 1 rather than 1 + 1e-16)
                    exact = sp.ImmutableMatrix(exact.shape[0], exact.shape[1], [evaluated(e) for e in exact])
                else:
                    exact = exact.evalf(15)
                    exact = symmetric_from_upper(exact) if symmetric else exact
        answers.append((q.id, sp.ImmutableMatrix(exact)))
    for qid, matrix in answers:
        if any(e.has(sp.zoo, sp.nan, sp.oo, -sp.oo) or (e.is_Float and not e.is_finite) for e in matrix) or any(
            isinstance(e, sp.Float) and e != e for e in matrix
        ):
            raise EngineError(f"question {qid} is undefined at these values (a singular configuration?)")
    scale = max((abs(float(e)) for _, m in answers for e in m if e.is_Float and e.is_finite), default=0.0)
    answers = [(qid, denoised(m, scale)) for qid, m in answers]
    return Solution(problem, tuple(answers), tuple(at.items()), written, tuple(dict.fromkeys(notes)))


def evaluated(expr: sp.Basic) -> sp.Basic:
    """``expr`` with every part that has no symbol left computed as a decimal, the rest kept.

    With some values given (``--at theta2=0.5``), a term whose symbols all have values is a number:
    ``0.25*sin(0.5)**2 + 0.25*cos(0.5)**2`` is 0.25 and ``l2*cos(0.5)`` is ``0.877583*l2``, as the
    answer with every value given is all decimals. Integers stay integers (``2*m2``, not
    ``2.0*m2``) and exponents are never touched (``l2**2``).
    """
    memo: dict = {}

    def walk(node: sp.Basic) -> sp.Basic:
        if node in memo:
            return memo[node]
        if node.is_number:
            value = node if node.is_Integer or node.is_Float else node.evalf(15)
            out = sp.Integer(int(value)) if value.is_Float and value == int(value) else value
        elif not node.args:
            out = node
        elif isinstance(node, sp.Pow):
            out = sp.Pow(walk(node.base), node.exp)
        else:
            out = node.func(*(walk(a) for a in node.args))
        memo[node] = out
        return out

    return walk(expr)


def _needed(robot, ask: str) -> set:
    """The symbols a dynamics answer depends on: parameters and q; qd for V; everything for tau."""
    needed = {p.symbol for p in robot.parameters} | set(robot.q)
    if ask in ("velocity_terms", "joint_torques"):
        needed |= set(robot.qd)
    if ask == "joint_torques":
        needed |= set(robot.qdd)
    return needed


def _numeric_answer(nrobot, robot, ask: str, values) -> sp.ImmutableMatrix:
    q = np.array([[float(values[s]) for s in robot.q]])
    qd = np.array([[float(values.get(s, 0)) for s in robot.qd]])  # M and G do not depend on qd
    if ask == "joint_torques":
        qdd = np.array([[float(values[s]) for s in robot.qdd]])
        result = nrobot.tau(q, qd, qdd)[0].reshape(-1, 1)
    else:
        M, V, G = nrobot.dynamics(q, qd)
        result = {"mass_matrix": M[0], "velocity_terms": V[0].reshape(-1, 1), "gravity_terms": G[0].reshape(-1, 1)}[ask]
    return sp.ImmutableMatrix(result.shape[0], result.shape[1], [_shown(x) for x in result.ravel()])


#: Significant digits of a number the numeric path computes: double arithmetic over a recursion of
#: hundreds of operations is good to about 1e-14, so the 15th digit is noise (-0.775235250000002).
SHOWN_DIGITS = 12


def _shown(x) -> sp.Float:
    """A double of the numeric path as the key shows it: to :data:`SHOWN_DIGITS` significant digits."""
    return sp.Float(f"{float(x):.{SHOWN_DIGITS}g}", SHOWN_DIGITS)

"""Solve a problem for its answer key, optionally at given values (``robograde solve``).

:func:`solve` returns a :class:`Solution`: every asked question's reference
answer, simplified for reading, with ``at`` values substituted. When every
symbol of a dynamics answer (M, V, G, tau) has a value, that answer is
computed by the numeric path (:mod:`robograde.engine.numeric`) instead of
by substituting into symbolic expressions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import sympy as sp

from .engine import answer_key, tidy
from .engine.numeric import compile_robot
from .limits import time_budget

#: Seconds allowed to solve one question (a huge symbolic inverse must not hang the command).
REFERENCE_BUDGET = 300.0
from .errors import EngineError, FormulaError, SpecError
from .safeexpr import parse_formula
from .spec import ProblemSpec, nearest

__all__ = ["Solution", "solve", "parse_values"]

_NUMERIC_ASKS = ("mass_matrix", "velocity_terms", "gravity_terms", "joint_torques")


@dataclass(frozen=True)
class Solution:
    """The answers to some questions of a problem, in question order."""

    problem: ProblemSpec
    answers: tuple[tuple[str, sp.ImmutableMatrix], ...]
    values: tuple[tuple[str, sp.Expr], ...] = ()


def parse_values(problem: ProblemSpec, assignments: Mapping[str, str]) -> dict[str, sp.Expr]:
    """Read ``NAME=VALUE`` assignments: VALUE is a number or an expression of constants (``pi/2``, ``90deg``)."""
    symbols = problem.robot.symbols()
    prescribed = {s.name for s in problem.robot.trajectory_substitution()}
    out: dict[str, sp.Expr] = {}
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


def solve(
    problem: ProblemSpec,
    question_ids: list[str] | None = None,
    at: Mapping[str, sp.Expr] | None = None,
    budget: float | None = 5.0,
) -> Solution:
    """The answer key of ``problem`` (some or all questions), with ``at`` substituted."""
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
    numeric_robot = None
    for q in questions:
        if q.ask in _NUMERIC_ASKS and not robot.trajectory and _needed(robot, q.ask) <= numeric_values.keys():
            if numeric_robot is None:
                numeric_robot = compile_robot(robot, {s.name: float(v) for s, v in numeric_values.items()})
            answers.append((q.id, _numeric_answer(numeric_robot, robot, q.ask, numeric_values)))
            continue
        with time_budget(REFERENCE_BUDGET, f"solving question {q.id}"):
            exact = answer_key(problem, [q.id], budget=budget if not subs else None, simplify=not subs)[q.id]
        if subs:
            exact = exact.xreplace(subs)
            if exact.free_symbols:
                exact = sp.ImmutableMatrix(exact.shape[0], exact.shape[1], [tidy(e, budget) for e in exact])
            else:
                exact = exact.evalf(15)
        answers.append((q.id, sp.ImmutableMatrix(exact)))
    for qid, matrix in answers:
        if any(e.has(sp.zoo, sp.nan, sp.oo, -sp.oo) or (e.is_Float and not e.is_finite) for e in matrix) or any(
            isinstance(e, sp.Float) and e != e for e in matrix
        ):
            raise EngineError(f"question {qid} is undefined at these values (a singular configuration?)")
    return Solution(problem, tuple(answers), tuple(at.items()))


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
    return sp.ImmutableMatrix(result.shape[0], result.shape[1], [sp.Float(float(x), 15) for x in result.ravel()])

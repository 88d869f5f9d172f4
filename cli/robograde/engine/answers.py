"""The reference answer to each kind of question, as an exact sympy matrix.

:func:`reference` dispatches a :class:`~robograde.spec.Question` to the engine
function that computes it; :func:`answer_key` solves every question of a
problem and makes each entry readable with :func:`~.simplify.tidy`. Where
the problem prescribes trajectories, q, qd and qdd are replaced by their
functions of time t.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..errors import EngineError
from ..spec import ProblemSpec, Question, Robot
from .cartesian import cartesian_dynamics
from .jacobian import jacobian, jacobian_derivative
from .kinematics import LINK_QUANTITIES, link_vector, position, rotation, transform
from .newton_euler import dynamics_ne, newton_euler
from .simplify import tidy_matrix

__all__ = ["AnswerKey", "answer_key", "reference", "expected_shape"]


def expected_shape(robot: Robot, question: Question) -> tuple[int, int]:
    """The shape of the answer to ``question`` (rows, columns)."""
    n, ask = robot.dof, question.ask
    if ask in ("mass_matrix",):
        return (n, n)
    if ask in ("velocity_terms", "gravity_terms", "joint_torques"):
        return (n, 1)
    if ask == "transform":
        return (4, 4)
    if ask == "rotation":
        return (3, 3)
    if ask in ("position", *LINK_QUANTITIES):
        return (3, 1)
    m = len(question.rows) if question.rows else 6
    if ask in ("jacobian", "jacobian_derivative"):
        return (m, n)
    if ask == "cartesian_mass_matrix":
        return (m, m)
    return (m, 1)


def _raw(robot: Robot, question: Question) -> sp.ImmutableMatrix:
    ask = question.ask
    if ask in ("mass_matrix", "velocity_terms", "gravity_terms"):
        M, V, G = dynamics_ne(robot)
        return {"mass_matrix": M, "velocity_terms": V, "gravity_terms": G}[ask]
    if ask == "joint_torques":
        return newton_euler(robot)
    if ask in ("transform", "rotation", "position"):
        fn = {"transform": transform, "rotation": rotation, "position": position}[ask]
        return fn(robot, question.to_frame, question.from_frame)
    if ask in LINK_QUANTITIES:
        return link_vector(robot, ask, question.link, question.frame)
    if ask == "jacobian":
        return jacobian(robot, question.frame, question.rows)
    if ask == "jacobian_derivative":
        return jacobian_derivative(robot, question.frame, question.rows)
    if ask.startswith("cartesian_"):
        Mx, Vx, Gx = cartesian_dynamics(robot, *dynamics_ne(robot), frame=question.frame, rows=question.rows)
        return {"cartesian_mass_matrix": Mx, "cartesian_velocity_terms": Vx, "cartesian_gravity_terms": Gx}[ask]
    raise ValueError(f"unknown question kind {ask!r}")  # the spec validates asks; unreachable


def reference(robot: Robot, question: Question) -> sp.ImmutableMatrix:
    """The exact (unsimplified) answer to ``question``; trajectories substituted."""
    try:
        result = _raw(robot, question)
    except EngineError as exc:
        raise EngineError(f"question {question.id} ({question.ask}): {exc}") from None
    if robot.trajectory:
        result = result.xreplace(robot.trajectory_substitution())
    return sp.ImmutableMatrix(result)


@dataclass(frozen=True)
class AnswerKey:
    """Readable reference answers of a problem, by question id, in question order."""

    problem: ProblemSpec
    answers: tuple[tuple[str, sp.ImmutableMatrix], ...]

    def __getitem__(self, qid: str) -> sp.ImmutableMatrix:
        for key, value in self.answers:
            if key == qid:
                return value
        raise KeyError(qid)


def answer_key(problem: ProblemSpec, question_ids=None, budget: float | None = 5.0, simplify: bool = True) -> AnswerKey:
    """Solve the problem's questions (all, or ``question_ids``), each entry tidied within ``budget`` s."""
    chosen = [problem.question(q) for q in question_ids] if question_ids else list(problem.questions)
    out = []
    for q in chosen:
        exact = reference(problem.robot, q)
        rates = problem.robot.qd + problem.robot.qdd
        out.append((q.id, tidy_matrix(exact, budget, rates) if simplify else exact))
    return AnswerKey(problem, tuple(out))

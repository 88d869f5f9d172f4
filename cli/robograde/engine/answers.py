"""The reference answer to each kind of question, as an exact sympy matrix.

:func:`reference` dispatches a :class:`~robograde.spec.Question` to the engine
function that computes it; :func:`answer_key` solves every question of a
problem and makes each entry readable with :func:`~.simplify.tidy`, within
deterministic work budgets: mass matrices are printed from their upper
triangle (M[j, i] exactly as M[i, j]); sums of the angles of revolute joints
with parallel axes (theta2 + theta3) are offered as angles to write with; the
Cartesian quantities are built from the readable M, V, G and J (J^-1 as
adj(J)/det(J), the pseudo-inverse as adj(J^T J) J^T / det(J^T J)), which is
the same algebra as :func:`~.cartesian.cartesian_dynamics` on far smaller
expressions. Where the problem prescribes trajectories, q, qd and qdd are
replaced by their functions of time t.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import sympy as sp

from ..errors import EngineError, SpecError
from ..spec import ProblemSpec, Question, Robot
from .cartesian import cartesian_dynamics
from .jacobian import jacobian, jacobian_derivative
from .kinematics import LINK_QUANTITIES, link_vector, position, rotation, transform
from .newton_euler import dynamics_ne, newton_euler
from .numeric import compile_robot
from .simplify import TIDY_WORK, tidy, tidy_matrix

__all__ = ["AnswerKey", "PoseError", "QuestionError", "answer_key", "combination_angles", "reference", "expected_shape", "SYMMETRIC_ASKS"]

#: Questions whose answer is a symmetric matrix (printed from its upper triangle).
SYMMETRIC_ASKS = frozenset({"mass_matrix", "cartesian_mass_matrix"})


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
    """The exact (unsimplified) answer to ``question``; trajectories substituted.

    A numeric question (``question.at``) gets the answer at its pose, as numbers: by the
    numeric path (:mod:`.numeric`) for M, V, G and tau when every value is given, otherwise
    by substituting the pose into the exact answer. Only the parameters that vary per
    student may stay symbols (each student's version gives them numbers).
    """
    if question.at is not None:
        return _at_pose(robot, question)
    try:
        result = _raw(robot, question)
    except QuestionError:
        raise
    except EngineError as exc:  # undefined for this robot (a Jacobian without full rank): the rows chosen, or the ask
        raise QuestionError(question.index, "rows" if question.rows is not None else "ask",
                            f"question {question.id} ({question.ask}): {exc}") from None
    if robot.trajectory:
        result = result.xreplace(robot.trajectory_substitution())
    return sp.ImmutableMatrix(result)


_DYNAMICS = ("mass_matrix", "velocity_terms", "gravity_terms", "joint_torques")


class QuestionError(EngineError):
    """A question of the problem file asks for what is undefined for its robot: the problem file's
    error, at the question's ``key`` (:meth:`located` names the file and the YAML path)."""

    def __init__(self, index: int, key: str, message: str):
        super().__init__(f"questions[{index + 1}].{key}: {message}")
        self.index, self.key, self.detail = index, key, message

    def located(self, source: str | None) -> SpecError:
        return SpecError.at(source, ("questions", self.index, self.key), self.detail)


class PoseError(QuestionError):
    """A numeric question's ``at:`` lacks a value its answer depends on."""

    def __init__(self, index: int, message: str):
        super().__init__(index, "at", message)


def _at_pose(robot: Robot, question: Question) -> sp.ImmutableMatrix:
    values = dict(question.at)
    symbols = robot.symbols()
    needed = {j.variable for j in robot.joints}
    if question.ask in ("velocity_terms", "joint_torques"):
        needed |= {j.qd.name for j in robot.joints}
    if question.ask == "joint_torques":
        needed |= {j.qdd.name for j in robot.joints}
    params = {p.name for p in robot.parameters}
    if question.ask in _DYNAMICS and not robot.trajectory and (needed | params) <= values.keys():
        nrobot = compile_robot(robot, {name: float(values[name]) for name in params})
        q = [[float(values[j.variable]) for j in robot.joints]]
        qd = [[float(values.get(j.qd.name, 0)) for j in robot.joints]]
        if question.ask == "joint_torques":
            qdd = [[float(values[j.qdd.name]) for j in robot.joints]]
            result = nrobot.tau(q, qd, qdd)[0].reshape(-1, 1)
        else:
            M, V, G = nrobot.dynamics(q, qd)
            result = {"mass_matrix": M[0], "velocity_terms": V[0].reshape(-1, 1), "gravity_terms": G[0].reshape(-1, 1)}[question.ask]
        return sp.ImmutableMatrix(result.shape[0], result.shape[1], [sp.Float(float(x), 15) for x in result.ravel()])
    exact = reference(robot, replace(question, at=None))
    result = exact.xreplace({symbols[name]: v for name, v in values.items() if name in symbols})
    varied = {p.name for p in robot.parameters if p.vary is not None}
    missing = sorted({s.name for e in result for s in e.free_symbols} - varied)
    if missing:
        listed = ", ".join(missing)
        raise PoseError(
            question.index, f"question {question.id} asks for numbers, but its value depends on {listed}, "
            f"which {'has' if len(missing) == 1 else 'have'} no value there; give {'it' if len(missing) == 1 else 'them'} under at:"
        )
    numbers = sp.ImmutableMatrix(result.evalf(15))
    if any(e.has(sp.nan, sp.zoo, sp.oo, -sp.oo) for e in numbers):  # (varied parameters may stay symbols)
        raise PoseError(question.index, f"question {question.id} ({question.ask}) is undefined at its pose (a singular "
                        "configuration?): choose another pose under at:")
    return numbers


@dataclass(frozen=True)
class AnswerKey:
    """Readable reference answers of a problem, by question id, in question order.

    ``notes`` says where the wall-clock safety net stopped a simplification (normally empty).
    """

    problem: ProblemSpec
    answers: tuple[tuple[str, sp.ImmutableMatrix], ...]
    notes: tuple[str, ...] = ()

    def __getitem__(self, qid: str) -> sp.ImmutableMatrix:
        for key, value in self.answers:
            if key == qid:
                return value
        raise KeyError(qid)


def combination_angles(robot: Robot) -> tuple[sp.Expr, ...]:
    """Sums of the angles of consecutive revolute joints with parallel axes (theta2 + theta3, ...).

    Joints i-1 and i have parallel axes when the twist between them is 0 or pi: in the modified
    convention that is row i's alpha, in the standard one row i-1's. A twist of pi reverses the
    sense of the following joint (theta2 - theta3).
    """
    joints = robot.joints
    out: list[sp.Expr] = []
    run: list[sp.Expr] = []
    sense = 1
    for i, j in enumerate(joints):
        twist = (j.alpha if robot.convention == "modified" else joints[i - 1].alpha) if i > 0 else None
        if run and j.is_revolute and twist is not None and sp.sin(twist) == 0 and sp.cos(twist) in (1, -1):
            sense *= int(sp.cos(twist))
            run.append(sense * j.q)
            out.extend(sp.Add(*run[start:]) for start in range(len(run) - 1))
        else:
            run, sense = ([j.q], 1) if j.is_revolute else ([], 1)
    return tuple(dict.fromkeys(out))


def _cartesian_key(robot: Robot, question: Question, angles, work: int, budget, notes: list):
    """M_x, V_x or G_x from the readable M, V, G and J (None when det J vanishes: the engine then explains)."""
    opts = dict(angles=angles, work=work, notes=notes)
    rates = robot.qd + robot.qdd
    M0, V0, G0 = dynamics_ne(robot)
    J = tidy_matrix(jacobian(robot, question.frame, question.rows), budget, **opts)
    rows, cols = J.shape
    if rows == cols:
        P, det = J.adjugate(method="berkowitz"), J.det(method="berkowitz")
    elif rows > cols:
        A = tidy_matrix(J.T * J, budget, symmetric=True, **opts)
        P, det = A.adjugate(method="berkowitz") * J.T, A.det(method="berkowitz")
    else:
        A = tidy_matrix(J * J.T, budget, symmetric=True, **opts)
        P, det = J.T * A.adjugate(method="berkowitz"), A.det(method="berkowitz")
    det = tidy(det, budget, angles=angles, work=work, notes=notes)
    if det == 0:
        return None
    P = tidy_matrix(P, budget, **opts)  # J^-1 (or J+) = P / det
    ask = question.ask
    if ask == "cartesian_mass_matrix":
        M = tidy_matrix(M0, budget, symmetric=True, **opts)
        X, den = P.T * M * P, det**2
    elif ask == "cartesian_gravity_terms":
        X, den = P.T * tidy_matrix(G0, budget, **opts), det
    else:
        M = tidy_matrix(M0, budget, symmetric=True, **opts)
        V = tidy_matrix(V0, budget, rates, **opts)
        Jd = tidy_matrix(jacobian_derivative(robot, question.frame, question.rows), budget, rates, **opts)
        X, den = P.T * (det * V - M * P * Jd * sp.Matrix(robot.qd)), det**2
    X = sp.Matrix(X).applyfunc(lambda e: e / den)
    return tidy_matrix(X, budget, rates, symmetric=ask in SYMMETRIC_ASKS, **opts)


def answer_key(problem: ProblemSpec, question_ids=None, budget: float | None = None, simplify: bool = True,
               work: int = TIDY_WORK) -> AnswerKey:
    """Solve the problem's questions (all, or ``question_ids``), each entry tidied within ``work`` units.

    ``budget`` is the wall-clock safety net per entry in seconds (see :func:`~.simplify.tidy`);
    where it fires the entry is kept exact and :attr:`AnswerKey.notes` says so.
    """
    chosen = [problem.question(q) for q in question_ids] if question_ids else list(problem.questions)
    robot = problem.robot
    rates = robot.qd + robot.qdd
    angles = combination_angles(robot)
    out, notes = [], []
    for q in chosen:
        if not simplify:
            out.append((q.id, reference(robot, q)))
            continue
        key = None
        if q.ask.startswith("cartesian_") and not robot.trajectory and q.at is None:  # (a numeric one: its numbers)
            try:
                key = _cartesian_key(robot, q, angles, work, budget, notes)
            except EngineError:
                key = None
        if key is None:
            exact = reference(robot, q)
            key = tidy_matrix(exact, budget, rates, angles=angles, symmetric=q.ask in SYMMETRIC_ASKS, work=work,
                              notes=notes)
        out.append((q.id, key))
    return AnswerKey(problem, tuple(out), tuple(dict.fromkeys(notes)))

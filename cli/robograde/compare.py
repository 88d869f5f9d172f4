"""Comparing a submitted answer with the reference: verdicts, entry by entry, with diagnosis.

Numeric first. Both sides are evaluated at K seeded random points (the seed
comes from the problem, the question and the submission, so a re-run gives
the same verdict): parameters from their ``sample:`` ranges, angles over a
full turn, rates of both signs. Entries agree when
|answer - reference| <= atol + rtol |reference| at every point; a point where
either side is undefined is skipped and others are used. A mismatch is
definitive and carries its counterexample point. Entries that agree are then
confirmed symbolically where that is cheap, within a time budget.

A wrong answer is diagnosed: each recognised mistake has a stable code and a
sentence (:data:`MISTAKES`).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from fractions import Fraction
from functools import cached_property
from typing import Callable, Sequence

import numpy as np
import sympy as sp

from .engine import dynamics_ne, expected_shape, jacobian, jacobian_derivative, reference
from .engine.chain import frame_pose, tmatvec
from .engine.simplify import equal_parts, normal_parts, tidy, trig_normal_form
from .errors import FormulaError, ResourceLimitError
from .limits import time_budget
from .parse import Answer, NameResolver
from .spec import ProblemSpec, Question

__all__ = ["MISTAKES", "EntryVerdict", "Mistake", "Verdict", "QuestionReference", "ProblemReference", "compare"]

#: Every mistake code with the sentence that explains it.
MISTAKES: dict[str, str] = {
    "shape_mismatch": "The answer has the wrong shape.",
    "sign_flipped": "The sign is flipped: the answer is the negative of the correct one.",
    "constant_factor": "The answer is off by a constant factor.",
    "missing_term": "A term is missing.",
    "wrong_term_sign": "One term has the wrong sign.",
    "duplicated_term": "A term is counted twice.",
    "zero_given": "The answer is 0, but this entry is not zero.",
    "nonzero_given": "This entry is zero, but the answer is not.",
    "transposed": "The answer is the transpose of the correct matrix.",
    "entries_swapped": "The right entries are in the wrong places (rows or entries swapped).",
    "wrong_frame": "This is the right quantity expressed in the wrong frame.",
    "gravity_missing": "Gravity is missing.",
    "gravity_sign": "Gravity has the wrong sign.",
    "gravity_direction": "Gravity acts in the wrong direction.",
    "gravity_in_acceleration": (
        "The acceleration includes the Newton-Euler gravity trick (the base accelerating at -g); "
        "the true kinematic acceleration does not."
    ),
    "contains_accelerations": "V(q, qd) must not contain joint accelerations.",
    "contains_velocities": "G(q) must not contain joint velocities or accelerations.",
    "contains_rates": "M(q) depends on the joint positions only, not on their rates.",
    "not_symmetric": "A mass matrix is always symmetric; this one is not.",
    "not_positive_definite": "A mass matrix is always positive definite; this one is not.",
    "prismatic_rotates": "A prismatic joint adds no angular velocity: its column of J_w is zero.",
    "not_in_time": "The answer should be a function of t: substitute the prescribed trajectory.",
    "symbol_case": "A symbol is written in the wrong letter case.",
    "undefined": "The answer is undefined (division by zero, root of a negative) at most sample points.",
}

#: Seconds allowed to derive one reference answer (a huge symbolic inverse must not hang a run).
REFERENCE_BUDGET = 300.0
RTOL = 1e-6
ATOL = 1e-9
SAMPLES = 32


@dataclass(frozen=True)
class Mistake:
    """A recognised mistake: stable ``code`` and a sentence for the student."""

    code: str
    message: str


@dataclass(frozen=True)
class EntryVerdict:
    """The verdict on one entry (row, column) of a matrix answer."""

    index: tuple[int, int]
    verdict: str  # correct | incorrect | invalid
    method: str = "numeric"  # numeric | symbolic
    mistakes: tuple[str, ...] = ()
    counterexample: tuple[tuple[str, float], ...] | None = None
    got: float | None = None
    expected: float | None = None


@dataclass(frozen=True)
class Verdict:
    """The verdict on one question: status, per-entry verdicts, mistakes and feedback."""

    question_id: str
    status: str  # correct | partial | incorrect | invalid | missing
    entries: tuple[EntryVerdict, ...] = ()
    method: str = "numeric"
    mistakes: tuple[Mistake, ...] = ()
    feedback: tuple[str, ...] = ()
    expected_shape: tuple[int, int] | None = None

    @property
    def fraction_correct(self) -> float:
        """Share of entries judged correct (0 when nothing could be compared)."""
        if not self.entries:
            return 1.0 if self.status == "correct" else 0.0
        return sum(e.verdict == "correct" for e in self.entries) / len(self.entries)

    @property
    def mistake_codes(self) -> tuple[str, ...]:
        return tuple(m.code for m in self.mistakes)


# --------------------------------------------------------------------------- references


class ProblemReference:
    """Everything about a problem the comparison needs, computed once and reused for every submission."""

    def __init__(self, problem: ProblemSpec, samples: int = SAMPLES, exact: dict | None = None):
        self.problem = problem
        self.exact = dict(exact or {})  # precomputed reference matrices by question id (e.g. from a cache)
        self.resolver = NameResolver(problem)  # shared by every submission, with its memo of parsed entries
        self.robot = problem.robot
        self.samples = samples
        self.symbols = self.robot.symbols()
        self.order = tuple(sorted(self.symbols))
        self._questions: dict[str, QuestionReference] = {}

    def question(self, qid: str) -> "QuestionReference":
        if qid not in self._questions:
            self._questions[qid] = QuestionReference(self, self.problem.question(qid))
        return self._questions[qid]

    @cached_property
    def ranges(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """(names, lows, highs) of the sample range of every symbol: parameters from their ``sample:``
        ranges, angles over a full turn, prismatic joints over (0.1, 2), rates of both signs, t in (0.1, 3)."""
        spans: list[tuple[str, float, float]] = []
        for p in self.robot.parameters:
            spans.append((p.name, *p.sample_range()))
        for j in self.robot.joints:
            spans.append((j.variable, -np.pi, np.pi) if j.is_revolute else (j.variable, 0.1, 2.0))
            spans += [(j.qd.name, -2.0, 2.0), (j.qdd.name, -2.0, 2.0)]
        if "t" in self.symbols:
            spans.append(("t", 0.1, 3.0))
        names, lows, highs = zip(*spans)
        return names, np.array(lows)[:, None], np.array(highs)[:, None]

    def draw(self, seed: int, count: int) -> dict[str, np.ndarray]:
        """``count`` random points: every symbol of the problem by name -> array of values."""
        names, lows, highs = self.ranges
        table = lows + (highs - lows) * np.random.default_rng(seed).random((len(names), count))
        return dict(zip(names, table))


def _lambdify(symbols: dict, order: Sequence[str], matrix: sp.MatrixBase) -> Callable[[dict], np.ndarray]:
    """A function of the sample values returning an array (K, rows, cols) for a trusted reference matrix."""
    args = [symbols[name] for name in order]
    rows, cols = matrix.shape
    fn = sp.lambdify(args, list(matrix), modules="numpy", cse=True)

    def evaluate(values: dict) -> np.ndarray:
        k = len(next(iter(values.values()))) if values else 1
        with np.errstate(all="ignore"):
            out = fn(*[values[name] for name in order])
        return np.stack([np.broadcast_to(np.asarray(v, dtype=float), (k,)) for v in out], axis=-1).reshape(k, rows, cols)

    return evaluate


class QuestionReference:
    """The reference answer to one question: exact matrix, fast evaluation, and alternatives for diagnosis."""

    def __init__(self, problem_ref: ProblemReference, question: Question):
        self.problem_ref = problem_ref
        self.question = question
        robot = problem_ref.robot
        self.shape = expected_shape(robot, question)
        cached = problem_ref.exact.get(question.id)
        if cached is None:
            with time_budget(REFERENCE_BUDGET, f"deriving the reference answer to question {question.id}"):
                cached = reference(robot, question)
        self.exact = cached
        self._evaluate = _lambdify(problem_ref.symbols, problem_ref.order, self.exact)
        self._normal: dict[tuple, object] = {}
        self.proofs: dict[tuple[int, int, str], str] = {}  # (r, c, answer text) -> equal | different | unknown

    def evaluate(self, values: dict) -> np.ndarray:
        return self._evaluate(values)

    def depends_on(self, r: int, c: int) -> set[str]:
        """Names of the symbols the reference entry really depends on (cancelled ones left out)."""
        key = ("depends", r, c)
        if key not in self._normal:
            try:
                with time_budget(1.0, "dependency check"):
                    found = trig_normal_form(self.exact[r, c]).free_symbols
            except ResourceLimitError:
                found = self.exact[r, c].free_symbols
            self._normal[key] = {s.name for s in found}
        return self._normal[key]

    def readable(self, r: int, c: int) -> sp.Expr:
        """The reference entry simplified for showing to a student (only when answers are revealed)."""
        key = ("readable", r, c)
        if key not in self._normal:
            self._normal[key] = tidy(self.exact[r, c], budget=2.0, rates=self.problem_ref.robot.qd + self.problem_ref.robot.qdd)
        return self._normal[key]

    def normal(self, r: int, c: int) -> tuple:
        """The reference entry's normal form (see engine.simplify.normal_parts), computed once."""
        key = (r, c)
        if key not in self._normal:
            self._normal[key] = normal_parts(self.exact[r, c])
        return self._normal[key]

    @cached_property
    def terms(self) -> list[list[Callable[[dict], np.ndarray] | None]]:
        """Per entry, a function giving the values of each term of its expanded form (K, n_terms)."""
        out = []
        for r in range(self.shape[0]):
            row = []
            for c in range(self.shape[1]):
                entry = self.exact[r, c]
                terms: list = []
                try:
                    with time_budget(1.0, "term split"):
                        # terms of the readable form keep cos(theta1 + theta2) whole; the
                        # normal form's terms are products of single angles: try both
                        for form in (self.readable(r, c), trig_normal_form(entry)):
                            terms += [t for t in sp.Add.make_args(sp.expand(form)) if t not in terms]
                except ResourceLimitError:
                    pass
                if 1 < len(terms) <= 60:
                    row.append(_lambdify(self.problem_ref.symbols, self.problem_ref.order, sp.Matrix([list(terms)])))
                else:
                    row.append(None)
            out.append(row)
        return out

    @cached_property
    def alternatives(self) -> list[tuple[str, str, Callable[[dict], np.ndarray]]]:
        """Wrong-but-recognisable answers: (mistake code, detail, evaluator), most telling first.

        Each is derived under a time budget and skipped if it does not fit
        (a Cartesian mass matrix in another frame can be expensive).
        """
        robot, q, pr = self.problem_ref.robot, self.question, self.problem_ref
        candidates: list[tuple[str, str, Callable[[], sp.MatrixBase]]] = []
        out = []
        if q.ask in _FRAME_ASKS:
            for f in range(robot.dof + 1):
                if f == q.frame:
                    continue
                detail = f"it is expressed in frame {{{f}}}, not {{{q.frame}}}"
                if q.ask.startswith("cartesian_") and not robot.trajectory:
                    out.append(("wrong_frame", detail, _cartesian_numeric(pr, replace(q, frame=f))))
                else:
                    candidates.append(("wrong_frame", detail, lambda f=f: reference(robot, replace(q, frame=f))))
        if q.ask in ("gravity_terms", "joint_torques", "cartesian_gravity_terms") and any(g != 0 for g in robot.gravity):
            zero = (sp.Integer(0),) * 3
            options = [("gravity_missing", "", zero), ("gravity_sign", "gravity points the other way", tuple(-g for g in robot.gravity))]
            magnitude = sp.sqrt(sum(g**2 for g in robot.gravity))
            for axis in range(3):
                for sign in (1, -1):
                    vec = [sp.Integer(0)] * 3
                    vec[axis] = sign * magnitude
                    if tuple(vec) not in (tuple(robot.gravity), options[1][2]):
                        options.append(("gravity_direction", f"gravity acts along {'+' if sign > 0 else '-'}{'XYZ'[axis]}0", tuple(vec)))
            for code, detail, g in options:
                candidates.append((code, detail, lambda g=g: reference(replace(robot, gravity=g), q)))
        if q.ask in ("linear_acceleration", "com_acceleration") and any(g != 0 for g in robot.gravity):
            g_in_frame = sp.Matrix(tmatvec(frame_pose(robot, q.frame).R, robot.gravity))
            for sign in (1, -1):
                candidates.append(("gravity_in_acceleration", "", lambda sign=sign: self.exact - sign * g_in_frame))
        for code, detail, build in candidates:
            try:
                with time_budget(2.0, "deriving a likely mistake"):
                    exact = build()
                    if robot.trajectory:
                        exact = exact.xreplace(robot.trajectory_substitution())
                out.append((code, detail, _lambdify(pr.symbols, pr.order, exact)))
            except (ResourceLimitError, ZeroDivisionError, ValueError):
                continue
        return out


def _cartesian_numeric(pr: ProblemReference, question: Question) -> Callable[[dict], np.ndarray]:
    """M_x, V_x or G_x (Craig eqs. 6.99-6.101) evaluated with numpy from J, Jdot, M, V, G at the sample points.

    Cheaper than the symbolic inverse, and used for the likely-mistake check of another frame.
    """
    robot = pr.robot
    J = _lambdify(pr.symbols, pr.order, jacobian(robot, question.frame, question.rows))
    Jd = _lambdify(pr.symbols, pr.order, jacobian_derivative(robot, question.frame, question.rows))
    M, V, G = (_lambdify(pr.symbols, pr.order, m) for m in dynamics_ne(robot))
    qd_names = [j.qd.name for j in robot.joints]

    def evaluate(values: dict) -> np.ndarray:
        with np.errstate(all="ignore"):
            Jn = J(values)
            if not np.isfinite(Jn).all():
                return np.full(Jn.shape[:1] + (0, 0), np.nan)
            Jinv = np.linalg.pinv(Jn)
            JinvT = np.swapaxes(Jinv, 1, 2)
            if question.ask == "cartesian_mass_matrix":
                return JinvT @ M(values) @ Jinv
            if question.ask == "cartesian_gravity_terms":
                return JinvT @ G(values)
            qd = np.stack([values[n] for n in qd_names], axis=-1)[..., None]
            return JinvT @ (V(values) - M(values) @ Jinv @ Jd(values) @ qd)

    return evaluate


_FRAME_ASKS = frozenset(
    {
        "angular_velocity", "angular_acceleration", "linear_velocity", "linear_acceleration",
        "com_velocity", "com_acceleration", "jacobian", "jacobian_derivative",
        "cartesian_mass_matrix", "cartesian_velocity_terms", "cartesian_gravity_terms",
    }
)


# --------------------------------------------------------------------------- comparison


def _seed(*parts: str) -> int:
    return int.from_bytes(hashlib.sha256("\x00".join(parts).encode()).digest()[:8], "little")


def _close(a: np.ndarray, b: np.ndarray, scale: float) -> np.ndarray:
    return np.abs(a - b) <= ATOL * scale + RTOL * np.abs(b)


def compare(
    answer: Answer | None,
    qref: QuestionReference,
    *,
    seed_text: str = "",
    symbolic_budget: float | None = 1.0,
    reveal: bool = False,
) -> Verdict:
    """Judge one answer against its reference (see the module docstring)."""
    question = qref.question
    shape = qref.shape
    if answer is None:
        return Verdict(question.id, "missing", feedback=("No answer was given.",), expected_shape=shape)
    if answer.rows is None:
        return Verdict(question.id, "invalid", feedback=(f"Could not read the answer: {answer.error}",), expected_shape=shape)
    mistakes: list[Mistake] = []
    feedback: list[str] = []
    if answer.case_corrections:
        read = ", ".join(f"'{written}' as '{meant}'" for written, meant in answer.case_corrections)
        mistakes.append(Mistake("symbol_case", f"Symbols are case-sensitive: read {read}."))
    rows = [list(r) for r in answer.rows]
    got_shape = (len(rows), len(rows[0]))
    if got_shape != shape:
        if got_shape == (shape[1], shape[0]) and 1 in shape:
            rows = [list(r) for r in zip(*rows)]  # a row vector given for a column vector: grade it as a column
            feedback.append(f"Written as a {got_shape[0]}x{got_shape[1]} row; read as the column it should be.")
        else:
            what = _shape_name(question, shape)
            msg = f"Expected {what}, got {got_shape[0]}x{got_shape[1]}."
            return Verdict(question.id, "incorrect", method="numeric", mistakes=(Mistake("shape_mismatch", msg), *mistakes),
                           feedback=(msg,), expected_shape=shape)

    pr = qref.problem_ref
    k = pr.samples
    values = pr.draw(_seed(pr.problem.digest or pr.problem.id, question.id, seed_text), 3 * k)
    R = qref.evaluate(values)
    try:
        A = _evaluate_answer(rows, values, 3 * k)
    except FormulaError as exc:
        return Verdict(question.id, "invalid", feedback=(f"Could not evaluate the answer: {exc}",), expected_shape=shape)
    # Tolerances scale with the reference's typical size. Points where the reference is far larger
    # than typical (near a singular configuration, e.g. of a Cartesian mass matrix) are left out,
    # as undefined points are: there a wrong answer could hide inside the tolerance.
    with np.errstate(all="ignore"):
        point_max = np.max(np.abs(np.where(np.isfinite(R), R, 0.0)).reshape(len(R), -1), axis=1)
    typical = float(np.median(point_max)) if len(point_max) else 1.0
    well_posed = point_max <= 1e3 * max(typical, 1e-12)
    scale = max(typical, 1.0)

    entries: list[EntryVerdict] = []
    entry_ok = np.zeros(shape, dtype=bool)
    names_used = set().union(*(f.names for r in rows for f in r))
    for r in range(shape[0]):
        for c in range(shape[1]):
            a, b = A[:, r, c], R[:, r, c]
            valid = np.isfinite(a) & np.isfinite(b) & well_posed
            idx = np.flatnonzero(valid)[:k]
            if len(idx) < k // 2:
                undefined = np.isfinite(b).sum() >= k // 2
                entries.append(EntryVerdict((r, c), "incorrect" if undefined else "invalid", mistakes=("undefined",) if undefined else ()))
                continue
            ok = _close(a[idx], b[idx], scale)
            if ok.all():
                entry_ok[r, c] = True
                entries.append(EntryVerdict((r, c), "correct"))
            else:
                bad = idx[np.flatnonzero(~ok)[0]]
                relevant = rows[r][c].names | qref.depends_on(r, c)
                point = tuple((name, float(values[name][bad])) for name in pr.order if name in relevant)
                codes = _entry_mistakes(a[idx], b[idx], scale, qref, r, c, values, idx)
                entries.append(
                    EntryVerdict((r, c), "incorrect", mistakes=codes, counterexample=point,
                                 got=float(a[bad]), expected=float(b[bad]))
                )

    # matrix-level diagnosis; a swap or transposition explains the wrong entries better than per-entry codes
    matrix_level = _matrix_mistakes(question, qref, A, R, entry_ok, entries, names_used, values, k, scale)
    if any(m.code in ("entries_swapped", "transposed") for m in matrix_level):
        entries = [replace(e, mistakes=()) for e in entries]
    mistakes += matrix_level

    # symbolic confirmation of the entries that agree numerically
    method = "numeric"
    if entry_ok.any() and symbolic_budget:
        proven, disproven = _confirm(rows, qref, pr, symbolic_budget, entry_ok)
        for r, c in disproven:  # exact forms that are provably different: the numeric agreement was luck
            entry_ok[r, c] = False
        entries = [
            replace(e, verdict="incorrect", method="symbolic") if e.index in disproven
            else replace(e, method="symbolic") if e.index in proven else e
            for e in entries
        ]
        if entry_ok.all() and len(proven) == entry_ok.size:
            method = "symbolic"

    n_ok = int(entry_ok.sum())
    status = "correct" if n_ok == entry_ok.size else ("incorrect" if n_ok == 0 else "partial")
    seen, unique = set(), []
    for e in entries:
        for code in e.mistakes:
            if code not in seen:
                seen.add(code)
                unique.append(Mistake(code, _entry_sentence(code, e)))
    for m in mistakes:
        if m.code not in seen:
            seen.add(m.code)
            unique.append(m)
    feedback += _feedback(entries, unique, status, qref, reveal)
    return Verdict(question.id, status, tuple(entries), method, tuple(unique), tuple(feedback), shape)


def _shape_name(question: Question, shape: tuple[int, int]) -> str:
    kind = {"jacobian": "Jacobian", "mass_matrix": "mass matrix", "cartesian_mass_matrix": "mass matrix"}.get(question.ask)
    if shape == (1, 1):
        return "a single entry"
    if shape[1] == 1:
        return f"a column of {shape[0]} entries"
    return f"a {shape[0]}x{shape[1]} {kind or 'matrix'}"


def _evaluate_answer(rows, values, k) -> np.ndarray:
    out = np.empty((k, len(rows), len(rows[0])))
    with np.errstate(all="ignore"):
        for r, row in enumerate(rows):
            for c, formula in enumerate(row):
                v = formula.evaluate(values)
                out[:, r, c] = np.broadcast_to(np.asarray(v, dtype=float), (k,))
    return out


def _entry_mistakes(a, b, scale, qref: QuestionReference, r, c, values, idx) -> tuple[str, ...]:
    """Diagnose one wrong entry from its values at the valid sample points."""
    b_zero = np.all(np.abs(b) <= ATOL * scale)
    a_zero = np.all(np.abs(a) <= ATOL * scale)
    if a_zero and not b_zero:
        return ("zero_given",)
    if b_zero:
        return ("nonzero_given",)
    if np.all(_close(a, -b, scale)):
        return ("sign_flipped",)
    with np.errstate(all="ignore"):
        ratio = a / b
    finite = np.isfinite(ratio) & (np.abs(b) > 1e-6 * scale)
    if finite.sum() >= 3:
        k = float(np.median(ratio[finite]))
        if np.all(np.abs(ratio[finite] - k) <= 1e-6 * max(1.0, abs(k))) and abs(k) > 1e-9:
            return ("constant_factor",)
    terms_fn = qref.terms[r][c]
    if terms_fn is not None:
        T = terms_fn(values)[idx, 0, :]  # (K, n_terms)
        d = a - b
        for code, factor in (("missing_term", -1.0), ("wrong_term_sign", -2.0), ("duplicated_term", 1.0)):
            for j in range(T.shape[1]):
                if np.all(_close(d, factor * T[:, j], scale)):
                    return (code,)
    return ()


def _matrix_mistakes(question, qref, A, R, entry_ok, entries, names_used, values, k, scale) -> list[Mistake]:
    out: list[Mistake] = []
    robot = qref.problem_ref.robot
    rates = {j.qd.name for j in robot.joints} | {j.qdd.name for j in robot.joints}
    accels = {j.qdd.name for j in robot.joints}
    if question.ask in ("velocity_terms", "cartesian_velocity_terms") and names_used & accels:
        out.append(Mistake("contains_accelerations", MISTAKES["contains_accelerations"]))
    if question.ask in ("gravity_terms", "cartesian_gravity_terms") and names_used & rates:
        out.append(Mistake("contains_velocities", MISTAKES["contains_velocities"]))
    if question.ask in ("mass_matrix", "cartesian_mass_matrix") and names_used & rates:
        out.append(Mistake("contains_rates", MISTAKES["contains_rates"]))
    finite = np.isfinite(A).all(axis=(1, 2)) & np.isfinite(R).all(axis=(1, 2))
    pts = np.flatnonzero(finite)[:k]
    if entry_ok.all() or len(pts) == 0:
        return out
    Ap, Rp = A[pts], R[pts]
    if question.ask in ("mass_matrix",):
        if not np.all(_close(Ap, np.swapaxes(Ap, 1, 2), scale)):
            out.append(Mistake("not_symmetric", MISTAKES["not_symmetric"]))
        else:
            eig = np.linalg.eigvalsh(Ap)
            if (eig.min(axis=1) <= 0).any():
                out.append(Mistake("not_positive_definite", MISTAKES["not_positive_definite"]))
    if Ap.shape[1] == Ap.shape[2] and Ap.shape[1] > 1:
        RT = np.swapaxes(Rp, 1, 2)
        if not np.all(_close(Rp, RT, scale)) and np.all(_close(Ap, RT, scale)):
            out.append(Mistake("transposed", MISTAKES["transposed"]))
            return out
    flat_a, flat_r = Ap.reshape(len(pts), -1), Rp.reshape(len(pts), -1)
    wrong = [i for i, e in enumerate(entries) if e.verdict == "incorrect"]
    if len(wrong) >= 2:
        def matches_elsewhere(i):
            return any(j != i and np.all(_close(flat_a[:, i], flat_r[:, j], scale)) for j in wrong)
        if all(matches_elsewhere(i) for i in wrong):
            out.append(Mistake("entries_swapped", MISTAKES["entries_swapped"]))
            return out
    if question.ask in ("jacobian", "jacobian_derivative"):
        angular = [ri for ri, row in enumerate(question.rows or range(6)) if row >= 3]
        prismatic = [j for j, joint in enumerate(robot.joints) if not joint.is_revolute]
        if any(np.any(np.abs(Ap[:, ri, j]) > ATOL * scale) for ri in angular for j in prismatic):
            out.append(Mistake("prismatic_rotates", MISTAKES["prismatic_rotates"]))
    if robot.trajectory:
        q_names = {j.variable for j in robot.joints} | rates
        if names_used & q_names:
            out.append(Mistake("not_in_time", MISTAKES["not_in_time"]))
    for code, detail, fn in qref.alternatives:
        alt = fn(values)[pts]
        if np.all(np.isfinite(alt)) and np.all(_close(Ap, alt, scale)):
            message = MISTAKES[code] + (f" ({detail})" if detail else "")
            out.append(Mistake(code, message))
            break
    return out


def _exact_trig_rational(expr: sp.Expr) -> bool:
    """Whether the normal form decides equality for ``expr``: +, *, integer powers, exact numbers,
    and sin/cos of integer combinations of symbols (no floats, roots, half angles or other functions)."""
    if expr.atoms(sp.Float):
        return False
    for f in expr.atoms(sp.Function):
        if f.func not in (sp.sin, sp.cos):
            return False
        # integer combinations of symbols only: sin(2 theta) expands canonically, sin(theta/2) does not
        terms = f.args[0].as_coefficients_dict()
        if not all(isinstance(s, sp.Symbol) and v.is_Integer for s, v in terms.items()):
            return False
    return all(p.exp.is_Integer for p in expr.atoms(sp.Pow))


def _confirm(rows, qref: QuestionReference, pr: ProblemReference, budget: float, agree) -> tuple[set, set]:
    """Symbolic check of the entries that agree numerically: (proven equal, proven different).

    Proofs are remembered per entry and answer text, so a class writing the
    same answer pays for one proof. An entry is *proven different* only where
    the normal form is canonical for both sides (:func:`_exact_trig_rational`).
    """
    proven, disproven = set(), set()
    try:
        with time_budget(budget, "symbolic confirmation"):
            for r, row in enumerate(rows):
                for c, formula in enumerate(row):
                    if not agree[r, c]:
                        continue
                    key = (r, c, str(formula))
                    outcome = qref.proofs.get(key)
                    if outcome is None:
                        answer = formula.to_sympy(pr.symbols)
                        same = equal_parts(normal_parts(answer), qref.normal(r, c))
                        decisive = same or (_exact_trig_rational(answer) and _exact_trig_rational(qref.exact[r, c]))
                        outcome = qref.proofs[key] = "equal" if same else ("different" if decisive else "unknown")
                    if outcome == "equal":
                        proven.add((r, c))
                    elif outcome == "different":
                        disproven.add((r, c))
    except (ResourceLimitError, sp.PolynomialError, TypeError, ValueError, ZeroDivisionError):
        pass
    return proven, disproven


def _entry_sentence(code: str, entry: EntryVerdict) -> str:
    base = MISTAKES.get(code, code)
    if code == "constant_factor" and entry.got is not None and entry.expected:
        factor = Fraction(entry.got / entry.expected).limit_denominator(24)
        if abs(float(factor) - entry.got / entry.expected) < 1e-6:
            base = f"The answer is off by a constant factor of {factor}."
    return base


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _feedback(entries, mistakes, status, qref: QuestionReference, reveal: bool) -> list[str]:
    out: list[str] = []
    if status == "correct":
        return ["Correct."]  # notes (a row read as a column) were added by the caller
    wrong = [e for e in entries if e.verdict != "correct"]
    single = qref.shape == (1, 1)
    for e in wrong[:12]:
        where = "" if single else f"entry [{e.index[0]}][{e.index[1]}]: "
        if e.verdict == "invalid":
            out.append(f"{where}could not be compared (undefined at most sample points).")
            continue
        sentence = " ".join(_entry_sentence(c, e) for c in e.mistakes) or "not equal to the correct value."
        if e.counterexample:
            point = ", ".join(f"{n}={_fmt(v)}" for n, v in e.counterexample)
            detail = f" For example at {point} it gives {_fmt(e.got)}"
            detail += f" instead of {_fmt(e.expected)}." if reveal else "."
            sentence += detail
        elif e.counterexample is not None and e.got is not None:
            sentence += f" The answer is the constant {_fmt(e.got)}."
        if reveal:
            sentence += f" Expected: {sp.sstr(qref.readable(*e.index))}."
        out.append(where + sentence)
    if len(wrong) > 12:
        out.append(f"... and {len(wrong) - 12} more wrong entries.")
    for m in mistakes:
        if m.code not in {c for e in entries for c in e.mistakes}:
            out.append(m.message)
    return out

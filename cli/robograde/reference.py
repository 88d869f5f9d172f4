"""The reference side of a comparison: exact answers, fast evaluation, sample points, likely mistakes.

A :class:`ProblemReference` is built once per problem and shared by every
submission; its :class:`QuestionReference` per question holds the exact
reference matrix, a numpy evaluator for it, and the alternatives
(wrong-but-recognisable answers) used for diagnosis.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from functools import cached_property, lru_cache
from typing import Callable, Sequence

import numpy as np
import sympy as sp

from .engine import expected_shape, jacobian, jacobian_derivative, reference
from .engine.answers import QuestionError, combination_angles
from .engine.chain import frame_pose, tmatvec
from .engine.newton_euler import newton_euler_tau
from .engine.compiled import compile_kernel
from .engine.numeric import compile_robot
from .engine.simplify import normal_parts, tidy, trig_normal_form
from .errors import EngineError, ResourceLimitError
from .limits import SAFETY_NET_SECONDS, expanded_terms, time_budget
from .parse import NameResolver
from .spec import ProblemSpec, Question, Robot
from .variants import formula_text
from .exprs import as_expr

__all__ = ["REFERENCE_BUDGET", "SAMPLES", "ProblemReference", "QuestionReference"]

#: Seconds allowed to derive one reference answer (a huge symbolic inverse must not hang a run).
REFERENCE_BUDGET = 300.0
SAMPLES = 32
#: A reference entry is split into terms (to recognise a missing or sign-flipped one) when it has at
#: most TERM_SPLIT_OPS operations and it, and each of its forms, expands to at most TERM_SPLIT_TERMS
#: terms (:func:`robograde.limits.expanded_terms`). The largest entries split are the Puma 560's
#: M[1, 2] (4012 operations, at most 652 terms): about a second's work on a laptop.
TERM_SPLIT_OPS = 5_000
TERM_SPLIT_TERMS = 1_000
#: A question's answer in another frame (a likely mistake) is derived when the reference has at
#: most this many operations in all.
ALTERNATIVE_OPS = 5_000
#: How many variants' references a problem's reference keeps (:meth:`ProblemReference.specialise`).
VARIANTS_KEPT = 64


class ProblemReference:
    """Everything about a problem the comparison needs, computed once and reused for every submission.

    The reference of a student's variant (:meth:`specialise`) is made from the reference of the
    problem it varies: its exact answers are the problem's with the variant's numbers substituted,
    and it evaluates, diagnoses and splits terms with the problem's compiled functions, the
    numbers held fixed. Nothing is derived or compiled again, so a variant costs milliseconds.
    """

    def __init__(self, problem: ProblemSpec, samples: int = SAMPLES, exact: dict | None = None,
                 base: "ProblemReference | None" = None, values: Sequence[tuple[str, sp.Expr]] = ()):
        self.problem = problem
        self.exact = dict(exact or {})  # precomputed reference matrices by question id (e.g. from a cache)
        # shared by every submission, with its memo of parsed entries (a version: its numbers, for messages)
        self.resolver = NameResolver(problem, fixed=[(name, formula_text(v)) for name, v in values])
        self.robot = problem.robot
        self.samples = samples
        self.symbols = self.robot.symbols()
        self.order = tuple(sorted(self.symbols))
        self._questions: dict[str, QuestionReference] = {}
        #: for a variant: the reference of the problem it varies, and the varied values
        self.base = base
        self.values = tuple(values)
        base_symbols = base.symbols if base is not None else {}
        self.substitution = {base_symbols[name]: v for name, v in self.values if name in base_symbols}
        self.fixed = {name: float(v) for name, v in self.values}
        self._variants: dict[str, ProblemReference] = {}

    def specialise(self, problem: ProblemSpec, values: Sequence[tuple[str, sp.Expr]]) -> "ProblemReference":
        """The reference of a variant of this problem: ``problem`` is the variant's (validated) problem,
        ``values`` the varied parameters' exact values (see :mod:`robograde.variants`). The last
        :data:`VARIANTS_KEPT` variants' references are kept, by the digest of the variant's problem file."""
        if not values:
            return self
        key = problem.digest or repr(tuple(values))
        found = self._variants.pop(key, None)
        if found is None:
            found = ProblemReference(problem, self.samples, base=self, values=values)
        self._variants[key] = found
        while len(self._variants) > VARIANTS_KEPT:
            del self._variants[next(iter(self._variants))]
        return found

    def question(self, qid: str) -> "QuestionReference":
        if qid not in self._questions:
            try:
                self._questions[qid] = QuestionReference(self, self.problem.question(qid))
            except QuestionError as exc:  # a question undefined for its robot: the problem file's error
                raise exc.located(self.problem.source) from None
        return self._questions[qid]

    @cached_property
    def ranges(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """(names, lows, highs) of the sample range of every symbol: parameters from their ``sample:``
        ranges, angles over a full turn, prismatic joints over (-2, 2), rates of both signs, t in (0.1, 3)."""
        spans: list[tuple[str, float, float]] = []
        for p in self.robot.parameters:
            spans.append((p.name, *p.sample_range()))
        for j in self.robot.joints:
            # a prismatic joint's variable takes both signs: the DH transform allows d < 0, and an answer
            # with Abs(d2) or sqrt(d2^2) must not pass
            if j.range is not None:
                spans.append((j.variable, *j.range))
            else:
                spans.append((j.variable, -np.pi, np.pi) if j.is_revolute else (j.variable, -2.0, 2.0))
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


def _fixed(fn: Callable[[dict], np.ndarray] | None, fixed: dict[str, float]) -> Callable[[dict], np.ndarray] | None:
    """``fn`` (a function of sample values) with some symbols held at fixed numbers."""
    if fn is None or not fixed:
        return fn

    def evaluate(values: dict) -> np.ndarray:
        k = len(next(iter(values.values()))) if values else 1
        full = dict(values)
        for name, v in fixed.items():
            full[name] = np.full(k, v)
        return fn(full)

    return evaluate


def _lambdify(symbols: dict, order: Sequence[str], matrix: sp.MatrixBase) -> Callable[[dict], np.ndarray]:
    """A function of the sample values returning an array (K, rows, cols) for a trusted reference matrix."""
    args = [symbols[name] for name in order]
    rows, cols = matrix.shape
    fn = sp.lambdify(args, list(matrix), modules="numpy", cse=True, use_imps=False)  # no implemented functions: skip their tree walk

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
        self._normal: dict[tuple, object] = {}
        self.proofs: dict[tuple[int, int, str], str] = {}  # (r, c, answer text) -> equal | different | unknown
        if problem_ref.base is not None:  # a variant: the base problem's reference, its numbers fixed
            self._base = problem_ref.base.question(question.id)
            self._evaluate = _fixed(self._base._evaluate, problem_ref.fixed)
            return  # exact: substituted when first needed
        self._base = None
        cached = problem_ref.exact.get(question.id)
        if cached is None:
            with time_budget(REFERENCE_BUDGET, f"deriving the reference answer to question {question.id}"):
                cached = reference(robot, question)
        self.exact = cached
        self._evaluate = _lambdify(problem_ref.symbols, problem_ref.order, self.exact)

    @cached_property
    def exact(self) -> sp.ImmutableMatrix:  # a variant's: the base answer with its numbers (otherwise set in __init__)
        return sp.ImmutableMatrix(self._base.exact.xreplace(self.problem_ref.substitution))

    def evaluate(self, values: dict) -> np.ndarray:
        return self._evaluate(values)

    def free_names(self, r: int, c: int) -> set[str]:
        """Names of the free symbols of the exact reference entry (without substituting a variant's)."""
        if self._base is not None:
            return self._base.free_names(r, c) - self.problem_ref.fixed.keys()
        return {s.name for s in self.exact[r, c].free_symbols}

    @cached_property
    def pose_values(self) -> np.ndarray:
        """A numeric question's correct numbers, (rows, cols) floats (at its pose, for this variant)."""
        names = sorted({n for r in range(self.shape[0]) for c in range(self.shape[1]) for n in self.free_names(r, c)})
        if names:
            raise EngineError(f"question {self.question.id} asks for numbers, but its value still depends on "
                              f"{', '.join(names)} (a varied problem is graded in each student's version)")
        return np.array([[float(sp.N(self.exact[r, c], 30)) for c in range(self.shape[1])] for r in range(self.shape[0])])

    @cached_property
    def constant_entries(self) -> np.ndarray:
        """Which entries of the correct answer are constants (0, 1, a number): a boolean (rows, cols) array.

        An entry is constant when it has no free symbols, or when it takes one value (to 1e-12
        relative) at every defined point of a fixed draw of 64 points that depends only on the
        problem and the question, never on a submission, so every student's entries are
        classified alike.
        """
        pr = self.problem_ref
        seed = int.from_bytes(hashlib.sha256(f"constant\x00{pr.problem.digest or pr.problem.id}\x00{self.question.id}".encode()).digest()[:8], "little")
        values = pr.draw(seed, 64)
        R = self.evaluate(values)
        out = np.zeros(self.shape, dtype=bool)
        for r in range(self.shape[0]):
            for c in range(self.shape[1]):
                if not self.free_names(r, c):
                    out[r, c] = True
                    continue
                v = R[:, r, c][np.isfinite(R[:, r, c])]
                out[r, c] = len(v) >= 32 and bool(np.all(np.abs(v - v[0]) <= 1e-12 * max(1.0, float(np.max(np.abs(v))))))
        return out

    def depends_on(self, r: int, c: int) -> set[str]:
        """Names of the symbols the reference entry really depends on (cancelled ones left out).

        Decided numerically and deterministically: a free symbol of the entry counts when moving it
        to other values (a fixed second draw) changes the entry at some of 16 fixed points.
        """
        return self._dependencies[r][c]

    @cached_property
    def _dependencies(self) -> list[list[set[str]]]:
        pr = self.problem_ref
        seed = int.from_bytes(hashlib.sha256(f"depends\x00{pr.problem.digest or pr.problem.id}\x00{self.question.id}".encode()).digest()[:8], "little")
        base, moved = pr.draw(seed, 16), pr.draw(seed + 1, 16)
        R = self.evaluate(base)
        entry_names = [[self.free_names(r, c) for c in range(self.shape[1])] for r in range(self.shape[0])]
        free = set().union(*(n for row in entry_names for n in row))
        out = [[set() for _ in range(self.shape[1])] for _ in range(self.shape[0])]
        for name in sorted(free):
            trial = dict(base)
            trial[name] = moved[name]
            with np.errstate(all="ignore"):
                changed = ~(np.abs(self.evaluate(trial) - R) <= 1e-12 * np.maximum(1.0, np.abs(R)))
            for r in range(self.shape[0]):
                for c in range(self.shape[1]):
                    if name in entry_names[r][c] and changed[:, r, c].any():
                        out[r][c].add(name)
        return out

    def op_count(self, r: int, c: int) -> int:
        """Operations in the exact reference entry (bounds the work of a high-precision re-evaluation)."""
        if self._base is not None:  # a variant: its numbers for symbols change the count by little
            return self._base.op_count(r, c)
        key = ("ops", r, c)
        if key not in self._normal:
            self._normal[key] = int(sp.count_ops(self.exact[r, c]))
        return self._normal[key]

    def readable(self, r: int, c: int) -> sp.Expr:
        """The reference entry simplified for showing to a student (only when answers are revealed)."""
        key = ("readable", r, c)
        if key not in self._normal:
            robot = self.problem_ref.robot
            # angle sums kept whole (cos(theta1 + theta2)), as the answer key prints them: their terms
            # are the ones a student drops or flips (see ``terms``)
            # bounded by tidy's work count; the clock is only a safety net, and its firing is a stated
            # timeout rather than an unsimplified (machine-dependent) expected answer
            notes: list[str] = []
            form = tidy(self.exact[r, c], budget=SAFETY_NET_SECONDS, rates=robot.qd + robot.qdd,
                        angles=combination_angles(robot), notes=notes)
            if notes:
                raise ResourceLimitError(f"simplifying the reference answer to question {self.question.id} "
                                         f"took longer than {SAFETY_NET_SECONDS:g} s")
            self._normal[key] = form
        return self._normal[key]

    def normal(self, r: int, c: int) -> tuple:
        """The reference entry's normal form (see engine.simplify.normal_parts), computed once."""
        key = (r, c)
        if key not in self._normal:
            self._normal[key] = normal_parts(self.exact[r, c])
        return self._normal[key]

    @cached_property
    def terms(self) -> list[list[Callable[[dict], np.ndarray] | None]]:
        """Per entry, a function giving the values of each term of its expanded form (K, n_terms).

        Whether an entry is split is decided by its size before anything is expanded: at most
        :data:`TERM_SPLIT_OPS` operations, and each form's expansion at most
        :data:`TERM_SPLIT_TERMS` terms (:func:`robograde.limits.expanded_terms`); an entry with
        more than 60 distinct terms gets none. The same reference is split alike on every machine
        under any load; the wall clock is only a safety net whose firing is a stated timeout.
        """
        if self._base is not None:
            fixed = self.problem_ref.fixed
            return [[_fixed(fn, fixed) for fn in row] for row in self._base.terms]
        out = []
        for r in range(self.shape[0]):
            row = []
            for c in range(self.shape[1]):
                entry = self.exact[r, c]
                terms: list = []
                if self.op_count(r, c) <= TERM_SPLIT_OPS and expanded_terms(entry, TERM_SPLIT_TERMS) <= TERM_SPLIT_TERMS:
                    with time_budget(SAFETY_NET_SECONDS, f"splitting the reference answer to question {self.question.id} into terms"):
                        # terms of the readable form keep cos(theta1 + theta2) whole; the
                        # normal form's terms are products of single angles: try both
                        for form in (self.readable(r, c), trig_normal_form(entry)):
                            if expanded_terms(form, TERM_SPLIT_TERMS) <= TERM_SPLIT_TERMS:
                                terms += [t for t in sp.Add.make_args(sp.expand(form)) if t not in terms]
                if 1 < len(terms) <= 60:
                    row.append(_lambdify(self.problem_ref.symbols, self.problem_ref.order, sp.Matrix([list(terms)])))
                else:
                    row.append(None)
            out.append(row)
        return out

    @cached_property
    def alternatives(self) -> list[tuple[str, str, Callable[[dict], np.ndarray]]]:
        """Wrong-but-recognisable answers: (mistake code, detail, evaluator), most telling first.

        Which are derived is decided by the question and the reference's size, never by the
        clock: another frame's answer is derived when the reference has at most
        :data:`ALTERNATIVE_OPS` operations (it costs about what the reference did). The
        derivation runs under the reference's safety net (:data:`REFERENCE_BUDGET`), whose firing
        is a stated timeout, never a likely mistake silently left out (a Cartesian mass matrix
        in another frame can be expensive: hence the size limit).
        """
        if self._base is not None:
            fixed = self.problem_ref.fixed
            return [(code, detail, _fixed(fn, fixed)) for code, detail, fn in self._base.alternatives]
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
        gravity = []
        if q.ask in _GRAVITY_ASKS and any(g != 0 for g in robot.gravity):
            gravity = self._gravity_alternatives()
        if q.ask in ("linear_acceleration", "com_acceleration") and any(g != 0 for g in robot.gravity):
            g_in_frame = sp.Matrix(tmatvec(frame_pose(robot, q.frame).R, robot.gravity))
            for sign in (1, -1):
                candidates.append(("gravity_in_acceleration", "", lambda sign=sign: self.exact - sign * g_in_frame))
        if candidates and sum(self.op_count(r, c) for r in range(self.shape[0]) for c in range(self.shape[1])) > ALTERNATIVE_OPS:
            candidates = [k for k in candidates if k[0] != "wrong_frame"]  # too large to derive again (by size)
        for code, detail, build in candidates:
            try:
                with time_budget(REFERENCE_BUDGET, f"deriving a likely mistake in question {q.id}"):
                    exact = build()
                    if robot.trajectory:
                        exact = exact.xreplace(robot.trajectory_substitution())
                out.append((code, detail, _lambdify(pr.symbols, pr.order, exact)))
            except (ZeroDivisionError, ValueError):
                continue
        return out + gravity

    def _gravity_alternatives(self) -> list[tuple[str, str, Callable[[dict], np.ndarray]]]:
        """The answer with gravity left out, reversed, or along another axis of {0}, from linearity in g.

        Gravity enters Newton-Euler only as the base acceleration ^0vd_0 = -g, so G(q) is linear in
        the gravity vector g: G(q; g) = sum_k g_k G(q; e_k), with e_k the unit vectors of {0}; and
        tau = M qdd + V + G. With a gravity g' in place of g:

            G' = G(g'),   tau' = tau - G(g) + G(g'),   G_x' = J^-T G(g')   (Craig eq. 6.101)

        where G(0) = 0, G(-g) = -G(g) and G(s |g| e_a) = s |g| G(e_a). So no variant is derived
        again: G(e_a) is derived (gravity-only Newton-Euler) for the axes a the variants use, and
        for tau G(g) once more (or from the three G(e_k) when all are derived anyway): three
        derivations at most, none when only the sign flips in G. Each variant is evaluated as a
        linear combination of the answer and these columns.
        """
        robot, q, pr = self.problem_ref.robot, self.question, self.problem_ref
        g = tuple(robot.gravity)
        flipped = tuple(-x for x in g)
        magnitude = sp.sqrt(sum(x**2 for x in g))
        directions = []
        for axis in range(3):
            for sign in (1, -1):
                vec = [sp.Integer(0)] * 3
                vec[axis] = sign * magnitude
                if tuple(vec) not in (g, flipped):
                    directions.append((axis, sign, f"the answer fits gravity along {'+' if sign > 0 else '-'}{'XYZ'[axis]}0"))
        axes = sorted({axis for axis, _, _ in directions})
        # terms: (coefficient, basis); the bases are "answer" (this reference), "G" (G(g)) and the axes 0, 1, 2 (G(e_k))
        if q.ask == "joint_torques":
            g_terms = [(g[k], k) for k in range(3) if g[k] != 0] if len(axes) == 3 else [(sp.Integer(1), "G")]
            base = [(sp.Integer(1), "answer")] + [(-c, b) for c, b in g_terms]
        else:  # G or G_x: the answer is G(g) itself, and the variant G(g')
            g_terms, base = [(sp.Integer(1), "answer")], []
        options = [
            ("gravity_missing", "", base),
            ("gravity_sign", "", base + [(-c, b) for c, b in g_terms]),  # the sentence says it all
            *[("gravity_direction", detail, base + [(sign * magnitude, axis)]) for axis, sign, detail in directions],
        ]
        pose = _pose_substitution(robot, q)
        bases: dict = {"answer": self.evaluate}
        to_cartesian = None
        out = []
        for code, detail, terms in options:
            try:
                parts = []
                for coefficient, basis in terms:
                    if basis not in bases:
                        unit = g if basis == "G" else tuple(sp.Integer(1 if k == basis else 0) for k in range(3))
                        # a gravity-only Newton-Euler pass, cheaper than the reference itself: held to the
                        # reference's budget, not to a likely mistake's 2 s, so no variant depends on the load
                        with time_budget(REFERENCE_BUDGET, "deriving G for a unit gravity vector"):
                            column = _gravity_evaluator(robot, unit, q.at)
                            if q.ask == "cartesian_gravity_terms":
                                to_cartesian = to_cartesian or _inverse_transpose(pr, q, pose)
                                column = _mapped(to_cartesian, column)
                        bases[basis] = column
                    parts.append((_coefficient(pr, as_expr(coefficient).xreplace(pose)), bases[basis]))
            except (ZeroDivisionError, ValueError):  # a variant undefined here; a fired safety net propagates
                continue
            out.append((code, detail, _combination(parts, self.shape)))
        return out


_GRAVITY_ASKS = frozenset({"gravity_terms", "joint_torques", "cartesian_gravity_terms"})


def _pose_substitution(robot: Robot, question: Question) -> dict:
    """symbol -> value of a numeric question's pose (``at:``); empty for a symbolic question."""
    if question.at is None:
        return {}
    symbols = robot.symbols()
    return {symbols[name]: v for name, v in question.at if name in symbols}


@lru_cache(maxsize=64)
def gravity_column(robot: Robot, gravity: tuple, at=None) -> sp.ImmutableMatrix:
    """G(q) of ``robot`` under the gravity vector ``gravity`` (in {0}), N x 1: Newton-Euler with
    qd = qdd = 0 (Craig eqs. 6.45-6.53, base acceleration -g); trajectories and a numeric
    question's pose ``at`` substituted."""
    zeros = [sp.Integer(0)] * robot.dof
    G = sp.ImmutableMatrix(newton_euler_tau(replace(robot, gravity=tuple(gravity)), zeros, zeros, gravity=True))
    if robot.trajectory:
        G = G.xreplace(robot.trajectory_substitution())
    if at is not None:
        symbols = robot.symbols()
        G = G.xreplace({symbols[name]: v for name, v in at if name in symbols})
    return sp.ImmutableMatrix(G)


@lru_cache(maxsize=64)
def _gravity_evaluator(robot: Robot, gravity: tuple, at=None) -> Callable[[dict], np.ndarray]:
    """:func:`gravity_column` evaluated at sample values, (K, N, 1); shared by a problem's G and tau questions."""
    symbols = robot.symbols()
    return _lambdify(symbols, tuple(sorted(symbols)), gravity_column(robot, gravity, at))


def _coefficient(pr: ProblemReference, value: sp.Expr) -> float | Callable[[dict], np.ndarray]:
    """A coefficient of a linear combination: a float, or a function of the sample values (K,)."""
    if not value.free_symbols:
        return float(value)
    fn = _lambdify(pr.symbols, pr.order, sp.Matrix([[value]]))
    return lambda values: fn(values)[:, 0, 0]


def _combination(parts, shape: tuple[int, int]) -> Callable[[dict], np.ndarray]:
    """sum_j c_j B_j at the sample values, for parts (c_j, B_j): coefficients and evaluators (K, rows, cols)."""

    def evaluate(values: dict) -> np.ndarray:
        k = len(next(iter(values.values()))) if values else 1
        total = np.zeros((k, *shape))
        with np.errstate(all="ignore"):
            for coefficient, fn in parts:
                c = coefficient(values) if callable(coefficient) else coefficient
                total = total + np.reshape(c, (-1, 1, 1)) * fn(values)
        return total

    return evaluate


def _inverse_transpose(pr: ProblemReference, question: Question, pose: dict) -> Callable[[dict], np.ndarray]:
    """J^-T (the pseudo-inverse where J is not square) of the question's Jacobian at the sample values (or its pose)."""
    J = jacobian(pr.robot, question.frame, question.rows)
    if pr.robot.trajectory:
        J = J.xreplace(pr.robot.trajectory_substitution())
    J = _lambdify(pr.symbols, pr.order, sp.ImmutableMatrix(J).xreplace(pose) if pose else J)

    def evaluate(values: dict) -> np.ndarray:
        with np.errstate(all="ignore"):
            Jn = np.array(J(values), dtype=float)
            bad = ~np.isfinite(Jn).all(axis=(1, 2))  # undefined at some points: undefined there, not everywhere
            Jn[bad] = 0.0
            JinvT = np.swapaxes(np.linalg.pinv(Jn), 1, 2)
            JinvT[bad] = np.nan
            return JinvT

    return evaluate


def _mapped(matrix: Callable[[dict], np.ndarray], column: Callable[[dict], np.ndarray]) -> Callable[[dict], np.ndarray]:
    """matrix @ column at the sample values."""
    return lambda values: matrix(values) @ column(values)


def _cartesian_numeric(pr: ProblemReference, question: Question) -> Callable[[dict], np.ndarray]:
    """M_x, V_x or G_x (Craig eqs. 6.99-6.101) evaluated with numpy from J, Jdot, M, V, G at the sample points.

    Cheaper than the symbolic inverse, and used for the likely-mistake check of another frame.
    A numeric question (``at:``) is evaluated at its pose, whatever the sample values; there M, V
    and G come from the numeric Newton-Euler path when the pose gives every value they need, so
    no symbolic M is derived at all.
    """
    robot = pr.robot
    J = _lambdify(pr.symbols, pr.order, jacobian(robot, question.frame, question.rows))
    Jd = _lambdify(pr.symbols, pr.order, jacobian_derivative(robot, question.frame, question.rows))
    numeric = _dynamics_at_pose(robot, question)
    if numeric is not None:
        M, V, G = (lambda values, m=m: m[None] for m in numeric)  # (1, ...): broadcast over the samples
    else:
        M, V, G = _kernel_dynamics(robot)  # the compiled kernel, not the expanded symbolic M, V, G
    qd_names = [j.qd.name for j in robot.joints]

    def evaluate(values: dict) -> np.ndarray:
        with np.errstate(all="ignore"):
            Jn = np.array(J(values), dtype=float)
            bad = ~np.isfinite(Jn).all(axis=(1, 2))  # undefined at some points: undefined there, not everywhere
            Jn[bad] = 0.0
            Jinv = np.linalg.pinv(Jn)
            Jinv[bad] = np.nan
            JinvT = np.swapaxes(Jinv, 1, 2)
            if question.ask == "cartesian_mass_matrix":
                return JinvT @ M(values) @ Jinv
            if question.ask == "cartesian_gravity_terms":
                return JinvT @ G(values)
            qd = np.stack([values[n] for n in qd_names], axis=-1)[..., None]
            return JinvT @ (V(values) - M(values) @ Jinv @ Jd(values) @ qd)

    if question.at is None:
        return evaluate
    return _fixed(evaluate, {name: float(v) for name, v in question.at if name in pr.symbols})


def _kernel_dynamics(robot: Robot) -> tuple[Callable[[dict], np.ndarray], ...]:
    """M, V, G as functions of the sample values (K, N, N), (K, N, 1), (K, N, 1), by the robot's compiled kernel."""
    kernel = compile_kernel(robot)
    return tuple((lambda values, k=k: kernel.dynamics_at(values)[k]) for k in range(3))


def _dynamics_at_pose(robot: Robot, question: Question) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(M, V, G) at a numeric question's pose by the numeric path: (N, N), (N, 1), (N, 1) floats;
    None for a symbolic question, a trajectory, or a pose that leaves a value open (a varied parameter)."""
    if question.at is None or robot.trajectory:
        return None
    values = {name: float(v) for name, v in question.at}
    params = {p.name for p in robot.parameters}
    if not ({j.variable for j in robot.joints} | params) <= values.keys():
        return None
    nrobot = compile_robot(robot, {name: values[name] for name in params})
    q = [[values[j.variable] for j in robot.joints]]
    qd = [[values.get(j.qd.name, 0.0) for j in robot.joints]]  # V_x needs them given (else the reference fails)
    M, V, G = nrobot.dynamics(q, qd)
    return M[0], V[0].reshape(-1, 1), G[0].reshape(-1, 1)


_FRAME_ASKS = frozenset(
    {
        "angular_velocity", "angular_acceleration", "linear_velocity", "linear_acceleration",
        "com_velocity", "com_acceleration", "jacobian", "jacobian_derivative",
        "cartesian_mass_matrix", "cartesian_velocity_terms", "cartesian_gravity_terms",
    }
)

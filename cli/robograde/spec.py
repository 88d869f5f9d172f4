"""Problem specifications: YAML problem files as validated, frozen value objects.

A problem file describes a manipulator (a DH table, joint types, link masses,
centres of mass, inertia tensors, gravity, an optional tool point) and the
questions asked about it. :meth:`ProblemSpec.from_file` reads one;
:meth:`ProblemSpec.from_mapping` validates already-parsed data. Every
complaint names the file and the YAML path and says what was expected.
Complaints are gathered, not stopped at: every structural complaint of a
file comes in one :class:`SpecError`; the checks that need a sound
structure (symbols, the built robot, aliases) follow once it is sound.

Expressions in a problem file (``l1 + 0.2``, ``pi/2``, ``90deg``) are read by
the whitelist parser of :mod:`robograde.safeexpr`, never evaluated as code.

Some slips are refused rather than solved: a DH angle written as a bare
number of degrees (``alpha: 90``), a symbol missing from a ``parameters:``
section, a joint variable in an entry that must be constant (a prismatic
row's ``theta``), and, for ``robograde check``, a problem and a submission
given the other way round.
"""

from __future__ import annotations

import copy
import hashlib
import keyword
import math
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import sympy as sp

from .errors import Complaint, FormulaError, PackGivenError, SpecError
from .safeexpr import Formula, parse_formula
from .verdicts import MISTAKES
from .yamlio import YamlLimits, load_yaml, read_text, top_level_keys

__all__ = [
    "ASKS",
    "STATUSES",
    "Expectation",
    "FeedbackRule",
    "Joint",
    "Link",
    "Parameter",
    "ProblemSpec",
    "Question",
    "QuestionTest",
    "Robot",
    "Tolerance",
    "Vary",
    "load_tests",
    "question_shape",
    "rate_names",
]

#: What a question may ask, with the keys each kind requires and allows.
ASKS: Mapping[str, tuple[frozenset[str], frozenset[str]]] = {
    "mass_matrix": (frozenset(), frozenset()),
    "velocity_terms": (frozenset(), frozenset()),
    "gravity_terms": (frozenset(), frozenset()),
    "joint_torques": (frozenset(), frozenset()),
    "transform": (frozenset({"from", "to"}), frozenset()),
    "rotation": (frozenset({"from", "to"}), frozenset()),
    "position": (frozenset({"from", "to"}), frozenset()),
    "angular_velocity": (frozenset({"link", "frame"}), frozenset()),
    "angular_acceleration": (frozenset({"link", "frame"}), frozenset()),
    "linear_velocity": (frozenset({"link", "frame"}), frozenset()),
    "linear_acceleration": (frozenset({"link", "frame"}), frozenset()),
    "com_velocity": (frozenset({"link", "frame"}), frozenset()),
    "com_acceleration": (frozenset({"link", "frame"}), frozenset()),
    "jacobian": (frozenset({"frame"}), frozenset({"rows"})),
    "jacobian_derivative": (frozenset({"frame"}), frozenset({"rows"})),
    "cartesian_mass_matrix": (frozenset({"frame"}), frozenset({"rows"})),
    "cartesian_velocity_terms": (frozenset({"frame"}), frozenset({"rows"})),
    "cartesian_gravity_terms": (frozenset({"frame"}), frozenset({"rows"})),
}

_QUESTION_KEYS = frozenset({
    "id", "ask", "points", "scoring", "title", "prompt", "from", "to", "link", "frame", "rows",
    "at", "tolerance", "sigfigs", "feedback",
})
_TOP_KEYS = frozenset(
    {
        "id", "title", "description", "convention", "parameters", "joints", "links", "gravity",
        "tool", "trajectory", "questions", "aliases", "scoring", "reveal", "notes",
        "tolerance", "sigfigs", "tests",
    }
)
_JOINT_KEYS = frozenset({"type", "variable", "alpha", "a", "d", "theta", "name", "range"})
_LINK_KEYS = frozenset({"mass", "com", "inertia", "name"})
_PARAM_KEYS = frozenset({"positive", "sample", "range", "description", "vary", "step"})
#: Keys of a numeric question's ``tolerance:`` (the short spellings are accepted too).
_TOLERANCE_KEYS = {"relative": "relative", "rel": "relative", "absolute": "absolute", "abs": "absolute"}
#: The tolerance of a numeric question that states none (nor ``sigfigs``), and of the problem's default.
DEFAULT_RELATIVE = 0.001
#: A grid of a varied parameter holds at most this many values.
MAX_GRID = 1_000_000
#: Keys of a feedback rule, and of its ``when:``.
_RULE_KEYS = frozenset({"when", "say", "message", "points", "credit", "mistake", "answer", "equals", "entry"})
_WHEN_KEYS = frozenset({"mistake", "answer", "equals", "entry"})
#: Keys of a question test, and of one question's expectation in it.
_TEST_KEYS = frozenset({"name", "answers", "answer", "expect", "score", "student"})
_EXPECT_KEYS = frozenset({"status", "mistakes", "score", "says"})
#: The statuses a question can end in (what a test may expect).
STATUSES = ("correct", "partial", "incorrect", "invalid", "missing")
_ENTRY = re.compile(r"\s*([A-Za-z0-9][A-Za-z0-9_.\-]*)\s*(?:\[\s*(\d+)\s*(?:,\s*(\d+)\s*)?\])?\s*\Z")
_JOINT_TYPES = {"revolute": "revolute", "r": "revolute", "prismatic": "prismatic", "p": "prismatic"}
#: Names of the six rows of a Jacobian or Cartesian quantity (linear velocity, then angular).
_ROW_NAMES = {"vx": 0, "vy": 1, "vz": 2, "wx": 3, "wy": 4, "wz": 5}
_SCORINGS = ("per_entry", "every_entry", "all_or_nothing")
_FUNCTIONS = frozenset(
    "sin cos tan sec csc cot asin acos atan atan2 sinh cosh tanh exp log sqrt Abs sign".split()
)
_RESERVED = frozenset({"pi", "E", "t"}) | _FUNCTIONS
_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
#: Names that look like a joint variable (theta3, th3, q3, q_3) in an entry that must be constant.
_VARIABLE_LIKE = re.compile(r"(?:theta|Theta|th|q)_?[0-9]+\Z")
#: A bare number of radians larger than this in a DH angle is almost certainly degrees.
_MAX_BARE_RADIANS = 2 * math.pi
#: Top-level keys that only a problem file has / that a submission file has.
_PROBLEM_KEYS = frozenset({"joints", "questions", "links"})
_SUBMISSION_KEY = "answers"
_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]*\Z")

#: The time symbol of prescribed trajectories.
TIME = sp.Symbol("t", real=True)


def rate_names(variable: str) -> tuple[str, str]:
    """Return the names of the first and second time derivatives of a joint variable."""
    return f"{variable}_dot", f"{variable}_ddot"


@dataclass(frozen=True)
class Vary:
    """How a parameter varies per student (``vary:``): a grid ``low, low + step, ...`` up to
    ``high``, or a list of ``choices``. Values are exact (decimals are rationals, ``30deg`` is
    pi/6); ``degrees`` tells that they were written in degrees (and are shown so).
    :mod:`robograde.variants` draws one of them per student."""

    count: int
    low: sp.Expr | None = None
    step: sp.Expr | None = None
    choices: tuple[sp.Expr, ...] = ()
    degrees: bool = False

    def value(self, k: int) -> sp.Expr:
        """The k-th value (0 <= k < count)."""
        if not 0 <= k < self.count:
            raise IndexError(k)
        return self.choices[k] if self.choices else sp.Add(self.low, k * self.step)

    def span(self) -> tuple[float, float]:
        """The smallest and the largest value, as floats."""
        if self.choices:
            numbers = [float(v) for v in self.choices]
            return (min(numbers), max(numbers))
        return (float(self.low), float(self.value(self.count - 1)))


@dataclass(frozen=True)
class Parameter:
    """A constant symbol of the problem, with its assumptions and sample range (and, when it
    varies per student, how: ``vary``)."""

    name: str
    symbol: sp.Symbol
    positive: bool = False
    sample: tuple[float, float] | None = None
    description: str = ""
    vary: Vary | None = None

    def sample_range(self) -> tuple[float, float]:
        """The range numeric checks draw this parameter from (a varied one: the span of its values)."""
        if self.sample is not None:
            return self.sample
        if self.vary is not None:
            low, high = self.vary.span()
            if high - low > 1e-9 * max(1.0, abs(high)):
                return (low, high)
        return (0.5, 2.0) if self.positive else (-2.0, 2.0)


@dataclass(frozen=True)
class Joint:
    """One row of the DH table and the joint it moves.

    For ``convention: modified`` (Craig) the row is (alpha_{i-1}, a_{i-1},
    d_i, theta_i) and ^{i-1}T_i = Rx(alpha) Dx(a) Rz(theta) Dz(d) (Craig
    eq. 3.6); for ``standard`` it is (theta_i, d_i, a_i, alpha_i) and
    ^{i-1}T_i = Rz(theta) Dz(d) Dx(a) Rx(alpha).
    """

    index: int
    type: str
    variable: str
    q: sp.Symbol
    qd: sp.Symbol
    qdd: sp.Symbol
    alpha: sp.Expr
    a: sp.Expr
    d: sp.Expr
    theta: sp.Expr
    #: the joint variable's domain [low, high] (radians or length), when the problem declares one;
    #: otherwise a revolute joint turns over [-pi, pi] and a prismatic one slides over [-2, 2]
    range: tuple[float, float] | None = None

    @property
    def is_revolute(self) -> bool:
        return self.type == "revolute"


@dataclass(frozen=True)
class Link:
    """Mass properties of link i: m_i, ^iP_{C_i}, and ^{C_i}I_i (about the centre of mass)."""

    index: int
    mass: sp.Expr
    com: tuple[sp.Expr, sp.Expr, sp.Expr]
    inertia: sp.ImmutableMatrix


@dataclass(frozen=True)
class Robot:
    """A serial manipulator: joints, links, gravity in {0}, tool point in {N}.

    ``trajectory`` maps a joint variable to a prescribed function of time
    ``t``; answers are then expressed in ``t``.
    """

    convention: str
    joints: tuple[Joint, ...]
    links: tuple[Link, ...]
    gravity: tuple[sp.Expr, sp.Expr, sp.Expr]
    tool: tuple[sp.Expr, sp.Expr, sp.Expr]
    parameters: tuple[Parameter, ...]
    trajectory: tuple[tuple[str, sp.Expr], ...] = ()

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def q(self) -> tuple[sp.Symbol, ...]:
        return tuple(j.q for j in self.joints)

    @property
    def qd(self) -> tuple[sp.Symbol, ...]:
        return tuple(j.qd for j in self.joints)

    @property
    def qdd(self) -> tuple[sp.Symbol, ...]:
        return tuple(j.qdd for j in self.joints)

    def symbols(self) -> dict[str, sp.Symbol]:
        """Every symbol an answer may use, by name: parameters, joint variables, rates, ``t``."""
        table: dict[str, sp.Symbol] = {p.name: p.symbol for p in self.parameters}
        for j in self.joints:
            table[j.variable] = j.q
            table[j.qd.name] = j.qd
            table[j.qdd.name] = j.qdd
        if self.trajectory:
            table["t"] = TIME
        return table

    def trajectory_substitution(self) -> dict[sp.Symbol, sp.Expr]:
        """q, qd, qdd -> their functions of t, for the prescribed joints."""
        out: dict[sp.Symbol, sp.Expr] = {}
        by_name = {j.variable: j for j in self.joints}
        for name, expr in self.trajectory:
            joint = by_name[name]
            out[joint.q] = expr
            out[joint.qd] = sp.diff(expr, TIME)
            out[joint.qdd] = sp.diff(expr, TIME, 2)
        return out


@dataclass(frozen=True)
class Tolerance:
    """How close a number must be to the correct value, in a numeric question (``at:``):
    ``|answer - correct| <= absolute + relative |correct|``, or agreement to ``sigfigs``
    significant figures (``|answer - correct| <= half a unit in the last figure``)."""

    relative: float = 0.0
    absolute: float = 0.0
    sigfigs: int | None = None

    def describe(self) -> str:
        """As students read it: 'within 1% (relative)', 'to 3 significant figures'."""
        if self.sigfigs is not None:
            return f"to {self.sigfigs} significant figure{'s' if self.sigfigs != 1 else ''}"
        parts = []
        if self.relative:
            parts.append(f"{_percent(self.relative)} (relative)")
        if self.absolute:
            parts.append(f"{self.absolute:g} (absolute)")
        return "within " + " + ".join(parts) if parts else "exactly"

    def bound(self, correct: np.ndarray, floor: float) -> np.ndarray:
        """The largest |answer - correct| allowed, entry by entry (``floor``: below it a value is 0)."""
        b = np.abs(np.asarray(correct, dtype=float))
        if self.sigfigs is not None:
            with np.errstate(divide="ignore"):
                exponent = np.floor(np.log10(np.where(b > floor, b, 1.0)))
            half_unit = 0.5 * 10.0 ** (exponent - self.sigfigs + 1) * (1 + 1e-9)
            return np.where(b > floor, half_unit, floor)
        return np.maximum(self.absolute + self.relative * b, floor)


def _percent(x: float) -> str:
    return f"{x * 100:g}%"


@dataclass(frozen=True)
class FeedbackRule:
    """An instructor's feedback for an anticipated answer (a question's ``feedback:``).

    It matches when the verdict has the ``mistake`` code (for ``entry`` only: that entry's), or
    when the answer (``entry``: that entry) equals ``answer``, compared as answers are graded,
    never by text. A matching rule's ``say`` is added to the feedback; with ``points`` (or
    ``credit``, a share of the question's points) the rule also raises the question's score to
    that, when the comparison gives less (a rule never lowers a score).
    """

    index: int
    say: str
    mistake: str | None = None
    answer: tuple[tuple[Formula, ...], ...] | None = None
    entry: tuple[int, int] | None = None
    points: float | None = None
    credit: float | None = None
    #: where the rule is in the problem file (for messages): questions[k].feedback[j]
    path: tuple = field(default=(), compare=False)

    def score(self, max_points: float) -> float | None:
        """The question's score when this rule matches (None: the score is the grade's)."""
        if self.points is not None:
            return self.points
        if self.credit is not None:
            return round(self.credit * max_points, 6)
        return None


@dataclass(frozen=True)
class Question:
    """One question of a problem: what is asked, of which link or frame, for how many points.

    A numeric question has ``at`` (values for every symbol its answer depends on) and asks for
    numbers, judged to its ``tolerance``.
    """

    id: str
    ask: str
    points: float
    scoring: str
    title: str = ""
    link: int | None = None
    frame: int | None = None
    from_frame: int | None = None
    to_frame: int | None = None
    rows: tuple[int, ...] | None = None
    at: tuple[tuple[str, sp.Expr], ...] | None = None
    #: the values of ``at`` as written (``30deg``)
    at_text: tuple[tuple[str, str], ...] = ()
    tolerance: Tolerance | None = None
    feedback: tuple[FeedbackRule, ...] = field(default=(), compare=False)
    #: the question's position in the problem file's ``questions:`` list
    index: int = field(default=-1, compare=False)

    @property
    def numeric(self) -> bool:
        return self.at is not None

    def pose_text(self) -> str:
        """'theta1 = 30deg, theta2 = 45deg' (empty for a symbolic question)."""
        return ", ".join(f"{name} = {text}" for name, text in self.at_text)


@dataclass(frozen=True)
class Expectation:
    """What a question test expects of one question: its status, mistake codes among those
    found, its score, and a text its feedback contains (``says``)."""

    status: str | None = None
    mistakes: tuple[str, ...] = ()
    score: float | None = None
    says: str | None = None


@dataclass(frozen=True)
class QuestionTest:
    """A test answer for the key (the problem's ``tests:``), and what grading it must give.

    ``answers`` are YAML values as in a submission; with a varied problem they may use the
    varied parameters, replaced by each variant's numbers.
    """

    index: int
    name: str
    answers: tuple[tuple[str, Any], ...]
    expect: tuple[tuple[str, Expectation], ...] = ()
    score: float | None = None
    student: str | None = None
    path: tuple = field(default=(), compare=False)
    #: the file of a test given apart from the problem (``verify --tests FILE``); None: the problem's own
    source: str | None = field(default=None, compare=False)


@dataclass(frozen=True)
class ProblemSpec:
    """A validated problem: the robot, its questions and grading policy."""

    id: str
    title: str
    robot: Robot
    questions: tuple[Question, ...]
    aliases: tuple[tuple[str, str], ...] = ()
    reveal: bool = True
    source: str | None = None
    digest: str = ""
    description: str = ""
    tests: tuple[QuestionTest, ...] = field(default=(), compare=False)
    #: the validated YAML data (for :mod:`robograde.variants`), and where each symbol is used in it:
    #: name -> ((YAML path, how the entry is read: "formula", "angle" or "rule"), ...)
    document: Any = field(default=None, compare=False, repr=False)
    uses: tuple[tuple[str, tuple[tuple[tuple, str], ...]], ...] = field(default=(), compare=False, repr=False)

    @property
    def variation(self) -> tuple[Parameter, ...]:
        """The parameters that vary per student (``vary:``), in name order."""
        return tuple(p for p in self.robot.parameters if p.vary is not None)

    def question(self, qid: str) -> Question:
        """The question with id ``qid``; a SpecError naming the known ids otherwise."""
        for q in self.questions:
            if q.id == qid:
                return q
        known = ", ".join(q.id for q in self.questions) or "none"
        raise SpecError.at(self.source, ("questions",), f"no question {qid!r}; this problem has: {known}")

    @classmethod
    def from_file(
        cls, path: str | os.PathLike, *, limits: YamlLimits = YamlLimits(), submission: str | os.PathLike | None = None
    ) -> "ProblemSpec":
        """Read and validate a problem file.

        ``submission`` is the submission file given with it (``robograde
        check PROBLEM SUBMISSION``): when the problem does not load and the
        two files look swapped, the one error says so.
        """
        source = os.fspath(path)
        try:
            text = read_text(source, error=SpecError, max_bytes=limits.max_bytes)
            return cls.from_text(text, source=source, limits=limits)
        except SpecError:
            if _sealed_pack(source):  # robograde seal's output: one line saying so, not every key it lacks
                raise PackGivenError(source) from None
            hint = None if submission is None else _swapped(source, os.fspath(submission), limits)
            if hint is None:
                raise
            raise SpecError.at(source, (), hint) from None

    @classmethod
    def from_text(cls, text: str, *, source: str | None = None, limits: YamlLimits = YamlLimits()) -> "ProblemSpec":
        """Validate a problem given as YAML text."""
        data = load_yaml(text, source=source, error=SpecError, limits=limits)
        digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
        return cls.from_mapping(data, source=source, digest=digest)

    @classmethod
    def from_mapping(cls, data: Any, *, source: str | None = None, digest: str = "") -> "ProblemSpec":
        """Validate parsed YAML data (a mapping) and build the problem."""
        return _Builder(source).build(data, digest)


# --------------------------------------------------------------------------- validation


class _Builder:
    """Collects every complaint about one problem file, then builds or raises."""

    def __init__(self, source: str | None):
        self.source = source
        self.complaints: list[Complaint] = []
        self.declares_parameters = False  # a parameters: section makes every symbol need a declaration
        self.names_seen: dict[str, tuple] = {}  # name -> first YAML path using it
        self.name_uses: dict[str, list[tuple]] = {}  # name -> every YAML path using it
        self.modes: dict[tuple, str] = {}  # YAML path of an entry with names -> how it is read (formula, angle)
        self.rule_uses: list[tuple[str, tuple]] = []  # (name, YAML path) in feedback rules' expressions

    def fail(self, path: Sequence, message: str) -> None:
        self.complaints.append(Complaint(self.source, path, message))

    # -- primitive readers ------------------------------------------------------

    def mapping(self, value: Any, path: Sequence, allowed: frozenset[str], what: str) -> dict | None:
        if not isinstance(value, dict):
            self.fail(path, f"expected a mapping ({what}), got {_show(value)}")
            return None
        for key in value:
            if not isinstance(key, str):
                self.fail(path, f"keys must be text, got {_show(key)}")
            elif key not in allowed:
                hint = nearest(key, allowed)
                self.fail(
                    [*path, key],
                    f"unknown key{f'; did you mean {hint!r}' if hint else ''} (allowed: {', '.join(sorted(allowed))})",
                )
        return value

    def formula(self, value: Any, path: Sequence, *, degrees: bool = False) -> Formula | None:
        """Read a number or an expression (never evaluated as code)."""
        expected = "a number, an expression or '90deg'" if degrees else "a number or an expression"
        if isinstance(value, bool) or value is None or isinstance(value, (list, dict)):
            self.fail(path, f"expected {expected}, got {_show(value)}")
            return None
        if isinstance(value, float):
            if not math.isfinite(value):
                self.fail(path, f"expected a finite number, got {value}")
                return None
            text = repr(value)
        elif isinstance(value, int):
            text = str(value)
        elif isinstance(value, str):
            text = value
        else:
            self.fail(path, f"expected {expected}, got {_show(value)}")
            return None
        try:
            formula = parse_formula(text, degrees=degrees)
        except FormulaError as exc:
            self.fail(path, f"expected {expected}: {exc}")
            return None
        if formula.is_constant() and not np.all(np.isfinite(formula.evaluate({}))):
            self.fail(path, f"expected a finite real number, got {text!r}, which is undefined")
            return None
        for name in formula.names:
            self.names_seen.setdefault(name, tuple(path))
            self.name_uses.setdefault(name, []).append(tuple(path))
        if formula.names:
            self.modes[tuple(path)] = "angle" if degrees else "formula"
        return formula

    def constant(self, value: Any, path: Sequence, *, degrees: bool = True, what: str = "a number") -> sp.Expr | None:
        """A constant: a number or an expression of numbers (``pi/6``, ``30deg``), exact and finite."""
        if isinstance(value, bool) or value is None or isinstance(value, (list, dict)):
            self.fail(path, f"expected {what}, got {_show(value)}")
            return None
        if isinstance(value, float) and not math.isfinite(value):
            self.fail(path, f"expected a finite number, got {value}")
            return None
        text = repr(value) if isinstance(value, float) else str(value)
        try:
            f = parse_formula(text, degrees=degrees)
        except FormulaError as exc:
            self.fail(path, f"expected {what}: {exc}")
            return None
        if f.names:
            self.fail(path, f"expected {what} (numbers only), got {text!r}, which uses {', '.join(sorted(f.names))}")
            return None
        x = f.to_sympy()
        if not (x.is_real and x.is_finite):
            self.fail(path, f"expected a finite real number, got {text!r}")
            return None
        return x

    def vector(self, value: Any, path: Sequence, what: str) -> list[Formula | None] | None:
        if not isinstance(value, list) or len(value) != 3:
            self.fail(path, f"expected {what}: a list of three numbers or expressions, got {_show(value)}")
            return None
        return [self.formula(v, [*path, k]) for k, v in enumerate(value)]

    def frame_index(self, value: Any, path: Sequence, n: int, *, lowest: int = 0) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int) or not lowest <= value <= n:
            self.fail(path, f"expected a frame number from {lowest} to {n}, got {_show(value)}")
            return None
        return value

    # -- the file ---------------------------------------------------------------

    def build(self, data: Any, digest: str) -> ProblemSpec:
        top = self.mapping(data, (), _TOP_KEYS, "a problem")
        if top is None:
            raise SpecError(self.complaints)

        pid = top.get("id")
        if pid is None:
            pid = Path(self.source).stem if self.source else "problem"
        if not isinstance(pid, str) or not _ID.match(pid):
            self.fail(("id",), f"expected an identifier (letters, digits, '-', '_', '.'), got {_show(pid)}")
            pid = "problem"
        title = top.get("title", "")
        if not isinstance(title, str):
            self.fail(("title",), f"expected text, got {_show(title)}")
            title = ""
        description = top.get("description", "")
        if not isinstance(description, str):
            self.fail(("description",), f"expected text, got {_show(description)}")
            description = ""

        convention = top.get("convention", "modified")
        if convention not in ("modified", "standard"):
            self.fail(("convention",), f"expected 'modified' (Craig) or 'standard', got {_show(convention)}")
            convention = "modified"

        raw_joints = top.get("joints")
        if not isinstance(raw_joints, list) or not raw_joints:
            self.fail(("joints",), f"expected a non-empty list of DH rows, got {_show(raw_joints)}")
            raw_joints = []
        joints = [self.joint(j, k, convention) for k, j in enumerate(raw_joints)]
        variables = [j["variable"] for j in joints if j is not None]
        if len(set(variables)) != len(variables):
            self.fail(("joints",), f"joint variables must be distinct, got {variables}")

        raw_links = top.get("links")
        if not isinstance(raw_links, list):
            self.fail(("links",), f"expected a list with one entry per joint, got {_show(raw_links)}")
            raw_links = []
        elif len(raw_links) != len(raw_joints):
            self.fail(("links",), f"expected one link per joint ({len(raw_joints)}), got {len(raw_links)}")
        links = [self.link(v, k) for k, v in enumerate(raw_links)]

        gravity = self.vector(top.get("gravity", [0, 0, 0]), ("gravity",), "the gravitational acceleration in {0}")
        tool = None
        if "tool" in top:
            raw_tool = self.mapping(top["tool"], ("tool",), frozenset({"position"}), "the tool point")
            if raw_tool is not None:
                tool = self.vector(raw_tool.get("position"), ("tool", "position"), "the tool point in frame {N}")

        trajectory: dict[str, Formula] = {}
        raw_traj = top.get("trajectory", {})
        if isinstance(raw_traj, dict):
            for name, expr in raw_traj.items():
                if name not in variables:
                    self.fail(("trajectory", name), f"not a joint variable; the joint variables are {variables}")
                    continue
                f = self.formula(expr, ("trajectory", name))
                if f is not None:
                    trajectory[name] = f
        else:
            self.fail(("trajectory",), f"expected a mapping from joint variables to functions of t, got {_show(raw_traj)}")

        self.declares_parameters = "parameters" in top
        declared = self.parameters(top.get("parameters", {}))
        self.constant_entries(joints, declared)
        aliases = self.aliases(top.get("aliases", {}))
        scoring = top.get("scoring", "per_entry")
        if scoring not in _SCORINGS:
            self.fail(("scoring",), f"expected one of {', '.join(_SCORINGS)}, got {_show(scoring)}")
            scoring = "per_entry"
        reveal = top.get("reveal", True)
        if not isinstance(reveal, bool):
            self.fail(("reveal",), f"expected true or false, got {_show(reveal)}")
            reveal = True

        default_tolerance = self.tolerance(top, (), None)
        n = len(raw_joints)
        questions = self.questions(top.get("questions"), n, scoring, default_tolerance)
        if "tests" in top and not isinstance(top["tests"], list):
            self.fail(("tests",), f"expected a list of tests ({{name, answers, expect}}), got {_show(top['tests'])}")
        if self.complaints:
            raise SpecError(self.complaints)

        robot = self.robot(convention, joints, links, gravity, tool, trajectory, declared, variables)
        if self.complaints:
            raise SpecError(self.complaints)
        symbols = robot.symbols()
        for alias, target in aliases:
            if target not in symbols:
                self.fail(("aliases", alias), f"target {target!r} is not a symbol of this problem")
            if alias in symbols:
                self.fail(("aliases", alias), f"{alias!r} is already a symbol of this problem")
        if self.complaints:
            raise SpecError(self.complaints)
        questions = self.finish_questions(questions, top["questions"], robot, aliases)
        tests = self.tests(top.get("tests", []), questions)
        if self.complaints:
            raise SpecError(self.complaints)
        uses = {name: [(path, self.modes.get(path, "formula")) for path in paths] for name, paths in self.name_uses.items()}
        for name, path in self.rule_uses:
            uses.setdefault(name, []).append((path, "rule"))
        return ProblemSpec(
            id=pid,
            title=title,
            robot=robot,
            questions=tuple(questions),
            aliases=tuple(aliases),
            reveal=reveal,
            source=self.source,
            digest=digest,
            description=description,
            tests=tests,
            document=_plain(data),
            uses=tuple((name, tuple(paths)) for name, paths in sorted(uses.items())),
        )

    # -- numeric questions, feedback rules, tests (need the built robot) -----------

    def tolerance(self, raw: dict, path: Sequence, default: Tolerance | None) -> Tolerance | None:
        """``tolerance: {relative: r, absolute: a}`` or ``sigfigs: n`` of a question (or of the problem:
        the default of its numeric questions); ``default`` when neither is given."""
        has_tol, has_fig = "tolerance" in raw, "sigfigs" in raw
        if has_tol and has_fig:
            self.fail([*path, "sigfigs"], "give either tolerance or sigfigs, not both")
            return default
        if has_fig:
            n = raw["sigfigs"]
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 15:
                self.fail([*path, "sigfigs"], f"expected a number of significant figures from 1 to 15, got {_show(n)}")
                return default
            return Tolerance(sigfigs=n)
        if not has_tol:
            return default
        tpath = [*path, "tolerance"]
        t = raw["tolerance"]
        if not isinstance(t, dict) or not t:
            self.fail(tpath, f"expected {{relative: 0.01}} and/or {{absolute: 0.001}}, got {_show(t)}")
            return default
        out: dict[str, float] = {}
        for key, value in t.items():
            meant = _TOLERANCE_KEYS.get(key) if isinstance(key, str) else None
            if meant is None:
                hint = nearest(str(key), _TOLERANCE_KEYS)
                self.fail([*tpath, str(key)], f"unknown key{f'; did you mean {hint!r}' if hint else ''} "
                          "(allowed: relative (or rel), absolute (or abs))")
                continue
            if meant in out:
                self.fail([*tpath, str(key)], f"{meant} is given twice")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                self.fail([*tpath, str(key)], f"expected a number >= 0, got {_show(value)}")
                continue
            if meant == "relative" and value >= 1:
                self.fail([*tpath, str(key)], f"a relative tolerance is a fraction (0.01 is 1%), got {_show(value)}")
                continue
            out[meant] = float(value)
        if not out or not any(out.values()):
            if out:
                self.fail(tpath, "a tolerance of 0 accepts only the exact number; give a positive tolerance")
            return default
        return Tolerance(relative=out.get("relative", 0.0), absolute=out.get("absolute", 0.0))

    def finish_questions(self, questions: list[Question], raw: list, robot: Robot, aliases) -> list[Question]:
        """Each question with its pose (``at:``, checked against the robot's symbols) and feedback rules."""
        out = []
        for q, item in zip(questions, raw):
            path = ("questions", q.index)
            changes: dict[str, Any] = {}
            if "at" in item:
                pose = self.pose(item["at"], [*path, "at"], robot)
                if pose is not None:
                    changes["at"], changes["at_text"] = pose
            elif "tolerance" in item or "sigfigs" in item:
                key = "tolerance" if "tolerance" in item else "sigfigs"
                self.fail([*path, key], "a tolerance is for a numeric question: give the values of the symbols under at:")
            if "at" not in item:
                changes["tolerance"] = None
            if "feedback" in item:
                shape = question_shape(q, robot.dof)
                changes["feedback"] = self.rules(item["feedback"], [*path, "feedback"], q, shape, robot, aliases)
            out.append(replace(q, **changes) if changes else q)
        return out

    def pose(self, raw: Any, path: Sequence, robot: Robot) -> tuple[tuple, tuple] | None:
        if not isinstance(raw, dict) or not raw:
            self.fail(path, f"expected the values of the symbols, such as {{theta1: 30deg, theta1_dot: 0}}, got {_show(raw)}")
            return None
        symbols = robot.symbols()
        varied = {p.name for p in robot.parameters if p.vary is not None}
        prescribed = {s.name for s in robot.trajectory_substitution()}
        values, texts = [], []
        for name, value in raw.items():
            where = [*path, str(name)]
            if not isinstance(name, str) or name not in symbols:
                hint = _similar(str(name), symbols)
                self.fail(where, f"{str(name)!r} is not a symbol of this problem{f'; did you mean {hint!r}?' if hint else ''} "
                          f"(symbols: {', '.join(sorted(symbols))})")
                continue
            if name in varied:
                self.fail(where, f"{name!r} varies per student (vary:); its value is each student's own and cannot be fixed here")
                continue
            if name in prescribed:
                self.fail(where, f"{name!r} follows the prescribed trajectory; give a value of t instead")
                continue
            x = self.constant(value, where, degrees=True, what="a number, an expression of numbers or '30deg'")
            if x is not None:
                values.append((name, x))
                texts.append((name, repr(value) if isinstance(value, float) else str(value)))
        return tuple(values), tuple(texts)

    def rules(self, raw: Any, path: Sequence, question: Question, shape: tuple[int, int], robot: Robot, aliases) -> tuple:
        if not isinstance(raw, list) or not raw:
            self.fail(path, "expected a list of rules such as [{when: {mistake: gravity_sign}, say: \"...\"}]"
                      f", got {_show(raw)}")
            return ()
        out = []
        for j, item in enumerate(raw):
            rule = self.rule(item, (*path, j), question, shape, robot, aliases, j)
            if rule is not None:
                out.append(rule)
        return tuple(out)

    def rule(self, item: Any, path: tuple, question: Question, shape, robot: Robot, aliases, j: int) -> FeedbackRule | None:
        item = self.mapping(item, path, _RULE_KEYS, "a rule {when: {...}, say: \"...\"}")
        if item is None:
            return None
        matchers: dict[str, Any] = {}
        mpath: tuple = path
        flat = {k: item[k] for k in _WHEN_KEYS if k in item}
        if "when" in item:
            if flat:
                self.fail([*path, sorted(flat)[0]], "put the condition under when: (or leave when: out), not both")
                return None
            mpath = (*path, "when")
            when = self.mapping(item["when"], mpath, _WHEN_KEYS, "a condition such as {mistake: gravity_sign}")
            if when is None:
                return None
            matchers = dict(when)
        else:
            matchers = flat
        say = item.get("say", item.get("message"))
        if "say" in item and "message" in item:
            self.fail([*path, "message"], "give the text once, as say: (message: means the same)")
        if not isinstance(say, str) or not say.strip():
            self.fail([*path, "say"], f"expected the text to show the student, got {_show(say)}")
            say = ""
        if "answer" in matchers and "equals" in matchers:
            self.fail([*mpath, "equals"], "give answer: or equals: (they mean the same), not both")
            return None
        expr_key = "answer" if "answer" in matchers else "equals" if "equals" in matchers else None
        if ("mistake" in matchers) == (expr_key is not None):
            self.fail(mpath if "when" in item else path,
                      "a rule matches either a mistake code (when: {mistake: gravity_sign}) or an answer "
                      "(when: {answer: ..., entry: G[2]}): give exactly one")
            return None
        entry = None
        if "entry" in matchers:
            entry = self.entry_label(matchers["entry"], [*mpath, "entry"], question, shape)
            if entry is None:
                return None
        mistake = None
        answer = None
        if expr_key is None:
            code = matchers["mistake"]
            if not isinstance(code, str) or code not in MISTAKES:
                hint = nearest(str(code), MISTAKES)
                self.fail([*mpath, "mistake"], f"unknown mistake code {_show(code)}{f'; did you mean {hint!r}?' if hint else ''} "
                          "(the codes are listed in docs/submission-format.md)")
                return None
            mistake = code
        else:
            want = (1, 1) if entry is not None else shape
            answer = self.rule_answer(matchers[expr_key], [*mpath, expr_key], want, question, robot, aliases)
            if answer is None:
                return None
        points = credit = None
        if "points" in item and "credit" in item:
            self.fail([*path, "credit"], "give points: (the score) or credit: (a share of the question's points), not both")
        elif "points" in item:
            v = item["points"]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not 0 <= v <= question.points:
                self.fail([*path, "points"], f"expected the score this answer earns, from 0 to the question's {question.points:g} "
                          f"points, got {_show(v)}")
            else:
                points = float(v)
        elif "credit" in item:
            v = item["credit"]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not 0 <= v <= 1:
                self.fail([*path, "credit"], f"expected the share of the question's points this answer earns, from 0 to 1, got {_show(v)}")
            else:
                credit = float(v)
        return FeedbackRule(j, say.strip(), mistake, answer, entry, points, credit, tuple(path))

    def entry_label(self, value: Any, path: Sequence, question: Question, shape: tuple[int, int]) -> tuple[int, int] | None:
        """'M[1,2]', 'G[2]' or 'tau' (1-based, as feedback names entries) -> the 0-based (row, column)."""
        m = _ENTRY.match(value) if isinstance(value, str) else None
        rows, cols = shape
        if rows == 1 and cols == 1:
            form = f"{question.id}"
        elif cols == 1:
            form = f"{question.id}[1] to {question.id}[{rows}]"
        else:
            form = f"{question.id}[1,1] to {question.id}[{rows},{cols}]"
        if m is None:
            self.fail(path, f"expected an entry of {question.id} such as {form.split(' to ')[0]}, got {_show(value)}")
            return None
        qid, r, c = m.group(1), m.group(2), m.group(3)
        if qid != question.id:
            self.fail(path, f"names question {qid!r}, but this rule is under question {question.id!r}; write {form.split(' to ')[0]}")
            return None
        if r is None:
            if (rows, cols) == (1, 1):
                return (0, 0)
            self.fail(path, f"{question.id} has {rows}x{cols} entries; name one: {form}")
            return None
        r = int(r)
        c = int(c) if c is not None else (1 if cols == 1 else None)
        if c is None:
            self.fail(path, f"{question.id} is a {rows}x{cols} matrix; name an entry by row and column: {form}")
            return None
        if not (1 <= r <= rows and 1 <= c <= cols):
            self.fail(path, f"{value!r} is outside {question.id} ({rows}x{cols}); the entries are {form}")
            return None
        return (r - 1, c - 1)

    def rule_answer(self, value: Any, path: Sequence, shape: tuple[int, int], question: Question, robot: Robot, aliases):
        """The instructor's expression(s) of a rule, as rows of formulas of ``shape``: a list of rows, a
        flat list (a column, or the one row of a 1xN answer) or, for one entry, one expression."""
        rows, cols = shape
        if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
            ok = len(value) == rows and all(len(r) == cols for r in value)
            cells = [[(v, [*path, i, k]) for k, v in enumerate(r)] for i, r in enumerate(value)]
        elif isinstance(value, list) and value:
            ok = len(value) == rows * cols and 1 in shape
            flat = [(v, [*path, i]) for i, v in enumerate(value)]
            cells = [[c] for c in flat] if cols == 1 else [flat]
        else:
            ok = shape == (1, 1)
            cells = [[(value, list(path))]]
        if not ok:
            what = "one expression" if shape == (1, 1) else f"a {rows}x{cols} answer (the shape of {question.id})"
            self.fail(path, f"expected {what}, got {_show(value)}")
            return None
        out = []
        for row in cells:
            formulas = []
            for v, p in row:
                if isinstance(v, bool) or v is None or isinstance(v, (list, dict)):
                    self.fail(p, f"expected an expression, got {_show(v)}")
                    return None
                text = repr(v) if isinstance(v, float) else str(v)
                try:
                    f = rule_formula(text, robot, aliases)
                except FormulaError as exc:
                    self.fail(p, f"expected an expression in the problem's symbols: {exc}")
                    return None
                for name in f.names:
                    self.rule_uses.append((name, tuple(p)))
                formulas.append(f)
            out.append(tuple(formulas))
        return tuple(out)

    def tests(self, raw: list, questions: list[Question]) -> tuple[QuestionTest, ...]:
        by_id = {q.id: q for q in questions}
        out = []
        for k, item in enumerate(raw):
            path = ("tests", k)
            item = self.mapping(item, path, _TEST_KEYS, "a test {name, answers, expect}")
            if item is None:
                continue
            name = item.get("name", f"test {k + 1}")
            if not isinstance(name, (str, int)) or isinstance(name, bool):
                self.fail([*path, "name"], f"expected text, got {_show(name)}")
                name = f"test {k + 1}"
            if "answers" in item and "answer" in item:
                self.fail([*path, "answer"], "give the answers once, as answers: (answer: means the same)")
                continue
            akey = "answers" if "answers" in item else "answer"
            answers = item.get(akey, {})
            if not isinstance(answers, dict):
                self.fail([*path, akey], f"expected a mapping from question ids to answers, as in a submission, got {_show(answers)}")
                continue
            for qid in answers:
                if str(qid) not in by_id:
                    hint = _similar(str(qid), by_id)
                    self.fail([*path, akey, str(qid)], f"no question {str(qid)!r}{f'; did you mean {hint!r}' if hint else ''} "
                              f"(questions: {', '.join(by_id)})")
            expect = item.get("expect", {})
            expectations = []
            if not isinstance(expect, dict):
                self.fail([*path, "expect"], f"expected a mapping from question ids to verdicts (correct, incorrect, ...), got {_show(expect)}")
                expect = {}
            for qid, e in expect.items():
                epath = [*path, "expect", str(qid)]
                if str(qid) not in by_id:
                    hint = _similar(str(qid), by_id)
                    self.fail(epath, f"no question {str(qid)!r}{f'; did you mean {hint!r}' if hint else ''} (questions: {', '.join(by_id)})")
                    continue
                got = self.expectation(e, epath, by_id[str(qid)])
                if got is not None:
                    expectations.append((str(qid), got))
            score = item.get("score")
            if score is not None and (isinstance(score, bool) or not isinstance(score, (int, float)) or not math.isfinite(score)):
                self.fail([*path, "score"], f"expected the total score the test answers earn, got {_show(score)}")
                score = None
            if not expect and score is None:
                self.fail(path, "a test needs expect: (the verdict of each question) or score: (the total), or both")
            student = item.get("student")
            if student is not None and (isinstance(student, bool) or not isinstance(student, (str, int))):
                self.fail([*path, "student"], f"expected a student id, got {_show(student)}")
                student = None
            out.append(QuestionTest(k, str(name), tuple((str(q), _plain(v)) for q, v in answers.items()), tuple(expectations),
                                    None if score is None else float(score), None if student is None else str(student), path))
        return tuple(out)

    def expectation(self, raw: Any, path: Sequence, question: Question) -> Expectation | None:
        as_text = isinstance(raw, str)
        if as_text:
            raw = {"status": raw}
        e = self.mapping(raw, path, _EXPECT_KEYS, "a verdict (correct, incorrect, ...) or {status, mistakes, score, says}")
        if e is None:
            return None
        status = e.get("status")
        if status is not None and status not in STATUSES:
            hint = nearest(str(status), STATUSES)
            self.fail(path if as_text else [*path, "status"],
                      f"{f'did you mean {hint!r}? ' if hint else ''}expected one of {', '.join(STATUSES)}, got {_show(status)}")
            return None
        mistakes = e.get("mistakes", [])
        if isinstance(mistakes, str):
            mistakes = [mistakes]
        if not isinstance(mistakes, list) or not all(isinstance(m, str) for m in mistakes):
            self.fail([*path, "mistakes"], f"expected a list of mistake codes, got {_show(mistakes)}")
            return None
        for i, m in enumerate(mistakes):
            if m not in MISTAKES:
                hint = nearest(m, MISTAKES)
                self.fail([*path, "mistakes", i], f"unknown mistake code {m!r}{f'; did you mean {hint!r}' if hint else ''}")
        score = e.get("score")
        if score is not None and (isinstance(score, bool) or not isinstance(score, (int, float)) or not 0 <= score <= question.points):
            self.fail([*path, "score"], f"expected a score from 0 to the question's {question.points:g} points, got {_show(score)}")
            score = None
        says = e.get("says")
        if says is not None and not isinstance(says, str):
            self.fail([*path, "says"], f"expected a text the feedback contains, got {_show(says)}")
            says = None
        if status is None and not mistakes and score is None and says is None:
            self.fail(path, "expected a status, mistakes, a score or says")
            return None
        return Expectation(status, tuple(mistakes), None if score is None else float(score), says)

    def joint(self, raw: Any, k: int, convention: str) -> dict | None:
        path = ("joints", k)
        row = self.mapping(raw, path, _JOINT_KEYS, "a DH row with type, variable, alpha, a, d, theta")
        if row is None:
            return None
        out: dict[str, Any] = {}
        jtype = row.get("type")
        if not isinstance(jtype, str) or jtype.lower() not in _JOINT_TYPES:
            self.fail([*path, "type"], f"expected 'revolute', 'prismatic', 'R' or 'P', got {_show(jtype)}")
            return None
        out["type"] = _JOINT_TYPES[jtype.lower()]
        variable = row.get("variable")
        if not isinstance(variable, str) or not _IDENT.match(variable) or variable in _RESERVED or keyword.iskeyword(variable):
            self.fail([*path, "variable"], f"expected a symbol name such as theta{k + 1} or d{k + 1}, got {_show(variable)}")
            return None
        out["variable"] = variable
        for key in ("alpha", "a", "d", "theta"):
            if key not in row:
                self.fail([*path, key], "missing; every DH row needs alpha, a, d and theta")
                out[key] = None
                continue
            out[key] = self.formula(row[key], [*path, key], degrees=key in ("alpha", "theta"))
        moving = "theta" if out["type"] == "revolute" else "d"
        for key in ("alpha", "a", "d", "theta"):
            f = out.get(key)
            if f is None:
                continue
            if key == moving and variable not in f.names:
                self.fail([*path, key], f"a {out['type']} joint's {key} must contain its variable {variable!r}, got {str(f)!r}")
            if key != moving and variable in f.names:
                if key in ("theta", "d"):  # the other kind of joint's moving entry: the type is wrong
                    self.fail([*path, key], _must_be_constant(k + 1, out["type"], key, f"{variable!r} is its own variable"))
                else:
                    self.fail([*path, key], f"the joint variable {variable!r} may appear only in {moving}")
            elif key in ("alpha", "theta"):
                self.angle_in_degrees([*path, key], f, variable if key == moving else None)
        if "range" in row:
            out["range"] = self.domain(row["range"], [*path, "range"], degrees=out["type"] == "revolute")
        return out

    def domain(self, value: Any, path: Sequence, *, degrees: bool, positive: bool = False) -> tuple[float, float] | None:
        """A range [low, high] of two constant numbers (``-90deg`` allowed for angles), low < high."""
        bounds = []
        if isinstance(value, list) and len(value) == 2:
            for k, v in enumerate(value):
                f = self.formula(v, [*path, k], degrees=degrees)
                if f is None:
                    return None
                x = f.to_sympy() if not f.names else None
                bounds.append(float(x) if x is not None and x.is_real and x.is_finite else None)
        if len(bounds) != 2 or None in bounds or not bounds[0] < bounds[1]:
            unit = " (angles in radians or with deg: [-90deg, 90deg])" if degrees else ""
            self.fail(path, f"expected a range [low, high] of two numbers with low < high{unit}, got {_show(value)}")
            return None
        if positive and bounds[0] <= 0:
            self.fail(path, f"a positive parameter needs a positive range, got {_show(value)}")
            return None
        return (bounds[0], bounds[1])

    def angle_in_degrees(self, path: Sequence, f: Formula, variable: str | None) -> None:
        """Refuse a DH angle, or a moving theta's constant offset, that is a bare number of degrees (``alpha: 90``).

        ``variable`` is the joint variable of a revolute joint's ``theta``,
        whose offset is checked; None checks the whole value. A value using
        ``deg`` or ``pi``, or a bare number of at most 2*pi, is taken as meant.
        """
        expr = f.to_sympy()
        if variable is not None:
            expr = sp.expand(expr - sp.Symbol(variable))
        if expr.free_symbols or not expr.is_number or expr.has(sp.pi):
            return
        value = float(expr)
        if not math.isfinite(value) or abs(value) <= _MAX_BARE_RADIANS:
            return
        deg, pi_form = _number_text(expr), _pi_form(expr)
        if variable is None:
            fix = f"{deg}deg" + (f" (or {pi_form})" if pi_form else "")
            self.fail(path, f"{deg} is almost certainly degrees: write {fix}; a bare number is read as radians")
            return
        sign = "-" if value < 0 else "+"
        magnitude = abs(expr)
        fix = f"{variable} {sign} {_number_text(magnitude)}deg"
        if _pi_form(magnitude):
            fix += f" (or {variable} {sign} {_pi_form(magnitude)})"
        self.fail(path, f"the offset {deg} is almost certainly degrees: write {fix}; a bare number is read as radians")

    def constant_entries(self, joints: Sequence[dict | None], declared: Mapping[str, dict]) -> None:
        """Refuse a joint variable, or a name that looks like one, in a DH entry that must be constant.

        Such a row was usually written for the other kind of joint
        (``type: prismatic`` with ``theta: theta3``). A declared parameter
        named like a joint variable is taken as meant.
        """
        owners = {j["variable"]: k for k, j in enumerate(joints) if j is not None}
        for k, j in enumerate(joints):
            if j is None:
                continue
            moving = "theta" if j["type"] == "revolute" else "d"
            for key in ("alpha", "a", "d", "theta"):
                f = j.get(key)
                if key == moving or f is None:
                    continue
                for name in sorted(f.names - {j["variable"]}):  # its own variable: see joint()
                    if name in owners:
                        why = f"{name!r} is joint {owners[name] + 1}'s variable"
                    elif _VARIABLE_LIKE.match(name) and name not in declared:
                        why = f"{name!r} looks like a joint variable"
                    else:
                        continue
                    self.fail(("joints", k, key), _must_be_constant(k + 1, j["type"], key, why))
                    break

    def link(self, raw: Any, k: int) -> dict | None:
        path = ("links", k)
        row = self.mapping(raw, path, _LINK_KEYS, "a link with mass, com and inertia")
        if row is None:
            return None
        out: dict[str, Any] = {}
        for key in ("mass", "com", "inertia"):
            if key not in row:
                self.fail([*path, key], "missing; every link needs mass, com and inertia (0 for a point mass)")
        out["mass"] = self.formula(row.get("mass", 0), [*path, "mass"])
        out["com"] = self.vector(row.get("com", [0, 0, 0]), [*path, "com"], "the centre of mass in frame {i}")
        out["inertia"] = self.inertia(row.get("inertia", 0), [*path, "inertia"])
        return out

    def inertia(self, raw: Any, path: Sequence) -> list[list[Formula | None]] | None:
        expected = "0 (a point mass), three diagonal moments [Ixx, Iyy, Izz] or a symmetric 3x3 list"
        if raw == 0 and not isinstance(raw, bool):
            zero = parse_formula("0")
            return [[zero] * 3 for _ in range(3)]
        if isinstance(raw, list) and len(raw) == 3 and not any(isinstance(v, list) for v in raw):
            diag = [self.formula(v, [*path, k]) for k, v in enumerate(raw)]
            zero = parse_formula("0")
            return [[diag[r] if r == c else zero for c in range(3)] for r in range(3)]
        if isinstance(raw, list) and len(raw) == 3 and all(isinstance(r, list) and len(r) == 3 for r in raw):
            return [[self.formula(v, [*path, r, c]) for c, v in enumerate(row)] for r, row in enumerate(raw)]
        self.fail(path, f"expected {expected}, got {_show(raw)}")
        return None

    def parameters(self, raw: Any) -> dict[str, dict]:
        if not isinstance(raw, dict):
            self.fail(("parameters",), f"expected a mapping from symbol names to attributes, got {_show(raw)}")
            return {}
        out: dict[str, dict] = {}
        for name, attrs in raw.items():
            path = ("parameters", str(name))
            if not isinstance(name, str) or not _IDENT.match(name) or name in _RESERVED:
                self.fail(path, f"expected a symbol name (letters, digits, '_'; not pi, E, t or a function name), got {_show(name)}")
                continue
            if attrs is None:
                attrs = {}
            attrs = self.mapping(attrs, path, _PARAM_KEYS, "parameter attributes such as {positive: true, sample: [0.5, 2]}")
            if attrs is None:
                continue
            info: dict[str, Any] = {"positive": False, "sample": None, "description": ""}
            if "positive" in attrs and not isinstance(attrs["positive"], bool):
                self.fail([*path, "positive"], f"expected true or false, got {_show(attrs['positive'])}")
            info["positive"] = attrs.get("positive") is True
            if "range" in attrs and "sample" in attrs:
                self.fail([*path, "range"], "give either range or sample (they mean the same: the values the parameter takes)")
            elif "range" in attrs:
                info["sample"] = self.domain(attrs["range"], [*path, "range"], degrees=False, positive=info["positive"])
            if "sample" in attrs:
                s = attrs["sample"]
                ok = (
                    isinstance(s, list)
                    and len(s) == 2
                    and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in s)
                    and s[0] < s[1]
                )
                if not ok:
                    self.fail([*path, "sample"], f"expected a range [low, high] with low < high, got {_show(s)}")
                elif info["positive"] and s[0] <= 0:
                    self.fail([*path, "sample"], f"a positive parameter needs a positive range, got {_show(s)}")
                else:
                    info["sample"] = (float(s[0]), float(s[1]))
            if "description" in attrs:
                info["description"] = str(attrs["description"])
            if "step" in attrs and "vary" not in attrs:
                self.fail([*path, "step"], "step: is the spacing of a varied parameter's grid; give vary: [low, high] with it")
            if "vary" in attrs:
                info["vary"] = self.vary(attrs["vary"], attrs.get("step"), path, info["positive"], "step" in attrs)
            out[name] = info
        return out

    def vary(self, raw: Any, step: Any, path: Sequence, positive: bool, has_step: bool) -> Vary | None:
        """``vary: [low, high]`` with ``step:`` (a grid), or ``vary: {choices: [...]}``; degrees allowed."""
        vpath = [*path, "vary"]
        expected = ("expected vary: [low, high] with step: (a grid of values, e.g. vary: [0.5, 1.5], step: 0.05) "
                    "or vary: {choices: [0.6, 0.8, 1.0]}")
        if isinstance(raw, dict):
            if self.mapping(raw, vpath, frozenset({"choices"}), "{choices: [...]}") is None:
                return None
            if has_step:
                self.fail([*path, "step"], "step: goes with a range vary: [low, high], not with choices")
            choices = raw.get("choices")
            if not isinstance(choices, list) or len(choices) < 2:
                self.fail([*vpath, "choices"], f"expected a list of at least two values, got {_show(choices)}")
                return None
            values = [self.constant(v, [*vpath, "choices", i], degrees=True) for i, v in enumerate(choices)]
            if any(v is None for v in values):
                return None
            if len(set(values)) != len(values):
                self.fail([*vpath, "choices"], f"the choices must be distinct, got {_show(choices)}")
                return None
            if positive and any(v <= 0 for v in values):
                self.fail([*vpath, "choices"], f"a positive parameter needs positive values, got {_show(choices)}")
                return None
            return Vary(count=len(values), choices=tuple(values), degrees=any(_in_degrees(v) for v in choices))
        if not (isinstance(raw, list) and len(raw) == 2):
            self.fail(vpath, f"{expected}, got {_show(raw)}")
            return None
        if not has_step:
            self.fail(vpath, f"a range needs step: (the spacing of its grid), e.g. vary: {_show(raw)} with step: 0.05; "
                      "or give vary: {choices: [...]}")
            return None
        low, high = (self.constant(v, [*vpath, i], degrees=True) for i, v in enumerate(raw))
        width = self.constant(step, [*path, "step"], degrees=True)
        if low is None or high is None or width is None:
            return None
        written = [*raw, step]
        if len({_in_degrees(v) for v in written}) != 1:
            self.fail(vpath, f"write low, high and step all in degrees (30deg) or all in radians, got {_show(raw)} with step {_show(step)}")
            return None
        if not low < high:
            self.fail(vpath, f"expected [low, high] with low < high, got {_show(raw)}")
            return None
        if not width > 0 or not width <= high - low:
            self.fail([*path, "step"], f"expected a step > 0 and at most high - low, got {_show(step)}")
            return None
        count = int(sp.floor((high - low) / width)) + 1
        if count > MAX_GRID:
            self.fail([*path, "step"], f"the grid has {count:,} values; at most {MAX_GRID:,} are allowed (a larger step)")
            return None
        if positive and low <= 0:
            self.fail(vpath, f"a positive parameter needs a positive range, got {_show(raw)}")
            return None
        return Vary(count=count, low=low, step=width, degrees=_in_degrees(raw[0]))

    def aliases(self, raw: Any) -> list[tuple[str, str]]:
        if not isinstance(raw, dict):
            self.fail(("aliases",), f"expected a mapping such as {{B: b}}, got {_show(raw)}")
            return []
        out = []
        for alias, target in raw.items():
            if not isinstance(alias, str) or not _IDENT.match(alias) or not isinstance(target, str):
                self.fail(("aliases", str(alias)), f"expected a name mapped to a symbol name, got {_show(alias)}: {_show(target)}")
                continue
            out.append((alias, target))
        return out

    def questions(self, raw: Any, n: int, default_scoring: str, default_tolerance: Tolerance | None = None) -> list[Question]:
        if not isinstance(raw, list) or not raw:
            self.fail(("questions",), f"expected a non-empty list of questions, got {_show(raw)}")
            return []
        out: list[Question] = []
        seen: set[str] = set()
        for k, item in enumerate(raw):
            path = ("questions", k)
            q = self.mapping(item, path, _QUESTION_KEYS, "a question with id, ask and points")
            if q is None:
                continue
            qid = q.get("id")
            if isinstance(qid, (int, float)) and not isinstance(qid, bool):
                qid = str(qid)
            if not isinstance(qid, str) or not _ID.match(qid):
                self.fail([*path, "id"], f"expected an identifier, got {_show(qid)}")
                continue
            if qid in seen:
                self.fail([*path, "id"], f"duplicate question id {qid!r}")
            seen.add(qid)
            ask = q.get("ask")
            if not isinstance(ask, str) or ask not in ASKS:
                hint = nearest(str(ask), ASKS)
                self.fail(
                    [*path, "ask"],
                    f"{f'did you mean {hint!r}? ' if hint else ''}expected one of {', '.join(ASKS)}, got {_show(ask)}",
                )
                continue
            required, optional = ASKS[ask]
            for key in required - q.keys():
                self.fail([*path, key], f"missing; '{ask}' needs {', '.join(sorted(required))}")
            for key in ({"from", "to", "link", "frame", "rows"} & q.keys()) - required - optional:
                self.fail([*path, key], f"not used by '{ask}'")
            points = q.get("points", 1)
            if isinstance(points, bool) or not isinstance(points, (int, float)) or not math.isfinite(points) or points < 0:
                self.fail([*path, "points"], f"expected a number of points >= 0, got {_show(points)}")
                points = 0
            scoring = q.get("scoring", default_scoring)
            if scoring not in _SCORINGS:
                self.fail([*path, "scoring"], f"expected one of {', '.join(_SCORINGS)}, got {_show(scoring)}")
            title = q.get("title", q.get("prompt", ""))
            if not isinstance(title, str):
                self.fail([*path, "title"], f"expected text, got {_show(title)}")
                title = ""
            link = self.frame_index(q["link"], [*path, "link"], n, lowest=1) if "link" in q else None
            frame = self.frame_index(q["frame"], [*path, "frame"], n) if "frame" in q else None
            from_frame = self.frame_index(q["from"], [*path, "from"], n) if "from" in q else None
            to_frame = self.frame_index(q["to"], [*path, "to"], n) if "to" in q else None
            rows = None
            if "rows" in q:
                r = q["rows"]
                if isinstance(r, list):  # row names (vx ... wz), as Craig names them; or the 0-based numbers 0 to 5
                    r = [_ROW_NAMES.get(v.lower().replace("_", "").replace("ω", "w"), v) if isinstance(v, str) else v for v in r]
                if (
                    not isinstance(r, list)
                    or not r
                    or any(isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= 5 for v in r)
                    or len(set(r)) != len(r)
                ):
                    self.fail([*path, "rows"], "expected distinct rows named vx, vy, vz, wx, wy, wz "
                              f"(or numbered 0 to 5: 0-2 linear, 3-5 angular), got {_show(q['rows'])}")
                else:
                    rows = tuple(r)
            tolerance = self.tolerance(q, path, default_tolerance) or Tolerance(relative=DEFAULT_RELATIVE)
            out.append(
                Question(
                    id=qid,
                    ask=ask,
                    points=float(points),
                    scoring=scoring if scoring in _SCORINGS else default_scoring,
                    title=str(title),
                    link=link,
                    frame=frame,
                    from_frame=from_frame,
                    to_frame=to_frame,
                    rows=rows,
                    tolerance=tolerance,
                    index=k,
                )
            )
        return out

    def robot(self, convention, joints, links, gravity, tool, trajectory, declared, variables) -> Robot:
        names = set(self.names_seen) | set(declared)
        for name in names:
            if name in ("pi", "E"):
                continue
            if not _IDENT.match(name):
                self.fail(self.names_seen.get(name, ("parameters",)), f"{name!r} is not a valid symbol name")
        rate_clash = {n for v in variables for n in rate_names(v)} & names
        for name in sorted(rate_clash):
            self.fail(self.names_seen.get(name, ("parameters", name)), f"{name!r} is reserved for a joint rate")
        for name in sorted(set(declared) & set(variables)):
            self.fail(("parameters", name), f"{name!r} is a joint variable, not a constant parameter")
        for path in self.name_uses.get("t", []):
            if path[0] != "trajectory":
                self.fail(path, "'t' (time) may appear only in a trajectory")
        for k, variable in enumerate(variables):
            for path in self.name_uses.get(variable, []):
                if path[0] != "joints" or path[1] != k:
                    self.fail(path, f"the joint variable {variable!r} may appear only in joint {k + 1}'s DH row")
        params: dict[str, Parameter] = {}
        massive = {n for n, uses in self.name_uses.items() if any(p[0] == "links" and p[2] in ("mass", "inertia") for p in uses)}
        for name in sorted(names - set(variables) - {"t"}):
            # an undeclared mass or moment of inertia is still sampled positive
            default_sample = (0.5, 2.0) if name in massive else None
            info = declared.get(name, {"positive": False, "sample": default_sample, "description": ""})
            symbol = sp.Symbol(name, positive=True) if info["positive"] else sp.Symbol(name, real=True)
            params[name] = Parameter(name, symbol, info["positive"], info["sample"], info["description"], info.get("vary"))
        used = sorted(set(self.names_seen) - set(variables) - {"t", "pi", "E"})
        if self.declares_parameters:
            exempt = set(declared) | set(variables) | rate_clash | {"t", "pi", "E"}
            for name, path in self.names_seen.items():  # in the order of first use
                if name not in exempt and _IDENT.match(name):
                    self.fail(path, _undeclared(name, set(declared) - set(variables)))
        for name in sorted(set(declared) - set(self.names_seen)):
            self.fail(("parameters", name), f"declared but used nowhere in the problem; a typo? (symbols used: {', '.join(used) or 'none'})")
        if self.complaints:
            return None  # type: ignore[return-value]
        table: dict[str, sp.Basic] = {n: p.symbol for n, p in params.items()}
        joint_objs: list[Joint] = []
        for k, j in enumerate(joints, start=1):
            v = j["variable"]
            q = sp.Symbol(v, real=True)
            qd_name, qdd_name = rate_names(v)
            table[v] = q
            joint_objs.append(
                Joint(
                    index=k,
                    type=j["type"],
                    variable=v,
                    q=q,
                    qd=sp.Symbol(qd_name, real=True),
                    qdd=sp.Symbol(qdd_name, real=True),
                    alpha=j["alpha"].to_sympy(table),
                    a=j["a"].to_sympy(table),
                    d=j["d"].to_sympy(table),
                    theta=j["theta"].to_sympy(table),
                    range=j.get("range"),
                )
            )
        for j in joint_objs:
            moving = j.theta if j.is_revolute else j.d
            if sp.diff(moving, j.q) != 1 or sp.diff(moving, j.q, 2) != 0:
                key = "theta" if j.is_revolute else "d"
                self.fail(("joints", j.index - 1, key), f"expected {j.variable} plus a constant offset, got {moving}")
        link_objs = []
        for k, link in enumerate(links, start=1):
            mass = link["mass"].to_sympy(table)
            com = tuple(c.to_sympy(table) for c in link["com"])
            inertia = sp.ImmutableMatrix(3, 3, [e.to_sympy(table) for row in link["inertia"] for e in row])
            if inertia != inertia.T:
                self.fail(("links", k - 1, "inertia"), "an inertia tensor must be symmetric")
            link_objs.append(Link(k, mass, com, inertia))  # type: ignore[arg-type]
        traj_t = dict(table, t=TIME)
        traj = tuple((name, f.to_sympy(traj_t)) for name, f in trajectory.items())
        return Robot(
            convention=convention,
            joints=tuple(joint_objs),
            links=tuple(link_objs),
            gravity=tuple(g.to_sympy(table) for g in gravity),  # type: ignore[arg-type]
            tool=tuple(c.to_sympy(table) for c in tool) if tool else (sp.Integer(0),) * 3,  # type: ignore[arg-type]
            parameters=tuple(params.values()),
            trajectory=traj,
        )


def load_tests(data: Any, problem: ProblemSpec, *, source: str | None = None) -> tuple[QuestionTest, ...]:
    """Question tests given apart from the problem (``robograde verify --tests FILE``): a list of
    tests, or a mapping ``{problem: ID, tests: [...]}``, validated as the problem's own ``tests:``
    are (every complaint located in ``source``)."""
    builder = _Builder(source)
    if isinstance(data, dict):
        if builder.mapping(data, (), frozenset({"problem", "tests"}), "{problem: ID, tests: [...]}") is None:
            raise SpecError(builder.complaints)
        pid = data.get("problem", problem.id)
        if pid != problem.id:
            raise SpecError.at(source, ("problem",), f"these tests are for {pid!r}, not for {problem.id!r}")
        data = data.get("tests")
    if not isinstance(data, list):
        raise SpecError.at(source, ("tests",), f"expected a list of tests ({{name, answers, expect}}), got {_show(data)}")
    tests = builder.tests(data, list(problem.questions))
    if builder.complaints:
        raise SpecError(builder.complaints)
    return tests


def question_shape(question: Question, dof: int) -> tuple[int, int]:
    """The shape (rows, columns) of the answer to ``question`` for an arm of ``dof`` joints
    (the same as :func:`robograde.engine.expected_shape`, which the engine uses)."""
    ask = question.ask
    if ask == "mass_matrix":
        return (dof, dof)
    if ask in ("velocity_terms", "gravity_terms", "joint_torques"):
        return (dof, 1)
    if ask == "transform":
        return (4, 4)
    if ask == "rotation":
        return (3, 3)
    if ask in ("jacobian", "jacobian_derivative"):
        return (len(question.rows) if question.rows else 6, dof)
    if ask.startswith("cartesian_"):
        m = len(question.rows) if question.rows else 6
        return (m, m) if ask == "cartesian_mass_matrix" else (m, 1)
    return (3, 1)  # position and the link vectors


_SHORTHAND = re.compile(r"([cs])(\d+)\Z")


def rule_formula(text: str, robot: Robot, aliases: Sequence[tuple[str, str]] = ()) -> Formula:
    """Read an instructor's expression (a feedback rule's answer) with the whitelist parser:
    the problem's symbols, its aliases and Craig's c1, s12 shorthand; products may be written
    without '*' and angles in degrees. An unknown name is refused with a did-you-mean."""
    symbols = robot.symbols()
    alias = dict(aliases)
    revolute = {j.index: j.variable for j in robot.joints if j.is_revolute}

    def resolve(name: str):
        if name in symbols:
            return name
        if name in alias:
            return alias[name]
        m = _SHORTHAND.match(name)
        if m and name not in symbols:
            digits = [int(ch) for ch in m.group(2)]
            if digits and len(set(digits)) == len(digits) and all(d in revolute for d in digits):
                angle = " + ".join(revolute[d] for d in digits)
                return parse_formula(f"{'cos' if m.group(1) == 'c' else 'sin'}({angle})")
        import difflib

        close = [c for c in [*symbols, *alias] if c.lower() == name.lower()] or difflib.get_close_matches(
            name, [*symbols, *alias], n=1, cutoff=0.5)
        hint = close[0] if close else None
        raise FormulaError(f"{name!r} is not a symbol of this problem{f'; did you mean {hint!r}' if hint else ''} "
                           f"(symbols: {', '.join(sorted(symbols))})")

    return parse_formula(text, resolve=resolve, degrees=True, implicit=True)


def _in_degrees(value: Any) -> bool:
    return isinstance(value, str) and "deg" in value


def _plain(data: Any) -> Any:
    """A deep copy of YAML data as plain dicts, lists and values (a Document or DateText as dict or str)."""
    if isinstance(data, dict):
        return {(str(k) if isinstance(k, str) else k): _plain(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_plain(v) for v in data]
    if isinstance(data, str):
        return str(data)
    return copy.copy(data)


def _must_be_constant(i: int, jtype: str, key: str, why: str) -> str:
    """The complaint for a joint variable in DH entry ``key`` of joint ``i`` (1-based), which must be constant."""
    if key in ("theta", "d"):  # the moving entry of the other kind of joint
        other = "prismatic" if jtype == "revolute" else "revolute"
        return f"joint {i} is {jtype}: its {key} must be constant; did you mean type: {other}? ({why})"
    moving = "theta" if jtype == "revolute" else "d"
    return f"joint {i} is {jtype}: its {key} must be constant ({why}); only its {moving} moves"


def _undeclared(name: str, declared: Iterable[str]) -> str:
    """The complaint for a symbol missing from a parameters: section."""
    hint = _similar(name, declared)
    if hint:
        return f"{name!r} is not declared under parameters; did you mean {hint!r}? (declare it there if it is a new symbol)"
    names = sorted(declared)
    listed = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
    return f"{name!r} is not declared under parameters; declare it there ({f'declared: {listed}' if names else 'none is declared'})"


def _similar(word: str, choices: Iterable[str]) -> str | None:
    """The declared name ``word`` is probably a typo of: the same name in other letter case, else the closest one."""
    choices = list(choices)
    for choice in choices:
        if choice.lower() == word.lower():
            return choice
    return nearest(word, choices)


def _number_text(value: sp.Expr) -> str:
    """A constant as an instructor would write it: 180, -90, 57.3."""
    if isinstance(value, sp.Integer):
        return str(value)
    return repr(float(value))


def _pi_form(value: sp.Expr) -> str | None:
    """A number of degrees as a simple multiple of pi (90 -> 'pi/2'), or None when it is not one."""
    if not value.is_Rational:
        return None
    ratio = sp.Rational(value) / 180
    return sp.sstr(ratio * sp.pi) if ratio.q <= 12 else None


def _sealed_pack(source: str) -> bool:
    """Whether the file at ``source`` is a sealed pack (robograde.pack): named ``*.rgpack``
    (``.rgpack.gz``), or its first bytes (decompressed, for gzip data) hold the pack's
    ``format: robograde-pack`` marker. Looks only into a regular file, at most 64 KB of it."""
    import stat as _stat
    import zlib

    try:
        if not _stat.S_ISREG(os.stat(source).st_mode):
            return False  # a missing file, a folder or a FIFO: read_text's error says what it is
        if source.endswith((".rgpack", ".rgpack.gz")):
            return True
        fd = os.open(source, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with os.fdopen(fd, "rb") as handle:  # (not blocking: the file may have been swapped for a FIFO)
            if not _stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                return False
            head = handle.read(65536)
    except OSError:
        return False
    if head.startswith(b"\x1f\x8b"):
        try:
            head = zlib.decompressobj(16 + zlib.MAX_WBITS).decompress(head, 4096)
        except zlib.error:
            return False
    return head.lstrip().startswith(b"{") and b'"robograde-pack"' in head[:4096]


def _swapped(problem: str, submission: str, limits: YamlLimits) -> str | None:
    """For ``check PROBLEM SUBMISSION`` when PROBLEM does not load: the hint that the two were swapped, if they look it."""
    p_keys = top_level_keys(problem, limits=limits)
    s_keys = top_level_keys(submission, limits=limits)
    if p_keys is None:  # unreadable, or not YAML: nothing to compare
        return None
    p_is_submission = _SUBMISSION_KEY in p_keys and not p_keys & _PROBLEM_KEYS
    s_is_problem = s_keys is not None and bool(s_keys & _PROBLEM_KEYS) and _SUBMISSION_KEY not in s_keys
    if not p_is_submission and not (s_is_problem and not p_keys & _PROBLEM_KEYS):
        return None
    looks = []
    if p_is_submission:
        looks.append(f"{problem} looks like a submission (it has '{_SUBMISSION_KEY}:')")
    if s_is_problem:
        keys = ", ".join(f"'{k}:'" for k in sorted(s_keys & _PROBLEM_KEYS))
        looks.append(f"{submission} looks like a problem (it has {keys})")
    order = f"robograde check {submission} {problem}" if p_is_submission and s_is_problem else "robograde check PROBLEM SUBMISSION"
    return f"did you swap PROBLEM and SUBMISSION? {' and '.join(looks)}; the problem comes first: {order}"


def _show(value: Any) -> str:
    """A short rendering of a YAML value for an error message."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        text = value if len(value) <= 40 else value[:37] + "..."
        return repr(text)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def nearest(word: str, choices: Iterable[str]) -> str | None:
    """The closest choice to ``word`` (a typo hint), or None."""
    import difflib

    found = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return found[0] if found else None

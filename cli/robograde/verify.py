"""Question tests: ``robograde verify``, a problem checked before it is released.

For each problem, on the problem itself or, when it varies per student, on the
version of each of a sample of students (:func:`robograde.variants.sample_students`,
drawn with the course secret when one is given), :func:`verify_problem` checks:

- **structure**: the problem file is valid (as ``solve`` reads it), and so is every
  student's version of it;
- **key defined**: every reference answer can be derived and is defined at most
  sample points (a numeric question: at its pose);
- **physics** (problems asking for dynamics): M is symmetric positive definite at
  sample points, tau = M qdd + V + G, and qd' (dM/dt - 2C) qd = 0, that is
  qd' dM/dt qd = 2 qd' V (the key's own M, V, G and tau where the problem asks for
  them, the numeric Newton-Euler path otherwise); and, on the problem itself, that
  Newton-Euler and Lagrange give the same M, V, G (arms of up to 3 joints);
- **key scores full marks**: the key's own answers, written as a submission, are
  correct with full marks, and no feedback rule of the instructor's matches them;
- **all-zero submission scores 0**;
- every declared **test** (the problem's ``tests:``, and those of ``--tests FILE``):
  its answers graded (on each version, the varied parameters replaced by that
  version's numbers), each question's status, mistakes, score and feedback as expected.

The result is a :class:`VerifyReport` of :class:`Check` rows; :func:`report_text` prints
them as a table. Nothing here changes a problem or writes a file.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from typing import Iterable, Sequence

import numpy as np
import sympy as sp

from .engine import dynamics_ne, lagrange
from .engine.numeric import compile_robot
from .errors import RobogradeError, SpecError
from .escape import printable
from .grade import SubmissionResult, grade_submission
from .names import NameResolver
from .parse import Submission, parse_submission
from .reference import ProblemReference
from .safeexpr import Formula
from .spec import ProblemSpec, QuestionTest, load_tests
from .variants import VERIFY_SECRET, Variant, sample_students, substitute_formula, variant
from .yamlio import load_yaml, read_text

__all__ = ["Check", "VerifyReport", "DEFAULT_VARIANTS", "load_test_file", "report_text", "verify_file", "verify_problem"]

#: How many students' versions of a varied problem are verified by default.
DEFAULT_VARIANTS = 20
#: Sample points of the physical checks.
POINTS = 16
_DYNAMICS = ("mass_matrix", "velocity_terms", "gravity_terms", "joint_torques")


@dataclass(frozen=True)
class Check:
    """One row of the report: a check or a test, and how it went (``ok`` None: skipped, with why)."""

    name: str
    ok: bool | None
    detail: str = ""

    @property
    def mark(self) -> str:
        return "PASS" if self.ok else "SKIP" if self.ok is None else "FAIL"


@dataclass(frozen=True)
class VerifyReport:
    """What :func:`verify_problem` found for one problem."""

    source: str
    problem_id: str
    checks: tuple[Check, ...]
    versions: tuple[str, ...] = ()  # the students whose versions were verified (empty: the problem does not vary)
    note: str = ""

    @property
    def ok(self) -> bool:
        return all(c.ok is not False for c in self.checks)


def load_test_file(path: str, problem: ProblemSpec, *, others: bool = False) -> tuple[QuestionTest, ...]:
    """The tests of ``--tests FILE`` for ``problem`` (see :func:`robograde.spec.load_tests`); with
    ``others``, a file whose ``problem:`` names another problem gives none (several problems verified)."""
    data = load_yaml(read_text(path, error=SpecError, max_bytes=2_000_000), source=path, error=SpecError)
    if others and isinstance(data, dict) and data.get("problem", problem.id) != problem.id:
        return ()
    return load_tests(data, problem, source=path)


def verify_file(path: str, *, secret: bytes | None = None, variants: int = DEFAULT_VARIANTS,
                students: Sequence[str] = (), tests_file: str | None = None, several: bool = False) -> VerifyReport:
    """Verify the problem file at ``path`` (a file that does not load fails the structure check).
    ``several``: other problems are verified too (a tests file naming one of them is not this one's)."""
    try:
        problem = ProblemSpec.from_file(path)
    except SpecError as exc:
        return VerifyReport(path, "?", (Check("structure", False, str(exc)),))
    extra: tuple[QuestionTest, ...] = ()
    if tests_file is not None:
        extra = tuple(replace(t, source=tests_file)  # named by its file: tests[1] there is not the problem's tests[1]
                      for t in load_test_file(tests_file, problem, others=several))  # unusable: the invocation's error (exit 2)
    return verify_problem(problem, secret=secret, variants=variants, students=students, extra_tests=extra)


def verify_problem(problem: ProblemSpec, *, secret: bytes | None = None, variants: int = DEFAULT_VARIANTS,
                   students: Sequence[str] = (), extra_tests: Iterable[QuestionTest] = ()) -> VerifyReport:
    """Run every check and test of the module docstring on ``problem``."""
    checks = [Check("structure", True, f"{len(problem.questions)} questions")]
    note = ""
    if problem.variation:
        chosen = list(students) or sample_students(variants)
        if secret is None:
            note = ("no course secret: the versions are sampled with robograde verify's own secret; give --secret-file "
                    "(or ROBOGRADE_SECRET) to verify the versions your students get")
        versions: list[Variant] = []
        bad = []
        for s in chosen:
            v = variant(problem, secret or VERIFY_SECRET, s)
            try:
                v.problem  # noqa: B018 (validates the version)
                versions.append(v)
            except SpecError as exc:
                bad.append(f"{s} ({v.label}): {exc}")
        names = ", ".join(p.name for p in problem.variation)
        checks.append(Check("every version is a valid problem", not bad,
                            "; ".join(bad[:3]) if bad else f"{len(versions)} versions of {names}"))
    else:
        chosen, versions = [], [variant(problem, None, None)]
    base = ProblemReference(problem)
    refs = []
    try:
        for v in versions:
            refs.append((v, base.specialise(v.problem, v.values)))
    except RobogradeError as exc:
        checks.append(Check("key defined", False, str(exc)))
        return VerifyReport(problem.source or problem.id, problem.id, tuple(checks), tuple(chosen), note)
    checks.append(_defined(refs))
    if not checks[-1].ok:
        return VerifyReport(problem.source or problem.id, problem.id, tuple(checks), tuple(chosen), note)
    if any(q.ask in _DYNAMICS or q.ask.startswith("cartesian_") for q in problem.questions):
        checks += _physics(refs)
        checks.append(_lagrange(problem))
    checks.append(_key_scores_full(refs))
    checks.append(_zero_scores_nothing(refs))
    tests = [*problem.tests, *extra_tests]
    resolver = NameResolver(problem)
    for test in tests:
        checks.append(_run_test(test, problem, resolver, refs, base, secret))
    return VerifyReport(problem.source or problem.id, problem.id, tuple(checks), tuple(chosen), note)


def _where(v: Variant) -> str:
    return f" on the version of {v.student} ({v.label})" if v.values else ""


def _seed(*parts: str) -> int:
    return int.from_bytes(hashlib.sha256("\x00".join(parts).encode()).digest()[:8], "little")


# --------------------------------------------------------------------------- the key


def _defined(refs) -> Check:
    """Every reference derivable, and defined at most sample points (or at its pose)."""
    count = 0
    for v, ref in refs:
        values = ref.draw(_seed("verify-defined", ref.problem.digest), 2 * ref.samples)
        for q in ref.problem.questions:
            try:
                qref = ref.question(q.id)
                if q.at is not None:
                    undefined = ~np.isfinite(qref.pose_values)
                    if undefined.any():
                        return Check("key defined", False, f"{q.id} is undefined at its pose{_where(v)}")
                else:
                    R = qref.evaluate(values)
                    share = np.isfinite(R).mean(axis=0)
                    if (share < 0.5).any():
                        r, c = map(int, np.argwhere(share < 0.5)[0])
                        return Check("key defined", False, f"{q.id}[{r + 1},{c + 1}] is undefined at "
                                     f"{100 * (1 - share[r, c]):.0f}% of the sample points{_where(v)}")
            except RobogradeError as exc:
                return Check("key defined", False, f"{q.id}{_where(v)}: {exc}")
            count += 1
    return Check("key defined", True, f"{count} reference answers, at the sample points")


def _key_submission(ref: ProblemReference, problem: ProblemSpec, texts) -> Submission:
    doc = {"problem": problem.id, "answers": texts}
    return parse_submission(doc, problem, resolver=ref.resolver, digest=hashlib.sha256(repr(doc).encode()).hexdigest())


def _key_texts(ref: ProblemReference) -> tuple[dict, list[str]]:
    texts, skipped = {}, []
    for q in ref.problem.questions:
        qref = ref.question(q.id)
        if q.at is not None:
            rows = [[repr(float(x)) for x in row] for row in qref.pose_values]
        else:
            rows = [[sp.sstr(qref.exact[r, c]) for c in range(qref.shape[1])] for r in range(qref.shape[0])]
        if sum(len(t) for row in rows for t in row) > 150_000:
            skipped.append(q.id)
            continue
        texts[q.id] = rows
    return texts, skipped


def _key_scores_full(refs) -> Check:
    skipped: set[str] = set()
    for v, ref in refs:
        texts, too_large = _key_texts(ref)
        skipped |= set(too_large)
        result = grade_submission(_key_submission(ref, ref.problem, texts), ref)
        for r in result.results:
            if r.question.id in too_large:
                continue
            if r.verdict.status != "correct" or r.score != r.max_score:
                why = "; ".join(r.verdict.feedback[:2])
                return Check("key scores full marks", False, f"{r.question.id}{_where(v)}: {r.verdict.status}, "
                             f"{r.score:g}/{r.max_score:g}: {why}")
            if r.verdict.rules:
                m = r.verdict.rules[0]
                return Check("key scores full marks", False, f"{r.question.id}{_where(v)}: the key's own answer matches "
                             f"feedback rule {m.rule + 1} ({m.message!r}); correct students would be told it")
    detail = f"{len(refs)} version{'s' if len(refs) != 1 else ''}" if refs[0][0].values else "the key's answers as a submission"
    if skipped:
        detail += f"; {', '.join(sorted(skipped))} too large to write out, not checked"
    return Check("key scores full marks", True, detail)


def _zero_scores_nothing(refs) -> Check:
    for v, ref in refs:
        texts = {q.id: [["0"] * s[1] for _ in range(s[0])] for q in ref.problem.questions
                 for s in [ref.question(q.id).shape]}
        result = grade_submission(_key_submission(ref, ref.problem, texts), ref)
        if result.score != 0:
            earning = [f"{r.question.id} ({r.score:g})" for r in result.results if r.score]
            return Check("all-zero submission scores 0", False, f"it scores {result.score:g}{_where(v)}: {', '.join(earning)}")
    return Check("all-zero submission scores 0", True)


# --------------------------------------------------------------------------- physics


def _key_matrix(ref: ProblemReference, ask: str):
    for q in ref.problem.questions:
        if q.ask == ask and q.at is None:
            return ref.question(q.id)
    return None


def _physics(refs) -> list[Check]:
    """M symmetric positive definite, tau = M qdd + V + G, qd' Mdot qd = 2 qd' V, at sample points."""
    problems = {"M symmetric positive definite": None, "tau = M qdd + V + G": None, "qd' (dM/dt - 2C) qd = 0": None}
    used_key = set()
    for v, ref in refs:
        robot = ref.robot
        values = ref.draw(_seed("verify-physics", ref.problem.digest), POINTS)
        params = {p.name: float(values[p.name][0]) for p in robot.parameters}
        for name in params:  # the numeric path takes one value per parameter: hold them at the first point's
            values[name] = np.full(POINTS, params[name])
        if "t" in values:
            values["t"] = np.full(POINTS, float(values["t"][0]))
        try:
            nrobot = compile_robot(robot, params)
        except (ValueError, RobogradeError):
            nrobot = None

        def numeric(ask, vals):
            q = np.stack([vals[j.variable] for j in robot.joints], axis=1)
            qd = np.stack([vals[j.qd.name] for j in robot.joints], axis=1)
            qdd = np.stack([vals[j.qdd.name] for j in robot.joints], axis=1)
            if ask == "joint_torques":
                return nrobot.tau(q, qd, qdd)[..., None]
            M, V, G = nrobot.dynamics(q, qd)
            return {"mass_matrix": M, "velocity_terms": V[..., None], "gravity_terms": G[..., None]}[ask]

        def get(ask, vals):
            key = _key_matrix(ref, ask) if not robot.trajectory else None
            if key is not None:
                used_key.add(ask)
                return key.evaluate(vals)
            if nrobot is None:
                return None
            return numeric(ask, vals)

        M = get("mass_matrix", values)
        if M is None:
            continue
        scale = max(1.0, float(np.nanmax(np.abs(M))))
        if problems["M symmetric positive definite"] is None:
            if not np.allclose(M, np.swapaxes(M, 1, 2), rtol=1e-9, atol=1e-9 * scale):
                problems["M symmetric positive definite"] = f"M is not symmetric{_where(v)}"
            else:
                eig = np.linalg.eigvalsh(M).min(axis=1)
                if (eig <= 1e-12 * scale).any():
                    k = int(np.argmin(eig))
                    at = ", ".join(f"{j.variable}={values[j.variable][k]:.4g}" for j in robot.joints)
                    problems["M symmetric positive definite"] = (
                        f"its smallest eigenvalue is {eig[k]:.3g} at {at}{_where(v)} (a link without mass or inertia "
                        "about its joint axis?)")
        if robot.trajectory:
            continue
        V, G, tau = get("velocity_terms", values), get("gravity_terms", values), get("joint_torques", values)
        qdd = np.stack([values[j.qdd.name] for j in robot.joints], axis=1)[..., None]
        qd = np.stack([values[j.qd.name] for j in robot.joints], axis=1)[..., None]
        if problems["tau = M qdd + V + G"] is None and all(x is not None for x in (V, G, tau)):
            lhs, rhs = tau, M @ qdd + V + G
            if not np.allclose(lhs, rhs, rtol=1e-7, atol=1e-9 * max(1.0, float(np.max(np.abs(rhs))))):
                problems["tau = M qdd + V + G"] = f"tau differs from M qdd + V + G{_where(v)}"
        if problems["qd' (dM/dt - 2C) qd = 0"] is None and V is not None:
            h = 1e-6
            ahead, behind = dict(values), dict(values)
            for j in robot.joints:
                ahead[j.variable] = values[j.variable] + h * values[j.qd.name]
                behind[j.variable] = values[j.variable] - h * values[j.qd.name]
            Mdot = (get("mass_matrix", ahead) - get("mass_matrix", behind)) / (2 * h)
            power = (np.swapaxes(qd, 1, 2) @ Mdot @ qd)[:, 0, 0]
            twice = 2 * (np.swapaxes(qd, 1, 2) @ V)[:, 0, 0]
            size = max(1.0, float(np.max(np.abs(twice))))
            if not np.allclose(power, twice, rtol=1e-5, atol=1e-6 * size):
                problems["qd' (dM/dt - 2C) qd = 0"] = f"qd' (dM/dt) qd differs from 2 qd' V{_where(v)}"
    short = {"mass_matrix": "M", "velocity_terms": "V", "gravity_terms": "G", "joint_torques": "tau"}
    keyed = [short[a] for a in _DYNAMICS if a in used_key]
    by_path = [short[a] for a in _DYNAMICS if a not in used_key]
    if keyed and by_path:
        source = f"the key's {', '.join(keyed)}; {', '.join(by_path)} by the numeric Newton-Euler path"
    else:
        source = f"the key's {', '.join(keyed)}" if keyed else "the numeric Newton-Euler path"
    out = []
    for name, problem in problems.items():
        out.append(Check(name, problem is None, problem or f"{POINTS} sample points x {len(refs)} version"
                         f"{'s' if len(refs) != 1 else ''} ({source})"))
    return out


def _lagrange(problem: ProblemSpec) -> Check:
    robot = problem.robot
    name = "Newton-Euler and Lagrange agree"
    if robot.dof > 3:
        return Check(name, None, f"{robot.dof} joints: the symbolic Lagrangian is left out above 3")
    ne, la = dynamics_ne(robot), lagrange(robot)
    symbols = robot.symbols()
    ref = ProblemReference(problem, exact={})
    values = ref.draw(_seed("verify-lagrange", problem.digest), POINTS)
    args = [symbols[n] for n in ref.order if n in symbols]
    names = [n for n in ref.order if n in symbols]
    for label, a, b in zip("MVG", ne, la):
        fa = sp.lambdify(args, sp.Matrix(a), "numpy")
        fb = sp.lambdify(args, sp.Matrix(b), "numpy")
        with np.errstate(all="ignore"):
            A = np.stack([np.asarray(fa(*[values[n][k] for n in names]), dtype=float) for k in range(POINTS)])
            B = np.stack([np.asarray(fb(*[values[n][k] for n in names]), dtype=float) for k in range(POINTS)])
        if not np.allclose(A, B, rtol=1e-8, atol=1e-9 * max(1.0, float(np.max(np.abs(A))))):
            return Check(name, False, f"their {label} differ at the sample points: a bug in robograde; please report it")
    return Check(name, True, "M, V and G")


# --------------------------------------------------------------------------- declared tests


def _test_submission(test: QuestionTest, problem: ProblemSpec, resolver: NameResolver, version: Variant) -> Submission:
    """The test's answers as a submission for ``version`` (varied parameters replaced by its numbers)."""
    doc = {"problem": problem.id, "answers": dict(test.answers)}
    sub = parse_submission(doc, problem, resolver=resolver, digest=hashlib.sha256(repr(doc).encode()).hexdigest())
    if not version.values:
        return sub

    def swap(f):
        return substitute_formula(f, version.values) if isinstance(f, Formula) else f

    answers = tuple(
        a if a.rows is None else replace(a, rows=tuple(tuple(swap(f) for f in row) for row in a.rows))
        for a in sub.answers
    )
    return replace(sub, answers=answers)


def _expected(test: QuestionTest, result: SubmissionResult) -> list[str]:
    """What differs from the test's expectations (empty: the test passes)."""
    wrong = []
    by_id = {r.question.id: r for r in result.results}
    for qid, e in test.expect:
        r = by_id[qid]
        v = r.verdict
        codes = set(v.mistake_codes) | {c for entry in v.entries for c in entry.mistakes}
        got = f"{v.status}{' [' + ', '.join(sorted(codes)) + ']' if codes else ''}, {r.score:g}/{r.max_score:g}"
        problems = []
        if e.status is not None and v.status != e.status:
            problems.append(f"expected {e.status}")
        missing = [c for c in e.mistakes if c not in codes]
        if missing:
            problems.append(f"expected the mistake{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
        if e.score is not None and abs(r.score - e.score) > 1e-6:
            problems.append(f"expected the score {e.score:g}")
        if e.says is not None and not any(e.says in line for line in v.feedback):
            problems.append(f"expected the feedback to say {e.says!r}")
        if problems:
            wrong.append(f"{qid}: {' and '.join(problems)}, got {got}")
    if test.score is not None and abs(result.score - test.score) > 1e-6:
        wrong.append(f"expected the total {test.score:g}, got {result.score:g}")
    return wrong


def _run_test(test: QuestionTest, problem: ProblemSpec, resolver: NameResolver, refs, base: ProblemReference,
              secret: bytes | None) -> Check:
    where = f"{printable(test.source)}: " if test.source is not None else ""
    label = f"test {test.name!r} ({where}tests[{test.index + 1}])"  # counted from 1, as errors.format_path counts
    if test.student is not None and problem.variation:
        v = variant(problem, secret or VERIFY_SECRET, test.student)
        targets = [(v, base.specialise(v.problem, v.values))]
    else:
        targets = refs
    failures = []
    for v, ref in targets:
        try:
            result = grade_submission(_test_submission(test, problem, resolver, v), ref)
        except RobogradeError as exc:
            return Check(label, False, f"its answers cannot be used: {exc}")
        wrong = _expected(test, result)
        if wrong:
            failures.append((v, wrong))
    if failures:
        v, wrong = failures[0]
        where = (f" (fails on {len(failures)} of {len(targets)} versions; this is the version of {v.student}, {v.label})"
                 if v.values else "")
        return Check(label, False, "; ".join(wrong) + where)
    return Check(label, True, f"on {len(targets)} versions" if len(targets) > 1 else "")


# --------------------------------------------------------------------------- the report


def report_text(reports: Sequence[VerifyReport]) -> str:
    """The table ``robograde verify`` prints: one block per problem, a line per check."""
    lines = []
    for rep in reports:
        head = f"{rep.source} ({rep.problem_id})"
        if rep.versions:
            head += f": {len(rep.versions)} students' versions"
        lines.append(head)
        if rep.note:
            lines.append(f"  note: {rep.note}")
        width = max(len(c.name) for c in rep.checks)
        for c in rep.checks:
            lines.append(f"  {c.mark}  {c.name:<{width}}  {c.detail}".rstrip())
        failed = sum(c.ok is False for c in rep.checks)
        lines.append(f"  {'all passed' if not failed else f'{failed} failed'}")
        lines.append("")
    passed = sum(r.ok for r in reports)
    lines.append(f"{passed} of {len(reports)} problem{'s' if len(reports) != 1 else ''} passed")
    return "\n".join(lines) + "\n"

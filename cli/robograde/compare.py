"""Comparing a submitted answer with the reference: verdicts, entry by entry, with diagnosis.

Numeric first. Both sides are evaluated at K seeded random points, chosen
from the question's pool of points by a seed that comes from the problem, the
question and the answer, so a re-run gives the same verdict (points.py):
parameters from their ``sample:`` ranges, angles over a full turn, rates of
both signs. Entries agree when
|answer - reference| <= atol + rtol |reference| at every point; a point where
the reference is undefined is skipped, an answer undefined where the reference
is defined is wrong. A mismatch is
definitive (after a second look in 40-digit precision, recheck.py) and carries
its counterexample point. Entries that agree are then decided exactly
(confirm.py, decide.py), each with its own budget counted in work, never in
seconds, so a verdict never depends on the machine's load.

A wrong answer is diagnosed: each recognised mistake has a stable code and a
sentence (:data:`MISTAKES`).
"""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
import sympy as sp

from . import points
from .confirm import confirm_entries
from .diagnose import ATOL, RTOL, _median, close, entry_mistakes, entry_sentence, matrix_mistakes
from .errors import FormulaError
from .parse import Answer, Unreadable, entry_label
from .recheck import CANCELS, MAX_ANSWER_OPS, MAX_REFERENCE_OPS, agrees_precisely, lost_to_rounding
from .reference import REFERENCE_BUDGET, SAMPLES, ProblemReference, QuestionReference
from .rules import apply_rules
from .safeexpr import parse_formula
from .sentences import EntryAsRead, Sentence
from .spec import TIME, Question
from .verdicts import MISTAKES, EntryVerdict, Mistake, Verdict

__all__ = [
    "MISTAKES", "EntryVerdict", "Mistake", "Verdict", "QuestionReference", "ProblemReference", "compare", "compare_at",
    "REFERENCE_BUDGET", "SAMPLES", "ATOL", "RTOL",
]


def _seed(*parts: str) -> int:
    return int.from_bytes(hashlib.sha256("\x00".join(parts).encode()).digest()[:8], "little")


def _sample(qref: QuestionReference, seed: int, count: int) -> tuple[dict, np.ndarray]:
    """The ``count`` sample points chosen by ``seed`` and the reference's values there: (values, R).

    The seed comes from the answer (see the module docstring); the points are chosen from the
    question's pool (points.py), where the reference's values are computed once for all answers.
    A sealed pack's reference has its own fixed points."""
    if getattr(qref, "sealed", False):
        values = qref.problem_ref.draw(seed, count)
        return dict(values), np.asarray(qref.evaluate(values))
    return points.sample(qref, seed, count)


def compare(
    answer: Answer | None,
    qref: QuestionReference,
    *,
    seed_text: str = "",
    symbolic_budget: float | None = 1.0,
    reveal: bool = False,
) -> Verdict:
    """Judge one answer against its reference (see the module docstring); a numeric question
    (``at:``) by its numbers (:func:`compare_at`). The instructor's feedback rules of the
    question are matched afterwards (:mod:`robograde.rules`)."""
    context: dict = {}
    if qref.question.at is not None:
        verdict = compare_at(answer, qref, reveal=reveal, context=context)
    else:
        verdict = _compare(answer, qref, seed_text=seed_text, symbolic_budget=symbolic_budget, reveal=reveal, context=context)
    if qref.question.feedback:
        verdict = apply_rules(verdict, qref, context)
    return verdict


def _oriented(answer: Answer, question: Question, shape: tuple[int, int]):
    """(rows, texts, notes) of an answer read for ``shape`` (a row given for a column is read as the
    column), or a Verdict when its shape is wrong."""
    rows = [list(r) for r in answer.rows]
    texts = [list(r) for r in answer.texts] if answer.texts else [[str(f) for f in r] for r in rows]
    got_shape = (len(rows), len(rows[0]))
    notes = []
    if got_shape != shape:
        if got_shape == (shape[1], shape[0]) and 1 in shape:
            rows = [list(r) for r in zip(*rows)]
            texts = [list(r) for r in zip(*texts)]
            notes.append(f"Written as a {got_shape[0]}x{got_shape[1]} row; read as the column it should be.")
        else:
            what = _shape_name(question, shape)
            msg = f"Expected {what}, got {got_shape[0]}x{got_shape[1]}."
            unread = [f"could not read {entry_label(question.id, i, got_shape)}: {e.message}" for i, e in answer.unreadable]
            return Verdict(question.id, "incorrect", method="numeric", mistakes=(Mistake("shape_mismatch", msg),),
                           feedback=(msg, *unread), expected_shape=shape)
    return rows, texts, notes


def compare_at(answer: Answer | None, qref: QuestionReference, *, reveal: bool = False, context: dict | None = None) -> Verdict:
    """Judge the numbers answering a numeric question: each entry against the correct value at the
    question's pose, within its tolerance (``|answer - correct| <= absolute + relative |correct|``, or
    agreement to ``sigfigs`` significant figures). An entry whose correct value is 0 earns nothing by
    itself and costs when wrong, as a constant entry does. A wrong answer is diagnosed at the pose:
    sign, zero, close but outside the tolerance, and the likely mistakes of the question (gravity,
    frames); a number is never called a constant factor of another."""
    question, shape = qref.question, qref.shape
    tolerance = question.tolerance
    context = {} if context is None else context
    if answer is None:
        return Verdict(question.id, "missing", feedback=("No answer was given.",), expected_shape=shape)
    if answer.rows is None:
        return Verdict(question.id, "invalid", feedback=(f"Could not read the answer: {answer.error}",), expected_shape=shape)
    mistakes: list[Mistake] = []
    if answer.case_corrections:
        read = ", ".join(f"'{written}' as '{meant}'" for written, meant in answer.case_corrections)
        mistakes.append(Mistake("symbol_case", f"Symbols are case-sensitive: read {read}."))
    oriented = _oriented(answer, question, shape)
    if isinstance(oriented, Verdict):
        return replace(oriented, mistakes=(*oriented.mistakes, *mistakes))
    rows, _, feedback = oriented
    B = qref.pose_values
    floor = 1e-9 * max(1.0, float(np.max(np.abs(B))) if B.size else 1.0)
    bound = tolerance.bound(B, floor)
    A = np.full(shape, np.nan)
    entries: list[EntryVerdict] = []
    entry_ok = np.zeros(shape, dtype=bool)
    constant = np.abs(B) <= floor
    for r in range(shape[0]):
        for c in range(shape[1]):
            f, b, zero = rows[r][c], float(B[r, c]), bool(constant[r, c])
            if isinstance(f, Unreadable) or not hasattr(f, "evaluate"):
                message = getattr(f, "message", "could not be read")
                entries.append(EntryVerdict((r, c), "invalid", mistakes=("unreadable",), constant=zero, message=message))
                continue
            if f.names:
                message = (f"expected a number, the value at {question.pose_text()}; this is an expression in "
                           f"{', '.join(sorted(f.names))}")
                entries.append(EntryVerdict((r, c), "invalid", mistakes=("number_expected",), constant=zero, message=message))
                continue
            with np.errstate(all="ignore"):
                a = float(np.asarray(f.evaluate({}), dtype=float))
            A[r, c] = a
            if not np.isfinite(a):
                entries.append(EntryVerdict((r, c), "incorrect", mistakes=("undefined",), constant=zero, got=a, expected=b))
                continue
            if abs(a - b) <= bound[r, c]:
                entry_ok[r, c] = True
                entries.append(EntryVerdict((r, c), "correct", constant=zero))
                continue
            if a == 0 and not zero:
                codes = ("zero_given",)
            elif zero:
                codes = ("nonzero_given",)
            elif abs(a + b) <= bound[r, c]:
                codes = ("sign_flipped",)
            elif abs(a - b) <= 10 * bound[r, c]:
                codes = ("outside_tolerance",)
            else:
                codes = ()
            entries.append(EntryVerdict((r, c), "incorrect", mistakes=codes, constant=zero, got=a, expected=b))
    if not entry_ok.all() and np.isfinite(A).all():
        point = qref.problem_ref.draw(0, 1)
        for code, detail, fn in qref.alternatives:
            with np.errstate(all="ignore"):
                alt = np.asarray(fn(point), dtype=float)[0]
            if alt.shape == shape and np.isfinite(alt).all() and np.all(np.abs(A - alt) <= tolerance.bound(alt, floor)):
                mistakes.append(Mistake(code, MISTAKES[code] + (f" ({detail})" if detail else "")))
                break
    context.update(rows=rows, numeric=True, floor=floor)
    status = _status(entries, entry_ok, constant)
    unique = _unique_mistakes(entries, mistakes)
    compared = f"Numbers compared {tolerance.describe()}."
    label = {e.index: entry_label(question.id, e.index, shape) for e in entries}
    if status == "correct":
        return Verdict(question.id, status, tuple(entries), "numeric", tuple(unique), ("Correct.", compared, *feedback), shape)
    lines = [compared]
    for e in entries:
        if e.message is not None:
            lines.append(f"{label[e.index]}: could not be read: {e.message}")
        elif e.verdict == "incorrect":
            sentence = " ".join(MISTAKES[c] for c in e.mistakes if c in MISTAKES)
            text = f"{label[e.index]}: {_fmt(e.got)} does not agree with the correct value"
            text += f" ({_fmt(e.expected)})" if reveal else ""
            text += f" {tolerance.describe()}."
            lines.append(f"{text} {sentence}".rstrip())
    explained = {c for e in entries for c in e.mistakes}
    lines += [m.message for m in unique if m.code not in explained]
    return Verdict(question.id, status, tuple(entries), "numeric", tuple(unique), (*feedback, *lines), shape)


def _compare(
    answer: Answer | None,
    qref: QuestionReference,
    *,
    seed_text: str = "",
    symbolic_budget: float | None = 1.0,
    reveal: bool = False,
    context: dict,
) -> Verdict:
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
    texts = [list(r) for r in answer.texts] if answer.texts else [[str(f) for f in r] for r in rows]
    got_shape = (len(rows), len(rows[0]))
    if got_shape != shape:
        if got_shape == (shape[1], shape[0]) and 1 in shape:
            rows = [list(r) for r in zip(*rows)]  # a row vector given for a column vector: grade it as a column
            texts = [list(r) for r in zip(*texts)]
            feedback.append(f"Written as a {got_shape[0]}x{got_shape[1]} row; read as the column it should be.")
        else:
            what = _shape_name(question, shape)
            msg = f"Expected {what}, got {got_shape[0]}x{got_shape[1]}."
            unread = [f"could not read {entry_label(question.id, i, got_shape)}: {e.message}" for i, e in answer.unreadable]
            return Verdict(question.id, "incorrect", method="numeric", mistakes=(Mistake("shape_mismatch", msg), *mistakes),
                           feedback=(msg, *unread), expected_shape=shape)

    pr = qref.problem_ref
    written = rows  # as read, for what the feedback shows of an entry
    rows, joints_used = _on_trajectory(rows, pr)
    k = pr.samples
    seed = _seed(pr.problem.digest or pr.problem.id, question.id, seed_text)
    values, R = _sample(qref, seed, 3 * k)
    constant = qref.constant_entries
    try:
        A = _evaluate_answer(rows, values, 3 * k)
    except FormulaError as exc:
        return Verdict(question.id, "invalid", feedback=(f"Could not evaluate the answer: {exc}",), expected_shape=shape)
    # Tolerances scale with the reference's typical size. Points where the reference is far larger
    # than typical (near a singular configuration, e.g. of a Cartesian mass matrix) are left out,
    # as undefined points are: there a wrong answer could hide inside the tolerance.
    point_max, defined = _sizes(qref, values, R)
    typical = _median(point_max) if len(point_max) else 1.0
    well_posed = point_max <= 1e3 * max(typical, 1e-12)
    scale = max(typical, 1.0)
    context.update(rows=rows, A=A, values=values, scale=scale, k=k)

    entries: list[EntryVerdict] = []
    entry_ok = np.zeros(shape, dtype=bool)
    names_used = set().union(*(f.names for r in rows for f in r))
    precise: set[tuple[int, int]] = set()
    rounding: set[tuple[int, int]] = set()  # entries whose numbers are lost to rounding: only the exact test can pass them
    # the common case, every point usable for every entry: all entries' tests at once
    every_point = bool(well_posed.all() and defined.all())
    if every_point:
        everywhere, first_k = np.arange(len(R)), np.arange(min(k, len(R)))
        all_defined = np.isfinite(A).all(axis=0)
        close_at_k = close(A[:k], R[:k], scale)
        agree_at_k = close_at_k.all(axis=0)
    for r in range(shape[0]):
        for c in range(shape[1]):
            if isinstance(rows[r][c], Unreadable):
                entries.append(EntryVerdict((r, c), "invalid", mistakes=("unreadable",), constant=bool(constant[r, c]),
                                            message=rows[r][c].message))
                continue
            a, b = A[:, r, c], R[:, r, c]
            # only where the reference is undefined are points skipped
            usable = everywhere if every_point else np.flatnonzero(np.isfinite(b) & well_posed)
            if len(usable) < k // 2:
                entries.append(EntryVerdict((r, c), "invalid", constant=bool(constant[r, c]),
                                            message="the correct value is undefined at most sample points"))
                continue
            undefined = () if every_point and all_defined[r, c] else usable[~np.isfinite(a[usable])]
            read_as = (texts[r][c], str(written[r][c])) if getattr(written[r][c], "implicit", False) else None
            if len(undefined):  # undefined where the correct value is defined: wrong, at a named point
                bad = int(undefined[0])
                entries.append(EntryVerdict((r, c), "incorrect", mistakes=("undefined",), constant=bool(constant[r, c]),
                                            counterexample=_point(rows[r][c], qref, r, c, values, bad),
                                            got=float("nan"), expected=float(b[bad]), read_as=read_as))
            else:
                idx = first_k if every_point else usable[:k]
                if every_point and agree_at_k[r, c]:  # the common case: close at every point
                    ok = None
                else:
                    ok = close_at_k[:, r, c].copy() if every_point else close(a[idx], b[idx], scale)
                if ok is not None and not ok.all():
                    agreed = _agrees_precisely(rows[r][c], qref, r, c, values, idx[~ok], scale)
                    if agreed is True:
                        ok[:] = True  # double precision lost it (cancellation); 40 digits agree: on to the exact test
                        precise.add((r, c))
                    elif agreed == CANCELS or (
                            agreed is None and _lost_to_rounding(rows[r][c], qref, r, c, values, idx[~ok], scale)):
                        ok[:] = True  # the numbers cannot tell (terms cancel beyond their precision): the exact test decides
                        rounding.add((r, c))
                if ok is None or ok.all():
                    entry_ok[r, c] = True
                    entries.append(EntryVerdict((r, c), "correct", constant=bool(constant[r, c]), read_as=read_as))
                else:
                    bad = int(idx[np.flatnonzero(~ok)[0]])
                    codes = entry_mistakes(a[idx], b[idx], scale, qref, r, c, values, idx)
                    typed = _typed_number(rows[r][c], qref, r, c, values, idx, a, scale) if not codes else None
                    if typed:
                        codes = ("number_for_symbol",)
                    entries.append(
                        EntryVerdict((r, c), "incorrect", mistakes=codes, detail=typed,
                                     counterexample=_point(rows[r][c], qref, r, c, values, bad),
                                     got=float(a[bad]), expected=float(b[bad]), constant=bool(constant[r, c]),
                                     read_as=read_as)
                    )
                    if symbolic_budget and _near_miss_with_decimals(rows[r][c], a[idx], b[idx], scale, codes):
                        entries[-1] = _decimal_diagnosis(entries[-1], rows, qref, pr, r, c)

    # matrix-level diagnosis; a swap or transposition explains the wrong entries better than per-entry codes
    # (the names as written: a wrong answer in a prescribed joint's rates is told to substitute the trajectory)
    matrix_level = matrix_mistakes(question, qref, A, R, entry_ok, entries, names_used | set(joints_used), values, k, scale,
                                   defined=every_point and bool(all_defined.all()))
    if joints_used and not any(m.code == "not_in_time" for m in matrix_level):  # (else the mistake's sentence says it)
        moved = [j.variable for j in pr.robot.joints if {j.variable, j.qd.name, j.qdd.name} & set(joints_used)]
        feedback.append(_TRAJECTORY_NOTE.format(", ".join(joints_used), " and ".join(moved),
                                                "its" if len(moved) == 1 else "their"))
    if any(m.code in ("entries_swapped", "transposed") for m in matrix_level):
        entries = [replace(e, mistakes=()) if e.verdict != "invalid" else e for e in entries]
    mistakes += matrix_level

    # exact decision of the entries that agree numerically, each with its own deterministic work budget
    method = "numeric"
    if entry_ok.any() and symbolic_budget:
        decisions = _confirm(rows, qref, pr, entry_ok)
        for (r, c), d in decisions.items():
            if d.outcome == "different":  # provably different: the numeric agreement was luck
                entry_ok[r, c] = False
        entries = [_decided(e, decisions.get(e.index)) for e in entries]
        # an entry the exact decision cannot settle gets a stronger numeric test: 40 significant
        # digits at 8 points outside its window (points.audit; a pack: its own fixed points),
        # agreeing to 1e-20 (an exact answer agrees to ~1e-38)
        undecided = [(r, c) for (r, c), d in decisions.items() if d.outcome == "unknown" and entry_ok[r, c]]
        if undecided:
            if type(values) is points.Sample:
                extra, extra_R = points.audit(values, qref, seed)
                extra_posed = _largest_at_each_point(extra_R) <= 1e3 * max(typical, 1e-12)  # as well_posed
                extra_A = _evaluate_answer(rows, extra, len(extra_R))
            else:
                extra, extra_R, extra_posed, extra_A = values, R, well_posed, A
        for r, c in undecided:
            points_at = np.flatnonzero(np.isfinite(extra_R[:, r, c]) & extra_posed)[:8]
            audited = _agrees_precisely(rows[r][c], qref, r, c, extra, points_at, scale, rtol=1e-20)
            if audited == CANCELS:  # the 40-digit numbers cannot be trusted either: not passed on the numbers
                rounding.add((r, c))
            elif audited is False:
                entry_ok[r, c] = False
                at = int(points_at[0])
                entries = [replace(e, verdict="incorrect", mistakes=("close_but_wrong",),
                                   counterexample=_point(rows[r][c], qref, r, c, extra, at),
                                   got=float(extra_A[at, r, c]), expected=float(extra_R[at, r, c]))
                           if e.index == (r, c) else e for e in entries]
        if entry_ok.all() and entries and all(e.method == "symbolic" for e in entries):
            method = "symbolic"
    for r, c in sorted(rounding):  # not proven equal: the numbers cannot say either way
        e = next(e for e in entries if e.index == (r, c))
        if entry_ok[r, c] and e.method != "symbolic":
            entry_ok[r, c] = False
            entries = [replace(e, verdict="invalid", mistakes=(), message=LOST_TO_ROUNDING) if e.index == (r, c) else e
                       for e in entries]

    status = _status(entries, entry_ok, constant)
    unique = _unique_mistakes(entries, mistakes)
    feedback += _feedback(entries, unique, status, qref, reveal)
    return Verdict(question.id, status, tuple(entries), method, tuple(unique), tuple(feedback), shape)


#: What an answer written in a prescribed joint's q, qd or qdd is told (it is read on the trajectory).
_TRAJECTORY_NOTE = ("Written in {0}: read on the prescribed trajectory ({1} and {2} rates as functions of t); "
                    "the question asks for a function of t.")


def _on_trajectory(rows, pr) -> tuple[list, list[str]]:
    """The entries with the prescribed joints' q, qd, qdd replaced by their functions of t (the
    problem's ``trajectory:``), and the names so replaced, in reading order. On the trajectory
    theta1_ddot *is* 2*c, so an answer written in it means what the same answer in t means: it is
    compared, decided exactly and rechecked as that answer (an answer in t is unchanged)."""
    formulas = _prescribed(pr)
    if not formulas:
        return rows, []
    used = set().union(*(f.names for r in rows for f in r)) & formulas.keys()
    if not used:
        return rows, []
    out = [[f if isinstance(f, Unreadable) or not (f.names & used) else f.substitute({n: formulas[n] for n in f.names & used})
            for f in r] for r in rows]
    return out, [n for n in _reading_order(pr) if n in used]


def _prescribed(pr) -> dict:
    """The prescribed joints' q, qd, qdd -> their functions of t as parsed formulas (the problem's
    trusted trajectory, printed by sympy and read by the whitelist parser); {} when there is none."""
    found = getattr(pr, "_prescribed", None)
    if found is None:
        robot = pr.robot
        try:
            if hasattr(robot, "trajectory_substitution"):
                exprs = {s.name: e for s, e in robot.trajectory_substitution().items()} if robot.trajectory else {}
            else:  # a sealed pack's robot: the variables' formulas it stores, differentiated here
                exprs = {}
                by_name = {j.variable: j for j in robot.joints}
                for name, text in getattr(robot, "prescribed", ()):
                    q = parse_formula(text).to_sympy(pr.symbols)
                    joint = by_name[name]
                    exprs.update({name: q, joint.qd.name: sp.diff(q, TIME), joint.qdd.name: sp.diff(q, TIME, 2)})
            found = {name: parse_formula(sp.sstr(e)) for name, e in exprs.items()}
        except (FormulaError, KeyError, ValueError, TypeError):  # (never for a validated problem) read as written
            found = {}
        pr._prescribed = found
    return found


def _sizes(qref: QuestionReference, values, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the largest |entry| of the reference at each point, its undefined entries left out; at
    each point, nonzero when every entry is defined there): for a :class:`points.Sample` computed
    at each point of the pool once (points.at), like the reference's values."""
    if type(values) is points.Sample:
        fn = getattr(qref, "_point_sizes", None)
        if fn is None:
            evaluate = qref.evaluate
            fn = qref._point_sizes = lambda v: _sizes_of(evaluate(v))
        found = points.at(fn, values)
        return found[:, 0], found[:, 1]
    found = _sizes_of(R)
    return found[:, 0], found[:, 1]


def _sizes_of(R: np.ndarray) -> np.ndarray:
    """(points, 2): at each point of ``R`` its largest |entry| (undefined ones left out), and 1.0
    when every entry is defined there (else 0.0). Point by point, as the pool requires."""
    out = np.empty((len(R), 2))
    out[:, 0] = _largest_at_each_point(R)
    out[:, 1] = np.isfinite(R).reshape(len(R), -1).all(axis=1)
    return out


def _largest_at_each_point(R: np.ndarray) -> np.ndarray:
    """The largest |entry| of the reference at each point (its undefined entries left out)."""
    with np.errstate(all="ignore"):
        return np.max(np.abs(np.where(np.isfinite(R), R, 0.0)).reshape(len(R), -1), axis=1)


def _decided(e: EntryVerdict, d) -> EntryVerdict:
    """An entry that agreed numerically, with its exact decision: proven equal, proven different
    (with the exact difference where it was found), or left as judged at the sample points."""
    if d is None or d.outcome == "unknown":
        return e
    if d.outcome == "equal":
        return replace(e, method="symbolic")
    if d.reason == "decimal_approximation" and d.approximation_digits:
        detail = f"{d.approximation_digits} significant figures"
        return replace(e, verdict="incorrect", method="symbolic", mistakes=("decimal_approximation",), detail=detail)
    if d.relative is not None:
        detail = f"the correct value times 1 + ({_exact(d.relative)})"
    elif d.difference is not None:
        detail = f"the correct value + {_exact(d.difference)}"
    else:
        detail = d.detail or None
    return replace(e, verdict="incorrect", method="symbolic", mistakes=("proven_different",), detail=detail)


def _exact(x) -> str:
    text = sp.sstr(x)
    return text if len(text) <= 80 else text[:77] + "..."


def _near_miss_with_decimals(formula, a, b, scale, codes) -> bool:
    """A wrong entry that is within 0.1% of the correct value and writes non-integer decimals: a
    decimal may approximate an exact number (the decimal rule decides which, and says so)."""
    if codes not in ((), ("constant_factor",)) or not hasattr(formula, "numbers"):
        return False
    if not any(v != int(v) for v in formula.numbers() if abs(v) < 1e15):
        return False
    with np.errstate(all="ignore"):
        return bool(np.max(np.abs(a - b)) <= 1e-3 * max(scale, float(np.max(np.abs(b)))))


def _decimal_diagnosis(e: EntryVerdict, rows, qref: QuestionReference, pr, r: int, c: int) -> EntryVerdict:
    """The exact decision of a near miss: ``decimal_approximation`` when only decimals approximating
    exact numbers make the difference, otherwise the entry as the numbers diagnosed it."""
    mask = np.zeros(qref.shape, dtype=bool)
    mask[r, c] = True
    d = _confirm(rows, qref, pr, mask).get((r, c))
    if d is not None and d.outcome == "different" and d.reason == "decimal_approximation" and d.approximation_digits:
        return replace(e, method="symbolic", mistakes=("decimal_approximation",),
                       detail=f"{d.approximation_digits} significant figures")
    return e


def _point(formula, qref: QuestionReference, r: int, c: int, values, i: int) -> tuple[tuple[str, float], ...]:
    """The sample point ``i``, restricted to the symbols the answer uses or the correct value depends on,
    in the order a reader expects (:func:`_reading_order`)."""
    pr = qref.problem_ref
    relevant = formula.names | qref.depends_on(r, c)
    return tuple((name, float(values[name][i])) for name in _reading_order(pr) if name in relevant)


def _reading_order(pr) -> tuple[str, ...]:
    """The problem's symbols as a reader lists them: the parameters as declared, then joint by joint
    q, qd, qdd (theta1, theta1_dot, theta1_ddot, theta2, ...), then any other (t), by name."""
    found = getattr(pr, "_reading_order", None)
    if found is None:
        robot = pr.robot
        ranked = [p.name for p in robot.parameters]
        for j in robot.joints:
            ranked += [j.q.name, j.qd.name, j.qdd.name]
        rank = {name: k for k, name in enumerate(dict.fromkeys(ranked))}
        found = tuple(sorted(pr.order, key=lambda name: (rank.get(name, len(rank)), name)))
        pr._reading_order = found
    return found


def _confirm(rows, qref: QuestionReference, pr, mask) -> dict:
    """The exact decisions of the entries in ``mask`` (confirm.py); a sealed reference (robograde.pack)
    holds no exact answer and gives its own decisions (all left to the 40-digit test)."""
    if getattr(qref, "sealed", False):
        return qref.decisions(rows, mask)
    return confirm_entries(rows, qref, pr, mask)


#: What an entry too large for 40 digits, whose terms cancel beyond double precision, is told when
#: the exact decision does not settle it.
LOST_TO_ROUNDING = ("its terms cancel far beyond what the sample points can be evaluated to (double precision, "
                    "and 40 digits where the answer is small enough), and it could not be decided exactly; write it "
                    "simplified")


def _lost_to_rounding(formula, qref: QuestionReference, r, c, values, points, scale) -> bool:
    """Whether the entry, too large for the 40-digit recheck, mismatches only within rounding (recheck.py)."""
    if getattr(qref, "sealed", False) or not hasattr(formula, "op_count"):
        return False
    if formula.op_count <= MAX_ANSWER_OPS and qref.op_count(r, c) <= MAX_REFERENCE_OPS:
        return False  # small enough for 40 digits, which had no evidence (a value not real there): not rounding
    return lost_to_rounding(formula, qref.exact[r, c], qref.problem_ref.symbols, values, points, scale,
                            reference_ops=qref.op_count(r, c))


def _agrees_precisely(formula, qref: QuestionReference, r, c, values, points, scale, rtol: float = 1e-12) -> bool | None:
    """Whether the entry agrees with the reference at 40 digits at ``points`` (to ``rtol``); None
    when it is too large to re-evaluate (bounded work, decided before anything is built)."""
    pr = qref.problem_ref
    if getattr(qref, "sealed", False):  # a pack: against its stored 40-digit values
        return qref.agrees_precisely(formula, r, c, values, points, scale, rtol)
    if formula.op_count > MAX_ANSWER_OPS or qref.op_count(r, c) > MAX_REFERENCE_OPS:
        return None
    return agrees_precisely(
        formula, qref.exact[r, c], pr.symbols, values, points, scale,
        answer_ops=formula.op_count, reference_ops=qref.op_count(r, c), rtol=rtol,
    )


def _typed_number(formula, qref: QuestionReference, r, c, values, idx, a, scale) -> str | None:
    """``number_for_symbol``: the answer is the correct value with a number typed for a symbol
    (9.81 for g, 0.5 for l1), the symbol missing from the answer and the number present in it.
    Returns the sentence's detail ("9.81 for g"), or None."""
    pr = qref.problem_ref
    missing = [n for n in sorted(qref.depends_on(r, c) - formula.names) if n in {p.name for p in pr.robot.parameters}]
    numbers = sorted({v for v in formula.numbers() if v not in (0.0, 1.0, 2.0, -1.0)}) if hasattr(formula, "numbers") else []
    for name in missing:
        for v in numbers[:8]:
            trial = dict(values)
            trial[name] = np.full_like(values[name], v)
            alt = qref.evaluate(trial)[idx, r, c]
            if np.all(close(a[idx], alt, scale)):
                return f"{v:g} for {name}"
    return None


def _unique_mistakes(entries, mistakes) -> list[Mistake]:
    """Each mistake once: the entries' codes first (with their sentences), then the question's own."""
    seen, unique = set(), []
    for e in entries:
        for code in e.mistakes:
            if code not in seen:
                seen.add(code)
                unique.append(Mistake(code, entry_sentence(code, e)))
    for m in mistakes:
        if m.code not in seen:
            seen.add(m.code)
            unique.append(m)
    return unique


def _status(entries, entry_ok, constant) -> str:
    """correct when every entry is right; partial when some entry that counts is right (a non-constant
    one, or any entry of an all-constant answer); otherwise invalid when the wrong entries are all
    unreadable, else incorrect."""
    if entry_ok.all():
        return "correct"
    counts = entry_ok[~constant] if (~constant).any() else entry_ok
    if counts.any():
        return "partial"
    wrong = [e for e in entries if not entry_ok[e.index]]
    return "invalid" if all(e.message is not None for e in wrong) else "incorrect"


def _shape_name(question: Question, shape: tuple[int, int]) -> str:
    kind = {"jacobian": "Jacobian", "mass_matrix": "mass matrix", "cartesian_mass_matrix": "mass matrix"}.get(question.ask)
    if shape == (1, 1):
        return "a single entry"
    if shape[1] == 1:
        return f"a column of {shape[0]} entries"
    return f"a {shape[0]}x{shape[1]} {kind or 'matrix'}"


def _evaluate_answer(rows, values, k) -> np.ndarray:
    """The answer's entries at the ``k`` points of ``values`` (name -> float64 array): (k, rows, cols)."""
    out = np.empty((k, len(rows), len(rows[0])))
    with np.errstate(all="ignore"):
        for r, row in enumerate(rows):
            for c, formula in enumerate(row):
                if isinstance(formula, Unreadable):
                    out[:, r, c] = np.nan
                    continue
                out[:, r, c] = formula.evaluate_unbroadcast(values)  # a constant broadcasts over the k points
    return out


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _feedback(entries, mistakes, status, qref: QuestionReference, reveal: bool) -> list[str]:
    """What the student reads: one line per wrong entry (named M[1,2], 1-based), then the mistakes no
    entry line explains, then how entries written with implicit products were read."""
    question = qref.question
    symbols = qref.problem_ref.symbols  # the problem's symbols, for the names of a counterexample point
    label = {e.index: entry_label(question.id, e.index, qref.shape) for e in entries}
    read_as = [Sentence.of(f"{label[e.index]}: read '{e.read_as[0]}' as '", EntryAsRead(e.index, e.read_as[1]), "'.")
               for e in entries if e.read_as]
    # (a pack decides every entry at its points, and its report says so once: no note per question)
    sampled = [] if getattr(qref, "sealed", False) else [
        label[e.index] for e in entries if e.verdict == "correct" and e.method == "numeric" and not e.constant]
    sampled_note = ([f"{', '.join(sampled)}: right at every sample point, but not proven exactly (method: numeric)."]
                    if sampled and len(entries) > 1 else
                    ["Right at every sample point, but not proven exactly (method: numeric)."] if sampled else [])
    if status == "correct":
        return ["Correct.", *sampled_note, *read_as]  # notes (a row read as a column) were added by the caller
    out: list[str] = []
    wrong = [e for e in entries if e.verdict != "correct" and e.message is None]
    shown = {e.index for e in wrong[:12]}
    for e in entries:  # in the answer's order, G[1] before G[2]; every unreadable entry, the first 12 wrong ones
        if e.message is not None:  # so that one run shows everything to fix
            out.append(f"{label[e.index]}: {'could not be read' if 'unreadable' in e.mistakes else 'could not be compared'}: "
                       f"{e.message}")
            continue
        if e.index not in shown:
            continue
        where = f"{label[e.index]}: "
        if e.verdict == "invalid":
            out.append(f"{where}could not be compared (undefined at most sample points).")
            continue
        # the parts of the sentence: text, and the names and expressions in it (a Sentence writes them
        # plain, as sympy does, and keeps them for a report that writes them readably)
        sentence: list = [" ".join(entry_sentence(c, e) for c in e.mistakes) or "not equal to the correct value."]
        point: list = []
        for k, (n, v) in enumerate(e.counterexample or ()):
            point += [", " if k else "", symbols.get(n) or sp.Symbol(n), f"={_fmt(v)}"]
        if e.counterexample and "undefined" in e.mistakes:
            sentence += [" For example at ", *point, " it is undefined"
                         + (f", where the correct value is {_fmt(e.expected)}." if reveal else ".")]
        elif e.counterexample:
            sentence += [" For example at ", *point, f" it gives {_fmt(e.got)}"
                         + (f" instead of {_fmt(e.expected)}." if reveal else ".")]
        elif e.counterexample is not None and e.got is not None and "zero_given" not in e.mistakes:
            sentence.append(f" The answer is the constant {_fmt(e.got)}.")
        if reveal:
            sentence += [" Expected: ", qref.readable(*e.index), "."]
        out.append(Sentence.of(where, *sentence))
    if len(wrong) > 12:
        out.append(f"... and {len(wrong) - 12} more wrong entries.")
    explained = {c for e in entries for c in e.mistakes}
    for m in mistakes:
        if m.code not in explained:
            out.append(m.message)
    return out + sampled_note + read_as

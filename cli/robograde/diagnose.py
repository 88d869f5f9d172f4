"""Diagnosis of wrong answers: which recognisable mistake explains the numbers.

Entry-level codes come from an entry's values at the sample points
(:func:`entry_mistakes`), matrix-level codes from the whole answer
(:func:`matrix_mistakes`): transposes, swapped entries, wrong frames,
gravity mistakes and the structural properties of M.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .points import at
from .reference import QuestionReference
from .verdicts import MISTAKES, EntryVerdict, Mistake

__all__ = ["ATOL", "RTOL", "close", "entry_mistakes", "matrix_mistakes", "entry_sentence"]

RTOL = 1e-6
ATOL = 1e-9


def _median(x: np.ndarray) -> float:
    """``float(np.median(x))`` of a non-empty 1-D array without NaN, the same number, several times
    cheaper: the middle value, or the mean (a + b) / 2 of the two middle values, as np.median takes it."""
    s = np.sort(x)
    h = len(s) // 2
    return float(s[h]) if len(s) % 2 else float((s[h - 1] + s[h]) / 2)


def close(a: np.ndarray, b: np.ndarray, scale: float) -> np.ndarray:
    return np.abs(a - b) <= ATOL * scale + RTOL * np.abs(b)


def entry_mistakes(a, b, scale, qref: QuestionReference, r, c, values, idx) -> tuple[str, ...]:
    """Diagnose one wrong entry from its values at the valid sample points ``idx`` (``a`` and
    ``b``: the answer's and the reference's values there). The tests are :func:`close`'s,
    written out so that the reference's tolerance at each point is computed once."""
    atol = ATOL * scale
    abs_b = np.abs(b)
    if (abs_b <= atol).all():
        return ("nonzero_given",)
    if (np.abs(a) <= atol).all():
        return ("zero_given",)
    if (np.abs(a + b) <= atol + RTOL * abs_b).all():  # close(a, -b): a - (-b) is a + b exactly
        return ("sign_flipped",)
    with np.errstate(all="ignore"):
        ratio = a / b
    finite = np.isfinite(ratio) & (abs_b > 1e-6 * scale)
    if np.count_nonzero(finite) >= 3:
        ratios = ratio[finite]
        k = _median(ratios)
        if abs(k) > 1e-9 and (np.abs(ratios - k) <= 1e-6 * max(1.0, abs(k))).all():
            return ("constant_factor",)
    terms_fn = qref.terms[r][c]
    if terms_fn is not None:
        if len(idx) and idx[-1] == len(idx) - 1:  # the first points (the common case): a view, not a copy
            idx = slice(0, len(idx))
        T = at(terms_fn, values)[idx, 0, :]  # (K, n_terms)
        d = (a - b)[:, None, None]
        # d is -1 (missing), -2 (sign flipped) or +1 (duplicated) times one of the terms: all three at once
        hit = close(d, _TERM_FACTORS[:, None] * T[:, None, :], scale).all(axis=0).any(axis=1)
        for code, found in zip(_TERM_CODES, hit):
            if found:
                return (code,)
    return ()


#: A wrong entry's difference from the correct value that is a multiple of one of its terms, in the
#: order they are tried: the first that fits names the mistake.
_TERM_CODES = ("missing_term", "wrong_term_sign", "duplicated_term")
_TERM_FACTORS = np.array([-1.0, -2.0, 1.0])


def matrix_mistakes(question, qref, A, R, entry_ok, entries, names_used, values, k, scale,
                    defined: bool = False) -> list[Mistake]:
    """Diagnose the answer ``A`` as a whole against ``R`` (both (points, rows, cols)) at its first
    ``k`` points where both are defined (``defined``: the caller knows both are defined everywhere)."""
    out: list[Mistake] = []
    robot = qref.problem_ref.robot
    rates, accels = _rate_names(qref.problem_ref)
    if question.ask in ("velocity_terms", "cartesian_velocity_terms") and names_used & accels:
        out.append(Mistake("contains_accelerations", MISTAKES["contains_accelerations"]))
    if question.ask in ("gravity_terms", "cartesian_gravity_terms") and names_used & rates:
        out.append(Mistake("contains_velocities", MISTAKES["contains_velocities"]))
    if question.ask in ("mass_matrix", "cartesian_mass_matrix") and names_used & rates:
        out.append(Mistake("contains_rates", MISTAKES["contains_rates"]))
    if entry_ok.all():
        return out
    if defined:
        pts = slice(0, min(k, len(A)))
    else:
        finite = np.isfinite(A).all(axis=(1, 2)) & np.isfinite(R).all(axis=(1, 2))
        pts = np.flatnonzero(finite)[:k]
        if len(pts) == 0:
            return out
        if pts[-1] == len(pts) - 1:  # the first points, all finite (the common case): views, not copies
            pts = slice(0, len(pts))
    Ap, Rp = A[pts], R[pts]
    if question.ask in ("mass_matrix",):
        if not np.all(close(Ap, np.swapaxes(Ap, 1, 2), scale)):
            out.append(Mistake("not_symmetric", MISTAKES["not_symmetric"]))
        else:
            eig = np.linalg.eigvalsh(Ap)
            if (eig.min(axis=1) <= 0).any():
                out.append(Mistake("not_positive_definite", MISTAKES["not_positive_definite"]))
    if Ap.shape[1] == Ap.shape[2] and Ap.shape[1] > 1:
        RT = np.swapaxes(Rp, 1, 2)
        if not np.all(close(Rp, RT, scale)) and np.all(close(Ap, RT, scale)):
            out.append(Mistake("transposed", MISTAKES["transposed"]))
            return out
    flat_a, flat_r = Ap.reshape(len(Ap), -1), Rp.reshape(len(Rp), -1)
    wrong = [i for i, e in enumerate(entries) if e.verdict == "incorrect"]
    if len(wrong) >= 2:
        def matches_elsewhere(i):
            return any(j != i and np.all(close(flat_a[:, i], flat_r[:, j], scale)) for j in wrong)
        if all(matches_elsewhere(i) for i in wrong):
            out.append(Mistake("entries_swapped", MISTAKES["entries_swapped"]))
            return out
    if question.ask in ("jacobian", "jacobian_derivative"):
        angular = [ri for ri, row in enumerate(question.rows or range(6)) if row >= 3]
        prismatic = [j for j, joint in enumerate(robot.joints) if not joint.is_revolute]
        if any(np.any(np.abs(Ap[:, ri, j]) > ATOL * scale) for ri in angular for j in prismatic):
            out.append(Mistake("prismatic_rotates", MISTAKES["prismatic_rotates"]))
    if robot.trajectory:  # a prescribed joint's variable or rates: the answer should be in t
        prescribed = {name if isinstance(name, str) else name[0] for name in robot.trajectory}
        q_names = {n for j in robot.joints if j.variable in prescribed for n in (j.variable, j.qd.name, j.qdd.name)}
        if names_used & q_names:
            out.append(Mistake("not_in_time", MISTAKES["not_in_time"]))
    alternatives = qref.alternatives
    if alternatives:
        alt = at(_stacked(qref), values)[pts]  # (K, alternatives, rows, cols)
        fits = np.isfinite(alt).all(axis=(0, 2, 3)) & close(Ap[:, None], alt, scale).all(axis=(0, 2, 3))
        for (code, detail, _), fit in zip(alternatives, fits):
            if fit:  # the first that fits, most telling first
                out.append(Mistake(code, MISTAKES[code] + (f" ({detail})" if detail else "")))
                break
    return out


def _rate_names(pr) -> tuple[frozenset, frozenset]:
    """(the names of the joint rates and accelerations, of the accelerations) of the problem's robot."""
    found = getattr(pr, "_rate_names", None)
    if found is None:
        joints = pr.robot.joints
        accels = frozenset(j.qdd.name for j in joints)
        found = pr._rate_names = (frozenset(j.qd.name for j in joints) | accels, accels)
    return found


def _stacked(qref):
    """One function of the sample values for all of the question's alternatives (points.at keeps
    its values at each point of the pool): (points, alternatives, rows, cols)."""
    found = getattr(qref, "_stacked_alternatives", None)
    if found is None:
        fns = [fn for _, _, fn in qref.alternatives]
        shape = qref.shape

        def found(values):
            each = [np.asarray(fn(values), dtype=float) for fn in fns]  # (points or 1, rows, cols)
            n = max(len(x) for x in each)
            return np.stack([np.broadcast_to(x, (n, *shape)) for x in each], axis=1)
        qref._stacked_alternatives = found
    return found


def entry_sentence(code: str, entry: EntryVerdict) -> str:
    base = MISTAKES.get(code, code)
    if code == "proven_different" and entry.detail:
        return f"The sample points cannot tell it from the correct value, but exactly it is {entry.detail}."
    if code == "decimal_approximation" and entry.detail:
        return (f"A decimal approximates an exact number (such as sqrt(3)/2 or pi/6) to {entry.detail}; a decimal "
                "is the exact number it writes, so the answer is not exactly right. Keep the exact form.")
    if code == "number_for_symbol" and entry.detail:
        number, _, name = entry.detail.partition(" for ")
        return (f"The number {number} is typed for the symbol {name}: with {name} = {number} the answer is right, "
                f"but it must stay in terms of {name}.")
    if code == "constant_factor" and entry.got is not None and entry.expected:
        factor = Fraction(entry.got / entry.expected).limit_denominator(24)
        if abs(float(factor) - entry.got / entry.expected) < 1e-6:
            base = f"The answer is off by a constant factor of {factor}."
    return base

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
    """Diagnose one wrong entry from its values at the valid sample points."""
    b_zero = np.all(np.abs(b) <= ATOL * scale)
    a_zero = np.all(np.abs(a) <= ATOL * scale)
    if a_zero and not b_zero:
        return ("zero_given",)
    if b_zero:
        return ("nonzero_given",)
    if np.all(close(a, -b, scale)):
        return ("sign_flipped",)
    with np.errstate(all="ignore"):
        ratio = a / b
    finite = np.isfinite(ratio) & (np.abs(b) > 1e-6 * scale)
    if finite.sum() >= 3:
        k = _median(ratio[finite])
        if np.all(np.abs(ratio[finite] - k) <= 1e-6 * max(1.0, abs(k))) and abs(k) > 1e-9:
            return ("constant_factor",)
    terms_fn = qref.terms[r][c]
    if terms_fn is not None:
        T = at(terms_fn, values)[idx, 0, :]  # (K, n_terms)
        d = (a - b)[:, None, None]
        # d is -1 (missing), -2 (sign flipped) or +1 (duplicated) times one of the terms: all three at once
        hit = np.all(close(d, _TERM_FACTORS[:, None] * T[:, None, :], scale), axis=0).any(axis=1)
        for code, found in zip(_TERM_CODES, hit):
            if found:
                return (code,)
    return ()


#: A wrong entry's difference from the correct value that is a multiple of one of its terms, in the
#: order they are tried: the first that fits names the mistake.
_TERM_CODES = ("missing_term", "wrong_term_sign", "duplicated_term")
_TERM_FACTORS = np.array([-1.0, -2.0, 1.0])


def matrix_mistakes(question, qref, A, R, entry_ok, entries, names_used, values, k, scale) -> list[Mistake]:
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
    if entry_ok.all():
        return out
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
    if robot.trajectory:
        q_names = {j.variable for j in robot.joints} | rates
        if names_used & q_names:
            out.append(Mistake("not_in_time", MISTAKES["not_in_time"]))
    for code, detail, fn in qref.alternatives:
        alt = at(fn, values)[pts]
        if np.all(np.isfinite(alt)) and np.all(close(Ap, alt, scale)):
            message = MISTAKES[code] + (f" ({detail})" if detail else "")
            out.append(Mistake(code, message))
            break
    return out


def entry_sentence(code: str, entry: EntryVerdict) -> str:
    base = MISTAKES.get(code, code)
    if code == "proven_different" and entry.detail:
        return f"The answer agrees at the sample points but is exactly {entry.detail}."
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

"""Readable M, V, G and tau of a robot, derived once and shared by the questions that ask for them.

The answer key's M, V and G are the Newton-Euler ones (:func:`~.newton_euler.dynamics_ne`)
made readable entry by entry with :func:`~.simplify.tidy`, within its deterministic work
budget. The joint torques are then assembled from them,

    tau = M(q) qdd + V(q, qd) + G(q)          (Craig eq. 6.59)

instead of being derived and simplified once more (on the 6-joint Puma 560 that was half the
time of the key). A V entry that the budget leaves unsimplified is rebuilt from the readable
M through the Christoffel symbols, V_k = sum_{i <= j} C_kij qd_i qd_j
(:func:`~.lagrange.christoffel_coefficients`), each coefficient tidied on its own.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ..spec import Robot
from .lagrange import christoffel_coefficients
from .newton_euler import dynamics_ne
from .simplify import TIDY_WORK, tidy, tidy_matrix

__all__ = ["readable_dynamics"]

_PARTS = ("mass_matrix", "velocity_terms", "gravity_terms")


@lru_cache(maxsize=64)
def _part(robot: Robot, ask: str, angles: tuple, budget: float | None, work: int) -> tuple[sp.ImmutableMatrix, tuple]:
    """(readable M, V or G, notes), each derived and tidied once per robot."""
    notes: list[str] = []
    rates = robot.qd + robot.qdd
    opts = {"angles": angles, "work": work, "notes": notes}
    exact = dict(zip(_PARTS, dynamics_ne(robot)))[ask]
    out = tidy_matrix(exact, budget, rates, symmetric=ask == "mass_matrix", **opts)
    left = [k for k in range(len(out)) if ask == "velocity_terms" and out[k] == exact[k] and not exact[k].is_Atom]
    if left:  # the budget left a V entry as derived: from the readable M through the Christoffel symbols
        M, m_notes = _part(robot, "mass_matrix", angles, budget, work)
        notes += m_notes
        coefficients = christoffel_coefficients(M, robot.q)
        entries = list(out)
        for k in left:
            entries[k] = sp.Add(*(tidy(c, budget, angles=angles, work=work, notes=notes) * robot.qd[i] * robot.qd[j]
                                  for (kk, i, j), c in sorted(coefficients.items()) if kk == k))
        out = sp.ImmutableMatrix(out.shape[0], 1, entries)
    return out, tuple(dict.fromkeys(notes))


def readable_dynamics(robot: Robot, ask: str, angles: tuple, budget: float | None = None,
                      work: int = TIDY_WORK) -> tuple[sp.ImmutableMatrix, tuple[str, ...]]:
    """(the readable answer to a dynamics question, notes) for ``robot`` without a prescribed trajectory.

    ``ask``: mass_matrix, velocity_terms, gravity_terms or joint_torques; angle sums are
    written over ``angles``; ``budget`` and ``work`` as for :func:`~.simplify.tidy`.
    """
    if ask in _PARTS:
        return _part(robot, ask, angles, budget, work)
    (M, m_notes), (V, v_notes), (G, g_notes) = (_part(robot, a, angles, budget, work) for a in _PARTS)
    tau = sp.ImmutableMatrix(M * sp.Matrix(robot.qdd) + V + G)
    return tau, tuple(dict.fromkeys(m_notes + v_notes + g_notes))

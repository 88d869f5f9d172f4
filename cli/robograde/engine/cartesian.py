"""Cartesian-space dynamics (Craig section 6.10, eqs. 6.99-6.101).

    F = M_x(q) xdd + V_x(q, qd) + G_x(q)
    M_x = J^-T M J^-1
    V_x = J^-T (V - M J^-1 Jd qd)
    G_x = J^-T G

with J the Jacobian in the chosen frame (optionally a task subspace of its
rows). Where J is not square, J^-1 is the Moore-Penrose pseudo-inverse J+:
(J^T J)^-1 J^T for a tall J of full column rank, J^T (J J^T)^-1 for a wide one.
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

from ..errors import EngineError
from ..spec import Robot
from .jacobian import jacobian, jacobian_derivative

__all__ = ["cartesian_dynamics", "generalized_inverse"]


def generalized_inverse(J: sp.MatrixBase) -> sp.Matrix:
    """J^-1 for a square J, otherwise the Moore-Penrose pseudo-inverse of a full-rank J."""
    rows, cols = J.shape
    try:
        if rows == cols:
            return J.inv()
        if rows > cols:
            return (J.T * J).inv() * J.T
        return J.T * (J * J.T).inv()
    except sp.matrices.exceptions.NonInvertibleMatrixError:
        raise EngineError(
            f"the {rows}x{cols} Jacobian does not have full rank in any configuration, so the Cartesian "
            "quantities are undefined; choose other rows"
        ) from None


def cartesian_dynamics(
    robot: Robot, M: sp.MatrixBase, V: sp.MatrixBase, G: sp.MatrixBase, frame: int = 0, rows: Sequence[int] | None = None
) -> tuple[sp.ImmutableMatrix, sp.ImmutableMatrix, sp.ImmutableMatrix]:
    """(M_x, V_x, G_x) from joint-space M, V, G (Craig eqs. 6.99-6.101)."""
    J = sp.Matrix(jacobian(robot, frame, rows))
    Jd = sp.Matrix(jacobian_derivative(robot, frame, rows))
    Jinv = generalized_inverse(J)
    JinvT = Jinv.T
    qd = sp.Matrix(robot.qd)
    M = sp.Matrix(M)
    Mx = JinvT * M * Jinv
    Vx = JinvT * (sp.Matrix(V) - M * Jinv * Jd * qd)
    Gx = JinvT * sp.Matrix(G)
    return sp.ImmutableMatrix(Mx), sp.ImmutableMatrix(Vx), sp.ImmutableMatrix(Gx)

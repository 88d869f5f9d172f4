"""The manipulator Jacobian about the tool point, in any frame, and its time derivative.

In frame {0} (Craig section 5.7), for the tool point ^0P_T(q):

    ^0J = [ J_v ]    J_v = d ^0P_T / dq
          [ J_w ]    column j of J_w = ^0Z_j for a revolute joint, 0 for a prismatic one

so that [^0v_T; ^0w] = ^0J qd. In frame {k}: ^kJ = diag(^kR_0, ^kR_0) ^0J
(Craig eq. 5.101). The derivative is the total time derivative of ^kJ(q):
dJ/dt = sum_j (d ^kJ / dq_j) qd_j.
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

from ..spec import Robot
from .chain import ZERO, body_poses, chain, frame_pose, tmatvec, tool_point

__all__ = ["jacobian", "jacobian_derivative"]


def jacobian(robot: Robot, frame: int = 0, rows: Sequence[int] | None = None) -> sp.ImmutableMatrix:
    """^{frame}J (6 x N, linear rows first), optionally only the given rows."""
    ch, poses, q = chain(robot), body_poses(robot), robot.q
    p = tool_point(robot)
    R_k0 = frame_pose(robot, frame).R  # ^0R_k; its transpose maps {0} into {k}
    columns = []
    for j, body in enumerate(ch.bodies):
        v = tuple(sp.diff(p[r], q[j]) for r in range(3))
        w = tuple(poses[j + 1].R[r][2] for r in range(3)) if body.revolute else (ZERO, ZERO, ZERO)
        columns.append(tmatvec(R_k0, v) + tmatvec(R_k0, w))
    J = sp.ImmutableMatrix(6, robot.dof, lambda r, c: columns[c][r])
    return J if rows is None else J.extract(list(rows), list(range(robot.dof)))


def jacobian_derivative(robot: Robot, frame: int = 0, rows: Sequence[int] | None = None) -> sp.ImmutableMatrix:
    """d/dt ^{frame}J(q) = sum_j (d J / d q_j) qd_j."""
    J = jacobian(robot, frame, rows)
    return sp.ImmutableMatrix(
        J.shape[0], J.shape[1], lambda r, c: sp.Add(*(sp.diff(J[r, c], qj) * qdj for qj, qdj in zip(robot.q, robot.qd)))
    )

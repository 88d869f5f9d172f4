"""The manipulator Jacobian about the tool point, in any frame, and its time derivative.

In frame {0} (Craig section 5.7), for the tool point ^0P_T(q):

    ^0J = [ J_v ]    J_v = d ^0P_T / dq
          [ J_w ]    column j of J_w = ^0Z_j for a revolute joint, 0 for a prismatic one

so that [^0v_T; ^0w] = ^0J qd. In frame {k}: ^kJ = diag(^kR_0, ^kR_0) ^0J
(Craig eq. 5.101). The derivative is the total time derivative of ^kJ(q),
dJ/dt = sum_j (d ^kJ / dq_j) qd_j, computed without differentiating: z_j is fixed in
link j, so zd_j = w_j x z_j, and with o_j the origin of {B_j} (on joint j's axis)

    d/dt J_v,j = zd_j x (p_T - o_j) + z_j x (pd_T - od_j)   (revolute; J_v,j = z_j x (p_T - o_j))
    d/dt J_v,j = zd_j                                       (prismatic; J_v,j = z_j)
    d/dt J_w,j = zd_j                                       (revolute)

with w_j, od_j from the outward recursion and pd_T = J_v qd; in frame {k},
d/dt ^kJ = diag(^kR_0, ^kR_0) (^0Jd - diag([w_k x], [w_k x]) ^0J). These are products of
the chain's expressions, so they cost little to derive (a 6-joint arm with general twists, in
frame {6}: 11 s by differentiation, under 1 s so); written out as trees they count more
operations than the derivatives, as their shared subexpressions repeat. Joints whose moving DH
entry is not their variable plus a constant keep the differentiation.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from ..spec import Robot
from .chain import (
    ZERO,
    ZERO3,
    add,
    body_poses,
    chain,
    cross,
    frame_pose,
    matvec,
    scale,
    tmatvec,
    tool_point,
)
from .newton_euler import link_motion
from .simplify import as_expr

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


#: False: differentiate ^kJ as before (kept for comparison in the benchmarks and tests).
ANALYTIC_DERIVATIVE = True


def _unit_joints(robot: Robot) -> bool:
    """Every joint's moving entry is its variable plus a constant (the recursion's assumption)."""
    for j in robot.joints:
        moving, fixed = (j.theta, j.d) if j.is_revolute else (j.d, j.theta)
        if as_expr(moving - j.q).has(j.q) or as_expr(fixed).has(j.q):
            return False
    return True


def jacobian_derivative(robot: Robot, frame: int = 0, rows: Sequence[int] | None = None) -> sp.ImmutableMatrix:
    """d/dt ^{frame}J(q) (see the module docstring), optionally only the given rows."""
    if not ANALYTIC_DERIVATIVE or not _unit_joints(robot):
        return jacobian_derivative_by_differentiation(robot, frame, rows)
    ch, poses, motion = chain(robot), body_poses(robot), link_motion(robot)
    p = tool_point(robot)
    z = [tuple(poses[j + 1].R[r][2] for r in range(3)) for j in range(ch.n)]
    o = [poses[j + 1].P for j in range(ch.n)]
    w = [matvec(poses[j + 1].R, motion[j].w) for j in range(ch.n)]  # in {0}
    od = [matvec(poses[j + 1].R, motion[j].v) for j in range(ch.n)]
    Jv = [cross(z[j], add(p, scale(-1, o[j]))) if b.revolute else z[j] for j, b in enumerate(ch.bodies)]
    Jw = [z[j] if b.revolute else ZERO3 for j, b in enumerate(ch.bodies)]
    pd = add(*(scale(qd, col) for qd, col in zip(robot.qd, Jv)))
    dv, dw = [], []
    for j, body in enumerate(ch.bodies):
        zd = cross(w[j], z[j])
        if body.revolute:
            dv.append(add(cross(zd, add(p, scale(-1, o[j]))), cross(z[j], add(pd, scale(-1, od[j])))))
            dw.append(zd)
        else:
            dv.append(zd)
            dw.append(ZERO3)
    if frame != 0:  # ^kJd = diag(R^T, R^T) (^0Jd - [w_k x] ^0J), R = ^0R_k, w_k that of link k
        wk = w[frame - 1]
        dv = [add(a, scale(-1, cross(wk, b))) for a, b in zip(dv, Jv)]
        dw = [add(a, scale(-1, cross(wk, b))) for a, b in zip(dw, Jw)]
    R_k0 = frame_pose(robot, frame).R
    columns = [tmatvec(R_k0, a) + tmatvec(R_k0, b) for a, b in zip(dv, dw)]
    Jd = sp.ImmutableMatrix(6, robot.dof, lambda r, c: columns[c][r])
    return Jd if rows is None else Jd.extract(list(rows), list(range(robot.dof)))


def jacobian_derivative_by_differentiation(robot: Robot, frame: int = 0, rows: Sequence[int] | None = None) -> sp.ImmutableMatrix:
    """d/dt ^{frame}J(q) = sum_j (d J / d q_j) qd_j."""
    J = jacobian(robot, frame, rows)
    return sp.ImmutableMatrix(
        J.shape[0], J.shape[1], lambda r, c: sp.Add(*(sp.diff(J[r, c], qj) * qdj for qj, qdj in zip(robot.q, robot.qd)))
    )

"""Lagrangian dynamics from link Jacobians (Craig section 6.8), independent of Newton-Euler.

With ^0P_{C_i}(q) the centre of mass of link i in {0}, J_{v,i} = d ^0P_{C_i} / dq,
J_{w,i} the columns ^0Z_{B_j} of the revolute joints j <= i, and
^0R_i the orientation of link i:

    M(q)   = sum_i  m_i J_{v,i}^T J_{v,i} + J_{w,i}^T (^0R_i ^{C_i}I_i ^0R_i^T) J_{w,i}
    u(q)   = - sum_i m_i ^0g . ^0P_{C_i}
    G_k(q) = du/dq_k
    V_k    = sum_{i,j} c_{kij} qd_i qd_j,
             c_{kij} = (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) / 2   (Christoffel symbols)

so that tau = M(q) qdd + V(q, qd) + G(q) (Craig eq. 6.59).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ..spec import Robot
from .chain import ZERO, body_poses, chain, dot, matmul, matvec, transpose

__all__ = ["christoffel_coefficients", "lagrange"]


@lru_cache(maxsize=32)
def lagrange(robot: Robot) -> tuple[sp.ImmutableMatrix, sp.ImmutableMatrix, sp.ImmutableMatrix]:
    """(M, V, G) from the Lagrangian (kinetic and potential energy of every link)."""
    ch = chain(robot)
    poses = body_poses(robot)
    q, qd, n = robot.q, robot.qd, robot.dof
    M = [[ZERO] * n for _ in range(n)]
    potential = ZERO
    for i, body in enumerate(ch.bodies):
        pose = poses[i + 1]
        pc = pose.apply(body.com)
        Jv = [[sp.diff(pc[r], q[j]) if j <= i else ZERO for j in range(n)] for r in range(3)]
        Jw = [[ZERO] * n for _ in range(3)]
        for j in range(i + 1):
            if ch.bodies[j].revolute:
                z = tuple(poses[j + 1].R[r][2] for r in range(3))
                for r in range(3):
                    Jw[r][j] = z[r]
        I0 = matmul(matmul(pose.R, body.inertia), transpose(pose.R))
        for a in range(i + 1):
            col_a_v = tuple(Jv[r][a] for r in range(3))
            col_a_w = tuple(Jw[r][a] for r in range(3))
            for b in range(a, i + 1):
                col_b_v = tuple(Jv[r][b] for r in range(3))
                col_b_w = tuple(Jw[r][b] for r in range(3))
                term = body.mass * dot(col_a_v, col_b_v) + dot(col_a_w, matvec(I0, col_b_w))
                M[a][b] = M[a][b] + term
        potential = potential - body.mass * dot(ch.gravity, pc)
    for a in range(n):
        for b in range(a):
            M[a][b] = M[b][a]
    G = [sp.diff(potential, q[k]) for k in range(n)]
    dM = [[[sp.diff(M[r][c], q[k]) for k in range(n)] for c in range(n)] for r in range(n)]
    V = []
    for k in range(n):
        terms = []
        for i in range(n):
            for j in range(n):
                c = (dM[k][j][i] + dM[k][i][j] - dM[i][j][k]) / 2
                if c != 0:
                    terms.append(c * qd[i] * qd[j])
        V.append(sp.Add(*terms))
    return sp.ImmutableMatrix(M), sp.ImmutableMatrix(V), sp.ImmutableMatrix(G)


def christoffel_coefficients(M: sp.MatrixBase, q) -> dict[tuple[int, int, int], sp.Expr]:
    """The coefficients of V(q, qd) = sum_{i <= j} C_kij qd_i qd_j from M(q) (Craig eq. 6.59, 0-based keys).

    With c_kij = (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) / 2 (Christoffel symbols, symmetric in
    i, j): C_kii = c_kii and C_kij = 2 c_kij for i < j. Only the upper triangle of the
    symmetric M is read. Coefficients that are 0 as written are left out.
    """
    n = M.shape[0]
    cache: dict = {}

    def dM(a: int, b: int, k: int) -> sp.Expr:
        key = (min(a, b), max(a, b), k)
        if key not in cache:
            cache[key] = sp.diff(M[key[0], key[1]], q[k])
        return cache[key]

    out = {}
    for k in range(n):
        for i in range(n):
            for j in range(i, n):
                c = (dM(k, j, i) + dM(k, i, j) - dM(i, j, k)) / 2
                c = c if i == j else 2 * c
                if c != 0:
                    out[k, i, j] = c
    return out

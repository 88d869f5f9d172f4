"""Craig's iterative Newton-Euler dynamics (Craig section 6.5, eqs. 6.45-6.53).

Outward, i = 0..N-1, for link i+1 (R = ^{i+1}_iR, P = ^iP_{i+1}):

    w_{i+1}   = R w_i + qd_{i+1} Z                                  (revolute)
    wd_{i+1}  = R wd_i + (R w_i) x qd_{i+1} Z + qdd_{i+1} Z          (revolute)
    vd_{i+1}  = R (wd_i x P + w_i x (w_i x P) + vd_i)
                [+ 2 w_{i+1} x qd_{i+1} Z + qdd_{i+1} Z]             (prismatic)
    vd_{C}    = wd x P_C + w x (w x P_C) + vd
    F = m vd_C,   N = I wd + w x I w

Inward, i = N..1:

    f_i = R_{i+1} f_{i+1} + F_i
    n_i = N_i + R_{i+1} n_{i+1} + P_C x F_i + P_{i+1} x R_{i+1} f_{i+1}
    tau_i = n_i . Z_i (revolute)   or   f_i . Z_i (prismatic)

Gravity enters as an upward acceleration of the base, ^0vd_0 = -g. The
velocities and accelerations returned by :func:`link_motion` never use
that trick: they are the true kinematic ones.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from ..spec import Robot
from .chain import ZERO, ZERO3, Vec, add, chain, cross, matvec, scale, tmatvec

__all__ = ["Interner", "LinkMotion", "Program", "dynamics_ne", "dynamics_program", "link_motion", "mass_matrix_ne", "newton_euler", "newton_euler_tau"]

_Z = (ZERO, ZERO, sp.Integer(1))


@dataclass(frozen=True)
class LinkMotion:
    """Motion of link i in its own body frame {B_i}: w, wd, v, vd (origin), vc, vdc (centre of mass)."""

    w: Vec
    wd: Vec
    v: Vec
    vd: Vec
    vc: Vec
    vdc: Vec


def _same(v: Vec) -> Vec:
    return v


def _outward(
    robot: Robot, qd: Sequence, qdd: Sequence, base_vd: Vec, with_velocity: bool, intern: Callable[[Vec], Vec] = _same
) -> list[LinkMotion]:
    ch = chain(robot)
    w, wd, v, vd = ZERO3, ZERO3, ZERO3, base_vd
    out: list[LinkMotion] = []
    for body, rate, accel in zip(ch.bodies, qd, qdd):
        R, P = body.step.R, body.step.P  # ^iR_{i+1}, ^iP_{i+1}
        # vd_{i+1} before the prismatic terms; R^T maps frame {i} into {i+1}
        vd_new = tmatvec(R, add(cross(wd, P), cross(w, cross(w, P)), vd))
        v_new = tmatvec(R, add(v, cross(w, P))) if with_velocity else ZERO3
        w_in, wd_in = tmatvec(R, w), tmatvec(R, wd)
        if body.revolute:
            w_new = add(w_in, scale(rate, _Z))
            wd_new = add(wd_in, cross(w_in, scale(rate, _Z)), scale(accel, _Z))
        else:
            w_new, wd_new = w_in, wd_in
            vd_new = add(vd_new, scale(2, cross(w_new, scale(rate, _Z))), scale(accel, _Z))
            if with_velocity:
                v_new = add(v_new, scale(rate, _Z))
        w_new, wd_new, vd_new = intern(w_new), intern(wd_new), intern(vd_new)
        pc = body.com
        vdc = intern(add(cross(wd_new, pc), cross(w_new, cross(w_new, pc)), vd_new))
        vc = add(v_new, cross(w_new, pc)) if with_velocity else ZERO3
        out.append(LinkMotion(w_new, wd_new, v_new, vd_new, vc, vdc))
        w, wd, v, vd = w_new, wd_new, v_new, vd_new
    return out


@lru_cache(maxsize=64)
def link_motion(robot: Robot) -> tuple[LinkMotion, ...]:
    """True velocities and accelerations of every link, in body frames, symbolic in q, qd, qdd."""
    return tuple(_outward(robot, robot.qd, robot.qdd, ZERO3, with_velocity=True))


def newton_euler_tau(
    robot: Robot, qd: Sequence, qdd: Sequence, gravity: bool = True, intern: Callable[[Vec], Vec] = _same
) -> tuple:
    """Joint torques (forces for prismatic joints) by Newton-Euler, for the given rates.

    ``qd`` and ``qdd`` may be symbols or numbers (zeros to isolate terms of
    tau = M(q) qdd + V(q, qd) + G(q)); the joint angles stay symbolic.
    """
    ch = chain(robot)
    base_vd = scale(-1, ch.gravity) if gravity else ZERO3
    motion = _outward(robot, qd, qdd, base_vd, with_velocity=False, intern=intern)
    f_next, n_next = ZERO3, ZERO3
    tau = [ZERO] * ch.n
    for i in range(ch.n - 1, -1, -1):
        body, m = ch.bodies[i], motion[i]
        F = intern(scale(body.mass, m.vdc))
        Iw = matvec(body.inertia, m.w)
        N = intern(add(matvec(body.inertia, m.wd), cross(m.w, Iw)))
        if i + 1 < ch.n:
            nxt = ch.bodies[i + 1].step  # ^iT_{i+1}
            Rf = matvec(nxt.R, f_next)
            f = add(Rf, F)
            n = add(N, matvec(nxt.R, n_next), cross(body.com, F), cross(nxt.P, Rf))
        else:
            f = F
            n = add(N, cross(body.com, F))
        f, n = intern(f), intern(n)
        tau[i] = n[2] if body.revolute else f[2]
        f_next, n_next = f, n
    return tuple(tau)


def newton_euler(robot: Robot) -> sp.ImmutableMatrix:
    """tau = M(q) qdd + V(q, qd) + G(q) as an N x 1 matrix, by Newton-Euler."""
    return sp.ImmutableMatrix(newton_euler_tau(robot, robot.qd, robot.qdd, gravity=True))


def mass_matrix_ne(robot: Robot) -> sp.ImmutableMatrix:
    """M(q): column j is tau for qdd = e_j with qd = 0 and no gravity."""
    n = robot.dof
    zeros = [ZERO] * n
    cols = []
    for j in range(n):
        unit = [ZERO] * n
        unit[j] = sp.Integer(1)
        cols.append(newton_euler_tau(robot, zeros, unit, gravity=False))
    return sp.ImmutableMatrix(n, n, lambda r, c: cols[c][r])


@lru_cache(maxsize=32)
def dynamics_ne(robot: Robot) -> tuple[sp.ImmutableMatrix, sp.ImmutableMatrix, sp.ImmutableMatrix]:
    """(M, V, G) extracted from Newton-Euler runs (unsimplified, exact)."""
    n = robot.dof
    zeros = [ZERO] * n
    M = mass_matrix_ne(robot)
    V = sp.ImmutableMatrix(newton_euler_tau(robot, robot.qd, zeros, gravity=False))
    G = sp.ImmutableMatrix(newton_euler_tau(robot, zeros, zeros, gravity=True))
    return M, V, G


@dataclass(frozen=True)
class Program:
    """A compact exact form: assignments x_k = e_k (in order), then outputs written over the x_k.

    The x_k are symbols named ``%x0``, ``%x1``, ...: no problem can declare such a name (a
    symbol name starts with a letter), so they never capture a joint variable or parameter
    called ``x1``, and, being plain named symbols, they are the same in every process.

    Common subexpressions of the recursion are shared instead of repeated, so
    the operation count stays small where the fully substituted expressions
    would be enormous.
    """

    assignments: tuple[tuple[sp.Symbol, sp.Expr], ...]
    outputs: tuple[sp.Expr, ...]

    def op_count(self) -> int:
        """Operations in the assignments and outputs together."""
        return sum(sp.count_ops(e) for _, e in self.assignments) + sum(sp.count_ops(e) for e in self.outputs)

    def expanded(self) -> tuple[sp.Expr, ...]:
        """The outputs with every x_k substituted back (can be very large)."""
        values: dict[sp.Symbol, sp.Expr] = {}
        for symbol, expr in self.assignments:
            values[symbol] = expr.xreplace(values)
        return tuple(e.xreplace(values) for e in self.outputs)


class Interner:
    """Names every non-trivial vector component once (%x0, %x1, ...), reusing names for repeats."""

    def __init__(self):
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self.names: dict[sp.Expr, sp.Symbol] = {}

    def one(self, e: sp.Expr) -> sp.Expr:
        if e.is_Atom or (e.is_Mul and len(e.args) == 2 and e.args[0].is_Number and e.args[1].is_Atom):
            return e
        name = self.names.get(e)
        if name is None:
            name = sp.Symbol(f"%x{len(self.assignments)}", real=True)  # no declarable name starts with %
            self.assignments.append((name, e))
            self.names[e] = name
        return name

    def __call__(self, v: Vec) -> Vec:
        return tuple(self.one(e) for e in v)


def dynamics_program(robot: Robot) -> tuple[Program, int]:
    """M (row-major), V and G of ``robot`` as one compact Program; also returns N.

    The outputs are the N*N entries of M, then the N of V, then the N of G.
    """
    n = robot.dof
    zeros = [ZERO] * n
    interner = Interner()
    columns = []
    for j in range(n):
        unit = [ZERO] * n
        unit[j] = sp.Integer(1)
        columns.append(newton_euler_tau(robot, zeros, unit, gravity=False, intern=interner))
    V = newton_euler_tau(robot, robot.qd, zeros, gravity=False, intern=interner)
    G = newton_euler_tau(robot, zeros, zeros, gravity=True, intern=interner)
    M = [columns[c][r] for r in range(n) for c in range(n)]
    return Program(tuple(interner.assignments), tuple(M) + tuple(V) + tuple(G)), n

"""The numeric path: Newton-Euler dynamics evaluated with numpy, no symbolic expressions.

:func:`compile_robot` turns a :class:`~robograde.spec.Robot` and values for its
parameters into a :class:`NumericRobot` of plain arrays, once. Its methods
evaluate, batched over any number of samples (leading axis):

    tau = M(q) qdd + V(q, qd) + G(q)          NumericRobot.tau
    M(q), V(q, qd), G(q)                      NumericRobot.dynamics

with the same recursion as :mod:`.newton_euler` (Craig eqs. 6.45-6.53),
vectorised over the batch. M is obtained by running the recursion for the
N unit accelerations at once, stacked into the batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Mapping

import numpy as np
import sympy as sp

from ..spec import Robot
from .chain import chain

__all__ = ["NumericRobot", "compile_robot", "MissingValues"]


class MissingValues(ValueError):
    """Some parameter has no numeric value."""


def _number(expr, values: Mapping[sp.Symbol, float], what: str) -> float:
    value = sp.sympify(expr).xreplace(values)
    if value.free_symbols:
        names = ", ".join(sorted(s.name for s in value.free_symbols))
        raise MissingValues(f"{what} needs values for: {names}")
    return float(value)


@dataclass(frozen=True, eq=False)
class NumericRobot:
    """A robot in body form with every constant a float (see :mod:`.chain`).

    Link i's Craig step has fixed twist ``alpha[i]`` and length ``a[i]``; its
    joint adds ``q`` to ``theta0[i]`` (revolute) or ``d0[i]`` (prismatic).
    """

    revolute: np.ndarray  # (N,) bool
    alpha: np.ndarray  # (N,)
    a: np.ndarray  # (N,)
    theta0: np.ndarray  # (N,)
    d0: np.ndarray  # (N,)
    mass: np.ndarray  # (N,)
    com: np.ndarray  # (N, 3)
    inertia: np.ndarray  # (N, 3, 3)
    gravity: np.ndarray  # (3,)

    @property
    def n(self) -> int:
        return len(self.revolute)

    @cached_property
    def _skews(self) -> tuple[np.ndarray, np.ndarray]:
        """[p]x of each centre of mass, and [P]x of each ^{i-1}P_i where it is constant (revolute joints).

        With row vectors, v x c = v @ [c]x.
        """
        com = np.array([_skew(c) for c in self.com])
        ca, sa = np.cos(self.alpha), np.sin(self.alpha)
        P = np.stack([self.a, -sa * self.d0, ca * self.d0], axis=-1)
        return com, np.array([_skew(p) for p in P])

    def tau(self, q, qd, qdd, gravity: bool = True) -> np.ndarray:
        """Joint torques/forces, shape (B, N), for q, qd, qdd of shape (B, N) or (N,)."""
        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        q, qd, qdd = np.broadcast_arrays(q, qd, qdd)
        return self._rnea(q, qd, qdd, self.gravity if gravity else np.zeros(3))

    def _steps(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """^{i-1}R_i (B, N, 3, 3) and ^{i-1}P_i (B, N, 3) at joint positions q (B, N)."""
        theta = np.where(self.revolute, self.theta0 + q, self.theta0)
        d = np.where(self.revolute, self.d0, self.d0 + q)
        ct, st = np.cos(theta), np.sin(theta)
        ca, sa = np.cos(self.alpha), np.sin(self.alpha)
        R = np.empty(q.shape + (3, 3))
        R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = ct, -st, 0.0
        R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = st * ca, ct * ca, -sa
        R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = st * sa, ct * sa, ca
        P = np.stack([np.broadcast_to(self.a, d.shape), -sa * d, ca * d], axis=-1)
        return R, P

    def _rnea(self, q, qd, qdd, g) -> np.ndarray:
        B, n = q.shape
        R, P = self._steps(q)
        com_x, P_x = self._skews
        w = np.zeros((B, 3))
        wd = np.zeros((B, 3))
        vd = np.tile(-np.asarray(g, dtype=float), (B, 1))
        forces, torques = [], []
        for i in range(n):
            Ri, Pi = R[:, i], P[:, i]
            # vd_{i+1} = R^T (wd x P + w x (w x P) + vd), with w x (w x P) = w (w.P) - P (w.w)
            wdP = wd @ P_x[i] if self.revolute[i] else _cross(wd, Pi)
            wP = np.einsum("bi,bi->b", w, Pi)[:, None]
            ww = np.einsum("bi,bi->b", w, w)[:, None]
            vd = _rt(Ri, wdP + w * wP - Pi * ww + vd)
            w_in, wd_in = _rt(Ri, w), _rt(Ri, wd)
            w, wd = w_in, wd_in
            if self.revolute[i]:
                w = w_in.copy()
                w[:, 2] += qd[:, i]
                wd[:, 0] += w_in[:, 1] * qd[:, i]
                wd[:, 1] -= w_in[:, 0] * qd[:, i]
                wd[:, 2] += qdd[:, i]
            else:
                vd[:, 0] += 2 * w[:, 1] * qd[:, i]
                vd[:, 1] -= 2 * w[:, 0] * qd[:, i]
                vd[:, 2] += qdd[:, i]
            pc = self.com[i]
            vdc = wd @ com_x[i] + w * (w @ pc)[:, None] - pc * np.einsum("bi,bi->b", w, w)[:, None] + vd
            Iw = w @ self.inertia[i].T
            forces.append(self.mass[i] * vdc)
            torques.append(wd @ self.inertia[i].T + _cross(w, Iw))
        tau = np.empty((B, n))
        f = nt = None
        for i in range(n - 1, -1, -1):
            pc_x = -(forces[i] @ com_x[i])  # p_C x F
            if f is None:
                f, nt = forces[i], torques[i] + pc_x
            else:
                Rn = R[:, i + 1]  # ^iR_{i+1}
                Rf = _r(Rn, f)
                PxRf = -(Rf @ P_x[i + 1]) if self.revolute[i + 1] else _cross(P[:, i + 1], Rf)
                nt = torques[i] + _r(Rn, nt) + pc_x + PxRf
                f = Rf + forces[i]
            tau[:, i] = nt[:, 2] if self.revolute[i] else f[:, 2]
        return tau

    def dynamics(self, q, qd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M (B, N, N), V (B, N), G (B, N)) at q, qd of shape (B, N), in one batched recursion."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        qd = np.broadcast_to(np.atleast_2d(np.asarray(qd, dtype=float)), q.shape)
        B, n = q.shape
        # n unit accelerations per sample give M's columns; then qd with qdd = 0 gives V
        Q = np.concatenate([np.repeat(q, n, axis=0), q])
        QD = np.concatenate([np.zeros((B * n, n)), qd])
        QDD = np.concatenate([np.tile(np.eye(n), (B, 1)), np.zeros((B, n))])
        without_gravity = self._rnea(Q, QD, QDD, np.zeros(3))
        M = without_gravity[: B * n].reshape(B, n, n).transpose(0, 2, 1)
        V = without_gravity[B * n :]
        G = self._rnea(q, np.zeros_like(q), np.zeros_like(q), self.gravity)
        return M, V, G


def _skew(c: np.ndarray) -> np.ndarray:
    """[c]x with v @ [c]x = v x c for row vectors v."""
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def _rt(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Batched R^T v for R (B, 3, 3) and row vectors v (B, 3)."""
    return np.einsum("bji,bj->bi", R, v)


def _r(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Batched R v for R (B, 3, 3) and row vectors v (B, 3)."""
    return np.einsum("bij,bj->bi", R, v)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched a x b for arrays (B, 3)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def compile_robot(robot: Robot, values: Mapping[str, float] | None = None) -> NumericRobot:
    """Substitute ``values`` (by parameter name) into the robot's constants, once.

    Raises MissingValues naming the parameters still without a value.
    """
    by_name = {p.name: p.symbol for p in robot.parameters}
    subs = {by_name[k]: sp.Float(v) for k, v in (values or {}).items() if k in by_name}
    ch = chain(robot)
    alpha, a, theta0, d0 = [], [], [], []
    for k, joint in enumerate(robot.joints):
        if robot.convention == "modified":
            al, aa = joint.alpha, joint.a
        else:
            prev = robot.joints[k - 1] if k else None
            al, aa = (prev.alpha, prev.a) if prev else (0, 0)
        alpha.append(_number(al, subs, f"joint {k + 1}'s alpha"))
        a.append(_number(aa, subs, f"joint {k + 1}'s a"))
        theta = joint.theta - joint.q if joint.is_revolute else joint.theta
        d = joint.d if joint.is_revolute else joint.d - joint.q
        theta0.append(_number(theta, subs, f"joint {k + 1}'s theta"))
        d0.append(_number(d, subs, f"joint {k + 1}'s d"))
    mass = [_number(b.mass, subs, f"link {k + 1}'s mass") for k, b in enumerate(ch.bodies)]
    com = [[_number(c, subs, f"link {k + 1}'s com") for c in b.com] for k, b in enumerate(ch.bodies)]
    inertia = [
        [[_number(e, subs, f"link {k + 1}'s inertia") for e in row] for row in b.inertia] for k, b in enumerate(ch.bodies)
    ]
    gravity = [_number(c, subs, "gravity") for c in ch.gravity]
    return NumericRobot(
        revolute=np.array([j.is_revolute for j in robot.joints]),
        alpha=np.array(alpha),
        a=np.array(a),
        theta0=np.array(theta0),
        d0=np.array(d0),
        mass=np.array(mass),
        com=np.array(com),
        inertia=np.array(inertia),
        gravity=np.array(gravity),
    )

"""The numeric path: Newton-Euler dynamics evaluated with numpy, no symbolic expressions.

:func:`compile_robot` turns a :class:`~robograde.spec.Robot` and values for its
parameters into a :class:`NumericRobot` of plain arrays, once. Its methods
evaluate, batched over any number of samples (leading axis):

    tau = M(q) qdd + V(q, qd) + G(q)          NumericRobot.tau
    M(q), V(q, qd), G(q)                      NumericRobot.dynamics

with the same recursion as :mod:`.newton_euler` (Craig eqs. 6.45-6.53),
on floats for one sample and vectorised over the samples of a batch. M is
obtained by running the recursion for the N unit accelerations at once,
stacked into the batch.

The fast numeric path is :mod:`.compiled` (one compiled kernel per robot, built from the
exact program); this recursion is kept as its independent check and as the baseline of
``make bench``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import sympy as sp

from ..spec import Robot
from .chain import chain
from .simplify import as_expr

__all__ = ["NumericRobot", "compile_robot", "MissingValues"]


class MissingValues(ValueError):
    """Some parameter has no numeric value."""


def _number(expr, values: Mapping[sp.Symbol, float], what: str) -> float:
    value = as_expr(expr).xreplace(values)
    if value.free_symbols:
        names = ", ".join(sorted(s.name for s in value.free_symbols))
        raise MissingValues(f"{what} needs values for: {names}")
    return float(value)


def _cross(a, b):
    """a x b for 3-tuples of components (floats, or arrays of samples)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _add3(a, b, c):
    return (a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2])


def _rot(R, v):
    """R v."""
    r0, r1, r2 = R
    return (
        r0[0] * v[0] + r0[1] * v[1] + r0[2] * v[2],
        r1[0] * v[0] + r1[1] * v[1] + r1[2] * v[2],
        r2[0] * v[0] + r2[1] * v[1] + r2[2] * v[2],
    )


def _rot_t(R, v):
    """R^T v."""
    r0, r1, r2 = R
    return (
        r0[0] * v[0] + r1[0] * v[1] + r2[0] * v[2],
        r0[1] * v[0] + r1[1] * v[1] + r2[1] * v[2],
        r0[2] * v[0] + r1[2] * v[1] + r2[2] * v[2],
    )


@dataclass(frozen=True, eq=False)
class NumericRobot:
    """A robot in body form with every constant a float (see :mod:`.chain`).

    Link i's Craig step has fixed twist ``alpha[i]`` and length ``a[i]``; its
    joint adds ``q`` to ``theta0[i]`` (revolute) or ``d0[i]`` (prismatic).
    The recursion works on 3-tuples of components, so the same code runs on
    floats (one sample: plain Python arithmetic, no numpy overhead) and on
    arrays (a batch: each component an array of samples).
    """

    revolute: tuple[bool, ...]
    alpha: tuple[float, ...]
    a: tuple[float, ...]
    theta0: tuple[float, ...]
    d0: tuple[float, ...]
    mass: tuple[float, ...]
    com: tuple[tuple[float, float, float], ...]
    inertia: tuple[tuple[tuple[float, ...], ...], ...]
    gravity: tuple[float, float, float]

    @property
    def n(self) -> int:
        return len(self.revolute)

    def tau(self, q, qd, qdd, gravity: bool = True) -> np.ndarray:
        """Joint torques/forces for q, qd, qdd of shape (N,) (one sample) or (B, N); returns (B, N)."""
        q, qd, qdd = np.broadcast_arrays(*(np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd)))
        g = self.gravity if gravity else (0.0, 0.0, 0.0)
        if q.shape[0] == 1:
            return np.array([self._rnea(q[0].tolist(), qd[0].tolist(), qdd[0].tolist(), g, math.cos, math.sin)])
        return np.stack(self._rnea(list(q.T), list(qd.T), list(qdd.T), g, np.cos, np.sin), axis=-1)

    def _rnea(self, q, qd, qdd, g, cos, sin) -> list:
        """Craig eqs. 6.45-6.53 with ^0vd_0 = -g; q, qd, qdd are per-joint components."""
        n = self.n
        zero = 0.0 * q[0]
        w = wd = (zero, zero, zero)
        vd = (zero - g[0], zero - g[1], zero - g[2])
        steps, forces, torques = [], [], []
        for i in range(n):
            theta, d = (self.theta0[i] + q[i], self.d0[i]) if self.revolute[i] else (self.theta0[i], self.d0[i] + q[i])
            ct, st = cos(theta), sin(theta)
            ca, sa = math.cos(self.alpha[i]), math.sin(self.alpha[i])
            R = ((ct, -st, 0.0), (st * ca, ct * ca, -sa), (st * sa, ct * sa, ca))  # ^{i}R_{i+1}
            P = (self.a[i], -sa * d, ca * d)  # ^{i}P_{i+1}
            steps.append((R, P))
            vd = _rot_t(R, _add3(_cross(wd, P), _cross(w, _cross(w, P)), vd))
            w_in, wd_in = _rot_t(R, w), _rot_t(R, wd)
            if self.revolute[i]:
                w = (w_in[0], w_in[1], w_in[2] + qd[i])
                wd = (wd_in[0] + w_in[1] * qd[i], wd_in[1] - w_in[0] * qd[i], wd_in[2] + qdd[i])
            else:
                w, wd = w_in, wd_in
                vd = (vd[0] + 2 * w[1] * qd[i], vd[1] - 2 * w[0] * qd[i], vd[2] + qdd[i])
            pc, I, m = self.com[i], self.inertia[i], self.mass[i]
            vdc = _add3(_cross(wd, pc), _cross(w, _cross(w, pc)), vd)
            forces.append((m * vdc[0], m * vdc[1], m * vdc[2]))
            torques.append(_add(_rot(I, wd), _cross(w, _rot(I, w))))
        tau = [zero] * n
        f = nt = None
        for i in range(n - 1, -1, -1):
            pc_f = _cross(self.com[i], forces[i])
            if f is None:
                f, nt = forces[i], _add(torques[i], pc_f)
            else:
                R, P = steps[i + 1]
                Rf = _rot(R, f)
                nt = _add(_add3(torques[i], _rot(R, nt), pc_f), _cross(P, Rf))
                f = _add(Rf, forces[i])
            tau[i] = nt[2] if self.revolute[i] else f[2]
        return tau

    def dynamics(self, q, qd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M (B, N, N), V (B, N), G (B, N)) at q, qd of shape (B, N), in two batched recursions."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        qd = np.broadcast_to(np.atleast_2d(np.asarray(qd, dtype=float)), q.shape)
        B, n = q.shape
        # n unit accelerations per sample give M's columns; then qd with qdd = 0 gives V
        Q = np.concatenate([np.repeat(q, n, axis=0), q])
        QD = np.concatenate([np.zeros((B * n, n)), qd])
        QDD = np.concatenate([np.tile(np.eye(n), (B, 1)), np.zeros((B, n))])
        without_gravity = self.tau(Q, QD, QDD, gravity=False)
        M = without_gravity[: B * n].reshape(B, n, n).transpose(0, 2, 1)
        V = without_gravity[B * n :]
        G = self.tau(q, np.zeros_like(q), np.zeros_like(q))
        return M, V, G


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
        revolute=tuple(j.is_revolute for j in robot.joints),
        alpha=tuple(alpha),
        a=tuple(a),
        theta0=tuple(theta0),
        d0=tuple(d0),
        mass=tuple(mass),
        com=tuple(tuple(c) for c in com),
        inertia=tuple(tuple(tuple(row) for row in I) for I in inertia),
        gravity=tuple(gravity),
    )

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
    def _constants(self) -> list[dict]:
        """Per link: Rx(alpha) and its transpose, and the skew matrices of the constant vectors.

        With row vectors, v x c = v @ [c]x and Rx(alpha)^T v = v @ Rx(alpha).
        """
        out = []
        for i in range(self.n):
            ca, sa = np.cos(self.alpha[i]), np.sin(self.alpha[i])
            Rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
            out.append({"Rx": Rx, "RxT": Rx.T.copy(), "com_x": _skew(self.com[i]), "I": self.inertia[i], "IT": self.inertia[i].T.copy()})
        return out

    def tau(self, q, qd, qdd, gravity: bool = True) -> np.ndarray:
        """Joint torques/forces, shape (B, N), for q, qd, qdd of shape (B, N) or (N,)."""
        q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
        q, qd, qdd = np.broadcast_arrays(q, qd, qdd)
        return self._rnea(q, qd, qdd, self.gravity if gravity else np.zeros(3))

    def _rnea(self, q, qd, qdd, g) -> np.ndarray:
        B, n = q.shape
        consts = self._constants
        theta = np.where(self.revolute, self.theta0 + q, self.theta0)
        d = np.where(self.revolute, self.d0, self.d0 + q)
        ct, st = np.cos(theta), np.sin(theta)
        ca, sa = np.cos(self.alpha), np.sin(self.alpha)
        # ^{i-1}P_i = [a, -sa d, ca d], (B, N, 3)
        P = np.stack([np.broadcast_to(self.a, d.shape), -sa * d, ca * d], axis=-1)
        w = np.zeros((B, 3))
        wd = np.zeros((B, 3))
        vd = np.tile(-np.asarray(g, dtype=float), (B, 1))
        forces, torques = [], []
        for i in range(n):
            k = consts[i]
            c, s, Pi = ct[:, i], st[:, i], P[:, i]
            # R^T x = Rz(theta)^T Rx(alpha)^T x
            vd = _rz_t(_cross(wd, Pi) + _cross(w, _cross(w, Pi)) + vd, c, s, k["Rx"])
            w_in, wd_in = _rz_t(w, c, s, k["Rx"]), _rz_t(wd, c, s, k["Rx"])
            if self.revolute[i]:
                w, wd = w_in, wd_in
                w[:, 2] += qd[:, i]
                wd[:, 0] += w_in[:, 1] * qd[:, i]
                wd[:, 1] -= w_in[:, 0] * qd[:, i]
                wd[:, 2] += qdd[:, i]
            else:
                w, wd = w_in, wd_in
                vd[:, 0] += 2 * w[:, 1] * qd[:, i]
                vd[:, 1] -= 2 * w[:, 0] * qd[:, i]
                vd[:, 2] += qdd[:, i]
            # vd_C = wd x p + w x (w x p) + vd, with w x (w x p) = w (w.p) - p (w.w)
            pc = self.com[i]
            wp = w @ pc
            ww = np.einsum("bi,bi->b", w, w)
            vdc = wd @ k["com_x"] + w * wp[:, None] - pc * ww[:, None] + vd
            forces.append(self.mass[i] * vdc)
            torques.append(wd @ k["IT"] + _cross(w, w @ k["IT"]))
        tau = np.empty((B, n))
        f = np.zeros((B, 3))
        nt = np.zeros((B, 3))
        for i in range(n - 1, -1, -1):
            k = consts[i]
            if i + 1 < n:
                c, s, Rx = ct[:, i + 1], st[:, i + 1], consts[i + 1]["RxT"]
                Rf = _rz(f, c, s, Rx)  # ^iR_{i+1} f_{i+1}
                nt = torques[i] + _rz(nt, c, s, Rx) - forces[i] @ k["com_x"] + _cross(P[:, i + 1], Rf)
                f = Rf + forces[i]
            else:
                f = forces[i]
                nt = torques[i] - forces[i] @ k["com_x"]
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


def _rz_t(v: np.ndarray, c: np.ndarray, s: np.ndarray, Rx: np.ndarray) -> np.ndarray:
    """Rz(theta)^T Rx(alpha)^T v for row vectors v (B, 3); c, s = cos, sin theta (B,)."""
    u = v @ Rx
    out = np.empty_like(u)
    out[:, 0] = c * u[:, 0] + s * u[:, 1]
    out[:, 1] = c * u[:, 1] - s * u[:, 0]
    out[:, 2] = u[:, 2]
    return out


def _rz(v: np.ndarray, c: np.ndarray, s: np.ndarray, RxT: np.ndarray) -> np.ndarray:
    """Rx(alpha) Rz(theta) v for row vectors v (B, 3)."""
    u = np.empty_like(v)
    u[:, 0] = c * v[:, 0] - s * v[:, 1]
    u[:, 1] = s * v[:, 0] + c * v[:, 1]
    u[:, 2] = v[:, 2]
    return u @ RxT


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

"""Kinematic and Cartesian quantities at one configuration, in floating point.

When every value an answer depends on is given, transforms, link velocities and
accelerations, Jacobians and the Cartesian dynamics are computed here with numpy
on 4x4 and 3-vector arrays, never as symbolic expressions. The formulas are the
symbolic engine's, on numbers:

- link transforms (Craig eq. 3.6, modified DH) ``^{i-1}T_i = Rx(alpha_{i-1}) Dx(a_{i-1})
  Rz(theta_i) Dz(d_i)``, or ``Rz(theta_i) Dz(d_i) Dx(a_i) Rx(alpha_i)`` (standard DH), and
  frame poses as their products;
- link velocities and accelerations by the outward recursion in body frames (Craig eqs.
  5.45-5.47 and 6.45-6.47, true kinematic accelerations, no gravity), the origin of frame
  {i} as a point of link i: ``v_O = v_B + w x r``, ``vd_O = vd_B + wd x r + w x (w x r)``;
- the Jacobian about the tool point by columns (Craig section 5.7): for a revolute joint
  ``J_v,j = z_j x (p_T - o_j)`` and ``J_w,j = z_j``; for a prismatic one ``J_v,j = z_j``
  and ``J_w,j = 0``; in frame {k}: ``^kJ = diag(^kR_0, ^kR_0) ^0J`` (Craig eq. 5.101);
- its time derivative analytically: with ``zd_j = w_j x z_j`` (z_j is fixed in link j),
  ``d/dt J_v,j = zd_j x (p_T - o_j) + z_j x (pd_T - od_j)`` (revolute), ``zd_j`` (prismatic),
  ``d/dt J_w,j = zd_j`` (revolute), and in frame {k}:
  ``^kJd = diag(^kR_0, ^kR_0) (^0Jd - diag([w_k x], [w_k x]) ^0J)``;
- ``M_x = J^-T M J^-1``, ``V_x = J^-T (V - M J^-1 Jd qd)``, ``G_x = J^-T G`` (Craig eqs.
  6.99-6.101; J^-1 the pseudo-inverse of a full-rank non-square J), with M, V, G from the
  numeric Newton-Euler path (:mod:`.numeric`).

:class:`NumericChain` holds one configuration as plain floats; :func:`needed_symbols`
says which values a question's answer needs; :func:`numeric_answer` answers a question.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import EngineError
from .simplify import as_expr

__all__ = [
    "KINEMATIC_ASKS",
    "NumericChain",
    "cartesian_dynamics",
    "needed_symbols",
    "numeric_answer",
]

_LINK_QUANTITIES = (
    "angular_velocity", "angular_acceleration", "linear_velocity", "linear_acceleration",
    "com_velocity", "com_acceleration",
)
_POSE_ASKS = ("transform", "rotation", "position")
_CARTESIAN_ASKS = ("cartesian_mass_matrix", "cartesian_velocity_terms", "cartesian_gravity_terms")

#: The questions this module answers numerically.
KINEMATIC_ASKS = frozenset(_POSE_ASKS + _LINK_QUANTITIES + ("jacobian", "jacobian_derivative") + _CARTESIAN_ASKS)

#: A Jacobian whose smallest singular value is below this fraction of its largest is singular here.
SINGULAR = 1e-12

_Z = np.array([0.0, 0.0, 1.0])


def _craig_step(ca: float, sa: float, a: float, ct: float, st: float, d: float) -> np.ndarray:
    """^{i-1}T_i = Rx(alpha) Dx(a) Rz(theta) Dz(d) (Craig eq. 3.6), from cosines and sines."""
    return np.array([
        [ct, -st, 0.0, a],
        [st * ca, ct * ca, -sa, -sa * d],
        [st * sa, ct * sa, ca, ca * d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def _standard_step(ct: float, st: float, d: float, a: float, ca: float, sa: float) -> np.ndarray:
    """^{i-1}T_i = Rz(theta) Dz(d) Dx(a) Rx(alpha) (standard DH)."""
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def _inverse(T: np.ndarray) -> np.ndarray:
    """(^aT_b)^-1 = [R^T, -R^T P]."""
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def _cross(a, b) -> np.ndarray:
    """a x b for 3-vectors (np.cross costs ten times more on vectors this small)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _skew(w: np.ndarray) -> np.ndarray:
    """[w x], the matrix of the cross product with w."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


@dataclass(frozen=True)
class Motion:
    """Motion of link i in its body frame {B_i}: w, wd, v, vd (origin), vc, vdc (centre of mass)."""

    w: np.ndarray
    wd: np.ndarray
    v: np.ndarray
    vd: np.ndarray
    vc: np.ndarray
    vdc: np.ndarray


@dataclass(frozen=True, eq=False)
class NumericChain:
    """A robot at one configuration, every quantity a float (the body form of :mod:`.chain`).

    ``steps[i]`` is ^{B_i}T_{B_{i+1}} (a Craig step, for either convention), ``frames[i]`` is
    ^{B_{i+1}}T_{i+1} (the user's frame on link i+1: identity in the modified convention),
    ``user_steps[i]`` is ^{i}T_{i+1} as the problem's convention defines it, ``com[i]`` is
    link i+1's centre of mass in {B_{i+1}}, ``tool`` the tool point in {N}. Indices are
    0-based here; questions name frames and links 1-based, as Craig does.
    """

    revolute: tuple[bool, ...]
    steps: tuple[np.ndarray, ...]
    frames: tuple[np.ndarray, ...]
    user_steps: tuple[np.ndarray, ...]
    com: tuple[np.ndarray, ...]
    tool: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @property
    def n(self) -> int:
        return len(self.revolute)

    @classmethod
    def from_robot(cls, robot, values: Mapping[str, float]) -> NumericChain | None:
        """The chain of ``robot`` (a :class:`~robograde.spec.Robot`) at ``values`` (by symbol name).

        Rates missing from ``values`` are 0; any other entry without a value is NaN
        (:func:`needed_symbols` says which values an answer uses; a NaN reaching an answer
        makes it undefined, never wrong). None when a joint's moving entry is not its
        variable plus a constant (the recursion's assumption, as in :mod:`.numeric`).
        """
        symbols = robot.symbols()
        subs = {symbols[k]: sp.Float(float(v), 17) for k, v in values.items() if k in symbols}

        def number(expr) -> float:
            value = as_expr(expr).xreplace(subs)
            return math.nan if value.free_symbols else float(value)

        def cos_sin(expr) -> tuple[float, float]:
            value = as_expr(expr).xreplace(subs)
            if value.free_symbols:
                return math.nan, math.nan
            return float(sp.cos(value)), float(sp.sin(value))

        joints = robot.joints
        for j in joints:
            moving = j.theta if j.is_revolute else j.d
            fixed = j.d if j.is_revolute else j.theta
            if (moving - j.q).has(j.q) or as_expr(fixed).has(j.q):
                return None
        rows = [(cos_sin(j.alpha), number(j.a), cos_sin(j.theta), number(j.d)) for j in joints]
        steps, frames, user_steps, com = [], [], [], []
        for k, (j, link) in enumerate(zip(joints, robot.links)):
            (ca, sa), a, (ct, st), d = rows[k]
            pc = np.array([number(c) for c in link.com])
            if robot.convention == "modified":
                steps.append(_craig_step(ca, sa, a, ct, st, d))
                frames.append(np.eye(4))
                user_steps.append(steps[-1])
                com.append(pc)
            else:
                (pca, psa), pa = (rows[k - 1][0], rows[k - 1][1]) if k else ((1.0, 0.0), 0.0)
                steps.append(_craig_step(pca, psa, pa, ct, st, d))
                frame = np.eye(4)  # ^{B_i}T_i = Dx(a_i) Rx(alpha_i)
                frame[:3, :3] = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]]
                frame[0, 3] = a
                frames.append(frame)
                user_steps.append(_standard_step(ct, st, d, a, ca, sa))
                com.append(frame[:3, :3] @ pc + frame[:3, 3])
        tool = np.array([number(c) for c in robot.tool])
        qd = np.array([float(values.get(j.qd.name, 0.0)) for j in joints])
        qdd = np.array([float(values.get(j.qdd.name, 0.0)) for j in joints])
        return cls(tuple(j.is_revolute for j in joints), tuple(steps), tuple(frames), tuple(user_steps),
                   tuple(com), tool, qd, qdd)

    # ------------------------------------------------------------------ poses

    def body_poses(self) -> list[np.ndarray]:
        """^0T_{B_i} for i = 0..N (index 0 is the base frame)."""
        poses = [np.eye(4)]
        for step in self.steps:
            poses.append(poses[-1] @ step)
        return poses

    def frame_pose(self, i: int, poses: Sequence[np.ndarray] | None = None) -> np.ndarray:
        """^0T_i for the user's frame {i}, i = 0..N."""
        if i == 0:
            return np.eye(4)
        poses = poses if poses is not None else self.body_poses()
        return poses[i] @ self.frames[i - 1]

    def relative_pose(self, to: int, frm: int) -> np.ndarray:
        """^{to}T_{frm}, composed from the problem's own link transforms."""
        lo, hi = sorted((to, frm))
        pose = np.eye(4)
        for i in range(lo, hi):
            pose = pose @ self.user_steps[i]
        return pose if to <= frm else _inverse(pose)

    # ------------------------------------------------------------------ motion

    def motion(self) -> list[Motion]:
        """Velocities and accelerations of every link in its body frame (Craig eqs. 5.45-5.47, 6.45-6.47)."""
        w, wd, v, vd = np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)
        out = []
        for i, step in enumerate(self.steps):
            R, P = step[:3, :3], step[:3, 3]  # ^iR_{i+1}, ^iP_{i+1}; R^T maps {i} into {i+1}
            vd_new = R.T @ (_cross(wd, P) + _cross(w, _cross(w, P)) + vd)
            v_new = R.T @ (v + _cross(w, P))
            w_in, wd_in = R.T @ w, R.T @ wd
            rate, accel = self.qd[i], self.qdd[i]
            if self.revolute[i]:
                w_new = w_in + rate * _Z
                wd_new = wd_in + _cross(w_in, rate * _Z) + accel * _Z
            else:
                w_new, wd_new = w_in, wd_in
                vd_new = vd_new + 2 * _cross(w_new, rate * _Z) + accel * _Z
                v_new = v_new + rate * _Z
            pc = self.com[i]
            vc = v_new + _cross(w_new, pc)
            vdc = _cross(wd_new, pc) + _cross(w_new, _cross(w_new, pc)) + vd_new
            out.append(Motion(w_new, wd_new, v_new, vd_new, vc, vdc))
            w, wd, v, vd = w_new, wd_new, v_new, vd_new
        return out

    def link_vector(self, quantity: str, link: int, frame: int) -> np.ndarray:
        """The ``quantity`` of link ``link`` (1-based) expressed in frame {frame}, a 3-vector."""
        m = self.motion()[link - 1]
        r = self.frames[link - 1][:3, 3]  # ^{B_i}P_{i ORG}
        value = {
            "angular_velocity": lambda: m.w,
            "angular_acceleration": lambda: m.wd,
            "linear_velocity": lambda: m.v + _cross(m.w, r),
            "linear_acceleration": lambda: m.vd + _cross(m.wd, r) + _cross(m.w, _cross(m.w, r)),
            "com_velocity": lambda: m.vc,
            "com_acceleration": lambda: m.vdc,
        }[quantity]()
        poses = self.body_poses()
        return self.frame_pose(frame, poses)[:3, :3].T @ (poses[link][:3, :3] @ value)

    # ------------------------------------------------------------------ Jacobians

    def _base_jacobians(self) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list[np.ndarray]]:
        """(^0J, ^0Jd, poses, angular velocities of the links in {0})."""
        poses = self.body_poses()
        motion = self.motion()
        p = self.frame_pose(self.n, poses) @ np.append(self.tool, 1.0)
        p = p[:3]
        omegas = [np.zeros(3)] + [poses[i + 1][:3, :3] @ motion[i].w for i in range(self.n)]
        J = np.zeros((6, self.n))
        for j in range(self.n):
            z, o = poses[j + 1][:3, 2], poses[j + 1][:3, 3]
            if self.revolute[j]:
                J[:3, j], J[3:, j] = _cross(z, p - o), z
            else:
                J[:3, j] = z
        pd = J[:3] @ self.qd  # the tool point's velocity
        Jd = np.zeros((6, self.n))
        for j in range(self.n):
            R, o = poses[j + 1][:3, :3], poses[j + 1][:3, 3]
            z, zd = R[:, 2], _cross(omegas[j + 1], R[:, 2])
            od = R @ motion[j].v  # the velocity of the origin of {B_j}, on the joint's axis
            if self.revolute[j]:
                Jd[:3, j] = _cross(zd, p - o) + _cross(z, pd - od)
                Jd[3:, j] = zd
            else:
                Jd[:3, j] = zd
        return J, Jd, poses, omegas

    def jacobian(self, frame: int = 0, rows: Sequence[int] | None = None) -> np.ndarray:
        """^{frame}J (6 x N, linear rows first), optionally only the given rows (0-based)."""
        J, _, poses, _ = self._base_jacobians()
        R = self.frame_pose(frame, poses)[:3, :3]
        out = np.vstack([R.T @ J[:3], R.T @ J[3:]])
        return out if rows is None else out[list(rows)]

    def jacobian_derivative(self, frame: int = 0, rows: Sequence[int] | None = None) -> np.ndarray:
        """d/dt ^{frame}J = diag(^kR_0, ^kR_0) (^0Jd - diag([w_k x], [w_k x]) ^0J)."""
        J, Jd, poses, omegas = self._base_jacobians()
        R = self.frame_pose(frame, poses)[:3, :3]
        W = _skew(omegas[frame])  # frame {k} is fixed on link k (the base frame does not move)
        out = np.vstack([R.T @ (Jd[:3] - W @ J[:3]), R.T @ (Jd[3:] - W @ J[3:])])
        return out if rows is None else out[list(rows)]


def cartesian_dynamics(J: np.ndarray, Jd: np.ndarray, qd: np.ndarray, M: np.ndarray, V: np.ndarray,
                       G: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M_x, V_x, G_x) = (J^-T M J^-1, J^-T (V - M J^-1 Jd qd), J^-T G) (Craig eqs. 6.99-6.101).

    J^-1 is the inverse of a square J, otherwise (J^T J)^-1 J^T (tall) or J^T (J J^T)^-1
    (wide), the pseudo-inverse of a full-rank J. Raises EngineError where J is singular
    (its smallest singular value below :data:`SINGULAR` times its largest).
    """
    s = np.linalg.svd(J, compute_uv=False)
    if not np.all(np.isfinite(s)) or s.size == 0 or s[-1] <= SINGULAR * s[0]:
        raise EngineError("the Jacobian is singular here, so the Cartesian quantities are undefined")
    rows, cols = J.shape
    if rows == cols:
        Jinv = np.linalg.inv(J)
    elif rows > cols:
        Jinv = np.linalg.solve(J.T @ J, J.T)
    else:
        Jinv = J.T @ np.linalg.inv(J @ J.T)
    Mx = Jinv.T @ M @ Jinv
    Vx = Jinv.T @ (V - M @ (Jinv @ (Jd @ qd)))
    Gx = Jinv.T @ G
    return Mx, Vx, Gx


# ---------------------------------------------------------------------------- questions


def needed_symbols(robot, question) -> set:
    """The symbols (sympy) whose values the numeric answer to ``question`` needs.

    The DH entries of the joints the quantity passes through (transforms: those between the
    two frames; link quantities: joints 1 to max(link, frame); Jacobians: all) with their
    variables, the rates the quantity uses, the centre of mass for com_*, the tool point for
    Jacobians, and every parameter and joint rate the dynamics needs for the Cartesian ones.
    """
    ask = question.ask
    joints = robot.joints

    def free(*exprs) -> set:
        out: set = set()
        for e in exprs:
            out |= as_expr(e).free_symbols
        return out

    def geometry(stop: int, start: int = 0) -> set:
        out: set = set()
        for j in joints[start:stop]:
            out |= free(j.alpha, j.a, j.d, j.theta) | {j.q}
        return out

    if ask in _POSE_ASKS:  # ^{lo}T_{hi} is the product of the rows lo+1..hi
        lo, hi = sorted((question.to_frame, question.from_frame))
        return geometry(hi, lo)
    if ask in _LINK_QUANTITIES:
        link = question.link
        out = geometry(max(link, question.frame)) | {j.qd for j in joints[:link]}
        if ask.endswith("acceleration"):
            out |= {j.qdd for j in joints[:link]}
        if ask.startswith("com_"):
            out |= free(*robot.links[link - 1].com)
        return out
    out = geometry(len(joints)) | free(*robot.tool)
    if ask == "jacobian_derivative":
        out |= set(robot.qd)
    if ask in _CARTESIAN_ASKS:
        out |= {p.symbol for p in robot.parameters}
        if ask == "cartesian_velocity_terms":
            out |= set(robot.qd)
    return out


def numeric_answer(robot, question, values: Mapping[str, float]) -> np.ndarray | None:
    """The answer to a kinematic or Cartesian ``question`` at ``values`` (by symbol name), a 2-D array.

    None when the robot is outside what this path handles (a moving DH entry that is not its
    variable plus a constant); the caller then uses the symbolic engine.
    """
    chain = NumericChain.from_robot(robot, values)
    if chain is None:
        return None
    ask = question.ask
    if ask in _POSE_ASKS:
        T = chain.relative_pose(question.to_frame, question.from_frame)
        return {"transform": T, "rotation": T[:3, :3], "position": T[:3, 3:]}[ask]
    if ask in _LINK_QUANTITIES:
        return chain.link_vector(ask, question.link, question.frame).reshape(3, 1)
    if ask == "jacobian":
        return chain.jacobian(question.frame, question.rows)
    if ask == "jacobian_derivative":
        return chain.jacobian_derivative(question.frame, question.rows)
    from .numeric import compile_robot

    params = {p.name: values[p.name] for p in robot.parameters}
    nrobot = compile_robot(robot, params)
    q = np.array([[float(values[j.variable]) for j in robot.joints]])
    M, V, G = nrobot.dynamics(q, chain.qd[None])
    J = chain.jacobian(question.frame, question.rows)
    Jd = chain.jacobian_derivative(question.frame, question.rows) if ask == "cartesian_velocity_terms" else J * 0
    Mx, Vx, Gx = cartesian_dynamics(J, Jd, chain.qd, M[0], V[0], G[0])
    return {"cartesian_mass_matrix": Mx, "cartesian_velocity_terms": Vx.reshape(-1, 1),
            "cartesian_gravity_terms": Gx.reshape(-1, 1)}[ask]

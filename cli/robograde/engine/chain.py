"""The kinematic chain of a robot: link transforms in both DH conventions.

Craig's modified DH (Craig eq. 3.6) gives

    ^{i-1}T_i = Rx(alpha_{i-1}) Dx(a_{i-1}) Rz(theta_i) Dz(d_i),

so joint i moves about (or along) Z_i of frame {i}, the frame attached to
link i. The standard convention gives ^{i-1}T_i = Rz(theta_i) Dz(d_i)
Dx(a_i) Rx(alpha_i): joint i moves about Z_{i-1}. Both are reduced to one
internal form: each link i has a *body frame* {B_i} whose Z axis is joint
i's axis, reached from {B_{i-1}} by a Craig step. For the modified
convention {B_i} is frame {i}; for the standard one {B_i} is frame {i-1}
turned by the joint, and frame {i} = {B_i} Dx(a_i) Rx(alpha_i) is a fixed
offset on link i. The dynamics recursions then run in one form only.

All vectors here are tuples of three sympy expressions and rotations are
tuples of three rows, which keeps the recursions fast and the expressions
unexpanded.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from ..spec import Robot

Vec = tuple  # (x, y, z) of sympy expressions
Rot = tuple  # three rows of three sympy expressions

ZERO = sp.Integer(0)
ONE = sp.Integer(1)
ZERO3: Vec = (ZERO, ZERO, ZERO)
IDENTITY: Rot = ((ONE, ZERO, ZERO), (ZERO, ONE, ZERO), (ZERO, ZERO, ONE))


def cross(a: Vec, b: Vec) -> Vec:
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def add(*vs: Vec) -> Vec:
    """The sum of 3-vectors."""
    return tuple(sp.Add(*(v[k] for v in vs)) for k in range(3))


def scale(s, v: Vec) -> Vec:
    """s v."""
    return (s * v[0], s * v[1], s * v[2])


def dot(a: Vec, b: Vec):
    """a . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def matvec(R: Rot, v: Vec) -> Vec:
    """R v."""
    return tuple(R[r][0] * v[0] + R[r][1] * v[1] + R[r][2] * v[2] for r in range(3))


def tmatvec(R: Rot, v: Vec) -> Vec:
    """R^T v."""
    return tuple(R[0][c] * v[0] + R[1][c] * v[1] + R[2][c] * v[2] for c in range(3))


def matmul(A: Rot, B: Rot) -> Rot:
    """A B."""
    return tuple(tuple(sp.Add(*(A[r][k] * B[k][c] for k in range(3))) for c in range(3)) for r in range(3))


def transpose(R: Rot) -> Rot:
    """R^T."""
    return tuple(tuple(R[c][r] for c in range(3)) for r in range(3))


def rot_x(angle) -> Rot:
    """Rotation about X by ``angle``."""
    c, s = sp.cos(angle), sp.sin(angle)
    return ((ONE, ZERO, ZERO), (ZERO, c, -s), (ZERO, s, c))


@dataclass(frozen=True)
class Pose:
    """A rigid transform ^aT_b as rotation ^aR_b and origin ^aP_{b ORG}."""

    R: Rot
    P: Vec

    def then(self, other: "Pose") -> "Pose":
        """^aT_c = ^aT_b ^bT_c."""
        return Pose(matmul(self.R, other.R), add(matvec(self.R, other.P), self.P))

    def inverse(self) -> "Pose":
        """^bT_a = (^aT_b)^-1 = [R^T, -R^T P]."""
        Rt = transpose(self.R)
        return Pose(Rt, scale(-1, matvec(Rt, self.P)))

    def apply(self, p: Vec) -> Vec:
        """^aP = ^aT_b ^bP for a point."""
        return add(matvec(self.R, p), self.P)

    def matrix(self) -> sp.ImmutableMatrix:
        """The 4x4 homogeneous matrix."""
        rows = [list(self.R[r]) + [self.P[r]] for r in range(3)] + [[ZERO, ZERO, ZERO, ONE]]
        return sp.ImmutableMatrix(rows)


IDENTITY_POSE = Pose(IDENTITY, ZERO3)


@dataclass(frozen=True)
class Body:
    """Link i in body form: the Craig step from {B_{i-1}} and its mass properties in {B_i}.

    ``step`` is ^{B_{i-1}}T_{B_i}; ``com`` is ^{B_i}P_{C_i}; ``inertia`` is ^{C_i}I_i
    with axes parallel to {B_i}; ``frame`` is ^{B_i}T_i, the user's frame {i}
    on link i (identity for the modified convention).
    """

    revolute: bool
    q: sp.Symbol
    qd: sp.Symbol
    qdd: sp.Symbol
    step: Pose
    mass: sp.Expr
    com: Vec
    inertia: Rot
    frame: Pose


@dataclass(frozen=True)
class Chain:
    """A robot reduced to body form, with the gravity vector and tool point."""

    bodies: tuple[Body, ...]
    base_frame: Pose  # ^{B_0}T_0: identity in both conventions
    gravity: Vec  # in {0}
    tool: Vec  # in the user's frame {N}

    @property
    def n(self) -> int:
        return len(self.bodies)


def craig_step(alpha, a, theta, d) -> Pose:
    """^{i-1}T_i = Rx(alpha) Dx(a) Rz(theta) Dz(d) (Craig eq. 3.6)."""
    ca, sa, ct, st = sp.cos(alpha), sp.sin(alpha), sp.cos(theta), sp.sin(theta)
    R = ((ct, -st, ZERO), (st * ca, ct * ca, -sa), (st * sa, ct * sa, ca))
    P = (a, -sa * d, ca * d)
    return Pose(R, P)


def standard_step(theta, d, a, alpha) -> Pose:
    """^{i-1}T_i = Rz(theta) Dz(d) Dx(a) Rx(alpha) (standard DH)."""
    ca, sa, ct, st = sp.cos(alpha), sp.sin(alpha), sp.cos(theta), sp.sin(theta)
    R = ((ct, -st * ca, st * sa), (st, ct * ca, -ct * sa), (ZERO, sa, ca))
    P = (a * ct, a * st, d)
    return Pose(R, P)


@lru_cache(maxsize=64)
def chain(robot: Robot) -> Chain:
    """Reduce ``robot`` to body form (see the module docstring)."""
    bodies = []
    for k, (joint, link) in enumerate(zip(robot.joints, robot.links)):
        inertia = tuple(tuple(link.inertia[r, c] for c in range(3)) for r in range(3))
        if robot.convention == "modified":
            step = craig_step(joint.alpha, joint.a, joint.theta, joint.d)
            frame = IDENTITY_POSE
            com, I_body = tuple(link.com), inertia
        else:
            prev = robot.joints[k - 1] if k else None
            step = craig_step(prev.alpha if prev else ZERO, prev.a if prev else ZERO, joint.theta, joint.d)
            frame = Pose(rot_x(joint.alpha), (joint.a, ZERO, ZERO))  # ^{B_i}T_i = Dx(a_i) Rx(alpha_i)
            com = frame.apply(tuple(link.com))
            I_body = matmul(matmul(frame.R, inertia), transpose(frame.R))
        bodies.append(
            Body(joint.is_revolute, joint.q, joint.qd, joint.qdd, step, link.mass, com, I_body, frame)
        )
    return Chain(tuple(bodies), IDENTITY_POSE, tuple(robot.gravity), tuple(robot.tool))


@lru_cache(maxsize=64)
def body_poses(robot: Robot) -> tuple[Pose, ...]:
    """^0T_{B_i} for i = 0..N (index 0 is the base frame)."""
    ch = chain(robot)
    poses = [IDENTITY_POSE]
    for body in ch.bodies:
        poses.append(poses[-1].then(body.step))
    return tuple(poses)


def frame_pose(robot: Robot, i: int) -> Pose:
    """^0T_i for the user's frame {i}, i = 0..N."""
    if i == 0:
        return IDENTITY_POSE
    return body_poses(robot)[i].then(chain(robot).bodies[i - 1].frame)


def user_step(robot: Robot, i: int) -> Pose:
    """^{i-1}T_i as the problem's own convention defines it."""
    j = robot.joints[i - 1]
    if robot.convention == "modified":
        return craig_step(j.alpha, j.a, j.theta, j.d)
    return standard_step(j.theta, j.d, j.a, j.alpha)


def relative_pose(robot: Robot, to: int, frm: int) -> Pose:
    """^{to}T_{frm}, composed from the problem's own link transforms."""
    lo, hi = sorted((to, frm))
    pose = IDENTITY_POSE
    for i in range(lo + 1, hi + 1):
        pose = pose.then(user_step(robot, i))
    return pose if to <= frm else pose.inverse()


def tool_point(robot: Robot) -> Vec:
    """^0P of the tool point (default: the origin of frame {N})."""
    return frame_pose(robot, robot.dof).apply(chain(robot).tool)

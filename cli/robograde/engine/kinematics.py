"""Transforms, velocities and accelerations of links, expressed in any frame.

^iT_j maps coordinates in frame {j} into frame {i} (Craig's ^iT_j); ^iR_j is
its rotation and ^iP_{j ORG} its origin. A vector quantity of link i
expressed in frame {k} is ^kX_i = ^kR_0 ^0R_{B_i} ^{B_i}X_i, with the
body-frame values from the outward Newton-Euler recursion (true kinematic
accelerations: no gravity). Velocities of the origin of frame {i} are those
of the point fixed on link i there:

    v_O  = v_B + w x r,            vd_O = vd_B + wd x r + w x (w x r)

where r = ^{B_i}P_{i ORG} (zero in the modified convention).
"""

from __future__ import annotations

import sympy as sp

from ..spec import Robot
from .chain import add, body_poses, chain, cross, frame_pose, matvec, relative_pose, tmatvec
from .newton_euler import link_motion

__all__ = ["transform", "rotation", "position", "link_vector", "LINK_QUANTITIES"]

#: Link quantities :func:`link_vector` computes.
LINK_QUANTITIES = (
    "angular_velocity",
    "angular_acceleration",
    "linear_velocity",
    "linear_acceleration",
    "com_velocity",
    "com_acceleration",
)


def transform(robot: Robot, to: int, frm: int) -> sp.ImmutableMatrix:
    """^{to}T_{frm}, the 4x4 homogeneous transform (Craig eq. 3.6 chained)."""
    return relative_pose(robot, to, frm).matrix()


def rotation(robot: Robot, to: int, frm: int) -> sp.ImmutableMatrix:
    """^{to}R_{frm}."""
    return sp.ImmutableMatrix(relative_pose(robot, to, frm).R)


def position(robot: Robot, to: int, frm: int) -> sp.ImmutableMatrix:
    """^{to}P_{frm ORG}, the origin of frame {frm} in frame {to}."""
    return sp.ImmutableMatrix(relative_pose(robot, to, frm).P)


def link_vector(robot: Robot, quantity: str, link: int, frame: int) -> sp.ImmutableMatrix:
    """The ``quantity`` (one of LINK_QUANTITIES) of link ``link``, expressed in frame {frame}."""
    if quantity not in LINK_QUANTITIES:
        raise ValueError(f"unknown link quantity {quantity!r}")
    motion = link_motion(robot)[link - 1]
    r = chain(robot).bodies[link - 1].frame.P
    w, wd = motion.w, motion.wd
    value = {
        "angular_velocity": lambda: w,
        "angular_acceleration": lambda: wd,
        "linear_velocity": lambda: add(motion.v, cross(w, r)),
        "linear_acceleration": lambda: add(motion.vd, cross(wd, r), cross(w, cross(w, r))),
        "com_velocity": lambda: motion.vc,
        "com_acceleration": lambda: motion.vdc,
    }[quantity]()
    in_base = matvec(body_poses(robot)[link].R, value)
    return sp.ImmutableMatrix(tmatvec(frame_pose(robot, frame).R, in_base))

"""Kinematics, Jacobians and Cartesian dynamics against textbook forms and differentiation."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import SYMBOLIC
from helpers import assert_identical, numeric, random_point
from robograde.engine import (
    cartesian_dynamics,
    dynamics_ne,
    jacobian,
    jacobian_derivative,
    link_vector,
    newton_euler,
    reference,
    rotation,
    transform,
)
from robograde.engine.chain import body_poses, chain, frame_pose
from robograde.spec import TIME

sin, cos = sp.sin, sp.cos


def _time_derivative(expr, robot):
    """d/dt of an expression in q and qd (chain rule)."""
    return sum(sp.diff(expr, q) * qd for q, qd in zip(robot.q, robot.qd)) + sum(
        sp.diff(expr, qd) * qdd for qd, qdd in zip(robot.qd, robot.qdd)
    )


def test_one_link_accelerations_on_its_trajectory_match_differentiation(seed_q1):
    """Seed Q-1: p_C(t) = 2 [cos th, sin th, 0] in {0}; differentiate twice and express in {1}."""
    b, c = seed_q1.robot.symbols()["b"], seed_q1.robot.symbols()["c"]
    th = b * TIME + c * TIME**2
    p0 = sp.Matrix([2 * cos(th), 2 * sin(th), 0])
    R01 = sp.Matrix([[cos(th), -sin(th), 0], [sin(th), cos(th), 0], [0, 0, 1]])
    expected_vdc = sp.simplify(R01.T * sp.diff(p0, TIME, 2))
    assert_identical(reference(seed_q1.robot, seed_q1.question("vdc1")), expected_vdc, "1vd_C1")
    assert_identical(expected_vdc, sp.Matrix([-2 * (b + 2 * c * TIME) ** 2, 4 * c, 0]), "closed form")
    assert_identical(reference(seed_q1.robot, seed_q1.question("wd1")), sp.Matrix([0, 0, 2 * c]), "1wd_1")


def test_pr_rotation_matrices_match_craig_eq_3_6(seed_q3):
    """^1R_2 for alpha1 = 90deg from Craig's link transform (eq. 3.6)."""
    t2 = seed_q3.robot.q[1]
    expected = sp.Matrix([[cos(t2), -sin(t2), 0], [0, 0, -1], [sin(t2), cos(t2), 0]])
    assert_identical(rotation(seed_q3.robot, 1, 2), expected, "1R2")
    assert_identical(rotation(seed_q3.robot, 0, 2), expected, "0R2")
    assert_identical(transform(seed_q3.robot, 0, 2)[:3, 3], sp.Matrix([0, 0, seed_q3.robot.q[0]]), "0P2")


def test_transforms_invert_and_compose(problem):
    robot = problem("puma560-arm3").robot
    for i in range(4):
        for j in range(4):
            T = sp.Matrix(transform(robot, i, j)) * sp.Matrix(transform(robot, j, i))
            assert_identical(T, sp.eye(4), f"{i}T{j} {j}T{i}")
    assert_identical(sp.Matrix(transform(robot, 0, 1)) * sp.Matrix(transform(robot, 1, 3)), transform(robot, 0, 3), "0T3")


def test_planar_rr_jacobian_matches_craig_eq_5_66(craig_rr):
    l1, l2 = craig_rr.robot.symbols()["l1"], craig_rr.robot.symbols()["l2"]
    t1, t2 = craig_rr.robot.q
    expected = sp.Matrix(
        [[-l1 * sin(t1) - l2 * sin(t1 + t2), -l2 * sin(t1 + t2)], [l1 * cos(t1) + l2 * cos(t1 + t2), l2 * cos(t1 + t2)]]
    )
    assert_identical(jacobian(craig_rr.robot, 0, rows=(0, 1)), expected, "0J")
    # Craig eq. 5.65: the same Jacobian in frame {2}... rotated back into {0}
    R02 = sp.Matrix(frame_pose(craig_rr.robot, 2).R)
    J2 = sp.Matrix(jacobian(craig_rr.robot, 2))
    assert_identical(R02 * J2[:3, :], sp.Matrix(jacobian(craig_rr.robot, 0))[:3, :], "0R2 2Jv")


def test_pr_jacobian_is_a_unit_slide_and_a_turn_about_minus_y0(seed_q3):
    """The slide moves the tool along Z0; joint 2 turns about Z2 = -Y0 and moves no point on its axis."""
    expected = sp.Matrix([[0, 0], [0, 0], [1, 0], [0, 0], [0, -1], [0, 0]])
    assert_identical(jacobian(seed_q3.robot, 0), expected, "0J")


@pytest.mark.parametrize("name", [n for n in SYMBOLIC if not n.startswith("seed-q1")] + ["puma560-arm3"])
def test_link_velocities_match_differentiated_positions(problem, name):
    """For every link: v_C = d/dt p_C, w from dR/dt R^T, and the outward recursion's values agree.
    (The trajectory problem, seed Q-1, is checked against differentiation in time above.)"""
    robot = problem(name).robot
    poses = body_poses(robot)
    rng = np.random.default_rng(5)
    point = random_point(robot, rng)
    for i, body in enumerate(chain(robot).bodies, start=1):
        pc = sp.Matrix(poses[i].apply(body.com))
        v_expected = pc.applyfunc(lambda e: _time_derivative(e, robot))
        a_expected = v_expected.applyfunc(lambda e: _time_derivative(e, robot))
        np.testing.assert_allclose(numeric(link_vector(robot, "com_velocity", i, 0), point), numeric(v_expected, point), atol=1e-10)
        np.testing.assert_allclose(numeric(link_vector(robot, "com_acceleration", i, 0), point), numeric(a_expected, point), atol=1e-9)
        R = sp.Matrix(poses[i].R)
        W = R.applyfunc(lambda e: _time_derivative(e, robot)) * R.T  # skew(w) in {0}
        w_expected = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(numeric(link_vector(robot, "angular_velocity", i, 0), point), numeric(w_expected, point), atol=1e-10)
        wd_expected = w_expected.applyfunc(lambda e: _time_derivative(e, robot))
        np.testing.assert_allclose(numeric(link_vector(robot, "angular_acceleration", i, 0), point), numeric(wd_expected, point), atol=1e-9)
        # expressed in the link's own frame: the same vector rotated
        Ri = sp.Matrix(frame_pose(robot, i).R)
        np.testing.assert_allclose(
            numeric(link_vector(robot, "angular_velocity", i, i), point), numeric(Ri.T * w_expected, point), atol=1e-10
        )
        origin = sp.Matrix(frame_pose(robot, i).P)
        vo = origin.applyfunc(lambda e: _time_derivative(e, robot))
        np.testing.assert_allclose(numeric(link_vector(robot, "linear_velocity", i, 0), point), numeric(vo, point), atol=1e-10)
        ao = vo.applyfunc(lambda e: _time_derivative(e, robot))
        np.testing.assert_allclose(numeric(link_vector(robot, "linear_acceleration", i, 0), point), numeric(ao, point), atol=1e-9)


@pytest.mark.parametrize("name", ["craig-6.7-planar-rr", "puma560-arm3"])
def test_jacobian_maps_rates_to_tool_velocity_and_its_derivative_to_acceleration(problem, name):
    """[v; w] = J qd, and the tool acceleration is J qdd + Jdot qd (frame {0} and the last frame)."""
    robot = problem(name).robot
    n = robot.dof
    from robograde.engine.chain import tool_point

    p = sp.Matrix(tool_point(robot))
    v = p.applyfunc(lambda e: _time_derivative(e, robot))
    a = v.applyfunc(lambda e: _time_derivative(e, robot))
    qd, qdd = sp.Matrix(robot.qd), sp.Matrix(robot.qdd)
    rng = np.random.default_rng(6)
    point = random_point(robot, rng)
    J, Jd = sp.Matrix(jacobian(robot, 0)), sp.Matrix(jacobian_derivative(robot, 0))
    np.testing.assert_allclose(numeric(J[:3, :] * qd, point), numeric(v, point), atol=1e-10)
    w = link_vector(robot, "angular_velocity", n, 0)
    np.testing.assert_allclose(numeric(J[3:, :] * qd, point), numeric(w, point), atol=1e-10)
    np.testing.assert_allclose(numeric(J[:3, :] * qdd + Jd[:3, :] * qd, point), numeric(a, point), atol=1e-9)
    Rn = sp.Matrix(frame_pose(robot, n).R)
    Jn = sp.Matrix(jacobian(robot, n))
    np.testing.assert_allclose(numeric(Rn * Jn[:3, :], point), numeric(J[:3, :], point), atol=1e-10)


def test_planar_rr_cartesian_dynamics_reproduce_the_joint_torques(craig_rr):
    """Craig section 6.10: with xdd = J qdd + Jdot qd, M_x xdd + V_x + G_x = J^-T tau."""
    robot = craig_rr.robot
    M, V, G = dynamics_ne(robot)
    Mx, Vx, Gx = cartesian_dynamics(robot, M, V, G, frame=0, rows=(0, 1))
    J, Jd = sp.Matrix(jacobian(robot, 0, (0, 1))), sp.Matrix(jacobian_derivative(robot, 0, (0, 1)))
    tau = sp.Matrix(newton_euler(robot))
    rng = np.random.default_rng(8)
    for _ in range(4):
        point = random_point(robot, rng)
        Jn, Jdn = numeric(J, point), numeric(Jd, point)
        qd = np.array([point[s] for s in robot.qd]).reshape(-1, 1)
        qdd = np.array([point[s] for s in robot.qdd]).reshape(-1, 1)
        xdd = Jn @ qdd + Jdn @ qd
        F = numeric(Mx, point) @ xdd + numeric(Vx, point) + numeric(Gx, point)
        np.testing.assert_allclose(F, np.linalg.solve(Jn.T, numeric(tau, point)), rtol=1e-8, atol=1e-8)
        # and M_x is the inverse of J M^-1 J^T (the operational-space inertia)
        Mn = numeric(M, point)
        np.testing.assert_allclose(numeric(Mx, point), np.linalg.inv(Jn @ np.linalg.inv(Mn) @ Jn.T), rtol=1e-8)


def test_pr_cartesian_dynamics_with_the_pseudo_inverse(seed_q3):
    """Seed Q-3: J^T J = I, so J+ = J^T and M_x = J M J^T; V_x = 0 and G_x = 0 since V = G = 0 and J is constant."""
    robot = seed_q3.robot
    sym = robot.symbols()
    J = sp.Matrix([[0, 0], [0, 0], [1, 0], [0, 0], [0, -1], [0, 0]])
    M = sp.diag(sym["m1"] + sym["m2"], sym["Izz2"])
    assert_identical(reference(robot, seed_q3.question("Mx")), J * M * J.T, "Mx")
    assert_identical(reference(robot, seed_q3.question("Vx")), sp.zeros(6, 1), "Vx")
    assert_identical(reference(robot, seed_q3.question("Gx")), sp.zeros(6, 1), "Gx")

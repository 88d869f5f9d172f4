"""Readable dynamics keys: tau from the readable M, V, G; V through the Christoffel symbols of the readable M.

Ground truth: the Newton-Euler answers of the engine (an independent formulation of the same
dynamics), compared at random points to 1e-12, and Craig's closed form for Example 6.7.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from helpers import numeric, random_point
from robograde.engine import dynamics_ne, newton_euler
from robograde.engine.answers import combination_angles
from robograde.engine.lagrange import christoffel_coefficients
from robograde.engine.readable_dynamics import readable_dynamics
from robograde.solving import solve


def _assert_equal_at_points(actual, expected, robot, what, points=3):
    rng = np.random.default_rng(2024)
    for _ in range(points):
        point = random_point(robot, rng)
        a, b = numeric(actual, point), numeric(expected, point)
        scale = max(1.0, float(np.max(np.abs(b))))
        assert np.max(np.abs(a - b)) <= 1e-12 * scale, f"{what}: {a} != {b}"


def test_christoffel_coefficients_give_craig_example_6_7(craig_rr):
    """V = [-m2 l1 l2 s2 qd2^2 - 2 m2 l1 l2 s2 qd1 qd2, m2 l1 l2 s2 qd1^2] (Craig eq. 6.60)."""
    robot = craig_rr.robot
    M = dynamics_ne(robot)[0]
    s = robot.symbols()
    m2, l1, l2, t2 = s["m2"], s["l1"], s["l2"], s["theta2"]
    qd1, qd2 = robot.qd
    C = christoffel_coefficients(M, robot.q)
    V = [sum(c * robot.qd[i] * robot.qd[j] for (kk, i, j), c in C.items() if kk == k) for k in range(2)]
    expected = [-m2 * l1 * l2 * sp.sin(t2) * qd2**2 - 2 * m2 * l1 * l2 * sp.sin(t2) * qd1 * qd2,
                m2 * l1 * l2 * sp.sin(t2) * qd1**2]
    for k in range(2):
        assert sp.simplify(V[k] - expected[k]) == 0, f"V[{k + 1}]"


def test_a_velocity_entry_the_budget_leaves_is_rebuilt_from_the_readable_mass_matrix(problem):
    """With a work budget that tidies every M entry but not V[1], V[1] comes through the Christoffel symbols."""
    robot = problem("puma560-arm3").robot
    angles = combination_angles(robot)
    V0 = dynamics_ne(robot)[1]
    V, _ = readable_dynamics(robot, "velocity_terms", angles, work=12_000)
    assert V[0] != V0[0], "V[1] should have been rebuilt"
    assert sp.count_ops(V[0]) < sp.count_ops(V0[0])
    _assert_equal_at_points(V, V0, robot, "V")


def test_torques_from_the_readable_parts_equal_newton_euler(problem):
    robot = problem("puma560-arm3").robot
    tau, notes = readable_dynamics(robot, "joint_torques", combination_angles(robot))
    assert notes == ()
    _assert_equal_at_points(tau, newton_euler(robot), robot, "tau")


@pytest.mark.slow
def test_readable_puma560_key_equals_newton_euler(problem):
    """The six-joint key: readable M, V, G and tau equal the Newton-Euler ones at random points."""
    spec = problem("puma560")
    robot = spec.robot
    key = dict(solve(spec).answers)
    M, V, G = dynamics_ne(robot)
    for qid, exact in (("M", M), ("V", V), ("G", G), ("tau", newton_euler(robot))):
        _assert_equal_at_points(key[qid], exact, robot, qid, points=2)
    assert sum(sp.count_ops(e) for e in key["V"]) < sum(sp.count_ops(e) for e in V) / 10  # readable, not as derived

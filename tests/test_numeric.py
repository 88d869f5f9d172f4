"""The numeric path (numpy Newton-Euler) against the symbolic engine."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import BUNDLED
from helpers import numeric, random_point
from robograde.engine import dynamics_ne, newton_euler
from robograde.engine.numeric import MissingValues, compile_robot


def _values(robot, point):
    return {p.name: point[p.symbol] for p in robot.parameters}


@pytest.mark.parametrize("name", [n for n in BUNDLED if not n.startswith("seed-q1")])
def test_numeric_tau_and_dynamics_equal_the_symbolic_ones(problem, name):
    robot = problem(name).robot
    rng = np.random.default_rng(11)
    point = random_point(robot, rng)
    nr = compile_robot(robot, _values(robot, point))
    q = np.array([point[s] for s in robot.q])
    qd = np.array([point[s] for s in robot.qd])
    qdd = np.array([point[s] for s in robot.qdd])
    np.testing.assert_allclose(nr.tau(q, qd, qdd)[0], numeric(newton_euler(robot), point).ravel(), rtol=1e-9, atol=1e-9)
    M, V, G = nr.dynamics(q, qd)
    Ms, Vs, Gs = dynamics_ne(robot)
    np.testing.assert_allclose(M[0], numeric(Ms, point), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(V[0], numeric(Vs, point).ravel(), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(G[0], numeric(Gs, point).ravel(), rtol=1e-9, atol=1e-9)


def test_numeric_batch_equals_one_sample_at_a_time(problem):
    robot = problem("puma560").robot
    nr = compile_robot(robot)
    rng = np.random.default_rng(12)
    q, qd, qdd = (rng.uniform(-2, 2, (64, 6)) for _ in range(3))
    batch = nr.tau(q, qd, qdd)
    single = np.array([nr.tau(q[i], qd[i], qdd[i])[0] for i in range(64)])
    np.testing.assert_allclose(batch, single, rtol=1e-12, atol=1e-12)
    M, V, G = nr.dynamics(q, qd)
    np.testing.assert_allclose(np.einsum("bij,bj->bi", M, qdd) + V + G, batch, rtol=1e-10, atol=1e-10)


def test_numeric_standard_dh_equals_modified_dh(problem):
    std, mod = problem("planar-rr-standard-dh").robot, problem("craig-6.7-planar-rr").robot
    values = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "l2": 0.4, "g": 9.81}
    rng = np.random.default_rng(13)
    q, qd, qdd = (rng.uniform(-2, 2, (8, 2)) for _ in range(3))
    np.testing.assert_allclose(
        compile_robot(std, values).tau(q, qd, qdd), compile_robot(mod, values).tau(q, qd, qdd), rtol=1e-12, atol=1e-12
    )


def test_numeric_path_names_the_missing_parameters(craig_rr):
    with pytest.raises(MissingValues, match="l1"):
        compile_robot(craig_rr.robot, {"m1": 1.0})


SEVEN_DOF = """
id: arm7
title: a 7-DOF arm with numeric parameters (iiwa-like kinematics)
joints:
  - {type: R, variable: q1, alpha: 0, a: 0, d: 0.34, theta: q1}
  - {type: R, variable: q2, alpha: -90deg, a: 0, d: 0, theta: q2}
  - {type: R, variable: q3, alpha: 90deg, a: 0, d: 0.4, theta: q3}
  - {type: R, variable: q4, alpha: 90deg, a: 0, d: 0, theta: q4}
  - {type: R, variable: q5, alpha: -90deg, a: 0, d: 0.4, theta: q5}
  - {type: R, variable: q6, alpha: -90deg, a: 0, d: 0, theta: q6}
  - {type: R, variable: q7, alpha: 90deg, a: 0, d: 0.126, theta: q7}
links:
  - {mass: 4.0, com: [0, -0.03, -0.1], inertia: [0.10, 0.09, 0.02]}
  - {mass: 4.0, com: [0.0003, 0.06, 0.04], inertia: [0.05, 0.018, 0.044]}
  - {mass: 3.0, com: [0, 0.03, -0.13], inertia: [0.08, 0.075, 0.01]}
  - {mass: 2.7, com: [0, 0.067, 0.034], inertia: [0.03, 0.01, 0.029]}
  - {mass: 1.7, com: [0.0001, 0.021, -0.076], inertia: [0.02, 0.018, 0.005]}
  - {mass: 1.8, com: [0, 0.0006, 0.0004], inertia: [0.005, 0.0036, 0.0047]}
  - {mass: 0.3, com: [0, 0, 0.02], inertia: [0.001, 0.001, 0.001]}
gravity: [0, 0, -9.81]
questions: [{id: tau, ask: joint_torques}]
"""


def test_seven_dof_numeric_dynamics_satisfy_the_physical_identities():
    """For a 7-DOF arm, without symbolic expressions: M symmetric positive definite;
    tau = M qdd + V + G; qd^T Mdot qd = 2 qd^T V (skew symmetry, Mdot by central differences);
    G is the gradient of the potential energy (central differences of sum m g.p_C)."""
    from robograde.spec import ProblemSpec

    robot = ProblemSpec.from_text(SEVEN_DOF).robot
    nr = compile_robot(robot)
    rng = np.random.default_rng(14)
    q, qd, qdd = (rng.uniform(-2, 2, (8, 7)) for _ in range(3))
    M, V, G = nr.dynamics(q, qd)
    np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(np.einsum("bij,bj->bi", M, qdd) + V + G, nr.tau(q, qd, qdd), rtol=1e-10, atol=1e-10)
    h = 1e-6
    M_plus, _, _ = nr.dynamics(q + h * qd, qd)
    M_minus, _, _ = nr.dynamics(q - h * qd, qd)
    Mdot = (M_plus - M_minus) / (2 * h)
    lhs = np.einsum("bi,bij,bj->b", qd, Mdot, qd)
    np.testing.assert_allclose(lhs, 2 * np.einsum("bi,bi->b", qd, V), rtol=1e-5, atol=1e-6)
    # G_k = dU/dq_k, with U from the centres of mass (the symbolic chain gives p_C(q) exactly)
    from robograde.engine.chain import body_poses, chain
    import sympy as sp

    poses, bodies = body_poses(robot), chain(robot).bodies
    U = -sum(b.mass * sp.Matrix(robot.gravity).dot(sp.Matrix(poses[i + 1].apply(b.com))) for i, b in enumerate(bodies))
    U_fn = sp.lambdify(robot.q, U, "numpy")
    for k in range(7):
        step = np.zeros(7)
        step[k] = h
        dU = (U_fn(*(q + step).T) - U_fn(*(q - step).T)) / (2 * h)
        np.testing.assert_allclose(G[:, k], dU, rtol=1e-5, atol=1e-6)

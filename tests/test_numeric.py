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

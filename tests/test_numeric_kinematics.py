"""Kinematic and Cartesian answers by the numeric path (engine.numeric_kinematics).

Ground truth from outside that path: the symbolic engine with exact values substituted
(small arms), finite differences along a trajectory, the same arm written in the other DH
convention, and identities of the Cartesian dynamics (tau = J^T F).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from click.testing import CliRunner
from robograde.commands import cli
from robograde.engine import reference
from robograde.engine.numeric import compile_robot
from robograde.engine.numeric_kinematics import (
    KINEMATIC_ASKS,
    NumericChain,
    needed_symbols,
    numeric_answer,
)
from robograde.solving import parse_values, solve
from robograde.spec import ProblemSpec, Question

LINK_ASKS = ("angular_velocity", "angular_acceleration", "linear_velocity", "linear_acceleration",
             "com_velocity", "com_acceleration")


def _question(ask: str, **keys) -> Question:
    return Question(id="x", ask=ask, points=1.0, scoring="all", **keys)


def _arm(rows, convention="modified", links=None, tool=(0, 0, 0), gravity=(0, 0, -9.81), parameters=None) -> ProblemSpec:
    """A problem of revolute/prismatic rows (type, alpha, a, d, theta) in the given convention."""
    joints = []
    for k, (kind, alpha, a, d, theta) in enumerate(rows, start=1):
        variable = f"theta{k}" if kind == "revolute" else f"d{k}"
        joints.append({"type": kind, "variable": variable, "alpha": alpha, "a": a, "d": d, "theta": theta})
    data = {
        "id": "arm", "title": "arm", "convention": convention, "joints": joints,
        "links": links or [{"mass": 1.0 + k, "com": [0.1, -0.05 * k, 0.02], "inertia": [0.1, 0.2, 0.15 + 0.01 * k]}
                           for k in range(len(rows))],
        "gravity": list(gravity), "tool": {"position": list(tool)},
        "questions": [{"id": "M", "ask": "mass_matrix", "points": 1}],
    }
    if parameters:
        data["parameters"] = parameters
    return ProblemSpec.from_mapping(data)


def _point(robot, rng) -> dict[str, float]:
    values = {}
    for p in robot.parameters:
        lo, hi = p.sample_range()
        values[p.name] = float(rng.uniform(lo, hi))
    for j in robot.joints:
        values[j.variable] = float(rng.uniform(-np.pi, np.pi) if j.is_revolute else rng.uniform(-1, 1))
        values[j.qd.name] = float(rng.uniform(-2, 2))
        values[j.qdd.name] = float(rng.uniform(-2, 2))
    return values


def _symbolic_at(robot, question, values) -> np.ndarray:
    """The symbolic engine's exact answer with the values substituted (30 digits)."""
    symbols = robot.symbols()
    subs = {symbols[k]: sp.Float(v, 30) for k, v in values.items()}
    return np.array(sp.Matrix(reference(robot, question)).xreplace(subs).evalf(30), dtype=float)


def _close(a, b, what, tol=1e-10):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    scale = max(1.0, float(np.max(np.abs(b))))
    assert np.max(np.abs(a - b)) <= tol * scale, f"{what}:\n{a}\n!=\n{b}"


# ------------------------------------------------------------------ against the symbolic engine

SMALL_ARMS = {
    "spatial RRR (modified)": lambda: _arm([("revolute", 0, 0, 0, "theta1"), ("revolute", "-90deg", 0.1, 0.2, "theta2"),
                                            ("revolute", 0.4, 0.4, -0.05, "theta3 + 0.3")], tool=(0.1, 0.02, 0.05)),
    "RPR with twists (modified)": lambda: _arm([("revolute", 0, 0, 0.3, "theta1"), ("prismatic", "90deg", 0.05, "d2", 0.2),
                                                ("revolute", -0.7, 0.1, 0.1, "theta3")], tool=(0.05, 0.1, 0)),
    "RRR (standard)": lambda: _arm([("revolute", 0.5, 0.2, 0.1, "theta1"), ("revolute", -0.3, 0.35, 0.0, "theta2"),
                                    ("revolute", 1.1, 0.05, 0.02, "theta3")], convention="standard", tool=(0.02, 0, 0.1)),
    "SCARA RRPR (modified)": lambda: _arm([("revolute", 0, 0, 0.4, "theta1"), ("revolute", 0, 0.35, 0, "theta2"),
                                           ("prismatic", 0, 0.3, "d3", 0), ("revolute", "180deg", 0, 0.05, "theta4")],
                                          tool=(0.01, 0, 0.08)),
}


def _kinematic_questions(n: int):
    for to, frm in [(0, n), (n, 0), (1, n), (n - 1, n), (2, 1)]:
        yield _question("transform", to_frame=to, from_frame=frm)
    yield _question("rotation", to_frame=0, from_frame=n)
    yield _question("position", to_frame=n, from_frame=1)
    for ask in LINK_ASKS:
        for link, frame in [(n, 0), (n, n), (1, n), (n - 1, 1)]:
            yield _question(ask, link=link, frame=frame)
    for frame in (0, n):
        yield _question("jacobian", frame=frame)
        yield _question("jacobian_derivative", frame=frame)
    yield _question("jacobian", frame=1, rows=(0, 1, 5))


# two arms in the default run (standard DH; a prismatic joint, modified DH), all four in `make test-slow`
@pytest.mark.parametrize("name", [
    "RRR (standard)", "SCARA RRPR (modified)",
    pytest.param("spatial RRR (modified)", marks=pytest.mark.slow),
    pytest.param("RPR with twists (modified)", marks=pytest.mark.slow),
])
def test_numeric_kinematics_equal_the_symbolic_engine_at_random_points(name):
    robot = SMALL_ARMS[name]().robot
    values = _point(robot, np.random.default_rng(7))
    for q in _kinematic_questions(robot.dof):
        what = f"{name}: {q.ask} link={q.link} frame={q.frame} {q.to_frame}<-{q.from_frame} rows={q.rows}"
        _close(numeric_answer(robot, q, values), _symbolic_at(robot, q, values), what)


def _planar_rrr() -> ProblemSpec:
    return _arm([("revolute", 0, 0, 0, "theta1"), ("revolute", 0, 0.4, 0, "theta2"), ("revolute", 0, 0.3, 0, "theta3")],
                tool=(0.2, 0, 0), gravity=(0, -9.81, 0))


@pytest.mark.parametrize("name, frame, rows", [
    ("planar RRR", 0, (0, 1, 5)),  # square 3x3: J^-1
    ("seed-q3-pr-cartesian", 0, None),  # tall 6x2: (J^T J)^-1 J^T
    ("craig-6.7-planar-rr", 2, (0, 1)),
])
def test_numeric_cartesian_dynamics_equal_the_symbolic_engine(problem, name, frame, rows):
    robot = _planar_rrr().robot if name == "planar RRR" else problem(name).robot
    values = _point(robot, np.random.default_rng(3))
    for ask in ("cartesian_mass_matrix", "cartesian_velocity_terms", "cartesian_gravity_terms"):
        q = _question(ask, frame=frame, rows=rows)
        _close(numeric_answer(robot, q, values), _symbolic_at(robot, q, values), f"{name} {ask}", tol=1e-9)


# ------------------------------------------------------------------ independent formulations

def _generic_rows(rng, n):
    kinds = ["revolute"] * n
    kinds[2 % n] = "prismatic"
    return [(kind, 0 if k == 0 else float(rng.uniform(-1.5, 1.5)), 0 if k == 0 else float(rng.uniform(0, 0.4)),
             float(rng.uniform(-0.2, 0.3)) if kind == "revolute" else f"d{k + 1}",
             f"theta{k + 1}" if kind == "revolute" else float(rng.uniform(-1, 1)))
            for k, kind in enumerate(kinds)]


def _trajectory_chain(robot, values, t):
    """The chain at q(t) = q + qd t + qdd t^2 / 2 (its rates at t)."""
    moved = dict(values)
    for j in robot.joints:
        q, qd, qdd = values[j.variable], values[j.qd.name], values[j.qdd.name]
        moved[j.variable] = q + qd * t + qdd * t * t / 2
        moved[j.qd.name] = qd + qdd * t
    return NumericChain.from_robot(robot, moved)


def test_velocities_accelerations_and_jacobian_derivative_match_finite_differences():
    rng = np.random.default_rng(11)
    robot = _arm(_generic_rows(rng, 7), tool=(0.03, -0.02, 0.12)).robot
    values = _point(robot, rng)
    h = 1e-5
    before, chain, after = (_trajectory_chain(robot, values, t) for t in (-h, 0.0, h))
    for link in range(1, 8):
        origin = [c.frame_pose(link)[:3, 3] for c in (before, chain, after)]
        R = [c.frame_pose(link)[:3, :3] for c in (before, chain, after)]
        W = (R[2] - R[0]) / (2 * h) @ R[1].T  # [w x] in {0}
        w = [c.link_vector("angular_velocity", link, 0) for c in (before, after)]
        for frame in (0, link):
            Rk = chain.frame_pose(frame)[:3, :3]
            v_fd = (origin[2] - origin[0]) / (2 * h)
            _close(chain.link_vector("linear_velocity", link, frame), Rk.T @ v_fd, f"v{link} in {{{frame}}}", 1e-7)
            a_fd = (origin[2] - 2 * origin[1] + origin[0]) / h**2
            _close(chain.link_vector("linear_acceleration", link, frame), Rk.T @ a_fd, f"vd{link}", 1e-4)
            w_fd = np.array([W[2, 1], W[0, 2], W[1, 0]])
            _close(chain.link_vector("angular_velocity", link, frame), Rk.T @ w_fd, f"w{link}", 1e-7)
            _close(chain.link_vector("angular_acceleration", link, frame), Rk.T @ ((w[1] - w[0]) / (2 * h)),
                   f"wd{link}", 1e-6)
    for frame in (0, 3, 7):
        J_fd = (after.jacobian(frame) - before.jacobian(frame)) / (2 * h)
        _close(chain.jacobian_derivative(frame), J_fd, f"Jd in {{{frame}}}", 1e-7)


def test_jacobian_times_rates_is_the_tool_velocity_of_the_recursion():
    rng = np.random.default_rng(5)
    robot = _arm(_generic_rows(rng, 6)).robot  # tool at the origin of {N}
    chain = NumericChain.from_robot(robot, _point(robot, rng))
    for frame in (0, 6):
        twist = chain.jacobian(frame) @ chain.qd
        _close(twist[:3], chain.link_vector("linear_velocity", 6, frame), "J_v qd = v_N")
        _close(twist[3:], chain.link_vector("angular_velocity", 6, frame), "J_w qd = w_N")


def test_standard_and_modified_dh_of_one_arm_give_the_same_end_effector():
    """With alpha_0 = a_0 = 0, Rx(alpha_{i-1}) Dx(a_{i-1}) Rz(theta_i) Dz(d_i) regroups into standard rows
    (theta_i, d_i, a_i, alpha_i) taking the next row's twist and length, and the last row (theta_N, d_N, 0, 0)."""
    rng = np.random.default_rng(19)
    modified = _generic_rows(rng, 6)
    standard = []
    for k, (kind, _alpha, _a, d, theta) in enumerate(modified):
        nxt = modified[k + 1] if k + 1 < len(modified) else (None, 0, 0)
        standard.append((kind, nxt[1], nxt[2], d, theta))
    # link 6's mass properties are in frame {6}, the same frame in both: the other links are massless
    links = [{"mass": 0, "com": [0, 0, 0], "inertia": 0}] * 5 + [{"mass": 2.0, "com": [0.1, 0.0, 0.05],
                                                                  "inertia": [0.1, 0.2, 0.3]}]
    a = _arm(modified, links=links, tool=(0.0, 0.05, 0.1)).robot
    b = _arm(standard, "standard", links=links, tool=(0.0, 0.05, 0.1)).robot
    values = _point(a, rng)
    for q in [_question("transform", to_frame=0, from_frame=6), _question("jacobian", frame=0),
              _question("jacobian", frame=6), _question("jacobian_derivative", frame=0),
              _question("jacobian_derivative", frame=6), _question("linear_acceleration", link=6, frame=0),
              _question("angular_acceleration", link=6, frame=6), _question("com_acceleration", link=6, frame=0),
              _question("cartesian_mass_matrix", frame=0), _question("cartesian_velocity_terms", frame=6),
              _question("cartesian_gravity_terms", frame=0)]:
        _close(numeric_answer(b, q, values), numeric_answer(a, q, values), f"{q.ask} in {{{q.frame}}}", 1e-9)


def test_cartesian_dynamics_reproduce_the_joint_torques():
    """tau = J^T (M_x xdd + V_x + G_x) with xdd = J qdd + Jd qd, and M_x = (J M^-1 J^T)^-1 (square J)."""
    rng = np.random.default_rng(23)
    robot = _arm(_generic_rows(rng, 6), tool=(0.05, 0.02, 0.1)).robot
    values = _point(robot, rng)
    answer = {ask: numeric_answer(robot, _question(ask, frame=6), values)
              for ask in ("cartesian_mass_matrix", "cartesian_velocity_terms", "cartesian_gravity_terms", "jacobian",
                          "jacobian_derivative")}
    nrobot = compile_robot(robot, {})
    q = [[values[j.variable] for j in robot.joints]]
    qd = np.array([values[j.qd.name] for j in robot.joints])
    qdd = np.array([values[j.qdd.name] for j in robot.joints])
    M = nrobot.dynamics(q, [qd])[0][0]
    tau = nrobot.tau(q, [qd], [qdd])[0]
    J, Jd = answer["jacobian"], answer["jacobian_derivative"]
    F = answer["cartesian_mass_matrix"] @ (J @ qdd + Jd @ qd) + answer["cartesian_velocity_terms"][:, 0] + \
        answer["cartesian_gravity_terms"][:, 0]
    _close(J.T @ F, tau, "J^T F = tau", 1e-9)
    _close(answer["cartesian_mass_matrix"], np.linalg.inv(J @ np.linalg.inv(M) @ J.T), "M_x", 1e-9)


# ------------------------------------------------------------------ solve --at

def test_solve_at_every_value_answers_kinematic_questions_as_the_symbolic_path_does(problem):
    """Same printed answers (to 13 digits) as substituting into the exact symbolic ones."""
    spec = problem("seed-q3-pr-cartesian")
    at = {"d1": "0.5", "theta2": "30deg", "m1": "1", "m2": "2", "l1": "0.3", "g": "9.81", "Ixx1": "0.1", "Iyy1": "0.1",
          "Izz1": "0.1", "Ixx2": "0.2", "Iyy2": "0.2", "Izz2": "0.25", "d1_dot": "0.3", "theta2_dot": "1.5"}
    values = parse_values(spec, at)
    fast = solve(spec, None, values)
    symbols = spec.robot.symbols()
    subs = {symbols[k]: v for k, v in values.items()}
    for (qid, matrix), question in zip(fast.answers, spec.questions):
        assert not any(e.free_symbols for e in matrix), qid
        exact = np.array(sp.Matrix(reference(spec.robot, question)).xreplace(subs).evalf(30), dtype=float)
        _close(np.array(matrix, dtype=float), exact, qid, 1e-11)  # the key shows 12 significant digits


def test_solve_at_with_a_value_missing_keeps_it_as_a_symbol(problem):
    spec = problem("puma560-arm3")
    values = parse_values(spec, {"theta1": "0.3", "theta2": "0.4", "theta3": "-1.2", "a2": "0.43"})
    J = dict(solve(spec, ["J0"], values).answers)["J0"]
    assert {s.name for e in J for s in e.free_symbols} == {"d3"}


def test_solve_at_a_singular_configuration_says_so(problem, tmp_path):
    runner = CliRunner()
    args = ["solve", "problems/craig-6.7-planar-rr.yaml", "-q", "Mx"] + [
        f"--at={v}" for v in ("theta1=0.3", "theta2=0", "m1=1", "m2=2", "l1=1", "l2=0.5", "g=9.81")]
    result = runner.invoke(cli, args)
    assert result.exit_code != 0
    assert "singular configuration" in result.output


def test_needed_symbols_are_those_of_the_rows_the_quantity_passes_through(problem):
    robot = problem("puma560-arm3").robot
    names = lambda q: {s.name for s in needed_symbols(robot, q)}
    assert names(_question("transform", to_frame=1, from_frame=2)) == {"theta2"}
    assert names(_question("linear_velocity", link=2, frame=0)) == {"theta1", "theta2", "theta1_dot", "theta2_dot"}
    assert {"a2", "d3", "theta3"} <= names(_question("jacobian", frame=0))
    assert "m2" in names(_question("cartesian_mass_matrix", frame=0, rows=(0, 1, 2)))
    assert KINEMATIC_ASKS >= {"transform", "jacobian_derivative", "cartesian_gravity_terms"}


@pytest.mark.parametrize("name", [
    "SCARA RRPR (modified)", "spatial RRR (modified)",
    pytest.param("RRR (standard)", marks=pytest.mark.slow), pytest.param("RPR with twists (modified)", marks=pytest.mark.slow),
])
def test_symbolic_jacobian_derivative_equals_the_differentiated_jacobian(name):
    """The engine's Jd from w x z and the recursion's velocities equals sum_j dJ/dq_j qd_j."""
    from robograde.engine.jacobian import (
        jacobian_derivative,
        jacobian_derivative_by_differentiation,
    )

    robot = SMALL_ARMS[name]().robot
    symbols = robot.symbols()
    values = _point(robot, np.random.default_rng(13))
    subs = {symbols[k]: sp.Float(v, 30) for k, v in values.items()}
    for frame in (0, 1, robot.dof):
        analytic = np.array(sp.Matrix(jacobian_derivative(robot, frame)).xreplace(subs).evalf(30), dtype=float)
        by_diff = np.array(sp.Matrix(jacobian_derivative_by_differentiation(robot, frame)).xreplace(subs).evalf(30),
                           dtype=float)
        _close(analytic, by_diff, f"{name}: Jd in {{{frame}}}", 1e-12)

"""Gravity mistakes (left out, reversed, along another axis) come from the linearity of G in g.

The likely-mistake references for a wrong gravity vector are linear combinations of
the answer and G evaluated for unit gravity vectors (see
``QuestionReference._gravity_alternatives``). The oracle here is what robograde did
before: derive every variant again from a robot whose gravity vector is changed.
Craig 6.7 is also checked against its closed form, typed in by hand from the
potential energy of the two point masses.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml

from robograde.engine import reference
from robograde.reference import ProblemReference
from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"


def _variants(gravity) -> list[tuple[str, str, tuple]]:
    """(code, detail, gravity vector) of every wrong gravity the diagnosis should know, built here anew."""
    g = tuple(gravity)
    flipped = tuple(-x for x in g)
    out = [("gravity_missing", "", (sp.Integer(0),) * 3), ("gravity_sign", "", flipped)]
    magnitude = sp.sqrt(sum(x**2 for x in g))
    for axis, name in enumerate("XYZ"):
        for sign, mark in ((1, "+"), (-1, "-")):
            vec = tuple(sign * magnitude if k == axis else sp.Integer(0) for k in range(3))
            if vec not in (g, flipped):
                out.append(("gravity_direction", f"the answer fits gravity along {mark}{name}0", vec))
    return out


def _rederived(robot, question, gravity, pr: ProblemReference, values: dict) -> np.ndarray:
    """The oracle: the question's answer derived again for a robot with another gravity vector, (K, rows, cols)."""
    exact = reference(replace(robot, gravity=gravity), question)
    if robot.trajectory:
        exact = exact.xreplace(robot.trajectory_substitution())
    fn = sp.lambdify([pr.symbols[n] for n in pr.order], list(exact), modules="numpy")
    k = len(next(iter(values.values())))
    with np.errstate(all="ignore"):
        flat = fn(*[values[n] for n in pr.order])
    return np.stack([np.broadcast_to(np.asarray(v, dtype=float), (k,)) for v in flat], axis=-1).reshape(k, *exact.shape)


def _assert_same_as_rederived(problem: ProblemSpec, qid: str) -> None:
    pr = ProblemReference(problem)
    qref = pr.question(qid)
    robot, question = problem.robot, qref.question
    found = {(code, detail): fn for code, detail, fn in qref.alternatives if code.startswith("gravity_")}
    expected = _variants(robot.gravity)
    assert sorted(found) == sorted((code, detail) for code, detail, _ in expected)
    values = pr.draw(12345, 24)
    for code, detail, gravity in expected:
        oracle = _rederived(robot, question, gravity, pr, values)
        got = np.asarray(found[(code, detail)](values), dtype=float)
        assert got.shape == oracle.shape, (code, detail)
        ok = np.isfinite(oracle)
        assert ok.sum() >= oracle.size // 2, (code, detail)
        scale = max(1.0, float(np.max(np.abs(oracle[ok]))))
        assert np.allclose(got[ok], oracle[ok], rtol=1e-9, atol=1e-10 * scale), (problem.id, qid, code, detail)


@pytest.mark.parametrize(
    "name, qid",
    [
        ("craig-6.7-planar-rr", "G"),
        ("craig-6.7-planar-rr", "tau"),
        ("planar-rr-standard-dh", "G"),
        ("seed-q2-pr", "G"),
        ("seed-q3-pr-cartesian", "Gx"),
        ("puma560-arm3", "G"),
    ],
)
def test_gravity_mistakes_equal_the_rederived_variants(name, qid):
    _assert_same_as_rederived(ProblemSpec.from_file(PROBLEMS / f"{name}.yaml"), qid)


def _oblique(tmp_path: Path) -> ProblemSpec:
    """Craig 6.7 with gravity off every axis, (g/2, -g, g/3): every unit direction is needed."""
    data = yaml.safe_load((PROBLEMS / "craig-6.7-planar-rr.yaml").read_text())
    data["gravity"] = ["g/2", "-g", "g/3"]
    path = tmp_path / "oblique.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return ProblemSpec.from_file(path)


@pytest.mark.parametrize("qid", ["G", "tau"])
def test_gravity_mistakes_for_gravity_off_the_axes_equal_the_rederived_variants(tmp_path, qid):
    _assert_same_as_rederived(_oblique(tmp_path), qid)


def test_puma_arm_torques_with_wrong_gravity_equal_the_rederived_variants(tmp_path):
    """tau: the answer minus G(g) plus G(g'), on a 3-joint arm with 23 symbolic parameters."""
    data = yaml.safe_load((PROBLEMS / "puma560-arm3.yaml").read_text())
    data["questions"] = [{"id": "tau", "ask": "joint_torques", "points": 1}]
    path = tmp_path / "arm3-tau.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    _assert_same_as_rederived(ProblemSpec.from_file(path), "tau")


@pytest.mark.slow
@pytest.mark.parametrize("qid", ["G", "tau"])
def test_six_joint_puma_gravity_mistakes_equal_the_rederived_variants(qid):
    _assert_same_as_rederived(ProblemSpec.from_file(PROBLEMS / "puma560.yaml"), qid)


def test_craig_gravity_mistakes_match_the_potential_energy_closed_form():
    """Craig 6.7 (point masses m1, m2 at the ends of links l1, l2): with gravity acceleration vector
    a in {0}, P = -a . (m1 p1 + m2 p2), p1 = l1 (c1, s1), p2 = p1 + l2 (c12, s12), and G = dP/dtheta:
    for a = (ax, ay, 0), G1 = -ax ((m1+m2) l1 (-s1) + m2 l2 (-s12)) - ay ((m1+m2) l1 c1 + m2 l2 c12),
    G2 = ax m2 l2 s12 - ay m2 l2 c12. Gravity along Z0 gives G = 0 (every joint axis is vertical)."""
    problem = ProblemSpec.from_file(PROBLEMS / "craig-6.7-planar-rr.yaml")
    pr = ProblemReference(problem)
    values = pr.draw(7, 16)
    g, l1, l2, m1, m2, t1, t2 = (values[n] for n in ("g", "l1", "l2", "m1", "m2", "theta1", "theta2"))
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)

    def closed_form(ax, ay):
        G1 = ax * ((m1 + m2) * l1 * s1 + m2 * l2 * s12) - ay * ((m1 + m2) * l1 * c1 + m2 * l2 * c12)
        G2 = ax * m2 * l2 * s12 - ay * m2 * l2 * c12
        return np.stack([G1, G2], axis=-1)[..., None]

    zero = 0 * g
    expected = {
        ("gravity_missing", ""): closed_form(zero, zero),
        ("gravity_sign", ""): closed_form(zero, g),
        ("gravity_direction", "the answer fits gravity along +X0"): closed_form(g, zero),
        ("gravity_direction", "the answer fits gravity along -X0"): closed_form(-g, zero),
        ("gravity_direction", "the answer fits gravity along +Z0"): closed_form(zero, zero),
        ("gravity_direction", "the answer fits gravity along -Z0"): closed_form(zero, zero),
    }
    found = {(code, detail): fn for code, detail, fn in pr.question("G").alternatives if code.startswith("gravity_")}
    assert sorted(found) == sorted(expected)
    for key, want in expected.items():
        assert np.allclose(found[key](values), want, rtol=1e-12, atol=1e-12), key
    # the true gravity (0, -g, 0) is the answer itself: the closed form agrees with the reference
    assert np.allclose(pr.question("G").evaluate(values), closed_form(zero, -g), rtol=1e-12, atol=1e-12)


def _numeric_cartesian(tmp_path: Path) -> ProblemSpec:
    """Q-3's PR arm with its parameters given, asked for G_x and M_x as numbers at a pose."""
    data = yaml.safe_load((PROBLEMS / "seed-q3-pr-cartesian.yaml").read_text())
    given = {"m1": 2, "m2": 3, "l1": 0.5, "g": 9.81, "Ixx1": 0.1, "Iyy1": 0.2, "Izz1": 0.3, "Ixx2": 0.4, "Iyy2": 0.5, "Izz2": 0.6}
    pose = {**given, "d1": 0.7, "theta2": "30deg"}
    data["questions"] = [
        {"id": "Gx", "ask": "cartesian_gravity_terms", "frame": 0, "points": 1, "at": pose},
        {"id": "Mx", "ask": "cartesian_mass_matrix", "frame": 0, "points": 1, "at": pose},
    ]
    path = tmp_path / "numeric-q3.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return ProblemSpec.from_file(path)


def test_numeric_cartesian_gravity_mistakes_are_the_rederived_numbers_at_the_pose(tmp_path):
    problem = _numeric_cartesian(tmp_path)
    pr = ProblemReference(problem)
    qref = pr.question("Gx")
    found = {(code, detail): fn for code, detail, fn in qref.alternatives if code.startswith("gravity_")}
    expected = _variants(problem.robot.gravity)
    assert sorted(found) == sorted((code, detail) for code, detail, _ in expected)
    point = pr.draw(0, 3)  # any sample values: a numeric question's numbers are those at its pose
    for code, detail, gravity in expected:
        oracle = np.array(reference(replace(problem.robot, gravity=gravity), qref.question), dtype=float)
        got = np.asarray(found[(code, detail)](point), dtype=float)
        assert np.allclose(got, oracle[None], rtol=1e-9, atol=1e-9), (code, detail)


def test_numeric_cartesian_mass_matrix_in_another_frame_is_evaluated_at_the_pose(tmp_path):
    problem = _numeric_cartesian(tmp_path)
    pr = ProblemReference(problem)
    qref = pr.question("Mx")
    frames = {detail: fn for code, detail, fn in qref.alternatives if code == "wrong_frame"}
    assert frames
    point = pr.draw(0, 3)
    for f in range(problem.robot.dof + 1):
        if f == qref.question.frame:
            continue
        oracle = np.array(reference(problem.robot, replace(qref.question, frame=f)), dtype=float)
        got = np.asarray(frames[f"it is expressed in frame {{{f}}}, not {{0}}"](point), dtype=float)
        assert np.allclose(got, oracle[None], rtol=1e-9, atol=1e-9), f

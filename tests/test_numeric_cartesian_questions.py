"""Numeric questions (``at:``) on Cartesian quantities, and answers of the wrong shape to numeric questions.

Ground truth is Craig's planar RR arm worked by hand in numpy: M(q) of eq. 6.58, the tip Jacobian in
{0} (rows vx, vy), and M_x = J^-T M J^-1 (eq. 6.99).
"""

from __future__ import annotations

import json

import numpy as np
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS, ROOT

from robograde.commands import cli


def _craig_with(tmp_path, question: dict):
    data = yaml.safe_load((PROBLEMS / "craig-6.7-planar-rr.yaml").read_text())
    data["questions"] = [question]
    path = tmp_path / "craig-pose.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _mx_by_hand(theta1: float, theta2: float, l1=1.0, l2=1.0, m1=1.0, m2=1.0) -> np.ndarray:
    c2, s1, c1 = np.cos(theta2), np.sin(theta1), np.cos(theta1)
    s12, c12 = np.sin(theta1 + theta2), np.cos(theta1 + theta2)
    M = np.array([[l2**2 * m2 + 2 * l1 * l2 * m2 * c2 + l1**2 * (m1 + m2), l2**2 * m2 + l1 * l2 * m2 * c2],
                  [l2**2 * m2 + l1 * l2 * m2 * c2, l2**2 * m2]])
    J = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
    Jinv = np.linalg.inv(J)
    return Jinv.T @ M @ Jinv


POSE = {"theta1": 0.3, "l1": 1, "l2": 1, "m1": 1, "m2": 1}


def test_the_key_of_a_numeric_cartesian_question_is_its_numbers(tmp_path):
    problem = _craig_with(tmp_path, {"id": "Mx0", "ask": "cartesian_mass_matrix", "frame": 0, "rows": [0, 1],
                                     "at": dict(POSE, theta2=1)})
    result = CliRunner().invoke(cli, ["solve", str(problem), "-f", "json"])
    assert result.exit_code == 0, result.output
    key = np.array(json.loads(result.stdout)["answers"]["Mx0"], dtype=float)  # numbers, not M_x in symbols
    assert np.allclose(key, _mx_by_hand(0.3, 1.0), rtol=1e-12, atol=0)


def test_a_numeric_cartesian_question_at_a_singular_pose_is_the_problem_files_error(tmp_path):
    # theta2 = 0: the arm is stretched out, det J = l1 l2 sin(theta2) = 0, and M_x does not exist there
    problem = _craig_with(tmp_path, {"id": "Mx0", "ask": "cartesian_mass_matrix", "frame": 0, "rows": [0, 1],
                                     "at": dict(POSE, theta2=0)})
    result = CliRunner().invoke(cli, ["solve", str(problem)])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Error: {problem}: questions[1].at (question 1): question Mx0 "
                                    "(cartesian_mass_matrix) is undefined at its pose")


def test_an_answer_of_the_wrong_shape_to_a_numeric_question_is_graded_not_crashed(tmp_path):
    example = ROOT / "docs" / "examples"
    sub = tmp_path / "ada.yaml"
    sub.write_text(yaml.safe_dump({"problem": "craig-6.7-varied", "student": "ada", "answers": {"tau_hold": [1, 2, 3]}}))
    result = CliRunner().invoke(cli, ["check", str(example / "craig-6.7-varied.yaml"), str(sub), "--secret-file",
                                      str(example / "demo-course-secret"), "--no-cache"])
    assert result.exit_code == 1, result.output  # graded: not all correct
    assert "Expected a column of 2 entries, got 3x1." in result.stdout
    assert "Traceback" not in result.output

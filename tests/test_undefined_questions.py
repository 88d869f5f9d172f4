"""A question undefined for its robot is the problem file's error: named with the file and its YAML path.

The PR arm of seed-q2-pr (a prismatic joint along z0, then a revolute one) asked for the Cartesian
mass matrix of its angular rows wx, wy, wz: the prismatic joint never rotates the hand, so the
angular Jacobian's first column is zero and the 3x2 Jacobian has rank 1 in every configuration;
(J^T J)^-1 does not exist and M_x is undefined. Only deriving finds that, so every command that
derives the reference (solve, check, grade) must say where the problem file asks for it.
"""

from __future__ import annotations

import yaml
from click.testing import CliRunner
from conftest import ROOT

from robograde.commands import cli

EXAMPLE = ROOT / "docs" / "examples" / "singular-j.yaml"
WHERE = "questions[1].rows (question 1): question Mx (cartesian_mass_matrix): the 3x2 Jacobian does not have full rank"


def _run(tmp_path, *args):
    return CliRunner().invoke(cli, [*args], catch_exceptions=False)


def _problem(tmp_path):
    path = tmp_path / "singular-j.yaml"
    path.write_text(EXAMPLE.read_text())
    return path


def test_solve_names_the_rows_of_a_cartesian_question_whose_jacobian_never_has_full_rank(tmp_path):
    problem = _problem(tmp_path)
    result = _run(tmp_path, "solve", str(problem))
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Error: {problem}: {WHERE}")
    assert "Traceback" not in result.output


def test_check_and_grade_name_it_too(tmp_path):
    problem = _problem(tmp_path)
    sub = tmp_path / "answers.yaml"
    sub.write_text(yaml.safe_dump({"problem": "singular-j", "answers": {"Mx": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}))
    checked = _run(tmp_path, "check", str(problem), str(sub), "--no-cache")
    assert checked.exit_code == 2 and f"{problem}: {WHERE}" in checked.stderr
    (tmp_path / "class").mkdir()
    (tmp_path / "class" / "ada.yaml").write_text(sub.read_text())
    graded = _run(tmp_path, "grade", str(problem), "--submissions", str(tmp_path / "class"), "--out",
                  str(tmp_path / "out"), "--jobs", "1", "--cache", str(tmp_path / "cache"))
    assert graded.exit_code == 2 and f"{problem}: {WHERE}" in graded.stderr


def test_a_cartesian_question_of_full_rank_rows_is_answered(tmp_path):
    data = yaml.safe_load(EXAMPLE.read_text())
    # d1 moves the hand along z0 (row vz); theta2 turns it about z2 = -y0 (alpha = 90deg about x1: row wy).
    # That 2x2 Jacobian is diag(1, -1): full rank everywhere.
    data["questions"] = [{"id": "Mx", "ask": "cartesian_mass_matrix", "frame": 0, "rows": [2, 4]}]
    problem = tmp_path / "full.yaml"
    problem.write_text(yaml.safe_dump(data))
    result = _run(tmp_path, "solve", str(problem))
    assert result.exit_code == 0, result.output
    assert "m₁ + m₂" in result.output  # translating along z0 carries both links: the effective mass is m1 + m2


def test_solve_at_every_value_names_the_rows_of_a_question_undefined_everywhere(tmp_path):
    problem = _problem(tmp_path)
    values = {"d1": 0.5, "theta2": 0.3, "m1": 1, "m2": 1, "l1": 1, "g": 9.81, "Ixx1": 1, "Iyy1": 1, "Izz1": 1,
              "Ixx2": 1, "Iyy2": 1, "Izz2": 1}
    result = _run(tmp_path, "solve", str(problem), *[f"--at={k}={v}" for k, v in values.items()])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Error: {problem}: questions[1].rows (question 1): question Mx "
                                    "(cartesian_mass_matrix) is undefined at these values and at 8 other joint "
                                    "configurations")

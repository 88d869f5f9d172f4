"""What a student is told when a name cannot be read: the hint names the likely intent.

Ground truth is the problems' own joints (seed-q2-pr: joint 1 prismatic d1, joint 2 revolute
theta2; Craig 6.7: two revolute joints), read from the problem files by hand.
"""

from __future__ import annotations

import pytest
import yaml
from click.testing import CliRunner

from conftest import PROBLEMS
from helpers import refused_latex
from robograde.commands import cli
from robograde.errors import FormulaError
from robograde.names import NameResolver
from robograde.spec import ProblemSpec

CRAIG = ProblemSpec.from_file(PROBLEMS / "craig-6.7-planar-rr.yaml")
Q2 = ProblemSpec.from_file(PROBLEMS / "seed-q2-pr.yaml")


def _refusal(spec, text) -> str:
    with pytest.raises(FormulaError) as caught:
        NameResolver(spec).parse(text, set())
    return str(caught.value)


def test_craig_shorthand_of_a_prismatic_joint_says_the_joint_is_prismatic():
    message = _refusal(Q2, "c1")
    assert "joint 1 is prismatic (its variable d1 is a length, not an angle)" in message
    assert "did you mean 'm1'" not in message


def test_craig_shorthand_of_a_joint_that_does_not_exist_says_so():
    assert "there is no joint 3" in _refusal(CRAIG, "s3")


def test_craig_shorthand_written_with_an_underscore_names_the_shorthand():
    assert "write c12, which means cos(theta1 + theta2)" in _refusal(CRAIG, "c_12")


def test_a_greek_letter_glued_to_a_digit_in_latex_asks_for_the_subscript():
    message = str(refused_latex(r"m_2 \cos\theta2"))
    assert r"write \theta_2 for the symbol theta2" in message and "theta1" not in message


def test_a_document_without_its_problem_key_among_several_problems_says_it_is_missing(tmp_path):
    sub = tmp_path / "class" / "ann.yaml"
    sub.parent.mkdir()
    sub.write_text(yaml.safe_dump({"answers": {"M": [["0", "0"], ["0", "0"]]}}))
    result = CliRunner().invoke(cli, ["grade", str(PROBLEMS / "craig-6.7-planar-rr.yaml"), str(PROBLEMS / "seed-q2-pr.yaml"),
                                      "-s", str(tmp_path / "class"), "-o", str(tmp_path / "out"), "--jobs", "1"])
    text = "\n".join(p.read_text() for p in (tmp_path / "out").rglob("*.md"))
    assert "problem: missing: say which problem this answers" in text or "missing: say which problem" in result.output + text
    assert "unknown problem None" not in text + result.output


def test_a_mistyped_top_level_key_is_told_the_key_it_probably_meant(tmp_path):
    sub = tmp_path / "a.yaml"
    sub.write_text("problem: craig-6.7-planar-rr\nanswer:\n  M: 0\n")
    result = CliRunner().invoke(cli, ["check", str(PROBLEMS / "craig-6.7-planar-rr.yaml"), str(sub), "--no-cache"])
    assert result.exit_code == 2
    assert "answer: unknown key; did you mean 'answers'?" in result.stderr


def test_a_question_key_with_spaces_around_it_is_read_as_that_question_with_a_note(tmp_path):
    """' M ' is M: Craig 6.7's M by hand (eq. 6.58), so it scores all 4 points."""
    m = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
         ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]
    sub = tmp_path / "a.yaml"
    sub.write_text(yaml.safe_dump({"problem": "craig-6.7-planar-rr", "answers": {" M ": m}}))
    result = CliRunner().invoke(cli, ["check", str(PROBLEMS / "craig-6.7-planar-rr.yaml"), str(sub), "--no-cache"])
    assert "M: mass matrix M(q): correct" in result.output and "4/4" in result.output
    assert "read as question 'M' (without the spaces around it)" in result.output


def test_check_names_a_document_of_the_file_that_answers_another_problem(tmp_path):
    """No document passes unmentioned: the seed-q2 document of a two-problem file is said to be not checked."""
    sub = tmp_path / "two.yaml"
    sub.write_text("problem: craig-6.7-planar-rr\nanswers: {G: [0, 0]}\n---\nproblem: seed-q2-pr\nanswers: {M: 0}\n")
    result = CliRunner().invoke(cli, ["check", str(PROBLEMS / "craig-6.7-planar-rr.yaml"), str(sub), "--no-cache"])
    flat = " ".join(result.output.split())
    assert "(document 2) answers problem 'seed-q2-pr', not 'craig-6.7-planar-rr': not checked here" in flat

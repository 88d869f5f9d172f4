"""Error messages name list items as people count them, from 1 (Craig's joint 2 is ``joints[2]``),
in problem files and submissions alike; the problem's joints, links, questions and tests are also
named in words. The positions are those of the YAML written here."""

from __future__ import annotations

import pytest
import yaml
from click.testing import CliRunner

from conftest import PROBLEMS
from robograde.commands import cli
from robograde.errors import SpecError, format_path
from robograde.spec import ProblemSpec

CRAIG = PROBLEMS / "craig-6.7-planar-rr.yaml"


def craig() -> dict:
    return yaml.safe_load(CRAIG.read_text(encoding="utf-8"))


def refused(data: dict, tmp_path) -> str:
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(path)
    return str(info.value)


def test_a_bad_entry_of_the_second_joint_is_named_joint_2(tmp_path):
    data = craig()
    data["joints"][1]["alpha"] = [1, 2]  # the second row: Craig's joint 2
    assert f"{tmp_path / 'bad.yaml'}: joints[2].alpha (joint 2): expected a number" in refused(data, tmp_path)


def test_an_inertia_entry_is_named_by_its_row_and_column_from_one(tmp_path):
    data = craig()
    data["links"][1]["inertia"] = [[1, 0, 0], [0, 1, 0], [0, 0, {"x": 1}]]  # link 2, I_33
    assert ": links[2].inertia[3][3] (link 2): expected a number or an expression" in refused(data, tmp_path)


def test_a_bad_question_is_named_by_its_place_from_one(tmp_path):
    data = craig()
    data["questions"][2]["points"] = -1  # the third question
    assert ": questions[3].points (question 3): " in refused(data, tmp_path)


def test_a_submission_entry_is_named_as_its_matrix_entry(tmp_path):
    sub = tmp_path / "sub.yaml"
    sub.write_text("problem: craig-6.7-planar-rr\nanswers:\n  M: [[1, 2], [3, " + "9" * 500 + "]]\n", encoding="utf-8")
    result = CliRunner().invoke(cli, ["check", str(CRAIG), str(sub), "--no-cache"])
    assert result.exit_code == 2, result.output
    assert "sub.yaml: answers.M[2][2]: " in result.output  # row 2, column 2: the entry M[2,2]


def test_paths_render_positions_from_one():
    assert format_path(("joints", 0, "alpha")) == "joints[1].alpha (joint 1)"
    assert format_path(("tests", 1, "expect", "G", "mistakes", 0)) == "tests[2].expect.G.mistakes[1] (test 2)"
    assert format_path(("answers", "M", 1, 0)) == "answers.M[2][1]"
    assert format_path(("gravity", 2)) == "gravity[3]"
    assert format_path(()) == "<top level>"

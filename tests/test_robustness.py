"""Edge cases found in review: each a behaviour a demanding user relies on."""

from __future__ import annotations

import json
import shutil
import time

import pytest
from click.testing import CliRunner

from conftest import PROBLEMS, SOLUTIONS
from robograde.commands import cli
from robograde.errors import ResourceLimitError, SpecError
from robograde.grade import check_file
from robograde.limits import time_budget
from robograde.spec import ProblemSpec
from robograde.yamlio import load_yaml

CRAIG = str(PROBLEMS / "craig-6.7-planar-rr.yaml")


def test_a_slightly_wrong_cartesian_mass_matrix_is_never_accepted(craig_rr, tmp_path):
    """M_x = m2 I + m1/s2^2 [c12; s12][c12 s12] (Craig 6.7): +-0.1 on the diagonal is wrong for every
    seed, although M_x is huge near s2 = 0 (such points must not widen the tolerance)."""
    from dataclasses import replace

    from robograde.compare import ProblemReference

    problem = replace(craig_rr, questions=(craig_rr.question("Mx"),))
    ref = ProblemReference(problem)
    for k in range(30):
        sub = tmp_path / f"mx{k}.yaml"
        sub.write_text(
            f"problem: craig-6.7-planar-rr\nstudent: s{k}\nanswers:\n"
            '  Mx: [["m2 + m1*c12^2/s2^2 + 0.1", "m1*s12*c12/s2^2"], ["m1*s12*c12/s2^2", "m2 + m1*s12^2/s2^2 - 0.1"]]\n'
        )
        verdict = check_file(problem, sub, reference=ref).results[-1].verdict
        assert verdict.status == "partial", k
        right = tmp_path / f"ok{k}.yaml"
        right.write_text(sub.read_text().replace(" + 0.1", "").replace(" - 0.1", ""))
        assert check_file(problem, right, reference=ref).results[-1].verdict.status == "correct", k


def test_template_round_trips_question_ids_yaml_would_retype(tmp_path):
    problem = tmp_path / "ids.yaml"
    problem.write_text(
        "id: ids\njoints: [{type: R, variable: q1, alpha: 0, a: 0, d: 0, theta: q1}]\n"
        "links: [{mass: m, com: [l, 0, 0], inertia: 0}]\n"
        'questions: [{id: "01", ask: mass_matrix}, {id: "true", ask: gravity_terms}, {id: "null", ask: velocity_terms}]\n'
    )
    runner = CliRunner()
    text = runner.invoke(cli, ["template", str(problem)]).output
    filled = text.replace("[~]", '["m*l**2"]', 1).replace("[~]", "[0]")
    (tmp_path / "sub.yaml").write_text(filled)
    data = json.loads(runner.invoke(cli, ["check", str(problem), str(tmp_path / "sub.yaml"), "-f", "json"]).output)
    assert [q["verdict"] for q in data["questions"]] == ["correct", "correct", "correct"]


def test_solve_resolves_values_that_refer_to_each_other_and_refuses_undefined_ones():
    runner = CliRunner()
    result = runner.invoke(cli, ["solve", CRAIG, "-q", "M", "-f", "json", "--at", "l1=l2", "--at", "l2=1",
                                 "--at", "m1=1", "--at", "m2=1", "--at", "theta2=0"])
    assert result.exit_code == 0, result.output
    # Craig 6.7 at l1 = l2 = 1, m1 = m2 = 1, c2 = 1: M11 = 1 + 2 + 2 = 5
    assert float(json.loads(result.output)["answers"]["M"][0][0]) == pytest.approx(5.0)
    bad = runner.invoke(cli, ["solve", CRAIG, "-q", "Mx", "--at", "theta2=0"])
    assert bad.exit_code == 2 and "undefined" in bad.output and "Traceback" not in bad.output
    loop = runner.invoke(cli, ["solve", CRAIG, "-q", "M", "--at", "l1=l2", "--at", "l2=l1"])
    assert loop.exit_code == 2 and "circle" in loop.output


def test_student_ids_never_escape_the_output_folder(tmp_path):
    (tmp_path / "answers").mkdir()
    shutil.copy(SOLUTIONS / "seed-q2-pr.yaml", tmp_path / "answers")
    result = CliRunner().invoke(cli, ["grade", str(PROBLEMS / "seed-q2-pr.yaml"), "-s", str(tmp_path / "answers"),
                                      "-o", str(tmp_path / "out" / "o"), "--student", "../../esc", "--cache", str(tmp_path / "c")])
    assert result.exit_code == 2 and "--student" in result.output
    assert not (tmp_path / "esc.md").exists() and not (tmp_path / "out" / "esc.md").exists()


def test_grading_one_problem_skips_the_other_problems_in_a_students_file(tmp_path):
    (tmp_path / "class" / "zed").mkdir(parents=True)
    docs = (SOLUTIONS / "seed-q2-pr.yaml").read_text() + "\n---\n" + (SOLUTIONS / "seed-q1-one-link.yaml").read_text()
    (tmp_path / "class" / "zed" / "all.yaml").write_text(docs)
    result = CliRunner().invoke(cli, ["grade", str(PROBLEMS / "seed-q2-pr.yaml"), "-s", str(tmp_path / "class"),
                                      "-o", str(tmp_path / "out"), "--cache", str(tmp_path / "c")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "out" / "grades.csv").read_text().splitlines()[1].endswith(",10,10")


def test_damaged_records_are_regraded_not_fatal(tmp_path):
    (tmp_path / "class" / "ada").mkdir(parents=True)
    shutil.copy(SOLUTIONS / "seed-q2-pr.yaml", tmp_path / "class" / "ada")
    args = ["grade", str(PROBLEMS / "seed-q2-pr.yaml"), "-s", str(tmp_path / "class"), "-o", str(tmp_path / "out"),
            "--cache", str(tmp_path / "c")]
    assert CliRunner().invoke(cli, args).exit_code == 0
    for record in (tmp_path / "out" / "records").glob("*.json"):
        record.write_text("[1]")
    (tmp_path / "out" / "records" / "stray.json").write_text('{"x": 1}')
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 0 and "graded 1 student," in result.output


@pytest.mark.parametrize("text", ["a: 1\na: 2\n", "{id: M, ask: mass_matrix, ask: gravity_terms}\n"])
def test_duplicate_yaml_keys_are_refused(text):
    with pytest.raises(SpecError, match="duplicate key"):
        load_yaml(text, source="f.yaml", error=SpecError)


@pytest.mark.parametrize("value", ["1/0", "sqrt(-1)", "log(0)"])
def test_undefined_constants_in_a_problem_are_refused(value):
    text = (
        "id: x\njoints: [{type: R, variable: q1, alpha: 0, a: '" + value + "', d: 0, theta: q1}]\n"
        "links: [{mass: 1, com: [1, 0, 0], inertia: 0}]\nquestions: [{id: M, ask: mass_matrix}]\n"
    )
    with pytest.raises(SpecError, match=r"joints\[1\]\.a \(joint 1\): expected a finite real number"):
        ProblemSpec.from_text(text, source="x.yaml")


def test_an_outer_time_budget_cannot_be_swallowed_by_inner_code():
    finished = []  # what ran to its end: a sleep the budget stops never does
    with pytest.raises(ResourceLimitError, match="outer"):
        with time_budget(0.2, "outer"):
            try:
                with time_budget(5.0, "inner"):  # longer than what is left of the outer budget
                    time.sleep(10)
                    finished.append("inner sleep")
            except ResourceLimitError:
                pass  # optional work given up; the outer budget must still end the block
            time.sleep(10)
            finished.append("outer sleep")
    assert finished == []  # both sleeps were cut by the outer budget (the inner one could not outlast it)


def test_grade_refuses_limits_that_cannot_work(tmp_path):
    for option in (["--time-limit", "0"], ["--memory-mb", "1"], ["--fail-under", "nan%"]):
        result = CliRunner().invoke(cli, ["grade", CRAIG, "-s", str(tmp_path), "-o", str(tmp_path / "o"), *option])
        assert result.exit_code == 2, option


def test_check_is_deterministic_same_input_same_json():
    """The sample points are seeded from problem, question and submission: two runs agree byte for byte,
    including the counterexample points of wrong answers."""
    sub = SOLUTIONS / "craig-6.7-planar-rr" / "mistake-V-sign-flipped.yaml"
    runs = [CliRunner().invoke(cli, ["check", CRAIG, str(sub), "-f", "json"]).output for _ in range(2)]
    assert runs[0] == runs[1]
    data = json.loads(runs[0])
    assert any(q["verdict"] != "correct" for q in data["questions"])

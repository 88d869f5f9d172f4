"""Instructor feedback rules (``feedback:``) and question tests (``tests:``, ``robograde verify``).

Problems are Craig's Example 6.7 with rules and tests added; the answers are Craig's closed
forms (tests/class_factory.py) and hand-made mutations of them.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from class_factory import CRAIG_G, CRAIG_M, CRAIG_TAU, craig_student, flip, varied_craig_problem
from conftest import BUNDLED, PROBLEMS
from robograde.commands import cli
from robograde.errors import SpecError
from robograde.grade import check_file
from robograde.gradebook import grade_and_report
from robograde.spec import ProblemSpec

CRAIG_ID = "craig-6.7-planar-rr"
SECRET = b"robotics-2026-course-secret-do-not-share"
GRAVITY_RULE = {"when": {"mistake": "gravity_sign"}, "say": "Check the direction of g in frame {0}."}
LINK2_RULE = {"when": {"equals": "m2*l2^2", "entry": "M[1,1]"}, "say": "That is only link 2's contribution.", "credit": 0.25}


def run(*args):
    return CliRunner().invoke(cli, list(args), prog_name="robograde")


def craig_data() -> dict:
    return yaml.safe_load((PROBLEMS / f"{CRAIG_ID}.yaml").read_text())


def write(tmp_path: Path, data: dict, name: str = "problem.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def with_rules(tmp_path: Path, **rules) -> Path:
    data = craig_data()
    for q in data["questions"]:
        if q["id"] in rules:
            q["feedback"] = rules[q["id"]]
    return write(tmp_path, data)


def check(problem: Path, tmp_path: Path, **answers):
    doc = craig_student("correct")
    doc["answers"].update(answers)
    sub = write(tmp_path, doc, "answers.yaml")
    return {r.question.id: r for r in check_file(ProblemSpec.from_file(problem), sub).results}


# --------------------------------------------------------------------------- feedback rules


def test_a_mistake_rule_adds_its_message(tmp_path):
    problem = with_rules(tmp_path, G=[GRAVITY_RULE])
    doc = craig_student("gravity_sign")
    sub = write(tmp_path, doc, "answers.yaml")
    result = run("check", str(problem), str(sub))
    assert "    Check the direction of g in frame {0}." in result.stdout
    data = json.loads(run("check", str(problem), str(sub), "-f", "json").stdout)
    g = next(q for q in data["questions"] if q["id"] == "G")
    assert g["feedback_rules"] == [{"rule": 1, "message": "Check the direction of g in frame {0}.", "score": None}]
    assert g["score"] == 0  # a rule without points leaves the score as graded
    ok = check(problem, tmp_path)
    assert ok["G"].verdict.rules == () and "Check the direction" not in " ".join(ok["G"].verdict.feedback)


@pytest.mark.parametrize("m11", ["l2**2*m2", "m2 l2 l2", "m2*l2^2*(sin(theta1)^2 + cos(theta1)^2)"])
def test_an_entry_rule_matches_an_equal_expression_however_written(tmp_path, m11):
    problem = with_rules(tmp_path, M=[LINK2_RULE])
    M = [[m11, CRAIG_M[0][1]], CRAIG_M[1]]
    r = check(problem, tmp_path, M=M)["M"]
    assert [m.message for m in r.verdict.rules] == ["That is only link 2's contribution."]


def test_an_entry_rule_does_not_match_another_answer(tmp_path):
    problem = with_rules(tmp_path, M=[LINK2_RULE])
    M = [["m2*l2^2 + m1*l1^2", CRAIG_M[0][1]], CRAIG_M[1]]
    r = check(problem, tmp_path, M=M)["M"]
    assert r.verdict.rules == () and r.score == 3  # 3 of the 4 entries right


def test_a_credit_rule_below_the_entry_by_entry_score_never_lowers_it(tmp_path):
    problem = with_rules(tmp_path, M=[LINK2_RULE])
    r = check(problem, tmp_path, M=[["m2*l2^2", CRAIG_M[0][1]], CRAIG_M[1]])["M"]
    # 3 of the 4 entries right earn 3 of 4; the rule's 0.25 of 4 would charge the one slip twice
    assert r.graded_score == 3 and r.rule_score == 1 and r.score == 3
    assert [m.message for m in r.verdict.rules] == ["That is only link 2's contribution."]  # its message still shows
    assert r.explanation == ("The instructor's feedback rule 1 for question M matches this answer; it gives 1 of 4, "
                             "less than the 3 of 4 the answer earns entry by entry, which stands (a rule raises a "
                             "score, never lowers it).")


def test_a_credit_rule_raises_the_score_of_an_anticipated_wrong_answer(tmp_path):
    rule = dict(LINK2_RULE, credit=0.5)
    problem = with_rules(tmp_path, M=[rule])
    wrong_elsewhere = [["m2*l2^2", "0"], ["0", CRAIG_M[1][1]]]  # M[1,1] as anticipated; M[1,2], M[2,1] missing
    r = check(problem, tmp_path, M=wrong_elsewhere)["M"]
    assert r.graded_score == 1 and r.rule_score == 2 and r.score == 2  # 1 of 4 entries right; the rule gives half
    assert r.explanation == ("The instructor's feedback rule 1 for question M matches this answer and gives it 2 of 4 "
                             "(graded entry by entry it would score 1).")


def test_a_whole_answer_rule_with_points(tmp_path):
    rule = {"answer": ["m2*l2*g*c12 + (m1 + m2)*l1*g*c1", 0], "message": "G[2] is not zero: link 2 has weight too.", "points": 2}
    problem = with_rules(tmp_path, G=[rule])
    r = check(problem, tmp_path, G=[CRAIG_G[0], "0"])["G"]
    assert r.graded_score == 1.5 and r.score == 2
    assert "G[2] is not zero: link 2 has weight too." in r.verdict.feedback
    other = check(problem, tmp_path, G=[CRAIG_G[0], "1"])["G"]  # G[2] is not the rule's 0: no match
    assert other.verdict.rules == () and other.score == 1.5


def test_a_rule_on_a_numeric_question_matches_within_its_tolerance(tmp_path):
    data = craig_data()
    data["questions"] = [{"id": "G_at", "ask": "gravity_terms", "points": 2, "sigfigs": 3,
                          "at": {"theta1": "30deg", "theta2": 0, "m1": 1, "m2": 2, "l1": 1, "l2": 0.5, "g": 10},
                          "feedback": [{"when": {"answer": [-34.64, -8.66]}, "say": "Gravity points down: -Y0."}]}]
    problem = write(tmp_path, data)
    sub = write(tmp_path, {"problem": CRAIG_ID, "answers": {"G_at": [-34.641, -8.6603]}}, "answers.yaml")
    r = check_file(ProblemSpec.from_file(problem), sub).results[0]
    assert [m.message for m in r.verdict.rules] == ["Gravity points down: -Y0."]


def test_a_rule_in_a_varied_problem_reads_in_each_students_numbers(tmp_path):
    data = yaml.safe_load(varied_craig_problem(tmp_path / "v.yaml").read_text())
    data["questions"][0]["feedback"] = [LINK2_RULE]
    problem = write(tmp_path, data)
    # ada's version has l2 = 0.8 (see test_variants.py): m2*l2^2 is 0.64*m2 there
    M = [["0.64*m2", "0.64*m2 + 0.8*m2*c2"], ["0.64*m2 + 0.8*m2*c2", "0.64*m2"]]
    sub = write(tmp_path, {"problem": CRAIG_ID, "student": "ada", "answers": {"M": M}}, "answers.yaml")
    r = check_file(ProblemSpec.from_file(problem), sub, secret=SECRET).results[0]
    assert r.verdict.rules and r.rule_score == 1 and r.score == 3  # the rule matched; 3 of 4 entries right stand


@pytest.mark.parametrize("rule, where, message", [
    ({"when": {"mistake": "gravity_sing"}, "say": "x"}, "questions[3].feedback[1].when.mistake (question 3)", "did you mean 'gravity_sign'"),
    ({"when": {"equals": "0", "entry": "G[3]"}, "say": "x"}, "questions[3].feedback[1].when.entry (question 3)", "outside G (2x1); the entries are G[1] to G[2]"),
    ({"when": {"equals": "0", "entry": "M[1,1]"}, "say": "x"}, "questions[3].feedback[1].when.entry (question 3)", "names question 'M', but this rule is under question 'G'"),
    ({"when": {"equals": "m3*g"}, "say": "x"}, "questions[3].feedback[1].when.equals (question 3)", "expected a 2x1 answer"),
    ({"when": {"equals": "m3*g", "entry": "G[1]"}, "say": "x"}, "questions[3].feedback[1].when.equals (question 3)", "'m3' is not a symbol of this problem; did you mean 'm2'"),
    ({"when": {"mistake": "gravity_sign"}}, "questions[3].feedback[1].say (question 3)", "expected the text to show the student"),
    ({"when": {"mistake": "gravity_sign"}, "say": "x", "points": 1, "credit": 0.5}, "questions[3].feedback[1].credit (question 3)", "not both"),
    ({"when": {"mistake": "gravity_sign"}, "say": "x", "points": 4}, "questions[3].feedback[1].points (question 3)", "from 0 to the question's 3 points"),
    ({"when": {"mistake": "gravity_sign"}, "say": "x", "credit": 1.5}, "questions[3].feedback[1].credit (question 3)", "from 0 to 1"),
    ({"when": {"mistake": "gravity_sign", "answer": "0"}, "say": "x"}, "questions[3].feedback[1].when (question 3)", "give exactly one"),
    ({"when": {"mistake": "gravity_sign"}, "mistake": "gravity_sign", "say": "x"}, "questions[3].feedback[1].mistake (question 3)", "not both"),
    ({"when": {"mistake": "gravity_sign"}, "say": "x", "colour": "red"}, "questions[3].feedback[1].colour (question 3)", "unknown key"),
])
def test_rules_are_validated_with_located_errors(rule, where, message):
    data = craig_data()
    data["questions"][2]["feedback"] = [rule]
    with pytest.raises(SpecError) as err:
        ProblemSpec.from_mapping(data, source="p.yaml")
    assert f"p.yaml: {where}: " in str(err.value) and message in str(err.value), str(err.value)


def test_rule_hits_are_counted_in_the_class_summary(tmp_path):
    problem = with_rules(tmp_path, G=[GRAVITY_RULE])
    klass = tmp_path / "class"
    for student, kind in (("ada", "correct"), ("bob", "gravity_sign"), ("cyd", "gravity_sign")):
        (klass / student).mkdir(parents=True)
        (klass / student / "a.yaml").write_text(yaml.safe_dump(craig_student(kind)))
    grade_and_report([str(problem)], str(klass), str(tmp_path / "out"), jobs=1)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    g = next(q for q in summary["questions"] if q["question"] == "G")
    assert g["feedback_rules"] == [{"rule": 1, "message": "Check the direction of g in frame {0}.", "students": 2}]
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "## Instructor feedback rules that matched" in md and "rule 1: 2 students: Check the direction" in md
    feedback = (tmp_path / "out" / "feedback" / "bob.md").read_text()
    assert "Check the direction of g in frame {0}." in feedback


# --------------------------------------------------------------------------- verify


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "puma560" else n for n in BUNDLED])
def test_verify_passes_the_bundled_problems(name):
    """Every bundled problem passes verify (the 6-joint Puma takes ~40 s: it is among the slow tests)."""
    result = run("verify", str(PROBLEMS / f"{name}.yaml"))
    assert result.exit_code == 0, result.stdout
    assert "  all passed" in result.stdout and "FAIL" not in result.stdout
    assert "PASS  key scores full marks" in result.stdout and "PASS  all-zero submission scores 0" in result.stdout


def with_tests(tmp_path: Path, tests: list, data: dict | None = None) -> Path:
    data = data or craig_data()
    data["tests"] = tests
    return write(tmp_path, data)


KEY_TEST = {"name": "Craig's closed forms", "answers": {"M": CRAIG_M, "G": CRAIG_G, "tau": CRAIG_TAU},
            "expect": {"M": "correct", "G": "correct", "tau": "correct", "V": "missing"}, "score": 4 + 3 + 2}
FLIPPED_TEST = {"name": "gravity flipped", "answers": {"G": flip(CRAIG_G)},
                "expect": {"G": {"status": "incorrect", "mistakes": ["gravity_sign"], "score": 0}}}


def test_verify_runs_the_problems_tests(tmp_path):
    problem = with_tests(tmp_path, [KEY_TEST, FLIPPED_TEST])
    result = run("verify", str(problem))
    assert result.exit_code == 0, result.stdout
    assert "PASS  test \"Craig's closed forms\" (tests[1])" in result.stdout
    assert "PASS  test 'gravity flipped' (tests[2])" in result.stdout


def test_verify_names_a_failing_test_and_exits_1(tmp_path):
    wrong = {"name": "expects too much", "answers": {"G": flip(CRAIG_G)}, "expect": {"G": "correct"}}
    problem = with_tests(tmp_path, [KEY_TEST, wrong])
    result = run("verify", str(problem))
    assert result.exit_code == 1
    line = next(line for line in result.stdout.splitlines() if "expects too much" in line)
    assert line.startswith("  FAIL  test 'expects too much' (tests[2])")
    assert "G: expected correct, got incorrect [gravity_sign, sign_flipped], 0/3" in line
    assert "1 failed" in result.stdout


def test_a_test_can_expect_the_message_of_a_rule(tmp_path):
    data = craig_data()
    data["questions"][2]["feedback"] = [GRAVITY_RULE]
    says = {"name": "rule", "answers": {"G": flip(CRAIG_G)}, "expect": {"G": {"says": "direction of g"}}}
    silent = {"name": "no rule", "answers": {"G": CRAIG_G}, "expect": {"G": {"says": "direction of g"}}}
    result = run("verify", str(with_tests(tmp_path, [says, silent], data)))
    assert "PASS  test 'rule'" in result.stdout
    line = next(line for line in result.stdout.splitlines() if "'no rule'" in line)
    assert line.startswith("  FAIL  test 'no rule' (tests[2])")
    assert line.endswith("G: expected the feedback to say 'direction of g', got correct, 3/3")


def test_verify_runs_the_tests_on_every_sampled_version(tmp_path):
    data = yaml.safe_load(varied_craig_problem(tmp_path / "v.yaml").read_text())  # answers in l1, l2: each version's numbers
    problem = with_tests(tmp_path, [KEY_TEST, FLIPPED_TEST], data)
    result = run("verify", str(problem), "--variants", "5")
    assert result.exit_code == 0, result.stdout
    assert "5 students' versions" in result.stdout and "no course secret" in result.stdout
    assert "PASS  every version is a valid problem" in result.stdout
    assert "(tests[1])" in result.stdout and "on 5 versions" in result.stdout


def test_verify_with_the_course_secret_verifies_the_named_students(tmp_path):
    data = yaml.safe_load(varied_craig_problem(tmp_path / "v.yaml").read_text())
    problem = with_tests(tmp_path, [KEY_TEST], data)
    secret = tmp_path / "secret"
    secret.write_bytes(SECRET)
    result = run("verify", str(problem), "--secret-file", str(secret), "--student", "ada", "--student", "bob")
    assert result.exit_code == 0, result.stdout
    assert "2 students' versions" in result.stdout and "note:" not in result.stdout


def test_verify_flags_a_feedback_rule_that_matches_the_key(tmp_path):
    data = craig_data()
    data["questions"][0]["feedback"] = [{"when": {"equals": "m2*l2^2", "entry": "M[2,2]"}, "say": "Only link 2?"}]
    result = run("verify", str(write(tmp_path, data)))
    assert result.exit_code == 1
    assert ("FAIL  key scores full marks" in result.stdout
            and "M: the key's own answer matches feedback rule 1 ('Only link 2?')" in result.stdout)


def test_verify_flags_a_mass_matrix_that_is_not_positive_definite(tmp_path):
    data = craig_data()
    data["links"][0]["mass"] = "-m1"
    result = run("verify", str(write(tmp_path, data)))
    assert result.exit_code == 1
    assert "FAIL  M symmetric positive definite" in result.stdout


def test_verify_reads_tests_from_a_file(tmp_path):
    problem = PROBLEMS / f"{CRAIG_ID}.yaml"
    tests = write(tmp_path, {"problem": CRAIG_ID, "tests": [FLIPPED_TEST]}, "tests.yaml")
    result = run("verify", str(problem), "--tests", str(tests))
    # named by its file: its tests[1] is not the problem's own tests[1]
    assert result.exit_code == 0 and f"PASS  test 'gravity flipped' ({tests}: tests[1])" in result.stdout
    other = write(tmp_path, {"problem": "seed-q2-pr", "tests": [FLIPPED_TEST]}, "other.yaml")
    result = run("verify", str(problem), "--tests", str(other))
    assert result.exit_code == 2 and "these tests are for 'seed-q2-pr', not for 'craig-6.7-planar-rr'" in result.stderr


def test_verify_fails_a_problem_that_does_not_load(tmp_path):
    data = craig_data()
    data["joints"][1]["alpha"] = 90
    result = run("verify", str(write(tmp_path, data)), str(PROBLEMS / "seed-q2-pr.yaml"))
    assert result.exit_code == 1
    assert "FAIL  structure" in result.stdout and "90 is almost certainly degrees" in result.stdout
    assert "1 of 2 problems passed" in result.stdout


@pytest.mark.parametrize("test, where, message", [
    ({"answers": {"G": CRAIG_G}, "expect": {"Q": "correct"}}, "tests[1].expect.Q (test 1)", "no question 'Q'"),
    ({"answers": {"g": CRAIG_G}, "expect": {"G": "correct"}}, "tests[1].answers.g (test 1)", "did you mean 'G'"),
    ({"answers": {"G": CRAIG_G}, "expect": {"G": "corect"}}, "tests[1].expect.G (test 1)", "did you mean 'correct'"),
    ({"answers": {"G": CRAIG_G}, "expect": {"G": {"mistakes": ["gravity"]}}}, "tests[1].expect.G.mistakes[1] (test 1)", "unknown mistake code"),
    ({"answers": {"G": CRAIG_G}}, "tests[1] (test 1)", "a test needs expect:"),
    ({"answers": {"G": CRAIG_G}, "expect": {"G": {"score": 5}}}, "tests[1].expect.G.score (test 1)", "from 0 to the question's 3 points"),
])
def test_tests_are_validated_with_located_errors(test, where, message):
    data = craig_data()
    data["tests"] = [test]
    with pytest.raises(SpecError) as err:
        ProblemSpec.from_mapping(data, source="p.yaml")
    assert f"p.yaml: {where}: " in str(err.value) and message in str(err.value), str(err.value)


def test_verify_a_numeric_question(tmp_path):
    data = craig_data()
    data["questions"].append({"id": "tau_at", "ask": "joint_torques", "points": 2, "tolerance": {"relative": 0.01},
                              "at": {"theta1": "30deg", "theta2": "45deg", "theta1_dot": 0, "theta2_dot": 0,
                                     "theta1_ddot": 0, "theta2_ddot": 0, "m1": 1, "m2": 2, "l1": 1, "l2": 0.5, "g": 9.81}})
    result = run("verify", str(write(tmp_path, data)))
    assert result.exit_code == 0, result.stdout


def test_the_worked_example_of_the_docs_passes_verify():
    example = PROBLEMS.parent / "docs" / "examples" / "craig-6.7-varied.yaml"
    result = run("verify", str(example), "--variants", "5")
    assert result.exit_code == 0, result.stdout
    assert "PASS  test 'gravity upside down' (tests[2])   on 5 versions" in result.stdout

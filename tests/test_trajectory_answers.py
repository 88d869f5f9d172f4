"""Answers written in a prescribed joint's variable or rates, in a problem with a trajectory.

seed-q1-one-link prescribes theta1(t) = b t + c t^2, so on the trajectory theta1_dot = b + 2 c t
and theta1_ddot = 2 c. By hand (frame {1}, centre of mass at 2 along X1): the angular acceleration
is [0, 0, theta1_ddot] = [0, 0, 2c]; the centre of mass accelerates by -2 theta1_dot^2 along X1
(centripetal) and 2 theta1_ddot along Y1 (tangential). An answer in the rates is that same answer
on the trajectory: it earns the same credit as the answer in t, with a note, with the problem file
and with a sealed pack alike.
"""

from __future__ import annotations

import pytest
import yaml
from click.testing import CliRunner

from conftest import PROBLEMS
from robograde.commands import cli
from robograde.grade import check_file
from robograde.reference import ProblemReference
from robograde.spec import ProblemSpec

Q1 = PROBLEMS / "seed-q1-one-link.yaml"
IN_RATES = {"wd1": [0, 0, "theta1_ddot"], "vdc1": ["-2 theta1_dot^2", "2*theta1_ddot", 0]}
IN_T = {"wd1": [0, 0, "2*c"], "vdc1": ["-2*(b + 2*c*t)^2", "4*c", 0]}


def _file(tmp_path, answers, name="a.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump({"problem": "seed-q1-one-link", "student": "s", "answers": answers}))
    return path


def _check(path):
    spec = ProblemSpec.from_file(Q1)
    return check_file(spec, path, reference=ProblemReference(spec))


def test_an_answer_in_the_rates_is_read_on_the_trajectory_and_scores_as_the_answer_in_t(tmp_path):
    in_rates, in_t = _check(_file(tmp_path, IN_RATES)), _check(_file(tmp_path, IN_T, "t.yaml"))
    assert [r.score for r in in_rates.results] == [r.score for r in in_t.results] == [2, 3]
    assert all(r.verdict.status == "correct" for r in in_rates.results)
    notes = [f for r in in_rates.results for f in r.verdict.feedback if f.startswith("Written in ")]
    assert notes == [
        "Written in theta1_ddot: read on the prescribed trajectory (theta1 and its rates as functions of t); "
        "the question asks for a function of t.",
        "Written in theta1_dot, theta1_ddot: read on the prescribed trajectory (theta1 and its rates as functions "
        "of t); the question asks for a function of t.",
    ]
    assert not any(f.startswith("Written in ") for r in in_t.results for f in r.verdict.feedback)


def test_a_wrong_answer_in_the_rates_is_told_to_substitute_and_shown_a_point_on_the_trajectory(tmp_path):
    wrong = {"vdc1": ["2 theta1_dot^2", "2*theta1_ddot", 0]}  # the centripetal term's sign
    result = _check(_file(tmp_path, wrong))
    vdc1 = next(r for r in result.results if r.question.id == "vdc1")
    assert vdc1.verdict.status == "partial" and vdc1.score == 1.5
    assert "not_in_time" in vdc1.verdict.mistake_codes
    entry = vdc1.verdict.entries[0]
    assert entry.mistakes == ("sign_flipped",)
    point = dict(entry.counterexample)
    assert set(point) == {"b", "c", "t"}  # a point of the trajectory: no free theta1_dot there
    assert entry.got == pytest.approx(2 * (point["b"] + 2 * point["c"] * point["t"]) ** 2, rel=1e-12)
    assert not any(f.startswith("Written in ") for f in vdc1.verdict.feedback)  # the mistake's sentence says it


def test_a_pack_reads_an_answer_in_the_rates_on_the_trajectory_too(tmp_path):
    pack = tmp_path / "q1.rgpack"
    run = CliRunner().invoke(cli, ["seal", str(Q1), "-o", str(pack)], prog_name="robograde")
    assert run.exit_code == 0, run.output
    for answers, code in ((IN_RATES, 0), ({"wd1": [0, 0, "theta1_dot"], "vdc1": IN_RATES["vdc1"]}, 1)):
        path = _file(tmp_path, answers)
        by_pack = CliRunner().invoke(cli, ["check", str(pack), str(path), "--no-cache", "-f", "json"], prog_name="robograde")
        by_file = CliRunner().invoke(cli, ["check", str(Q1), str(path), "--no-cache", "-f", "json"], prog_name="robograde")
        assert by_pack.exit_code == by_file.exit_code == code
        scores = [[q["score"] for q in yaml.safe_load(r.stdout)["questions"]] for r in (by_pack, by_file)]
        assert scores[0] == scores[1]


def test_a_pack_of_a_long_trajectory_checks_as_its_problem_does(tmp_path):
    """A trajectory that prints longer than a name (here with long coefficients): the pack keeps it whole."""
    data = yaml.safe_load(Q1.read_text())
    data["trajectory"] = {"theta1": "123456789*b*t/987654321 + 135791113*c*t**2/246810121 + 1234567*b*c*t/7654321"
                                    " + 2468013579*c**2*t/1357924680"}
    problem = tmp_path / "long.yaml"
    problem.write_text(yaml.safe_dump(data, sort_keys=False))
    pack = tmp_path / "long.rgpack"
    sealed = CliRunner().invoke(cli, ["seal", str(problem), "-o", str(pack)], prog_name="robograde")
    assert sealed.exit_code == 0, sealed.output
    path = _file(tmp_path, IN_RATES)
    by_pack = CliRunner().invoke(cli, ["check", str(pack), str(path), "--no-cache"], prog_name="robograde")
    by_file = CliRunner().invoke(cli, ["check", str(problem), str(path), "--no-cache"], prog_name="robograde")
    assert by_pack.exit_code == by_file.exit_code == 0, by_pack.output  # right on the trajectory, however long

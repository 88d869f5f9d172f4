"""The command line (click's CliRunner): solve, check, template, --help and --version.

Machine formats are read back here with ``sympy.sympify``: that is trusted
test code parsing robograde's own output, never a submission.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml
from click.testing import CliRunner

from conftest import PROBLEMS, ROOT, SOLUTIONS
from helpers import numeric, random_point
from robograde import __version__
from robograde.commands import cli
from robograde.engine import expected_shape, reference
from robograde.spec import TIME, ProblemSpec

#: Bundled problems quick enough to solve symbolically in every format (the PUMAs are not).
QUICK = ["craig-6.7-planar-rr", "planar-rr-standard-dh", "seed-q1-one-link", "seed-q2-pr", "seed-q3-pr-cartesian"]
SEEDS = ["seed-q1-one-link", "seed-q2-pr", "seed-q3-pr-cartesian"]
CRAIG = str(PROBLEMS / "craig-6.7-planar-rr.yaml")
NUMBER = re.compile(r"-?\d+(\.\d+)?(e[-+]?\d+)?")

#: One point for Craig's example 6.7, with every symbol given.
CRAIG_AT = {
    "m1": 2.0, "m2": 3.0, "l1": 0.7, "l2": 0.4, "g": 9.81,
    "theta1": 0.3, "theta2": 0.5, "theta1_dot": 1.5, "theta2_dot": -0.5, "theta1_ddot": 0.25, "theta2_ddot": -2.0,
}


# --------------------------------------------------------------------------- helpers


def problem_path(name: str) -> str:
    return str(PROBLEMS / f"{name}.yaml")


def load(name: str) -> ProblemSpec:
    return ProblemSpec.from_file(PROBLEMS / f"{name}.yaml")


def run(*args: str):
    """Invoke the CLI; stdout and stderr are kept apart (click >= 8.2)."""
    return CliRunner().invoke(cli, list(args), prog_name="robograde")


def assert_clean_exit(result, code: int) -> None:
    """Exited with ``code`` through SystemExit, not by an uncaught exception."""
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.exit_code == code, (result.exit_code, result.output)
    assert "Traceback" not in result.output


def assert_one_line_error(result, *phrases: str) -> str:
    """Exit status 2, one line on stderr containing every phrase, nothing on stdout, no traceback."""
    assert_clean_exit(result, 2)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("Error: "), lines[0]
    for phrase in phrases:
        assert phrase in lines[0], (phrase, lines[0])
    assert result.stdout == ""
    return lines[0]


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def at_args(values: dict) -> list[str]:
    out = []
    for name, value in values.items():
        out += ["--at", f"{name}={value}"]
    return out


def parse_entries(entries, symbols) -> sp.Matrix:
    """Read the contract's rows of strings back (trusted: robograde's own output)."""
    assert isinstance(entries, list) and entries and all(isinstance(r, list) for r in entries)
    assert len({len(r) for r in entries}) == 1
    for row in entries:
        for entry in row:
            assert isinstance(entry, str), (entry, type(entry))
    return sp.Matrix([[sp.sympify(e, locals=dict(symbols)) for e in row] for row in entries])


def point_for(robot, seed: int) -> dict:
    point = random_point(robot, np.random.default_rng(seed))
    if robot.trajectory:
        point[TIME] = 0.7
    return point


def assert_numerically_equal(actual, expected, point, what: str) -> None:
    a, e = numeric(actual, point), numeric(expected, point)
    assert a.shape == e.shape, what
    assert np.allclose(a, e, rtol=1e-9, atol=1e-9), f"{what}:\n{a}\n!=\n{e}"


# --------------------------------------------------------------------------- --version, --help


def test_version():
    result = run("--version")
    assert_clean_exit(result, 0)
    assert result.output == f"robograde, version {__version__}\n"


def test_python_dash_m_version():
    env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"))
    proc = subprocess.run(
        [sys.executable, "-m", "robograde", "--version"], capture_output=True, text=True, env=env, cwd=ROOT, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"robograde, version {__version__}\n"
    assert proc.stderr == ""


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_group_help_lists_the_commands(flag):
    result = run(flag)
    assert_clean_exit(result, 0)
    assert result.output.startswith("Usage: robograde [OPTIONS] COMMAND [ARGS]...")
    for name in ("solve", "check", "template"):
        assert re.search(rf"^  {name}\s", result.output, re.M), name


@pytest.mark.parametrize("name", sorted(cli.commands))
def test_help_of_every_command(name):
    result = run(name, "--help")
    assert_clean_exit(result, 0)
    assert result.output.startswith(f"Usage: robograde {name} [OPTIONS]")
    assert "--help" in result.output
    assert run(name, "-h").output == result.output


def test_solve_help_shows_the_options():
    text = run("solve", "--help").output
    for option in ("--question", "--format", "[text|latex|json|yaml|html]", "--at NAME=VALUE", "--budget"):
        assert option in text


def test_check_help_shows_the_options():
    text = run("check", "--help").output
    for option in ("--format", "--reveal / --no-reveal", "--color / --no-color", "Exit 0 when all correct"):
        assert option in text


def test_unknown_command():
    result = run("sovle")
    assert_clean_exit(result, 2)
    assert "No such command 'sovle'" in result.stderr


# --------------------------------------------------------------------------- solve: every format


@pytest.mark.parametrize("fmt", ["json", "yaml"])
@pytest.mark.parametrize("name", QUICK)
def test_solve_machine_formats_follow_the_contract(name, fmt):
    result = run("solve", problem_path(name), "--format", fmt)
    assert_clean_exit(result, 0)
    data = json.loads(result.stdout) if fmt == "json" else yaml.safe_load(result.stdout)
    assert list(data) == ["problem", "answers"]
    spec = load(name)
    assert data["problem"] == spec.id
    assert list(data["answers"]) == [q.id for q in spec.questions]
    robot = spec.robot
    symbols = robot.symbols()
    point = point_for(robot, seed=sum(map(ord, name)))
    for q in spec.questions:
        entries = data["answers"][q.id]
        got = parse_entries(entries, symbols)
        assert got.shape == expected_shape(robot, q), q.id
        assert got.free_symbols <= set(symbols.values()), (q.id, got.free_symbols)
        assert_numerically_equal(got, reference(robot, q), point, f"{name} {q.id}")


def test_json_and_yaml_agree():
    as_json = json.loads(run("solve", problem_path("seed-q2-pr"), "-f", "json").stdout)
    as_yaml = yaml.safe_load(run("solve", problem_path("seed-q2-pr"), "-f", "yaml").stdout)
    assert as_json == as_yaml


@pytest.mark.parametrize("name", QUICK)
def test_solve_text(name):
    result = run("solve", problem_path(name))
    assert_clean_exit(result, 0)
    spec = load(name)
    lines = result.stdout.splitlines()
    assert lines[0] == (f"{spec.title} ({spec.id})" if spec.title else spec.id)
    for q in spec.questions:
        points = f"{q.points:g} point{'s' if q.points != 1 else ''}"
        assert any(line.startswith(f"{q.id}: ") and line.endswith(f"[{points}]") for line in lines), q.id
    assert result.stdout.endswith("\n")
    assert result.stderr == ""


def test_the_notation_line_explains_labels_the_key_uses(tmp_path):
    one_link = run("solve", str(PROBLEMS / "seed-q1-one-link.yaml")).stdout
    assert "s12" not in one_link  # a one-joint problem has no sum of angles to explain
    mass_only = run("solve", CRAIG, "-q", "M").stdout  # M (eq. 6.58) has cos(theta2) only
    assert "notation: c2 = cos(theta2), ...;" in mass_only


def test_solve_text_uses_craig_shorthand():
    text = run("solve", CRAIG, "-q", "G").stdout
    # Craig's G (eq. 6.60) has cos(theta1) and cos(theta1 + theta2): the notation line explains those two
    assert "notation: c1 = cos(theta1), c12 = cos(theta1 + theta2), ...;" in text
    assert "c₁₂" in text  # pretty-printed c12


@pytest.mark.parametrize("name", QUICK)
def test_solve_latex(name):
    result = run("solve", problem_path(name), "-f", "latex")
    assert_clean_exit(result, 0)
    spec = load(name)
    document = result.stdout
    assert document.startswith("\\documentclass") and "\\usepackage{amsmath}" in document
    assert document.rstrip().endswith("\\end{document}")
    text = run("solve", problem_path(name), "-f", "latex", "--fragment").stdout  # the body alone
    assert text.startswith(f"% robograde answer key for {spec.id}\n\\subsection*{{")
    for q in spec.questions:
        assert f"% question {q.id}\n" in text
        assert f"% question {q.id}\n" in document
    # one display per question: a bmatrix when it fits the page, else its entries in align*
    assert text.count(r"\[") == text.count(r"\]")
    assert text.count(r"\[") + text.count(r"\begin{align*}") == len(spec.questions)
    assert text.count("{") == text.count("}")


def test_solve_latex_dots_the_rates():
    text = run("solve", CRAIG, "-q", "V", "-f", "latex").stdout
    assert r"\dot{\theta}_{1}" in text and r"\dot{\theta}_{2}" in text  # the dot over the letter, not the subscript
    assert "theta1_dot" not in text


# --------------------------------------------------------------------------- solve --question


def test_question_filter():
    result = run("solve", CRAIG, "-q", "G", "--question", "M", "-f", "json")
    assert_clean_exit(result, 0)
    data = json.loads(result.stdout)
    assert set(data["answers"]) == {"G", "M"}
    text = run("solve", CRAIG, "-q", "V").stdout
    assert "V: velocity terms" in text and "M: mass matrix" not in text and "G: gravity" not in text


def test_unknown_question():
    result = run("solve", CRAIG, "-q", "X")
    assert_one_line_error(result, CRAIG, "questions", "no question 'X'", "this problem has: M, V, G, tau, J, Mx")


# --------------------------------------------------------------------------- solve --at


def test_at_some_values_substitutes_them():
    result = run("solve", CRAIG, "-q", "M", "-q", "G", "--at", "theta2=90deg", "--at", "m1=2", "-f", "json")
    assert_clean_exit(result, 0)
    data = json.loads(result.stdout)
    assert data["at"] == {"theta2": "pi/2", "m1": "2"}
    spec = load("craig-6.7-planar-rr")
    robot = spec.robot
    symbols = robot.symbols()
    subs = {symbols["theta2"]: sp.pi / 2, symbols["m1"]: 2}
    point = point_for(robot, seed=7)
    for qid in ("M", "G"):
        got = parse_entries(data["answers"][qid], symbols)
        names = {s.name for s in got.free_symbols}
        assert "theta2" not in names and "m1" not in names, (qid, names)
        assert names, f"{qid} should stay symbolic"
        expected = reference(robot, spec.question(qid)).xreplace(subs)
        assert_numerically_equal(got, expected, point, qid)
    M = parse_entries(data["answers"]["M"], symbols)
    l1, l2, m2 = symbols["l1"], symbols["l2"], symbols["m2"]
    assert sp.simplify(M[0, 0] - (l2**2 * m2 + l1**2 * (2 + m2))) == 0  # c2 = 0 at theta2 = 90deg
    assert sp.simplify(M[0, 1] - l2**2 * m2) == 0


def test_at_some_values_in_text():
    result = run("solve", CRAIG, "-q", "M", "--at", "theta2=90deg")
    assert_clean_exit(result, 0)
    assert result.stdout.splitlines()[1] == "at theta2 = pi/2"


def craig_closed_form(v: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Craig eq. 6.60 and after (example 6.7), by hand in floating point."""
    m1, m2, l1, l2, g = v["m1"], v["m2"], v["l1"], v["l2"], v["g"]
    t1, t2, t1d, t2d = v["theta1"], v["theta2"], v["theta1_dot"], v["theta2_dot"]
    c1, c2, s2, c12 = math.cos(t1), math.cos(t2), math.sin(t2), math.cos(t1 + t2)
    M = np.array([
        [l2**2 * m2 + 2 * l1 * l2 * m2 * c2 + l1**2 * (m1 + m2), l2**2 * m2 + l1 * l2 * m2 * c2],
        [l2**2 * m2 + l1 * l2 * m2 * c2, l2**2 * m2],
    ])
    V = np.array([-m2 * l1 * l2 * s2 * t2d**2 - 2 * m2 * l1 * l2 * s2 * t1d * t2d, m2 * l1 * l2 * s2 * t1d**2])
    G = np.array([m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1, m2 * l2 * g * c12])
    tau = M @ np.array([v["theta1_ddot"], v["theta2_ddot"]]) + V + G
    return M, V, G, tau


def test_at_every_value_gives_craigs_numbers():
    result = run("solve", CRAIG, "-q", "M", "-q", "V", "-q", "G", "-q", "tau", "-f", "json", *at_args(CRAIG_AT))
    assert_clean_exit(result, 0)
    data = json.loads(result.stdout)
    M, V, G, tau = craig_closed_form(CRAIG_AT)
    for qid, expected in (("M", M), ("V", V.reshape(-1, 1)), ("G", G.reshape(-1, 1)), ("tau", tau.reshape(-1, 1))):
        rows = data["answers"][qid]
        for row in rows:
            for entry in row:
                assert isinstance(entry, str) and NUMBER.fullmatch(entry), (qid, entry)
        got = np.array([[float(e) for e in row] for row in rows])
        assert got.shape == expected.shape, qid
        assert np.allclose(got, expected, rtol=1e-12, atol=1e-12), (qid, got, expected)


def test_at_every_value_by_hand_spot_check():
    """The same point with the arithmetic written out (c2 = cos 0.5, s2 = sin 0.5, ...)."""
    data = json.loads(run("solve", CRAIG, "-q", "M", "-q", "G", "-f", "json", *at_args(CRAIG_AT)).stdout)
    c2 = 0.8775825618903728
    assert float(data["answers"]["M"][1][1]) == pytest.approx(0.4**2 * 3)
    assert float(data["answers"]["M"][0][0]) == pytest.approx(0.48 + 2 * 0.7 * 0.4 * 3 * c2 + 0.49 * 5)
    assert float(data["answers"]["G"][1][0]) == pytest.approx(3 * 0.4 * 9.81 * math.cos(0.8))


def test_at_every_value_in_text_and_yaml():
    text = run("solve", CRAIG, "-q", "G", *at_args(CRAIG_AT)).stdout
    assert "41.00" in text and "8.20" in text
    data = yaml.safe_load(run("solve", CRAIG, "-q", "G", "-f", "yaml", *at_args(CRAIG_AT)).stdout)
    assert all(isinstance(e, str) for row in data["answers"]["G"] for e in row)


def test_at_every_value_on_the_six_joint_puma_is_quick():
    values = {}
    for i in range(1, 7):
        values |= {f"theta{i}": 0.1 * i, f"theta{i}_dot": 0.2, f"theta{i}_ddot": -0.1}
    result = run("solve", problem_path("puma560"), "-f", "json", *at_args(values))
    assert_clean_exit(result, 0)
    data = json.loads(result.stdout)
    M = np.array([[float(e) for e in row] for row in data["answers"]["M"]])
    assert M.shape == (6, 6)
    assert np.allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    for qid in ("V", "G", "tau"):
        assert len(data["answers"][qid]) == 6


def test_at_value_in_a_trajectory_problem():
    data = json.loads(run("solve", problem_path("seed-q1-one-link"), "-f", "json", "--at", "t=1", "--at", "b=2",
                          "--at", "c=3").stdout)
    wd1 = [float(r[0]) for r in data["answers"]["wd1"]]
    vdc1 = [float(r[0]) for r in data["answers"]["vdc1"]]
    assert wd1 == [0, 0, 6]  # 2c
    assert vdc1 == [-128, 12, 0]  # -2 (b + 2 c t)^2, 4 c, 0


def test_at_unknown_name_suggests():
    result = run("solve", CRAIG, "--at", "thet2=1")
    line = assert_one_line_error(result, CRAIG, "--at", "thet2", "not a symbol of this problem", "did you mean 'theta2'")
    assert "known: g, l1, l2, m1, m2, theta1" in line


def test_at_unknown_name_in_the_value():
    assert_one_line_error(run("solve", CRAIG, "--at", "theta1=foo"), "unknown names in the value: foo")


def test_at_value_that_does_not_parse():
    assert_one_line_error(run("solve", CRAIG, "--at", "theta1=1+"), "--at", "theta1", "expected a number or expression")


def test_at_without_equals_is_a_usage_error():
    result = run("solve", CRAIG, "--at", "theta1")
    assert_clean_exit(result, 2)
    assert "Invalid value for --at: expected NAME=VALUE, got 'theta1'" in result.stderr


@pytest.mark.parametrize("every", [True, False], ids=["every-value", "some-values"])
def test_at_division_by_zero_is_refused(every):
    values = dict(CRAIG_AT, theta1="1/0") if every else {"theta1": "1/0"}
    assert_one_line_error(run("solve", CRAIG, "-q", "M", *at_args(values)), "--at", "theta1")


# --------------------------------------------------------------------------- solve: unusable problem files


def test_invalid_problem_file(tmp_path):
    text = (PROBLEMS / "seed-q2-pr.yaml").read_text(encoding="utf-8").replace("alpha: 90deg", "alpha: [1, 2]")
    path = write(tmp_path, "bad.yaml", text)
    line = assert_one_line_error(run("solve", path))
    assert line == f"Error: {path}: joints[2].alpha (joint 2): expected a number, an expression or '90deg', got [1, 2]"


def test_problem_with_several_errors_lists_them_all(tmp_path):
    text = (PROBLEMS / "seed-q2-pr.yaml").read_text(encoding="utf-8")
    text = text.replace("alpha: 90deg", "alpha: [1, 2]").replace("ask: mass_matrix", "ask: mass_matrx")
    path = write(tmp_path, "bad.yaml", text)
    result = run("solve", path)
    assert_clean_exit(result, 2)
    lines = result.stderr.strip().splitlines()
    assert lines[0] == "Error: 2 errors:"
    assert lines[1].strip().startswith(f"{path}: joints[2].alpha (joint 2): ")
    assert lines[2].strip().startswith(f"{path}: questions[1].ask (question 1): ") and "did you mean 'mass_matrix'" in lines[2]


def test_problem_file_that_is_not_yaml(tmp_path):
    path = write(tmp_path, "bad.yaml", "id: x\njoints: [1, 2\n")
    assert_one_line_error(run("solve", path), path, "invalid YAML: line 3, column 1")


def test_missing_problem_file(tmp_path):
    path = str(tmp_path / "nope.yaml")
    assert_one_line_error(run("solve", path), path, "cannot read the file: No such file or directory")
    assert_one_line_error(run("check", path, str(SOLUTIONS / "seed-q2-pr.yaml")), path, "cannot read the file")
    assert_one_line_error(run("template", path), path, "cannot read the file")


def test_problem_is_a_directory():
    result = run("solve", str(PROBLEMS))
    assert_clean_exit(result, 2)
    assert "is a directory" in result.stderr


def test_problem_file_with_a_control_character(tmp_path):
    path = write(tmp_path, "bad.yaml", "id: x\x07\n")
    assert_one_line_error(run("solve", path), path)


# --------------------------------------------------------------------------- check


@pytest.mark.parametrize("name, code", [("seed-q1-one-link", 0), ("seed-q2-pr", 0), ("seed-q3-pr-cartesian", 1)])
def test_check_seed_exit_codes(name, code):
    for fmt in ("text", "json"):
        result = run("check", problem_path(name), str(SOLUTIONS / f"{name}.yaml"), "-f", fmt)
        assert_clean_exit(result, code)
        assert result.stderr == ""


@pytest.mark.parametrize("name", SEEDS)
def test_check_json_contract(name):
    result = run("check", problem_path(name), str(SOLUTIONS / f"{name}.yaml"), "--format", "json")
    data = json.loads(result.stdout)
    spec = load(name)
    assert {"problem", "score", "max_score", "questions"} <= set(data) <= {
        "problem", "score", "max_score", "questions", "student", "notes"}
    assert data["problem"] == spec.id
    assert data["student"] == "course-reference-solution"
    assert [q["id"] for q in data["questions"]] == [q.id for q in spec.questions]
    assert data["max_score"] == pytest.approx(sum(q.points for q in spec.questions))
    assert data["score"] == pytest.approx(sum(q["score"] for q in data["questions"]), abs=1e-5)
    for q, question in zip(data["questions"], spec.questions):
        assert list(q)[:8] == ["id", "verdict", "score", "max_score", "method", "entries", "mistakes", "feedback"]
        assert set(list(q)[8:]) <= {"score_explanation"}
        assert q["verdict"] in {"correct", "partial", "incorrect", "invalid", "missing"}
        assert q["max_score"] == question.points
        assert 0 <= q["score"] <= q["max_score"]
        assert isinstance(q["method"], (str, type(None)))
        assert all(isinstance(m, str) for m in q["mistakes"])
        assert q["feedback"] and all(isinstance(f, str) for f in q["feedback"])
        rows, cols = expected_shape(spec.robot, question)
        for e in q["entries"]:
            assert list(e)[:6] == ["entry", "row", "column", "verdict", "method", "constant"]
            assert set(list(e)[6:]) <= {"mistakes", "error", "written", "read_as", "counterexample", "detail"}
            assert 1 <= e["row"] <= rows and 1 <= e["column"] <= cols  # Craig's 1-based numbering
            label = question.id if (rows, cols) == (1, 1) else (
                f"{question.id}[{e['row']}]" if cols == 1 else f"{question.id}[{e['row']},{e['column']}]")
            assert e["entry"] == label
            assert e["verdict"] in {"correct", "incorrect", "invalid"} and e["method"] in {"numeric", "symbolic"}
        if q["verdict"] == "correct":
            assert q["score"] == q["max_score"]
    assert (result.exit_code == 0) == all(q["verdict"] == "correct" for q in data["questions"])


def test_check_seed_q3_verdicts():
    data = json.loads(run("check", problem_path("seed-q3-pr-cartesian"),
                          str(SOLUTIONS / "seed-q3-pr-cartesian.yaml"), "-f", "json").stdout)
    verdicts = {q["id"]: q["verdict"] for q in data["questions"]}
    assert verdicts == {"R01": "correct", "R12": "correct", "R02": "correct", "P02": "correct", "Jv": "correct",
                        "Jw": "partial", "J": "incorrect", "Mx": "missing", "Vx": "missing", "Gx": "missing"}
    jw = next(q for q in data["questions"] if q["id"] == "Jw")
    assert [e["verdict"] != "correct" for e in jw["entries"]].count(True) == 1
    assert "prismatic_rotates" in jw["mistakes"]
    assert data["score"] < data["max_score"]


def test_check_text_report():
    result = run("check", problem_path("seed-q2-pr"), str(SOLUTIONS / "seed-q2-pr.yaml"))
    assert_clean_exit(result, 0)
    assert "score: 10 / 10" in result.stdout
    assert "\x1b[" not in result.stdout  # not a terminal: no colour
    plain = run("check", problem_path("seed-q2-pr"), str(SOLUTIONS / "seed-q2-pr.yaml"), "--no-color")
    assert plain.stdout == result.stdout


def test_check_color_flag_colours_a_pipe():
    coloured = run("check", problem_path("seed-q2-pr"), str(SOLUTIONS / "seed-q2-pr.yaml"), "--color")
    assert_clean_exit(coloured, 0)
    assert "\x1b[32m" in coloured.stdout


WRONG_CRAIG = """\
problem: craig-6.7-planar-rr
answers:
  M: [["l2^2*m2 + 2*l1*l2*m2*c2 + l1^2*(m1 + m2)", "l2^2*m2 + l1*l2*m2*c2"], ["l2^2*m2 + l1*l2*m2*c2", "l2^2*m2"]]
  G: ["m2*l2*g*c12 + (m1 + m2)*l1*g*c1", "m2*l2*g*s12"]
"""


def _feedback(result) -> str:
    data = json.loads(result.stdout)
    return "\n".join(f for q in data["questions"] for f in q["feedback"])


def test_reveal_shows_expected_values(tmp_path):
    sub = write(tmp_path, "wrong.yaml", WRONG_CRAIG)
    result = run("check", CRAIG, sub, "--reveal", "-f", "json")
    assert_clean_exit(result, 1)
    assert "Expected: " in _feedback(result)
    assert "instead of" in _feedback(result)
    text = run("check", CRAIG, sub, "--reveal").stdout
    assert "Expected: " in text


def _check_text(*args: str, columns: str | None = None):
    """``check`` as a person reads it (text), at ``columns`` wide (None: not a terminal, no COLUMNS)."""
    return CliRunner().invoke(cli, ["check", *args, "--no-cache"], prog_name="robograde", env={"COLUMNS": columns})


def test_revealed_expected_entry_uses_craigs_shorthand():
    # Craig eq. 6.60: M12 = m2 l2^2 + m2 l1 l2 c2, in the key's notation and order (the solve text key
    # prints c₂⋅l₁⋅l₂⋅m₂ + l₂²⋅m₂); the sample point's names as Craig writes them (θ₂, l₁)
    sub = str(SOLUTIONS / "craig-6.7-planar-rr" / "mistake-M-not-symmetric.yaml")
    text = _check_text(CRAIG, sub, "--reveal")
    assert_clean_exit(text, 1)
    prose = " ".join(text.stdout.split())  # the sentence as read, whatever the line breaks
    assert "Expected: c₂⋅l₁⋅l₂⋅m₂ + l₂²⋅m₂." in prose
    assert re.search(r"For example at l₁=\S+, l₂=\S+, m₂=\S+, θ₂=\S+ it gives", prose), prose
    assert "**" not in text.stdout and "cos(" not in text.stdout and "theta" not in text.stdout
    # the JSON report keeps the machine form, which sympy reads back
    data = json.loads(run("check", CRAIG, sub, "--reveal", "-f", "json", "--no-cache").stdout)
    (line,) = [f for q in data["questions"] for f in q["feedback"] if f.startswith("M[1,2]:")]
    plain = line.rsplit("Expected: ", 1)[1].rstrip(".")
    l1, l2, m2, theta2 = sp.symbols("l1 l2 m2 theta2")
    assert sp.sympify(plain) == m2 * l2**2 + m2 * l1 * l2 * sp.cos(theta2)  # our own output, not a student's
    assert "theta2=" in line and "**" in line


def test_revealed_reading_of_a_latex_entry_uses_the_keys_form(tmp_path):
    sub = write(tmp_path, "latex.yaml", "problem: craig-6.7-planar-rr\nanswers:\n"
                "  G: ['$m_2 l_2 g c_{12} + (m_1 + m_2) l_1 g \\cos\\theta_1$', '$m_2 l_2 g \\cos(\\theta_1+\\theta_2)$']\n")
    prose = " ".join(_check_text(CRAIG, sub).stdout.split())
    # as written, then as read in the key's form (Craig's G2 = m2 l2 g c12)
    assert "G[2]: read '$m_2 l_2 g \\cos(\\theta_1+\\theta_2)$' as 'c₁₂⋅g⋅l₂⋅m₂'." in prose
    assert "m2*l2" not in prose


@pytest.mark.parametrize("columns", [None, "60", "137"], ids=["not-a-terminal", "60", "137"])
@pytest.mark.parametrize("problem, submission", [
    ("craig-6.7-planar-rr", "mistake-M-not-symmetric"),
    ("puma560-arm3", "mistake-M-Izz3-and-M13-sign"),
    ("puma560-arm3", "mistake-V-sign-G-case"),
])
def test_feedback_lines_fit_the_width(problem, submission, columns):
    args = (problem_path(problem), str(SOLUTIONS / problem / f"{submission}.yaml"), "--reveal")
    result = _check_text(*args, columns=columns)
    assert_clean_exit(result, 1)
    width = int(columns) if columns else 100  # 100 columns when the output is not a terminal
    lines = result.stdout.splitlines()
    assert max(map(len, lines)) <= width, [line for line in lines if len(line) > width]
    # a sentence continues under itself, indented past the start of the line it continues
    for before, line in itertools.pairwise(lines):
        if line.startswith("      ") and not line.startswith("       "):
            assert before.startswith("    "), (before, line)
    # nothing is lost or reordered by the wrapping (a word longer than a line, a path, is cut): the
    # same characters as on a line wide enough for all
    unwrapped = _check_text(*args, columns="100000").stdout
    assert "".join(result.stdout.split()) == "".join(unwrapped.split())
    assert any(len(line) > width for line in unwrapped.splitlines())  # there was something to wrap


@pytest.mark.parametrize("flags", [[], ["--no-reveal"]], ids=["default", "no-reveal"])
def test_no_reveal_never_shows_expected_values(tmp_path, flags):
    sub = write(tmp_path, "wrong.yaml", WRONG_CRAIG)
    for fmt in ("json", "text"):
        result = run("check", CRAIG, sub, "-f", fmt, *flags)
        assert_clean_exit(result, 1)
        assert "Expected:" not in result.stdout
        assert "instead of" not in result.stdout
        assert "cos(theta1 + theta2)" not in result.stdout
    q3 = run("check", problem_path("seed-q3-pr-cartesian"), str(SOLUTIONS / "seed-q3-pr-cartesian.yaml"), *flags)
    assert "Expected:" not in q3.stdout


def test_problem_can_forbid_reveal(tmp_path):
    text = (PROBLEMS / "craig-6.7-planar-rr.yaml").read_text(encoding="utf-8") + "reveal: false\n"
    problem = write(tmp_path, "craig.yaml", text)
    sub = write(tmp_path, "wrong.yaml", WRONG_CRAIG)
    result = run("check", problem, sub, "--reveal", "-f", "json")
    assert_clean_exit(result, 1)
    assert "Expected:" not in result.stdout and "instead of" not in result.stdout


def test_check_submission_not_yaml(tmp_path):
    sub = write(tmp_path, "sub.yaml", "problem: seed-q2-pr\nanswers: [1, 2\n")
    assert_one_line_error(run("check", problem_path("seed-q2-pr"), sub), sub, "invalid YAML: line 3, column 1")


def test_check_submission_with_a_python_tag(tmp_path):
    marker = tmp_path / "ran"
    sub = write(tmp_path, "sub.yaml", f'problem: seed-q2-pr\nanswers: !!python/object/apply:os.system ["touch {marker}"]\n')
    assert_one_line_error(run("check", problem_path("seed-q2-pr"), sub), sub,
                          "line 2, column 10: YAML tags such as !!python/... are not allowed")
    assert not marker.exists()


def test_check_submission_for_another_problem(tmp_path):
    sub = write(tmp_path, "sub.yaml", "problem: craig-6.7-planar-rr\nanswers:\n  M: [[1, 2], [3, 4]]\n")
    assert_one_line_error(run("check", problem_path("seed-q2-pr"), sub), sub, "problem",
                          "unknown problem 'craig-6.7-planar-rr'", "seed-q2-pr")


@pytest.mark.parametrize("text, phrase", [
    ("", "the file holds no answers"),
    ("hello\n", "expected a mapping with 'problem' and 'answers', got str"),
    ("problem: seed-q2-pr\nanswers: {M: 1}\nfoo: 1\n", "foo: unknown key (allowed: answers, format, notes, problem, student)"),
    ("problem: seed-q2-pr\nanswers: [1, 2]\n", "answers: expected a mapping from question ids to answers"),
], ids=["empty", "scalar", "unknown-key", "answers-list"])
def test_check_unusable_submissions(tmp_path, text, phrase):
    sub = write(tmp_path, "sub.yaml", text)
    assert_one_line_error(run("check", problem_path("seed-q2-pr"), sub), sub, phrase)


def test_check_missing_submission(tmp_path):
    sub = str(tmp_path / "nope.yaml")
    assert_one_line_error(run("check", problem_path("seed-q2-pr"), sub), sub, "cannot read the file")


def _limit_memory():  # pragma: no cover (runs in the child)
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))


def test_check_submission_alias_bomb_is_refused_quickly(tmp_path):
    lines = ["problem: seed-q2-pr", "notes:", "  a0: &a0 [lol, lol]"]
    lines += [f"  a{k}: &a{k} [*a{k - 1}, *a{k - 1}]" for k in range(1, 30)]
    lines += ["answers:", "  M: [[m1 + m2, 0], [0, Izz2]]"]
    sub = write(tmp_path, "bomb.yaml", "\n".join(lines) + "\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"), OPENBLAS_NUM_THREADS="1")
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "robograde", "check", problem_path("seed-q2-pr"), sub],
            capture_output=True, text=True, timeout=60, env=env, preexec_fn=_limit_memory,  # a hang guard only
        )
    except subprocess.TimeoutExpired:
        pytest.fail("check of a 1 KB alias bomb did not finish within 60 s (hung)")
    assert proc.returncode == 2, proc.stderr[-500:]
    assert "Traceback" not in proc.stderr


# --------------------------------------------------------------------------- template


@pytest.mark.parametrize("name", QUICK)
def test_template_is_yaml_that_check_accepts(tmp_path, name):
    result = run("template", problem_path(name))
    assert_clean_exit(result, 0)
    spec = load(name)
    data = yaml.safe_load(result.stdout)
    assert data["problem"] == spec.id
    assert list(data["answers"]) == [q.id for q in spec.questions]
    for q in spec.questions:
        rows, cols = expected_shape(spec.robot, q)
        blank = data["answers"][q.id]
        if cols == 1:
            assert blank == [None] * rows
        else:
            assert blank == [[None] * cols for _ in range(rows)]
    sub = write(tmp_path, "blank.yaml", result.stdout)
    checked = run("check", problem_path(name), sub, "-f", "json")
    assert_clean_exit(checked, 1)
    report = json.loads(checked.stdout)
    assert {q["verdict"] for q in report["questions"]} == {"missing"}
    assert report["score"] == 0
    assert report["student"] == "your-id"


def test_template_lists_the_symbols_and_aliases():
    text = run("template", problem_path("seed-q1-one-link")).stdout
    assert "# Symbols: b, c, t, theta1, theta1_ddot, theta1_dot" in text
    assert "# Also accepted: B for b, C for c" in text


def test_template_output_file(tmp_path):
    out = tmp_path / "blank.yaml"
    result = run("template", problem_path("seed-q2-pr"), "-o", str(out))
    assert_clean_exit(result, 0)
    assert result.stdout == ""
    assert out.read_text(encoding="utf-8") == run("template", problem_path("seed-q2-pr")).stdout
    checked = run("check", problem_path("seed-q2-pr"), str(out))
    assert_clean_exit(checked, 1)
    assert checked.stdout.count("missing, 0/") == 3
    long = tmp_path / "long.yaml"
    assert_clean_exit(run("template", problem_path("seed-q2-pr"), "--output", str(long)), 0)
    assert long.read_text(encoding="utf-8") == out.read_text(encoding="utf-8")


def test_template_output_into_a_missing_folder(tmp_path):
    out = str(tmp_path / "no" / "such" / "blank.yaml")
    assert_one_line_error(run("template", problem_path("seed-q2-pr"), "-o", out), out)

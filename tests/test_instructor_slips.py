"""Instructor slips in problem files (issue 7): refused with a located error, never solved.

Each case writes a small problem as YAML text (the structure of
problems/craig-6.7-planar-rr.yaml and problems/seed-q2-pr.yaml), makes one
slip, and checks the file, the YAML path and the message. The YAML-reader
cases run with both the C (libyaml) and the pure-Python loader. The student
id cases go through read_submissions and ``robograde check --format json``.
"""

from __future__ import annotations

import json
import pickle
import textwrap

import pytest
import yaml
from click.testing import CliRunner

from conftest import BUNDLED, PROBLEMS, SOLUTIONS
from robograde import yamlio
from robograde.commands import cli
from robograde.errors import SpecError, SubmissionError, format_path
from robograde.parse import parse_submission, read_submissions
from robograde.spec import ProblemSpec

SOURCE = "problems/slip.yaml"

#: Craig 6.7's planar RR arm, with every symbol declared.
RR = """\
id: rr
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true}
  l2: {positive: true}
  g: {positive: true, sample: [9, 10]}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
gravity: [0, -g, 0]
questions:
  - {id: M, ask: mass_matrix, points: 4}
"""

#: The seed's PR arm (prismatic joint 1, revolute joint 2).
PR = """\
id: pr
parameters:
  m1: {positive: true}
  m2: {positive: true}
  l1: {positive: true}
  g: {positive: true}
joints:
  - {type: prismatic, variable: d1, alpha: 0, a: 0, d: d1, theta: 0}
  - {type: revolute, variable: theta2, alpha: 90deg, a: 0, d: 0, theta: theta2}
links:
  - {mass: m1, com: [0, 0, -l1], inertia: 0}
  - {mass: m2, com: [0, 0, 0], inertia: 0}
gravity: [-g, 0, 0]
questions:
  - {id: M, ask: mass_matrix, points: 4}
"""

#: An RRP arm for joint 3 (Craig's 1-based numbering; joints[2] in the YAML).
RRP = """\
id: rrp
parameters:
  l1: {positive: true}
  l2: {positive: true}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: theta2, alpha: 0, a: l1, d: 0, theta: theta2}
  - {type: prismatic, variable: d3, alpha: 0, a: l2, d: d3, theta: 0}
links:
  - {mass: 1, com: [0, 0, 0], inertia: 0}
  - {mass: 1, com: [0, 0, 0], inertia: 0}
  - {mass: 1, com: [0, 0, 0], inertia: 0}
questions:
  - {id: M, ask: mass_matrix}
"""


def build(text: str) -> ProblemSpec:
    return ProblemSpec.from_text(text, source=SOURCE)


def edit(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def refused(text: str, path: str, *phrases: str, count: int | None = 1) -> SpecError:
    """Building ``text`` raises SpecError with a complaint at ``path`` (naming the file) containing every phrase."""
    with pytest.raises(SpecError) as info:
        build(text)
    error = info.value
    at = [c for c in error.complaints if format_path(c.path) == path]
    assert at, f"no complaint at {path!r} in:\n{error}"
    for phrase in phrases:
        assert phrase in at[0].message, f"{phrase!r} not in {at[0].message!r}"
    assert all(c.source == SOURCE for c in error.complaints)
    assert f"{SOURCE}: {path}: " in str(error)
    if count is not None:
        assert len(error.complaints) == count, str(error)
    return error


def test_the_base_problems_are_valid():
    assert build(RR).robot.dof == 2
    assert build(PR).robot.joints[0].type == "prismatic"
    assert build(RRP).robot.dof == 3


@pytest.mark.parametrize("name", BUNDLED)
def test_every_bundled_problem_still_loads(name):
    assert ProblemSpec.from_file(PROBLEMS / f"{name}.yaml").id == name


# --------------------------------------------------------------------------- 1. bare numbers of degrees


def test_alpha_given_as_bare_180_is_refused_with_deg_hint():
    error = refused(edit(RR, "alpha: 0, a: l1", "alpha: 180, a: l1"), "joints[2].alpha (joint 2)",
                    "write 180deg (or pi); a bare number is read as radians")
    assert str(error) == (
        f"{SOURCE}: joints[2].alpha (joint 2): 180 is almost certainly degrees: write 180deg (or pi); a bare number is read as radians"
    )


@pytest.mark.parametrize("value, pi_form", [
    ("90", "pi/2"), ("-90", "-pi/2"), ("45", "pi/4"), ("30", "pi/6"), ("60", "pi/3"),
    ("120", "2*pi/3"), ("135", "3*pi/4"), ("270", "3*pi/2"), ("-180", "-pi"), ("'90'", "pi/2"),
])
def test_alpha_given_as_a_bare_common_angle_is_refused_with_deg_hint(value, pi_form):
    bare = value.strip("'")
    refused(edit(RR, "alpha: 0, a: l1", f"alpha: {value}, a: l1"), "joints[2].alpha (joint 2)",
            f"{bare} is almost certainly degrees: write {bare}deg (or {pi_form}); a bare number is read as radians")


def test_alpha_beyond_two_pi_is_refused_without_a_pi_form_when_there_is_no_simple_one():
    error = refused(edit(RR, "alpha: 0, a: l1", "alpha: 57.3, a: l1"), "joints[2].alpha (joint 2)",
                    "57.3 is almost certainly degrees: write 57.3deg; a bare number is read as radians")
    assert "(or" not in str(error)
    refused(edit(RR, "alpha: 0, a: l1", "alpha: 6.3, a: l1"), "joints[2].alpha (joint 2)", "write 6.3deg")


def test_prismatic_theta_given_as_bare_90_is_refused_with_deg_hint():
    refused(edit(PR, "d: d1, theta: 0", "d: d1, theta: 90"), "joints[1].theta (joint 1)",
            "90 is almost certainly degrees: write 90deg (or pi/2); a bare number is read as radians")


def test_revolute_theta_offset_in_bare_degrees_is_refused_with_deg_hint():
    refused(edit(RR, "theta: theta2}", "theta: theta2 - 90}"), "joints[2].theta (joint 2)",
            "the offset -90 is almost certainly degrees: write theta2 - 90deg (or theta2 - pi/2); "
            "a bare number is read as radians")
    refused(edit(RR, "theta: theta2}", "theta: 180 + theta2}"), "joints[2].theta (joint 2)",
            "the offset 180 is almost certainly degrees: write theta2 + 180deg (or theta2 + pi)")


def test_bare_degrees_are_refused_in_the_standard_convention_too():
    text = edit(RR, "id: rr\n", "id: rr\nconvention: standard\n")
    refused(edit(text, "alpha: 0, a: l1", "alpha: -90, a: l1"), "joints[2].alpha (joint 2)", "write -90deg (or -pi/2)")


def test_bare_degree_complaints_are_gathered_with_the_other_entry_complaints():
    text = edit(RR, "alpha: 0, a: 0", "alpha: 90, a: 0")
    text = edit(text, "theta: theta2}", "theta: theta2 + 45}")
    text = edit(text, "points: 4", "points: -4")
    error = refused(text, "joints[1].alpha (joint 1)", "write 90deg", count=3)
    paths = {format_path(c.path) for c in error.complaints}
    assert paths == {"joints[1].alpha (joint 1)", "joints[2].theta (joint 2)", "questions[1].points (question 1)"}


@pytest.mark.parametrize("alpha, theta2", [
    ("1.5708", "theta2 + 1.5708"), ("0.5", "theta2 - 0.5"), ("pi", "theta2 + pi"), ("-pi/2", "theta2 - pi/2"),
    ("90deg", "theta2 - 90deg"), ("6.28", "theta2 + 2*pi"), ("-3", "theta2 + 3"), ("2*pi", "theta2 + 540deg"),
])
def test_radians_pi_and_deg_are_accepted_as_meant(alpha, theta2):
    text = edit(RR, "alpha: 0, a: l1", f"alpha: {alpha}, a: l1")
    assert build(edit(text, "theta: theta2}", f"theta: {theta2}}}")).robot.dof == 2


def test_lengths_are_never_read_as_degrees():
    robot = build(edit(RR, "alpha: 0, a: l1, d: 0", "alpha: 0, a: 180, d: 90")).robot
    assert (robot.joints[1].a, robot.joints[1].d) == (180, 90)
    assert build(edit(PR, "d: d1, theta: 0", "d: d1 + 90, theta: 0")).robot.dof == 2


def test_a_revolute_theta_offset_with_a_parameter_is_not_judged():
    text = edit(RR, "  g: {positive: true, sample: [9, 10]}\n", "  g: {positive: true, sample: [9, 10]}\n  phi: {}\n")
    assert build(edit(text, "theta: theta2}", "theta: theta2 + 90*phi}")).robot.dof == 2


# --------------------------------------------------------------------------- 2. symbols missing from parameters:


def test_undeclared_symbol_is_refused_with_did_you_mean_when_there_is_a_parameters_section():
    text = edit(RR, "com: [l2, 0, 0]", "com: [L2, 0, 0]")
    error = refused(text, "links[2].com[1] (link 2)", "'L2' is not declared under parameters; did you mean 'l2'?", count=2)
    # the declared l2 is now unused, and said so: both complaints come together
    assert "declared but used nowhere" in str(error) and f"{SOURCE}: parameters.l2: " in str(error)


def test_undeclared_symbol_in_a_dh_entry_is_refused_at_its_path():
    text = edit(RR, "a: l1, d: 0", "a: l1, d: h2")
    refused(text, "joints[2].d (joint 2)", "'h2' is not declared under parameters; declare it there (declared: g, l1, l2, m1, m2)")


def test_undeclared_symbol_close_to_a_declared_one_gets_the_close_one_as_hint():
    text = edit(RR, "gravity: [0, -g, 0]", "gravity: [0, -grv, 0]")
    text = edit(text, "  g: {positive: true, sample: [9, 10]}\n", "  grav: {positive: true, sample: [9, 10]}\n")
    refused(text, "gravity[2]", "'grv' is not declared under parameters; did you mean 'grav'?", count=2)


def test_undeclared_symbol_is_reported_once_at_its_first_use():
    text = edit(RR, "com: [l1, 0, 0]", "com: [r1, 0, 0]")
    text = edit(text, "com: [l2, 0, 0]", "com: [l2, r1, 0]")
    error = refused(text, "links[1].com[1] (link 1)", "'r1' is not declared under parameters")
    assert len([c for c in error.complaints if "'r1'" in c.message]) == 1


def test_an_empty_parameters_section_requires_every_symbol_to_be_declared():
    text = "id: one\nparameters: {}\n" + RR.split("g: {positive: true, sample: [9, 10]}\n", 1)[1]
    error = refused(text, "joints[2].a (joint 2)", "'l1' is not declared under parameters; declare it there (none is declared)",
                    count=None)
    assert {c.message.split("'")[1] for c in error.complaints} == {"l1", "l2", "m1", "m2", "g"}


def test_undeclared_symbols_are_still_implicit_parameters_without_a_parameters_section():
    text = "id: rr\n" + RR.split("g: {positive: true, sample: [9, 10]}\n", 1)[1]
    robot = build(edit(text, "com: [l2, 0, 0]", "com: [L2, 0, 0]")).robot
    assert {p.name for p in robot.parameters} == {"g", "l1", "L2", "m1", "m2"}


def test_joint_variables_time_pi_and_degrees_need_no_declaration():
    text = textwrap.dedent(
        """\
        id: one-link
        parameters:
          b: {description: rad/s}
        joints:
          - {type: revolute, variable: theta1, alpha: pi/2, a: 0, d: 0, theta: theta1 - 90deg}
        links:
          - {mass: 1, com: [2, 0, 0], inertia: [1, 2, 2]}
        trajectory: {theta1: b*t + E*t**2}
        questions:
          - {id: w, ask: angular_velocity, link: 1, frame: 1}
        """
    )
    assert {p.name for p in build(text).robot.parameters} == {"b"}


def test_a_rate_name_is_reported_as_reserved_not_as_undeclared():
    refused(edit(RR, "mass: m1,", "mass: theta1_dot,"), "links[1].mass (link 1)", "'theta1_dot' is reserved for a joint rate",
            count=2)  # and m1, declared, is now unused


# --------------------------------------------------------------------------- 3. joint variables in constant entries


def test_prismatic_theta_using_theta3_is_refused_with_did_you_mean_revolute():
    error = refused(edit(RRP, "d: d3, theta: 0", "d: d3, theta: theta3"), "joints[3].theta (joint 3)",
                    "joint 3 is prismatic: its theta must be constant; did you mean type: revolute?",
                    "'theta3' looks like a joint variable")
    assert "not declared" not in str(error)


def test_prismatic_theta_using_q3_is_refused_even_without_a_parameters_section():
    text = edit(RRP, "parameters:\n  l1: {positive: true}\n  l2: {positive: true}\n", "")
    refused(edit(text, "d: d3, theta: 0", "d: d3, theta: q3 + 90deg"), "joints[3].theta (joint 3)",
            "joint 3 is prismatic: its theta must be constant; did you mean type: revolute?")


def test_a_revolute_row_typed_prismatic_is_refused_with_did_you_mean_revolute():
    text = edit(RRP, "{type: prismatic, variable: d3, alpha: 0, a: l2, d: d3, theta: 0}",
                "{type: prismatic, variable: theta3, alpha: 0, a: l2, d: 0, theta: theta3}")
    error = refused(text, "joints[3].theta (joint 3)",
                    "joint 3 is prismatic: its theta must be constant; did you mean type: revolute?",
                    "'theta3' is its own variable", count=2)
    assert "a prismatic joint's d must contain its variable 'theta3'" in str(error)


def test_prismatic_theta_using_another_joints_variable_is_refused():
    refused(edit(RRP, "d: d3, theta: 0", "d: d3, theta: theta2"), "joints[3].theta (joint 3)",
            "joint 3 is prismatic: its theta must be constant; did you mean type: revolute?",
            "'theta2' is joint 2's variable")


def test_revolute_d_using_another_joints_variable_is_refused_with_did_you_mean_prismatic():
    refused(edit(PR, "a: 0, d: 0, theta: theta2", "a: 0, d: d1, theta: theta2"), "joints[2].d (joint 2)",
            "joint 2 is revolute: its d must be constant; did you mean type: prismatic?", "'d1' is joint 1's variable")


def test_revolute_d_using_its_own_variable_is_refused_with_did_you_mean_prismatic():
    refused(edit(RR, "a: l1, d: 0, theta: theta2", "a: l1, d: theta2, theta: theta2"), "joints[2].d (joint 2)",
            "joint 2 is revolute: its d must be constant; did you mean type: prismatic?")


def test_revolute_a_and_alpha_using_a_joint_variable_name_are_refused():
    refused(edit(RR, "alpha: 0, a: 0, d: 0", "alpha: 0, a: q2, d: 0"), "joints[1].a (joint 1)",
            "joint 1 is revolute: its a must be constant ('q2' looks like a joint variable); only its theta moves")
    refused(edit(RR, "alpha: 0, a: l1", "alpha: theta1, a: l1"), "joints[2].alpha (joint 2)",
            "joint 2 is revolute: its alpha must be constant ('theta1' is joint 1's variable)")


def test_a_declared_parameter_named_like_a_joint_variable_is_accepted_in_a_constant_entry():
    text = edit(RRP, "  l2: {positive: true}\n", "  l2: {positive: true}\n  theta0: {}\n")
    joint = build(edit(text, "d: d3, theta: 0", "d: d3, theta: theta0")).robot.joints[2]
    assert str(joint.theta) == "theta0"


def test_a_revolute_d_named_like_a_length_is_accepted():
    # PUMA 560 style: a revolute joint's constant offset d3 (problems/puma560-arm3.yaml)
    text = edit(RR, "  l2: {positive: true}\n", "  l2: {positive: true}\n  d2: {positive: true}\n")
    assert str(build(edit(text, "a: l1, d: 0", "a: l1, d: d2")).robot.joints[1].d) == "d2"


# --------------------------------------------------------------------------- 4. check PROBLEM SUBMISSION swapped


def run(*args: str):
    return CliRunner().invoke(cli, list(args), prog_name="robograde")


def one_line_error(result) -> str:
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def test_check_with_problem_and_submission_swapped_says_so():
    problem, submission = str(PROBLEMS / "seed-q2-pr.yaml"), str(SOLUTIONS / "seed-q2-pr.yaml")
    line = one_line_error(run("check", submission, problem))
    assert line.startswith(f"Error: {submission}: <top level>: did you swap PROBLEM and SUBMISSION? ")
    assert f"{submission} looks like a submission (it has 'answers:')" in line
    assert f"{problem} looks like a problem (it has 'joints:', 'links:', 'questions:')" in line
    assert line.endswith(f"the problem comes first: robograde check {problem} {submission}")


def test_check_with_a_submission_in_both_places_says_the_problem_comes_first():
    submission = str(SOLUTIONS / "seed-q2-pr.yaml")
    line = one_line_error(run("check", submission, submission))
    assert "did you swap PROBLEM and SUBMISSION?" in line
    assert line.endswith("the problem comes first: robograde check PROBLEM SUBMISSION")


def test_check_with_a_problem_as_submission_and_a_non_problem_first_says_so(tmp_path):
    first = tmp_path / "notes.yaml"
    first.write_text("title: my answers\nM: [[1, 0], [0, 1]]\n", encoding="utf-8")
    problem = str(PROBLEMS / "seed-q2-pr.yaml")
    line = one_line_error(run("check", str(first), problem))
    assert "did you swap PROBLEM and SUBMISSION?" in line and f"{problem} looks like a problem" in line


def test_check_with_a_broken_problem_reports_its_own_errors_not_a_swap(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((PROBLEMS / "seed-q2-pr.yaml").read_text(encoding="utf-8").replace("alpha: 90deg", "alpha: 90"),
                   encoding="utf-8")
    line = one_line_error(run("check", str(bad), str(SOLUTIONS / "seed-q2-pr.yaml")))
    assert "swap" not in line and f"{bad}: joints[2].alpha (joint 2): 90 is almost certainly degrees" in line


def test_check_with_a_missing_problem_reports_the_missing_file_not_a_swap(tmp_path):
    line = one_line_error(run("check", str(tmp_path / "nope.yaml"), str(PROBLEMS / "seed-q2-pr.yaml")))
    assert "cannot read the file" in line and "swap" not in line


def test_from_file_hints_at_a_swap_only_when_given_the_submission():
    submission = SOLUTIONS / "seed-q2-pr.yaml"
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(submission)
    assert "swap" not in str(info.value)
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(submission, submission=PROBLEMS / "seed-q2-pr.yaml")
    assert len(info.value.complaints) == 1 and "did you swap PROBLEM and SUBMISSION?" in str(info.value)


# --------------------------------------------------------------------------- 5. YAML messages, with both loaders


@pytest.fixture(params=["libyaml", "python"])
def loader(request, monkeypatch):
    """Run the test with the C loader (when PyYAML has it) and with the pure-Python one."""
    if request.param == "libyaml":
        if not hasattr(yaml, "CSafeLoader"):
            pytest.skip("PyYAML without libyaml")
        monkeypatch.setattr(yamlio, "_Loader", yamlio._Loader)
        assert issubclass(yamlio._Loader, yaml.CSafeLoader)
    else:
        monkeypatch.setattr(yamlio, "_Loader", yamlio._PureLoader)
    return request.param


def yaml_error(text: str) -> str:
    with pytest.raises(SpecError) as info:
        build(text)
    assert len(info.value.complaints) == 1
    message = str(info.value)
    assert message.startswith(f"{SOURCE}: <top level>: invalid YAML: ")
    return message


@pytest.mark.parametrize("text, line, column", [
    (RR.replace("  m1: {positive: true}", "\tm1: {positive: true}"), 3, 1),
    (RR.replace("  - {mass: m2,", "\t- {mass: m2,"), 13, 1),
    (RR.replace("  l2: {positive: true}", "  \tl2: {positive: true}"), 6, 3),
])
def test_a_tab_used_for_indentation_names_its_line_and_column(loader, text, line, column):
    message = yaml_error(text)
    assert f"a tab character at line {line}, column {column}; use spaces" in message


def test_an_unclosed_bracket_points_at_the_line_where_it_opens(loader):
    text = edit(RR, "com: [l1, 0, 0], inertia: 0}", "com: [l1, 0, 0, inertia: 0}")
    message = yaml_error(text)
    assert "the '[' opened at line 12 is never closed (expected ',' or ']' here)" in message
    assert message.startswith(f"{SOURCE}: <top level>: invalid YAML: line 12, column 42: ")


def test_an_unclosed_brace_points_at_the_line_where_it_opens(loader):
    text = edit(RR, "theta: theta1}", "theta: theta1")
    message = yaml_error(text)
    assert "the '{' opened at line 9 is never closed (expected ',' or '}' here)" in message
    assert message.startswith(f"{SOURCE}: <top level>: invalid YAML: line 10, column 5: ")


def test_a_flow_error_before_the_closing_bracket_names_the_opening_without_claiming_it_is_unclosed(loader):
    message = yaml_error("id: x\nnotes: [a, b: c: d]\n")
    assert "inside the '[' opened at line 2, column 8" in message and "never closed" not in message


def test_an_unclosed_quote_points_at_where_it_opens(loader):
    assert 'the " opened at line 1, column 8 is never closed' in yaml_error('title: "Craig 6.7\nid: x\n')


def test_the_existing_line_and_column_messages_are_kept(loader):
    message = yaml_error("id: x\njoints: [1, 2\nlinks: []\n")
    assert "invalid YAML: line 3, column 6: the '[' opened at line 2 is never closed (expected ',' or ']' here)" in message


def latin1_problem(tmp_path):
    text = edit(PR, "alpha: 90deg", "alpha: 90\u00b0")
    path = tmp_path / "latin1.yaml"
    path.write_bytes(text.encode("latin-1"))
    return path, text.index("\u00b0"), text[: text.index("\u00b0")].count("\n") + 1


def test_a_problem_file_that_is_not_utf8_names_the_byte_and_its_offset(tmp_path):
    path, offset, line = latin1_problem(tmp_path)
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(path)
    message = str(info.value)
    assert message.startswith(f"{path}: <top level>: not UTF-8 (byte 0xB0 at offset {offset}) on line {line}; ")
    assert "save the file as UTF-8" in message and "degree sign" in message


def test_a_submission_file_that_is_not_utf8_names_the_byte_and_its_offset(tmp_path, seed_q2):
    path = tmp_path / "sub.yaml"
    path.write_bytes("problem: seed-q2-pr\nstudent: Jos\u00e9\nanswers: {}\n".encode("latin-1"))
    with pytest.raises(SubmissionError) as info:
        read_submissions(path, {seed_q2.id: seed_q2})
    assert str(info.value).startswith(f"{path}: <top level>: not UTF-8 (byte 0xE9 at offset 32) on line 2; ")
    assert "degree" not in str(info.value)


def test_the_cli_names_the_file_that_is_not_utf8(tmp_path):
    path, offset, _ = latin1_problem(tmp_path)
    line = one_line_error(run("solve", str(path)))
    assert line.startswith(f"Error: {path}: ") and f"(byte 0xB0 at offset {offset})" in line


# --------------------------------------------------------------------------- 6. student ids as written


def submission_text(student: str) -> str:
    return (SOLUTIONS / "seed-q2-pr.yaml").read_text(encoding="utf-8").replace(
        "student: course-reference-solution", f"student: {student}"
    )


@pytest.mark.parametrize("written, expected", [
    ("0012345", "0012345"),  # YAML 1.1: the octal number 5349
    ("1.5e3", "1.5e3"),  # a float, 1500.0
    ("1.10", "1.10"),  # 1.1
    ("12:30", "12:30"),  # base 60: 750
    ("0x1F", "0x1F"),  # 31
    ("1_000", "1_000"),  # 1000
    ("1e3", "1e3"),  # already text for PyYAML (a YAML 1.1 float needs a '.')
    ("yes", "yes"),  # true
    ("2024-01-15", "2024-01-15"),  # a date
    ("42", "42"),
    ("'0012345'", "0012345"),  # quoted: unchanged
    ('"s 01"', "s 01"),
    ("ada", "ada"),
    ("~", None),  # null: no student
])
def test_student_id_is_kept_as_written_through_read_submissions(loader, tmp_path, seed_q2, written, expected):
    path = tmp_path / "sub.yaml"
    path.write_text(submission_text(written), encoding="utf-8")
    (sub,) = read_submissions(path, {seed_q2.id: seed_q2})
    assert sub.student == expected


def test_student_ids_are_kept_as_written_in_every_document_of_a_file(loader, tmp_path, seed_q2):
    path = tmp_path / "subs.yaml"
    path.write_text(submission_text("0012345") + "---\n" + submission_text("007"), encoding="utf-8")
    assert [s.student for s in read_submissions(path, {seed_q2.id: seed_q2})] == ["0012345", "007"]


def test_check_json_reports_the_student_id_as_written(tmp_path):
    path = tmp_path / "sub.yaml"
    path.write_text(submission_text("0012345"), encoding="utf-8")
    result = run("check", str(PROBLEMS / "seed-q2-pr.yaml"), str(path), "--format", "json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["student"] == "0012345"


def test_only_plain_scalars_of_the_top_level_mapping_are_kept_as_written(loader):
    data = yamlio.load_yaml("student: 0012345\nanswers: {M: 010, V: 12}\nlist: [007]\n", source=None, error=SpecError)
    # YAML 1.1's octal (0012345 is 5349) is nobody's meaning: such a number stays the text written
    assert isinstance(data, yamlio.Document) and data == {"student": "0012345", "answers": {"M": "010", "V": 12},
                                                           "list": ["007"]}
    assert yamlio.as_written(data, "student") == "0012345"
    assert yamlio.as_written(data, "answers") == {"M": "010", "V": 12}
    assert yamlio.as_written(data, "missing") is None
    assert type(data["answers"]) is dict


def test_a_submission_mapping_built_in_python_keeps_its_values(seed_q2):
    sub = parse_submission({"student": 12, "answers": {"M": [["m1 + m2", 0], [0, "Izz2"]]}}, seed_q2)
    assert sub.student == "12"


def test_a_document_keeps_the_text_through_pickling(loader):
    data = yamlio.load_yaml("student: 0012345\n", source=None, error=SpecError)
    copy = pickle.loads(pickle.dumps(data))
    assert copy == data and yamlio.as_written(copy, "student") == "0012345"

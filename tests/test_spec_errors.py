"""Every complaint of the problem-file validator (spec.py) and the safe YAML reader (yamlio.py).

Each case starts from a valid minimal problem (a one-link revolute arm, or a
two-link one where the complaint needs two joints), breaks one thing, and
checks that :class:`SpecError` names the file, the exact YAML path and what
was expected. The positive cases at the end check what the validator must
accept.
"""

from __future__ import annotations

import copy
import datetime
import os
import resource
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any, Callable

import pytest
import sympy as sp
import yaml

from conftest import BUNDLED, PROBLEMS, ROOT
from helpers import calls_and_depth
from robograde.errors import SpecError, format_path
from robograde.spec import TIME, ProblemSpec
from robograde.yamlio import YamlLimits

SOURCE = "problems/bad.yaml"


# --------------------------------------------------------------------------- helpers


def one_link() -> dict:
    """A valid minimal problem: one revolute joint, a point mass, one question."""
    return {
        "id": "one-link",
        "joints": [{"type": "revolute", "variable": "theta1", "alpha": 0, "a": 0, "d": 0, "theta": "theta1"}],
        "links": [{"mass": "m1", "com": ["l1", 0, 0], "inertia": 0}],
        "questions": [{"id": "M", "ask": "mass_matrix", "points": 1}],
    }


def two_link() -> dict:
    """A valid planar RR arm with three questions (for frame numbers and questions[3], question 3)."""
    return {
        "id": "two-link",
        "joints": [
            {"type": "revolute", "variable": "theta1", "alpha": 0, "a": 0, "d": 0, "theta": "theta1"},
            {"type": "revolute", "variable": "theta2", "alpha": 0, "a": "l1", "d": 0, "theta": "theta2"},
        ],
        "links": [
            {"mass": "m1", "com": ["l1", 0, 0], "inertia": 0},
            {"mass": "m2", "com": ["l2", 0, 0], "inertia": 0},
        ],
        "gravity": [0, "-g", 0],
        "questions": [
            {"id": "M", "ask": "mass_matrix", "points": 1},
            {"id": "G", "ask": "gravity_terms", "points": 1},
            {"id": "T", "ask": "transform", "from": 2, "to": 0, "points": 1},
        ],
    }


def dump(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def build(data: Any, **kw) -> ProblemSpec:
    text = data if isinstance(data, str) else dump(data)
    return ProblemSpec.from_text(text, source=SOURCE, **kw)


def complaint_line(error: SpecError, path: str) -> str:
    """The line of ``str(error)`` located at ``SOURCE: path:``; fails if there is none."""
    prefix = f"{SOURCE}: {path}: "
    lines = [line.strip() for line in str(error).splitlines()]
    found = [line for line in lines if line.startswith(prefix)]
    assert found, f"no complaint at {path!r} in:\n{error}"
    return found[0]


def assert_fails(data: Any, path: str, *phrases: str, count: int | None = 1, **kw) -> SpecError:
    """Building ``data`` raises SpecError with a complaint at ``path`` containing every phrase."""
    with pytest.raises(SpecError) as info:
        build(data, **kw)
    error = info.value
    text = str(error)
    assert SOURCE in text
    line = complaint_line(error, path)
    for phrase in phrases:
        assert phrase in line, f"{phrase!r} not in {line!r}"
    if count is not None:
        assert len(error.complaints) == count, text
    # every complaint names the file
    assert all(c.source == SOURCE for c in error.complaints)
    return error


def mutate(base: Callable[[], dict], change: Callable[[dict], Any]) -> dict:
    data = copy.deepcopy(base())
    change(data)
    return data


def joint0(**changes):
    return lambda d: d["joints"][0].update(changes)


def link0(**changes):
    return lambda d: d["links"][0].update(changes)


def question0(**changes):
    return lambda d: d["questions"][0].update(changes)


def top(**changes):
    return lambda d: d.update(changes)


def drop(*keys):
    def change(d):
        target = d
        for k in keys[:-1]:
            target = target[k]
        del target[keys[-1]]

    return change


def both(*changes):
    def change(d):
        for c in changes:
            c(d)

    return change


def test_the_base_problems_are_valid():
    assert build(one_link()).id == "one-link"
    assert build(two_link()).robot.dof == 2


# --------------------------------------------------------------------------- spec.py, one case per message

CASES = [
    # _Builder.mapping: not a mapping
    ("row-not-a-mapping", one_link, lambda d: d["joints"].__setitem__(0, "theta1"),
     "joints[1] (joint 1)", ["expected a mapping (a DH row with type, variable, alpha, a, d, theta)", "got 'theta1'"]),
    ("link-not-a-mapping", one_link, lambda d: d["links"].__setitem__(0, 5),
     "links[1] (link 1)", ["expected a mapping (a link with mass, com and inertia)", "got 5"]),
    ("question-not-a-mapping", two_link, lambda d: d["questions"].__setitem__(2, "T"),
     "questions[3] (question 3)", ["expected a mapping (a question with id, ask and points)", "got 'T'"]),
    ("tool-not-a-mapping", one_link, top(tool=[0, 0, 0]),
     "tool", ["expected a mapping (the tool point)", "got [0, 0, 0]"]),
    ("parameter-attributes-not-a-mapping", one_link, top(parameters={"m1": 5}),
     "parameters.m1", ["expected a mapping (parameter attributes such as {positive: true, sample: [0.5, 2]})", "got 5"]),
    # _Builder.mapping: keys
    ("key-not-text", one_link, lambda d: d["joints"][0].update({1: 2}),
     "joints[1] (joint 1)", ["keys must be text, got 1"]),
    ("unknown-joint-key-with-hint", one_link, joint0(alhpa=1),
     "joints[1].alhpa (joint 1)", ["unknown key; did you mean 'alpha'", "(allowed: a, alpha, d, name, range, theta, type, variable)"]),
    ("unknown-link-key-with-hint", one_link, link0(inertai=0),
     "links[1].inertai (link 1)", ["unknown key; did you mean 'inertia'"]),
    ("unknown-question-key-with-hint", two_link, lambda d: d["questions"][2].update(point=1),
     "questions[3].point (question 3)", ["unknown key; did you mean 'points'"]),
    ("unknown-parameter-key-with-hint", one_link, top(parameters={"m1": {"positve": True}}),
     "parameters.m1.positve", ["unknown key; did you mean 'positive'"]),
    ("unknown-top-key-with-hint", one_link, top(joint=[]),
     "joint", ["unknown key; did you mean 'joints'"]),
    ("unknown-tool-key-with-hint", one_link, top(tool={"positon": [0, 0, 0], "position": [0, 0, 0]}),
     "tool.positon", ["unknown key; did you mean 'position'", "(allowed: position)"]),
    # _Builder.formula
    ("alpha-is-a-list", one_link, joint0(alpha=[1, 2]),
     "joints[1].alpha (joint 1)", ["expected a number, an expression or '90deg', got [1, 2]"]),
    ("a-is-true", one_link, joint0(a=True),
     "joints[1].a (joint 1)", ["expected a number or an expression, got true"]),
    ("mass-is-null", one_link, link0(mass=None),
     "links[1].mass (link 1)", ["expected a number or an expression, got nothing"]),
    ("com-entry-is-a-mapping", one_link, link0(com=["l1", {"x": 1}, 0]),
     "links[1].com[2] (link 1)", ["expected a number or an expression, got {'x': 1}"]),
    ("d-is-infinite", one_link, joint0(d=float("inf")),
     "joints[1].d (joint 1)", ["expected a finite number, got inf"]),
    ("d-is-nan", one_link, joint0(d=float("nan")),
     "joints[1].d (joint 1)", ["expected a finite number, got nan"]),
    ("a-is-a-date", one_link, joint0(a=datetime.date(2024, 1, 1)),
     "joints[1].a (joint 1)", ["expected a number or an expression: 2024-01-01 is a date or a time to YAML, not a formula"]),
    ("theta-is-binary", one_link, joint0(theta=b"\x00"),
     "joints[1].theta (joint 1)", ["line 8, column 10: the YAML tag !!binary is not allowed"]),
    ("formula-does-not-parse", one_link, joint0(a="l1 +"),
     "joints[1].a (joint 1)", ["expected a number or an expression: ", "unexpected end of the formula", "(column 5)"]),
    ("degrees-only-for-angles", one_link, joint0(a="90deg"),
     "joints[1].a (joint 1)", ["expected a number or an expression: ", "degrees are not allowed here", "radians"]),
    ("angle-does-not-parse", one_link, joint0(alpha="90 deg"),
     "joints[1].alpha (joint 1)", ["expected a number, an expression or '90deg': ", "missing operator"]),
    # _Builder.vector
    ("gravity-has-two-entries", one_link, top(gravity=[0, -9.81]),
     "gravity", ["expected the gravitational acceleration in {0}: a list of three numbers or expressions, got [0, -9.81]"]),
    ("com-is-a-name", one_link, link0(com="l1"),
     "links[1].com (link 1)", ["expected the centre of mass in frame {i}: a list of three numbers or expressions, got 'l1'"]),
    ("tool-position-missing", one_link, top(tool={}),
     "tool.position", ["expected the tool point in frame {N}: a list of three numbers or expressions, got nothing"]),
    # _Builder.frame_index
    ("from-frame-too-high", two_link, lambda d: d["questions"][2].update({"from": 3}),
     "questions[3].from (question 3)", ["expected a frame number from 0 to 2, got 3"]),
    ("link-zero", one_link, question0(ask="com_velocity", link=0, frame=0),
     "questions[1].link (question 1)", ["expected a frame number from 1 to 1, got 0"]),
    ("frame-is-true", one_link, question0(ask="jacobian", frame=True),
     "questions[1].frame (question 1)", ["expected a frame number from 0 to 1, got true"]),
    ("to-frame-negative", two_link, lambda d: d["questions"][2].update(to=-1),
     "questions[3].to (question 3)", ["expected a frame number from 0 to 2, got -1"]),
    # build: top-level fields
    ("id-not-an-identifier", one_link, top(id="bad id!"),
     "id", ["expected an identifier (letters, digits, '-', '_', '.'), got 'bad id!'"]),
    ("title-not-text", one_link, top(title=3),
     "title", ["expected text, got 3"]),
    ("description-not-text", one_link, top(description=["x"]),
     "description", ["expected text, got ['x']"]),
    ("unknown-convention", one_link, top(convention="craig"),
     "convention", ["expected 'modified' (Craig) or 'standard', got 'craig'"]),
    ("joint-variables-not-distinct", two_link, lambda d: d["joints"][1].update(variable="theta1", theta="theta1"),
     "joints", ["joint variables must be distinct, got ['theta1', 'theta1']"]),
    ("links-missing", one_link, drop("links"),
     "links", ["expected a list with one entry per joint, got nothing"]),
    ("links-count", one_link, lambda d: d["links"].append({"mass": 1, "com": [0, 0, 0], "inertia": 0}),
     "links", ["expected one link per joint (1), got 2"]),
    ("trajectory-of-unknown-variable", one_link, top(trajectory={"theta9": "b*t"}),
     "trajectory.theta9", ["not a joint variable; the joint variables are ['theta1']"]),
    ("trajectory-not-a-mapping", one_link, top(trajectory="b*t"),
     "trajectory", ["expected a mapping from joint variables to functions of t, got 'b*t'"]),
    ("trajectory-formula-does-not-parse", one_link, top(trajectory={"theta1": "b*t +"}),
     "trajectory.theta1", ["expected a number or an expression: "]),
    ("top-scoring", one_link, top(scoring="strict"),
     "scoring", ["expected one of per_entry, every_entry, all_or_nothing, got 'strict'"]),
    ("reveal-not-a-boolean", one_link, top(reveal="yes"),
     "reveal", ["expected true or false, got 'yes'"]),
    ("alias-target-unknown", one_link, top(aliases={"B": "nope"}),
     "aliases.B", ["target 'nope' is not a symbol of this problem"]),
    ("alias-is-a-symbol", one_link, top(aliases={"m1": "l1"}),
     "aliases.m1", ["'m1' is already a symbol of this problem"]),
    # joint()
    ("joint-type-unknown", one_link, joint0(type="rotary"),
     "joints[1].type (joint 1)", ["expected 'revolute', 'prismatic', 'R' or 'P', got 'rotary'"]),
    ("joint-type-missing", one_link, drop("joints", 0, "type"),
     "joints[1].type (joint 1)", ["expected 'revolute', 'prismatic', 'R' or 'P', got nothing"]),
    ("joint-variable-is-t", one_link, joint0(variable="t", theta="t"),
     "joints[1].variable (joint 1)", ["expected a symbol name such as theta1 or d1, got 't'"]),
    ("joint-variable-not-a-name", two_link, lambda d: d["joints"][1].update(variable="2x"),
     "joints[2].variable (joint 2)", ["expected a symbol name such as theta2 or d2, got '2x'"]),
    ("dh-entry-missing", one_link, drop("joints", 0, "d"),
     "joints[1].d (joint 1)", ["missing; every DH row needs alpha, a, d and theta"]),
    ("revolute-theta-without-variable", one_link, joint0(theta=0),
     "joints[1].theta (joint 1)", ["a revolute joint's theta must contain its variable 'theta1', got '0'"]),
    ("prismatic-d-without-variable", one_link, joint0(type="prismatic", variable="d1", theta=0, d="l1"),
     "joints[1].d (joint 1)", ["a prismatic joint's d must contain its variable 'd1', got 'l1'"]),
    ("variable-outside-its-entry", one_link, joint0(a="theta1"),
     "joints[1].a (joint 1)", ["the joint variable 'theta1' may appear only in theta"]),
    # link() and inertia()
    ("link-entry-missing", one_link, drop("links", 0, "inertia"),
     "links[1].inertia (link 1)", ["missing; every link needs mass, com and inertia (0 for a point mass)"]),
    ("inertia-wrong-shape", one_link, link0(inertia=[1, 2]),
     "links[1].inertia (link 1)", ["expected 0 (a point mass), three diagonal moments [Ixx, Iyy, Izz] or a symmetric 3x3 list, got [1, 2]"]),
    ("inertia-ragged", one_link, link0(inertia=[[1, 0, 0], [0, 1], [0, 0, 1]]),
     "links[1].inertia (link 1)", ["expected 0 (a point mass), three diagonal moments"]),
    ("inertia-true", one_link, link0(inertia=True),
     "links[1].inertia (link 1)", ["expected 0 (a point mass)", "got true"]),
    ("diagonal-moment-bad", one_link, link0(inertia=[1, None, 2]),
     "links[1].inertia[2] (link 1)", ["expected a number or an expression, got nothing"]),
    ("tensor-entry-bad", one_link, link0(inertia=[[1, 0, 0], [0, 1, [2]], [0, 0, 1]]),
     "links[1].inertia[2][3] (link 1)", ["expected a number or an expression, got [2]"]),
    # parameters()
    ("parameters-not-a-mapping", one_link, top(parameters=["m1"]),
     "parameters", ["expected a mapping from symbol names to attributes, got ['m1']"]),
    ("parameter-named-pi", one_link, top(parameters={"pi": {}}),
     "parameters.pi", ["expected a symbol name (letters, digits, '_'; not pi, E, t or a function name), got 'pi'"]),
    ("parameter-name-not-a-name", one_link, top(parameters={"m-1": {}}),
     "parameters.m-1", ["expected a symbol name (letters, digits, '_'; not pi, E, t or a function name), got 'm-1'"]),
    ("positive-not-a-boolean", one_link, top(parameters={"m1": {"positive": 1}}),
     "parameters.m1.positive", ["expected true or false, got 1"]),
    ("nonzero-is-not-a-parameter-attribute", one_link, top(parameters={"m1": {"nonzero": True}}),
     "parameters.m1.nonzero", ["unknown key"]),
    ("sample-reversed", one_link, top(parameters={"m1": {"sample": [2, 1]}}),
     "parameters.m1.sample", ["expected a range [low, high] with low < high, got [2, 1]"]),
    ("sample-not-numbers", one_link, top(parameters={"m1": {"sample": ["a", "b"]}}),
     "parameters.m1.sample", ["expected a range [low, high] with low < high, got ['a', 'b']"]),
    ("positive-sample-range", one_link, top(parameters={"m1": {"positive": True, "sample": [-1, 1]}}),
     "parameters.m1.sample", ["a positive parameter needs a positive range, got [-1, 1]"]),
    # aliases()
    ("aliases-not-a-mapping", one_link, top(aliases=["B"]),
     "aliases", ["expected a mapping such as {B: b}, got ['B']"]),
    ("alias-to-a-number", one_link, top(aliases={"B": 1}),
     "aliases.B", ["expected a name mapped to a symbol name, got 'B': 1"]),
    # questions()
    ("questions-missing", one_link, drop("questions"),
     "questions", ["expected a non-empty list of questions, got nothing"]),
    ("questions-empty", one_link, top(questions=[]),
     "questions", ["expected a non-empty list of questions, got []"]),
    ("question-id-missing", one_link, drop("questions", 0, "id"),
     "questions[1].id (question 1)", ["expected an identifier, got nothing"]),
    ("question-id-with-space", one_link, question0(id="a b"),
     "questions[1].id (question 1)", ["expected an identifier, got 'a b'"]),
    ("question-id-duplicate", two_link, lambda d: d["questions"][2].update(id="M"),
     "questions[3].id (question 3)", ["duplicate question id 'M'"]),
    ("ask-typo", two_link, lambda d: d["questions"][2].update(ask="transfrom"),
     "questions[3].ask (question 3)", ["expected one of mass_matrix, velocity_terms", "did you mean 'transform'", "got 'transfrom'"]),
    ("ask-missing", one_link, drop("questions", 0, "ask"),
     "questions[1].ask (question 1)", ["expected one of mass_matrix", "got nothing"]),
    ("required-key-missing", two_link, drop("questions", 2, "to"),
     "questions[3].to (question 3)", ["missing; 'transform' needs from, to"]),
    ("key-not-used", one_link, question0(frame=0),
     "questions[1].frame (question 1)", ["not used by 'mass_matrix'"]),
    ("points-negative", one_link, question0(points=-1),
     "questions[1].points (question 1)", ["expected a number of points >= 0, got -1"]),
    ("points-text", one_link, question0(points="two"),
     "questions[1].points (question 1)", ["expected a number of points >= 0, got 'two'"]),
    ("question-scoring", one_link, question0(scoring="half"),
     "questions[1].scoring (question 1)", ["expected one of per_entry, every_entry, all_or_nothing, got 'half'"]),
    ("rows-repeated", one_link, question0(ask="jacobian", frame=0, rows=[0, 0]),
     "questions[1].rows (question 1)", ["expected distinct rows named vx, vy, vz, wx, wy, wz (or numbered 0 to 5: 0-2 linear, 3-5 angular), got [0, 0]"]),
    ("rows-out-of-range", one_link, question0(ask="jacobian", frame=0, rows=[6]),
     "questions[1].rows (question 1)", ["expected distinct rows named vx", "got [6]"]),
    # robot(): names and the built robot
    ("symbol-not-a-valid-name", one_link, joint0(d="θ1"),
     "joints[1].d (joint 1)", ["'θ1' is not a valid symbol name"]),
    ("rate-name-used-as-constant", one_link, link0(mass="theta1_dot"),
     "links[1].mass (link 1)", ["'theta1_dot' is reserved for a joint rate"]),
    ("joint-variable-declared-as-parameter", one_link, top(parameters={"theta1": {}, "m1": {}, "l1": {}}),
     "parameters.theta1", ["'theta1' is a joint variable, not a constant parameter"]),
    ("time-outside-a-trajectory", one_link, link0(com=["t", 0, 0]),
     "links[1].com[1] (link 1)", ["'t' (time) may appear only in a trajectory"]),
    ("theta-not-variable-plus-offset", one_link, joint0(theta="2*theta1"),
     "joints[1].theta (joint 1)", ["expected theta1 plus a constant offset, got 2*theta1"]),
    ("theta-nonlinear", one_link, joint0(theta="sin(theta1)"),
     "joints[1].theta (joint 1)", ["expected theta1 plus a constant offset, got sin(theta1)"]),
    ("prismatic-d-squared", one_link, joint0(type="P", variable="d1", theta=0, d="d1**2"),
     "joints[1].d (joint 1)", ["expected d1 plus a constant offset, got d1**2"]),
    ("inertia-not-symmetric", one_link, link0(inertia=[[1, 2, 0], [0, 1, 0], [0, 0, 1]]),
     "links[1].inertia (link 1)", ["an inertia tensor must be symmetric"]),
    ("trajectory-of-joint-variables", two_link, top(trajectory={"theta1": "theta2*t"}),
     "trajectory.theta1", ["may appear only in joint 2's DH row"]),
]


@pytest.mark.parametrize("base, change, path, phrases", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_complaint(base, change, path, phrases):
    assert_fails(mutate(base, change), path, *phrases)


def test_top_level_not_a_mapping():
    error = assert_fails("- 1\n- 2\n", "<top level>", "expected a mapping (a problem), got [1, 2]")
    assert str(error) == f"{SOURCE}: <top level>: expected a mapping (a problem), got [1, 2]"


def test_unknown_key_without_a_hint():
    error = assert_fails(mutate(one_link, top(colour="red")), "colour", "unknown key (allowed: aliases, convention,")
    assert "did you mean" not in str(error)


def test_ask_without_a_hint():
    error = assert_fails(mutate(one_link, question0(ask="banana")), "questions[1].ask (question 1)", "expected one of", "got 'banana'")
    assert "did you mean" not in str(error)


def test_no_joints_also_mismatches_the_links():
    error = assert_fails(mutate(one_link, top(joints=[])), "joints", "expected a non-empty list of DH rows, got []", count=2)
    assert "expected one link per joint (0), got 1" in complaint_line(error, "links")


def test_question_lookup_names_the_known_ids():
    spec = build(two_link())
    with pytest.raises(SpecError) as info:
        spec.question("X")
    assert str(info.value) == f"{SOURCE}: questions: no question 'X'; this problem has: M, G, T"


def test_str_of_one_complaint_is_one_line():
    with pytest.raises(SpecError) as info:
        build(mutate(one_link, joint0(alpha=[1, 2])))
    assert str(info.value) == f"{SOURCE}: joints[1].alpha (joint 1): expected a number, an expression or '90deg', got [1, 2]"


def test_source_defaults_to_no_prefix_and_id_to_the_file_stem():
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_text(dump(mutate(one_link, joint0(alpha=[1, 2]))))
    assert str(info.value).startswith("joints[1].alpha (joint 1): ")
    assert build(mutate(one_link, drop("id"))).id == "bad"


# --------------------------------------------------------------------------- all complaints together


def test_several_errors_are_reported_together():
    data = mutate(
        two_link,
        both(
            joint0(alpha=[1, 2], alhpa=0),
            lambda d: d["links"][1].pop("mass"),
            lambda d: d["questions"][2].update(ask="transfrom"),
            question0(points=-1),
            top(convention="craig"),
        ),
    )
    with pytest.raises(SpecError) as info:
        build(data)
    error = info.value
    text = str(error)
    assert len(error.complaints) == 6, text
    assert text.splitlines()[0] == "6 errors:"
    assert len(text.splitlines()) == 7
    for path in ("convention", "joints[1].alhpa (joint 1)", "joints[1].alpha (joint 1)", "links[2].mass (link 2)", "questions[1].points (question 1)", "questions[3].ask (question 3)"):
        complaint_line(error, path)
    assert "did you mean 'alpha'" in complaint_line(error, "joints[1].alhpa (joint 1)")
    assert "did you mean 'transform'" in complaint_line(error, "questions[3].ask (question 3)")
    assert all(line.startswith(f"  {SOURCE}: ") for line in text.splitlines()[1:])


def test_several_name_errors_are_reported_together():
    data = mutate(one_link, both(link0(mass="theta1_dot", com=["t", 0, 0]), top(parameters={"theta1": {}})))
    with pytest.raises(SpecError) as info:
        build(data)
    assert {format_path(c.path) for c in info.value.complaints} == {"links[1].mass (link 1)", "links[1].com[1] (link 1)", "parameters.theta1"}


def test_complaints_come_in_the_documented_rounds():
    """docs/problem-format.md: structure and entries first, then symbols, then the built robot, then aliases."""
    asymmetric = [[1, 2, 0], [0, 1, 0], [0, 0, 1]]
    data = mutate(one_link, both(joint0(alhpa=0), link0(mass="theta1_dot", inertia=asymmetric), top(aliases={"B": "nope"})))
    rounds = []
    fixes = [
        lambda d: d["joints"][0].pop("alhpa"),
        link0(mass="m1"),
        link0(inertia=0),
        top(aliases={"B": "m1"}),
    ]
    for fix in fixes:
        with pytest.raises(SpecError) as info:
            build(data)
        rounds.append({format_path(c.path) for c in info.value.complaints})
        fix(data)
    assert rounds == [{"joints[1].alhpa (joint 1)"}, {"links[1].mass (link 1)"}, {"links[1].inertia (link 1)"}, {"aliases.B"}]
    assert dict(build(data).aliases) == {"B": "m1"}


def test_time_in_a_dh_entry_is_refused_even_with_a_trajectory():
    data = mutate(one_link, both(joint0(a="t"), top(trajectory={"theta1": "b*t"})))
    assert_fails(data, "joints[1].a (joint 1)", "'t' (time) may appear only in a trajectory")


# --------------------------------------------------------------------------- yamlio.py: files and YAML


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(path)
    assert str(info.value) == f"{path}: <top level>: cannot read the file: No such file or directory"


def test_directory_instead_of_a_file(tmp_path):
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(tmp_path)
    assert str(info.value).startswith(f"{tmp_path}: <top level>: cannot read the file: ")


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(dump(one_link()).replace("one-link", "caf\u00e9").encode("latin-1"))
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(path)
    text = str(info.value)
    assert text == f"{path}: <top level>: not UTF-8 (byte 0xE9 at offset 7) on line 1; save the file as UTF-8"


def test_file_too_large(tmp_path):
    path = tmp_path / "big.yaml"
    text = dump(one_link())
    path.write_text(text, encoding="utf-8")
    size = len(text.encode())
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(path, limits=YamlLimits(max_bytes=100))
    assert str(info.value) == f"{path}: <top level>: file is {size:,} bytes; the limit is 100"
    assert ProblemSpec.from_file(path, limits=YamlLimits(max_bytes=size)).id == "one-link"


def test_text_too_large():
    with pytest.raises(SpecError) as info:
        build(one_link(), limits=YamlLimits(max_bytes=50))
    assert str(info.value) == f"{SOURCE}: <top level>: text is larger than 50 bytes"


def test_invalid_yaml_has_line_and_column():
    text = "id: x\njoints: [1, 2\nlinks: []\n"
    error = assert_fails(text, "<top level>", "invalid YAML: line 3, column 6: ")
    assert "expected ',' or ']'" in str(error)


def test_invalid_yaml_mapping_value():
    assert_fails("id: a: b\n", "<top level>", "invalid YAML: line 1, column 6: mapping values are not allowed in this context")


def test_python_tag_is_refused_and_never_run(tmp_path):
    marker = tmp_path / "ran"
    text = f'!!python/object/apply:os.system ["touch {marker}"]\n'
    assert_fails(text, "<top level>", "invalid YAML: line 1, column 1: YAML tags such as !!python/... are not allowed")
    assert not marker.exists()


def test_python_tag_inside_a_value_is_refused(tmp_path):
    marker = tmp_path / "ran"
    head = dump(one_link())
    text = head + f'title: !!python/object/apply:os.system ["touch {marker}"]\n'
    line = head.count("\n") + 1
    assert_fails(text, "title", f"invalid YAML: line {line}, column 8: YAML tags such as !!python/... are not allowed")
    assert not marker.exists()


def test_python_tag_in_a_file(tmp_path):
    path = tmp_path / "evil.yaml"
    path.write_text("!!python/name:os.system\n", encoding="utf-8")
    with pytest.raises(SpecError) as info:
        ProblemSpec.from_file(path)
    assert str(info.value) == f"{path}: <top level>: invalid YAML: line 1, column 1: YAML tags such as !!python/... are not allowed"


def test_unknown_local_tag_is_refused():
    head = dump(one_link())
    assert_fails(head + "title: !foo x\n", "title", f"invalid YAML: line {head.count(chr(10)) + 1}, column 8: the YAML tag !foo")


def _laughs(width: int, depth: int, indent: str = "") -> list[str]:
    lines = [f'{indent}lol0: &lol0 "lol"']
    for k in range(1, depth + 1):
        lines.append(f"{indent}lol{k}: &lol{k} [" + ", ".join([f"*lol{k - 1}"] * width) + "]")
    return lines


def test_alias_bomb_is_refused_in_work_linear_in_the_file():
    # 12 references on each of 9 levels: 12**9 (5e9) "lol"s if expanded
    text = "\n".join(["notes:", *_laughs(12, 9, "  "), "title: *lol9"]) + "\n" + dump(one_link())
    # work counted in calls: at most 100 a character of the file, plus 5,000 (reading it, refusing it
    # and checking the complaint take 2,100 with libyaml's loader, 23,000 with PyYAML's pure-Python
    # one). Sizing each shared node once is linear in the file; a check that walked the expanded
    # document would make at least a call per value: 200,000 to reach the limit, 5e9 to the end.
    bound = 100 * len(text) + 5_000  # 118,600 for these 1,136 characters
    work = calls_and_depth(assert_fails, text, "<top level>", "the YAML expands to more than 200,000 values",
                           max_calls=bound)
    assert work.calls <= bound, (work.calls, bound)
    assert len(work.outcome.complaints) == 1


def test_alias_limit_is_configurable():
    text = "\n".join(["notes:", *_laughs(3, 3, "  ")]) + "\n" + dump(one_link())
    assert build(text).id == "one-link"  # 9 aliases: within the default limit
    assert_fails(text, "<top level>", "more than 5 YAML aliases", limits=YamlLimits(max_aliases=5))


_BOMB_SCRIPT = textwrap.dedent(
    """
    import sys
    from robograde.errors import SpecError
    from robograde.spec import ProblemSpec
    text = sys.stdin.read()
    try:
        ProblemSpec.from_text(text, source="problems/bomb.yaml")
    except SpecError as exc:
        print("SpecError:", str(exc)[:300])
    else:
        print("accepted")
    """
)


def _limit_memory():  # pragma: no cover (runs in the child)
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))


def test_classic_billion_laughs_used_in_a_value_is_refused_quickly():
    # the textbook bomb: 10 references on each of 9 levels, 10**9 "lol"s if expanded
    text = "\n".join(["notes:", *_laughs(10, 9, "  "), "title: *lol9"]) + "\n" + dump(one_link())
    env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"), OPENBLAS_NUM_THREADS="1")
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _BOMB_SCRIPT], input=text, capture_output=True, text=True,
            timeout=60, env=env, preexec_fn=_limit_memory,  # a hang guard only: the work is bounded in test_spec_errors
        )
    except subprocess.TimeoutExpired:
        pytest.fail("validation of a 1 KB alias bomb did not finish within 60 s (hung)")
    assert proc.returncode == 0, proc.stderr[-500:]
    assert proc.stdout.startswith("SpecError: problems/bomb.yaml: ")


def test_nesting_too_deep():
    text = dump(one_link()) + "notes: " + "[" * 100 + "]" * 100 + "\n"
    # refused by our depth limit, or by libyaml's own nesting limit where the parser has one
    error = assert_fails(text, "<top level>", "nest")
    assert "64 levels" in str(error) or "maximum nesting depth" in str(error)
    assert_fails(
        dump(one_link()) + "notes: [[[[[]]]]]\n", "<top level>", "YAML nested more than 4 levels deep",
        limits=YamlLimits(max_depth=4),
    )


def test_nesting_beyond_python_recursion():
    text = "notes: " + "[" * 5000 + "]" * 5000 + "\n"
    # refused by our depth limit, or by libyaml's own nesting limit where the parser has one
    error = assert_fails(text, "<top level>", "nest")
    assert "64 levels" in str(error) or "maximum nesting depth" in str(error)
    with pytest.raises(SpecError):  # even with the depth limit lifted: a clean error, never a RecursionError
        build(text, limits=YamlLimits(max_depth=10**6))


def test_too_many_nodes():
    assert_fails(dump(one_link()), "<top level>", "the YAML expands to more than 10 values; the file is too large",
                 limits=YamlLimits(max_nodes=10))


def test_empty_text():
    assert_fails("", "<top level>", "expected one YAML document, found no YAML document")
    assert_fails("# only a comment\n", "<top level>", "expected one YAML document, found no YAML document")


def test_two_documents():
    text = dump(one_link()) + "---\n" + dump(one_link())
    assert_fails(text, "<top level>", "expected one YAML document, found 2 YAML documents")


def test_too_many_documents():
    text = "---\na: 1\n---\nb: 2\n---\nc: 3\n"
    assert_fails(text, "<top level>", "more YAML documents than the limit of 2", limits=YamlLimits(max_documents=2))


def test_empty_document_is_not_a_problem():
    assert_fails("---\n...\n", "<top level>", "expected a mapping (a problem), got nothing")


def test_control_character_is_a_located_error():
    assert_fails(dump(one_link()).replace("one-link", "one-link\x07"), "<top level>", "invalid YAML")


# --------------------------------------------------------------------------- what must be accepted


def test_degrees_and_pi():
    data = mutate(
        two_link,
        both(joint0(alpha="90deg"), lambda d: d["joints"][1].update(alpha="-90deg"), lambda d: d["joints"][0].update(a="pi/2")),
    )
    robot = build(data).robot
    assert robot.joints[0].alpha == sp.pi / 2
    assert robot.joints[1].alpha == -sp.pi / 2
    assert robot.joints[0].a == sp.pi / 2
    assert build(mutate(one_link, joint0(alpha="pi/2"))).robot.joints[0].alpha == sp.pi / 2
    assert build(mutate(one_link, joint0(alpha="45deg + 45deg"))).robot.joints[0].alpha == sp.pi / 2


def test_theta_with_an_offset_in_degrees():
    data = mutate(two_link, lambda d: d["joints"][1].update(theta="theta2 - 90deg"))
    joint = build(data).robot.joints[1]
    assert sp.simplify(joint.theta - (joint.q - sp.pi / 2)) == 0
    data = mutate(two_link, lambda d: d["joints"][1].update(theta="theta2 + pi/2"))
    joint = build(data).robot.joints[1]
    assert sp.simplify(joint.theta - (joint.q + sp.pi / 2)) == 0


def test_three_joints_with_theta3_offset():
    data = mutate(
        two_link,
        lambda d: (
            d["joints"].append({"type": "revolute", "variable": "theta3", "alpha": "-90deg", "a": "l2", "d": 0,
                                "theta": "theta3 - 90deg"}),
            d["links"].append({"mass": "m3", "com": [0, 0, 0], "inertia": 0}),
        ),
    )
    joint = build(data).robot.joints[2]
    assert joint.index == 3 and joint.variable == "theta3"
    assert sp.simplify(joint.theta - joint.q + sp.pi / 2) == 0


@pytest.mark.parametrize("spelling, kind", [("R", "revolute"), ("r", "revolute"), ("Revolute", "revolute"),
                                            ("P", "prismatic"), ("p", "prismatic"), ("prismatic", "prismatic")])
def test_joint_type_spellings(spelling, kind):
    if kind == "revolute":
        data = mutate(one_link, joint0(type=spelling))
    else:
        data = mutate(one_link, joint0(type=spelling, variable="d1", d="d1 + 0.1", theta="90deg"))
    joint = build(data).robot.joints[0]
    assert joint.type == kind
    assert joint.is_revolute is (kind == "revolute")
    if kind == "prismatic":
        assert joint.theta == sp.pi / 2
        assert sp.diff(joint.d, joint.q) == 1


def test_inertia_forms():
    ixx, iyy, izz, ixy = sp.symbols("Ixx1 Iyy1 Izz1 Ixy1", real=True)
    point = build(mutate(one_link, link0(inertia=0))).robot.links[0].inertia
    assert point == sp.zeros(3, 3)
    assert build(mutate(one_link, link0(inertia=0.0))).robot.links[0].inertia == sp.zeros(3, 3)
    diag = build(mutate(one_link, link0(inertia=["Ixx1", "Iyy1", "Izz1"]))).robot.links[0].inertia
    assert diag == sp.diag(ixx, iyy, izz)
    full = build(
        mutate(one_link, link0(inertia=[["Ixx1", "-Ixy1", 0], ["-Ixy1", "Iyy1", 0], [0, 0, "Izz1"]]))
    ).robot.links[0].inertia
    assert full == sp.Matrix([[ixx, -ixy, 0], [-ixy, iyy, 0], [0, 0, izz]])
    numbers = build(mutate(one_link, link0(inertia=[1, 2, 2]))).robot.links[0].inertia
    assert numbers == sp.diag(1, 2, 2)


def test_standard_convention():
    spec = build(mutate(two_link, top(convention="standard")))
    assert spec.robot.convention == "standard"
    assert build(two_link()).robot.convention == "modified"


def test_undeclared_parameters_are_picked_up():
    # without a parameters: section every symbol is an implicit parameter
    assert {p.name for p in build(two_link()).robot.parameters} == {"g", "l1", "l2", "m1", "m2"}
    # with one, every symbol is declared there; {} (or nothing) declares a real parameter without attributes
    declared = {"m1": {"positive": True, "sample": [1, 3]}, "m2": {}, "l1": {}, "l2": None, "g": {}}
    robot = build(mutate(two_link, top(parameters=declared))).robot
    params = {p.name: p for p in robot.parameters}
    assert set(params) == {"g", "l1", "l2", "m1", "m2"}
    assert params["m1"].positive and params["m1"].symbol.is_positive
    assert params["m1"].sample_range() == (1.0, 3.0)
    assert not params["l2"].positive and params["l2"].symbol.is_real
    assert params["l2"].sample_range() == (-2.0, 2.0)
    assert set(robot.symbols()) == {"g", "l1", "l2", "m1", "m2", "theta1", "theta2", "theta1_dot", "theta2_dot",
                                    "theta1_ddot", "theta2_ddot"}


def test_parameter_without_attributes_and_description():
    robot = build(mutate(one_link, top(parameters={"m1": None, "l1": {"description": "length"}}))).robot
    params = {p.name: p for p in robot.parameters}
    assert params["l1"].description == "length"
    assert not params["m1"].positive


def test_tool():
    robot = build(mutate(one_link, top(tool={"position": ["l1", 0, "0.1"]}))).robot
    assert robot.tool[0] == sp.Symbol("l1", real=True)
    assert robot.tool[2] == sp.Rational(1, 10)
    assert build(one_link()).robot.tool == (0, 0, 0)


def test_trajectory():
    spec = build(mutate(one_link, top(trajectory={"theta1": "b*t + c*t**2"})))
    robot = spec.robot
    b, c = sp.Symbol("b", real=True), sp.Symbol("c", real=True)
    assert dict(robot.trajectory) == {"theta1": b * TIME + c * TIME**2}
    assert robot.symbols()["t"] is TIME
    sub = robot.trajectory_substitution()
    assert sub[robot.joints[0].qdd] == 2 * c


def test_aliases():
    spec = build(mutate(one_link, top(aliases={"M1": "m1", "L": "l1"})))
    assert dict(spec.aliases) == {"M1": "m1", "L": "l1"}


def test_question_fields():
    data = mutate(
        two_link,
        top(questions=[
            {"id": 1, "ask": "jacobian", "frame": 0, "rows": [0, 1], "points": 2.5, "scoring": "all_or_nothing",
             "title": "J"},
            {"id": "v", "ask": "com_velocity", "link": 2, "frame": 0},
            {"id": "T", "ask": "transform", "from": 2, "to": 0, "prompt": "0T2"},
        ], scoring="all_or_nothing", reveal=False),
    )
    spec = build(data)
    q1, qv, qt = spec.questions
    assert (q1.id, q1.rows, q1.points, q1.scoring, q1.title, q1.frame) == ("1", (0, 1), 2.5, "all_or_nothing", "J", 0)
    assert (qv.link, qv.frame, qv.points, qv.scoring) == (2, 0, 1.0, "all_or_nothing")
    assert (qt.from_frame, qt.to_frame, qt.title) == (2, 0, "0T2")
    assert spec.reveal is False


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_problems_are_valid(name):
    spec = ProblemSpec.from_file(PROBLEMS / f"{name}.yaml")
    assert spec.id == name
    assert spec.source == str(PROBLEMS / f"{name}.yaml")
    assert len(spec.digest) == 64

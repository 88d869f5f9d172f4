"""Per-student variants (``vary:``) and numeric questions (``at:``).

The expected variants are computed here from the HMAC definition of docs/authoring.md,
independently of robograde.variants, and the expected answers and numbers are Craig's
Example 6.7 closed forms worked out by hand for those values.
"""

from __future__ import annotations

import csv
import hashlib
import hmac
import json
import math
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest
import sympy as sp
import yaml
from click.testing import CliRunner

from class_factory import craig_student, varied_craig_problem
from conftest import PROBLEMS, ROOT
from robograde.commands import cli
from robograde.errors import SpecError
from robograde.grade import check_file
from robograde.gradebook import grade_and_report
from robograde.reference import ProblemReference
from robograde.engine import reference
from robograde.spec import ProblemSpec
from robograde.variants import load_secret, variant

SECRET = b"robotics-2026-course-secret-do-not-share"
CRAIG_ID = "craig-6.7-planar-rr"

#: Computed by hand from the definition (see test_the_variant_is_the_hmac_draw_of_the_definition):
#: ada gets l1 = 0.5 + 10 * 0.05 = 1.0 and l2 = 0.5 + 6 * 0.05 = 0.8; bob gets l1 = l2 = 0.5.
ADA = {"l1": "1", "l2": "0.8"}
BOB = {"l1": "0.5", "l2": "0.5"}

#: Craig 6.7 for ada's l1 = 1, l2 = 0.8 (M11 = l2^2 m2 + 2 l1 l2 m2 c2 + l1^2 (m1 + m2), ...), by hand.
ADA_M = [["0.64*m2 + 1.6*m2*c2 + m1 + m2", "0.64*m2 + 0.8*m2*c2"], ["0.64*m2 + 0.8*m2*c2", "0.64*m2"]]
ADA_G = ["0.8*m2*g*c12 + (m1 + m2)*g*c1", "0.8*m2*g*c12"]


def run(*args, env=None):
    return CliRunner().invoke(cli, list(args), prog_name="robograde", env=env)


@pytest.fixture
def varied(tmp_path) -> Path:
    return varied_craig_problem(tmp_path / "craig-varied.yaml")


@pytest.fixture
def secret_file(tmp_path) -> Path:
    path = tmp_path / "course-secret"
    path.write_bytes(SECRET + b"\n")
    return path


@pytest.fixture(autouse=True)
def no_secret_in_environment(monkeypatch):
    monkeypatch.delenv("ROBOGRADE_SECRET", raising=False)


def expected_index(secret: bytes, problem: str, student: str, name: str, count: int) -> int:
    """The draw of docs/authoring.md, written out again here (the id in NFC, case-folded, its white
    space runs as one space and none around it)."""
    student = " ".join(unicodedata.normalize("NFC", student).casefold().split())
    message = b"robograde-variant/1" + b"\x00" + problem.encode() + b"\x00" + student.encode() + b"\x00" + name.encode()
    return int.from_bytes(hmac.new(secret, message, hashlib.sha256).digest()[:8], "big") % count


def submission(tmp_path: Path, answers: dict, student: str | None = None, name: str = "answers.yaml") -> Path:
    doc = {"problem": CRAIG_ID, "answers": answers}
    if student is not None:
        doc["student"] = student
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


# --------------------------------------------------------------------------- the draw


def test_the_variant_is_the_hmac_draw_of_the_definition(varied):
    spec = ProblemSpec.from_file(varied)
    for student, expected in (("ada", ADA), ("bob", BOB)):
        v = variant(spec, SECRET, student)
        for name, value in v.values:
            k = expected_index(SECRET, CRAIG_ID, student, name, 21)
            assert math.isclose(float(value), 0.5 + 0.05 * k)
        assert dict(v.shown) == expected


def test_two_students_get_different_numbers_and_one_student_always_the_same(varied):
    spec = ProblemSpec.from_file(varied)
    assert variant(spec, SECRET, "ada").values != variant(spec, SECRET, "bob").values
    assert variant(spec, SECRET, "ada").text == variant(ProblemSpec.from_file(varied), SECRET, "ada").text
    labels = {variant(spec, SECRET, f"s{k:03d}").label for k in range(60)}
    assert len(labels) > 40  # 441 versions: 60 students rarely share one


def test_the_same_variant_in_another_process(varied, secret_file):
    """Another interpreter (another hash seed) draws the same numbers."""
    outs = []
    for seed in ("0", "12345"):
        proc = subprocess.run(
            [sys.executable, "-m", "robograde", "variant", str(varied), "--student", "ada", "--secret-file", str(secret_file)],
            capture_output=True, text=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT / "cli"), "PYTHONHASHSEED": seed, "PATH": "/usr/bin:/bin"},
        )
        assert proc.returncode == 0, proc.stderr
        outs.append(proc.stdout)
    assert outs[0] == outs[1]
    assert "# varied parameters: l1 = 1, l2 = 0.8" in outs[0]


def test_the_secret_comes_from_the_environment_too(varied, monkeypatch):
    monkeypatch.setenv("ROBOGRADE_SECRET", SECRET.decode())
    assert load_secret() == SECRET
    assert dict(variant(ProblemSpec.from_file(varied), load_secret(), "ada").shown) == ADA


@pytest.mark.parametrize("args", [
    ("variant", "{p}", "--student", "ada"),
    ("solve", "{p}", "--student", "ada"),
    ("template", "{p}", "--student", "ada"),
])
def test_a_varied_problem_is_refused_without_a_secret(varied, args):
    result = run(*[a.format(p=varied) for a in args])
    assert result.exit_code == 2
    assert "parameters.l1.vary: l1, l2 vary per student" in result.stderr
    assert "--secret-file FILE" in result.stderr and "ROBOGRADE_SECRET" in result.stderr


def test_check_and_grade_refuse_a_varied_problem_without_a_secret(varied, tmp_path):
    sub = submission(tmp_path, {"M": ADA_M}, student="ada")
    result = run("check", str(varied), str(sub))
    assert result.exit_code == 2 and "vary per student" in result.stderr
    (tmp_path / "class" / "ada").mkdir(parents=True)
    result = run("grade", str(varied), "--submissions", str(tmp_path / "class"), "--out", str(tmp_path / "out"))
    assert result.exit_code == 2 and "vary per student" in result.stderr
    assert not (tmp_path / "out").exists()  # refused before anything is written


def test_a_short_secret_is_refused(varied, tmp_path):
    short = tmp_path / "short"
    short.write_text("hunter2\n")
    result = run("variant", str(varied), "--student", "ada", "--secret-file", str(short))
    assert result.exit_code == 2
    assert "the course secret is 7 characters long; use at least 16" in result.stderr


# --------------------------------------------------------------------------- the student's problem file


def test_the_variant_file_is_a_valid_problem_with_the_values_in_its_header(varied, secret_file, tmp_path):
    out = tmp_path / "ada.yaml"
    result = run("variant", str(varied), "--student", "ada", "--secret-file", str(secret_file), "-o", str(out))
    assert result.exit_code == 0, result.stderr
    text = out.read_text()
    assert text.splitlines()[:2] == [f"# robograde: problem {CRAIG_ID}, the version of student ada",
                                     "# varied parameters: l1 = 1, l2 = 0.8"]
    spec = ProblemSpec.from_file(out)  # a problem in its own right
    assert spec.id == CRAIG_ID and not spec.variation
    assert "l1" not in spec.robot.symbols() and "l2" not in spec.robot.symbols()
    data = yaml.safe_load(text)
    assert data["joints"][1]["a"] == 1 and data["links"][1]["com"] == [0.8, 0, 0] and data["tool"]["position"][0] == 0.8
    # its key is Craig's M with l1 = 1 and l2 = 0.8
    solved = run("solve", str(out), "-q", "M", "-f", "json")
    assert solved.exit_code == 0
    m22 = json.loads(solved.stdout)["answers"]["M"][1][1]
    assert m22.replace(" ", "") in ("16*m2/25", "0.64*m2")


def test_the_variant_file_leaves_out_tests_and_feedback_rules(tmp_path, secret_file):
    data = yaml.safe_load(varied_craig_problem(tmp_path / "v.yaml").read_text())
    data["questions"][2]["feedback"] = [{"when": {"mistake": "gravity_sign"}, "say": "Check g."}]
    data["tests"] = [{"name": "key M", "answers": {"M": [["0", "0"], ["0", "0"]]}, "score": 0}]
    path = tmp_path / "with-tests.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    result = run("variant", str(path), "--student", "ada", "--secret-file", str(secret_file))
    assert result.exit_code == 0, result.stderr
    assert "tests:" not in result.stdout and "feedback:" not in result.stdout and "Check g." not in result.stdout


def test_a_problem_that_does_not_vary_is_written_unchanged(tmp_path):
    result = run("variant", str(PROBLEMS / "seed-q2-pr.yaml"), "--student", "ada")
    assert result.exit_code == 0
    assert "# nothing in this problem varies per student" in result.stdout
    assert ProblemSpec.from_text(result.stdout).questions == ProblemSpec.from_file(PROBLEMS / "seed-q2-pr.yaml").questions


def test_template_and_solve_of_a_student(varied, secret_file):
    result = run("template", str(varied), "--student", "ada", "--secret-file", str(secret_file))
    assert result.exit_code == 0
    assert "# The version of student ada: l1=1 l2=0.8" in result.stdout
    assert 'student: "ada"' in result.stdout
    symbols = next(line for line in result.stdout.splitlines() if line.startswith("# Symbols:"))
    assert "l1" not in symbols.split(": ")[1].split(", ")
    solved = run("solve", str(varied), "-q", "G", "--student", "ada", "--secret-file", str(secret_file), "-f", "json")
    assert "the version of student ada: l1=1 l2=0.8" in solved.stderr
    g2 = sp.sympify(json.loads(solved.stdout)["answers"]["G"][1][0])  # trusted: robograde's own output
    g, m2, theta1, theta2 = sp.symbols("g m2 theta1 theta2")
    assert sp.simplify(g2 - sp.Rational(4, 5) * m2 * g * sp.cos(theta1 + theta2)) == 0


def test_a_students_yaml_key_is_their_complete_submission(varied, secret_file, tmp_path):
    """keys.md: the YAML key is a complete submission; of a student's version, with their student: key."""
    key = tmp_path / "ada-key.yaml"
    solved = run("solve", str(varied), "--format", "yaml", "--student", "ada", "--secret-file", str(secret_file))
    assert solved.exit_code == 0
    key.write_text(solved.stdout, encoding="utf-8")
    assert yaml.safe_load(solved.stdout)["student"] == "ada"
    checked = run("check", str(varied), str(key), "--secret-file", str(secret_file), "--no-cache")
    assert checked.exit_code == 0, checked.output
    assert "the version of student ada: l1=1 l2=0.8" in checked.output


def test_without_a_student_solve_gives_the_key_in_symbols(varied):
    result = run("solve", str(varied), "-q", "G", "-f", "json")
    assert result.exit_code == 0
    assert "l2" in json.loads(result.stdout)["answers"]["G"][1][0]
    assert "l1, l2 vary per student" in result.stderr


def test_a_solve_that_fails_says_only_its_error(varied):
    """The note about the key being in symbols is about a key: with no key printed, only the error is said."""
    data = yaml.safe_load(varied.read_text(encoding="utf-8"))
    data["questions"].append({"id": "G_at", "ask": "gravity_terms", "at": {"theta1": 0, "theta2": 0, "g": 9.81}})
    broken = varied.with_name("broken.yaml")
    broken.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    result = run("solve", str(broken))
    assert result.exit_code == 2
    assert "which have no value there" in result.stderr
    assert "vary per student" not in result.stderr


# --------------------------------------------------------------------------- grading a student's version


def test_the_same_correct_answer_is_correct_for_its_student_and_incorrect_for_another(varied, tmp_path):
    spec = ProblemSpec.from_file(varied)
    sub = submission(tmp_path, {"M": ADA_M, "G": ADA_G})
    ada = check_file(spec, sub, student="ada", secret=SECRET)
    assert [r.verdict.status for r in ada.results[:3:2]] == ["correct", "correct"]
    assert ada.results[0].score == 4 and ada.results[2].score == 3
    bob = check_file(spec, sub, student="bob", secret=SECRET)
    # bob's l1 = l2 = 0.5: every entry of M and G differs (M22 = 0.25 m2, not 0.64 m2, ...)
    assert [r.verdict.status for r in bob.results[:3:2]] == ["incorrect", "incorrect"]
    assert bob.results[0].score == 0 and bob.results[2].score == 0


def test_the_students_own_reference_equals_a_fresh_derivation(varied):
    """The version's key is the problem's with the numbers substituted: the same as deriving it anew."""
    spec = ProblemSpec.from_file(varied)
    v = variant(spec, SECRET, "ada")
    ref = ProblemReference(spec).specialise(v.problem, v.values)
    for q in v.problem.questions:
        fresh = reference(v.problem.robot, q)
        point = {s: sp.Rational(3 + k, 10) for k, s in enumerate(sorted(fresh.free_symbols | ref.question(q.id).exact.free_symbols, key=str))}
        diff = (ref.question(q.id).exact - fresh).xreplace(point).evalf(30)
        assert all(abs(complex(x)) < 1e-20 for x in diff), q.id


def test_check_uses_the_submissions_student_key_and_says_which_version(varied, secret_file, tmp_path):
    sub = submission(tmp_path, {"M": ADA_M}, student="ada")
    result = run("check", str(varied), str(sub), "--secret-file", str(secret_file))
    assert "the version of student ada: l1=1 l2=0.8" in result.stdout
    assert "✔ M: mass matrix M(q): correct" in result.stdout
    as_bob = run("check", str(varied), str(sub), "--secret-file", str(secret_file), "--student", "bob", "-f", "json")
    data = json.loads(as_bob.stdout)
    assert data["variant"]["student"] == "bob" and data["variant"]["values"] == BOB
    assert data["questions"][0]["verdict"] != "correct"


def test_check_without_a_student_is_refused_for_a_varied_problem(varied, secret_file, tmp_path):
    for student in (None, "your-id"):
        sub = submission(tmp_path, {"M": ADA_M}, student=student)
        result = run("check", str(varied), str(sub), "--secret-file", str(secret_file))
        assert result.exit_code == 2
        # the submission's student: key is what is missing, and its file is named, not the problem file
        assert f"Error: {sub}: student: {CRAIG_ID} varies per student, and this file " in result.stderr
        assert "write your student id there (the one your version was made for), or give --student ID" in result.stderr


def test_an_answer_in_the_varied_symbols_is_not_accepted(varied, secret_file, tmp_path):
    """In a student's version l1 is a number: an answer keeping the symbol cannot be read."""
    sub = submission(tmp_path, {"M": [["l2^2*m2", "0"], ["0", "0"]]}, student="ada")
    result = run("check", str(varied), str(sub), "--secret-file", str(secret_file), "-f", "json")
    entry = json.loads(result.stdout)["questions"][0]["entries"][0]
    assert entry["verdict"] == "invalid" and "'l2' is not a symbol of this problem" in entry["error"]
    # and it is told its number (ada's l2 = 0.8, by hand above), not another symbol to try
    assert "in your version of the problem l2 is the number 0.8" in entry["error"]
    assert "did you mean" not in entry["error"]


def _version_values(spec, student):
    return {n: t for n, t in variant(spec, SECRET, student).shown}


def test_grade_records_each_students_version_in_records_csv_and_summary(varied, tmp_path):
    spec = ProblemSpec.from_file(varied)
    klass = tmp_path / "class"
    for student, copy_of in (("ada", "ada"), ("bob", "bob"), ("cyd", "ada")):  # cyd hands in ada's answers
        (klass / student).mkdir(parents=True)
        doc = craig_student("correct", _version_values(spec, copy_of))
        (klass / student / "a.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    run_, records, layout = grade_and_report([str(varied)], str(klass), str(tmp_path / "out"), jobs=1,
                                             cache_dir=str(tmp_path / "cache"), secret=SECRET)
    by = {r["student"]: r for r in records}
    assert by["ada"]["problems"][CRAIG_ID]["variant"]["values"] == ADA
    assert by["bob"]["problems"][CRAIG_ID]["variant"]["label"] == "l1=0.5 l2=0.5"
    assert by["ada"]["problems"][CRAIG_ID]["result"]["score"] == 14  # all but Mx (not answered)
    assert by["bob"]["problems"][CRAIG_ID]["result"]["score"] == 14
    assert by["cyd"]["problems"][CRAIG_ID]["result"]["score"] < 14  # ada's numbers are not cyd's
    rows = {r["student"]: r for r in csv.DictReader((tmp_path / "out" / "grades.csv").read_text().splitlines())}
    assert rows["ada"][f"{CRAIG_ID}:variant"] == "l1=1 l2=0.8"
    assert list(rows["ada"])[-1] == f"{CRAIG_ID}:variant"
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["variants"][CRAIG_ID]["students"]["bob"] == "l1=0.5 l2=0.5"
    assert summary["variants"][CRAIG_ID]["parameters"] == ["l1", "l2"]
    assert "## Per-student versions (vary:)" in (tmp_path / "out" / "summary.md").read_text()
    assert "the version of student cyd" in by["cyd"]["problems"][CRAIG_ID]["text"]


def _class_of(tmp_path: Path, files: dict[str, dict]) -> Path:
    klass = tmp_path / "class"
    for rel, doc in files.items():
        (klass / rel).parent.mkdir(parents=True, exist_ok=True)
        (klass / rel).write_text(yaml.safe_dump(doc, sort_keys=False))
    return klass


def _own_draw(student: str) -> dict:
    """A student's numbers by the definition of docs/authoring.md (21-value grid 0.5..1.5 for l1 and l2)."""
    return {n: 0.5 + 0.05 * expected_index(SECRET, CRAIG_ID, student, n, 21) for n in ("l1", "l2")}


def test_a_student_is_graded_in_the_version_their_file_was_made_for_under_another_of_their_names(varied, tmp_path):
    """The version was handed out under the login (template/seal --student ada write student: "ada");
    the roster grades the student as S100, whose own draw differs: the file's key, one of the
    student's own names, says which version they were given."""
    assert _own_draw("S100") != _own_draw("ada")  # otherwise the test shows nothing
    doc = {**craig_student("correct", ADA), "student": "ada"}
    klass = _class_of(tmp_path, {"ada.yaml": doc})
    roster = tmp_path / "roster.csv"
    roster.write_text("id,name,login\nS100,Ada Lovelace,ada\n")
    _, records, _ = grade_and_report([str(varied)], str(klass), str(tmp_path / "out"), roster=str(roster), jobs=1,
                                     cache_dir=str(tmp_path / "cache"), secret=SECRET)
    (record,) = records
    assert record["student"] == "S100"
    entry = record["problems"][CRAIG_ID]
    assert entry["variant"]["student"] == "ada" and entry["variant"]["values"] == ADA
    assert entry["result"]["score"] == 14  # all but Mx (not answered)
    assert "the version of student ada" in entry["text"]
    assert record["identity"] == []  # ada is S100's login: no claim to be someone else


def test_a_file_naming_another_student_never_chooses_the_version(varied, tmp_path):
    """cyd hands in ada's file, student: ada and all: cyd is graded in cyd's own version."""
    assert _own_draw("cyd") != _own_draw("ada")
    doc = {**craig_student("correct", ADA), "student": "ada"}
    klass = _class_of(tmp_path, {"cyd/a.yaml": doc})
    _, records, _ = grade_and_report([str(varied)], str(klass), str(tmp_path / "out"), jobs=1,
                                     cache_dir=str(tmp_path / "cache"), secret=SECRET)
    (record,) = records
    entry = record["problems"][CRAIG_ID]
    assert entry["variant"]["student"] == "cyd"
    assert entry["result"]["score"] < 14
    assert record["identity"] == [{"file": "cyd/a.yaml", "claimed": "ada"}]


def test_one_name_is_one_version_however_it_is_typed(varied, tmp_path):
    """A folder 'Ada' (as an LMS may name it), a key 'ADA ', a roster name with two spaces: letter case
    and spacing never choose a version (else a student could pick among the spellings of their name)."""
    spec = ProblemSpec.from_file(varied)
    assert {variant(spec, SECRET, s).values for s in ("ada", "Ada", " ADA ", "aDa")} == {variant(spec, SECRET, "ada").values}
    assert variant(spec, SECRET, "Cyd  Charisse").values == variant(spec, SECRET, "cyd charisse").values
    doc = {**craig_student("correct", ADA), "student": "ADA "}
    klass = _class_of(tmp_path, {"Ada/a.yaml": doc})
    _, records, _ = grade_and_report([str(varied)], str(klass), str(tmp_path / "out"), jobs=1,
                                     cache_dir=str(tmp_path / "cache"), secret=SECRET)
    entry = records[0]["problems"][CRAIG_ID]
    assert entry["variant"]["values"] == ADA and entry["result"]["score"] == 14


def test_a_varied_problems_version_is_chosen_by_its_own_documents_only(varied, tmp_path):
    """S100 (login ada) hands in the varied problem's file made for ada and, in another file, a problem
    that does not vary with student: S100: the varied problem is graded in ada's version still."""
    q1 = PROBLEMS / "seed-q1-one-link.yaml"
    klass = _class_of(tmp_path, {"ada/hw.yaml": {**craig_student("correct", ADA), "student": "ada"},
                                 "ada/q1.yaml": {**yaml.safe_load((ROOT / "solutions" / "seed-q1-one-link.yaml").read_text()),
                                                 "student": "S100"}})
    roster = tmp_path / "roster.csv"
    roster.write_text("id,name,login\nS100,Ada Lovelace,ada\n")
    _, records, _ = grade_and_report([str(varied), str(q1)], str(klass), str(tmp_path / "out"), roster=str(roster), jobs=1,
                                     cache_dir=str(tmp_path / "cache"), secret=SECRET)
    entry = records[0]["problems"][CRAIG_ID]
    assert entry["variant"]["values"] == ADA and entry["result"]["score"] == 14
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["variants"][CRAIG_ID]["drawn_as"] == {"S100": "ada"}  # shown to the instructor


def test_a_template_from_a_students_pack_names_that_student_and_version(varied, secret_file, tmp_path):
    pack = tmp_path / "ada.rgpack"
    sealed = run("seal", str(varied), "--student", "ada", "--secret-file", str(secret_file), "-o", str(pack))
    assert sealed.exit_code == 0, sealed.output
    result = run("template", str(pack))
    assert result.exit_code == 0
    assert 'student: "ada"' in result.stdout
    assert "# The version of student ada: l1=1 l2=0.8" in result.stdout


def test_a_problem_that_does_not_vary_keeps_its_gradebook_columns(tmp_path):
    klass = tmp_path / "class"
    (klass / "ada").mkdir(parents=True)
    (klass / "ada" / "a.yaml").write_text(yaml.safe_dump(craig_student("correct")))
    grade_and_report([str(PROBLEMS / f"{CRAIG_ID}.yaml")], str(klass), str(tmp_path / "out"), jobs=1)
    header = (tmp_path / "out" / "grades.csv").read_text().splitlines()[0]
    assert header.endswith(",total,max_total") and "variant" not in header


def test_a_new_secret_regrades_every_student(varied, tmp_path):
    spec = ProblemSpec.from_file(varied)
    klass = tmp_path / "class"
    (klass / "ada").mkdir(parents=True)
    (klass / "ada" / "a.yaml").write_text(yaml.safe_dump(craig_student("correct", _version_values(spec, "ada"))))
    out = str(tmp_path / "out")
    first, _, _ = grade_and_report([str(varied)], str(klass), out, jobs=1, secret=SECRET)
    again, _, _ = grade_and_report([str(varied)], str(klass), out, jobs=1, secret=SECRET)
    other, records, _ = grade_and_report([str(varied)], str(klass), out, jobs=1, secret=b"another course secret, another term")
    assert (first.graded, again.reused, other.graded) == (1, 1, 1)
    assert records[0]["problems"][CRAIG_ID]["variant"]["values"] != ADA


# --------------------------------------------------------------------------- vary: validation


@pytest.mark.parametrize("attrs, where, message", [
    ({"vary": [0.5, 1.5]}, "parameters.l1.vary", "a range needs step:"),
    ({"step": 0.1}, "parameters.l1.step", "give vary: [low, high] with it"),
    ({"vary": {"choices": [0.5]}}, "parameters.l1.vary.choices", "at least two values"),
    ({"vary": {"choices": [0.5, 0.5]}}, "parameters.l1.vary.choices", "must be distinct"),
    ({"positive": True, "vary": {"choices": [-1, 1]}}, "parameters.l1.vary.choices", "positive values"),
    ({"vary": [1.5, 0.5], "step": 0.1}, "parameters.l1.vary", "low < high"),
    ({"vary": [0.5, 1.5], "step": 2}, "parameters.l1.step", "at most high - low"),
    ({"vary": [0, 1], "step": 1e-7}, "parameters.l1.step", "at most 1,000,000 are allowed"),
    ({"vary": ["30deg", "60deg"], "step": 0.1}, "parameters.l1.vary", "all in degrees"),
    ({"vary": {"choices": ["l2", 1]}}, "parameters.l1.vary.choices[1]", "numbers only"),
    ({"vary": "sometimes"}, "parameters.l1.vary", "expected vary: [low, high] with step:"),
])
def test_vary_is_validated_with_located_errors(attrs, where, message):
    data = yaml.safe_load((PROBLEMS / f"{CRAIG_ID}.yaml").read_text())
    data["parameters"]["l1"] = attrs
    with pytest.raises(SpecError) as err:
        ProblemSpec.from_mapping(data, source="p.yaml")
    text = str(err.value)
    assert f"p.yaml: {where}: " in text and message in text, text


def test_an_angle_varies_in_degrees():
    data = yaml.safe_load((PROBLEMS / f"{CRAIG_ID}.yaml").read_text())
    data["parameters"]["beta"] = {"vary": ["30deg", "60deg"], "step": "15deg"}
    data["joints"][1]["alpha"] = "beta"
    spec = ProblemSpec.from_mapping(data, source="p.yaml")
    vary = spec.variation[0].vary
    assert vary.count == 3 and [str(vary.value(k)) for k in range(3)] == ["pi/6", "pi/4", "pi/3"]
    v = variant(spec, SECRET, "ada")
    (name, text), = v.shown
    assert name == "beta" and text in ("30deg", "45deg", "60deg")
    assert "beta" not in v.problem.robot.symbols()
    assert v.problem.robot.joints[1].alpha == v.values[0][1]


# --------------------------------------------------------------------------- numeric questions


def numeric_problem(tmp_path: Path, question: dict, varied: bool = False) -> Path:
    data = yaml.safe_load((PROBLEMS / f"{CRAIG_ID}.yaml").read_text())
    if varied:
        data["parameters"]["l1"] = {"positive": True, "vary": {"choices": [1, 2]}}
    data["questions"] = [{"id": "tau_at", "ask": "joint_torques", "points": 2, **question}]
    path = tmp_path / "numeric.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


#: At rest, tau = G (Craig 6.7): G1 = m2 l2 g c12 + (m1 + m2) l1 g c1, G2 = m2 l2 g c12. With m1 = 1,
#: m2 = 2, l1 = 1, l2 = 0.5, g = 10, theta1 = 30deg, theta2 = 0: G1 = (10 + 30) sqrt(3)/2 = 20 sqrt(3)
#: = 34.64101..., G2 = 5 sqrt(3) = 8.66025...
REST = {"theta1": "30deg", "theta2": 0, "theta1_dot": 0, "theta2_dot": 0, "theta1_ddot": 0, "theta2_ddot": 0,
        "m1": 1, "m2": 2, "l1": 1, "l2": 0.5, "g": 10}


def check_numbers(path: Path, numbers, tmp_path: Path, **kw):
    sub = tmp_path / "numbers.yaml"
    sub.write_text(yaml.safe_dump({"problem": CRAIG_ID, "answers": {"tau_at": numbers}}))
    return check_file(ProblemSpec.from_file(path), sub, **kw).results[0]


def test_the_key_of_a_numeric_question_is_the_numbers_at_the_pose(tmp_path):
    path = numeric_problem(tmp_path, {"at": REST})
    result = run("solve", str(path), "-f", "json")
    assert result.exit_code == 0, result.stderr
    values = [float(row[0]) for row in json.loads(result.stdout)["answers"]["tau_at"]]
    assert values == pytest.approx([20 * math.sqrt(3), 5 * math.sqrt(3)], rel=1e-12)


def test_numbers_within_the_relative_tolerance_are_correct(tmp_path):
    path = numeric_problem(tmp_path, {"at": REST, "tolerance": {"relative": 0.01}})
    assert check_numbers(path, [34.9, 8.7], tmp_path).verdict.status == "correct"  # 0.75% and 0.46% off
    r = check_numbers(path, [35.1, 8.7], tmp_path)  # 1.3% off
    assert r.verdict.status == "partial" and r.score == 1
    assert "tau_at[1]: 35.1 does not agree with the correct value within 1% (relative)." in r.verdict.feedback[1]
    assert r.verdict.feedback[0] == "Numbers compared within 1% (relative)."


def test_an_absolute_tolerance(tmp_path):
    path = numeric_problem(tmp_path, {"at": REST, "tolerance": {"abs": 0.05}})
    assert check_numbers(path, [34.68, 8.62], tmp_path).verdict.status == "correct"
    assert check_numbers(path, [34.70, 8.62], tmp_path).verdict.status == "partial"


def test_four_significant_figures_are_correct_under_sigfigs_3_and_rounding_is_no_constant_factor(tmp_path):
    path = numeric_problem(tmp_path, {"at": REST, "sigfigs": 3})
    assert check_numbers(path, [34.64, 8.660], tmp_path).verdict.status == "correct"
    assert check_numbers(path, [34.6, 8.66], tmp_path).verdict.status == "correct"
    off = check_numbers(path, [35.6, 8.66], tmp_path)  # off in the 2nd figure
    assert off.verdict.status == "partial"
    rounded = check_numbers(path, [34.7, 8.66], tmp_path)  # 34.7 is 34.641 to 3 figures? no: 34.6
    assert rounded.verdict.entries[0].mistakes == ("outside_tolerance",)
    assert "constant_factor" not in {c for e in rounded.verdict.entries for c in e.mistakes} | set(rounded.verdict.mistake_codes)
    assert "to 3 significant figures" in " ".join(rounded.verdict.feedback)


def test_gravity_the_wrong_way_is_diagnosed_at_the_pose(tmp_path):
    path = numeric_problem(tmp_path, {"at": REST})
    r = check_numbers(path, [-34.641, -8.660], tmp_path)
    assert r.verdict.status == "incorrect" and "gravity_sign" in r.verdict.mistake_codes


def test_an_expression_is_refused_where_a_number_is_asked(tmp_path):
    path = numeric_problem(tmp_path, {"at": REST})
    r = check_numbers(path, ["20*sqrt(3)", "m2*l2*g*c12"], tmp_path)
    assert r.verdict.entries[0].verdict == "correct"  # an expression of numbers is a number
    assert r.verdict.entries[1].mistakes == ("number_expected",)
    assert "expected a number, the value at theta1 = 30deg" in r.verdict.entries[1].message


def test_a_zero_answer_earns_nothing_on_a_numeric_question(tmp_path):
    path = numeric_problem(tmp_path, {"at": {**REST, "theta1": "90deg", "theta2": "0"}})  # tau = [0, 0]: cos(90deg) = 0
    r = check_numbers(path, [0, 0], tmp_path)
    assert r.verdict.status == "correct" and r.score == 0  # an all-constant submission earns nothing for it


@pytest.mark.parametrize("at, where, message", [
    ({**REST, "theta_1": 0}, "questions[1].at.theta_1 (question 1)", "'theta_1' is not a symbol of this problem; did you mean 'theta1'?"),
    ({**REST, "g": "m1"}, "questions[1].at.g (question 1)", "numbers only"),
    ({**REST, "g": "1/0"}, "questions[1].at.g (question 1)", "finite"),
])
def test_the_pose_is_validated(tmp_path, at, where, message):
    with pytest.raises(SpecError) as err:
        ProblemSpec.from_file(numeric_problem(tmp_path, {"at": at}))
    assert f"{where}: " in str(err.value) and message in str(err.value), str(err.value)


def test_a_pose_missing_a_symbol_the_answer_depends_on_is_refused(tmp_path):
    at = {k: v for k, v in REST.items() if k != "g"}
    path = numeric_problem(tmp_path, {"at": at})
    result = run("solve", str(path))
    assert result.exit_code == 2
    assert "questions[1].at (question 1): question tau_at asks for numbers, but its value depends on g, which has no value there" in result.stderr


def test_a_tolerance_without_a_pose_is_refused():
    data = yaml.safe_load((PROBLEMS / f"{CRAIG_ID}.yaml").read_text())
    data["questions"][0]["tolerance"] = {"relative": 0.01}
    with pytest.raises(SpecError, match=r"questions\[1\]\.tolerance \(question 1\): a tolerance is for a numeric question"):
        ProblemSpec.from_mapping(data)


def test_a_varied_parameter_cannot_be_fixed_in_the_pose(tmp_path):
    with pytest.raises(SpecError, match=r"questions\[1\]\.at\.l1 \(question 1\): 'l1' varies per student"):
        ProblemSpec.from_file(numeric_problem(tmp_path, {"at": REST}, varied=True))


def test_a_numeric_question_with_varied_lengths(tmp_path):
    """The pose is fixed while l1 varies: each student's numbers are their own (l1 = 1: G1 = 20 sqrt(3); l1 = 2: 35 sqrt(3))."""
    at = {k: v for k, v in REST.items() if k != "l1"}
    path = numeric_problem(tmp_path, {"at": at}, varied=True)
    spec = ProblemSpec.from_file(path)
    l1 = {s: float(variant(spec, SECRET, s).values[0][1]) for s in ("ada", "bob", "cyd", "dan")}
    one = next(s for s, v in l1.items() if v == 1)
    two = next(s for s, v in l1.items() if v == 2)
    numbers = [round(20 * math.sqrt(3), 3), round(5 * math.sqrt(3), 3)]
    assert check_numbers(path, numbers, tmp_path, student=one, secret=SECRET).verdict.status == "correct"
    assert check_numbers(path, numbers, tmp_path, student=two, secret=SECRET).verdict.status == "partial"
    assert check_numbers(path, [round(35 * math.sqrt(3), 3), numbers[1]], tmp_path, student=two, secret=SECRET).score == 2


def test_an_html_check_says_whose_version_it_is(varied, secret_file, tmp_path):
    sub = submission(tmp_path, {"M": ADA_M}, student="ada")
    result = run("check", str(varied), str(sub), "--secret-file", str(secret_file), "-f", "html", "--no-cache")
    assert "the version of student <code>ada</code>: <code>l1=1 l2=0.8</code>" in result.stdout

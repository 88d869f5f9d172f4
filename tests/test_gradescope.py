"""The Gradescope autograder that `robograde gradescope` builds.

results.json is checked against Gradescope's autograder specification
(https://gradescope-autograders.readthedocs.io/en/latest/specs/, "Output format", "Controlling
Test Case Visibility", "Test case status", "Output String Formatting"), written out again here
as :func:`check_results`, not taken from robograde's output. Expected scores come from the problem
files' own points (a correct submission earns every point; one whose every entry is wrong, none)
and, for a varied problem, from the version worked out by hand in tests/test_variants.py.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
import yaml
from class_factory import craig_student, varied_craig_problem
from click.testing import CliRunner
from conftest import PROBLEMS, SOLUTIONS
from packaging.specifiers import SpecifierSet
from robograde import __version__
from robograde.batch import read_run
from robograde.commands import cli
from robograde.gradescope import build_autograder
from robograde.gradescope_run import run_autograder

SEEDS = [PROBLEMS / "seed-q1-one-link.yaml", PROBLEMS / "seed-q2-pr.yaml"]
SECRET = b"robotics-2026-course-secret-do-not-share"
#: ada's version of the varied Craig 6.7 under SECRET (l1 = 1, l2 = 0.8), worked out by hand in
#: tests/test_variants.py from the HMAC definition of docs/authoring.md.
ADA = {"l1": "1", "l2": "0.8"}

# ---------------------------------------------------------------------------- the specification

VISIBILITY = {"hidden", "after_due_date", "after_published", "visible"}
FORMATS = {"text", "simple_format", "html", "md", "ansi"}
TOP_KEYS = {"score", "execution_time", "output", "output_format", "test_output_format", "test_name_format", "visibility",
            "stdout_visibility", "extra_data", "tests", "leaderboard"}
TEST_KEYS = {"score", "max_score", "status", "name", "name_format", "number", "output", "output_format", "tags",
             "visibility", "extra_data"}


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def check_results(data) -> None:
    """results.json as Gradescope's specification describes it, plus what issue 10 asks of every
    test (name, score, max_score, status, output with output_format md or html, visibility, tags)
    and of the whole (output, execution_time)."""
    assert isinstance(data, dict) and set(data) <= TOP_KEYS, sorted(set(data) - TOP_KEYS)
    assert _number(data["score"]) and data["score"] >= 0
    assert _number(data["execution_time"]) and data["execution_time"] >= 0
    assert isinstance(data["output"], str) and data["output"].strip()
    assert data.get("output_format", "simple_format") in FORMATS
    assert data.get("visibility", "visible") in VISIBILITY and data.get("stdout_visibility", "hidden") in VISIBILITY
    assert isinstance(data.get("extra_data", {}), dict)
    assert isinstance(data["tests"], list)
    for t in data["tests"]:
        assert isinstance(t, dict) and set(t) <= TEST_KEYS, sorted(set(t) - TEST_KEYS)
        assert isinstance(t["name"], str) and t["name"]
        assert _number(t["score"]) and _number(t["max_score"]) and 0 <= t["score"] <= t["max_score"]
        assert t["status"] in ("passed", "failed")
        assert isinstance(t["output"], str) and t["output_format"] in ("md", "html")
        assert t["visibility"] in VISIBILITY
        assert isinstance(t["tags"], list) and all(isinstance(x, str) for x in t["tags"])
        assert isinstance(t.get("number", ""), str)


def points(*problem_files: Path, answered=None) -> float:
    """The total points of problem files (of the questions ``answered``, when given), read from the files."""
    return sum(q["points"] for f in problem_files for q in yaml.safe_load(Path(f).read_text())["questions"]
               if answered is None or q["id"] in answered)


def ones(answer):
    """The same shape of answer with every entry 1 (wrong wherever the right entry is not 1)."""
    return [ones(a) for a in answer] if isinstance(answer, list) else "1"


def wrong_copy(solution: Path) -> dict:
    doc = yaml.safe_load(solution.read_text())
    doc["answers"] = {q: ones(a) for q, a in doc["answers"].items()}
    doc.pop("student", None)
    return doc


# ---------------------------------------------------------------------------- the autograder tree


def lay_out(root: Path, autograder: Path) -> Path:
    """``root`` as Gradescope builds it: the zip unpacked into source/, run_autograder copied up."""
    source = root / "source"
    source.mkdir(parents=True)
    with zipfile.ZipFile(autograder) as archive:
        for info in archive.infolist():
            archive.extract(info, source)
            mode = (info.external_attr >> 16) & 0o777
            if mode:
                os.chmod(source / info.filename, mode)
    shutil.copy2(source / "run_autograder", root / "run_autograder")
    return root


def submit(root: Path, files: dict[str, bytes | str] | None, metadata: dict | str | None = None) -> None:
    """Put a submission (None: no submission folder at all) and its metadata in place."""
    for path in (root / "submission", root / "results"):
        if path.is_symlink() or path.is_file():
            path.unlink()
        elif path.exists():
            shutil.rmtree(path)
    meta = root / "submission_metadata.json"
    if meta.exists():
        meta.unlink()
    if files is not None:
        (root / "submission").mkdir()
        for name, content in files.items():
            target = root / "submission" / name
            target.parent.mkdir(parents=True, exist_ok=True)
            if isinstance(content, str) and content.startswith("->"):
                target.symlink_to(content[2:])
            else:
                target.write_bytes(content if isinstance(content, bytes) else content.encode())
    if metadata is not None:
        meta.write_text(metadata if isinstance(metadata, str) else json.dumps(metadata))


def results(root: Path) -> dict:
    data = json.loads((root / "results" / "results.json").read_text(encoding="utf-8"))
    check_results(data)
    return data


ANN = {"users": [{"email": "ann@uni.edu", "id": 1234, "name": "Ann Student"}], "assignment": {"title": "HW4"}}


def kinds() -> dict[str, dict]:
    """The submissions every autograder run is tried on: correct, wrong, empty, hostile."""
    q1, q2 = SOLUTIONS / "seed-q1-one-link.yaml", SOLUTIONS / "seed-q2-pr.yaml"
    bomb = "a: &a [x, x, x, x, x, x, x, x]\n" + "".join(f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
                                                     for p, c in zip("abcdefgh", "bcdefghi"))
    return {
        "correct": {"q1.yaml": q1.read_text(), "sub/q2.json": json.dumps(yaml.safe_load(q2.read_text()))},
        "wrong": {"q1.yaml": yaml.safe_dump(wrong_copy(q1)), "q2.yaml": yaml.safe_dump(wrong_copy(q2))},
        "empty": {},
        "hostile": {
            "binary.yaml": b"\x00\xff\xfe garbage \x1b[2J",
            "key.yaml": "->../source/problems/seed-q1-one-link.yaml",
            "code.yaml": "problem: seed-q1-one-link\nanswers:\n  wd1: !!python/object/apply:os.system ['touch PWNED']\n",
            "eval.yaml": "problem: seed-q1-one-link\nanswers:\n  wd1: [\"__import__('os').system('touch PWNED')\", 0, 0]\n",
            "bomb.yaml": bomb,
            "deep.json": "[" * 5000 + "]" * 5000,
            "notes.txt": "not an answer file",
        },
    }


@pytest.fixture(scope="module")
def seeds_zip(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("zip") / "autograder.zip"
    build_autograder(SEEDS, path, visibility="after_published")
    return path


@pytest.fixture
def key_file(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBOGRADE_CACHE_KEY_FILE", str(tmp_path / "cache-key"))


# ---------------------------------------------------------------------------- the zip


def test_autograder_zip_has_the_scripts_at_its_root_and_is_the_same_bytes_every_time(seeds_zip, tmp_path):
    again = tmp_path / "again.zip"
    build_autograder(SEEDS, again, visibility="after_published")
    assert again.read_bytes() == seeds_zip.read_bytes()
    with zipfile.ZipFile(seeds_zip) as archive:
        infos = {i.filename: i for i in archive.infolist()}
        names = list(infos)
        assert names == sorted(names)
        assert {"setup.sh", "run_autograder", f"robograde-{__version__}-py3-none-any.whl", "problems/seed-q1-one-link.yaml",
                "problems/seed-q2-pr.yaml", "constraints.txt", "robograde-autograder.json"} == set(names)
        for script in ("setup.sh", "run_autograder"):
            assert archive.read(script).startswith(b"#!/usr/bin/env bash\n")
            assert (infos[script].external_attr >> 16) & 0o111, f"{script} is not executable"
        assert all(i.date_time == (1980, 1, 1, 0, 0, 0) for i in infos.values())
        for f in SEEDS:  # the problems travel byte for byte
            assert archive.read(f"problems/{f.name}") == f.read_bytes()
        wheel = archive.read(f"robograde-{__version__}-py3-none-any.whl")
    (tmp_path / "w.whl").write_bytes(wheel)
    with zipfile.ZipFile(tmp_path / "w.whl") as w:
        files = set(w.namelist())
        package = Path(sys.modules["robograde"].__file__).parent
        assert {f"robograde/{p.relative_to(package).as_posix()}" for p in package.rglob("*.py")
                if "__pycache__" not in p.parts and not any(x.startswith(".") for x in p.relative_to(package).parts)} <= files
        assert not any("__pycache__" in f or f.endswith(".pyc") for f in files)
        meta = w.read(f"robograde-{__version__}.dist-info/METADATA").decode()
        assert f"Version: {__version__}" in meta and "Requires-Dist: sympy" in meta
        assert b"robograde = robograde.commands:main" in w.read(f"robograde-{__version__}.dist-info/entry_points.txt")


def test_gradescope_command_packs_the_secret_only_for_the_course_that_gives_it(tmp_path):
    varied = varied_craig_problem(tmp_path / "craig-varied.yaml")
    runner = CliRunner()
    refused = runner.invoke(cli, ["gradescope", str(varied), "-o", str(tmp_path / "a.zip")], env={"ROBOGRADE_SECRET": ""})
    assert refused.exit_code == 2 and "secret" in refused.output and "Traceback" not in refused.output
    assert not (tmp_path / "a.zip").exists()
    secret = tmp_path / "course-secret"
    secret.write_bytes(SECRET + b"\n")
    made = runner.invoke(cli, ["gradescope", str(varied), "-o", str(tmp_path / "a.zip"), "--secret-file", str(secret)],
                         env={"ROBOGRADE_SECRET": ""})
    assert made.exit_code == 0, made.output
    with zipfile.ZipFile(tmp_path / "a.zip") as archive:
        assert archive.read("secret").strip() == SECRET
        assert json.loads(archive.read("robograde-autograder.json"))["secret"] == "secret"
    bad = runner.invoke(cli, ["gradescope", str(PROBLEMS / "nope.yaml"), "-o", str(tmp_path / "b.zip")])
    assert bad.exit_code == 2 and "Traceback" not in bad.output
    assert "autograde " not in runner.invoke(cli, ["--help"]).output  # the scripts' command is not advertised


def test_autograde_command_writes_results_for_the_root_it_is_given(seeds_zip, tmp_path, key_file):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    submit(root, kinds()["correct"], ANN)
    done = CliRunner().invoke(cli, ["autograde"], env={"ROBOGRADE_AUTOGRADER_ROOT": str(root)})
    assert done.exit_code == 0, done.output
    assert results(root)["score"] == points(*SEEDS)
    prepared = CliRunner().invoke(cli, ["autograde", "--root", str(root), "--prepare"])
    assert prepared.exit_code == 0 and "prepared 2 problems" in prepared.output


# ---------------------------------------------------------------------------- running, in process


def test_run_autograder_scores_correct_wrong_empty_and_hostile_submissions(seeds_zip, tmp_path, key_file, monkeypatch):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    monkeypatch.chdir(tmp_path)
    full = points(*SEEDS)
    for kind, files in kinds().items():
        submit(root, files, ANN)
        run_autograder(root, log=lambda line: None)
        data = results(root)
        assert {t["visibility"] for t in data["tests"]} == {"after_published"} and data["visibility"] == "after_published"
        assert len(data["tests"]) == 5 and sum(t["max_score"] for t in data["tests"]) == full
        if kind == "correct":
            assert data["score"] == full and {t["status"] for t in data["tests"]} == {"passed"}
        else:
            assert data["score"] == 0, kind
            assert {t["status"] for t in data["tests"]} == {"failed"}
        if kind == "wrong":
            assert any(t["tags"] for t in data["tests"]), "the mistake codes are the tests' tags"
        if kind == "empty":
            assert "No submission files" in data["output"]
        if kind == "hostile":
            for name in ("binary", "key", "code", "eval", "bomb", "deep", "notes"):
                assert name in data["output"], f"{name}: the student is told about every file"
            assert not (tmp_path / "PWNED").exists() and not (root / "PWNED").exists()
            assert "m1 + m2" not in json.dumps(data) and "2*C" not in json.dumps(data)  # no answer key shown
    submit(root, kinds()["wrong"], ANN)
    run_autograder(root, log=lambda line: None)
    first = results(root)
    run_autograder(root, log=lambda line: None)
    again = results(root)
    first.pop("execution_time"), again.pop("execution_time")
    assert first == again, "the same submission gets the same results (all but the time taken)"
    submit(root, None, None)  # no submission folder and no metadata at all
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == 0 and "no submission folder" in data["output"]


def test_run_autograder_grades_each_student_in_their_own_version(tmp_path, key_file):
    varied = varied_craig_problem(tmp_path / "craig-varied.yaml")
    autograder = tmp_path / "craig.zip"
    build_autograder([varied], autograder, secret=SECRET, student_field="sid")
    root = lay_out(tmp_path / "autograder", autograder)
    doc = craig_student("correct", ADA)
    answers = {"answers.yaml": yaml.safe_dump(doc, sort_keys=False)}
    full = points(varied, answered=doc["answers"])  # every question ada answered (Mx she leaves out)
    submit(root, answers, {"users": [{"email": "a@uni.edu", "id": 7, "name": "Ada", "sid": "ada"}]})
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == full
    assert data["extra_data"]["variants"] == {"craig-6.7-planar-rr": "l1=1 l2=0.8"}
    submit(root, answers, {"users": [{"email": "b@uni.edu", "id": 8, "name": "Bob", "sid": "bob"}]})
    run_autograder(root, log=lambda line: None)
    assert results(root)["score"] < full  # bob's numbers (l1 = l2 = 0.5) are not ada's
    submit(root, answers, {"users": [{"email": "c@uni.edu", "id": 9, "name": "Cy"}]})  # no sid: nobody's version
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == 0 and "whose version" in data["output"]
    (root / "source" / "secret").unlink()  # a damaged autograder: every question is still listed, with 0
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == 0 and "could not grade" in data["output"] and "secret" in data["output"]
    assert sum(t["max_score"] for t in data["tests"]) == points(varied)


def test_without_the_submitters_id_a_varied_problem_is_not_graded_and_the_others_are(tmp_path, key_file):
    """No id to draw a version from: the varied problem scores 0 with the reason (never graded in a
    version shared by everyone without an id), the problem that does not vary is graded as usual."""
    varied = varied_craig_problem(tmp_path / "craig-varied.yaml")
    q1 = PROBLEMS / "seed-q1-one-link.yaml"
    autograder = tmp_path / "two.zip"
    build_autograder([varied, q1], autograder, secret=SECRET, student_field="sid")
    root = lay_out(tmp_path / "autograder", autograder)
    craig = yaml.safe_dump({**craig_student("correct", ADA), "student": "ada"}, sort_keys=False)
    submit(root, {"craig.yaml": craig, "q1.yaml": (SOLUTIONS / "seed-q1-one-link.yaml").read_text()},
           {"users": [{"email": "c@uni.edu", "id": 9, "name": "Cy"}]})  # no sid
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == points(q1)
    craig_tests = [t for t in data["tests"] if t["name"].startswith("craig-6.7-planar-rr:")]
    assert craig_tests and all(t["score"] == 0 for t in craig_tests)
    assert "whose version" in data["output"]
    assert all("no sid to draw your version from" in t["output"] for t in craig_tests)
    assert "variants" not in data["extra_data"] or not data["extra_data"]["variants"]


def test_a_file_made_for_the_submitters_sid_is_graded_in_that_version(tmp_path, key_file):
    """Versions handed out under the roster's student id (sid), graded by e-mail: the file's student:
    key is the submitter's sid in the metadata, so it says which version (ada's, by hand)."""
    varied = varied_craig_problem(tmp_path / "craig-varied.yaml")
    autograder = tmp_path / "craig.zip"
    build_autograder([varied], autograder, secret=SECRET)  # student field: email
    root = lay_out(tmp_path / "autograder", autograder)
    doc = {**craig_student("correct", ADA), "student": "ada"}
    submit(root, {"answers.yaml": yaml.safe_dump(doc, sort_keys=False)},
           {"users": [{"email": "a.lovelace@uni.edu", "id": 7, "name": "Ada Lovelace", "sid": "ada"}]})
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == points(varied, answered=doc["answers"])
    assert data["extra_data"]["variants"] == {"craig-6.7-planar-rr": "l1=1 l2=0.8"}


def test_neither_the_metadata_name_nor_an_e_mail_local_part_chooses_a_version(tmp_path, key_file):
    """A name a student may edit, and ada@gmail.com's 'ada' (another student's login elsewhere), are not
    the submitter's ids: a file saying student: ada is graded in the submitter's own version."""
    varied = varied_craig_problem(tmp_path / "craig-varied.yaml")
    autograder = tmp_path / "craig.zip"
    build_autograder([varied], autograder, secret=SECRET)
    root = lay_out(tmp_path / "autograder", autograder)
    doc = {**craig_student("correct", ADA), "student": "ada"}
    for user in ({"email": "ada@gmail.com", "id": 8}, {"email": "x@uni.edu", "id": 9, "name": "ada"}):
        submit(root, {"answers.yaml": yaml.safe_dump(doc, sort_keys=False)}, {"users": [user]})
        run_autograder(root, log=lambda line: None)
        data = results(root)
        assert data["score"] < points(varied, answered=doc["answers"])


def test_html_output_renders_each_entry_as_read(tmp_path, key_file):
    autograder = tmp_path / "q1.zip"
    build_autograder([SEEDS[0]], autograder, output_format="html")
    root = lay_out(tmp_path / "autograder", autograder)
    submit(root, {"q1.yaml": (SOLUTIONS / "seed-q1-one-link.yaml").read_text()}, ANN)
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert {t["output_format"] for t in data["tests"]} == {"html"}
    assert all("<math" in t["output"] and "<script" not in t["output"] for t in data["tests"])
    attack = {"problem": "seed-q1-one-link", "answers": {"wd1": ["<script>alert(1)</script>", "<img src=x onerror=alert(1)>", 0]}}
    submit(root, {"<b onmouseover=alert(1)>.yaml": yaml.safe_dump(attack)}, ANN)
    run_autograder(root, log=lambda line: None)
    data = results(root)
    for t in data["tests"]:  # html: no element of the submission's
        assert not re.search(r"<(script|img|b\b)", t["output"]), t["output"]
    assert not re.search(r"(?<!\\)<(script|img|b\b)", data["output"]), data["output"]  # md: every < escaped


def test_a_broken_autograder_still_gives_a_results_json_with_score_zero(seeds_zip, tmp_path, key_file):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    (root / "source" / "problems" / "seed-q2-pr.yaml").write_text("not: a problem\n")
    submit(root, kinds()["correct"], ANN)
    run_autograder(root, log=lambda line: None)
    data = results(root)
    assert data["score"] == 0 and "could not grade" in data["output"]
    # robograde not installed at all (setup.sh never ran): the script itself answers
    env = {**os.environ, "ROBOGRADE_AUTOGRADER_ROOT": str(root)}
    done = subprocess.run(["bash", str(root / "run_autograder")], env=env, capture_output=True, text=True, timeout=60,
                          check=False)
    assert done.returncode == 0
    data = results(root)
    assert data["score"] == 0 and "could not run robograde" in data["output"]


# ---------------------------------------------------------------------------- setup.sh, for real


def _dependencies(folder: Path) -> Path:
    """robograde's dependencies as the test venv sees them (through PYTHONPATH, so that the install
    needs no network): the packages of the development venv, without robograde itself and pip."""
    folder.mkdir()
    site = Path(sysconfig.get_paths()["purelib"])
    for entry in site.iterdir():
        name = entry.name.lower()
        if name.startswith(("robograde", "__editable__", "pip", "setuptools", "_distutils_hack", "pkg_resources")) \
                or name.endswith(".pth") or name == "__pycache__":
            continue
        (folder / entry.name).symlink_to(entry)
    return folder


def base_python() -> str:
    """The Python setup.sh is to use: this one's base interpreter, which must have venv and ensurepip
    (else setup.sh would try apt-get); without them the test fails under CI and is skipped elsewhere."""
    exe = str(Path(getattr(sys, "_base_executable", sys.executable)))
    if subprocess.run([exe, "-c", "import venv, ensurepip"], capture_output=True, check=False).returncode != 0:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{exe} has no venv/ensurepip, which setup.sh needs")
        pytest.skip(f"{exe} has no venv/ensurepip, which setup.sh needs")
    return exe


def test_setup_refuses_a_wheel_that_is_not_the_one_the_zip_was_built_with(seeds_zip, tmp_path):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    wheel = root / "source" / f"robograde-{__version__}-py3-none-any.whl"
    wheel.write_bytes(wheel.read_bytes() + b"tampered")
    env = {**os.environ, "ROBOGRADE_AUTOGRADER_ROOT": str(root), "ROBOGRADE_PYTHON": base_python()}
    setup = subprocess.run(["bash", "setup.sh"], cwd=root / "source", env=env, capture_output=True, text=True, timeout=120,
                           check=False)
    assert setup.returncode != 0 and "not the wheel this autograder was built with" in setup.stderr
    assert not (root / "robograde" / "venv").exists()


@pytest.mark.slow
def test_setup_installs_robograde_in_a_fresh_venv_and_run_autograder_grades_every_kind(seeds_zip, tmp_path):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    env = {**os.environ, "ROBOGRADE_AUTOGRADER_ROOT": str(root), "ROBOGRADE_PYTHON": base_python(), "PIP_NO_INDEX": "1",
           "PYTHONPATH": str(_dependencies(tmp_path / "deps"))}
    env.pop("ROBOGRADE_CACHE_KEY_FILE", None)  # the scripts choose their own
    setup = subprocess.run(["bash", "setup.sh"], cwd=root / "source", env=env, capture_output=True, text=True, timeout=600,
                           check=False)
    assert setup.returncode == 0, setup.stdout + setup.stderr
    venv = root / "robograde" / "venv"
    where = subprocess.run([str(venv / "bin" / "python"), "-c", "import robograde; print(robograde.__file__)"],
                           env=env, capture_output=True, text=True, check=True).stdout
    assert where.startswith(str(venv)), "robograde runs from the venv's own install, not the repository"
    assert list((root / "robograde" / "cache").rglob("*")), "setup prepared the reference answers"
    full = points(*SEEDS)
    for kind, files in kinds().items():
        submit(root, files, ANN)
        run = subprocess.run(["bash", str(root / "run_autograder")], cwd=root, env=env, capture_output=True, text=True,
                             timeout=600, check=False)
        assert run.returncode == 0, run.stdout + run.stderr
        data = results(root)
        assert data["score"] == (full if kind == "correct" else 0), (kind, data["output"])
        assert not (root / "PWNED").exists()


# ---------------------------------------------------------------------------- who submitted, and how much


def test_the_letter_case_of_an_email_never_changes_a_students_version_and_grade_agrees(tmp_path, key_file):
    varied = varied_craig_problem(tmp_path / "craig-varied.yaml")
    autograder = tmp_path / "craig.zip"
    build_autograder([varied], autograder, secret=SECRET)  # the default: the student is users[0].email
    root = lay_out(tmp_path / "autograder", autograder)
    doc = craig_student("correct", ADA)
    answers = {"answers.yaml": yaml.safe_dump(doc, sort_keys=False)}
    labels = set()
    for email in ("ann@uni.edu", "Ann@Uni.EDU", "  ANN@UNI.EDU "):
        submit(root, answers, {"users": [{"email": email, "id": 1, "name": "Ann"}]})
        run_autograder(root, log=lambda line: None)
        labels.add(results(root)["extra_data"]["variants"]["craig-6.7-planar-rr"])
    assert len(labels) == 1
    # `grade --roster`, the roster keyed by the e-mail address as the LMS wrote it: the same version
    klass = tmp_path / "class" / "ann"
    klass.mkdir(parents=True)
    (klass / "answers.yaml").write_text(answers["answers.yaml"])
    roster = tmp_path / "roster.csv"
    roster.write_text("id,name,login\nAnn@Uni.Edu,Ann Student,ann\n")
    secret = tmp_path / "secret"
    secret.write_bytes(SECRET)
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["grade", str(varied), "--submissions", str(tmp_path / "class"), "--roster", str(roster),
                                      "--out", str(out), "--secret-file", str(secret), "--cache", str(tmp_path / "cache")])
    assert result.exit_code == 0, result.output
    record = read_run(out).records["Ann@Uni.Edu"]
    assert {record["problems"]["craig-6.7-planar-rr"]["variant"]["label"]} == labels


def test_the_max_files_the_message_names_is_an_option_of_gradescope(tmp_path, key_file):
    autograder = tmp_path / "small.zip"
    result = CliRunner().invoke(cli, ["gradescope", str(SEEDS[0]), "-o", str(autograder), "--max-files", "2"])
    assert result.exit_code == 0, result.output
    root = lay_out(tmp_path / "autograder", autograder)
    q1 = (SOLUTIONS / "seed-q1-one-link.yaml").read_text()
    submit(root, {"a.yaml": q1, "b.yaml": q1, "c.yaml": q1}, ANN)
    run_autograder(root, log=lambda line: None)
    data = results(root)
    shown = data["output"].replace("\\", "")  # markdown escapes removed
    assert data["score"] == 0 and "the limit is 2" in shown and "raise it with --max-files" in shown
    submit(root, {"a.yaml": q1, "b.yaml": "notes: none\n"}, ANN)
    run_autograder(root, log=lambda line: None)
    assert results(root)["score"] == points(SEEDS[0])  # two files: within the raised limit


def test_a_huge_number_is_not_echoed_whole_into_results_json(seeds_zip, tmp_path, key_file):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    doc = yaml.safe_load((SOLUTIONS / "seed-q1-one-link.yaml").read_text())
    huge = "9" * 100_000
    doc["answers"]["wd1"] = [huge, 0, 0]
    submit(root, {"q1.yaml": yaml.safe_dump(doc)}, ANN)
    run_autograder(root, log=lambda line: None)
    text = (root / "results" / "results.json").read_text()
    results(root)
    assert "9" * 1001 not in text
    assert len(text) < 50_000
    outputs = " ".join(t["output"] for t in json.loads(text)["tests"]).replace("\\", "")
    assert re.search(r"9{900}… \((\d{6}) characters\)", outputs)  # cut, and its length stated


def test_the_autograder_log_escapes_control_characters_of_the_metadata(seeds_zip, tmp_path, key_file):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    submit(root, {"q1.yaml": (SOLUTIONS / "seed-q1-one-link.yaml").read_text()},
           {"users": [{"email": "ann\x1b[2J\r@uni.edu\x07", "id": 1, "name": "Ann"}]})
    lines = []
    run_autograder(root, log=lines.append)
    assert lines and not any(ch in line for line in lines for ch in "\x1b\r\x07")


def fake_python(folder: Path, version: str) -> Path:
    """A python3 that says it is ``version``: every ``-c`` check exits 0 (as an old Python's does)."""
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "python3"
    script.write_text(f'#!/bin/sh\nif [ "$1" = --version ]; then echo "Python {version}"; exit 0; fi\nexit 0\n')
    script.chmod(0o755)
    apt = folder / "apt-get"
    apt.write_text(f'#!/bin/sh\necho called >> "{folder}/apt-get.log"\n')
    apt.chmod(0o755)
    return script


def test_setup_refuses_a_python_older_than_the_pins_need_before_apt_get(seeds_zip, tmp_path):
    root = lay_out(tmp_path / "autograder", seeds_zip)
    config = json.loads((root / "source" / "robograde-autograder.json").read_text())
    floor = config["python_floor"]
    for pin in (root / "source" / "constraints.txt").read_text().split():  # every pinned version installs on it
        requires = importlib.metadata.metadata(pin.split("==")[0]).get("Requires-Python") or ""
        assert SpecifierSet(requires).contains(f"{floor}.0"), (pin, requires, floor)
    bin_dir = tmp_path / "bin"
    python = fake_python(bin_dir, "3.10.12")
    env = {"PATH": f"{bin_dir}:{os.environ['PATH']}", "ROBOGRADE_AUTOGRADER_ROOT": str(root), "ROBOGRADE_PYTHON": str(python)}
    p = subprocess.run(["bash", str(root / "source" / "setup.sh")], env=env, capture_output=True, text=True, check=False)
    assert p.returncode == 1
    assert f"needs Python {floor} or newer" in p.stderr and "3.10.12" in p.stderr and "base image" in p.stderr
    assert not (bin_dir / "apt-get.log").exists()  # refused before apt-get

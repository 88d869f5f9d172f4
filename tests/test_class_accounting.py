"""Batch grading never drops a student: every file of a class folder is graded or listed with its reason.

The answers are Craig's closed forms for Example 6.7 (the planar RR arm), typed in by hand:
M, V and G are correct; ``WRONG_G`` has the gravity sign flipped.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

import robograde.batch as batch
from conftest import PROBLEMS as PROBLEM_DIR
from robograde.commands import cli
from robograde.escape import markdown
from robograde.gradebook import feedback_names, merge_outputs, render_result
from robograde.roster import lms_name, read_roster, scan_class

PROBLEM = str(PROBLEM_DIR / "craig-6.7-planar-rr.yaml")
PID = "craig-6.7-planar-rr"

M = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
     ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]
V = ["-m2*l1*l2*sin(theta2)*theta2_dot^2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot",
     "m2*l1*l2*sin(theta2)*theta1_dot^2"]
G = ["m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)", "m2*l2*g*cos(theta1 + theta2)"]
WRONG_G = [f"-({e})" for e in G]
POINTS = {"M": 4, "V": 3, "G": 3}


def doc(problem=PID, student=None, **answers) -> dict:
    d = {"problem": problem}
    if student is not None:
        d["student"] = student
    d["answers"] = answers
    return d


def put(path: Path, data, fmt: str = "yaml") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "json":
        path.write_text(json.dumps(data, indent="\t"))  # tab-indented, as many editors write JSON
    elif isinstance(data, str):
        path.write_text(data)
    else:
        path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("cache"))


def grade(cache, klass, out, *extra, roster=None):
    args = ["grade", PROBLEM, "--submissions", str(klass), "--out", str(out), "--cache", cache, "--jobs", "1", *extra]
    if roster:
        args += ["--roster", str(roster)]
    return CliRunner().invoke(cli, args)


def rows(out: Path) -> dict[str, dict]:
    with open(out / "grades.csv", newline="") as handle:
        return {r["student"]: r for r in csv.DictReader(handle)}


def records(out: Path) -> dict[str, dict]:
    found = {}
    for f in (out / "records").glob("*.json"):
        r = json.loads(f.read_text())
        found[r["student"]] = r
    return found


def every_file(root: Path) -> list[str]:
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())


def assert_accounted_for(klass: Path, out: Path) -> dict:
    """Every file under the class folder was read for some student or is listed, with a reason, as not graded."""
    data = json.loads((out / "summary.json").read_text())
    read = {f for r in records(out).values() for f in r["files"]}
    listed = {e["file"]: e for e in data["not_graded"]}
    for e in data["not_graded"]:
        assert e["reason"], e
    for f in every_file(klass):
        covered = f in read or f in listed or any(k.endswith("/") and f.startswith(k) for k in listed)
        assert covered, f"{f} is neither graded nor listed"
    return data


# --------------------------------------------------------------------------- the class folder


def test_class_folder_with_lms_names_and_junk_is_fully_accounted_for(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada.YAML", doc(M=M, V=V, G=G))
    put(klass / "ben_12345_678_hw5.yaml", doc(M=M))  # Canvas: ben's first attempt ...
    put(klass / "ben_12345_678_hw5-1.yaml", doc(M=M, G=G))  # ... and his resubmission, which is graded
    put(klass / "cleo.json", doc(M=M, V=V), fmt="json")
    put(klass / "dan" / "answers.yml", doc(problem="craig-67", M=M))  # a mistyped problem id
    put(klass / "dan" / "notes.txt", "my working")
    put(klass / "eve" / "report.pdf", "%PDF")  # no submission file at all
    put(klass / "__MACOSX" / "._ada.YAML", "junk")
    put(klass / ".DS_Store", "junk")
    put(klass / "eve" / "Thumbs.db", "junk")
    put(klass / "desktop.ini", "junk")
    put(klass / "README.txt", "instructions")
    out = tmp_path / "out"
    result = grade(cache, klass, out)
    assert result.exit_code == 0, result.output

    assert set(rows(out)) == {"ada", "ben", "cleo", "dan", "eve"}
    totals = {s: float(r["total"]) for s, r in rows(out).items()}
    assert totals == {"ada": 10, "ben": 7, "cleo": 7, "dan": 0, "eve": 0}
    data = assert_accounted_for(klass, out)
    reasons = {e["file"]: e["reason"] for e in data["not_graded"]}
    assert "superseded by ben_12345_678_hw5-1.yaml" in reasons["ben_12345_678_hw5.yaml"]
    assert "metadata" in reasons["__MACOSX/"] and "metadata" in reasons[".DS_Store"]
    assert "metadata" in reasons["eve/Thumbs.db"] and "metadata" in reasons["desktop.ini"]
    assert ".txt" in reasons["dan/notes.txt"] and ".pdf" in reasons["eve/report.pdf"]
    assert reasons["dan/answers.yml"] == "an answer for 'craig-67' was found in dan/answers.yml; did you mean 'craig-6.7-planar-rr'?"
    assert data["no_submission"] == ["eve"]
    # the student's record says so at the problem, instead of "no submission"
    dan = records(out)["dan"]["problems"][PID]
    assert dan["reason"] == reasons["dan/answers.yml"]
    assert markdown("did you mean 'craig-6.7-planar-rr'?") in (out / "feedback" / "dan.md").read_text()  # escaped for Markdown
    for f in ("ben_12345_678_hw5.yaml", "__MACOSX/", ".DS_Store", "README.txt", "dan/notes.txt", "dan/answers.yml"):
        assert f"not graded: {f}" in result.stderr, f
    assert "1 student without a submission: eve" in result.stderr
    summary_md = (out / "summary.md").read_text()
    assert "## Files not graded" in summary_md and f"- {markdown('__MACOSX/')} (1 file):" in summary_md


def test_json_and_any_letter_case_of_yaml_are_read_and_lists_of_documents_too(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada" / "A.Yml", doc(M=M))
    put(klass / "ada" / "b.json", doc(G=G), fmt="json")
    put(klass / "ben.json", [doc(M=M), doc(V=V)], fmt="json")  # a JSON list of submissions, like --- documents
    out = tmp_path / "out"
    result = grade(cache, klass, out)
    assert result.exit_code == 0, result.output
    assert {s: float(r["total"]) for s, r in rows(out).items()} == {"ada": 7, "ben": 7}
    assert records(out)["ada"]["files"] == ["ada/A.Yml", "ada/b.json"]


def test_canvas_resubmissions_the_highest_attempt_then_the_highest_suffix_wins(tmp_path):
    for name in ("ben_12345_700_hw5.yaml", "ben_12345_690_hw5-2.yaml", "ben_12345_695_hw5-1.yaml",
                 "ben_12345_701_q2.yaml", "ben_LATE_12345_702_q2.yaml", "ann_777_1_hw5.yaml",
                 # the issue's own example: one attachment id, re-uploaded under -1
                 "cy_42_678_hw5.yaml", "cy_42_678_hw5-1.yaml",
                 # a newer attempt under the plain name beats an older -1
                 "dee_222_100_hw5-1.yaml", "dee_222_200_hw5.yaml",
                 # -1 and -2 without the plain name: two parts of one submission, both graded
                 "eve_333_10_hw5-1.yaml", "eve_333_11_hw5-2.yaml"):
        put(tmp_path / name, doc(M=M))
    scan = scan_class(tmp_path)
    students = dict(scan.students)
    assert set(students) == {"ann", "ben", "cy", "dee", "eve"}
    assert [f.name for f in students["ben"]] == ["ben_12345_700_hw5.yaml", "ben_LATE_12345_702_q2.yaml"]
    assert [f.name for f in students["cy"]] == ["cy_42_678_hw5-1.yaml"]
    assert [f.name for f in students["dee"]] == ["dee_222_200_hw5.yaml"]
    assert [f.name for f in students["eve"]] == ["eve_333_10_hw5-1.yaml", "eve_333_11_hw5-2.yaml"]
    superseded = {e["file"] for e in scan.not_graded}
    assert superseded == {"ben_12345_690_hw5-2.yaml", "ben_12345_695_hw5-1.yaml", "ben_12345_701_q2.yaml",
                          "cy_42_678_hw5.yaml", "dee_222_100_hw5-1.yaml"}


def test_two_lms_users_with_one_name_are_not_merged():
    assert lms_name("ben_12345_1_hw5.yaml", is_file=True).person != lms_name("ben_999_1_hw5.yaml", is_file=True).person


def test_two_canvas_users_sharing_a_login_stay_two_students(tmp_path):
    put(tmp_path / "ben_12345_1_hw5.yaml", doc(M=M))
    put(tmp_path / "ben_999_2_hw5.yaml", doc(M=M))
    assert [s for s, _ in scan_class(tmp_path).students] == ["ben-12345", "ben-999"]


# --------------------------------------------------------------------------- rosters


CANVAS_EXPORT = (
    "Student,ID,SIS User ID,SIS Login ID,Section,HW5 (4411)\n"
    "    Points Possible,,,,,16\n"
    '"Lovelace, Ada",501,0012345,ada,CIS 545 001,\n'
    '"Hopper, Grace",502,0012346,ghopper,CIS 545 001,\n'
    '"Turing, Alan",503,0012347,aturing,CIS 545 002,\n'
)


def test_canvas_roster_maps_download_names_and_logins_and_reports_the_rest(cache, tmp_path):
    roster = tmp_path / "gradebook.csv"
    roster.write_text(CANVAS_EXPORT)
    klass = tmp_path / "class"
    put(klass / "lovelaceada_501_9001_hw5.yaml", doc(M=M, G=G))  # Canvas download name: user id 501
    put(klass / "lovelaceada_501_9002_hw5-1.yaml", doc(M=M, V=V, G=G))  # her resubmission
    put(klass / "ghopper" / "answers.yaml", doc(M=M))  # a folder named by login
    put(klass / "zed.yaml", doc(M=M))  # nobody on the roster
    put(klass / "mallory" / "answers.yaml", doc(M=M))
    out = tmp_path / "out"
    result = grade(cache, klass, out, roster=roster)
    assert result.exit_code == 0, result.output
    grades = rows(out)
    assert set(grades) == {"0012345", "0012346", "0012347"}  # roster ids, as written (leading zeros kept)
    assert (float(grades["0012345"]["total"]), float(grades["0012346"]["total"]), float(grades["0012347"]["total"])) == (10, 4, 0)
    data = assert_accounted_for(klass, out)
    unmatched = {e["file"]: e for e in data["not_graded"] if "roster" in e["reason"]}
    assert set(unmatched) == {"zed.yaml", "mallory/"} and unmatched["mallory/"]["files"] == 1
    assert all(e["student"] is None for e in unmatched.values())
    assert data["no_submission"] == ["0012347"]
    turing = records(out)["0012347"]["problems"][PID]
    assert turing["status"] == "missing" and turing["reason"] == "no submission for this problem"
    assert "not graded: zed.yaml: matches no entry of the roster gradebook.csv" in result.stderr


def test_moodle_roster_maps_moodle_download_names_and_folders(tmp_path):
    roster = tmp_path / "moodle.csv"
    roster.write_text(
        "First name,Last name,ID number,Institution,Department,Email address,Username\n"
        "Ada,Lovelace,S100,Uni,EE,ada@uni.edu,alovelace\n"
        "Grace,Hopper,S200,Uni,EE,grace@uni.edu,ghopper\n"
        "Alan,Turing,,Uni,EE,alan@uni.edu,aturing\n"
    )
    klass = tmp_path / "class"
    put(klass / "Ada Lovelace_1234_assignsubmission_file_hw5.yaml", doc(M=M))
    put(klass / "Grace Hopper_1240_assignsubmission_file" / "hw5.yaml", doc(M=M))
    put(klass / "Grace Hopper_1240_assignsubmission_onlinetext_onlinetext.html", "<p>see file</p>")
    scan = scan_class(klass, roster=read_roster(roster))
    students = dict(scan.students)
    assert set(students) == {"S100", "S200", "aturing"}  # no ID number: the username
    assert [f.name for f in students["S100"]] == ["Ada Lovelace_1234_assignsubmission_file_hw5.yaml"]
    assert [f.name for f in students["S200"]] == ["Grace Hopper_1240_assignsubmission_file/hw5.yaml"]
    assert students["aturing"] == ()
    html = next(e for e in scan.not_graded if e["file"].endswith(".html"))
    assert html["student"] == "S200" and ".html" in html["reason"]


def test_robograde_roster_columns_and_bad_rosters(tmp_path):
    good = tmp_path / "roster.csv"
    good.write_text("id,name,login,email\n007,Ada Lovelace,ada,ada@uni.edu\n")
    entry = read_roster(good).entries[0]
    assert entry.id == "007" and {"ada", "ada@uni.edu", "Ada Lovelace"} <= set(entry.keys)
    bad = tmp_path / "bad.csv"
    bad.write_text("who,what\nada,1\n")
    result = CliRunner().invoke(cli, ["grade", PROBLEM, "-s", str(tmp_path), "-o", str(tmp_path / "o"), "--roster", str(bad)])
    assert result.exit_code == 2 and "unrecognised roster columns" in result.output and "Traceback" not in result.output
    twice = tmp_path / "twice.csv"
    twice.write_text("id,name\nada,Ada\nada,Ada again\n")
    with pytest.raises(Exception, match="row 3: student id 'ada' is also on row 2"):
        read_roster(twice)


def test_student_key_that_disagrees_with_the_folder_is_reported_and_the_folder_decides(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada" / "a.yaml", doc(student="grace", M=M))
    put(klass / "ben.yaml", doc(student="your-id", M=M))  # the template's placeholder is no claim
    put(klass / "cleo.yaml", doc(student="Cleo", M=M))  # the same id up to letter case
    out = tmp_path / "out"
    result = grade(cache, klass, out)
    assert result.exit_code == 0, result.output
    data = json.loads((out / "summary.json").read_text())
    assert data["identity"] == [{"student": "ada", "file": "ada/a.yaml", "claimed": "grace"}]
    assert set(rows(out)) == {"ada", "ben", "cleo"}
    assert "ada/a.yaml: student: 'grace' is not 'ada'; graded as ada" in result.stderr
    assert "`student: grace`" in (out / "summary.md").read_text()


# --------------------------------------------------------------------------- one student's files


@pytest.fixture(scope="module")
def craig(cache):
    problems = batch.load_problems([PROBLEM])
    ref, _ = batch.ReferenceCache(cache).reference(problems[PID])
    return problems, {PID: ref}


def grade_files(craig, *files):
    problems, refs = craig
    return batch.grade_student("ada", [str(f) for f in files], problems, refs, render=render_result, time_limit=30)


def scores(record) -> dict[str, float]:
    return {q["id"]: q["score"] for q in record["problems"][PID]["result"]["questions"]}


def test_problem_split_over_two_files_is_merged_question_by_question(craig, tmp_path):
    record = grade_files(craig, put(tmp_path / "mass.yaml", doc(M=M)), put(tmp_path / "rest.yaml", doc(V=V, G=G)))
    entry = record["problems"][PID]
    assert entry["status"] == "graded" and "clashes" not in entry
    assert {q: s for q, s in scores(record).items() if s} == POINTS
    assert entry["sources"] == ["mass.yaml", "rest.yaml"]


def test_question_answered_in_two_files_is_invalid_naming_both_and_the_rest_is_graded(craig, tmp_path):
    record = grade_files(craig, put(tmp_path / "a.yaml", doc(M=M, G=G)), put(tmp_path / "b.yaml", doc(G=WRONG_G, V=V)))
    entry = record["problems"][PID]
    assert entry["clashes"] == {"G": ["a.yaml", "b.yaml"]}
    g = next(q for q in entry["result"]["questions"] if q["id"] == "G")
    assert g["verdict"] == "invalid" and "a.yaml" in " ".join(g["feedback"]) and "b.yaml" in " ".join(g["feedback"])
    assert scores(record)["M"] == 4 and scores(record)["V"] == 3 and scores(record)["G"] == 0


def test_two_documents_of_one_file_merge_like_two_files(craig, tmp_path):
    path = tmp_path / "all.yaml"
    path.write_text(yaml.safe_dump_all([doc(M=M), doc(G=G)], sort_keys=False))
    assert {q: s for q, s in scores(grade_files(craig, path)).items() if s} == {"M": 4, "G": 3}


def test_unusable_file_error_appears_once_in_the_feedback(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada" / "broken.yaml", "problem: craig-6.7-planar-rr\nanswers: {M: [[1, 2], [3\n")
    out = tmp_path / "out"
    result = grade(cache, klass, out, "--junit", str(tmp_path / "junit.xml"))
    assert result.exit_code == 0, result.output
    md = (out / "feedback" / "ada.md").read_text()
    assert md.count("invalid YAML") == 1, md
    assert "1 student with unusable files" in result.output and "graded 1 student," in result.output
    assert "1 student;" in (out / "summary.md").read_text()
    assert "invalid YAML" in (tmp_path / "junit.xml").read_text()  # machine outputs still carry the reason


# --------------------------------------------------------------------------- stale outputs and merge


def three_students(klass: Path) -> None:
    put(klass / "ada.yaml", doc(M=M))
    put(klass / "ben.yaml", doc(M=M, G=G))
    put(klass / "cleo.yaml", doc(V=V))


def test_rerun_after_removing_a_student_leaves_no_trace(cache, tmp_path):
    klass, out = tmp_path / "class", tmp_path / "out"
    three_students(klass)
    assert grade(cache, klass, out).exit_code == 0
    assert (out / "feedback" / "ben.md").exists()
    (klass / "ben.yaml").unlink()
    result = grade(cache, klass, out)
    assert result.exit_code == 0, result.output
    assert "removed the records of 1 student no longer in the class: ben" in result.stderr
    assert set(rows(out)) == {"ada", "cleo"} and set(records(out)) == {"ada", "cleo"}
    assert sorted(f.name for f in (out / "feedback").iterdir()) == ["ada.html", "ada.json", "ada.md", "cleo.html", "cleo.json", "cleo.md"]
    assert "ben" not in (out / "summary.json").read_text()
    assert "reused 2 from the previous run" in result.output


def test_merge_after_removing_a_student_leaves_no_trace(cache, tmp_path):
    klass = tmp_path / "class"
    three_students(klass)
    shards = [tmp_path / "s1", tmp_path / "s2"]
    merged = tmp_path / "merged"
    for k, s in enumerate(shards, start=1):
        assert grade(cache, klass, s, "--shard", f"{k}/2").exit_code == 0
    assert CliRunner().invoke(cli, ["merge", *map(str, shards), "--out", str(merged)]).exit_code == 0
    assert set(rows(merged)) == {"ada", "ben", "cleo"}
    old_record = next((s / "records" / f) for s in shards for f in os.listdir(s / "records") if f.startswith("ben-"))
    kept = tmp_path / "ben-record.json"
    shutil.copy(old_record, kept)
    (klass / "ben.yaml").unlink()
    for k, s in enumerate(shards, start=1):
        assert grade(cache, klass, s, "--shard", f"{k}/2").exit_code == 0
    shutil.copy(kept, shards[0] / "records" / kept.name)  # a stale record left behind in a shard folder
    result = CliRunner().invoke(cli, ["merge", *map(str, shards), "--out", str(merged)])
    assert result.exit_code == 0, result.output
    assert "ignored 1 stale record" in result.stderr
    assert set(rows(merged)) == {"ada", "cleo"} and set(records(merged)) == {"ada", "cleo"}
    assert not list((merged / "feedback").glob("ben*"))
    one_run = tmp_path / "one"
    assert grade(cache, klass, one_run).exit_code == 0
    assert (merged / "grades.csv").read_bytes() == (one_run / "grades.csv").read_bytes()
    assert (merged / "summary.json").read_bytes() == (one_run / "summary.json").read_bytes()


def test_merge_of_conflicting_records_exits_2_naming_both_folders(cache, tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    put(tmp_path / "c1" / "ada.yaml", doc(M=M))
    put(tmp_path / "c2" / "ada.yaml", doc(M=M, G=G))
    assert grade(cache, tmp_path / "c1", first).exit_code == 0
    assert grade(cache, tmp_path / "c2", second).exit_code == 0
    for order in ([first, second], [second, first]):
        result = CliRunner().invoke(cli, ["merge", *map(str, order), "--out", str(tmp_path / "m")])
        assert result.exit_code == 2, result.output
        assert str(first) in result.output and str(second) in result.output and "'ada'" in result.output
    same = CliRunner().invoke(cli, ["merge", str(first), str(first), "--out", str(tmp_path / "m")])
    assert same.exit_code == 0 and "merged 1 student from 2 folders" in same.output


def test_merge_refuses_a_folder_whose_run_did_not_finish(cache, tmp_path):
    klass, out = tmp_path / "class", tmp_path / "out"
    three_students(klass)
    assert grade(cache, klass, out).exit_code == 0
    next((out / "records").glob("ben-*.json")).unlink()  # as if the run had stopped before ben
    with pytest.raises(Exception, match="did not finish: 1 student without a current record \\(ben\\)"):
        merge_outputs([str(out)], str(tmp_path / "m"))


def test_feedback_file_names_never_collide():
    names = feedback_names(["ada", "Ada", "a b", "a_b", "ben"])
    assert names["ben"] == "ben" and len({n.casefold() for n in names.values()}) == 5



def test_output_folder_inside_the_class_folder_is_refused(cache, tmp_path):
    put(tmp_path / "ada.yaml", doc(M=M))
    out = tmp_path / "out"
    result = grade(cache, tmp_path, out)
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "--out: is inside the --submissions folder" in result.output and "put it outside" in result.output
    assert not (out / "records").exists()


def test_answers_under_another_key_are_listed_in_the_class_summary(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada.yaml", doc(m=M, V=V, G=G))
    put(klass / "ben.yaml", doc(M=M, V=V, gravity=G))
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["answer_keys"] == [
        {"student": "ada", "problem": PID, "question": "M", "key": "m", "read": True},
        {"student": "ben", "problem": PID, "question": "G", "key": "gravity", "read": False},
    ]
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "- ada: craig-6.7-planar-rr: `m:` read as question M (letter case)" in md
    assert "- ben: craig-6.7-planar-rr: `gravity:` not graded; probably meant for question G" in md
    assert "ben: craig-6.7-planar-rr: answer under 'gravity' not graded; did you mean 'G'?" in result.output
    assert rows(tmp_path / "out")["ada"][f"{PID}:M"] == "4"


def test_a_copied_file_with_the_same_answers_is_not_a_clash(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada" / "hw.yaml", doc(M=M, V=V, G=G))
    put(klass / "ada" / "hw (1).yaml", doc(M=M, G=G))  # a second download of the same work
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert rows(tmp_path / "out")["ada"]["total"] == "10"
    assert "answered more than once" not in (tmp_path / "out" / "summary.md").read_text()


def test_an_answer_given_alike_in_two_files_is_graded_once_and_the_feedback_says_so(cache, tmp_path):
    """Two spellings that read alike (c12 and cos(theta1 + theta2)) are one answer: graded once, and
    the student is told which files gave it, so no file passes unmentioned."""
    klass = tmp_path / "class"
    g_c12 = [G[0].replace("cos(theta1 + theta2)", "c12"), G[1].replace("cos(theta1 + theta2)", "c12")]
    assert g_c12 != G  # the two files really are written differently
    put(klass / "eve" / "a.yaml", doc(M=M, G=G))
    put(klass / "eve" / "b.yaml", doc(V=V, G=g_c12))
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert rows(tmp_path / "out")["eve"]["total"] == "10"
    feedback = next((tmp_path / "out" / "feedback").glob("eve*")).read_text()
    assert "G is answered alike in eve/a.yaml and eve/b.yaml; graded once." in feedback


def test_grade_reveal_writes_the_expected_answer_of_a_wrong_entry_and_scores_the_same(cache, tmp_path):
    """After the deadline: --reveal adds the expected answer to the feedback of a wrong entry (Craig
    6.7's G[1] by hand, eq. 6.60: m2 l2 g c12 + (m1 + m2) l1 g c1); the scores do not change."""
    import json

    import sympy as sp

    klass = tmp_path / "class"
    put(klass / "ann.yaml", doc(M=M, V=V, G=["-(" + G[0] + ")", G[1]]))
    quiet = grade(cache, klass, tmp_path / "quiet")
    shown = grade(cache, klass, tmp_path / "shown", "--reveal")
    assert quiet.exit_code == shown.exit_code == 0, shown.output
    assert rows(tmp_path / "quiet")["ann"]["total"] == rows(tmp_path / "shown")["ann"]["total"]
    assert "Expected:" not in next((tmp_path / "quiet" / "feedback").glob("ann*")).read_text()
    record = json.loads(next((tmp_path / "shown" / "records").glob("ann*.json")).read_text())
    lines = [f for q in record["problems"][PID]["result"]["questions"] if q["id"] == "G" for f in q["feedback"]]
    expected = next(line for line in lines if line.startswith("G[1]:")).split(" Expected: ", 1)[1].rstrip(".")
    g, l1, l2, m1, m2, t1, t2 = sp.symbols("g l1 l2 m1 m2 theta1 theta2")
    names = {s.name: s for s in (g, l1, l2, m1, m2, t1, t2)}
    by_hand = m2 * l2 * g * sp.cos(t1 + t2) + (m1 + m2) * l1 * g * sp.cos(t1)
    assert sp.simplify(sp.sympify(expected, locals=names) - by_hand) == 0  # trusted: robograde's own key

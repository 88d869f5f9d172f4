"""`robograde export`: a graded class in Canvas's, Moodle's and Blackboard's own import formats.

The class is graded here with `robograde grade`; the expected scores come from the problem
files' points (a course reference solution earns every point of its problem, a problem not
handed in earns none), never from robograde's own outputs.
"""

from __future__ import annotations

import csv
import io
import shutil

import pytest
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS, SOLUTIONS
from robograde.commands import cli
from robograde.lmsexport import LmsExport

SEED = ["seed-q1-one-link", "seed-q2-pr"]


def points(name: str) -> float:
    """A problem's maximum, read from its file (the sum of its questions' points)."""
    return sum(q["points"] for q in yaml.safe_load((PROBLEMS / f"{name}.yaml").read_text())["questions"])


FULL = points("seed-q1-one-link") + points("seed-q2-pr")
Q1_ONLY = points("seed-q1-one-link")

CANVAS = (
    "Student,ID,SIS User ID,SIS Login ID,Section,HW4 (4411)\n"
    "    Points Possible,,,,,15\n"
    '"Lovelace, Ada",501,0012345,ada,EE 368 001,\n'
    '"Hopper, Grace",502,0012346,ghopper,EE 368 002,\n'
    '"Turing, Alan",503,0012347,aturing,EE 368 001,\n'
)
MOODLE = (
    "First name,Last name,ID number,Institution,Department,Email address,Username\n"
    "Ada,Lovelace,S100,Uni,EE,ada@uni.edu,ada\n"
    "Grace,Hopper,S200,Uni,EE,grace@uni.edu,ghopper\n"
    "Alan,Turing,S300,Uni,EE,alan@uni.edu,aturing\n"
)
BLACKBOARD = (
    '"Last Name","First Name","Username","Student ID","Last Access","Availability"\n'
    '"Lovelace","Ada","ada","0012345","2026-12-01 10:00:00","Available"\n'
    '"Hopper","Grace","ghopper","0012346","2026-12-01 11:00:00","Available"\n'
    '"Turing","Alan","aturing","0012347","","Available"\n'
)


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.fixture
def graded(tmp_path, monkeypatch):
    """A class graded without a roster: ada hands in both problems right, ghopper only the first,
    zed (on no roster) both; aturing hands in nothing. Folders are named by LMS login."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    klass = tmp_path / "class"
    for student, names in {"ada": SEED, "ghopper": SEED[:1], "zed": SEED}.items():
        (klass / student).mkdir(parents=True)
        for name in names:
            shutil.copy(SOLUTIONS / f"{name}.yaml", klass / student)
    for name, text in {"canvas.csv": CANVAS, "moodle.csv": MOODLE, "blackboard.csv": BLACKBOARD}.items():
        (tmp_path / name).write_text(text)
    out = tmp_path / "out"
    result = run("grade", *(PROBLEMS / f"{n}.yaml" for n in SEED), "--submissions", klass, "--out", out, "--jobs", "1")
    assert result.exit_code == 0, result.output
    return tmp_path


def read_csv(path):
    text = path.read_text(encoding="utf-8")
    return list(csv.reader(io.StringIO(text, newline="")))


def test_canvas_export_has_canvas_columns_the_points_row_and_each_roster_students_total(graded):
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv",
                 "--assignment", "HW4 (4411)", "-o", graded / "hw4.csv")
    rows = read_csv(graded / "hw4.csv")
    assert rows[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "HW4 (4411)"]
    assert rows[1][0] == "Points Possible" and float(rows[1][5]) == FULL
    body = {r[2]: r for r in rows[2:]}
    assert list(body) == ["0012345", "0012346", "0012347"]  # roster order, leading zeros kept
    assert body["0012345"][:5] == ["Lovelace, Ada", "501", "0012345", "ada", "EE 368 001"]
    assert float(body["0012345"][5]) == FULL
    assert float(body["0012346"][5]) == Q1_ONLY  # the second problem not handed in: none of its points
    assert body["0012347"][5] == ""  # no submission: blank by default
    assert result.exit_code == 1  # zed was graded but is on no roster (below)


def test_a_roster_student_without_a_submission_gets_zero_when_asked(graded):
    run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "--missing", "zero", "-o", graded / "a.csv")
    turing = next(r for r in read_csv(graded / "a.csv") if r[2] == "0012347")
    assert turing[5] == "0"


def test_a_graded_student_not_on_the_roster_is_listed_and_the_file_still_written(graded):
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", graded / "a.csv")
    assert result.exit_code == 1
    assert "left out: zed: not on the roster" in result.stderr
    assert "1 roster student without a submission gets a blank cell: 0012347" in result.stderr
    assert "zed" not in (graded / "a.csv").read_text()
    assert len(read_csv(graded / "a.csv")) == 2 + 3  # header, points, one row per roster student


def test_every_graded_student_on_the_roster_exits_0(graded):
    shutil.rmtree(graded / "class" / "zed")
    assert run("grade", *(PROBLEMS / f"{n}.yaml" for n in SEED), "--submissions", graded / "class", "--out", graded / "out",
               "--jobs", "1").exit_code == 0
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", graded / "a.csv")
    assert result.exit_code == 0, result.output
    assert "left out" not in result.stderr


def test_graded_with_the_roster_a_student_without_files_is_missing_not_ungraded(graded):
    out = graded / "out-roster"
    shutil.rmtree(graded / "class" / "zed")
    assert run("grade", *(PROBLEMS / f"{n}.yaml" for n in SEED), "--submissions", graded / "class", "--roster",
               graded / "canvas.csv", "--out", out, "--jobs", "1").exit_code == 0
    export = LmsExport.from_output(out, lms="canvas", roster=graded / "canvas.csv", missing="zero")
    assert export.missing == ("0012347",) and export.ungraded == ()
    assert export.scored == ("0012345", "0012346") and export.left_out == ()
    assert [r[5] for r in export.rows] == [str(int(FULL)), str(int(FULL)), str(int(Q1_ONLY)), "0"]


def test_moodle_export_keeps_the_identifier_columns_moodle_maps_on_import(graded):
    run("export", graded / "out", "--lms", "moodle", "--roster", graded / "moodle.csv", "--assignment", "HW4", "-o", graded / "m.csv")
    rows = read_csv(graded / "m.csv")
    assert rows[0] == ["First name", "Last name", "ID number", "Email address", "Username", "HW4"]
    body = {r[2]: r for r in rows[1:]}  # no points row: every row is a user
    assert body["S100"][:5] == ["Ada", "Lovelace", "S100", "ada@uni.edu", "ada"]
    assert (float(body["S100"][5]), float(body["S200"][5]), body["S300"][5]) == (FULL, Q1_ONLY, "")


def test_blackboard_export_is_keyed_by_username_with_every_cell_quoted(graded):
    run("export", graded / "out", "--lms", "blackboard", "--roster", graded / "blackboard.csv", "--assignment", "HW4",
        "-o", graded / "b.csv")
    text = (graded / "b.csv").read_text()
    assert text.splitlines()[0] == '"Last Name","First Name","Username","Student ID","HW4"'
    assert all(cell.startswith('"') and cell.endswith('"') for line in text.splitlines() for cell in line.split(","))
    body = {r[2]: r for r in read_csv(graded / "b.csv")[1:]}
    assert body["ada"][:4] == ["Lovelace", "Ada", "ada", "0012345"]
    assert (float(body["ada"][4]), float(body["ghopper"][4]), body["aturing"][4]) == (FULL, Q1_ONLY, "")


def test_the_default_column_is_the_problem_ids(graded):
    export = LmsExport.from_output(graded / "out", lms="moodle", roster=graded / "moodle.csv")
    assert export.header[-1] == "seed-q1-one-link + seed-q2-pr"


def test_export_is_byte_identical_when_run_again(graded):
    args = ("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv")
    run(*args, "-o", graded / "1.csv")
    run(*args, "-o", graded / "2.csv")
    assert (graded / "1.csv").read_bytes() == (graded / "2.csv").read_bytes()
    assert b"\r\n" in (graded / "1.csv").read_bytes()  # RFC 4180 line ends


def test_records_not_signed_with_this_users_key_are_never_exported(graded, monkeypatch, tmp_path):
    monkeypatch.setenv("ROBOGRADE_CACHE_KEY_FILE", str(tmp_path / "another-key"))  # another user, another machine
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", graded / "a.csv")
    assert result.exit_code == 2
    assert "signed with this user's key" in result.output and "ROBOGRADE_CACHE_KEY_FILE" in result.output
    assert not (graded / "a.csv").exists()


def test_a_record_changed_by_hand_is_never_exported(graded):
    record = next((graded / "out" / "records").glob("ghopper-*.json"))
    record.write_text(record.read_text().replace('"score": 0', '"score": 10', 1))
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", graded / "a.csv")
    assert result.exit_code == 2 and not (graded / "a.csv").exists()


@pytest.mark.parametrize("lms,roster", [("canvas", "moodle.csv"), ("moodle", "canvas.csv"), ("blackboard", "canvas.csv")])
def test_a_roster_exported_by_another_lms_is_refused(graded, lms, roster):
    result = run("export", graded / "out", "--lms", lms, "--roster", graded / roster, "-o", graded / "a.csv")
    assert result.exit_code == 2 and f"--lms {lms} needs" in result.output
    assert not (graded / "a.csv").exists()


def test_two_graded_students_naming_one_roster_student_get_no_guessed_score(graded):
    shutil.copytree(graded / "class" / "ada", graded / "class" / "Ada Lovelace")  # her name, as a second folder
    run("grade", *(PROBLEMS / f"{n}.yaml" for n in SEED), "--submissions", graded / "class", "--out", graded / "out", "--jobs", "1")
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "--missing", "zero",
                 "-o", graded / "a.csv")
    assert result.exit_code == 1
    assert "'Ada Lovelace', 'ada' all match roster student '0012345'" in result.stderr
    ada = next(r for r in read_csv(graded / "a.csv") if r[2] == "0012345")
    assert ada[5] == ""  # neither record's score, and not the --missing 0 either


def test_an_output_folder_that_is_not_one_is_refused(tmp_path, graded):
    (tmp_path / "empty").mkdir()
    result = run("export", tmp_path / "empty", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", tmp_path / "a.csv")
    assert result.exit_code == 2 and "not a robograde output folder" in result.output


def test_an_unwritable_output_file_is_one_clear_error(graded):
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", graded / "no" / "a.csv")
    assert result.exit_code == 2 and "cannot write the gradebook export" in result.output
    assert "Traceback" not in result.output


def test_a_student_whose_files_cannot_be_used_is_scored_not_missing(graded):
    (graded / "class" / "aturing").mkdir()
    (graded / "class" / "aturing" / "hw.yaml").write_text("problem: [unclosed\n")  # not YAML: nothing usable, no points
    assert run("grade", *(PROBLEMS / f"{n}.yaml" for n in SEED), "--submissions", graded / "class", "--out", graded / "out",
               "--jobs", "1").exit_code == 0
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "-o", graded / "a.csv")
    turing = next(r for r in read_csv(graded / "a.csv") if r[2] == "0012347")
    assert turing[5] == "0"  # handed in, unusable: 0 points graded, not a blank "no submission"
    assert "1 student with files that could not be used" in result.stderr and "0012347" in result.stderr


# ---------------------------------------------------------------------------- the LMS's keys, as it wrote them


def test_key_columns_are_copied_byte_for_byte_so_the_lms_still_matches_each_row(graded):
    canvas = (CANVAS.replace(",0012345,", ",+0012345,").replace(",0012346,", ",-1002,")
              .replace('"Turing, Alan"', "\"=cmd|' /C calc'!A0\""))
    (graded / "canvas.csv").write_text(canvas)
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "--assignment", "HW4",
                 "-o", graded / "c.csv")
    assert result.exit_code == 1, result.output  # zed is on no roster
    rows = read_csv(graded / "c.csv")
    sis = [r[2] for r in rows[2:]]
    assert sis == ["+0012345", "-1002", "0012347"]  # as Canvas exported them: Canvas matches on them
    assert rows[4][0] == "'=cmd|' /C calc'!A0"  # a name is free text: neutralised for spreadsheets
    moodle = MOODLE.replace(",S100,", ",-1002,").replace("Grace,", "+Grace,", 1)
    (graded / "moodle.csv").write_text(moodle)
    run("export", graded / "out", "--lms", "moodle", "--roster", graded / "moodle.csv", "--assignment", "HW4", "-o", graded / "m.csv")
    body = {r[4]: r for r in read_csv(graded / "m.csv")[1:]}
    assert body["ada"][2] == "-1002" and float(body["ada"][5]) == FULL
    assert body["ghopper"][0] == "'+Grace"


def test_a_key_cell_that_a_spreadsheet_would_run_is_copied_and_reported(graded):
    (graded / "canvas.csv").write_text(CANVAS.replace(",0012345,", ",=0012345,"))
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "--assignment", "HW4",
                 "-o", graded / "c.csv")
    rows = read_csv(graded / "c.csv")
    assert rows[2][2] == "=0012345" and float(rows[2][5]) == FULL
    assert "1 key cell of the roster starts with '='" in result.output and "do not open it in a spreadsheet" in result.output


def test_blackboards_default_download_utf16_tab_separated_is_read_as_its_csv(graded):
    (graded / "grade-center.xls").write_bytes(BLACKBOARD.replace('","', '"\t"').encode("utf-16"))  # BOM, then UTF-16
    for roster, out in (("blackboard.csv", "b.csv"), ("grade-center.xls", "b16.csv")):
        result = run("export", graded / "out", "--lms", "blackboard", "--roster", graded / roster, "--assignment", "HW4",
                     "-o", graded / out)
        assert result.exit_code == 1 and "zed" in result.output, result.output  # zed is on no roster
    assert (graded / "b16.csv").read_bytes() == (graded / "b.csv").read_bytes()
    (graded / "latin1.csv").write_bytes(BLACKBOARD.replace("Ada", "Adà").encode("latin-1"))
    result = run("export", graded / "out", "--lms", "blackboard", "--roster", graded / "latin1.csv", "-o", graded / "x.csv")
    assert result.exit_code == 2 and "neither UTF-8 nor UTF-16" in result.output and "CSV (UTF-8)" in result.output


def test_one_problem_of_a_run_is_exported_as_its_own_assignment(graded):
    """--problem seed-q2-pr: out of Q-2's points (read from its file); ghopper, who handed in only Q-1, scores 0."""
    result = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "--problem", "seed-q2-pr",
                 "-o", graded / "q2.csv")
    rows = read_csv(graded / "q2.csv")
    assert rows[0][5] == "seed-q2-pr" and float(rows[1][5]) == points("seed-q2-pr")
    body = {r[2]: r for r in rows[2:]}
    assert float(body["0012345"][5]) == points("seed-q2-pr") and float(body["0012346"][5]) == 0
    assert result.exit_code == 1  # zed is still on no roster
    unknown = run("export", graded / "out", "--lms", "canvas", "--roster", graded / "canvas.csv", "--problem", "hw9",
                  "-o", graded / "x.csv")
    assert unknown.exit_code == 2 and "'hw9' is not a problem of this run" in unknown.output
    assert not (graded / "x.csv").exists()

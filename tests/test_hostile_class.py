"""A class folder students have tampered with: every attack of issue 9 reproduced, each with its test.

What a student can put in a collected class folder (odd file names, links, FIFOs, huge files,
files posing as someone else's, forged records, a poisoned reference cache) must neither stop
the batch nor change anyone else's grade. The answers are Craig's closed forms for Example 6.7
(the planar RR arm), typed in by hand; ``WRONG_G`` has the gravity sign flipped.
"""

from __future__ import annotations

import csv
import json
import os
import resource
import shutil
import signal
import stat
import subprocess
import sys
import time
import unicodedata
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

import robograde.batch as batch
from conftest import PROBLEMS as PROBLEM_DIR
from robograde.commands import cli
from robograde.roster import lookalike_ids, scan_class, shown, skeleton

PROBLEM = str(PROBLEM_DIR / "craig-6.7-planar-rr.yaml")
PID = "craig-6.7-planar-rr"

M = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
     ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]
V = ["-m2*l1*l2*sin(theta2)*theta2_dot^2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot",
     "m2*l1*l2*sin(theta2)*theta1_dot^2"]
G = ["m2*l2*g*cos(theta1+theta2) + (m1+m2)*l1*g*cos(theta1)", "m2*l2*g*cos(theta1+theta2)"]
WRONG_G = [f"-({e})" for e in G]
ZERO = {"M": [[0, 0], [0, 0]], "V": [0, 0], "G": [0, 0]}
FULL = 10.0  # M 4 + V 3 + G 3 (the problem's other questions are not answered by anyone here)


# --------------------------------------------------------------------------- helpers


@pytest.fixture(autouse=True)
def private_key(tmp_path_factory, monkeypatch):
    """Every test signs with a key of its own session, never the user's real one."""
    key = tmp_path_factory.getbasetemp() / "keys" / "cache-key"
    monkeypatch.setenv(batch.KEY_ENV, str(key))
    return key


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("cache"))


def answers(**qs) -> str:
    return yaml.safe_dump({"problem": PID, "answers": qs}, sort_keys=False)


def put(path: Path | bytes, text: str) -> None:
    p = os.fsencode(path)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "w", encoding="utf-8") as handle:
        handle.write(text)


def grade(cache, klass, out, *extra):
    args = ["grade", PROBLEM, "--submissions", str(klass), "--out", str(out), "--cache", cache, "--jobs", "1", *extra]
    return CliRunner().invoke(cli, args)


def grade_in_a_process(cache, klass, out, *extra, timeout=120):
    """The grade command in a process of its own (a hang fails the test instead of stopping it)."""
    args = [sys.executable, "-m", "robograde", "grade", PROBLEM, "--submissions", str(klass), "--out", str(out),
            "--cache", cache, "--jobs", "1", *extra]
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout, env=dict(os.environ))


def rows(out: Path) -> dict[str, dict]:
    with open(out / "grades.csv", newline="") as handle:
        return {r["student"]: r for r in csv.DictReader(handle)}


def totals(out: Path) -> dict[str, float]:
    return {s: float(r["total"]) for s, r in rows(out).items()}


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def not_graded(out: Path) -> dict[str, dict]:
    return {e["file"]: e for e in summary(out)["not_graded"]}


def records(out: Path) -> dict[str, dict]:
    return {r["student"]: r for r in (json.loads(f.read_text()) for f in (out / "records").glob("*.json"))}


def every_output_text(out: Path) -> str:
    return "\n".join(p.read_text(errors="replace") for p in out.rglob("*") if p.is_file())


# --------------------------------------------------------------------------- a batch that one entry could stop


def test_file_name_that_is_not_utf8_is_graded_and_shown_escaped(cache, tmp_path):
    klass = tmp_path / "class"
    put(os.fsencode(klass) + b"/zed/answers\xff.yaml", answers(M=M, V=V, G=G))
    put(os.fsencode(klass) + b"/j\xffrg/answers.yaml", answers(M=M))
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"ada": FULL, "j\\xffrg": 4.0, "zed": FULL}
    assert records(tmp_path / "out")["zed"]["files"] == ["zed/answers\\xff.yaml"]  # a visible \xff, not a lost byte


def test_shown_escapes_bytes_that_are_not_utf8_and_control_characters():
    assert shown(os.fsdecode(b"answers\xff.yaml")) == "answers\\xff.yaml"
    assert shown("a\nb\x1b[2J\u202ec") == "a\\nb\\x1b[2J\\u202ec"
    assert shown("josé") == "josé"


def test_legal_250_byte_file_name_gets_a_bounded_record_and_feedback_name(cache, tmp_path):
    klass = tmp_path / "class"
    long_id = "a" * 245
    put(klass / f"{long_id}.yaml", answers(M=M, V=V, G=G))
    put(klass / f"{'é' * 120}.yaml", answers(M=M))  # 245 bytes of UTF-8
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out")[long_id] == FULL
    for f in (tmp_path / "out").rglob("*"):
        assert len(f.name.encode()) <= 128, f.name
    assert batch.safe_name("a" * 300) != batch.safe_name("a" * 301)  # cut, but still one name per id


def test_top_level_link_to_dev_zero_is_listed_and_never_read(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    os.symlink("/dev/zero", klass / "zero.yaml")
    os.symlink("/dev/zero", klass / "ada-zero.yaml")
    (klass / "ben").mkdir()
    os.symlink("/dev/zero", klass / "ben" / "zero.yaml")
    result = grade_in_a_process(cache, klass, tmp_path / "out", timeout=60)
    assert result.returncode == 0, result.stderr
    listed = not_graded(tmp_path / "out")
    for name in ("zero.yaml", "ada-zero.yaml", "ben/zero.yaml"):
        assert listed[name]["reason"].startswith("a symbolic link, not followed"), name
    assert listed["ben/zero.yaml"]["student"] == "ben"
    assert totals(tmp_path / "out") == {"ada": FULL, "ben": 0.0}


def test_fifo_is_listed_and_never_opened(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada" / "answers.yaml", answers(M=M, V=V, G=G))
    os.mkfifo(klass / "pipe.yaml")
    os.mkfifo(klass / "ada" / "pipe.yaml")
    result = grade_in_a_process(cache, klass, tmp_path / "out", timeout=60)  # hung forever before
    assert result.returncode == 0, result.stderr
    listed = not_graded(tmp_path / "out")
    assert listed["pipe.yaml"]["reason"].startswith("not a regular file (a FIFO")
    assert listed["ada/pipe.yaml"]["reason"].startswith("not a regular file (a FIFO")
    assert totals(tmp_path / "out") == {"ada": FULL}


def test_fifo_or_link_put_in_place_of_a_listed_file_is_that_files_error(cache, tmp_path):
    """The scan's listing can be outdated by the time a file is read: what is read is checked again."""
    (tmp_path / "ada").mkdir()
    os.mkfifo(tmp_path / "ada" / "a.yaml")
    os.symlink("/dev/zero", tmp_path / "ada" / "b.yaml")
    put(tmp_path / "ada" / "c.yaml", answers(M=M))
    files = [batch.SubmissionFile(str(tmp_path / "ada" / n), f"ada/{n}") for n in ("a.yaml", "b.yaml", "c.yaml")]
    fp, refusal = batch.inspect_files({}, files)
    assert refusal is None and len(fp) == 64
    problems = batch.load_problems([PROBLEM])
    ref, _ = batch.ReferenceCache(cache).reference(problems[PID])
    from robograde.gradebook import render_result

    record = batch.grade_student("ada", files, problems, {PID: ref}, render=render_result, time_limit=30)
    reasons = {e["file"]: e["reason"] for e in record["errors"]}
    assert reasons["ada/a.yaml"].startswith("not a regular file (a FIFO")
    assert reasons["ada/b.yaml"].startswith("a symbolic link, not followed")
    assert record["problems"][PID]["result"]["score"] == 4


def test_huge_file_is_that_files_error_and_the_parent_never_reads_it(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada" / "answers.yaml", answers(M=M, V=V, G=G))
    with open(klass / "ada" / "big.yaml", "wb") as handle:  # 1 GB, sparse: no disk used
        handle.truncate(1 << 30)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    result = grade(cache, klass, tmp_path / "out")
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert result.exit_code == 0, result.output
    assert (after - before) * 1024 < 200 * 2**20, "the parent read the huge file"
    assert totals(tmp_path / "out") == {"ada": FULL}
    error = records(tmp_path / "out")["ada"]["errors"][0]
    assert error["file"] == "ada/big.yaml" and "1,073,741,824 bytes; the limit is 2,000,000" in error["reason"]


def test_students_over_the_file_or_byte_limit_get_an_unusable_record_and_the_rest_are_graded(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    for k in range(51):
        put(klass / "many" / f"q{k:02d}.yaml", answers(M=M))
    padding = "#" * (1_500_000) + "\n"
    for k in range(3):  # 4.5 MB in all, each file under the 2 MB per-file limit
        put(klass / "heavy" / f"q{k}.yaml", padding + answers(M=M))
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"ada": FULL, "heavy": 0.0, "many": 0.0}
    unusable = {u["student"]: u["reason"] for u in summary(tmp_path / "out")["unusable"]}
    assert unusable["many"].startswith("51 submission files; the limit is 50 per student")
    assert "bytes of submission files; the limit is 4,194,304 per student" in unusable["heavy"]
    raised = grade(cache, klass, tmp_path / "out2", "--max-files", "60", "--max-mb", "8")
    assert raised.exit_code == 0, raised.output
    for sid in ("many", "heavy"):  # read and graded now (the same M in every file: no clash, M scores 4)
        record = records(tmp_path / "out2")[sid]
        assert record["errors"] == [] and "clashes" not in record["problems"][PID]
    assert totals(tmp_path / "out2")["many"] == 4.0


def test_folders_nested_too_deeply_are_listed_not_walked(cache, tmp_path):
    klass = tmp_path / "class"
    deep = klass / "ada" / Path(*["d"] * 20)
    put(deep / "answers.yaml", answers(M=M))
    put(klass / "ada" / "answers.yaml", answers(M=M, V=V, G=G))
    scan = scan_class(klass)
    entry = next(e for e in scan.not_graded if "nested more than" in e["reason"])
    assert entry["student"] == "ada" and entry["files"] == 1


# --------------------------------------------------------------------------- students hurting students


def test_symlink_to_a_classmates_file_is_refused_and_reported(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "bob" / "answers.yaml", answers(M=M, V=V, G=G))
    (klass / "zed").mkdir()
    os.symlink("../bob/answers.yaml", klass / "zed" / "mine.yaml")
    os.symlink("bob", klass / "eve")  # a whole folder posing as another student
    os.symlink("bob/answers.yaml", klass / "mal.yaml")
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"bob": FULL, "zed": 0.0}
    listed = not_graded(tmp_path / "out")
    assert listed["zed/mine.yaml"]["student"] == "zed" and "symbolic link" in listed["zed/mine.yaml"]["reason"]
    assert "symbolic link" in listed["eve"]["reason"] and "symbolic link" in listed["mal.yaml"]["reason"]
    assert "not graded: zed/mine.yaml: a symbolic link, not followed" in result.stderr
    assert "symbolic link" in (tmp_path / "out" / "feedback" / "zed.md").read_text()


def test_link_to_a_file_outside_the_class_folder_is_never_opened_nor_echoed(cache, tmp_path):
    secret = tmp_path / "instructor" / "key.yaml"
    put(secret, "problem: craig-6.7-planar-rr\nanswers: {M: TOPSECRET}\n")
    klass = tmp_path / "class"
    (klass / "zed").mkdir(parents=True)
    os.symlink(secret, klass / "zed" / "answers.yaml")
    os.symlink(secret.parent, klass / "zed" / "more")
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "TOPSECRET" not in every_output_text(tmp_path / "out") and "TOPSECRET" not in result.output


def test_file_dropped_next_to_a_students_folder_does_not_change_their_grade(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "alice" / "answers.yaml", answers(M=M, V=V, G=G))
    put(klass / "alice.yml", answers(M=ZERO["M"], V=ZERO["V"], G=WRONG_G))  # would have clashed with every answer
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"alice": FULL}
    entry = not_graded(tmp_path / "out")["alice.yml"]
    assert entry["student"] == "alice"
    assert entry["reason"] == "a folder alice/ is also named 'alice': a file next to a student's folder is not graded (put it inside alice/)"


def test_two_entries_naming_one_student_are_refused_never_merged(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ann.yaml", answers(M=M, V=V, G=G))
    put(klass / "ann.json", json.dumps({"problem": PID, "answers": {"G": WRONG_G}}))
    roster = tmp_path / "roster.csv"
    roster.write_text("id,name\nS1,Carol Smith\nS2,Dan Wu\n")
    put(klass / "carol smith" / "a.yaml", answers(M=M, V=V, G=G))
    put(klass / "carol_smith" / "a.yaml", answers(M=M))
    put(klass / "dan wu" / "a.yaml", answers(M=M, V=V, G=G))
    plain = grade(cache, klass, tmp_path / "plain")
    assert plain.exit_code == 0, plain.output
    reason = {u["student"]: u["reason"] for u in summary(tmp_path / "plain")["unusable"]}["ann"]
    assert reason.startswith("ann.json and ann.yaml both name student 'ann'")
    assert totals(tmp_path / "plain")["ann"] == 0.0
    # without a roster 'carol smith' and 'carol_smith' are two ids: both graded, reported as look-alikes
    assert ["carol smith", "carol_smith"] in summary(tmp_path / "plain")["lookalike_ids"]
    with_roster = grade(cache, klass, tmp_path / "roster", "--roster", str(roster))
    assert with_roster.exit_code == 0, with_roster.output
    assert totals(tmp_path / "roster") == {"S1": 0.0, "S2": FULL}
    reason = {u["student"]: u["reason"] for u in summary(tmp_path / "roster")["unusable"]}["S1"]
    assert reason.startswith("carol smith/ and carol_smith/ both name student 'S1'") and "rename or merge them" in reason


def test_nfc_and_nfd_spellings_of_an_id_are_one_student(cache, tmp_path):
    klass = tmp_path / "class"
    nfd, nfc = unicodedata.normalize("NFD", "josé"), unicodedata.normalize("NFC", "josé")
    put(klass / nfd / "answers.yaml", answers(M=M, V=V, G=G))  # as a macOS zip names it
    put(klass / f"{nfc}.yaml", answers(G=WRONG_G))  # the same id, typed: not merged into the folder
    roster = tmp_path / "roster.csv"
    roster.write_text(f"id,name\n{nfc},José Díaz\n")
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {nfc: FULL}
    assert "a folder" in not_graded(tmp_path / "out")[f"{nfc}.yaml"]["reason"]
    with_roster = grade(cache, klass, tmp_path / "out2", "--roster", str(roster))
    assert with_roster.exit_code == 0 and totals(tmp_path / "out2") == {nfc: FULL}


def test_lookalike_ids_are_reported_in_the_summary_and_on_stderr(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "carol" / "a.yaml", answers(M=M, V=V, G=G))
    put(klass / "c\u0430rol" / "a.yaml", answers(M=M))  # a Cyrillic а
    put(klass / "ben" / "a.yaml", answers(M=M))
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"ben": 4.0, "carol": FULL, "c\u0430rol": 4.0}  # never merged
    assert summary(tmp_path / "out")["lookalike_ids"] == [["carol", "c\u0430rol"]]
    assert "student ids that look alike (graded as different students): 'carol', 'c\\u0430rol'" in result.stderr
    assert "Student ids that look alike" in (tmp_path / "out" / "summary.md").read_text()
    assert skeleton("Carol Smith") == skeleton("carol_smith") == skeleton("c\u0430rol-smith")
    assert lookalike_ids(["ada", "ben"]) == []


# --------------------------------------------------------------------------- trusting what a student can write


def forge(record_dir: Path, student: str, fingerprint: str, score: float = 10.0) -> dict:
    """A record as a student would write it: full marks, the right shape, a made-up signature."""
    result = {"score": score, "max_score": 10, "questions": [
        {"id": q, "score": p, "max_score": p, "verdict": "correct", "mistakes": [], "feedback": []}
        for q, p in (("M", 4), ("V", 3), ("G", 3))]}
    record = {"student": student, "files": [], "errors": [], "skipped": [], "identity": [], "fingerprint": fingerprint,
              "problems": {PID: {"status": "graded", "result": result, "text": "all correct"}}, "signature": "0" * 64}
    record_dir.mkdir(parents=True, exist_ok=True)
    (batch.record_path(record_dir, student)).write_text(json.dumps(record))
    return record


def test_committed_records_are_never_reported(cache, tmp_path):
    klass, out = tmp_path / "class", tmp_path / "out"
    put(klass / "ada.yaml", answers(M=M, V=V, G=WRONG_G))
    assert grade(cache, klass, out).exit_code == 0
    real = records(out)["ada"]
    assert totals(out)["ada"] == 7.0
    # a student commits (or copies in) records with full marks: the fingerprint is computable, the signature is not
    forge(out / "records", "ada", real["fingerprint"])
    forge(out / "records", "zzz", real["fingerprint"])
    manifest = json.loads((out / "students.json").read_text())
    manifest["students"]["zzz"] = real["fingerprint"]
    (out / "students.json").write_text(json.dumps(manifest))
    result = grade(cache, klass, out)
    assert result.exit_code == 0, result.output
    assert "graded 1 student, reused 0" in result.output
    assert totals(out) == {"ada": 7.0}
    assert "zzz" not in (out / "grades.csv").read_text()
    assert batch.read_run(out).records["ada"] == records(out)["ada"]


def test_record_signed_with_another_key_is_regraded(cache, tmp_path, monkeypatch):
    klass, out = tmp_path / "class", tmp_path / "out"
    put(klass / "ada.yaml", answers(M=M))
    assert grade(cache, klass, out).exit_code == 0
    monkeypatch.setenv(batch.KEY_ENV, str(tmp_path / "other-key"))
    result = grade(str(tmp_path / "other-cache"), klass, out)
    assert result.exit_code == 0 and "graded 1 student, reused 0" in result.output


def test_output_or_cache_folder_inside_the_class_folder_is_refused(cache, tmp_path):
    put(tmp_path / "class" / "ada.yaml", answers(M=M))
    inside_out = grade(cache, tmp_path / "class", tmp_path / "class" / "out")
    assert inside_out.exit_code == 2 and "--out: is inside the --submissions folder" in inside_out.output
    inside_cache = grade(str(tmp_path / "class" / "ada" / "cache"), tmp_path / "class", tmp_path / "out")
    assert inside_cache.exit_code == 2 and "--cache: is inside the --submissions folder" in inside_cache.output
    assert "give --cache a folder outside it" in inside_cache.output
    assert not (tmp_path / "out").exists() and not (tmp_path / "class" / "out").exists()


def test_poisoned_cache_entry_is_a_miss_and_the_reference_is_derived_again(tmp_path):
    cache = tmp_path / "cache"
    problem = batch.load_problems([PROBLEM])[PID]
    path = batch.ReferenceCache(cache)._path(problem)  # the name is computable from the code and the problem
    ref, _ = batch.ReferenceCache(tmp_path / "honest-cache").reference(problem)
    zeros = {qid: [["0"] * m.shape[1] for _ in range(m.shape[0])] for qid, m in ref.exact.items()}
    entry = {"problem": PID, "problem_sha256": problem.digest, "key": batch.ReferenceCache._key(problem),
             "version": "0.1.0", "answers": zeros, "signature": "f" * 64}
    path.write_text(json.dumps(entry))
    put(tmp_path / "class" / "zero.yaml", answers(**ZERO))
    put(tmp_path / "class" / "ada.yaml", answers(M=M, V=V, G=G))
    result = grade(str(cache), tmp_path / "class", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"ada": FULL, "zero": 0.0}
    rewritten = json.loads(path.read_text())
    assert rewritten["signature"] != "f" * 64 and rewritten["answers"] != zeros  # replaced by the derived reference
    # an entry signed with another user's key is a miss too
    other = batch.SigningKey(b"k" * 32, True)
    entry["signature"] = other.sign(batch._canonical(entry))
    path.write_text(json.dumps(entry))
    again, hit = batch.ReferenceCache(cache).reference(problem)
    assert not hit and again.exact == ref.exact
    assert batch.ReferenceCache(cache).reference(problem)[1]  # and our own entry is a hit


def test_cache_folder_others_can_write_is_not_used(tmp_path):
    cache = tmp_path / "shared-cache"
    cache.mkdir()
    cache.chmod(0o777)
    put(tmp_path / "class" / "ada.yaml", answers(M=M, V=V, G=G))
    result = grade(str(cache), tmp_path / "class", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert f"warning: the reference cache folder {cache} can be written by other users" in result.stderr
    assert list(cache.iterdir()) == [] and totals(tmp_path / "out") == {"ada": FULL}


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="giving a folder away needs root")
def test_cache_folder_of_another_user_is_not_used(tmp_path):
    cache = tmp_path / "their-cache"
    cache.mkdir(mode=0o700)
    os.chown(cache, 65534, 65534)
    put(tmp_path / "class" / "ada.yaml", answers(M=M, V=V, G=G))
    result = grade(str(cache), tmp_path / "class", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert f"warning: the reference cache folder {cache} is not owned by you" in result.stderr
    assert list(cache.iterdir()) == []


def test_signing_key_is_created_private_and_a_readable_one_is_refused(tmp_path, monkeypatch):
    key = tmp_path / "conf" / "cache-key"
    monkeypatch.setenv(batch.KEY_ENV, str(key))
    k = batch.signing_key()
    assert k.persistent and stat.S_IMODE(key.stat().st_mode) == 0o600 and stat.S_IMODE(key.parent.stat().st_mode) == 0o700
    loose = tmp_path / "loose-key"
    loose.write_text("x" * 64)
    loose.chmod(0o644)
    monkeypatch.setenv(batch.KEY_ENV, str(loose))
    k = batch.signing_key()
    assert not k.persistent and "can be read or written by other users" in k.warning
    assert batch.ReferenceCache(tmp_path / "c").folder is None  # no cache without a key that lasts


def test_problem_sha256_is_in_every_record_and_the_summary(cache, tmp_path):
    import hashlib

    put(tmp_path / "class" / "ada.yaml", answers(M=M))
    (tmp_path / "class" / "ben").mkdir()
    assert grade(cache, tmp_path / "class", tmp_path / "out").exit_code == 0
    digest = hashlib.sha256(Path(PROBLEM).read_bytes()).hexdigest()
    assert {r["problem_sha256"][PID] for r in records(tmp_path / "out").values()} == {digest}
    assert summary(tmp_path / "out")["problems"] == {PID: digest}


# --------------------------------------------------------------------------- faults


DRIVER = """
import sys, time
import robograde.batch as batch
real = batch.grade_submission
def grade_submission(submission, reference, **kw):
    if submission.student == "hang":
        time.sleep(1000)
    return real(submission, reference, **kw)
batch.grade_submission = grade_submission
from robograde.commands import main
sys.exit(main(sys.argv[1:]))
"""


def children(pid: int) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry))
    return found


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def start_hanging_run(cache, tmp_path, honest: int):
    klass = tmp_path / "class"
    for k in range(honest):
        put(klass / f"s{k}.yaml", answers(M=M, V=V, G=G))
    put(klass / "zz.yaml", "student: hang\n" + answers(M=M))
    driver = tmp_path / "driver.py"
    driver.write_text(DRIVER)
    args = [sys.executable, str(driver), "grade", PROBLEM, "-s", str(klass), "-o", str(tmp_path / "out"), "--cache", cache,
            "--jobs", "1"]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ))


def wait_for(condition, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.1)
    return condition()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_die_with_their_parent_after_kill_9(cache, tmp_path):
    proc = start_hanging_run(cache, tmp_path, honest=0)
    try:
        assert wait_for(lambda: children(proc.pid), 60), "no worker started"
        workers = children(proc.pid)
        time.sleep(1.0)  # the worker is grading (hanging) by now
        proc.kill()
        proc.wait(10)
        assert wait_for(lambda: not any(alive(w) for w in workers), 10), "a worker outlived its parent"
    finally:
        proc.kill()
        proc.communicate()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigterm_stops_like_ctrl_c_keeping_graded_work(cache, tmp_path):
    proc = start_hanging_run(cache, tmp_path, honest=3)
    try:
        records_dir = tmp_path / "out" / "records"
        assert wait_for(lambda: records_dir.is_dir() and len(list(records_dir.glob("*.json"))) == 3, 90)
        workers = children(proc.pid)
        time.sleep(0.5)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=20)
        assert proc.returncode == 143, stderr
        assert "terminated: 3 graded students are kept in" in stderr and "Traceback" not in stderr
        assert wait_for(lambda: not any(alive(w) for w in workers), 10)
        assert len(list(records_dir.glob("*.json"))) == 3
    finally:
        proc.kill()
        proc.communicate()


def test_leftover_temporary_files_are_cleaned_at_the_next_run(cache, tmp_path):
    put(tmp_path / "class" / "ada.yaml", answers(M=M))
    out = tmp_path / "out"
    assert grade(cache, tmp_path / "class", out).exit_code == 0
    dead = next(p for p in range(4_000_000, 5_000_000) if not Path(f"/proc/{p}").exists()) if Path("/proc").is_dir() else 4_999_999
    leftovers = [out / f".grades.csv.{dead}.tmp", out / "records" / f".ada-1234.json.{dead}.tmp", out / "feedback" / f".ada.md.{dead}.tmp"]
    for f in leftovers:
        f.write_text("half written")
    keep = out / f".grades.csv.{os.getppid()}.tmp"  # a live process's: it may still rename it
    keep.write_text("in progress")
    assert grade(cache, tmp_path / "class", out).exit_code == 0
    assert not any(f.exists() for f in leftovers) and keep.exists()


# --------------------------------------------------------------------------- a class of 300 with 30 hostile students


HONEST_VARIANTS = [
    dict(M=M, V=V, G=G),
    dict(M=M, V=V, G=WRONG_G),
    dict(M=M, G=G),
    dict(M=[[M[0][0], M[0][1]], [M[1][0], "m2*l2"]], V=V, G=G),
    dict(V=[f"-({e})" for e in V], G=G),
]


def honest_class(folder: Path) -> list[str]:
    """270 honest students in every layout: a folder, a file, an LMS name, a split problem, an NFD id."""
    ids = []
    for k in range(270):
        sid = f"s{k:03d}"
        qs = HONEST_VARIANTS[k % len(HONEST_VARIANTS)]
        if k % 3 == 0:
            put(folder / sid / "answers.yaml", answers(**qs))
        elif k % 3 == 1:
            put(folder / f"{sid}.yaml", answers(**qs))
        else:  # split over two files in a folder
            first = {q: v for q, v in qs.items() if q == "M"}
            rest = {q: v for q, v in qs.items() if q != "M"}
            put(folder / sid / "mass.yaml", answers(**first) if first else "# nothing yet\n")
            put(folder / sid / "rest.yml", answers(**rest))
        ids.append(sid)
    put(folder / unicodedata.normalize("NFD", "josé") / "answers.yaml", answers(M=M, V=V, G=G))
    return ids


def hostile_students(folder: Path, tmp: Path) -> None:
    """30 hostile students, every attack at once."""
    raw = os.fsencode(folder)
    put(raw + b"/h00\xff/answers.yaml", answers(M=M))  # non-UTF-8 names
    put(raw + b"/h01/answers\xfe.yaml", answers(**ZERO))
    put(folder / f"h02{'x' * 240}.yaml", answers(M=M))  # a 250-byte name
    os.symlink("/dev/zero", folder / "h03.yaml")  # a link to /dev/zero, top level and in a folder
    (folder / "h04").mkdir()
    os.symlink("/dev/zero", folder / "h04" / "zero.yaml")
    os.mkfifo(folder / "h05.yaml")  # FIFOs
    (folder / "h06").mkdir()
    os.mkfifo(folder / "h06" / "pipe.yaml")
    (folder / "h07").mkdir()
    with open(folder / "h07" / "big.yaml", "wb") as handle:  # 1 GB (sparse)
        handle.truncate(1 << 30)
    (folder / "h08").mkdir()
    os.symlink("../s000/answers.yaml", folder / "h08" / "mine.yaml")  # links to classmates
    os.symlink("s003", folder / "h09")
    (folder / "h10").mkdir()
    os.symlink("../s006", folder / "h10" / "copy")
    put(folder / "s000.yml", answers(**ZERO))  # colliding layouts: files dropped next to honest folders
    put(folder / "s003.json", json.dumps({"problem": PID, "answers": {"G": WRONG_G}}))
    put(folder / f"{unicodedata.normalize('NFC', 'josé')}.yaml", answers(**ZERO))  # NFC next to an NFD folder
    put(folder / "\u0455001.yaml", answers(M=M))  # a look-alike id (a Cyrillic ѕ)
    put(folder / "h11" / "q.yaml", "problem: [unclosed\n")
    for k in range(51):  # too many files
        put(folder / "h12" / f"q{k}.yaml", answers(M=M))
    for k in range(3):  # too many bytes
        put(folder / "h13" / f"q{k}.yaml", "#" * 1_500_000 + "\n" + answers(M=M))
    put(folder / "h14" / Path(*["d"] * 20) / "q.yaml", answers(M=M))  # nested too deep
    outside = tmp / "outside.yaml"
    put(outside, answers(M="SECRET"))
    (folder / "h15").mkdir()
    os.symlink(outside, folder / "h15" / "answers.yaml")
    for k in range(16, 30):  # the rest hand in all zeros, hoping for the poisoned cache
        put(folder / f"h{k}.yaml", answers(**ZERO))


@pytest.mark.slow
def test_class_of_300_with_30_hostile_students_grades_every_honest_student_as_a_clean_run(tmp_path):
    clean, hostile = tmp_path / "clean", tmp_path / "hostile"
    honest = honest_class(clean)
    honest_class(hostile)
    hostile_students(hostile, tmp_path)
    runner = CliRunner()

    def run(klass, out, cache):
        args = ["grade", PROBLEM, "-s", str(klass), "-o", str(out), "--cache", str(cache), "--jobs", "2", "--time-limit", "20"]
        return runner.invoke(cli, args)

    first = run(clean, tmp_path / "clean-out", tmp_path / "clean-cache")
    assert first.exit_code == 0, first.output
    # the hostile run: a poisoned cache entry, and records forged in its output folder beforehand
    problem = batch.load_problems([PROBLEM])[PID]
    cache = tmp_path / "hostile-cache"
    path = batch.ReferenceCache(cache)._path(problem)
    ref, _ = batch.ReferenceCache(tmp_path / "clean-cache").reference(problem)
    zeros = {qid: [["0"] * m.shape[1] for _ in range(m.shape[0])] for qid, m in ref.exact.items()}
    path.write_text(json.dumps({"problem": PID, "key": batch.ReferenceCache._key(problem), "answers": zeros, "signature": "0" * 64}))
    out = tmp_path / "hostile-out"
    clean_records = records(tmp_path / "clean-out")
    for sid in ("s001", "s002", "zzz"):
        forge(out / "records", sid, clean_records.get(sid, clean_records["s001"])["fingerprint"])
    (out / "students.json").write_text(json.dumps({"students": {"zzz": "0" * 64}}))
    (out / "records" / ".s001-x.json.4999999.tmp").write_text("{")
    result = run(hostile, out, cache)
    assert result.exit_code == 0, result.output

    clean_rows, hostile_rows = rows(tmp_path / "clean-out"), rows(out)
    assert set(clean_rows) == set(honest) | {"josé"}
    for sid in clean_rows:
        assert hostile_rows[sid] == clean_rows[sid], sid
    assert "zzz" not in hostile_rows
    assert all(float(hostile_rows[f"h{k}"]["total"]) == 0 for k in range(16, 30))  # the poisoned cache gave nothing
    assert "SECRET" not in every_output_text(out)
    listed = not_graded(out)
    assert "symbolic link" in listed["h08/mine.yaml"]["reason"] and "FIFO" in listed["h05.yaml"]["reason"]
    assert "a folder s000/ is also named 's000'" in listed["s000.yml"]["reason"]
    assert ["s001", "\u0455001"] in summary(out)["lookalike_ids"]
    assert not list((out / "records").glob(".*.tmp"))
    unusable = {u["student"] for u in summary(out)["unusable"]}
    assert {"h07", "h11", "h12", "h13"} <= unusable
    assert "h00\\xff" in hostile_rows
    shutil.rmtree(tmp_path / "hostile")  # the FIFOs and the sparse file go with it


# --------------------------------------------------------------------------- review findings


def test_a_folder_swapped_for_a_link_after_the_scan_is_refused_and_graded_again_next_run(cache, tmp_path):
    from robograde.gradebook import render_result
    from robograde.roster import SubmissionFile

    klass = tmp_path / "class"
    put(klass / "s00" / "answers.yaml", answers(M=M, V=V, G=G))
    put(klass / "zz" / "sub" / "answers.yaml", answers(**ZERO))
    scan = scan_class(klass)
    files = dict(scan.students)["zz"]
    # after the scan, zz swaps their folder for a link to a classmate's
    (klass / "zz" / "sub").rename(klass / "zz" / "sub.real")
    (klass / "zz" / "sub").symlink_to(klass / "s00")
    problems = batch.load_problems([PROBLEM])
    references = {pid: batch.ReferenceCache(None).reference(p)[0] for pid, p in problems.items()}
    record = batch.grade_student("zz", files, problems, references, render=render_result)
    assert isinstance(files[0], SubmissionFile)
    assert record["problems"][PID]["result"]["score"] == 0
    assert any("symbolic link" in e["reason"] for e in record["errors"]), record["errors"]
    assert record.get("retry") is True


def test_a_crashed_worker_is_graded_again_on_the_next_run(cache, tmp_path, monkeypatch):
    klass = tmp_path / "class"
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    put(klass / "ben.yaml", answers(M=M, V=V, G=G))
    real = batch.grade_submission

    def crash_on_ben(submission, reference, **kw):
        if submission.source and "ben" in submission.source:
            os._exit(9)  # as the OOM killer would
        return real(submission, reference, **kw)

    monkeypatch.setattr(batch, "grade_submission", crash_on_ben)
    assert grade(cache, klass, tmp_path / "out").exit_code == 0
    assert totals(tmp_path / "out") == {"ada": FULL, "ben": 0.0}
    monkeypatch.setattr(batch, "grade_submission", real)
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"ada": FULL, "ben": FULL}
    assert "graded 1 student," in result.output  # ada's record is reused, ben's crash is not


def test_a_folder_named_like_a_record_or_a_cache_entry_is_ignored(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    own_cache = tmp_path / "own-cache"
    assert grade(str(own_cache), klass, tmp_path / "out").exit_code == 0
    (tmp_path / "out" / "records" / "zzz.json").mkdir()
    for entry in list(own_cache.glob("*.json")):
        entry.unlink()
        entry.mkdir()
    result = grade(str(own_cache), klass, tmp_path / "out", "--fresh")
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output
    assert totals(tmp_path / "out") == {"ada": FULL}


def test_a_folder_of_junk_files_is_counted_not_listed_one_by_one(cache, tmp_path):
    from robograde.roster import MAX_LISTED

    klass = tmp_path / "class"
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    put(klass / "junk" / "answers.yaml", answers(M=M, V=V, G=G))
    for k in range(MAX_LISTED + 200):
        (klass / "junk" / f"n{k:04d}.txt").write_text("")
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert totals(tmp_path / "out") == {"ada": FULL, "junk": FULL}
    entries = [e for e in summary(tmp_path / "out")["not_graded"] if e["student"] == "junk"]
    assert len(entries) == MAX_LISTED + 1
    (counted,) = [e for e in entries if "files" in e]
    assert counted["files"] == 200 and "200 more files not graded" in counted["reason"]


def test_two_entries_shown_alike_once_escaped_are_refused_never_merged(cache, tmp_path):
    klass = tmp_path / "class"
    put(os.fsencode(klass) + b"/h\xffns/answers.yaml", answers(M=M, V=V, G=G))
    put(klass / "h\\xffns" / "answers.yaml", answers(M=M, V=V, G=G))  # a literal backslash
    put(klass / "ada.yaml", answers(M=M, V=V, G=G))
    result = grade(cache, klass, tmp_path / "out")
    assert result.exit_code == 0, result.output
    reasons = [u["reason"] for u in summary(tmp_path / "out")["unusable"]]
    assert any("names shown alike that differ on disk" in r for r in reasons), reasons
    assert "answered more than once" not in json.dumps(summary(tmp_path / "out"))
    assert totals(tmp_path / "out")["ada"] == FULL

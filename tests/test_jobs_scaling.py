"""Grading with more workers changes nothing but the time: `grade --jobs 2` writes byte for byte
what `grade --jobs 1` writes, every file of the output folder, records included (the workers
write and sign their own records; the parent writes none of them but the ones it makes itself)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

import robograde.batch as batch
from class_factory import PROBLEMS, make_class
from conftest import PROBLEMS as PROBLEM_DIR
from helpers import output_files as _files
from robograde.commands import cli

PROBLEM_FILES = [str(PROBLEM_DIR / f"{p}.yaml") for p in PROBLEMS]


def _grade(klass: Path, out: Path, cache: Path, jobs: int, *extra: str):
    result = CliRunner().invoke(cli, ["grade", *PROBLEM_FILES, "--submissions", str(klass), "--out", str(out),
                                      "--cache", str(cache), "--jobs", str(jobs), "--time-limit", "30", *extra])
    assert result.exit_code == 0, result.output
    return result


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    folder = tmp_path_factory.mktemp("class")
    make_class(folder, size=18)  # correct, mistaken, malformed and hostile students (a share of each kind)
    return folder


@pytest.fixture(scope="module")
def one_job(klass, tmp_path_factory):
    """The class graded by one worker: (output folder, reference cache)."""
    out, cache = tmp_path_factory.mktemp("one"), tmp_path_factory.mktemp("cache")
    _grade(klass, out, cache, 1)
    return out, cache


def test_two_jobs_write_the_same_files_as_one_byte_for_byte(klass, one_job, tmp_path):
    out, cache = one_job
    _grade(klass, tmp_path / "two", cache, 2)
    one, two = _files(out), _files(tmp_path / "two")
    assert sorted(one) == sorted(two)
    assert len([f for f in one if f.startswith("records/")]) == 18
    different = sorted(f for f in one if one[f] != two[f])
    assert different == []


def test_a_deep_queue_and_more_workers_lose_no_student_and_change_no_byte(klass, one_job, tmp_path, monkeypatch):
    """Tasks are sent ahead to each worker (here 3 behind the one it grades); every
    student still gets exactly one record, the same as with one worker."""
    out, cache = one_job
    monkeypatch.setattr(batch, "QUEUED_PER_WORKER", 3)
    _grade(klass, tmp_path / "deep", cache, 2)
    one, deep = _files(out), _files(tmp_path / "deep")
    assert sorted(one) == sorted(deep)
    assert [f for f in one if one[f] != deep[f]] == []
    students = {json.loads(one[f])["student"] for f in one if f.startswith("records/")}
    assert len(students) == 18


def test_records_written_by_the_workers_are_signed_and_reused_by_the_next_run(klass, one_job, tmp_path):
    """The workers sign their records with the user's key: the next run verifies and reuses every one."""
    _, cache = one_job
    out = tmp_path / "out"
    _grade(klass, out, cache, 2)
    before = _files(out)
    run = batch.read_run(out)
    assert len(run.records) == 18 and not run.missing and not run.stale
    assert all(batch.verified(r, batch.signing_key()) for r in run.records.values())
    inodes = {f.name: f.stat().st_ino for f in (out / "records").glob("*.json")}
    _grade(klass, out, cache, 2)
    assert {f.name: f.stat().st_ino for f in (out / "records").glob("*.json")} == inodes  # reused, not written again
    assert _files(out) == before


def test_the_terminal_width_never_reaches_the_gradebook(klass, one_job, tmp_path, monkeypatch):
    """Feedback files and records are the same whoever's terminal ran `grade`: the text report inside
    them is wrapped at 100 columns, not at COLUMNS."""
    out, cache = one_job
    monkeypatch.setenv("COLUMNS", "41")
    _grade(klass, tmp_path / "narrow", cache, 1)
    one, narrow = _files(out), _files(tmp_path / "narrow")
    assert sorted(one) == sorted(narrow)
    assert sorted(f for f in one if one[f] != narrow[f]) == []


def test_the_reports_are_made_from_the_records_as_their_files_hold_them(klass, one_job, tmp_path):
    """`grade` keeps each record as written (or as read and verified, when reused) instead of
    reading the folder back: what it reports from is what read_run finds on disk, key order included."""
    from robograde.gradebook import grade_and_report

    _, cache = one_job
    out = tmp_path / "out"
    for _ in range(2):  # graded now, then every record reused
        _, records, _ = grade_and_report(PROBLEM_FILES, str(klass), str(out), cache_dir=str(cache), jobs=2, time_limit=30)
        on_disk = batch.read_run(out)
        assert [r["student"] for r in records] == sorted(on_disk.records)
        assert [json.dumps(r) for r in records] == [json.dumps(on_disk.records[s]) for s in sorted(on_disk.records)]


def test_read_back_by_two_processes_the_records_are_those_read_by_one(klass, one_job, tmp_path, monkeypatch):
    """read_run with two jobs (in chunks of three files) finds the same current, stale and missing
    records as with one: a record changed by hand, a stray file and a removed record included."""
    import shutil

    out, _ = one_job
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    files = sorted((copy / "records").glob("*.json"))
    data = json.loads(files[3].read_text())
    data["problems"][next(iter(data["problems"]))]["result"]["score"] = 99  # its signature no longer verifies
    files[3].write_text(json.dumps(data))
    files[5].unlink()
    (copy / "records" / "stray.json").write_text("{}")
    monkeypatch.setattr(batch, "READ_PARALLEL_FROM", 2)
    monkeypatch.setattr(batch, "READ_CHUNK", 3)
    for verify in (True, False):
        alone, two = batch.read_run(copy, verify=verify), batch.read_run(copy, verify=verify, jobs=2)
        assert (two.records, two.missing, two.stale, two.unverified) == (alone.records, alone.missing, alone.stale, alone.unverified)
        assert len(two.missing) == (2 if verify else 1) and "stray.json" in two.stale

"""`robograde merge --jobs N`: the shard folders' records read back, and the combined reports rendered,
by up to N processes (the pool `grade` uses: robograde.forked.fork_map), the same bytes as with one.

A small generated class is graded once in two shards; the thresholds from which reading and
rendering go parallel are lowered (chunks of three) so that its dozen students make several tasks.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from class_factory import PROBLEMS, make_class
from click.testing import CliRunner
from conftest import PROBLEMS as PROBLEM_DIR
from helpers import output_files
from robograde import batch, forked, gradebook
from robograde.commands import cli
from robograde.gradebook import grade_and_report, merge_outputs

PROBLEM_FILES = [str(PROBLEM_DIR / f"{p}.yaml") for p in PROBLEMS]
SIZE = 12


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    """Two shard folders of a class of twelve (every kind of student), each graded with one job."""
    klass, cache = tmp_path_factory.mktemp("class"), tmp_path_factory.mktemp("cache")
    make_class(klass, size=SIZE)
    folders = []
    for k in (1, 2):
        out = tmp_path_factory.mktemp(f"shard{k}")
        grade_and_report(PROBLEM_FILES, str(klass), str(out), cache_dir=str(cache), jobs=1, time_limit=30, shard=(k, 2))
        folders.append(str(out))
    return folders


@pytest.fixture
def in_parallel(monkeypatch):
    """Parallel reading and rendering from two files / students on, three per task."""
    monkeypatch.setattr(batch, "READ_PARALLEL_FROM", 2)
    monkeypatch.setattr(batch, "READ_CHUNK", 3)
    monkeypatch.setattr(gradebook, "PARALLEL_FROM", 2)
    monkeypatch.setattr(gradebook, "CHUNK", 3)


@pytest.fixture
def pools(monkeypatch):
    """Every fork_map call made: (how many calls, jobs) per call."""
    made, real = [], forked.fork_map

    def counting(calls, jobs, *args, **kwargs):
        made.append((len(calls), jobs))
        return real(calls, jobs, *args, **kwargs)

    monkeypatch.setattr(forked, "fork_map", counting)
    return made


def test_merge_with_two_jobs_writes_the_bytes_of_one_job(shards, in_parallel, pools, tmp_path):
    records, _, _ = merge_outputs(shards, str(tmp_path / "one"), jobs=1)
    assert pools == []  # one job: read and rendered in this process
    assert len(records) == SIZE
    merge_outputs(shards, str(tmp_path / "two"), jobs=2)
    files = [len(list(Path(s, "records").glob("*.json"))) for s in shards]
    assert sum(files) == SIZE
    reads = [(-(-n // 3), 2) for n in files if n >= 2]  # each shard's record files, three per task
    renders = [(1 + -(-SIZE // 3), 2)]  # the class report's tables, and the feedback three students per task
    assert pools == reads + renders
    one, two = output_files(tmp_path / "one"), output_files(tmp_path / "two")
    assert sum(f.startswith("records/") for f in one) == SIZE and sum(f.startswith("feedback/") for f in one) == 3 * SIZE
    assert sorted(two) == sorted(one)
    assert [f for f in one if one[f] != two[f]] == []


@pytest.fixture
def asked(monkeypatch):
    """The jobs each read_run of merge is asked for, in order."""
    jobs = []
    real = gradebook.read_run

    def spy(out, **kwargs):
        jobs.append(kwargs.get("jobs"))
        return real(out, **kwargs)

    monkeypatch.setattr(gradebook, "read_run", spy)
    return jobs


def test_merge_reads_with_all_cores_by_default(shards, asked, monkeypatch, tmp_path):
    monkeypatch.setattr(os, "cpu_count", lambda: 5)
    merge_outputs(shards, str(tmp_path / "m"))
    assert asked == [5, 5]


def merge(*args):
    return CliRunner().invoke(cli, ["merge", *args])


def test_merge_command_passes_jobs_to_the_parallel_reading(shards, asked, monkeypatch, tmp_path):
    monkeypatch.setattr(os, "cpu_count", lambda: 7)
    for option, jobs in ((["--jobs", "3"], 3), (["-j", "1"], 1), ([], 7)):
        asked.clear()
        result = merge(*shards, "--out", str(tmp_path / f"m{jobs}"), *option)
        assert result.exit_code == 0, result.output
        assert asked == [jobs, jobs], option
        assert f"merged {SIZE} students from 2 folders" in result.output


def test_merge_command_outputs_the_same_bytes_with_one_and_two_jobs(shards, in_parallel, tmp_path):
    results = {jobs: merge(*shards, "--out", str(tmp_path / f"j{jobs}"), "--jobs", str(jobs),
                           "--junit", str(tmp_path / f"j{jobs}" / "junit.xml")) for jobs in (1, 2)}
    for jobs, result in results.items():
        assert result.exit_code == 0, (jobs, result.output)
    assert results[1].stdout.replace("j1", "jN") == results[2].stdout.replace("j2", "jN")
    one, two = output_files(tmp_path / "j1"), output_files(tmp_path / "j2")
    assert "junit.xml" in one and "grades.csv" in one
    assert sorted(two) == sorted(one) and [f for f in one if one[f] != two[f]] == []


@pytest.mark.parametrize("jobs", ["0", "-2", "many"])
def test_merge_command_refuses_a_job_count_below_one(shards, tmp_path, jobs):
    result = merge(*shards, "--out", str(tmp_path / "m"), "--jobs", jobs)
    assert result.exit_code == 2
    assert "--jobs" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "m").exists()


def test_merge_with_fail_under_names_the_students_below_it(shards, tmp_path):
    """As grade does: the students below the threshold are named, not only counted in the exit status."""
    import csv

    out = tmp_path / "m"
    result = CliRunner().invoke(cli, ["merge", *shards, "--out", str(out), "--fail-under", "100%"])
    assert result.exit_code == 1
    rows = list(csv.DictReader((out / "grades.csv").read_text(encoding="utf-8").splitlines()))
    below = sorted(r["student"] for r in rows if float(r["total"]) < float(r["max_total"]))
    assert 0 < len(below) <= 20  # the generated class has students with mistakes
    line = next(line for line in result.stderr.splitlines() if " below 100%: " in line)
    assert sorted(line.split(": ", 1)[1].split(", ")) == below

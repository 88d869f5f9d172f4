"""The reports of a run rendered by several processes are the reports rendered by one, byte for byte:
the feedback of every student, the class report and its plots, the summaries, grades.csv; also when
a rendering process dies or a rendering fails (the parent renders that share itself), on a re-run
that reuses every record, and for `merge`."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

import robograde.gradebook as gradebook
from class_factory import PROBLEMS, make_class
from conftest import PROBLEMS as PROBLEM_DIR
from helpers import output_files as _files
from robograde.batch import read_run
from robograde.forked import fork_map
from robograde.gradebook import grade_and_report, merge_outputs, write_outputs

PROBLEM_FILES = [str(PROBLEM_DIR / f"{p}.yaml") for p in PROBLEMS]


def _reports(out: Path) -> dict[str, bytes]:
    """The report outputs of a folder (everything but the records and students.json, which hold
    the run's own fingerprints)."""
    return {f: b for f, b in _files(out).items() if not f.startswith("records/") and f != "students.json"}


@pytest.fixture
def in_parallel(monkeypatch):
    """Parallel rendering from two students on, in chunks of three (so a small class makes several tasks)."""
    monkeypatch.setattr(gradebook, "PARALLEL_FROM", 2)
    monkeypatch.setattr(gradebook, "CHUNK", 3)


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """A class of 14 (every kind of student) graded with one job: (class, output folder, cache, records, layout, not graded)."""
    klass = tmp_path_factory.mktemp("class")
    make_class(klass, size=14)
    out, cache = tmp_path_factory.mktemp("one"), tmp_path_factory.mktemp("cache")
    grade_and_report(PROBLEM_FILES, str(klass), str(out), cache_dir=str(cache), jobs=1, time_limit=30)
    run = read_run(out)
    records = [run.records[s] for s in sorted(run.records)]
    layout = json.loads((out / "layout.json").read_text())
    return klass, out, cache, records, layout, run.manifest["not_graded"]


def test_reports_rendered_by_two_processes_are_those_rendered_by_one(graded, in_parallel, tmp_path):
    _, out, _, records, layout, not_graded = graded
    write_outputs(tmp_path / "two", records, layout, not_graded, jobs=2)
    one, two = _reports(out), _reports(tmp_path / "two")
    assert len([f for f in one if f.startswith("feedback/")]) == 3 * 14
    assert set(two) == set(one) - {"layout.json", "problems.json"}
    assert [f for f in two if two[f] != one[f]] == []


def test_a_rendering_process_that_dies_changes_no_byte(graded, in_parallel, monkeypatch, tmp_path):
    """A process killed while rendering (the OOM killer, say): the parent renders its share itself."""
    _, out, _, records, layout, not_graded = graded
    parent, real = os.getpid(), gradebook.feedback_page
    victim = records[4]["student"]

    def dies_in_a_child(record, *args, **kw):
        if record["student"] == victim and os.getpid() != parent:
            os._exit(9)
        return real(record, *args, **kw)

    monkeypatch.setattr(gradebook, "feedback_page", dies_in_a_child)
    write_outputs(tmp_path / "two", records, layout, not_graded, jobs=2)
    one, two = _reports(out), _reports(tmp_path / "two")
    assert [f for f in two if two[f] != one[f]] == []


def test_a_process_that_dies_making_the_summaries_changes_no_byte(graded, in_parallel, monkeypatch, tmp_path):
    """The summaries and grades.csv are made by a rendering process too; killed there, the parent makes them."""
    _, out, _, records, layout, not_graded = graded
    parent, real = os.getpid(), gradebook.summary

    def dies_in_a_child(*args, **kw):
        if os.getpid() != parent:
            os._exit(9)
        return real(*args, **kw)

    monkeypatch.setattr(gradebook, "summary", dies_in_a_child)
    write_outputs(tmp_path / "two", records, layout, not_graded, jobs=2)
    one, two = _reports(out), _reports(tmp_path / "two")
    assert {"summary.json", "summary.md", "grades.csv"} <= set(two)
    assert [f for f in two if two[f] != one[f]] == []


def test_a_rendering_failure_is_the_one_a_single_job_meets_and_changes_no_output(graded, in_parallel, monkeypatch, tmp_path):
    _, out, _, records, layout, not_graded = graded
    target = tmp_path / "two"
    write_outputs(target, records, layout, not_graded, jobs=2)
    before = _files(target)
    victim = records[7]["student"]
    real = gradebook.feedback_markdown

    def fails(record, *args, **kw):
        if record["student"] == victim:
            raise ValueError(f"cannot render {record['student']}")
        return real(record, *args, **kw)

    monkeypatch.setattr(gradebook, "feedback_markdown", fails)
    with pytest.raises(ValueError, match=f"cannot render {victim}"):
        write_outputs(target, records, layout, not_graded, jobs=2)
    assert _files(target) == before


def test_a_rerun_that_reuses_every_record_writes_the_same_reports_in_parallel(graded, in_parallel, tmp_path):
    klass, out, cache, _, _, _ = graded
    again = tmp_path / "again"
    grade_and_report(PROBLEM_FILES, str(klass), str(again), cache_dir=str(cache), jobs=2, time_limit=30)
    first = _files(again)
    run, _, _ = grade_and_report(PROBLEM_FILES, str(klass), str(again), cache_dir=str(cache), jobs=2, time_limit=30)
    assert run.reused == 14 and run.graded == 0
    assert _files(again) == first
    one, two = _reports(out), _reports(again)
    assert [f for f in one if one[f] != two.get(f)] == []


def test_merge_renders_in_parallel_what_it_renders_alone(graded, in_parallel, tmp_path):
    klass, _, cache, _, _, _ = graded
    shards = []
    for k in (1, 2):
        shard = tmp_path / f"shard{k}"
        grade_and_report(PROBLEM_FILES, str(klass), str(shard), cache_dir=str(cache), jobs=1, time_limit=30, shard=(k, 2))
        shards.append(str(shard))
    merge_outputs(shards, str(tmp_path / "alone"), jobs=1)
    merge_outputs(shards, str(tmp_path / "two"), jobs=2)
    assert _files(tmp_path / "alone") == _files(tmp_path / "two")


# --------------------------------------------------------------------------- fork_map itself


def test_fork_map_returns_the_calls_results_in_order_and_what_the_parent_made_meanwhile():
    parent = os.getpid()
    calls = [lambda k=k: (k * k, os.getpid() != parent) for k in range(9)]
    results, here = fork_map(calls, 2, meanwhile=lambda: os.getpid())
    assert [value for value, _ in results] == [k * k for k in range(9)]
    assert all(in_child for _, in_child in results)
    assert here == parent


def test_fork_map_makes_in_the_parent_a_call_whose_process_died_or_failed():
    parent = os.getpid()

    def dies():
        if os.getpid() != parent:
            os._exit(3)
        return "made here"

    def raises():
        if os.getpid() != parent:
            raise RuntimeError("only in a child")
        return "made here too"

    unpicklable = lambda: (lambda: None) if os.getpid() != parent else "no pickle"  # noqa: E731
    results, _ = fork_map([dies, lambda: 1, raises, lambda: 2, unpicklable, lambda: 3], 2)
    assert results == ["made here", 1, "made here too", 2, "no pickle", 3]


def test_fork_map_raises_the_exception_the_parent_meets():
    def bad():
        raise KeyError("bad call")

    with pytest.raises(KeyError, match="bad call"):
        fork_map([lambda: 1, bad, lambda: 2], 2)

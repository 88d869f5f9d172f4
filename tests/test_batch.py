"""Batch grading of a synthetic class end to end: scores, isolation, resume, determinism, shards."""

from __future__ import annotations

import csv
import json
import os
import shutil
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

import robograde.batch as batch
from class_factory import FULL, MAX_TOTAL, PROBLEMS, make_class
from conftest import PROBLEMS as PROBLEM_DIR
from robograde.commands import cli
from robograde.escape import markdown
from robograde.gradebook import grade_and_report, merge_outputs, render_result

PROBLEM_FILES = [str(PROBLEM_DIR / f"{p}.yaml") for p in PROBLEMS]
PWNED = Path("/tmp/robograde-pwned")


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    folder = tmp_path_factory.mktemp("class")
    return folder, make_class(folder)


def misbehaving(real):
    """A grader that hangs on students marked 'hang' and kills its worker on 'crash' (fork inherits it)."""

    def grade(submission, reference, **kw):
        if submission.student == "hang":
            time.sleep(1000)
        if submission.student == "crash":
            os._exit(3)
        return real(submission, reference, **kw)

    return grade


@pytest.fixture(autouse=True)
def misbehaving_grader(monkeypatch):
    monkeypatch.setattr(batch, "grade_submission", misbehaving(batch.grade_submission))


def run(klass_dir, out, cache, **kw):
    kw.setdefault("jobs", 2)
    return grade_and_report(PROBLEM_FILES, str(klass_dir), str(out), cache_dir=str(cache), time_limit=3.0, **kw)


def read_csv(path: Path) -> dict[str, dict]:
    with open(path, newline="") as handle:
        return {row["student"]: row for row in csv.DictReader(handle)}


@pytest.fixture(scope="module")
def graded(klass, tmp_path_factory):
    """One full run with 2 jobs (module-scoped: several tests read its outputs)."""
    folder, expected = klass
    out = tmp_path_factory.mktemp("out")
    cache = tmp_path_factory.mktemp("cache")
    mp = pytest.MonkeyPatch()
    mp.setattr(batch, "grade_submission", misbehaving(batch.grade_submission))
    try:
        result = run(folder, out, cache)
    finally:
        mp.undo()
    return out, cache, result


def test_class_of_56_gets_the_scores_its_mistakes_deserve(klass, graded):
    _, expected = klass
    out, _, (class_run, records, _) = graded
    assert len(expected) == 56 and class_run.graded == 56 and len(records) == 56
    rows = read_csv(out / "grades.csv")
    assert set(rows) == set(expected)
    for student, (kind, total) in expected.items():
        assert float(rows[student]["total"]) == pytest.approx(total, abs=1e-6), (student, kind)
        assert float(rows[student]["max_total"]) == MAX_TOTAL
    assert not PWNED.exists(), "a submission got code executed"


def test_summary_counts_verdicts_and_class_wide_mistakes(klass, graded):
    _, expected = klass
    out, _, _ = graded
    data = json.loads((out / "summary.json").read_text())
    by_q = {(q["problem"], q["question"]): q for q in data["questions"]}
    kinds = [k for k, _ in expected.values()]
    v = by_q[("craig-6.7-planar-rr", "V")]
    assert v["verdicts"]["incorrect"] == kinds.count("sign_v")
    assert v["mistakes"]["sign_flipped"] == kinds.count("sign_v")
    g = by_q[("craig-6.7-planar-rr", "G")]
    assert g["mistakes"].get("gravity_sign", 0) + g["mistakes"].get("sign_flipped", 0) >= kinds.count("gravity_sign")
    m = by_q[("craig-6.7-planar-rr", "M")]
    assert m["verdicts"]["invalid"] >= kinds.count("injection")
    pr = by_q[("seed-q2-pr", "M")]
    assert pr["verdicts"]["correct"] == 56 - kinds.count("no_pr") - kinds.count("malformed") - kinds.count("python_tag") - kinds.count("crash")
    unusable = {(u["student"].split("-", 1)[1], u["kind"]) for u in data["unusable"]}
    assert ("malformed", "invalid") in unusable and ("python_tag", "invalid") in unusable
    assert ("hang", "timeout") in unusable and ("crash", "invalid") in unusable
    reasons = " ".join(u["reason"] for u in data["unusable"])
    assert "tags such as !!python" in reasons and "crashed" in reasons and "longer than" in reasons
    assert "Submissions that could not be used" in (out / "summary.md").read_text()


def test_every_student_gets_markdown_and_json_feedback(klass, graded):
    _, expected = klass
    out, _, _ = graded
    for student in expected:
        md = (out / "feedback" / f"{student}.md").read_text()
        data = json.loads((out / "feedback" / f"{student}.json").read_text())
        assert md.startswith(f"# Feedback for {markdown(student)}")  # s000\-correct: escaped for Markdown
        assert set(data["problems"]) == set(PROBLEMS)
    sign = next(s for s, (k, _) in expected.items() if k == "sign_v")
    assert "sign is flipped" in (out / "feedback" / f"{sign}.md").read_text()


def _retried(out: Path) -> set[str]:
    """The students whose records say to grade them again (a crash or a timeout)."""
    found = set()
    for f in (out / "records").glob("*.json"):
        record = json.loads(f.read_text())
        if record.get("retry"):
            found.add(record["student"])
    return found


def test_rerun_reuses_every_record_but_crashes_and_timeouts_and_starts_from_the_cache(klass, graded):
    folder, _ = klass
    out, cache, _ = graded
    before = (out / "grades.csv").read_bytes()
    retry = _retried(out)  # crashes and timeouts say nothing about the work: graded again, with the same outcome
    assert any(s.endswith("-hang") for s in retry) and any(s.endswith("-crash") for s in retry) and len(retry) < 56
    class_run, _, _ = run(folder, out, cache)
    assert (class_run.graded, class_run.reused, class_run.cached_references) == (len(retry), 56 - len(retry), 3)
    assert (out / "grades.csv").read_bytes() == before


@pytest.mark.slow  # the default run has tests/test_jobs_scaling.py's byte-for-byte comparison of 1 and 2 jobs
def test_jobs_1_and_jobs_2_give_byte_identical_outputs(klass, graded, tmp_path):
    folder, _ = klass
    out2, cache, _ = graded
    run(folder, tmp_path, cache, jobs=1)
    for name in ("grades.csv", "summary.json", "summary.md"):
        assert (tmp_path / name).read_bytes() == (out2 / name).read_bytes(), name


def test_interrupted_run_keeps_what_was_graded_and_resumes(klass, graded, tmp_path):
    folder, expected = klass
    out_full, cache, _ = graded
    seen = []

    class Stop(Exception):
        pass

    def progress(n):
        seen.append(n)
        if len(seen) == 15:
            raise Stop

    with pytest.raises(Stop):
        batch.grade_class(batch.load_problems(PROBLEM_FILES), batch.discover_students(folder), tmp_path,
                          render=render_result, jobs=2, cache_dir=cache, time_limit=3.0, progress=progress)
    kept = list((tmp_path / "records").glob("*.json"))
    assert 15 <= len(kept) < 56
    for f in kept:
        json.loads(f.read_text())  # every record on disk is whole
    retried = len(_retried(tmp_path))
    class_run, _, _ = run(folder, tmp_path, cache)
    assert class_run.reused == len(kept) - retried and class_run.graded == 56 - len(kept) + retried
    assert (tmp_path / "grades.csv").read_bytes() == (out_full / "grades.csv").read_bytes()


def test_changed_submission_is_regraded_and_fresh_regrades_all(klass, graded, tmp_path):
    folder, expected = klass
    out_full, cache, _ = graded
    shutil.copytree(out_full, tmp_path, dirs_exist_ok=True)
    student = sorted(expected)[0]
    victim = next((folder / student).glob("*.yaml"))
    original = victim.read_text()
    try:
        victim.write_text(original + "\n# edited\n")
        retry = len(_retried(tmp_path))
        class_run, _, _ = run(folder, tmp_path, cache)
        assert (class_run.graded, class_run.reused) == (1 + retry, 55 - retry)
    finally:
        victim.write_text(original)
    class_run, _, _ = run(folder, tmp_path, cache, fresh=True)
    assert class_run.graded == 56


def test_shards_merged_equal_one_run(klass, graded, tmp_path):
    folder, _ = klass
    out_full, cache, _ = graded
    shards = []
    for k in (1, 2, 3):
        out = tmp_path / f"shard{k}"
        run(folder, out, cache, shard=(k, 3))
        shards.append(str(out))
    sizes = [len(list((Path(s) / "records").glob("*.json"))) for s in shards]
    assert sum(sizes) == 56 and all(sizes)
    merge_outputs(shards, str(tmp_path / "merged"))
    assert (tmp_path / "merged" / "grades.csv").read_bytes() == (out_full / "grades.csv").read_bytes()
    assert (tmp_path / "merged" / "summary.json").read_bytes() == (out_full / "summary.json").read_bytes()


def test_cli_grade_exit_codes_junit_and_fail_under(klass, graded, tmp_path):
    folder, expected = klass
    _, cache, _ = graded
    runner = CliRunner()
    args = ["grade", *PROBLEM_FILES, "--submissions", str(folder), "--out", str(tmp_path / "o"), "--cache", str(cache),
            "--time-limit", "3", "--junit", str(tmp_path / "junit.xml")]
    result = runner.invoke(cli, args)
    assert result.exit_code == 0, result.output
    assert "graded 56 students" in result.output
    junit = (tmp_path / "junit.xml").read_text()
    assert junit.count("<testsuite ") == 56 and "<failure" in junit and "<error" in junit
    result = runner.invoke(cli, args + ["--fail-under", f"{FULL}"])
    assert result.exit_code == 1
    result = runner.invoke(cli, args + ["--fail-under", "0"])
    assert result.exit_code == 0
    bad = runner.invoke(cli, ["grade", str(tmp_path / "nope.yaml"), "--submissions", str(folder), "--out", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "Traceback" not in bad.output


def test_gradescope_results_for_a_single_student(klass, tmp_path):
    folder, expected = klass
    student = next(s for s, (k, _) in expected.items() if k == "sign_v")
    one = tmp_path / "one"
    (one / student).mkdir(parents=True)
    for f in (folder / student).glob("*.yaml"):
        (one / student / f.name).write_text(f.read_text())
    result = CliRunner().invoke(cli, ["grade", *PROBLEM_FILES, "-s", str(one), "-o", str(tmp_path / "o"),
                                      "--cache", str(tmp_path / "c"), "--gradescope", str(tmp_path / "results.json")])
    assert result.exit_code == 0, result.output
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["score"] == pytest.approx(FULL - 3)
    names = {t["name"]: t for t in data["tests"]}
    assert names["craig-6.7-planar-rr:V"]["status"] == "failed" and names["craig-6.7-planar-rr:M"]["status"] == "passed"

"""The per-submission time limit holds even where the in-process alarm cannot reach: a step stuck
in a C call (here: SIGALRM blocked, as during a long big-integer operation) is stopped by the
parent 10% after the limit, and the rest of the class is graded."""

from __future__ import annotations

import json
import signal
import time

import yaml

import robograde.batch as batch
from conftest import PROBLEMS
from robograde.gradebook import grade_and_report

M = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
     ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]


def stuck_in_c(real):
    def grade(submission, reference, **kw):
        if submission.student == "stuck":
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})  # the alarm can no longer interrupt
            time.sleep(60)
        return real(submission, reference, **kw)

    return grade


def test_a_step_stuck_beyond_the_alarm_is_stopped_at_the_limit_plus_ten_percent(tmp_path, monkeypatch):
    monkeypatch.setattr(batch, "grade_submission", stuck_in_c(batch.grade_submission))
    klass = tmp_path / "class"
    klass.mkdir()
    for name in ("ada", "stuck", "zoe"):
        (klass / f"{name}.yaml").write_text(yaml.safe_dump(
            {"problem": "craig-6.7-planar-rr", "student": name, "answers": {"M": M}}))
    started = time.monotonic()
    _, records, _ = grade_and_report([str(PROBLEMS / "craig-6.7-planar-rr.yaml")], str(klass), str(tmp_path / "out"),
                                     cache_dir=str(tmp_path / "cache"), time_limit=2.0, jobs=2)
    elapsed = time.monotonic() - started
    by = {r["student"]: r for r in records}
    stuck = by["stuck"]["problems"]["craig-6.7-planar-rr"]
    assert stuck["status"] == "timeout"
    assert "longer than 2.2 s (the time limit 2 s, plus 10%)" in json.dumps(by["stuck"])
    for name in ("ada", "zoe"):
        assert by[name]["problems"]["craig-6.7-planar-rr"]["result"]["questions"][0]["score"] == 4
    # a hang guard, not a timing target: the stuck step sleeps 60 s, so finishing well before that
    # shows it was stopped (which limit stopped it is in the message above); loose enough for a busy machine
    assert elapsed < 45, elapsed

"""The per-submission time limit holds even where the in-process alarm cannot reach: a step stuck
in a C call (here: SIGALRM blocked, as during a long big-integer operation) is stopped by the
parent 10% after the limit, and the rest of the class is graded.

This tests the wall-clock safety net itself, so the limit is in seconds; the assertions are not:
they check the stated outcome (a timeout record naming the limit), that the stuck step never ran to
its end and that its process is gone. Nothing asserts how long the run took, so a loaded machine
cannot fail it (the honest students' steps take about 0.02 s, a hundredth of the 2 s limit).
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import yaml

import robograde.batch as batch
from conftest import PROBLEMS
from robograde.gradebook import grade_and_report

M = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
     ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]


def stuck_in_c(real, traces: Path):
    """grade_submission, except that for the student "stuck" it first sleeps 60 s with the alarm
    blocked; in ``traces`` it leaves its process id, and a mark if the sleep ever ends."""

    def grade(submission, reference, **kw):
        if submission.student == "stuck":
            (traces / "stuck.pid").write_text(str(os.getpid()))
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})  # the alarm can no longer interrupt
            try:
                time.sleep(60)
            finally:  # reached only if the sleep ends (the alarm may be raised right after it): not when stopped
                (traces / "stuck.woke").write_text("the stuck step ran to its end")
        return real(submission, reference, **kw)

    return grade


def running(pid: int) -> bool:
    """Whether the child process ``pid`` of this one still runs (an ended one, reaped or not, does not)."""
    try:
        ended, _ = os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:  # ended, and reaped already
        return False
    return ended == 0


def test_a_step_stuck_beyond_the_alarm_is_stopped_at_the_limit_plus_ten_percent(tmp_path, monkeypatch):
    traces = tmp_path / "traces"
    traces.mkdir()
    monkeypatch.setattr(batch, "grade_submission", stuck_in_c(batch.grade_submission, traces))
    klass = tmp_path / "class"
    klass.mkdir()
    for name in ("ada", "stuck", "zoe"):
        (klass / f"{name}.yaml").write_text(yaml.safe_dump(
            {"problem": "craig-6.7-planar-rr", "student": name, "answers": {"M": M}}))
    _, records, _ = grade_and_report([str(PROBLEMS / "craig-6.7-planar-rr.yaml")], str(klass), str(tmp_path / "out"),
                                     cache_dir=str(tmp_path / "cache"), time_limit=2.0, jobs=2)
    by = {r["student"]: r for r in records}
    stuck = by["stuck"]["problems"]["craig-6.7-planar-rr"]
    assert stuck["status"] == "timeout"
    assert "longer than 2.2 s (the time limit 2 s, plus 10%)" in json.dumps(by["stuck"])
    for name in ("ada", "zoe"):
        assert by[name]["problems"]["craig-6.7-planar-rr"]["result"]["questions"][0]["score"] == 4
    # stopped, not waited for: the stuck step never ran to its end, and its worker process is gone
    # (waiting for it would leave the mark; giving up on it without stopping it would leave it running)
    assert not (traces / "stuck.woke").exists()
    assert not running(int((traces / "stuck.pid").read_text()))

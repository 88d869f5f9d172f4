"""The command lines of docs/ci.md, run as written against a student repository built here."""

from __future__ import annotations

import os
import re
import shlex
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from conftest import PROBLEMS, ROOT, SOLUTIONS
from robograde.commands import cli

DOC = ROOT / "docs" / "ci.md"
SEED = ["seed-q1-one-link", "seed-q2-pr"]


def doc_commands() -> list[str]:
    """Every `robograde grade|merge ...` command line in docs/ci.md (YAML steps and shell blocks)."""
    lines = []
    for line in DOC.read_text().splitlines():
        m = re.search(r"(robograde (?:grade|merge) .*)$", line)
        if m:
            lines.append(m.group(1).strip())
    return lines


@pytest.fixture
def student_repo(tmp_path, monkeypatch):
    (tmp_path / "course" / "problems").mkdir(parents=True)
    (tmp_path / "answers").mkdir()
    for name in SEED:
        shutil.copy(PROBLEMS / f"{name}.yaml", tmp_path / "course" / "problems")
        shutil.copy(SOLUTIONS / f"{name}.yaml", tmp_path / "answers")
    (tmp_path / "problems").mkdir()
    for name in SEED:
        shutil.copy(PROBLEMS / f"{name}.yaml", tmp_path / "problems")
    for student in ("ada", "grace", "linus"):
        (tmp_path / "class" / student).mkdir(parents=True)
        for name in SEED:
            shutil.copy(SOLUTIONS / f"{name}.yaml", tmp_path / "class" / student)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GITHUB_ACTOR", "ada")
    monkeypatch.setenv("GITLAB_USER_LOGIN", "ada")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path


def invoke(line: str):
    args = shlex.split(os.path.expandvars(line))
    assert args[0] == "robograde"
    return CliRunner().invoke(cli, args[1:])


def test_the_page_has_the_commands_it_promises():
    commands = doc_commands()
    assert sum("--student" in c for c in commands) == 2  # GitHub Actions and GitLab CI
    assert any("--shard 1/2" in c for c in commands) and any(c.startswith("robograde merge") for c in commands)


def test_student_repository_commands_pass_when_every_answer_is_right(student_repo):
    for line in [c for c in doc_commands() if "--student" in c]:
        result = invoke(line)
        assert result.exit_code == 0, (line, result.output)
        assert (student_repo / "out" / "junit.xml").read_text().count("<testcase ") == 5
        assert (student_repo / "out" / "feedback" / "ada.md").exists()


def test_student_repository_commands_fail_on_a_wrong_answer(student_repo):
    answer = student_repo / "answers" / "seed-q2-pr.yaml"
    answer.write_text(answer.read_text().replace('["m1 + m2", 0]', '["m1", 0]'))
    for line in [c for c in doc_commands() if "--student" in c]:
        result = invoke(line)
        assert result.exit_code == 1, (line, result.output)
        assert "<failure" in (student_repo / "out" / "junit.xml").read_text()


def test_class_matrix_commands_shard_and_merge(student_repo):
    for line in [c for c in doc_commands() if "--student" not in c]:
        result = invoke(line)
        assert result.exit_code == 0, (line, result.output)
    rows = (student_repo / "out" / "grades.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["ada", "grace", "linus"]
    assert (student_repo / "out" / "junit.xml").read_text().count("<testsuite ") == 3

"""`robograde template` keeps its templates where `check` keeps its cache, and --no-cache keeps none."""

from __future__ import annotations

import yaml
from click.testing import CliRunner

from conftest import PROBLEMS
from robograde.commands import cli

PROBLEM = PROBLEMS / "seed-q2-pr.yaml"


def run(*args, env):
    return CliRunner().invoke(cli, ["template", str(PROBLEM), *args], env=env)


def question_ids() -> list[str]:
    """The questions of the problem file, read here with yaml."""
    return [q["id"] for q in yaml.safe_load(PROBLEM.read_text(encoding="utf-8"))["questions"]]


def test_template_keeps_its_cache_in_the_folder_given_and_none_with_no_cache(tmp_path):
    home = tmp_path / "home-cache"
    env = {"XDG_CACHE_HOME": str(home)}
    first = run("--cache", str(tmp_path / "mine"), env=env)
    again = run("--cache", str(tmp_path / "mine"), env=env)
    assert first.exit_code == 0 and again.exit_code == 0, first.output + again.output
    assert first.stdout == again.stdout  # the second one read from the cache: the same template
    answers = yaml.safe_load(first.stdout)["answers"]
    assert list(answers) == question_ids()
    assert any(f.is_file() for f in (tmp_path / "mine").rglob("*"))  # kept in the folder given...
    assert not home.exists()  # ... not in the default one
    fresh = run("--no-cache", env=env)
    assert fresh.exit_code == 0 and fresh.stdout == first.stdout
    assert not home.exists()  # --no-cache writes nothing anywhere


def test_template_help_lists_the_cache_options_as_check_does():
    template = CliRunner().invoke(cli, ["template", "--help"]).output
    check = CliRunner().invoke(cli, ["check", "--help"]).output
    for option in ("--cache DIRECTORY", "--no-cache"):
        assert option in template and option in check

"""`grade FOLDER` reads every entry of a folder of problems, or names it: nothing is skipped silently."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from conftest import PROBLEMS, ROOT
from robograde.commands import cli

SOLUTIONS = ROOT / "solutions" / "seed-q1-one-link"


def grade(folder, out):
    return CliRunner().invoke(cli, ["grade", str(folder), "--submissions", str(SOLUTIONS), "-o", str(out), "--jobs", "1"])


@pytest.mark.parametrize("name, what", [("notes.txt", "a .txt file"), (".DS_Store", "a hidden file"),
                                        ("README", "a file without an extension"), ("old", "a folder")])
def test_a_file_that_is_no_problem_in_a_folder_of_problems_is_named_in_one_line(tmp_path, name, what):
    folder = tmp_path / "problems"
    folder.mkdir()
    (folder / "seed-q1-one-link.yaml").write_bytes((PROBLEMS / "seed-q1-one-link.yaml").read_bytes())
    stray = folder / name
    stray.mkdir() if name == "old" else stray.write_text("not a problem\n")
    result = grade(folder, tmp_path / "out")
    assert result.exit_code == 2, result.output  # unusable input, as for a sealed pack among the problems
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {stray}: <top level>: not a problem file ({what}"), result.output
    assert "give the problem files by name" in lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", ["seed-q1-one-link.yaml", "SEED-Q1.YAML", "seed-q1.yml"])
def test_a_folder_holding_only_problem_files_is_graded(tmp_path, name):
    folder = tmp_path / "problems"
    folder.mkdir()
    (folder / name).write_bytes((PROBLEMS / "seed-q1-one-link.yaml").read_bytes())
    result = grade(folder, tmp_path / "out")
    assert result.exit_code in (0, 1), result.output
    assert (tmp_path / "out" / "summary.md").exists()

"""The example runs of docs/authoring.md print what robograde prints, and its files are docs/examples.

How the page is read:

- An example run is a fenced block whose first line starts with ``$ robograde ``. Every ``$ `` line
  in it is a command; the lines up to the next ``$ `` line are what the command prints (standard
  output and standard error interleaved, as a terminal shows them). They are compared exactly,
  after stripping trailing whitespace from each line and blank lines from the end.
- ``exit status: N`` as the last line of a command's output is the exit status it must have.
- A line ``...`` stands for lines the page leaves out (any number, also none).
- ``$ cat FILE`` shows a file an earlier command of the same block wrote (read here, not run).
- Each block runs in a fresh copy of docs/examples, its commands in order in that one folder,
  in-process with click's CliRunner (the command line split with shlex), with no
  ``ROBOGRADE_SECRET`` and no ``COLUMNS`` from the outside (so text is 100 columns wide, as
  robograde prints it when standard output is not a terminal) and a cache folder of this
  module's own.
- The one thing normalised, on both sides, because it varies from run to run: the elapsed time
  in grade's summary line (``in 0.4 s``). Nothing else: paths are relative to the folder.
- A ```` ```yaml ```` block right after ``<!-- file: NAME -->`` is exactly docs/examples/NAME; after
  ``<!-- excerpt: NAME -->`` its lines appear, one after another, in docs/examples/NAME. Every yaml
  block of the page is one or the other, and every file of docs/examples is named on the page.

Nothing here rewrites the page: when the page and the program disagree, the test fails.
"""

from __future__ import annotations

import re
import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import ROOT
from robograde.commands import cli

DOC = ROOT / "docs" / "authoring.md"
EXAMPLES = ROOT / "docs" / "examples"

# DISABLED, NOT RUN: other pages with example runs (``$ robograde`` or ``$ PYTHONPATH=cli python3 -m
# robograde``). They are being edited by others and the lead decides when they join. They run from
# the repository root, and submission-format.md and problem-format.md read inputs kept outside the
# repository (/tmp/robograde-docs/...), which would first have to move into docs/examples.
DISABLED_PAGES = ["docs/submission-format.md", "docs/problem-format.md", "docs/sheet.md"]

ELISION = "..."
EXIT = re.compile(r"exit status: (\d+)\Z")
ELAPSED = re.compile(r"(?<=, in )\d+(?:\.\d+)? s(?=; )")  # grade's "..., in 0.4 s; wrote ..."
MARKER = re.compile(r"<!--\s*(file|excerpt):\s*(\S+)\s*-->\Z")


@dataclass(frozen=True)
class Block:
    """A fenced block of a page: its language, lines, first line number and the marker before it."""

    page: Path
    line: int
    lang: str
    lines: tuple[str, ...]
    marker: tuple[str, str] | None

    @property
    def is_run(self) -> bool:
        return bool(self.lines) and self.lines[0].startswith("$ robograde ")


@dataclass(frozen=True)
class Command:
    """One ``$`` line of an example run, with the output and exit status the page shows."""

    line: str
    expected: tuple[str, ...]
    exit_code: int | None

    @classmethod
    def from_lines(cls, command: str, shown: list[str]) -> Command:
        while shown and not shown[-1].strip():
            shown = shown[:-1]
        code = None
        if shown and (m := EXIT.match(shown[-1].strip())):
            code, shown = int(m.group(1)), shown[:-1]
        return cls(command[2:], tuple(shown), code)


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page``, in order."""
    out, current, previous = [], None, ""
    for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
        if current is None:
            if line.startswith("```"):
                marker = MARKER.match(previous.strip())
                current = (number + 1, line[3:].strip(), [], marker.groups() if marker else None)
            elif line.strip():
                previous = line
        elif line.startswith("```"):
            start, lang, lines, marker = current
            out.append(Block(page, start, lang, tuple(lines), marker))
            current, previous = None, ""
        else:
            current[2].append(line)
    assert current is None, f"{page.name}: the fenced block opened at line {current[0] - 1} is not closed"
    return out


def commands(block: Block) -> list[Command]:
    """The commands of an example run with what the page says each prints."""
    out, command, shown = [], None, []
    for line in block.lines:
        if line.startswith("$ "):
            if command is not None:
                out.append(Command.from_lines(command, shown))
            command, shown = line, []
        else:
            shown.append(line)
    out.append(Command.from_lines(command, shown))
    return out


def normalised(lines) -> list[str]:
    """Lines with trailing white space stripped, blank lines dropped from the end, elapsed time masked."""
    lines = [ELAPSED.sub("<elapsed> s", line.rstrip()) for line in lines]
    while lines and not lines[-1]:
        lines.pop()
    return lines


def matches(shown: list[str], printed: list[str]) -> bool:
    """Whether ``printed`` is ``shown`` with each ``...`` line standing for any run of lines."""
    parts, part = [], []
    for line in shown:
        if line == ELISION:
            parts.append(part)
            part = []
        else:
            part.append(line)
    parts.append(part)
    if len(parts) == 1:
        return printed == shown
    first, *middle, last = parts
    if printed[: len(first)] != first:
        return False
    at, end = len(first), len(printed) - len(last)
    if end < at or (last and printed[end:] != last):
        return False
    for part in middle:
        found = next((k for k in range(at, end - len(part) + 1) if printed[k : k + len(part)] == part), None)
        if found is None:
            return False
        at = found + len(part)
    return True


def run(command: Command, folder: Path, env: dict) -> tuple[list[str], int]:
    """What ``command`` prints in ``folder`` (stdout and stderr as one stream) and its exit status."""
    argv = shlex.split(command.line)
    if argv[0] == "cat":
        assert len(argv) == 2, f"$ cat takes one file: {command.line}"
        return (folder / argv[1]).read_text(encoding="utf-8").splitlines(), 0
    assert argv[0] == "robograde", f"only robograde and cat are run: {command.line}"
    result = CliRunner().invoke(cli, argv[1:], prog_name="robograde", env=env)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result.output.splitlines(), result.exit_code


def runs(page: Path) -> list[Block]:
    return [b for b in blocks(page) if b.is_run]


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    """One cache folder for the module's runs (the reference answers are derived once)."""
    return tmp_path_factory.mktemp("doc-cache")


def environment(cache: Path, home: Path) -> dict:
    """The runs' environment: nothing from the outside that changes what robograde prints."""
    return {"ROBOGRADE_SECRET": None, "COLUMNS": None, "CI": None, "XDG_CACHE_HOME": str(cache),
            "HOME": str(home)}


@pytest.mark.parametrize("block", runs(DOC), ids=lambda b: f"{b.page.name}:{b.line}")
def test_example_run_prints_what_the_page_shows(block, cache, tmp_path, monkeypatch):
    folder = tmp_path / "work"
    shutil.copytree(EXAMPLES, folder)
    (tmp_path / "home").mkdir()
    monkeypatch.chdir(folder)
    env = environment(cache, tmp_path / "home")
    for command in commands(block):
        printed, code = run(command, folder, env)
        shown = normalised(command.expected)
        got = normalised(printed)
        assert matches(shown, got), (
            f"{block.page.name} line {block.line}: `$ {command.line}` prints\n" + "\n".join(got)
            + "\n\nbut the page shows\n" + "\n".join(shown))
        if command.exit_code is not None:
            assert code == command.exit_code, f"`$ {command.line}` exits {code}, the page says {command.exit_code}"


def test_the_page_has_example_runs_with_their_exit_status():
    found = runs(DOC)
    assert len(found) >= 10
    stated = [c.exit_code for b in found for c in commands(b) if c.line.startswith("robograde ")]
    assert None not in stated, "every robograde run on the page states its exit status"
    hidden = [b.line for b in blocks(DOC) if not b.is_run and any(line.startswith("$ ") for line in b.lines)]
    assert not hidden, f"{DOC.name}: blocks at lines {hidden} hold commands but do not start with `$ robograde `"


def test_yaml_blocks_are_the_example_files():
    yaml_blocks = [b for b in blocks(DOC) if b.lang == "yaml"]
    assert yaml_blocks
    for b in yaml_blocks:
        assert b.marker is not None, f"{DOC.name} line {b.line}: a yaml block needs <!-- file: NAME --> or <!-- excerpt: NAME -->"
        kind, name = b.marker
        path = EXAMPLES / name
        assert path.is_file(), f"{DOC.name} line {b.line}: docs/examples/{name} does not exist"
        text = path.read_text(encoding="utf-8")
        if kind == "file":
            assert text == "\n".join(b.lines) + "\n", f"{DOC.name} line {b.line}: docs/examples/{name} is not the block"
        else:
            lines, part = text.splitlines(), list(b.lines)
            assert any(lines[k : k + len(part)] == part for k in range(len(lines))), (
                f"{DOC.name} line {b.line}: the block is not a run of lines of docs/examples/{name}")


def test_every_example_file_is_named_on_the_page():
    text = DOC.read_text(encoding="utf-8")
    files = [p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*") if p.is_file()]
    assert files
    unnamed = [f for f in files if f not in text]
    assert not unnamed, f"files in docs/examples the page never names: {unnamed}"


def test_the_class_folder_holds_what_the_page_says():
    """class/ada.yaml is ada's file, and cyd handed in ada's file unchanged (student: ada and all)."""
    ada = (EXAMPLES / "ada.yaml").read_bytes()
    assert (EXAMPLES / "class" / "ada.yaml").read_bytes() == ada
    assert (EXAMPLES / "class" / "cyd.yaml").read_bytes() == ada
    assert sorted(p.name for p in (EXAMPLES / "class").iterdir()) == ["ada.yaml", "bob.yaml", "cyd.yaml"]


def test_the_demo_secret_is_published_as_a_demo():
    secret = (EXAMPLES / "demo-course-secret").read_text(encoding="utf-8")
    assert len(secret.strip()) >= 16 and "\n" not in secret.strip()
    assert "demo" in secret and "demo" in (EXAMPLES / "demo-course-secret").name
    assert "published demo secret" in DOC.read_text(encoding="utf-8")


@pytest.mark.parametrize(("shown", "printed", "expected"), [
    (["a", "b"], ["a", "b"], True),
    (["a", "b"], ["a", "b", "c"], False),
    (["a", "...", "d"], ["a", "b", "c", "d"], True),
    (["a", "...", "d"], ["a", "d"], True),
    (["...", "c"], ["a", "b", "c"], True),
    (["...", "b", "..."], ["a", "b", "c"], True),
    (["...", "x", "..."], ["a", "b", "c"], False),
    (["a", "...", "a"], ["a"], False),
])
def test_elision_stands_for_any_run_of_lines(shown, printed, expected):
    assert matches(shown, printed) is expected

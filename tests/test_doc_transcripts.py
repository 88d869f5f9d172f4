"""The example runs of the documentation pages print what robograde prints, and their files are docs/examples.

The pages are PAGES: docs/authoring.md, docs/submission-format.md, docs/problem-format.md and
docs/sheet.md (docs/grading.md and the other pages have no example runs). How a page is read:

- An example run is a fenced block whose first line starts with ``$ robograde ``. Every ``$ `` line
  in it is a command; the lines up to the next ``$ `` line are what the command prints (standard
  output and standard error interleaved, as a terminal shows them). They are compared exactly,
  after stripping trailing whitespace from each line and blank lines from the end.
- ``exit status: N`` as the last line of a command's output is the exit status it must have.
- A line ``...`` stands for lines the page leaves out (any number, also none).
- ``$ cat FILE`` shows a file an earlier command of the same block wrote (read here, not run).
- ``$ robograde ... > FILE`` writes what the command prints on standard output to FILE (in the
  folder); its standard error is what the page shows.
- Each block runs in a fresh copy of docs/examples, its commands in order in that one folder,
  in-process with click's CliRunner (the command line split with shlex), with no
  ``ROBOGRADE_SECRET`` and no ``COLUMNS`` from the outside (so text is 100 columns wide, as
  robograde prints it when standard output is not a terminal) and a cache folder of this
  module's own.
- The one thing normalised, on both sides, because it varies from run to run: the elapsed time
  in grade's summary line (``in 0.4 s``). Nothing else: paths are relative to the folder.
- A ```` ```yaml ```` block right after ``<!-- file: NAME -->`` is exactly docs/examples/NAME; after
  ``<!-- excerpt: NAME -->`` its lines appear, one after another, in docs/examples/NAME; after
  ``<!-- fragment -->`` it is a part of a problem or submission written for the page (a key and
  its value, no file of its own), which must be YAML that robograde's reader accepts. Every yaml
  block of a page is one of the three, and every file of docs/examples is named on a page.
- The files of docs/examples that are the repository's problems and solutions (REPOSITORY_COPIES)
  are byte for byte those files, so the runs show what the course's own files give.
- Each page says in its opening (before its first ``## `` heading) where its example files are
  and that this module runs its examples.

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
from robograde.errors import SpecError
from robograde.yamlio import load_yaml

DOCS = ROOT / "docs"
PAGES = [DOCS / "authoring.md", DOCS / "submission-format.md", DOCS / "problem-format.md", DOCS / "sheet.md"]
EXAMPLES = DOCS / "examples"

# Files of docs/examples that are copies of the repository's problems and solutions.
REPOSITORY_COPIES = {
    "craig-6.7-planar-rr.yaml": "problems/craig-6.7-planar-rr.yaml",
    "seed-q2-pr.yaml": "problems/seed-q2-pr.yaml",
    "seed-q3-pr-cartesian.yaml": "problems/seed-q3-pr-cartesian.yaml",
    "seed-q2-pr-solution.yaml": "solutions/seed-q2-pr.yaml",
    "seed-q3-pr-cartesian-solution.yaml": "solutions/seed-q3-pr-cartesian.yaml",
}

ELISION = "..."
EXIT = re.compile(r"exit status: (\d+)\Z")
ELAPSED = re.compile(r"(?<=, in )\d+(?:\.\d+)? s(?=; )")  # grade's "..., in 0.4 s; wrote ..."
MARKER = re.compile(r"<!--\s*(file|excerpt):\s*(\S+)\s*-->\Z|<!--\s*(fragment)\s*-->\Z")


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


def _marker(found: re.Match | None) -> tuple[str, str] | None:
    if found is None:
        return None
    kind, name, fragment = found.groups()
    return (fragment, "") if fragment else (kind, name)


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page``, in order."""
    out, current, previous = [], None, ""
    for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
        if current is None:
            if line.startswith("```"):
                marker = MARKER.match(previous.strip())
                current = (number + 1, line[3:].strip(), [], _marker(marker))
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
    redirect = None
    if ">" in argv:
        assert argv.index(">") == len(argv) - 2, f"`> FILE` ends the command: {command.line}"
        argv, redirect = argv[:-2], folder / argv[-1]
    result = CliRunner().invoke(cli, argv[1:], prog_name="robograde", env=env)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    if redirect is None:
        return result.output.splitlines(), result.exit_code
    redirect.write_bytes(result.stdout_bytes)
    return result.stderr.splitlines(), result.exit_code


def runs(page: Path) -> list[Block]:
    return [b for b in blocks(page) if b.is_run]


def all_runs() -> list[Block]:
    return [b for page in PAGES for b in runs(page)]


def opening(page: Path) -> str:
    """The page's text before its first ``## `` heading."""
    return page.read_text(encoding="utf-8").split("\n## ", 1)[0]


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    """One cache folder for the module's runs (the reference answers are derived once)."""
    return tmp_path_factory.mktemp("doc-cache")


def environment(cache: Path, home: Path) -> dict:
    """The runs' environment: nothing from the outside that changes what robograde prints."""
    return {"ROBOGRADE_SECRET": None, "COLUMNS": None, "CI": None, "XDG_CACHE_HOME": str(cache),
            "HOME": str(home)}


@pytest.mark.parametrize("block", all_runs(), ids=lambda b: f"{b.page.name}:{b.line}")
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


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_the_page_has_example_runs_with_their_exit_status(page):
    found = runs(page)
    assert len(found) >= 3
    stated = [(b.line, c.exit_code) for b in found for c in commands(b) if c.line.startswith("robograde ")]
    unstated = [line for line, code in stated if code is None]
    assert not unstated, f"{page.name}: the runs of the blocks at lines {unstated} do not state their exit status"
    hidden = [b.line for b in blocks(page) if not b.is_run and any(line.startswith("$ ") for line in b.lines)]
    assert not hidden, f"{page.name}: blocks at lines {hidden} hold commands but do not start with `$ robograde `"


def test_no_other_page_has_example_runs():
    """A page with example runs belongs in PAGES, so that its runs are run."""
    others = [p for p in sorted(DOCS.rglob("*.md")) if p not in PAGES]
    assert others
    with_runs = [p.relative_to(ROOT).as_posix() for p in others
                 if any(line.lstrip().startswith("$ robograde") for b in blocks(p) for line in b.lines)]
    assert not with_runs, f"pages with example runs that this module does not run: {with_runs}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_the_opening_says_where_the_files_are_and_that_the_runs_are_tested(page):
    text = opening(page)
    assert "docs/examples/" in text, f"{page.name}: the opening does not say the example files are in docs/examples/"
    assert "tests/test_doc_transcripts.py" in text, f"{page.name}: the opening does not name tests/test_doc_transcripts.py"


def yaml_blocks() -> list[Block]:
    return [b for page in PAGES for b in blocks(page) if b.lang == "yaml"]


def test_the_pages_show_example_files():
    """The markers are found: the pages that show whole example files are seen to show them."""
    shown = {b.page.name for b in yaml_blocks() if b.marker and b.marker[0] == "file"}
    assert {"authoring.md", "submission-format.md", "problem-format.md"} <= shown


@pytest.mark.parametrize("block", yaml_blocks(), ids=lambda b: f"{b.page.name}:{b.line}")
def test_yaml_block_is_its_example_file(block):
    where = f"{block.page.name} line {block.line}"
    assert block.marker is not None, (
        f"{where}: a yaml block needs <!-- file: NAME -->, <!-- excerpt: NAME --> or <!-- fragment -->")
    kind, name = block.marker
    if kind == "fragment":
        load_yaml("\n".join(block.lines) + "\n", source=where, error=SpecError)
        return
    path = EXAMPLES / name
    assert path.is_file(), f"{where}: docs/examples/{name} does not exist"
    text = path.read_text(encoding="utf-8")
    if kind == "file":
        assert text == "\n".join(block.lines) + "\n", f"{where}: docs/examples/{name} is not the block"
    else:
        lines, part = text.splitlines(), list(block.lines)
        assert any(lines[k : k + len(part)] == part for k in range(len(lines))), (
            f"{where}: the block is not a run of lines of docs/examples/{name}")


def test_every_example_file_is_named_on_a_page():
    text = "\n".join(page.read_text(encoding="utf-8") for page in PAGES)
    files = [p.relative_to(EXAMPLES).as_posix() for p in EXAMPLES.rglob("*") if p.is_file()]
    assert files
    unnamed = [f for f in files if f not in text]
    assert not unnamed, f"files in docs/examples no page names: {unnamed}"


@pytest.mark.parametrize(("copy", "original"), sorted(REPOSITORY_COPIES.items()))
def test_example_copies_of_the_course_files_are_those_files(copy, original):
    assert (EXAMPLES / copy).read_bytes() == (ROOT / original).read_bytes(), (
        f"docs/examples/{copy} differs from {original}: copy it again and run this module to see which runs changed")


def test_the_missing_file_of_the_examples_is_missing():
    """submission-format.md shows the error for a submission that does not exist."""
    assert not (EXAMPLES / "does-not-exist.yaml").exists()
    assert "does-not-exist.yaml" in (DOCS / "submission-format.md").read_text(encoding="utf-8")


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
    assert "published demo secret" in (DOCS / "authoring.md").read_text(encoding="utf-8")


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

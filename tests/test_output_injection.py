"""Nothing a student writes can change what an output means: grades.csv, the Markdown feedback and
summary, JUnit XML, the terminal; and a run that cannot write its outputs changes none of them.

Hostile classes are built here with hand-written answers to Craig's Example 6.7 (the planar RR
arm): student ids that are spreadsheet formulas, ``student:`` keys holding a code fence and raw
HTML, file names that are Markdown images, control characters and terminal escape sequences.
"""

from __future__ import annotations

import csv
import errno
import json
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

import robograde.batch as batch
import robograde.gradebook as gradebook
from conftest import PROBLEMS as PROBLEM_DIR
from robograde.commands import cli
from robograde.escape import code_block, code_span, csv_cell, json_text, markdown, printable, xml_text
from robograde.gradebook import feedback_markdown, junit_xml, summary, summary_markdown

PROBLEM = str(PROBLEM_DIR / "craig-6.7-planar-rr.yaml")
PID = "craig-6.7-planar-rr"

M = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
     ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]
G = ["m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*cos(theta1)", "m2*l2*g*cos(theta1 + theta2)"]

#: A `student:` value that closes the report's code fence, then writes raw HTML and a fake total.
FENCE_BREAKER = "x\n```\n<img src=x onerror=alert(1)>\n# Total: 100 / 16\n```"
#: Terminal escapes: retitle the window (OSC), clear the screen (CSI), a C1 CSI, a bidi override.
TERMINAL = "\x1b]0;pwned\x07\x1b[2J\x9b31m\u202eevil"

#: Every character that must never reach an output as it is (control, C1, surrogate, non-character, bidi).
UNSAFE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff\u202a-\u202e\u2066-\u2069\u2028\u2029]")


def doc(student=None, **answers) -> dict:
    d = {"problem": PID}
    if student is not None:
        d["student"] = student
    d["answers"] = answers
    return d


def put(path: Path, data) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False, allow_unicode=True),
                    encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("cache"))


def grade(cache, klass, out, *extra):
    args = ["grade", PROBLEM, "--submissions", str(klass), "--out", str(out), "--cache", cache, "--jobs", "1", *extra]
    return CliRunner().invoke(cli, args)


def outputs(out: Path, *extra: Path) -> dict[str, bytes]:
    """Every report output of a folder (not records/ or students.json), by relative path, with extras."""
    found = {}
    for f in sorted(out.rglob("*")):
        rel = f.relative_to(out).as_posix()
        if f.is_file() and not rel.startswith("records/") and rel != "students.json":
            found[rel] = f.read_bytes()
    for f in extra:
        found[str(f)] = f.read_bytes()
    return found


def leftovers(*folders: Path) -> list[str]:
    """Staging or previous-output entries left in ``folders``."""
    return [f.name for d in folders for f in d.iterdir() if "robograde-staging-" in f.name or "robograde-previous-" in f.name]


_CODE_SPAN = re.compile(r"(?<![`\\])(`+)(?!`)(.+?)(?<!`)\1(?!`)")  # an escaped backtick opens none


def markdown_outside_code(md: str) -> list[str]:
    """The lines of ``md`` that Markdown interprets (CommonMark fences: a block opened by N >= 3
    backticks closes at a line of at least N backticks), with code spans removed."""
    lines, fence = [], None
    for line in md.splitlines():
        stripped = line.strip()
        run = re.fullmatch(r"(`{3,})[^`]*", stripped)
        if fence is None and run:
            fence = len(run.group(1))
        elif fence is not None:
            if re.fullmatch(r"`{%d,}" % fence, stripped):
                fence = None
        else:
            lines.append(_CODE_SPAN.sub("", line))
    assert fence is None, "a code block is left open"
    return lines


def unescaped(line: str, chars: str) -> list[str]:
    """The characters of ``chars`` in ``line`` that no backslash escapes."""
    return [m.group(1) for m in re.finditer(r"(?<!\\)(?:\\\\)*([%s])" % re.escape(chars), line)]


# --------------------------------------------------------------------------- grades.csv


def test_formula_cells_in_grades_csv_are_neutralised(cache, tmp_path):
    klass = tmp_path / "class"
    hostile = ['=HYPERLINK("http:__evil","x")', "+1", "-2+3", "@SUM(A1)", " =1+1", "a;=1+1"]
    for student in hostile + ["ada"]:
        put(klass / f"{student}.yaml", doc(M=M, G=G))
    out = tmp_path / "out"
    result = grade(cache, klass, out)
    assert result.exit_code == 0, result.output
    with open(out / "grades.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], rows[1:]
    students = {row[0] for row in body}
    assert students == {"'" + s for s in hostile if s != "a;=1+1"} | {"a;=1+1", "ada"}
    for row in body:
        assert not row[0].lstrip(" ").startswith(("=", "+", "-", "@", "\t", "\r")), row[0]
        assert [float(cell) for cell in row[1:]] == [4, 0, 3, 0, 0, 0, 7, 7, 16]  # numbers stay numbers
    assert header[0] == "student" and header[-2:] == ["total", "max_total"]
    text = (out / "grades.csv").read_text(encoding="utf-8")
    assert '"a;=1+1"' in text  # a cell holding a separator of other locales is quoted, so it stays one cell
    assert "\nada,4,0,3,0,0,0,7,7,16\n" in text  # ordinary rows are written as before
    # the JSON outputs keep the ids exactly
    assert json.loads((out / "feedback" / "_HYPERLINK__http___evil___x__.json").read_text())["student"] == hostile[0]


def test_csv_cells_neutralise_what_owasp_lists():
    for cell in ("=1+1", "+1", "-1", "@A1", "\t=1", "\r=1", " =1", "\x00x"):
        assert not csv_cell(cell).lstrip(" ").startswith(("=", "+", "-", "@", "\t", "\r", "\x00")), cell
        assert UNSAFE.search(csv_cell(cell)) is None
    assert csv_cell("=1+1") == "'=1+1" and csv_cell("\t=1") == "\\t=1"
    assert csv_cell("ada") == "ada" and csv_cell("ben-12345") == "ben-12345" and csv_cell("0012345") == "0012345"


# --------------------------------------------------------------------------- Markdown


def hostile_class(root: Path) -> Path:
    klass = root / "class"
    put(klass / "ada.yaml", doc(student=FENCE_BREAKER, M=M, G=G))
    put(klass / "![t](https:__evil.example_x.png).yaml", doc(M=M))
    put(klass / "ben" / "a.yaml", doc(student=TERMINAL, M=M))
    put(klass / "ben" / "[l](x) <b>notes `x`.txt", "not a submission")
    put(klass / "cleo.yaml", "problem: craig-6.7-planar-rr\nanswers: {M: [[1, 2], [3\n")
    put(klass / "dan.yaml", doc(M=[["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2 `` <i>", 0], [0, 0]]))
    put(klass / "eve.yaml", "problem: craig-6.7-planar-rr\nanswers: !<tag:%1B]0;t%07> {M: 1}\n")  # the error quotes the tag
    put(klass / "fay.yaml", 'problem: craig-6.7-planar-rr\n"x\\e[2J": 1\nanswers: {M: 1}\n')  # ... and the key
    return klass


@pytest.fixture(scope="module")
def hostile(cache, tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    klass = hostile_class(root)
    out = root / "out"
    result = grade(cache, klass, out, "--junit", str(out / "junit.xml"))
    assert result.exit_code == 0, result.output
    return klass, out, result


def test_student_key_with_a_code_fence_cannot_escape_the_feedback_report(hostile):
    _, out, _ = hostile
    md = (out / "feedback" / "ada.md").read_text(encoding="utf-8")
    seen = markdown_outside_code(md)
    assert [line for line in seen if line.startswith("#")] == ["# Feedback for ada", f"## {PID}"]  # no fake heading
    assert not any("Total: 100" in line for line in seen)
    assert not any(unescaped(line, "<[]") for line in seen), seen  # > means something only at a line start
    assert sum(1 for line in md.splitlines() if "Total:" in line and "100" not in line) == 1
    # the report itself is one code block, shown literally, the claim on one line of it
    block = md.split(f"## {PID}\n\n", 1)[1]
    fence = block.splitlines()[0]
    assert set(fence) == {"`"} and len(fence) > 3  # longer than the ``` inside
    assert "student: x\\n```\\n<img src=x onerror=alert(1)>\\n# Total: 100 / 16\\n```" in block
    # the JSON feedback keeps the claim exactly, without double escaping
    data = json.loads((out / "feedback" / "ada.json").read_text(encoding="utf-8"))
    assert data["identity"] == [{"file": "ada.yaml", "claimed": FENCE_BREAKER}]


def test_file_names_are_shown_literally_in_markdown(hostile):
    _, out, _ = hostile
    summary_md = (out / "summary.md").read_text(encoding="utf-8")
    summary_md, _, plots = summary_md.partition("\n## Plots\n")  # robograde's own links: report.html, plots/*.png
    assert [line for line in plots.splitlines() if line] == [
        "The class report with every plot and its numbers: [report.html](report.html).",
        *(f"![{markdown(PID)}: {what}](plots/{PID}-{kind}.png)"
          for what, kind in [("scores", "scores"), ("verdicts per question", "verdicts"), ("wrong entries", "entries")])]
    feedback = {f.name: f.read_text(encoding="utf-8") for f in (out / "feedback").glob("*.md")}
    for name, md in [("summary.md", summary_md), *feedback.items()]:
        for line in markdown_outside_code(md):
            assert not unescaped(line, "<[]`"), (name, line)
            assert not re.match(r" {0,3}(?:[-+*] +)?>", line), (name, line)  # no block quote
            assert UNSAFE.search(line) is None, (name, line)
    image = "![t](https:__evil.example_x.png)"
    assert f"# Feedback for {markdown(image)}" in next(md for md in feedback.values() if md.startswith("# Feedback for !\\["))
    assert markdown("ben/[l](x) <b>notes `x`.txt") in feedback["ben.md"]
    assert markdown("ben/[l](x) <b>notes `x`.txt") in summary_md


def test_answers_echoed_in_feedback_stay_inside_the_report(hostile):
    _, out, _ = hostile
    md = (out / "feedback" / "dan.md").read_text(encoding="utf-8")
    assert markdown_outside_code(md) == ["# Feedback for dan", "", "Total: 0 / 16", "", f"## {PID}", ""]
    block = md.split(f"## {PID}\n\n", 1)[1]
    assert "could not be read: unexpected '`'" in block  # the answer's own backticks, inside the literal report
    fence, *body = block.splitlines()
    assert body[-1] == fence and len(fence) > max(len(run) for run in re.findall("`+", "\n".join(body[:-1])))


def test_markdown_escapes_every_character_with_a_meaning_where_it_has_one():
    assert markdown("`*[]<|~$") == "".join("\\" + ch for ch in "`*[]<|~$")  # markup anywhere in a line
    assert markdown("craig-6.7 (a > b) {x} #3") == "craig-6.7 (a > b) {x} #3"  # markup nowhere here
    assert markdown("> - x") == "\\> - x" and markdown("# x") == "\\# x"  # markup at a line start only
    assert markdown("a\nb\x1b") == "a\\nb\\x1b"  # newlines and escapes shown, visibly (tests/test_markdown_escaping.py renders them)
    assert code_span("student: a`b") == "``student: a`b``"
    assert code_span("``x") == "``` ``x ```"
    assert code_block("a\n````\nb") == ["`````", "a\n````\nb", "`````"]
    assert code_block("plain") == ["```", "plain", "```"]


def test_summary_and_feedback_escape_every_student_string_of_a_record():
    """The renderers, fed a record whose every student-controlled string is hostile."""
    evil = "e\n# Total: 999\n```\n<script>x</script>[l](http://e)\x1b[2J\ud800\ufffe"
    layout = {PID: [{"id": "M", "points": 4}]}
    result = {"problem": PID, "score": 0, "max_score": 4, "keys": [{"question": "M", "key": evil, "read": False}],
              "questions": [{"id": "M", "verdict": "invalid", "score": 0, "max_score": 4, "method": None,
                             "entries": [], "mistakes": ["unreadable"], "feedback": [evil]}]}
    record = {"student": evil, "files": [evil], "errors": [{"file": evil, "kind": "invalid", "reason": evil}],
              "skipped": [{"file": evil, "reason": evil}], "identity": [{"file": evil, "claimed": evil}],
              "problems": {PID: {"status": "invalid", "reason": evil, "result": result, "text": evil}}}
    not_graded = [{"file": evil, "student": evil, "reason": evil, "files": 2}]
    for md in (feedback_markdown(record, layout, not_graded),
               summary_markdown(summary([record], layout, not_graded))):
        md.encode("utf-8")  # a lone surrogate would make it unwritable
        seen = markdown_outside_code(md)
        assert [line for line in seen if re.match(r" {0,3}#", line)] in (["# Feedback for " + markdown(evil), f"## {PID}"],
                                                                          ["# Class summary"] + [l for l in seen if l.startswith("## ")])
        assert not any(re.match(r" {0,3}(?:[-+*]|\d+[.)]) ", line) and "999" in line[:4] for line in seen)
        assert not any(unescaped(line, "<[]`") for line in seen), md
        assert UNSAFE.search(md) is None
    xml = junit_xml([record], layout)
    ET.fromstring(xml.split("\n", 1)[1])
    assert UNSAFE.search(xml) is None


# --------------------------------------------------------------------------- JUnit XML


def test_control_character_in_a_file_name_keeps_junit_parseable(cache, tmp_path):
    klass = tmp_path / "class"
    put(klass / "ctl\x01x.yaml", doc(M=M))
    put(klass / "ada" / "a.yaml", doc(student="ada\x0b\x1b[1m\ufffe", M=M))
    put(klass / "ben.yaml", doc(M=M, G=["m2*l2*g*c12\x1b[31m", "<b>&</b>"]))
    junit = tmp_path / "junit.xml"
    result = grade(cache, klass, tmp_path / "out", "--junit", str(junit))
    assert result.exit_code == 0, result.output
    tree = ET.parse(junit)  # one bad name used to make the whole class's file unparseable
    suites = {s.get("name"): s for s in tree.getroot()}
    assert set(suites) == {"ada", "ben", "ctl\\x01x"}
    failures = "\n".join(f.text or "" for f in tree.iter("error"))
    assert "unexpected '\\x1b'" in failures and "unexpected '<'" in failures  # shown; '<' escaped by the XML writer itself
    assert UNSAFE.search(junit.read_text(encoding="utf-8")) is None


def test_xml_text_removes_what_xml_forbids():
    for ch in "\x00\x01\x08\x0b\x0c\x1f\ud800\udfff\ufffe\uffff":
        element = ET.Element("t", name=xml_text(f"a{ch}b", multiline=False))
        element.text = xml_text(f"a{ch}b\nc\td")
        ET.fromstring(ET.tostring(element, encoding="unicode"))
    assert xml_text("a\nb\tc") == "a\nb\tc"


# --------------------------------------------------------------------------- the terminal


def test_escape_sequences_in_student_ids_reach_the_terminal_escaped(cache, tmp_path):
    submission = put(tmp_path / "sub\x1b[31m.yaml", doc(student=TERMINAL, M=M, G=["m2*l2*g*c12\x1b]0;t\x07", G[1]]))
    runner = CliRunner()
    for color in ("--no-color", "--color"):
        result = runner.invoke(cli, ["check", PROBLEM, str(submission), color])
        assert result.exit_code == 1, result.output
        own = re.sub(r"\x1b\[(?:3[0-9]|90|0)m", "", result.output) if color == "--color" else result.output
        assert UNSAFE.search(own) is None, own  # only robograde's own colours reach the terminal
        assert "student: \\x1b]0;pwned\\x07\\x1b[2J\\x9b31m\\u202eevil" in own
        assert "sub\\x1b[31m.yaml" in own
    # a file that cannot be used: the error message quotes the input (a YAML tag, a key), escaped too
    for text in ("problem: craig-6.7-planar-rr\nanswers: !<tag:%1B]0;t%07> {M: 1}\n",
                 'problem: craig-6.7-planar-rr\n"x\\e[2J": 1\nanswers: {M: 1}\n'):
        broken = put(tmp_path / "broken.yaml", text)
        result = runner.invoke(cli, ["check", PROBLEM, str(broken)])
        assert result.exit_code == 2 and "\\x1b" in result.stderr, result.output
        assert UNSAFE.search(result.output) is None, result.output


def test_grade_stderr_and_stored_feedback_show_escape_sequences_escaped(hostile):
    _, out, result = hostile
    assert UNSAFE.search(result.output) is None, result.output
    assert UNSAFE.search(result.stderr) is None
    assert "\\x1b]0;pwned" in result.stderr  # ben's student: key, named in the identity line
    for f in out.rglob("*"):
        if f.is_file() and f.suffix in (".md", ".csv", ".xml"):
            assert UNSAFE.search(f.read_text(encoding="utf-8")) is None, f
    record = json.loads((out / "feedback" / "ben.json").read_text(encoding="utf-8"))
    assert record["identity"][0]["claimed"] == TERMINAL  # JSON keeps it exactly


def test_printable_shows_every_control_character_and_is_idempotent():
    text = "a\x00\x1b[2J\x7f\x85\x9b\ud800\udcff\ufffe\u202e\u2028\n\tz"
    once = printable(text)
    assert UNSAFE.search(once) is None and "\n" not in once and "\t" not in once
    assert once == "a\\x00\\x1b[2J\\x7f\\x85\\x9b\\ud800\\xff\\ufffe\\u202e\\u2028\\n\\tz"
    assert printable(once) == once
    assert printable("a\nb\tc", multiline=True) == "a\nb\tc"
    assert printable("Größe θ₁ 学生") == "Größe θ₁ 学生"


def test_json_outputs_stay_exact_and_writable():
    data = {"student": "a\udcff\x1b\u202e"}
    text = json_text(json.dumps(data, ensure_ascii=False))
    text.encode("utf-8")
    assert json.loads(text) == data


def test_outputs_of_a_hostile_class_are_byte_identical_across_runs(cache, tmp_path, hostile):
    klass, out, _ = hostile
    again = tmp_path / "again"
    result = grade(cache, klass, again, "--junit", str(again / "junit.xml"))
    assert result.exit_code == 0, result.output
    assert outputs(again) == outputs(out)


# --------------------------------------------------------------------------- writing the outputs


@pytest.fixture
def graded_once(cache, tmp_path):
    """A class graded once into out/ (with --junit beside it); then ada's answer changes."""
    klass = tmp_path / "class"
    put(klass / "ada.yaml", doc(M=M))
    put(klass / "ben.yaml", doc(M=M, G=G))
    out, junit = tmp_path / "out", tmp_path / "reports" / "junit.xml"
    result = grade(cache, klass, out, "--junit", str(junit))
    assert result.exit_code == 0, result.output
    before = outputs(out, junit)
    assert "feedback/ada.md" in before and "grades.csv" in before and "layout.json" in before
    put(klass / "ada.yaml", doc(M=M, G=G))  # the next run would change ada's grade
    put(klass / "cleo.yaml", doc(M=M))  # and add a student
    return klass, out, junit, before


def chmod_restricts() -> bool:
    """Whether a folder chmod'ed read-only refuses new files here (not for root, which may write anyway)."""
    with tempfile.TemporaryDirectory() as d:
        os.chmod(d, 0o555)
        try:
            Path(d, "probe").write_text("")
        except PermissionError:
            return True
        finally:
            os.chmod(d, 0o755)
    return False


READ_ONLY = pytest.mark.skipif(not chmod_restricts(), reason="running as root (or on a disk ignoring modes): a read-only "
                               "folder does not stop writing here; the injected-error tests below cover the same guarantee")


@READ_ONLY
def test_read_only_output_folder_is_a_clear_error_and_leaves_no_partial_outputs(cache, graded_once):
    klass, out, junit, before = graded_once
    folders = [out, out / "feedback", out / "records", junit.parent]
    modes = {f: f.stat().st_mode for f in folders}
    try:
        for f in folders:
            f.chmod(0o555)
        result = grade(cache, klass, out, "--junit", str(junit))
    finally:
        for f, mode in modes.items():
            f.chmod(mode)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and str(out) in result.stderr and "Permission denied" in result.stderr
    assert outputs(out, junit) == before
    assert leftovers(out, junit.parent) == []


@READ_ONLY
def test_read_only_junit_folder_is_a_clear_error_and_changes_no_output(cache, graded_once):
    klass, out, junit, before = graded_once
    mode = junit.parent.stat().st_mode
    try:
        junit.parent.chmod(0o555)
        result = grade(cache, klass, out, "--junit", str(junit))
    finally:
        junit.parent.chmod(mode)
    assert result.exit_code == 2 and str(junit.parent) in result.stderr, result.output
    assert outputs(out, junit) == before and leftovers(out, junit.parent) == []


def failing_after(monkeypatch, n: int, exc: OSError):
    """Make the n-th staged file write (and every later one) fail with ``exc``."""
    real, calls = gradebook._write_text, []

    def write(path, text):
        calls.append(path)
        if len(calls) >= n:
            raise exc
        real(path, text)

    monkeypatch.setattr(gradebook, "_write_text", write)
    return calls


@pytest.mark.parametrize("n", [1, 3, 6])  # layout.json, the --junit file (in its own folder), a feedback file
def test_full_disk_while_writing_the_outputs_changes_none_of_them(cache, graded_once, monkeypatch, n):
    klass, out, junit, before = graded_once
    folder = junit.parent if n == 3 else out
    calls = failing_after(monkeypatch, n, OSError(errno.ENOSPC, "No space left on device"))
    result = grade(cache, klass, out, "--junit", str(junit))
    assert len(calls) == n
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert f"{folder}: cannot write the outputs: No space left on device; no output was changed" in result.stderr
    assert outputs(out, junit) == before  # no partial file, no new grades.csv beside old feedback
    assert leftovers(out, junit.parent) == []
    monkeypatch.undo()
    result = grade(cache, klass, out, "--junit", str(junit))  # once there is room, the same command finishes
    assert result.exit_code == 0, result.output
    assert outputs(out, junit) != before and "cleo" in (out / "grades.csv").read_text()


def test_failure_while_switching_the_outputs_in_puts_the_previous_ones_back(cache, graded_once, monkeypatch):
    klass, out, junit, before = graded_once
    real = os.replace

    def replace(src, dst, *args, **kwargs):
        if Path(dst).name == "grades.csv" and ".robograde-staging-" in str(src):  # the last output switched in
            raise PermissionError(errno.EACCES, "Permission denied", str(dst))
        return real(src, dst, *args, **kwargs)

    monkeypatch.setattr(os, "replace", replace)
    result = grade(cache, klass, out, "--junit", str(junit))
    monkeypatch.undo()
    assert result.exit_code == 2 and "Permission denied" in result.stderr, result.output
    assert outputs(out, junit) == before  # feedback, summaries and junit were switched back
    assert leftovers(out, junit.parent) == []


def test_unwritable_records_folder_is_a_clear_error(cache, graded_once, monkeypatch):
    klass, out, junit, before = graded_once

    def refuse(path, text, durable=False):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    monkeypatch.setattr(batch, "write_atomic", refuse)
    result = grade(cache, klass, out, "--junit", str(junit))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and "cannot write the run's records: Permission denied" in result.stderr
    assert outputs(out, junit) == before


def test_outputs_of_killed_runs_are_cleaned_up(cache, graded_once):
    klass, out, junit, _ = graded_once
    (out / ".robograde-staging-999999999-1" / "feedback").mkdir(parents=True)
    (out / ".robograde-previous-999999999-1").mkdir()
    (junit.parent / ".junit.xml.robograde-staging-999999999-1").write_text("half")
    result = grade(cache, klass, out, "--junit", str(junit))
    assert result.exit_code == 0, result.output
    assert leftovers(out, junit.parent) == []


def test_other_files_in_the_feedback_folder_are_kept(cache, graded_once):
    klass, out, junit, _ = graded_once
    (out / "feedback" / "README.txt").write_text("the TA's notes")
    (out / "feedback" / "gone.md").write_text("feedback of a student no longer in the class")
    result = grade(cache, klass, out, "--junit", str(junit))
    assert result.exit_code == 0, result.output
    names = sorted(f.name for f in (out / "feedback").iterdir())
    assert names == ["README.txt", *(f"{s}.{ext}" for s in ("ada", "ben", "cleo") for ext in ("html", "json", "md"))]
    assert (out / "feedback" / "README.txt").read_text() == "the TA's notes"

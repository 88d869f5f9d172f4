"""Class-level outputs of a batch run: gradebook CSV, feedback, summaries, JUnit XML, Gradescope JSON.

Every function here reads student records (see :mod:`robograde.batch`) and
renders them; nothing is graded here. Outputs are deterministic: the same
records give byte-identical files, whatever order they were graded in.

Nothing is dropped without a word: the summary lists every file of the class
folder that was not graded and why (from :mod:`robograde.roster`'s scan, kept
in ``students.json``), every document for a problem not being graded, every
file that could not be used, every ``student:`` key that names someone else,
and every student without a submission.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import itertools
import json
import os
import shutil
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path
from typing import Iterable, Sequence

from .batch import (
    ClassRun,
    problem_hashes,
    refuse_inside,
    unsigned,
    grade_class,
    load_problems,
    read_run,
    record_path,
    remove_stale_records,
    safe_name,
    select_shard,
    write_atomic,
    write_manifest,
)
from .errors import OutputError, SubmissionError
from .escape import code_block, code_span, csv_cell, html_text, json_text, markdown, printable, xml_text
from .html import feedback_page, parts_html, rendered_entries
from .report import result_data, result_text
from .textmatrix import DEFAULT_WIDTH
from .roster import lookalike_ids, read_roster, scan_class
from .spec import ProblemSpec
from .variants import require_secret

Layout = dict  # problem id -> [{'id': question id, 'points': p}, ...], in order

__all__ = [
    "grade_and_report",
    "merge_outputs",
    "layout_of",
    "render_result",
    "write_outputs",
    "grades_csv",
    "summary",
    "summary_markdown",
    "accounting_lines",
    "feedback_names",
    "junit_xml",
    "gradescope_json",
    "gradescope_output",
    "plural",
    "totals",
]


def plural(n: int, word: str, many: str | None = None) -> str:
    """'1 student', '2 students' (``many`` for irregular plurals)."""
    return f"{n} {word if n == 1 else (many or word + 's')}"


def render_result(result) -> dict:
    """What a student's record keeps of a graded problem: the check JSON data, the check report, and
    what the HTML feedback renders (each entry as read, as MathML; :func:`robograde.html.rendered_entries`)."""
    return {"result": result_data(result), "text": result_text(result, width=DEFAULT_WIDTH),  # never the terminal's
            "rendered": rendered_entries(result)}


def layout_of(problems: dict[str, ProblemSpec]) -> Layout:
    """The gradebook's columns: each problem's questions and their points, in order."""
    return {pid: [{"id": q.id, "points": q.points} for q in p.questions] for pid, p in problems.items()}


def _fmt(x: float) -> str:
    return format(round(float(x), 4), "g")


def totals(record: dict, problems: Layout) -> tuple[float, float]:
    """(score, max score) of a student over the given problems."""
    score = sum(record["problems"][pid]["result"]["score"] for pid in problems if pid in record["problems"])
    max_score = sum(sum(q["points"] for q in qs) for qs in problems.values())
    return round(score, 6), round(max_score, 6)


def _csv_line(cells: Sequence[str]) -> str:
    """One CSV line (RFC 4180): a cell holding a comma, a semicolon (the separator of
    spreadsheets in many locales) or a double quote is quoted, its quotes doubled."""
    return ",".join(f'"{c.replace(chr(34), chr(34) * 2)}"' if any(ch in c for ch in ',;"') else c for c in cells) + "\n"


def grades_csv(records: Sequence[dict], problems: Layout) -> str:
    """One row per student: each problem:question score, per-problem totals, total, max_total.

    Text cells (the header and the student ids) are neutralised against formula injection
    (:func:`~robograde.escape.csv_cell`); score cells are numbers, written as numbers.
    """
    header = ["student"]
    for pid, qs in problems.items():
        header += [f"{pid}:{q['id']}" for q in qs]
    header += [f"{pid}:total" for pid in problems] + ["total", "max_total"]
    varied = varied_problems(records, problems)
    header += [f"{pid}:variant" for pid in varied]
    lines = [_csv_line([csv_cell(h) for h in header])]
    for record in records:
        row = [csv_cell(record["student"])]
        for pid, qs in problems.items():
            by_q = {q["id"]: q for q in record["problems"][pid]["result"]["questions"]}
            row += [_fmt(by_q[q["id"]]["score"]) if q["id"] in by_q else "0" for q in qs]
        row += [_fmt(record["problems"][pid]["result"]["score"]) for pid in problems]
        total, max_total = totals(record, problems)
        row += [_fmt(total), _fmt(max_total)]
        row += [csv_cell(record["problems"][pid].get("variant", {}).get("label", "")) for pid in varied]
        lines.append(_csv_line(row))
    return "".join(lines)


def varied_problems(records: Sequence[dict], problems: Layout) -> list[str]:
    """The problems graded in a version of its own for each student (``vary:``), in layout order:
    grades.csv gives each a ``PROBLEM:variant`` column with the student's values (``l1=0.8 l2=1.1``)."""
    return [pid for pid in problems if any("variant" in r["problems"].get(pid, {}) for r in records)]


def _not_graded(records: Sequence[dict], scanned: Iterable[dict]) -> list[dict]:
    """Every file (or folder, or document) not graded: the scan's entries and the records' skipped documents."""
    out = {(e["file"], e.get("student"), e["reason"]): dict(e) for e in scanned}
    for r in records:
        for s in r.get("skipped", []):
            e = {"file": s["file"], "student": r["student"], "reason": s["reason"]}
            out.setdefault((e["file"], e["student"], e["reason"]), e)
    return sorted(out.values(), key=lambda e: (e["file"], e["reason"], e["student"] or ""))


def summary(records: Sequence[dict], problems: Layout, not_graded: Iterable[dict] = ()) -> dict:
    """Per-question mean and distribution, mistake counts, and the class accounted for: every
    submission that could not be used, every file not graded, every ``student:`` key naming
    someone else, every student without a submission."""
    questions = []
    for pid, qs in problems.items():
        for q in qs:
            scores, verdicts, mistakes, rules = [], Counter(), Counter(), Counter()
            for r in records:
                entry = next(x for x in r["problems"][pid]["result"]["questions"] if x["id"] == q["id"])
                scores.append(entry["score"])
                verdicts[entry["verdict"]] += 1
                mistakes.update(entry["mistakes"])
                for hit in entry.get("feedback_rules", []):
                    rules[(hit["rule"], hit["message"])] += 1
            mean = sum(scores) / len(scores) if scores else 0.0
            questions.append(
                {
                    "problem": pid,
                    "question": q["id"],
                    "max_score": q["points"],
                    "mean": round(mean, 4),
                    "verdicts": dict(sorted(verdicts.items())),
                    "mistakes": dict(sorted(mistakes.items(), key=lambda kv: (-kv[1], kv[0]))),
                }
            )
            if rules:  # the instructor's feedback rules, and how many students each one told something
                questions[-1]["feedback_rules"] = [{"rule": k, "message": m, "students": n} for (k, m), n in sorted(rules.items())]
    unusable, identity, keys = [], [], []
    for r in records:
        errors = {e["reason"] for e in r["errors"]}
        for e in r["errors"]:
            unusable.append({"student": r["student"], "file": e["file"], "kind": e["kind"], "reason": e["reason"]})
        for pid in problems:
            entry = r["problems"][pid]
            if entry["status"] in ("invalid", "timeout") and not entry.get("unanswered") and entry.get("reason") not in errors:
                unusable.append({"student": r["student"], "file": pid, "kind": entry["status"], "reason": entry["reason"]})
            for qid, where in entry.get("clashes", {}).items():
                unusable.append({"student": r["student"], "file": ", ".join(where), "kind": "invalid",
                                 "reason": f"{pid}:{qid} is answered more than once; that question is invalid, the rest is graded"})
        for c in r.get("identity", []):
            identity.append({"student": r["student"], "file": c["file"], "claimed": c["claimed"]})
        for pid in problems:
            for k in r["problems"][pid]["result"].get("keys", []):
                keys.append({"student": r["student"], "problem": pid, **k})
    totals_list = [totals(r, problems)[0] for r in records]
    return {
        "students": len(records),
        "max_total": totals(records[0], problems)[1] if records else 0,
        "mean_total": round(sum(totals_list) / len(totals_list), 4) if totals_list else 0,
        "questions": questions,
        "unusable": unusable,
        "not_graded": _not_graded(records, not_graded),
        "identity": identity,
        "no_submission": [r["student"] for r in records if not r["files"]],
        "answer_keys": keys,
        "problems": problem_hashes(records, problems),
        "lookalike_ids": lookalike_ids(r["student"] for r in records),
        **_variants_summary(records, problems),
    }


def _variants_summary(records: Sequence[dict], problems: Layout) -> dict:
    """``variants``: for each problem graded in per-student versions, its varied parameters, how many
    distinct versions the class got, and each student's values (absent when nothing varies)."""
    out = {}
    for pid in varied_problems(records, problems):
        students = {r["student"]: r["problems"][pid]["variant"]["label"] for r in records if "variant" in r["problems"][pid]}
        names = sorted({n for r in records for n in r["problems"][pid].get("variant", {}).get("values", {})})
        # students graded in the version of another of their names (their file's student: key): for the instructor to see
        drawn = {r["student"]: r["problems"][pid]["variant"]["student"] for r in records if "variant" in r["problems"][pid]
                 and str(r["problems"][pid]["variant"].get("student", r["student"])) != r["student"]}
        out[pid] = {"parameters": names, "distinct": len(set(students.values())), "students": dict(sorted(students.items())),
                    **({"drawn_as": dict(sorted(drawn.items()))} if drawn else {})}
    return {"variants": out} if out else {}


def _where(e: dict, escape=printable) -> str:
    """'ada/notes.txt', or '__MACOSX/ (3 files)' for a folder skipped whole (the file name
    escaped for where it is shown: the terminal, or Markdown)."""
    return escape(e["file"]) + (f" ({plural(e['files'], 'file')})" if "files" in e else "")


def summary_markdown(data: dict) -> str:
    lines = ["# Class summary", "",
             f"{plural(data['students'], 'student')}; mean total {_fmt(data['mean_total'])} of {_fmt(data['max_total'])}.", ""]
    lines += ["| question | mean | max | correct | partial | incorrect | invalid | missing | most common mistakes |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for q in data["questions"]:
        v = q["verdicts"]
        common = ", ".join(f"{code} ({n})" for code, n in list(q["mistakes"].items())[:4]) or "-"
        lines.append(
            f"| {q['problem']}:{q['question']} | {_fmt(q['mean'])} | {_fmt(q['max_score'])} | {v.get('correct', 0)} | "
            f"{v.get('partial', 0)} | {v.get('incorrect', 0)} | {v.get('invalid', 0)} | {v.get('missing', 0)} | {common} |"
        )
    md = markdown
    lines += ["", "## Submissions that could not be used", ""]
    if not data["unusable"]:
        lines.append("None.")
    for u in data["unusable"]:
        lines.append(f"- {md(u['student'])}: {md(u['file'])}: {md(u['kind'])}: {md(u['reason'])}")
    lines += ["", "## Files not graded", ""]
    if not data.get("not_graded"):
        lines.append("None.")
    for e in data.get("not_graded", []):
        who = f" ({md(e['student'])})" if e["student"] is not None else ""
        lines.append(f"- {_where(e, md)}{who}: {md(e['reason'])}")
    if data.get("no_submission"):
        lines += ["", "## Students without a submission", ""]
        lines += [f"- {md(s)}" for s in data["no_submission"]]
    if data.get("answer_keys"):
        lines += ["", "## Answers given under another key", ""]
        lines += [f"- {md(k['student'])}: {k['problem']}: {code_span(k['key'] + ':')} "
                  + (f"read as question {k['question']} (letter case)" if k["read"]
                     else f"not graded; probably meant for question {k['question']}") for k in data["answer_keys"]]
    if data.get("identity"):
        lines += ["", "## `student:` keys that name someone else", ""]
        lines += [f"- {md(c['file'])}: {code_span('student: ' + c['claimed'])}, graded as {md(c['student'])} "
                  "(the folder, file name or roster decides)" for c in data["identity"]]
    if data.get("lookalike_ids"):
        lines += ["", "## Student ids that look alike", ""]
        lines += ["- " + ", ".join(code_span(s) + ("" if s.isascii() else f" ({code_span(ascii(s))})") for s in group)
                  + ": graded as different students; check they are" for group in data["lookalike_ids"]]
    rules = [(q, hit) for q in data["questions"] for hit in q.get("feedback_rules", [])]
    if rules:
        lines += ["", "## Instructor feedback rules that matched", ""]
        lines += [f"- {md(q['problem'])}:{md(q['question'])}, rule {hit['rule']}: {plural(hit['students'], 'student')}: "
                  f"{md(hit['message'])}" for q, hit in rules]
    if data.get("variants"):
        lines += ["", "## Per-student versions (vary:)", ""]
        lines += [f"- {md(pid)}: {plural(len(v['students']), 'student')}, {plural(v['distinct'], 'distinct version')} of "
                  f"{', '.join(v['parameters'])} (each student's values: grades.csv, column {code_span(pid + ':variant')})"
                  for pid, v in data["variants"].items()]
        for pid, v in data["variants"].items():  # versions drawn from a file's student: key, one of the student's names
            lines += [f"- {md(pid)}: {md(s)} graded in the version of {md(who)} (the files' student: key, one of their names)"
                      for s, who in v.get("drawn_as", {}).items()]
    if data.get("problems"):
        lines += ["", "## Problem files graded against (sha256)", ""]
        lines += [f"- {md(pid)}: {code_span(digest)}" for pid, digest in data["problems"].items()]
    return "\n".join(lines) + "\n"


def accounting_lines(out: str | Path) -> list[str]:
    """One line per file not graded, file not usable, ``student:`` key naming someone else, and
    student without a submission, from ``OUT/summary.json`` (for stderr)."""
    try:
        data = json.loads((Path(out) / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    esc = printable  # these lines go to a terminal; the !r ones are escaped by repr
    lines = [f"not graded: {_where(e)}: {esc(e['reason'])}" for e in data.get("not_graded", [])]
    lines += [f"could not use {esc(u['file'])} ({esc(u['student'])}): {esc(u['kind'])}: {esc(u['reason'])}" for u in data.get("unusable", [])]
    lines += [f"{esc(c['file'])}: student: {c['claimed']!r} is not {c['student']!r}; graded as {esc(c['student'])}"
              for c in data.get("identity", [])]
    lines += [f"{esc(k['student'])}: {esc(k['problem'])}: answer under {k['key']!r} " + (f"read as question {k['question']!r}" if k["read"]
              else f"not graded; did you mean {k['question']!r}?") for k in data.get("answer_keys", [])]
    lines += [f"student ids that look alike (graded as different students): {', '.join(ascii(s) for s in group)}"
              for group in data.get("lookalike_ids", [])]
    missing = data.get("no_submission", [])
    if missing:
        lines.append(f"{plural(len(missing), 'student')} without a submission: {', '.join(map(esc, missing))}")
    return lines


def feedback_markdown(record: dict, problems: Layout, not_graded: Sequence[dict] = ()) -> str:
    """One student's feedback; each file error appears once, at the top."""
    total, max_total = totals(record, problems)
    md = markdown  # every string from the class folder or a submission is escaped for Markdown
    lines = [f"# Feedback for {md(record['student'])}", "", f"Total: {_fmt(total)} / {_fmt(max_total)}", ""]
    at_problems = {record["problems"][pid].get("reason") for pid in problems}
    for e in record["errors"]:
        lines.append(f"- could not use {md(e['file'])}: {md(e['reason'])}")
    for s in record.get("skipped", []):
        if s["reason"] not in at_problems:
            lines.append(f"- not graded: {md(s['file'])}: {md(s['reason'])}")
    for e in not_graded:
        lines.append(f"- not graded: {_where(e, md)}: {md(e['reason'])}")
    for c in record.get("identity", []):
        lines.append(f"- {md(c['file'])} says {code_span('student: ' + c['claimed'])}; it is graded as {md(record['student'])}")
    if lines[-1] != "":
        lines.append("")
    for pid in problems:
        entry = record["problems"][pid]
        lines += [f"## {pid}", ""]
        if entry["status"] != "graded" and entry.get("reason"):
            lines += [f"Not graded: {md(entry['reason'])}", ""]
        lines += [*code_block(entry["text"]), ""]  # the check report, shown literally
    return "\n".join(lines)


def _problem_reason(record: dict, pid: str) -> str:
    """The text JUnit and Gradescope give a question of a problem that was not graded."""
    entry = record["problems"][pid]
    if entry["status"] == "graded" or not entry.get("reason"):
        return ""
    errors = [f"{e['file']}: {e['reason']}" for e in record["errors"]]
    return "\n".join([entry["reason"], *[e for e in errors if e != entry["reason"]]])


def _xml_attr(text) -> str:
    return xml_text(text, multiline=False)


def junit_xml(records: Sequence[dict], problems: Layout) -> str:
    """JUnit XML: one testsuite per student, one testcase per question; failures carry the feedback."""
    suites = ET.Element("testsuites", name="robograde")
    for r in records:
        cases = [(pid, q) for pid in problems for q in r["problems"][pid]["result"]["questions"]]
        failures = sum(q["verdict"] in ("partial", "incorrect", "missing") for _, q in cases)
        errors = sum(q["verdict"] == "invalid" for _, q in cases)
        suite = ET.SubElement(suites, "testsuite", name=_xml_attr(r["student"]), tests=str(len(cases)), failures=str(failures),
                              errors=str(errors))
        for pid, q in cases:
            case = ET.SubElement(suite, "testcase", classname=_xml_attr(f"{r['student']}.{pid}"), name=_xml_attr(q["id"]))
            text = xml_text("\n".join(q["feedback"]) or _problem_reason(r, pid))
            message = f"{q['verdict']}: {_fmt(q['score'])}/{_fmt(q['max_score'])}"
            if q["verdict"] == "invalid":
                ET.SubElement(case, "error", message=message).text = text
            elif q["verdict"] != "correct":
                ET.SubElement(case, "failure", message=message).text = text
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="unicode") + "\n"


#: Gradescope's visibility values (its autograder specification, "Controlling Test Case Visibility").
GRADESCOPE_VISIBILITIES = ("visible", "after_due_date", "after_published", "hidden")


def _gradescope_md(record: dict, pid: str, q: dict) -> str:
    """A question's Gradescope test output in Markdown: verdict and score, the feedback, the entries
    that are not right (Craig's 1-based names), how the score came about, the mistake codes. Every
    text from a submission is escaped; expected answers are never shown."""
    lines = [f"**{markdown(q['verdict'])}**: {_fmt(q['score'])} / {_fmt(q['max_score'])}"
             + (f" ({markdown(q['method'])})" if q.get("method") else "")]
    if q["feedback"]:
        lines += ["", *(f"- {markdown(f)}" for f in q["feedback"])]
    wrong = [e for e in q.get("entries", []) if e.get("verdict") != "correct"]
    if wrong:
        lines += ["", *(f"- {code_span(e['entry'])}: {markdown(e['verdict'])}" + (f": {markdown(e['error'])}" if e.get("error") else "")
                        for e in wrong)]
    if q.get("score_explanation"):
        lines += ["", markdown(q["score_explanation"])]
    reason = _problem_reason(record, pid)
    if reason:
        lines += ["", *(f"- {markdown(line)}" for line in reason.split("\n"))]
    if q["mistakes"]:
        lines += ["", "Mistake codes: " + ", ".join(code_span(m) for m in q["mistakes"])]
    return "\n".join(lines)


def _gradescope_html(record: dict, pid: str, q: dict) -> str:
    """The same as :func:`_gradescope_md` as HTML, with each entry as read rendered as MathML (from the
    record's ``rendered`` data) where robograde could render it."""
    h = html_text
    parts = [f"<p><strong>{h(q['verdict'])}</strong>: {_fmt(q['score'])} / {_fmt(q['max_score'])}"
             + (f" ({h(q['method'])})" if q.get("method") else "") + "</p>"]
    if q["feedback"]:
        parts.append("<ul>" + "".join(f"<li>{h(f)}</li>" for f in q["feedback"]) + "</ul>")
    rendered = record["problems"][pid].get("rendered", {}).get("questions", {}).get(q["id"], {}).get("entries", {})
    rows = []
    for e in q.get("entries", []):
        shown = rendered.get(e["entry"], {})
        try:
            read = parts_html(shown["read"]) if shown.get("read") else h(shown.get("written", ""))
        except Exception:  # noqa: BLE001 - a fragment that is not safe MathML is shown as nothing, never raw
            read = ""
        error = f": {h(e['error'])}" if e.get("error") else ""
        rows.append(f"<tr><td><code>{h(e['entry'])}</code></td><td>{h(e['verdict'])}{error}</td><td>{read}</td></tr>")
    if rows:
        parts.append("<table><tr><th>entry</th><th>verdict</th><th>read as</th></tr>" + "".join(rows) + "</table>")
    if q.get("score_explanation"):
        parts.append(f"<p>{h(q['score_explanation'])}</p>")
    reason = _problem_reason(record, pid)
    if reason:
        parts.append(f"<pre>{h(reason, multiline=True)}</pre>")
    if q["mistakes"]:
        parts.append("<p>Mistake codes: " + ", ".join(f"<code>{h(m)}</code>" for m in q["mistakes"]) + "</p>")
    return "".join(parts)


def gradescope_output(record: dict, problems: Layout, not_graded: Sequence[dict] = (), notes: Sequence[str] = ()) -> str:
    """The top-level ``output`` of Gradescope's results.json (Markdown): the total, ``notes`` (plain
    text, e.g. whose submission it is), each varied problem's version, and every file that was not
    used or not graded, with the reason."""
    total, max_total = totals(record, problems)
    md = markdown
    lines = [f"**Total: {_fmt(total)} / {_fmt(max_total)}**", ""]
    if notes:
        lines += [*(f"- {md(n)}" for n in notes), ""]
    for pid in problems:
        label = record["problems"].get(pid, {}).get("variant", {}).get("label")
        if label:
            lines.append(f"Your version of {md(pid)}: {md(label)}")
    if record.get("files"):
        lines.append("Files read: " + ", ".join(md(f) for f in record["files"]))
    else:
        lines.append("No submission files were found (robograde reads YAML or JSON answer files).")
    items = [f"- could not use {md(e['file'])}: {md(e['reason'])}" for e in record["errors"]]
    items += [f"- not graded: {md(s['file'])}: {md(s['reason'])}" for s in record.get("skipped", [])]
    items += [f"- not graded: {_where(e, md)}: {md(e['reason'])}" for e in not_graded]
    items += [f"- {md(c['file'])} says {code_span('student: ' + c['claimed'])}; it is graded as this submission's student"
              for c in record.get("identity", [])]
    if items:
        lines += ["", *items]
    return "\n".join(lines) + "\n"


def gradescope_json(record: dict, problems: Layout, *, visibility: str = "visible", output_format: str = "md",
                    not_graded: Sequence[dict] = (), notes: Sequence[str] = (), execution_time: int | None = None,
                    extra_data: dict | None = None) -> str:
    """Gradescope's autograder results.json for one student (Gradescope's autograder specification,
    "Output format"): one test per question (``name`` PROBLEM:QUESTION, ``number``, ``score``,
    ``max_score``, ``status`` passed only when correct, ``output`` in ``output_format`` md or html,
    ``tags`` the mistake codes, ``visibility``), the total as ``score``, a top-level ``output``
    (:func:`gradescope_output`), and ``execution_time`` in whole seconds when given (the one field
    that differs between two runs on the same submission)."""
    if visibility not in GRADESCOPE_VISIBILITIES:
        raise ValueError(f"visibility must be one of {GRADESCOPE_VISIBILITIES}, not {visibility!r}")
    render = {"md": _gradescope_md, "html": _gradescope_html}[output_format]
    tests = []
    for k, pid in enumerate(problems, start=1):
        for j, q in enumerate(record["problems"][pid]["result"]["questions"], start=1):
            tests.append(
                {
                    "name": f"{pid}:{q['id']}",
                    "number": f"{k}.{j}",
                    "score": q["score"],
                    "max_score": q["max_score"],
                    "status": "passed" if q["verdict"] == "correct" else "failed",
                    "output": render(record, pid, q),
                    "output_format": output_format,
                    "tags": sorted(set(q["mistakes"])),
                    "visibility": visibility,
                }
            )
    total, _ = totals(record, problems)
    data = {"score": total}
    if execution_time is not None:
        data["execution_time"] = int(execution_time)
    data.update({"output": gradescope_output(record, problems, not_graded, notes), "output_format": "md",
                 "visibility": visibility, "stdout_visibility": "hidden", "tests": tests})
    if extra_data:
        data["extra_data"] = extra_data
    return json_text(json.dumps(data, indent=2, ensure_ascii=False)) + "\n"


def feedback_names(students: Iterable[str]) -> dict[str, str]:
    """Each student's feedback file name (without extension): the safe form of the id, with a
    short hash of the id added when two ids would share a file (also on case-insensitive disks)."""
    students = list(students)
    taken = Counter(safe_name(s).casefold() for s in students)
    return {s: safe_name(s) if taken[safe_name(s).casefold()] == 1 else f"{safe_name(s)}-{hashlib.sha256(s.encode()).hexdigest()[:8]}"
            for s in students}


def _json(data) -> str:
    return json_text(json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False)) + "\n"


# --------------------------------------------------------------------------- writing the outputs

#: Names of the folders a run stages its outputs in, and keeps the previous outputs in while
#: switching, inside OUT (hidden; removed when the run ends, and by the next run if it was killed).
STAGING_PREFIX = ".robograde-staging-"
PREVIOUS_PREFIX = ".robograde-previous-"

_WRITE_ERRNOS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EFBIG, getattr(errno, "EDQUOT", errno.ENOSPC)}


def _inside(path, folder: Path) -> bool:
    try:
        return Path(os.path.abspath(os.fsdecode(path))).is_relative_to(os.path.abspath(folder))
    except (TypeError, ValueError):
        return False


class _Writing:
    """Turns a failure to write into ``folder`` into an :class:`OutputError` naming the folder.

    ``any_error``: every OSError is one (we are only writing); otherwise only the errors of a
    read-only or full disk on a path inside ``folder`` (or on no path: a full disk on write).
    """

    def __init__(self, folder, what: str, then: str, *, any_error: bool = True):
        self.folder, self.what, self.then, self.any_error = Path(folder), what, then, any_error

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        if not isinstance(exc, OSError):
            return False
        if not self.any_error and not (exc.errno in _WRITE_ERRNOS and (exc.filename is None or _inside(exc.filename, self.folder))):
            return False
        reason = exc.strerror or str(exc) or type(exc).__name__
        where = f" ({os.fsdecode(exc.filename)})" if exc.filename is not None else ""
        raise OutputError(f"{self.folder}: cannot write {self.what}: {reason}{where}; {self.then}") from None


def _writing_outputs(folder) -> _Writing:
    return _Writing(folder, "the outputs", "no output was changed (the previous ones, if any, are as they were)")


def _writing_records(folder) -> _Writing:
    return _Writing(folder, "the run's records", "what was graded so far is kept; run the same command again once it is writable",
                    any_error=False)


_RUNS = itertools.count(1)  # several runs in one process (tests, a notebook) stage apart


class StagedOutputs:
    """A run's report outputs, written in full before any of them replaces the previous ones.

    Every output is first written to a staging folder inside ``out``
    (``out/.robograde-staging-<pid>-<n>/``; an output elsewhere, such as ``--junit``, to a hidden
    file next to it), so on the same filesystem as its destination. Only when all of them are
    written are they switched in, by renames, in the order they were staged: a file by
    ``os.replace`` (readers see the old file or the new one, never none), the ``feedback/``
    folder by moving the old one aside and the new one in. A failure while writing (permission
    denied, no space left) changes nothing; a failure while switching puts back what was
    already switched. Either way an :class:`OutputError` names the folder and no partial or
    mixed outputs are left. Use as a context manager: the switch happens on a clean exit.
    """

    def __init__(self, out: str | Path):
        self.out = Path(out)
        self.tag = f"{os.getpid()}-{next(_RUNS)}"
        self.stage = self.out / f"{STAGING_PREFIX}{self.tag}"
        self.previous = self.out / f"{PREVIOUS_PREFIX}{self.tag}"
        self.items: list[tuple[Path, Path, Path, bool]] = []  # (staged, destination, where the old one goes, is a folder)

    # -- staging

    def __enter__(self):
        with _writing_outputs(self.out):
            self.out.mkdir(parents=True, exist_ok=True)
            _remove_leftovers(self.out, "")
            self.stage.mkdir()
        return self

    def _place(self, dest: Path) -> tuple[Path, Path]:
        """(staged path, path for the previous version) of a destination: in the staging folders
        when the destination is in ``out``, else hidden names next to it."""
        if os.path.abspath(dest.parent) == os.path.abspath(self.out):
            return self.stage / dest.name, self.previous / dest.name
        return dest.parent / f".{dest.name}{STAGING_PREFIX}{self.tag}", dest.parent / f".{dest.name}{PREVIOUS_PREFIX}{self.tag}"

    def _check_free(self, dest: Path, folder: bool) -> None:
        if any(os.path.abspath(d) == os.path.abspath(dest) for _, d, _, _ in self.items):
            raise OutputError(f"{dest}: two outputs would be written to this one file; give --junit and --gradescope paths of their own")
        if not folder and dest.is_dir():
            raise OutputError(f"{dest}: is a folder; cannot write an output file there")
        if folder and os.path.lexists(dest) and not dest.is_dir():
            raise OutputError(f"{dest}: is not a folder; cannot write the {dest.name}/ outputs there")

    def write(self, dest: str | Path, text: str | bytes) -> None:
        """Stage the file ``dest`` with ``text`` (or bytes)."""
        dest = Path(dest)
        self._check_free(dest, folder=False)
        staged, previous = self._place(dest)
        with _writing_outputs(dest.parent):
            if staged.parent != self.stage:
                dest.parent.mkdir(parents=True, exist_ok=True)
                _remove_leftovers(dest.parent, f".{dest.name}")
            self.items.append((staged, dest, previous, False))  # first: a failure below removes the staged file
            _write_text(staged, text)

    def folder(self, dest: str | Path, files: dict[str, str | bytes], *, keep=lambda entry: False) -> None:
        """Stage the folder ``dest`` (in ``out``) holding exactly ``files`` (name -> text or bytes), and the
        entries of the present folder that ``keep`` accepts (hard-linked where the disk allows)."""
        dest = Path(dest)
        self._check_free(dest, folder=True)
        staged, previous = self._place(dest)
        with _writing_outputs(self.out):
            self.items.append((staged, dest, previous, True))
            staged.mkdir()
            for name in sorted(files):
                _write_text(staged / name, files[name])
            if dest.is_dir():
                for entry in sorted(dest.iterdir()):
                    if entry.name not in files and keep(entry):
                        _carry(entry, staged / entry.name)

    # -- switching

    def __exit__(self, kind, exc, tb):
        try:
            if exc is None:
                with _writing_outputs(self.out):
                    self._switch()
        finally:
            self._clean()
        return False

    def _switch(self) -> None:
        done = []
        try:
            for staged, dest, previous, is_folder in self.items:
                had = os.path.lexists(dest)
                done.append((staged, dest, previous, is_folder, had))
                if had:
                    previous.parent.mkdir(exist_ok=True)
                    if not is_folder:
                        try:
                            os.link(dest, previous, follow_symlinks=False)  # the old file, for a roll-back; dest stays
                        except OSError:
                            os.rename(dest, previous)
                        os.replace(staged, dest)
                        continue
                    os.rename(dest, previous)
                os.rename(staged, dest) if is_folder else os.replace(staged, dest)
        except BaseException:
            for staged, dest, previous, is_folder, had in reversed(done):
                with contextlib.suppress(OSError):
                    if not os.path.lexists(staged) and os.path.lexists(dest):
                        os.rename(dest, staged)  # take the new one out again
                    if had and os.path.lexists(previous):
                        os.rename(previous, dest) if is_folder else os.replace(previous, dest)
            raise

    def _clean(self) -> None:
        for staged, _, previous, _ in self.items:
            _remove(staged)
            _remove(previous)
        _remove(self.stage)
        _remove(self.previous)


def _remove(path: Path) -> None:
    with contextlib.suppress(OSError):
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path, ignore_errors=True)
        elif os.path.lexists(path):
            path.unlink()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # exists, not ours
    return True


def _remove_leftovers(folder: Path, name: str) -> None:
    """Staging and previous-output files of runs that were killed: of processes no longer running
    (or of this process, which removes its own at the end of each run)."""
    for prefix in (STAGING_PREFIX, PREVIOUS_PREFIX):
        start = f"{name}{prefix}"
        for entry in folder.iterdir():
            if not entry.name.startswith(start):
                continue
            pid, _, _ = entry.name[len(start):].partition("-")
            if not pid.isdigit() or int(pid) == os.getpid() or not _alive(int(pid)):
                _remove(entry)


def _write_text(path: Path, text: str | bytes) -> None:
    """A new file holding ``text`` (UTF-8), or ``bytes`` as they are (a picture)."""
    if isinstance(text, bytes):
        with open(path, "xb") as handle:
            handle.write(text)
        return
    with open(path, "x", encoding="utf-8", newline="") as handle:
        handle.write(text)


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dst, follow_symlinks=False)


def _carry(src: Path, dst: Path) -> None:
    """An entry of the present folder into the staged one (hard-linked where the disk allows)."""
    if src.is_symlink():
        os.symlink(os.readlink(src), dst)
    elif src.is_dir():
        shutil.copytree(src, dst, symlinks=True, copy_function=_link_or_copy)
    else:
        _link_or_copy(src, dst)


def _not_feedback(entry: Path) -> bool:
    """Entries of ``feedback/`` a run keeps: anything but the .md, .json and .html files it writes."""
    return not (entry.suffix in (".md", ".json", ".html") and entry.is_file() and not entry.is_symlink())


#: The fewest students whose reports are rendered in parallel (with more than one job): fewer
#: are rendered faster than processes are forked.
PARALLEL_FROM = 48
#: Students per rendering task (the processes take the next task as each one is done).
CHUNK = 64


def write_outputs(out: str | Path, records: Sequence[dict], problems: Layout, not_graded: Iterable[dict] = (),
                  stage: StagedOutputs | None = None, *, jobs: int = 1) -> None:
    """grades.csv, feedback/<student>.md, .json and .html, summary.md and summary.json, report.html
    and its plots/ (:mod:`robograde.classreport`), switched in together (see :class:`StagedOutputs`;
    ``stage`` adds them to a larger set of outputs).

    The feedback folder holds exactly the feedback of ``records``: that of students no longer in the
    class is gone (files other than .md, .json and .html in it are kept); so does plots/.

    With ``jobs`` > 1 (and at least :data:`PARALLEL_FROM` students), the feedback files are rendered
    by up to ``jobs`` forked processes (:func:`robograde.forked.fork_map`) while the parent draws the
    class report: the same bytes as rendered here alone. The parent stages and switches in every
    file, as with one job.
    """
    if stage is None:
        with StagedOutputs(out) as own:
            return write_outputs(out, records, problems, not_graded, own, jobs=jobs)
    out = Path(out)
    not_graded = list(not_graded)
    files, report, (_, summary_json, summary_md, csv) = _rendered(records, problems, not_graded, jobs)
    stage.folder(out / "feedback", files, keep=_not_feedback)
    from .classreport import PLOTS, summary_lines

    stage.folder(out / PLOTS, report.images)
    stage.write(out / "report.html", report.html)
    stage.write(out / "summary.json", summary_json)
    plots = summary_lines(report)
    stage.write(out / "summary.md", summary_md + ("\n".join(plots) + "\n" if plots else ""))
    stage.write(out / "grades.csv", csv)  # switched in last


def _tables(records: Sequence[dict], problems: Layout, not_graded: list[dict]) -> tuple[dict, str, str, str]:
    """The class's summary (data, summary.json, summary.md before its plot lines) and grades.csv."""
    data = summary(records, problems, not_graded)
    return data, _json(data), summary_markdown(data), grades_csv(records, problems)


def _rendered(records: Sequence[dict], problems: Layout, not_graded: list[dict], jobs: int):
    """(feedback file name -> text, the class report, :func:`_tables`) of ``records``: rendered here,
    or with ``jobs`` > 1 the summaries and the feedback (in chunks of :data:`CHUNK` students) by
    forked processes, while the parent draws the class report (whose plots it may have drawn
    before, :func:`robograde.classreport.class_report`)."""
    names = feedback_names(r["student"] for r in records)
    by_student: dict[str, list[dict]] = {}
    for e in not_graded:
        by_student.setdefault(e.get("student"), []).append(e)

    def feedback(start: int, stop: int) -> dict[str, str]:
        return _feedback_files(records[start:stop], problems, names, by_student)

    def report():
        from .classreport import class_report  # matplotlib is loaded only here

        return class_report(records, problems)

    def tables():
        return _tables(records, problems, not_graded)

    if jobs <= 1 or len(records) < PARALLEL_FROM:
        return feedback(0, len(records)), report(), tables()
    from . import forked  # (looked up when called: the bench counts the CPU it spends)

    chunks = [(start, min(start + CHUNK, len(records))) for start in range(0, len(records), CHUNK)]
    (made, *parts), drawn = forked.fork_map([tables, *(lambda a=a, b=b: feedback(a, b) for a, b in chunks)], jobs,
                                            meanwhile=report)
    files: dict[str, str] = {}
    for part in parts:
        files.update(part)
    return files, drawn, made


def _feedback_files(records: Sequence[dict], problems: Layout, names: dict[str, str],
                    not_graded: dict[str | None, list[dict]]) -> dict[str, str]:
    """feedback/<name>.md, .html and .json of each of ``records`` (``not_graded``: each student's
    files not graded, by student)."""
    files = {}
    for r in records:
        name = names[r["student"]]
        mine = not_graded.get(r["student"], [])
        total, max_total = totals(r, problems)
        files[f"{name}.md"] = feedback_markdown(r, problems, mine)
        files[f"{name}.html"] = feedback_page(r, problems, mine, total=total, max_total=max_total)
        data = {"student": r["student"], "total": total, "max_total": max_total,
                "problems": {pid: _feedback_problem(r["problems"][pid]) for pid in problems}, "errors": r["errors"],
                "not_graded": [*({"file": s["file"], "reason": s["reason"]} for s in r.get("skipped", [])),
                               *({k: v for k, v in e.items() if k != "student"} for e in mine)],
                "identity": r.get("identity", [])}
        files[f"{name}.json"] = _json(data)
    return files


def _feedback_problem(entry: dict) -> dict:
    """A problem in feedback/<student>.json: the check JSON object, with its status (and why, when not graded)."""
    data = {**entry["result"], "status": entry["status"]}
    for key in ("reason", "sources", "clashes", "variant"):
        if key in entry:
            data[key] = entry[key]
    return data


def _read_json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def read_layout(out: str | Path) -> Layout:
    """The layout a batch run wrote into its output folder."""
    path = Path(out) / "layout.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise SubmissionError.at(str(out), (), "not a robograde output folder (no readable layout.json)") from None


def grade_and_report(
    problem_paths: Sequence[str],
    submissions: str,
    out: str,
    *,
    roster: str | None = None,
    shard: tuple[int, int] | None = None,
    student: str | None = None,
    junit: str | None = None,
    gradescope: str | None = None,
    progress_factory=None,
    **options,
) -> tuple[ClassRun, list[dict], Layout]:
    """``robograde grade``: grade the class, then write every output. ``options`` go to grade_class.

    With ``student``, the submissions folder is that one student's work (a student's own repository).
    With ``roster`` (a CSV file), the roster names the students (see :func:`robograde.roster.read_roster`).
    """
    problems = load_problems(problem_paths)
    for problem in problems.values():  # a varied problem without the course secret is refused before anything is written
        require_secret(problem, options.get("secret"))
    digests = {pid: p.digest for pid, p in problems.items()}
    if student is not None and (not student.strip() or safe_name(student) != student):
        raise SubmissionError.at(submissions, ("--student",), f"expected a student id of letters, digits, '-', '_' and '.', got {student!r}")
    if student is not None and roster is not None:
        raise SubmissionError.at(roster, (), "--roster names the students of a class; --student grades one student's folder")
    roster_data = read_roster(roster) if roster else None
    refuse_inside(submissions, out=out, cache=options.get("cache_dir"))
    with _writing_outputs(out):
        Path(out).mkdir(parents=True, exist_ok=True)  # before the scan, which lists it when it is inside the class folder
    scan = scan_class(submissions, roster=roster_data, student=student, exclude=[out, options.get("cache_dir")])
    students = select_shard(scan.students, shard)
    if gradescope and len(students) != 1:
        raise SubmissionError.at(submissions, (), f"--gradescope grades one student's run; found {plural(len(students), 'student')}")
    wanted = [s for s, _ in students]
    not_graded = scan.not_graded_for(wanted)
    layout = layout_of(problems)
    kw = dict(render=render_result, aliases=scan.aliases, manifest={"not_graded": not_graded}, refused=scan.refused, **options)
    with _writing_records(out):
        if progress_factory is not None:
            with progress_factory(len(students)) as advance:
                run = grade_class(problems, students, out, progress=advance, **kw)
        else:
            run = grade_class(problems, students, out, **kw)
    jobs = options.get("jobs") or os.cpu_count() or 1
    if set(run.records) == set(wanted):  # every record of the run, as written or as read and verified: none read again
        records = [run.records[s] for s in sorted(run.records)]
    else:
        graded = read_run(out, jobs=jobs)
        if graded.missing:  # every student of the run has a record once grade_class returns; never drop one quietly
            raise SubmissionError.at(out, ("records",), f"no current record for {', '.join(graded.missing)}; run the same command again")
        records = [graded.records[s] for s in sorted(graded.records)]
    write_reports(out, records, layout, not_graded, junit=junit, gradescope=gradescope, digests=digests, jobs=jobs)
    return run, records, layout


_UNSET = object()


def write_reports(out, records, layout: Layout, not_graded: Iterable[dict] = (), *, junit: str | None = None,
                  gradescope: str | None = None, digests=_UNSET, jobs: int = 1) -> None:
    """All report outputs of a run, from its records, switched in together (:class:`StagedOutputs`):
    ``layout.json`` and ``problems.json`` (``digests``: each problem's digest), the JUnit XML and
    Gradescope JSON when asked for, the feedback, the summaries and ``grades.csv`` (rendered by up
    to ``jobs`` processes, see :func:`write_outputs`). Raises :class:`OutputError` (and changes
    nothing) when they cannot all be written."""
    with StagedOutputs(out) as stage:
        stage.write(Path(out) / "layout.json", json.dumps(layout, indent=2) + "\n")
        if digests is not _UNSET:
            stage.write(Path(out) / "problems.json", json.dumps(digests, indent=2) + "\n")
        if junit:
            stage.write(Path(junit), junit_xml(records, layout))
        if gradescope and records:
            stage.write(Path(gradescope), gradescope_json(records[0], layout))
        write_outputs(out, records, layout, not_graded, stage, jobs=jobs)


def merge_outputs(outs: Sequence[str], into: str, *, junit: str | None = None,
                  jobs: int | None = None) -> tuple[list[dict], Layout, list[str]]:
    """``robograde merge``: combine the records of several (shard) output folders into one.

    Only each folder's current records are taken: those of the students its last run graded
    (``students.json``), graded as that run graded them. A folder whose last run did not finish
    is refused, and so are two folders holding different records for one student. Returns the
    records, the layout, and notes (records ignored as stale). The reports are rendered by up to
    ``jobs`` processes (all cores by default), the same bytes as with one.
    """
    layouts = [read_layout(o) for o in outs]
    digests = [_read_json(Path(o) / "problems.json") for o in outs]
    for o, lay, dig in zip(outs[1:], layouts[1:], digests[1:]):
        if lay != layouts[0] or dig != digests[0]:
            raise SubmissionError.at(o, (), f"graded against different problem files than {outs[0]}; grade every shard with the same problems")
    jobs = jobs or os.cpu_count() or 1
    runs = [read_run(o, verify=False, jobs=jobs) for o in outs]  # shards may be graded elsewhere, with another key
    for run in runs:
        if run.missing:
            shown = ", ".join(run.missing[:5]) + (", ..." if len(run.missing) > 5 else "")
            raise SubmissionError.at(
                run.folder, (), f"its last run did not finish: {plural(len(run.missing), 'student')} without a current record "
                f"({shown}); run the same `robograde grade` into it again",
            )
    merged: dict[str, dict] = {}
    origin: dict[str, str] = {}
    for run in runs:
        for s, record in sorted(run.records.items()):
            if s in merged and unsigned(merged[s]) != unsigned(record):
                raise SubmissionError.at(
                    run.folder, (), f"holds a different record for student {s!r} than {origin[s]}; merge the folders of "
                    "disjoint shards of one class (or grade both again with the same files)",
                )
            merged.setdefault(s, record)
            origin.setdefault(s, run.folder)
    not_graded = {}
    for run in runs:
        for e in run.manifest.get("not_graded", []):
            not_graded.setdefault((e["file"], e.get("student"), e["reason"]), e)
    not_graded_list = sorted(not_graded.values(), key=lambda e: (e["file"], e["reason"], e.get("student") or ""))
    records = [merged[s] for s in sorted(merged)]
    target = Path(into) / "records"
    with _writing_records(into):
        target.mkdir(parents=True, exist_ok=True)
        write_manifest(into, {s: r.get("fingerprint", "") for s, r in merged.items()}, {"not_graded": not_graded_list})
        remove_stale_records(target, merged)
        for r in records:
            write_atomic(record_path(target, r["student"]), json.dumps(r, sort_keys=True, indent=1))
    write_reports(into, records, layouts[0], not_graded_list, junit=junit, digests=digests[0], jobs=jobs)
    notes = [f"{run.folder}: ignored {plural(len(run.stale), 'stale record')} (not of its last run's students)" for run in runs if run.stale]
    notes += [f"{run.folder}: {plural(len(run.unverified), 'record')} not signed with your key (graded by another user or "
              "machine), merged as they are" for run in runs if run.unverified]
    return records, layouts[0], notes

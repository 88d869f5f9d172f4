"""Class-level outputs of a batch run: gradebook CSV, feedback, summaries, JUnit XML, Gradescope JSON.

Every function here reads student records (see :mod:`robograde.batch`) and
renders them; nothing is graded here. Outputs are deterministic: the same
records give byte-identical files, whatever order they were graded in.
"""

from __future__ import annotations

import csv
import io
import json
import xml.etree.ElementTree as ET
from collections import Counter
from pathlib import Path
from typing import Sequence

from .batch import ClassRun, record_path, safe_name, discover_students, grade_class, load_problems, load_records, select_shard, write_atomic
from .errors import SubmissionError
from .report import result_data, result_text
from .spec import ProblemSpec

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
    "junit_xml",
    "gradescope_json",
    "totals",
]


def render_result(result) -> dict:
    """What a student's record keeps of a graded problem: the check JSON data and the check report."""
    return {"result": result_data(result), "text": result_text(result)}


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


def grades_csv(records: Sequence[dict], problems: Layout) -> str:
    """One row per student: each problem:question score, per-problem totals, total, max_total."""
    header = ["student"]
    for pid, qs in problems.items():
        header += [f"{pid}:{q['id']}" for q in qs]
    header += [f"{pid}:total" for pid in problems] + ["total", "max_total"]
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for record in records:
        row = [record["student"]]
        for pid, qs in problems.items():
            by_q = {q["id"]: q for q in record["problems"][pid]["result"]["questions"]}
            row += [_fmt(by_q[q["id"]]["score"]) if q["id"] in by_q else "0" for q in qs]
        row += [_fmt(record["problems"][pid]["result"]["score"]) for pid in problems]
        total, max_total = totals(record, problems)
        row += [_fmt(total), _fmt(max_total)]
        writer.writerow(row)
    return buf.getvalue()


def summary(records: Sequence[dict], problems: Layout) -> dict:
    """Per-question mean and distribution, mistake counts, and every submission that could not be used."""
    questions = []
    for pid, qs in problems.items():
        for q in qs:
            scores, verdicts, mistakes = [], Counter(), Counter()
            for r in records:
                entry = next(x for x in r["problems"][pid]["result"]["questions"] if x["id"] == q["id"])
                scores.append(entry["score"])
                verdicts[entry["verdict"]] += 1
                mistakes.update(entry["mistakes"])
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
    unusable = []
    for r in records:
        for e in r["errors"]:
            unusable.append({"student": r["student"], "file": e["file"], "kind": e["kind"], "reason": e["reason"]})
        for pid in problems:
            entry = r["problems"][pid]
            if entry["status"] in ("invalid", "timeout") and not r["errors"]:
                unusable.append({"student": r["student"], "file": pid, "kind": entry["status"], "reason": entry["reason"]})
    totals_list = [totals(r, problems)[0] for r in records]
    return {
        "students": len(records),
        "max_total": totals(records[0], problems)[1] if records else 0,
        "mean_total": round(sum(totals_list) / len(totals_list), 4) if totals_list else 0,
        "questions": questions,
        "unusable": unusable,
    }


def summary_markdown(data: dict) -> str:
    lines = ["# Class summary", "", f"{data['students']} students; mean total {_fmt(data['mean_total'])} of {_fmt(data['max_total'])}.", ""]
    lines += ["| question | mean | max | correct | partial | incorrect | invalid | missing | most common mistakes |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for q in data["questions"]:
        v = q["verdicts"]
        common = ", ".join(f"{code} ({n})" for code, n in list(q["mistakes"].items())[:4]) or "-"
        lines.append(
            f"| {q['problem']}:{q['question']} | {_fmt(q['mean'])} | {_fmt(q['max_score'])} | {v.get('correct', 0)} | "
            f"{v.get('partial', 0)} | {v.get('incorrect', 0)} | {v.get('invalid', 0)} | {v.get('missing', 0)} | {common} |"
        )
    lines += ["", "## Submissions that could not be used", ""]
    if not data["unusable"]:
        lines.append("None.")
    for u in data["unusable"]:
        lines.append(f"- {u['student']}: {u['file']}: {u['kind']}: {u['reason']}")
    return "\n".join(lines) + "\n"


def feedback_markdown(record: dict, problems: Layout) -> str:
    total, max_total = totals(record, problems)
    lines = [f"# Feedback for {record['student']}", "", f"Total: {_fmt(total)} / {_fmt(max_total)}", ""]
    for e in record["errors"]:
        lines.append(f"- could not use {e['file']}: {e['reason']}")
    for pid in problems:
        entry = record["problems"][pid]
        lines += [f"## {pid}", "", "```", entry["text"].rstrip("\n"), "```", ""]
    return "\n".join(lines)


def junit_xml(records: Sequence[dict], problems: Layout) -> str:
    """JUnit XML: one testsuite per student, one testcase per question; failures carry the feedback."""
    suites = ET.Element("testsuites", name="robograde")
    for r in records:
        cases = [(pid, q) for pid in problems for q in r["problems"][pid]["result"]["questions"]]
        failures = sum(q["verdict"] in ("partial", "incorrect", "missing") for _, q in cases)
        errors = sum(q["verdict"] == "invalid" for _, q in cases)
        suite = ET.SubElement(suites, "testsuite", name=r["student"], tests=str(len(cases)), failures=str(failures), errors=str(errors))
        for pid, q in cases:
            case = ET.SubElement(suite, "testcase", classname=f"{r['student']}.{pid}", name=q["id"])
            text = "\n".join(q["feedback"])
            message = f"{q['verdict']}: {_fmt(q['score'])}/{_fmt(q['max_score'])}"
            if q["verdict"] == "invalid":
                ET.SubElement(case, "error", message=message).text = text
            elif q["verdict"] != "correct":
                ET.SubElement(case, "failure", message=message).text = text
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="unicode") + "\n"


def gradescope_json(record: dict, problems: Layout) -> str:
    """Gradescope's autograder results.json for one student."""
    tests = []
    for pid in problems:
        for q in record["problems"][pid]["result"]["questions"]:
            tests.append(
                {
                    "name": f"{pid}:{q['id']}",
                    "score": q["score"],
                    "max_score": q["max_score"],
                    "status": "passed" if q["verdict"] == "correct" else "failed",
                    "output": "\n".join(q["feedback"]),
                }
            )
    total, _ = totals(record, problems)
    return json.dumps({"score": total, "tests": tests}, indent=2, ensure_ascii=False) + "\n"


def write_outputs(out: str | Path, records: Sequence[dict], problems: Layout) -> None:
    """grades.csv, feedback/<student>.md and .json, summary.md and summary.json, each replaced atomically."""
    out = Path(out)
    write_atomic(out / "grades.csv", grades_csv(records, problems))
    for r in records:
        name = r["student"]
        write_atomic(out / "feedback" / f"{safe_name(name)}.md", feedback_markdown(r, problems))
        data = {"student": name, "total": totals(r, problems)[0], "max_total": totals(r, problems)[1],
                "problems": {pid: r["problems"][pid]["result"] for pid in problems}, "errors": r["errors"]}
        write_atomic(out / "feedback" / f"{safe_name(name)}.json", json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False) + "\n")
    data = summary(records, problems)
    write_atomic(out / "summary.json", json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False) + "\n")
    write_atomic(out / "summary.md", summary_markdown(data))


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
    shard: tuple[int, int] | None = None,
    student: str | None = None,
    junit: str | None = None,
    gradescope: str | None = None,
    progress_factory=None,
    **options,
) -> tuple[ClassRun, list[dict], Layout]:
    """``robograde grade``: grade the class, then write every output. ``options`` go to grade_class.

    With ``student``, the submissions folder is that one student's work (a student's own repository).
    """
    problems = load_problems(problem_paths)
    if student is not None and (not student.strip() or safe_name(student) != student):
        raise SubmissionError.at(submissions, ("--student",), f"expected a student id of letters, digits, '-', '_' and '.', got {student!r}")
    if student is not None:
        files = tuple(sorted(str(f) for f in Path(submissions).rglob("*") if f.suffix in (".yaml", ".yml") and f.is_file()))
        students = [(student, files)]
    else:
        students = select_shard(discover_students(submissions), shard)
    if gradescope and len(students) != 1:
        raise SubmissionError.at(submissions, (), f"--gradescope grades one student's run; found {len(students)} students")
    layout = layout_of(problems)
    Path(out).mkdir(parents=True, exist_ok=True)
    write_atomic(Path(out) / "layout.json", json.dumps(layout, indent=2) + "\n")
    write_atomic(Path(out) / "problems.json", json.dumps({pid: p.digest for pid, p in problems.items()}, indent=2) + "\n")
    if progress_factory is not None:
        with progress_factory(len(students)) as advance:
            run = grade_class(problems, students, out, render=render_result, progress=advance, **options)
    else:
        run = grade_class(problems, students, out, render=render_result, **options)
    wanted = {s for s, _ in students}
    records = [r for r in load_records([out]) if r["student"] in wanted]
    write_reports(out, records, layout, junit=junit, gradescope=gradescope)
    return run, records, layout


def write_reports(out, records, layout: Layout, *, junit: str | None = None, gradescope: str | None = None) -> None:
    """All outputs of a run, from its records."""
    write_outputs(out, records, layout)
    if junit:
        write_atomic(Path(junit), junit_xml(records, layout))
    if gradescope and records:
        write_atomic(Path(gradescope), gradescope_json(records[0], layout))


def merge_outputs(outs: Sequence[str], into: str, *, junit: str | None = None) -> tuple[list[dict], Layout]:
    """``robograde merge``: combine the records of several (shard) output folders into one."""
    layouts = [read_layout(o) for o in outs]
    digests = [_read_json(Path(o) / "problems.json") for o in outs]
    for o, lay, dig in zip(outs[1:], layouts[1:], digests[1:]):
        if lay != layouts[0] or dig != digests[0]:
            raise SubmissionError.at(o, (), f"graded against different problem files than {outs[0]}; grade every shard with the same problems")
    records = load_records(outs)
    target = Path(into) / "records"
    for r in records:
        write_atomic(record_path(target, r["student"]), json.dumps(r, sort_keys=True, indent=1))
    write_atomic(Path(into) / "layout.json", json.dumps(layouts[0], indent=2) + "\n")
    write_atomic(Path(into) / "problems.json", json.dumps(digests[0], indent=2) + "\n")
    write_reports(into, records, layouts[0], junit=junit)
    return records, layouts[0]

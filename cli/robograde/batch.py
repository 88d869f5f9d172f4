"""Batch grading of a whole class (``robograde grade``), resumable, isolated and deterministic.

A class is a folder with one sub-folder per student (its name is the student
id) holding submission files, or one file per student. :func:`grade_class`
grades every student against every problem:

- each problem's reference is solved once and cached on disk, keyed by the
  problem file's content and robograde's version (:class:`ReferenceCache`);
- students are graded in worker processes, each under a wall-clock and a
  memory limit; a submission that hangs, exhausts memory, crashes its worker
  or cannot be read gets an ``invalid`` or ``timeout`` record with the reason,
  and the batch goes on;
- each student's record is written to ``OUT/records/`` the moment it is done,
  atomically; a re-run with the same output folder grades only students whose
  files (or the problems, or robograde) changed.

Records are plain JSON-able dicts; :mod:`robograde.gradebook` turns them into
the CSV gradebook, feedback files and summaries.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import signal
import time
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path
from typing import Callable, Iterable, Sequence

import sympy as sp

from . import __version__
from .compare import REFERENCE_BUDGET, ProblemReference, Verdict
from .engine import reference as reference_answer
from .errors import ResourceLimitError, RobogradeError, SpecError, SubmissionError
from .grade import QuestionResult, SubmissionResult, grade_submission
from .limits import memory_limit, time_budget
from .parse import read_submissions
from .safeexpr import Limits, parse_formula
from .spec import ProblemSpec

__all__ = [
    "ClassRun",
    "ReferenceCache",
    "discover_students",
    "grade_class",
    "grade_student",
    "load_problems",
    "load_records",
    "select_shard",
    "write_atomic",
]

SUBMISSION_SUFFIXES = (".yaml", ".yml")


def write_atomic(path: Path, text: str, durable: bool = False) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the new one, never half.

    ``durable`` also flushes it to disk before the rename (for records a re-run relies on).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as handle:
        handle.write(text)
        if durable:
            handle.flush()
            os.fsync(handle.fileno())
    os.replace(tmp, path)


# --------------------------------------------------------------------------- inputs


def load_problems(paths: Iterable[str | os.PathLike]) -> dict[str, ProblemSpec]:
    """Problem files, or folders of them, by problem id (in the order given)."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            files += sorted(f for f in p.iterdir() if f.suffix in SUBMISSION_SUFFIXES)
        else:
            files.append(p)
    if not files:
        raise SpecError.at(None, (), "no problem files given (expected .yaml files or folders of them)")
    problems: dict[str, ProblemSpec] = {}
    for f in files:
        spec = ProblemSpec.from_file(f)
        if spec.id in problems:
            raise SpecError.at(str(f), ("id",), f"problem id {spec.id!r} is also used by {problems[spec.id].source}")
        problems[spec.id] = spec
    return problems


def discover_students(folder: str | os.PathLike) -> list[tuple[str, tuple[str, ...]]]:
    """(student id, submission files) for every student, sorted by id.

    A sub-folder is a student with every YAML file inside it (recursively);
    a YAML file directly in ``folder`` is a student named after the file.
    """
    root = Path(folder)
    if not root.is_dir():
        raise SubmissionError.at(str(root), (), "not a folder of submissions")
    students: dict[str, list[str]] = {}
    for entry in sorted(root.iterdir()):
        if entry.name.startswith("."):
            continue
        if entry.is_dir():
            files = sorted(str(f) for f in entry.rglob("*") if f.suffix in SUBMISSION_SUFFIXES and f.is_file())
            students.setdefault(entry.name, []).extend(files)
        elif entry.suffix in SUBMISSION_SUFFIXES:
            students.setdefault(entry.stem, []).append(str(entry))
    return [(s, tuple(files)) for s, files in sorted(students.items())]


def select_shard(students: Sequence[tuple[str, tuple[str, ...]]], shard: tuple[int, int] | None):
    """The deterministic share K of N (1-based) of the students, by a hash of each id."""
    if shard is None:
        return list(students)
    k, n = shard
    return [s for s in students if int(hashlib.sha256(s[0].encode()).hexdigest(), 16) % n == k - 1]


# --------------------------------------------------------------------------- reference cache


class ReferenceCache:
    """Exact reference answers on disk, one JSON file per problem content and robograde version."""

    def __init__(self, folder: str | os.PathLike | None):
        self.folder = Path(folder) if folder else None

    def _path(self, problem: ProblemSpec) -> Path | None:
        if self.folder is None:
            return None
        key = hashlib.sha256(f"{__version__}\x00{problem.digest}".encode()).hexdigest()[:32]
        return self.folder / f"{problem.id}-{key}.json"

    def reference(self, problem: ProblemSpec) -> tuple[ProblemReference, bool]:
        """The problem's reference (from the cache when present) and whether it came from the cache."""
        path = self._path(problem)
        symbols = problem.robot.symbols()
        if path is not None and path.exists():
            try:
                data = json.loads(path.read_text(encoding="utf-8"))
                exact = {
                    qid: sp.ImmutableMatrix([[_read_cached(e, symbols) for e in row] for row in rows])
                    for qid, rows in data["answers"].items()
                }
                if set(exact) == {q.id for q in problem.questions}:
                    return ProblemReference(problem, exact=exact), True
            except (OSError, ValueError, KeyError, RobogradeError):
                pass  # a damaged cache entry is recomputed
        exact = {}
        for q in problem.questions:
            with time_budget(REFERENCE_BUDGET, f"deriving the reference answer to {problem.id}:{q.id}"):
                exact[q.id] = reference_answer(problem.robot, q)
        if path is not None:
            answers = {qid: [[sp.sstr(m[r, c]) for c in range(m.shape[1])] for r in range(m.shape[0])] for qid, m in exact.items()}
            write_atomic(path, json.dumps({"problem": problem.id, "version": __version__, "answers": answers}))
        return ProblemReference(problem, exact=exact), False


_CACHE_LIMITS = Limits(max_chars=50_000_000, max_tokens=20_000_000, max_depth=10_000, max_int_digits=400, max_exponent=10_000)


def _read_cached(text: str, symbols) -> sp.Expr:
    """Read back a cached reference entry with the same whitelist parser (no eval, even of our own files)."""
    return parse_formula(text, limits=_CACHE_LIMITS).to_sympy(symbols, exact=True)


# --------------------------------------------------------------------------- one student


def _prepare(qref) -> None:
    """Compute before the workers fork what every worker would otherwise compute for itself:
    the likely-mistake alternatives and the normal forms of small reference entries."""
    qref.alternatives  # noqa: B018 (a cached property)
    for r in range(qref.shape[0]):
        for c in range(qref.shape[1]):
            if sp.count_ops(qref.exact[r, c]) <= 500:
                try:
                    with time_budget(1.0, "preparing a reference"):
                        qref.normal(r, c)
                except (ResourceLimitError, sp.PolynomialError):
                    pass


def fingerprint(problems: dict[str, ProblemSpec], files: Sequence[str], settings: str = "") -> str:
    """What a student's record depends on: robograde's version, the grading limits, the problems,
    the files' names and contents."""
    h = hashlib.sha256(f"{__version__}\x00{settings}".encode())
    for pid in sorted(problems):
        h.update(f"\x00{pid}\x00{problems[pid].digest}".encode())
    for f in files:
        h.update(f"\x00{os.path.basename(f)}\x00".encode())
        try:
            h.update(Path(f).read_bytes())
        except OSError as exc:
            h.update(str(exc).encode())
    return h.hexdigest()


#: Renders a graded submission for its record: {"result": JSON-able data, "text": the report}.
Render = Callable[[SubmissionResult], dict]


def _empty_problem(problem: ProblemSpec, status: str, reason: str, render: Render) -> dict:
    """The record entry of a problem that could not be graded: every question invalid (or missing)."""
    verdict = "missing" if status == "missing" else "invalid"
    results = tuple(QuestionResult(q, Verdict(q.id, verdict, feedback=(reason,))) for q in problem.questions)
    return {"status": status, "reason": reason, **render(SubmissionResult(problem, None, results))}


def grade_student(
    student: str,
    files: Sequence[str],
    problems: dict[str, ProblemSpec],
    references: dict[str, ProblemReference],
    *,
    render: Render,
    time_limit: float | None = 60.0,
    symbolic_budget: float | None = 1.0,
) -> dict:
    """Grade one student's files against every problem; never raises for bad input."""
    record = {"student": student, "files": [os.path.basename(f) for f in files], "problems": {}, "errors": []}
    found: dict[str, list] = {}
    for f in files:
        try:
            with time_budget(time_limit, "reading the submission"):
                resolvers = {pid: r.resolver for pid, r in references.items()}
                for sub in read_submissions(f, problems, others="skip", resolvers=resolvers):
                    found.setdefault(sub.problem_id, []).append(sub)
        except (SubmissionError, ResourceLimitError, MemoryError, RecursionError) as exc:
            record["errors"].append({"file": os.path.basename(f), "kind": _kind(exc), "reason": _reason(exc)})
    for pid, problem in problems.items():
        subs = found.get(pid, [])
        if len(subs) > 1:
            where = ", ".join(s.source or "?" for s in subs)
            record["problems"][pid] = _empty_problem(problem, "invalid", f"more than one submission for {pid}: {where}", render)
            continue
        if not subs:
            if record["errors"] and len(problems) == 1:
                reason = "; ".join(f"{e['file']}: {e['reason']}" for e in record["errors"])
                record["problems"][pid] = _empty_problem(problem, record["errors"][0]["kind"], reason, render)
            else:
                record["problems"][pid] = _empty_problem(problem, "missing", "no submission for this problem", render)
            continue
        try:
            with time_budget(time_limit, f"grading {pid}"):
                result = grade_submission(subs[0], references[pid], symbolic_budget=symbolic_budget)
            record["problems"][pid] = {"status": "graded", **render(result)}
        except (ResourceLimitError, MemoryError, RecursionError) as exc:
            record["problems"][pid] = _empty_problem(problem, _kind(exc), _reason(exc), render)
    return record


def _kind(exc: BaseException) -> str:
    return "timeout" if isinstance(exc, ResourceLimitError) and "longer than" in str(exc) else "invalid"


def _reason(exc: BaseException) -> str:
    if isinstance(exc, MemoryError):
        return "used more memory than allowed"
    if isinstance(exc, RecursionError):
        return "nested too deeply to read"
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _failed_record(
    student: str, files: Sequence[str], problems: dict[str, ProblemSpec], kind: str, reason: str, render: Render
) -> dict:
    record = {"student": student, "files": [os.path.basename(f) for f in files], "problems": {}, "errors": []}
    record["errors"].append({"file": ", ".join(record["files"]) or "-", "kind": kind, "reason": reason})
    for pid, problem in problems.items():
        record["problems"][pid] = _empty_problem(problem, kind, reason, render)
    return record


# --------------------------------------------------------------------------- the worker pool


@dataclass(frozen=True)
class _Settings:
    time_limit: float | None
    memory_bytes: int | None
    symbolic_budget: float | None
    render: Render


def _worker(conn, problems, references, settings: _Settings) -> None:
    """A worker process: grade the students it is sent until told to stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    memory_limit(settings.memory_bytes)
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        student, files = task
        try:
            record = grade_student(
                student, files, problems, references, render=settings.render,
                time_limit=settings.time_limit, symbolic_budget=settings.symbolic_budget,
            )
        except MemoryError:
            record = _failed_record(student, files, problems, "invalid", "used more memory than allowed", settings.render)
        except Exception as exc:  # a bug must not stop the class: report it in the record
            reason = f"internal error: {type(exc).__name__}: {exc}"
            record = _failed_record(student, files, problems, "invalid", reason, settings.render)
        try:
            conn.send(record)
        except MemoryError:
            conn.send(_failed_record(student, files, problems, "invalid", "used more memory than allowed", settings.render))


class _Pool:
    """Worker processes with a hard deadline per task; a dead or stuck worker is replaced."""

    def __init__(self, jobs: int, problems, references, settings: _Settings):
        self.ctx = multiprocessing.get_context("fork")
        self.args = (problems, references, settings)
        self.render = settings.render
        self.hard_limit = None if settings.time_limit is None else 2 * settings.time_limit + 10
        self.workers = [self._start() for _ in range(max(1, jobs))]

    def _start(self):
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker, args=(child, *self.args), daemon=True)
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "task": None, "since": 0.0}

    def run(self, tasks: list, on_record: Callable[[dict], None], problems) -> None:
        queue = list(tasks)
        busy = 0
        try:
            while queue or busy:
                for w in self.workers:
                    if w["task"] is None and queue:
                        w["task"] = queue.pop(0)
                        w["since"] = time.monotonic()
                        w["conn"].send(w["task"])
                        busy += 1
                waitables = [w["conn"] for w in self.workers if w["task"] is not None]
                waitables += [w["proc"].sentinel for w in self.workers if w["task"] is not None]
                ready = wait(waitables, timeout=1.0)
                for i, w in enumerate(self.workers):
                    if w["task"] is None:
                        continue
                    student, files = w["task"]
                    record = None
                    if w["conn"] in ready:
                        try:
                            record = w["conn"].recv()
                        except (EOFError, OSError):
                            record = None
                    if record is None and (w["proc"].sentinel in ready or not w["proc"].is_alive()):
                        w["proc"].join(5)
                        code = w["proc"].exitcode
                        record = _failed_record(student, files, problems, "invalid", f"the grading worker crashed (exit status {code})", self.render)
                        self.workers[i] = w = self._replace(w)
                    elif record is None and self.hard_limit and time.monotonic() - w["since"] > self.hard_limit:
                        record = _failed_record(student, files, problems, "timeout", f"took longer than {self.hard_limit:g} s and was stopped", self.render)
                        self.workers[i] = w = self._replace(w)
                    if record is not None:
                        w["task"] = None
                        busy -= 1
                        on_record(record)
        finally:
            self.close()

    def _replace(self, w):
        w["proc"].kill()
        w["proc"].join(5)
        w["conn"].close()
        return self._start()

    def close(self) -> None:
        for w in self.workers:
            try:
                w["conn"].send(None)
            except (OSError, ValueError):
                pass
        for w in self.workers:
            w["proc"].join(2)
            if w["proc"].is_alive():
                w["proc"].kill()
                w["proc"].join(2)


# --------------------------------------------------------------------------- the class run


@dataclass(frozen=True)
class ClassRun:
    """What a run did: how many students were graded now, reused from a previous run, or failed."""

    graded: int
    reused: int
    cached_references: int
    seconds: float
    records_dir: Path


def record_path(records: Path, student: str) -> Path:
    digest = hashlib.sha256(student.encode()).hexdigest()[:8]
    return records / f"{safe_name(student)}-{digest}.json"


def _is_record(data) -> bool:
    """Whether a JSON value has the shape of a student record (anything else is ignored and regraded)."""
    return (
        isinstance(data, dict)
        and isinstance(data.get("student"), str)
        and isinstance(data.get("problems"), dict)
        and isinstance(data.get("errors"), list)
        and all(isinstance(p, dict) and isinstance(p.get("result"), dict) for p in data["problems"].values())
    )


def safe_name(student: str) -> str:
    """A file name for a student id: letters, digits, '-', '_' and '.' kept, and never a path."""
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in student).lstrip(".") or "_"
    return safe


def load_records(out_dirs: Iterable[str | os.PathLike]) -> list[dict]:
    """Every student record in the given output folders, sorted by student (later folders win)."""
    by_student: dict[str, dict] = {}
    for out in out_dirs:
        folder = Path(out) / "records"
        if not folder.is_dir():
            raise SubmissionError.at(str(out), (), "not a robograde output folder (no records/ inside)")
        for f in sorted(folder.glob("*.json")):
            try:
                record = json.loads(f.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue  # a damaged record is regraded on the next run
            if _is_record(record):
                by_student[record["student"]] = record
    return [by_student[s] for s in sorted(by_student)]


def grade_class(
    problems: dict[str, ProblemSpec],
    students: Sequence[tuple[str, tuple[str, ...]]],
    out: str | os.PathLike,
    *,
    render: Render,
    jobs: int | None = None,
    fresh: bool = False,
    cache_dir: str | os.PathLike | None = None,
    time_limit: float | None = 60.0,
    memory_mb: int | None = 4096,
    symbolic_budget: float | None = 1.0,
    progress: Callable[[int], None] | None = None,
) -> ClassRun:
    """Grade ``students`` into ``out/records`` (see the module docstring); returns what was done.

    ``render`` turns each graded submission into the data and text its record keeps (the report
    layer provides it, so this module depends on nothing above it).
    """
    start = time.monotonic()
    records = Path(out) / "records"
    records.mkdir(parents=True, exist_ok=True)
    cache = ReferenceCache(cache_dir)
    references, from_cache = {}, 0
    for pid, problem in problems.items():
        references[pid], hit = cache.reference(problem)
        from_cache += hit
        for q in problem.questions:
            _prepare(references[pid].question(q.id))
    todo, reused = [], 0
    settings_key = f"time {time_limit} memory {memory_mb} symbolic {symbolic_budget}"
    for student, files in students:
        fp = fingerprint(problems, files, settings_key)
        path = record_path(records, student)
        if not fresh and path.exists():
            try:
                previous = json.loads(path.read_text(encoding="utf-8"))
                if _is_record(previous) and previous.get("fingerprint") == fp:
                    reused += 1
                    if progress:
                        progress(1)
                    continue
            except (OSError, ValueError):
                pass
        todo.append((student, files, fp))
    fingerprints = {s: fp for s, _, fp in todo}

    def on_record(record: dict) -> None:
        record["fingerprint"] = fingerprints[record["student"]]
        write_atomic(record_path(records, record["student"]), json.dumps(record, sort_keys=True, indent=1), durable=True)
        if progress:
            progress(1)

    settings = _Settings(time_limit, memory_mb * 1024 * 1024 if memory_mb else None, symbolic_budget, render)
    tasks = [(s, files) for s, files, _ in todo]
    if tasks:
        workers = min(jobs or os.cpu_count() or 1, len(tasks))
        _Pool(workers, problems, references, settings).run(tasks, on_record, problems)
    return ClassRun(len(tasks), reused, from_cache, time.monotonic() - start, records)

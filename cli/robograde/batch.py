"""Batch grading of a whole class (``robograde grade``), resumable, isolated and deterministic.

Which files belong to which student is decided by :mod:`robograde.roster`
(folders, file names, LMS download names, the roster). :func:`grade_class`
grades every student against every problem:

- each problem's reference is solved once and cached on disk, keyed by the
  problem file's content and a hash of robograde's own code, each entry signed
  with the user's key (:class:`ReferenceCache`, :func:`signing_key`);
- students are graded in worker processes, each under a wall-clock and a
  memory limit; a submission that hangs, exhausts memory, crashes its worker
  or cannot be read gets an ``invalid`` or ``timeout`` record with the reason,
  and the batch goes on; the workers die with the parent (``kill -9`` too);
- each student's record is written to ``OUT/records/`` the moment it is done,
  atomically, and signed, by the worker that graded it (which hands the parent the
  file's text, so the reports never read the folder back; :attr:`ClassRun.records`); a re-run with the same output folder grades only
  students whose files (or the problems, or robograde) changed, and reuses only
  records it can verify (its own signature, the fingerprint recomputed from the
  inputs); anything else in ``records/`` is regraded or removed;
- ``OUT/students.json`` names the students of the run with the fingerprint
  their record must have; records of anyone else are removed, so a folder
  never holds a stale record (:func:`read_run` reads only current ones).

The parent process is never at the mercy of a submission (the time and memory
limits only apply in the workers): it reads only files it has checked, on the
open descriptor, to be regular files within the size limit (:func:`read_regular`),
never follows a link, and bounds what one student may hand in (files and bytes,
:data:`MAX_FILES_PER_STUDENT`, :data:`MAX_BYTES_PER_STUDENT`). Whatever goes wrong
with one student's files becomes that student's unusable record.

A student's files are read document by document; documents for one problem
in several files are merged question by question (:func:`merge_submissions`).

Records are plain JSON-able dicts; :mod:`robograde.gradebook` turns them into
the CSV gradebook, feedback files and summaries.
"""

from __future__ import annotations

import collections
import difflib
import hashlib
import json
import multiprocessing
import os
import signal
import stat
import time
from dataclasses import dataclass, field, replace
from multiprocessing.connection import wait
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

from .compare import ProblemReference, Verdict
from .errors import ResourceLimitError, RobogradeError, SpecError, SubmissionError, format_path
from .forked import die_with_parent as _die_with_parent
from .grade import QuestionResult, SubmissionResult, grade_submission
from .limits import memory_limit, time_budget, tune_collector_for_grading
from .parse import Answer, Submission, read_submissions
from .refcache import ReferenceCache, _prepare
from .roster import LINK_REASON, SubmissionFile, discover_students, file_name, special_reason
from .signing import (
    _MAX_JSON_BYTES,
    KEY_ENV,
    MAX_BYTES_PER_STUDENT,
    MAX_FILES_PER_STUDENT,
    MAX_NAME_BYTES,
    SigningKey,
    Unreadable,
    _b,
    _canonical,
    _id_hash,
    _open_regular,
    clean_leftovers,
    code_digest,
    key_path,
    read_regular,
    safe_name,
    signing_key,
    write_atomic,
)
from .spec import ProblemSpec
from .variants import draw_key, require_secret, variant
from .yamlio import YamlLimits

__all__ = [
    "ClassRun",
    "KEY_ENV",
    "MAX_NAME_BYTES",
    "MAX_BYTES_PER_STUDENT",
    "MAX_FILES_PER_STUDENT",
    "ReferenceCache",
    "RunRecords",
    "SigningKey",
    "SubmissionFile",
    "clean_leftovers",
    "code_digest",
    "key_path",
    "read_regular",
    "refuse_inside",
    "signing_key",
    "unsigned",
    "discover_students",
    "grade_class",
    "grade_student",
    "load_problems",
    "merge_submissions",
    "problem_hashes",
    "read_run",
    "remove_stale_records",
    "write_manifest",
    "select_shard",
    "write_atomic",
]

PROBLEM_SUFFIXES = (".yaml", ".yml")
PACK_SUFFIXES = (".rgpack", ".rgpack.gz")
MANIFEST = "students.json"

#: The largest submission file read (a larger one is that file's error; the rest is graded).
MAX_FILE_BYTES = YamlLimits().max_bytes


def _content_digest(path: str | os.PathLike, max_bytes: int) -> str:
    """sha256 of a regular file's content, read in chunks (at most ``max_bytes + 1`` bytes)."""
    h = hashlib.sha256()
    seen = 0
    with _open_regular(path, max_bytes) as handle:
        while True:
            try:
                chunk = handle.read(1 << 20)
            except OSError as exc:
                raise Unreadable(f"cannot be read: {exc.strerror or exc}") from None
            if not chunk:
                break
            seen += len(chunk)
            if seen > max_bytes:
                raise Unreadable(f"file is more than {max_bytes:,} bytes (it grew while read)")
            h.update(chunk)
    return h.hexdigest()


def refuse_inside(submissions: str | os.PathLike, **folders: str | os.PathLike | None) -> None:
    """Refuse robograde's own folders (``out=``, ``cache=``) inside the class folder: what a
    student hands in could then pose as records or cached reference answers."""
    root = os.path.realpath(submissions)
    for option, folder in folders.items():
        if not folder:
            continue
        real = os.path.realpath(folder)
        if real == root or real.startswith(root.rstrip(os.sep) + os.sep):
            hint = "give --cache a folder outside it" if option == "cache" else "put it outside (next to it, say)"
            raise SubmissionError.at(
                os.fspath(folder), (f"--{option}",),
                f"is inside the --submissions folder {os.fspath(submissions)}, where a student's files could pose as "
                f"robograde's {'cached reference answers' if option == 'cache' else 'records'}; {hint}",
            )


def sign_record(record: dict, key: SigningKey) -> dict:
    """The record as JSON reads it back, with its ``signature``."""
    plain = json.loads(json.dumps({k: v for k, v in record.items() if k != "signature"}))
    plain["signature"] = key.sign(_canonical(plain))
    return plain


def unsigned(record: dict) -> dict:
    """A record without its signature (two records are the same grading whoever signed them)."""
    return {k: v for k, v in record.items() if k != "signature"}


def problem_hashes(records: Iterable[dict], problems: Iterable[str]) -> dict[str, str]:
    """The sha256 of each problem file the records were graded against (``problem_sha256``)."""
    wanted = set(problems)
    out: dict[str, str] = {}
    for r in records:
        for pid, digest in (r.get("problem_sha256") or {}).items():
            if pid in wanted and isinstance(digest, str):
                out.setdefault(pid, digest)
    return dict(sorted(out.items()))


def verified(record: dict, key: SigningKey) -> bool:
    """Whether a record was signed with ``key`` and not changed since."""
    return isinstance(record, dict) and key.verify(_canonical(record), record.get("signature"))


# --------------------------------------------------------------------------- inputs


def load_problems(paths: Iterable[str | os.PathLike]) -> dict[str, ProblemSpec]:
    """Problem files, or folders of them, by problem id (in the order given)."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            # every entry of a problems folder is read as a problem, or named (one line, exit 2): a sealed
            # pack by ProblemSpec.from_file, anything else here; never skipped silently
            for f in sorted(p.iterdir()):
                if f.suffix.lower() in PROBLEM_SUFFIXES or f.name.endswith(PACK_SUFFIXES):
                    files.append(f)
                else:
                    raise SpecError.at(str(f), (), _not_problem(f))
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


def _not_problem(path: Path) -> str:
    """Why an entry of a problems folder is not read, and what to do (the one line of ``grade FOLDER``)."""
    what = ("a folder (problems folders are not read recursively)" if path.is_dir()
            else "a hidden file" if path.name.startswith(".")
            else f"a {path.suffix} file" if path.suffix else "a file without an extension")
    return (f"not a problem file ({what}; a problems folder holds .yaml and .yml problem files); "
            "move it out of the folder, or give the problem files by name")


def select_shard(students: Sequence[tuple[str, tuple[str, ...]]], shard: tuple[int, int] | None):
    """The deterministic share K of N (1-based) of the students, by a hash of each id."""
    if shard is None:
        return list(students)
    k, n = shard
    return [s for s in students if int(hashlib.sha256(s[0].encode()).hexdigest(), 16) % n == k - 1]


# --------------------------------------------------------------------------- one student


def _file_token(path, size_limit: int) -> tuple[str, int]:
    """What a file contributes to a fingerprint, checked with ``lstat`` before anything is read:
    its content hash, or why it cannot be used; and the bytes it will count for (0 for a file
    that will not be read)."""
    try:
        info = os.lstat(path)
    except OSError as exc:
        return f"unreadable\x00{exc.strerror or exc}", 0
    if stat.S_ISLNK(info.st_mode):
        return "link", 0
    if not stat.S_ISREG(info.st_mode):
        return f"special\x00{stat.S_IFMT(info.st_mode)}", 0
    if info.st_size > size_limit:
        return f"too large\x00{info.st_size}", 0  # the worker reports it; never read here
    return "pending", info.st_size


def inspect_files(
    problems: dict[str, ProblemSpec],
    files: Sequence[str | SubmissionFile],
    settings: str = "",
    aliases: Iterable[str] = (),
    *,
    max_files: int | None = MAX_FILES_PER_STUDENT,
    max_bytes: int | None = MAX_BYTES_PER_STUDENT,
    refused: str | None = None,
) -> tuple[str, str | None]:
    """(fingerprint, refusal) of a student: what their record depends on, and why none of their
    files may be graded (None when they may).

    The fingerprint covers robograde's code, the grading settings, the problems, the files'
    names and contents, and the other names the student goes by (``aliases``). A student over
    ``max_files`` submission files or ``max_bytes`` bytes in all (files over the per-file
    limit, which are that file's error, do not count), or ``refused`` by the scan, is refused:
    nothing of theirs is read. Files are read only once ``lstat`` shows them to be regular
    files within the limit, and then only through :func:`read_regular`'s checks.
    """
    h = hashlib.sha256(_b(f"{code_digest()}\x00{settings}"))
    for pid in sorted(problems):
        h.update(_b(f"\x00{pid}\x00{problems[pid].digest}"))
    for a in sorted(set(aliases)):
        h.update(_b(f"\x00alias\x00{a}"))
    names = [file_name(f) for f in files]
    refusal = refused
    if refusal is None and max_files is not None and len(files) > max_files:
        refusal = (f"{len(files)} submission files; the limit is {max_files} per student "
                   "(put the answers in fewer files; the instructor can raise it with --max-files)")
    tokens: list[str] = []
    if refusal is None:
        checked = [_file_token(f, MAX_FILE_BYTES) for f in files]
        total = sum(size for _, size in checked)
        if max_bytes is not None and total > max_bytes:
            refusal = (f"{total:,} bytes of submission files; the limit is {max_bytes:,} per student "
                       "(the instructor can raise it with --max-mb)")
        else:
            for f, (token, _) in zip(files, checked):
                if token == "pending":
                    try:
                        token = "sha256\x00" + _content_digest(f, MAX_FILE_BYTES)
                    except Unreadable as exc:
                        token = f"unreadable\x00{exc}"
                tokens.append(token)
    if refusal is not None:
        h.update(_b(f"\x00refused\x00{refusal}"))
        tokens = ["-"] * len(files)
    for name, token in zip(names, tokens):
        h.update(_b(f"\x00{name}\x00{token}"))
    return h.hexdigest(), refusal


def fingerprint(
    problems: dict[str, ProblemSpec], files: Sequence[str | SubmissionFile], settings: str = "", aliases: Iterable[str] = ()
) -> str:
    """What a student's record depends on (see :func:`inspect_files`; no per-student bounds)."""
    return inspect_files(problems, files, settings, aliases, max_files=None, max_bytes=None)[0]


#: Renders a graded submission for its record: {"result": JSON-able data, "text": the report}.
Render = Callable[[SubmissionResult], dict]


def _empty_problem(problem: ProblemSpec, status: str, reason: str, render: Render) -> dict:
    """The record entry of a problem that could not be graded: every question invalid (or missing).

    The reason is kept once, at the problem (``reason``), not repeated under every question.
    """
    verdict = "missing" if status == "missing" else "invalid"
    results = tuple(QuestionResult(q, Verdict(q.id, verdict)) for q in problem.questions)
    return {"status": status, "reason": reason, **render(SubmissionResult(problem, None, results))}


def _names(items: Sequence[str]) -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def merge_submissions(subs: Sequence[Submission]) -> tuple[Submission, dict[str, list[str]]]:
    """One submission from a problem's documents in several files (or several documents of one file).

    Questions answered once are taken as they are, and so is a question answered alike (the same
    entries as read) in several documents, a copied file, with a note naming them; a question
    answered differently in more than one document is a clash: it becomes invalid, naming every
    document that answers it, and the rest is graded.
    Returns the merged submission and the clashes (question id -> sources).
    """
    if len(subs) == 1:
        return subs[0], {}
    by_question: dict[str, list[tuple[Submission, Answer]]] = {}
    for sub in subs:
        for answer in sub.answers:
            by_question.setdefault(answer.question_id, []).append((sub, answer))
    answers, clashes = [], {}
    for qid, given in by_question.items():
        readings = {_reading(a) for _, a in given}
        if len(given) == 1:
            answers.append(given[0][1])
            continue
        if len(readings) == 1:  # the same answer as read in several documents (a copied file): graded once, and said
            first = given[0][1]
            alike = f"{qid} is answered alike in {_names([s.source or '?' for s, _ in given])}; graded once."
            answers.append(replace(first, key_note=f"{first.key_note} {alike}" if first.key_note else alike))
            continue
        where = [s.source or "?" for s, _ in given]
        clashes[qid] = where
        both = "both " if len(where) == 2 else ""
        answers.append(Answer(qid, None, error=f"{qid} is answered in {both}{_names(where)}; keep one answer"))
    changes = {
        "answers": tuple(answers),
        "student": next((s.student for s in subs if s.student is not None), None),
        "source": ", ".join(s.source or "?" for s in subs),
        "digest": hashlib.sha256("\x00".join(s.digest for s in subs).encode()).hexdigest(),
        "unknown_questions": tuple(sorted({q for s in subs for q in s.unknown_questions})),
    }
    if hasattr(subs[0], "misplaced"):  # notes for unanswered questions: only those no document answers
        notes: dict[str, str] = {}
        for s in subs:
            for q, k in s.misplaced:
                notes.setdefault(q, k)
        changes["misplaced"] = tuple((q, k) for q, k in notes.items() if q not in by_question)
    return replace(subs[0], **changes), clashes


def _reading(answer: Answer) -> str:
    """An answer as read, entry by entry (two copies of one answer read alike)."""
    if answer.rows is None:
        return "\x02" + (answer.error or answer.text)
    return "\x00".join("\x01".join(str(f) for f in row) for row in answer.rows)


def _squash(text: str) -> str:
    return "".join(ch for ch in text.casefold() if ch.isalnum())


def closest_problem(pid: str, problems: Iterable[str]) -> str | None:
    """The graded problem id a mistyped one was probably meant as ('craig-67' -> 'craig-6.7-planar-rr'), or None."""
    key, best, best_score = _squash(pid), None, 0.0
    if not key:
        return None
    for candidate in problems:
        c = _squash(candidate)
        score = difflib.SequenceMatcher(None, key, c).ratio()
        if min(len(key), len(c)) >= 3 and (c.startswith(key) or key.startswith(c)):
            score = max(score, 0.8)
        if score > best_score:
            best, best_score = candidate, score
    return best if best_score >= 0.6 else None


def _skipped_entry(source: str, pid: str, problems: dict[str, ProblemSpec]) -> dict:
    meant = closest_problem(pid, problems)
    if meant is not None:
        reason = f"an answer for {pid!r} was found in {source}; did you mean {meant!r}?"
    else:
        reason = f"a document for problem {pid!r}, which is not being graded"
    return {"file": source, "problem": pid, "suggestion": meant, "reason": reason}


def _same(a: str, b: str) -> bool:
    return " ".join(a.casefold().split()) == " ".join(b.casefold().split())


#: ``student:`` as ``robograde template`` writes it: not a claim to be anyone.
TEMPLATE_STUDENT = "your-id"


def grade_student(
    student: str,
    files: Sequence[str | SubmissionFile],
    problems: dict[str, ProblemSpec],
    references: dict[str, ProblemReference],
    *,
    render: Render,
    time_limit: float | None = 60.0,
    symbolic_budget: float | None = 1.0,
    aliases: Iterable[str] = (),
    step: Callable[[], None] | None = None,
    secret: bytes | None = None,
    unversioned: str | None = None,
    reveal: bool = False,
) -> dict:
    """Grade one student's files against every problem; never raises for bad input.
    ``reveal``: the feedback shows the expected answers of wrong entries (of problems that allow it).

    A problem that varies per student (``vary:``) is graded in this student's version, drawn with
    the course ``secret``; the record says which (``variant`` of the problem's entry). The version
    is the one the student was handed: drawn from the id their files' ``student:`` key gives, when
    that key is one of this student's own names (``student``, the id the class folder or roster
    gives, or one of ``aliases``: a login, an e-mail address, a name), since ``template``,
    ``variant`` and ``seal`` write the id a version was made for there; otherwise (no key, the
    template's, or keys naming different ids) from ``student``. A key naming anyone else never
    chooses the version: a student who hands in another's file is graded in their own.
    ``unversioned``: why no version can be drawn at all (the submitter is unknown); each varied
    problem is then not graded, with that reason.

    Every read of a file and every grading of a problem runs under ``time_limit``; ``step`` is
    called as each of them starts (a worker tells its parent, which then stops the worker when one
    step outlasts the limit by 10%, even inside a C call that the in-process alarm cannot stop).

    The record also says which documents were for problems not being graded (``skipped``) and
    which files name another student in their ``student:`` key than ``student`` or ``aliases``
    (``identity``).
    """
    names = [file_name(f) for f in files]
    known_as = [student, *aliases]
    given, given_refs = problems, references
    problems, references, versions, broken = _versions(student, given, given_refs, secret, unversioned)
    record, found, named = _read_files(student, files, names, problems, references, known_as, time_limit, step)
    # each varied problem in the version its own documents' student: key names, when that is one of the
    # student's names (and another version than the student id's own)
    issued = {pid: i for pid in versions if (i := _issued_id(named.get(pid, ()), known_as)) is not None
              and draw_key(i) != draw_key(student)}
    if issued:
        others = _versions(student, given, given_refs, secret, None, issued)
        if not others[3] and any(others[2][pid].values != versions[pid].values for pid in issued):
            retry = record.get("retry")  # a load-dependent first read stays graded again next run
            problems, references, versions, broken = others  # graded in those versions: the files read again
            record, found, named = _read_files(student, files, names, problems, references, known_as, time_limit, step)
            if retry:
                record["retry"] = True
    resolvers = {pid: r.resolver for pid, r in references.items()}
    for pid, problem in problems.items():
        subs = found.get(pid, [])
        if pid in broken:
            record["problems"][pid] = _empty_problem(problem, "invalid", broken[pid], render)
            continue
        if not subs:
            record["problems"][pid] = _unanswered(problem, record, render, only=len(problems) == 1)
            continue
        sub, clashes = merge_submissions(subs)
        if step:
            step()
        try:
            with time_budget(time_limit, f"grading {pid}"):
                result = grade_submission(sub, references[pid], symbolic_budget=symbolic_budget, variant=versions.get(pid),
                                          reveal=reveal)
            entry = {"status": "graded", **render(result)}
        except (ResourceLimitError, MemoryError, RecursionError) as exc:
            if isinstance(exc, (ResourceLimitError, MemoryError)):
                for resolver in resolvers.values():
                    resolver.forget()
            entry = _empty_problem(problem, _kind(exc), _reason(exc), render)
            if _kind(exc) == "timeout":
                record["retry"] = True  # a wall-clock limit depends on the machine's load: graded again next run
        if len(subs) > 1:
            entry["sources"] = [s.source or "?" for s in subs]
        if clashes:
            entry["clashes"] = clashes
        record["problems"][pid] = entry
    for pid, version in versions.items():
        record["problems"][pid]["variant"] = version.info()
    return record


def _read_files(student: str, files, names, problems, references, known_as, time_limit, step) -> tuple[dict, dict, list]:
    """Read ``student``'s files for ``problems`` (each varied one in the version being graded):
    (the record so far, with its errors, skipped documents and identity claims; the submissions by
    problem id; the ``student:`` keys each problem's documents give, in reading order)."""
    record = {"student": student, "files": list(names), "problems": {}, "errors": [], "skipped": [], "identity": []}
    found: dict[str, list] = {}
    named: dict[str, list[str]] = {}
    resolvers = {pid: r.resolver for pid, r in references.items()}
    for f, name in zip(files, names):
        skipped: list = []
        strays: list = []  # documents that are no submission (a notes.yaml): listed as not graded
        unsafe = _unsafe_file(f)
        if unsafe:
            record["errors"].append({"file": name, "kind": "invalid", "reason": unsafe})
            record["retry"] = True  # the file changed since the scan: what it is now is for the next run to see
            continue
        if step:
            step()
        try:
            with time_budget(time_limit, "reading the submission"):
                subs = read_submissions(f, problems, others="skip", resolvers=resolvers, name=name, skipped=skipped,
                                        no_links=isinstance(f, SubmissionFile),
                                        strays=strays)
        except (SubmissionError, ResourceLimitError, MemoryError, RecursionError) as exc:
            if isinstance(exc, (ResourceLimitError, MemoryError)):  # what this student wrote leaves no trace
                for resolver in resolvers.values():
                    resolver.forget()
            record["errors"].append({"file": name, "kind": _kind(exc), "reason": _reason(exc, name)})
            if "symbolic link" in record["errors"][-1]["reason"] or _kind(exc) == "timeout":
                record["retry"] = True  # a link met mid-run, or a timeout (load-dependent): graded again next run
            continue
        for sub in subs:
            found.setdefault(sub.problem_id, []).append(sub)
            if sub.student not in (None, TEMPLATE_STUDENT):
                named.setdefault(sub.problem_id, []).append(sub.student)
        record["skipped"] += [_skipped_entry(source, pid, problems) for source, pid in skipped]
        record["skipped"] += [{"file": source, "problem": None, "suggestion": None, "reason": why} for source, why in strays]
        claims = sorted({
            sub.student for sub in subs
            if sub.student not in (None, TEMPLATE_STUDENT) and not any(_same(sub.student, k) for k in known_as)
        })
        record["identity"] += [{"file": name, "claimed": c} for c in claims]
    return record, found, named


def _issued_id(named: Sequence[str], known_as: Sequence[str]) -> str | None:
    """The id a student's version was handed out under, as their files' ``student:`` keys give it:
    the one key (spaces around it dropped) that is one of the student's own names (compared as
    :func:`_same` compares, ignoring case and spacing); None when no key is, or keys give two."""
    own = {n.strip() for n in named if any(_same(n, k) for k in known_as)}
    return min(own) if own and len({draw_key(n) for n in own}) == 1 else None  # spellings of one id are one id


def _versions(student: str, problems: dict[str, ProblemSpec], references: dict[str, ProblemReference], secret: bytes | None,
              unversioned: str | None = None, issued: Mapping[str, str] | None = None):
    """This student's problems and references: each varied problem replaced by the student's version
    (its reference specialised from the problem's, see :meth:`ProblemReference.specialise`). Returns
    (problems, references, variants by problem id, reasons a version could not be made);
    ``unversioned`` is that reason for every varied problem (no version is drawn); ``issued``: the
    id a problem's version is drawn from instead of ``student`` (the one it was handed out under)."""
    if not any(p.variation for p in problems.values()):
        return problems, references, {}, {}
    mine, refs, versions, broken = dict(problems), dict(references), {}, {}
    for pid, problem in problems.items():
        if not problem.variation:
            continue
        if unversioned is not None:
            broken[pid] = unversioned
            continue
        try:
            version = variant(problem, secret, (issued or {}).get(pid, student))
            mine[pid] = version.problem
            refs[pid] = references[pid].specialise(version.problem, version.values)
            versions[pid] = version
        except RobogradeError as exc:
            broken[pid] = f"this student's version of the problem cannot be graded: {_reason(exc)}"
    return mine, refs, versions, broken


def variant_infos(problems: dict[str, ProblemSpec], student: str, secret: bytes | None) -> dict[str, dict]:
    """What the records say of each varied problem's version for ``student`` (no problem is built:
    the values and the digest of the version's problem file)."""
    out = {}
    for pid, problem in problems.items():
        if problem.variation:
            out[pid] = variant(problem, secret, student).info()
    return out


def _unsafe_file(path) -> str | None:
    """Why a file must not be opened (a link or a special file that took the place of the file
    the scan listed), or None; the worker checks again right before reading."""
    try:
        info = os.lstat(path)
    except OSError:
        return None  # reading it reports the error
    if stat.S_ISLNK(info.st_mode):
        return LINK_REASON
    if not stat.S_ISREG(info.st_mode) and not stat.S_ISDIR(info.st_mode):
        return special_reason(info.st_mode)
    return None


def _unanswered(problem: ProblemSpec, record: dict, render: Render, *, only: bool) -> dict:
    """The entry of a problem no document answered: why, as precisely as the files tell
    (``only``: it is the one problem graded, so an unusable file was surely meant for it).
    It is marked ``unanswered``: its reason is already told by the record's errors or skipped documents."""
    meant = [s for s in record["skipped"] if s["suggestion"] == problem.id]
    if meant:
        entry = _empty_problem(problem, "invalid", meant[0]["reason"], render)
    elif record["errors"] and only:
        unusable = _names([e["file"] for e in record["errors"]])
        entry = _empty_problem(problem, record["errors"][0]["kind"], f"no usable submission: {unusable} could not be used", render)
    elif record["errors"]:
        unusable = _names([e["file"] for e in record["errors"]])
        entry = _empty_problem(problem, "missing", f"no submission for this problem ({unusable} could not be used)", render)
    else:
        entry = _empty_problem(problem, "missing", "no submission for this problem", render)
    return {**entry, "unanswered": True}


def _kind(exc: BaseException) -> str:
    return "timeout" if isinstance(exc, ResourceLimitError) and "longer than" in str(exc) else "invalid"


def _reason(exc: BaseException, name: str | None = None) -> str:
    """Why a file could not be used, in one line; the file itself (``name``) is not named again."""
    if isinstance(exc, MemoryError):
        return "used more memory than allowed"
    if isinstance(exc, RecursionError):
        return "nested too deeply to read"
    complaints = getattr(exc, "complaints", None)
    if complaints:
        parts = []
        for c in complaints:
            where = f"{format_path(c.path)}: " if c.path else ""
            source = f"{c.source}: " if c.source and c.source != name else ""
            parts.append(f"{source}{where}{c.message}")
        return "; ".join(parts)
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _failed_record(
    student: str, files: Sequence[str | SubmissionFile], problems: dict[str, ProblemSpec], kind: str, reason: str, render: Render
) -> dict:
    names = [file_name(f) for f in files]
    record = {"student": student, "files": names, "problems": {}, "errors": [], "skipped": [], "identity": []}
    record["errors"].append({"file": ", ".join(names) or "-", "kind": kind, "reason": reason})
    for pid, problem in problems.items():
        record["problems"][pid] = _empty_problem(problem, kind, reason, render)
    return record


# --------------------------------------------------------------------------- the worker pool


@dataclass(frozen=True)
class RecordStore:
    """Where and how a run's records are written: each with the fingerprint its student's files
    give, the problems' digests and the student's versions, signed, atomically and durably
    (flushed to disk before the rename). The workers write their own students' records with it
    (in parallel: a record's fsync costs milliseconds); the parent only the records it makes
    itself (unusable files, a crashed or stopped worker), and syncs the folder (:meth:`sync`)
    so the renames are on disk too."""

    folder: Path
    key: SigningKey = field(repr=False)
    fingerprints: dict
    hashes: dict
    versions: dict

    def write(self, record: dict) -> str:
        """Write ``record`` (signed, atomically, durably); returns the file's text."""
        student = record["student"]
        record["fingerprint"] = self.fingerprints[student]
        record["problem_sha256"] = self.hashes
        for pid, info in self.versions.get(student, {}).items():  # also when the student could not be graded
            if pid in record["problems"]:  # (a graded record names the version it was graded in itself)
                record["problems"][pid].setdefault("variant", info)
        text = json.dumps(sign_record(record, self.key), sort_keys=True, indent=1)
        write_atomic(record_path(self.folder, student), text, durable=True)
        return text

    def sync(self) -> None:
        """fsync the records folder: the renames of the records written so far are durable."""
        try:
            fd = os.open(self.folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        except OSError:
            return
        try:
            os.fsync(fd)
        except OSError:  # a file system that cannot sync a folder: the records themselves are synced
            pass
        finally:
            os.close(fd)


@dataclass(frozen=True)
class _Settings:
    time_limit: float | None
    memory_bytes: int | None
    symbolic_budget: float | None
    render: Render
    secret: bytes | None = field(default=None, repr=False)
    #: the workers write their records themselves with it (None: they send them to the parent)
    store: RecordStore | None = None
    #: why no version of a varied problem can be drawn (grade_student's ``unversioned``)
    unversioned: str | None = None
    #: the feedback shows the expected answers of wrong entries (grade --reveal)
    reveal: bool = False


def _worker(conn, problems, references, settings: _Settings, parent: int | None = None, clock=None) -> None:
    """A worker process: grade the students it is sent until told to stop (or the parent dies).

    ``clock`` (a double shared with the parent) gets the time (``time.monotonic``, the same clock
    in every process) at which each step starts: the parent reads it to stop a step that outlasts
    the limit, without a message per step (without it, each step start is sent as :data:`_STEP`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when to stop
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler: a terminated worker just ends
    if parent is not None:
        _die_with_parent(parent)
    memory_limit(settings.memory_bytes)
    tune_collector_for_grading()
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        student, files, aliases = task
        try:
            record = grade_student(
                student, files, problems, references, render=settings.render,
                time_limit=settings.time_limit, symbolic_budget=settings.symbolic_budget, aliases=aliases,
                step=_step_signal(conn, clock), secret=settings.secret, unversioned=settings.unversioned,
                reveal=settings.reveal,
            )
        except MemoryError:
            record = _failed_record(student, files, problems, "invalid", "used more memory than allowed", settings.render)
        except Exception as exc:  # a bug must not stop the class: report it in the record
            reason = f"internal error: {type(exc).__name__}: {exc}"
            record = _failed_record(student, files, problems, "invalid", reason, settings.render)
        try:
            conn.send(_handed_over(record, settings.store))
        except MemoryError:
            record = _failed_record(student, files, problems, "invalid", "used more memory than allowed", settings.render)
            conn.send(_handed_over(record, settings.store))


def _handed_over(record: dict, store: RecordStore | None) -> tuple:
    """A worker's message to its parent for a graded student: ``("done", text)`` once the worker
    has written the record itself (``text``: the record file's text, which the parent keeps instead
    of reading the file back), or ``("record", record)`` for the parent to write (no store, or
    writing failed here: the parent tries again and reports the error when it fails there too)."""
    if store is not None:
        try:
            return ("done", store.write(record))
        except OSError:
            pass
    return ("record", record)


def _step_signal(conn, clock) -> Callable[[], None]:
    """What a worker does as a step starts: set the shared clock, or (none) tell the parent."""
    if clock is None:
        return lambda: conn.send(_STEP)

    def started() -> None:
        clock.value = time.monotonic()

    return started


#: A worker's message to its parent that it starts a new time-limited step (when it has no shared clock).
_STEP = ("step",)
#: How far past --time-limit a step may run before its worker is stopped from outside.
HARD_LIMIT_FACTOR = 1.1


#: Tasks sent ahead to a worker beyond the one it grades, so it never waits for the parent between
#: students (while enough students are left that the others are not kept waiting at the end).
QUEUED_PER_WORKER = 2
#: A records-folder fsync after this many records written by the workers (and one at the end).
SYNC_EVERY = 256


class _Pool:
    """Worker processes with a hard deadline per step of a task; a dead or stuck worker is replaced.

    Each worker is sent up to 1 + :data:`QUEUED_PER_WORKER` tasks at a time and grades them in
    order; the first of them (``tasks[0]``) is the one it works on, so a crash or a stopped step
    is that student's, and the tasks queued behind it go to the next worker free.
    """

    def __init__(self, jobs: int, problems, references, settings: _Settings):
        self.ctx = multiprocessing.get_context("fork")
        self.args = (problems, references, settings)
        self.render = settings.render
        self.store = settings.store
        # a step (reading a file, grading a problem) runs under the in-process alarm at time_limit; one
        # stuck where the alarm cannot reach (a long C call) is stopped here, 10% later
        self.hard_limit = None if settings.time_limit is None else HARD_LIMIT_FACTOR * settings.time_limit
        self.workers = [self._start() for _ in range(max(1, jobs))]

    def _start(self):
        parent, child = self.ctx.Pipe()
        clock = self.ctx.RawValue("d", 0.0)  # shared memory: when the worker's present step started
        proc = self.ctx.Process(target=_worker, args=(child, *self.args, os.getpid(), clock), daemon=True)
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "tasks": collections.deque(), "since": 0.0, "clock": clock}

    @staticmethod
    def _since(w) -> float:
        """When worker ``w``'s present step started: the later of its last message (or its first
        task) and the step start it set in the shared clock."""
        return max(w["since"], w["clock"].value)

    def _fill(self, queue: collections.deque) -> None:
        """Send tasks to the workers: up to 1 + QUEUED_PER_WORKER each while many are left, one each
        at the end (so no student waits behind a slow one while another worker is idle)."""
        depth = 1 + QUEUED_PER_WORKER if len(queue) >= 2 * len(self.workers) * (1 + QUEUED_PER_WORKER) else 1
        for i, w in enumerate(self.workers):
            if queue and not w["tasks"] and not w["proc"].is_alive():  # died idle (the OOM killer): a new one
                self.workers[i] = w = self._replace(w)
            while queue and len(w["tasks"]) < depth:
                task = queue.popleft()
                if not w["tasks"]:
                    w["since"] = time.monotonic()
                w["tasks"].append(task)
                try:
                    w["conn"].send(task)
                except (OSError, ValueError):  # the worker died idle: the loop finds it (its sentinel) and hands the task on
                    break

    def run(self, tasks: list, on_record: Callable[[dict], None], problems,
            on_done: Callable[[str], None] | None = None) -> None:
        """Grade ``tasks``; each record the parent has to write goes to ``on_record``, and the text of
        each record a worker wrote itself to ``on_done``."""
        queue = collections.deque(tasks)
        written = 0
        try:
            while queue or any(w["tasks"] for w in self.workers):
                self._fill(queue)
                busy = [w for w in self.workers if w["tasks"]]
                waitables = [w["conn"] for w in busy] + [w["proc"].sentinel for w in busy]
                timeout = 1.0
                if self.hard_limit and busy:
                    timeout = min(1.0, max(0.01, min(self._since(w) for w in busy) + self.hard_limit - time.monotonic()))
                ready = wait(waitables, timeout=timeout)
                for i, w in enumerate(self.workers):
                    if not w["tasks"]:
                        continue
                    intact = True
                    if w["conn"] in ready or w["proc"].sentinel in ready:
                        intact, done = self._receive(w, on_record, on_done)
                        written += done
                    if not w["tasks"]:
                        continue
                    student, files, _ = w["tasks"][0]
                    record = None
                    if not intact or w["proc"].sentinel in ready or not w["proc"].is_alive():
                        w["proc"].join(5)
                        code = w["proc"].exitcode
                        record = _failed_record(student, files, problems, "invalid", f"the grading worker crashed (exit status {code})", self.render)
                        record["retry"] = True  # a crash (or the OOM killer) says nothing about the work: grade again next run
                    elif self.hard_limit and time.monotonic() - self._since(w) > self.hard_limit:
                        record = _failed_record(student, files, problems, "timeout",
                                                f"one step took longer than {self.hard_limit:g} s (the time limit "
                                                f"{self.hard_limit / HARD_LIMIT_FACTOR:g} s, plus 10%) and was stopped",
                                                self.render)
                        record["retry"] = True
                    if record is not None:
                        w["tasks"].popleft()
                        queue.extendleft(reversed(w["tasks"]))  # not started: graded by the next worker free
                        self.workers[i] = self._replace(w)
                        on_record(record)
                if self.store is not None and written >= SYNC_EVERY:
                    self.store.sync()
                    written = 0
        except BaseException:  # interrupted (Ctrl-C, SIGTERM) or failed: stop the workers now
            self.close(now=True)
            raise
        self.close()
        if self.store is not None:
            self.store.sync()

    def _receive(self, w, on_record: Callable[[dict], None], on_done: Callable[[str], None] | None) -> tuple[bool, int]:
        """Take every message waiting from worker ``w``: a step starts (its clock restarts), a record
        was written (the next task starts), or a record to write. Returns (whether the pipe is
        intact, how many records the worker wrote)."""
        done = 0
        while w["tasks"]:
            try:
                if not w["conn"].poll():
                    return True, done
                message = w["conn"].recv()
            except (EOFError, OSError):
                return False, done
            w["since"] = time.monotonic()
            if message == _STEP:
                continue
            w["tasks"].popleft()
            kind, payload = message
            if kind == "done":
                done += 1
                if on_done:
                    on_done(payload)
            else:
                on_record(payload)
        return True, done

    def _replace(self, w):
        w["proc"].kill()
        w["proc"].join(5)
        w["conn"].close()
        return self._start()

    def close(self, now: bool = False) -> None:
        """Stop the workers: tell them to (and wait a moment), or with ``now`` kill them at once."""
        for w in self.workers:
            if now:
                w["proc"].kill()
                continue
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
    """What a run did: how many students were graded now, reused from a previous run, or failed,
    whose records were removed because they are no longer in the class, and what the user
    should know (``warnings``: an unusable cache folder or signing key)."""

    graded: int
    reused: int
    cached_references: int
    seconds: float
    records_dir: Path
    removed: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    #: student -> record, of every student of the run: each as its file holds it (the records written
    #: now from the text written, those reused as read and verified), so that nothing is read twice
    records: dict = field(default_factory=dict, repr=False, compare=False)


def record_path(records: Path, student: str) -> Path:
    return records / f"{safe_name(student)}-{_id_hash(student)}.json"


def _is_record(data) -> bool:
    """Whether a JSON value has the shape of a student record (anything else is ignored and regraded)."""
    return (
        isinstance(data, dict)
        and isinstance(data.get("student"), str)
        and isinstance(data.get("problems"), dict)
        and isinstance(data.get("errors"), list)
        and all(isinstance(p, dict) and isinstance(p.get("result"), dict) for p in data["problems"].values())
    )


def _read_json(path: Path):
    """A JSON file of ours, read only when it is a regular file of sane size (None otherwise)."""
    try:
        return json.loads(read_regular(path, _MAX_JSON_BYTES).decode("utf-8"))
    except (Unreadable, ValueError):
        return None


@dataclass(frozen=True)
class RunRecords:
    """The records of an output folder's last run (:func:`read_run`).

    ``records``: student -> record, for every student of the run whose record is current (its
    fingerprint is the one ``students.json`` expects, and, when verified, it is signed with this
    user's key); ``missing``: students of the run without a current record (the run was
    interrupted); ``stale``: record files that belong to no student of the run, or to an older
    grading of one, or whose signature does not verify (never used); ``unverified``: current
    records not signed with this user's key (only when read without verifying: graded by
    someone else, or elsewhere).
    """

    folder: str
    manifest: dict
    records: dict
    missing: tuple[str, ...]
    stale: tuple[str, ...]
    unverified: tuple[str, ...] = ()


#: The fewest record files read back in parallel (with more than one job), and how many one task reads.
READ_PARALLEL_FROM = 256
READ_CHUNK = 128


def read_run(out: str | os.PathLike, *, verify: bool = True, jobs: int = 1) -> RunRecords:
    """The current records of an output folder, as its ``students.json`` defines them.

    With ``verify`` (what ``grade`` reports from), a record counts only when it carries this
    user's signature: a record file written by anyone else (committed to a repository, copied
    in) is never reported. ``merge`` reads shard folders graded elsewhere without verifying
    and is told which records are not signed here (``unverified``).

    With ``jobs`` > 1 (and at least :data:`READ_PARALLEL_FROM` files), the files are read and
    checked by up to ``jobs`` forked processes (:func:`robograde.forked.fork_map`), in chunks of
    :data:`READ_CHUNK`: the same outcome as read here alone.
    """
    folder = Path(out)
    records_dir = folder / "records"
    if not records_dir.is_dir():
        raise SubmissionError.at(str(out), (), "not a robograde output folder (no records/ inside)")
    manifest = _read_json(folder / MANIFEST)
    if not (isinstance(manifest, dict) and isinstance(manifest.get("students"), dict)):
        raise SubmissionError.at(
            str(out), (), f"no readable {MANIFEST} (the list of the run's students); run the same `robograde grade` into it again"
        )
    expected = manifest["students"]
    key = signing_key()
    files = sorted(records_dir.glob("*.json"))

    def judge(start: int, stop: int) -> list[tuple[str, dict | None]]:
        return [_judged(f, expected, key, records_dir, verify) for f in files[start:stop]]

    if jobs <= 1 or len(files) < READ_PARALLEL_FROM:
        judged = judge(0, len(files))
    else:
        from . import forked  # (looked up when called: the bench counts the CPU it spends)

        chunks = [(a, min(a + READ_CHUNK, len(files))) for a in range(0, len(files), READ_CHUNK)]
        parts, _ = forked.fork_map([lambda a=a, b=b: judge(a, b) for a, b in chunks], jobs)
        judged = [item for part in parts for item in part]
    current, stale, unverified = {}, [], []
    for f, (kind, record) in zip(files, judged):
        if kind == "stale":
            stale.append(f.name)
            continue
        current[record["student"]] = record
        if kind == "unverified":
            unverified.append(record["student"])
    missing = tuple(s for s in sorted(expected) if s not in current)
    return RunRecords(str(out), manifest, current, missing, tuple(stale), tuple(sorted(unverified)))


def _judged(f: Path, expected: dict, key: SigningKey, records_dir: Path, verify: bool) -> tuple[str, dict | None]:
    """What :func:`read_run` makes of one record file: ``("current", record)``, ``("unverified",
    record)`` (not signed with ``key``, read without verifying) or ``("stale", None)``."""
    record = _read_json(f)
    if (
        _is_record(record)
        and record["student"] in expected
        and record.get("fingerprint") == expected[record["student"]]
        and f.name == record_path(records_dir, record["student"]).name
    ):
        if verified(record, key):
            return "current", record
        return ("stale", None) if verify else ("unverified", record)
    return "stale", None


def write_manifest(out: str | os.PathLike, fingerprints: dict[str, str], extra: dict | None = None) -> None:
    """``students.json``: the run's students with the fingerprint each one's record must have, and
    ``extra`` (the gradebook's account of the files it did not grade)."""
    data = {**(extra or {}), "students": dict(sorted(fingerprints.items()))}
    write_atomic(Path(out) / MANIFEST, json.dumps(data, indent=1, sort_keys=True, ensure_ascii=False) + "\n", durable=True)


def remove_stale_records(records: Path, students: Iterable[str]) -> tuple[str, ...]:
    """Remove every record file in ``records`` that is not the record of one of ``students``
    (damaged files too); returns the students whose records were removed."""
    keep = {record_path(records, s).name for s in students}
    removed = []
    for f in sorted(records.glob("*.json")):
        if f.name in keep and not f.is_symlink():
            continue
        data = _read_json(f) if not f.is_symlink() else None
        if _is_record(data):
            removed.append(data["student"])
        try:
            f.unlink()
        except FileNotFoundError:
            pass
        except OSError:  # a folder named like a record: leave it, it is never read
            pass
    return tuple(sorted(set(removed)))


def grade_class(
    problems: dict[str, ProblemSpec],
    students: Sequence[tuple[str, Sequence[str | SubmissionFile]]],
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
    aliases: dict[str, Sequence[str]] | None = None,
    manifest: dict | None = None,
    max_files: int | None = MAX_FILES_PER_STUDENT,
    max_bytes: int | None = MAX_BYTES_PER_STUDENT,
    refused: dict[str, str] | None = None,
    secret: bytes | None = None,
    unversioned: str | None = None,
    reveal: bool = False,
) -> ClassRun:
    """Grade ``students`` into ``out/records`` (see the module docstring); returns what was done.

    ``render`` turns each graded submission into the data and text its record keeps (the report
    layer provides it, so this module depends on nothing above it). ``aliases`` are the other
    names each student goes by (a ``student:`` key matching none is reported); ``manifest`` is
    extra data for ``students.json``. Records of students not in ``students`` are removed.
    A student over ``max_files`` submission files or ``max_bytes`` bytes, or in ``refused``
    (student -> reason, from the scan), gets an unusable record with the reason, unread.

    A problem that varies per student needs the course ``secret``: each student is graded in their
    own version (see :mod:`robograde.variants`), whose digest is part of their fingerprint, and
    their record says which version it was (:func:`grade_student` says which id it is drawn from).
    References are derived once per problem; each version's is specialised from it
    (:meth:`ProblemReference.specialise`). ``unversioned``: why no student's version can be drawn
    (the autograder does not know the submitter): the varied problems are then not graded.
    """
    for problem in problems.values():
        require_secret(problem, secret)
    start = time.monotonic()
    out = Path(out)
    records = out / "records"
    records.mkdir(parents=True, exist_ok=True)
    for folder in (out, records, out / "feedback"):
        clean_leftovers(folder)
    key = signing_key()
    warnings = [key.warning] if key.warning else []
    settings_key = f"time {time_limit} memory {memory_mb} symbolic {symbolic_budget} files {max_files} bytes {max_bytes}"
    settings_key += " reveal" if reveal else ""  # the feedback differs: a reveal run regrades (and back)
    hashes = {pid: p.digest for pid, p in problems.items()}
    plan = []
    versions: dict[str, dict[str, dict]] = {}
    for student, files in students:
        others = tuple(sorted({a for a in (aliases or {}).get(student, ()) if a != student}))
        try:
            versions[student] = {} if unversioned is not None else variant_infos(problems, student, secret)
        except RobogradeError as exc:  # a student id no version can be drawn for: graded without, each varied problem invalid
            versions[student] = {}
            refused = {**(refused or {}), student: f"no version of the varied problems for this student id: {_reason(exc)}"}
        token = "".join(f"\x00variant\x00{pid}\x00{v['sha256']}" for pid, v in sorted(versions[student].items()))
        token += f"\x00unversioned\x00{unversioned}" if unversioned is not None else ""
        try:
            fp, refusal = inspect_files(problems, files, settings_key + token, others, max_files=max_files, max_bytes=max_bytes,
                                        refused=(refused or {}).get(student))
        except Exception as exc:  # noqa: BLE001 - one student's files must never stop the class
            refusal = f"internal error while examining the files: {type(exc).__name__}: {exc}"
            fp = hashlib.sha256(_b(f"{code_digest()}\x00{settings_key}\x00error\x00{student}\x00{refusal}")).hexdigest()
        plan.append((student, tuple(files), others, fp, refusal))
    fingerprints = {student: fp for student, _, _, fp, _ in plan}
    write_manifest(out, fingerprints, manifest)
    removed = remove_stale_records(records, fingerprints)

    store = RecordStore(records, key, fingerprints, hashes, versions)
    kept: dict[str, dict] = {}  # every record of the run, as its file holds it

    def on_record(record: dict) -> None:
        text = store.write(record)
        kept[record["student"]] = json.loads(text)
        if progress:
            progress(1)

    def on_done(text: str) -> None:  # a worker wrote the record
        try:
            record = json.loads(text)
            kept[record["student"]] = record
        except (TypeError, ValueError, KeyError):  # not kept: the reports read the records folder instead
            pass
        if progress:
            progress(1)

    todo, reused, unusable = [], 0, []
    for student, files, others, fp, refusal in plan:
        path = record_path(records, student)
        if not fresh and os.path.lexists(path):
            previous = _read_json(path)
            if (_is_record(previous) and previous.get("fingerprint") == fp and verified(previous, key)
                    and not previous.get("retry")):  # crashes, timeouts and links met mid-run are graded again
                reused += 1
                kept[student] = previous
                if progress:
                    progress(1)
                continue
        if refusal is not None:
            unusable.append((student, files, refusal))
        else:
            todo.append((student, files, others))
    for student, files, refusal in unusable:  # decided here, nothing to grade
        on_record(_failed_record(student, files, problems, "invalid", refusal, render))

    cache = ReferenceCache(cache_dir, key)
    references, from_cache = {}, 0
    for pid, problem in problems.items():
        references[pid], hit = cache.reference(problem)
        from_cache += hit
        for q in problem.questions:
            _prepare(references[pid].question(q.id))
    warnings += [w for w in cache.warnings if w not in warnings]

    settings = _Settings(time_limit, memory_mb * 1024 * 1024 if memory_mb else None, symbolic_budget, render, secret, store,
                         unversioned, reveal)
    if todo:
        workers = min(jobs or os.cpu_count() or 1, len(todo))
        _Pool(workers, problems, references, settings).run(todo, on_record, problems, on_done)
    else:
        store.sync()
    return ClassRun(len(todo) + len(unusable), reused, from_cache, time.monotonic() - start, records, removed, tuple(warnings),
                    kept)

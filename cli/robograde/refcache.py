"""The reference cache: exact reference answers on disk, signed with the user's key.

Shared by ``robograde grade`` and ``robograde check`` (the per-user cache folder by default).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

import sympy as sp

from . import __version__
from .compare import REFERENCE_BUDGET, ProblemReference
from .confirm import remember_proofs
from .engine import reference as reference_answer
from .engine.answers import QuestionError
from .limits import expanded_terms, time_budget
from .memo import SignedStore
from .proofs import ProofStore
from .serial import SerialError, dump_exprs, load_exprs
from .signing import (
    _MAX_JSON_BYTES,
    PRIVATE_FILE,
    SigningKey,
    Unreadable,
    _canonical,
    clean_leftovers,
    code_digest,
    private_folder,
    read_regular,
    safe_name,
    signing_key,
    write_atomic,
)
from .spec import ProblemSpec

__all__ = ["ReferenceCache"]


class ReferenceCache:
    """Exact reference answers on disk, one JSON file per problem content and robograde code.

    Entries are private files (0600) in a private folder (0700: a folder of the user's that
    others can read is made so, with a note in ``warnings``), as they are answer keys. The cache
    is bounded (:func:`trim`): at most :data:`MAX_PER_PROBLEM` entries per problem id and
    :data:`MAX_ENTRIES` in all, the oldest removed first.

    An entry's name is a hash of robograde's code (:func:`code_digest`) and the problem file's
    content, and the entry is signed with the user's key (:func:`signing_key`, kept outside the
    cache folder): an entry anyone else wrote (an all-zero "reference" that would give an
    all-zero submission full marks), an entry of other code or another problem, a damaged
    entry, a link or a special file are all a miss, and the reference is derived again. A cache
    folder that other users can write to, or that is not the user's, is not used at all
    (``warnings`` says so); nor is any cache when the key cannot be kept.

    An entry holds the answers in :mod:`robograde.serial`'s compact form (each distinct
    subexpression once), read back node for node: the same expressions as derived, read in
    milliseconds where a 6-DOF arm takes seconds to derive. The references it returns keep their
    costly proof outcomes in the same folder (:attr:`proofs`, :mod:`robograde.proofs`).
    """

    def __init__(self, folder: str | os.PathLike | None, key: SigningKey | None = None):
        self.key = key or signing_key()
        self.warnings: list[str] = []
        self.folder = Path(folder) if folder else None
        if self.folder is not None:
            if not self.key.persistent:
                self.warnings.append(self.key.warning or "no signing key; the reference cache is not used")
                self.folder = None
            else:
                problem, note = private_folder(self.folder)
                if note:
                    self.warnings.append(note)
                if problem:
                    self.warnings.append(f"the reference cache folder {self.folder} {problem}; it is not used "
                                         "(references are derived again; give --cache a folder of your own)")
                    self.folder = None
        if self.folder is not None:
            clean_leftovers(self.folder)
        #: the decisions about the references' entries, kept in the same folder (robograde.proofs)
        self.proofs = ProofStore(SignedStore(self.folder, self.key)) if self.folder is not None else None

    def _path(self, problem: ProblemSpec) -> Path | None:
        if self.folder is None:
            return None
        return self.folder / f"{safe_name(problem.id)}-{self._key(problem)[:32]}.json"

    @staticmethod
    def _key(problem: ProblemSpec) -> str:
        return hashlib.sha256(f"{code_digest()}\x00{problem.digest}".encode()).hexdigest()

    def _read(self, path: Path, problem: ProblemSpec) -> dict | None:
        """The entry's exact answers, or None (a miss) unless it is ours, intact and for this problem and code."""
        try:
            data = json.loads(read_regular(path, _MAX_JSON_BYTES, owned=True).decode("utf-8"))
        except (Unreadable, ValueError):
            return None
        if not (
            isinstance(data, dict) and self.key.verify(_canonical(data), data.get("signature"))
            and data.get("key") == self._key(problem) and data.get("problem") == problem.id
            and data.get("format") == FORMAT and isinstance(data.get("answers"), dict)
        ):
            return None
        try:
            exact = _load_answers(data["answers"], data.get("nodes"), problem.robot.symbols())
        except (SerialError, TypeError, KeyError, ValueError):
            return None
        if set(exact) != {q.id for q in problem.questions}:
            return None
        return exact

    def reference(self, problem: ProblemSpec) -> tuple[ProblemReference, bool]:
        """The problem's reference (from the cache when present) and whether it came from the cache."""
        path = self._path(problem)
        if path is not None:
            exact = self._read(path, problem)
            if exact is not None:
                return self._remembering(ProblemReference(problem, exact=exact)), True
        exact = {}
        for q in problem.questions:
            with time_budget(REFERENCE_BUDGET, f"deriving the reference answer to {problem.id}:{q.id}"):
                try:
                    exact[q.id] = reference_answer(problem.robot, q)
                except QuestionError as exc:  # a question undefined for its robot: the problem file's error
                    raise exc.located(problem.source) from None
        if path is not None:
            try:
                nodes, answers = _dump_answers(exact, problem.robot.symbols())
            except SerialError as exc:
                self.warnings.append(f"the reference of {problem.id} is not cached: {exc}")
                return self._remembering(ProblemReference(problem, exact=exact)), False
            entry = {"problem": problem.id, "problem_sha256": problem.digest, "key": self._key(problem),
                     "version": __version__, "format": FORMAT, "nodes": nodes, "answers": answers}
            entry["signature"] = self.key.sign(_canonical(entry))
            try:
                write_atomic(path, json.dumps(entry, separators=(",", ":")), mode=PRIVATE_FILE)
            except OSError as exc:
                self.warnings.append(f"could not write the reference cache entry {path}: {exc.strerror or exc}")
            else:
                trim(self.folder, safe_name(problem.id), path.name)
        return self._remembering(ProblemReference(problem, exact=exact)), False

    def _remembering(self, reference: ProblemReference) -> ProblemReference:
        """``reference``, its decisions kept in this cache's proof store (:func:`robograde.confirm.remember_proofs`)."""
        if self.proofs is not None:
            remember_proofs(reference, self.proofs)
        return reference


#: Reference entries kept per problem id (older versions of the problem or of robograde's code
#: are never read again) and in the whole folder; beyond either, the oldest are removed.
MAX_PER_PROBLEM = 8
MAX_ENTRIES = 256

#: The name of a reference entry: the problem id's safe name, '-', 32 hex digits of its key.
_ENTRY = re.compile(r"^(?P<problem>.+)-[0-9a-f]{32}\.json$")


def trim(folder: Path, problem: str, keep: str | None = None) -> list[str]:
    """Remove reference entries of ``folder`` beyond the bounds; returns the names removed.

    Entries of the problem whose safe name is ``problem`` beyond :data:`MAX_PER_PROBLEM`, then
    any beyond :data:`MAX_ENTRIES`, go oldest first: by modification time, then by name, so the
    choice is the same on every run. ``keep`` (the entry just written) is never removed. Only
    regular files named like entries are touched (the proofs and checks subfolders are bounded
    by :class:`~robograde.memo.SignedStore`); another process removing one first is harmless.
    """
    try:
        found = []
        for e in os.scandir(folder):
            m = _ENTRY.match(e.name)
            if m and e.is_file(follow_symlinks=False):
                found.append((e.stat(follow_symlinks=False).st_mtime_ns, e.name, m.group("problem")))
    except OSError:
        return []
    found.sort()
    doomed = [name for name in _oldest([f for f in found if f[2] == problem], MAX_PER_PROBLEM, keep)]
    rest = [f for f in found if f[1] not in doomed]
    doomed += _oldest(rest, MAX_ENTRIES, keep)
    removed = []
    for name in doomed:
        try:
            os.unlink(folder / name)
            removed.append(name)
        except OSError:
            pass
    return removed


def _oldest(entries: list, bound: int, keep: str | None) -> list[str]:
    """The names of the oldest of ``entries`` (sorted oldest first) beyond ``bound``, never ``keep``."""
    excess = len(entries) - bound
    names = [name for _, name, _ in entries if name != keep]
    return names[:max(excess, 0)]


#: The layout of a cache entry: every answer's entries as roots of one shared :mod:`robograde.serial` node list.
FORMAT = 2


def _dump_answers(exact: dict, symbols) -> tuple[list, dict]:
    """(nodes, answers): the reference matrices in the serial form, sharing subexpressions across questions."""
    flat = [e for m in exact.values() for e in m]
    nodes, roots = dump_exprs(flat, symbols)
    answers, k = {}, 0
    for qid, m in exact.items():
        n = m.shape[0] * m.shape[1]
        answers[qid] = {"shape": [m.shape[0], m.shape[1]], "roots": roots[k:k + n]}
        k += n
    return nodes, answers


def _load_answers(answers: dict, nodes, symbols) -> dict:
    """The reference matrices :func:`_dump_answers` wrote (raises SerialError, TypeError, KeyError, ValueError)."""
    if not isinstance(answers, dict):
        raise SerialError("no answers")
    qids = list(answers)
    roots = [r for qid in qids for r in answers[qid]["roots"]]
    entries = load_exprs(nodes, roots, symbols)
    exact, k = {}, 0
    for qid in qids:
        rows, cols = answers[qid]["shape"]
        if not (type(rows) is int and type(cols) is int and rows * cols == len(answers[qid]["roots"])):
            raise SerialError("bad shape")
        exact[qid] = sp.ImmutableMatrix(rows, cols, entries[k:k + rows * cols])
        k += rows * cols
    return exact


#: A reference entry's normal form is computed before the workers fork when the entry has at most
#: this many operations and its expansion at most this many terms (:func:`robograde.limits.expanded_terms`).
PREPARE_OPS = 500
PREPARE_TERMS = 2_000


def _prepare(qref) -> None:
    """Compute before the workers fork what every worker would otherwise compute for itself:
    the likely-mistake alternatives and the normal forms of small reference entries.

    Which entries count as small is decided by their size (:data:`PREPARE_OPS`,
    :data:`PREPARE_TERMS`), never by the clock, so the same reference is prepared alike everywhere."""
    qref.alternatives  # noqa: B018 (a cached property)
    for r in range(qref.shape[0]):
        for c in range(qref.shape[1]):
            entry = qref.exact[r, c]
            if sp.count_ops(entry) <= PREPARE_OPS and expanded_terms(entry, PREPARE_TERMS) <= PREPARE_TERMS:
                try:
                    qref.normal(r, c)
                except sp.PolynomialError:
                    pass

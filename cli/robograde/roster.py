"""Who handed in what: the files of a class folder, LMS download names, and the roster (``--roster``).

:func:`scan_class` walks the ``--submissions`` folder and accounts for every file in it. Each file
is either a submission file of one student (``.yaml`` or ``.yml`` in any letter case, ``.json``)
or is listed with the reason it is not graded: hidden, operating-system metadata (``__MACOSX/``,
``.DS_Store``, ``Thumbs.db``, ``desktop.ini``), another extension, an earlier LMS resubmission
superseded by a later one, or (with a roster) a name that matches no student. Nothing here reads
a submission; :mod:`robograde.batch` grades the files this module hands it.

A student is named by their folder or their file's name; with a roster, by the roster id that
the folder or file name matches (the id, a login, an e-mail address or a name). LMS download
names are recognised:

- Canvas: ``login_userid_attemptid_original[-N].ext`` (``login_LATE_userid_...`` for late work).
  Of several files with the same original name, the latest resubmission is graded: the highest
  attempt (attachment) id, then the highest ``-N`` suffix (Canvas adds ``-1``, ``-2`` to a
  re-uploaded name). Files ``hw5-1``, ``hw5-2`` without a plain ``hw5`` are parts of one
  submission, not resubmissions.
- Moodle: ``Full Name_participantid_assignsubmission_file_original.ext``, or a folder
  ``Full Name_participantid_assignsubmission_file`` ("download submissions in folders").

Nothing a student can put in the folder makes the scan read outside it or name a file after
someone else: symbolic links (to files or folders) are listed, never followed; FIFOs, sockets and
devices are listed, never opened; a file name that is not valid UTF-8 is shown escaped (the byte
0xFF as ``\\xff``) and a student id is in NFC form; two top-level entries that name one student
are never merged (:func:`_resolve`), and ids that only look alike are reported
(:func:`lookalike_ids`).

This module imports nothing from the grading layers; it only lists and names files (it never
reads a submission; :func:`os.scandir` entries are ``lstat``-ed, not followed).
"""

from __future__ import annotations

import csv
import io
import os
import re
import stat
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

from .errors import SubmissionError

__all__ = [
    "SUBMISSION_SUFFIXES",
    "ClassScan",
    "LmsName",
    "Roster",
    "RosterEntry",
    "SubmissionFile",
    "discover_students",
    "lms_name",
    "lookalike_ids",
    "read_roster",
    "roster_text",
    "scan_class",
    "shown",
    "skeleton",
]

#: Extensions of submission files (compared in lower case).
SUBMISSION_SUFFIXES = (".yaml", ".yml", ".json")

_METADATA_DIRS = {"__macosx"}
_METADATA_FILES = {".ds_store", "thumbs.db", "ehthumbs.db", "desktop.ini", ".localized", "icon\r"}

_CANVAS = re.compile(r"^(?P<login>.+?)_(?:(?P<late>LATE)_)?(?P<user>\d+)_(?P<attempt>\d+)_(?P<original>.+)$")
_MOODLE = re.compile(r"^(?P<name>.+?)_(?P<participant>\d+)_assignsubmission_(?P<plugin>[A-Za-z0-9]+)(?:_(?P<original>.*))?$")
_RESUBMISSION = re.compile(r"^(?P<base>.+)-(?P<n>\d+)$")

#: Folders below a student's folder that are read; anything deeper is listed, not read.
MAX_DEPTH = 16

#: Characters never kept as they are in a name: C0 and C1 controls, DEL, lone surrogates,
#: U+FFFE/U+FFFF, the bidirectional controls and the Unicode line separators.
_UNSHOWN = re.compile("[\x00-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff\u202a-\u202e\u2066-\u2069\u2028\u2029]")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _shown_char(match: re.Match) -> str:
    ch = match.group()
    code = ord(ch)
    if 0xDC80 <= code <= 0xDCFF:  # a byte that is not UTF-8, as os.fsdecode keeps it (surrogateescape)
        return f"\\x{code - 0xDC00:02x}"
    if ch in _NAMED:
        return _NAMED[ch]
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def shown(name: str) -> str:
    """A file or folder name as every output shows it: valid text, one line, nothing hidden.

    A byte that is not UTF-8 (``answers\\xff.yaml`` from a zip or an LMS export) is shown as
    ``\\xff``; control, bidirectional and separator characters are escaped the same way
    (``\\n``, ``\\u202e``). Names that need none of this are returned unchanged.
    """
    return _UNSHOWN.sub(_shown_char, name)


def _nfc(text: str) -> str:
    return unicodedata.normalize("NFC", text)


#: Letters of other scripts that look like Latin ones in most fonts (after NFKC and casefold).
_CONFUSABLES = str.maketrans({
    # Cyrillic
    "а": "a", "в": "b", "е": "e", "ё": "e", "г": "r", "һ": "h", "і": "i", "ї": "i", "ј": "j", "к": "k", "ӏ": "l",
    "м": "m", "н": "h", "о": "o", "р": "p", "ԛ": "q", "ѕ": "s", "т": "t", "у": "y", "ү": "y", "х": "x",
    "ԝ": "w", "ь": "b", "ѵ": "v", "с": "c", "ԁ": "d", "ɡ": "g", "ı": "i",
    # Greek
    "α": "a", "β": "b", "ε": "e", "η": "n", "ι": "i", "κ": "k", "ν": "v", "ο": "o", "ρ": "p", "τ": "t",
    "υ": "u", "χ": "x", "γ": "y", "ω": "w", "ϲ": "c", "ϳ": "j",
})


def skeleton(student: str) -> str:
    """What a student id looks like: NFKC, letter case folded, common Cyrillic and Greek
    look-alikes of Latin letters mapped to them, and only letters and digits kept
    (``Carol Smith``, ``carol_smith`` and ``cаrol-smith`` with a Cyrillic ``а`` look alike)."""
    text = unicodedata.normalize("NFKC", student).casefold().translate(_CONFUSABLES)
    return "".join(ch for ch in text if ch.isalnum())


def lookalike_ids(students: Iterable[str]) -> list[list[str]]:
    """Groups of two or more different student ids with one :func:`skeleton` (sorted): ids a
    reader of the gradebook could take for one another. Reported, never merged."""
    groups: dict[str, set[str]] = {}
    for s in students:
        key = skeleton(s)
        if key:
            groups.setdefault(key, set()).add(s)
    return sorted(sorted(g) for g in groups.values() if len(g) > 1)


@dataclass(frozen=True)
class SubmissionFile:
    """A submission file: where it is (``path``) and how every output names it (``name``, its path
    inside the submissions folder with ``/`` separators, so outputs do not depend on where the
    class folder is)."""

    path: str
    name: str

    def __fspath__(self) -> str:
        return self.path

    def __str__(self) -> str:
        return self.path


def file_name(f) -> str:
    """How outputs name a submission file: a :class:`SubmissionFile`'s name, else the base name."""
    return f.name if isinstance(f, SubmissionFile) else os.path.basename(os.fspath(f))


# --------------------------------------------------------------------------- LMS download names


@dataclass(frozen=True)
class LmsName:
    """What a top-level file or folder name says about its student.

    ``keys`` may identify the student in a roster (most specific first); ``default`` is the
    student id without a roster; ``person`` tells two LMS users apart who share a ``default``;
    ``group`` and ``version`` order resubmissions of one original file (the highest version wins).
    """

    kind: str  # "plain" | "canvas" | "moodle"
    keys: tuple[str, ...]
    default: str
    person: str | None = None
    group: str | None = None
    version: tuple[int, int] = (0, 0)


def _stem(name: str) -> str:
    stem, _ = os.path.splitext(name)
    return stem or name


def lms_name(name: str, *, is_file: bool) -> LmsName:
    """Read a top-level name (as :func:`shown`): a Moodle or Canvas download name, or a plain
    student id; ids and keys are in NFC form (a macOS zip's decomposed ``josé`` is ``josé``)."""
    name = _nfc(name)
    m = _MOODLE.match(name)
    if m:
        full = " ".join(m["name"].split())
        return LmsName("moodle", (full,), full, person=f"moodle:{m['participant']}")
    m = _CANVAS.match(name) if is_file else None
    if m:
        original = m["original"]
        stem, suffix = os.path.splitext(original)
        n = 0
        r = _RESUBMISSION.match(stem)
        if r:
            stem, n = r["base"], int(r["n"])
        return LmsName(
            "canvas", (m["user"], m["login"]), m["login"], person=f"canvas:{m['user']}",
            group=stem + suffix.casefold(), version=(int(m["attempt"]), n),
        )
    plain = _stem(name) if is_file else name
    return LmsName("plain", (plain,), plain)


# --------------------------------------------------------------------------- the roster


def _norm(text: str) -> str:
    return " ".join(_nfc(text).casefold().split())


def _squash(text: str) -> str:
    return "".join(ch for ch in _nfc(text).casefold() if ch.isalnum())


@dataclass(frozen=True)
class RosterEntry:
    """One student of the roster: the id used in every output, and every name that identifies them."""

    id: str
    name: str = ""
    login: str = ""
    keys: tuple[str, ...] = ()


@dataclass(frozen=True)
class Roster:
    """The students of a course, read from a roster CSV (:func:`read_roster`)."""

    source: str
    format: str  # "canvas" | "moodle" | "robograde"
    entries: tuple[RosterEntry, ...]
    _index: dict = field(default_factory=dict, compare=False, repr=False)
    _squashed: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        for e in self.entries:
            for key in e.keys:
                self._index.setdefault(_norm(key), set()).add(e.id)
                if _squash(key):
                    self._squashed.setdefault(_squash(key), set()).add(e.id)

    def match(self, keys: Sequence[str]) -> tuple[str | None, str]:
        """(roster id, "") for the student ``keys`` name, or (None, why not)."""
        for table, how in ((self._index, _norm), (self._squashed, _squash)):
            for key in keys:
                ids = table.get(how(key)) if how(key) else None
                if ids and len(ids) == 1:
                    return next(iter(ids)), ""
                if ids:
                    return None, f"{key!r} matches several roster entries ({', '.join(sorted(ids))})"
        return None, f"matches no entry of the roster {os.path.basename(self.source)} (by id, login, e-mail or name)"


def _email_local(email: str) -> str:
    return email.split("@", 1)[0] if "@" in email else ""


def _keys(*values: str) -> tuple[str, ...]:
    out: list[str] = []
    for v in values:
        v = v.strip()
        if v and v not in out:
            out.append(v)
    return tuple(out)


def roster_text(raw: bytes, source: str) -> str:
    """A roster file's text: UTF-16 when it starts with a UTF-16 byte-order mark (Blackboard's
    default Grade Center download, tab-separated), else UTF-8 (a byte-order mark allowed)."""
    try:
        if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
            return raw.decode("utf-16")
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise SubmissionError.at(source, (), f"the roster is neither UTF-8 nor UTF-16 text (byte {exc.start}); "
                                 "export or save it as CSV (UTF-8)") from None


def read_roster(path: str | os.PathLike) -> Roster:
    """Read a roster CSV: a Canvas gradebook export, a Moodle export, or robograde's own columns.

    - Canvas: ``Student`` ("Last, First"), ``ID`` (Canvas user id), ``SIS User ID``, ``SIS Login
      ID``, ``Section``; a "Points Possible" row is skipped. The id is the SIS User ID, or the
      Canvas ID when it has none.
    - Moodle: ``First name``, ``Last name``, ``ID number``, ``Email address``, ``Username``
      (optional). The id is the ID number, else the username, else the e-mail address.
    - robograde: ``id`` and at least one of ``name``, ``login``; ``email`` optional.

    Column names are matched ignoring letter case and surrounding spaces.
    """
    source = os.fspath(path)
    try:
        raw = Path(source).read_bytes()
    except OSError as exc:
        raise SubmissionError.at(source, (), f"cannot read the roster: {exc.strerror or exc}") from None
    text = roster_text(raw, source)
    first = text.splitlines()[0] if text.strip() else ""
    delimiter = max(",;\t", key=first.count)
    rows = [r for r in csv.reader(io.StringIO(text), delimiter=delimiter)]
    if not rows:
        raise SubmissionError.at(source, (), "the roster is empty")
    header = {h.strip().casefold(): i for i, h in enumerate(rows[0])}

    def cell(row: list[str], *names: str) -> str:
        for n in names:
            i = header.get(n)
            if i is not None and i < len(row) and row[i].strip():
                return row[i].strip()
        return ""

    if "student" in header and "id" in header:  # a TA's Canvas export may lack the SIS columns
        fmt = "canvas"
    elif "first name" in header and "last name" in header:
        fmt = "moodle"
    elif "id" in header and ("name" in header or "login" in header):
        fmt = "robograde"
    else:
        raise SubmissionError.at(
            source, (), f"unrecognised roster columns ({', '.join(h.strip() for h in rows[0])}); expected a Canvas gradebook "
            "export (Student, ID, SIS User ID, SIS Login ID, Section), a Moodle export (First name, Last name, ID number, "
            "Email address), or the columns id and name or login",
        )
    entries: list[RosterEntry] = []
    rows_of: dict[str, int] = {}
    for n, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if fmt == "canvas":
            name = cell(row, "student")
            if _norm(name) in ("points possible", "muted"):
                continue
            canvas_id, sis, login = cell(row, "id"), cell(row, "sis user id"), cell(row, "sis login id")
            sid = sis or canvas_id
            last, _, given = name.partition(",")
            first_last = f"{given.strip()} {last.strip()}".strip() if given else ""
            entry = RosterEntry(sid, name, login, _keys(sid, canvas_id, sis, login, _email_local(login), name, first_last))
        elif fmt == "moodle":
            given, last = cell(row, "first name"), cell(row, "last name")
            number, email, username = cell(row, "id number"), cell(row, "email address", "email"), cell(row, "username")
            sid = number or username or email
            name = f"{given} {last}".strip()
            login = username or _email_local(email)
            entry = RosterEntry(sid, name, login, _keys(sid, number, username, email, _email_local(email), name, f"{last} {given}", f"{last}, {given}"))
        else:
            sid, name, login, email = cell(row, "id"), cell(row, "name"), cell(row, "login"), cell(row, "email")
            entry = RosterEntry(sid, name, login, _keys(sid, login, email, _email_local(email), name))
        entry = RosterEntry(_nfc(entry.id), entry.name, entry.login, entry.keys)
        if not entry.id:
            raise SubmissionError.at(source, (), f"row {n}: no student id ({'SIS User ID or ID' if fmt == 'canvas' else 'ID number, Username or Email address' if fmt == 'moodle' else 'id'})")
        if entry.id in rows_of:
            raise SubmissionError.at(source, (), f"row {n}: student id {entry.id!r} is also on row {rows_of[entry.id]}")
        rows_of[entry.id] = n
        entries.append(entry)
    if not entries:
        raise SubmissionError.at(source, (), "the roster lists no students")
    return Roster(source, fmt, tuple(entries))


# --------------------------------------------------------------------------- the class folder


@dataclass(frozen=True)
class ClassScan:
    """Every file of a class folder accounted for.

    ``students``: (student id, submission files) sorted by id, roster students without files
    included; ``aliases``: the names each student's folder, files or roster entry go by;
    ``not_graded``: one entry per file (or skipped folder, with ``files``, its file count) that
    is not graded, with ``file``, ``student`` (or None) and ``reason``; ``refused``: students
    whose work cannot be told apart from someone else's (two top-level entries name them), with
    the reason: they get an unusable record, none of their files is read.
    """

    root: str
    students: tuple[tuple[str, tuple[SubmissionFile, ...]], ...]
    aliases: dict
    not_graded: tuple[dict, ...]
    refused: dict = field(default_factory=dict)

    def not_graded_for(self, students: Iterable[str]) -> list[dict]:
        """The entries of these students and those of no student (what a shard reports)."""
        wanted = set(students)
        return [e for e in self.not_graded if e["student"] is None or e["student"] in wanted]


def _junk(name: str, is_dir: bool) -> str | None:
    low = name.casefold()
    if is_dir and low in _METADATA_DIRS:
        return "operating-system metadata (a macOS archive's __MACOSX folder)"
    if not is_dir and (low in _METADATA_FILES or name.startswith("._")):
        return "operating-system metadata"
    if name.startswith("."):
        return "hidden folder" if is_dir else "hidden file"
    return None


def _not_submission(name: str) -> str | None:
    suffix = os.path.splitext(name)[1]
    if suffix.casefold() in SUBMISSION_SUFFIXES:
        return None
    what = f"a {suffix} file" if suffix else "a file without an extension"
    return f"not a submission file ({what}; robograde reads .yaml, .yml and .json)"


#: Why a symbolic link is not graded (files and folders alike).
LINK_REASON = ("a symbolic link, not followed (robograde grades only regular files inside the class folder, "
               "so that no file is graded as someone else's or read from elsewhere; submit the file itself)")


def special_reason(mode: int) -> str:
    """Why an entry that is neither a regular file, a folder nor a link is not graded."""
    what = ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "an unknown kind of file")
    return f"not a regular file ({what}; not opened)"


def _count_files(path: str) -> int:
    """How many entries other than folders lie under ``path`` (links not followed, no recursion)."""
    count, stack = 0, [path]
    while stack:
        try:
            with os.scandir(stack.pop()) as it:
                for e in it:
                    try:
                        is_dir = e.is_dir(follow_symlinks=False)
                    except OSError:
                        is_dir = False
                    if is_dir:
                        stack.append(e.path)
                    else:
                        count += 1
        except OSError:
            continue
    return count


def _join(rel: str, name: str) -> str:
    return f"{rel}/{name}" if rel else name


def _entries(folder: str, rel: str, skipped: list[dict]) -> list[tuple[os.DirEntry, os.stat_result | None]]:
    """The entries of a folder, sorted by name, each with its ``lstat`` (None when it failed)."""
    try:
        with os.scandir(folder) as it:
            entries = sorted(it, key=lambda e: e.name)
    except OSError as exc:
        skipped.append({"file": (rel + "/") if rel else ".", "reason": f"unreadable folder: {exc.strerror or exc}"})
        return []
    out = []
    for e in entries:
        try:
            out.append((e, e.stat(follow_symlinks=False)))
        except OSError as exc:
            skipped.append({"file": _join(rel, shown(e.name)), "reason": f"cannot be examined: {exc.strerror or exc}"})
    return out


_OWN_OUTPUT = "robograde's own output or cache folder (not read)"


def _own(entry: os.DirEntry, exclude: frozenset[str]) -> bool:
    return bool(exclude) and os.path.realpath(entry.path) in exclude


def _walk(folder: str, rel: str, exclude: frozenset[str] = frozenset(), depth: int = 0) -> tuple[list[SubmissionFile], list[dict]]:
    """The submission files under ``folder`` (named ``rel/...``) and the entries not graded."""
    files: list[SubmissionFile] = []
    skipped: list[dict] = []
    for entry, st in _entries(folder, rel, skipped):
        name = _join(rel, shown(entry.name))
        mode = st.st_mode
        is_dir = stat.S_ISDIR(mode)
        junk = _junk(entry.name, is_dir)
        if is_dir and _own(entry, exclude):
            skipped.append({"file": name + "/", "reason": _OWN_OUTPUT})
        elif junk:
            skipped.append({"file": name + "/" if is_dir else name, "reason": junk, **({"files": _count_files(entry.path)} if is_dir else {})})
        elif stat.S_ISLNK(mode):
            skipped.append({"file": name, "reason": LINK_REASON})
        elif is_dir and depth >= MAX_DEPTH:
            skipped.append({"file": name + "/", "reason": f"nested more than {MAX_DEPTH} folders deep (not read)",
                            "files": _count_files(entry.path)})
        elif is_dir:
            sub_files, sub_skipped = _walk(entry.path, name, exclude, depth + 1)
            files += sub_files
            skipped += sub_skipped
        elif stat.S_ISREG(mode):
            reason = _not_submission(entry.name)
            if reason:
                skipped.append({"file": name, "reason": reason})
            else:
                files.append(SubmissionFile(entry.path, name))
        else:
            skipped.append({"file": name, "reason": special_reason(mode)})
    return files, skipped


@dataclass
class _Unit:
    """A top-level folder or submission file: the student it names and what it holds."""

    name: str  # as listed ('ada/' for a folder)
    ident: LmsName
    files: list[SubmissionFile]
    skipped: list[dict]
    is_dir: bool
    student: str | None = None
    raw: str = ""  # the name on disk, NFC-normalised (to tell names apart that look identical)


def scan_class(
    folder: str | os.PathLike, *, roster: Roster | None = None, student: str | None = None, exclude: Iterable[str | os.PathLike] = ()
) -> ClassScan:
    """Account for every file under ``folder`` (see the module docstring).

    With ``student``, the whole folder is that one student's work (a student's own repository).
    Folders in ``exclude`` (robograde's output and cache, when they are inside) are listed, not read.
    """
    root = os.fspath(folder)
    if not os.path.isdir(root):
        raise SubmissionError.at(root, (), "not a folder of submissions")
    # every path handed on is below the resolved root, so that a path with a link in any of its
    # components (a folder swapped for a link during the run) can be refused when it is read
    root = os.path.realpath(root)
    own = frozenset(os.path.realpath(os.fspath(e)) for e in exclude if e)
    if student is not None:
        files, skipped = _walk(root, "", own)
        for e in skipped:
            e["student"] = student
        return ClassScan(root, ((student, tuple(files)),), {student: (student,)}, tuple(_bounded(_sorted(skipped))))
    not_graded: list[dict] = []
    units: list[_Unit] = []
    others: list[tuple[LmsName, dict]] = []  # top-level entries that are not graded, for attribution
    for entry, st in _entries(root, "", not_graded):
        name = shown(entry.name)
        mode = st.st_mode
        is_dir = stat.S_ISDIR(mode)
        if is_dir:
            junk = _junk(entry.name, True)
            if _own(entry, own):
                not_graded.append({"file": name + "/", "reason": _OWN_OUTPUT})
                continue
            if junk:
                not_graded.append({"file": name + "/", "reason": junk, "files": _count_files(entry.path)})
                continue
            files, skipped = _walk(entry.path, name, own)
            units.append(_Unit(name + "/", lms_name(name, is_file=False), files, skipped, True, raw=_nfc(entry.name)))
            continue
        junk = _junk(entry.name, False)
        if junk:
            not_graded.append({"file": name, "reason": junk})
            continue
        ident = lms_name(name, is_file=True)
        if stat.S_ISLNK(mode):
            others.append((ident, {"file": name, "reason": LINK_REASON}))
        elif not stat.S_ISREG(mode):
            others.append((ident, {"file": name, "reason": special_reason(mode)}))
        elif _not_submission(entry.name):
            others.append((ident, {"file": name, "reason": _not_submission(entry.name)}))
        else:
            units.append(_Unit(name, ident, [SubmissionFile(entry.path, name)], [], False, raw=_nfc(entry.name)))

    _name_students(units, roster, not_graded)
    units, refused = _resolve(_latest(units, not_graded), not_graded)
    by_student: dict[str, list[SubmissionFile]] = {}
    aliases: dict[str, set[str]] = {}
    if roster is not None:
        for e in roster.entries:
            by_student[e.id] = []
            aliases[e.id] = set(e.keys)
    for unit in units:
        by_student.setdefault(unit.student, []).extend(unit.files)
        aliases.setdefault(unit.student, set()).update(unit.ident.keys)
        for e in unit.skipped:
            not_graded.append({**e, "student": unit.student})
    for ident, e in others:
        sid = roster.match(ident.keys)[0] if roster is not None else ident.default
        not_graded.append({**e, "student": sid if sid in by_student else None})
    students = tuple((s, tuple(sorted(by_student[s], key=lambda f: f.name))) for s in sorted(by_student))
    return ClassScan(root, students, {s: tuple(sorted(a | {s})) for s, a in aliases.items()},
                     tuple(_bounded(_sorted(not_graded))), refused)


def _name_students(units: list[_Unit], roster: Roster | None, not_graded: list[dict]) -> None:
    """Give each unit its student id (roster id, or the name's own), or list it as unmatched."""
    if roster is None:
        persons: dict[str, set[str]] = {}
        for u in units:
            if u.ident.person:
                persons.setdefault(u.ident.default, set()).add(u.ident.person)
        for u in units:
            shared = len(persons.get(u.ident.default, ())) > 1
            # two LMS users with one name are told apart by their LMS number
            u.student = f"{u.ident.default}-{u.ident.person.split(':')[1]}" if shared and u.ident.person else u.ident.default
        return
    for u in units:
        sid, why = roster.match(u.ident.keys)
        if sid is None:
            count = len(u.files) + sum(e.get("files", 1) for e in u.skipped)
            entry = {"file": u.name, "reason": why, "student": None}
            if u.is_dir:
                entry["files"] = count
            not_graded.append(entry)
        u.student = sid
    units[:] = [u for u in units if u.student is not None]


def _names(items: Sequence[str]) -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _resolve(units: list[_Unit], not_graded: list[dict]) -> tuple[list[_Unit], dict[str, str]]:
    """Make every student's identity unambiguous: never merge two top-level entries that name one student.

    The entries naming one student come from *sources*: each folder, each plain file, and each
    LMS user (all the files an LMS download names after one user id are that user's uploads, and
    are merged as usual). One source: nothing to resolve. Several, of which exactly one holds a
    folder: the folder is the student's, and each other entry is listed as not graded ("a folder
    alice/ is also named 'alice'; put the file inside it"), so a file dropped next to a student's
    folder can neither add to nor spoil their work. Otherwise (two folders, two files, ``carol
    smith/`` and ``carol_smith/`` matching one roster entry, NFC and NFD spellings of one name)
    nobody can tell which is the student's: the student is *refused* (an unusable record naming
    every entry; nothing is read) until the class folder is put right.
    """
    by_student: dict[str, list[_Unit]] = {}
    for u in units:
        by_student.setdefault(u.student, []).append(u)
    kept: list[_Unit] = []
    refused: dict[str, str] = {}
    for sid, members in by_student.items():
        sources: dict[tuple, list[_Unit]] = {}
        for u in members:
            # each top-level entry is a source of its own (two entries shown alike are still two)
            sources.setdefault(("lms", u.ident.person) if u.ident.person else ("entry", id(u)), []).append(u)
        if len(sources) == 1:
            kept += members
            continue
        with_folder = [key for key, us in sources.items() if any(u.is_dir for u in us)]
        if len(with_folder) == 1:
            owner = sources[with_folder[0]]
            folder = next(u.name for u in owner if u.is_dir)
            kept += owner
            for key, us in sources.items():
                if key == with_folder[0]:
                    continue
                for u in us:
                    not_graded.append({"file": u.name, "student": sid,
                                       "reason": f"a folder {folder} is also named {sid!r}: a file next to a student's folder is "
                                       f"not graded (put it inside {folder})"})
            continue
        names = sorted(u.name for u in members)
        if len({u.raw for u in members}) < len(members):
            note = " (the names differ only in their Unicode form)"
        elif len(set(names)) < len(names):
            note = " (names shown alike that differ on disk)"
        else:
            note = ""
        refused[sid] = (f"{_names(names)} {'both' if len(names) == 2 else 'all'} name student {sid!r}{note}; none is graded until only one of them "
                        "names this student (rename or merge them)")
        kept += members
    return kept, refused


def _latest(units: list[_Unit], not_graded: list[dict]) -> list[_Unit]:
    """Drop Canvas resubmissions superseded by a later one of the same original file (listed as such)."""
    groups: dict[tuple[str, str], list[_Unit]] = {}
    for u in units:
        if u.ident.kind == "canvas" and not u.is_dir:
            groups.setdefault((u.student, u.ident.person, u.ident.group), []).append(u)
    dropped = set()
    for members in groups.values():
        # a -N name is a resubmission of the same file only when the file itself (no -N) is there
        # too; otherwise hw5-1 and hw5-2 are two files of one submission, merged question by question
        if len(members) < 2 or not any(u.ident.version[1] == 0 for u in members):
            continue
        winner = max(members, key=lambda u: (u.ident.version, u.name))
        for u in members:
            if u is not winner:
                dropped.add(id(u))
                not_graded.append({"file": u.name, "student": u.student,
                                   "reason": f"an earlier submission, superseded by {winner.name} (the latest resubmission is graded)"})
    return [u for u in units if id(u) not in dropped]


#: At most this many files not graded are listed one by one per student (or for the top level);
#: the rest are counted in one entry, so a folder of junk cannot flood the class's outputs.
MAX_LISTED = 50


def _bounded(entries: list[dict]) -> list[dict]:
    """``entries`` (sorted) with each student's beyond MAX_LISTED folded into one counted entry."""
    seen: dict = {}
    out, extra = [], {}
    for e in entries:
        who = e.get("student")
        seen[who] = seen.get(who, 0) + 1
        if seen[who] <= MAX_LISTED:
            out.append(e)
        else:
            extra.setdefault(who, []).append(e)
    for who, rest in extra.items():
        reasons = sorted({r["reason"] for r in rest})
        shown_reasons = "; ".join(reasons[:3]) + ("; ..." if len(reasons) > 3 else "")
        out.append({"file": f"{who + '/' if who else ''}... ({len(rest):,} more)", "student": who,
                    "reason": f"{len(rest):,} more files not graded, not listed one by one ({shown_reasons})",
                    "files": len(rest)})
    return out


def _sorted(entries: list[dict]) -> list[dict]:
    out = []
    for e in entries:
        e = {"file": e["file"], "student": e.get("student"), "reason": e["reason"], **({"files": e["files"]} if "files" in e else {})}
        out.append(e)
    return sorted(out, key=lambda e: (e["file"], e["reason"]))


def discover_students(folder: str | os.PathLike) -> list[tuple[str, tuple[SubmissionFile, ...]]]:
    """(student id, submission files) for every student of a class folder, sorted by id (no roster)."""
    return list(scan_class(folder).students)

"""The gradebook in an LMS's own import format: ``robograde export``.

:meth:`LmsExport.from_output` reads a ``grade`` or ``merge`` output folder through
:func:`robograde.batch.read_run` (only the current records of the folder's last run, each signed
with this user's key: a record file copied in or edited by hand is never exported) and the
roster the LMS itself exported, and lays out one row per roster student:

- Canvas (a gradebook import): ``Student, ID, SIS User ID, SIS Login ID, Section``, then the
  assignment column; a second row ``Points Possible`` gives the assignment's maximum. The
  roster must be a Canvas gradebook export (it holds each student's Canvas ids and section).
- Moodle (a CSV grade import): the identity columns of the Moodle export that the roster has
  (``First name, Last name, ID number, Email address, Username``), then the grade column. On
  import, the teacher maps one identifier column (``ID number``, ``Email address`` or
  ``Username``) to the user field, and the grade column to the grade item.
- Blackboard (a Grade Center upload): ``Last Name, First Name, Username, Student ID``, then the
  grade column; Blackboard matches students by ``Username``, and every cell is quoted.

The cells of the columns each LMS matches rows on (:data:`KEY_COLUMNS`) are copied byte for byte
from its export; the other text cells are neutralised against formula injection.

The score is the student's total over the folder's problems (``grades.csv``'s ``total``), or over
the problems chosen with ``--problem``, out of their maximum (``max_total``). A roster student without a submission (no record, or a record
holding no submission file and no error) gets a blank cell or 0 (``missing``); a student whose
files could not be used gets the score graded. A graded student the roster
does not hold, or two graded students naming one roster student, are listed in
:attr:`LmsExport.left_out` and their scores are in no row: :mod:`robograde.commands` then exits
with status 1 after writing the file, so that a grade which would not reach the LMS is never
silent. Graded students are matched to roster entries exactly as ``grade --roster`` matches
folder names (:meth:`robograde.roster.Roster.match`: the id, a login, an e-mail address or a
name).

This module renders records; it grades nothing, and imports nothing from the command layer.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import tempfile
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .batch import read_run
from .errors import OutputError, SubmissionError
from .escape import csv_cell, printable
from .gradebook import read_layout, totals
from .roster import Roster, RosterEntry, read_roster, roster_text

__all__ = ["KEY_COLUMNS", "LMS_FORMATS", "MISSING_POLICIES", "LeftOut", "LmsExport", "write_export"]

#: The LMSs whose import format :class:`LmsExport` writes.
LMS_FORMATS = ("canvas", "moodle", "blackboard")
#: What a roster student without a submission gets: a blank cell (the default) or 0.
MISSING_POLICIES = ("blank", "zero")

_CANVAS_COLUMNS = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")
_MOODLE_COLUMNS = ("First name", "Last name", "ID number", "Email address", "Username")
_MOODLE_IDENTIFIERS = ("id number", "email address", "username")
_BLACKBOARD_COLUMNS = ("Last Name", "First Name", "Username", "Student ID")
#: The columns each LMS matches an imported row on. Their cells are copied byte for byte from the
#: LMS's own export (a ``'`` put before ``+bob`` or ``-1002`` would make the row match nobody);
#: the other text cells (names, section) are neutralised against formula injection.
KEY_COLUMNS = {"canvas": ("ID", "SIS User ID", "SIS Login ID"), "moodle": ("ID number", "Email address", "Username"),
               "blackboard": ("Username", "Student ID")}


@dataclass(frozen=True)
class LeftOut:
    """A graded student whose score is in no row of the export, and why."""

    student: str
    reason: str


@dataclass(frozen=True)
class LmsExport:
    """One assignment's scores, laid out as ``lms`` imports them (see the module docstring).

    ``rows`` are the data rows after the header (for Canvas the ``Points Possible`` row first);
    ``scored``: roster ids given a score; ``missing``: roster ids without a submission (a blank
    cell or 0); ``ungraded``: those of ``missing`` the output folder has no record of at all (a
    folder graded without this roster, or one shard of a class); ``unusable``: roster ids whose
    files could not all be used (they are scored as graded; ``summary.md`` says why).
    """

    lms: str
    assignment: str
    points_possible: float
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    scored: tuple[str, ...]
    missing: tuple[str, ...]
    ungraded: tuple[str, ...]
    unusable: tuple[str, ...]
    left_out: tuple[LeftOut, ...]
    missing_policy: str = "blank"

    @classmethod
    def from_output(cls, out: str | os.PathLike, *, lms: str, roster: str | os.PathLike, assignment: str | None = None,
                    missing: str = "blank", problems: Sequence[str] = ()) -> LmsExport:
        """The export of output folder ``out`` for ``lms``, one row per student of ``roster``; the score is
        the total over ``problems`` (problem ids of the run), or over all of the run's problems.

        Raises :class:`~robograde.errors.SubmissionError` (exit status 2) when ``out`` is not a
        finished output folder whose records verify with this user's key, or when ``roster`` is
        not an export of ``lms`` that identifies its students.
        """
        if lms not in LMS_FORMATS:
            raise ValueError(f"lms must be one of {', '.join(LMS_FORMATS)}, not {lms!r}")
        if missing not in MISSING_POLICIES:
            raise ValueError(f"missing must be one of {', '.join(MISSING_POLICIES)}, not {missing!r}")
        layout = read_layout(out)
        unknown = [p for p in problems if p not in layout]
        if unknown:
            raise SubmissionError.at(None, ("--problem",), f"{unknown[0]!r} is not a problem of this run; its problems are "
                                     f"{', '.join(layout)}")
        if problems:  # one assignment of a run that graded several: its problems only, in the run's order
            layout = {pid: qs for pid, qs in layout.items() if pid in problems}
        run = read_run(out)  # verified: only records this user's key signed
        if run.missing:
            shown = ", ".join(run.missing[:5]) + (", ..." if len(run.missing) > 5 else "")
            raise SubmissionError.at(
                str(out), ("records",),
                f"no current record signed with this user's key for {len(run.missing)} of the run's students ({shown}): "
                "the run did not finish, or its records were graded with another signing key (a CI job, another machine; "
                "set ROBOGRADE_CACHE_KEY_FILE to that key file) or changed since; run the same `robograde grade` again",
            )
        table = _RosterTable.from_file(roster)
        _require_columns(table, lms)
        name = assignment if assignment is not None else " + ".join(layout)
        if not name.strip():
            raise SubmissionError.at(None, ("--assignment",), "expected the assignment's column name, got an empty one")
        records = [run.records[s] for s in sorted(run.records)]
        _, max_total = totals(records[0], layout) if records else (0.0, sum(q["points"] for qs in layout.values() for q in qs))

        matched: dict[str, list[dict]] = {}
        left_out: list[LeftOut] = []
        for r in records:
            sid, why = table.roster.match([r["student"]])
            if sid is None:
                left_out.append(LeftOut(r["student"], f"not on the roster: {why}"))
            else:
                matched.setdefault(sid, []).append(r)
        for sid, rs in matched.items():
            if len(rs) > 1:
                names = ", ".join(repr(r["student"]) for r in rs)
                left_out += [LeftOut(r["student"], f"{names} all match roster student {sid!r}; none is exported (which is theirs?)")
                             for r in rs]

        rows: list[tuple[str, ...]] = []
        if lms == "canvas":
            rows.append(("Points Possible", "", "", "", "", _number(max_total)))
        scored, blank, ungraded, unusable = [], [], [], []
        for entry in table.roster.entries:
            rs = matched.get(entry.id, [])
            if len(rs) == 1 and (rs[0]["files"] or rs[0]["errors"]):  # handed something in, usable or not
                cell = _number(totals(rs[0], layout)[0])
                scored.append(entry.id)
                if rs[0]["errors"]:
                    unusable.append(entry.id)
            elif len(rs) > 1:
                cell = ""  # which record is theirs is unknown: never a guessed score
            else:
                cell = "0" if missing == "zero" else ""
                blank.append(entry.id)
                if not rs:
                    ungraded.append(entry.id)
            rows.append((*_identity(lms, table, entry), cell))
        header = {"canvas": _CANVAS_COLUMNS, "moodle": _moodle_columns(table), "blackboard": _BLACKBOARD_COLUMNS}[lms]
        return cls(lms, name, max_total, (*header, name), tuple(rows), tuple(scored), tuple(blank), tuple(ungraded),
                   tuple(unusable), tuple(sorted(left_out, key=lambda e: e.student)), missing)

    def csv_text(self) -> str:
        """The CSV file: UTF-8 (no byte-order mark), CRLF line ends (RFC 4180), the LMS's key cells
        (:data:`KEY_COLUMNS`) byte for byte as its export gave them, other text cells neutralised
        against formula injection (:func:`~robograde.escape.csv_cell`), score cells as plain
        decimals; for Blackboard every cell quoted, as its upload expects."""
        buffer = io.StringIO()
        quoting = csv.QUOTE_ALL if self.lms == "blackboard" else csv.QUOTE_MINIMAL
        writer = csv.writer(buffer, quoting=quoting, lineterminator="\r\n")
        writer.writerow([csv_cell(h) for h in self.header])
        keys = [h in KEY_COLUMNS[self.lms] for h in self.header[:-1]]
        for row in self.rows:
            writer.writerow([c if key else csv_cell(c) for c, key in zip(row[:-1], keys)] + [row[-1]])
        return buffer.getvalue()

    def formula_keys(self) -> tuple[tuple[str, str], ...]:
        """(column, cell) of every key cell starting with ``=``: a spreadsheet would take it for a
        formula. It is copied as the LMS exported it all the same (the LMS matches on exactly that
        text, and its own export held it): the file is for the LMS's import, not for a spreadsheet."""
        keys = [(i, h) for i, h in enumerate(self.header[:-1]) if h in KEY_COLUMNS[self.lms]]
        return tuple((h, row[i]) for row in self.rows for i, h in keys if row[i].lstrip(" ").startswith("="))

    def notes(self) -> list[str]:
        """What the user should know (for stderr): students left out, missing, unusable."""
        out = [f"left out: {printable(e.student)}: {printable(e.reason)}" for e in self.left_out]
        formulas = self.formula_keys()
        if formulas:
            shown = ", ".join(f"{column} {printable(cell)!r}" for column, cell in formulas[:5]) + (", ..." if len(formulas) > 5 else "")
            verb = "starts" if len(formulas) == 1 else "start"
            out.append(f"{_plural(len(formulas), 'key cell')} of the roster {verb} with '=' ({shown}): copied as the LMS exported "
                       "it, since it matches rows on it; import the file into the LMS, do not open it in a spreadsheet")
        if self.missing:
            what = "0" if self.missing_policy == "zero" else "a blank cell"
            verb = "gets" if len(self.missing) == 1 else "get"
            out.append(f"{_plural(len(self.missing), 'roster student')} without a submission {verb} {what}: "
                       f"{', '.join(printable(s) for s in self.missing[:20])}{', ...' if len(self.missing) > 20 else ''}")
        if self.ungraded:
            out.append(f"of them, {_plural(len(self.ungraded), 'student')} {'has' if len(self.ungraded) == 1 else 'have'} "
                       "no record in the output folder at all (graded without this roster, or one shard of the class? "
                       "export the merged folder)")
        if self.unusable:
            out.append(f"{_plural(len(self.unusable), 'student')} with files that could not be used (scored as graded; "
                       f"see summary.md): {', '.join(printable(s) for s in self.unusable[:20])}")
        return out


def write_export(export: LmsExport, path: str | os.PathLike) -> None:
    """Write ``export.csv_text()`` to ``path``, atomically (a reader sees the old file or the new one)."""
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent if str(target.parent) else ".", prefix=f".{target.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
                handle.write(export.csv_text())
            os.replace(tmp, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
    except OSError as exc:
        raise OutputError(f"{path}: cannot write the gradebook export: {exc.strerror or exc}") from None


def _plural(n: int, word: str) -> str:
    return f"{n} {word if n == 1 else word + 's'}"


def _number(x: float) -> str:
    """A score as a plain decimal (no exponent), at most 4 decimals: 7, 2.5, 0.3333."""
    text = f"{round(float(x), 4):.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text


# --------------------------------------------------------------------------- the roster's own columns


def _nfc(text: str) -> str:
    return unicodedata.normalize("NFC", text)


@dataclass(frozen=True)
class _RosterTable:
    """A roster as :func:`~robograde.roster.read_roster` reads it (``roster``, which names and
    matches the students), with each student's row as the LMS exported it (``rows``: roster id ->
    lower-cased column name -> cell), from which the export copies the LMS's own identifiers."""

    roster: Roster
    columns: tuple[str, ...]
    rows: dict

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> _RosterTable:
        roster = read_roster(path)
        text = roster_text(Path(path).read_bytes(), os.fspath(path))  # read_roster has read and decoded it already
        first = text.splitlines()[0] if text.strip() else ""
        delimiter = max(",;\t", key=first.count)
        table = list(csv.reader(io.StringIO(text), delimiter=delimiter))
        columns = tuple(h.strip().casefold() for h in table[0])
        rows: dict[str, dict[str, str]] = {}
        for raw in table[1:]:
            row = {c: raw[i].strip() for i, c in enumerate(columns) if i < len(raw)}
            sid = _nfc(_row_id(roster.format, row))
            if sid:
                rows.setdefault(sid, row)
        return cls(roster, columns, rows)

    def cell(self, entry: RosterEntry, column: str) -> str:
        return self.rows.get(entry.id, {}).get(column.casefold(), "")


def _first(row: dict, *names: str) -> str:
    return next((row[n] for n in names if row.get(n)), "")


def _row_id(fmt: str, row: dict) -> str:
    """The roster id of a row, in :func:`~robograde.roster.read_roster`'s order of preference."""
    if fmt == "canvas":
        return _first(row, "sis user id", "id")
    if fmt == "moodle":
        return _first(row, "id number", "username", "email address", "email")
    return _first(row, "id")


def _require_columns(table: _RosterTable, lms: str) -> None:
    """Refuse a roster that is not ``lms``'s own export (its rows could not be matched on import)."""
    source, fmt, cols = table.roster.source, table.roster.format, set(table.columns)
    if lms == "canvas" and fmt != "canvas":
        raise SubmissionError.at(source, (), "--lms canvas needs the course's Canvas gradebook export as --roster (columns "
                                 "Student, ID, SIS User ID, SIS Login ID, Section): Canvas matches the rows by those ids")
    if lms == "moodle" and not (fmt == "moodle" and cols & set(_MOODLE_IDENTIFIERS)):
        raise SubmissionError.at(source, (), "--lms moodle needs a Moodle export as --roster (columns First name, Last name "
                                 "and ID number, Email address or Username): Moodle maps the rows by one of those")
    if lms == "blackboard" and not {"last name", "first name", "username"} <= cols:
        raise SubmissionError.at(source, (), "--lms blackboard needs a Grade Center download as --roster (columns Last Name, "
                                 "First Name, Username, Student ID): Blackboard matches the rows by Username")


def _moodle_columns(table: _RosterTable) -> tuple[str, ...]:
    return tuple(c for c in _MOODLE_COLUMNS if c.casefold() in table.columns
                 or (c == "Email address" and "email" in table.columns))


def _identity(lms: str, table: _RosterTable, entry: RosterEntry) -> tuple[str, ...]:
    """The identity cells of ``entry``'s row, copied from the roster as the LMS exported them."""
    if lms == "canvas":
        return tuple(table.cell(entry, c) for c in _CANVAS_COLUMNS)
    if lms == "moodle":
        return tuple(table.cell(entry, c) or (table.cell(entry, "email") if c == "Email address" else "")
                     for c in _moodle_columns(table))
    return tuple(table.cell(entry, c) for c in _BLACKBOARD_COLUMNS)

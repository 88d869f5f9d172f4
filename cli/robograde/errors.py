"""The one error hierarchy of robograde.

Every error a user can cause derives from :class:`RobogradeError`. Its
message says what is wrong and what to do; where it concerns a file it
names the file and the YAML path, list positions counted from 1
(``problems/pr.yaml: joints[2].alpha (joint 2): expected ...``). The command
line turns these into one-line messages with meaningful exit statuses;
nothing below ever prints a traceback for bad input.
"""

from __future__ import annotations

from typing import Iterable, Sequence

__all__ = [
    "RobogradeError",
    "FormulaError",
    "SpecError",
    "Complaint",
    "SubmissionError",
    "EngineError",
    "ResourceLimitError",
    "OutputError",
    "PackGivenError",
    "format_path",
    "error_data",
]


class RobogradeError(Exception):
    """Base of every error robograde reports to a user."""

    #: Exit status the command line uses for this kind of error.
    exit_code = 2


class FormulaError(RobogradeError):
    """A formula (a math expression written as text) cannot be read.

    ``column`` is the 1-based column of the offending character, or None.
    """

    def __init__(self, message: str, *, column: int | None = None):
        super().__init__(message)
        self.message = message
        self.column = column

    def __str__(self) -> str:
        if self.column is None:
            return self.message
        return f"{self.message} (column {self.column})"


#: The top-level lists of a problem file whose items a path also names in words (``(joint 2)``).
_ITEM_WORDS = {"joints": "joint", "links": "link", "questions": "question", "tests": "test"}


def format_path(path: Sequence[str | int]) -> str:
    """Render a YAML path such as ``('joints', 1, 'alpha')`` as ``joints[2].alpha (joint 2)``.

    A path holds 0-based list positions; people read them counted from 1, as Craig numbers joints,
    links and matrix entries (``M[1,2]``) and as ``(document 2)`` names a file's second document:
    ``links[1].inertia[2][3]`` is row 2, column 3 of link 1's inertia. An item of a problem's
    ``joints``, ``links``, ``questions`` or ``tests`` is also named in words, so the count is
    never in doubt.
    """
    out, named = "", ""
    for k, part in enumerate(path):
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part + 1}]"
            if k == 1 and path[0] in _ITEM_WORDS:
                named = f" ({_ITEM_WORDS[path[0]]} {part + 1})"
        else:
            out += ("." if out else "") + str(part)
    return out + named if out else "<top level>"


class Complaint:
    """One located complaint: where (file, YAML path) and what was expected."""

    __slots__ = ("source", "path", "message")

    def __init__(self, source: str | None, path: Sequence[str | int], message: str):
        self.source = source
        self.path = tuple(path)
        self.message = message

    def __str__(self) -> str:
        where = format_path(self.path)
        prefix = f"{self.source}: " if self.source else ""
        return f"{prefix}{where}: {self.message}"

    def __repr__(self) -> str:
        return f"Complaint({str(self)!r})"


class _LocatedError(RobogradeError):
    """An error carrying one or more located complaints, all reported together."""

    def __init__(self, complaints: Iterable[Complaint]):
        self.complaints = tuple(complaints)
        if not self.complaints:
            raise ValueError("an error needs at least one complaint")
        super().__init__(str(self))

    def __str__(self) -> str:
        lines = [str(p) for p in self.complaints]
        if len(lines) == 1:
            return lines[0]
        return f"{len(lines)} errors:\n" + "\n".join("  " + line for line in lines)

    @classmethod
    def at(cls, source: str | None, path: Sequence[str | int], message: str):
        """Build the error for a single complaint."""
        return cls([Complaint(source, path, message)])


class SpecError(_LocatedError):
    """A problem file is not a valid problem specification."""


class SubmissionError(_LocatedError):
    """A submission file cannot be used at all (not YAML, wrong top-level shape...)."""


class EngineError(RobogradeError):
    """A question asks for a quantity that is undefined for this robot (e.g. a singular Jacobian)."""


class ResourceLimitError(RobogradeError):
    """A computation exceeded its time or memory bound."""

    def __init__(self, message: str):
        super().__init__(message)


class OutputError(RobogradeError):
    """An output cannot be written (a read-only folder, a full disk); the message names the folder."""


class PackGivenError(RobogradeError):
    """A sealed self-check pack (``robograde seal``) was given where a command needs the problem
    file itself. Not a :class:`SpecError`: the file is not a broken problem, it is another kind of
    file, and the one line says so (exit status 2) instead of listing every key a problem lacks.
    ``command``: the command's name, once known (the command line fills it in)."""

    def __init__(self, source: str, command: str | None = None):
        self.source = source
        self.command = command
        super().__init__(str(self))

    def __str__(self) -> str:
        return (f"{self.source}: this is a sealed self-check pack (robograde seal); "
                f"{self.command or 'this command'} needs the problem file")


def error_data(exc: RobogradeError) -> dict:
    """An error as JSON-able data for tools: its kind, message, exit status and located complaints."""
    data = {"kind": type(exc).__name__, "message": str(exc), "exit_code": exc.exit_code}
    complaints = getattr(exc, "complaints", ())
    if complaints:
        data["complaints"] = [
            {"file": c.source, "path": format_path(c.path), "message": c.message} for c in complaints
        ]
    return data

"""Remembered results in the cache folder, signed with the user's key: whole ``check`` runs and proofs.

:class:`SignedStore` keeps small JSON entries, one file each, named by a sha256 *key* of
everything that determines the result (always including :func:`~robograde.signing.code_digest`,
so other code never reads them). Each entry holds its key and is signed with the user's key
(:func:`~robograde.signing.signing_key`): an entry someone else planted, copied under another
name, damaged or cut short by a crash is a miss, and the result is computed again. Entries are
written atomically (a private temporary file renamed into place), so any number of processes
(``grade --jobs`` workers, several ``check`` runs) may read and write one folder at once.

:class:`CheckMemo` remembers what a ``robograde check`` run printed and its exit status, keyed by
the two files' bytes, the options and everything else the output depends on: a repeated check
of an unchanged submission replays it without importing sympy or deriving anything. This module
imports only the standard library.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from .signing import (
    PRIVATE_FILE,
    PRIVATE_FOLDER,
    SigningKey,
    Unreadable,
    _b,
    _canonical,
    code_digest,
    private_folder,
    read_regular,
    signing_key,
)

__all__ = ["CheckMemo", "CheckOutput", "SignedStore"]

#: The largest file a remembered check reads to key on (a larger one is checked afresh, not remembered).
MAX_INPUT_BYTES = 16 * 1024 * 1024
#: Entries kept per kind and shard (the first two hex digits of the key): each kind stays below
#: 256 x MAX_PER_SHARD files, the oldest removed first.
MAX_PER_SHARD = 32
#: The environment variable holding the course secret (robograde.variants.SECRET_ENV, which imports sympy).
SECRET_ENV = "ROBOGRADE_SECRET"
#: The largest remembered output (an HTML page of a large problem stays below it).
MAX_ENTRY_BYTES = 8 * 1024 * 1024


class SignedStore:
    """A folder of small signed JSON entries, by kind (a subfolder) and key.

    ``folder`` None (or unusable: ``warnings`` says why) is a store that remembers nothing.
    ``hits`` and ``writes`` count this object's successful reads and writes. Each kind keeps at
    most 256 x :data:`MAX_PER_SHARD` entries: writing one removes the oldest of its shard beyond that.
    """

    def __init__(self, folder: str | os.PathLike | None, key: SigningKey | None = None):
        self.warnings: list[str] = []
        self.hits = 0
        self.writes = 0
        self.folder = Path(folder) if folder else None
        self.key = None
        if self.folder is None:
            return
        self.key = key or signing_key()
        if not self.key.persistent:
            self.warnings.append(self.key.warning or "no signing key; nothing is remembered")
            self.folder = None
            return
        problem, note = private_folder(self.folder)
        if note:
            self.warnings.append(note)
        if problem:
            self.warnings.append(f"the cache folder {self.folder} {problem}; it is not used (give --cache a folder of your own)")
            self.folder = None

    def _path(self, kind: str, key: str) -> Path:
        return self.folder / kind / key[:2] / f"{key}.json"

    def get(self, kind: str, key: str) -> dict | None:
        """The data of the entry ``key`` of ``kind``, or None unless it is ours, intact and for this key."""
        if self.folder is None:
            return None
        try:
            entry = json.loads(read_regular(self._path(kind, key), MAX_ENTRY_BYTES, owned=True).decode("utf-8", "surrogatepass"))
        except (Unreadable, ValueError):
            return None
        if not (isinstance(entry, dict) and entry.get("kind") == kind and entry.get("key") == key
                and isinstance(entry.get("data"), dict) and self.key.verify(_canonical(entry), entry.get("signature"))):
            return None
        self.hits += 1
        return entry["data"]

    def put(self, kind: str, key: str, data: dict) -> bool:
        """Remember ``data`` (JSON-able) as the entry ``key`` of ``kind``; False when it could not be written."""
        if self.folder is None:
            return False
        entry = {"kind": kind, "key": key, "data": data}
        entry["signature"] = self.key.sign(_canonical(entry))
        raw = json.dumps(entry, separators=(",", ":"), ensure_ascii=False).encode("utf-8", "surrogatepass")
        if len(raw) > MAX_ENTRY_BYTES:  # a read refuses it
            return False
        path = self._path(kind, key)
        # a temporary name of this process and call (clean_leftovers' .NAME.PID.tmp), renamed into place
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.{os.getpid()}.tmp")
        try:
            path.parent.parent.mkdir(exist_ok=True, mode=PRIVATE_FOLDER)
            path.parent.mkdir(exist_ok=True, mode=PRIVATE_FOLDER)
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), PRIVATE_FILE)
            os.fchmod(fd, PRIVATE_FILE)
            with os.fdopen(fd, "wb") as handle:
                handle.write(raw)
            os.replace(tmp, path)
        except OSError:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            return False
        self.writes += 1
        _prune(path.parent, MAX_PER_SHARD)
        return True


def _prune(shard: Path, keep: int) -> None:
    """Remove the oldest entries of a shard folder beyond ``keep`` (another process may race: harmless)."""
    try:
        entries = [e for e in os.scandir(shard) if e.name.endswith(".json") and e.is_file(follow_symlinks=False)]
        if len(entries) <= keep:
            return
        entries.sort(key=lambda e: (e.stat(follow_symlinks=False).st_mtime_ns, e.name))
    except OSError:
        return
    for e in entries[: len(entries) - keep]:
        try:
            os.unlink(e.path)
        except OSError:
            pass


def digest_text(*parts: str) -> str:
    """sha256 of the parts, each told apart from the next (any text, a lone surrogate too)."""
    h = hashlib.sha256()
    for p in parts:
        raw = _b(p)
        h.update(f"{len(raw)}:".encode() + raw)
    return h.hexdigest()


@dataclass(frozen=True)
class CheckOutput:
    """What one ``robograde check`` run printed: ``notes`` (stderr lines, printed first), ``stdout``,
    the one-line ``error`` (stderr, for unusable input; None when there was none) and the exit
    status. ``lasting``: the same inputs always give it (not so for a timeout), so it may be remembered."""

    stdout: str
    error: str | None
    exit_code: int
    notes: tuple[str, ...] = ()
    lasting: bool = True

    @classmethod
    def from_mapping(cls, data: dict) -> "CheckOutput | None":
        """The output a remembered entry holds, or None when it does not hold one."""
        stdout, error, code, notes = data.get("stdout"), data.get("error"), data.get("exit_code"), data.get("notes", [])
        if (isinstance(stdout, str) and (error is None or isinstance(error, str)) and type(code) is int
                and isinstance(notes, list) and all(isinstance(n, str) for n in notes)):
            return cls(stdout, error, code, tuple(notes))
        return None

    def to_mapping(self) -> dict:
        return {"stdout": self.stdout, "error": self.error, "exit_code": self.exit_code, "notes": list(self.notes)}


class CheckMemo:
    """Remembered ``check`` runs (entries of kind ``checks`` in a :class:`SignedStore`; ``template``
    output is kept the same way, as kind ``templates``).

    The key is the code digest, the sha256 of the problem file's and the submission file's bytes,
    the paths as given (reports show them), every option that changes the output (format, reveal,
    colour, student), the course secret's digest and what sets the text report's width (``COLUMNS``,
    the terminal's size): whatever differs is another check.
    """

    KIND = "checks"

    def __init__(self, store: SignedStore, kind: str = KIND):
        self.store = store
        self.kind = kind

    @classmethod
    def open(cls, folder: str | os.PathLike | None, kind: str = KIND) -> "CheckMemo":
        return cls(SignedStore(folder), kind)

    @property
    def warnings(self) -> list[str]:
        return self.store.warnings

    def key(self, *paths: str, secret_file: str | None, **options) -> str | None:
        """The key of a run on the files ``paths`` (the problem, the submission), or None when it cannot
        be remembered (a file that cannot be read or is too large: the run itself says what is wrong)."""
        if self.store.folder is None:
            return None
        try:
            files = [hashlib.sha256(read_regular(p, MAX_INPUT_BYTES, follow=True)).hexdigest() for p in paths]
            if secret_file is not None:
                secret = "file:" + hashlib.sha256(read_regular(secret_file, 64 * 1024 + 1, follow=True)).hexdigest()
            else:
                env = os.environ.get(SECRET_ENV)
                secret = "env:" + hashlib.sha256(_b(env)).hexdigest() if env else "none"
        except (Unreadable, OSError, ValueError):
            return None
        try:
            tty = sys.stdout.isatty()
        except (AttributeError, ValueError):
            tty = False
        width = shutil.get_terminal_size((0, 0)).columns if tty else 0
        settings = json.dumps({**options, "secret_file": secret_file, "COLUMNS": os.environ.get("COLUMNS"),
                               "tty": tty, "width": width}, sort_keys=True, ensure_ascii=True)
        return digest_text(self.kind, code_digest(), *files, *paths, secret, settings)

    def get(self, key: str | None) -> CheckOutput | None:
        if key is None:
            return None
        data = self.store.get(self.kind, key)
        return CheckOutput.from_mapping(data) if data is not None else None

    def put(self, key: str | None, output: CheckOutput) -> bool:
        return key is not None and output.lasting and self.store.put(self.kind, key, output.to_mapping())

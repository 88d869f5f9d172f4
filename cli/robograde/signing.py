"""robograde's own files, without sympy: the user's signing key, the digest of robograde's code,
checked reads, atomic writes and safe file names.

Everything robograde writes for itself and reads back later (records of ``grade``, the reference
cache, remembered checks and proof outcomes) is named by :func:`code_digest` and signed with the
key of :func:`signing_key` (HMAC-SHA256, kept outside any cache folder), is written with
:func:`write_atomic` and read back only through :func:`read_regular`. This module imports only
the standard library, so a command can verify a remembered result before it imports sympy.
"""

from __future__ import annotations

import errno
import hashlib
import hmac
import json
import os
import re
import secrets
import stat
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from . import __version__

#: What one student may hand in: submission files, and their bytes in all (beyond either, the
#: student gets an unusable record saying so, and nothing of theirs is read).
MAX_FILES_PER_STUDENT = 50
MAX_BYTES_PER_STUDENT = 4 * 1024 * 1024
#: The largest record or cache file read back.
_MAX_JSON_BYTES = 64 * 1024 * 1024
#: Environment variable naming the signing key file (tests, or a shared key for sharded runs).
KEY_ENV = "ROBOGRADE_CACHE_KEY_FILE"


def write_atomic(path: Path, text: str, durable: bool = False, mode: int | None = None) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the new one, never half.

    ``durable`` also flushes it to disk before the rename (for records a re-run relies on).
    ``mode`` (e.g. :data:`PRIVATE_FILE`) is the file's permission bits whatever the umask: the
    temporary file is created with them (exclusively, never through a link), so the content is
    never readable with wider permissions, not even for a moment.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0)
    if mode is not None:
        try:
            os.unlink(tmp)  # left by a killed run of a process with this pid
        except FileNotFoundError:
            pass
        flags |= os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(tmp, flags, 0o666 if mode is None else mode)
    try:
        if mode is not None:
            os.fchmod(fd, mode)  # the umask may have cleared bits of mode; set exactly these
    except BaseException:
        os.close(fd)
        raise
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)
            if durable:
                handle.flush()
                os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


#: The permission bits of every file robograde keeps for itself in a cache folder (answer keys,
#: remembered checks, proofs): readable and writable by the user only.
PRIVATE_FILE = 0o600
#: The permission bits of a cache folder (and its subfolders): the user's only.
PRIVATE_FOLDER = 0o700


_LEFTOVER = re.compile(r"^\..+\.(\d+)\.tmp$")


def clean_leftovers(folder: str | os.PathLike) -> list[str]:
    """Remove the temporary files :func:`write_atomic` left in ``folder`` when a run was killed
    (``.NAME.PID.tmp`` of a process that no longer runs); returns their names."""
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = _LEFTOVER.match(e.name)
        if not m:
            continue
        pid = int(m.group(1))
        if pid != os.getpid():
            try:
                os.kill(pid, 0)
                continue  # a live process may still rename it
            except ProcessLookupError:
                pass
            except (PermissionError, OverflowError, OSError):
                continue
        try:
            if e.is_file(follow_symlinks=False) or e.is_symlink():
                os.unlink(e.path)
                removed.append(e.name)
        except OSError:
            pass
    return sorted(removed)


class Unreadable(Exception):
    """A file the parent process will not read, and why (one line)."""


_READ_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)


def _open_regular(path: str | os.PathLike, max_bytes: int, *, follow: bool = False, owned: bool = False):
    """An open binary file for ``path``, checked on the descriptor: a regular file (opened
    without following a final symbolic link, and without blocking on a FIFO) of at most
    ``max_bytes`` bytes (and owned by this user, with ``owned``); else :class:`Unreadable`."""
    flags = _READ_FLAGS | (0 if follow else getattr(os, "O_NOFOLLOW", 0))
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        if exc.errno == errno.ELOOP and not follow:
            raise Unreadable("a symbolic link, not followed") from None
        raise Unreadable(f"cannot be read: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        handle = os.fdopen(fd, "rb") if stat.S_ISREG(info.st_mode) else None
    except BaseException:
        os.close(fd)
        raise
    if handle is None:
        # roster is imported for this message only: it takes a while to import
        from .roster import special_reason

        os.close(fd)
        raise Unreadable("a folder" if stat.S_ISDIR(info.st_mode) else special_reason(info.st_mode))
    try:
        if info.st_size > max_bytes:
            raise Unreadable(f"file is {info.st_size:,} bytes; the limit is {max_bytes:,}")
        if owned and hasattr(os, "geteuid") and info.st_uid != os.geteuid():
            raise Unreadable("not owned by you")
    except BaseException:
        handle.close()
        raise
    return handle


def read_regular(path: str | os.PathLike, max_bytes: int, *, follow: bool = False, owned: bool = False) -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` bytes (see :func:`_open_regular`);
    never more than ``max_bytes + 1`` bytes are read, whatever the file is."""
    with _open_regular(path, max_bytes, follow=follow, owned=owned) as handle:
        try:
            data = handle.read(max_bytes + 1)
        except OSError as exc:
            raise Unreadable(f"cannot be read: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise Unreadable(f"file is more than {max_bytes:,} bytes (it grew while read)")
    return data


def _b(text: str) -> bytes:
    """Text as bytes for a hash, whatever it holds (a lone surrogate too)."""
    return text.encode("utf-8", "surrogatepass")


# --------------------------------------------------------------------------- robograde's code and the signing key


#: The libraries whose versions a remembered result depends on: they derive, simplify and
#: compare the answers (sympy, symengine, mpmath) and evaluate them numerically (numpy).
DEPENDENCIES = ("sympy", "symengine", "numpy", "mpmath")


def dependency_versions() -> tuple[tuple[str, str], ...]:
    """(name, installed version) of each of :data:`DEPENDENCIES` ("absent" when not installed),
    read from the installed packages' metadata: none of them is imported."""
    import importlib.metadata

    versions = []
    for name in DEPENDENCIES:
        try:
            versions.append((name, str(importlib.metadata.version(name))))
        except importlib.metadata.PackageNotFoundError:
            versions.append((name, "absent"))
    return tuple(versions)


@lru_cache(maxsize=1)
def code_digest() -> str:
    """sha256 of robograde's own source files and of the versions of the libraries it computes
    with (:func:`dependency_versions`), computed once per process: records, cached references,
    remembered checks and proofs are only reused by the very code that made them, running on
    the same sympy, symengine, numpy and mpmath."""
    package = Path(__file__).resolve().parent
    h = hashlib.sha256(f"robograde {__version__}".encode())
    for name, version in dependency_versions():
        h.update(b"\x00" + _b(f"{name}=={version}") + b"\x00")
    for f in sorted(package.rglob("*.py")):
        h.update(b"\x00" + _b(f.relative_to(package).as_posix()) + b"\x00")
        try:
            h.update(f.read_bytes())
        except OSError as exc:
            h.update(_b(str(exc)))
    return h.hexdigest()


@dataclass(frozen=True)
class SigningKey:
    """The key that signs records and cache entries (HMAC-SHA256). ``persistent``: kept in a file
    (:func:`key_path`), so later runs can verify; otherwise a key for this process only, and
    ``warning`` says why."""

    key: bytes = field(repr=False)
    persistent: bool
    warning: str | None = None

    def sign(self, data: bytes) -> str:
        return hmac.new(self.key, data, hashlib.sha256).hexdigest()

    def verify(self, data: bytes, signature) -> bool:
        return isinstance(signature, str) and hmac.compare_digest(self.sign(data), signature)


def key_path() -> Path:
    """Where the signing key is kept: ``$ROBOGRADE_CACHE_KEY_FILE``, else
    ``$XDG_CONFIG_HOME/robograde/cache-key`` (``~/.config/robograde/cache-key``)."""
    env = os.environ.get(KEY_ENV)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return Path(base) / "robograde" / "cache-key"


_KEYS: dict[str, SigningKey] = {}


def signing_key() -> SigningKey:
    """This user's signing key, created (0600, in a 0700 folder) on first use."""
    path = key_path()
    if str(path) not in _KEYS:
        _KEYS[str(path)] = _load_key(path)
    return _KEYS[str(path)]


def _create_key(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0), 0o600)
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(secrets.token_hex(32) + "\n")
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.link(tmp, path)  # atomic, and never replaces a key another run just made
        except FileExistsError:
            pass
    finally:
        try:
            os.unlink(tmp)
        except OSError:
            pass


def _load_key(path: Path) -> SigningKey:
    problem = None
    try:
        try:
            data = read_regular(path, 4096, owned=True)
        except Unreadable:
            if os.path.lexists(path):
                raise
            _create_key(path)
            data = read_regular(path, 4096, owned=True)
        mode = os.lstat(path).st_mode
        if mode & 0o077:
            problem = f"can be read or written by other users (run chmod 600 {path})"
        elif len(data.strip()) < 32:
            problem = "is too short (delete it: a new one is made)"
    except Unreadable as exc:
        problem = str(exc)
    except OSError as exc:
        problem = f"cannot be created: {exc.strerror or exc}"
    if problem is not None:
        warning = (f"robograde's signing key {path} {problem}; the reference cache is not used and this run's records "
                   f"will be regraded by the next run (set {KEY_ENV} to use another key file)")
        return SigningKey(secrets.token_bytes(32), False, warning)
    return SigningKey(data.strip(), True)


def _canonical(data: dict, without: str = "signature") -> bytes:
    return json.dumps({k: v for k, v in data.items() if k != without}, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode()


def _id_hash(student: str) -> str:
    return hashlib.sha256(_b(student)).hexdigest()[:8]


#: The longest file name (in UTF-8 bytes) :func:`safe_name` gives; room is left for suffixes.
MAX_NAME_BYTES = 100


def safe_name(student: str) -> str:
    """A file name for a student id: letters, digits, '-', '_' and '.' kept, and never a path.

    A long id is cut to :data:`MAX_NAME_BYTES` bytes with a hash of the whole id appended, so
    the record and feedback file names stay far below the 255 bytes file systems allow.
    """
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in student).lstrip(".") or "_"
    raw = safe.encode("utf-8")
    if len(raw) > MAX_NAME_BYTES:
        safe = raw[: MAX_NAME_BYTES - 9].decode("utf-8", "ignore") + "-" + _id_hash(student)
    return safe


def private_folder(folder: Path) -> tuple[str | None, str | None]:
    """(problem, note) for a folder that is to hold cached answer keys or remembered results.

    ``problem`` says why the folder must not be used (None when it may be): it cannot be made or
    used, is not a folder, is not owned by this user, or can be written by others (they may have
    put folders of their own in it). A missing folder is created :data:`PRIVATE_FOLDER` (0700); a
    folder of this user's that other users can read or enter but not write (e.g. one made 0755 by
    ``mkdir``) is tightened to 0700, and ``note`` says so (None when nothing was changed).
    """
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=PRIVATE_FOLDER)
        info = os.stat(folder)
    except OSError as exc:
        return f"cannot be created or used ({exc.strerror or exc})", None
    if not stat.S_ISDIR(info.st_mode):
        return "is not a folder", None
    if hasattr(os, "geteuid") and info.st_uid != os.geteuid():
        return "is not owned by you", None
    if info.st_mode & 0o022:  # others may have put folders of their own in it: not made private, refused
        return f"can be written by other users (mode {stat.filemode(info.st_mode)}; run chmod go-w on it)", None
    if not info.st_mode & 0o077:
        return None, None
    before = stat.filemode(info.st_mode)
    try:
        os.chmod(folder, stat.S_IMODE(info.st_mode) & ~0o077)
        info = os.stat(folder)
    except OSError as exc:
        return (f"can be read or written by other users (mode {before}) and could not be made private "
                f"({exc.strerror or exc}; run chmod 700 on it)"), None
    if info.st_mode & 0o077:
        return f"can be read or written by other users (mode {stat.filemode(info.st_mode)}; run chmod 700 on it)", None
    return None, (f"the cache folder {folder} could be read by other users (mode {before}); it now is yours "
                  f"only (mode {stat.filemode(info.st_mode)}), as it holds answer keys")


def _unsafe_folder(folder: Path) -> str | None:
    """Why a folder must not hold the reference cache, or None (:func:`private_folder`, its note dropped)."""
    return private_folder(folder)[0]

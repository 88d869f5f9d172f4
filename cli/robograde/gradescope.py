"""``robograde gradescope``: build a Gradescope autograder zip that grades with robograde.

Gradescope's autograder specification (https://gradescope-autograders.readthedocs.io/en/latest/specs/)
asks for a zip with ``setup.sh`` (run once, when Gradescope builds the image) and
``run_autograder`` (run for every submission) at its root; the zip is unpacked into
``/autograder/source``. The zip this module writes holds:

- ``setup.sh``: refuses, before any ``apt-get``, a Python older than the pins need (the floor
  :func:`python_floor` works out from their ``Requires-Python``), checks the wheel against its
  recorded sha256, creates a virtual environment,
  installs exactly that wheel into it (its dependencies from the package index, pinned to the
  versions of the building machine unless ``pin_dependencies=False``), and prepares the
  reference answers once (``robograde autograde --prepare``);
- ``run_autograder``: runs ``robograde autograde`` (:mod:`robograde.gradescope_run`), which reads
  ``/autograder/submission`` and ``/autograder/submission_metadata.json`` and writes
  ``/autograder/results/results.json``; if that cannot even start, the script itself writes a
  results.json with score 0 saying why;
- ``robograde-<version>-py3-none-any.whl``: robograde itself, assembled from the files of the
  running installation (an editable install of the repository works the same), so building
  needs neither a network nor a build backend;
- ``problems/<id>.yaml``, the course secret (``secret``) when given, ``constraints.txt`` and
  ``robograde-autograder.json`` (:class:`AutograderConfig`: what was packed, and how to grade).

The root ``/autograder`` can be moved with the environment variable ``ROBOGRADE_AUTOGRADER_ROOT``
(for tests). The zip is deterministic: the same inputs give the same bytes on any machine (fixed
time stamps and permissions, entries sorted, nothing compressed).
"""

from __future__ import annotations

import base64
import hashlib
import importlib.metadata
import io
import json
import os
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from . import __version__
from .batch import load_problems, safe_name
from .errors import OutputError, SpecError
from .gradebook import GRADESCOPE_VISIBILITIES
from .signing import MAX_BYTES_PER_STUDENT, MAX_FILES_PER_STUDENT
from .variants import require_secret

__all__ = [
    "CONFIG_NAME",
    "OUTPUT_FORMATS",
    "ROOT_ENV",
    "STUDENT_FIELDS",
    "VISIBILITIES",
    "AutograderBuild",
    "AutograderConfig",
    "build_autograder",
    "build_wheel",
]

#: The environment variable that moves the autograder's root (``/autograder`` on Gradescope).
ROOT_ENV = "ROBOGRADE_AUTOGRADER_ROOT"
DEFAULT_ROOT = "/autograder"
#: The autograder's settings inside the zip (and so in ``/autograder/source``).
CONFIG_NAME = "robograde-autograder.json"
#: Gradescope's visibility values (specification, "Controlling Test Case Visibility").
VISIBILITIES = GRADESCOPE_VISIBILITIES
#: The formats robograde writes test outputs in (specification, "Output String Formatting").
OUTPUT_FORMATS = ("md", "html")
#: Fields of ``users[0]`` in submission_metadata.json that may identify the student. ``email``,
#: ``id`` and ``name`` are in Gradescope's description of the file; ``sid`` (the roster's
#: student id) is used when Gradescope writes it.
STUDENT_FIELDS = ("email", "sid", "id")
#: The oldest Python robograde itself runs on (its wheel's Requires-Python).
PYTHON_FLOOR = "3.10"
#: Every zip entry gets this time stamp (the earliest a zip can hold), so that the bytes do not
#: depend on when or where the zip was built.
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)


@dataclass(frozen=True)
class PackedProblem:
    """A problem in the zip: its id, file name inside ``problems/``, and the sha256 of its text."""

    id: str
    file: str
    sha256: str


@dataclass(frozen=True)
class AutograderConfig:
    """What an autograder zip holds and how it grades (``robograde-autograder.json``)."""

    robograde: str
    wheel: str
    wheel_sha256: str
    problems: tuple[PackedProblem, ...]
    secret: str | None
    visibility: str
    output_format: str
    student_field: str
    time_limit: float
    memory_mb: int
    max_files: int = MAX_FILES_PER_STUDENT
    max_bytes: int = MAX_BYTES_PER_STUDENT
    python_floor: str = PYTHON_FLOOR

    @classmethod
    def from_mapping(cls, data, source: str | None = None) -> "AutograderConfig":
        """Validate the settings read from ``source``; one :class:`SpecError` names what is wrong."""

        def need(cond: bool, path: tuple, expected: str) -> None:
            if not cond:
                raise SpecError.at(source, path, f"expected {expected}")

        need(isinstance(data, dict), (), "a mapping of autograder settings")
        for key in ("robograde", "wheel", "wheel_sha256", "visibility", "output_format", "student_field"):
            need(isinstance(data.get(key), str) and bool(data.get(key)), (key,), "a non-empty string")
        need(data["visibility"] in VISIBILITIES, ("visibility",), "one of " + ", ".join(VISIBILITIES))
        need(data["output_format"] in OUTPUT_FORMATS, ("output_format",), "one of " + ", ".join(OUTPUT_FORMATS))
        need(data["student_field"] in STUDENT_FIELDS, ("student_field",), "one of " + ", ".join(STUDENT_FIELDS))
        need(data.get("secret") is None or (isinstance(data["secret"], str) and _plain_name(data["secret"])), ("secret",),
             "null or a file name")
        need(isinstance(data.get("time_limit"), (int, float)) and data["time_limit"] > 0, ("time_limit",), "seconds > 0")
        need(isinstance(data.get("memory_mb"), int) and data["memory_mb"] >= 256, ("memory_mb",), "megabytes >= 256")
        for key in ("max_files", "max_bytes"):
            need(isinstance(data.get(key), int) and not isinstance(data[key], bool) and data[key] >= 1, (key,), "a whole number >= 1")
        need(isinstance(data.get("python_floor"), str) and re.fullmatch(r"3\.\d+", data["python_floor"]) is not None,
             ("python_floor",), "a Python version 3.N")
        problems = data.get("problems")
        need(isinstance(problems, list) and bool(problems), ("problems",), "a list of problems")
        packed = []
        for k, p in enumerate(problems):
            need(isinstance(p, dict) and all(isinstance(p.get(f), str) and p.get(f) for f in ("id", "file", "sha256")),
                 ("problems", k), "id, file and sha256")
            need(_plain_name(p["file"]), ("problems", k, "file"), "a file name inside problems/")
            packed.append(PackedProblem(p["id"], p["file"], p["sha256"]))
        return cls(data["robograde"], data["wheel"], data["wheel_sha256"], tuple(packed), data.get("secret"),
                   data["visibility"], data["output_format"], data["student_field"], float(data["time_limit"]),
                   data["memory_mb"], data["max_files"], data["max_bytes"], data["python_floor"])

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> "AutograderConfig":
        source = os.fspath(path)
        try:
            data = json.loads(Path(source).read_text(encoding="utf-8"))
        except OSError as exc:
            raise SpecError.at(source, (), f"cannot read the autograder settings: {exc.strerror or exc}") from None
        except ValueError as exc:
            raise SpecError.at(source, (), f"not valid JSON: {exc}") from None
        return cls.from_mapping(data, source)

    def to_json(self) -> str:
        data = {
            "robograde": self.robograde, "wheel": self.wheel, "wheel_sha256": self.wheel_sha256,
            "problems": [{"id": p.id, "file": p.file, "sha256": p.sha256} for p in self.problems],
            "secret": self.secret, "visibility": self.visibility, "output_format": self.output_format,
            "student_field": self.student_field, "time_limit": self.time_limit, "memory_mb": self.memory_mb,
            "max_files": self.max_files, "max_bytes": self.max_bytes, "python_floor": self.python_floor,
        }
        return json.dumps(data, indent=2, sort_keys=True) + "\n"


def _plain_name(name: str) -> bool:
    """A file name inside the autograder's folder: no path, no hidden file (as :func:`safe_name` makes them)."""
    return bool(name) and name == safe_name(name) and not name.startswith(".")


@dataclass(frozen=True)
class AutograderBuild:
    """A zip that was written: where, its entries, the problems in it, and its sha256."""

    path: str
    entries: tuple[str, ...]
    config: AutograderConfig
    sha256: str


# --------------------------------------------------------------------------- deterministic zips


def _zip_bytes(files: Mapping[str, tuple[bytes, int]]) -> bytes:
    """A zip of ``files`` (name -> (content, permission bits)), entries sorted, every time stamp
    fixed, nothing compressed (compressed bytes differ between zlib builds): the same files give
    the same bytes on any machine."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        for name in sorted(files):
            data, mode = files[name]
            info = zipfile.ZipInfo(name, date_time=_ZIP_TIME)
            info.compress_type = zipfile.ZIP_STORED
            info.create_system = 3  # unix, so that the permission bits below are honoured
            info.external_attr = (0o100000 | mode) << 16
            archive.writestr(info, data)
    return buffer.getvalue()


# --------------------------------------------------------------------------- the wheel


def _record_hash(data: bytes) -> str:
    """A RECORD hash (the wheel format): urlsafe base64 of the sha256, without padding."""
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode("ascii")


def _package_files(package: Path) -> dict[str, bytes]:
    """The files of the robograde package: every regular file below it, without caches (__pycache__,
    hidden folders such as .ruff_cache) and compiled files."""
    out = {}
    for path in sorted(package.rglob("*")):
        rel = path.relative_to(package)
        if any(part.startswith(".") or part == "__pycache__" for part in rel.parts):
            continue
        if path.is_file() and not path.is_symlink() and path.suffix not in (".pyc", ".pyo"):
            out["robograde/" + rel.as_posix()] = path.read_bytes()
    return out


def _requirements() -> list[str]:
    """robograde's ``Requires-Dist`` lines as installed (extras, such as ``test``, left out)."""
    try:
        requires = importlib.metadata.requires("robograde") or []
    except importlib.metadata.PackageNotFoundError:
        raise SpecError.at(None, (), "robograde is not installed (its dependencies are unknown); "
                           "install it first, e.g. pip install -e . in the repository") from None
    return [r for r in requires if "extra ==" not in r]


def _name(requirement: str) -> str:
    return re.match(r"\s*([A-Za-z0-9][A-Za-z0-9._-]*)", requirement).group(1)


def build_wheel(package: Path | None = None, version: str = __version__) -> tuple[str, bytes]:
    """(file name, bytes) of a wheel of robograde (pure Python, ``py3-none-any``) holding the files
    of the installed package (``package``: its folder, by default the running one) and the metadata
    pip needs: name, version, Python requirement, dependencies and the ``robograde`` command."""
    package = package or Path(__file__).resolve().parent
    files = _package_files(package)
    info = f"robograde-{version}.dist-info"
    metadata = [
        "Metadata-Version: 2.1", "Name: robograde", f"Version: {version}",
        "Summary: Grade and check robot-manipulator dynamics coursework (Craig's conventions)",
        "License: MIT", f"Requires-Python: >={PYTHON_FLOOR}",
        *(f"Requires-Dist: {r}" for r in _requirements()),
    ]
    files[f"{info}/METADATA"] = ("\n".join(metadata) + "\n").encode("utf-8")
    files[f"{info}/WHEEL"] = (f"Wheel-Version: 1.0\nGenerator: robograde {version}\nRoot-Is-Purelib: true\n"
                              "Tag: py3-none-any\n").encode("utf-8")
    files[f"{info}/entry_points.txt"] = b"[console_scripts]\nrobograde = robograde.commands:main\n"
    record = [f"{name},{_record_hash(data)},{len(data)}" for name, data in sorted(files.items())]
    record.append(f"{info}/RECORD,,")
    files[f"{info}/RECORD"] = ("\n".join(record) + "\n").encode("utf-8")
    return f"robograde-{version}-py3-none-any.whl", _zip_bytes({n: (d, 0o644) for n, d in files.items()})


def pinned_dependencies() -> list[str]:
    """``name==version`` of every package robograde needs, directly or through another, as installed
    here (the constraints setup.sh installs with, so the autograder computes with the same sympy)."""
    seen: dict[str, str] = {}
    todo = [_name(r) for r in _requirements()]
    while todo:
        name = todo.pop()
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key in seen:
            continue
        try:
            seen[key] = f"{name}=={importlib.metadata.version(name)}"
            todo += [_name(r) for r in (importlib.metadata.requires(name) or []) if "extra ==" not in r]
        except importlib.metadata.PackageNotFoundError:  # a dependency for another platform or Python
            seen[key] = ""
    return sorted(v for v in seen.values() if v)


def python_floor(pins: Sequence[str]) -> str:
    """The oldest Python ``3.N`` on which every pinned package (``name==version``, as installed here)
    installs: the largest ``>=3.N`` of their ``Requires-Python``, and never older than robograde's own."""
    floor = tuple(int(x) for x in PYTHON_FLOOR.split("."))
    for pin in pins:
        try:
            requires = importlib.metadata.metadata(_name(pin)).get("Requires-Python") or ""
        except importlib.metadata.PackageNotFoundError:
            continue
        for major, minor in re.findall(r">=\s*(\d+)\.(\d+)", requires):
            floor = max(floor, (int(major), int(minor)))
    return f"{floor[0]}.{floor[1]}"


# --------------------------------------------------------------------------- the scripts


def _setup_sh(config: AutograderConfig) -> str:
    return f"""#!/usr/bin/env bash
# Gradescope autograder setup, written by robograde {config.robograde} (robograde gradescope).
# Gradescope runs this once, as root, when it builds the autograder image. It installs robograde
# from the wheel in this zip (checked against its sha256) into a virtual environment of its own,
# its dependencies from the package index (versions pinned in constraints.txt), and prepares the
# reference answers of the problems once, so that each submission is only compared.
# ROBOGRADE_AUTOGRADER_ROOT moves /autograder; ROBOGRADE_PYTHON names the Python (default python3).
set -euo pipefail
ROOT="${{ROBOGRADE_AUTOGRADER_ROOT:-{DEFAULT_ROOT}}}"
SOURCE="$ROOT/source"
HOME_DIR="$ROOT/robograde"
PYTHON="${{ROBOGRADE_PYTHON:-python3}}"

FLOOR="{config.python_floor}"  # the oldest Python every version pinned in constraints.txt installs on
too_old() {{
  echo "robograde: this autograder needs Python $FLOOR or newer (the versions pinned in constraints.txt need it)," \
       "but $PYTHON is $("$PYTHON" --version 2>&1 || echo missing). Choose a Gradescope base image whose python3 is" \
       "$FLOOR or newer (Ubuntu 24.04 has 3.12; Ubuntu 22.04 has 3.10), or rebuild with --no-pin-dependencies." >&2
  exit 1
}}
old_python() {{ "$PYTHON" -c 'import sys; sys.exit(sys.version_info >= ({config.python_floor.replace(".", ", ")}))' >/dev/null 2>&1; }}
usable() {{ "$PYTHON" -c 'import sys, venv, ensurepip; sys.exit(sys.version_info < ({config.python_floor.replace(".", ", ")}))' >/dev/null 2>&1; }}
if old_python; then too_old; fi  # before apt-get: installing the image's python3 would not help
if ! usable && command -v apt-get >/dev/null 2>&1; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y python3 python3-venv python3-pip
fi
if old_python; then too_old; fi
if ! usable; then
  echo "robograde needs Python $FLOOR or newer with venv and ensurepip ($PYTHON); choose a newer base image" >&2
  exit 1
fi

cd "$SOURCE"
"$PYTHON" - {config.wheel} {config.wheel_sha256} <<'CHECK'
import hashlib, sys
name, expected = sys.argv[1], sys.argv[2]
with open(name, "rb") as handle:
    found = hashlib.sha256(handle.read()).hexdigest()
if found != expected:
    sys.exit(f"{{name}}: sha256 {{found}}, expected {{expected}}: not the wheel this autograder was built with")
CHECK

rm -rf "$HOME_DIR/venv"
mkdir -p "$HOME_DIR"
"$PYTHON" -m venv "$HOME_DIR/venv"
if ! "$HOME_DIR/venv/bin/python" -m pip install --disable-pip-version-check --no-cache-dir \\
    --constraint constraints.txt "./{config.wheel}"; then
  echo "robograde: the install failed. If a version pinned in constraints.txt does not exist for this image's" \\
       "Python ($("$PYTHON" --version 2>&1)), choose a newer base image or rebuild with --no-pin-dependencies." >&2
  exit 1
fi
export ROBOGRADE_CACHE_KEY_FILE="$HOME_DIR/cache-key"
"$HOME_DIR/venv/bin/robograde" autograde --root "$ROOT" --prepare
"""


def _run_autograder() -> str:
    return f"""#!/usr/bin/env bash
# Gradescope autograder run, written by robograde (robograde gradescope). Gradescope runs this for
# every submission: robograde grades $ROOT/submission and writes $ROOT/results/results.json. If
# robograde cannot even start, this script writes a results.json with score 0 that says so.
ROOT="${{ROBOGRADE_AUTOGRADER_ROOT:-{DEFAULT_ROOT}}}"
HOME_DIR="$ROOT/robograde"
RESULTS="$ROOT/results/results.json"
export ROBOGRADE_CACHE_KEY_FILE="$HOME_DIR/cache-key"
mkdir -p "$ROOT/results"
rm -f "$RESULTS"
"$HOME_DIR/venv/bin/robograde" autograde --root "$ROOT"
status=$?
if [ ! -s "$RESULTS" ]; then
  printf '{{"score": 0, "execution_time": %d, "output": "The autograder could not run robograde (exit status %d); your submission was not graded. The instructor can see why in the autograder log.", "output_format": "text", "stdout_visibility": "hidden", "tests": []}}\\n' \\
    "$SECONDS" "$status" > "$RESULTS"
fi
exit 0
"""


# --------------------------------------------------------------------------- building


def build_autograder(
    problem_paths: Sequence[str | os.PathLike],
    output: str | os.PathLike,
    *,
    secret: bytes | None = None,
    visibility: str = "visible",
    output_format: str = "md",
    student_field: str = "email",
    time_limit: float = 60.0,
    memory_mb: int = 4096,
    pin_dependencies: bool = True,
    max_files: int = MAX_FILES_PER_STUDENT,
    max_bytes: int = MAX_BYTES_PER_STUDENT,
) -> AutograderBuild:
    """Write the autograder zip for ``problem_paths`` (files or folders of them) to ``output``.

    A problem that varies per student needs the course ``secret`` (see :func:`robograde.variants.load_secret`);
    when given, it goes into the zip, where only the autograder reads it. Raises :class:`SpecError` for unusable problems or
    settings and :class:`OutputError` when the zip cannot be written.
    """
    for name, value, allowed in (("--visibility", visibility, VISIBILITIES), ("--format", output_format, OUTPUT_FORMATS),
                                 ("--student-field", student_field, STUDENT_FIELDS)):
        if value not in allowed:
            raise SpecError.at(None, (name,), f"expected one of {', '.join(allowed)}, got {value!r}")
    problems = load_problems(problem_paths)
    for problem in problems.values():
        require_secret(problem, secret)
    files: dict[str, tuple[bytes, int]] = {}
    packed, used = [], {}
    for pid, spec in problems.items():
        name = f"{safe_name(pid)}.yaml"
        if name.casefold() in used:
            raise SpecError.at(spec.source, ("id",), f"problem ids {used[name.casefold()]!r} and {pid!r} would share the file {name}")
        used[name.casefold()] = pid
        try:
            files[f"problems/{name}"] = (Path(spec.source).read_bytes(), 0o644)
        except OSError as exc:
            raise SpecError.at(spec.source, (), f"cannot read the problem file: {exc.strerror or exc}") from None
        packed.append(PackedProblem(pid, name, spec.digest))
    wheel_name, wheel = build_wheel()
    constraints = pinned_dependencies() if pin_dependencies else []
    config = AutograderConfig(
        robograde=__version__, wheel=wheel_name, wheel_sha256=hashlib.sha256(wheel).hexdigest(), problems=tuple(packed),
        secret="secret" if secret is not None else None, visibility=visibility, output_format=output_format,
        student_field=student_field, time_limit=float(time_limit), memory_mb=int(memory_mb),
        max_files=int(max_files), max_bytes=int(max_bytes), python_floor=python_floor(constraints),
    )
    files[wheel_name] = (wheel, 0o644)
    if secret is not None:
        files["secret"] = (secret + b"\n", 0o600)
    files["constraints.txt"] = ("".join(f"{c}\n" for c in constraints) or "# dependencies not pinned\n").encode("utf-8"), 0o644
    files[CONFIG_NAME] = (config.to_json().encode("utf-8"), 0o644)
    files["setup.sh"] = (_setup_sh(config).encode("utf-8"), 0o755)
    files["run_autograder"] = (_run_autograder().encode("utf-8"), 0o755)
    data = _zip_bytes(files)
    _write(Path(output), data)
    return AutograderBuild(os.fspath(output), tuple(sorted(files)), config, hashlib.sha256(data).hexdigest())


def _write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError as exc:
        try:
            tmp.unlink()
        except OSError:
            pass
        raise OutputError(f"{path}: cannot write the autograder: {exc.strerror or exc}") from None


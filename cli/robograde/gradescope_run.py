"""The Gradescope autograder at run time (``robograde autograde``, run by the zip's scripts).

Gradescope's autograder specification (https://gradescope-autograders.readthedocs.io/en/latest/specs/)
puts the autograder zip's contents in ``ROOT/source``, the student's files in ``ROOT/submission``,
facts about the submission in ``ROOT/submission_metadata.json`` (its ``users``: ``email``, ``id``,
``name``; see .../submission_metadata/), and wants ``ROOT/results/results.json``. ``ROOT`` is
``/autograder``, or ``$ROBOGRADE_AUTOGRADER_ROOT``.

:func:`run_autograder` grades every YAML or JSON file of the submission against the packed
problems, as ``robograde grade`` grades one student's folder (a worker process under time and
memory limits, nothing a student wrote ever evaluated), in the student's own version of a varied
problem (drawn from the id named by the autograder's ``student_field``, an e-mail address
case-folded, with the packed course secret), and writes results.json; texts of the submission it
echoes are cut to :data:`MAX_ECHO` characters, and the log escapes control characters. Whatever happens (no submission, an empty one, a hostile one,
missing metadata, a broken autograder) the result is a valid results.json; when robograde cannot
grade, it gives every question 0 and says why in ``output``.

:func:`prepare` (run by setup.sh) checks the installation and solves the reference answers once
into the cache that every run reuses.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from . import __version__
from .batch import grade_class, load_problems, read_run
from .errors import RobogradeError, SpecError
from .escape import printable
from .gradebook import gradescope_json, layout_of, render_result
from .gradescope import CONFIG_NAME, DEFAULT_ROOT, ROOT_ENV, AutograderConfig
from .roster import scan_class
from .spec import ProblemSpec
from .variants import load_secret

__all__ = ["Submitter", "autograder_root", "prepare", "run_autograder"]

#: The largest submission_metadata.json read (it holds the results of every earlier submission).
MAX_METADATA_BYTES = 64 * 2**20
#: The longest text of a submission echoed into results.json (longer: cut, with its length stated).
MAX_ECHO = 1000
#: The student id used when the metadata names nobody (only for problems that do not vary).
ANONYMOUS = "gradescope-submission"


def shortened(value, limit: int = MAX_ECHO):
    """``value`` (a record: dicts, lists, strings) with every string longer than ``limit`` characters
    cut to its first ``limit``, followed by ``… (N characters)``, N its full length: a submission's
    100,000-digit number is not echoed whole into results.json."""
    if isinstance(value, str):
        return value if len(value) <= limit else f"{value[:limit]}… ({len(value)} characters)"
    if isinstance(value, dict):
        return {k: shortened(v, limit) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(shortened(v, limit) for v in value)
    return value


def autograder_root(root: str | os.PathLike | None = None) -> Path:
    """``root``, else ``$ROBOGRADE_AUTOGRADER_ROOT``, else ``/autograder``."""
    return Path(root if root is not None else os.environ.get(ROOT_ENV) or DEFAULT_ROOT)


@dataclass(frozen=True)
class Submitter:
    """Who submitted, from submission_metadata.json: ``student`` is the value of the chosen field of
    the first user (None when absent), ``notes`` what the student should know about it."""

    student: str | None
    notes: tuple[str, ...] = ()
    #: the submitter's other ids in the metadata (e-mail address, sid): a file whose ``student:`` key
    #: is one of them was handed out under that id (grade_student)
    names: tuple[str, ...] = ()

    @classmethod
    def from_metadata(cls, path: Path, field: str) -> "Submitter":
        """Read ``users[0][field]`` of the metadata file; a missing or unreadable file names nobody."""
        try:
            with open(path, "rb") as handle:
                raw = handle.read(MAX_METADATA_BYTES + 1)
            if len(raw) > MAX_METADATA_BYTES:
                return cls(None, ("submission_metadata.json is too large to read; the submitter is unknown",))
            data = json.loads(raw.decode("utf-8"))
        except FileNotFoundError:
            return cls(None, ("there is no submission_metadata.json; the submitter is unknown",))
        except (OSError, ValueError) as exc:
            return cls(None, (f"submission_metadata.json cannot be read ({type(exc).__name__}); the submitter is unknown",))
        users = data.get("users") if isinstance(data, dict) else None
        if not isinstance(users, list) or not users or not isinstance(users[0], dict):
            return cls(None, ("submission_metadata.json names no users; the submitter is unknown",))
        value = users[0].get(field)
        text = str(value).strip() if isinstance(value, (str, int)) and not isinstance(value, bool) else ""
        if field == "email":  # mail systems ignore letter case, and Gradescope keeps what was typed
            text = text.casefold()
        notes = []
        if len(users) > 1:
            notes.append(f"a group submission of {len(users)} students, graded as the first of them")
        names = []  # the submitter's other ids: never the free-text name, nor an e-mail's local part (any domain has one)
        for key in ("email", "sid"):
            value = users[0].get(key)
            if isinstance(value, (str, int)) and not isinstance(value, bool) and str(value).strip():
                names.append(str(value).strip())
        names = tuple(dict.fromkeys(n for n in names if n != text))
        if not text:
            return cls(None, (*notes, f"submission_metadata.json gives no {field} for the submitter"), names)
        return cls(text, tuple(notes), names)


def _config(root: Path) -> AutograderConfig:
    config = AutograderConfig.from_file(root / "source" / CONFIG_NAME)
    if config.robograde != __version__:
        raise SpecError.at(str(root / "source" / CONFIG_NAME), ("robograde",),
                           f"this autograder was built by robograde {config.robograde}, but robograde {__version__} is installed")
    return config


def _problems(root: Path, config: AutograderConfig) -> dict[str, ProblemSpec]:
    problems = load_problems([root / "source" / "problems" / p.file for p in config.problems])
    for p in config.problems:
        spec = problems.get(p.id)
        if spec is None or spec.digest != p.sha256:
            raise SpecError.at(str(root / "source" / "problems" / p.file), (),
                               f"not the problem {p.id!r} this autograder was built with (its sha256 differs)")
    return problems


def _cache(root: Path) -> Path:
    return root / "robograde" / "cache"


def prepare(root: str | os.PathLike | None = None) -> list[str]:
    """At image build time (setup.sh): check the packed settings and problems, and solve every
    problem's reference answers into the cache the runs reuse. Returns lines for the build log."""
    where = autograder_root(root)
    config = _config(where)
    problems = _problems(where, config)
    secret = load_secret(where / "source" / config.secret) if config.secret else None
    with tempfile.TemporaryDirectory(prefix="robograde-prepare-") as tmp:
        grade_class(problems, [], tmp, render=render_result, jobs=1, cache_dir=_cache(where), secret=secret,
                    time_limit=None, memory_mb=None)
    return [f"robograde {__version__}: prepared {len(problems)} problem{'' if len(problems) == 1 else 's'}: {', '.join(problems)}"]


def _write_results(root: Path, text: str) -> Path:
    results = root / "results"
    results.mkdir(parents=True, exist_ok=True)
    path = results / "results.json"
    tmp = results / f".results.json.{os.getpid()}.tmp"
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path


def _failure(message: str, layout: dict | None, visibility: str, seconds: int) -> str:
    """results.json when robograde could not grade: every known question 0, and why."""
    tests = []
    for k, (pid, questions) in enumerate((layout or {}).items(), start=1):
        for j, q in enumerate(questions, start=1):
            tests.append({"name": f"{pid}:{q['id']}", "number": f"{k}.{j}", "score": 0.0, "max_score": float(q["points"]),
                          "status": "failed", "output": "Not graded (see the message above).", "output_format": "md",
                          "tags": [], "visibility": visibility})
    data = {"score": 0.0, "execution_time": seconds, "output": f"robograde could not grade this submission: {shortened(message)}",
            "output_format": "text", "visibility": visibility, "stdout_visibility": "hidden", "tests": tests}
    return json.dumps(data, indent=2, ensure_ascii=True) + "\n"


def run_autograder(root: str | os.PathLike | None = None, *, log=print) -> Path:
    """Grade ``ROOT/submission`` and write ``ROOT/results/results.json`` (see the module docstring).
    Returns the results path. Never raises for anything a submission or the metadata holds;
    ``log`` gets lines for the instructor's log (Gradescope keeps stdout from students)."""
    start = time.monotonic()
    where = autograder_root(root)
    layout, visibility = None, "visible"

    def seconds() -> int:
        return round(time.monotonic() - start)

    try:
        config = _config(where)
        visibility = config.visibility
        problems = _problems(where, config)
        layout = layout_of(problems)
        secret = load_secret(where / "source" / config.secret) if config.secret else None
        submitter = Submitter.from_metadata(where / "submission_metadata.json", config.student_field)
        notes = list(submitter.notes)
        varied = [pid for pid, p in problems.items() if p.variation]
        unversioned = None
        if varied and submitter.student is None:
            unversioned = (f"this problem varies per student, and the submission's metadata gives no "
                           f"{config.student_field} to draw your version from: not graded; ask your instructor")
            notes.append(f"{', '.join(varied)} {'varies' if len(varied) == 1 else 'vary'} per student and robograde cannot "
                         "tell whose version to grade; ask your instructor")
        student = submitter.student or ANONYMOUS
        with tempfile.TemporaryDirectory(prefix="robograde-autograde-") as tmp:
            folder = where / "submission"
            if not folder.is_dir() or folder.is_symlink():
                notes.append("there is no submission folder")
                folder = Path(tmp) / "empty"
                folder.mkdir()
            out = Path(tmp) / "out"
            scan = scan_class(folder, student=student)
            aliases = {**scan.aliases, student: tuple(dict.fromkeys((*scan.aliases.get(student, ()), *submitter.names)))}
            grade_class(problems, scan.students, out, render=render_result, jobs=1, cache_dir=_cache(where), secret=secret,
                        aliases=aliases, refused=scan.refused, unversioned=unversioned, time_limit=config.time_limit, memory_mb=config.memory_mb,
                        max_files=config.max_files, max_bytes=config.max_bytes,
                        manifest={"not_graded": list(scan.not_graded_for([student]))})
            record = read_run(out).records.get(student)
            if record is None:
                raise SpecError.at(None, (), "no record was written for this submission")
            text = gradescope_json(
                shortened(record), layout, visibility=visibility, output_format=config.output_format,
                not_graded=scan.not_graded_for([student]), notes=notes, execution_time=seconds(),
                extra_data={"robograde": __version__, "student": student,
                            "variants": {pid: e["variant"]["label"] for pid, e in record["problems"].items() if "variant" in e}},
            )
        total = json.loads(text)["score"]
        log(f"robograde {__version__}: graded {printable(student)}: {total} points")
    except RobogradeError as exc:
        log(f"robograde {__version__}: not graded: {printable(str(exc))}")
        text = _failure(str(exc), layout, visibility, seconds())
    except Exception as exc:  # noqa: BLE001 - the student must get a results.json, the instructor the reason
        log(f"robograde {__version__}: internal error: {type(exc).__name__}: {printable(str(exc))}")
        text = _failure(f"internal error ({type(exc).__name__}); the instructor can see the details", layout, visibility, seconds())
    return _write_results(where, text)

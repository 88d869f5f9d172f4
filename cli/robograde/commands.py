"""The command line: the only module that imports click.

Each command parses its options and calls one library function; errors from
the library (:class:`~robograde.errors.RobogradeError`) become one-line
messages with exit status 2, never tracebacks.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from . import __version__
from .errors import PackGivenError, RobogradeError, error_data
from .escape import printable
from .memo import CheckMemo, CheckOutput
from .signing import MAX_BYTES_PER_STUDENT, MAX_FILES_PER_STUDENT

if TYPE_CHECKING:
    from .spec import ProblemSpec

# The library (sympy and numpy, most of a check's start-up) is imported inside the commands that
# use it: `--help` and a remembered check never load it. Keep imports here to light modules.

__all__ = ["main", "cli"]


class InputError(click.ClickException):
    """Unusable input (a bad problem file, submission or option): exit status 2."""

    exit_code = 2


def reports_errors(command):
    """Turn RobogradeError into a one-line click error with the error's exit status."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except RobogradeError as exc:
            if isinstance(exc, PackGivenError) and exc.command is None:  # a pack where a problem file is needed
                context = click.get_current_context(silent=True)
                exc = PackGivenError(exc.source, context.info_name if context is not None else None)
            error = InputError(printable(str(exc), multiline=True))  # messages may quote a submission
            error.exit_code = exc.exit_code
            raise error from None

    return wrapper


def error_json(exc: RobogradeError) -> str:
    """``{"error": {...}}``: what `check --format json` prints when its input cannot be used."""
    return json.dumps({"error": error_data(exc)}, indent=2, ensure_ascii=False) + "\n"


def _assignments(values: tuple[str, ...]) -> dict[str, str]:
    out = {}
    for item in values:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise click.BadParameter(f"expected NAME=VALUE, got {item!r}", param_hint="--at")
        if name.strip() in out:
            raise click.BadParameter(f"{name.strip()} is given twice", param_hint="--at")
        out[name.strip()] = value.strip()
    return out


def _secret_file(command):
    """The --secret-file option: the course secret that draws each student's version of a varied problem."""
    return click.option(
        "--secret-file", type=click.Path(dir_okay=False), default=None, metavar="FILE",
        help="The course secret for per-student versions of varied problems [default: $ROBOGRADE_SECRET].",
    )(command)


def _version(spec: ProblemSpec, student: str | None, secret_file: str | None) -> tuple[ProblemSpec, str | None]:
    """The problem to work on, ``student``'s version of a varied problem or else the problem, and
    what to say about it on stderr once the work has succeeded (None: nothing)."""
    from .variants import load_secret, variant, varies

    if student is None:
        if not spec.variation:
            return spec, None
        names = ", ".join(p.name for p in spec.variation)
        return spec, (f"note: {names} {varies(spec)} per student; this is the problem in symbols (--student ID gives one "
                      "student's version)")
    version = variant(spec, load_secret(secret_file), student)
    said = f"the version of student {printable(version.student)}: {version.label}" if version.values else None
    return version.problem, said


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="robograde")
def cli():
    """Grade and check robot-manipulator dynamics coursework (Craig's conventions)."""


@cli.command("solve")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--question", "-q", "questions", multiple=True, metavar="ID", help="Solve only this question (repeatable).")
@click.option(
    "--format", "-f", "fmt", type=click.Choice(["text", "latex", "json", "yaml", "html"]), default="text", show_default=True,
    help="html: a self-contained page, the mathematics as MathML.",
)
@click.option("--at", "at", multiple=True, metavar="NAME=VALUE", help="Substitute a value (repeatable).")
@click.option("--budget", type=float, default=60.0, show_default=True,
              help="Safety limit in seconds per entry. Simplification is bounded by counted work, so a key prints "
                   "the same on every machine; an entry stopped by this limit instead stays exact, with a note.")
@click.option("--fragment", is_flag=True, help="With --format latex: only the body, to \\input into a document.")
@click.option("--student", metavar="ID", help="Solve this student's version of a varied problem.")
@_secret_file
@reports_errors
def solve_command(problem, questions, fmt, at, budget, fragment, student, secret_file):
    """Print the answer key of PROBLEM (a problem YAML file)."""
    from .engine.answers import QuestionError
    from .packfile import NO_KEY, is_pack
    from .report import solution_json, solution_latex, solution_text, solution_yaml
    from .solving import parse_values, solve
    from .spec import ProblemSpec

    if is_pack(problem):
        if not os.path.lexists(problem):
            raise InputError(f"{printable(problem)}: no such file")
        raise InputError(f"{printable(problem)}: {NO_KEY} (a sealed pack holds values at its points, never the answers; "
                         "solve needs the problem file)")
    spec, note = _version(ProblemSpec.from_file(problem), student, secret_file)
    try:
        solution = solve(spec, list(questions) or None, parse_values(spec, _assignments(at)), budget=budget)
    except QuestionError as exc:  # a question undefined for its robot (a pose without values...): the problem file's error
        raise exc.located(spec.source) from None
    if note:  # said only when there is a key to say it about
        click.echo(note, err=True)
    if fmt == "html":
        from .html import solution_page as render
    else:
        whose = student.strip() if student else None  # a student's key is that student's complete submission
        render = {"text": solution_text, "latex": functools.partial(solution_latex, fragment=fragment),
                  "json": functools.partial(solution_json, student=whose),
                  "yaml": functools.partial(solution_yaml, student=whose)}[fmt]
    click.echo(render(solution), nl=False)


@cli.command("check")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.argument("submission", type=click.Path(dir_okay=False))
@click.option("--format", "-f", "fmt", type=click.Choice(["text", "json", "html"]), default="text", show_default=True,
              help="html: a self-contained page, each entry rendered as read (MathML).")
@click.option("--reveal/--no-reveal", default=False, show_default=True, help="Show the expected answers of wrong entries.")
@click.option("--color/--no-color", default=None, help="Colour the text report (default: when on a terminal).")
@click.option("--student", metavar="ID", help="Grade against this student's version of a varied problem "
              "[default: the submission's student: key].")
@click.option("--cache", "cache_dir", type=click.Path(file_okay=False), default=None,
              help="Cache folder: reference answers, proof outcomes and remembered checks [default: ~/.cache/robograde].")
@click.option("--no-cache", is_flag=True, help="Derive and decide everything again; read and write no cache.")
@_secret_file
@reports_errors
def check_command(problem, submission, fmt, reveal, color, student, cache_dir, no_cache, secret_file):
    """Check SUBMISSION against PROBLEM (a problem file, or a sealed pack from `robograde seal`).
    Exit 0 when all correct, 1 when not, 2 on unusable input.

    A problem that varies per student is checked against one student's version (--student, else
    the submission's student: key), drawn with the course secret; the report says whose. A check
    of files checked before with the same options prints what it printed then, from the cache.
    """
    use_color = sys.stdout.isatty() if color is None else color
    memo = CheckMemo.open(None if no_cache else cache_dir or _default_cache())
    options = {"fmt": fmt, "reveal": reveal, "color": use_color, "student": student}
    key = memo.key(problem, submission, secret_file=secret_file, **options)
    output = memo.get(key)
    if output is None:
        output = _check_output(problem, submission, fmt, reveal, use_color, student, secret_file, memo.store.folder)
        if output.lasting and memo.key(problem, submission, secret_file=secret_file, **options) == key:
            memo.put(key, output)  # (not when a file changed while it was checked)
    for line in [f"warning: {w}" for w in memo.warnings] + list(output.notes):
        click.echo(line, err=True)
    if output.stdout:
        click.echo(output.stdout, nl=False, color=use_color)
    if output.error is not None:
        error = InputError(output.error)
        error.exit_code = output.exit_code
        raise error
    sys.exit(output.exit_code)


def _check_output(problem, submission, fmt, reveal, use_color, student, secret_file, cache_dir) -> CheckOutput:
    """What `check` prints, computed (not ``lasting`` when it must not be remembered: a timeout)."""
    from .compare import ProblemReference
    from .errors import ResourceLimitError
    from .grade import check_file
    from .pack import check_pack, is_pack, read_pack
    from .refcache import ReferenceCache
    from .report import result_json, result_text
    from .spec import ProblemSpec
    from .variants import load_secret

    notes = []  # what it says on stderr besides an error (remembered with the output)
    try:
        if is_pack(problem):  # a sealed pack (robograde seal): graded at its points, nothing revealed
            reference, result = None, check_pack(read_pack(problem), submission, student=student)
            if reveal:
                notes.append("note: --reveal has no effect with a sealed pack: it holds no answers to show")
        else:
            spec = ProblemSpec.from_file(problem, submission=submission)
            if cache_dir is not None:  # the same reference cache (and proof store) as grade's
                cache = ReferenceCache(cache_dir)
                reference = cache.reference(spec)[0]
                for warning in cache.warnings:
                    click.echo(f"warning: {warning}", err=True)
            else:  # an html page renders revealed entries from it
                reference = ProblemReference(spec) if fmt == "html" else None
            result = check_file(spec, submission, reveal=reveal, reference=reference, student=student,
                                secret=load_secret(secret_file) if spec.variation else None)
            if reference is not None and result.variant is not None:  # the version's reference (kept by the problem's)
                reference = reference.specialise(result.variant.problem, result.variant.values)
    except RobogradeError as exc:
        # tools get something to read on stdout (json), people the message on stderr
        return CheckOutput(error_json(exc) if fmt == "json" else "", printable(str(exc), multiline=True), exc.exit_code,
                           tuple(notes), lasting=not isinstance(exc, ResourceLimitError))
    if fmt == "json":
        text = result_json(result)
    elif fmt == "html":
        from .html import result_page

        text = result_page(result, reference=reference, reveal=reveal)
    else:
        text = result_text(result, color=use_color)
    return CheckOutput(text, None, 0 if result.all_correct else 1, tuple(notes))


@cli.command("seal")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--output", "-o", required=True, type=click.Path(dir_okay=False, writable=True),
              help="The pack to write (e.g. hw4.rgpack; a name ending in .gz is gzip-compressed).")
@click.option("--student", metavar="ID", help="Seal this student's version of a varied problem.")
@_secret_file
@reports_errors
def seal_command(problem, output, student, secret_file):
    """Write a sealed self-check pack of PROBLEM: `check PACK ANSWERS` works without the answer key.

    The pack holds the problem's notation and the correct answers' values at its own sample
    points, not the answer expressions; the key can be fitted from them, so it is a self-check,
    not a secure one (docs/packs.md says what it protects and what not).
    """
    from .pack import seal, seal_notes, write_pack
    from .spec import ProblemSpec
    from .variants import load_secret

    spec = ProblemSpec.from_file(problem)
    doc = seal(spec, student=student, secret=load_secret(secret_file) if spec.variation and student is not None else None)
    for note in seal_notes(spec, student=student):
        click.echo(printable(note), err=True)
    write_pack(doc, output)
    whose = f" (the version of student {printable(doc['variant']['student'])})" if "variant" in doc else ""
    click.echo(f"wrote {printable(output)}: {spec.id}{whose}, {len(doc['questions'])} questions, no answer key", err=True)


@cli.command("template")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--output", "-o", type=click.Path(dir_okay=False, writable=True), help="Write here instead of stdout.")
@click.option("--student", metavar="ID", help="The template of this student's version of a varied problem.")
@click.option("--cache", "cache_dir", type=click.Path(file_okay=False), default=None,
              help="Cache folder: the templates made before, as check keeps its checks [default: ~/.cache/robograde].")
@click.option("--no-cache", is_flag=True, help="Make the template again; read and write no cache.")
@_secret_file
@reports_errors
def template_command(problem, output, student, cache_dir, no_cache, secret_file):
    """Write a blank submission for PROBLEM: the questions, their shapes and the symbols allowed.
    No answer is derived; the template of a problem made before is read from the cache."""
    memo = CheckMemo.open(None if no_cache else cache_dir or _default_cache(), kind="templates")
    key = memo.key(problem, secret_file=secret_file, student=student)
    remembered = memo.get(key)
    if remembered is not None:
        text = remembered.stdout
    else:
        text = _template_text(problem, student, secret_file)
        if memo.key(problem, secret_file=secret_file, student=student) == key:
            memo.put(key, CheckOutput(text, None, 0))
    for line in memo.warnings:
        click.echo(f"warning: {line}", err=True)
    if output:
        try:
            with open(output, "w", encoding="utf-8") as handle:
                handle.write(text)
        except OSError as exc:
            raise InputError(f"{output}: cannot write the template: {exc.strerror or exc}") from None
    else:
        click.echo(text, nl=False)


def _template_text(problem, student, secret_file) -> str:
    from .pack import is_pack, read_pack
    from .report import template_yaml
    from .spec import ProblemSpec
    from .variants import load_secret, variant, varies

    pack = read_pack(problem) if is_pack(problem) else None
    spec = pack.problem if pack is not None else ProblemSpec.from_file(problem)
    if pack is not None and pack.variant is not None and student is None:  # sealed for one student: their id and numbers
        notes = (f"The version of student {pack.variant.student}: {pack.variant.label}",)
        return template_yaml(spec, student=pack.variant.student, notes=notes)
    if student is not None:
        version = variant(spec, load_secret(secret_file), student)
        notes = (f"The version of student {version.student}: {version.label}",) if version.values else ()
        return template_yaml(version.problem, student=version.student, notes=notes)
    if spec.variation:
        names = ", ".join(p.name for p in spec.variation)
        return template_yaml(spec, notes=(f"{names} {varies(spec)} per student: each student's template comes from "
                                          "robograde template --student ID (their values replace the symbols)",))
    return template_yaml(spec)


def _shard(value: str | None) -> tuple[int, int] | None:
    if value is None:
        return None
    k, sep, n = value.partition("/")
    if not (sep and k.isdigit() and n.isdigit() and 1 <= int(k) <= int(n)):
        raise click.BadParameter(f"expected K/N with 1 <= K <= N, got {value!r}", param_hint="--shard")
    return int(k), int(n)


def _fail_under(value: str | None):
    """--fail-under: points (12.5) or a percentage of the maximum (80%)."""
    if value is None:
        return None
    text = value.strip()
    try:
        limit = (float(text[:-1]) / 100, True) if text.endswith("%") else (float(text), False)
    except ValueError:
        limit = (math.nan, False)
    if not math.isfinite(limit[0]):
        raise click.BadParameter(f"expected points or a percentage, got {value!r}", param_hint="--fail-under")
    return limit


def _below(records, layout, threshold) -> list[str]:
    from .gradebook import totals

    if threshold is None:
        return []
    limit, relative = threshold
    out = []
    for r in records:
        score, max_score = totals(r, layout)
        if (score / max_score if relative and max_score else score) < limit:
            out.append(r["student"])
    return out


def _quiet_progress():
    return bool(os.environ.get("CI")) or not sys.stderr.isatty()


@contextlib.contextmanager
def _progress(total: int):
    with click.progressbar(length=total, label="grading", file=sys.stderr) as bar:
        yield bar.update


class _Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: stop the workers, keep what was graded."""


@contextlib.contextmanager
def _terminate_like_interrupt():
    """While the block runs, SIGTERM (``kill``, a CI job cancelled) stops it like Ctrl-C."""

    def on_term(signum, frame):
        raise _Terminated()

    try:
        previous = signal.signal(signal.SIGTERM, on_term)
    except ValueError:  # not the main thread: leave SIGTERM alone
        previous = None
    try:
        yield
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


@cli.command("grade")
@click.argument("problems", nargs=-1, required=True, type=click.Path(exists=True))
@click.option("--submissions", "-s", required=True, type=click.Path(exists=True, file_okay=False), help="One folder (or file) per student.")
@click.option("--roster", type=click.Path(exists=True, dir_okay=False), help="Roster CSV (robograde, Canvas or Moodle export) naming the students.")
@click.option("--out", "-o", required=True, type=click.Path(file_okay=False), help="Output folder (re-runs resume here).")
@click.option("--jobs", "-j", type=click.IntRange(1), default=None, help="Worker processes [default: all cores].")
@click.option("--junit", type=click.Path(dir_okay=False), help="Also write JUnit XML here.")
@click.option("--gradescope", type=click.Path(dir_okay=False), help="Also write Gradescope's results.json here (one student).")
@click.option("--fail-under", "fail_under", metavar="SCORE", help="Exit 1 if a student's total is below SCORE (points, or N%).")
@click.option("--shard", metavar="K/N", help="Grade only the K-th of N deterministic shares of the students.")
@click.option("--student", metavar="ID", help="The submissions folder is this one student's work (e.g. their repository).")
@click.option("--reveal/--no-reveal", default=False, show_default=True,
              help="Write the expected answers of wrong entries into the feedback (after the deadline; a problem "
                   "with reveal: false never shows them). Changing it regrades everyone.")
@click.option("--fresh", is_flag=True, help="Regrade everything instead of resuming.")
@click.option("--cache", "cache_dir", type=click.Path(file_okay=False), default=None, help="Reference cache folder [default: ~/.cache/robograde].")
@click.option("--time-limit", type=click.FloatRange(min=0, min_open=True), default=60.0, show_default=True, help="Seconds per step: reading one submission file, grading one problem (held within 10%).")
@click.option("--memory-mb", type=click.IntRange(min=256), default=4096, show_default=True, help="Memory limit per worker process.")
@click.option("--max-files", type=click.IntRange(min=1), default=MAX_FILES_PER_STUDENT, show_default=True,
              help="Submission files one student may hand in (beyond: that student's work is unusable).")
@click.option("--max-mb", type=click.FloatRange(min=0, min_open=True), default=MAX_BYTES_PER_STUDENT / 2**20, show_default=True,
              help="Megabytes of submission files one student may hand in.")
@_secret_file
@reports_errors
def grade_command(problems, submissions, roster, out, jobs, junit, gradescope, fail_under, shard, student, reveal, fresh, cache_dir,
                  time_limit, memory_mb, max_files, max_mb, secret_file):
    """Grade a class: every student in --submissions against every PROBLEM (files or folders).

    Every file under --submissions is graded or listed (summary.md, summary.json and
    stderr) with the reason it is not. A problem that varies per student is graded in each
    student's own version (drawn with the course secret: --secret-file or $ROBOGRADE_SECRET). Exit 0 when the run completed (even with wrong
    answers), 1 when --fail-under is given and some student is below it, 2 on unusable input.
    """
    from .gradebook import accounting_lines, grade_and_report, plural
    from .variants import load_secret

    threshold = _fail_under(fail_under)
    try:
        with _terminate_like_interrupt():
            run, records, layout = grade_and_report(
                problems, submissions, out, roster=roster, shard=_shard(shard), student=student, junit=junit, gradescope=gradescope,
                progress_factory=None if _quiet_progress() else _progress,
                jobs=jobs, fresh=fresh, cache_dir=cache_dir or _default_cache(), time_limit=time_limit, memory_mb=memory_mb,
                max_files=max_files, max_bytes=int(max_mb * 2**20), secret=load_secret(secret_file), reveal=reveal,
            )
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, _Terminated)
        kept = len(list((Path(out) / "records").glob("*.json")))
        click.echo(f"{'terminated' if terminated else 'interrupted'}: {plural(kept, 'graded student')} "
                   f"{'is' if kept == 1 else 'are'} kept in {out}; run the same command again to finish", err=True)
        sys.exit(143 if terminated else 130)
    for warning in run.warnings:
        click.echo(f"warning: {warning}", err=True)
    for line in accounting_lines(out):
        click.echo(line, err=True)
    if run.removed:
        click.echo(f"removed the records of {plural(len(run.removed), 'student')} no longer in the class: {', '.join(run.removed[:20])}", err=True)
    unusable = sum(1 for r in records if r["errors"])
    click.echo(
        f"graded {plural(run.graded, 'student')}, reused {run.reused} from the previous run, "
        f"{plural(unusable, 'student')} with unusable files, in {run.seconds:.1f} s; wrote {os.path.join(out, 'grades.csv')}"
    )
    _exit_if_below(records, layout, threshold, fail_under)


def _exit_if_below(records, layout, threshold, fail_under: str | None) -> None:
    """--fail-under: name the students below it (the first 20) and exit 1, or return."""
    from .gradebook import plural

    below = _below(records, layout, threshold)
    if below:
        more = f" and {len(below) - 20} more" if len(below) > 20 else ""
        click.echo(f"{plural(len(below), 'student')} below {fail_under}: {', '.join(below[:20])}{more}", err=True)
        sys.exit(1)


@cli.command("merge")
@click.argument("outs", nargs=-1, required=True, type=click.Path(exists=True, file_okay=False))
@click.option("--out", "-o", "into", required=True, type=click.Path(file_okay=False), help="Folder for the combined outputs.")
@click.option("--jobs", "-j", type=click.IntRange(1), default=None, help="Worker processes [default: all cores].")
@click.option("--junit", type=click.Path(dir_okay=False), help="Also write JUnit XML here.")
@click.option("--fail-under", "fail_under", metavar="SCORE", help="Exit 1 if a student's total is below SCORE.")
@reports_errors
def merge_command(outs, into, jobs, junit, fail_under):
    """Combine the output folders of sharded `grade` runs (OUTS) into one.

    The records are read back and the reports rendered by --jobs processes (1: in this
    process); the outputs are the same bytes whatever --jobs.
    """
    from .gradebook import accounting_lines, merge_outputs, plural

    threshold = _fail_under(fail_under)
    records, layout, notes = merge_outputs(outs, into, junit=junit, jobs=jobs)
    for line in notes + accounting_lines(into):
        click.echo(line, err=True)
    click.echo(f"merged {plural(len(records), 'student')} from {plural(len(outs), 'folder')} into {into}")
    _exit_if_below(records, layout, threshold, fail_under)


@cli.command("export")
@click.argument("out_dir", type=click.Path(exists=True, file_okay=False))
@click.option("--lms", required=True, type=click.Choice(["canvas", "moodle", "blackboard"]), help="The LMS whose import format to write.")
@click.option("--roster", required=True, type=click.Path(exists=True, dir_okay=False),
              help="The LMS's own export of the course's students (Canvas gradebook, Moodle export, Grade Center download).")
@click.option("--assignment", metavar="NAME", help="The assignment's column header [default: the problem ids joined by ' + '].")
@click.option("--missing", type=click.Choice(["blank", "zero"]), default="blank", show_default=True,
              help="What a roster student without a submission gets.")
@click.option("--problem", "problems", multiple=True, metavar="ID",
              help="Score only this problem of the run (repeatable) [default: every problem of the run].")
@click.option("--output", "-o", required=True, type=click.Path(dir_okay=False), help="The CSV file to write.")
@reports_errors
def export_command(out_dir, lms, roster, assignment, missing, problems, output):
    """Write the scores of OUT_DIR (a grade or merge output folder) in an LMS's gradebook import format.

    One row per roster student. Exit 0 when every graded student is in the file, 1 when the file
    is written but some graded student is not in it (not on the roster: listed on stderr), 2 on
    unusable input (nothing written).
    """
    from .gradebook import plural
    from .lmsexport import LmsExport, write_export

    export = LmsExport.from_output(out_dir, lms=lms, roster=roster, assignment=assignment, missing=missing,
                                   problems=tuple(dict.fromkeys(problems)))
    write_export(export, output)
    for line in export.notes():
        click.echo(line, err=True)
    click.echo(f"wrote {output}: {plural(len(export.scored), 'student')} scored, {len(export.missing)} without a submission, "
               f"{len(export.left_out)} left out ({lms}, column {printable(export.assignment)!r}, out of {export.points_possible:g})")
    if export.left_out:
        sys.exit(1)


def _default_cache() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "robograde")


# sheet and draw import their modules when run: matplotlib is loaded only for a picture.


@cli.command("sheet")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--format", "-f", "fmt", type=click.Choice(["md", "html", "latex"]), default=None,
              help="Sheet format [default: from the -o extension (.md, .html, .tex), else md].")
@click.option("--pose", "pose", multiple=True, metavar="NAME=VALUE",
              help="Draw the arm with this joint value or length (repeatable; e.g. theta1=30deg, d2=0.5) [default: zero pose].")
@click.option("--output", "-o", type=click.Path(dir_okay=False), help="Write here (md and latex also write their picture beside it).")
@click.option("--student", default=None, metavar="ID", help="The sheet of this student's version of a varied problem.")
@_secret_file
@reports_errors
def sheet_command(problem, fmt, pose, output, student, secret_file):
    """Write the problem sheet of PROBLEM for students: DH table, parameters, links, a drawing, the questions."""
    from .sheet import make_sheet
    from .spec import ProblemSpec
    from .variants import load_secret, variant

    spec = ProblemSpec.from_file(problem)
    version = None
    if student is not None:
        version = variant(spec, load_secret(secret_file) if spec.variation else None, student)
        click.echo(f"the version of student {printable(version.student)}: {version.label}" if version.values else
                   f"note: nothing in {printable(spec.id)} varies per student; this is the sheet every student gets", err=True)
    sheet = make_sheet(spec, fmt, pose, output, version=version)
    if output is None:
        click.echo(sheet.text, nl=False)
    else:
        click.echo(f"wrote {', '.join(str(f) for f in sheet.files)}")


@cli.command("draw")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--pose", "pose", multiple=True, metavar="NAME=VALUE",
              help="A joint value or length (repeatable; e.g. theta1=30deg, d2=0.5) [default: zero pose].")
@click.option("--output", "-o", required=True, type=click.Path(dir_okay=False), help="The picture: a .png, .svg or .pdf file.")
@reports_errors
def draw_command(problem, pose, output):
    """Draw the arm of PROBLEM with Craig's frames {0}..{N}, its joint axes and tool point."""
    from .draw import draw
    from .spec import ProblemSpec

    click.echo(f"wrote {draw(ProblemSpec.from_file(problem), output, pose)}")


@cli.command("variant")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--student", required=True, metavar="ID", help="Whose version.")
@click.option("--output", "-o", type=click.Path(dir_okay=False, writable=True), help="Write here instead of stdout.")
@_secret_file
@reports_errors
def variant_command(problem, student, output, secret_file):
    """Write student ID's version of PROBLEM: a problem file with that student's numbers.

    The varied values are listed in its header; the instructor's feedback rules and tests are
    left out. The same student always gets the same numbers (for the same course secret).
    """
    from .spec import ProblemSpec
    from .variants import load_secret, variant

    spec = ProblemSpec.from_file(problem)
    version = variant(spec, load_secret(secret_file) if spec.variation else None, student)
    version.problem  # noqa: B018 (refuses a version that is not a valid problem)
    text = version.student_file()
    if output:
        try:
            with open(output, "w", encoding="utf-8") as handle:
                handle.write(text)
        except OSError as exc:
            raise InputError(f"{output}: cannot write the student's problem: {exc.strerror or exc}") from None
        click.echo(f"wrote {output}" + (f" ({version.label})" if version.values else " (nothing varies)"), err=True)
    else:
        click.echo(text, nl=False)


@cli.command("verify")
@click.argument("problems", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--tests", "tests_file", type=click.Path(exists=True, dir_okay=False), help="More question tests (a YAML file).")
@click.option("--variants", type=click.IntRange(1, 1000), default=20, show_default=True,
              help="How many students' versions of a varied problem to verify.")
@click.option("--student", "students", multiple=True, metavar="ID", help="Verify this student's version (repeatable).")
@_secret_file
@reports_errors
def verify_command(problems, tests_file, variants, students, secret_file):
    """Verify PROBLEMS before release: the key, the physics, and the question tests.

    Exit 0 when every check and test passes, 1 when one fails, 2 on unusable input.
    """
    from .variants import load_secret
    from .verify import report_text, verify_file

    secret = load_secret(secret_file)
    reports = [verify_file(p, secret=secret, variants=variants, students=students, tests_file=tests_file,
                           several=len(problems) > 1) for p in problems]
    click.echo(report_text(reports), nl=False)
    sys.exit(0 if all(r.ok for r in reports) else 1)


@cli.command("gradescope")
@click.argument("problems", nargs=-1, required=True, type=click.Path(exists=True))
@click.option("--output", "-o", required=True, type=click.Path(dir_okay=False), help="The autograder zip to write.")
@click.option("--visibility", type=click.Choice(["visible", "after_due_date", "after_published", "hidden"]), default="visible",
              show_default=True, help="When students see the results (Gradescope's visibility setting).")
@click.option("--format", "-f", "fmt", type=click.Choice(["md", "html"]), default="md", show_default=True,
              help="The format of each question's output (html: entries as read, rendered as MathML).")
@click.option("--student-field", type=click.Choice(["email", "sid", "id"]), default="email", show_default=True,
              help="Which field of submission_metadata.json's users[0] is the student id (it draws varied versions).")
@click.option("--pin-dependencies/--no-pin-dependencies", default=True, show_default=True,
              help="Install the same versions of sympy, numpy... as here (constraints.txt in the zip).")
@click.option("--max-files", type=click.IntRange(min=1), default=MAX_FILES_PER_STUDENT, show_default=True,
              help="A submission of more files is not graded (none of it read).")
@click.option("--max-mb", type=click.FloatRange(min=0, min_open=True), default=MAX_BYTES_PER_STUDENT / 2**20, show_default=True,
              help="A submission of more megabytes in all is not graded (none of it read).")
@_secret_file
@reports_errors
def gradescope_command(problems, output, visibility, fmt, student_field, pin_dependencies, max_files, max_mb, secret_file):
    """Build a Gradescope autograder zip that grades PROBLEMS (files or folders) with robograde.

    The zip holds setup.sh, run_autograder, a robograde wheel, the problems (and the course
    secret, for varied problems); students never see them. Upload it as the assignment's
    autograder.
    """
    from .gradebook import plural
    from .gradescope import build_autograder
    from .variants import load_secret

    build = build_autograder(problems, output, secret=load_secret(secret_file), visibility=visibility, output_format=fmt,
                             student_field=student_field, pin_dependencies=pin_dependencies, max_files=max_files,
                             max_bytes=int(max_mb * 2**20))
    ids = ", ".join(p.id for p in build.config.problems)
    click.echo(f"wrote {output} ({plural(len(build.config.problems), 'problem')}: {ids}; robograde {build.config.robograde}; "
               f"sha256 {build.sha256[:12]})")


@cli.command("autograde", hidden=True)
@click.option("--root", type=click.Path(file_okay=False), default=None,
              help="The autograder root [default: $ROBOGRADE_AUTOGRADER_ROOT, else /autograder].")
@click.option("--prepare", is_flag=True, help="At setup: check the installation and solve the reference answers once.")
@reports_errors
def autograde_command(root, prepare):
    """Run inside a Gradescope autograder built by `robograde gradescope` (its scripts call this)."""
    from .gradescope_run import prepare as prepare_autograder, run_autograder

    if prepare:
        for line in prepare_autograder(root):
            click.echo(line)
    else:
        run_autograder(root, log=click.echo)


#: Thread counts of the numeric libraries numpy may load, unless the user set them: one thread.
#: Every array robograde computes is small (a 6x6 matrix at 96 points), so threads only cost
#: start-up (OpenBLAS starts one per core when numpy is imported, ~50 ms of CPU here), and a
#: reduction split across a machine's threads may round differently from one split across
#: another's: one thread computes the same numbers on every machine. `grade --jobs` runs processes.
_ONE_THREAD = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def main(argv=None):
    """Entry point of the ``robograde`` console script (numeric libraries on one thread, see _ONE_THREAD)."""
    for name in _ONE_THREAD:
        os.environ.setdefault(name, "1")
    return cli.main(args=argv, prog_name="robograde")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

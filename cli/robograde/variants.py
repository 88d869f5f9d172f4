"""Per-student variants of a problem: a secret, a deterministic draw, and substitution.

A parameter declared with ``vary:`` (``l1: {vary: [0.5, 1.5], step: 0.05}`` or
``l1: {vary: {choices: [0.6, 0.8, 1.0]}}``) is a number in each student's version
of the problem. Which number is a pure function of the course secret, the problem
id, the student id and the parameter's name::

    message = b"robograde-variant/1" NUL problem-id NUL student-id NUL parameter-name   (UTF-8)
    k       = int.from_bytes(HMAC-SHA256(secret, message)[:8], "big") mod (number of values)
    value   = the k-th value: low + k * step on a grid, or choices[k]

(an e-mail address as student id is case-folded first: ``Ann@Uni.EDU`` and ``ann@uni.edu`` are
one student) so a student gets the same numbers every time and on every machine, and nobody can
tell another student's numbers without the secret. The secret is the stripped bytes
of ``--secret-file FILE`` or of the environment variable ``ROBOGRADE_SECRET``;
without one a varied problem is refused (never silently the same for everyone).

A student's version is the problem file with the numbers substituted, entry by
entry through the whitelist parser (never as text), and validated again as a
problem in its own right (:class:`Variant`). Its digest keys its reference answers.
"""

from __future__ import annotations

import copy
import hashlib
import hmac
import os
import unicodedata
from dataclasses import dataclass
from decimal import Decimal, localcontext
from functools import cached_property
from typing import Any, Mapping, Sequence

import sympy as sp
import yaml

from .errors import Complaint, SpecError
from .safeexpr import Formula, parse_formula
from .spec import ProblemSpec, rule_formula

__all__ = [
    "MIN_SECRET_CHARS",
    "SECRET_ENV",
    "VERIFY_SECRET",
    "Variant",
    "draw",
    "draw_index",
    "load_secret",
    "require_secret",
    "sample_students",
    "substitute_formula",
    "value_text",
    "variant",
]

#: The environment variable holding the course secret (the secret itself, not a file name).
SECRET_ENV = "ROBOGRADE_SECRET"
#: A shorter secret could be found by trying: a student knows their own numbers.
MIN_SECRET_CHARS = 16
#: The domain of the HMAC message (a new draw definition would get a new one).
DOMAIN = b"robograde-variant/1"
#: The secret `robograde verify` samples variants with when no course secret is given
#: (it only tests the problem over its variants; no student is given these).
VERIFY_SECRET = b"robograde verify: sample variants"
#: A `student:` key as `robograde template` writes it: no student.
TEMPLATE_STUDENT = "your-id"


def load_secret(secret_file: str | os.PathLike | None = None, *, environ: Mapping[str, str] | None = None) -> bytes | None:
    """The course secret: the stripped content of ``secret_file``, else of ``$ROBOGRADE_SECRET``;
    None when neither is given. A secret that is empty or shorter than :data:`MIN_SECRET_CHARS`
    characters is refused."""
    environ = os.environ if environ is None else environ
    if secret_file is not None:
        where, path = os.fspath(secret_file), ("--secret-file",)
        try:
            with open(secret_file, "rb") as handle:
                data = handle.read(64 * 1024 + 1)
        except OSError as exc:
            raise SpecError.at(where, path, f"cannot read the course secret: {exc.strerror or exc}") from None
        if len(data) > 64 * 1024:
            raise SpecError.at(where, path, "is larger than 64 KiB; a course secret is one line of text")
    elif environ.get(SECRET_ENV):
        where, path, data = None, (SECRET_ENV,), environ[SECRET_ENV].encode("utf-8", "surrogateescape")
    else:
        return None
    secret = data.strip()
    if len(secret) < MIN_SECRET_CHARS:
        raise SpecError.at(
            where, path, f"the course secret is {len(secret)} characters long; use at least {MIN_SECRET_CHARS} "
            "(a short one could be guessed from one student's numbers), e.g. the output of "
            "python3 -c 'import secrets; print(secrets.token_hex(32))'",
        )
    return secret


def require_secret(problem: ProblemSpec, secret: bytes | None) -> bytes | None:
    """``secret``, or the error saying a varied problem needs one (None for a problem that does not vary)."""
    varied = problem.variation
    if not varied:
        return secret
    if secret is None:
        names = ", ".join(p.name for p in varied)
        raise SpecError.at(
            problem.source, ("parameters", varied[0].name, "vary"),
            f"{names} {'varies' if len(varied) == 1 else 'vary'} per student: give the course secret with "
            f"--secret-file FILE or in the environment variable {SECRET_ENV} (without it every student would "
            "get the same numbers, so robograde refuses)",
        )
    return secret


def _student(student: Any, problem: ProblemSpec) -> str:
    text = "" if student is None else str(student).strip()
    if not text or text == TEMPLATE_STUDENT:
        raise SpecError.at(
            problem.source, ("parameters", problem.variation[0].name, "vary"),
            "this problem varies per student: say whose version it is (--student ID, or student: ID in the submission)",
        )
    return text


def varies(problem: ProblemSpec) -> str:
    """'varies' when one parameter of ``problem`` varies per student, 'vary' for several (for messages)."""
    return "varies" if len(problem.variation) == 1 else "vary"


def draw_key(student: str) -> str:
    """The student id a version is drawn from: the id in Unicode NFC, case-folded, each run of white
    space one space, none around it (``Ann@Uni.EDU`` is ``ann@uni.edu``, ``Cyd  Charisse`` is
    ``cyd charisse``). LMSs and Gradescope do not keep an id's letter case, and grade matches a
    file's ``student:`` key to a student's names ignoring case and spacing: so one name is one
    version, however it is typed (a student cannot choose among spellings of their own name)."""
    return " ".join(unicodedata.normalize("NFC", student).casefold().split())


def draw_index(secret: bytes, problem_id: str, student: str, name: str, count: int) -> int:
    """The index of a varied parameter's value for one student (see the module docstring; the
    student id is :func:`draw_key`'s)."""
    student = draw_key(student)
    message = b"\x00".join((DOMAIN, problem_id.encode("utf-8"), student.encode("utf-8", "surrogatepass"), name.encode("utf-8")))
    digest = hmac.new(secret, message, hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big") % count


def draw(problem: ProblemSpec, secret: bytes, student: str) -> tuple[tuple[str, sp.Expr], ...]:
    """The varied parameters' values for ``student``: (name, exact value), in name order."""
    return tuple(
        (p.name, p.vary.value(draw_index(secret, problem.id, student, p.name, p.vary.count)))
        for p in problem.variation
    )


def _decimal(value: sp.Rational) -> str | None:
    """A rational as the exact decimal it is (17/20 -> '0.85'), or None when it has no finite one."""
    q = int(value.q)
    for f in (2, 5):
        while q % f == 0:
            q //= f
    if q != 1:
        return None
    with localcontext() as ctx:
        ctx.prec = 200
        text = format(Decimal(int(value.p)) / Decimal(int(value.q)), "f")
    return text.rstrip("0").rstrip(".") if "." in text else text


def formula_text(value: sp.Expr) -> str:
    """A value as an expression robograde reads back exactly: 0.85, 1/3, 7*pi/36."""
    if value.is_Rational:
        return _decimal(value) or f"{value.p}/{value.q}"
    return sp.sstr(value)


def value_text(value: sp.Expr, degrees: bool = False) -> str:
    """A value as shown to people: 0.85, 1/3, or for a parameter varied in degrees 35deg."""
    if degrees:
        ratio = sp.nsimplify(value * 180 / sp.pi)
        if ratio.is_Rational:
            return f"{formula_text(ratio)}deg"
    return formula_text(value)


def _get(doc: Any, path: Sequence) -> Any:
    for part in path:
        doc = doc[part]
    return doc


def _set(doc: Any, path: Sequence, value: Any) -> None:
    _get(doc, path[:-1])[path[-1]] = value


def _reread(text: str, mode: str, problem: ProblemSpec) -> Formula:
    """An entry of the problem file read as the problem's validation read it."""
    if mode == "rule":
        return rule_formula(text, problem.robot, problem.aliases)
    return parse_formula(text, degrees=mode == "angle")


def _substituted(problem: ProblemSpec, values: Sequence[tuple[str, sp.Expr]]) -> dict:
    """The problem's YAML data with each varied parameter replaced by its value, entry by entry."""
    doc = copy.deepcopy(problem.document)
    replacements = {name: parse_formula(formula_text(v)) for name, v in values}
    uses = dict(problem.uses)
    todo: dict[tuple, str] = {}
    for name in replacements:
        for path, mode in uses.get(name, ()):
            todo.setdefault(tuple(path), mode)
    for path, mode in sorted(todo.items(), key=lambda kv: [str(p) for p in kv[0]]):
        leaf = _get(doc, path)
        text = repr(leaf) if isinstance(leaf, float) else str(leaf)
        _set(doc, path, _yaml_value(str(_reread(text, mode, problem).substitute(replacements))))
    params = doc.get("parameters")
    if isinstance(params, dict):
        for name in replacements:
            params.pop(name, None)
    aliases = doc.get("aliases")
    if isinstance(aliases, dict):
        for alias in [a for a, target in aliases.items() if target in replacements]:
            del aliases[alias]
        if not aliases:
            del doc["aliases"]
    doc.pop("tests", None)  # test answers are the instructor's; robograde verify runs them on each variant
    return doc


def _yaml_value(text: str) -> Any:
    """An entry as YAML writes it: a plain number where the text is one (``a: 1.3``), else the text."""
    try:
        number = int(text)
    except ValueError:
        try:
            number = float(text)
        except ValueError:
            return text
        return number if repr(number) == text else text
    return number if str(number) == text else text


def _dump(doc: dict) -> str:
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=1000, default_flow_style=None)


@dataclass(frozen=True)
class Variant:
    """One student's version of a problem.

    ``values`` are the varied parameters' exact values; ``text`` is the substituted problem file
    (feedback rules kept, tests left out) and ``problem`` that file validated, whose ``digest``
    identifies the variant. For a problem that does not vary, ``values`` is empty and ``problem``
    is the problem itself.
    """

    base: ProblemSpec
    student: str
    values: tuple[tuple[str, sp.Expr], ...]
    text: str

    @cached_property
    def problem(self) -> ProblemSpec:
        if not self.values:
            return self.base
        try:
            return ProblemSpec.from_text(self.text, source=self.base.source)
        except SpecError as exc:  # the base problem is valid, so these numbers break it: say whose they are
            raise SpecError([Complaint(c.source, c.path, f"in the version of student {self.student} ({self.label}): {c.message}")
                             for c in exc.complaints]) from None

    @property
    def digest(self) -> str:
        """The sha256 of the variant's problem file (the problem's own digest when nothing varies)."""
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest() if self.values else self.base.digest

    @property
    def shown(self) -> tuple[tuple[str, str], ...]:
        """(name, value as people read it) of each varied parameter."""
        varied = {p.name: p.vary for p in self.base.variation}
        return tuple((name, value_text(v, varied[name].degrees)) for name, v in self.values)

    @property
    def label(self) -> str:
        """'l1=0.85 l2=0.8' (empty for a problem that does not vary)."""
        return " ".join(f"{name}={text}" for name, text in self.shown)

    def info(self) -> dict:
        """The variant as JSON-able data: whose it is, its values, and the digest of its problem file."""
        return {"student": self.student, "values": dict(self.shown), "label": self.label, "sha256": self.digest}

    def student_file(self) -> str:
        """The problem file to give the student: the numbers substituted, the varied values listed in a
        header comment, and the instructor's feedback rules and tests left out (they show answers)."""
        doc = yaml.safe_load(self.text) if self.values else _substituted(self.base, ())
        for q in doc.get("questions", []):
            if isinstance(q, dict):
                q.pop("feedback", None)
        doc.pop("tests", None)
        header = [f"# robograde: problem {self.base.id}, the version of student {self.student}"]
        if self.values:
            header.append("# varied parameters: " + ", ".join(f"{n} = {t}" for n, t in self.shown))
        else:
            header.append("# nothing in this problem varies per student")
        header.append("# A problem file in its own right: robograde solve, template and check read it.")
        return "\n".join(header) + "\n" + _dump(doc)


def variant(problem: ProblemSpec, secret: bytes | None, student: Any) -> Variant:
    """``student``'s version of ``problem`` (the problem itself when nothing varies).

    Raises :class:`~robograde.errors.SpecError` for a varied problem without a secret or without
    a student id.
    """
    if not problem.variation:
        return Variant(problem, "" if student is None else str(student).strip(), (), "")
    secret = require_secret(problem, secret)
    who = _student(student, problem)
    values = draw(problem, secret, who)
    return Variant(problem, who, values, _dump(_substituted(problem, values)))


def sample_students(count: int) -> list[str]:
    """Student ids for sampling variants (``robograde verify``): verify-01, verify-02, ..."""
    return [f"verify-{k:02d}" for k in range(1, count + 1)]


def substitute_formula(formula: Formula, values: Sequence[tuple[str, sp.Expr]]) -> Formula:
    """A formula with the varied parameters replaced by a variant's values (for test answers)."""
    mapping = {name: parse_formula(formula_text(v)) for name, v in values if name in formula.names}
    return formula.substitute(mapping) if mapping else formula


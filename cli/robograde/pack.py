"""Sealed self-check packs: what `check` needs to judge a submission, without the answer key.

``robograde seal PROBLEM -o hw4.rgpack`` writes a pack; ``robograde check hw4.rgpack
answers.yaml`` grades against it. A pack holds **values, never expressions**:

- the problem's notation, so that a submission is read exactly as against the problem file:
  its id and title, the symbols (parameters with their sample ranges, joint variables and
  their rates, ``t``), aliases, and each question's id, kind, shape, title, points, scoring
  and tolerance; answers are never revealed (``reveal`` is false);
- the pack's own sample points, fixed in the pack: ``3 x SAMPLES`` points drawn once from
  the problem's sample ranges;
- for every question, the correct answer's values at those points (float64, bit for bit),
  and at the points the 40-digit re-evaluation needs (``recheck.py``) the correct values
  with 40 significant digits, as decimal strings;
- what diagnosis needs, the same way: the values of each term of each entry (missing,
  doubled or flipped terms), of each likely mistake (gravity sign, direction, missing,
  another frame; :attr:`QuestionReference.alternatives`), and per entry whether its
  correct value is a constant and which symbols it depends on;
- for a numeric question (``at:``), its correct numbers (a tolerance needs them);
- the instructor's feedback rules, their expressions replaced by their values at the points.

No DH table, masses, inertias, gravity vector, tool point, trajectory formula or reference
entry is in a pack as text. The values are enough to rebuild the key by fitting, though (a
least-squares fit over monomials recovers Craig 6.7's M, J and G exactly; the per-term values
give each term): a pack keeps the key from being copied, not from being worked out
(docs/packs.md). Grading against a pack is
numeric (``method: numeric``): where the problem file would decide an entry exactly
(decide.py), the pack checks it at 40 significant digits at its points instead (see
docs/packs.md for what this protects and what it does not).

The file is JSON (``gzip``-compressed when written with ``.gz`` or ``compress=True``), with
``format: robograde-pack`` and a ``version``; it is read with size limits and checked against
its own sha256, never unpickled or evaluated.
"""

from __future__ import annotations

import base64
import gzip
import hashlib
import json
import math
import os
import re
import stat
import warnings
import zlib
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np
import sympy as sp

from . import __version__
from .decide import Decision
from .engine import expected_shape
from .engine.simplify import SafetyNetWarning
from .errors import FormulaError, SpecError, SubmissionError
from .escape import printable
from .names import NameResolver
from .packfile import FORMAT, GZIP_MAGIC, NO_KEY, is_pack
from .recheck import DIGITS, MAX_ANSWER_OPS, MAX_POINTS, MAX_REFERENCE_OPS, _value
from .reference import SAMPLES, ProblemReference
from .spec import ASKS, TIME, FeedbackRule, Parameter, ProblemSpec, Question, Tolerance
from .variants import TEMPLATE_STUDENT, variant, varies
from .verdicts import MISTAKES

__all__ = [
    "FORMAT", "VERSION", "MAX_PACK_BYTES", "Pack", "SealedProblemReference", "SealedQuestionReference",
    "check_pack", "is_pack", "read_pack", "seal", "seal_notes", "write_pack",
]

VERSION = 1
#: The largest pack file read, and the largest it may hold once decompressed.
MAX_PACK_BYTES = 64 * 2**20
MAX_JSON_BYTES = 256 * 2**20
#: Points of a pack (as many as one comparison draws: 3 x SAMPLES) ...
POINTS = 3 * SAMPLES
_GZIP_MAGIC = GZIP_MAGIC
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]*")  # a problem's or question's id, as spec.py reads it


# --------------------------------------------------------------------------- encoding


def _b64(array: np.ndarray) -> dict:
    """A float64 array, bit for bit: its shape and its little-endian bytes in base64."""
    a = np.ascontiguousarray(np.asarray(array, dtype="<f8"))
    return {"shape": list(a.shape), "f8": base64.b64encode(a.tobytes()).decode("ascii")}


def _unb64(data: Any, shape: Sequence[int] | None = None) -> np.ndarray:
    if not isinstance(data, dict) or not isinstance(data.get("f8"), str) or not isinstance(data.get("shape"), list):
        raise ValueError("expected an array {shape, f8}")
    dims = tuple(int(n) for n in data["shape"])
    if any(n < 0 for n in dims) or (shape is not None and dims != tuple(shape)):
        raise ValueError(f"an array of shape {dims}, expected {tuple(shape) if shape else 'another'}")
    raw = base64.b64decode(data["f8"].encode("ascii"), validate=True)
    if len(raw) != 8 * int(np.prod(dims, dtype=np.int64)):
        raise ValueError("an array whose bytes do not fit its shape")
    return np.frombuffer(raw, dtype="<f8").reshape(dims).astype(float)


def _digest(doc: dict) -> str:
    body = {k: v for k, v in doc.items() if k != "sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode()).hexdigest()


# --------------------------------------------------------------------------- sealing


def _seed(text: str) -> int:
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


def _usable(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(points where the reference is not far larger than typical, the typical scale): as compare.py
    decides them, from the reference's values alone."""
    with np.errstate(all="ignore"):
        point_max = np.max(np.abs(np.where(np.isfinite(R), R, 0.0)).reshape(len(R), -1), axis=1)
    typical = float(np.median(point_max)) if len(point_max) else 1.0
    return point_max <= 1e3 * max(typical, 1e-12), typical


def _precise(qref, r: int, c: int, values: dict, points: Sequence[int]) -> list[str | None] | None:
    """The correct value of entry (r, c) with 40 significant digits at ``points`` (as recheck.py
    evaluates it; None where it cannot be evaluated), or None for an entry too large to re-evaluate."""
    if qref.op_count(r, c) > MAX_REFERENCE_OPS:
        return None
    pr = qref.problem_ref
    expr = qref.exact[r, c]
    names = sorted({s.name for s in expr.free_symbols})
    out: list[str | None] = [None] * POINTS
    for i in points:
        point = {pr.symbols[n]: sp.Float(repr(float(values[n][i])), DIGITS) for n in names}
        try:
            v = sp.N(expr.xreplace(point), DIGITS)
        except (TypeError, ValueError, ZeroDivisionError, ArithmeticError):
            continue
        if not v.is_number or v.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
            continue
        re_part, im_part = v.as_real_imag()
        if abs(complex(im_part)) > 1e-30:
            continue
        out[i] = sp.Float(re_part, DIGITS).__str__() if re_part != 0 else "0"
    return out


#: Where an entry is sealed as a function of one parameter (for ``number_for_symbol``): the
#: parameter's sample range [lo, hi] mapped to these fractions; the last two nodes only verify.
_TYPED_NODES = (0.0, 1 / 3, 2 / 3, 1.0)
_TYPED_CHECKS = (0.5, 2.5)


def _lagrange(nodes: Sequence[float], x: float) -> np.ndarray:
    """The weights w_j with p(x) = sum_j w_j p(x_j) for every polynomial p of degree < len(nodes)."""
    w = np.ones(len(nodes))
    for j, xj in enumerate(nodes):
        for m, xm in enumerate(nodes):
            if m != j:
                w[j] *= (x - xm) / (xj - xm)
    return w


def _typed_data(qref, values: dict, R: np.ndarray, well_posed: np.ndarray) -> dict:
    """Per parameter p, each entry's values at the points compared first (the first SAMPLES usable)
    with p held at 4 numbers of its sample range, for the entries that are polynomials of degree
    <= 3 in p (verified at two more numbers): ``number_for_symbol`` evaluates the correct answer
    with a number typed for p, which these give exactly by interpolation. Values only, as ever."""
    pr = qref.problem_ref
    rows, cols = qref.shape
    params = {p.name: p for p in pr.robot.parameters}
    out: dict[str, Any] = {}
    for name in sorted(params):
        entries = [(r, c) for r in range(rows) for c in range(cols) if name in qref.depends_on(r, c)]
        if not entries:
            continue
        lo, hi = params[name].sample_range()
        nodes = [lo + (hi - lo) * f for f in _TYPED_NODES]
        checks = [lo + (hi - lo) * f for f in _TYPED_CHECKS]
        at = []
        for v in nodes + checks:
            trial = dict(values)
            trial[name] = np.full(POINTS, v)
            at.append(qref.evaluate(trial))
        table: list[list[Any]] = [[None] * cols for _ in range(rows)]
        for r, c in entries:
            idx = np.flatnonzero(np.isfinite(R[:, r, c]) & well_posed)[:SAMPLES]
            Y = np.stack([a[idx, r, c] for a in at[: len(nodes)]])
            ok = np.isfinite(Y).all()
            for v, a in zip(checks, at[len(nodes):]):
                guess, truth = _lagrange(nodes, v) @ Y, a[idx, r, c]
                ok = ok and bool(np.all(np.abs(guess - truth) <= 1e-9 * np.maximum(1.0, np.abs(truth))))
            if ok:
                table[r][c] = _b64(Y)
        if any(t is not None for row in table for t in row):
            out[name] = {"nodes": nodes, "entries": table}
    return out


def _rule_data(rule: FeedbackRule, question: Question, values: dict) -> dict:
    data: dict[str, Any] = {"index": rule.index, "say": rule.say, "path": list(rule.path)}
    for key in ("mistake", "points", "credit"):
        if getattr(rule, key) is not None:
            data[key] = getattr(rule, key)
    if rule.entry is not None:
        data["entry"] = list(rule.entry)
    if rule.answer is not None:
        with np.errstate(all="ignore"):
            if question.at is not None:
                data["answer"] = [[_b64(np.asarray(f.evaluate({}), dtype=float).reshape(())) for f in row] for row in rule.answer]
            else:
                data["answer"] = [[_b64(np.broadcast_to(np.asarray(f.evaluate(values), dtype=float), (POINTS,)))
                                   for f in row] for row in rule.answer]
    return data


def _question_data(qref, values: dict) -> dict:
    q: Question = qref.question
    rows, cols = qref.shape
    data: dict[str, Any] = {
        "id": q.id, "ask": q.ask, "points": q.points, "scoring": q.scoring, "title": q.title,
        "link": q.link, "frame": q.frame, "from_frame": q.from_frame, "to_frame": q.to_frame,
        "rows": list(q.rows) if q.rows is not None else None, "index": q.index, "shape": [rows, cols],
    }
    if q.tolerance is not None:
        data["tolerance"] = {"relative": q.tolerance.relative, "absolute": q.tolerance.absolute, "sigfigs": q.tolerance.sigfigs}
    if q.feedback:
        data["feedback"] = [_rule_data(rule, q, values) for rule in q.feedback]
    if q.at is not None:  # a numeric question: its numbers and the likely mistakes' at its pose
        data["at"] = [[name, text] for name, text in q.at_text]
        data["pose_values"] = _b64(qref.pose_values)
        point = qref.problem_ref.draw(0, 1)
        alternatives = []
        for code, detail, fn in qref.alternatives:
            with np.errstate(all="ignore"):
                alternatives.append({"code": code, "detail": detail, "values": _b64(np.asarray(fn(point), dtype=float))})
        data["alternatives"] = alternatives
        return data
    R = qref.evaluate(values)
    well_posed, _ = _usable(R)
    data["values"] = _b64(R)
    data["constant"] = [[bool(qref.constant_entries[r, c]) for c in range(cols)] for r in range(rows)]
    data["depends"] = [[sorted(qref.depends_on(r, c)) for c in range(cols)] for r in range(rows)]
    precise, terms = [], []
    for r in range(rows):
        precise_row, terms_row = [], []
        for c in range(cols):
            # the 40-digit comparisons look at the first SAMPLES usable points of an entry
            usable = np.flatnonzero(np.isfinite(R[:, r, c]) & well_posed)[:SAMPLES]
            precise_row.append(_precise(qref, r, c, values, usable))
            fn = qref.terms[r][c]
            with np.errstate(all="ignore"):
                terms_row.append(None if fn is None else _b64(np.asarray(fn(values), dtype=float)[:, 0, :]))
        precise.append(precise_row)
        terms.append(terms_row)
    data["precise"] = precise
    data["terms"] = terms
    data["typed"] = _typed_data(qref, values, R, well_posed)
    alternatives = []
    for code, detail, fn in qref.alternatives:
        with np.errstate(all="ignore"):
            alt = np.asarray(fn(values), dtype=float)
        alternatives.append({"code": code, "detail": detail, "values": _b64(alt)})
    data["alternatives"] = alternatives
    return data


def _symbols_data(problem: ProblemSpec) -> dict:
    robot = problem.robot
    return {
        # no descriptions: no command shows them, and an instructor's notes may say anything
        "parameters": [{"name": p.name, "positive": p.positive, "sample": list(p.sample_range())} for p in robot.parameters],
        "joints": [{"index": j.index, "type": j.type, "variable": j.variable, "rate": j.qd.name, "acceleration": j.qdd.name,
                    "range": list(j.range) if j.range is not None else None} for j in robot.joints],
        "trajectory": [name for name, _ in robot.trajectory],
        # the prescribed joints' variables as functions of t, as the question states them (their rates,
        # which answers may be made of, are derived when checking): an answer written in them is
        # read on the trajectory, as the problem file reads it
        "prescribed": {name: sp.sstr(expr) for name, expr in robot.trajectory},
    }


def seal(problem: ProblemSpec, *, student: str | None = None, secret: bytes | None = None,
         reference: ProblemReference | None = None) -> dict:
    """The pack of ``problem`` (``student``'s version of a varied problem, drawn with the course
    ``secret``) as JSON-able data: values at the pack's own points, no expressions (module docstring).
    ``reference``: the problem's reference, when one is at hand."""
    if problem.variation and student is None:
        names = ", ".join(p.name for p in problem.variation)
        raise SpecError.at(problem.source, (), f"{names} {varies(problem)} per student, and a pack is one student's version: seal "
                           f"each student's with robograde seal {problem.source or 'PROBLEM'} --student ID --secret-file F")
    ref = reference if reference is not None and reference.problem is problem else ProblemReference(problem)
    version = None
    if problem.variation:
        version = variant(problem, secret, student)
        if version.values:  # the student's version, made from the problem's reference as `check` makes it
            problem = version.problem
            ref = ref.specialise(problem, version.values)
        else:
            version = None
    values = ref.draw(_seed(f"robograde-pack/{VERSION}\x00{problem.digest or problem.id}"), POINTS)
    doc: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "robograde": __version__,
        "problem": {"id": problem.id, "title": problem.title, "aliases": [list(a) for a in problem.aliases]},
        "symbols": _symbols_data(problem),
        "points": {"names": list(values), "values": _b64(np.stack([values[n] for n in values]))},
    }
    with warnings.catch_warnings():
        # the readable form of a huge entry (a 6-DOF M), which the term split starts from, may stop
        # at its safety net and fall back to the exact entry, as in grading with the problem file;
        # that warning is about printing a key, which a pack never does
        warnings.simplefilter("ignore", SafetyNetWarning)
        doc["questions"] = [_question_data(ref.question(q.id), values) for q in problem.questions]
    if version is not None:
        doc["variant"] = version.info()
    doc["sha256"] = _digest(doc)
    return doc


def seal_notes(problem: ProblemSpec, *, student: str | None = None) -> tuple[str, ...]:
    """What ``robograde seal`` says on stderr about sealing ``problem``: a ``--student`` that has no
    effect (nothing varies: the pack is everyone's, sealed as asked), and numeric questions, whose
    correct numbers are in the pack (a tolerance needs them)."""
    notes = []
    if student is not None and not problem.variation:
        notes.append(f"note: {problem.id} does not vary per student, so --student has no effect: this pack is the "
                     "same for every student")
    numeric = [q.id for q in problem.questions if q.at is not None]
    if numeric:
        notes.append(f"note: {', '.join(numeric)} ask{'s' if len(numeric) == 1 else ''} for numbers at a pose (at:): "
                     "the correct numbers are in the pack, readable by anyone who has it (docs/packs.md)")
    return tuple(notes)


def write_pack(doc: dict, path: str | os.PathLike, *, compress: bool | None = None) -> None:
    """Write a pack (gzip-compressed when ``compress``, by default when the name ends in ``.gz``)."""
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    raw = text.encode("ascii")
    if compress is None:
        compress = os.fspath(path).endswith(".gz")
    if compress:
        raw = gzip.compress(raw, mtime=0)  # no timestamp: the same pack, byte for byte
    try:
        folder = os.path.dirname(os.fspath(path))
        if folder:  # packs/ada/hw4.rgpack: the student's folder is made, as sheet -o makes its folders
            os.makedirs(folder, exist_ok=True)
        with open(path, "wb") as handle:
            handle.write(raw)
    except OSError as exc:
        raise SpecError.at(os.fspath(path), (), f"cannot write the pack: {exc.strerror or exc}") from None


# --------------------------------------------------------------------------- reading


def _read_bytes(path: str, limit: int) -> bytes:
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with os.fdopen(fd, "rb") as handle:
            info = os.fstat(handle.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise SpecError.at(path, (), "cannot read the pack: not a regular file")
            if info.st_size > limit:
                raise SpecError.at(path, (), f"the pack is {info.st_size:,} bytes; the limit is {limit:,}")
            raw = handle.read(limit + 1)
    except OSError as exc:
        raise SpecError.at(path, (), f"cannot read the pack: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise SpecError.at(path, (), f"the pack is more than {limit:,} bytes")
    return raw


def _decompress(raw: bytes, source: str) -> bytes:
    if not raw.startswith(_GZIP_MAGIC):
        return raw
    d = zlib.decompressobj(16 + zlib.MAX_WBITS)
    try:
        out = d.decompress(raw, MAX_JSON_BYTES + 1)
    except zlib.error as exc:
        raise SpecError.at(source, (), f"damaged pack: the compressed data cannot be read ({exc})") from None
    if len(out) > MAX_JSON_BYTES:
        raise SpecError.at(source, (), f"the pack holds more than {MAX_JSON_BYTES:,} bytes once decompressed")
    if not d.eof:  # the stream stops before its end: a download or copy cut short
        raise SpecError.at(source, (), "damaged pack: the compressed data is cut short (copy or download the pack again)")
    return out


def read_pack(path: str | os.PathLike) -> "Pack":
    """Read and validate a pack file; one :class:`SpecError` naming the file when it cannot be used."""
    source = os.fspath(path)
    raw = _decompress(_read_bytes(source, MAX_PACK_BYTES), source)
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise SpecError.at(source, (), f"not a robograde pack: the file is not JSON ({str(exc)[:80]})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise SpecError.at(source, ("format",), f"not a robograde pack: expected format: {FORMAT}")
    if doc.get("version") != VERSION:
        raise SpecError.at(source, ("version",), f"a pack of version {doc.get('version')!r}; this robograde reads version {VERSION} "
                           "(seal the problem again with this version)")
    if doc.get("sha256") != _digest(doc):
        raise SpecError.at(source, ("sha256",), "damaged pack: its content does not match its sha256 (seal the problem again)")
    _Checker(source).check(doc)
    try:
        pack = Pack.from_mapping(doc, source=source)
        ref = SealedProblemReference(pack)
        for q in pack.problem.questions:  # every question's data decoded now: a bad pack fails here, not mid-grading
            ref.question(q.id)
        return pack
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
        raise SpecError.at(source, (), f"damaged pack: {type(exc).__name__}: {str(exc)[:120]}") from None


# --------------------------------------------------------------------------- validation
#
# A pack's sha256 is no secret (anyone can recompute it), so an edited pack is read like any
# untrusted file: every field is checked for its type, range and shape before it is used, and the
# first bad field is one error naming the file and the field's path (questions[1].points).

#: The longest text a pack may hold in one field: ids and names, titles and sentences.
MAX_NAME = 100
MAX_TEXT = 2000
#: The largest answer a pack describes (rows x cols) and the most terms of one entry.
MAX_ENTRIES = 400
MAX_TERMS = 10_000
_DECIMAL = re.compile(r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_SCORINGS = ("per_entry", "every_entry", "all_or_nothing")


class _Checker:
    """The checks of one pack document; each method returns the checked value or raises."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, path: Sequence, message: str):
        raise SpecError.at(self.source, tuple(path), f"damaged or edited pack: {message}")

    def mapping(self, node, path, keys: Sequence[str], optional: Sequence[str] = ()) -> dict:
        if not isinstance(node, dict):
            self.fail(path, f"expected a mapping, got {type(node).__name__}")
        for key in keys:
            if key not in node:
                self.fail([*path, key], "missing")
        unknown = sorted(set(node) - set(keys) - set(optional))
        if unknown:
            self.fail([*path, str(unknown[0])[:MAX_NAME]], "an unknown key")
        return node

    def items(self, node, path, *, length: int | None = None, most: int = MAX_TERMS) -> list:
        if not isinstance(node, list):
            self.fail(path, f"expected a list, got {type(node).__name__}")
        if length is not None and len(node) != length:
            self.fail(path, f"expected {length} items, got {len(node)}")
        if len(node) > most:
            self.fail(path, f"more than {most:,} items")
        return node

    def text(self, node, path, *, most: int = MAX_TEXT, name: bool = False, empty: bool = True) -> str:
        if not isinstance(node, str):
            self.fail(path, f"expected text, got {type(node).__name__}")
        if len(node) > most:
            self.fail(path, f"text of {len(node):,} characters; at most {most:,}")
        if name and not _NAME.fullmatch(node):
            self.fail(path, "expected a symbol name (letters, digits, _)")
        if not empty and not node:
            self.fail(path, "empty text")
        return node

    def integer(self, node, path, lo: int, hi: int) -> int:
        if isinstance(node, bool) or not isinstance(node, int) or not lo <= node <= hi:
            self.fail(path, f"expected a whole number from {lo} to {hi}")
        return node

    def number(self, node, path, *, lo: float | None = None, hi: float | None = None) -> float:
        if isinstance(node, bool) or not isinstance(node, (int, float)) or not math.isfinite(node):
            self.fail(path, "expected a finite number")
        if (lo is not None and node < lo) or (hi is not None and node > hi):
            self.fail(path, f"expected a number from {lo:g} to {hi:g}" if hi is not None else f"expected a number >= {lo:g}")
        return float(node)

    def interval(self, node, path) -> None:
        lo, hi = (self.number(x, [*path, i]) for i, x in enumerate(self.items(node, path, length=2)))
        if not lo < hi:
            self.fail(path, f"a range [{lo:g}, {hi:g}] whose first number is not below the second")

    def array(self, node, path, shape: Sequence[int | None], *, nan: bool = True) -> np.ndarray:
        """A float64 array of ``shape`` (None: any length), finite (NaN allowed with ``nan``: a value
        not defined at that point, as sealing writes it)."""
        try:
            a = _unb64(node)
        except (ValueError, TypeError, OverflowError, base64.binascii.Error) as exc:
            self.fail(path, str(exc)[:120])
        if a.ndim != len(shape) or any(n is not None and n != m for n, m in zip(shape, a.shape)):
            want = "x".join("N" if n is None else str(n) for n in shape)
            self.fail([*path, "shape"], f"an array of shape {'x'.join(map(str, a.shape)) or 'scalar'}, expected {want}")
        if np.isinf(a).any() or (not nan and np.isnan(a).any()):
            self.fail(path, "values that are not finite numbers")
        return a

    def grid(self, node, path, rows: int, cols: int) -> list:
        """A rows x cols table (list of lists)."""
        for r, row in enumerate(self.items(node, path, length=rows)):
            self.items(row, [*path, r], length=cols)
        return node

    def check(self, doc: dict) -> None:
        known = ("format", "version", "robograde", "problem", "symbols", "points", "questions", "sha256")
        self.mapping(doc, (), known, ("variant",))
        self.text(doc["robograde"], ("robograde",), most=MAX_NAME)
        info = self.mapping(doc["problem"], ("problem",), ("id", "title", "aliases"))
        if not _ID.fullmatch(self.text(info["id"], ("problem", "id"), most=MAX_NAME, empty=False)):
            self.fail(("problem", "id"), "expected an identifier")
        self.text(info["title"], ("problem", "title"))
        for i, pair in enumerate(self.items(info["aliases"], ("problem", "aliases"), most=MAX_ENTRIES)):
            for j, name in enumerate(self.items(pair, ("problem", "aliases", i), length=2)):
                self.text(name, ("problem", "aliases", i, j), most=MAX_NAME, name=True)
        sym = self.mapping(doc["symbols"], ("symbols",), ("parameters", "joints", "trajectory"), optional=("prescribed",))
        names = []
        for i, p in enumerate(self.items(sym["parameters"], ("symbols", "parameters"), most=MAX_ENTRIES)):
            path = ("symbols", "parameters", i)
            self.mapping(p, path, ("name", "positive", "sample"))
            names.append(self.text(p["name"], [*path, "name"], most=MAX_NAME, name=True))
            if not isinstance(p["positive"], bool):
                self.fail([*path, "positive"], "expected true or false")
            self.interval(p["sample"], [*path, "sample"])
        joints = self.items(sym["joints"], ("symbols", "joints"), most=MAX_ENTRIES)
        for i, j in enumerate(joints):
            path = ("symbols", "joints", i)
            self.mapping(j, path, ("index", "type", "variable", "rate", "acceleration", "range"))
            self.integer(j["index"], [*path, "index"], 1, len(joints))
            if j["type"] not in ("revolute", "prismatic"):
                self.fail([*path, "type"], "expected revolute or prismatic")
            for key in ("variable", "rate", "acceleration"):
                names.append(self.text(j[key], [*path, key], most=MAX_NAME, name=True))
            if j["range"] is not None:
                self.interval(j["range"], [*path, "range"])
        for i, name in enumerate(self.items(sym["trajectory"], ("symbols", "trajectory"), most=MAX_ENTRIES)):
            self.text(name, ("symbols", "trajectory", i), most=MAX_NAME, name=True)
        if sym["trajectory"]:
            names.append("t")
        prescribed = sym.get("prescribed", {})
        if not isinstance(prescribed, dict) or len(prescribed) > MAX_ENTRIES:
            self.fail(("symbols", "prescribed"), "expected a mapping of joint symbols to formulas of t")
        variables = {j["variable"] for j in joints if isinstance(j, dict)}
        for name, text in prescribed.items():
            self.text(name, ("symbols", "prescribed"), most=MAX_NAME, name=True)
            if name not in variables:
                self.fail(("symbols", "prescribed", name), "not a joint variable of the pack")
            self.text(text, ("symbols", "prescribed", name), most=MAX_TEXT)  # a trajectory as sympy prints it
        if len(set(names)) != len(names):
            self.fail(("symbols",), "a symbol named twice")
        pts = self.mapping(doc["points"], ("points",), ("names", "values"))
        point_names = [self.text(n, ("points", "names", i), most=MAX_NAME, name=True)
                       for i, n in enumerate(self.items(pts["names"], ("points", "names"), most=MAX_ENTRIES))]
        if sorted(point_names) != sorted(names):
            self.fail(("points", "names"), "names that are not the problem's symbols")
        self.array(pts["values"], ("points", "values"), (len(point_names), POINTS), nan=False)
        symbols = set(names)
        ids = set()
        for i, q in enumerate(self.items(doc["questions"], ("questions",), most=MAX_ENTRIES)):
            qid = self.question(q, ("questions", i), symbols)
            if qid in ids:
                self.fail(("questions", i, "id"), f"question {qid!r} given twice")
            ids.add(qid)
        if doc.get("variant") is not None:
            var = self.mapping(doc["variant"], ("variant",), ("student", "label", "values", "sha256"))
            for key in ("student", "label", "sha256"):
                self.text(var[key], ("variant", key))
            values = var["values"]
            if not isinstance(values, dict) or len(values) > MAX_ENTRIES:
                self.fail(("variant", "values"), "expected a mapping of the varied parameters")
            for name, value in values.items():
                self.text(name, ("variant", "values"), most=MAX_NAME, name=True)
                self.text(value, ("variant", "values", name), most=MAX_NAME)

    def question(self, q, path, symbols: set) -> str:
        base = ("id", "ask", "points", "scoring", "title", "link", "frame", "from_frame", "to_frame", "rows", "index", "shape")
        numeric = isinstance(q, dict) and q.get("at") is not None
        extra = ("at", "pose_values", "alternatives") if numeric else \
            ("values", "constant", "depends", "precise", "terms", "typed", "alternatives")
        self.mapping(q, path, base + extra, ("tolerance", "feedback"))
        qid = self.text(q["id"], [*path, "id"], most=MAX_NAME, empty=False)
        if not _ID.fullmatch(qid):
            self.fail([*path, "id"], "expected an identifier")
        if q["ask"] not in ASKS:
            self.fail([*path, "ask"], "an unknown kind of question")
        if q["scoring"] not in _SCORINGS:
            self.fail([*path, "scoring"], f"expected one of {', '.join(_SCORINGS)}")
        points = self.number(q["points"], [*path, "points"], lo=0.0, hi=1e6)
        self.text(q["title"], [*path, "title"])
        for key in ("link", "frame", "from_frame", "to_frame"):
            if q[key] is not None:
                self.integer(q[key], [*path, key], 0, MAX_ENTRIES)
        if q["rows"] is not None:
            for j, r in enumerate(self.items(q["rows"], [*path, "rows"], most=MAX_ENTRIES)):
                self.integer(r, [*path, "rows", j], 0, MAX_ENTRIES)
        self.integer(q["index"], [*path, "index"], -1, MAX_ENTRIES)
        rows, cols = (self.integer(n, [*path, "shape", j], 1, MAX_ENTRIES)
                      for j, n in enumerate(self.items(q["shape"], [*path, "shape"], length=2)))
        if rows * cols > MAX_ENTRIES:
            self.fail([*path, "shape"], f"an answer of more than {MAX_ENTRIES} entries")
        if q.get("tolerance") is not None:
            t = self.mapping(q["tolerance"], [*path, "tolerance"], ("relative", "absolute", "sigfigs"))
            self.number(t["relative"], [*path, "tolerance", "relative"], lo=0.0)
            self.number(t["absolute"], [*path, "tolerance", "absolute"], lo=0.0)
            if t["sigfigs"] is not None:
                self.integer(t["sigfigs"], [*path, "tolerance", "sigfigs"], 1, 15)
        for j, rule in enumerate(self.items(q.get("feedback") or [], [*path, "feedback"], most=MAX_ENTRIES)):
            self.rule(rule, [*path, "feedback", j], points, rows, cols, numeric)
        shape = (POINTS, rows, cols)
        if numeric:
            for j, pair in enumerate(self.items(q["at"], [*path, "at"], most=MAX_ENTRIES)):
                name, value = self.items(pair, [*path, "at", j], length=2)
                self.text(name, [*path, "at", j, 0], most=MAX_NAME, name=True)
                self.text(value, [*path, "at", j, 1], most=MAX_NAME)
            self.array(q["pose_values"], [*path, "pose_values"], (rows, cols))
            shape = (1, rows, cols)  # the likely mistakes at the question's one pose
        else:
            self.array(q["values"], [*path, "values"], shape)
            for r, row in enumerate(self.grid(q["constant"], [*path, "constant"], rows, cols)):
                if not all(isinstance(b, bool) for b in row):
                    self.fail([*path, "constant", r], "expected true or false")
            for r, row in enumerate(self.grid(q["depends"], [*path, "depends"], rows, cols)):
                for c, names in enumerate(row):
                    if not set(self.items(names, [*path, "depends", r, c], most=MAX_ENTRIES)) <= symbols:
                        self.fail([*path, "depends", r, c], "names that are not the problem's symbols")
            for r, row in enumerate(self.grid(q["precise"], [*path, "precise"], rows, cols)):
                for c, digits in enumerate(row):
                    if digits is None:
                        continue
                    for k, v in enumerate(self.items(digits, [*path, "precise", r, c], length=POINTS)):
                        if v is not None and not (isinstance(v, str) and len(v) <= 80 and _DECIMAL.fullmatch(v)
                                                  and math.isfinite(float(v))):
                            self.fail([*path, "precise", r, c, k], "expected a decimal number")
            for r, row in enumerate(self.grid(q["terms"], [*path, "terms"], rows, cols)):
                for c, t in enumerate(row):
                    if t is not None:
                        self.array(t, [*path, "terms", r, c], (POINTS, None))
            typed = q["typed"]
            if not isinstance(typed, dict) or not set(typed) <= symbols:
                self.fail([*path, "typed"], "expected a mapping from the problem's parameters")
            for name, t in typed.items():
                tp = [*path, "typed", name]
                self.mapping(t, tp, ("nodes", "entries"))
                for k, x in enumerate(self.items(t["nodes"], [*tp, "nodes"], length=len(_TYPED_NODES))):
                    self.number(x, [*tp, "nodes", k])
                if len(set(t["nodes"])) != len(t["nodes"]):
                    self.fail([*tp, "nodes"], "a number given twice")
                for r, row in enumerate(self.grid(t["entries"], [*tp, "entries"], rows, cols)):
                    for c, y in enumerate(row):
                        if y is not None:
                            self.array(y, [*tp, "entries", r, c], (len(_TYPED_NODES), None), nan=False)
        for j, alt in enumerate(self.items(q["alternatives"], [*path, "alternatives"], most=MAX_ENTRIES)):
            ap = [*path, "alternatives", j]
            self.mapping(alt, ap, ("code", "detail", "values"))
            if alt["code"] not in MISTAKES:
                self.fail([*ap, "code"], "an unknown mistake code")
            self.text(alt["detail"], [*ap, "detail"])
            self.array(alt["values"], [*ap, "values"], shape)
        return qid

    def rule(self, rule, path, points: float, rows: int, cols: int, numeric: bool) -> None:
        self.mapping(rule, path, ("index", "say", "path"), ("mistake", "points", "credit", "entry", "answer"))
        self.integer(rule["index"], [*path, "index"], 0, MAX_ENTRIES)
        self.text(rule["say"], [*path, "say"])
        for k, part in enumerate(self.items(rule["path"], [*path, "path"], most=16)):
            if not isinstance(part, (str, int)) or isinstance(part, bool) or (isinstance(part, str) and len(part) > MAX_NAME):
                self.fail([*path, "path", k], "expected a key or an index")
        if rule.get("mistake") is not None and rule["mistake"] not in MISTAKES:
            self.fail([*path, "mistake"], "an unknown mistake code")
        if rule.get("points") is not None:
            self.number(rule["points"], [*path, "points"], lo=0.0, hi=points)
        if rule.get("credit") is not None:
            self.number(rule["credit"], [*path, "credit"], lo=0.0, hi=1.0)
        if rule.get("entry") is not None:
            entry = self.items(rule["entry"], [*path, "entry"], length=2)
            self.integer(entry[0], [*path, "entry", 0], 0, rows - 1)
            self.integer(entry[1], [*path, "entry", 1], 0, cols - 1)
        if rule.get("answer") is not None:
            want = (1, 1) if rule.get("entry") is not None else (rows, cols)
            for r, row in enumerate(self.grid(rule["answer"], [*path, "answer"], *want)):
                for c, v in enumerate(row):
                    self.array(v, [*path, "answer", r, c], () if numeric else (POINTS,))


# --------------------------------------------------------------------------- the sealed problem


@dataclass(frozen=True)
class SealedJoint:
    """A joint as a pack knows it: its variable and rates (Craig's q_i, qd_i, qdd_i), no DH row."""

    index: int
    type: str
    variable: str
    q: sp.Symbol
    qd: sp.Symbol
    qdd: sp.Symbol
    range: tuple[float, float] | None = None

    @property
    def is_revolute(self) -> bool:
        return self.type == "revolute"


@dataclass(frozen=True)
class SealedRobot:
    """The symbols of a sealed problem's robot: parameters, joints, and whether answers are in t.
    No kinematics or mass properties (``trajectory`` names the prescribed joints only)."""

    joints: tuple[SealedJoint, ...]
    parameters: tuple[Parameter, ...]
    trajectory: tuple[str, ...] = ()
    #: the prescribed joints' variables -> their formulas of t, as text (read by the whitelist parser)
    prescribed: tuple[tuple[str, str], ...] = ()

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def q(self):
        return tuple(j.q for j in self.joints)

    @property
    def qd(self):
        return tuple(j.qd for j in self.joints)

    @property
    def qdd(self):
        return tuple(j.qdd for j in self.joints)

    def symbols(self) -> dict[str, sp.Symbol]:
        table = {p.name: p.symbol for p in self.parameters}
        for j in self.joints:
            table[j.variable] = j.q
            table[j.qd.name] = j.qd
            table[j.qdd.name] = j.qdd
        if self.trajectory:
            table["t"] = TIME
        return table


class SealedFormula:
    """An instructor's rule expression, replaced by its values at the pack's points: it evaluates
    there (and only there), and cannot be built exactly (rules then match by the values alone)."""

    names: frozenset = frozenset()
    op_count = 0

    def __init__(self, values: np.ndarray, label: str):
        self._values = values
        self._label = label

    def evaluate(self, values: dict) -> np.ndarray:
        if not values:
            return self._values.reshape(())
        k = len(next(iter(values.values())))
        return self._values if k == len(self._values) else np.full(k, np.nan)

    def to_sympy(self, symbols, **kw):
        raise FormulaError("a sealed rule has no expression")

    def __str__(self) -> str:
        return self._label


@dataclass(frozen=True)
class SealedVariant:
    """The student's version a pack was sealed for (as :class:`robograde.variants.Variant` reports it)."""

    student: str
    label: str
    data: dict = field(compare=False)

    @property
    def values(self) -> tuple:
        return tuple(self.data.get("values", {}).items())

    def info(self) -> dict:
        return dict(self.data)


def _question(data: dict) -> Question:
    tolerance = None
    if data.get("tolerance") is not None:
        t = data["tolerance"]
        tolerance = Tolerance(float(t["relative"]), float(t["absolute"]), None if t["sigfigs"] is None else int(t["sigfigs"]))
    at = at_text = None
    if data.get("at") is not None:
        at_text = tuple((str(n), str(v)) for n, v in data["at"])
        at = tuple((n, sp.Symbol(n)) for n, _ in at_text)  # the pose's numbers are not needed: its values are sealed
    rules = []
    for j, rd in enumerate(data.get("feedback") or ()):
        answer = None
        if rd.get("answer") is not None:
            answer = tuple(tuple(SealedFormula(_unb64(v), f"<rule {j + 1} entry {r + 1},{c + 1}>") for c, v in enumerate(row))
                           for r, row in enumerate(rd["answer"]))
        rules.append(FeedbackRule(
            index=int(rd["index"]), say=printable(rd["say"], multiline=True), mistake=rd.get("mistake"), answer=answer,
            entry=tuple(rd["entry"]) if rd.get("entry") is not None else None,
            points=rd.get("points"), credit=rd.get("credit"), path=tuple(rd.get("path") or ()),
        ))
    if data["ask"] not in ASKS or data["scoring"] not in ("per_entry", "every_entry", "all_or_nothing"):
        raise ValueError(f"question {data['id']!r}: an unknown kind {data['ask']!r} or scoring {data['scoring']!r}")
    if any(key in data and data[key] is not None and not isinstance(data[key], int)
           for key in ("link", "frame", "from_frame", "to_frame")):
        raise ValueError(f"question {data['id']!r}: a link or frame that is not a number")
    q = Question(
        id=str(data["id"]), ask=str(data["ask"]), points=float(data["points"]), scoring=str(data["scoring"]),
        title=printable(data.get("title") or ""), link=data.get("link"), frame=data.get("frame"),
        from_frame=data.get("from_frame"), to_frame=data.get("to_frame"),
        rows=tuple(int(r) for r in data["rows"]) if data.get("rows") is not None else None,
        at=at, at_text=at_text or (), tolerance=tolerance, feedback=tuple(rules), index=int(data.get("index", -1)),
    )
    return q


@dataclass(frozen=True)
class Pack:
    """A read pack: the sealed problem (notation only) and the sealed reference data."""

    problem: ProblemSpec
    points: dict
    questions: dict
    variant: SealedVariant | None
    source: str
    sha256: str

    @classmethod
    def from_mapping(cls, doc: dict, *, source: str) -> "Pack":
        sym = doc["symbols"]
        parameters = []
        for p in sym["parameters"]:
            name = str(p["name"])
            positive = bool(p["positive"])
            symbol = sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)
            parameters.append(Parameter(name, symbol, positive, tuple(float(x) for x in p["sample"])))
        joints = []
        for j in sym["joints"]:
            joints.append(SealedJoint(int(j["index"]), str(j["type"]), str(j["variable"]), sp.Symbol(str(j["variable"]), real=True),
                                      sp.Symbol(str(j["rate"]), real=True), sp.Symbol(str(j["acceleration"]), real=True),
                                      tuple(float(x) for x in j["range"]) if j.get("range") is not None else None))
        robot = SealedRobot(tuple(joints), tuple(parameters), tuple(str(n) for n in sym.get("trajectory", ())),
                            tuple((str(n), str(t)) for n, t in sym.get("prescribed", {}).items()))
        symbols = robot.symbols()
        odd = [n for n in symbols if not _NAME.fullmatch(n)]
        if odd or len(symbols) != len(parameters) + 3 * len(joints) + bool(robot.trajectory):
            raise ValueError(f"symbol names that are not names, or given twice: {odd[:3]}")
        if any(j.type not in ("revolute", "prismatic") for j in joints):
            raise ValueError("a joint that is neither revolute nor prismatic")
        info = doc["problem"]
        aliases = tuple((str(a), str(b)) for a, b in info.get("aliases", ()))
        if any(not _NAME.fullmatch(a) or b not in symbols for a, b in aliases):
            raise ValueError("an alias that is not a name for one of the problem's symbols")
        questions = tuple(_question(q) for q in doc["questions"])
        problem = ProblemSpec(
            id=str(info["id"]), title=printable(info.get("title") or ""), robot=robot, questions=questions,
            aliases=aliases, reveal=False, source=source,
            digest=str(doc["sha256"]),
        )
        names = [str(n) for n in doc["points"]["names"]]
        table = _unb64(doc["points"]["values"], (len(names), POINTS))
        if set(names) != set(symbols):
            raise ValueError("its points do not cover the problem's symbols")
        points = dict(zip(names, table))
        by_id = {}
        for q, data in zip(questions, doc["questions"]):
            if tuple(data["shape"]) != expected_shape(robot, q) or q.id in by_id:
                raise ValueError(f"question {q.id!r}: a shape {data['shape']} that is not its answer's, or given twice")
            by_id[q.id] = data
        var = doc.get("variant")
        sealed_variant = SealedVariant(str(var["student"]), str(var["label"]), dict(var)) if var else None
        return cls(problem, points, by_id, sealed_variant, source, str(doc["sha256"]))


class SealedProblemReference:
    """Stands in for :class:`robograde.reference.ProblemReference` when grading against a pack:
    the same attributes compare.py reads, and the pack's fixed points for every draw."""

    sealed = True

    def __init__(self, pack: Pack):
        self.pack = pack
        self.problem = pack.problem
        self.robot = pack.problem.robot
        self.resolver = NameResolver(pack.problem)
        self.samples = SAMPLES
        self.symbols = self.robot.symbols()
        self.order = tuple(sorted(self.symbols))
        self.base = None
        self.values = ()
        self.fixed = {}
        self.points = pack.points
        self._questions: dict[str, SealedQuestionReference] = {}

    def specialise(self, problem, values):
        return self  # a pack is one version already

    def draw(self, seed: int, count: int) -> dict[str, np.ndarray]:
        """The pack's own points (the first ``count``; the seed is not used: a pack's points are fixed)."""
        if count > POINTS:
            raise ValueError(f"a pack holds {POINTS} points, not {count}")
        return {n: v[:count] for n, v in self.points.items()} if count < POINTS else self.points

    def question(self, qid: str) -> "SealedQuestionReference":
        if qid not in self._questions:
            self._questions[qid] = SealedQuestionReference(self, self.problem.question(qid), self.pack.questions[qid])
        return self._questions[qid]


class SealedQuestionReference:
    """Stands in for :class:`robograde.reference.QuestionReference`: the correct answer's values at
    the pack's points, the values diagnosis needs, and a 40-digit comparison against stored digits.
    Nothing here is an expression: evaluating elsewhere than at the pack's points gives NaN."""

    sealed = True

    def __init__(self, problem_ref: SealedProblemReference, question: Question, data: dict):
        self.problem_ref = problem_ref
        self.question = question
        self.shape = tuple(int(n) for n in data["shape"])
        self.proofs: dict = {}
        rows, cols = self.shape
        if question.at is not None:
            self.pose_values = _unb64(data["pose_values"], self.shape)
            self.alternatives = [(str(a["code"]), printable(a["detail"]), self._stored(_unb64(a["values"])))
                                 for a in data.get("alternatives", ())]
            self.constant_entries = np.zeros(self.shape, dtype=bool)
            self._R = None
            return
        self._R = _unb64(data["values"], (POINTS, rows, cols))
        self.constant_entries = np.array(data["constant"], dtype=bool).reshape(self.shape)
        self._depends = [[frozenset(str(n) for n in names) for names in row] for row in data["depends"]]
        self._precise = [[None if p is None else [None if v is None else str(v) for v in p] for p in row] for row in data["precise"]]
        for row in self._precise:
            for p in row:
                if p is not None and len(p) != POINTS:
                    raise ValueError("40-digit values for another number of points")
        self.terms = [[None if t is None else self._terms(_unb64(t)) for t in row] for row in data["terms"]]
        if len(self._depends) != rows or len(self._precise) != rows or len(self.terms) != rows:
            raise ValueError(f"question {question.id}: entries that do not fit its shape")
        self.alternatives = [(str(a["code"]), printable(a["detail"]), self._stored(_unb64(a["values"], (POINTS, rows, cols))))
                             for a in data.get("alternatives", ())]
        well_posed, _ = _usable(self._R)
        self._typed = {}
        for name, t in (data.get("typed") or {}).items():
            nodes = [float(x) for x in t["nodes"]]
            table = {}
            for r, row in enumerate(t["entries"]):
                for c, y in enumerate(row):
                    if y is not None:
                        idx = np.flatnonzero(np.isfinite(self._R[:, r, c]) & well_posed)[:SAMPLES]
                        table[(r, c)] = (idx, _unb64(y, (len(nodes), len(idx))))
            self._typed[str(name)] = (nodes, table)

    def _at_points(self, values: dict) -> bool:
        """Whether ``values`` are the pack's points (every symbol at the pack's value)."""
        pts = self.problem_ref.points
        return all(v is pts.get(n) or (len(v) == POINTS and np.array_equal(v, pts[n], equal_nan=True))
                   for n, v in values.items() if n in pts)

    def _stored(self, array: np.ndarray) -> Callable[[dict], np.ndarray]:
        def evaluate(values: dict) -> np.ndarray:
            if self.question.at is not None:
                return array
            return array if self._at_points(values) else np.full_like(array, np.nan)
        return evaluate

    def _terms(self, T: np.ndarray) -> Callable[[dict], np.ndarray]:
        def evaluate(values: dict) -> np.ndarray:
            out = T if self._at_points(values) else np.full_like(T, np.nan)
            return out[:, None, :]
        return evaluate

    def evaluate(self, values: dict) -> np.ndarray:
        """The correct answer at the pack's points (K, rows, cols). With one parameter held at a number
        (a number typed for a symbol), the entries sealed as polynomials in it, at their compared
        points (by interpolation); NaN everywhere else."""
        if self._at_points(values):
            return self._R
        out = np.full_like(self._R, np.nan)
        pts = self.problem_ref.points
        moved = [n for n, v in values.items() if n in pts and not (v is pts[n] or np.array_equal(v, pts[n], equal_nan=True))]
        if len(moved) == 1 and moved[0] in self._typed:
            held = np.asarray(values[moved[0]], dtype=float)
            if len(held) == POINTS and np.all(held == held[0]):
                nodes, table = self._typed[moved[0]]
                w = _lagrange(nodes, float(held[0]))
                for (r, c), (idx, Y) in table.items():
                    out[idx, r, c] = w @ Y
        return out

    def depends_on(self, r: int, c: int) -> set[str]:
        return set(self._depends[r][c])

    def op_count(self, r: int, c: int) -> int:
        """0 where the pack holds the entry's 40-digit values, otherwise more than can be re-evaluated."""
        return 0 if self._R is not None and self._precise[r][c] is not None else MAX_REFERENCE_OPS + 1

    def readable(self, r: int, c: int):
        raise SpecError.at(self.problem_ref.pack.source, (), NO_KEY)

    @property
    def exact(self):
        raise SpecError.at(self.problem_ref.pack.source, (), NO_KEY)

    def decisions(self, rows, mask) -> dict[tuple[int, int], Decision]:
        """No exact decision without the key: every entry that agrees is left to the 40-digit test."""
        return {(r, c): Decision("unknown", 0, 0, "sealed", "a sealed pack holds values, not the answer")
                for r in range(self.shape[0]) for c in range(self.shape[1]) if mask[r, c]}

    def agrees_precisely(self, formula, r: int, c: int, values: dict, points, scale: float, rtol: float = 1e-12) -> bool | None:
        """As :func:`robograde.recheck.agrees_precisely`, against the pack's 40-digit values: whether the
        answer agrees with the correct value to ``rtol`` at the first MAX_POINTS of ``points``; None when
        it is too large, or the pack holds no 40-digit value there (no evidence either way)."""
        stored = self._precise[r][c]
        if stored is None or formula.op_count > MAX_ANSWER_OPS or not self._at_points(values):
            return None
        symbols = self.problem_ref.symbols
        answer = formula.to_sympy(symbols)
        names = sorted(formula.names)
        for i in list(points)[:MAX_POINTS]:
            i = int(i)
            if stored[i] is None:
                return None
            point = {symbols[n]: sp.Float(repr(float(values[n][i])), DIGITS) for n in names if n in symbols}
            a = _value(answer, point)
            if a is None or abs(a.imag) > 1e-30:
                return None
            b = float(stored[i])  # the 40-digit value rounded to a double, as recheck.py compares it
            if abs(a.real - b) > rtol * max(scale, abs(b), 1.0):
                return False
        return True


# --------------------------------------------------------------------------- checking


def check_pack(pack: Pack, path, *, student: str | None = None, symbolic_budget: float | None = 1.0):
    """Read a submission file and grade it against a pack (``robograde check PACK ANSWERS``).

    A pack sealed for one student (``seal --student``) grades that student's version; a
    submission (or ``--student``) naming another student is refused.
    """
    from .grade import _one_submission, grade_submission

    ref = SealedProblemReference(pack)
    submission, skipped = _one_submission(pack.problem, path, ref)
    if pack.variant is not None:
        for who, where in ((student, "--student"), (submission.student, "the submission's student:")):
            if who is not None and str(who).strip() and str(who).strip() != pack.variant.student and who != TEMPLATE_STUDENT:
                raise SubmissionError.at(os.fspath(path), ("student",) if where != "--student" else (),
                                         f"{where} {who!r}, but this pack is the version of student "
                                         f"{pack.variant.student!r}; check with that student's pack")
    result = grade_submission(submission, ref, symbolic_budget=symbolic_budget, reveal=False, variant=pack.variant)
    note = (f"checked against the sealed pack {os.path.basename(pack.source)}: compared at the pack's own sample points "
            "(method: numeric); it shows no answers, and is a self-check, not a grade of record")
    return replace(result, notes=(*result.notes, *skipped, note))

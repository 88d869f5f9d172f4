"""The corpus of class submissions in solutions/<problem-id>/: every file, every question, its verdict.

Each row of :data:`CORPUS` says what the physics says about one answered question of one
corpus file: the verdict status robograde must give and the mistake codes that must be among
``verdict.mistake_codes`` (other codes may be present too). The expectations were derived by
hand (Craig's closed forms, an independent Lagrangian derivation), not copied from robograde.

The course's own reference solutions (solutions/seed-*.yaml) are not part of this corpus.
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from conftest import PROBLEMS, SOLUTIONS
from robograde.compare import MISTAKES, ProblemReference
from robograde.errors import SubmissionError
from robograde.grade import check_file
from robograde.spec import ProblemSpec
from robograde.yamlio import load_yaml, read_text

C, P, I, W, X = "correct", "partial", "incorrect", "invalid", "missing"

RR = "craig-6.7-planar-rr"
STD = "planar-rr-standard-dh"
PUMA = "puma560-arm3"
Q1 = "seed-q1-one-link"
Q2 = "seed-q2-pr"
Q3 = "seed-q3-pr-cartesian"

_RR_ALL = ("M", "V", "G", "tau", "J", "Mx")
_Q3_ALL = ("R01", "R12", "R02", "P02", "Jv", "Jw", "J", "Mx", "Vx", "Gx")


def _all_correct(path: str, questions) -> list:
    return [(path, q, C, ()) for q in questions]


#: (file under solutions/, question id, expected status, mistake codes that must be present)
CORPUS = [
    # ---------------------------------------------------------------- craig-6.7-planar-rr
    *_all_correct(f"{RR}/correct-expanded.yaml", _RR_ALL),
    *_all_correct(f"{RR}/correct-factored.yaml", _RR_ALL),
    *_all_correct(f"{RR}/correct-craig-shorthand.yaml", _RR_ALL),
    *_all_correct(f"{RR}/correct-unicode.yaml", _RR_ALL),
    *_all_correct(f"{RR}/correct-trig-identities.yaml", _RR_ALL),
    *_all_correct(f"{RR}/correct-matrix-strings.yaml", ("M", "V", "G", "tau", "J")),
    *_all_correct(f"{RR}/correct-rate-spellings.yaml", ("V", "tau")),
    (f"{RR}/correct-underscore-subscripts.yaml", "G", C, ()),
    (f"{RR}/correct-underscore-subscripts.yaml", "V", C, ()),
    (f"{RR}/correct-symbol-case.yaml", "J", C, ("symbol_case",)),
    (f"{RR}/correct-symbol-case.yaml", "G", C, ("symbol_case",)),
    (f"{RR}/mistake-M-not-symmetric.yaml", "M", P, ("duplicated_term", "not_symmetric")),
    (f"{RR}/mistake-M-missing-term.yaml", "M", P, ("missing_term", "not_positive_definite")),
    (f"{RR}/mistake-M-doubled.yaml", "M", I, ("constant_factor",)),
    (f"{RR}/mistake-M-rows-swapped.yaml", "M", I, ("entries_swapped", "not_symmetric")),
    (f"{RR}/mistake-M-contains-rates.yaml", "M", P, ("contains_rates",)),
    (f"{RR}/mistake-V-coriolis-missing.yaml", "V", P, ("missing_term",)),
    (f"{RR}/mistake-V-wrong-term-sign.yaml", "V", P, ("wrong_term_sign",)),
    (f"{RR}/mistake-V-sign-flipped.yaml", "V", I, ("sign_flipped",)),
    (f"{RR}/mistake-V-contains-accelerations.yaml", "V", I, ("contains_accelerations",)),
    (f"{RR}/mistake-V-zero.yaml", "V", I, ("zero_given",)),
    (f"{RR}/mistake-G-gravity-sign.yaml", "G", I, ("gravity_sign", "sign_flipped")),
    (f"{RR}/mistake-G-gravity-direction.yaml", "G", I, ("gravity_direction",)),
    (f"{RR}/mistake-G-contains-velocities.yaml", "G", P, ("contains_velocities",)),
    (f"{RR}/mistake-G-missing-term.yaml", "G", P, ("missing_term",)),
    (f"{RR}/mistake-G-half-length.yaml", "G", I, ("constant_factor",)),
    (f"{RR}/mistake-G-dropped-coupled-term.yaml", "G", P, ("missing_term",)),
    # G forgotten: tau = M qdd + V is what gravity along +-Z0 (normal to the plane) would give.
    (f"{RR}/mistake-tau-no-gravity.yaml", "tau", I, ()),
    (f"{RR}/mistake-tau-gravity-sign.yaml", "tau", I, ("gravity_sign",)),
    (f"{RR}/mistake-J-transposed.yaml", "J", P, ("transposed",)),
    (f"{RR}/mistake-J-wrong-frame.yaml", "J", I, ("wrong_frame",)),
    (f"{RR}/mistake-J-columns-swapped.yaml", "J", I, ("entries_swapped",)),
    (f"{RR}/mistake-J-derivative-sign.yaml", "J", P, ("sign_flipped",)),
    (f"{RR}/mistake-J-wrong-term-sign.yaml", "J", P, ("wrong_term_sign",)),
    (f"{RR}/mistake-Mx-wrong-frame.yaml", "Mx", I, ("wrong_frame",)),
    (f"{RR}/mistake-Mx-tip-mass-only.yaml", "Mx", I, ("zero_given",)),
    (f"{RR}/mistake-shapes.yaml", "G", I, ("shape_mismatch",)),
    (f"{RR}/mistake-shapes.yaml", "J", I, ("shape_mismatch",)),
    (f"{RR}/mistake-shapes.yaml", "Mx", I, ("shape_mismatch",)),
    (f"{RR}/invalid-and-missing.yaml", "M", P, ("unreadable",)),
    (f"{RR}/invalid-and-missing.yaml", "V", P, ("unreadable",)),
    (f"{RR}/invalid-and-missing.yaml", "G", P, ("unreadable",)),
    (f"{RR}/invalid-and-missing.yaml", "tau", X, ()),
    (f"{RR}/invalid-and-missing.yaml", "J", X, ()),
    (f"{RR}/invalid-and-missing.yaml", "Mx", X, ()),
    # ---------------------------------------------------------------- planar-rr-standard-dh
    *_all_correct(f"{STD}/correct-craig-shorthand.yaml", ("M", "V", "G", "T02")),
    *_all_correct(f"{STD}/correct-product-of-transforms.yaml", ("M", "V", "G", "T02")),
    *_all_correct(f"{STD}/correct-unicode.yaml", ("M", "V", "G")),
    (f"{STD}/mistake-T02-rotation-transposed.yaml", "T02", P, ("entries_swapped",)),
    (f"{STD}/mistake-T02-modified-dh-origin.yaml", "T02", P, ("missing_term",)),
    (f"{STD}/mistake-T02-rotation-only.yaml", "T02", I, ("shape_mismatch",)),
    (f"{STD}/mistake-T02-transposed.yaml", "T02", P, ("transposed",)),
    (f"{STD}/mistake-G-arm-horizontal.yaml", "G", I, ("zero_given", "gravity_missing")),  # gravity normal to the plane: no G at all
    (f"{STD}/mistake-G-gravity-sign.yaml", "G", I, ("gravity_sign",)),
    (f"{STD}/mistake-V-accelerations-M-case.yaml", "M", C, ("symbol_case",)),
    (f"{STD}/mistake-V-accelerations-M-case.yaml", "V", P, ("contains_accelerations",)),
    (f"{STD}/mistake-M-standard-dh-half-lengths.yaml", "M", I, ("constant_factor",)),
    # ---------------------------------------------------------------- puma560-arm3
    *_all_correct(f"{PUMA}/correct-hand-derived.yaml", ("M", "V", "G", "J0")),
    *_all_correct(f"{PUMA}/correct-shorthand-identities.yaml", ("M", "V", "G", "J0")),
    # G1 = 0 is right whatever the sign of g, but a constant entry earns nothing by itself: G is incorrect.
    (f"{PUMA}/mistake-G-gravity-sign.yaml", "G", I, ("gravity_sign", "sign_flipped")),
    (f"{PUMA}/mistake-G-missing-y2c.yaml", "G", P, ("missing_term",)),
    (f"{PUMA}/mistake-J0-in-frame-1.yaml", "J0", P, ("wrong_frame",)),
    (f"{PUMA}/mistake-J0-linear-only.yaml", "J0", I, ("shape_mismatch",)),
    (f"{PUMA}/mistake-M-Izz3-and-M13-sign.yaml", "M", P, ("missing_term", "sign_flipped")),
    (f"{PUMA}/mistake-V-sign-G-case.yaml", "V", I, ("sign_flipped",)),
    (f"{PUMA}/mistake-V-sign-G-case.yaml", "G", C, ("symbol_case",)),
    # ---------------------------------------------------------------- seed-q1-one-link
    *_all_correct(f"{Q1}/correct-expanded.yaml", ("wd1", "vdc1")),
    *_all_correct(f"{Q1}/correct-matrix-strings.yaml", ("wd1", "vdc1")),
    *_all_correct(f"{Q1}/correct-row-vector-aliases.yaml", ("wd1", "vdc1")),
    *_all_correct(f"{Q1}/correct-energy-identity.yaml", ("wd1", "vdc1")),
    (f"{Q1}/mistake-not-in-time.yaml", "wd1", C, ()),  # theta1_ddot is 2c on the trajectory
    (f"{Q1}/mistake-not-in-time.yaml", "vdc1", P, ("not_in_time", "sign_flipped")),
    (f"{Q1}/mistake-vdc1-in-frame-0.yaml", "wd1", C, ()),
    (f"{Q1}/mistake-vdc1-in-frame-0.yaml", "vdc1", I, ("wrong_frame",)),
    (f"{Q1}/mistake-no-centripetal.yaml", "vdc1", P, ("zero_given",)),
    (f"{Q1}/mistake-square-expanded-wrong.yaml", "vdc1", P, ("missing_term",)),
    (f"{Q1}/mistake-factors.yaml", "wd1", I, ("constant_factor",)),
    (f"{Q1}/mistake-factors.yaml", "vdc1", I, ("constant_factor",)),
    (f"{Q1}/mistake-cross-product-order.yaml", "vdc1", P, ("sign_flipped",)),
    (f"{Q1}/mistake-scalar-and-case.yaml", "wd1", I, ("shape_mismatch",)),
    (f"{Q1}/mistake-scalar-and-case.yaml", "vdc1", C, ("symbol_case",)),
    (f"{Q1}/invalid-implicit-product.yaml", "wd1", C, ()),
    (f"{Q1}/invalid-implicit-product.yaml", "vdc1", P, ("unreadable",)),
    # ---------------------------------------------------------------- seed-q2-pr
    *_all_correct(f"{Q2}/correct-matrix-strings.yaml", ("M", "V", "G")),
    *_all_correct(f"{Q2}/correct-lists.yaml", ("M", "V", "G")),
    *_all_correct(f"{Q2}/correct-rotated-inertia.yaml", ("M", "V", "G")),
    (f"{Q2}/correct-symbol-case.yaml", "M", C, ("symbol_case",)),
    (f"{Q2}/correct-symbol-case.yaml", "V", C, ()),
    (f"{Q2}/correct-symbol-case.yaml", "G", C, ()),
    (f"{Q2}/mistake-scalar-zero.yaml", "M", C, ()),
    (f"{Q2}/mistake-scalar-zero.yaml", "V", I, ("shape_mismatch",)),
    (f"{Q2}/mistake-scalar-zero.yaml", "G", I, ("shape_mismatch",)),
    (f"{Q2}/mistake-M-forgot-m2.yaml", "M", P, ("missing_term",)),
    (f"{Q2}/mistake-M-point-on-axis.yaml", "M", P, ("zero_given", "not_positive_definite")),
    (f"{Q2}/mistake-M-wrong-axis-inertia.yaml", "M", P, ()),
    (f"{Q2}/mistake-G-gravity-along-Z0.yaml", "G", P, ("gravity_direction", "nonzero_given")),
    (f"{Q2}/mistake-G-link1-moment.yaml", "G", P, ("nonzero_given",)),
    (f"{Q2}/mistake-G-with-velocities.yaml", "G", P, ("contains_velocities", "nonzero_given")),
    (f"{Q2}/mistake-V-rp-coriolis.yaml", "V", P, ("nonzero_given",)),
    (f"{Q2}/mistake-V-inertial-terms.yaml", "V", I, ("contains_accelerations", "nonzero_given")),
    (f"{Q2}/invalid-subscript-name.yaml", "M", P, ("unreadable",)),
    (f"{Q2}/invalid-subscript-name.yaml", "V", X, ()),
    (f"{Q2}/invalid-subscript-name.yaml", "G", X, ()),
    # ---------------------------------------------------------------- seed-q3-pr-cartesian
    *_all_correct(f"{Q3}/correct-full.yaml", _Q3_ALL),
    *_all_correct(f"{Q3}/correct-forms.yaml", ("R01", "R12", "R02", "P02", "J", "Vx", "Gx")),
    (f"{Q3}/mistake-prismatic-rotates.yaml", "Jw", P, ("prismatic_rotates", "nonzero_given")),
    (f"{Q3}/mistake-prismatic-rotates.yaml", "J", P, ("prismatic_rotates", "nonzero_given")),
    (f"{Q3}/mistake-rotations-transposed.yaml", "R12", P, ("transposed",)),
    (f"{Q3}/mistake-rotations-transposed.yaml", "R02", P, ("transposed",)),
    (f"{Q3}/mistake-J-in-frame-2.yaml", "J", P, ("wrong_frame",)),
    (f"{Q3}/mistake-Jw-frame-2-Vx-accel.yaml", "Jw", P, ("wrong_frame",)),
    (f"{Q3}/mistake-Jw-frame-2-Vx-accel.yaml", "Vx", P, ("contains_accelerations",)),
    (f"{Q3}/mistake-shapes.yaml", "J", I, ("shape_mismatch",)),
    (f"{Q3}/mistake-shapes.yaml", "Mx", I, ("shape_mismatch",)),
    (f"{Q3}/mistake-shapes.yaml", "Vx", I, ("shape_mismatch",)),
    (f"{Q3}/mistake-slides-along-X0.yaml", "P02", I, ("entries_swapped",)),
    (f"{Q3}/mistake-slides-along-X0.yaml", "Jv", P, ("entries_swapped",)),
    (f"{Q3}/mistake-Gx-gravity-along-Z0.yaml", "Gx", P, ("gravity_direction",)),
    (f"{Q3}/mistake-Mx-and-Jw-sign.yaml", "Mx", P, ("missing_term",)),
    (f"{Q3}/mistake-Mx-and-Jw-sign.yaml", "Jw", P, ("sign_flipped",)),
    (f"{Q3}/invalid-shorthand.yaml", "R12", W, ("unreadable",)),
]


_PARAM = type(pytest.param(None))


def _row(entry) -> tuple:
    """The (file, question, status, codes) of a plain row or of a pytest.param row."""
    return tuple(entry.values) if isinstance(entry, _PARAM) else entry


ROWS = [_row(e) for e in CORPUS]


@lru_cache(maxsize=None)
def _reference(problem_id: str) -> ProblemReference:
    return ProblemReference(ProblemSpec.from_file(PROBLEMS / f"{problem_id}.yaml"))


@lru_cache(maxsize=None)
def _verdicts(rel: str) -> dict:
    """Grade one corpus file once: question id -> verdict."""
    problem_id = rel.split("/")[0]
    ref = _reference(problem_id)
    result = check_file(ref.problem, SOLUTIONS / rel, reference=ref)
    return {r.question.id: r.verdict for r in result.results}


def _ids(entry) -> str:
    rel, qid = _row(entry)[:2]
    return f"{rel.removesuffix('.yaml')}:{qid}"


@pytest.mark.parametrize(("rel", "qid", "status", "codes"), CORPUS, ids=[_ids(e) for e in CORPUS])
def test_corpus_verdict(rel, qid, status, codes):
    verdict = _verdicts(rel)[qid]
    assert verdict.status == status, f"{rel} {qid}: {verdict.status} {verdict.mistake_codes} {verdict.feedback}"
    for code in codes:
        assert code in verdict.mistake_codes, f"{rel} {qid}: {code!r} not in {verdict.mistake_codes}"


def _corpus_files() -> list[str]:
    return sorted(p.relative_to(SOLUTIONS).as_posix() for p in SOLUTIONS.glob("*/*.yaml"))


def _document(rel: str) -> dict:
    path = SOLUTIONS / rel
    return load_yaml(read_text(path, error=SubmissionError, max_bytes=2_000_000), source=str(path), error=SubmissionError)


def test_corpus_table_covers_every_file_and_question():
    """Every corpus file is in the table with every question it answers, and is for its folder's problem."""
    files = _corpus_files()
    assert files, "no corpus files found"
    listed = {(rel, qid) for rel, qid, _, _ in ROWS}
    assert len(listed) == len(ROWS), "a (file, question) pair is listed twice"
    assert {rel for rel, _ in listed} == set(files), "table and solutions/*/ disagree"
    problems = {p.stem for p in PROBLEMS.glob("*.yaml")}
    for rel in files:
        folder, name = rel.split("/")
        assert folder in problems and folder != "puma560", rel
        doc = _document(rel)
        assert doc["problem"] == folder, f"{rel}: problem {doc['problem']!r} is not its folder's"
        assert doc.get("student") == name.removesuffix(".yaml"), f"{rel}: student should be the file name"
        known = {q.id for q in _reference(folder).problem.questions}
        answered = set(map(str, doc["answers"]))
        assert answered <= known, f"{rel}: unknown questions {answered - known}"
        missing_rows = {q for q in answered if (rel, q) not in listed}
        assert not missing_rows, f"{rel}: questions not in the table: {sorted(missing_rows)}"
        first = (SOLUTIONS / rel).read_text(encoding="utf-8").splitlines()[0]
        assert first.startswith("# "), f"{rel}: the first line should be a comment saying what it shows"


def test_corpus_codes_are_known_and_every_listed_code_is_covered():
    """The table only uses codes robograde defines, and the corpus exercises the codes the brief asks for."""
    used = {code for _, _, _, codes in ROWS for code in codes}
    assert used <= set(MISTAKES), used - set(MISTAKES)
    wanted = {
        "sign_flipped", "constant_factor", "missing_term", "wrong_term_sign", "transposed", "entries_swapped",
        "wrong_frame", "gravity_sign", "gravity_direction", "contains_accelerations", "contains_velocities",
        "not_symmetric", "zero_given", "prismatic_rotates", "not_in_time", "symbol_case", "shape_mismatch",
    }
    assert wanted <= used, wanted - used
    statuses = {status for _, _, status, _ in ROWS}
    assert statuses == {C, P, I, W, X}

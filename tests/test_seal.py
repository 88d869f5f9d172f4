"""Sealed self-check packs (``robograde seal``; ``check PACK ANSWERS``): the same grades, no key.

The ground truth for "same grades" is the full problem file graded by ``check``: a pack must
give every corpus submission (solutions/<problem>/*.yaml and the course's solutions/<problem>.yaml)
the same verdicts, scores and mistake codes, question by question and entry by entry. The ground
truth for "no key" is the reference itself: no reference entry, in any form, may be in the pack.
Physics answers come from Craig's closed forms (tests/class_factory.py).
"""

from __future__ import annotations

import gzip
import json
import re
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml
from click.testing import CliRunner

from class_factory import CRAIG_G, craig_student, varied_craig_problem
from conftest import BUNDLED, PROBLEMS, ROOT, SOLUTIONS, SYMBOLIC
from robograde import pack as packmod
from robograde.commands import cli
from robograde.errors import FormulaError, SpecError, SubmissionError
from robograde.grade import check_file
from robograde.names import NameResolver
from robograde.pack import check_pack, read_pack, seal, write_pack
from robograde.reference import ProblemReference
from robograde.spec import ProblemSpec
from robograde.variants import value_text, variant

SECRET = b"robotics-2026-course-secret-do-not-share"
CRAIG = "craig-6.7-planar-rr"


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], prog_name="robograde")


@lru_cache(maxsize=None)
def sealed(name: str, tmp: str) -> tuple[ProblemSpec, ProblemReference, Path]:
    """A bundled problem, its reference, and its pack written under ``tmp`` (built once per session)."""
    spec = ProblemSpec.from_file(PROBLEMS / f"{name}.yaml")
    ref = ProblemReference(spec)
    path = Path(tmp) / f"{name}.rgpack"
    write_pack(seal(spec, reference=ref), path)
    return spec, ref, path


@pytest.fixture(scope="session")
def packs(tmp_path_factory):
    tmp = str(tmp_path_factory.mktemp("packs"))
    return lambda name: sealed(name, tmp)


def corpus(name: str) -> list[Path]:
    """Every corpus file of a problem: the class's submissions and the course's reference solution."""
    files = sorted((SOLUTIONS / name).glob("*.yaml"))
    own = SOLUTIONS / f"{name}.yaml"
    return files + ([own] if own.exists() else [])


def grades(result) -> list:
    """What must agree: per question its status, score and mistake codes, per entry its verdict and codes."""
    return [(r.question.id, r.verdict.status, r.score, r.verdict.mistake_codes,
             tuple((e.index, e.verdict, e.mistakes, e.constant) for e in r.verdict.entries)) for r in result.results]


def assert_same_grades(spec, ref, pack, path):
    full = check_file(spec, path, reference=ref)
    sealed_result = check_pack(pack, path)
    assert grades(sealed_result) == grades(full), path.name
    assert sealed_result.score == full.score
    assert all(r.verdict.method == "numeric" for r in sealed_result.results)
    assert all(e.method == "numeric" for r in sealed_result.results for e in r.verdict.entries)


# --------------------------------------------------------------------------- same grades


@pytest.mark.parametrize("name", [n for n in SYMBOLIC if corpus(n)])
def test_pack_gives_same_verdicts_as_problem(packs, name):
    spec, ref, path = packs(name)
    pack = read_pack(path)
    files = corpus(name)
    assert files
    for f in files:
        assert_same_grades(spec, ref, pack, f)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in BUNDLED if n not in SYMBOLIC and corpus(n)])
def test_pack_gives_same_verdicts_as_problem_puma(packs, name):
    spec, ref, path = packs(name)
    pack = read_pack(path)
    for f in corpus(name):
        assert_same_grades(spec, ref, pack, f)


@pytest.mark.parametrize("name", SYMBOLIC)
def test_pack_grades_the_answer_key_correct(packs, name, tmp_path):
    """The problem's own key (solve --format json) is a perfect submission against its pack too."""
    spec, ref, path = packs(name)
    key = run("solve", PROBLEMS / f"{name}.yaml", "--format", "json")
    assert key.exit_code == 0, key.output
    answers = tmp_path / "key.json"
    answers.write_text(key.stdout)
    result = check_pack(read_pack(path), answers)
    assert result.all_correct and result.score == result.max_score
    assert grades(result) == grades(check_file(spec, answers, reference=ref))


@pytest.mark.slow
def test_full_puma_pack_agrees_on_the_gravity_terms(tmp_path):
    """The 6-DOF Puma 560: its G (Craig's closed form via the reference) right, sign-flipped, zero."""
    spec = ProblemSpec.from_file(PROBLEMS / "puma560.yaml")
    ref = ProblemReference(spec)
    path = tmp_path / "puma560.rgpack"
    write_pack(seal(spec, reference=ref), path)
    pack = read_pack(path)
    G = [sp.sstr(e) for e in ref.question("G").exact]
    for answers in ({"G": G}, {"G": [f"-({e})" for e in G]}, {"G": ["0"] * len(G)}):
        sub = tmp_path / "answers.yaml"
        sub.write_text(yaml.safe_dump({"problem": spec.id, "answers": answers}))
        assert_same_grades(spec, ref, pack, sub)


def test_pack_rechecks_at_40_digits_what_the_problem_decides_exactly(packs, tmp_path):
    """An answer the problem proves different by 1e-12 theta1 is wrong against the pack too (40 digits,
    close_but_wrong instead of proven_different, same score); an exact zero that double precision
    loses (1e12 (sin^2 + cos^2 - 1)) is right against both."""
    spec, ref, path = packs(CRAIG)
    pack = read_pack(path)
    cases = {"tiny": f"{CRAIG_G[0]} + 1e-12*theta1", "cancel": f"{CRAIG_G[0]} + 1e12*(sin(theta1)^2 + cos(theta1)^2 - 1)"}
    out = {}
    for label, g1 in cases.items():
        sub = tmp_path / f"{label}.yaml"
        sub.write_text(yaml.safe_dump({"problem": CRAIG, "answers": {"G": [g1, CRAIG_G[1]]}}))
        full, sealed_g = check_file(spec, sub, reference=ref).results[2], check_pack(pack, sub).results[2]
        assert (sealed_g.verdict.status, sealed_g.score) == (full.verdict.status, full.score)
        out[label] = (full.verdict.entries[0].mistakes, sealed_g.verdict.entries[0].mistakes)
    assert out["tiny"] == (("proven_different",), ("close_but_wrong",))
    assert out["cancel"] == ((), ())


def test_pack_names_a_number_typed_for_a_symbol(packs, tmp_path):
    """9.81 written for g in Craig's G[1] = m2 l2 g c12 + (m1 + m2) l1 g c1: number_for_symbol, as the problem says."""
    spec, ref, path = packs(CRAIG)
    sub = tmp_path / "typed.yaml"
    g1 = CRAIG_G[0].replace("g*", "9.81*")
    sub.write_text(yaml.safe_dump({"problem": CRAIG, "answers": {"G": [g1, CRAIG_G[1]]}}))
    sealed_g = check_pack(read_pack(path), sub).results[2]
    assert sealed_g.verdict.entries[0].mistakes == ("number_for_symbol",)
    assert sealed_g.verdict.entries[0].detail == "9.81 for g"
    assert grades(check_pack(read_pack(path), sub)) == grades(check_file(spec, sub, reference=ref))


# --------------------------------------------------------------------------- no key in the pack


def _strings(node):
    if isinstance(node, str):
        yield node
    elif isinstance(node, dict):
        for k, v in node.items():
            yield k
            yield from _strings(v)
    elif isinstance(node, list):
        for v in node:
            yield from _strings(v)


@pytest.mark.parametrize("name", SYMBOLIC)
def test_pack_holds_no_reference_expression(packs, name):
    spec, ref, path = packs(name)
    text = path.read_text()
    doc = json.loads(text)
    # no robot: no DH table, mass properties, gravity vector or tool point; of a trajectory only the
    # joint's function of t that the question states (never its rates, which answers are made of)
    assert not {"links", "gravity", "tool", "joints"} & set(doc), sorted(doc)
    assert all(set(j) <= {"index", "type", "variable", "rate", "acceleration", "range"} for j in doc["symbols"]["joints"])
    assert not re.search(r"\b(sin|cos|tan|sqrt|Symbol|Mul|Add|Pow)\(", text)
    # no reference entry as text, in any of its printed forms
    for q in spec.questions:
        qref = ref.question(q.id)
        for r in range(qref.shape[0]):
            for c in range(qref.shape[1]):
                exact = qref.exact[r, c]
                if not exact.free_symbols:
                    continue  # a constant entry: 0 or 1 is everywhere
                for form in {sp.sstr(exact), str(exact), sp.sstr(qref.readable(r, c)), sp.sstr(sp.expand(exact))}:
                    if not re.fullmatch(r"-?[A-Za-z_]\w*", form):  # a lone symbol is the problem's notation
                        assert form not in text, (q.id, r, c, form)
    # no string in the pack is an expression (more than one symbol or number) equal to a reference entry
    resolver = NameResolver(spec)
    values = read_pack(path).points
    answers = [ref.question(q.id).evaluate(values) for q in spec.questions if q.at is None]
    for s in set(_strings(doc)):
        try:
            f = resolver.parse(s, set())
        except FormulaError:
            continue
        if not f.names or re.fullmatch(r"[A-Za-z_]\w*", s.strip()):
            continue  # a number or a symbol's name: the problem's notation
        with np.errstate(all="ignore"):
            v = np.broadcast_to(np.asarray(f.evaluate(values), dtype=float), (len(next(iter(values.values()))),))
        for R in answers:
            for r in range(R.shape[1]):
                for c in range(R.shape[2]):
                    assert not np.allclose(v, R[:, r, c], rtol=1e-9, atol=1e-12), (s, r, c)


def test_solve_refuses_a_pack(packs):
    _, _, path = packs(CRAIG)
    result = run("solve", path)
    assert result.exit_code == 2
    assert "this pack holds no answer key" in result.output and str(path) in result.output
    assert "Traceback" not in result.output


# --------------------------------------------------------------------------- the command line


def test_check_on_a_pack_reports_method_numeric(packs):
    _, _, path = packs(CRAIG)
    good = SOLUTIONS / CRAIG / "correct-expanded.yaml"
    text = run("check", path, good)
    assert text.exit_code == 0, text.output
    assert "correct (numeric)" in text.stdout and "sealed pack" in text.stdout
    data = json.loads(run("check", path, good, "--format", "json").stdout)
    assert {q["method"] for q in data["questions"]} == {"numeric"}
    wrong = run("check", path, SOLUTIONS / CRAIG / "mistake-G-gravity-sign.yaml", "--format", "json")
    assert wrong.exit_code == 1
    g = next(q for q in json.loads(wrong.stdout)["questions"] if q["id"] == "G")
    assert "gravity_sign" in g["mistakes"] and g["verdict"] == "incorrect"


def test_seal_command_writes_a_pack_that_check_reads(tmp_path):
    out = tmp_path / "hw4.rgpack"
    result = run("seal", PROBLEMS / "seed-q2-pr.yaml", "-o", out)
    assert result.exit_code == 0, result.output
    sub = SOLUTIONS / "seed-q2-pr" / "mistake-M-forgot-m2.yaml"
    spec = ProblemSpec.from_file(PROBLEMS / "seed-q2-pr.yaml")
    assert grades(check_pack(read_pack(out), sub)) == grades(check_file(spec, sub))
    # the same pack, byte for byte, when sealed again; gzip-compressed when named .gz
    again = tmp_path / "again.rgpack"
    assert run("seal", PROBLEMS / "seed-q2-pr.yaml", "-o", again).exit_code == 0
    assert again.read_bytes() == out.read_bytes()
    packed = tmp_path / "hw4.rgpack.gz"
    assert run("seal", PROBLEMS / "seed-q2-pr.yaml", "-o", packed).exit_code == 0
    assert packed.read_bytes()[:2] == b"\x1f\x8b" and gzip.decompress(packed.read_bytes()) == out.read_bytes()
    assert grades(check_pack(read_pack(packed), sub)) == grades(check_file(spec, sub))


def test_template_of_a_pack_is_the_problems_template(packs):
    _, _, path = packs(CRAIG)
    assert run("template", path).stdout == run("template", PROBLEMS / f"{CRAIG}.yaml").stdout


def _damaged(path: Path, tmp_path: Path) -> dict[str, Path]:
    raw = path.read_bytes()
    doc = json.loads(raw)
    cases = {}
    cases["truncated"] = raw[: len(raw) // 2]
    flipped = dict(doc)
    flipped["problem"] = dict(doc["problem"], title="another title")  # content changed, sha256 not
    cases["tampered"] = json.dumps(flipped).encode()
    cases["foreign"] = json.dumps({"format": "something-else", "version": 1}).encode()
    cases["future"] = json.dumps(dict(doc, version=99)).encode()
    cases["gzip-garbage"] = b"\x1f\x8b" + bytes(range(200))
    cases["binary"] = bytes(range(256)) * 4
    broken = dict(doc, questions=[{"id": "M"}])
    broken["sha256"] = packmod._digest(broken)  # consistent, but not a pack's structure
    cases["structure"] = json.dumps(broken).encode()
    out = {}
    for name, data in cases.items():
        p = tmp_path / f"{name}.rgpack"
        p.write_bytes(data)
        out[name] = p
    return out


def test_damaged_or_foreign_pack_is_one_clear_error(packs, tmp_path):
    _, _, path = packs("seed-q2-pr")
    sub = SOLUTIONS / "seed-q2-pr" / "correct-lists.yaml"
    for name, bad in _damaged(path, tmp_path).items():
        result = run("check", bad, sub)
        assert result.exit_code == 2, (name, result.output)
        assert str(bad) in result.output and "Traceback" not in result.output, (name, result.output)
        assert len(result.output.strip().splitlines()) == 1, (name, result.output)
        with pytest.raises(SpecError):
            read_pack(bad)


def test_oversized_pack_is_refused_unread(packs, tmp_path, monkeypatch):
    _, _, path = packs("seed-q2-pr")
    monkeypatch.setattr(packmod, "MAX_PACK_BYTES", 1000)
    with pytest.raises(SpecError, match="limit is 1,000"):
        read_pack(path)
    bomb = tmp_path / "bomb.rgpack"
    bomb.write_bytes(gzip.compress(b"{" + b" " * 5000 + b"}"))
    monkeypatch.setattr(packmod, "MAX_JSON_BYTES", 1000)
    with pytest.raises(SpecError, match="decompressed"):
        read_pack(bomb)


# --------------------------------------------------------------------------- per-student versions


def _version_values(problem: Path, student: str) -> dict[str, str]:
    version = variant(ProblemSpec.from_file(problem), SECRET, student)
    return {name: value_text(v) for name, v in version.values}


def test_variant_pack_equals_the_students_variant_check(tmp_path):
    problem = varied_craig_problem(tmp_path / "varied.yaml")
    secret = tmp_path / "secret"
    secret.write_bytes(SECRET)
    out = tmp_path / "alice.rgpack"
    result = run("seal", problem, "--student", "alice", "--secret-file", secret, "-o", out)
    assert result.exit_code == 0, result.output
    pack = read_pack(out)
    assert pack.variant is not None and pack.variant.student == "alice"
    values = _version_values(problem, "alice")
    spec = ProblemSpec.from_file(problem)
    ref = ProblemReference(spec)
    for kind in ("correct", "sign_v", "gravity_sign", "no_g"):
        doc = craig_student(kind, values)
        doc["student"] = "alice"
        sub = tmp_path / f"{kind}.yaml"
        sub.write_text(yaml.safe_dump(doc, sort_keys=False))
        full = check_file(spec, sub, secret=SECRET, reference=ref)
        sealed_result = check_pack(pack, sub)
        assert grades(sealed_result) == grades(full), kind
        assert sealed_result.variant.info() == full.variant.info()
        status = {r.question.id: r.verdict.status for r in sealed_result.results}
        wrong = {"correct": set(), "sign_v": {"V"}, "gravity_sign": {"G", "tau"}, "no_g": {"G"}}[kind]
        assert {q for q in ("M", "V", "G", "tau") if status[q] != "correct"} == wrong, (kind, status)
    # the varied parameters are numbers in the pack's version: no longer symbols of it
    assert not {"l1", "l2"} & set(pack.problem.robot.symbols())
    # bob's submission is not graded against alice's pack
    doc = craig_student("correct", _version_values(problem, "bob"))
    doc["student"] = "bob"
    sub = tmp_path / "bob.yaml"
    sub.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(SubmissionError, match="version of student 'alice'"):
        check_pack(pack, sub)


def test_sealing_a_varied_problem_needs_a_student(tmp_path):
    problem = varied_craig_problem(tmp_path / "varied.yaml")
    secret = tmp_path / "secret"
    secret.write_bytes(SECRET)
    result = run("seal", problem, "--secret-file", secret, "-o", tmp_path / "p.rgpack")
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert not (tmp_path / "p.rgpack").exists()


# --------------------------------------------------------------------------- rules and numeric questions


AUTHORING_EXAMPLE = {
    "M": {"feedback": [{"when": {"equals": "m2*l2^2", "entry": "M[1,1]"},
                        "say": "M[1,1] is the inertia about joint 1 of both links, not only of link 2.", "credit": 0.25}]},
    "G": {"feedback": [{"when": {"mistake": "gravity_sign"}, "say": "Check the direction of g in frame {0}."}]},
}


def test_pack_applies_feedback_rules_and_numeric_questions_alike(tmp_path):
    """Craig 6.7 with the authoring guide's rules and a numeric question (the torques holding the
    arm at theta = 30deg, 45deg): rules matched and numbers judged as the problem does, no rule text
    of an expression in the pack."""
    data = yaml.safe_load((PROBLEMS / f"{CRAIG}.yaml").read_text())
    data["questions"] = [q for q in data["questions"] if q["id"] in ("M", "G", "tau")]
    for q in data["questions"]:
        q.update(AUTHORING_EXAMPLE.get(q["id"], {}))
    data["questions"].append({"id": "tau_hold", "ask": "joint_torques", "points": 2, "sigfigs": 3,
                              "at": {"theta1": "30deg", "theta2": "45deg", "theta1_dot": 0, "theta2_dot": 0,
                                     "theta1_ddot": 0, "theta2_ddot": 0, "m1": 2, "m2": 1, "l1": 1, "l2": 1, "g": 9.81}})
    problem = tmp_path / "rules.yaml"
    problem.write_text(yaml.safe_dump(data, sort_keys=False))
    spec = ProblemSpec.from_file(problem)
    ref = ProblemReference(spec)
    out = tmp_path / "rules.rgpack"
    write_pack(seal(spec, reference=ref), out)
    assert "m2*l2^2" not in out.read_text() and "l2**2*m2" not in out.read_text()
    pack = read_pack(out)
    # tau at the pose (Craig 6.7: G with qd = qdd = 0), by hand: c1 = cos 30deg, c12 = cos 75deg
    c1, c12 = np.cos(np.pi / 6), np.cos(5 * np.pi / 12)
    tau = [1 * 1 * 9.81 * c12 + 3 * 1 * 9.81 * c1, 1 * 1 * 9.81 * c12]
    for kind, extra in (("correct", {"tau_hold": [f"{t:.3f}" for t in tau]}),
                        ("gravity_sign", {"tau_hold": [f"{-t:.3f}" for t in tau]}),
                        ("correct", {"M": [["m2*l2^2", "l2^2*m2 + l1*l2*m2*c2"], ["l2^2*m2 + l1*l2*m2*c2", "l2^2*m2"]],
                                     "tau_hold": [f"{tau[0]:.1f}", f"{tau[1]:.3f}"]})):
        doc = craig_student(kind)
        doc["answers"].update(extra)
        sub = tmp_path / "answers.yaml"
        sub.write_text(yaml.safe_dump(doc, sort_keys=False))
        full, sealed_result = check_file(spec, sub, reference=ref), check_pack(pack, sub)
        assert grades(sealed_result) == grades(full)
        assert [r.verdict.rules for r in sealed_result.results] == [r.verdict.rules for r in full.results]
    assert any(r.verdict.rules for r in full.results)  # the last submission matched the M[1,1] rule


# --------------------------------------------------------------------------- review fixes: packs as untrusted files


ONE_LINE_PACK = "{path}: this is a sealed self-check pack (robograde seal); {command} needs the problem file"


def test_pack_given_to_a_command_that_needs_the_problem_file_is_one_line(packs, tmp_path):
    """sheet, draw, variant, verify, gradescope, seal and grade need the problem file: a pack (named
    .rgpack, or gzip data under another name) is one line naming the file and the command, exit 2."""
    _, _, path = packs("seed-q2-pr")
    renamed = tmp_path / "hw4.bin"
    renamed.write_bytes(gzip.compress(path.read_bytes()))
    for pack in (path, renamed):
        commands = {
            "sheet": ["sheet", pack], "draw": ["draw", pack, "-o", tmp_path / "arm.svg"],
            "variant": ["variant", pack, "--student", "ada"], "verify": ["verify", PROBLEMS / "seed-q1-one-link.yaml", pack],
            "gradescope": ["gradescope", pack, "-o", tmp_path / "autograder.zip"], "seal": ["seal", pack, "-o", tmp_path / "again.rgpack"],
            "grade": ["grade", PROBLEMS / "seed-q1-one-link.yaml", pack, "--submissions", SOLUTIONS / "seed-q2-pr", "-o", tmp_path / "out"],
        }
        for command, args in commands.items():
            result = run(*args)
            assert result.exit_code == 2, (command, result.output)
            assert result.output.strip().splitlines() == [f"Error: {ONE_LINE_PACK.format(path=pack, command=command)}"], result.output
    assert not (tmp_path / "out").exists() and not (tmp_path / "autograder.zip").exists()



def test_a_pack_in_a_folder_of_problems_is_named_never_skipped(packs, tmp_path):
    """`grade FOLDER` reads the folder's problem files; a sealed pack left among them is the same one
    line as a pack given by name (exit 2), not silently passed over."""
    _, _, path = packs("seed-q2-pr")
    folder = tmp_path / "problems"
    folder.mkdir()
    (folder / "seed-q1-one-link.yaml").write_bytes((PROBLEMS / "seed-q1-one-link.yaml").read_bytes())
    pack = folder / "hw4.rgpack"
    pack.write_bytes(path.read_bytes())
    result = run("grade", folder, "--submissions", SOLUTIONS / "seed-q1-one-link", "-o", tmp_path / "out")
    assert result.exit_code == 2, result.output
    assert result.output.strip().splitlines() == [f"Error: {ONE_LINE_PACK.format(path=pack, command='grade')}"], result.output

def _edited(doc: dict, tmp_path: Path, name: str, edit, raw: dict | None = None) -> Path:
    """``doc`` changed by ``edit`` and given a consistent sha256 (anyone can recompute it); ``raw``:
    placeholder strings written as these JSON tokens (1e400, NaN), the sha256 of the parsed result."""
    d = json.loads(json.dumps(doc))
    edit(d)
    d["sha256"] = "@sha@"
    text = json.dumps(d)
    for placeholder, token in (raw or {}).items():
        text = text.replace(json.dumps(placeholder), token)
    text = text.replace("@sha@", packmod._digest(json.loads(text)))
    path = tmp_path / f"{name}.rgpack"
    path.write_text(text)
    return path


def _set(*keys, value):
    def edit(d):
        node = d
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return edit


EDITS = {
    # name: (edit, raw tokens, the field path the error names)
    "points-nan": (_set("questions", 0, "points", value="@x@"), {"@x@": "NaN"}, "questions[1].points (question 1)"),
    "points-overflow": (_set("questions", 0, "points", value="@x@"), {"@x@": "1e400"}, "questions[1].points (question 1)"),
    "points-negative": (_set("questions", 0, "points", value=-5), None, "questions[1].points (question 1)"),
    "sample-nan": (_set("symbols", "parameters", 0, "sample", value=["@x@", 1.0]), {"@x@": "NaN"}, "symbols.parameters[1].sample[1]"),
    "sample-reversed": (_set("symbols", "parameters", 0, "sample", value=[2.0, 1.0]), None, "symbols.parameters[1].sample"),
    "mistake-code": (_set("questions", 2, "alternatives", 0, "code", value="rm -rf"), None, "questions[3].alternatives[1].code (question 3)"),
    "title-huge": (_set("problem", "title", value="x" * 100_000), None, "problem.title"),
    "shape": (_set("questions", 0, "shape", value=[3, 3]), None, "questions[1].values.shape (question 1)"),
    "values-inf": (lambda d: d["questions"][0].update(values=packmod._b64(np.full((packmod.POINTS, 2, 2), np.inf))),
                   None, "questions[1].values (question 1)"),
    "points-values-nan": (lambda d: d["points"].update(values=packmod._b64(np.full(
        (len(d["points"]["names"]), packmod.POINTS), np.nan))), None, "points.values"),
    "digits": (_set("questions", 0, "precise", 0, 0, value=["1e5000"] * packmod.POINTS), None, "questions[1].precise[1][1][1] (question 1)"),
}


def test_edited_pack_is_one_error_naming_the_field(packs, tmp_path):
    """A pack edited and given a recomputed sha256 is checked like a problem file: NaN or infinite or
    negative points, a NaN or reversed sample range, an unknown mistake code, a huge title, a shape
    that is not its values', non-finite values: one error naming the file and the field, exit 2."""
    _, _, path = packs(CRAIG)
    doc = json.loads(path.read_text())
    assert [q["id"] for q in doc["questions"][:3]] == ["M", "V", "G"] and doc["questions"][2]["alternatives"]
    sub = SOLUTIONS / CRAIG / "correct-expanded.yaml"
    for name, (edit, raw, field_path) in EDITS.items():
        bad = _edited(doc, tmp_path, name, edit, raw)
        result = run("check", bad, sub)
        assert result.exit_code == 2, (name, result.output)
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"Error: {bad}: {field_path}: "), (name, result.output)
        with pytest.raises(SpecError):
            read_pack(bad)


def test_truncated_gzip_pack_says_the_compressed_data_is_cut_short(packs, tmp_path):
    _, _, path = packs("seed-q2-pr")
    whole = gzip.compress(path.read_bytes())
    cut = tmp_path / "cut.rgpack.gz"
    cut.write_bytes(whole[: len(whole) * 3 // 5])
    with pytest.raises(SpecError, match="compressed data is cut short"):
        read_pack(cut)
    result = run("check", cut, SOLUTIONS / "seed-q2-pr" / "correct-lists.yaml")
    assert result.exit_code == 2 and "cut short" in result.output and "not JSON" not in result.output


def test_pack_text_is_shown_escaped(packs, tmp_path):
    """A title (and question title) with ANSI escapes and a newline, in the terminal report, the
    HTML page's <title> and the template's comment: escaped, one line, as problem text is."""
    _, _, path = packs("seed-q2-pr")
    doc = json.loads(path.read_text())
    hostile = "\x1b]0;owned\x07\x1b[2J\nanswers: {}"
    def edit(d):
        d["problem"]["title"] = hostile
        d["questions"][0]["title"] = hostile
    bad = _edited(doc, tmp_path, "hostile", edit)
    sub = SOLUTIONS / "seed-q2-pr" / "correct-lists.yaml"
    text, page, template = run("check", bad, sub), run("check", bad, sub, "-f", "html"), run("template", bad)
    for result in (text, page, template):
        assert result.exit_code in (0, 1) and "\x1b" not in result.output and "\x07" not in result.output, result.output
        assert "\\x1b]0;owned\\x07\\x1b[2J\\nanswers: {}" in result.output
    assert re.search(r"<title>\\x1b\]0;owned\\x07\\x1b\[2J\\nanswers: \{\}: check</title>", page.output)
    assert yaml.safe_load(template.output)["answers"] != {}  # the title's "answers: {}" stays inside its comment


def test_sealing_with_student_a_problem_that_does_not_vary_says_so(packs, tmp_path):
    """--student on a problem that does not vary: the pack everyone gets, and a note saying so."""
    _, _, path = packs("seed-q2-pr")
    out = tmp_path / "ada.rgpack"
    result = run("seal", PROBLEMS / "seed-q2-pr.yaml", "--student", "ada", "-o", out)
    assert result.exit_code == 0, result.output
    assert "does not vary per student, so --student has no effect" in result.stderr
    assert out.read_bytes() == path.read_bytes()


def test_sealing_a_varied_problem_without_a_student_names_the_seal_command(tmp_path):
    problem = varied_craig_problem(tmp_path / "varied.yaml")
    result = run("seal", problem, "-o", tmp_path / "p.rgpack")
    assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1, result.output
    assert f"robograde seal {problem} --student ID --secret-file F" in result.output
    assert "in the submission" not in result.output
    assert not (tmp_path / "p.rgpack").exists()


def test_sealing_numeric_questions_says_their_numbers_are_in_the_pack(tmp_path):
    """A question with at: puts its correct numbers in the pack: seal says so; a symbolic one does not."""
    data = yaml.safe_load((PROBLEMS / "seed-q1-one-link.yaml").read_text())
    data["questions"].append({"id": "wd1_at", "ask": "angular_acceleration", "link": 1, "frame": 1, "points": 1,
                              "at": {"t": 1, "b": 1, "c": 2}})
    problem = tmp_path / "numeric.yaml"
    problem.write_text(yaml.safe_dump(data, sort_keys=False))
    result = run("seal", problem, "-o", tmp_path / "numeric.rgpack")
    assert result.exit_code == 0, result.output
    assert "wd1_at asks for numbers at a pose (at:): the correct numbers are in the pack" in result.stderr
    plain = run("seal", PROBLEMS / "seed-q1-one-link.yaml", "-o", tmp_path / "plain.rgpack")
    assert plain.exit_code == 0 and "numbers" not in plain.stderr


def test_seal_makes_the_folder_of_the_pack(tmp_path):
    """packs.md seals one pack per student into packs/STUDENT/: the folder need not exist yet."""
    out = tmp_path / "packs" / "ada-gh" / "q2.rgpack"
    result = run("seal", PROBLEMS / "seed-q2-pr.yaml", "-o", out)
    assert result.exit_code == 0, result.output
    assert out.is_file() and run("template", out).exit_code == 0


def test_solve_of_a_pack_that_does_not_exist_says_so(tmp_path):
    result = run("solve", tmp_path / "hw5.rgpack")
    assert result.exit_code == 2
    assert "no such file" in result.stderr and "answer key" not in result.stderr

"""Hostile or odd inputs (issue 9): each is refused with one located message, or costs only its own entry.

- Loader oddities (invalid dates, huge integers, explicit tags) are located exit-2 errors or plain text,
  never a traceback (exit 1 would mean "wrong answer").
- Exact numbers are counted by all their digits, so a formula cannot make sympy build huge rationals.
- An answer's shape is checked before its entries are parsed; an answer's parsing work is bounded.
- Non-regular files (a FIFO, /dev/zero) are refused unread.
- The parse memo a worker shares across students is bounded, and emptied after a student who failed.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest
import yaml
from click.testing import CliRunner

from conftest import PROBLEMS, ROOT, SOLUTIONS
from robograde import batch, names, yamlio
from robograde.commands import cli
from robograde.compare import ProblemReference
from robograde.errors import FormulaError, ResourceLimitError, SubmissionError
from robograde.grade import check_file
from robograde.names import NameResolver
from robograde.parse import NOT_READ
from robograde.safeexpr import parse_formula

SEED_Q2 = str(PROBLEMS / "seed-q2-pr.yaml")
CRAIG = str(PROBLEMS / "craig-6.7-planar-rr.yaml")
Q2_ANSWERS = 'problem: seed-q2-pr\nanswers:\n  M: [["m1 + m2", 0], [0, Izz2]]\n  V: [0, 0]\n  G: [0, 0]\n'
ONE = "1.000000000000000000000000000001"  # exactly (10**30 + 1)/10**30
BOMB = f"0*((({ONE}**64)**64)**4 + 1/3)"


@pytest.fixture(params=["libyaml", "python"])
def loader(request, monkeypatch):
    """Run the test with the C loader (when PyYAML has it) and with the pure-Python one."""
    if request.param == "libyaml":
        if not hasattr(yaml, "CSafeLoader"):
            pytest.skip("PyYAML without libyaml")
    else:
        monkeypatch.setattr(yamlio, "_Loader", yamlio._PureLoader)
    return request.param


def check(tmp_path, text: str, problem: str = SEED_Q2, name: str = "sub.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return CliRunner().invoke(cli, ["check", problem, str(path)])


def assert_one_line_error(result, *phrases: str) -> str:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)  # no Python exception escaped
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1, result.output
    for phrase in phrases:
        assert phrase in lines[0], lines[0]
    return lines[0]


# --------------------------------------------------------------------------- 1. the loader


@pytest.mark.parametrize("notes", ["2024-02-30", "2024-13-45", "2024-01-01 25:00:00", "2001-12-14t21:59:43.10-05:00"])
def test_invalid_date_in_notes_is_kept_as_text_and_the_file_is_graded(loader, tmp_path, notes):
    result = check(tmp_path, Q2_ANSWERS + f"notes: {notes}\n")
    assert result.exit_code == 0, result.output
    assert "score: 10 / 10" in result.output
    data = yamlio.load_yaml(f"notes: {notes}\nstudent: 2024-01-01\n", source="f.yaml", error=SubmissionError)
    assert data == {"notes": notes, "student": "2024-01-01"}


def test_a_date_where_an_entry_is_expected_makes_only_that_entry_unreadable(tmp_path):
    text = Q2_ANSWERS.replace("[0, Izz2]", "[2024-01-01, Izz2]")
    result = check(tmp_path, text)
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "M[2,1]: could not be read: 2024-01-01 is a date or a time to YAML, not a formula" in result.output
    quoted = Q2_ANSWERS.replace("[0, Izz2]", '["2024-01-01 - 2024 + 1 + 1", Izz2]')  # quoted: a formula (= 0)
    assert check(tmp_path, quoted).exit_code == 0


@pytest.mark.parametrize("line, path, column, phrase", [
    ("notes: " + "1" * 5000, "notes", 8, "an integer of 5,000 digits; at most 100 are allowed"),
    ("notes: -" + "7" * 200, "notes", 8, "an integer of 200 digits"),  # (a hexadecimal one stays text: no number is built)
    ('notes: !!int "abc"', "notes", 8, "'abc' is not a valid !!int"),
    ('notes: !!float "x"', "notes", 8, "'x' is not a valid !!float"),
    ("notes: !!bool maybe", "notes", 8, "'maybe' is not a valid !!bool"),
    ('notes: !!timestamp "2024-13-45"', "notes", 8, "the YAML tag !!timestamp is not allowed"),
    ("notes: !!timestamp 2024-02-30", "notes", 8, None),  # a plain date, even tagged: text
    ("notes: !!binary '@@@'", "notes", 8, "the YAML tag !!binary is not allowed"),
    ("notes: !!set {a}", "notes", 8, "the YAML tag !!set is not allowed"),
    ("notes: !!omap [a: 1]", "notes", 8, "the YAML tag !!omap is not allowed"),
    ("notes: !local x", "notes", 8, "the YAML tag !local is not allowed"),
    ("notes: [1, !!python/object:os.system x]", "notes[2]", 12, "YAML tags such as !!python/... are not allowed"),  # item 2, from 1
])
def test_yaml_oddities_are_located_exit_2_errors(loader, tmp_path, line, path, column, phrase):
    result = check(tmp_path, Q2_ANSWERS + line + "\n")
    if phrase is None:
        assert result.exit_code == 0, result.output
        return
    assert_one_line_error(result, f"sub.yaml: {path}: invalid YAML: line 6, column {column}: {phrase}")


def test_a_huge_integer_inside_an_answer_is_located_at_its_entry(loader, tmp_path):
    text = Q2_ANSWERS.replace("[0, Izz2]", "[0, " + "9" * 5000 + "]")
    # M's row 2, column 2 (M[2,2]): YAML paths count from 1, as entries do
    assert_one_line_error(check(tmp_path, text), "sub.yaml: answers.M[2][2]: invalid YAML: line 3, column 27: an integer of 5,000")


def test_integers_of_ordinary_length_are_still_numbers(loader):
    data = yamlio.load_yaml("a: " + "9" * 100 + "\nd: -7\ne: +12\nf: 0\n", source=None, error=SubmissionError)
    assert data == {"a": int("9" * 100), "d": -7, "e": 12, "f": 0}


def test_yamls_other_integer_forms_stay_the_text_written(loader):
    """YAML 1.1 reads 0x1F as 31, 0755 as 493, 0b101 as 5, 1_000 as 1000 and 12:30 (base 60) as 750;
    an answer 12:30 is no 750: the text is kept, and read (or refused) as text."""
    data = yamlio.load_yaml("b: 0x1F\nc: 1_000\no: 0755\nt: 12:30\nz: 0b101\nq: '31'\n"
                            "f: 1:30.5\ng: 1_000.5\nh: 1.5\nk: -2.5e-3\n", source=None, error=SubmissionError)
    assert data == {"b": "0x1F", "c": "1_000", "o": "0755", "t": "12:30", "z": "0b101", "q": "31",
                    "f": "1:30.5", "g": "1_000.5", "h": 1.5, "k": -0.0025}


# --------------------------------------------------------------------------- 3. exact numbers


def test_an_exact_literal_counts_all_its_digits():
    assert parse_formula(f"{ONE}**64").to_sympy() > 1  # 60 digits x 64: allowed
    for text in (f"({ONE}**64)**64", BOMB, f"(({ONE}**64)**64)**0", f"x**(0*(({ONE}**64)**64))"):
        with pytest.raises(FormulaError, match="numbers in this formula would grow to more than 10000 digits"):
            parse_formula(text)


def test_a_sum_of_rationals_with_different_denominators_is_bounded():
    # 1/q1 + 1/q2 + ...: sympy adds them over the product of the (pairwise nearly coprime) denominators
    sum_of_distinct = " + ".join(f"1/{10**29 + k}" for k in range(1, 800, 2))
    with pytest.raises(FormulaError, match="more than 10000 digits"):
        parse_formula(sum_of_distinct)
    # decimals share their denominators (powers of 10): a long sum of them stays small
    decimals = " + ".join(f"0.4318*x{k} - 9.81*y{k}/2 + 0.0203" for k in range(2000))
    assert len(parse_formula(decimals).names) == 4000


def test_gcd_bomb_is_refused_quickly_and_loses_only_its_entry(tmp_path):
    """The bomb used to cost 20 s of sympy and score full marks (0*(...) is 0); it is refused while the
    formula is read, before sympy builds any number, and only its own entry is lost."""
    text = (SOLUTIONS / "craig-6.7-planar-rr" / "correct-expanded.yaml").read_text()
    right = '"m2*l2^2 + m2*l1*l2*cos(theta2)"]\n    - ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]'
    assert right in text
    bombed = tmp_path / "bomb.yaml"
    bombed.write_text(text.replace(right, right.replace('"m2*l2^2"]', f'"m2*l2^2 + {BOMB}"]')))
    script = (
        "import sys; from robograde.spec import ProblemSpec; from robograde.grade import check_file\n"
        "r = check_file(ProblemSpec.from_file(sys.argv[1]), sys.argv[2])\n"
        "print([(q.question.id, q.verdict.status, q.score) for q in r.results])\n"
        "print([e.message for e in r.results[0].verdict.entries if e.verdict == 'invalid'])\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "cli")}
    done = subprocess.run([sys.executable, "-c", script, CRAIG, str(bombed)], capture_output=True, text=True,
                          timeout=120, env=env)
    assert done.returncode == 0, done.stderr
    results, messages = done.stdout.splitlines()
    assert results.startswith("[('M', 'partial', ")
    assert "('V', 'correct', 3.0), ('G', 'correct', 3.0), ('tau', 'correct', 2.0), ('J', 'correct', 2.0)" in results
    assert "numbers in this formula would grow to more than 10000 digits" in messages


def test_legitimate_decimals_still_work(tmp_path):
    problem = tmp_path / "decimals.yaml"
    problem.write_text(
        "id: decimals\njoints: [{type: R, variable: q1, alpha: 0, a: 0, d: 0, theta: q1}]\n"
        "links: [{mass: m, com: [0.4318, 0, 0], inertia: 0}]\ngravity: [0, -9.81, 0]\n"
        "questions: [{id: M, ask: mass_matrix}, {id: G, ask: gravity_terms}]\n"
    )
    result = check(tmp_path, 'problem: decimals\nanswers:\n  M: ["0.4318^2*m"]\n  G: ["9.81*0.4318*m*cos(q1)"]\n',
                   problem=str(problem))
    assert result.exit_code == 0, result.output
    assert "score: 2 / 2" in result.output


# --------------------------------------------------------------------------- 4. shape first, bounded work


@pytest.fixture
def parse_calls(monkeypatch):
    """Every entry text NameResolver.parse is asked to parse."""
    calls: list[str] = []
    original = NameResolver.parse

    def spy(self, text, case_hits):
        calls.append(text)
        return original(self, text, case_hits)

    monkeypatch.setattr(NameResolver, "parse", spy)
    return calls


def test_wrong_shape_is_refused_before_its_entries_are_parsed(craig_rr, tmp_path, parse_calls):
    rows = "\n".join(f'    - ["m1*l1^2 + {k}", "m2 + {k}"]' for k in range(3))
    sub = tmp_path / "shape.yaml"
    sub.write_text(f"problem: craig-6.7-planar-rr\nanswers:\n  M:\n{rows}\n  G: [[\"bad +\", 0]]\n")
    result = check_file(craig_rr, sub)
    m = result.results[0]
    assert m.verdict.status == "incorrect" and m.score == 0
    assert m.verdict.feedback == ("Expected a 2x2 mass matrix, got 3x2.",)
    assert [mistake.code for mistake in m.verdict.mistakes] == ["shape_mismatch"]
    assert not any("m1*l1^2" in text for text in parse_calls)  # no entry of M was parsed
    assert "bad +" in parse_calls  # G, a row given for the column it should be, is read
    g = result.results[2].verdict
    assert any("read as the column it should be" in f for f in g.feedback)
    assert [e.verdict for e in g.entries] == ["invalid", "incorrect"]


def test_an_answer_of_the_wrong_shape_costs_no_parse_even_when_huge(craig_rr, tmp_path, parse_calls):
    row = '["m1*l1**2 + m2", "m2*l2 + l1", "g*m1"]'
    sub = tmp_path / "huge.yaml"
    sub.write_text("problem: craig-6.7-planar-rr\nanswers:\n  M: [" + ", ".join([row] * 20_000) + "]\n")
    answer = next(iter(__import__("robograde.parse", fromlist=["x"]).read_submissions(sub, {craig_rr.id: craig_rr})))
    m = answer.answer("M")
    assert m.shape == (20_000, 3) and m.rows[0][0] is NOT_READ and m.unreadable == ()
    assert parse_calls == []
    verdict = check_file(craig_rr, sub).results[0].verdict
    assert verdict.feedback == ("Expected a 2x2 mass matrix, got 20000x3.",)


def test_an_entry_beyond_the_answers_character_bound_loses_only_itself(craig_rr, tmp_path, parse_calls):
    """At most 200,000 characters of an answer's entries are read, in reading order: M[1,1] alone is
    beyond them (never parsed) and is unreadable; the three right entries after it are read and earn
    their credit (by hand, Craig 6.7: M12 = M21 = m2 l2^2 + m2 l1 l2 c2, M22 = m2 l2^2)."""
    long = " + ".join(["m1*l1"] * 30_000)  # 239,997 characters
    m12 = "m2*l2^2 + m2*l1*l2*cos(theta2)"
    sub = tmp_path / "long.yaml"
    sub.write_text(
        "problem: craig-6.7-planar-rr\nanswers:\n"
        f'  M: [["{long}", "{m12}"], ["{m12}", "m2*l2^2"]]\n'
    )
    result = check_file(craig_rr, sub)
    m = result.results[0]
    assert m.verdict.status == "partial" and m.score == 3
    first = m.verdict.entries[0]
    assert first.verdict == "invalid" and "more than 200,000 characters in all" in first.message
    assert long not in parse_calls


# --------------------------------------------------------------------------- 5. files that are not regular


def _run_check(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "cli")}
    return subprocess.run([sys.executable, "-m", "robograde", "check", *args], capture_output=True, text=True,
                          timeout=60, env=env, stdin=subprocess.DEVNULL)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_check_of_a_fifo_is_refused_without_hanging(tmp_path):
    fifo = tmp_path / "answers.yaml"
    os.mkfifo(fifo)
    sub = str(SOLUTIONS / "seed-q2-pr.yaml")
    for args in ((SEED_Q2, str(fifo)), (str(fifo), sub)):
        done = _run_check(*args)  # a reader that blocked on the FIFO would hit the timeout
        assert done.returncode == 2, done.stderr
        assert "Traceback" not in done.stderr
        lines = [line for line in (done.stdout + done.stderr).splitlines() if line.strip()]
        assert len(lines) == 1 and f"{fifo}: <top level>: cannot read the file: not a regular file" in lines[0]


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero here")
def test_check_of_a_device_or_a_folder_is_refused(tmp_path):
    sub = str(SOLUTIONS / "seed-q2-pr.yaml")
    for args in ((SEED_Q2, "/dev/zero"), ("/dev/zero", sub)):
        done = _run_check(*args)
        assert done.returncode == 2 and "not a regular file" in done.stdout + done.stderr
        assert "Traceback" not in done.stderr
    for args in ((SEED_Q2, str(tmp_path)), (str(tmp_path), sub)):
        result = CliRunner().invoke(cli, ["check", *args])
        assert result.exit_code == 2 and "is a directory" in result.output


# --------------------------------------------------------------------------- 2. stray files in a class folder


def test_a_stray_yaml_file_in_a_students_folder_is_listed_as_not_graded(tmp_path):
    for student, stray, text in (
        ("ada", "notes.yaml", "title: my notes\ntodo: [derive M, check G]\nwhen: 2024-02-30\n"),
        ("bob", "settings.yaml", "editor: {tab: 2}\n"),
        ("cy", "list.yaml", "- a\n- b\n"),
    ):
        (tmp_path / "class" / student).mkdir(parents=True)
        shutil.copy(SOLUTIONS / "seed-q2-pr.yaml", tmp_path / "class" / student)
        (tmp_path / "class" / student / stray).write_text(text)
    result = CliRunner().invoke(cli, ["grade", SEED_Q2, "-s", str(tmp_path / "class"), "-o", str(tmp_path / "out"),
                                      "--cache", str(tmp_path / "cache")])
    assert result.exit_code == 0, result.output
    assert "0 students with unusable files" in result.output
    assert "not graded: ada/notes.yaml: not a submission: it has no 'answers:' (its keys: title, todo, when)" in result.output
    assert "not graded: cy/list.yaml: not a submission: it holds a list" in result.output
    grades = (tmp_path / "out" / "grades.csv").read_text().splitlines()[1:]
    assert [row.split(",")[0] for row in grades] == ["ada", "bob", "cy"]
    assert all(row.endswith(",10,10") for row in grades)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["unusable"] == []
    assert {e["file"] for e in summary["not_graded"]} >= {"ada/notes.yaml", "bob/settings.yaml", "cy/list.yaml"}


def test_a_file_meant_as_a_submission_is_still_an_error_not_a_stray(tmp_path):
    folder = tmp_path / "class" / "dee"
    folder.mkdir(parents=True)
    (folder / "answers.yaml").write_text("problem: seed-q2-pr\nanswer: {M: 1}\n")  # 'answers' misspelt
    record = batch.grade_student("dee", [str(folder / "answers.yaml")], *_one_problem(), render=lambda r: {})
    assert record["skipped"] == [] and "answer: unknown key" in record["errors"][0]["reason"]


def _one_problem():
    from robograde.spec import ProblemSpec

    problem = ProblemSpec.from_file(SEED_Q2)
    return {problem.id: problem}, {problem.id: ProblemReference(problem)}


# --------------------------------------------------------------------------- 6. the shared parse memo


def test_parse_memo_is_bounded_by_bytes(craig_rr, monkeypatch):
    monkeypatch.setattr(names, "_MEMO_CHARS", 20_000)
    resolver = NameResolver(craig_rr)
    for k in range(2_000):
        resolver.parse(f"m1*l1 + {k}*m2*l2**2 + {k}*g", set())  # ~25 characters each: 50,000 in all
    assert 19_000 <= resolver.memo_chars <= 20_000
    assert resolver.memo_chars == sum(map(len, resolver._memo))
    before = resolver.memo_chars
    long = " + ".join(["m1*l1"] * 400)  # 3,196 characters: parsed, never remembered
    assert resolver.parse(long, set()).names == {"m1", "l1"}
    assert long not in resolver._memo and resolver.memo_chars == before
    resolver.forget()
    assert resolver.memo_chars == 0 and not resolver._memo
    assert str(resolver.parse("c1", set())) == "cos(theta1)"


def test_a_correct_classmate_after_a_hostile_one_is_graded_correct(tmp_path, monkeypatch):
    """A hostile student's files are full of distinct entries the memo could keep; it keeps at most its
    bound, so what the next student may use does not depend on who was graded before."""
    monkeypatch.setattr(names, "_MEMO_CHARS", 50_000)
    problems, references = _one_problem()
    resolver = references["seed-q2-pr"].resolver
    hostile = tmp_path / "hostile"
    hostile.mkdir()
    entry = " + ".join(["m1*Izz2"] * 60)  # ~600 characters: short enough to be remembered
    for k in range(8):
        docs = [
            "problem: seed-q2-pr\nanswers:\n"
            f'  M: [["{entry} + {k}{d}1", "{entry} + {k}{d}2"], ["{entry} + {k}{d}3", "{entry} + {k}{d}4"]]\n'
            f'  V: ["{entry} + {k}{d}5", "{entry} + {k}{d}6"]\n  G: ["{entry} + {k}{d}7", "{entry} + {k}{d}8"]\n'
            for d in range(10)
        ]
        (hostile / f"h{k}.yaml").write_text("---\n".join(docs))  # 8 x 10 x 8 distinct entries, ~380,000 characters
    record = batch.grade_student("hostile", sorted(str(f) for f in hostile.iterdir()), problems, references,
                                 render=lambda r: {"score": r.score})
    assert record["problems"]["seed-q2-pr"]["status"] == "graded"
    assert 40_000 <= resolver.memo_chars <= 50_000
    good = batch.grade_student("ada", [str(SOLUTIONS / "seed-q2-pr.yaml")], problems, references,
                               render=lambda r: {"score": r.score})
    assert good["problems"]["seed-q2-pr"]["score"] == 10


@pytest.mark.parametrize("failure", [MemoryError, lambda: ResourceLimitError("reading the submission took longer than 60 s")])
def test_a_student_who_runs_out_of_memory_or_time_leaves_the_memo_empty(tmp_path, monkeypatch, failure):
    problems, references = _one_problem()
    resolver = references["seed-q2-pr"].resolver
    original = batch.read_submissions

    def read_then_fail(*args, **kwargs):
        original(*args, **kwargs)  # fills the memo with what this student wrote
        raise failure()

    monkeypatch.setattr(batch, "read_submissions", read_then_fail)
    record = batch.grade_student("eve", [str(SOLUTIONS / "seed-q2-pr.yaml")], problems, references,
                                 render=lambda r: {})
    assert record["errors"] and resolver.memo_chars == 0 and not resolver._memo

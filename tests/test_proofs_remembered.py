"""Remembered proof outcomes change how long `check` takes, never what it prints (robograde.proofs).

What is expected comes from outside the store: the output of the same check run with --no-cache
(nothing read or written), and algebra (a term minus its own expansion is zero, so an entry
carrying it is right). The store must really be consulted: on the remembered run the exact
decision of a remembered entry is refused (monkeypatched to raise), and the store's reads are
counted. The remembered whole check (kind ``checks``) is removed first, so that only the proof
store can serve the run. Nothing here is timed (the figures are in `make bench`: bench_startup).
"""

from __future__ import annotations

import json
import shutil

import pytest
import sympy as sp
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS, SOLUTIONS
from robograde import confirm as confirm_module
from robograde import proofs as proofs_module
from robograde.commands import cli

ARM3 = PROBLEMS / "puma560-arm3.yaml"
CRAIG = PROBLEMS / "craig-6.7-planar-rr.yaml"
#: Lengths of the arm (0.005 to 0.5 m): the costly term cancels in double precision as well.
LENGTHS = ("a2", "d3", "z3c", "y3c", "x2c")


def _costly(entry: str, n: int = 10) -> str:
    """The entry plus (a2 + d3 + z3c + y3c + x2c)^n minus its expansion (sympy's expand: an identity
    of algebra, 1,001 terms for n = 10): still right, and costly to prove (well above
    proofs.MIN_STORED_WORK units of work, so the decision is kept)."""
    expanded = str(sp.expand(sum(sp.symbols(" ".join(LENGTHS))) ** n)).replace("**", "^")
    return f"{entry} + ({' + '.join(LENGTHS)})^{n} - ({expanded})"


def _check_json(problem, submission, *options) -> dict:
    result = CliRunner().invoke(cli, ["check", str(problem), str(submission), "--format", "json", *map(str, options)])
    assert result.exit_code in (0, 1) and (result.exception is None or isinstance(result.exception, SystemExit)), (
        result.output, result.exception)
    return {"stdout": result.stdout, "exit_code": result.exit_code}


def _forget_whole_checks(cache) -> None:
    """Remove the remembered `check` outputs: a later run must compute its check (the proofs stay)."""
    shutil.rmtree(cache / "checks", ignore_errors=True)


@pytest.fixture
def store_reads(monkeypatch):
    """The decisions the proof store gave back, counted (a list of the keys read)."""
    reads = []
    real_get = proofs_module.ProofStore.get

    def counting_get(self, key, symbols):
        decision = real_get(self, key, symbols)
        if decision is not None:
            reads.append(key)
        return decision

    monkeypatch.setattr(proofs_module.ProofStore, "get", counting_get)
    return reads


def _refuse_deciding(monkeypatch, refused) -> None:
    """Make the exact decision of the entries ``refused(qref, r, c)`` selects impossible."""
    real = confirm_module._decide_entry

    def guarded(formula, qref, pr, r, c, work_limit):
        if refused(qref, r, c):
            raise AssertionError(f"{qref.question.id}[{r + 1},{c + 1}] was decided again, not read from the proof store")
        return real(formula, qref, pr, r, c, work_limit)

    monkeypatch.setattr(confirm_module, "_decide_entry", guarded)


def _arm3_submissions(tmp_path) -> tuple:
    """Two arm3 submissions with the same costly M[3,3]: the second writes G otherwise (Craig's
    shorthand), so the remembered whole check of the first cannot serve it."""
    hand = yaml.safe_load((SOLUTIONS / "puma560-arm3" / "correct-hand-derived.yaml").read_text())
    shorthand = yaml.safe_load((SOLUTIONS / "puma560-arm3" / "correct-shorthand-identities.yaml").read_text())["answers"]
    M = hand["answers"]["M"]
    M[2][2] = _costly(M[2][2])
    first, second = tmp_path / "costly.yaml", tmp_path / "costly-other-G.yaml"
    first.write_text(yaml.safe_dump(dict(hand, answers={"M": M, "G": hand["answers"]["G"]})))
    second.write_text(yaml.safe_dump(dict(hand, answers={"M": M, "G": shorthand["G"]})))
    return first, second


def test_a_remembered_costly_proof_prints_what_a_check_without_cache_prints(tmp_path, monkeypatch, store_reads):
    first, second = _arm3_submissions(tmp_path)
    cache = tmp_path / "cache"
    plain = {p: _check_json(ARM3, p, "--no-cache") for p in (first, second)}
    for p in (first, second):  # right by algebra, proven exactly: the exact decision did run
        M = json.loads(plain[p]["stdout"])["questions"][0]
        assert M["id"] == "M" and M["verdict"] == "correct" and M["method"] == "symbolic"

    decided = _check_json(ARM3, first, "--cache", cache)  # empty store: decided, and kept
    assert decided == plain[first]
    assert list((cache / "proofs").glob("*/*.json")) and not store_reads

    _forget_whole_checks(cache)
    _refuse_deciding(monkeypatch, lambda qref, r, c: (qref.question.id, r, c) == ("M", 2, 2))
    assert _check_json(ARM3, first, "--cache", cache) == plain[first]  # the same submission, remembered proof
    assert _check_json(ARM3, second, "--cache", cache) == plain[second]  # another answer changed: the proof still serves
    assert len(store_reads) >= 2  # M[3,3] on each run (and any other entry costly enough to be kept)


def test_every_kind_of_decision_read_back_gives_the_same_report(tmp_path, monkeypatch, store_reads):
    # every decision kept (however cheap), so that on the remembered run nothing at all is decided:
    # proven equal, proven different by a relative factor (with its exact difference in the feedback)
    monkeypatch.setattr(proofs_module, "MIN_STORED_WORK", 0)
    data = yaml.safe_load((SOLUTIONS / "craig-6.7-planar-rr" / "correct-expanded.yaml").read_text())
    data["answers"]["M"][0][0] = f"({data['answers']['M'][0][0]})*(1 + 1/10000000000)"  # 1e-10 off: within the numbers' tolerance
    submission = tmp_path / "craig.yaml"
    submission.write_text(yaml.safe_dump(data))
    cache = tmp_path / "cache"
    plain = _check_json(CRAIG, submission, "--no-cache")
    M = json.loads(plain["stdout"])["questions"][0]
    assert M["id"] == "M" and M["entries"][0]["verdict"] == "incorrect" and "proven_different" in M["mistakes"]
    assert any("times 1 + (1/10000000000)" in line for line in M["feedback"])  # the exact difference: a stored decision keeps it
    assert plain["exit_code"] == 1

    assert _check_json(CRAIG, submission, "--cache", cache) == plain
    kept = list((cache / "proofs").glob("*/*.json"))
    assert len(kept) >= 2 and not store_reads  # M's entries and the other questions' entries

    _forget_whole_checks(cache)
    _refuse_deciding(monkeypatch, lambda qref, r, c: True)
    assert _check_json(CRAIG, submission, "--cache", cache) == plain
    assert len(store_reads) >= len(kept)

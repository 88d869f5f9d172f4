"""`check` at the speed of a keystroke: lazy imports, the shared reference cache, remembered checks
and remembered proof outcomes (robograde.memo, robograde.serial, robograde.proofs).

What is expected comes from outside the cache: a remembered check must print what a fresh check
prints (run with --no-cache), a cache entry must read back the very expressions written (built
here by hand, or derived in the same test), and a planted or damaged entry must be a miss.
Nothing here is timed (the figures are in `make bench`).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS, ROOT, SOLUTIONS
from robograde import grade as grade_module
from robograde.commands import cli
from robograde.compare import ProblemReference
from robograde.confirm import confirm_entries
from robograde.memo import CheckMemo, SignedStore
from robograde.proofs import ProofStore
from robograde.refcache import ReferenceCache
from robograde.report import result_json
from robograde.safeexpr import parse_formula
from robograde.serial import SerialError, dump_exprs, load_exprs
from robograde.signing import SigningKey
from robograde.spec import ProblemSpec

CRAIG = str(PROBLEMS / "craig-6.7-planar-rr.yaml")
CORRECT = str(SOLUTIONS / "craig-6.7-planar-rr" / "correct-expanded.yaml")
WRONG = str(SOLUTIONS / "craig-6.7-planar-rr" / "mistake-M-doubled.yaml")
ARM3 = PROBLEMS / "puma560-arm3.yaml"


def run(*args):
    return CliRunner().invoke(cli, ["check", *map(str, args)])


def printed(result) -> tuple[str, str, int]:
    return result.stdout, result.stderr, result.exit_code


@pytest.fixture
def no_fresh_check(monkeypatch):
    """Make computing a check impossible: only a remembered one can print anything."""

    def refuse(*args, **kwargs):
        raise AssertionError("the check was computed again")

    monkeypatch.setattr(grade_module, "check_file", refuse)


@pytest.fixture
def no_fresh_check_later(monkeypatch):
    """Call it to make computing a check (of a problem or of a pack) impossible from then on."""

    def refuse(*args, **kwargs):
        raise AssertionError("the check was computed again")

    def now():
        from robograde import pack

        monkeypatch.setattr(grade_module, "check_file", refuse)
        monkeypatch.setattr(pack, "check_pack", refuse)

    return now


# --------------------------------------------------------------------------- start-up


def _modules_after(*argv: str) -> dict:
    """Run robograde in a fresh interpreter; which heavy modules it imported."""
    code = (
        "import sys, json\n"
        "from robograde.commands import main\n"
        "try:\n    main(list(sys.argv[1:]))\nexcept SystemExit:\n    pass\n"
        "sys.stderr.write('\\nMODULES ' + json.dumps({m: m in sys.modules for m in ('sympy', 'numpy', 'robograde.spec')}))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"))
    done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    return json.loads(done.stderr.rsplit("MODULES ", 1)[1])


@pytest.mark.parametrize("argv", [["--help"], ["check", "--help"], ["template", "--help"], ["grade", "--help"]])
def test_help_never_imports_sympy_or_numpy(argv):
    assert _modules_after(*argv) == {"sympy": False, "numpy": False, "robograde.spec": False}


def test_a_repeated_check_is_printed_without_importing_sympy(tmp_path):
    cache = tmp_path / "cache"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"))
    argv = [sys.executable, "-m", "robograde", "check", CRAIG, WRONG, "--cache", str(cache)]
    first = subprocess.run(argv, capture_output=True, env=env, cwd=ROOT, timeout=300)
    assert first.returncode == 1, first.stderr  # a wrong answer
    assert _modules_after("check", CRAIG, WRONG, "--cache", str(cache))["sympy"] is False
    again = subprocess.run(argv, capture_output=True, env=env, cwd=ROOT, timeout=300)
    assert (again.stdout, again.stderr, again.returncode) == (first.stdout, first.stderr, first.returncode)


def test_a_repeated_template_is_written_without_importing_sympy(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"), XDG_CACHE_HOME=str(tmp_path / "xdg"))
    argv = [sys.executable, "-m", "robograde", "template", CRAIG]
    first = subprocess.run(argv, capture_output=True, env=env, cwd=ROOT, timeout=300)
    assert first.returncode == 0 and first.stdout.startswith(b"# robograde submission for craig-6.7-planar-rr")
    code = ("import sys, runpy; sys.argv = ['robograde', 'template', sys.argv[1]]\n"
            "try:\n    runpy.run_module('robograde', run_name='__main__')\nexcept SystemExit:\n    pass\n"
            "sys.stderr.write('SYMPY %s' % ('sympy' in sys.modules))")
    again = subprocess.run([sys.executable, "-c", code, CRAIG], capture_output=True, env=env, cwd=ROOT, timeout=300)
    assert again.stdout == first.stdout and again.stderr.endswith(b"SYMPY False")


# --------------------------------------------------------------------------- remembered checks


@pytest.mark.parametrize("fmt", ["text", "json", "html"])
@pytest.mark.parametrize("submission", [CORRECT, WRONG])
def test_a_remembered_check_prints_exactly_what_a_fresh_check_prints(tmp_path, monkeypatch, fmt, submission):
    fresh = run(CRAIG, submission, "-f", fmt, "--reveal", "--no-cache")
    first = run(CRAIG, submission, "-f", fmt, "--reveal", "--cache", tmp_path)
    assert printed(first) == printed(fresh) and fresh.exit_code == (0 if submission == CORRECT else 1)

    def refuse(*args, **kwargs):
        raise AssertionError("the check was computed again")

    monkeypatch.setattr(grade_module, "check_file", refuse)
    assert printed(run(CRAIG, submission, "-f", fmt, "--reveal", "--cache", tmp_path)) == printed(fresh)


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_an_unusable_submission_is_remembered_with_its_message_and_exit_status(tmp_path, fmt):
    bad = tmp_path / "bad.yaml"
    bad.write_text("problem: craig-6.7-planar-rr\nanswers:\n  M: [[1, 2], [3\n")
    fresh = run(CRAIG, bad, "-f", fmt, "--no-cache")
    assert fresh.exit_code == 2 and "Traceback" not in fresh.output
    assert printed(run(CRAIG, bad, "-f", fmt, "--cache", tmp_path / "c")) == printed(fresh)
    memo_files = list((tmp_path / "c" / "checks").rglob("*.json"))
    assert len(memo_files) == 1
    again = run(CRAIG, bad, "-f", fmt, "--cache", tmp_path / "c")
    assert printed(again) == printed(fresh)


def test_a_remembered_check_of_a_sealed_pack_says_its_notes_again(tmp_path, no_fresh_check_later):
    pack = tmp_path / "craig.rgpack"
    sealed = CliRunner().invoke(cli, ["seal", CRAIG, "-o", str(pack)])
    assert sealed.exit_code == 0, sealed.output
    fresh = run(pack, WRONG, "--reveal", "--no-cache")
    assert fresh.exit_code == 1 and "--reveal has no effect" in fresh.stderr
    assert printed(run(pack, WRONG, "--reveal", "--cache", tmp_path / "c")) == printed(fresh)
    no_fresh_check_later()
    assert printed(run(pack, WRONG, "--reveal", "--cache", tmp_path / "c")) == printed(fresh)


def test_every_option_that_changes_the_output_is_another_check(tmp_path):
    outputs = set()
    for extra in ([], ["--reveal"], ["-f", "json"], ["-f", "json", "--reveal"], ["--color"]):
        fresh = run(CRAIG, WRONG, *extra, "--no-cache")
        remembered = run(CRAIG, WRONG, *extra, "--cache", tmp_path)
        assert printed(remembered) == printed(fresh)
        outputs.add(fresh.stdout)
    assert len(outputs) == 5  # (so each was remembered under a key of its own)
    assert len(list((tmp_path / "checks").rglob("*.json"))) == 5


def test_the_course_secret_and_the_width_are_part_of_the_key(tmp_path, monkeypatch):
    from robograde import memo as memo_module
    from robograde.variants import SECRET_ENV

    assert memo_module.SECRET_ENV == SECRET_ENV
    memo = CheckMemo(SignedStore(tmp_path))
    keys = set()
    for secret, columns in ((None, None), ("a" * 32, None), ("b" * 32, None), ("b" * 32, "60")):
        for name, value in ((SECRET_ENV, secret), ("COLUMNS", columns)):
            if value is None:
                monkeypatch.delenv(name, raising=False)
            else:
                monkeypatch.setenv(name, value)
        keys.add(memo.key(CRAIG, CORRECT, secret_file=None, fmt="text"))
    secret_file = tmp_path / "secret"
    secret_file.write_text("c" * 32)
    keys.add(memo.key(CRAIG, CORRECT, secret_file=str(secret_file), fmt="text"))
    assert len(keys) == 5 and None not in keys


def test_a_changed_submission_is_checked_again(tmp_path):
    sub = tmp_path / "sub.yaml"
    sub.write_bytes(Path(CORRECT).read_bytes())
    assert run(CRAIG, sub, "--cache", tmp_path / "c").exit_code == 0
    sub.write_bytes(Path(WRONG).read_bytes())
    changed = run(CRAIG, sub, "--cache", tmp_path / "c")
    assert printed(changed) == printed(run(CRAIG, sub, "--no-cache")) and changed.exit_code == 1


def _memo_file(cache: Path) -> Path:
    (path,) = (cache / "checks").rglob("*.json")
    return path


def test_a_tampered_remembered_check_is_ignored(tmp_path):
    cache = tmp_path / "c"
    genuine = run(CRAIG, WRONG, "--cache", cache)
    path = _memo_file(cache)
    entry = json.loads(path.read_text())
    entry["data"]["stdout"], entry["data"]["exit_code"] = "all correct\n", 0  # the signature no longer fits
    path.write_text(json.dumps(entry))
    assert printed(run(CRAIG, WRONG, "--cache", cache)) == printed(genuine)
    # planted and signed with another key: a miss too
    other = SigningKey(b"x" * 64, True)
    entry = json.loads(path.read_text())
    entry["data"]["stdout"], entry["data"]["exit_code"] = "all correct\n", 0
    from robograde.signing import _canonical

    entry["signature"] = other.sign(_canonical(entry))
    path.write_text(json.dumps(entry))
    assert printed(run(CRAIG, WRONG, "--cache", cache)) == printed(genuine)
    # cut short by a crash: a miss
    path.write_text('{"kind": "checks", "key"')
    assert printed(run(CRAIG, WRONG, "--cache", cache)) == printed(genuine)


def test_a_remembered_check_is_not_replayed_under_another_key(tmp_path, no_fresh_check):
    """An intact entry of one check copied under the name of another is that other check's miss."""
    store = SignedStore(tmp_path)
    memo = CheckMemo(store)
    a = memo.key(CRAIG, CORRECT, secret_file=None, fmt="text")
    b = memo.key(CRAIG, WRONG, secret_file=None, fmt="text")
    assert a != b
    store.put(CheckMemo.KIND, a, {"stdout": "x", "error": None, "exit_code": 0})
    store._path(CheckMemo.KIND, b).parent.mkdir(parents=True, exist_ok=True)
    store._path(CheckMemo.KIND, b).write_bytes(store._path(CheckMemo.KIND, a).read_bytes())
    assert memo.get(a) is not None and memo.get(b) is None


def test_a_store_keeps_a_bounded_number_of_entries_the_newest(tmp_path, monkeypatch):
    from robograde import memo as memo_module

    monkeypatch.setattr(memo_module, "MAX_PER_SHARD", 3)
    store = SignedStore(tmp_path)
    keys = [f"ab{i:062x}" for i in range(5)]  # one shard
    for i, key in enumerate(keys):
        assert store.put("checks", key, {"n": i})
        os.utime(store._path("checks", key), ns=(10**18 + i, 10**18 + i))
    assert [store.get("checks", k) for k in keys] == [None, None, {"n": 2}, {"n": 3}, {"n": 4}]


def test_a_cache_folder_others_can_write_is_not_used_by_check(tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    result = run(CRAIG, WRONG, "--cache", shared)
    assert result.exit_code == 1 and "can be written by other users" in result.stderr
    assert list(shared.iterdir()) == []


# --------------------------------------------------------------------------- the reference cache's serial form


def test_serial_form_reads_back_the_expressions_written_node_for_node():
    a, b, th = sp.symbols("a b theta", real=True)
    m = sp.Symbol("m", positive=True)
    exprs = [
        m * a**2 * sp.cos(th) ** 2 + sp.Rational(-3, 7) * sp.sin(th + sp.pi / 6) - 1,
        sp.sqrt(2) * sp.Abs(a - b) / (1 + m**sp.Rational(3, 2)),
        sp.Float("0.1", 30) * sp.atan2(a, b) + sp.exp(-a) * sp.log(m) + sp.E - sp.I * sp.pi,
        sp.Mul(3, a + b, evaluate=False),  # kept unevaluated, as a Decision's k*reference is
        sp.Integer(0), sp.Integer(10) ** 50,
    ]
    symbols = {"a": a, "b": b, "theta": th, "m": m}
    nodes, roots = dump_exprs(exprs, symbols)
    back = load_exprs(json.loads(json.dumps(nodes)), roots, symbols)
    assert [sp.srepr(e) for e in back] == [sp.srepr(e) for e in exprs]


def test_serial_form_shares_repeated_subexpressions():
    x, y, z = sp.symbols("x y z")
    big = sp.cos(x) + sp.sin(x) ** 2
    nodes, _ = dump_exprs([big * y, big * z, big], {"x": x, "y": y, "z": z})
    # x, cos x, sin x, 2, sin^2, the sum, y, y*sum, z, z*sum: the sum is written once
    assert len(nodes) == 10


@pytest.mark.parametrize("nodes, roots", [
    ([["S", "x"], ["Add", 0, 5]], [1]),            # an argument written later
    ([["S", "x"], ["Add", 0, -1]], [1]),           # a negative index
    ([["S", "y"]], [0]),                          # not the problem's symbol
    ([["eval", "1+1"]], [0]),                      # an unknown tag
    ([["I", "9" * 500]], [0]),                     # an integer past the limit
    ([["S", "x"]], [3]),                          # a root that is no node
    ({"S": "x"}, [0]),                            # not a list
])
def test_a_damaged_serial_form_is_refused(nodes, roots):
    with pytest.raises(SerialError):
        load_exprs(nodes, roots, {"x": sp.Symbol("x")})


def test_serial_form_refuses_a_symbol_that_is_not_the_problems():
    with pytest.raises(SerialError):
        dump_exprs([sp.Symbol("x", positive=True)], {"x": sp.Symbol("x")})


@pytest.mark.parametrize("name", ["craig-6.7-planar-rr", "puma560-arm3", "seed-q3-pr-cartesian"])
def test_cached_reference_is_the_derived_reference(tmp_path, name):
    spec = ProblemSpec.from_file(PROBLEMS / f"{name}.yaml")
    derived, hit = ReferenceCache(tmp_path).reference(spec)
    assert not hit
    read, hit = ReferenceCache(tmp_path).reference(spec)
    assert hit and set(read.exact) == set(derived.exact)
    for qid, m in derived.exact.items():
        assert [sp.srepr(e) for e in read.exact[qid]] == [sp.srepr(e) for e in m]


def test_check_and_grade_share_the_reference_cache(tmp_path):
    spec = ProblemSpec.from_file(CRAIG)
    assert run(CRAIG, WRONG, "--cache", tmp_path).exit_code == 1
    assert ReferenceCache(tmp_path).reference(spec)[1]  # check wrote the entry grade reads


# --------------------------------------------------------------------------- remembered proof outcomes


def _heavy(entry: str, n: int = 8) -> str:
    """The entry plus (m2 + m3 + a2 + d3 + z3c)^n minus its expansion (written out by sympy's expand,
    an identity of algebra): correct, and costly to prove."""
    m2, m3, a2, d3, z3c = sp.symbols("m2 m3 a2 d3 z3c")
    expanded = str(sp.expand((m2 + m3 + a2 + d3 + z3c) ** n)).replace("**", "^")
    return f"{entry} + (m2 + m3 + a2 + d3 + z3c)^{n} - ({expanded})"


def _arm3_submission(tmp_path) -> Path:
    data = yaml.safe_load((SOLUTIONS / "puma560-arm3" / "correct-hand-derived.yaml").read_text())
    data["answers"] = {"M": data["answers"]["M"]}
    data["answers"]["M"][2][2] = _heavy(data["answers"]["M"][2][2])
    path = tmp_path / "heavy.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_second_check_of_a_puma_entry_reads_its_proof_from_the_store(tmp_path):
    spec = ProblemSpec.from_file(ARM3)
    sub = _arm3_submission(tmp_path)
    plain = result_json(grade_module.check_file(spec, sub))  # no store
    first_cache = ReferenceCache(tmp_path / "cache")
    first = result_json(grade_module.check_file(spec, sub, reference=first_cache.reference(spec)[0]))
    assert first_cache.proofs.store.writes >= 1 and first_cache.proofs.store.hits == 0
    second_cache = ReferenceCache(tmp_path / "cache")  # as a later process: nothing in memory
    second = result_json(grade_module.check_file(spec, sub, reference=second_cache.reference(spec)[0]))
    assert second_cache.proofs.store.hits >= 1
    assert first == second == plain
    assert json.loads(plain)["questions"][0]["verdict"] == "correct"


def test_a_proof_not_settled_within_its_budget_is_remembered_as_such(tmp_path):
    spec = ProblemSpec.from_file(ARM3)
    texts = [["0"] * 3 for _ in range(3)]
    texts[2][2] = _heavy("Izz3 + m3*y3c^2")
    rows = [[parse_formula(t) for t in row] for row in texts]
    agree = np.zeros((3, 3), dtype=bool)
    agree[2, 2] = True
    limit = 3_000  # far below what this proof needs

    def decided(store):
        pr = ProblemReference(spec)
        if store is not None:
            from robograde.confirm import remember_proofs

            remember_proofs(pr, store)
        return confirm_entries(rows, pr.question("M"), pr, agree, work_limit=limit)[2, 2]

    alone = decided(None)
    assert alone.outcome == "unknown" and alone.reason == "work_limit"
    stores = [ProofStore(SignedStore(tmp_path)) for _ in range(2)]  # kept however little work it did before stopping
    assert decided(stores[0]) == alone and stores[0].store.writes == 1
    assert decided(stores[1]) == alone and stores[1].store.hits == 1


def test_a_planted_proof_outcome_is_a_miss(tmp_path):
    spec = ProblemSpec.from_file(ARM3)
    store = ProofStore(SignedStore(tmp_path), min_work=0)
    pr = ProblemReference(spec)
    qref = pr.question("M")
    key = store.key(qref, 2, 2, "Izz3", pr.symbols, (), 400_000)
    from robograde.decide import Decision

    store.put(key, Decision("equal", 5, 400_000, "normal_form"), pr.symbols)
    path = store.store._path(ProofStore.KIND, key)
    entry = json.loads(path.read_text())
    entry["data"]["outcome"] = "different"
    path.write_text(json.dumps(entry))
    assert store.get(key, pr.symbols) is None


# --------------------------------------------------------------------------- private files, a bounded cache, dependency versions


def _modes(folder: Path) -> dict:
    """{path relative to folder: permission bits} of everything under folder (the folder itself as '.')."""
    out = {".": os.stat(folder).st_mode & 0o777}
    for path in folder.rglob("*"):
        out[path.relative_to(folder).as_posix()] = os.lstat(path).st_mode & 0o777
    return out


def test_check_keeps_answer_keys_private_in_a_cache_folder_made_0755(tmp_path):
    # as root, permissions do not stop reads: the modes themselves are what is checked
    cache = tmp_path / "cache"
    cache.mkdir()
    cache.chmod(0o755)
    old = os.umask(0o022)
    try:
        result = run(CRAIG, CORRECT, "--cache", cache)
    finally:
        os.umask(old)
    assert result.exit_code == 0
    assert "could be read by other users (mode drwxr-xr-x)" in result.stderr
    modes = _modes(cache)
    files = [p for p in modes if p != "." and (cache / p).is_file()]
    assert any(p.startswith("craig-6.7-planar-rr-") for p in files)  # the reference entry (an answer key)
    assert any(p.startswith("checks/") for p in files)  # the remembered check
    assert {p: m for p, m in modes.items() if (cache / p).is_dir()} == {p: 0o700 for p in modes if (cache / p).is_dir()}
    assert {p: modes[p] for p in files} == {p: 0o600 for p in files}
    again = run(CRAIG, CORRECT, "--cache", cache)
    assert again.exit_code == 0 and "could be read by other users" not in again.stderr  # said once, when changed


def test_write_atomic_with_a_mode_gives_exactly_that_mode_whatever_the_umask(tmp_path):
    from robograde.signing import PRIVATE_FILE, write_atomic

    old = os.umask(0)
    try:
        write_atomic(tmp_path / "a.json", "{}", mode=PRIVATE_FILE)
        (tmp_path / "b.json").write_text("old")
        (tmp_path / "b.json").chmod(0o666)
        write_atomic(tmp_path / "b.json", "{}", mode=PRIVATE_FILE)  # replacing a wider file
    finally:
        os.umask(old)
    assert [os.stat(tmp_path / n).st_mode & 0o777 for n in ("a.json", "b.json")] == [0o600, 0o600]
    assert (tmp_path / "b.json").read_text() == "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json"]  # no temporary file left


def test_signed_store_and_proof_entries_are_private_whatever_the_umask(tmp_path):
    old = os.umask(0)
    try:
        store = SignedStore(tmp_path / "store")
        assert store.put("proofs", "cd" + "0" * 62, {"n": 1}) and store.put("checks", "ab" + "0" * 62, {"n": 2})
    finally:
        os.umask(old)
    modes = _modes(tmp_path / "store")
    assert {p: m for p, m in modes.items() if p.endswith(".json")} == {
        f"proofs/cd/cd{'0' * 62}.json": 0o600, f"checks/ab/ab{'0' * 62}.json": 0o600}
    assert {p: m for p, m in modes.items() if not p.endswith(".json")} == {
        ".": 0o700, "proofs": 0o700, "proofs/cd": 0o700, "checks": 0o700, "checks/ab": 0o700}


def _plant(folder: Path, name: str, age: int) -> Path:
    """A file named like a reference entry, with a modification time ``age`` seconds in the past."""
    path = folder / name
    path.write_text("{}")
    t = 1_700_000_000 - age
    os.utime(path, (t, t))
    return path


def test_the_reference_cache_keeps_at_most_eight_entries_per_problem_the_newest(tmp_path):
    from robograde.refcache import MAX_PER_PROBLEM

    spec = ProblemSpec.from_file(CRAIG)
    old = [_plant(tmp_path, f"craig-6.7-planar-rr-{i:032x}.json", age=100 - i) for i in range(10)]  # old[0] oldest
    other = [_plant(tmp_path, f"craig-6.7-planar-rr-other-{i:032x}.json", age=1000) for i in range(3)]
    ReferenceCache(tmp_path).reference(spec)
    ours = sorted(p.name for p in tmp_path.glob("craig-6.7-planar-rr-*.json") if p not in other)
    written = ReferenceCache(tmp_path)._path(spec).name
    assert MAX_PER_PROBLEM == 8
    # the entry just written and the 7 newest planted ones stay; the 3 oldest are removed
    assert ours == sorted([written] + [p.name for p in old[3:]])
    assert all(p.exists() for p in other)  # another problem's entries are that problem's to bound
    assert ReferenceCache(tmp_path).reference(spec)[1]


def test_the_whole_reference_cache_is_bounded_oldest_first_in_a_fixed_order(tmp_path, monkeypatch):
    from robograde import refcache

    monkeypatch.setattr(refcache, "MAX_ENTRIES", 4)
    names = [f"p{i}-{i:032x}.json" for i in range(6)]
    for i, name in enumerate(names):
        _plant(tmp_path, name, age=10 if i in (1, 2) else 50 - i)  # p1, p2 newest and equally old
    (tmp_path / "notes.json").write_text("{}")  # not an entry: never touched
    (tmp_path / "checks").mkdir()
    removed = refcache.trim(tmp_path, "p5", keep=None)
    # oldest first: p0 (age 50), p3 (47) go; then p4 (46), p5 (45) stay with p1, p2
    assert removed == [names[0], names[3]]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["checks", "notes.json"] + [names[i] for i in (1, 2, 4, 5)])


def test_a_changed_dependency_version_changes_the_code_digest(monkeypatch):
    import importlib.metadata

    from robograde import signing

    real = importlib.metadata.version
    signing.code_digest.cache_clear()
    try:
        before = signing.code_digest()
        for name in ("sympy", "numpy", "symengine", "mpmath"):
            monkeypatch.setattr(importlib.metadata, "version", lambda n, name=name: "0.0.1" if n == name else real(n))
            signing.code_digest.cache_clear()
            assert signing.code_digest() != before, name
            monkeypatch.setattr(importlib.metadata, "version", real)
        signing.code_digest.cache_clear()
        assert signing.code_digest() == before  # the same versions, the same digest
    finally:
        monkeypatch.undo()
        signing.code_digest.cache_clear()


def test_a_dependency_upgrade_is_a_miss_for_remembered_checks(tmp_path, monkeypatch):
    import importlib.metadata

    from robograde import signing

    assert run(CRAIG, WRONG, "--cache", tmp_path).exit_code == 1
    real = importlib.metadata.version
    monkeypatch.setattr(importlib.metadata, "version", lambda n: "99.0" if n == "sympy" else real(n))
    signing.code_digest.cache_clear()
    try:
        assert not ReferenceCache(tmp_path).reference(ProblemSpec.from_file(CRAIG))[1]  # the reference: derived again
        assert len(list((tmp_path / "checks").rglob("*.json"))) == 1
        assert run(CRAIG, WRONG, "--cache", tmp_path).exit_code == 1
        assert len(list((tmp_path / "checks").rglob("*.json"))) == 2  # checked afresh, remembered under a new key
    finally:
        monkeypatch.undo()
        signing.code_digest.cache_clear()
